//! FMU states of a [`Component`] (FMI 2.0, 2.1.8): get, set, free, serialize and deserialize,
//! and the byte form of the instance's [`Clock`].

use super::model_box::DynModel;
use super::{Clock, Component};
use crate::fmi::model::{StateReader, StateWriter, VariableKind};
use crate::fmi::{FmiError, FmiFunction, FmiResult, FmiState, serialize};
use crate::model_description::Causality;
use std::any::Any;
use std::sync::atomic::{AtomicU64, Ordering};

impl Clock {
    fn write(&self, out: &mut StateWriter) {
        out.u8(self.state as u8);
        out.f64(self.time);
        out.f64(self.start_time);
        out.bool(self.stop_time.is_some());
        out.f64(self.stop_time.unwrap_or(0.0));
        out.f64(self.last_successful_time);
        out.bool(self.dirty);
    }

    fn read(input: &mut StateReader) -> Result<Clock, String> {
        let state_byte = input.u8().map_err(|e| e.0)?;
        let state = FmiState::from_u8(state_byte)
            .filter(|s| FmiFunction::GetFmuState.allowed_in(*s) && *s != FmiState::StepCanceled)
            .ok_or_else(|| {
                format!("state byte {state_byte} is not a state in which an FMU state can be taken")
            })?;
        let time = input.f64().map_err(|e| e.0)?;
        let start_time = input.f64().map_err(|e| e.0)?;
        let has_stop = input.bool().map_err(|e| e.0)?;
        let stop = input.f64().map_err(|e| e.0)?;
        let last_successful_time = input.f64().map_err(|e| e.0)?;
        let dirty = input.bool().map_err(|e| e.0)?;
        if !(time.is_finite()
            && start_time.is_finite()
            && stop.is_finite()
            && last_successful_time.is_finite())
        {
            return Err("times in the serialized state are not finite".to_string());
        }
        Ok(Clock {
            state,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            last_successful_time,
            dirty,
        })
    }
}

/// A saved FMU state (fmi2GetFMUstate): the instance's clock and the model's state value.
pub(super) struct Snapshot {
    clock: Clock,
    model: Box<dyn Any + Send>,
}

/// Handles of FMU states are ids from this counter, never addresses: a stale or foreign handle
/// is an unknown id, not a dangling pointer.
static NEXT_SNAPSHOT_ID: AtomicU64 = AtomicU64::new(1);

impl Component {
    /// fmi2GetFMUstate: saves into `existing` if it is a state of this instance, else into a new one.
    pub fn get_fmu_state(&mut self, existing: Option<u64>) -> FmiResult<u64> {
        if let Some(id) = existing
            && let Some((_, snapshot)) = self.snapshots.iter_mut().find(|(sid, _)| *sid == id)
            && self.model.save_into(snapshot.model.as_mut())
        {
            snapshot.clock = self.clock;
            return Ok(id);
        }
        let id = NEXT_SNAPSHOT_ID.fetch_add(1, Ordering::Relaxed);
        self.snapshots.push((
            id,
            Snapshot {
                clock: self.clock,
                model: self.model.save(),
            },
        ));
        Ok(id)
    }

    fn snapshot(&self, function: &str, id: u64) -> FmiResult<&Snapshot> {
        self.snapshots
            .iter()
            .find(|(sid, _)| *sid == id)
            .map(|(_, s)| s)
            .ok_or_else(|| {
                FmiError::error(format!(
                    "{function}: FMU state {id:#x} is not a live state of this instance"
                ))
            })
    }

    /// A deserialized state must hold only values fmi2SetXXX would have accepted: every input
    /// and parameter finite and inside its declared [min, max].
    fn check_restored_values(&self, model: &dyn DynModel) -> Result<(), String> {
        for v in self.info.variables {
            if !matches!(v.causality, Causality::Input | Causality::Parameter) {
                continue;
            }
            let value = match v.kind {
                VariableKind::Real => model.get_real(v.value_reference),
                VariableKind::Integer => model.get_integer(v.value_reference).map(f64::from),
                VariableKind::Boolean | VariableKind::String => continue,
            };
            let Some(value) = value else { continue };
            if !value.is_finite() || value < v.min || value > v.max {
                return Err(format!(
                    "\"{}\" = {value} is outside [{}, {}] {}",
                    v.name, v.min, v.max, v.unit
                ));
            }
        }
        Ok(())
    }

