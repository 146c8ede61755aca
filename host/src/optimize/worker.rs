//! One evaluation on one FMU instance, which is kept and reused for the next design: by
//! fmi2Reset (always valid), or by fmi2SetFMUstate from a snapshot taken right after
//! initialisation (`reuse = "snapshot"`, tunable design variables only: that it gives the
//! same measures as a reset run is checked on the worker's second design, and a mismatch
//! falls back to reset for good).
//!
//! Nothing a design does is fatal: a refused value, a failed initialisation (a mechanism
//! that cannot be assembled), fmi2Discard or fmi2Error in a step, a non-finite measure, a run
//! over the time limit are all an [`Outcome`] with a status and the FMU's own message.

use super::problem::check::{SeedTarget, Setup, VarRef};
use super::problem::{Accumulator, Aggregate, Reuse};
use crate::simulate::Table;
use crate::{Fmu, FmuState, HostError, Instance, Status};
use std::time::Instant;
use suspension_fmu::model_description::VariableType;

/// One design to evaluate: physical values of the design variables, and optionally another
/// value of the problem's seed variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub design: Vec<f64>,
    pub seed: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EvalStatus {
    Ok,
    /// An FMI call failed (values refused, initialisation failed, fmi2Error, non-finite).
    Failed,
    /// The FMU discarded a step (fmi2Discard): it cannot go on with this design.
    Discarded,
    /// Over the problem's time limit.
    Timeout,
}

impl EvalStatus {
    pub fn name(self) -> &'static str {
        match self {
            EvalStatus::Ok => "ok",
            EvalStatus::Failed => "failed",
            EvalStatus::Discarded => "discarded",
            EvalStatus::Timeout => "timeout",
        }
    }

    pub fn parse(text: &str) -> Option<Self> {
        [
            EvalStatus::Ok,
            EvalStatus::Failed,
            EvalStatus::Discarded,
            EvalStatus::Timeout,
        ]
        .into_iter()
        .find(|s| s.name() == text)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// One per measure of the setup (NaN where not computed).
    pub measures: Vec<f64>,
    pub status: EvalStatus,
    /// Why it is not ok (empty if ok).
    pub message: String,
    /// Wall time of the evaluation [s].
    pub wall: f64,
}

impl Outcome {
    pub fn failed(count: usize, status: EvalStatus, message: String, wall: f64) -> Self {
        Self {
            measures: vec![f64::NAN; count],
            status,
            message,
            wall,
        }
    }
}

/// A failure of one run: its status, message, and whether the instance must be freed
/// (fmi2Fatal: no other call is allowed on it).
struct Stop(EvalStatus, String, bool);

impl From<HostError> for Stop {
    fn from(e: HostError) -> Self {
        let (status, fatal) = match &e {
            HostError::Call {
                status: Status::Discard,
                ..
            } => (EvalStatus::Discarded, false),
            HostError::Call { status, .. } => (EvalStatus::Failed, *status == Status::Fatal),
            _ => (EvalStatus::Failed, false),
        };
        Stop(status, e.to_string(), fatal)
    }
}

/// The inputs of one run, row k at communication point k.
pub struct RunInputs<'a> {
    pub times: &'a [f64],
    pub values: &'a [Vec<f64>],
}

#[derive(Clone, Copy)]
enum Ready {
    /// No instance, or one that must be freed (after fmi2Fatal or a panic).
    Fresh,
    /// Used: fmi2Reset before the next design.
    Used,
}

/// An FMU loaded for one thread, and its instance.
pub struct Worker {
    fmu: Fmu,
    instance: Option<Instance>,
    ready: Ready,
    snapshot: Option<FmuState>,
    /// The snapshot was checked against a reset run (None: not yet; Some(false): mismatch).
    snapshot_checked: Option<bool>,
}

fn set(instance: &Instance, var: &VarRef, value: f64) -> Result<(), HostError> {
    crate::simulate::set_typed(instance, var.vr, var.kind, &var.name, value).map_err(|e| match e {
        HostError::Call {
            function,
            status,
            log,
            ..
        } => HostError::Invalid(format!(
            "{function}({} = {value}) returned {status}{}",
            var.name,
            if log.is_empty() {
                String::new()
            } else {
                format!("; log: {}", log.join(" | "))
            }
        )),
        other => other,
    })
}

/// Reads numeric variables as f64 (Real ones in one call).
fn get(
    instance: &Instance,
    vars: &[VarRef],
    reals: &[u32],
    out: &mut Vec<f64>,
) -> Result<(), HostError> {
    out.clear();
    let (status, real_values) = instance.get_real(reals);
    instance.check("fmi2GetReal", status)?;
    let mut next_real = real_values.into_iter();
    for var in vars {
        let value = match var.kind {
            VariableType::Real => next_real.next().unwrap_or(f64::NAN),
            VariableType::Integer | VariableType::Enumeration => {
                let (s, v) = instance.get_integer(&[var.vr]);
                instance.check("fmi2GetInteger", s)?;
                f64::from(v[0])
            }
            VariableType::Boolean => {
                let (s, v) = instance.get_boolean(&[var.vr]);
                instance.check("fmi2GetBoolean", s)?;
                f64::from(u8::from(v[0]))
            }
            VariableType::String => f64::NAN,
        };
        out.push(value);
    }
    Ok(())
}

