//! The `extern "C"` entry points of the FMI 2.0 Co-Simulation API, except `fmi2Instantiate`,
//! which needs the model registry: [`crate::exports`] defines it and forwards to
//! [`instantiate`] with the registry, so this generic layer never names the models.
//!
//! Signatures use the plain C types behind the standard's typedefs (`fmi2Real` = double,
//! `fmi2Integer`/`fmi2Boolean` = int, `fmi2ValueReference` = unsigned int, enums =
//! unsigned int as GCC lays them out), so the generated header can be compiled together with
//! the official `fmi2Functions.h` and any mismatch is a compile error; `crate::exports` checks
//! each function against its type in [`crate::abi`].
//!
//! Every entry point: checks the instance pointer against the set of live instances (a stale
//! or foreign pointer is never dereferenced), checks the call against the state table, checks
//! array pointers and lengths, catches panics, and logs every failure through the host's logger.
//!
//! The functions are `unsafe` for Rust callers: their safety contract is the FMI standard's
//! (pointers valid for the lengths given, strings NUL-terminated). Within that contract, and
//! for NULL, stale instance pointers or illegal call orders, they never misbehave.
//!
//! `unsafe` is allowed in this module (and only here, in [`super::logger`] and in
//! `crate::exports`): turning the host's raw pointers into slices, strings and the instance
//! behind `fmi2Component` is what a C entry point is.
//!
//! This file holds the gate every entry point goes through ([`with_component`]), the argument
//! conversions, fmi2Instantiate's core and fmi2FreeInstance; the other entry points are in
//! `life_cycle`, `values`, `states` and `stepping`, re-exported here under their C names.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::component::Component;
use super::logger::Logger;
use super::model::InstantiationContext;
use super::{FmiError, FmiFunction, FmiResult, Status};
use crate::abi::{self, fmi2CallbackFunctions};
use std::collections::HashSet;
use std::ffi::{CStr, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, MutexGuard};

mod life_cycle;
mod states;
mod stepping;
#[cfg(test)]
mod tests;
mod values;

pub use life_cycle::*;
pub use states::*;
pub use stepping::*;
pub use values::*;

/// A model this library can instantiate, found by its GUID.
pub struct ModelEntry {
    pub info: &'static super::ModelInfo,
    pub instantiate: fn(Logger, &InstantiationContext) -> FmiResult<Component>,
}

const OK: c_uint = abi::fmi2OK;
const ERROR: c_uint = abi::fmi2Error;

/// The addresses of the instances that fmi2Instantiate created and fmi2FreeInstance has not freed.
static LIVE_INSTANCES: Mutex<Option<HashSet<usize>>> = Mutex::new(None);

fn live_instances() -> MutexGuard<'static, Option<HashSet<usize>>> {
    // A panic while the lock was held cannot leave the set half-updated; keep using it.
    LIVE_INSTANCES
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn is_live(c: *mut c_void) -> bool {
    live_instances()
        .as_ref()
        .is_some_and(|set| set.contains(&(c as usize)))
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// Runs `body` on the live instance `c` if `function` is allowed in its state.
fn with_component(
    c: *mut c_void,
    function: FmiFunction,
    body: impl FnOnce(&mut Component) -> FmiResult,
) -> c_uint {
    if c.is_null() || !is_live(c) {
        // No instance, so no logger to report to: the status is all a host gets.
        return ERROR;
    }
    // SAFETY: `c` is in the live set: fmi2Instantiate created it with Box::into_raw and fmi2FreeInstance has not freed it.
    let component = unsafe { &mut *(c as *mut Component) };
    if !function.allowed_in(component.state()) {
        let message = format!(
            "{}: illegal call in state {}",
            function.c_name(),
            component.state().name()
        );
        component.logger().status(Status::Error, &message);
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| body(component))) {
        Ok(Ok(())) => OK,
        Ok(Err(FmiError { status, message })) => {
            component.logger().status(status, &message);
            status as c_uint
        }
        Err(payload) => {
            let message = format!(
                "{}: internal error (panic: {})",
                function.c_name(),
                panic_message(payload.as_ref())
            );
            component.enter_error_state();
            component.logger().status(Status::Error, &message);
            ERROR
        }
    }
}

/// The slice behind a C array argument: empty for n = 0, an error for NULL or an impossible length.
fn input_slice<'a, T>(function: &str, name: &str, ptr: *const T, n: usize) -> FmiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(FmiError::error(format!(
            "{function}: {name} is NULL but its length is {n}"
        )));
    }
    if n.checked_mul(size_of::<T>())
        .is_none_or(|bytes| bytes > isize::MAX as usize)
    {
        return Err(FmiError::error(format!(
            "{function}: length {n} of {name} is impossible"
        )));
    }
    // SAFETY: non-NULL, length checked to fit the address space; the host promises n valid elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

fn output_slice<'a, T>(
    function: &str,
    name: &str,
    ptr: *mut T,
    n: usize,
) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(FmiError::error(format!(
            "{function}: {name} is NULL but its length is {n}"
        )));
    }
    if n.checked_mul(size_of::<T>())
        .is_none_or(|bytes| bytes > isize::MAX as usize)
    {
        return Err(FmiError::error(format!(
            "{function}: length {n} of {name} is impossible"
        )));
    }
    // SAFETY: non-NULL, length checked to fit the address space; the host promises n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A C string argument as UTF-8.
fn c_str<'a>(function: &str, name: &str, ptr: *const c_char) -> FmiResult<&'a str> {
    if ptr.is_null() {
        return Err(FmiError::error(format!("{function}: {name} is NULL")));
    }
    // SAFETY: non-NULL; the host passes a NUL-terminated string that outlives this call.
    unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|_| FmiError::error(format!("{function}: {name} is not valid UTF-8")))
}

