//! Runs a sequence of [`Call`]s on one packed FMU through its C functions and checks every
//! result against the [`Shadow`] of the instance it targets:
//! - the status is the one the calling-sequence table and the argument checks demand (where the
//!   model decides, as for a failing initialization or a discarded step, one of the statuses
//!   the standard allows, and the state the instance is in afterwards is probed);
//! - every Real returned with fmi2OK or fmi2Warning is finite, and inputs and parameters read
//!   back exactly as last set;
//! - every fmi2Error of a live instance is logged;
//! - at the end, fmi2Reset works on every instance and a normal run follows.
//!
//! This file holds the bench, the instances and the dispatch; the checks of each family of
//! calls are in [`lifecycle`] (instantiation, set-up, initialization, reset), [`values`]
//! (getters, setters, derivatives), [`states`] (FMU states) and [`stepping`] (fmi2DoStep and
//! the status queries).
mod lifecycle;
mod states;
mod stepping;
mod values;

use super::calls::*;
use super::shadow::*;
use crate::common::Reachable;
use crate::common::calling_sequence::{F, standard_allows};
use std::ffi::{c_uint, c_void};
use suspension_fmu::model_description::VariableType;
use suspension_fmu_host::{Fmu, Instance, Status};

const SLOTS: usize = 4;

/// An instance of another FMU (another loaded library), a state of it and its bytes.
pub struct Foreign {
    pub instance: Instance,
    pub handle: usize,
    pub blob: Vec<u8>,
    pub model: usize,
    pub snapshot: Snapshot,
}

/// Every packed FMU and what the driver knows of each.
pub struct Bench {
    pub fmus: Vec<Fmu>,
    pub facts: Vec<ModelFacts>,
    foreign: Vec<Option<Foreign>>,
}

impl Bench {
    pub fn new(fmus: Vec<Fmu>) -> Self {
        let facts: Vec<ModelFacts> = fmus
            .iter()
            .map(|f| ModelFacts::new(f.description()))
            .collect();
        let foreign = (0..fmus.len())
            .map(|k| {
                let other = (k + 1) % fmus.len();
                (other != k).then(|| foreign_kit(&fmus[other], other, &facts[other]))
            })
            .collect();
        Self {
            fmus,
            facts,
            foreign,
        }
    }
}

fn foreign_kit(fmu: &Fmu, model: usize, facts: &ModelFacts) -> Foreign {
    let instance = fmu.instantiate("foreign", false).expect("instantiate");
    assert_eq!(instance.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(instance.enter_initialization_mode(), Status::Ok);
    assert_eq!(instance.exit_initialization_mode(), Status::Ok);
    let mut state = suspension_fmu_host::FmuState::null();
    assert_eq!(instance.get_fmu_state(&mut state), Status::Ok);
    let (status, blob) = instance.serialize_fmu_state(state);
    assert_eq!(status, Status::Ok);
    let mut snapshot = Snapshot::instantiated(facts);
    snapshot.state = Reachable::StepComplete;
    Foreign {
        instance,
        handle: state.as_raw() as usize,
        blob,
        model,
        snapshot,
    }
}

struct Slot {
    instance: Instance,
    shadow: Shadow,
}

/// A serialized state the run produced, with the model and state it holds.
struct Blob {
    bytes: Vec<u8>,
    model: usize,
    snapshot: Snapshot,
}

/// One run of a sequence on the FMU `primary` of a [`Bench`].
pub struct World<'a> {
    bench: &'a Bench,
    primary: usize,
    slots: Vec<Option<Slot>>,
    stale: Vec<usize>,
    seen: Vec<usize>,
    blobs: Vec<Blob>,
    /// fmi2 calls made.
    pub calls: u64,
}

type Check = Result<(), String>;

fn fail<T>(message: String) -> Result<T, String> {
    Err(message)
}

fn expect(got: Status, allowed: &[Status], what: &str) -> Check {
    if allowed.contains(&got) {
        Ok(())
    } else {
        fail(format!(
            "{what}: returned {got}, expected one of {allowed:?}"
        ))
    }
}

fn raw(status: c_uint) -> Status {
    Status::from_raw(status)
}

fn ptr_or_null<T>(values: &[T], null: bool) -> *const T {
    if null {
        std::ptr::null()
    } else {
        values.as_ptr()
    }
}

/// `value` as an out-pointer argument, or NULL.
fn out_or_null<T>(value: &mut T, null: bool) -> *mut T {
    if null { std::ptr::null_mut() } else { value }
}