fn reals(vars: &[VarRef]) -> Vec<u32> {
    vars.iter()
        .filter(|v| v.kind == VariableType::Real)
        .map(|v| v.vr)
        .collect()
}

impl Worker {
    pub fn new(fmu: Fmu) -> Self {
        Self {
            fmu,
            instance: None,
            ready: Ready::Fresh,
            snapshot: None,
            snapshot_checked: None,
        }
    }

    pub fn open(setup: &Setup) -> Result<Self, String> {
        Fmu::open(&setup.fmu)
            .map(Self::new)
            .map_err(|e| format!("{}: {e}", setup.fmu.display()))
    }

    /// Frees the instance (the next design instantiates a new one).
    pub fn discard_instance(&mut self) {
        self.instance = None;
        self.snapshot = None;
        self.ready = Ready::Fresh;
    }

    /// The instance, ready for a new design (reset, or newly instantiated), taken out of
    /// the worker for the run; the caller puts it back unless it must be freed.
    fn take_instance(&mut self) -> Result<Instance, Stop> {
        let reused = match (self.ready, self.instance.take()) {
            (Ready::Used, Some(instance)) if instance.reset().is_ok() => Some(instance),
            (Ready::Used, _) => None,
            (Ready::Fresh, instance) => instance,
        };
        let instance = match reused {
            Some(instance) => instance,
            None => {
                self.snapshot = None;
                self.fmu.instantiate("optimize", false)?
            }
        };
        self.ready = Ready::Used;
        instance.clear_log();
        Ok(instance)
    }

    /// Evaluates one case; with `record`, also the time histories of `setup.record`.
    pub fn evaluate(
        &mut self,
        setup: &Setup,
        inputs: &RunInputs,
        case: &Case,
        record: bool,
    ) -> (Outcome, Option<Table>) {
        let started = Instant::now();
        let use_snapshot =
            setup.reuse == Reuse::Snapshot && self.snapshot_checked != Some(false) && !record;
        let result = if use_snapshot && self.snapshot.is_some() && self.instance.is_some() {
            let from_snapshot = self.run(setup, inputs, case, false, true, started);
            if self.snapshot_checked.is_none() {
                // The check: the same design by reset must give the same measures.
                self.snapshot = None;
                let by_reset = self.run(setup, inputs, case, false, false, started);
                let same =
                    matches!((&from_snapshot, &by_reset), (Ok((a, _)), Ok((b, _))) if a == b);
                self.snapshot_checked = Some(same);
                by_reset
            } else {
                from_snapshot
            }
        } else {
            self.run(setup, inputs, case, record, false, started)
        };
        let wall = started.elapsed().as_secs_f64();
        match result {
            Ok((measures, table)) => {
                if let Some(k) = measures.iter().position(|m| !m.is_finite()) {
                    let outcome = Outcome {
                        status: EvalStatus::Failed,
                        message: format!(
                            "measure {} of `{}` is {}",
                            k + 1,
                            setup.measures[k].0.name,
                            measures[k]
                        ),
                        measures,
                        wall,
                    };
                    return (outcome, table);
                }
                (
                    Outcome {
                        measures,
                        status: EvalStatus::Ok,
                        message: String::new(),
                        wall,
                    },
                    table,
                )
            }
            Err(Stop(status, message, _)) => (
                Outcome::failed(setup.measures.len(), status, message, wall),
                None,
            ),
        }
    }

    /// Whether snapshot reuse was found invalid for this FMU (after the check ran).
    pub fn snapshot_rejected(&self) -> bool {
        self.snapshot_checked == Some(false)
    }

    fn run(
        &mut self,
        setup: &Setup,
        inputs: &RunInputs,
        case: &Case,
        record: bool,
        from_snapshot: bool,
        started: Instant,
    ) -> Result<(Vec<f64>, Option<Table>), Stop> {
        let instance = if from_snapshot {
            let instance = self.instance.take().expect("checked by the caller");
            instance.clear_log();
            instance
        } else {
            self.take_instance()?
        };
        let snapshot = if from_snapshot { self.snapshot } else { None };
        let run = simulate_case(&instance, setup, inputs, case, record, snapshot, started);
        match run {
            Ok(Run {
                measures,
                table,
                snapshot: new_snapshot,
            }) => {
                if new_snapshot.is_some() {
                    self.snapshot = new_snapshot;
                }
                self.instance = Some(instance);
                Ok((measures, table))
            }
            Err(stop) => {
                if stop.2 {
                    self.discard_instance();
                } else {
                    self.instance = Some(instance);
                }
                Err(stop)
            }
        }
    }
}