/// Writes through an out-pointer argument.
fn write_out<T>(function: &str, name: &str, ptr: *mut T, value: T) -> FmiResult {
    if ptr.is_null() {
        return Err(FmiError::error(format!("{function}: {name} is NULL")));
    }
    // SAFETY: non-NULL; the host passes a pointer to writable storage of this type.
    unsafe { ptr.write(value) };
    Ok(())
}

/// Reads an `fmi2FMUstate*` argument: the handle it holds, or `None` for NULL.
fn read_state_handle(function: &str, ptr: *mut *mut c_void) -> FmiResult<Option<u64>> {
    if ptr.is_null() {
        return Err(FmiError::error(format!("{function}: FMUstate is NULL")));
    }
    // SAFETY: non-NULL; the host passes a pointer to an fmi2FMUstate variable.
    let handle = unsafe { ptr.read() };
    Ok((!handle.is_null()).then_some(handle as u64))
}

fn handle_of(id: u64) -> *mut c_void {
    id as usize as *mut c_void
}

// ----- functions without an instance ------------------------------------------------------

/// Returns "default".
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// Returns "2.0".
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate over `registry`: creates an instance of the model whose GUID is `fmuGUID`;
/// NULL (with a logged reason, when there is a logger) on failure.
#[allow(clippy::too_many_arguments)] // fmi2Instantiate's seven, and the registry
pub unsafe fn instantiate(
    registry: &[ModelEntry],
    instanceName: *const c_char,
    fmuType: c_uint,
    fmuGUID: *const c_char,
    fmuResourceLocation: *const c_char,
    functions: *const fmi2CallbackFunctions,
    visible: c_int,
    loggingOn: c_int,
) -> *mut c_void {
    let _ = visible;
    catch_unwind(|| {
        instantiate_checked(
            registry,
            instanceName,
            fmuType,
            fmuGUID,
            fmuResourceLocation,
            functions,
            loggingOn != 0,
        )
    })
    .unwrap_or(std::ptr::null_mut())
}

fn instantiate_checked(
    registry: &[ModelEntry],
    instance_name: *const c_char,
    fmu_type: c_uint,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const fmi2CallbackFunctions,
    logging_on: bool,
) -> *mut c_void {
    const F: &str = "fmi2Instantiate";
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL; the host passes its callback struct, valid for the instance's lifetime.
    let functions = unsafe { &*functions };
    let name = c_str(F, "instanceName", instance_name).unwrap_or("");
    let mut categories: &'static [&'static str] = &[];
    let guid_text = c_str(F, "fmuGUID", guid).unwrap_or("");
    let entry = registry.iter().find(|e| e.info.guid == guid_text);
    if let Some(entry) = entry {
        categories = entry.info.log_categories;
    }
    let logger = Logger::new(
        functions.logger,
        functions.componentEnvironment,
        name,
        logging_on,
        categories,
    );
    let fail = |message: String| {
        logger.status(Status::Error, &format!("{F}: {message}"));
        std::ptr::null_mut()
    };
    if functions.logger.is_none() {
        return std::ptr::null_mut();
    }
    // allocateMemory and freeMemory may be NULL: this library never calls them, and every
    // model declares canNotUseMemoryManagementFunctions="true" (build.rs checks it), for which
    // the standard lets a host pass NULL (FMI 2.0, 2.1.5).
    if name.is_empty() {
        return fail("instanceName must be a non-empty string".to_string());
    }
    if fmu_type != abi::fmi2CoSimulation {
        return fail(format!(
            "fmuType {fmu_type} requested; this FMU supports only fmi2CoSimulation (1)"
        ));
    }
    let Some(entry) = entry else {
        let known: Vec<String> = registry
            .iter()
            .map(|e| format!("{} {}", e.info.model_name, e.info.guid))
            .collect();
        return fail(format!(
            "unknown GUID \"{guid_text}\"; this library provides: {}",
            known.join(", ")
        ));
    };
    let resource_dir = match c_str(F, "fmuResourceLocation", resource_location) {
        Ok(uri) => match super::uri::file_uri_to_path(uri) {
            Ok(path) => Some(path),
            Err(reason) => {
                logger.status(
                    Status::Warning,
                    &format!("{F}: fmuResourceLocation ignored: {reason}"),
                );
                None
            }
        },
        Err(_) => None,
    };
    let context = InstantiationContext {
        resource_dir: resource_dir.as_deref(),
    };
    let logger_for_component = Logger::new(
        functions.logger,
        functions.componentEnvironment,
        name,
        logging_on,
        categories,
    );
    match (entry.instantiate)(logger_for_component, &context) {
        Ok(component) => {
            let ptr = Box::into_raw(Box::new(component)) as *mut c_void;
            live_instances()
                .get_or_insert_with(HashSet::new)
                .insert(ptr as usize);
            ptr
        }
        Err(e) => fail(e.message),
    }
}

/// Frees the instance. Safe to call with NULL, twice, or after any error.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    let removed = {
        let mut live = live_instances();
        let removed = live.as_mut().is_some_and(|set| set.remove(&(c as usize)));
        // With the last instance gone the set's table goes too: the library then holds no heap
        // memory, and a host that unloads it after freeing every instance loses nothing (the
        // table of a static is otherwise unreachable once dlclose unmaps the library).
        if live.as_ref().is_some_and(HashSet::is_empty) {
            *live = None;
        }
        removed
    };
    if removed {
        // SAFETY: `c` was live (created by Box::into_raw in fmi2Instantiate) and is now removed, so it is dropped exactly once.
        let component = unsafe { Box::from_raw(c as *mut Component) };
        // A panicking destructor must not unwind into the host.
        let _ = catch_unwind(AssertUnwindSafe(move || drop(component)));
    }
}
