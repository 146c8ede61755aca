//! Out of the Error state, for every model: each is driven into fmi2Error by a cause natural to
//! it (a design whose initialization must fail, [`common::error_design`]), then
//! - fmi2Reset gives a working instance whose run (varied inputs, every Real output bit for bit)
//!   equals a fresh instance's;
//! - fmi2SetFMUstate with a state taken before the error gives the run the instance would have
//!   made had the error never happened, bit for bit.
//!
//! The standard (FMI 2.0, section 4.2.4) allows both calls in the Error state; the library's
//! table (`src/fmi/state_machine.rs`) lists them among the calls of every intact state.

mod common;

use common::*;
use suspension_fmu_host::{Fmu, FmuState, Instance, Status, StatusKind};

/// Steps before the state is taken, and after it.
const BEFORE: usize = 10;
const AFTER: usize = 20;

/// The recipe for `fmu`: every model of the library has one (a model without fails here).
fn design(fmu: &Fmu) -> &'static [(&'static str, f64)] {
    error_design(fmu.model_name())
        .unwrap_or_else(|| panic!("{}: no way into the Error state", fmu.model_name()))
}

/// The instance is in the Error state: neither a setter (allowed up to StepComplete) nor
/// fmi2GetRealStatus (allowed from StepComplete to Terminated) is accepted, fmi2DoStep neither.
fn assert_in_error(fmu: &Fmu, instance: &Instance) {
    let what = |call: &str| format!("{}: {call} in the Error state", fmu.model_name());
    assert_eq!(
        instance.set_real(&[], &[]),
        Status::Error,
        "{}",
        what("fmi2SetReal")
    );
    assert_eq!(
        instance.get_real_status(StatusKind::LastSuccessfulTime).0,
        Status::Error,
        "{}",
        what("fmi2GetRealStatus")
    );
    assert_eq!(
        instance.do_step(start_time(fmu), step_size(fmu), true),
        Status::Error,
        "{}",
        what("fmi2DoStep")
    );
}

/// From Instantiated (set up): initialize and run `steps` steps; the output bits.
fn initialize_and_run(fmu: &Fmu, instance: &Instance, steps: usize) -> Vec<u64> {
    assert_ok(instance.enter_initialization_mode(), "enter");
    assert_ok(instance.exit_initialization_mode(), "exit");
    run(fmu, instance, start_time(fmu), step_size(fmu), 0, steps).0
}

#[test]
fn reset_from_the_error_state_gives_a_fresh_instance() {
    for fmu in open_all() {
        let fresh = instantiated(&fmu, "fresh");
        let reference = initialize_and_run(&fmu, &fresh, BEFORE + AFTER);

        let broken = instantiated(&fmu, "broken");
        into_error(&fmu, &broken, design(&fmu));
        assert_in_error(&fmu, &broken);
        assert_ok(broken.reset(), "fmi2Reset in the Error state");
        // Back to the start values: the failing design would fail the initialization again.
        assert_ok(
            broken.setup_experiment(None, start_time(&fmu), Some(stop_time(&fmu))),
            "fmi2SetupExperiment after fmi2Reset",
        );
        let again = initialize_and_run(&fmu, &broken, BEFORE + AFTER);
        assert!(
            again == reference,
            "{}: the run after fmi2Reset from the Error state differs from a fresh instance's",
            fmu.model_name()
        );
    }
}

#[test]
fn set_fmu_state_from_the_error_state_continues_the_undisturbed_run() {
    for fmu in open_all() {
        let h = step_size(&fmu);
        let instance = initialized(&fmu, "recover");
        let (_, t1) = run(&fmu, &instance, start_time(&fmu), h, 0, BEFORE);
        let mut before = FmuState::null();
        assert_ok(instance.get_fmu_state(&mut before), "fmi2GetFMUstate");
        let (undisturbed, _) = run(&fmu, &instance, t1, h, BEFORE, AFTER);

        // The same instance, started again with the failing design.
        assert_ok(instance.reset(), "fmi2Reset");
        assert_ok(
            instance.setup_experiment(None, start_time(&fmu), Some(stop_time(&fmu))),
            "setup",
        );
        into_error(&fmu, &instance, design(&fmu));
        assert_in_error(&fmu, &instance);
        assert_ok(
            instance.set_fmu_state(before),
            "fmi2SetFMUstate in the Error state",
        );
        let (recovered, _) = run(&fmu, &instance, t1, h, BEFORE, AFTER);
        assert!(
            recovered == undisturbed,
            "{}: the run after fmi2SetFMUstate from the Error state differs from the undisturbed one",
            fmu.model_name()
        );
    }
}
