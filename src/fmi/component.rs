//! One FMU instance: its state in the calling sequence, time, logging, FMU states and the model.
//! Safe Rust only; [`super::ffi`] turns C arguments into the slices and strings used here.
//! This file: the instance, its life cycle and fmi2DoStep; the values (fmi2SetXXX/GetXXX) are
//! in `values`, the FMU states in `states`, fmi2GetDirectionalDerivative in `derivatives`, the
//! type-erased model in `model_box`.

use super::logger::Logger;
use super::model::{InstantiationContext, Model, ModelInfo, Start, StepFailure};
use super::{FmiError, FmiResult, FmiState, Status};
use std::any::Any;

mod derivatives;
mod lookup;
mod model_box;
mod states;
mod values;

use model_box::{DynModel, ModelBox};
use states::Snapshot;

/// Two communication points closer than this (relative to max(1, |t|)) are the same point.
/// Hosts accumulate `t += h`; this absorbs their rounding without hiding a skipped step.
const TIME_TOLERANCE: f64 = 1e-9;

/// The instance-level part of an FMU state (the model keeps its own).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clock {
    state: FmiState,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    last_successful_time: f64,
    /// Inputs or parameters were set since the outputs were last calculated.
    dirty: bool,
}

impl Clock {
    const AFTER_INSTANTIATION: Clock = Clock {
        state: FmiState::Instantiated,
        time: 0.0,
        start_time: 0.0,
        stop_time: None,
        last_successful_time: 0.0,
        dirty: true,
    };
}

/// One FMU instance.
pub struct Component {
    info: &'static ModelInfo,
    /// The value checks of the setters and getters, precomputed.
    table: lookup::Lookup,
    logger: Logger,
    clock: Clock,
    model: Box<dyn DynModel>,
    /// The model's state right after instantiation, for fmi2Reset.
    initial_model: Box<dyn Any + Send>,
    snapshots: Vec<(u64, Snapshot)>,
    /// The strings the last fmi2GetString handed out; the host may read them until the next call.
    returned_strings: Vec<std::ffi::CString>,
}

/// What fmi2GetStatus and friends ask for (`fmi2StatusKind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_c(kind: crate::abi::fmi2StatusKind) -> Option<Self> {
        use crate::abi;
        Some(match kind {
            abi::fmi2DoStepStatus => Self::DoStepStatus,
            abi::fmi2PendingStatus => Self::PendingStatus,
            abi::fmi2LastSuccessfulTime => Self::LastSuccessfulTime,
            abi::fmi2Terminated => Self::Terminated,
            _ => return None,
        })
    }
}

impl Component {
    /// A new instance of model `M` with every start value of its model description applied.
    pub fn new<M: Model>(logger: Logger, context: &InstantiationContext) -> FmiResult<Self> {
        let mut model: Box<dyn DynModel> = Box::new(ModelBox(
            M::instantiate(context)
                .map_err(|e| FmiError::error(format!("fmi2Instantiate: {e}")))?,
        ));
        let info = M::info();
        for v in info.variables {
            match v.start {
                Start::None => {}
                Start::Real(x) => model.set_real(v.value_reference, x),
                Start::Integer(x) => model.set_integer(v.value_reference, x),
                Start::Boolean(x) => model.set_boolean(v.value_reference, x),
                Start::String(x) => model.set_string(v.value_reference, x),
            }
        }
        let initial_model = model.save();
        Ok(Self {
            info,
            table: lookup::Lookup::new(info),
            logger,
            clock: Clock::AFTER_INSTANTIATION,
            model,
            initial_model,
            snapshots: Vec::new(),
            returned_strings: Vec::new(),
        })
    }

