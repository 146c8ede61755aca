//! The callbacks a host hands to fmi2Instantiate: a logger that captures every message, and
//! calloc/free for the memory functions.
//!
//! `unsafe` is allowed in this module: the FMU calls these functions through C pointers, with
//! C strings and the environment pointer this host gave it.

use super::Status;
use std::ffi::{CStr, c_char, c_int, c_void};
use std::sync::{Arc, Mutex};
use suspension_fmu::abi::{fmi2CallbackFunctions, fmi2CallbackLogger};

/// What the C shim `logger.c` calls with the formatted message.
type LogSink =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `sfmu_host_environment` of `logger.c`.
#[repr(C)]
struct HostEnvironment {
    sink: LogSink,
    sink_data: *mut c_void,
}

unsafe extern "C" {
    /// The variadic logger of `logger.c` (stable Rust cannot define one). It expects the
    /// `componentEnvironment` of [`Callbacks`].
    pub fn sfmu_host_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// One message an FMU sent to the logger.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogRecord {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

/// A shared, thread-safe list of captured log records.
#[derive(Clone, Debug, Default)]
pub struct Log {
    records: Arc<Mutex<Vec<LogRecord>>>,
}

impl Log {
    pub fn new() -> Self {
        Self::default()
    }

    /// A copy of every record so far.
    pub fn records(&self) -> Vec<LogRecord> {
        self.lock().clone()
    }

    pub fn clear(&self) {
        self.lock().clear();
    }

    /// The messages, one line each (for error reports).
    pub fn messages(&self) -> Vec<String> {
        self.lock()
            .iter()
            .map(|r| format!("[{} {}] {}", r.status, r.category, r.message))
            .collect()
    }

    fn push(&self, record: LogRecord) {
        self.lock().push(record);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<LogRecord>> {
        self.records.lock().unwrap_or_else(|p| p.into_inner())
    }
}

fn text(ptr: *const c_char) -> String {
    if ptr.is_null() {
        return String::new();
    }
    // SAFETY: non-NULL; the shim passes NUL-terminated strings valid during the call.
    unsafe { CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}

unsafe extern "C" fn capture(
    sink_data: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if sink_data.is_null() {
        return;
    }
    // SAFETY: sink_data is the `Log` inside the `Callbacks` that owns this environment and outlives the instance.
    let log = unsafe { &*(sink_data as *const Log) };
    let record = LogRecord {
        instance: text(instance),
        status: Status::from_c_int(status),
        category: text(category),
        message: text(message),
    };
    // Never unwind into the FMU.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| log.push(record)));
}

unsafe extern "C" fn allocate(count: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc accepts any sizes and returns NULL when it cannot allocate.
    unsafe { libc::calloc(count, size) }
}

unsafe extern "C" fn release(ptr: *mut c_void) {
    // SAFETY: the FMU frees only memory `allocate` (calloc) gave it, or NULL.
    unsafe { libc::free(ptr) }
}

/// Which callback struct to pass, for negative tests of fmi2Instantiate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CallbackSet {
    /// Logger, calloc/free and the environment: what a normal host passes.
    #[default]
    Standard,
    /// A NULL `functions` pointer.
    NullStruct,
    /// The struct with a NULL logger.
    NullLogger,
    /// The struct with NULL allocateMemory/freeMemory.
    NullMemory,
}

/// The callback struct and what it points to; must outlive the instance.
pub(crate) struct Callbacks {
    functions: Box<fmi2CallbackFunctions>,
    _environment: Box<HostEnvironment>,
    log: Box<Log>,
    set: CallbackSet,
}

// SAFETY: the raw pointers point into the boxes owned by this struct; `Log` is Sync.
unsafe impl Send for Callbacks {}

impl Callbacks {
    pub(crate) fn new(log: Log, set: CallbackSet) -> Self {
        let log = Box::new(log);
        let mut environment = Box::new(HostEnvironment {
            sink: capture,
            sink_data: &*log as *const Log as *mut c_void,
        });
        let functions = Box::new(fmi2CallbackFunctions {
            logger: (set != CallbackSet::NullLogger)
                .then_some(sfmu_host_logger as fmi2CallbackLogger),
            allocateMemory: (set != CallbackSet::NullMemory).then_some(allocate as _),
            freeMemory: (set != CallbackSet::NullMemory).then_some(release as _),
            stepFinished: None,
            componentEnvironment: &mut *environment as *mut HostEnvironment as *mut c_void,
        });
        Self {
            functions,
            _environment: environment,
            log,
            set,
        }
    }

    /// The pointer to pass as `functions`.
    pub(crate) fn as_ptr(&self) -> *const fmi2CallbackFunctions {
        if self.set == CallbackSet::NullStruct {
            std::ptr::null()
        } else {
            &*self.functions
        }
    }

    pub(crate) fn log(&self) -> &Log {
        &self.log
    }
}
