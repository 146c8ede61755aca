//! The optimisation layer on the packed FMUs through the Rust host: problem errors that name
//! the line, a design that cannot be assembled penalised (not fatal), the same results with
//! one and two threads, snapshot reuse equal to reset reuse, Monte-Carlo over road seeds.

mod common;

use std::path::{Path, PathBuf};
use suspension_fmu_host::optimize::{Options, load, run_file};

fn fmu(model: &str) -> PathBuf {
    common::fmu_paths()
        .iter()
        .find(|p| p.file_stem().and_then(|s| s.to_str()) == Some(model))
        .unwrap_or_else(|| panic!("no {model}.fmu under test"))
        .clone()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A short DoubleWishbone ride problem on an ISO road (tests/data/optimize_ride.toml, shared
/// with the campaign's pytest) with its `[algorithm]` lines.
fn ride(method: &str, extra: &str) -> String {
    include_str!("data/optimize_ride.toml")
        .replace("@FMU@", &fmu("DoubleWishbone").display().to_string())
        .replace("@STOP@", "0.3")
        + &format!("method = \"{method}\"\n{extra}\n")
}

fn options(dir: &Path, threads: usize) -> Options {
    Options {
        threads: Some(threads),
        out_dir: dir.to_path_buf(),
        progress: false,
        ..Options::default()
    }
}

#[test]
fn problem_errors_name_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let base = ride("doe", "samples = 2");
    let cases = [
        // (replace this, with that, expected message, its line)
        (
            "name = \"Ks\"",
            "name = \"K9\"",
            "unknown variable `K9`: DoubleWishbone has no variable of that name",
            13,
        ),
        (
            "name = \"Ks\"",
            "name = \"z1\"",
            "`z1` is a continuous output, not a tunable or fixed parameter",
            13,
        ),
        (
            "lower = 40000.0",
            "lower = 200000.0",
            "`Ks`: inverted bounds: lower 200000 >= upper 110000",
            14,
        ),
        (
            "minimize = \"rms(a1)\"",
            "minimize = \"rms(Ks)\"",
            "`Ks` is a fixed parameter; measures are taken of outputs",
            22,
        ),
        (
            "scale = \"log\"",
            "scale = \"cubic\"",
            "`scale` must be \"linear\" or \"log\"",
            20,
        ),
        (
            "upper = 0.004",
            "upper = 0.004\ncolour = 1",
            "unknown key `colour` in [[constraint]]",
            26,
        ),
    ];
    for (from, to, expected, line) in cases {
        let path = write(dir.path(), "p.toml", &base.replacen(from, to, 1));
        let error = load(&path)
            .err()
            .unwrap_or_else(|| panic!("{to}: accepted"));
        let want = format!("{} line {line}: {expected}", path.display());
        assert!(
            error.starts_with(&want),
            "{to}:\n got  {error}\n want {want}"
        );
    }
    // The same mistakes in JSON name their lines too.
    let json = format!(
        "{{\n\"fmu\": \"{}\",\n\"design\": [\n  {{\"name\": \"Ks\", \"lower\": 60000, \"upper\": 80000}},\n  {{\"name\": \"m9\", \"lower\": 1, \"upper\": 2}}\n],\n\"objective\": {{\"minimize\": \"rms(a1)\"}}\n}}\n",
        fmu("DoubleWishbone").display()
    );
    let path = write(dir.path(), "p.json", &json);
    let error = load(&path).expect_err("m9 accepted");
    assert!(
        error.starts_with(&format!("{} line 5: unknown variable `m9`", path.display())),
        "{error}"
    );
    let path = write(
        dir.path(),
        "q.json",
        &json.replace(
            "\"m9\", \"lower\": 1, \"upper\": 2",
            "\"m2\", \"lower\": 3, \"upper\": 2",
        ),
    );
    let error = load(&path).expect_err("inverted bounds accepted");
    assert!(
        error.starts_with(&format!("{} line 5: `m2`: inverted bounds", path.display())),
        "{error}"
    );
}

#[test]
fn a_design_that_cannot_be_assembled_is_penalised_not_fatal() {
    let dir = tempfile::tempdir().unwrap();
    // Spring free lengths far above the design's 0.54 m (up to the declared 1 m) leave no static
    // equilibrium within the linkage's travel.
    let text = ride("doe", "samples = 8").replace(
        "name = \"Ks\"\nlower = 40000.0\nupper = 110000.0",
        "name = \"Ls0\"\nlower = 0.45\nupper = 1.0\nstandard = 0.5419536576057864",
    );
    let path = write(dir.path(), "p.toml", &text);
    let report = run_file(&path, &options(dir.path(), 2)).expect("the run completes");
    let failed: Vec<_> = report.records.iter().filter(|r| !r.score.ok).collect();
    let ran = report.records.iter().filter(|r| r.score.ok).count();
    assert!(
        !failed.is_empty() && ran >= 2,
        "{} failed, {ran} ran",
        failed.len()
    );
    for r in &failed {
        assert!(
            r.outcome.message.contains("static equilibrium"),
            "{}",
            r.outcome.message
        );
        assert!(
            r.score.fitness > report.standard.score.fitness,
            "a failure must score worse than the standard"
        );
        assert!(r.design[0] > 0.6, "Ls0 = {} failed", r.design[0]);
    }
    // The best is a design that ran (the penalty may rank a slightly infeasible one first).
    assert!(report.best.score.ok, "the best design failed");
    let csv = std::fs::read_to_string(dir.path().join("p_evaluations.csv")).unwrap();
    assert_eq!(
        csv.matches(",failed,").count(),
        failed.len(),
        "every failure is in the CSV with its status"
    );
}

#[test]
fn one_and_two_threads_give_the_same_evaluations() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "p.toml",
        &ride(
            "ga+nm",
            "population = 8\ngenerations = 3\nnm_starts = 2\nnm_evaluations = 8",
        ),
    );
    let one = run_file(&path, &options(&dir.path().join("one"), 1)).unwrap();
    let two = run_file(&path, &options(&dir.path().join("two"), 2)).unwrap();
    assert_eq!(one.records.len(), 8 + 2 * 6 + 16);
    for (a, b) in one.records.iter().zip(&two.records) {
        assert_eq!((&a.phase, &a.design), (&b.phase, &b.design));
        let bits = |r: &suspension_fmu_host::optimize::study::Record| {
            r.outcome
                .measures
                .iter()
                .map(|m| m.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(a), bits(b), "evaluation {}", a.id);
    }
    assert_eq!(one.records.len(), two.records.len());
    assert_eq!(one.best.design, two.best.design);
    // The GA moved: not every design is the standard one, and the best is at least as good.
    assert!(one.records.iter().any(|r| r.design != one.standard.design));
    assert!(one.best.score.fitness <= one.standard.score.fitness);
}

