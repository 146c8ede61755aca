//! The C ABI of FMI 2.0 Co-Simulation, defined once: the exporter ([`crate::fmi::ffi`],
//! [`crate::exports`]) and the Rust host (the `suspension-fmu-host` crate) both use these
//! types, and `crate::exports` checks at compile time that every exported function has
//! exactly the type given here, so the two sides can never disagree.
//!
//! Plain C types stand for the standard's typedefs of `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h`: `fmi2Real` = double, `fmi2Integer`/`fmi2Boolean` = int,
//! `fmi2ValueReference` = unsigned int, `size_t` = usize, `fmi2Component`/`fmi2FMUstate`/
//! `fmi2ComponentEnvironment` = void*, and the enums `fmi2Status`, `fmi2Type`,
//! `fmi2StatusKind` = unsigned int, as GCC lays out an enum without negative values.
#![allow(non_camel_case_types, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;

/// `fmi2Status`.
pub type fmi2Status = c_uint;
pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
pub const fmi2Pending: fmi2Status = 5;

/// `fmi2Type`.
pub type fmi2Type = c_uint;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind`.
pub type fmi2StatusKind = c_uint;
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

// ----- callbacks ----------------------------------------------------------------------------

/// `fmi2CallbackLogger`: variadic, printf-style. The status arrives as `int` (the enum's size).
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    ...
);
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

/// `fmi2CallbackFunctions`, laid out as in `fmi2FunctionTypes.h` (a NULL function pointer is `None`).
#[repr(C)]
#[allow(non_snake_case)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    pub stepFinished: Option<fmi2StepFinished>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

// ----- the 34 functions of FMI 2.0 Co-Simulation ------------------------------------------

/// The names of the 34 functions, in the order of the standard's `fmi2Functions.h`; each has
/// its `...TYPE` below.
pub const FUNCTION_NAMES: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

pub type fmi2GetTypesPlatformTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2SetDebugLoggingTYPE =
    unsafe extern "C" fn(fmi2Component, c_int, usize, *const *const c_char) -> fmi2Status;
pub type fmi2InstantiateTYPE = unsafe extern "C" fn(
    *const c_char,
    fmi2Type,
    *const c_char,
    *const c_char,
    *const fmi2CallbackFunctions,
    c_int,
    c_int,
) -> fmi2Component;
pub type fmi2FreeInstanceTYPE = unsafe extern "C" fn(fmi2Component);
pub type fmi2SetupExperimentTYPE =
    unsafe extern "C" fn(fmi2Component, c_int, f64, f64, c_int, f64) -> fmi2Status;
/// fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2Terminate, fmi2Reset and
/// fmi2CancelStep: the instance is the only argument.
pub type fmi2ComponentTYPE = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
pub type fmi2EnterInitializationModeTYPE = fmi2ComponentTYPE;
pub type fmi2ExitInitializationModeTYPE = fmi2ComponentTYPE;
pub type fmi2TerminateTYPE = fmi2ComponentTYPE;
pub type fmi2ResetTYPE = fmi2ComponentTYPE;
pub type fmi2CancelStepTYPE = fmi2ComponentTYPE;
pub type fmi2GetRealTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_uint, usize, *mut f64) -> fmi2Status;
pub type fmi2GetIntegerTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_uint, usize, *mut c_int) -> fmi2Status;
pub type fmi2GetBooleanTYPE = fmi2GetIntegerTYPE;
pub type fmi2GetStringTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_uint, usize, *mut *const c_char) -> fmi2Status;
pub type fmi2SetRealTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_uint, usize, *const f64) -> fmi2Status;
pub type fmi2SetIntegerTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_uint, usize, *const c_int) -> fmi2Status;
pub type fmi2SetBooleanTYPE = fmi2SetIntegerTYPE;
pub type fmi2SetStringTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_uint, usize, *const *const c_char) -> fmi2Status;
pub type fmi2GetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2SetFMUstateTYPE = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
pub type fmi2FreeFMUstateTYPE = fmi2GetFMUstateTYPE;
pub type fmi2SerializedFMUstateSizeTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
pub type fmi2SerializeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut c_char, usize) -> fmi2Status;
pub type fmi2DeSerializeFMUstateTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_char, usize, *mut fmi2FMUstate) -> fmi2Status;
pub type fmi2GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const c_uint,
    usize,
    *const c_uint,
    usize,
    *const f64,
    *mut f64,
) -> fmi2Status;
pub type fmi2SetRealInputDerivativesTYPE = unsafe extern "C" fn(
    fmi2Component,
    *const c_uint,
    usize,
    *const c_int,
    *const f64,
) -> fmi2Status;
pub type fmi2GetRealOutputDerivativesTYPE =
    unsafe extern "C" fn(fmi2Component, *const c_uint, usize, *const c_int, *mut f64) -> fmi2Status;
pub type fmi2DoStepTYPE = unsafe extern "C" fn(fmi2Component, f64, f64, c_int) -> fmi2Status;
pub type fmi2GetStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
pub type fmi2GetRealStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut f64) -> fmi2Status;
pub type fmi2GetIntegerStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut c_int) -> fmi2Status;
pub type fmi2GetBooleanStatusTYPE = fmi2GetIntegerStatusTYPE;
pub type fmi2GetStringStatusTYPE =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut *const c_char) -> fmi2Status;