/// `values` as an out-array argument, or NULL.
fn out_array_or_null<T>(values: &mut [T], null: bool) -> *mut T {
    if null {
        std::ptr::null_mut()
    } else {
        values.as_mut_ptr()
    }
}

/// A call that is not allowed on what it targets must return fmi2Error.
fn refused(status: Status) -> Result<Status, String> {
    expect(status, &[Status::Error], "refused call")?;
    Ok(status)
}

/// Where an instance function goes: the pointer, the slot it is live in, and whether the
/// standard allows the function in that instance's state.
#[derive(Clone, Copy)]
struct Site {
    c: *mut c_void,
    slot: Option<usize>,
    allowed: bool,
}

impl Site {
    /// The slot of a call the state allowed (an allowed call has a live instance).
    fn live(&self) -> usize {
        self.slot.expect("an allowed call targets a live slot")
    }
}

/// The call of the shared calling-sequence table.
fn function_of(call: &Call) -> Option<F> {
    Some(match call {
        Call::Instantiate { .. } | Call::Initialize { .. } | Call::FreeInstance(_) => return None,
        Call::SetDebugLogging { .. } => F::SetDebugLogging,
        Call::SetupExperiment { .. } => F::SetupExperiment,
        Call::EnterInitializationMode(_) => F::EnterInitializationMode,
        Call::ExitInitializationMode(_) => F::ExitInitializationMode,
        Call::Terminate(_) => F::Terminate,
        Call::Reset(_) => F::Reset,
        Call::GetReal(..) => F::GetReal,
        Call::GetInteger(..) => F::GetInteger,
        Call::GetBoolean(..) => F::GetBoolean,
        Call::GetString(..) => F::GetString,
        Call::SetReal(..) => F::SetReal,
        Call::SetInteger(..) => F::SetInteger,
        Call::SetBoolean(..) => F::SetBoolean,
        Call::SetString(..) => F::SetString,
        Call::GetFmuState { .. } => F::GetFmuState,
        Call::SetFmuState(..) => F::SetFmuState,
        Call::FreeFmuState { .. } => F::FreeFmuState,
        Call::SerializedFmuStateSize { .. } => F::SerializedFmuStateSize,
        Call::SerializeFmuState(..) => F::SerializeFmuState,
        Call::DeSerializeFmuState { .. } => F::DeSerializeFmuState,
        Call::GetDirectionalDerivative { .. } => F::GetDirectionalDerivative,
        Call::SetRealInputDerivatives(..) => F::SetRealInputDerivatives,
        Call::GetRealOutputDerivatives(..) => F::GetRealOutputDerivatives,
        Call::DoStep { .. } => F::DoStep,
        Call::CancelStep(_) => F::CancelStep,
        Call::GetStatus { which, .. } => match which % 5 {
            0 => F::GetStatus,
            1 => F::GetRealStatus,
            2 => F::GetIntegerStatus,
            3 => F::GetBooleanStatus,
            _ => F::GetStringStatus,
        },
    })
}

fn target_of(call: &Call) -> Option<&Target> {
    match call {
        Call::Instantiate { .. } | Call::Initialize { .. } => None,
        Call::FreeInstance(t)
        | Call::EnterInitializationMode(t)
        | Call::ExitInitializationMode(t)
        | Call::Terminate(t)
        | Call::Reset(t)
        | Call::GetReal(t, _)
        | Call::GetInteger(t, _)
        | Call::GetBoolean(t, _)
        | Call::GetString(t, _)
        | Call::SetReal(t, ..)
        | Call::SetInteger(t, ..)
        | Call::SetBoolean(t, ..)
        | Call::SetString(t, _)
        | Call::SetFmuState(t, _)
        | Call::SerializeFmuState(t, ..)
        | Call::SetRealInputDerivatives(t, _)
        | Call::GetRealOutputDerivatives(t, _)
        | Call::CancelStep(t) => Some(t),
        Call::SetDebugLogging { target, .. }
        | Call::SetupExperiment { target, .. }
        | Call::GetFmuState { target, .. }
        | Call::FreeFmuState { target, .. }
        | Call::SerializedFmuStateSize { target, .. }
        | Call::DeSerializeFmuState { target, .. }
        | Call::GetDirectionalDerivative { target, .. }
        | Call::DoStep { target, .. }
        | Call::GetStatus { target, .. } => Some(target),
    }
}

impl<'a> World<'a> {
    pub fn new(bench: &'a Bench, primary: usize) -> Self {
        Self {
            bench,
            primary,
            slots: (0..SLOTS).map(|_| None).collect(),
            stale: Vec::new(),
            seen: Vec::new(),
            blobs: Vec::new(),
            calls: 0,
        }
    }

