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
