//! One FMU instance: its state in the calling sequence, time, logging, FMU states and the model.
//! Safe Rust only; [`super::ffi`] turns C arguments into the slices and strings used here.

use super::logger::Logger;
use super::model::{
    InstantiationContext, Model, ModelError, ModelInfo, Start, StateReader, StateWriter,
    StepFailure, ValueReference, VariableInfo, VariableKind,
};
use super::serialize;
use super::{FmiError, FmiFunction, FmiResult, FmiState, Status};
use crate::model_description::Causality;
use std::any::Any;
use std::sync::atomic::{AtomicU64, Ordering};

mod derivatives;
mod lookup;

/// Two communication points closer than this (relative to max(1, |t|)) are the same point.
/// Hosts accumulate `t += h`; this absorbs their rounding without hiding a skipped step.
const TIME_TOLERANCE: f64 = 1e-9;

/// The model behind a component, with value references still untyped. Implemented for every
/// [`Model`] by [`ModelBox`].
trait DynModel {
    fn get_real(&self, vr: u32) -> Option<f64>;
    fn set_real(&mut self, vr: u32, value: f64);
    fn get_integer(&self, vr: u32) -> Option<i32>;
    fn set_integer(&mut self, vr: u32, value: i32);
    fn get_boolean(&self, vr: u32) -> Option<bool>;
    fn set_boolean(&mut self, vr: u32, value: bool);
    fn get_string(&self, vr: u32) -> Option<&str>;
    fn set_string(&mut self, vr: u32, value: &str);
    fn calculate(&mut self);
    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError>;
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure>;
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, ModelError>;
    fn outputs_unavailable(&self) -> Option<String>;
    fn check_step(&self, step: f64) -> Result<(), String>;
    fn clone_box(&self) -> Box<dyn DynModel>;
    fn save(&self) -> Box<dyn Any + Send>;
    /// Saves into `state` if it is a state of this model type (allocation-free then).
    fn save_into(&self, state: &mut (dyn Any + Send)) -> bool;
    fn restore(&mut self, state: &(dyn Any + Send)) -> Result<(), String>;
    fn write_state(&self, state: &(dyn Any + Send), out: &mut StateWriter);
    fn read_state(
        &self,
        input: &mut StateReader,
    ) -> Result<Box<dyn Any + Send>, super::model::StateError>;
}

struct ModelBox<M: Model>(M);

