//! Runs a sequence of [`Call`]s on one packed FMU through its C functions and checks every
//! result against the [`Shadow`] of the instance it targets:
//! - the status is the one the calling-sequence table and the argument checks demand (where the
//!   model decides, as for a failing initialization or a discarded step, one of the statuses
//!   the standard allows, and the state the instance is in afterwards is probed);
//! - every Real returned with fmi2OK or fmi2Warning is finite, and inputs and parameters read
//!   back exactly as last set;
//! - every fmi2Error of a live instance is logged;
//! - at the end, fmi2Reset works on every instance and a normal run follows.
use super::calls::*;
use super::shadow::*;
use crate::common::Reachable;
use crate::common::calling_sequence::{F, standard_allows};
use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use suspension_fmu::model_description::{ScalarVariable, VariableType};
use suspension_fmu_host::{CallbackSet, Fmu, FmuType, Instance, InstantiateArgs, Log, Status};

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

fn time_value(arg: &TimeArg) -> f64 {
    match *arg {
        TimeArg::Value(x) => x,
        TimeArg::Nan => f64::NAN,
        TimeArg::Inf => f64::INFINITY,
        TimeArg::NegInf => f64::NEG_INFINITY,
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
    fn instance_call(
        &mut self,
        call: &Call,
        c: *mut c_void,
        slot: Option<usize>,
    ) -> Result<Status, String> {
        let function = function_of(call).expect("instance function");
        let state = slot.map(|k| self.slots[k].as_ref().unwrap().shadow.now.state);
        let allowed = state.is_some_and(|s| standard_allows(function, s));
        let api = self.api();
        let facts = self.facts_of(slot);
        // The status the call must return when the instance is not live or the state forbids it.
        let refused = |status: Status| -> Result<Status, String> {
            expect(status, &[Status::Error], "refused call")?;
            Ok(status)
        };
        match call {
            Call::SetDebugLogging {
                on,
                categories,
                null_array,
                ..
            } => {
                let names: Vec<Option<CString>> = categories
                    .iter()
                    .map(|c| match c {
                        CategoryArg::Declared(k) if !facts.categories.is_empty() => Some(
                            CString::new(
                                facts.categories[usize::from(*k) % facts.categories.len()].as_str(),
                            )
                            .unwrap(),
                        ),
                        CategoryArg::NullString => None,
                        _ => Some(CString::new("noSuchCategory").unwrap()),
                    })
                    .collect();
                let pointers: Vec<*const c_char> = names
                    .iter()
                    .map(|n| n.as_ref().map_or(std::ptr::null(), |n| n.as_ptr()))
                    .collect();
                // SAFETY: arrays of the lengths given (or NULL).
                let status = raw(unsafe {
                    (api.set_debug_logging)(
                        c,
                        *on,
                        pointers.len(),
                        ptr_or_null(&pointers, *null_array),
                    )
                });
                if !allowed {
                    return refused(status);
                }
                let valid = (!*null_array || pointers.is_empty())
                    && categories.iter().all(|c| match c {
                        CategoryArg::Declared(_) => !facts.categories.is_empty(),
                        _ => false,
                    });
                let want = if valid { Status::Ok } else { Status::Error };
                expect(status, &[want], "fmi2SetDebugLogging")?;
                Ok(status)
            }
            Call::SetupExperiment {
                tolerance,
                start,
                stop,
                ..
            } => {
                let tol = tolerance.as_ref().map(time_value);
                let start = time_value(start);
                // The stop time is relative to the start (a negative offset is a bad stop time).
                let stop = stop.as_ref().map(|s| start + time_value(s));
                // SAFETY: plain values.
                let status = raw(unsafe {
                    (api.setup_experiment)(
                        c,
                        c_int::from(tol.is_some()),
                        tol.unwrap_or(0.0),
                        start,
                        c_int::from(stop.is_some()),
                        stop.unwrap_or(0.0),
                    )
                });
                if !allowed {
                    return refused(status);
                }
                let valid = start.is_finite()
                    && tol.is_none_or(|t| t.is_finite() && t > 0.0)
                    && stop.is_none_or(|s| s.is_finite() && s >= start);
                if !valid {
                    expect(status, &[Status::Error], "fmi2SetupExperiment of bad times")?;
                    return Ok(status);
                }
                expect(status, &[Status::Ok], "fmi2SetupExperiment")?;
                let now = &mut self.shadow(slot.unwrap()).now;
                now.time = start;
                now.last_successful = start;
                now.stop = stop;
                Ok(status)
            }
            Call::EnterInitializationMode(_) | Call::Terminate(_) | Call::Reset(_) => {
                let f = match call {
                    Call::EnterInitializationMode(_) => api.enter_initialization_mode,
                    Call::Terminate(_) => api.terminate,
                    _ => api.reset,
                };
                // SAFETY: the instance is the only argument.
                let status = raw(unsafe { f(c) });
                if !allowed {
                    return refused(status);
                }
                expect(status, &[Status::Ok], "life-cycle call")?;
                let bench: &'a Bench = self.bench;
                let shadow = self.shadow(slot.unwrap());
                match call {
                    Call::EnterInitializationMode(_) => {
                        shadow.now.state = Reachable::InitializationMode
                    }
                    Call::Terminate(_) => shadow.now.state = Reachable::Terminated,
                    _ => {
                        let model = shadow.model;
                        shadow.now = Snapshot::instantiated(&bench.facts[model]);
                    }
                }
                Ok(status)
            }
            Call::ExitInitializationMode(_) => {
                // SAFETY: the instance is the only argument.
                let status = raw(unsafe { (api.exit_initialization_mode)(c) });
                if !allowed {
                    return refused(status);
                }
                let k = slot.unwrap();
                let modified = self.shadow(k).now.modified;
                match status {
                    Status::Ok => self.shadow(k).now.state = Reachable::StepComplete,
                    Status::Error if modified => {
                        let probed = self.probe(c)?;
                        if probed != Reachable::Error {
                            return fail(format!(
                                "failed fmi2ExitInitializationMode left the instance in {probed:?}"
                            ));
                        }
                        self.shadow(k).now.state = Reachable::Error;
                    }
                    other => {
                        return fail(format!(
                            "fmi2ExitInitializationMode returned {other} (parameters modified: {modified})"
                        ));
                    }
                }
                Ok(status)
            }
            Call::GetReal(_, refs) | Call::GetInteger(_, refs) | Call::GetBoolean(_, refs) => {
                let kind = match call {
                    Call::GetReal(..) => VariableType::Real,
                    Call::GetInteger(..) => VariableType::Integer,
                    _ => VariableType::Boolean,
                };
                let vrs = resolve_vrs(facts, kind, &refs.vrs);
                let n = vrs.len();
                let mut reals = vec![f64::NAN; n];
                let mut ints = vec![0 as c_int; n];
                let vr_ptr = ptr_or_null(&vrs, refs.null_vrs);
                // SAFETY: arrays of n elements (or NULL).
                let status = raw(unsafe {
                    match kind {
                        VariableType::Real => (api.get_real)(
                            c,
                            vr_ptr,
                            n,
                            if refs.null_values {
                                std::ptr::null_mut()
                            } else {
                                reals.as_mut_ptr()
                            },
                        ),
                        VariableType::Integer => (api.get_integer)(
                            c,
                            vr_ptr,
                            n,
                            if refs.null_values {
                                std::ptr::null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                        _ => (api.get_boolean)(
                            c,
                            vr_ptr,
                            n,
                            if refs.null_values {
                                std::ptr::null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                    }
                });
                if !allowed {
                    return refused(status);
                }
                let vars: Option<Vec<&ScalarVariable>> =
                    vrs.iter().map(|&vr| facts.variable(kind, vr)).collect();
                let Some(vars) = vars.filter(|_| !(n > 0 && (refs.null_vrs || refs.null_values)))
                else {
                    expect(status, &[Status::Error], "getter with bad arguments")?;
                    return Ok(status);
                };
                let now = &self.slots[slot.unwrap()].as_ref().unwrap().shadow.now;
                let computed = vars.iter().any(|v| !host_owned(v));
                let allowed_statuses: &[Status] = if computed && now.modified {
                    &[Status::Ok, Status::Error]
                } else {
                    &[Status::Ok]
                };
                expect(status, allowed_statuses, "getter")?;
                if status != Status::Ok {
                    return Ok(status);
                }
                for (j, v) in vars.iter().enumerate() {
                    let got = match kind {
                        VariableType::Real => {
                            if !reals[j].is_finite() {
                                return fail(format!(
                                    "\"{}\" = {} returned with fmi2OK",
                                    v.name, reals[j]
                                ));
                            }
                            Held::Real(reals[j].to_bits())
                        }
                        VariableType::Integer => Held::Integer(ints[j]),
                        _ => {
                            if !(ints[j] == 0 || ints[j] == 1) {
                                return fail(format!("Boolean \"{}\" = {}", v.name, ints[j]));
                            }
                            Held::Boolean(ints[j] != 0)
                        }
                    };
                    if let Some(want) = now.held(v)
                        && host_owned(v)
                        && want != got
                    {
                        return fail(format!(
                            "\"{}\" reads {got:?}, but {want:?} was set",
                            v.name
                        ));
                    }
                }
                Ok(status)
            }
            Call::GetString(_, refs) => {
                let vrs = resolve_vrs(facts, VariableType::String, &refs.vrs);
                let n = vrs.len();
                let mut out = vec![std::ptr::null::<c_char>(); n];
                // SAFETY: arrays of n elements (or NULL).
                let status = raw(unsafe {
                    (api.get_string)(
                        c,
                        ptr_or_null(&vrs, refs.null_vrs),
                        n,
                        if refs.null_values {
                            std::ptr::null_mut()
                        } else {
                            out.as_mut_ptr()
                        },
                    )
                });
                if !allowed {
                    return refused(status);
                }
                let known = vrs
                    .iter()
                    .all(|&vr| facts.variable(VariableType::String, vr).is_some());
                let valid = known && !(n > 0 && (refs.null_vrs || refs.null_values));
                expect(
                    status,
                    &[if valid { Status::Ok } else { Status::Error }],
                    "fmi2GetString",
                )?;
                if status == Status::Ok && out.iter().any(|p| p.is_null()) {
                    return fail("fmi2GetString returned a NULL string".to_string());
                }
                Ok(status)
            }
            Call::SetReal(_, refs, values) => {
                let vrs = resolve_vrs(facts, VariableType::Real, &refs.vrs);
                let xs: Vec<f64> = vrs
                    .iter()
                    .zip(values)
                    .map(|(&vr, arg)| real_value(arg, facts.variable(VariableType::Real, vr)))
                    .collect();
                // SAFETY: arrays of n elements (or NULL).
                let status = raw(unsafe {
                    (api.set_real)(
                        c,
                        ptr_or_null(&vrs, refs.null_vrs),
                        vrs.len(),
                        ptr_or_null(&xs, refs.null_values),
                    )
                });
                self.check_set(
                    status,
                    allowed,
                    slot,
                    VariableType::Real,
                    refs,
                    &vrs,
                    |v, j| real_legal(xs[j], v).then_some(Held::Real(xs[j].to_bits())),
                )
            }
            Call::SetInteger(_, refs, values) | Call::SetBoolean(_, refs, values) => {
                let kind = if matches!(call, Call::SetInteger(..)) {
                    VariableType::Integer
                } else {
                    VariableType::Boolean
                };
                let vrs = resolve_vrs(facts, kind, &refs.vrs);
                let xs: Vec<c_int> = vrs
                    .iter()
                    .zip(values)
                    .map(|(&vr, arg)| int_value(arg, facts.variable(kind, vr)))
                    .collect();
                let f = if kind == VariableType::Integer {
                    api.set_integer
                } else {
                    api.set_boolean
                };
                // SAFETY: arrays of n elements (or NULL).
                let status = raw(unsafe {
                    f(
                        c,
                        ptr_or_null(&vrs, refs.null_vrs),
                        vrs.len(),
                        ptr_or_null(&xs, refs.null_values),
                    )
                });
                self.check_set(status, allowed, slot, kind, refs, &vrs, |v, j| {
                    if kind == VariableType::Integer {
                        int_legal(xs[j], v).then_some(Held::Integer(xs[j]))
                    } else {
                        // fmi2Boolean: 0 is false, anything else true.
                        Some(Held::Boolean(xs[j] != 0))
                    }
                })
            }
            Call::SetString(_, refs) => {
                let vrs = resolve_vrs(facts, VariableType::String, &refs.vrs);
                let text = CString::new("text").unwrap();
                let values = vec![text.as_ptr(); vrs.len()];
                // SAFETY: arrays of n elements (or NULL).
                let status = raw(unsafe {
                    (api.set_string)(
                        c,
                        ptr_or_null(&vrs, refs.null_vrs),
                        vrs.len(),
                        ptr_or_null(&values, refs.null_values),
                    )
                });
                self.check_set(
                    status,
                    allowed,
                    slot,
                    VariableType::String,
                    refs,
                    &vrs,
                    |_, _| None,
                )
            }
            Call::GetFmuState {
                into, null_pointer, ..
            } => {
                let mut handle = self.state_handle(into) as *mut c_void;
                let given = handle as usize;
                let out: *mut *mut c_void = if *null_pointer {
                    std::ptr::null_mut()
                } else {
                    &mut handle
                };
                // SAFETY: out is NULL or points to a handle variable.
                let status = raw(unsafe { (api.get_fmu_state)(c, out) });
                if !allowed {
                    return refused(status);
                }
                if *null_pointer {
                    expect(status, &[Status::Error], "fmi2GetFMUstate(NULL)")?;
                    return Ok(status);
                }
                expect(status, &[Status::Ok], "fmi2GetFMUstate")?;
                let got = handle as usize;
                let shadow = self.shadow(slot.unwrap());
                let owned = shadow.holds(given).is_some() && given != 0;
                if got == 0 || (owned && got != given) || (!owned && shadow.holds(got).is_some()) {
                    return fail(format!(
                        "fmi2GetFMUstate into {given:#x} gave {got:#x} (own: {owned})"
                    ));
                }
                let snapshot = shadow.now.clone();
                shadow.states.retain(|(h, _)| *h != got);
                shadow.states.push((got, snapshot));
                self.seen.push(got);
                Ok(status)
            }
            Call::SetFmuState(_, state) => {
                let handle = self.state_handle(state);
                // SAFETY: a handle value; the FMU must check it.
                let status = raw(unsafe { (api.set_fmu_state)(c, handle as *mut c_void) });
                if !allowed {
                    return refused(status);
                }
                let shadow = self.shadow(slot.unwrap());
                match shadow.holds(handle).filter(|_| handle != 0).cloned() {
                    Some(snapshot) => {
                        expect(status, &[Status::Ok], "fmi2SetFMUstate of an own state")?;
                        shadow.now = snapshot;
                    }
                    None => expect(
                        status,
                        &[Status::Error],
                        "fmi2SetFMUstate of a foreign state",
                    )?,
                }
                Ok(status)
            }
            Call::FreeFmuState {
                state,
                null_pointer,
                ..
            } => {
                let mut handle = self.state_handle(state) as *mut c_void;
                let given = handle as usize;
                let out: *mut *mut c_void = if *null_pointer {
                    std::ptr::null_mut()
                } else {
                    &mut handle
                };
                // SAFETY: out is NULL or points to a handle variable.
                let status = raw(unsafe { (api.free_fmu_state)(c, out) });
                if !allowed {
                    return refused(status);
                }
                let shadow = self.shadow(slot.unwrap());
                if *null_pointer {
                    expect(status, &[Status::Error], "fmi2FreeFMUstate(NULL)")?;
                } else if given == 0 {
                    expect(status, &[Status::Ok], "fmi2FreeFMUstate of a NULL state")?;
                } else if shadow.holds(given).is_some() {
                    expect(status, &[Status::Ok], "fmi2FreeFMUstate of an own state")?;
                    if !handle.is_null() {
                        return fail("fmi2FreeFMUstate did not set the handle to NULL".into());
                    }
                    shadow.states.retain(|(h, _)| *h != given);
                } else {
                    expect(
                        status,
                        &[Status::Error],
                        "fmi2FreeFMUstate of a foreign state",
                    )?;
                }
                Ok(status)
            }
            Call::SerializedFmuStateSize {
                state, null_size, ..
            } => {
                let handle = self.state_handle(state);
                let mut size = 0usize;
                let out: *mut usize = if *null_size {
                    std::ptr::null_mut()
                } else {
                    &mut size
                };
                // SAFETY: out is NULL or points to a size_t.
                let status =
                    raw(unsafe { (api.serialized_fmu_state_size)(c, handle as *mut c_void, out) });
                if !allowed {
                    return refused(status);
                }
                let own = handle != 0 && self.shadow(slot.unwrap()).holds(handle).is_some();
                let want = if own && !*null_size {
                    Status::Ok
                } else {
                    Status::Error
                };
                expect(status, &[want], "fmi2SerializedFMUstateSize")?;
                if status == Status::Ok && size == 0 {
                    return fail("a serialized state of 0 bytes".into());
                }
                Ok(status)
            }
            Call::SerializeFmuState(_, state, buffer) => {
                let handle = self.state_handle(state);
                let mut size = 0usize;
                if matches!(
                    buffer,
                    BufferArg::Exact | BufferArg::Short | BufferArg::Large
                ) {
                    // SAFETY: size is a valid size_t.
                    let s = raw(unsafe {
                        (api.serialized_fmu_state_size)(c, handle as *mut c_void, &mut size)
                    });
                    self.calls += 1;
                    let own = allowed
                        && handle != 0
                        && self.shadow(slot.unwrap()).holds(handle).is_some();
                    expect(
                        s,
                        &[if own { Status::Ok } else { Status::Error }],
                        "size first",
                    )?;
                }
                let capacity = match buffer {
                    BufferArg::Exact => size,
                    BufferArg::Short => size.saturating_sub(1),
                    BufferArg::Large | BufferArg::Null => 1 << 20,
                };
                let mut bytes = vec![0u8; capacity.max(1)];
                let out: *mut c_char = if *buffer == BufferArg::Null {
                    std::ptr::null_mut()
                } else {
                    bytes.as_mut_ptr().cast()
                };
                // SAFETY: out is NULL or has `capacity` bytes.
                let status = raw(unsafe {
                    (api.serialize_fmu_state)(c, handle as *mut c_void, out, capacity)
                });
                if !allowed {
                    return refused(status);
                }
                let k = slot.unwrap();
                let held = (handle != 0)
                    .then(|| self.shadow(k).holds(handle).cloned())
                    .flatten();
                let fits = match buffer {
                    BufferArg::Exact | BufferArg::Large => size > 0,
                    BufferArg::Short | BufferArg::Null => false,
                };
                match held.filter(|_| fits) {
                    Some(snapshot) => {
                        expect(status, &[Status::Ok], "fmi2SerializeFMUstate")?;
                        bytes.truncate(size);
                        let model = self.shadow(k).model;
                        self.blobs.push(Blob {
                            bytes,
                            model,
                            snapshot,
                        });
                    }
                    None => expect(status, &[Status::Error], "fmi2SerializeFMUstate refused")?,
                }
                Ok(status)
            }
            Call::DeSerializeFmuState {
                bytes,
                into,
                null_pointer,
                ..
            } => {
                let (data, valid): (Option<Vec<u8>>, Option<(usize, Snapshot)>) =
                    self.resolve_bytes(bytes);
                let mut handle = self.state_handle(into) as *mut c_void;
                let given = handle as usize;
                let out: *mut *mut c_void = if *null_pointer {
                    std::ptr::null_mut()
                } else {
                    &mut handle
                };
                let (pointer, size) = match (&data, bytes) {
                    (_, BytesArg::Null(n)) => (std::ptr::null(), usize::from(*n)),
                    (Some(d), _) => (d.as_ptr(), d.len()),
                    (None, _) => (std::ptr::null(), 0),
                };
                // SAFETY: pointer has `size` bytes (or is NULL); out is NULL or a handle variable.
                let status =
                    raw(unsafe { (api.deserialize_fmu_state)(c, pointer.cast(), size, out) });
                if !allowed {
                    return refused(status);
                }
                let k = slot.unwrap();
                let model = self.shadow(k).model;
                match valid.filter(|(m, _)| *m == model && !*null_pointer) {
                    Some((_, snapshot)) => {
                        expect(
                            status,
                            &[Status::Ok],
                            "fmi2DeSerializeFMUstate of a good state",
                        )?;
                        let got = handle as usize;
                        let shadow = self.shadow(k);
                        let owned = given != 0 && shadow.holds(given).is_some();
                        if got == 0 || (owned && got != given) {
                            return fail(format!("deserialized into {given:#x}: got {got:#x}"));
                        }
                        shadow.states.retain(|(h, _)| *h != got);
                        shadow.states.push((got, snapshot));
                        self.seen.push(got);
                    }
                    None => expect(
                        status,
                        &[Status::Error],
                        "fmi2DeSerializeFMUstate of bad bytes",
                    )?,
                }
                Ok(status)
            }
            Call::GetDirectionalDerivative {
                unknowns,
                knowns,
                seeds,
                ..
            } => {
                let u = resolve_vrs(facts, VariableType::Real, &unknowns.vrs);
                let kn = resolve_vrs(facts, VariableType::Real, &knowns.vrs);
                let dv: Vec<f64> = (0..kn.len())
                    .map(|j| seeds.get(j).map_or(1.0, |a| real_value(a, None)))
                    .collect();
                let mut out = vec![f64::NAN; u.len()];
                // SAFETY: arrays of the lengths given (or NULL).
                let status = raw(unsafe {
                    (api.get_directional_derivative)(
                        c,
                        ptr_or_null(&u, unknowns.null_vrs),
                        u.len(),
                        ptr_or_null(&kn, knowns.null_vrs),
                        kn.len(),
                        ptr_or_null(&dv, knowns.null_values),
                        if unknowns.null_values {
                            std::ptr::null_mut()
                        } else {
                            out.as_mut_ptr()
                        },
                    )
                });
                if !allowed {
                    return refused(status);
                }
                let nulls = (!u.is_empty() && (unknowns.null_vrs || unknowns.null_values))
                    || (!kn.is_empty() && (knowns.null_vrs || knowns.null_values));
                if !facts.provides_derivatives || nulls {
                    expect(
                        status,
                        &[Status::Error],
                        "fmi2GetDirectionalDerivative refused",
                    )?;
                } else {
                    expect(
                        status,
                        &[Status::Ok, Status::Error],
                        "fmi2GetDirectionalDerivative",
                    )?;
                    if status == Status::Ok && out.iter().any(|x| !x.is_finite()) {
                        return fail(format!("derivatives {out:?} returned with fmi2OK"));
                    }
                }
                Ok(status)
            }
            Call::SetRealInputDerivatives(_, refs) | Call::GetRealOutputDerivatives(_, refs) => {
                let vrs = resolve_vrs(facts, VariableType::Real, &refs.vrs);
                let order = vec![1 as c_int; vrs.len()];
                let mut values = vec![0.0; vrs.len()];
                // SAFETY: arrays of n elements (or NULL).
                let status = raw(unsafe {
                    if matches!(call, Call::SetRealInputDerivatives(..)) {
                        (api.set_real_input_derivatives)(
                            c,
                            ptr_or_null(&vrs, refs.null_vrs),
                            vrs.len(),
                            order.as_ptr(),
                            values.as_ptr(),
                        )
                    } else {
                        (api.get_real_output_derivatives)(
                            c,
                            ptr_or_null(&vrs, refs.null_vrs),
                            vrs.len(),
                            order.as_ptr(),
                            values.as_mut_ptr(),
                        )
                    }
                });
                // This library implements neither (canInterpolateInputs="false",
                // maxOutputDerivativeOrder="0"): always fmi2Error.
                refused(status)
            }
            Call::DoStep { point, step, .. } => self.do_step(c, slot, allowed, point, step),
            Call::CancelStep(_) => {
                // SAFETY: the instance is the only argument.
                refused(raw(unsafe { (api.cancel_step)(c) }))
            }
            Call::GetStatus {
                kind, null_value, ..
            } => self.get_status(function, c, slot, allowed, *kind, *null_value),
            Call::Instantiate { .. } | Call::Initialize { .. } | Call::FreeInstance(_) => {
                unreachable!("not an instance function")
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn check_set(
        &mut self,
        status: Status,
        allowed: bool,
        slot: Option<usize>,
        kind: VariableType,
        refs: &Refs,
        vrs: &[u32],
        value: impl Fn(&ScalarVariable, usize) -> Option<Held>,
    ) -> Result<Status, String> {
        if !allowed {
            expect(status, &[Status::Error], "refused setter")?;
            return Ok(status);
        }
        let k = slot.unwrap();
        let facts = self.facts_of(slot);
        let state = self.shadow(k).now.state;
        let mut accepted = Vec::new();
        let mut valid = vrs.is_empty() || !(refs.null_vrs || refs.null_values);
        for (j, &vr) in vrs.iter().enumerate() {
            match facts.variable(kind, vr) {
                Some(v) if settable(v, state) => match value(v, j) {
                    Some(held) => accepted.push((v, held)),
                    None => valid = false,
                },
                _ => valid = false,
            }
        }
        if !valid {
            expect(status, &[Status::Error], "setter with a refused value")?;
            return Ok(status);
        }
        expect(status, &[Status::Ok], "setter")?;
        let now = &mut self.shadow(k).now;
        for (v, held) in accepted {
            now.set(v, held);
        }
        Ok(status)
    }

    fn resolve_bytes(&self, arg: &BytesArg) -> (Option<Vec<u8>>, Option<(usize, Snapshot)>) {
        let pick = |k: u8| self.blobs.get(usize::from(k) % self.blobs.len().max(1));
        match arg {
            BytesArg::Serialized(k) => match pick(*k) {
                Some(b) => (Some(b.bytes.clone()), Some((b.model, b.snapshot.clone()))),
                None => (Some(Vec::new()), None),
            },
            BytesArg::Truncated(k, f) => (
                pick(*k).map(|b| b.bytes[..(b.bytes.len() as f64 * f) as usize].to_vec()),
                None,
            ),
            BytesArg::Flipped(k, at, x) => (
                pick(*k).map(|b| {
                    let mut bytes = b.bytes.clone();
                    let i = usize::from(*at) % bytes.len();
                    bytes[i] ^= x;
                    bytes
                }),
                None,
            ),
            BytesArg::Foreign => match self.foreign() {
                Some(f) => (Some(f.blob.clone()), Some((f.model, f.snapshot.clone()))),
                None => (Some(Vec::new()), None),
            },
            BytesArg::Random(bytes) => (Some(bytes.clone()), None),
            BytesArg::Empty | BytesArg::Null(_) => (Some(Vec::new()), None),
        }
    }

    fn do_step(
        &mut self,
        c: *mut c_void,
        slot: Option<usize>,
        allowed: bool,
        point: &PointArg,
        step: &StepArg,
    ) -> Result<Status, String> {
        let now = slot.map(|k| self.slots[k].as_ref().unwrap().shadow.now.clone());
        let t = now.as_ref().map_or(0.0, |n| n.time);
        let stop = now.as_ref().and_then(|n| n.stop);
        let h = match *step {
            StepArg::Normal(u) => 10f64.powf(-5.0 + 3.0 * u),
            StepArg::Tiny(k) => [1e-300, f64::from_bits(1), 1e-12][usize::from(k) % 3],
            StepArg::Huge(e) => 10f64.powf(e),
            StepArg::ToStop => stop.map_or(0.01, |s| s - t),
            StepArg::Zero => 0.0,
            StepArg::Negative(x) => -x,
            StepArg::Nan => f64::NAN,
            StepArg::Inf => f64::INFINITY,
        };
        let scale = t.abs().max(1.0);
        let p = match *point {
            PointArg::Current => t,
            PointArg::Off(x) => t + x * scale,
            PointArg::Nan => f64::NAN,
            PointArg::Inf => f64::INFINITY,
        };
        // SAFETY: plain values.
        let status = raw(unsafe { (self.api().do_step)(c, p, h, 1) });
        if !allowed {
            expect(status, &[Status::Error], "fmi2DoStep refused")?;
            return Ok(status);
        }
        let now = now.unwrap();
        let k = slot.unwrap();
        let tolerance = 1e-9 * scale;
        let end = t + h;
        let arguments_ok = h.is_finite()
            && h > 0.0
            && p.is_finite()
            && (p - t).abs() <= tolerance
            && stop.is_none_or(|s| end <= s + tolerance);
        if !arguments_ok {
            expect(status, &[Status::Error], "fmi2DoStep with bad arguments")?;
            let probed = self.probe(c)?;
            if probed != Reachable::StepComplete {
                return fail(format!("a refused step left the instance in {probed:?}"));
            }
            return Ok(status);
        }
        let must_succeed = !now.modified && h <= 0.01 && t.abs() < 100.0;
        let allowed_statuses: &[Status] = if must_succeed {
            &[Status::Ok]
        } else {
            &[Status::Ok, Status::Discard, Status::Error]
        };
        expect(status, allowed_statuses, "fmi2DoStep")?;
        let reached = match status {
            Status::Ok => {
                let landed = stop.filter(|s| (end - s).abs() <= tolerance).unwrap_or(end);
                let shadow = self.shadow(k);
                shadow.now.time = landed;
                shadow.now.last_successful = landed;
                return Ok(status);
            }
            _ => self.probe(c)?,
        };
        let (last, _) = self.real_status(c);
        let shadow = self.shadow(k);
        match (status, reached) {
            (Status::Discard, Reachable::StepFailed) => {
                let r = last.unwrap_or(f64::NAN);
                if !(r >= t && r <= end) {
                    return fail(format!("discarded step from {t} to {end} reports {r}"));
                }
                shadow.now.state = Reachable::StepFailed;
                shadow.now.time = r;
                shadow.now.last_successful = r;
            }
            (Status::Error, Reachable::Error) => shadow.now.state = Reachable::Error,
            (Status::Error, Reachable::StepComplete) if last == Some(t) => {}
            (s, r) => {
                return fail(format!(
                    "fmi2DoStep returned {s} and left the instance in {r:?} at {last:?}"
                ));
            }
        }
        Ok(status)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    fn real_status(&mut self, c: *mut c_void) -> (Option<f64>, Status) {
        let mut value = f64::NAN;
        // SAFETY: value is a valid double.
        let status = raw(unsafe {
            (self.api().get_real_status)(c, suspension_fmu::abi::fmi2LastSuccessfulTime, &mut value)
        });
        self.calls += 1;
        ((status == Status::Ok).then_some(value), status)
    }

    /// Which of StepComplete, StepFailed or Error (or the modes before) the instance is in:
    /// fmi2SetReal of nothing is allowed only up to StepComplete, fmi2GetRealStatus only from
    /// StepComplete to Terminated.
    fn probe(&mut self, c: *mut c_void) -> Result<Reachable, String> {
        // SAFETY: no values.
        let set = raw(unsafe { (self.api().set_real)(c, std::ptr::null(), 0, std::ptr::null()) });
        self.calls += 1;
        let (_, get) = self.real_status(c);
        Ok(match (set, get) {
            (Status::Ok, Status::Ok) => Reachable::StepComplete,
            (Status::Error, Status::Ok) => Reachable::StepFailed,
            (Status::Error, Status::Error) => Reachable::Error,
            (Status::Ok, Status::Error) => Reachable::Instantiated,
            other => return fail(format!("probe statuses {other:?}")),
        })
    }

    fn get_status(
        &mut self,
        function: F,
        c: *mut c_void,
        slot: Option<usize>,
        allowed: bool,
        kind: u32,
        null_value: bool,
    ) -> Result<Status, String> {
        let mut real = f64::NAN;
        let mut int: c_int = -7;
        let mut status_value: c_uint = 99;
        let mut text: *const c_char = std::ptr::null();
        let api = self.api();
        // SAFETY: each out-pointer is NULL or points to a variable of its type.
        let status = raw(unsafe {
            match function {
                F::GetStatus => (api.get_status)(
                    c,
                    kind,
                    if null_value {
                        std::ptr::null_mut()
                    } else {
                        &mut status_value
                    },
                ),
                F::GetRealStatus => (api.get_real_status)(
                    c,
                    kind,
                    if null_value {
                        std::ptr::null_mut()
                    } else {
                        &mut real
                    },
                ),
                F::GetIntegerStatus => (api.get_integer_status)(
                    c,
                    kind,
                    if null_value {
                        std::ptr::null_mut()
                    } else {
                        &mut int
                    },
                ),
                F::GetBooleanStatus => (api.get_boolean_status)(
                    c,
                    kind,
                    if null_value {
                        std::ptr::null_mut()
                    } else {
                        &mut int
                    },
                ),
                _ => (api.get_string_status)(
                    c,
                    kind,
                    if null_value {
                        std::ptr::null_mut()
                    } else {
                        &mut text
                    },
                ),
            }
        });
        if !allowed {
            expect(status, &[Status::Error], "status query refused")?;
            return Ok(status);
        }
        use suspension_fmu::abi;
        // Kinds the FMU provides: the last successful time (Real) and whether it asks to
        // terminate (Boolean); for the others the information is not available: fmi2Discard.
        let provided = (function == F::GetRealStatus && kind == abi::fmi2LastSuccessfulTime)
            || (function == F::GetBooleanStatus && kind == abi::fmi2Terminated);
        let want = if kind > 3 {
            Status::Error
        } else if !provided {
            Status::Discard
        } else if null_value {
            Status::Error
        } else {
            Status::Ok
        };
        expect(status, &[want], "status query")?;
        if status == Status::Ok {
            let now = &self.slots[slot.unwrap()].as_ref().unwrap().shadow.now;
            if function == F::GetRealStatus && real.to_bits() != now.last_successful.to_bits() {
                return fail(format!(
                    "last successful time {real}, expected {}",
                    now.last_successful
                ));
            }
            if function == F::GetBooleanStatus && int != 0 {
                return fail(format!(
                    "fmi2Terminated status {int}: the FMU never asks to stop"
                ));
            }
        }
        Ok(status)
    }

    fn free_slot(&self) -> Option<usize> {
        self.slots.iter().position(Option::is_none)
    }

    #[allow(clippy::too_many_arguments)]
    fn instantiate(
        &mut self,
        name: &NameArg,
        fmu_type: u32,
        guid: &GuidArg,
        resources: bool,
        callbacks: &CallbacksArg,
        logging: bool,
    ) -> Check {
        let Some(k) = self.free_slot() else {
            return Ok(());
        };
        let fmu = self.fmu();
        let other = (self.primary + 1) % self.bench.fmus.len();
        let (guid_text, model) = match guid {
            GuidArg::Own => (Some(fmu.guid().to_string()), Some(self.primary)),
            GuidArg::Other => (Some(self.bench.facts[other].guid.clone()), Some(other)),
            GuidArg::Garbage => (Some("{00000000-not-a-guid}".to_string()), None),
            GuidArg::Null => (None, None),
        };
        let args = InstantiateArgs {
            name: match name {
                NameArg::Normal => Some(format!("random {k}")),
                NameArg::Empty => Some(String::new()),
                NameArg::Null => None,
                NameArg::Percent => Some("%s%n%d%%".to_string()),
                NameArg::Long => Some("n".repeat(10_000)),
            },
            fmu_type: FmuType::Raw(fmu_type),
            guid: guid_text,
            resource_location: Some(if resources {
                fmu.resource_uri()
            } else {
                "http://no.such/place".to_string()
            }),
            callbacks: match callbacks {
                CallbacksArg::Standard => CallbackSet::Standard,
                CallbacksArg::NullStruct => CallbackSet::NullStruct,
                CallbacksArg::NullLogger => CallbackSet::NullLogger,
                CallbacksArg::NullMemory => CallbackSet::NullMemory,
            },
            visible: false,
            logging_on: logging,
            log: Log::new(),
        };
        let instance = fmu.instantiate_raw(&args);
        self.calls += 1;
        let has_logger = matches!(callbacks, CallbacksArg::Standard | CallbacksArg::NullMemory);
        let valid = has_logger
            && matches!(name, NameArg::Normal | NameArg::Percent | NameArg::Long)
            && fmu_type == 1
            && model.is_some();
        match (instance, valid) {
            (Some(instance), true) => {
                let model = model.unwrap();
                instance.clear_log();
                self.slots[k] = Some(Slot {
                    instance,
                    shadow: Shadow {
                        model,
                        now: Snapshot::instantiated(&self.bench.facts[model]),
                        states: Vec::new(),
                    },
                });
                Ok(())
            }
            (None, false) => {
                if has_logger && !args.log.records().iter().any(|r| r.status == Status::Error) {
                    return fail("fmi2Instantiate returned NULL without a logged reason".into());
                }
                Ok(())
            }
            (got, _) => fail(format!(
                "fmi2Instantiate {} (name {name:?}, type {fmu_type}, guid {guid:?}, callbacks {callbacks:?})",
                if got.is_some() {
                    "created an instance"
                } else {
                    "returned NULL"
                }
            )),
        }
    }

    /// The normal start of an instance, each call checked like any other.
    fn initialize(&mut self, stop: Option<f64>) -> Check {
        let Some(k) = self.free_slot() else {
            return Ok(());
        };
        self.instantiate(
            &NameArg::Normal,
            1,
            &GuidArg::Own,
            true,
            &CallbacksArg::Standard,
            false,
        )?;
        let target = Target::Slot(k as u8);
        let stop = stop.map(TimeArg::Value);
        for call in [
            Call::SetupExperiment {
                target: target.clone(),
                tolerance: None,
                start: TimeArg::Value(0.0),
                stop,
            },
            Call::EnterInitializationMode(target.clone()),
            Call::ExitInitializationMode(target),
        ] {
            self.step(&call)?;
        }
        Ok(())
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

/// The value references a [`Refs`] stands for, for variables of `kind`.
fn resolve_vrs(facts: &ModelFacts, kind: VariableType, refs: &[VrArg]) -> Vec<u32> {
    let typed = facts.of_type(kind);
    refs.iter()
        .map(|r| match *r {
            VrArg::Var(k) if !typed.is_empty() => {
                typed[usize::from(k) % typed.len()].value_reference
            }
            VrArg::Var(k) => 1_000_000 + u32::from(k),
            VrArg::AnyVar(k) => {
                facts.variables[usize::from(k) % facts.variables.len()].value_reference
            }
            VrArg::Raw(x) => x,
        })
        .collect()
}