    pub fn set_fmu_state(&mut self, id: u64) -> FmiResult {
        let index = self
            .snapshots
            .iter()
            .position(|(sid, _)| *sid == id)
            .ok_or_else(|| {
                FmiError::error(format!(
                    "fmi2SetFMUstate: FMU state {id:#x} is not a live state of this instance"
                ))
            })?;
        let snapshot = &self.snapshots[index].1;
        let clock = snapshot.clock;
        self.model
            .restore(snapshot.model.as_ref())
            .map_err(|e| FmiError::error(format!("fmi2SetFMUstate: {e}")))?;
        self.clock = clock;
        self.log_event(|| format!("fmi2SetFMUstate: restored t = {}", clock.time));
        Ok(())
    }

    pub fn free_fmu_state(&mut self, id: u64) -> FmiResult {
        let before = self.snapshots.len();
        self.snapshots.retain(|(sid, _)| *sid != id);
        if self.snapshots.len() == before {
            return Err(FmiError::error(format!(
                "fmi2FreeFMUstate: FMU state {id:#x} is not a live state of this instance"
            )));
        }
        Ok(())
    }

    pub fn serialize_fmu_state(&self, function: &str, id: u64) -> FmiResult<Vec<u8>> {
        let snapshot = self.snapshot(function, id)?;
        let mut payload = StateWriter::default();
        snapshot.clock.write(&mut payload);
        self.model
            .write_state(snapshot.model.as_ref(), &mut payload);
        Ok(serialize::frame(self.info.guid, &payload.bytes))
    }

    /// fmi2DeSerializeFMUstate: checks everything before it creates (or overwrites) a state.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8], existing: Option<u64>) -> FmiResult<u64> {
        const F: &str = "fmi2DeSerializeFMUstate";
        let payload = serialize::unframe(self.info.guid, bytes)
            .map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        let mut reader = StateReader::new(payload);
        let clock = Clock::read(&mut reader).map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        let model = self
            .model
            .read_state(&mut reader)
            .map_err(|e| FmiError::error(format!("{F}: {}", e.0)))?;
        reader
            .finish()
            .map_err(|e| FmiError::error(format!("{F}: {}", e.0)))?;
        // Check the values in a scratch copy: deserializing must not change the instance.
        let mut scratch = self.model.clone_box();
        scratch
            .restore(model.as_ref())
            .map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        self.check_restored_values(scratch.as_ref())
            .map_err(|e| FmiError::error(format!("{F}: {e}")))?;
        if let Some(id) = existing
            && let Some((_, snapshot)) = self.snapshots.iter_mut().find(|(sid, _)| *sid == id)
        {
            *snapshot = Snapshot { clock, model };
            return Ok(id);
        }
        let id = NEXT_SNAPSHOT_ID.fetch_add(1, Ordering::Relaxed);
        self.snapshots.push((id, Snapshot { clock, model }));
        Ok(id)
    }
}

#[cfg(test)]
mod tests {
    use crate::fmi::model::StateWriter;
    use crate::fmi::test_model::{self as t, instance, stepping};
    use crate::fmi::{Component, FmiState, serialize};

    fn real(c: &mut Component, vr: u32) -> f64 {
        let mut out = [f64::NAN];
        c.get_real(&[vr], &mut out).unwrap();
        out[0]
    }

    /// The serialized payload of `id` (clock, then the model), for editing.
    fn payload(c: &Component, id: u64) -> Vec<u8> {
        let bytes = c.serialize_fmu_state("test", id).unwrap();
        serialize::unframe(t::INFO.guid, &bytes).unwrap().to_vec()
    }

    /// The payload of a state of a fresh instance in StepComplete at t = 0.
    fn good_payload() -> Vec<u8> {
        let mut c = stepping(0.0);
        let id = c.get_fmu_state(None).unwrap();
        payload(&c, id)
    }

    fn framed(payload: &[u8]) -> Vec<u8> {
        serialize::frame(t::INFO.guid, payload)
    }

    #[test]
    fn each_state_restores_its_own_clock_and_values() {
        let mut c = stepping(1.0);
        let a = c.get_fmu_state(None).unwrap();
        c.set_real(&[t::U], &[4.0]).unwrap();
        c.do_step(1.0, 0.5).unwrap();
        let b = c.get_fmu_state(None).unwrap();
        assert_ne!(a, b);
        c.set_fmu_state(a).unwrap();
        assert_eq!(
            (c.time(), real(&mut c, t::Z), real(&mut c, t::U)),
            (1.0, 0.25, 0.0)
        );
        c.set_fmu_state(b).unwrap();
        assert_eq!(
            (c.time(), real(&mut c, t::Z), real(&mut c, t::U)),
            (1.5, 2.25, 4.0)
        );
        assert!(c.set_fmu_state(b + 1000).is_err());
    }