impl<M: Model> DynModel for ModelBox<M> {
    fn get_real(&self, vr: u32) -> Option<f64> {
        M::Real::from_vr(vr).map(|r| self.0.get_real(r))
    }
    fn set_real(&mut self, vr: u32, value: f64) {
        if let Some(r) = M::Real::from_vr(vr) {
            self.0.set_real(r, value)
        }
    }
    fn get_integer(&self, vr: u32) -> Option<i32> {
        M::Integer::from_vr(vr).map(|r| self.0.get_integer(r))
    }
    fn set_integer(&mut self, vr: u32, value: i32) {
        if let Some(r) = M::Integer::from_vr(vr) {
            self.0.set_integer(r, value)
        }
    }
    fn get_boolean(&self, vr: u32) -> Option<bool> {
        M::Boolean::from_vr(vr).map(|r| self.0.get_boolean(r))
    }
    fn set_boolean(&mut self, vr: u32, value: bool) {
        if let Some(r) = M::Boolean::from_vr(vr) {
            self.0.set_boolean(r, value)
        }
    }
    fn get_string(&self, vr: u32) -> Option<&str> {
        M::String::from_vr(vr).map(|r| self.0.get_string(r))
    }
    fn set_string(&mut self, vr: u32, value: &str) {
        if let Some(r) = M::String::from_vr(vr) {
            self.0.set_string(r, value)
        }
    }
    fn calculate(&mut self) {
        self.0.calculate()
    }
    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError> {
        self.0.initialize(start_time, logger)
    }
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure> {
        self.0.do_step(time, step, logger)
    }
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, ModelError> {
        match (M::Real::from_vr(unknown), M::Real::from_vr(known)) {
            (Some(u), Some(k)) => self.0.partial_derivative(u, k),
            _ => Err(ModelError::Unsupported {
                function: "fmi2GetDirectionalDerivative",
            }),
        }
    }
    fn outputs_unavailable(&self) -> Option<String> {
        self.0.outputs_unavailable()
    }
    fn check_step(&self, step: f64) -> Result<(), String> {
        self.0.check_step(step)
    }
    fn clone_box(&self) -> Box<dyn DynModel> {
        Box::new(ModelBox(self.0.clone()))
    }
    fn save(&self) -> Box<dyn Any + Send> {
        Box::new(self.0.save_state())
    }
    fn save_into(&self, state: &mut (dyn Any + Send)) -> bool {
        match state.downcast_mut::<M::State>() {
            Some(s) => {
                self.0.save_state_into(s);
                true
            }
            None => false,
        }
    }
    fn restore(&mut self, state: &(dyn Any + Send)) -> Result<(), String> {
        let state = state
            .downcast_ref::<M::State>()
            .ok_or_else(|| "the FMU state belongs to another model".to_string())?;
        self.0.restore_state(state)
    }
    fn write_state(&self, state: &(dyn Any + Send), out: &mut StateWriter) {
        if let Some(state) = state.downcast_ref::<M::State>() {
            M::write_state(state, out);
        }
    }
    fn read_state(
        &self,
        input: &mut StateReader,
    ) -> Result<Box<dyn Any + Send>, super::model::StateError> {
        Ok(Box::new(M::read_state(input)?))
    }
}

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

    fn write(&self, out: &mut StateWriter) {
        out.u8(self.state as u8);
        out.f64(self.time);
        out.f64(self.start_time);
        out.bool(self.stop_time.is_some());
        out.f64(self.stop_time.unwrap_or(0.0));
        out.f64(self.last_successful_time);
        out.bool(self.dirty);
    }

    fn read(input: &mut StateReader) -> Result<Clock, String> {
        let state_byte = input.u8().map_err(|e| e.0)?;
        let state = FmiState::from_u8(state_byte)
            .filter(|s| FmiFunction::GetFmuState.allowed_in(*s) && *s != FmiState::StepCanceled)
            .ok_or_else(|| {
                format!("state byte {state_byte} is not a state in which an FMU state can be taken")
            })?;
        let time = input.f64().map_err(|e| e.0)?;
        let start_time = input.f64().map_err(|e| e.0)?;
        let has_stop = input.bool().map_err(|e| e.0)?;
        let stop = input.f64().map_err(|e| e.0)?;
        let last_successful_time = input.f64().map_err(|e| e.0)?;
        let dirty = input.bool().map_err(|e| e.0)?;
        if !(time.is_finite()
            && start_time.is_finite()
            && stop.is_finite()
            && last_successful_time.is_finite())
        {
            return Err("times in the serialized state are not finite".to_string());
        }
        Ok(Clock {
            state,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            last_successful_time,
            dirty,
        })
    }
}

/// A saved FMU state (fmi2GetFMUstate): the instance's clock and the model's state value.
struct Snapshot {
    clock: Clock,
    model: Box<dyn Any + Send>,
}

