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

#[cfg(test)]
mod tests {
    use super::StatusKind;
    use crate::abi;
    use crate::fmi::test_model::{self as t, instance, stepping};
    use crate::fmi::{FmiState, Status};

    fn real(c: &mut super::Component, vr: u32) -> f64 {
        let mut out = [f64::NAN];
        c.get_real(&[vr], &mut out).unwrap();
        out[0]
    }

    #[test]
    fn status_kinds_are_the_standards_codes() {
        // fmi2StatusKind of FMI 2.0, 4.2.3: fmi2DoStepStatus = 0 .. fmi2Terminated = 3.
        let kinds = [
            (abi::fmi2DoStepStatus, StatusKind::DoStepStatus),
            (abi::fmi2PendingStatus, StatusKind::PendingStatus),
            (abi::fmi2LastSuccessfulTime, StatusKind::LastSuccessfulTime),
            (abi::fmi2Terminated, StatusKind::Terminated),
        ];
        for (code, kind) in kinds {
            assert_eq!(StatusKind::from_c(code), Some(kind));
        }
        assert_eq!(StatusKind::from_c(4), None);
    }

    #[test]
    fn an_instance_reports_its_model_state_and_time() {
        let c = instance();
        assert_eq!(c.info().guid, "{point-mass}");
        assert_eq!(c.state(), FmiState::Instantiated);
        assert_eq!(c.time(), 0.0);
        assert_eq!(stepping(2.5).time(), 2.5);
        let mut c = instance();
        assert!(
            c.logger_mut()
                .set_debug_logging(true, &["logBogus"])
                .is_err()
        );
        assert!(!c.logger().is_enabled(Status::Ok, "logEvents"));
    }

    #[test]
    fn the_error_state_never_lifts_a_fatal_one() {
        let mut c = stepping(0.0);
        c.enter_error_state();
        assert_eq!(c.state(), FmiState::Error);
        c.clock.state = FmiState::Fatal;
        c.enter_error_state();
        assert_eq!(c.state(), FmiState::Fatal);
    }

