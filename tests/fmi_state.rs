//! fmi2Get/Set/FreeFMUstate and fmi2(De)SerializeFMUstate: exact continuation, and rejection
//! of corrupted, truncated and foreign states (after which the instance keeps working).

mod common;

use common::*;
use suspension_fmu_host::{Fmu, FmuState, Instance, Status, StatusKind};

const BEFORE: usize = 20;
const AFTER: usize = 30;

/// Every FMU under test, each asserted to declare canGetAndSetFMUstate and
/// canSerializeFMUstate (every model of this library does: a flag turned off fails here
/// instead of silently dropping the model from these tests).
fn fmus_with_states() -> Vec<Fmu> {
    let fmus = open_all();
    for fmu in &fmus {
        let cs = fmu.description().co_simulation.as_ref().expect("CS");
        assert!(
            cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state,
            "{}: canGetAndSetFMUstate {}, canSerializeFMUstate {}",
            fmu.model_name(),
            cs.can_get_and_set_fmu_state,
            cs.can_serialize_fmu_state
        );
    }
    fmus
}

/// An instance stepped BEFORE times, its state at t1, and the reference continuation.
struct Scenario {
    instance: Instance,
    state: FmuState,
    t1: f64,
    fmu_t1: f64,
    h: f64,
    /// The outputs' bits at t1 (the last step of the run before the snapshot).
    outputs_t1: Vec<u64>,
    continuation: Vec<u64>,
}

fn scenario(fmu: &Fmu, name: &str) -> Scenario {
    let instance = initialized(fmu, name);
    let h = step_size(fmu);
    let (before, t1) = run(fmu, &instance, start_time(fmu), h, 0, BEFORE);
    let outputs_t1 = before[before.len() - real_outputs(fmu).len()..].to_vec();
    let mut state = FmuState::null();
    assert_ok(instance.get_fmu_state(&mut state), "fmi2GetFMUstate");
    // The FMU's own time at the snapshot (it may differ from t1 in the last bits).
    let (status, fmu_t1) = instance.get_real_status(StatusKind::LastSuccessfulTime);
    assert_ok(status, "fmi2GetRealStatus");
    assert!(!state.is_null(), "fmi2GetFMUstate gave NULL");
    let (continuation, _) = run(fmu, &instance, t1, h, BEFORE, AFTER);
    Scenario {
        instance,
        state,
        t1,
        fmu_t1,
        h,
        outputs_t1,
        continuation,
    }
}

/// Restores `state` in `instance` and checks that the continuation is bit-identical.
fn assert_continues(fmu: &Fmu, s: &Scenario, instance: &Instance, state: FmuState, what: &str) {
    assert_ok(instance.set_fmu_state(state), what);
    let (status, t) = instance.get_real_status(StatusKind::LastSuccessfulTime);
    assert_ok(status, "fmi2GetRealStatus");
    assert_eq!(
        t.to_bits(),
        s.fmu_t1.to_bits(),
        "{what}: time after restoring"
    );
    // The outputs are those at t1 before any step (a car's signals were computed with the
    // valve currents of the step that ended at t1, which a restore must not recompute with
    // whatever currents the instance last had).
    let (status, values) = instance.get_real(&vrs(&real_outputs(fmu)));
    assert_ok(status, "fmi2GetReal after restoring");
    let bits: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
    assert_eq!(
        bits,
        s.outputs_t1,
        "{}: {what}: outputs after restoring",
        fmu.model_name()
    );
    let (again, _) = run(fmu, instance, s.t1, s.h, BEFORE, AFTER);
    assert_eq!(again, s.continuation, "{}: {what}", fmu.model_name());
}

#[test]
fn get_and_set_fmu_state_continue_bit_identically() {
    for fmu in fmus_with_states() {
        let s = scenario(&fmu, "get/set");
        for _ in 0..3 {
            assert_continues(&fmu, &s, &s.instance, s.state, "fmi2SetFMUstate");
        }
        // fmi2GetFMUstate into an existing handle overwrites it.
        let mut state = s.state;
        assert_ok(s.instance.set_fmu_state(s.state), "back to t1");
        let (_, t2) = run(&fmu, &s.instance, s.t1, s.h, BEFORE, 5);
        assert_ok(s.instance.get_fmu_state(&mut state), "overwrite");
        assert_eq!(state, s.state, "the handle is reused");
        let (after_t2, _) = run(&fmu, &s.instance, t2, s.h, BEFORE + 5, 5);
        assert_ok(s.instance.set_fmu_state(state), "restore t2");
        assert_eq!(run(&fmu, &s.instance, t2, s.h, BEFORE + 5, 5).0, after_t2);
        // Free: the handle becomes NULL and is no longer accepted.
        let stale = state;
        assert_ok(s.instance.free_fmu_state(&mut state), "fmi2FreeFMUstate");
        assert!(state.is_null());
        assert_eq!(s.instance.set_fmu_state(stale), Status::Error);
        assert_eq!(s.instance.serialize_fmu_state(stale).0, Status::Error);
        // A state restores also from Terminated.
        let s = scenario(&fmu, "from terminated");
        assert_ok(s.instance.terminate(), "terminate");
        assert_continues(
            &fmu,
            &s,
            &s.instance,
            s.state,
            "restore after fmi2Terminate",
        );
    }
}

