//! The life-cycle entry points: fmi2SetDebugLogging, fmi2SetupExperiment, entering and
//! leaving Initialization Mode, fmi2Terminate and fmi2Reset.

use super::{c_str, input_slice, with_component};
use crate::fmi::{Component, FmiError, FmiFunction, FmiResult};
use std::ffi::{c_char, c_int, c_uint, c_void};

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    loggingOn: c_int,
    nCategories: usize,
    categories: *const *const c_char,
) -> c_uint {
    with_component(c, FmiFunction::SetDebugLogging, |comp| {
        const F: &str = "fmi2SetDebugLogging";
        let pointers = input_slice(F, "categories", categories, nCategories)?;
        let names = pointers
            .iter()
            .map(|&p| c_str(F, "a category", p))
            .collect::<FmiResult<Vec<&str>>>()?;
        comp.logger_mut()
            .set_debug_logging(loggingOn != 0, &names)
            .map_err(|m| FmiError::error(format!("{F}: {m}")))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    toleranceDefined: c_int,
    tolerance: f64,
    startTime: f64,
    stopTimeDefined: c_int,
    stopTime: f64,
) -> c_uint {
    with_component(c, FmiFunction::SetupExperiment, |comp| {
        comp.setup_experiment(
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_uint {
    with_component(
        c,
        FmiFunction::EnterInitializationMode,
        Component::enter_initialization_mode,
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_uint {
    with_component(
        c,
        FmiFunction::ExitInitializationMode,
        Component::exit_initialization_mode,
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> c_uint {
    with_component(c, FmiFunction::Terminate, Component::terminate)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> c_uint {
    with_component(c, FmiFunction::Reset, Component::reset)
}
