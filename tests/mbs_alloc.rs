//! Proves that stepping allocates nothing: a counting global allocator (the `unsafe impl` is what the
//! `GlobalAlloc` trait requires; it only forwards to the system allocator) counts allocations made
//! by this thread while counting is switched on.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use suspension_fmu::vehicle::double_a_arm::{QuarterCar, QuarterCarParams, Road};
use suspension_fmu::vehicle::road::iso8608_entry;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counted(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn stepping_does_not_allocate() {
    // Sanity check that the counter works.
    assert!(counted(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);

    let mut car =
        QuarterCar::new(&QuarterCarParams::default(), Road::External { z0: 0.0 }).unwrap();
    let n = counted(|| {
        for k in 0..500 {
            let t = car.time();
            car.set_road(0.01 * (t * 20.0).sin(), 0.2 * (t * 20.0).cos());
            let t = car.system().time();
            car.system_mut().step(t, 1e-3).unwrap();
            if k % 10 == 0 {
                std::hint::black_box(car.outputs());
            }
        }
        car.advance(0.01, 1e-3).unwrap();
    });
    assert_eq!(n, 0, "allocations while stepping (external road)");

    let road = iso8608_entry(20.0, 1, 256e-6, 1.0);
    let mut car = QuarterCar::new(&QuarterCarParams::default(), Road::Function(road)).unwrap();
    let n = counted(|| car.advance(0.5, 1e-3).unwrap());
    assert_eq!(n, 0, "allocations while stepping (ISO road function)");
}

fn mechanism(name: &str) -> suspension_fmu::mbs::System {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("mechanisms")
        .join(name);
    suspension_fmu::mbs::file::MechanismFile::load(&path)
        .unwrap()
        .build_system()
        .unwrap()
}

#[test]
fn sparse_factorisation_singular_positions_and_snapshots_do_not_allocate() {
    // 81 bodies: the block-sparse factorisation of S.
    let mut chain = mechanism("four_bar_chain_40.json");
    chain.advance(0.01, 1e-3).unwrap();
    let mut snapshot = chain.snapshot();
    let n = counted(|| {
        chain.advance(0.05, 1e-3).unwrap();
        chain.snapshot_into(&mut snapshot);
        chain.advance(0.01, 1e-3).unwrap();
        chain.restore(&snapshot).unwrap();
    });
    assert_eq!(n, 0, "allocations while stepping the sparse chain");
    // The cranks pass horizontal at about 0.13 s: stage projections and refactorisations.
    let mut singular = mechanism("four_bar_chain.json");
    let n = counted(|| singular.advance(0.3, 1e-3).unwrap());
    assert_eq!(
        n, 0,
        "allocations while stepping through singular positions"
    );
}
