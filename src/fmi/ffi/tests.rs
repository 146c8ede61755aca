//! The C entry points called as a host calls them, on the generic layer's fixture model
//! ([`crate::fmi::test_model`]) through a registry of one, with NULL, stale and foreign
//! pointers. Statuses are the standard's (FMI 2.0, 2.1.3 and the Co-Simulation state table).
//! The host's logger is libc's printf with an empty format as the environment (it prints
//! nothing): the messages themselves are checked in the component's tests.

use super::*;
use crate::fmi::logger::tests::printf_logger;
use crate::fmi::serialize;
use crate::fmi::test_model::{self as t, PointMass};
use std::ptr::{null, null_mut};

const DISCARD: c_uint = abi::fmi2Discard;

static REGISTRY: [ModelEntry; 1] = [ModelEntry {
    info: &t::INFO,
    instantiate: Component::new::<PointMass>,
}];

/// The tests of this module one at a time: a freed instance's address could otherwise be
/// reused by another test's new instance and be live again.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(printf_logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: c"".as_ptr() as *mut c_void,
    }
}

fn create(
    name: *const c_char,
    fmu_type: c_uint,
    guid: *const c_char,
    location: *const c_char,
    functions: *const fmi2CallbackFunctions,
) -> *mut c_void {
    // SAFETY: NULL or NUL-terminated strings and a callback struct that outlives the call.
    unsafe { instantiate(&REGISTRY, name, fmu_type, guid, location, functions, 0, 0) }
}

fn new_instance() -> *mut c_void {
    let c = create(
        c"mass 1".as_ptr(),
        abi::fmi2CoSimulation,
        c"{point-mass}".as_ptr(),
        c"file:///tmp".as_ptr(),
        &callbacks(),
    );
    assert!(!c.is_null());
    c
}

/// An instance in StepComplete at t = 0.
fn stepping() -> *mut c_void {
    let c = new_instance();
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    c
}

fn state_of(c: *mut c_void) -> crate::fmi::FmiState {
    assert!(is_live(c));
    // SAFETY: live, created by fmi2Instantiate.
    unsafe { &*(c as *const Component) }.state()
}

fn y(c: *mut c_void) -> f64 {
    let mut v = [f64::NAN];
    assert_eq!(unsafe { fmi2GetReal(c, &t::Y, 1, v.as_mut_ptr()) }, OK);
    v[0]
}

#[test]
fn instantiate_refuses_what_the_standard_does_not_allow() {
    let _serial = serial();
    let f = callbacks();
    let name = c"mass 1".as_ptr();
    let guid = c"{point-mass}".as_ptr();
    let cs = abi::fmi2CoSimulation;
    let refused = [
        create(name, cs, guid, null(), null()),
        create(null(), cs, guid, null(), &f),
        create(c"".as_ptr(), cs, guid, null(), &f),
        create(name, abi::fmi2ModelExchange, guid, null(), &f),
        create(name, cs, c"{another}".as_ptr(), null(), &f),
        create(name, cs, null(), null(), &f),
        create(
            name,
            cs,
            guid,
            null(),
            &fmi2CallbackFunctions {
                logger: None,
                ..callbacks()
            },
        ),
    ];
    assert!(refused.iter().all(|c| c.is_null()), "{refused:?}");
    // No resource location, or one that is no file URI: a warning, the instance is created.
    for location in [null(), c"http://example.com/r".as_ptr()] {
        let c = create(name, cs, guid, location, &f);
        assert!(!c.is_null());
        assert_eq!(state_of(c), crate::fmi::FmiState::Instantiated);
        unsafe { fmi2FreeInstance(c) };
    }
}

#[test]
fn a_freed_null_or_foreign_instance_is_refused_without_being_touched() {
    let _serial = serial();
    let c = new_instance();
    assert!(is_live(c));
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        fmi2FreeInstance(c);
        assert!(!is_live(c));
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        fmi2FreeInstance(c);
        fmi2FreeInstance(null_mut());
        assert_eq!(fmi2Reset(null_mut()), ERROR);
        // Zeroed memory read as an instance would be in Instantiated, where this call is
        // allowed and writes the state: it must not be reached.
        let mut not_an_instance = [0u64; 128];
        let foreign = not_an_instance.as_mut_ptr() as *mut c_void;
        assert_eq!(fmi2EnterInitializationMode(foreign), ERROR);
        assert_eq!(not_an_instance, [0; 128]);
    }
}