    #[test]
    fn setup_experiment_refuses_what_the_standard_cannot_mean() {
        let mut c = instance();
        for start in [f64::NAN, f64::INFINITY] {
            assert!(c.setup_experiment(None, start, None).is_err(), "{start}");
        }
        // A tolerance must be a positive number (0 is none).
        for tol in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
            assert!(c.setup_experiment(Some(tol), 0.0, None).is_err(), "{tol}");
        }
        // stopTime finite and not before startTime; equal is an empty experiment.
        for stop in [0.9, f64::INFINITY, f64::NAN] {
            assert!(c.setup_experiment(None, 1.0, Some(stop)).is_err(), "{stop}");
        }
        assert_eq!(c.time(), 0.0, "a refused call changes nothing");
        assert_eq!(c.setup_experiment(Some(1e-6), 1.0, Some(1.0)), Ok(()));
        assert_eq!(c.time(), 1.0);
        assert_eq!(c.real_status(StatusKind::LastSuccessfulTime), Ok(1.0));
        assert_eq!(c.clock.stop_time, Some(1.0));
    }

    #[test]
    fn initialization_computes_the_outputs_or_fails_into_the_error_state() {
        let mut c = instance();
        c.enter_initialization_mode().unwrap();
        assert_eq!(c.state(), FmiState::InitializationMode);
        c.exit_initialization_mode().unwrap();
        assert_eq!(c.state(), FmiState::StepComplete);
        // y = gain u + k x + n + len(label) = 1 * 0 + 2 * 0.25 + 3 + 1.
        assert_eq!(real(&mut c, t::Y), 4.5);

        let mut c = instance();
        c.enter_initialization_mode().unwrap();
        c.set_real(&[t::K], &[9.5]).unwrap();
        let e = c.exit_initialization_mode().unwrap_err();
        assert_eq!(e.status, Status::Error);
        assert!(e.message.contains("k = 9.5 is stiffer than 9"), "{e:?}");
        assert_eq!(c.state(), FmiState::Error);
    }

    #[test]
    fn terminate_and_reset_follow_the_state_table() {
        let mut c = stepping(3.0);
        c.set_real(&[t::U, t::GAIN], &[2.0, -1.0]).unwrap();
        c.do_step(3.0, 0.5).unwrap();
        c.terminate().unwrap();
        assert_eq!(c.state(), FmiState::Terminated);
        c.reset().unwrap();
        // As right after fmi2Instantiate: state, time, every start value.
        assert_eq!(c.state(), FmiState::Instantiated);
        assert_eq!(c.time(), 0.0);
        assert_eq!(c.clock, super::Clock::AFTER_INSTANTIATION);
        c.enter_initialization_mode().unwrap();
        for (vr, start) in [(t::U, 0.0), (t::GAIN, 1.0), (t::X0, 0.25), (t::K, 2.0)] {
            assert_eq!(real(&mut c, vr), start, "{vr}");
        }
    }

    #[test]
    fn a_step_advances_the_model_and_the_clock() {
        let mut c = stepping(1000.0);
        c.set_real(&[t::U], &[2.0]).unwrap();
        c.do_step(1000.0, 0.5).unwrap();
        assert_eq!(c.time(), 1000.5);
        assert_eq!(c.real_status(StatusKind::LastSuccessfulTime), Ok(1000.5));
        // x = 0.25 + 2 * 0.5; y = 1 * 2 + 2 * 1.25 + 3 + 1.
        assert_eq!(real(&mut c, t::Z), 1.25);
        assert_eq!(real(&mut c, t::Y), 8.5);
        assert_eq!(c.state(), FmiState::StepComplete);
    }

    #[test]
    fn a_step_must_be_positive_and_start_at_the_instances_time() {
        let mut c = stepping(1000.0);
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(c.do_step(1000.0, h).is_err(), "{h}");
        }
        for t in [f64::NAN, 999.0, 1001.0] {
            assert!(c.do_step(t, 1.0).is_err(), "{t}");
        }
        // Within 1e-9 max(1, |t|) = 1e-6 s of the instance's time is the same point.
        c.do_step(1000.0 + 5e-7, 1.0).unwrap();
        assert_eq!(c.time(), 1001.0);
        assert!(c.do_step(1001.0 + 2e-6, 1.0).is_err());
        // At t = 0 the tolerance is 1e-9 exactly, inclusive.
        let mut c = stepping(0.0);
        c.do_step(1e-9, 0.5).unwrap();
        assert_eq!(c.time(), 0.5);
    }

    #[test]
    fn the_last_step_lands_on_stop_time() {
        let mut c = instance();
        c.setup_experiment(None, 0.0, Some(0.5)).unwrap();
        c.enter_initialization_mode().unwrap();
        c.exit_initialization_mode().unwrap();
        // Past stopTime by more than the tolerance (1e-9 s here): refused.
        assert!(c.do_step(0.0, 0.5 + 2e-9).is_err());
        // By exactly the tolerance: taken, and the time is stopTime itself.
        c.do_step(0.0, 0.5 + 1e-9).unwrap();
        assert_eq!(c.time(), 0.5);
    }

    #[test]
    fn the_model_refuses_steps_it_cannot_take_by_their_length() {
        // The model sees the step's length (150 s), not its end (1150 s).
        let mut c = stepping(1000.0);
        let e = c.do_step(1000.0, 150.0).unwrap_err();
        assert!(e.message.contains("a step of 150 s"), "{e:?}");
        assert_eq!((c.time(), c.state()), (1000.0, FmiState::StepComplete));
    }

    #[test]
    fn a_discarded_step_keeps_the_time_reached_and_a_failed_one_is_an_error() {
        let mut c = stepping(10.0);
        c.set_real(&[t::U], &[60.0]).unwrap();
        let e = c.do_step(10.0, 1.0).unwrap_err();
        assert_eq!(e.status, Status::Discard);
        assert_eq!(c.state(), FmiState::StepFailed);
        assert_eq!(c.time(), 10.5);
        assert_eq!(c.real_status(StatusKind::LastSuccessfulTime), Ok(10.5));
        // Half the step: x = 0.25 + 60 * 0.5.
        assert_eq!(real(&mut c, t::Z), 30.25);

        let mut c = stepping(10.0);
        c.set_real(&[t::U], &[-60.0]).unwrap();
        let e = c.do_step(10.0, 1.0).unwrap_err();
        assert_eq!(e.status, Status::Error);
        assert_eq!(c.state(), FmiState::Error);
        assert_eq!(c.time(), 10.0);
    }

    #[test]
    fn only_the_standards_status_kinds_of_each_type_are_answered() {
        let c = stepping(4.0);
        assert_eq!(c.real_status(StatusKind::LastSuccessfulTime), Ok(4.0));
        assert_eq!(c.boolean_status(StatusKind::Terminated), Ok(false));
        for kind in [
            StatusKind::DoStepStatus,
            StatusKind::PendingStatus,
            StatusKind::Terminated,
        ] {
            assert_eq!(c.real_status(kind).unwrap_err().status, Status::Discard);
        }
        for kind in [
            StatusKind::DoStepStatus,
            StatusKind::PendingStatus,
            StatusKind::LastSuccessfulTime,
        ] {
            assert_eq!(c.boolean_status(kind).unwrap_err().status, Status::Discard);
        }
    }

    #[test]
    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    fn life_cycle_events_are_logged_under_log_events() {
        use crate::fmi::logger::{Logger, tests::capturing};
        use crate::fmi::model::InstantiationContext;
        let (callback, environment, log) = capturing();
        let logger = Logger::new(
            Some(callback),
            environment,
            "m",
            true,
            t::INFO.log_categories,
        );
        let context = InstantiationContext { resource_dir: None };
        let mut c = super::Component::new::<t::PointMass>(logger, &context).unwrap();
        c.setup_experiment(None, 1.0, Some(2.0)).unwrap();
        let got = log.messages();
        assert_eq!(got.len(), 1, "{got:?}");
        let (status, _, category, message) = &got[0];
        assert_eq!(
            (*status, category.as_str()),
            (abi::fmi2OK as i32, "logEvents")
        );
        assert_eq!(message, "fmi2SetupExperiment: start 1, stop Some(2.0)");
    }
}