#[test]
fn handles_of_other_instances_and_garbage_handles_are_rejected() {
    for fmu in fmus_with_states() {
        let s = scenario(&fmu, "owner");
        let other = initialized(&fmu, "other");
        assert_eq!(other.set_fmu_state(s.state), Status::Error);
        assert_eq!(other.set_fmu_state(FmuState::null()), Status::Error);
        assert_eq!(
            other.set_fmu_state(FmuState::from_raw(0xdead_beef_usize as *mut _)),
            Status::Error
        );
        let mut foreign = s.state;
        assert_eq!(other.free_fmu_state(&mut foreign), Status::Error);
        // Both still work.
        assert_continues(&fmu, &s, &s.instance, s.state, "owner after the attempts");
        assert_ok(
            other.do_step(start_time(&fmu), s.h, true),
            "other still steps",
        );
    }
}

#[test]
fn serialized_states_continue_bit_identically_in_any_instance() {
    for fmu in fmus_with_states() {
        let s = scenario(&fmu, "serialize");
        let (status, bytes) = s.instance.serialize_fmu_state(s.state);
        assert_ok(status, "fmi2SerializeFMUstate");
        assert!(!bytes.is_empty());
        // Serializing twice gives the same bytes.
        assert_eq!(s.instance.serialize_fmu_state(s.state).1, bytes);
        // Into the same instance.
        let mut copy = FmuState::null();
        assert_ok(
            s.instance.deserialize_fmu_state(&bytes, &mut copy),
            "deserialize",
        );
        assert_continues(&fmu, &s, &s.instance, copy, "deserialized, same instance");
        // Into a fresh instance (still in Instantiated) and one that already ran.
        for fresh in [instantiated(&fmu, "fresh"), initialized(&fmu, "ran")] {
            let mut state = FmuState::null();
            assert_ok(
                fresh.deserialize_fmu_state(&bytes, &mut state),
                "deserialize",
            );
            assert_continues(&fmu, &s, &fresh, state, "deserialized, other instance");
            // Deserializing into an existing handle overwrites it.
            let mut existing = state;
            assert_ok(
                fresh.deserialize_fmu_state(&bytes, &mut existing),
                "overwrite",
            );
            assert_eq!(existing, state);
        }
    }
}

/// FNV-1a 64, the checksum of the suspension-fmu state format (written here independently).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The bytes with one GUID character changed and a valid checksum, if they are in the
/// suspension-fmu state format (magic, version, GUID length and text, payload, checksum).
fn with_altered_guid(bytes: &[u8]) -> Option<Vec<u8>> {
    if bytes.len() < 28 || &bytes[..8] != b"SFMUSTAT" {
        return None;
    }
    let guid_len = u64::from_le_bytes(bytes[12..20].try_into().ok()?) as usize;
    if guid_len == 0 || 20 + guid_len + 8 > bytes.len() {
        return None;
    }
    let mut altered = bytes.to_vec();
    altered[20] ^= 0x01;
    let body = altered.len() - 8;
    let sum = fnv1a(&altered[..body]);
    altered[body..].copy_from_slice(&sum.to_le_bytes());
    Some(altered)
}

/// `bad` is refused by fmi2DeSerializeFMUstate, into a new and into an existing handle, and
/// leaves the existing state intact.
fn assert_refused(instance: &Instance, existing: FmuState, bad: &[u8], what: &str) {
    let mut fresh = FmuState::null();
    assert_eq!(
        instance.deserialize_fmu_state(bad, &mut fresh),
        Status::Error,
        "{what}"
    );
    assert!(
        fresh.is_null(),
        "{what}: a refused state must not create a handle"
    );
    let mut target = existing;
    assert_eq!(
        instance.deserialize_fmu_state(bad, &mut target),
        Status::Error,
        "{what}"
    );
    assert_eq!(target, existing, "{what}");
}