#[test]
fn calls_follow_the_state_table_and_return_the_components_status() {
    let _serial = serial();
    let c = new_instance();
    unsafe {
        // Not allowed in Instantiated.
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        assert_eq!(state_of(c), crate::fmi::FmiState::Instantiated);
        fmi2FreeInstance(c);
    }
    let c = stepping();
    unsafe {
        assert_eq!(fmi2SetReal(c, &t::U, 1, &60.0), OK);
        assert_eq!(fmi2DoStep(c, 0.0, 1.0, 0), DISCARD);
        assert_eq!(state_of(c), crate::fmi::FmiState::StepFailed);
        let mut v = f64::NAN;
        assert_eq!(
            fmi2GetRealStatus(c, abi::fmi2LastSuccessfulTime, &mut v),
            OK
        );
        assert_eq!(v, 0.5);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_panic_is_an_error_and_the_instance_can_be_reset() {
    let _serial = serial();
    let c = stepping();
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, t::PANIC_STEP, 0), ERROR);
        assert_eq!(state_of(c), crate::fmi::FmiState::Error);
        assert_eq!(fmi2DoStep(c, 0.0, 1.0, 0), ERROR);
        assert_eq!(fmi2Reset(c), OK);
        assert_eq!(state_of(c), crate::fmi::FmiState::Instantiated);
        fmi2FreeInstance(c);
    }
}

#[test]
fn arrays_may_be_null_only_when_empty() {
    let _serial = serial();
    let c = stepping();
    let vr = [t::U, t::GAIN];
    let values = [2.0, 3.0];
    unsafe {
        assert_eq!(fmi2SetReal(c, null(), 0, null()), OK);
        assert_eq!(fmi2SetReal(c, null(), 1, values.as_ptr()), ERROR);
        assert_eq!(fmi2SetReal(c, vr.as_ptr(), 1, null()), ERROR);
        assert_eq!(fmi2GetReal(c, vr.as_ptr(), 1, null_mut()), ERROR);
        assert_eq!(fmi2GetReal(c, null(), 0, null_mut()), OK);
        assert_eq!(fmi2SetReal(c, vr.as_ptr(), 2, values.as_ptr()), OK);
        // y = 3 * 2 + 2 * 0.25 + 3 + 1.
        assert_eq!(y(c), 10.5);
        let mut both = [0.0; 2];
        assert_eq!(fmi2GetReal(c, vr.as_ptr(), 2, both.as_mut_ptr()), OK);
        assert_eq!(both, values);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_length_no_array_can_have_is_refused_before_it_is_read() {
    // Only the pointer is real; the lengths are beyond the address space.
    let mut x = [1.5f64];
    let huge = usize::MAX / 8;
    assert!(input_slice("f", "x", x.as_ptr(), huge).is_err());
    assert!(output_slice("f", "x", x.as_mut_ptr(), huge).is_err());
    assert!(input_slice("f", "x", x.as_ptr(), usize::MAX).is_err());
    assert_eq!(input_slice("f", "x", x.as_ptr(), 1), Ok(&[1.5][..]));
    assert_eq!(
        output_slice("f", "x", x.as_mut_ptr(), 1),
        Ok(&mut [1.5][..])
    );
    assert_eq!(input_slice::<f64>("f", "x", null(), 0), Ok(&[][..]));
    assert!(input_slice::<f64>("f", "x", null(), 1).is_err());
    assert!(output_slice::<f64>("f", "x", null_mut(), 1).is_err());
}

#[test]
fn strings_cross_as_utf8_and_come_back_alive() {
    let _serial = serial();
    assert_eq!(c_str("f", "s", c"abc".as_ptr()), Ok("abc"));
    assert!(c_str("f", "s", null()).is_err());
    let not_utf8 = [0xffu8, 0];
    assert!(c_str("f", "s", not_utf8.as_ptr() as *const c_char).is_err());
    let c = new_instance();
    let vr = [0u32, 0];
    unsafe {
        assert_eq!(fmi2SetString(c, vr.as_ptr(), 1, &c"xyz".as_ptr()), OK);
        assert_eq!(
            fmi2SetString(c, vr.as_ptr(), 1, &(not_utf8.as_ptr() as *const c_char)),
            ERROR
        );
        assert_eq!(fmi2SetString(c, vr.as_ptr(), 1, &null()), ERROR);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        let mut out = [null(); 2];
        assert_eq!(fmi2GetString(c, vr.as_ptr(), 2, out.as_mut_ptr()), OK);
        for s in out {
            assert_eq!(CStr::from_ptr(s), c"xyz");
        }
        fmi2FreeInstance(c);
    }
}

#[test]
fn debug_logging_accepts_declared_categories_only() {
    let _serial = serial();
    let c = new_instance();
    let known = [c"logEvents".as_ptr()];
    let unknown = [c"logBogus".as_ptr()];
    unsafe {
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, known.as_ptr()), OK);
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, unknown.as_ptr()), ERROR);
        assert_eq!(fmi2SetDebugLogging(c, 1, 1, null()), ERROR);
        assert_eq!(fmi2SetDebugLogging(c, 0, 0, null()), OK);
        fmi2FreeInstance(c);
    }
}

