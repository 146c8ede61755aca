//! `suspension-fmu mbs run` as a user runs it: refused settings name their key, the run ends
//! exactly at --t-end, --set reaches file settings and named parameters, optional columns.
use std::path::Path;
use std::process::Command;

fn mbs_run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_suspension-fmu"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .arg("mbs")
        .arg("run")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Runs `mbs run ARGS --out <temporary CSV>`, which must succeed: (header, rows, stdout).
fn run_to_csv(args: &[&str]) -> (Vec<String>, Vec<Vec<f64>>, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let mut all = args.to_vec();
    all.extend(["--out", out.to_str().unwrap()]);
    let (ok, stdout, err) = mbs_run(&all);
    assert!(ok, "{err}");
    let (header, rows) = csv(&out);
    (header, rows, stdout)
}

#[test]
fn zero_or_negative_max_step_is_refused_naming_the_key() {
    for value in ["0", "-1e-3"] {
        let (ok, _, err) = mbs_run(&[
            "mechanisms/pendulum.json",
            "--set",
            &format!("solver.max_step={value}"),
        ]);
        assert!(!ok);
        assert!(err.contains("solver.max_step"), "{err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("zero.json");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/four_bar_chain.json"),
    )
    .unwrap()
    .replace("\"max_step\": 0.001", "\"max_step\": 0");
    std::fs::write(&file, text).unwrap();
    let (ok, _, err) = mbs_run(&[file.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("solver.max_step: must be positive"), "{err}");
}

#[test]
fn run_ends_exactly_at_t_end_with_a_shorter_last_interval() {
    let (_, rows, stdout) = run_to_csv(&[
        "mechanisms/pendulum.json",
        "--t-end",
        "0.03",
        "--output-interval",
        "0.007",
    ]);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times.len(), 6);
    assert!(
        (times[4] - 0.028).abs() < 1e-12 && times[5] == 0.03,
        "{times:?}"
    );
    // 4 intervals of 7 steps and one of 2 at the file's 1 ms step.
    assert!(stdout.contains("30 steps of at most 0.001 s"), "{stdout}");
}

#[test]
fn set_reaches_parameters_and_refuses_unknown_paths() {
    let (ok, _, err) = mbs_run(&["mechanisms/pendulum.json", "--set", "bob.mas=2"]);
    assert!(!ok);
    assert!(err.contains("bob.mas") && err.contains("mass"), "{err}");
    let (ok, _, err) = mbs_run(&["mechanisms/pendulum.json", "--set", "solver.step=1"]);
    assert!(!ok && err.contains("solver.step"), "{err}");
    // The mass set from the command line shows in the potential energy m g y at the start.
    let (header, rows, _) = run_to_csv(&[
        "mechanisms/pendulum.json",
        "--set",
        "bob.mass=3",
        "--set",
        "solver.max_step=5e-4",
        "--t-end",
        "0",
        "--energy",
    ]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let y = rows[0][col("bob.y")];
    let potential = rows[0][col("energy_potential")];
    assert!(
        (potential - 3.0 * 9.81 * y).abs() < 1e-9,
        "{potential} vs {}",
        3.0 * 9.81 * y
    );
}

#[test]
fn optional_columns_give_marker_points_accelerations_and_energy() {
    let (header, rows, _) = run_to_csv(&[
        "mechanisms/pendulum.json",
        "--t-end",
        "1",
        "--output-interval",
        "0.01",
        "--markers",
        "--accelerations",
        "--energy",
    ]);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let e0 = rows[0][col("energy_total")];
    for r in &rows {
        // The pivot marker stays at the origin; the energy is conserved.
        for c in ["pivot.p2x", "pivot.p2y", "pivot.p2z"] {
            assert!(r[col(c)].abs() < 1e-9, "{c} = {}", r[col(c)]);
        }
        assert!((r[col("energy_total")] - e0).abs() < 1e-7);
        // Tangential acceleration of the CoM (1 m from the pivot): r x a = alpha, and
        // J_pivot alpha = -m g x (compound pendulum, J_pivot = 0.01 + 1).
        let (x, alpha) = (r[col("bob.x")], r[col("bob.alpha_z")]);
        assert!(
            (alpha * 1.01 + 9.81 * x).abs() < 1e-6,
            "alpha {alpha} at x {x}"
        );
    }
}
