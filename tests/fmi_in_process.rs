//! The C ABI called in-process (through the rlib), so that a counting global allocator sees
//! every allocation the FMU makes: fmi2DoStep and the getters/setters allocate nothing, and
//! instantiate/free cycles return every byte.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{CString, c_char, c_int, c_void};
use suspension_fmu::abi::fmi2CallbackFunctions;
use suspension_fmu::exports::fmi2Instantiate;
use suspension_fmu::fmi::ModelInfo;
use suspension_fmu::fmi::ffi;
use suspension_fmu::model_description::Causality;
use suspension_fmu::models::REGISTRY;
use suspension_fmu_host::callbacks::sfmu_host_logger;

struct CountingAllocator;

/// The tests of this file one at a time: the library's live-instance set is process-wide and
/// its table lives exactly as long as some instance does, so an instance of a concurrent test
/// would keep (and charge to this thread) the table a byte count here allocated.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

// Per thread: the FMU runs on the calling thread, and the test harness's own threads must not count.
thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    static LIVE_BYTES: Cell<i64> = const { Cell::new(0) };
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

fn live_bytes() -> i64 {
    LIVE_BYTES.with(Cell::get)
}

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        LIVE_BYTES.with(|n| n.set(n.get() + layout.size() as i64));
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BYTES.with(|n| n.set(n.get() - layout.size() as i64));
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[repr(C)]
struct HostEnvironment {
    sink: extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    sink_data: *mut c_void,
}

extern "C" fn ignore_messages(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}

struct Host {
    _env: Box<HostEnvironment>,
    callbacks: Box<fmi2CallbackFunctions>,
    name: CString,
    guid: CString,
    info: &'static ModelInfo,
}

impl Host {
    fn new(info: &'static ModelInfo) -> Self {
        let mut env = Box::new(HostEnvironment {
            sink: ignore_messages,
            sink_data: std::ptr::null_mut(),
        });
        let callbacks = Box::new(fmi2CallbackFunctions {
            // The host crate's variadic logger shim, with an environment of its layout.
            logger: Some(sfmu_host_logger),
            // The FMUs declare canNotUseMemoryManagementFunctions: NULL is allowed.
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: (&mut *env as *mut HostEnvironment).cast(),
        });
        Self {
            _env: env,
            callbacks,
            name: CString::new("in-process").unwrap(),
            guid: CString::new(info.guid).unwrap(),
            info,
        }
    }

    fn instantiate(&self) -> *mut c_void {
        // SAFETY: all pointers are valid NUL-terminated strings / a live callback struct.
        unsafe {
            fmi2Instantiate(
                self.name.as_ptr(),
                1,
                self.guid.as_ptr(),
                std::ptr::null(),
                &*self.callbacks,
                0,
                0,
            )
        }
    }

