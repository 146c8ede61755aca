//! The optimisers on analytic problems with known optima (no FMU): the GA + Nelder-Mead of
//! the semi-active car paper on Rosenbrock's function; SLSQP, COBYLA and GA + Nelder-Mead on a
//! quadratic whose constrained optimum lies on the constraint; failing designs penalised.

use suspension_fmu_host::optimize::problem::Problem;
use suspension_fmu_host::optimize::space::Space;
use suspension_fmu_host::optimize::study::Study;
use suspension_fmu_host::optimize::{FnEvaluator, search};

/// Runs the problem text with `f` as its evaluator; returns the study's records' best
/// feasible design and value, and the number of evaluations.
fn solve(
    text: &str,
    f: impl FnMut(&[f64]) -> Result<Vec<f64>, String>,
) -> (Vec<f64>, f64, usize, Vec<String>) {
    let problem = Problem::parse(text, "test.toml").unwrap();
    let bounds: Vec<(f64, f64)> = problem.design.iter().map(|d| (d.lower, d.upper)).collect();
    let standard: Vec<f64> = problem.design.iter().map(|d| d.standard.unwrap()).collect();
    let mut evaluator = FnEvaluator(f);
    let limit = search::limit(&problem.algorithm, bounds.len());
    let mut study = Study::new(
        &problem,
        Space::linear(&bounds),
        &standard,
        &mut evaluator,
        limit,
        false,
    );
    search::search(&mut study, &problem.algorithm, problem.seed);
    let best = study
        .records
        .iter()
        .filter(|r| r.feasible())
        .min_by(|a, b| a.score.fitness.total_cmp(&b.score.fitness))
        .expect("a feasible design");
    let messages = study
        .records
        .iter()
        .map(|r| r.outcome.message.clone())
        .filter(|m| !m.is_empty())
        .collect();
    (
        best.design.clone(),
        best.objective,
        study.records.len(),
        messages,
    )
}

const ROSENBROCK: &str = r#"
fmu = "analytic.fmu"
seed = 4
[[design]]
name = "x"
lower = -2.0
upper = 2.0
standard = -1.2
[[design]]
name = "y"
lower = -2.0
upper = 2.0
standard = 1.0
[objective]
minimize = "f"
[algorithm]
method = "ga+nm"
population = 30
generations = 10
nm_starts = 2
nm_evaluations = 400
tolerance = 1e-14
"#;

fn rosenbrock(x: &[f64]) -> Result<Vec<f64>, String> {
    Ok(vec![
        (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2),
    ])
}

#[test]
fn ga_then_nelder_mead_finds_the_rosenbrock_minimum() {
    let (x, f, evaluations, _) = solve(ROSENBROCK, rosenbrock);
    // The minimum is 0 at (1, 1).
    assert!(f < 1e-8, "f = {f} at {x:?}");
    assert!(
        (x[0] - 1.0).abs() < 1e-3 && (x[1] - 1.0).abs() < 2e-3,
        "{x:?}"
    );
    assert!(evaluations <= 30 + 9 * 28 + 800);
}

#[test]
fn the_ga_alone_gets_near_the_rosenbrock_minimum() {
    let text = ROSENBROCK
        .replace("method = \"ga+nm\"", "method = \"ga\"")
        .replace("generations = 10", "generations = 40");
    let (x, f, _, _) = solve(&text, rosenbrock);
    // From f(-1.2, 1) = 24.2: the GA alone comes within a few hundredths.
    assert!(f < 0.05, "f = {f} at {x:?}");
}

/// min (x - 2)^2 + (y - 1)^2 subject to x + y <= 2: the unconstrained minimum (2, 1) is cut
/// off; the optimum is the projection (1.5, 0.5) on the line, f = 0.5.
fn quadratic(method: &str) -> String {
    format!(
        r#"
fmu = "analytic.fmu"
[[design]]
name = "x"
lower = -3.0
upper = 3.0
standard = 0.0
[[design]]
name = "y"
lower = -3.0
upper = 3.0
standard = 0.0
[objective]
minimize = "f"
[[constraint]]
measure = "sum"
upper = 2.0
[algorithm]
method = "{method}"
budget = 600
tolerance = 1e-12
fd_step = 1e-7
constraint_penalty = 100.0
nm_starts = 1
"#
    )
}

fn quadratic_measures(x: &[f64]) -> Result<Vec<f64>, String> {
    Ok(vec![
        (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
        x[0] + x[1],
    ])
}

#[test]
fn slsqp_finds_the_constrained_optimum_on_the_constraint() {
    let (x, f, evaluations, _) = solve(&quadratic("slsqp"), quadratic_measures);
    assert!(
        (x[0] - 1.5).abs() < 1e-5 && (x[1] - 0.5).abs() < 1e-5,
        "{x:?}"
    );
    assert!((f - 0.5).abs() < 1e-5, "{f}");
    assert!((x[0] + x[1] - 2.0).abs() < 1e-6, "active constraint: {x:?}");
    assert!(evaluations < 200, "{evaluations}");
}

#[test]
fn cobyla_finds_the_constrained_optimum_on_the_constraint() {
    let (x, f, _, _) = solve(&quadratic("cobyla"), quadratic_measures);
    assert!(
        (x[0] - 1.5).abs() < 1e-3 && (x[1] - 0.5).abs() < 1e-3,
        "{x:?}"
    );
    assert!((f - 0.5).abs() < 1e-3, "{f}");
}

#[test]
fn ga_with_the_penalty_approaches_the_constrained_optimum() {
    let (x, f, _, _) = solve(&quadratic("ga+nm"), quadratic_measures);
    // Feasible (x + y <= 2) and within 1e-3 of the optimum value.
    assert!(x[0] + x[1] <= 2.0 + 1e-12);
    assert!((f - 0.5).abs() < 1e-3, "{f} at {x:?}");
}

#[test]
fn failing_designs_are_penalised_with_their_reason_and_avoided() {
    // The function cannot be evaluated for x > 1 (like a mechanism that cannot be assembled);
    // the minimum of the rest is at x = 1.
    let text = ROSENBROCK
        .replace("standard = -1.2", "standard = 0.0")
        .replace("standard = 1.0", "standard = 0.0");
    let f = |x: &[f64]| {
        if x[0] > 1.0 {
            Err(format!("cannot be assembled at x = {}", x[0]))
        } else {
            Ok(vec![(x[0] - 1.5).powi(2) + x[1] * x[1]])
        }
    };
    let (x, value, evaluations, messages) = solve(&text, f);
    assert!(
        messages
            .iter()
            .any(|m| m.starts_with("cannot be assembled at x = ")),
        "no failure recorded"
    );
    assert!(
        messages.len() < evaluations / 2,
        "{} of {evaluations} failed",
        messages.len()
    );
    assert!(
        x[0] <= 1.0 && (x[0] - 1.0).abs() < 1e-3 && x[1].abs() < 1e-2,
        "{x:?}"
    );
    assert!((value - 0.25).abs() < 1e-3, "{value}");
}