/// Handles of FMU states are ids from this counter, never addresses: a stale or foreign handle
/// is an unknown id, not a dangling pointer.
static NEXT_SNAPSHOT_ID: AtomicU64 = AtomicU64::new(1);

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

    // ----- values -------------------------------------------------------------------------

    fn lookup(
        &self,
        function: &str,
        kind: VariableKind,
        vr: u32,
    ) -> FmiResult<&'static VariableInfo> {
        self.table
            .variable(kind, vr)
            .ok_or_else(|| Self::unknown(function, kind, vr))
    }

    // The checks below run for every value of every call; their messages are built apart
    // (cold), so that a value that passes costs a table load and a few comparisons.

    #[cold]
    fn unknown(function: &str, kind: VariableKind, vr: u32) -> FmiError {
        FmiError::error(format!(
            "{function}: unknown value reference {vr} (no {kind:?} variable has it)"
        ))
    }

    #[cold]
    fn not_settable(function: &str, v: &VariableInfo, state: FmiState) -> FmiError {
        FmiError::error(format!(
            "{function}: variable \"{}\" (causality {}, variability {}) cannot be set in state {}",
            v.name,
            v.causality.as_str(),
            v.variability.as_str(),
            state.name()
        ))
    }

    #[cold]
    fn out_of_range(function: &str, v: &VariableInfo, value: f64) -> FmiError {
        if value.is_finite() {
            FmiError::error(format!(
                "{function}: value {value} for \"{}\" is outside [{}, {}] {}",
                v.name, v.min, v.max, v.unit
            ))
        } else {
            FmiError::error(format!(
                "{function}: value {value} for \"{}\" is not a finite number",
                v.name
            ))
        }
    }

    /// The variable of `vr` if the host may set it in the current state.
    #[inline]
    fn settable(
        &self,
        function: &str,
        kind: VariableKind,
        vr: u32,
    ) -> FmiResult<&'static VariableInfo> {
        match self.table.settable(kind, vr, self.clock.state) {
            Ok(Some(v)) => Ok(v),
            Ok(None) => Err(Self::unknown(function, kind, vr)),
            Err(v) => Err(Self::not_settable(function, v, self.clock.state)),
        }
    }

    /// Validates every value before storing any, so a rejected call changes nothing.
    fn check_settable(&self, function: &str, kind: VariableKind, vrs: &[u32]) -> FmiResult {
        for &vr in vrs {
            self.settable(function, kind, vr)?;
        }
        Ok(())
    }

    /// Finite and within the variable's [min, max].
    #[inline]
    fn check_range(v: &VariableInfo, function: &str, value: f64) -> FmiResult {
        if value.is_finite() && value >= v.min && value <= v.max {
            Ok(())
        } else {
            Err(Self::out_of_range(function, v, value))
        }
    }

    fn refresh(&mut self) {
        if self.clock.dirty && self.clock.state != FmiState::Instantiated {
            self.model.calculate();
            self.clock.dirty = false;
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        const F: &str = "fmi2SetReal";
        // Every value checked (settable in this state, finite, in range) before any is stored.
        for (&vr, &value) in vrs.iter().zip(values) {
            Self::check_range(self.settable(F, VariableKind::Real, vr)?, F, value)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_real(vr, value);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        const F: &str = "fmi2SetInteger";
        for (&vr, &value) in vrs.iter().zip(values) {
            Self::check_range(
                self.settable(F, VariableKind::Integer, vr)?,
                F,
                f64::from(value),
            )?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_integer(vr, value);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    /// Booleans arrive as C ints: 0 is false, anything else true (as the standard's fmi2True = 1
    /// and C's truth rule).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        self.check_settable("fmi2SetBoolean", VariableKind::Boolean, vrs)?;
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_boolean(vr, value != 0);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> FmiResult {
        self.check_settable("fmi2SetString", VariableKind::String, vrs)?;
        for (&vr, value) in vrs.iter().zip(values) {
            self.model.set_string(vr, value);
        }
        self.clock.dirty |= !vrs.is_empty();
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        self.refresh();
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            // The model's typed getter knows exactly the Real value references of the model
            // description (both come from it): `None` is an unknown reference.
            let value = self
                .model
                .get_real(vr)
                .ok_or_else(|| Self::unknown("fmi2GetReal", VariableKind::Real, vr))?;
            *slot = if value.is_finite() {
                value
            } else {
                return Err(self.not_finite("fmi2GetReal", self.real_name(vr)));
            };
        }
        Ok(())
    }

    /// A Real leaves the FMU with fmi2OK only if it is finite; otherwise fmi2Error naming the
    /// variable and why the model has no value for it.
    /// The error for a Real the model could not compute (a value never leaves non-finite).
    #[cold]
    fn not_finite(&self, function: &str, name: &str) -> FmiError {
        FmiError::error(format!(
            "{function}: \"{name}\" has no finite value in state {}: {}",
            self.clock.state.name(),
            self.model
                .outputs_unavailable()
                .unwrap_or_else(|| "the model could not compute it".to_string())
        ))
    }

    #[cold]
    fn real_name(&self, vr: u32) -> &'static str {
        self.table
            .variable(VariableKind::Real, vr)
            .map_or("?", |v| v.name)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        self.refresh();
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            self.lookup("fmi2GetInteger", VariableKind::Integer, vr)?;
            *slot = self.model.get_integer(vr).unwrap_or_default();
        }
        Ok(())
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        self.refresh();
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            self.lookup("fmi2GetBoolean", VariableKind::Boolean, vr)?;
            *slot = i32::from(self.model.get_boolean(vr).unwrap_or_default());
        }
        Ok(())
    }

    /// Calls `each` with every requested string (the FFI layer keeps them alive for the host).
    pub fn get_strings(&mut self, vrs: &[u32], mut each: impl FnMut(usize, &str)) -> FmiResult {
        self.refresh();
        for (i, &vr) in vrs.iter().enumerate() {
            self.lookup("fmi2GetString", VariableKind::String, vr)?;
            each(i, self.model.get_string(vr).unwrap_or_default());
        }
        Ok(())
    }

    pub fn keep_returned_strings(&mut self, strings: Vec<std::ffi::CString>) {
        self.returned_strings = strings;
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

    // ----- FMU states ---------------------------------------------------------------------

    /// fmi2GetFMUstate: saves into `existing` if it is a state of this instance, else into a new one.
    pub fn get_fmu_state(&mut self, existing: Option<u64>) -> FmiResult<u64> {
        if let Some(id) = existing
            && let Some((_, snapshot)) = self.snapshots.iter_mut().find(|(sid, _)| *sid == id)
            && self.model.save_into(snapshot.model.as_mut())
        {
            snapshot.clock = self.clock;
            return Ok(id);
        }
        let id = NEXT_SNAPSHOT_ID.fetch_add(1, Ordering::Relaxed);
        self.snapshots.push((
            id,
            Snapshot {
                clock: self.clock,
                model: self.model.save(),
            },
        ));
        Ok(id)
    }

    fn snapshot(&self, function: &str, id: u64) -> FmiResult<&Snapshot> {
        self.snapshots
            .iter()
            .find(|(sid, _)| *sid == id)
            .map(|(_, s)| s)
            .ok_or_else(|| {
                FmiError::error(format!(
                    "{function}: FMU state {id:#x} is not a live state of this instance"
                ))
            })
    }

    /// A deserialized state must hold only values fmi2SetXXX would have accepted: every input
    /// and parameter finite and inside its declared [min, max].
    fn check_restored_values(&self, model: &dyn DynModel) -> Result<(), String> {
        for v in self.info.variables {
            if !matches!(v.causality, Causality::Input | Causality::Parameter) {
                continue;
            }
            let value = match v.kind {
                VariableKind::Real => model.get_real(v.value_reference),
                VariableKind::Integer => model.get_integer(v.value_reference).map(f64::from),
                VariableKind::Boolean | VariableKind::String => continue,
            };
            let Some(value) = value else { continue };
            if !value.is_finite() || value < v.min || value > v.max {
                return Err(format!(
                    "\"{}\" = {value} is outside [{}, {}] {}",
                    v.name, v.min, v.max, v.unit
                ));
            }
        }
        Ok(())
    }

    pub fn set_fmu_state(&mut self, id: u64) -> FmiResult {
        let index = self
            .snapshots
            .iter()
            .position(|(sid, _)| *sid == id)
            .ok_or_else(|| {
                FmiError::error(format!(
                    "fmi2SetFMUstate: FMU state {id:#x} is not a live state of this instance"
                ))
            })?;
        let snapshot = &self.snapshots[index].1;
        let clock = snapshot.clock;
        self.model
            .restore(snapshot.model.as_ref())
            .map_err(|e| FmiError::error(format!("fmi2SetFMUstate: {e}")))?;
        self.clock = clock;
        self.log_event(|| format!("fmi2SetFMUstate: restored t = {}", clock.time));
        Ok(())
    }

    pub fn free_fmu_state(&mut self, id: u64) -> FmiResult {
        let before = self.snapshots.len();
        self.snapshots.retain(|(sid, _)| *sid != id);
        if self.snapshots.len() == before {
            return Err(FmiError::error(format!(
                "fmi2FreeFMUstate: FMU state {id:#x} is not a live state of this instance"
            )));
        }
        Ok(())
    }

    pub fn serialize_fmu_state(&self, function: &str, id: u64) -> FmiResult<Vec<u8>> {
        let snapshot = self.snapshot(function, id)?;
        let mut payload = StateWriter::default();
        snapshot.clock.write(&mut payload);
        self.model
            .write_state(snapshot.model.as_ref(), &mut payload);
        Ok(serialize::frame(self.info.guid, &payload.bytes))
    }

    /// fmi2DeSerializeFMUstate: checks everything before it creates (or overwrites) a state.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8], existing: Option<u64>) -> FmiResult<u64> {
        const F: &str = "fmi2DeSerializeFMUstate";
        let payload = serialize::unframe(self.info.guid, bytes)
            .map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        let mut reader = StateReader::new(payload);
        let clock = Clock::read(&mut reader).map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        let model = self
            .model
            .read_state(&mut reader)
            .map_err(|e| FmiError::error(format!("{F}: {}", e.0)))?;
        reader
            .finish()
            .map_err(|e| FmiError::error(format!("{F}: {}", e.0)))?;
        // Check the values in a scratch copy: deserializing must not change the instance.
        let mut scratch = self.model.clone_box();
        scratch
            .restore(model.as_ref())
            .map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        self.check_restored_values(scratch.as_ref())
            .map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        if let Some(id) = existing
            && let Some((_, snapshot)) = self.snapshots.iter_mut().find(|(sid, _)| *sid == id)
        {
            *snapshot = Snapshot { clock, model };
            return Ok(id);
        }
        let id = NEXT_SNAPSHOT_ID.fetch_add(1, Ordering::Relaxed);
        self.snapshots.push((id, Snapshot { clock, model }));
        Ok(id)
    }
}