    #[test]
    fn taking_a_state_into_an_existing_one_overwrites_that_one_only() {
        let mut c = stepping(0.0);
        let a = c.get_fmu_state(None).unwrap();
        let b = c.get_fmu_state(None).unwrap();
        c.set_real(&[t::U], &[4.0]).unwrap();
        assert_eq!(c.get_fmu_state(Some(b)), Ok(b));
        c.set_fmu_state(a).unwrap();
        assert_eq!(real(&mut c, t::U), 0.0);
        c.set_fmu_state(b).unwrap();
        assert_eq!(real(&mut c, t::U), 4.0);
        // A handle this instance does not know gives a new state.
        let other = stepping(0.0).get_fmu_state(None).unwrap();
        let new = c.get_fmu_state(Some(other)).unwrap();
        assert!(![a, b, other].contains(&new));
    }

    #[test]
    fn a_state_that_cannot_be_realised_leaves_the_instance_unchanged() {
        let mut c = instance();
        c.set_string(&[0], &[t::UNREALISABLE]).unwrap();
        let s = c.get_fmu_state(None).unwrap();
        c.set_string(&[0], &["b"]).unwrap();
        c.set_real(&[t::U], &[1.0]).unwrap();
        let e = c.set_fmu_state(s).unwrap_err();
        assert!(e.message.contains("cannot be realised"), "{e:?}");
        c.enter_initialization_mode().unwrap();
        assert_eq!(real(&mut c, t::U), 1.0);
    }

    #[test]
    fn freeing_a_state_frees_that_one() {
        let mut c = stepping(0.0);
        let a = c.get_fmu_state(None).unwrap();
        let b = c.get_fmu_state(None).unwrap();
        c.free_fmu_state(a).unwrap();
        assert!(c.set_fmu_state(a).is_err());
        assert!(c.free_fmu_state(a).is_err(), "freed twice");
        c.set_fmu_state(b).unwrap();
    }

    #[test]
    fn a_serialized_state_comes_back_as_it_was() {
        let mut c = stepping(2.0);
        c.set_real(&[t::U, t::GAIN], &[3.0, -2.0]).unwrap();
        c.do_step(2.0, 0.25).unwrap();
        let a = c.get_fmu_state(None).unwrap();
        let b = c.get_fmu_state(None).unwrap();
        // Another state first, so that the one serialized is found by its id.
        c.set_real(&[t::U], &[-1.0]).unwrap();
        c.get_fmu_state(Some(a)).unwrap();
        let bytes = c.serialize_fmu_state("test", b).unwrap();
        // Clock (35 bytes: state, 4 times, 2 flags) and the fixture's model state.
        assert_eq!(payload(&c, b).len(), 35 + (8 + 5 * 8) + 4 + 1 + 8 + 1);
        let mut fresh = instance();
        let restored = fresh.deserialize_fmu_state(&bytes, None).unwrap();
        fresh.set_fmu_state(restored).unwrap();
        assert_eq!(fresh.state(), FmiState::StepComplete);
        assert_eq!(fresh.time(), 2.25);
        // x = 0.25 + 3 * 0.25; y = -2 * 3 + 2 x + 3 + 1.
        assert_eq!(real(&mut fresh, t::Z), 1.0);
        assert_eq!(real(&mut fresh, t::Y), 0.0);
        assert!(fresh.serialize_fmu_state("test", restored + 1000).is_err());
    }

    #[test]
    fn deserializing_into_an_existing_state_overwrites_that_one_only() {
        let mut c = stepping(0.0);
        c.set_real(&[t::U], &[4.0]).unwrap();
        let taken = c.get_fmu_state(None).unwrap();
        let bytes = c.serialize_fmu_state("test", taken).unwrap();
        c.set_real(&[t::U], &[0.0]).unwrap();
        let a = c.get_fmu_state(None).unwrap();
        let b = c.get_fmu_state(None).unwrap();
        assert_eq!(c.deserialize_fmu_state(&bytes, Some(b)), Ok(b));
        c.set_fmu_state(a).unwrap();
        assert_eq!(real(&mut c, t::U), 0.0);
        c.set_fmu_state(b).unwrap();
        assert_eq!(real(&mut c, t::U), 4.0);
        let new = c.deserialize_fmu_state(&bytes, Some(b + 1000)).unwrap();
        assert!(![a, b].contains(&new));
    }

