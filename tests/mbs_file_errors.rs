//! Bad mechanism files give errors naming the line/column or the JSON path, never a panic.
use suspension_fmu::mbs::file::{FileError, MechanismFile};

const GOOD: &str = include_str!("../mechanisms/pendulum.json");

fn error_of(text: &str) -> FileError {
    match MechanismFile::from_json(text).and_then(|f| f.build_system().map(|_| ())) {
        Err(e) => e,
        Ok(()) => panic!("accepted a bad file"),
    }
}

#[test]
fn good_files_load() {
    for name in [
        "pendulum",
        "slider_crank",
        "parallelogram",
        "double_a_arm",
        "double_a_arm_cylindrical",
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("mechanisms/{name}.json"));
        let sys = MechanismFile::load(&path)
            .unwrap()
            .build_system_with(&suspension_fmu::vehicle::extensions())
            .unwrap();
        let (p, v) = sys.violation();
        assert!(p < 1e-10 && v < 1e-10, "{name}: {p} {v}");
    }
}

#[test]
fn syntax_error_names_line_and_column() {
    let bad = GOOD.replacen("\"mass\": 1.0,", "\"mass\": 1.0,,", 1);
    let e = error_of(&bad);
    println!("{e}");
    match e {
        FileError::Parse { line, column, .. } => assert!(line > 1 && column > 0),
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_key_is_named() {
    let e = error_of(&GOOD.replacen("\"mass\"", "\"weight\"", 1));
    let text = e.to_string();
    println!("{text}");
    assert!(text.contains("weight") && text.contains("line"), "{text}");
}

#[test]
fn unknown_body_is_named_with_its_path() {
    let e = error_of(&GOOD.replacen("\"body2\": \"bob\"", "\"body2\": \"bobb\"", 1));
    println!("{e}");
    assert_eq!(
        e,
        FileError::Invalid {
            path: "joints[0].body2".into(),
            message: "unknown body \"bobb\"".into()
        }
    );
}

#[test]
fn semantic_value_errors_name_the_key() {
    let e = error_of(&GOOD.replacen("\"mass\": 1.0", "\"mass\": -1.0", 1));
    assert!(
        matches!(&e, FileError::Invalid { path, .. } if path == "bodies[0].mass"),
        "{e:?}"
    );
    let e = error_of(&GOOD.replacen("\"axis\": [0.0, 0.0, 1.0]", "\"axis\": [0.0, 0.0, 0.0]", 1));
    assert!(
        matches!(&e, FileError::Invalid { path, .. } if path == "joints[0].axis"),
        "{e:?}"
    );
    let e = error_of(&GOOD.replacen("\"type\": \"revolute\"", "\"type\": \"hinge\"", 1));
    assert!(e.to_string().contains("hinge"), "{e}");
    let e = error_of(&GOOD.replacen("\"point\": [0.0, 0.0, 0.0]", "\"point\": \"nowhere\"", 1));
    assert_eq!(
        e,
        FileError::Invalid {
            path: "joints[0].point".into(),
            message: "unknown point \"nowhere\"".into()
        }
    );
}

#[test]
fn cli_reports_missing_file_and_writes_csv() {
    use suspension_fmu_host::mbs_cli::{MbsCommand, execute};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let run = |file| MbsCommand::Run {
        file,
        t_end: 0.1,
        output_interval: 0.01,
        set: Vec::new(),
        markers: false,
        accelerations: false,
        energy: false,
        out: out.clone(),
    };
    assert!(
        execute(run(dir.path().join("nope.json")))
            .unwrap_err()
            .contains("nope.json")
    );
    let file =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("mechanisms/slider_crank.json");
    execute(run(file)).unwrap();
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time");
    assert!(
        header.contains(&"slider.x")
            && header.contains(&"violation_position")
            && header.contains(&"slide.f2x")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 11);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let vp = header
        .iter()
        .position(|h| *h == "violation_position")
        .unwrap();
    assert!(rows.iter().all(|r| r[vp] < 1e-8));
}
