//! 1000 instantiate/free cycles, normal and ending in errors, leave the resident memory flat.
//! A file of its own: it must be the only test in its process for the RSS to mean anything.

mod common;

use common::*;
use suspension_fmu_host::{Fmu, FmuState, Status};

/// One life cycle that touches every kind of allocation: instance, log, FMU states,
/// serialized bytes, refused calls and (where a recipe exists) the Error state.
fn cycle(fmu: &Fmu, n: usize) {
    let instance = initialized(fmu, "memory");
    step_once(fmu, &instance, start_time(fmu), step_size(fmu), n);
    let mut state = FmuState::null();
    assert_ok(instance.get_fmu_state(&mut state), "get state");
    let (_, bytes) = instance.serialize_fmu_state(state);
    let mut copy = FmuState::null();
    instance.deserialize_fmu_state(&bytes, &mut copy);
    assert_eq!(
        instance.deserialize_fmu_state(&bytes[..bytes.len() / 2], &mut copy),
        Status::Error
    );
    // Errors: illegal call, NaN, unknown reference, unknown log category.
    assert_eq!(instance.enter_initialization_mode(), Status::Error);
    let input = vrs(&real_inputs(fmu));
    if let Some(&vr) = input.first() {
        assert_eq!(instance.set_real(&[vr], &[f64::NAN]), Status::Error);
    }
    assert_eq!(instance.get_real(&[unknown_vr(fmu)]).0, Status::Error);
    assert_eq!(
        instance.set_debug_logging(true, &["no such category"]),
        Status::Error
    );
    // The states are left for fmi2FreeInstance to free.
    drop(instance);
    // A failed instantiation.
    let mut args = fmu.instantiate_args("wrong guid", false);
    args.guid = Some("{not the guid}".to_string());
    assert!(fmu.instantiate_raw(&args).is_none());
    // An instance that ends in the Error state.
    drop(instance_in(fmu, Reachable::Error, "error state"));
}

#[test]
fn a_thousand_instantiate_free_cycles_do_not_grow_memory() {
    for fmu in open_all() {
        for n in 0..200 {
            cycle(&fmu, n);
        }
        let before = rss_kib();
        for n in 0..1000 {
            cycle(&fmu, n);
        }
        let after = rss_kib();
        let growth = after.saturating_sub(before);
        eprintln!("{}: RSS {before} KiB -> {after} KiB", fmu.model_name());
        // The resident set grows in pages and the allocator keeps freed memory, so this bound
        // sees only leaks of some hundred bytes per cycle and more; the exact count of every
        // byte, for every model, is tests/fmi_in_process.rs.
        assert!(
            growth < 300,
            "{}: RSS grew by {growth} KiB over 1000 cycles",
            fmu.model_name()
        );
    }
}
