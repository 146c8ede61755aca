//! The exported `fmi2Instantiate`, and the check that the whole exported API has the types of
//! [`crate::abi`].
//!
//! `fmi2Instantiate` is the one entry point that needs the model registry. It lives here, at
//! the crate root where the generic FMI layer and the models meet, and forwards to
//! [`ffi::instantiate`] with [`models::REGISTRY`]; so [`crate::fmi`] never names the models.
//! Every other entry point is in [`crate::fmi::ffi`].
//!
//! `unsafe` is allowed in this module for that function: an exported symbol
//! (`#[unsafe(no_mangle)]`) whose caller's pointer contract is passed on unchanged.
#![allow(non_snake_case)]

use crate::abi::{self, fmi2CallbackFunctions};
use crate::fmi::ffi;
use crate::models;
use std::ffi::{c_char, c_int, c_uint, c_void};

/// Creates an instance of the model of this library whose GUID is `fmuGUID`; NULL (with a
/// logged reason) on failure.
///
/// # Safety
/// The FMI standard's contract: strings NUL-terminated or NULL, `functions` NULL or valid for
/// the instance's lifetime.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: *const c_char,
    fmuType: c_uint,
    fmuGUID: *const c_char,
    fmuResourceLocation: *const c_char,
    functions: *const fmi2CallbackFunctions,
    visible: c_int,
    loggingOn: c_int,
) -> *mut c_void {
    // SAFETY: the caller's contract is the one ffi::instantiate requires.
    unsafe {
        ffi::instantiate(
            models::REGISTRY,
            instanceName,
            fmuType,
            fmuGUID,
            fmuResourceLocation,
            functions,
            visible,
            loggingOn,
        )
    }
}

// Every exported function has exactly its type of the C ABI (a mismatch does not compile).
const _: abi::fmi2GetTypesPlatformTYPE = ffi::fmi2GetTypesPlatform;
const _: abi::fmi2GetVersionTYPE = ffi::fmi2GetVersion;
const _: abi::fmi2SetDebugLoggingTYPE = ffi::fmi2SetDebugLogging;
const _: abi::fmi2InstantiateTYPE = fmi2Instantiate;
const _: abi::fmi2FreeInstanceTYPE = ffi::fmi2FreeInstance;
const _: abi::fmi2SetupExperimentTYPE = ffi::fmi2SetupExperiment;
const _: abi::fmi2EnterInitializationModeTYPE = ffi::fmi2EnterInitializationMode;
const _: abi::fmi2ExitInitializationModeTYPE = ffi::fmi2ExitInitializationMode;
const _: abi::fmi2TerminateTYPE = ffi::fmi2Terminate;
const _: abi::fmi2ResetTYPE = ffi::fmi2Reset;
const _: abi::fmi2GetRealTYPE = ffi::fmi2GetReal;
const _: abi::fmi2GetIntegerTYPE = ffi::fmi2GetInteger;
const _: abi::fmi2GetBooleanTYPE = ffi::fmi2GetBoolean;
const _: abi::fmi2GetStringTYPE = ffi::fmi2GetString;
const _: abi::fmi2SetRealTYPE = ffi::fmi2SetReal;
const _: abi::fmi2SetIntegerTYPE = ffi::fmi2SetInteger;
const _: abi::fmi2SetBooleanTYPE = ffi::fmi2SetBoolean;
const _: abi::fmi2SetStringTYPE = ffi::fmi2SetString;
const _: abi::fmi2GetFMUstateTYPE = ffi::fmi2GetFMUstate;
const _: abi::fmi2SetFMUstateTYPE = ffi::fmi2SetFMUstate;
const _: abi::fmi2FreeFMUstateTYPE = ffi::fmi2FreeFMUstate;
const _: abi::fmi2SerializedFMUstateSizeTYPE = ffi::fmi2SerializedFMUstateSize;
const _: abi::fmi2SerializeFMUstateTYPE = ffi::fmi2SerializeFMUstate;
const _: abi::fmi2DeSerializeFMUstateTYPE = ffi::fmi2DeSerializeFMUstate;
const _: abi::fmi2GetDirectionalDerivativeTYPE = ffi::fmi2GetDirectionalDerivative;
const _: abi::fmi2SetRealInputDerivativesTYPE = ffi::fmi2SetRealInputDerivatives;
const _: abi::fmi2GetRealOutputDerivativesTYPE = ffi::fmi2GetRealOutputDerivatives;
const _: abi::fmi2DoStepTYPE = ffi::fmi2DoStep;
const _: abi::fmi2CancelStepTYPE = ffi::fmi2CancelStep;
const _: abi::fmi2GetStatusTYPE = ffi::fmi2GetStatus;
const _: abi::fmi2GetRealStatusTYPE = ffi::fmi2GetRealStatus;
const _: abi::fmi2GetIntegerStatusTYPE = ffi::fmi2GetIntegerStatus;
const _: abi::fmi2GetBooleanStatusTYPE = ffi::fmi2GetBooleanStatus;
const _: abi::fmi2GetStringStatusTYPE = ffi::fmi2GetStringStatus;
