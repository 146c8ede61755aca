//! Logging through the host's `fmi2CallbackLogger`, filtered by `loggingOn` and the categories
//! enabled with `fmi2SetDebugLogging`.
//!
//! `unsafe` is allowed in this module for one call: the host's C logger callback.

use super::Status;
use crate::abi::fmi2CallbackLogger;
use std::ffi::{CString, c_int, c_void};

/// The host's logger, the instance name and the filter.
pub struct Logger {
    callback: Option<fmi2CallbackLogger>,
    environment: *mut c_void,
    instance_name: CString,
    logging_on: bool,
    /// One flag per category of the model description (same order).
    enabled: Vec<bool>,
    categories: &'static [&'static str],
}

impl Logger {
    pub fn new(
        callback: Option<fmi2CallbackLogger>,
        environment: *mut c_void,
        instance_name: &str,
        logging_on: bool,
        categories: &'static [&'static str],
    ) -> Self {
        Self {
            callback,
            environment,
            instance_name: to_c_string(instance_name),
            logging_on,
            enabled: vec![true; categories.len()],
            categories,
        }
    }

    /// A logger that writes nowhere (for a component built without a host, e.g. in tests).
    pub fn silent(categories: &'static [&'static str]) -> Self {
        Self::new(None, std::ptr::null_mut(), "", false, categories)
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// fmi2SetDebugLogging: no categories means all categories.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[&str],
    ) -> Result<(), String> {
        if let Some(unknown) = categories.iter().find(|c| !self.categories.contains(c)) {
            return Err(format!(
                "unknown log category \"{unknown}\" (declared: {})",
                self.categories.join(", ")
            ));
        }
        self.logging_on = logging_on;
        let all = categories.is_empty() || categories.contains(&"logAll");
        for (flag, name) in self.enabled.iter_mut().zip(self.categories) {
            *flag = all || categories.contains(name);
        }
        Ok(())
    }

    /// Would a message of this status and category reach the host? Errors always do: a host
    /// must learn why a call failed even with debug logging off.
    pub fn is_enabled(&self, status: Status, category: &str) -> bool {
        if self.callback.is_none() {
            return false;
        }
        if status >= Status::Error {
            return true;
        }
        self.logging_on
            && self
                .categories
                .iter()
                .zip(&self.enabled)
                .any(|(name, &on)| on && *name == category)
    }

    /// Logs a message; `message` is only built when it will be delivered.
    pub fn log_with(&self, status: Status, category: &str, message: impl FnOnce() -> String) {
        if self.is_enabled(status, category) {
            self.deliver(status, category, &message());
        }
    }

    pub fn log(&self, status: Status, category: &str, message: &str) {
        if self.is_enabled(status, category) {
            self.deliver(status, category, message);
        }
    }

    /// Logs with the standard category of `status`.
    pub fn status(&self, status: Status, message: &str) {
        self.log(status, status.log_category(), message);
    }

    fn deliver(&self, status: Status, category: &str, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        let category = to_c_string(category);
        let message = to_c_string(message);
        // The message travels as an argument of "%s", never as the format: a '%' in it is text.
        // SAFETY: the host gave this callback in fmi2Instantiate; all strings are NUL-terminated and live across the call.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// A C string of `text` with interior NULs replaced, so nothing is lost silently.
fn to_c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::ffi::c_char;

    unsafe extern "C" {
        /// libc's `printf`, declared with the logger's type so that it links as a logger
        /// callback. The tests below never call it: they ask only whether a message would be
        /// delivered. The FFI tests (`super::super::ffi`) do, with an empty string as the
        /// component environment, which printf takes for its format: it prints nothing and
        /// ignores the other arguments, as C allows.
        #[link_name = "printf"]
        pub(crate) fn printf_logger(
            environment: *mut c_void,
            instance_name: *const c_char,
            status: c_int,
            category: *const c_char,
            format: *const c_char,
            ...
        );
    }

    /// The messages a [`capturing`] logger received: (status, instance, category, message).
    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    #[derive(Default)]
    pub(crate) struct Captured(std::sync::Mutex<Vec<(c_int, String, String, String)>>);

    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    impl Captured {
        pub(crate) fn messages(&self) -> Vec<(c_int, String, String, String)> {
            self.0.lock().unwrap().clone()
        }
    }

    /// A logger callback that records into the [`Captured`] its environment points to.
    ///
    /// Stable Rust cannot define a variadic function, so this one takes the one argument
    /// [`Logger`] passes after the format ("%s", checked) as a sixth fixed parameter. Where
    /// the C calling convention passes the first six integer arguments of a variadic call
    /// as it passes those of a fixed one (x86-64 System V, AArch64 Linux: in the same
    /// registers), the call is received exactly; the tests that use it are built only there.
    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    extern "C" fn record(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        format: *const c_char,
        message: *const c_char,
    ) {
        let text = |p: *const c_char| {
            // SAFETY: Logger::deliver passes NUL-terminated strings that outlive the call.
            unsafe { std::ffi::CStr::from_ptr(p) }
                .to_string_lossy()
                .into_owned()
        };
        assert_eq!(text(format), "%s");
        // SAFETY: the tests pass a `&'static Captured` as the environment.
        let log = unsafe { &*(environment as *const Captured) };
        log.0
            .lock()
            .unwrap()
            .push((status, text(instance_name), text(category), text(message)));
    }

    /// A logger callback and its environment, recording into a new [`Captured`].
    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    pub(crate) fn capturing() -> (fmi2CallbackLogger, *mut c_void, &'static Captured) {
        let log: &'static Captured = Box::leak(Box::default());
        type Fixed = extern "C" fn(
            *mut c_void,
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const c_char,
        );
        // SAFETY: same ABI for these six arguments on the targets above (see `record`).
        let callback = unsafe { std::mem::transmute::<Fixed, fmi2CallbackLogger>(record) };
        (callback, log as *const Captured as *mut c_void, log)
    }

    const CATEGORIES: &[&str] = &["logEvents", "logStatusWarning", "logStatusError", "logAll"];

    fn logger(logging_on: bool) -> Logger {
        let callback = printf_logger as fmi2CallbackLogger;
        Logger::new(
            Some(callback),
            std::ptr::null_mut(),
            "damper 1",
            logging_on,
            CATEGORIES,
        )
    }

    #[test]
    fn keeps_the_instance_name() {
        assert_eq!(logger(false).instance_name(), "damper 1");
    }

    #[test]
    fn errors_reach_the_host_even_with_logging_off() {
        let off = logger(false);
        assert!(off.is_enabled(Status::Error, "logStatusError"));
        assert!(off.is_enabled(Status::Fatal, "logStatusError"));
        assert!(!off.is_enabled(Status::Warning, "logStatusWarning"));
        assert!(!off.is_enabled(Status::Ok, "logEvents"));
        // Without a callback nothing is delivered.
        assert!(!Logger::silent(CATEGORIES).is_enabled(Status::Error, "logStatusError"));
    }

    #[test]
    fn debug_logging_enables_the_named_categories() {
        let mut l = logger(false);
        assert!(l.set_debug_logging(true, &["logBogus"]).is_err());
        // No categories: all of them.
        assert_eq!(l.set_debug_logging(true, &[]), Ok(()));
        assert!(l.is_enabled(Status::Warning, "logStatusWarning"));
        assert!(l.is_enabled(Status::Ok, "logEvents"));
        assert!(!l.is_enabled(Status::Ok, "logUndeclared"));
        // One category: that one only.
        assert_eq!(l.set_debug_logging(true, &["logEvents"]), Ok(()));
        assert!(l.is_enabled(Status::Ok, "logEvents"));
        assert!(!l.is_enabled(Status::Warning, "logStatusWarning"));
        // logAll: all of them.
        assert_eq!(l.set_debug_logging(true, &["logAll"]), Ok(()));
        assert!(l.is_enabled(Status::Warning, "logStatusWarning"));
        // Logging off: none below Error.
        assert_eq!(l.set_debug_logging(false, &[]), Ok(()));
        assert!(!l.is_enabled(Status::Warning, "logStatusWarning"));
    }

    #[test]
    #[cfg(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    ))]
    fn messages_reach_the_host_with_status_category_and_instance_name() {
        let (callback, environment, log) = capturing();
        let mut l = Logger::new(Some(callback), environment, "damper 1", true, CATEGORIES);
        l.log(Status::Warning, "logStatusWarning", "50% done");
        l.status(Status::Error, "bad\0value");
        l.log_with(Status::Ok, "logEvents", || "built".to_string());
        l.set_debug_logging(false, &[]).unwrap();
        l.log_with(Status::Ok, "logEvents", || {
            unreachable!("not built when not delivered")
        });
        l.log(Status::Warning, "logStatusWarning", "dropped");
        let expected = [
            (1, "logStatusWarning", "50% done"),
            // fmi2Error = 3, its standard category; an interior NUL is kept visible.
            (3, "logStatusError", "bad\\0value"),
            (0, "logEvents", "built"),
        ];
        let got = log.messages();
        assert_eq!(got.len(), expected.len(), "{got:?}");
        for ((status, instance, category, message), (s, c, m)) in got.iter().zip(expected) {
            assert_eq!((*status, category.as_str(), message.as_str()), (s, c, m));
            assert_eq!(instance, "damper 1");
        }
    }
}
