//! The generic FMI 2.0 Co-Simulation layer. It knows nothing of cars.
//!
//! - [`ffi`]: the `extern "C"` entry points with the standard's exact signatures: pointer and
//!   argument checks, panic catching, the call-sequence table. `fmi2Instantiate` itself is
//!   `crate::exports`, which hands the model registry to [`ffi::instantiate`]. All `unsafe` of
//!   the crate lives in [`ffi`], [`logger`] and `crate::exports` (the crate denies `unsafe_code`
//!   everywhere else).
//! - [`state_machine`]: one table (function x state) of the allowed calls.
//! - [`component`]: one instance: time, state, logging, FMU states, and the model behind
//!   the [`model::Model`] trait.
//! - [`model`]: what a model implements; the tables generated from its model description.
//! - [`serialize`]: the framed, checksummed byte format of a serialized FMU state.
//! - [`uri`]: `fmuResourceLocation` file URIs.
pub mod component;
#[allow(unsafe_code)]
pub mod ffi;
#[allow(unsafe_code)]
pub mod logger;
pub mod model;
pub mod serialize;
pub mod state_machine;
#[cfg(test)]
pub(crate) mod test_model;
pub mod uri;

pub use component::Component;
pub use model::{Model, ModelError, ModelInfo, StepFailure, ValueReference, VariableInfo};
pub use state_machine::{FmiFunction, FmiState};

/// `fmi2Status`, with the codes of [`crate::abi`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u32)]
pub enum Status {
    Ok = crate::abi::fmi2OK,
    Warning = crate::abi::fmi2Warning,
    Discard = crate::abi::fmi2Discard,
    Error = crate::abi::fmi2Error,
    Fatal = crate::abi::fmi2Fatal,
    Pending = crate::abi::fmi2Pending,
}

impl Status {
    /// The name the standard uses, e.g. `fmi2Error`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }

    /// The standard log category for messages of this status.
    pub fn log_category(self) -> &'static str {
        match self {
            Status::Ok => "logEvents",
            Status::Warning => "logStatusWarning",
            Status::Discard => "logStatusDiscard",
            Status::Error => "logStatusError",
            Status::Fatal => "logStatusFatal",
            Status::Pending => "logStatusPending",
        }
    }
}

/// The result of an FMI call inside the layer: the error carries the status to return and the
/// message to log.
pub type FmiResult<T = ()> = Result<T, FmiError>;

/// A failed call: what to return to the host and why.
#[derive(Clone, Debug, PartialEq)]
pub struct FmiError {
    pub status: Status,
    pub message: String,
}

impl FmiError {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: Status::Error,
            message: message.into(),
        }
    }

    pub fn discard(message: impl Into<String>) -> Self {
        Self {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_carry_the_standards_names_and_log_categories() {
        // fmi2Status of the standard (section 2.1.3) and the log categories it suggests
        // (section 2.2.4) for each status; fmi2OK messages go to logEvents.
        let table = [
            (Status::Ok, "fmi2OK", "logEvents"),
            (Status::Warning, "fmi2Warning", "logStatusWarning"),
            (Status::Discard, "fmi2Discard", "logStatusDiscard"),
            (Status::Error, "fmi2Error", "logStatusError"),
            (Status::Fatal, "fmi2Fatal", "logStatusFatal"),
            (Status::Pending, "fmi2Pending", "logStatusPending"),
        ];
        for (status, name, category) in table {
            assert_eq!(status.name(), name);
            assert_eq!(status.log_category(), category);
        }
    }

    #[test]
    fn errors_keep_their_status_and_message() {
        let e = FmiError::error("bad");
        assert_eq!((e.status, e.message.as_str()), (Status::Error, "bad"));
        let d = FmiError::discard("stopped");
        assert_eq!((d.status, d.message.as_str()), (Status::Discard, "stopped"));
    }
}