#[test]
fn status_queries_write_their_value_or_refuse() {
    let _serial = serial();
    let c = stepping();
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.25, 0), OK);
        let mut v = f64::NAN;
        assert_eq!(
            fmi2GetRealStatus(c, abi::fmi2LastSuccessfulTime, &mut v),
            OK
        );
        assert_eq!(v, 0.25);
        assert_eq!(
            fmi2GetRealStatus(c, abi::fmi2LastSuccessfulTime, null_mut()),
            ERROR
        );
        // A kind that is not this type's: fmi2Discard; no kind at all: fmi2Error.
        assert_eq!(fmi2GetRealStatus(c, abi::fmi2DoStepStatus, &mut v), DISCARD);
        assert_eq!(fmi2GetRealStatus(c, 99, &mut v), ERROR);
        let mut b = 7;
        assert_eq!(fmi2GetBooleanStatus(c, abi::fmi2Terminated, &mut b), OK);
        assert_eq!(b, 0);
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmu_state_handles_are_reused_freed_and_serialized() {
    let _serial = serial();
    let c = stepping();
    unsafe {
        assert_eq!(fmi2GetFMUstate(c, null_mut()), ERROR);
        let mut s: *mut c_void = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), OK);
        assert!(!s.is_null());
        let first = s;
        // Taking a state into an existing handle keeps the handle.
        assert_eq!(fmi2SetReal(c, &t::U, 1, &2.0), OK);
        assert_eq!(fmi2GetFMUstate(c, &mut s), OK);
        assert_eq!(s, first);
        assert_eq!(fmi2SetReal(c, &t::U, 1, &0.0), OK);
        assert_eq!(fmi2SetFMUstate(c, s), OK);
        assert_eq!(y(c), 6.5);
        assert_eq!(fmi2SetFMUstate(c, null_mut()), ERROR);

        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        assert_eq!(size, serialize::frame(t::INFO.guid, &[0; 97]).len());
        assert_eq!(fmi2SerializedFMUstateSize(c, s, null_mut()), ERROR);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size - 1),
            ERROR
        );
        assert_eq!(fmi2SerializeFMUstate(c, s, null_mut(), size), ERROR);
        assert_eq!(fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size), OK);

        let d = stepping();
        let mut restored: *mut c_void = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, bytes.as_ptr(), size, &mut restored),
            OK
        );
        assert!(!restored.is_null());
        assert_eq!(fmi2SetFMUstate(d, restored), OK);
        assert_eq!(y(d), 6.5);
        assert_eq!(
            fmi2DeSerializeFMUstate(d, bytes.as_ptr(), size - 1, &mut restored),
            ERROR
        );

        // Freeing sets the handle to NULL; freeing NULL is a no-op; a freed one is gone.
        assert_eq!(fmi2FreeFMUstate(c, &mut s), OK);
        assert!(s.is_null());
        assert_eq!(fmi2FreeFMUstate(c, &mut s), OK);
        assert_eq!(fmi2SetFMUstate(c, first), ERROR);
        fmi2FreeInstance(c);
        fmi2FreeInstance(d);
    }
}

#[test]
#[cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]
fn refusals_and_panics_are_logged_with_their_reason_even_with_logging_off() {
    use crate::fmi::logger::tests::capturing;
    let _serial = serial();
    let (logger, environment, log) = capturing();
    let f = fmi2CallbackFunctions {
        logger: Some(logger),
        componentEnvironment: environment,
        ..callbacks()
    };
    let guid = c"{point-mass}".as_ptr();
    let refused = create(
        c"m".as_ptr(),
        abi::fmi2CoSimulation,
        c"{x}".as_ptr(),
        null(),
        &f,
    );
    assert!(refused.is_null());
    let c = create(c"m".as_ptr(), abi::fmi2CoSimulation, guid, null(), &f);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 1.0, 0), ERROR);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        assert_eq!(fmi2DoStep(c, 0.0, t::PANIC_STEP, 0), ERROR);
        fmi2FreeInstance(c);
    }
    let messages: Vec<(c_int, String)> = log
        .messages()
        .into_iter()
        .map(|(status, _, _, message)| (status, message))
        .collect();
    let error = abi::fmi2Error as c_int;
    assert_eq!(
        messages,
        [
            (
                error,
                "fmi2Instantiate: unknown GUID \"{x}\"; this library provides: PointMass {point-mass}"
                    .to_string()
            ),
            (error, "fmi2DoStep: illegal call in state Instantiated".to_string()),
            (
                error,
                "fmi2DoStep: internal error (panic: the fixture panics on a step of 77 s)"
                    .to_string()
            ),
        ]
    );
}
