//! Evaluation by another process over JSON lines on stdin/stdout: the Dask campaign of
//! `python/suspension_fmu` runs `suspension-fmu optimize --evaluator stdio` and evaluates its
//! batches on the cluster. The algorithm, the records and every output file stay here, so a
//! campaign gives what the threads give for the same designs.
//!
//! Protocol (one JSON object per line; `null` for NaN):
//! - out: `{"type":"setup", ...}` once: the FMU (absolute path), experiment, variables with
//!   value references and types, measures and their aggregates, the communication grid;
//! - out: `{"type":"batch","id":k,"cases":[{"design":[..],"seed":s|null,"inputs":key}],
//!   "inputs":{key:[[row]..]}}`, each input series sent with the first batch that uses it;
//! - in: `{"type":"results","id":k,"outcomes":[{"measures":[..],"status":"ok",
//!   "message":"","wall":s}]}`, outcomes in the order of the cases;
//! - out: `{"type":"done"}` at the end.

use super::pool::{Evaluator, InputCache};
use super::problem::check::{SeedTarget, Setup, VarRef};
use super::worker::{Case, EvalStatus, Outcome};
use serde_json::{Value, json};
use std::collections::HashSet;
use std::io::{BufRead, Write};
use std::sync::Arc;
use suspension_fmu::model_description::VariableType;

fn var(v: &VarRef) -> Value {
    let kind = match v.kind {
        VariableType::Real => "Real",
        VariableType::Integer => "Integer",
        VariableType::Enumeration => "Enumeration",
        VariableType::Boolean => "Boolean",
        VariableType::String => "String",
    };
    json!({"name": v.name, "vr": v.vr, "type": kind})
}

pub struct Stdio {
    setup: Arc<Setup>,
    cache: Arc<InputCache>,
    sent: HashSet<Option<u64>>,
    batch: u64,
    workers: usize,
}

fn send(line: &Value) -> Result<(), String> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|_| out.flush())
        .map_err(|e| format!("stdout: {e}"))
}

impl Stdio {
    /// Sends the setup; `workers` is what the campaign reports it has (for batch sizes).
    pub fn new(setup: Arc<Setup>, cache: Arc<InputCache>, workers: usize) -> Result<Self, String> {
        let fmu = std::fs::canonicalize(&setup.fmu)
            .map_err(|e| format!("{}: {e}", setup.fmu.display()))?;
        let seed_target = match &setup.seed_target {
            None => Value::Null,
            Some(SeedTarget::Road) => json!("road"),
            Some(SeedTarget::Parameter(v)) => json!({"parameter": var(v)}),
        };
        send(&json!({
            "type": "setup",
            "fmu": fmu.display().to_string(),
            "model": setup.model_name,
            "start": setup.start,
            "stop": setup.stop,
            "step": setup.step,
            "window_start": setup.window_start,
            "fixed": setup.fixed.iter().map(|(v, x)| json!({"var": var(v), "value": x})).collect::<Vec<_>>(),
            "design": setup.design.iter().map(var).collect::<Vec<_>>(),
            "measures": setup.measures.iter().map(|(v, a)| json!({"var": var(v), "aggregate": a.name()})).collect::<Vec<_>>(),
            "inputs": setup.inputs.iter().map(var).collect::<Vec<_>>(),
            "times": *cache.times,
            "seed_target": seed_target,
            "time_limit": setup.time_limit,
        }))?;
        Ok(Self {
            setup,
            cache,
            sent: HashSet::new(),
            batch: 0,
            workers: workers.max(1),
        })
    }

    fn exchange(&mut self, cases: &[Case]) -> Result<Vec<Outcome>, String> {
        self.batch += 1;
        let mut new_inputs = serde_json::Map::new();
        let mut items = Vec::new();
        for case in cases {
            let seed = self.cache.road_seed(case);
            let key = seed.map_or("default".to_string(), |s| s.to_string());
            if self.sent.insert(seed) {
                new_inputs.insert(key.clone(), json!(*self.cache.rows(case)));
            }
            items.push(json!({"design": case.design, "seed": case.seed, "inputs": key}));
        }
        send(&json!({"type": "batch", "id": self.batch, "cases": items, "inputs": new_inputs}))?;
        let mut line = String::new();
        let read = std::io::stdin()
            .lock()
            .read_line(&mut line)
            .map_err(|e| format!("stdin: {e}"))?;
        if read == 0 {
            return Err("the campaign closed stdin before answering".into());
        }
        let reply: Value =
            serde_json::from_str(&line).map_err(|e| format!("campaign reply: {e}"))?;
        if reply["id"].as_u64() != Some(self.batch) {
            return Err(format!(
                "campaign reply for batch {} while waiting for {}",
                reply["id"], self.batch
            ));
        }
        let outcomes = reply["outcomes"]
            .as_array()
            .ok_or("campaign reply without outcomes")?;
        if outcomes.len() != cases.len() {
            return Err(format!(
                "{} outcomes for {} cases",
                outcomes.len(),
                cases.len()
            ));
        }
        let m = self.setup.measures.len();
        outcomes
            .iter()
            .map(|o| {
                let measures: Vec<f64> = o["measures"]
                    .as_array()
                    .map(|a| a.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
                    .unwrap_or_else(|| vec![f64::NAN; m]);
                let status = o["status"]
                    .as_str()
                    .and_then(EvalStatus::parse)
                    .ok_or("an outcome without a known status")?;
                Ok(Outcome {
                    measures,
                    status,
                    message: o["message"].as_str().unwrap_or("").to_string(),
                    wall: o["wall"].as_f64().unwrap_or(0.0),
                })
            })
            .collect()
    }

    pub fn finish(&self) {
        // The campaign ends on its own when stdout closes; this says it was on purpose.
        let _ = send(&json!({"type": "done"}));
    }
}

impl Evaluator for Stdio {
    fn workers(&self) -> usize {
        self.workers
    }

    fn evaluate(&mut self, cases: &[Case], done: &mut dyn FnMut(usize, &Outcome)) -> Vec<Outcome> {
        let outcomes = self.exchange(cases).unwrap_or_else(|e| {
            let message = format!("campaign: {e}");
            cases
                .iter()
                .map(|_| {
                    Outcome::failed(
                        self.setup.measures.len(),
                        EvalStatus::Failed,
                        message.clone(),
                        0.0,
                    )
                })
                .collect()
        });
        for (k, o) in outcomes.iter().enumerate() {
            done(k, o);
        }
        outcomes
    }
}
