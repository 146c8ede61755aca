//! One design's run of the default experiment, how it ended and the cause its log names.

use super::designs::Design;
use crate::common::*;
use std::time::Instant;
use suspension_fmu::model_description::{ScalarVariable, VariableType};
use suspension_fmu_host::{Fmu, Instance, Status};

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Every step returned fmi2OK; the final outputs and the branch outputs at the start.
    Completed { outputs: Vec<f64>, branch: Vec<f64> },
    /// fmi2ExitInitializationMode returned fmi2Error, with this reason.
    NoInitialization(String),
    /// A step returned fmi2Discard or fmi2Error, with this reason.
    Stopped(Status, String),
}

/// A run: its outcome, wall time of the whole run and of the initialization [s].
#[derive(Clone, Debug)]
pub struct Run {
    pub outcome: Outcome,
    pub time: f64,
    pub init_time: f64,
}

/// The outputs that tell the assembly branch at the static equilibrium: the quarter car's
/// suspension travel, the full car's four coil-over rattles.
pub fn branch_outputs(fmu: &Fmu) -> Vec<u32> {
    ["travel", "rattle_FL", "rattle_FR", "rattle_RL", "rattle_RR"]
        .iter()
        .filter_map(|name| fmu.variable(name).map(|v| v.value_reference))
        .collect()
}

fn set_design(instance: &Instance, vars: &[ScalarVariable], design: &Design) {
    for (v, &x) in vars.iter().zip(design) {
        let vr = [v.value_reference];
        let status = match v.variable_type {
            VariableType::Boolean => instance.set_boolean(&vr, &[x != 0.0]),
            VariableType::Integer | VariableType::Enumeration => {
                instance.set_integer(&vr, &[x as i32])
            }
            _ => instance.set_real(&vr, &[x]),
        };
        assert_ok(
            status,
            &format!("{} = {x} inside its declared range", v.name),
        );
    }
}

/// The last message of the instance's log with a status other than fmi2OK.
fn reason(instance: &Instance) -> String {
    instance
        .log()
        .iter()
        .rev()
        .find(|r| r.status != Status::Ok)
        .map(|r| r.message.clone())
        .unwrap_or_default()
}

/// The default experiment (start, stop and step size of the model description) with every
/// parameter of `design`.
pub fn run(fmu: &Fmu, vars: &[ScalarVariable], design: &Design) -> Run {
    let started = Instant::now();
    let instance = fmu.instantiate("design", true).unwrap();
    set_design(&instance, vars, design);
    let t0 = start_time(fmu);
    let stop = stop_time(fmu);
    let h = fmu
        .description()
        .default_experiment
        .as_ref()
        .and_then(|e| e.step_size)
        .unwrap_or((stop - t0) / 1000.0);
    assert_ok(instance.setup_experiment(None, t0, Some(stop)), "setup");
    assert_ok(instance.enter_initialization_mode(), "enter");
    let status = instance.exit_initialization_mode();
    let init_time = started.elapsed().as_secs_f64();
    let end = |outcome| Run {
        outcome,
        time: started.elapsed().as_secs_f64(),
        init_time,
    };
    if status != Status::Ok {
        assert_eq!(status, Status::Error, "fmi2ExitInitializationMode");
        return end(Outcome::NoInitialization(reason(&instance)));
    }
    let (status, branch) = instance.get_real(&branch_outputs(fmu));
    assert_ok(status, "the branch outputs after initialization");
    let outputs = vrs(&real_outputs(fmu));
    let steps = ((stop - t0) / h).round() as usize;
    for n in 0..steps {
        let status = instance.do_step(t0 + n as f64 * h, h, true);
        if status != Status::Ok {
            return end(Outcome::Stopped(status, reason(&instance)));
        }
    }
    let (status, outputs) = instance.get_real(&outputs);
    if status != Status::Ok {
        return end(Outcome::Stopped(status, reason(&instance)));
    }
    end(Outcome::Completed { outputs, branch })
}

/// The causes a failure's message may name, for the summary: the first whose words it holds
/// (the models name the cause in words: the log is all a host sees of it).
const CAUSES: &[(&str, &[&str])] = &[
    ("seal friction above the map's force", &["seal friction"]),
    ("chassis not a car body", &["radius of gyration"]),
    (
        "road longer than the generator's limit",
        &["samples per wheel"],
    ),
    ("no valve current range", &["current_min"]),
    (
        "equilibrium beyond the suspension travel",
        &["suspension travel"],
    ),
    (
        "no equilibrium on the design's assembly branch",
        &["assembly branch"],
    ),
    (
        "equilibrium at the linkage's dead point",
        &["nearly dependent"],
    ),
    (
        "no equilibrium found",
        &["static equilibrium", "equilibrium failed"],
    ),
    (
        "tyre lift-off beyond the model's range",
        &["lift-off", "liftoff"],
    ),
    (
        "step did not converge",
        &[
            "step failed",
            "did not converge",
            "projection failed",
            "diverg",
            "newton",
        ],
    ),
];

/// The cause a failure's message names (None: it names none of [`CAUSES`]).
pub fn cause(message: &str) -> Option<&'static str> {
    let m = message.to_lowercase();
    CAUSES
        .iter()
        .find(|(_, words)| words.iter().any(|w| m.contains(w)))
        .map(|&(cause, _)| cause)
}
