//! The value calls: fmi2Get/SetReal, Integer, Boolean and String, the directional derivatives
//! and the input and output derivatives this library does not implement.
use super::*;
use std::ffi::{CString, c_char, c_int};
use suspension_fmu::model_description::ScalarVariable;

impl World<'_> {
    /// fmi2GetReal, fmi2GetInteger or fmi2GetBoolean: host-owned values read back as set, every
    /// Real is finite and every Boolean 0 or 1.
    pub(super) fn get_numbers(
        &mut self,
        at: Site,
        kind: VariableType,
        refs: &Refs,
    ) -> Result<Status, String> {
        let api = self.api();
        let facts = self.facts_of(at.slot);
        let vrs = resolve_vrs(facts, kind, &refs.vrs);
        let n = vrs.len();
        let mut reals = vec![f64::NAN; n];
        let mut ints = vec![0 as c_int; n];
        let vr_ptr = ptr_or_null(&vrs, refs.null_vrs);
        // SAFETY: arrays of n elements (or NULL).
        let status = raw(unsafe {
            match kind {
                VariableType::Real => (api.get_real)(
                    at.c,
                    vr_ptr,
                    n,
                    out_array_or_null(&mut reals, refs.null_values),
                ),
                VariableType::Integer => (api.get_integer)(
                    at.c,
                    vr_ptr,
                    n,
                    out_array_or_null(&mut ints, refs.null_values),
                ),
                _ => (api.get_boolean)(
                    at.c,
                    vr_ptr,
                    n,
                    out_array_or_null(&mut ints, refs.null_values),
                ),
            }
        });
        if !at.allowed {
            return refused(status);
        }
        let vars: Option<Vec<&ScalarVariable>> =
            vrs.iter().map(|&vr| facts.variable(kind, vr)).collect();
        let Some(vars) = vars.filter(|_| !(n > 0 && (refs.null_vrs || refs.null_values))) else {
            expect(status, &[Status::Error], "getter with bad arguments")?;
            return Ok(status);
        };
        let now = &self.slots[at.live()].as_ref().unwrap().shadow.now;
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

    pub(super) fn get_string(&mut self, at: Site, refs: &Refs) -> Result<Status, String> {
        let facts = self.facts_of(at.slot);
        let vrs = resolve_vrs(facts, VariableType::String, &refs.vrs);
        let n = vrs.len();
        let mut out = vec![std::ptr::null::<c_char>(); n];
        // SAFETY: arrays of n elements (or NULL).
        let status = raw(unsafe {
            (self.api().get_string)(
                at.c,
                ptr_or_null(&vrs, refs.null_vrs),
                n,
                out_array_or_null(&mut out, refs.null_values),
            )
        });
        if !at.allowed {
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

    pub(super) fn set_real(
        &mut self,
        at: Site,
        refs: &Refs,
        values: &[RealArg],
    ) -> Result<Status, String> {
        let facts = self.facts_of(at.slot);
        let vrs = resolve_vrs(facts, VariableType::Real, &refs.vrs);
        let xs: Vec<f64> = vrs
            .iter()
            .zip(values)
            .map(|(&vr, arg)| real_value(arg, facts.variable(VariableType::Real, vr)))
            .collect();
        let status = call_setter(self.api().set_real, at, &vrs, &xs, refs);
        self.check_set(status, at, VariableType::Real, refs, &vrs, |v, j| {
            real_legal(xs[j], v).then_some(Held::Real(xs[j].to_bits()))
        })
    }

    /// fmi2SetInteger or fmi2SetBoolean.
    pub(super) fn set_integers(
        &mut self,
        at: Site,
        kind: VariableType,
        refs: &Refs,
        values: &[IntArg],
    ) -> Result<Status, String> {
        let facts = self.facts_of(at.slot);
        let vrs = resolve_vrs(facts, kind, &refs.vrs);
        let xs: Vec<c_int> = vrs
            .iter()
            .zip(values)
            .map(|(&vr, arg)| int_value(arg, facts.variable(kind, vr)))
            .collect();
        let f = if kind == VariableType::Integer {
            self.api().set_integer
        } else {
            self.api().set_boolean
        };
        let status = call_setter(f, at, &vrs, &xs, refs);
        self.check_set(status, at, kind, refs, &vrs, |v, j| {
            if kind == VariableType::Integer {
                int_legal(xs[j], v).then_some(Held::Integer(xs[j]))
            } else {
                // fmi2Boolean: 0 is false, anything else true.
                Some(Held::Boolean(xs[j] != 0))
            }
        })
    }

    pub(super) fn set_string(&mut self, at: Site, refs: &Refs) -> Result<Status, String> {
        let vrs = resolve_vrs(self.facts_of(at.slot), VariableType::String, &refs.vrs);
        let text = CString::new("text").unwrap();
        let values = vec![text.as_ptr(); vrs.len()];
        let status = call_setter(self.api().set_string, at, &vrs, &values, refs);
        self.check_set(status, at, VariableType::String, refs, &vrs, |_, _| None)
    }

    /// The status a setter must return, and the values it took.
    fn check_set(
        &mut self,
        status: Status,
        at: Site,
        kind: VariableType,
        refs: &Refs,
        vrs: &[u32],
        value: impl Fn(&ScalarVariable, usize) -> Option<Held>,
    ) -> Result<Status, String> {
        if !at.allowed {
            expect(status, &[Status::Error], "refused setter")?;
            return Ok(status);
        }
        let k = at.live();
        let facts = self.facts_of(at.slot);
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

    pub(super) fn directional_derivative(
        &mut self,
        at: Site,
        unknowns: &Refs,
        knowns: &Refs,
        seeds: &[RealArg],
    ) -> Result<Status, String> {
        let facts = self.facts_of(at.slot);
        let u = resolve_vrs(facts, VariableType::Real, &unknowns.vrs);
        let kn = resolve_vrs(facts, VariableType::Real, &knowns.vrs);
        let dv: Vec<f64> = (0..kn.len())
            .map(|j| seeds.get(j).map_or(1.0, |a| real_value(a, None)))
            .collect();
        let mut out = vec![f64::NAN; u.len()];
        // SAFETY: arrays of the lengths given (or NULL).
        let status = raw(unsafe {
            (self.api().get_directional_derivative)(
                at.c,
                ptr_or_null(&u, unknowns.null_vrs),
                u.len(),
                ptr_or_null(&kn, knowns.null_vrs),
                kn.len(),
                ptr_or_null(&dv, knowns.null_values),
                out_array_or_null(&mut out, unknowns.null_values),
            )
        });
        if !at.allowed {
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

    /// fmi2SetRealInputDerivatives (`input`) or fmi2GetRealOutputDerivatives.
    pub(super) fn io_derivatives(
        &mut self,
        at: Site,
        refs: &Refs,
        input: bool,
    ) -> Result<Status, String> {
        let vrs = resolve_vrs(self.facts_of(at.slot), VariableType::Real, &refs.vrs);
        let order = vec![1 as c_int; vrs.len()];
        let mut values = vec![0.0; vrs.len()];
        let api = self.api();
        let vr_ptr = ptr_or_null(&vrs, refs.null_vrs);
        // SAFETY: arrays of n elements (or NULL).
        let status = raw(unsafe {
            if input {
                (api.set_real_input_derivatives)(
                    at.c,
                    vr_ptr,
                    vrs.len(),
                    order.as_ptr(),
                    values.as_ptr(),
                )
            } else {
                (api.get_real_output_derivatives)(
                    at.c,
                    vr_ptr,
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
}

/// A setter of values of type `T` as the C API has it.
type Setter<T> = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const T) -> c_uint;

/// Calls `setter` with the vr and value arrays, each NULL where `refs` asks.
fn call_setter<T>(setter: Setter<T>, at: Site, vrs: &[u32], values: &[T], refs: &Refs) -> Status {
    // SAFETY: arrays of vrs.len() elements (or NULL).
    raw(unsafe {
        setter(
            at.c,
            ptr_or_null(vrs, refs.null_vrs),
            vrs.len(),
            ptr_or_null(values, refs.null_values),
        )
    })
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
