//! `fmi2Status` as a Rust type, and the errors of the host.

use std::ffi::c_uint;
use std::fmt;
use suspension_fmu::abi;

/// `fmi2Status` as returned by an FMU; `Unknown` keeps a value outside the standard's range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value no FMI 2.0 status has (a broken FMU).
    Unknown(c_uint),
}

impl Status {
    pub fn from_raw(raw: c_uint) -> Self {
        match raw {
            abi::fmi2OK => Status::Ok,
            abi::fmi2Warning => Status::Warning,
            abi::fmi2Discard => Status::Discard,
            abi::fmi2Error => Status::Error,
            abi::fmi2Fatal => Status::Fatal,
            abi::fmi2Pending => Status::Pending,
            other => Status::Unknown(other),
        }
    }

    /// The status a logger callback receives as `int`.
    pub fn from_c_int(raw: std::ffi::c_int) -> Self {
        c_uint::try_from(raw).map_or(Status::Unknown(c_uint::MAX), Status::from_raw)
    }

    /// fmi2OK or fmi2Warning: the call did what was asked.
    pub fn is_ok(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }

    /// The standard's name, e.g. `fmi2Error`.
    pub fn name(self) -> String {
        match self {
            Status::Ok => "fmi2OK".into(),
            Status::Warning => "fmi2Warning".into(),
            Status::Discard => "fmi2Discard".into(),
            Status::Error => "fmi2Error".into(),
            Status::Fatal => "fmi2Fatal".into(),
            Status::Pending => "fmi2Pending".into(),
            Status::Unknown(raw) => format!("(invalid fmi2Status {raw})"),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

/// Why the host could not open, load or drive an FMU.
#[derive(Debug)]
pub enum HostError {
    Io {
        context: String,
        source: std::io::Error,
    },
    /// The archive is not a readable zip, or an entry escapes the extraction directory.
    Archive(String),
    /// `modelDescription.xml` is missing or invalid.
    Description(String),
    /// The shared library cannot be loaded or lacks an fmi2 function.
    Library(String),
    /// fmi2Instantiate returned NULL; the last messages the FMU logged.
    Instantiate { name: String, log: Vec<String> },
    /// An fmi2 call returned neither fmi2OK nor fmi2Warning.
    Call {
        function: &'static str,
        status: Status,
        time: Option<f64>,
        log: Vec<String>,
    },
    /// The model description has no variable of this name.
    UnknownVariable(String),
    /// The request is inconsistent (e.g. step size not positive).
    Invalid(String),
}

impl fmt::Display for HostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HostError::Io { context, source } => write!(f, "{context}: {source}"),
            HostError::Archive(m) => write!(f, "FMU archive: {m}"),
            HostError::Description(m) => write!(f, "modelDescription.xml: {m}"),
            HostError::Library(m) => write!(f, "FMU binary: {m}"),
            HostError::Instantiate { name, log } => {
                write!(f, "fmi2Instantiate(\"{name}\") returned NULL")?;
                if !log.is_empty() {
                    write!(f, "; log: {}", log.join(" | "))?;
                }
                Ok(())
            }
            HostError::Call {
                function,
                status,
                time,
                log,
            } => {
                write!(f, "{function} returned {status}")?;
                if let Some(t) = time {
                    write!(f, " at t = {t}")?;
                }
                if !log.is_empty() {
                    write!(f, "; log: {}", log.join(" | "))?;
                }
                Ok(())
            }
            HostError::UnknownVariable(name) => write!(f, "no variable named \"{name}\""),
            HostError::Invalid(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for HostError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            HostError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

impl HostError {
    pub(crate) fn io(context: impl Into<String>) -> impl FnOnce(std::io::Error) -> HostError {
        let context = context.into();
        move |source| HostError::Io { context, source }
    }
}
