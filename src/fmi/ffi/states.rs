//! FMU states: their handles are ids of the instance's saved states, never addresses.

use super::{handle_of, input_slice, output_slice, read_state_handle, with_component, write_out};
use crate::fmi::{FmiError, FmiFunction};
use std::ffi::{c_char, c_uint, c_void};

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, FMUstate: *mut *mut c_void) -> c_uint {
    with_component(c, FmiFunction::GetFmuState, |comp| {
        let existing = read_state_handle("fmi2GetFMUstate", FMUstate)?;
        let id = comp.get_fmu_state(existing)?;
        write_out("fmi2GetFMUstate", "FMUstate", FMUstate, handle_of(id))
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, FMUstate: *mut c_void) -> c_uint {
    with_component(c, FmiFunction::SetFmuState, |comp| {
        if FMUstate.is_null() {
            return Err(FmiError::error("fmi2SetFMUstate: FMUstate is NULL"));
        }
        comp.set_fmu_state(FMUstate as u64)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, FMUstate: *mut *mut c_void) -> c_uint {
    with_component(c, FmiFunction::FreeFmuState, |comp| {
        // Freeing a NULL state is a no-op, like free(NULL).
        let Some(id) = read_state_handle("fmi2FreeFMUstate", FMUstate)? else {
            return Ok(());
        };
        comp.free_fmu_state(id)?;
        write_out(
            "fmi2FreeFMUstate",
            "FMUstate",
            FMUstate,
            std::ptr::null_mut(),
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    FMUstate: *mut c_void,
    size: *mut usize,
) -> c_uint {
    with_component(c, FmiFunction::SerializedFmuStateSize, |comp| {
        const F: &str = "fmi2SerializedFMUstateSize";
        let bytes = comp.serialize_fmu_state(F, FMUstate as u64)?;
        write_out(F, "size", size, bytes.len())
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    FMUstate: *mut c_void,
    serializedState: *mut c_char,
    size: usize,
) -> c_uint {
    with_component(c, FmiFunction::SerializeFmuState, |comp| {
        const F: &str = "fmi2SerializeFMUstate";
        let bytes = comp.serialize_fmu_state(F, FMUstate as u64)?;
        if size < bytes.len() {
            return Err(FmiError::error(format!(
                "{F}: buffer of {size} bytes is smaller than the state ({} bytes)",
                bytes.len()
            )));
        }
        let out = output_slice(
            F,
            "serializedState",
            serializedState as *mut u8,
            bytes.len(),
        )?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    serializedState: *const c_char,
    size: usize,
    FMUstate: *mut *mut c_void,
) -> c_uint {
    with_component(c, FmiFunction::DeSerializeFmuState, |comp| {
        const F: &str = "fmi2DeSerializeFMUstate";
        let bytes = input_slice(F, "serializedState", serializedState as *const u8, size)?;
        let existing = read_state_handle(F, FMUstate)?;
        let id = comp.deserialize_fmu_state(bytes, existing)?;
        write_out(F, "FMUstate", FMUstate, handle_of(id))
    })
}
