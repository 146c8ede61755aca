//! The designs of the parameter-space sweep: which parameters, the value at a fraction of a
//! declared range, a Latin hypercube over all of them and the 2^k corners of chosen ones.

use suspension_fmu::model_description::{Causality, ScalarVariable, VariableType};
use suspension_fmu_host::Fmu;

use crate::common::rng::Rng;

/// One design: a value for every parameter, as fmi2SetReal/Integer/Boolean take them.
pub type Design = Vec<f64>;

/// The parameters with a declared range (and the Booleans).
pub fn parameters(fmu: &Fmu) -> Vec<ScalarVariable> {
    fmu.description()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter(|v| {
            v.variable_type == VariableType::Boolean || (v.min.is_some() && v.max.is_some())
        })
        .cloned()
        .collect()
}

/// The value at fraction u of the declared range (geometric for wide positive ranges, whole
/// numbers for Integers, false/true for Booleans).
pub fn at(v: &ScalarVariable, u: f64) -> f64 {
    match v.variable_type {
        VariableType::Boolean => f64::from(u8::from(u >= 0.5)),
        VariableType::Integer | VariableType::Enumeration => {
            let (lo, hi) = (v.min.unwrap(), v.max.unwrap());
            (lo + (u * (hi - lo + 1.0)).floor()).min(hi)
        }
        _ => {
            let (lo, hi) = (v.min.unwrap(), v.max.unwrap());
            if lo > 0.0 && hi / lo > 100.0 {
                (lo.ln() + u * (hi / lo).ln()).exp().clamp(lo, hi)
            } else {
                (lo + u * (hi - lo)).clamp(lo, hi)
            }
        }
    }
}

/// n designs whose every one-dimensional projection has one point in each of n strata.
pub fn latin_hypercube(vars: &[ScalarVariable], n: usize, rng: &mut Rng) -> Vec<Design> {
    let mut columns: Vec<Vec<f64>> = Vec::new();
    for v in vars {
        let mut strata: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            strata.swap(i, (rng.next() % (i as u64 + 1)) as usize);
        }
        columns.push(
            strata
                .iter()
                .map(|&k| at(v, (k as f64 + rng.unit()) / n as f64))
                .collect(),
        );
    }
    (0..n)
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect()
}

pub fn start_design(vars: &[ScalarVariable]) -> Design {
    vars.iter().map(|v| v.start_as_f64().unwrap()).collect()
}

/// The start design with parameter `j` at fraction `u` of its range.
pub fn moved(vars: &[ScalarVariable], j: usize, u: f64) -> Design {
    let mut design = start_design(vars);
    design[j] = at(&vars[j], u);
    design
}

/// The 2^k designs with the `chosen` parameters at their bounds, the others at their start.
pub fn corners(vars: &[ScalarVariable], chosen: &[usize]) -> Vec<Design> {
    let start = start_design(vars);
    (0..1usize << chosen.len())
        .map(|mask| {
            let mut design = start.clone();
            for (bit, &j) in chosen.iter().enumerate() {
                design[j] = at(&vars[j], if mask >> bit & 1 == 1 { 1.0 } else { 0.0 });
            }
            design
        })
        .collect()
}

/// The switches: the Booleans and the Integers of fewer than four values (model
/// configurations, such as the damper physics or the road type).
pub fn switches(vars: &[ScalarVariable]) -> Vec<usize> {
    (0..vars.len())
        .filter(|&j| {
            let v = &vars[j];
            v.variable_type != VariableType::Real
                && v.max.unwrap_or(1.0) - v.min.unwrap_or(0.0) < 3.0
        })
        .collect()
}

/// The model configuration of a design: the start design with the design's switches.
pub fn configuration(vars: &[ScalarVariable], switches: &[usize], design: &Design) -> Design {
    let mut start = start_design(vars);
    for &j in switches {
        start[j] = design[j];
    }
    start
}