#[test]
fn snapshot_reuse_gives_the_results_of_reset_reuse() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        r#"fmu = "{}"
stop_time = 0.2
step = 0.001
reuse = "{{reuse}}"
[start_values]
rattle_velocity = 0.3
current = 1.0
[[design]]
name = "slope_soft"
lower = 300.0
upper = 2000.0
[[design]]
name = "slope_hard"
lower = 1500.0
upper = 6000.0
[objective]
minimize = "max_abs(force)"
[algorithm]
method = "doe"
samples = 9
"#,
        fmu("CvsaDamper").display()
    );
    let snapshot = run_file(
        &write(dir.path(), "s.toml", &text.replace("{reuse}", "snapshot")),
        &options(dir.path(), 2),
    )
    .unwrap();
    let reset = run_file(
        &write(dir.path(), "r.toml", &text.replace("{reuse}", "reset")),
        &options(dir.path(), 2),
    )
    .unwrap();
    assert!(
        snapshot.notes.iter().all(|n| !n.contains("snapshot")),
        "{:?}",
        snapshot.notes
    );
    let values = |r: &suspension_fmu_host::optimize::Report| {
        r.records
            .iter()
            .map(|r| r.outcome.measures.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(values(&snapshot), values(&reset));
    // The designs differ, and so do their forces: the snapshot did not freeze the parameters.
    let forces: Vec<f64> = values(&reset).into_iter().map(|m| m[0]).collect();
    assert!(forces.windows(2).any(|w| w[0] != w[1]), "{forces:?}");
}

#[test]
fn monte_carlo_over_road_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "p.toml",
        &ride(
            "monte-carlo",
            "seeds = [1, 2, 3]\nseed_variable = \"road.seed\"",
        ),
    );
    let report = run_file(&path, &options(dir.path(), 2)).unwrap();
    let seeds: Vec<Option<f64>> = report.records.iter().map(|r| r.seed).collect();
    assert_eq!(seeds, [Some(1.0), Some(2.0), Some(3.0)]);
    let rms: Vec<f64> = report
        .records
        .iter()
        .map(|r| r.outcome.measures[0])
        .collect();
    assert!(
        rms[0] != rms[1] && rms[1] != rms[2],
        "every seed is another road: {rms:?}"
    );
    assert!(
        report
            .records
            .iter()
            .all(|r| r.design == report.standard.design)
    );
}

#[test]
fn the_table1_problems_name_the_six_controller_parameters() {
    use suspension_fmu_host::optimize::problem::{Problem, Sense, check::check};
    let expected = [
        "K_heave",
        "K_pitch",
        "K_roll",
        "f_cut",
        "K_pitch_p",
        "i_bias",
    ];
    let car = common::fmu_paths()
        .iter()
        .find(|p| p.ends_with("SemiActiveCar.fmu"));
    for (file, sense, objective) in [
        ("problems/table1_comfort.toml", Sense::Minimize, "f_comfort"),
        (
            "problems/table1_handling.toml",
            Sense::Maximize,
            "f_handling",
        ),
    ] {
        let problem = Problem::read(&common::repo_root().join(file)).unwrap();
        let names: Vec<&str> = problem.design.iter().map(|d| d.name.as_str()).collect();
        assert_eq!(names, expected, "{file}");
        assert!(problem.fmu.ends_with("fmu/SemiActiveCar.fmu"), "{file}");
        assert_eq!(problem.objective.sense, sense);
        assert_eq!(
            problem.measures[problem.objective.terms[0].1].label(),
            objective
        );
        // Once the car is packed, its description must accept every name of the problem.
        if let Some(car) = car {
            let fmu = suspension_fmu_host::Fmu::open(car).unwrap();
            check(&problem, fmu.description()).unwrap_or_else(|e| panic!("{file}: {e}"));
        }
    }
}