#[test]
fn corrupted_truncated_and_foreign_states_are_refused() {
    let fmus: Vec<Fmu> = fmus_with_states();
    for fmu in &fmus {
        let s = scenario(fmu, "refuse");
        let (status, bytes) = s.instance.serialize_fmu_state(s.state);
        assert_ok(status, "serialize");
        // Every byte flipped in turn (all bits, and the lowest bit).
        for i in 0..bytes.len() {
            for mask in [0xff, 0x01] {
                let mut bad = bytes.clone();
                bad[i] ^= mask;
                assert_refused(&s.instance, s.state, &bad, &format!("byte {i} ^ {mask:#x}"));
            }
        }
        // Every truncation, and extra bytes.
        for len in 0..bytes.len() {
            assert_refused(
                &s.instance,
                s.state,
                &bytes[..len],
                &format!("length {len}"),
            );
        }
        let mut padded = bytes.clone();
        padded.push(0);
        assert_refused(&s.instance, s.state, &padded, "one extra byte");
        assert_refused(&s.instance, s.state, &[0u8; 4096], "zeros");
        // Another model's GUID (with a valid checksum).
        let altered = with_altered_guid(&bytes).expect("a state in the suspension-fmu format");
        assert_refused(&s.instance, s.state, &altered, "GUID altered");
        // The instance keeps working: the saved state still continues exactly.
        assert_continues(fmu, &s, &s.instance, s.state, "after the refused states");
    }
    // States of one model in another model's instance.
    for (a, b) in fmus.iter().zip(fmus.iter().skip(1)) {
        let sa = scenario(a, "model a");
        let (_, bytes) = sa.instance.serialize_fmu_state(sa.state);
        let ib = initialized(b, "model b");
        let mut state = FmuState::null();
        assert_eq!(ib.deserialize_fmu_state(&bytes, &mut state), Status::Error);
    }
}

/// The bytes with the payload byte at `offset` (from the payload start) set to `value` and the
/// checksum recomputed, if they are in the suspension-fmu state format.
fn with_payload_byte(bytes: &[u8], offset: usize, value: u8) -> Option<Vec<u8>> {
    if bytes.len() < 28 || &bytes[..8] != b"SFMUSTAT" {
        return None;
    }
    let guid_len = u64::from_le_bytes(bytes[12..20].try_into().ok()?) as usize;
    let payload_start = 20 + guid_len + 8;
    if payload_start + offset + 8 > bytes.len() {
        return None;
    }
    let mut forged = bytes.to_vec();
    forged[payload_start + offset] = value;
    let body = forged.len() - 8;
    let sum = fnv1a(&forged[..body]);
    forged[body..].copy_from_slice(&sum.to_le_bytes());
    Some(forged)
}

/// A well-framed state (valid checksum) that no fmi2GetFMUstate can have produced: the
/// instance's calling-sequence state is StepInProgress, StepCanceled or Fatal (values 3, 5, 8
/// of the layer's state byte, the first byte of the payload), or no state at all.
#[test]
fn forged_states_with_impossible_calling_sequence_states_are_refused() {
    for fmu in fmus_with_states() {
        let s = scenario(&fmu, "forged");
        let (_, bytes) = s.instance.serialize_fmu_state(s.state);
        for value in [3u8, 5, 8, 9, 255] {
            let forged =
                with_payload_byte(&bytes, 0, value).expect("a state in the suspension-fmu format");
            assert_refused(
                &s.instance,
                s.state,
                &forged,
                &format!("state byte {value}"),
            );
        }
        assert_continues(&fmu, &s, &s.instance, s.state, "after the forged states");
    }
}

/// A well-framed CvsaDamper state whose parameter knee_velocity is 0 (its range is
/// [0.001, 10]; fmi2SetReal refuses 0): fmi2DeSerializeFMUstate must refuse it too, or the
/// restored instance computes tanh(v / 0) and outputs NaN.
/// Payload layout (src/fmi/component/states.rs Clock::write, then CvsaDamper::write_state): 35 bytes
/// of clock, a u64 count, then 21 f64 fields of which knee_velocity is the fifth.
#[test]
fn forged_states_with_out_of_range_parameters_are_refused() {
    let fmu = open_model("CvsaDamper").expect("no CvsaDamper FMU under test");
    let s = scenario(&fmu, "forged parameter");
    let (_, bytes) = s.instance.serialize_fmu_state(s.state);
    let offset = 35 + 8 + 4 * 8;
    let mut forged = bytes.clone();
    for (k, byte) in 0.0f64.to_le_bytes().into_iter().enumerate() {
        forged = with_payload_byte(&forged, offset + k, byte).expect("suspension-fmu format");
    }
    // The forgery is exact: the original knee_velocity sits at that offset.
    let guid_len = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let at = 20 + guid_len + 8 + offset;
    assert_eq!(
        f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()),
        fmu.variable("knee_velocity")
            .unwrap()
            .start_as_f64()
            .unwrap()
    );
    let mut state = FmuState::null();
    let status = s.instance.deserialize_fmu_state(&forged, &mut state);
    if status == Status::Ok {
        assert_ok(s.instance.set_fmu_state(state), "restore the forged state");
        let (_, v) = s.instance.get_real(&[fmu.vr("knee_velocity").unwrap()]);
        let (_, force) = s.instance.get_real(&[fmu.vr("force").unwrap()]);
        panic!(
            "forged state accepted: knee_velocity = {}, force = {}",
            v[0], force[0]
        );
    }
    assert_eq!(status, Status::Error);
    assert_continues(&fmu, &s, &s.instance, s.state, "after the forged state");
}
