//! The study's files: every evaluation as CSV, the best design as JSON.

use super::problem::Problem;
use super::study::Record;
use std::path::Path;

/// The CSV column of each constraint value c_j (`<=` / `>=` and the bound).
pub fn constraint_labels(problem: &Problem) -> Vec<String> {
    let mut labels = Vec::new();
    for c in &problem.constraints {
        let m = problem.measures[c.measure].label();
        let of = if c.relative { "*standard" } else { "" };
        if let Some(u) = c.upper {
            labels.push(format!("{m}<={u}{of}"));
        }
        if let Some(l) = c.lower {
            labels.push(format!("{m}>={l}{of}"));
        }
    }
    labels
}

fn quote(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\"").replace('\n', " "))
    } else {
        text.to_string()
    }
}

fn number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

/// `id,phase,<design>,seed,<measures>,objective,<constraints as c <= 0>,fitness,feasible,status,wall_s,message`.
pub fn write_evaluations(path: &Path, problem: &Problem, records: &[Record]) -> Result<(), String> {
    let mut header: Vec<String> = vec!["id".into(), "phase".into()];
    header.extend(problem.design.iter().map(|d| d.name.clone()));
    header.push("seed".into());
    header.extend(problem.measures.iter().map(|m| m.label()));
    header.push("objective".into());
    header.extend(constraint_labels(problem).iter().map(|l| format!("c[{l}]")));
    header.extend(["fitness", "feasible", "status", "wall_s", "message"].map(String::from));
    let mut text = header
        .iter()
        .map(|h| quote(h))
        .collect::<Vec<_>>()
        .join(",");
    text.push('\n');
    for r in records {
        let mut row = vec![r.id.to_string(), quote(&r.phase)];
        row.extend(r.design.iter().map(|&v| number(v)));
        row.push(r.seed.map_or(String::new(), number));
        row.extend(
            (0..problem.measures.len())
                .map(|k| number(r.outcome.measures.get(k).copied().unwrap_or(f64::NAN))),
        );
        row.push(number(r.objective));
        row.extend(r.score.constraints.iter().map(|&v| number(v)));
        row.push(number(r.score.fitness));
        row.push(r.feasible().to_string());
        row.push(r.outcome.status.name().into());
        row.push(format!("{:.6}", r.outcome.wall));
        row.push(quote(&r.outcome.message));
        text.push_str(&row.join(","));
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// One design as JSON: values by name, measures by label, objective, constraints, status.
pub fn design_json(problem: &Problem, record: &Record) -> serde_json::Value {
    let design: serde_json::Map<String, serde_json::Value> = problem
        .design
        .iter()
        .zip(&record.design)
        .map(|(d, v)| (d.name.clone(), (*v).into()))
        .collect();
    let measures: serde_json::Map<String, serde_json::Value> = problem
        .measures
        .iter()
        .zip(&record.outcome.measures)
        .map(|(m, v)| (m.label(), (*v).into()))
        .collect();
    serde_json::json!({
        "id": record.id,
        "phase": record.phase,
        "design": design,
        "seed": record.seed,
        "objective": record.objective,
        "measures": measures,
        "constraints": constraint_labels(problem).into_iter().zip(&record.score.constraints).map(|(l, c)| serde_json::json!({"constraint": l, "value": c})).collect::<Vec<_>>(),
        "feasible": record.feasible(),
        "status": record.outcome.status.name(),
        "message": record.outcome.message,
    })
}

/// The best and the standard design, the method and the run's figures.
pub fn write_best(
    path: &Path,
    problem: &Problem,
    best: &Record,
    standard: &Record,
    summary: serde_json::Value,
) -> Result<(), String> {
    let document = serde_json::json!({
        "problem": problem.name,
        "fmu": problem.fmu.display().to_string(),
        "method": problem.algorithm.method.name(),
        "sense": match problem.objective.sense { super::problem::Sense::Minimize => "minimize", super::problem::Sense::Maximize => "maximize" },
        "best": design_json(problem, best),
        "standard": design_json(problem, standard),
        "run": summary,
    });
    let text = serde_json::to_string_pretty(&document).map_err(|e| e.to_string())?;
    std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))
}