/// What one run gives: the measures, the recorded table, the snapshot after initialisation.
struct Run {
    measures: Vec<f64>,
    table: Option<Table>,
    snapshot: Option<FmuState>,
}

fn log_suffix(instance: &Instance) -> String {
    let log = instance.log_handle().messages();
    if log.is_empty() {
        String::new()
    } else {
        format!("; log: {}", log.join(" | "))
    }
}

/// The FMI calling sequence of one design on a ready instance (from `snapshot` if given:
/// fmi2SetFMUstate, then only the design's values).
fn simulate_case(
    instance: &Instance,
    setup: &Setup,
    inputs: &RunInputs,
    case: &Case,
    record: bool,
    snapshot: Option<FmuState>,
    started: Instant,
) -> Result<Run, Stop> {
    if let Some(state) = snapshot {
        instance.check("fmi2SetFMUstate", instance.set_fmu_state(state))?;
    } else {
        let status = instance.setup_experiment(None, setup.start, Some(setup.stop));
        instance.check("fmi2SetupExperiment", status)?;
        for (var, value) in &setup.fixed {
            set(instance, var, *value)?;
        }
    }
    for (var, value) in setup.design.iter().zip(&case.design) {
        set(instance, var, *value)?;
    }
    if let (Some(seed), Some(SeedTarget::Parameter(var))) = (case.seed, &setup.seed_target) {
        set(instance, var, seed)?;
    }
    let apply = |k: usize| -> Result<(), HostError> {
        for (var, value) in setup.inputs.iter().zip(&inputs.values[k]) {
            set(instance, var, *value)?;
        }
        Ok(())
    };
    let mut new_snapshot = None;
    if snapshot.is_none() {
        instance.check(
            "fmi2EnterInitializationMode",
            instance.enter_initialization_mode(),
        )?;
        apply(0)?;
        instance.check(
            "fmi2ExitInitializationMode",
            instance.exit_initialization_mode(),
        )?;
        if setup.reuse == Reuse::Snapshot {
            let mut state = FmuState::null();
            if instance.get_fmu_state(&mut state).is_ok() {
                new_snapshot = Some(state);
            }
        }
    }
    let measured: Vec<VarRef> = setup.measures.iter().map(|(v, _)| v.clone()).collect();
    let measured_reals = reals(&measured);
    let record_reals = reals(&setup.record);
    let mut accumulators: Vec<Accumulator> = setup
        .measures
        .iter()
        .map(|(_, a)| Accumulator::new(*a))
        .collect();
    let mut values = Vec::with_capacity(measured.len());
    let mut table = record.then(|| Table {
        columns: std::iter::once("time".to_string())
            .chain(setup.record.iter().map(|v| v.name.clone()))
            .collect(),
        rows: Vec::new(),
    });
    let window = setup.window_start - 1e-9 * setup.step;
    let last = inputs.times.len() - 1;
    let mut sample =
        |k: usize, values: &mut Vec<f64>, table: &mut Option<Table>| -> Result<(), HostError> {
            let t = inputs.times[k];
            get(instance, &measured, &measured_reals, values)?;
            for ((acc, (_, aggregate)), v) in accumulators
                .iter_mut()
                .zip(&setup.measures)
                .zip(values.iter())
            {
                if t >= window || (k == last && *aggregate == Aggregate::Final) {
                    acc.push(*v);
                }
            }
            if let Some(table) = table {
                let mut row = Vec::with_capacity(setup.record.len() + 1);
                get(instance, &setup.record, &record_reals, &mut row)?;
                row.insert(0, t);
                table.rows.push(row);
            }
            Ok(())
        };
    sample(0, &mut values, &mut table)?;
    for k in 0..last {
        if k > 0 {
            apply(k)?;
        }
        let (t, next) = (inputs.times[k], inputs.times[k + 1]);
        let status = instance.do_step(t, next - t, true);
        if !status.is_ok() {
            let kind = if status == Status::Discard {
                EvalStatus::Discarded
            } else {
                EvalStatus::Failed
            };
            let message = format!(
                "fmi2DoStep returned {status} at t = {t}{}",
                log_suffix(instance)
            );
            return Err(Stop(kind, message, status == Status::Fatal));
        }
        sample(k + 1, &mut values, &mut table)?;
        if k % 64 == 0 && started.elapsed().as_secs_f64() > setup.time_limit {
            return Err(Stop(
                EvalStatus::Timeout,
                format!(
                    "over the time limit of {} s at t = {next}",
                    setup.time_limit
                ),
                false,
            ));
        }
    }
    instance.check("fmi2Terminate", instance.terminate())?;
    Ok(Run {
        measures: accumulators.iter().map(Accumulator::result).collect(),
        table,
        snapshot: new_snapshot,
    })
}
