//! What an instance must be after the calls so far, kept by the driver from the standard and
//! the model description alone: its calling-sequence state, its time, the value of every
//! input and parameter, and the FMU states it holds.
use super::calls::{IntArg, RealArg};
use crate::common::Reachable;
use std::collections::BTreeMap;
use suspension_fmu::model_description::{
    Causality, Initial, ModelDescription, ScalarVariable, Variability, VariableType,
};

/// The model of one packed FMU, as the driver needs it.
pub struct ModelFacts {
    pub guid: String,
    pub variables: Vec<ScalarVariable>,
    pub categories: Vec<String>,
    pub provides_derivatives: bool,
}

impl ModelFacts {
    pub fn new(description: &ModelDescription) -> Self {
        Self {
            guid: description.guid.clone(),
            variables: description.variables.clone(),
            categories: description
                .log_categories
                .iter()
                .map(|c| c.name.clone())
                .collect(),
            provides_derivatives: description
                .co_simulation
                .as_ref()
                .is_some_and(|cs| cs.provides_directional_derivative),
        }
    }

    pub fn of_type(&self, kind: VariableType) -> Vec<&ScalarVariable> {
        self.variables
            .iter()
            .filter(|v| v.variable_type == kind)
            .collect()
    }

    /// The variable of this type with this value reference.
    pub fn variable(&self, kind: VariableType, vr: u32) -> Option<&ScalarVariable> {
        self.variables
            .iter()
            .find(|v| v.variable_type == kind && v.value_reference == vr)
    }
}

/// Whether the host holds the value (input or parameter): getters return exactly what was set.
pub fn host_owned(v: &ScalarVariable) -> bool {
    matches!(v.causality, Causality::Input | Causality::Parameter)
}

/// FMI 2.0, section 4.2.4, notes to the table: which variables fmi2SetXXX may set in a state.
pub fn settable(v: &ScalarVariable, state: Reachable) -> bool {
    let non_constant = v.variability != Variability::Constant;
    let initial = v.initial_or_default();
    match state {
        Reachable::Instantiated => {
            non_constant
                && (matches!(initial, Some(Initial::Exact | Initial::Approx))
                    || v.causality == Causality::Input)
        }
        Reachable::InitializationMode => {
            non_constant && (initial == Some(Initial::Exact) || v.causality == Causality::Input)
        }
        Reachable::StepComplete => {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        Reachable::StepFailed | Reachable::Terminated | Reachable::Error => false,
    }
}

/// The number a [`RealArg`] stands for, for variable `v`.
pub fn real_value(arg: &RealArg, v: Option<&ScalarVariable>) -> f64 {
    let start = v.and_then(|v| v.start_as_f64()).unwrap_or(0.0);
    let min = v.and_then(|v| v.min);
    let max = v.and_then(|v| v.max);
    match *arg {
        RealArg::Start => start,
        RealArg::Legal(u) => match (min, max) {
            (Some(lo), Some(hi)) if lo > 0.0 && hi / lo > 100.0 => {
                (lo.ln() + u * (hi.ln() - lo.ln())).exp().clamp(lo, hi)
            }
            (Some(lo), Some(hi)) => (lo + u * (hi - lo)).clamp(lo, hi),
            (Some(lo), None) => lo + u * lo.abs().max(1.0),
            (None, Some(hi)) => hi - u * hi.abs().max(1.0),
            (None, None) => start + (2.0 * u - 1.0) * start.abs().max(1.0),
        },
        RealArg::Zero => 0.0,
        RealArg::NegZero => -0.0,
        RealArg::Nan => f64::NAN,
        RealArg::Inf => f64::INFINITY,
        RealArg::NegInf => f64::NEG_INFINITY,
        RealArg::Subnormal => f64::from_bits(1),
        RealArg::Huge => 1e300,
        RealArg::NegHuge => -1e300,
        RealArg::BelowMin => min.map_or(-1e308, f64::next_down),
        RealArg::AboveMax => max.map_or(1e308, f64::next_up),
        RealArg::Bits(bits) => f64::from_bits(bits),
    }
}

/// Would fmi2SetReal accept `x` for `v`: finite and inside the declared [min, max].
pub fn real_legal(x: f64, v: &ScalarVariable) -> bool {
    x.is_finite() && v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m)
}