    fn fmu(&self) -> &'a Fmu {
        let bench: &'a Bench = self.bench;
        &bench.fmus[self.primary]
    }

    fn api(&self) -> &'a suspension_fmu_host::api::Api {
        self.fmu().api()
    }

    fn foreign(&self) -> Option<&'a Foreign> {
        let bench: &'a Bench = self.bench;
        bench.foreign[self.primary].as_ref()
    }

    /// The pointer a target stands for and the slot it is live in.
    fn resolve(&self, target: &Target) -> (*mut c_void, Option<usize>) {
        let pointer = match *target {
            Target::Slot(k) => match &self.slots[usize::from(k) % SLOTS] {
                Some(slot) => slot.instance.raw(),
                None => std::ptr::null_mut(),
            },
            Target::Stale(k) => {
                if self.stale.is_empty() {
                    std::ptr::null_mut()
                } else {
                    self.stale[usize::from(k) % self.stale.len()] as *mut c_void
                }
            }
            Target::Null => std::ptr::null_mut(),
            Target::Foreign => self
                .foreign()
                .map_or(std::ptr::null_mut(), |f| f.instance.raw()),
            Target::Garbage(x) => (8 + 8 * (usize::from(x) % 500)) as *mut c_void,
        };
        let slot = self
            .slots
            .iter()
            .position(|s| s.as_ref().is_some_and(|s| s.instance.raw() == pointer));
        (pointer, slot.filter(|_| !pointer.is_null()))
    }

    fn state_handle(&self, arg: &StateArg) -> usize {
        match *arg {
            StateArg::Null => 0,
            StateArg::Seen(k) => {
                if self.seen.is_empty() {
                    0
                } else {
                    self.seen[usize::from(k) % self.seen.len()]
                }
            }
            StateArg::Foreign => self.foreign().map_or(0, |f| f.handle),
            StateArg::Garbage(x) => x as usize,
        }
    }

    fn facts_of(&self, slot: Option<usize>) -> &'a ModelFacts {
        let model = slot
            .and_then(|k| self.slots[k].as_ref())
            .map_or(self.primary, |s| s.shadow.model);
        let bench: &'a Bench = self.bench;
        &bench.facts[model]
    }

    fn shadow(&mut self, slot: usize) -> &mut Shadow {
        &mut self.slots[slot].as_mut().expect("live slot").shadow
    }

    /// Runs every call, then resets and reruns every instance left; the first broken
    /// invariant, with the index of its call.
    pub fn run(&mut self, sequence: &[Call]) -> Check {
        for (index, call) in sequence.iter().enumerate() {
            self.step(call)
                .map_err(|e| format!("call {index} ({call:?}): {e}"))?;
        }
        self.finish()
    }

    fn step(&mut self, call: &Call) -> Check {
        match call {
            Call::Instantiate {
                name,
                fmu_type,
                guid,
                resources,
                callbacks,
                logging,
            } => self.instantiate(name, *fmu_type, guid, *resources, callbacks, *logging),
            Call::Initialize { stop } => self.initialize(*stop),
            Call::FreeInstance(target) => {
                let (pointer, slot) = self.resolve(target);
                match slot {
                    Some(k) => {
                        // Dropping the host's instance calls fmi2FreeInstance.
                        self.slots[k] = None;
                        self.stale.push(pointer as usize);
                    }
                    // SAFETY: a pointer that is no live instance: the FMU must ignore it.
                    None => unsafe { (self.api().free_instance)(pointer) },
                }
                self.calls += 1;
                Ok(())
            }
            _ => {
                let target = target_of(call).expect("an instance function");
                let (pointer, slot) = self.resolve(target);
                let status = self.instance_call(call, pointer, slot)?;
                self.calls += 1;
                let Some(k) = slot else {
                    return expect(status, &[Status::Error], "a call on no live instance");
                };
                let slot = self.slots[k].as_ref().expect("live");
                let log = slot.instance.log();
                slot.instance.clear_log();
                if status == Status::Error && !log.iter().any(|r| r.status == Status::Error) {
                    return fail("fmi2Error without a logged reason".to_string());
                }
                Ok(())
            }
        }
    }

    /// The instance functions: makes the call and checks it; returns the status.
    /// The instance functions: makes the call and checks it; returns the status.
    fn instance_call(
        &mut self,
        call: &Call,
        c: *mut c_void,
        slot: Option<usize>,
    ) -> Result<Status, String> {
        let function = function_of(call).expect("instance function");
        let state = slot.map(|k| self.slots[k].as_ref().unwrap().shadow.now.state);
        let at = Site {
            c,
            slot,
            allowed: state.is_some_and(|s| standard_allows(function, s)),
        };
        match call {
            Call::SetDebugLogging {
                on,
                categories,
                null_array,
                ..
            } => self.set_debug_logging(at, *on, categories, *null_array),
            Call::SetupExperiment {
                tolerance,
                start,
                stop,
                ..
            } => self.setup_experiment(at, tolerance.as_ref(), start, stop.as_ref()),
            Call::EnterInitializationMode(_) | Call::Terminate(_) | Call::Reset(_) => {
                self.life_cycle(at, call)
            }
            Call::ExitInitializationMode(_) => self.exit_initialization_mode(at),
            Call::GetReal(_, refs) => self.get_numbers(at, VariableType::Real, refs),
            Call::GetInteger(_, refs) => self.get_numbers(at, VariableType::Integer, refs),
            Call::GetBoolean(_, refs) => self.get_numbers(at, VariableType::Boolean, refs),
            Call::GetString(_, refs) => self.get_string(at, refs),
            Call::SetReal(_, refs, values) => self.set_real(at, refs, values),
            Call::SetInteger(_, refs, values) => {
                self.set_integers(at, VariableType::Integer, refs, values)
            }
            Call::SetBoolean(_, refs, values) => {
                self.set_integers(at, VariableType::Boolean, refs, values)
            }
            Call::SetString(_, refs) => self.set_string(at, refs),
            Call::GetFmuState {
                into, null_pointer, ..
            } => self.get_fmu_state(at, into, *null_pointer),
            Call::SetFmuState(_, state) => self.set_fmu_state(at, state),
            Call::FreeFmuState {
                state,
                null_pointer,
                ..
            } => self.free_fmu_state(at, state, *null_pointer),
            Call::SerializedFmuStateSize {
                state, null_size, ..
            } => self.serialized_size(at, state, *null_size),
            Call::SerializeFmuState(_, state, buffer) => self.serialize(at, state, buffer),
            Call::DeSerializeFmuState {
                bytes,
                into,
                null_pointer,
                ..
            } => self.deserialize(at, bytes, into, *null_pointer),
            Call::GetDirectionalDerivative {
                unknowns,
                knowns,
                seeds,
                ..
            } => self.directional_derivative(at, unknowns, knowns, seeds),
            Call::SetRealInputDerivatives(_, refs) => self.io_derivatives(at, refs, true),
            Call::GetRealOutputDerivatives(_, refs) => self.io_derivatives(at, refs, false),
            Call::DoStep { point, step, .. } => self.do_step(at, point, step),
            Call::CancelStep(_) => {
                // SAFETY: the instance is the only argument.
                refused(raw(unsafe { (self.api().cancel_step)(c) }))
            }
            Call::GetStatus {
                kind, null_value, ..
            } => self.get_status(at, function, *kind, *null_value),
            Call::Instantiate { .. } | Call::Initialize { .. } | Call::FreeInstance(_) => {
                unreachable!("not an instance function")
            }
        }
    }

    fn free_slot(&self) -> Option<usize> {
        self.slots.iter().position(Option::is_none)
    }

    /// Every instance left: fmi2Reset must work whatever happened, and a normal run follows.
    fn finish(&mut self) -> Check {
        for k in 0..SLOTS {
            let Some(slot) = self.slots[k].take() else {
                continue;
            };
            let i = &slot.instance;
            let what = |call: &str| format!("after the sequence, {call}");
            expect(i.reset(), &[Status::Ok], &what("fmi2Reset"))?;
            expect(
                i.setup_experiment(None, 0.0, None),
                &[Status::Ok],
                &what("setup"),
            )?;
            expect(i.enter_initialization_mode(), &[Status::Ok], &what("enter"))?;
            expect(i.exit_initialization_mode(), &[Status::Ok], &what("exit"))?;
            expect(
                i.do_step(0.0, 1e-3, true),
                &[Status::Ok],
                &what("fmi2DoStep"),
            )?;
            let facts = &self.bench.facts[slot.shadow.model];
            let outputs: Vec<u32> = facts
                .of_type(VariableType::Real)
                .iter()
                .map(|v| v.value_reference)
                .collect();
            let (status, values) = i.get_real(&outputs);
            expect(status, &[Status::Ok], &what("fmi2GetReal"))?;
            if values.iter().any(|v| !v.is_finite()) {
                return fail(what(&format!("non-finite values {values:?}")));
            }
            self.calls += 6;
        }
        Ok(())
    }
}
