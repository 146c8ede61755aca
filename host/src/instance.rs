//! One FMU instance: every instance function of FMI 2.0 CS as a method. Any call order is
//! accepted (conformance tests make illegal calls on purpose); each returns the FMU's status.
//!
//! `unsafe` is allowed in this module: each method calls the FMU through its C function
//! pointer, and an instance may move between threads (FMI 2.0 allows it).

use super::api::c_text;
use super::callbacks::{Callbacks, Log, LogRecord};
use super::fmu::Loaded;
use super::{HostError, Status};
use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use std::sync::Arc;
use suspension_fmu::abi;

/// `fmi2StatusKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
    /// Any other value, for negative tests.
    Raw(c_uint),
}

impl StatusKind {
    fn raw(self) -> c_uint {
        match self {
            StatusKind::DoStepStatus => abi::fmi2DoStepStatus,
            StatusKind::PendingStatus => abi::fmi2PendingStatus,
            StatusKind::LastSuccessfulTime => abi::fmi2LastSuccessfulTime,
            StatusKind::Terminated => abi::fmi2Terminated,
            StatusKind::Raw(raw) => raw,
        }
    }
}

/// An `fmi2FMUstate` handle. It belongs to the instance that made it; the FMU frees it with
/// the instance (or on [`Instance::free_fmu_state`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FmuState(abi::fmi2FMUstate);

impl Default for FmuState {
    fn default() -> Self {
        Self::null()
    }
}

// SAFETY: a handle is an opaque token; only the FMU interprets it.
unsafe impl Send for FmuState {}

impl FmuState {
    /// NULL: fmi2GetFMUstate and fmi2DeSerializeFMUstate create a new state for it.
    pub fn null() -> Self {
        Self(std::ptr::null_mut())
    }

    /// Any pointer value, for negative tests (foreign or stale handles).
    pub fn from_raw(ptr: *mut c_void) -> Self {
        Self(ptr)
    }

    pub fn as_raw(self) -> *mut c_void {
        self.0
    }

    pub fn is_null(self) -> bool {
        self.0.is_null()
    }
}

/// A live FMU instance; dropping it calls fmi2FreeInstance.
pub struct Instance {
    component: *mut c_void,
    shared: Arc<Loaded>,
    /// Declared after `shared`; kept until after fmi2FreeInstance (see Drop).
    callbacks: Callbacks,
    name: String,
}

// SAFETY: FMI 2.0 allows an instance to be used from any thread as long as calls do not overlap;
// `Instance` is not Sync, so they cannot overlap through safe code.
unsafe impl Send for Instance {}

fn c_strings(values: &[&str]) -> Vec<CString> {
    values
        .iter()
        .map(|v| CString::new(v.replace('\0', "")).unwrap_or_default())
        .collect()
}

fn array_ptr<T>(values: &[T]) -> *const T {
    if values.is_empty() {
        std::ptr::null()
    } else {
        values.as_ptr()
    }
}

impl Instance {
    pub(crate) fn new(
        component: *mut c_void,
        shared: Arc<Loaded>,
        callbacks: Callbacks,
        name: String,
    ) -> Self {
        Self {
            component,
            shared,
            callbacks,
            name,
        }
    }