    #[test]
    fn a_state_byte_must_be_one_in_which_a_state_can_be_taken() {
        let good = good_payload();
        // FMI 2.0 CS state table: fmi2GetFMUstate is not allowed in StepInProgress (3) nor
        // Fatal (8); StepCanceled (5) cannot hold after a synchronous step; 9 is no state.
        for byte in [3u8, 5, 8, 9] {
            let mut p = good.clone();
            p[0] = byte;
            let mut c = stepping(0.0);
            assert!(
                c.deserialize_fmu_state(&framed(&p), None).is_err(),
                "{byte}"
            );
        }
        for byte in [0u8, 1, 2, 4, 6, 7] {
            let mut p = good.clone();
            p[0] = byte;
            let mut c = stepping(0.0);
            let id = c.deserialize_fmu_state(&framed(&p), None).unwrap();
            c.set_fmu_state(id).unwrap();
            assert_eq!(c.state() as u8, byte);
        }
    }

    #[test]
    fn every_time_of_a_serialized_state_must_be_finite() {
        let good = good_payload();
        // time at byte 1, startTime 9, stopTime 18 (after its flag), last successful time 26.
        for offset in [1, 9, 18, 26] {
            for bad in [f64::NAN, f64::INFINITY] {
                let mut p = good.clone();
                p[offset..offset + 8].copy_from_slice(&bad.to_le_bytes());
                let mut c = stepping(0.0);
                assert!(
                    c.deserialize_fmu_state(&framed(&p), None).is_err(),
                    "{offset}"
                );
            }
        }
    }

    #[test]
    fn a_serialized_state_holds_only_values_the_setters_accept() {
        let good = good_payload();
        // The fixture's state after the clock: 5 Reals (k, gain, u, x, y), then n.
        let k_at = 35 + 8;
        let n_at = 35 + 8 + 5 * 8;
        let with_k = |k: f64| {
            let mut p = good.clone();
            p[k_at..k_at + 8].copy_from_slice(&k.to_le_bytes());
            framed(&p)
        };
        for k in [0.4, 10.5, f64::NAN, -f64::INFINITY] {
            let mut c = stepping(0.0);
            let e = c.deserialize_fmu_state(&with_k(k), None).unwrap_err();
            assert!(e.message.contains("\"k\""), "{k}: {e:?}");
        }
        for k in [0.5, 10.0] {
            let mut c = stepping(0.0);
            assert!(c.deserialize_fmu_state(&with_k(k), None).is_ok(), "{k}");
        }
        // The Integer parameter n in [1, 7].
        let mut p = good.clone();
        p[n_at..n_at + 4].copy_from_slice(&8i32.to_le_bytes());
        assert!(
            stepping(0.0)
                .deserialize_fmu_state(&framed(&p), None)
                .is_err()
        );
        // A local (x) is not checked: any finite value of the model's state is its own.
        let mut p = good.clone();
        let x_at = k_at + 3 * 8;
        p[x_at..x_at + 8].copy_from_slice(&1e300f64.to_le_bytes());
        assert!(
            stepping(0.0)
                .deserialize_fmu_state(&framed(&p), None)
                .is_ok()
        );
        // A refused state changed nothing.
        let mut c = stepping(0.0);
        assert!(c.deserialize_fmu_state(&with_k(11.0), None).is_err());
        assert!(c.snapshots.is_empty());
        assert_eq!(real(&mut c, t::K), 2.0);
    }

    #[test]
    fn trailing_or_missing_bytes_are_refused() {
        let good = good_payload();
        let mut longer = good.clone();
        longer.push(0);
        assert!(
            stepping(0.0)
                .deserialize_fmu_state(&framed(&longer), None)
                .is_err()
        );
        assert!(
            stepping(0.0)
                .deserialize_fmu_state(&framed(&good[..good.len() - 1]), None)
                .is_err()
        );
        let mut clock_only = StateWriter::default();
        clock_only.u8(2);
        assert!(
            stepping(0.0)
                .deserialize_fmu_state(&framed(&clock_only.bytes), None)
                .is_err()
        );
    }
}