pub fn int_value(arg: &IntArg, v: Option<&ScalarVariable>) -> i32 {
    let start = v.and_then(|v| v.start_as_f64()).unwrap_or(0.0) as i32;
    let min = v.and_then(|v| v.min).map(|m| m as i32);
    let max = v.and_then(|v| v.max).map(|m| m as i32);
    match *arg {
        IntArg::Start => start,
        IntArg::Legal(u) => match (min, max) {
            (Some(lo), Some(hi)) => {
                (f64::from(lo) + (u * f64::from(hi - lo + 1)).floor()).min(f64::from(hi)) as i32
            }
            _ => start,
        },
        IntArg::BelowMin => min.map_or(i32::MIN, |m| m.saturating_sub(1)),
        IntArg::AboveMax => max.map_or(i32::MAX, |m| m.saturating_add(1)),
        IntArg::Raw(x) => x,
    }
}

pub fn int_legal(x: i32, v: &ScalarVariable) -> bool {
    let x = f64::from(x);
    v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m)
}

/// A value the host set, by (type, value reference).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Held {
    /// The bits of a Real.
    Real(u64),
    Integer(i32),
    Boolean(bool),
}

/// The state of an instance as the calls so far determine it.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub state: Reachable,
    pub time: f64,
    pub last_successful: f64,
    pub stop: Option<f64>,
    pub held: BTreeMap<(u8, u32), Held>,
    /// Some input or parameter was set to another value than its start value.
    pub modified: bool,
}

fn type_key(kind: VariableType) -> u8 {
    match kind {
        VariableType::Real => 0,
        VariableType::Integer => 1,
        VariableType::Boolean => 2,
        VariableType::String => 3,
        VariableType::Enumeration => 4,
    }
}

impl Snapshot {
    /// Right after fmi2Instantiate (and fmi2Reset): every start value, time 0.
    pub fn instantiated(model: &ModelFacts) -> Self {
        let mut held = BTreeMap::new();
        for v in model.variables.iter().filter(|v| host_owned(v)) {
            let Some(start) = v.start_as_f64() else {
                continue;
            };
            let value = match v.variable_type {
                VariableType::Real => Held::Real(start.to_bits()),
                VariableType::Integer | VariableType::Enumeration => Held::Integer(start as i32),
                VariableType::Boolean => Held::Boolean(start != 0.0),
                VariableType::String => continue,
            };
            held.insert((type_key(v.variable_type), v.value_reference), value);
        }
        Self {
            state: Reachable::Instantiated,
            time: 0.0,
            last_successful: 0.0,
            stop: None,
            held,
            modified: false,
        }
    }

    pub fn held(&self, v: &ScalarVariable) -> Option<Held> {
        self.held
            .get(&(type_key(v.variable_type), v.value_reference))
            .copied()
    }

    /// Records an accepted fmi2SetXXX.
    pub fn set(&mut self, v: &ScalarVariable, value: Held) {
        let start = v.start_as_f64().unwrap_or(f64::NAN);
        let is_start = match value {
            Held::Real(bits) => bits == start.to_bits(),
            Held::Integer(x) => f64::from(x) == start,
            Held::Boolean(b) => f64::from(u8::from(b)) == start,
        };
        self.modified |= !is_start;
        self.held
            .insert((type_key(v.variable_type), v.value_reference), value);
    }
}

/// One live instance as the driver sees it.
pub struct Shadow {
    /// Index of its model among the packed FMUs.
    pub model: usize,
    pub now: Snapshot,
    /// The FMU states it holds, by handle.
    pub states: Vec<(usize, Snapshot)>,
}

impl Shadow {
    pub fn holds(&self, handle: usize) -> Option<&Snapshot> {
        self.states
            .iter()
            .find(|(h, _)| *h == handle)
            .map(|(_, s)| s)
    }
}
