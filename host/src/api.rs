//! The 34 functions of the FMI 2.0 Co-Simulation API, resolved from a loaded shared library,
//! with the types of [`suspension_fmu::abi`].
//!
//! `unsafe` is allowed in this module: loading a binary, resolving its symbols and reading the
//! C strings its identification functions return.

use super::HostError;
use std::ffi::c_char;
use suspension_fmu::abi::{
    fmi2CancelStepTYPE, fmi2DeSerializeFMUstateTYPE, fmi2DoStepTYPE,
    fmi2EnterInitializationModeTYPE, fmi2ExitInitializationModeTYPE, fmi2FreeFMUstateTYPE,
    fmi2FreeInstanceTYPE, fmi2GetBooleanStatusTYPE, fmi2GetBooleanTYPE,
    fmi2GetDirectionalDerivativeTYPE, fmi2GetFMUstateTYPE, fmi2GetIntegerStatusTYPE,
    fmi2GetIntegerTYPE, fmi2GetRealOutputDerivativesTYPE, fmi2GetRealStatusTYPE, fmi2GetRealTYPE,
    fmi2GetStatusTYPE, fmi2GetStringStatusTYPE, fmi2GetStringTYPE, fmi2GetTypesPlatformTYPE,
    fmi2GetVersionTYPE, fmi2InstantiateTYPE, fmi2ResetTYPE, fmi2SerializeFMUstateTYPE,
    fmi2SerializedFMUstateSizeTYPE, fmi2SetBooleanTYPE, fmi2SetDebugLoggingTYPE,
    fmi2SetFMUstateTYPE, fmi2SetIntegerTYPE, fmi2SetRealInputDerivativesTYPE, fmi2SetRealTYPE,
    fmi2SetStringTYPE, fmi2SetupExperimentTYPE, fmi2TerminateTYPE,
};

/// Every FMI 2.0 Co-Simulation function of one loaded binary, plus the library that keeps
/// the pointers valid (dropped last).
pub struct Api {
    pub get_types_platform: fmi2GetTypesPlatformTYPE,
    pub get_version: fmi2GetVersionTYPE,
    pub set_debug_logging: fmi2SetDebugLoggingTYPE,
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    pub terminate: fmi2TerminateTYPE,
    pub reset: fmi2ResetTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetBooleanTYPE,
    pub get_string: fmi2GetStringTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetBooleanTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub get_fmu_state: fmi2GetFMUstateTYPE,
    pub set_fmu_state: fmi2SetFMUstateTYPE,
    pub free_fmu_state: fmi2FreeFMUstateTYPE,
    pub serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE,
    pub serialize_fmu_state: fmi2SerializeFMUstateTYPE,
    pub deserialize_fmu_state: fmi2DeSerializeFMUstateTYPE,
    pub get_directional_derivative: fmi2GetDirectionalDerivativeTYPE,
    pub set_real_input_derivatives: fmi2SetRealInputDerivativesTYPE,
    pub get_real_output_derivatives: fmi2GetRealOutputDerivativesTYPE,
    pub do_step: fmi2DoStepTYPE,
    pub cancel_step: fmi2CancelStepTYPE,
    pub get_status: fmi2GetStatusTYPE,
    pub get_real_status: fmi2GetRealStatusTYPE,
    pub get_integer_status: fmi2GetIntegerStatusTYPE,
    pub get_boolean_status: fmi2GetBooleanStatusTYPE,
    pub get_string_status: fmi2GetStringStatusTYPE,
    /// Declared last: dropped after nothing can call through the pointers above.
    _library: libloading::Library,
}

impl Api {
    /// Loads `path` and resolves every function; a missing one is an error naming it.
    pub fn load(path: &std::path::Path) -> Result<Self, HostError> {
        // SAFETY: loading an FMU binary runs its initialisers; that is what hosting an FMU means.
        let library = unsafe { libloading::Library::new(path) }
            .map_err(|e| HostError::Library(format!("dlopen {}: {e}", path.display())))?;
        macro_rules! resolve {
            ($name:literal) => {{
                // SAFETY: the type is the standard's signature of this fmi2 function.
                let symbol =
                    unsafe { library.get(concat!($name, "\0").as_bytes()) }.map_err(|e| {
                        HostError::Library(format!("{}: no {}: {e}", path.display(), $name))
                    })?;
                *symbol
            }};
        }
        Ok(Self {
            get_types_platform: resolve!("fmi2GetTypesPlatform"),
            get_version: resolve!("fmi2GetVersion"),
            set_debug_logging: resolve!("fmi2SetDebugLogging"),
            instantiate: resolve!("fmi2Instantiate"),
            free_instance: resolve!("fmi2FreeInstance"),
            setup_experiment: resolve!("fmi2SetupExperiment"),
            enter_initialization_mode: resolve!("fmi2EnterInitializationMode"),
            exit_initialization_mode: resolve!("fmi2ExitInitializationMode"),
            terminate: resolve!("fmi2Terminate"),
            reset: resolve!("fmi2Reset"),
            get_real: resolve!("fmi2GetReal"),
            get_integer: resolve!("fmi2GetInteger"),
            get_boolean: resolve!("fmi2GetBoolean"),
            get_string: resolve!("fmi2GetString"),
            set_real: resolve!("fmi2SetReal"),
            set_integer: resolve!("fmi2SetInteger"),
            set_boolean: resolve!("fmi2SetBoolean"),
            set_string: resolve!("fmi2SetString"),
            get_fmu_state: resolve!("fmi2GetFMUstate"),
            set_fmu_state: resolve!("fmi2SetFMUstate"),
            free_fmu_state: resolve!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: resolve!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: resolve!("fmi2SerializeFMUstate"),
            deserialize_fmu_state: resolve!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: resolve!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: resolve!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: resolve!("fmi2GetRealOutputDerivatives"),
            do_step: resolve!("fmi2DoStep"),
            cancel_step: resolve!("fmi2CancelStep"),
            get_status: resolve!("fmi2GetStatus"),
            get_real_status: resolve!("fmi2GetRealStatus"),
            get_integer_status: resolve!("fmi2GetIntegerStatus"),
            get_boolean_status: resolve!("fmi2GetBooleanStatus"),
            get_string_status: resolve!("fmi2GetStringStatus"),
            _library: library,
        })
    }

    /// fmi2GetVersion as text.
    pub fn version(&self) -> String {
        // SAFETY: fmi2GetVersion takes no arguments and returns a static string (or NULL).
        c_text(unsafe { (self.get_version)() })
    }

    /// fmi2GetTypesPlatform as text.
    pub fn types_platform(&self) -> String {
        // SAFETY: fmi2GetTypesPlatform takes no arguments and returns a static string (or NULL).
        c_text(unsafe { (self.get_types_platform)() })
    }
}

/// Copies a C string the FMU returned; NULL is the empty string.
pub(crate) fn c_text(ptr: *const c_char) -> String {
    if ptr.is_null() {
        return String::new();
    }
    // SAFETY: non-NULL; the FMU returns a NUL-terminated string valid until its next call.
    unsafe { std::ffi::CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}