    pub fn info(&self) -> &'static ModelInfo {
        self.info
    }

    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    pub fn logger_mut(&mut self) -> &mut Logger {
        &mut self.logger
    }

    pub fn state(&self) -> FmiState {
        self.clock.state
    }

    pub fn time(&self) -> f64 {
        self.clock.time
    }

    /// After a panic or an unrecoverable model failure.
    pub fn enter_error_state(&mut self) {
        if self.clock.state != FmiState::Fatal {
            self.clock.state = FmiState::Error;
        }
    }

    fn log_event(&self, message: impl FnOnce() -> String) {
        self.logger.log_with(Status::Ok, "logEvents", message);
    }

    // ----- life cycle ---------------------------------------------------------------------

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> FmiResult {
        if !start_time.is_finite() {
            return Err(FmiError::error(format!(
                "fmi2SetupExperiment: startTime {start_time} is not finite"
            )));
        }
        if let Some(tol) = tolerance
            && !(tol.is_finite() && tol > 0.0)
        {
            return Err(FmiError::error(format!(
                "fmi2SetupExperiment: tolerance {tol} must be a positive number"
            )));
        }
        if let Some(stop) = stop_time
            && !(stop.is_finite() && stop >= start_time)
        {
            return Err(FmiError::error(format!(
                "fmi2SetupExperiment: stopTime {stop} must be finite and not before startTime {start_time}"
            )));
        }
        self.clock.start_time = start_time;
        self.clock.time = start_time;
        self.clock.last_successful_time = start_time;
        self.clock.stop_time = stop_time;
        self.log_event(|| format!("fmi2SetupExperiment: start {start_time}, stop {stop_time:?}"));
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.clock.state = FmiState::InitializationMode;
        self.log_event(|| "fmi2EnterInitializationMode".to_string());
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        match self.model.initialize(self.clock.start_time, &self.logger) {
            Ok(()) => {
                self.model.calculate();
                self.clock.dirty = false;
                self.clock.state = FmiState::StepComplete;
                self.log_event(|| "fmi2ExitInitializationMode".to_string());
                Ok(())
            }
            Err(e) => {
                self.clock.state = FmiState::Error;
                Err(FmiError::error(format!(
                    "fmi2ExitInitializationMode: initialization failed: {e}"
                )))
            }
        }
    }

    pub fn terminate(&mut self) -> FmiResult {
        self.clock.state = FmiState::Terminated;
        self.log_event(|| "fmi2Terminate".to_string());
        Ok(())
    }

    /// fmi2Reset: time and every value as right after fmi2Instantiate. Saved FMU states stay valid.
    pub fn reset(&mut self) -> FmiResult {
        self.model
            .restore(self.initial_model.as_ref())
            .map_err(|e| FmiError::error(format!("fmi2Reset: {e}")))?;
        self.clock = Clock::AFTER_INSTANTIATION;
        self.log_event(|| "fmi2Reset".to_string());
        Ok(())
    }

    // ----- stepping -----------------------------------------------------------------------

    pub fn do_step(&mut self, current_communication_point: f64, step: f64) -> FmiResult {
        let now = self.clock.time;
        if !(step.is_finite() && step > 0.0) {
            return Err(FmiError::error(format!(
                "fmi2DoStep: communicationStepSize {step} must be > 0"
            )));
        }
        let tolerance = TIME_TOLERANCE * now.abs().max(1.0);
        if !current_communication_point.is_finite()
            || (current_communication_point - now).abs() > tolerance
        {
            return Err(FmiError::error(format!(
                "fmi2DoStep: currentCommunicationPoint {current_communication_point} is not the instance's time {now}"
            )));
        }
        let mut end = now + step;
        if let Some(stop) = self.clock.stop_time {
            if end > stop + tolerance {
                return Err(FmiError::error(format!(
                    "fmi2DoStep: a step to {end} goes past stopTime {stop}"
                )));
            }
            if (end - stop).abs() <= tolerance {
                // Land exactly on stopTime despite the host's accumulated rounding.
                end = stop;
            }
        }
        self.model
            .check_step(end - now)
            .map_err(|e| FmiError::error(format!("fmi2DoStep: {e}")))?;
        // No refresh of the outputs first: a model's step depends on its state and inputs only,
        // and it leaves its outputs consistent with the state it reaches.
        match self.model.do_step(now, end - now, &self.logger) {
            Ok(()) => {
                self.clock.time = end;
                self.clock.last_successful_time = end;
                // The model's step leaves its outputs consistent with the new state.
                self.clock.dirty = false;
                Ok(())
            }
            Err(StepFailure::Discard {
                reached_time,
                reason,
            }) => {
                self.clock.time = reached_time;
                self.clock.last_successful_time = reached_time;
                self.clock.dirty = false;
                self.clock.state = FmiState::StepFailed;
                Err(FmiError::discard(format!(
                    "fmi2DoStep: step from {now} to {end} stopped at t = {reached_time}: {reason}"
                )))
            }
            Err(StepFailure::Error { reason }) => {
                self.clock.state = FmiState::Error;
                Err(FmiError::error(format!(
                    "fmi2DoStep: step from {now} to {end} failed: {reason}"
                )))
            }
        }
    }

    pub fn real_status(&self, kind: StatusKind) -> FmiResult<f64> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.clock.last_successful_time),
            other => Err(FmiError::discard(format!(
                "fmi2GetRealStatus: {other:?} is not a Real status"
            ))),
        }
    }

    pub fn boolean_status(&self, kind: StatusKind) -> FmiResult<bool> {
        match kind {
            // The slave never asks to end the simulation on its own.
            StatusKind::Terminated => Ok(false),
            other => Err(FmiError::discard(format!(
                "fmi2GetBooleanStatus: {other:?} is not a Boolean status"
            ))),
        }
    }
}