    /// The `fmi2Component` pointer.
    pub fn raw(&self) -> *mut c_void {
        self.component
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Every message the FMU logged for this instance so far (including during instantiation).
    pub fn log(&self) -> Vec<LogRecord> {
        self.callbacks.log().records()
    }

    pub fn log_handle(&self) -> &Log {
        self.callbacks.log()
    }

    pub fn clear_log(&self) {
        self.callbacks.log().clear();
    }

    /// `Ok` for fmi2OK/fmi2Warning, else an error with the status and the log.
    pub fn check(&self, function: &'static str, status: Status) -> Result<(), HostError> {
        if status.is_ok() {
            Ok(())
        } else {
            Err(HostError::Call {
                function,
                status,
                time: None,
                log: self.callbacks.log().messages(),
            })
        }
    }

    fn api(&self) -> &super::api::Api {
        &self.shared.api
    }

    // ----- life cycle -------------------------------------------------------------------

    pub fn set_debug_logging(&self, logging_on: bool, categories: &[&str]) -> Status {
        let owned = c_strings(categories);
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the component is live; `pointers` holds categories.len() valid C strings.
        Status::from_raw(unsafe {
            (self.api().set_debug_logging)(
                self.component,
                c_int::from(logging_on),
                pointers.len(),
                array_ptr(&pointers),
            )
        })
    }

    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY: the component is live; the arguments are plain values.
        Status::from_raw(unsafe {
            (self.api().setup_experiment)(
                self.component,
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&self) -> Status {
        // SAFETY: the component is live.
        Status::from_raw(unsafe { (self.api().enter_initialization_mode)(self.component) })
    }

    pub fn exit_initialization_mode(&self) -> Status {
        // SAFETY: the component is live.
        Status::from_raw(unsafe { (self.api().exit_initialization_mode)(self.component) })
    }

    pub fn terminate(&self) -> Status {
        // SAFETY: the component is live.
        Status::from_raw(unsafe { (self.api().terminate)(self.component) })
    }

    pub fn reset(&self) -> Status {
        // SAFETY: the component is live.
        Status::from_raw(unsafe { (self.api().reset)(self.component) })
    }

    // ----- values -----------------------------------------------------------------------

    /// fmi2GetReal; values the FMU did not write stay NaN.
    pub fn get_real(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        (self.get_real_into(vrs, &mut values), values)
    }

    /// fmi2GetReal into the caller's buffer (no allocation). Panics if the slices differ in
    /// length (a bug of the caller, not the FMU).
    pub fn get_real_into(&self, vrs: &[u32], values: &mut [f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "get_real: one value per reference");
        // SAFETY: the component is live; both arrays have vrs.len() elements.
        Status::from_raw(unsafe {
            (self.api().get_real)(
                self.component,
                array_ptr(vrs),
                vrs.len(),
                values.as_mut_ptr(),
            )
        })
    }

    pub fn get_integer(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut values = vec![0; vrs.len()];
        // SAFETY: the component is live; both arrays have vrs.len() elements.
        let status = unsafe {
            (self.api().get_integer)(
                self.component,
                array_ptr(vrs),
                vrs.len(),
                values.as_mut_ptr(),
            )
        };
        (Status::from_raw(status), values)
    }

    pub fn get_boolean(&self, vrs: &[u32]) -> (Status, Vec<bool>) {
        let mut values: Vec<c_int> = vec![0; vrs.len()];
        // SAFETY: the component is live; both arrays have vrs.len() elements.
        let status = unsafe {
            (self.api().get_boolean)(
                self.component,
                array_ptr(vrs),
                vrs.len(),
                values.as_mut_ptr(),
            )
        };
        (
            Status::from_raw(status),
            values.into_iter().map(|v| v != 0).collect(),
        )
    }

    /// fmi2GetString, the strings copied at once (NULL gives "").
    pub fn get_string(&self, vrs: &[u32]) -> (Status, Vec<String>) {
        let mut values: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: the component is live; both arrays have vrs.len() elements.
        let status = unsafe {
            (self.api().get_string)(
                self.component,
                array_ptr(vrs),
                vrs.len(),
                values.as_mut_ptr(),
            )
        };
        (
            Status::from_raw(status),
            values.into_iter().map(c_text).collect(),
        )
    }

    /// fmi2SetReal. Panics if the slices differ in length (a bug of the caller, not the FMU).
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "set_real: one value per reference");
        // SAFETY: the component is live; both arrays have vrs.len() elements.
        Status::from_raw(unsafe {
            (self.api().set_real)(self.component, array_ptr(vrs), vrs.len(), array_ptr(values))
        })
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "set_integer: one value per reference"
        );
        // SAFETY: the component is live; both arrays have vrs.len() elements.
        Status::from_raw(unsafe {
            (self.api().set_integer)(self.component, array_ptr(vrs), vrs.len(), array_ptr(values))
        })
    }

    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "set_boolean: one value per reference"
        );
        let ints: Vec<c_int> = values.iter().map(|&b| c_int::from(b)).collect();
        // SAFETY: the component is live; both arrays have vrs.len() elements.
        Status::from_raw(unsafe {
            (self.api().set_boolean)(self.component, array_ptr(vrs), vrs.len(), array_ptr(&ints))
        })
    }

    pub fn set_string(&self, vrs: &[u32], values: &[&str]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "set_string: one value per reference"
        );
        let owned = c_strings(values);
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the component is live; both arrays have vrs.len() elements, the strings live across the call.
        Status::from_raw(unsafe {
            (self.api().set_string)(
                self.component,
                array_ptr(vrs),
                vrs.len(),
                array_ptr(&pointers),
            )
        })
    }

    // ----- FMU states -------------------------------------------------------------------

    /// fmi2GetFMUstate: a NULL `state` gets a new state, an existing one is overwritten.
    pub fn get_fmu_state(&self, state: &mut FmuState) -> Status {
        // SAFETY: the component is live; `state.0` is a writable fmi2FMUstate variable.
        Status::from_raw(unsafe { (self.api().get_fmu_state)(self.component, &mut state.0) })
    }

    pub fn set_fmu_state(&self, state: FmuState) -> Status {
        // SAFETY: the component is live; the FMU checks the handle.
        Status::from_raw(unsafe { (self.api().set_fmu_state)(self.component, state.0) })
    }

    /// fmi2FreeFMUstate; the FMU sets `state` to NULL.
    pub fn free_fmu_state(&self, state: &mut FmuState) -> Status {
        // SAFETY: the component is live; `state.0` is a writable fmi2FMUstate variable.
        Status::from_raw(unsafe { (self.api().free_fmu_state)(self.component, &mut state.0) })
    }

    pub fn serialized_fmu_state_size(&self, state: FmuState) -> (Status, usize) {
        let mut size = 0usize;
        // SAFETY: the component is live; `size` is writable.
        let status =
            unsafe { (self.api().serialized_fmu_state_size)(self.component, state.0, &mut size) };
        (Status::from_raw(status), size)
    }

    /// fmi2SerializedFMUstateSize then fmi2SerializeFMUstate; the bytes are empty on failure.
    pub fn serialize_fmu_state(&self, state: FmuState) -> (Status, Vec<u8>) {
        let (status, size) = self.serialized_fmu_state_size(state);
        if !status.is_ok() {
            return (status, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: the component is live; `bytes` has `size` writable bytes.
        let status = unsafe {
            (self.api().serialize_fmu_state)(
                self.component,
                state.0,
                bytes.as_mut_ptr() as *mut c_char,
                size,
            )
        };
        (Status::from_raw(status), bytes)
    }

    /// fmi2DeSerializeFMUstate into `state` (NULL: a new state).
    pub fn deserialize_fmu_state(&self, bytes: &[u8], state: &mut FmuState) -> Status {
        // SAFETY: the component is live; `bytes` has bytes.len() readable bytes, `state.0` is writable.
        Status::from_raw(unsafe {
            (self.api().deserialize_fmu_state)(
                self.component,
                array_ptr(bytes) as *const c_char,
                bytes.len(),
                &mut state.0,
            )
        })
    }

    // ----- derivatives ------------------------------------------------------------------

    /// fmi2GetDirectionalDerivative: J * dv_known for the unknowns (outputs) w.r.t. the knowns.
    pub fn get_directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
    ) -> (Status, Vec<f64>) {
        assert_eq!(knowns.len(), dv_known.len(), "one seed per known");
        let mut out = vec![f64::NAN; unknowns.len()];
        // SAFETY: the component is live; every array has the length passed with it.
        let status = unsafe {
            (self.api().get_directional_derivative)(
                self.component,
                array_ptr(unknowns),
                unknowns.len(),
                array_ptr(knowns),
                knowns.len(),
                array_ptr(dv_known),
                out.as_mut_ptr(),
            )
        };
        (Status::from_raw(status), out)
    }

    pub fn set_real_input_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        assert!(orders.len() == vrs.len() && values.len() == vrs.len());
        // SAFETY: the component is live; all arrays have vrs.len() elements.
        Status::from_raw(unsafe {
            (self.api().set_real_input_derivatives)(
                self.component,
                array_ptr(vrs),
                vrs.len(),
                array_ptr(orders),
                array_ptr(values),
            )
        })
    }

    pub fn get_real_output_derivatives(&self, vrs: &[u32], orders: &[i32]) -> (Status, Vec<f64>) {
        assert_eq!(orders.len(), vrs.len());
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: the component is live; all arrays have vrs.len() elements.
        let status = unsafe {
            (self.api().get_real_output_derivatives)(
                self.component,
                array_ptr(vrs),
                vrs.len(),
                array_ptr(orders),
                out.as_mut_ptr(),
            )
        };
        (Status::from_raw(status), out)
    }

    // ----- stepping ---------------------------------------------------------------------

    pub fn do_step(&self, current_time: f64, step: f64, no_set_prior_state: bool) -> Status {
        // SAFETY: the component is live; the arguments are plain values.
        Status::from_raw(unsafe {
            (self.api().do_step)(
                self.component,
                current_time,
                step,
                c_int::from(no_set_prior_state),
            )
        })
    }

    pub fn cancel_step(&self) -> Status {
        // SAFETY: the component is live.
        Status::from_raw(unsafe { (self.api().cancel_step)(self.component) })
    }

    pub fn get_status(&self, kind: StatusKind) -> (Status, Status) {
        let mut value: c_uint = 0;
        // SAFETY: the component is live; `value` is writable.
        let status = unsafe { (self.api().get_status)(self.component, kind.raw(), &mut value) };
        (Status::from_raw(status), Status::from_raw(value))
    }

    pub fn get_real_status(&self, kind: StatusKind) -> (Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: the component is live; `value` is writable.
        let status =
            unsafe { (self.api().get_real_status)(self.component, kind.raw(), &mut value) };
        (Status::from_raw(status), value)
    }

    pub fn get_integer_status(&self, kind: StatusKind) -> (Status, i32) {
        let mut value: c_int = 0;
        // SAFETY: the component is live; `value` is writable.
        let status =
            unsafe { (self.api().get_integer_status)(self.component, kind.raw(), &mut value) };
        (Status::from_raw(status), value)
    }

    pub fn get_boolean_status(&self, kind: StatusKind) -> (Status, bool) {
        let mut value: c_int = 0;
        // SAFETY: the component is live; `value` is writable.
        let status =
            unsafe { (self.api().get_boolean_status)(self.component, kind.raw(), &mut value) };
        (Status::from_raw(status), value != 0)
    }

    pub fn get_string_status(&self, kind: StatusKind) -> (Status, String) {
        let mut value: *const c_char = std::ptr::null();
        // SAFETY: the component is live; `value` is writable.
        let status =
            unsafe { (self.api().get_string_status)(self.component, kind.raw(), &mut value) };
        (Status::from_raw(status), c_text(value))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the component came from fmi2Instantiate of this library and is freed exactly once; the callbacks are still alive.
        unsafe { (self.shared.api.free_instance)(self.component) };
    }
}
