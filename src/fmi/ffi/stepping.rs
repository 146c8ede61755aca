//! fmi2DoStep, the status queries, and the derivative functions.

use super::{input_slice, output_slice, with_component, write_out};
use crate::fmi::component::StatusKind;
use crate::fmi::{FmiError, FmiFunction, FmiResult};
use std::ffi::{c_char, c_int, c_uint, c_void};

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    vUnknown_ref: *const c_uint,
    nUnknown: usize,
    vKnown_ref: *const c_uint,
    nKnown: usize,
    dvKnown: *const f64,
    dvUnknown: *mut f64,
) -> c_uint {
    with_component(c, FmiFunction::GetDirectionalDerivative, |comp| {
        const F: &str = "fmi2GetDirectionalDerivative";
        let unknowns = input_slice(F, "vUnknown_ref", vUnknown_ref, nUnknown)?;
        let knowns = input_slice(F, "vKnown_ref", vKnown_ref, nKnown)?;
        let dv_known = input_slice(F, "dvKnown", dvKnown, nKnown)?;
        let dv_unknown = output_slice(F, "dvUnknown", dvUnknown, nUnknown)?;
        comp.directional_derivative(unknowns, knowns, dv_known, dv_unknown)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    order: *const c_int,
    value: *const f64,
) -> c_uint {
    let _ = (vr, nvr, order, value);
    with_component(c, FmiFunction::SetRealInputDerivatives, |_| {
        Err(FmiError::error(
            "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs = false)",
        ))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    order: *const c_int,
    value: *mut f64,
) -> c_uint {
    let _ = (vr, nvr, order, value);
    with_component(c, FmiFunction::GetRealOutputDerivatives, |_| {
        Err(FmiError::error(
            "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder = 0)",
        ))
    })
}

// ----- stepping -----------------------------------------------------------------------------

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    currentCommunicationPoint: f64,
    communicationStepSize: f64,
    noSetFMUStatePriorToCurrentPoint: c_int,
) -> c_uint {
    let _ = noSetFMUStatePriorToCurrentPoint;
    with_component(c, FmiFunction::DoStep, |comp| {
        comp.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_uint {
    // Steps are synchronous, so the state table never allows this (there is no StepInProgress).
    with_component(c, FmiFunction::CancelStep, |_| Ok(()))
}

fn status_kind(function: &str, kind: c_uint) -> FmiResult<StatusKind> {
    StatusKind::from_c(kind)
        .ok_or_else(|| FmiError::error(format!("{function}: unknown fmi2StatusKind {kind}")))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, s: c_uint, value: *mut c_uint) -> c_uint {
    let _ = value;
    with_component(c, FmiFunction::GetStatus, |_| {
        let kind = status_kind("fmi2GetStatus", s)?;
        Err(FmiError::discard(format!(
            "fmi2GetStatus: {kind:?} is not available: steps are never asynchronous"
        )))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, s: c_uint, value: *mut f64) -> c_uint {
    with_component(c, FmiFunction::GetRealStatus, |comp| {
        let v = comp.real_status(status_kind("fmi2GetRealStatus", s)?)?;
        write_out("fmi2GetRealStatus", "value", value, v)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: *mut c_void,
    s: c_uint,
    value: *mut c_int,
) -> c_uint {
    let _ = value;
    with_component(c, FmiFunction::GetIntegerStatus, |_| {
        let kind = status_kind("fmi2GetIntegerStatus", s)?;
        Err(FmiError::discard(format!(
            "fmi2GetIntegerStatus: {kind:?} is not an Integer status"
        )))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: *mut c_void,
    s: c_uint,
    value: *mut c_int,
) -> c_uint {
    with_component(c, FmiFunction::GetBooleanStatus, |comp| {
        let v = comp.boolean_status(status_kind("fmi2GetBooleanStatus", s)?)?;
        write_out("fmi2GetBooleanStatus", "value", value, c_int::from(v))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: *mut c_void,
    s: c_uint,
    value: *mut *const c_char,
) -> c_uint {
    let _ = value;
    with_component(c, FmiFunction::GetStringStatus, |_| {
        let kind = status_kind("fmi2GetStringStatus", s)?;
        Err(FmiError::discard(format!(
            "fmi2GetStringStatus: {kind:?} is not available: steps are never asynchronous"
        )))
    })
}