    fn initialized(&self) -> *mut c_void {
        let c = self.instantiate();
        assert!(!c.is_null());
        // SAFETY: c is a live instance.
        unsafe {
            assert_eq!(ffi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(ffi::fmi2EnterInitializationMode(c), 0);
            assert_eq!(ffi::fmi2ExitInitializationMode(c), 0);
        }
        c
    }
}

impl Host {
    fn vrs(&self, causality: Causality) -> Vec<u32> {
        let real = suspension_fmu::fmi::model::VariableKind::Real;
        let vars = self.info.variables.iter();
        vars.filter(|v| v.causality == causality && v.kind == real)
            .map(|v| v.value_reference)
            .collect()
    }
}

#[test]
fn do_step_set_and_get_allocate_nothing() {
    let _one_at_a_time = serial();
    for entry in REGISTRY {
        let host = Host::new(entry.info);
        let c = host.initialized();
        let inputs = host.vrs(Causality::Input);
        let outputs = host.vrs(Causality::Output);
        let mut u = vec![0.0; inputs.len()];
        let mut y = vec![0.0; outputs.len()];
        let before = allocations();
        let mut t = 0.0;
        for k in 0..2_000 {
            // Small signals inside every input's range: the start values plus a tiny wave.
            for (slot, &vr) in u.iter_mut().zip(&inputs) {
                let v = entry
                    .info
                    .variables
                    .iter()
                    .find(|v| v.value_reference == vr)
                    .unwrap();
                let start = match v.start {
                    suspension_fmu::fmi::model::Start::Real(x) => x,
                    _ => 0.0,
                };
                *slot = (start + 1e-3 * (k as f64 * 1e-2).sin()).clamp(v.min, v.max);
            }
            // SAFETY: arrays of the lengths given; c is live.
            unsafe {
                assert_eq!(
                    ffi::fmi2SetReal(c, inputs.as_ptr(), inputs.len(), u.as_ptr()),
                    0
                );
                assert_eq!(ffi::fmi2DoStep(c, t, 1e-3, 1), 0);
                assert_eq!(
                    ffi::fmi2GetReal(c, outputs.as_ptr(), outputs.len(), y.as_mut_ptr()),
                    0
                );
            }
            t += 1e-3;
        }
        let allocations = allocations() - before;
        assert!(
            y.iter().all(|v| v.is_finite()),
            "{}: outputs {y:?}",
            entry.info.model_name
        );
        assert_eq!(
            allocations, 0,
            "{}: 2000 set/doStep/get rounds allocated {allocations} times",
            entry.info.model_name
        );
        // SAFETY: c is live; freed once.
        unsafe { ffi::fmi2FreeInstance(c) };
    }
}

#[test]
fn instantiate_free_cycles_return_every_byte_for_every_model() {
    let _one_at_a_time = serial();
    for entry in REGISTRY {
        let host = Host::new(entry.info);
        // A Real input (an output where the model has none: FourPosterRoad) set to NaN: an error.
        let mut input = host.vrs(Causality::Input);
        input.extend(host.vrs(Causality::Output));
        let input = [*input
            .first()
            .expect("every model has a Real input or output")];
        // Warm-up: the first instance of a model creates what stays for the process; the
        // live-instance set's table goes with the last instance (none of another test is alive).
        // SAFETY: each instance is freed exactly once.
        unsafe { ffi::fmi2FreeInstance(host.initialized()) };
        let before = live_bytes();
        for _ in 0..200 {
            let c = host.initialized();
            let bad = [f64::NAN];
            let mut state: *mut c_void = std::ptr::null_mut();
            let mut size = 0usize;
            // SAFETY: c is live; arrays of the lengths given; state handle from this instance.
            unsafe {
                // A step, an error path and an FMU state on the way must not leak either.
                assert_eq!(ffi::fmi2DoStep(c, 0.0, 1e-3, 1), 0);
                assert_eq!(ffi::fmi2SetReal(c, input.as_ptr(), 1, bad.as_ptr()), 3);
                assert_eq!(ffi::fmi2GetFMUstate(c, &mut state), 0);
                assert_eq!(ffi::fmi2SerializedFMUstateSize(c, state, &mut size), 0);
                let mut bytes = vec![0u8; size];
                assert_eq!(
                    ffi::fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size),
                    0
                );
                let mut copy: *mut c_void = std::ptr::null_mut();
                assert_eq!(
                    ffi::fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), size, &mut copy),
                    0
                );
                drop(bytes);
                ffi::fmi2FreeInstance(c);
            }
        }
        let growth = live_bytes() - before;
        assert_eq!(
            growth, 0,
            "{}: 200 instantiate/step/state/free cycles kept {growth} bytes",
            entry.info.model_name
        );
    }
}

#[test]
fn stale_and_null_instances_are_rejected_without_dereferencing() {
    let _one_at_a_time = serial();
    let host = Host::new(REGISTRY[0].info);
    let c = host.initialized();
    // SAFETY: freeing once; afterwards c is stale and must only be compared, never dereferenced.
    unsafe {
        ffi::fmi2FreeInstance(c);
        assert_eq!(ffi::fmi2DoStep(c, 0.0, 1e-3, 0), 3);
        assert_eq!(ffi::fmi2DoStep(std::ptr::null_mut(), 0.0, 1e-3, 0), 3);
        ffi::fmi2FreeInstance(c);
        ffi::fmi2FreeInstance(std::ptr::null_mut());
    }
}
