//! fmi2GetXXX and fmi2SetXXX: the C arrays as slices, the strings kept alive for the host.

use super::{c_str, input_slice, output_slice, with_component};
use crate::fmi::{FmiFunction, FmiResult};
use std::ffi::{CString, c_char, c_int, c_uint, c_void};

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *mut f64,
) -> c_uint {
    with_component(c, FmiFunction::GetReal, |comp| {
        let vrs = input_slice("fmi2GetReal", "vr", vr, nvr)?;
        comp.get_real(vrs, output_slice("fmi2GetReal", "value", value, nvr)?)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *mut c_int,
) -> c_uint {
    with_component(c, FmiFunction::GetInteger, |comp| {
        let vrs = input_slice("fmi2GetInteger", "vr", vr, nvr)?;
        comp.get_integer(vrs, output_slice("fmi2GetInteger", "value", value, nvr)?)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *mut c_int,
) -> c_uint {
    with_component(c, FmiFunction::GetBoolean, |comp| {
        let vrs = input_slice("fmi2GetBoolean", "vr", vr, nvr)?;
        comp.get_boolean(vrs, output_slice("fmi2GetBoolean", "value", value, nvr)?)
    })
}

/// The strings stay valid until the next fmi2GetString call on this instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *mut *const c_char,
) -> c_uint {
    with_component(c, FmiFunction::GetString, |comp| {
        let vrs = input_slice("fmi2GetString", "vr", vr, nvr)?;
        let out = output_slice("fmi2GetString", "value", value, nvr)?;
        let mut strings = Vec::with_capacity(nvr);
        comp.get_strings(vrs, |_, s| {
            strings.push(CString::new(s.replace('\0', "")).unwrap_or_default())
        })?;
        for (slot, s) in out.iter_mut().zip(&strings) {
            *slot = s.as_ptr();
        }
        comp.keep_returned_strings(strings);
        Ok(())
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *const f64,
) -> c_uint {
    with_component(c, FmiFunction::SetReal, |comp| {
        comp.set_real(
            input_slice("fmi2SetReal", "vr", vr, nvr)?,
            input_slice("fmi2SetReal", "value", value, nvr)?,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *const c_int,
) -> c_uint {
    with_component(c, FmiFunction::SetInteger, |comp| {
        comp.set_integer(
            input_slice("fmi2SetInteger", "vr", vr, nvr)?,
            input_slice("fmi2SetInteger", "value", value, nvr)?,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *const c_int,
) -> c_uint {
    with_component(c, FmiFunction::SetBoolean, |comp| {
        comp.set_boolean(
            input_slice("fmi2SetBoolean", "vr", vr, nvr)?,
            input_slice("fmi2SetBoolean", "value", value, nvr)?,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *const *const c_char,
) -> c_uint {
    with_component(c, FmiFunction::SetString, |comp| {
        const F: &str = "fmi2SetString";
        let vrs = input_slice(F, "vr", vr, nvr)?;
        let pointers = input_slice(F, "value", value, nvr)?;
        let values = pointers
            .iter()
            .map(|&p| c_str(F, "a value", p))
            .collect::<FmiResult<Vec<&str>>>()?;
        comp.set_string(vrs, &values)
    })
}
