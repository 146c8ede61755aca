//! fmi2GetDirectionalDerivative against central finite differences, for every FMU that declares
//! providesDirectionalDerivative, driven by its modelDescription.xml (FMI 2.0, 2.1.9):
//! - Initialization Mode: every Real `ModelStructure/InitialUnknowns` unknown with respect to
//!   every known of that mode (the Real inputs and parameters);
//! - after it: every Real `ModelStructure/Outputs` unknown with respect to every Real input.
//!
//! Every pair the model structure lists as a dependency must be compared, at some operating
//! point away from kinks, with a non-zero finite difference (so a listed dependency without
//! its derivative fails); every pair it does not list must have a derivative of exactly zero
//! and a finite difference of zero.

mod common;

use common::*;
use std::collections::{BTreeMap, BTreeSet};
use suspension_fmu::model_description::{Causality, ScalarVariable, Unknown, VariableType};
use suspension_fmu_host::{Fmu, Instance, Status};

fn provides_derivatives(fmu: &Fmu) -> bool {
    fmu.description()
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.provides_directional_derivative)
}

/// The FMUs that declare providesDirectionalDerivative, asserted to be exactly the models that
/// implement it (a flag turned off, or on, fails here instead of changing what is tested; that
/// the others refuse fmi2GetDirectionalDerivative is checked by `fmi_random_calls`).
fn fmus_with_derivatives() -> Vec<Fmu> {
    let fmus: Vec<Fmu> = open_all()
        .into_iter()
        .filter(provides_derivatives)
        .collect();
    let names: Vec<&str> = fmus.iter().map(Fmu::model_name).collect();
    assert_eq!(
        names,
        ["CvsaDamper"],
        "the models that declare providesDirectionalDerivative"
    );
    fmus
}

/// The unknowns and knowns of one mode, and the (unknown, known) names the XML lists.
struct Mode {
    name: &'static str,
    unknowns: Vec<ScalarVariable>,
    knowns: Vec<ScalarVariable>,
    listed: BTreeSet<(String, String)>,
}

fn is_real(v: &ScalarVariable) -> bool {
    v.variable_type == VariableType::Real
}

fn mode(fmu: &Fmu, name: &'static str, section: &[Unknown], knowns: Vec<ScalarVariable>) -> Mode {
    let variables = &fmu.description().variables;
    let mut unknowns = Vec::new();
    let mut listed = BTreeSet::new();
    for u in section {
        let unknown = &variables[u.index - 1];
        if !is_real(unknown) {
            continue;
        }
        unknowns.push(unknown.clone());
        // No dependencies attribute: it may depend on every known.
        let depends_on: Vec<&ScalarVariable> = match &u.dependencies {
            Some(indices) => indices.iter().map(|&i| &variables[i - 1]).collect(),
            None => knowns.iter().collect(),
        };
        for known in depends_on.into_iter().filter(|v| is_real(v)) {
            assert!(
                knowns.iter().any(|k| k.name == known.name),
                "{name}: {} depends on \"{}\", which is no known of this mode",
                unknown.name,
                known.name
            );
            listed.insert((unknown.name.clone(), known.name.clone()));
        }
    }
    assert!(!unknowns.is_empty(), "{name}: no Real unknown");
    Mode {
        name,
        unknowns,
        knowns,
        listed,
    }
}

/// Initialization Mode: InitialUnknowns; knowns are the Real inputs and parameters.
fn initialization_mode(fmu: &Fmu) -> Mode {
    let knowns = fmu
        .description()
        .variables
        .iter()
        .filter(|v| is_real(v) && matches!(v.causality, Causality::Input | Causality::Parameter))
        .cloned()
        .collect();
    mode(
        fmu,
        "Initialization Mode",
        &fmu.description().initial_unknowns,
        knowns,
    )
}

/// Step Mode: Outputs; knowns are the Real inputs.
fn step_mode(fmu: &Fmu) -> Mode {
    mode(
        fmu,
        "Step Mode",
        &fmu.description().outputs,
        real_inputs(fmu),
    )
}

/// The parameters of operating point `k`: the start values for k = 0, else each start value
/// moved by up to 10 % (inside its bounds).
fn parameter_values(parameters: &[ScalarVariable], k: usize) -> Vec<f64> {
    parameters
        .iter()
        .enumerate()
        .map(|(j, v)| {
            let start = v.start_as_f64().unwrap_or(0.0);
            let x = start * (1.0 + 0.1 * (0.37 * k as f64 + 1.3 * j as f64).sin());
            let x = if k == 0 { start } else { x };
            x.clamp(
                v.min.unwrap_or(f64::NEG_INFINITY),
                v.max.unwrap_or(f64::INFINITY),
            )
        })
        .collect()
}

/// Every combination of the Integer parameters' values when each has at most four (a model
/// switch such as `damper_model`), else their start values: the derivatives of every model
/// configuration are checked.
fn integer_configurations(fmu: &Fmu) -> Vec<Vec<(u32, i32)>> {
    let mut configurations = vec![Vec::new()];
    for v in
        fmu.description().variables.iter().filter(|v| {
            v.variable_type == VariableType::Integer && v.causality == Causality::Parameter
        })
    {
        let (lo, hi) = (v.min.unwrap_or(0.0) as i32, v.max.unwrap_or(0.0) as i32);
        let values: Vec<i32> = if hi >= lo && hi - lo < 4 {
            (lo..=hi).collect()
        } else {
            vec![v.start_as_f64().unwrap_or(0.0) as i32]
        };
        configurations = configurations
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |&x| {
                    let mut c = c.clone();
                    c.push((v.value_reference, x));
                    c
                })
            })
            .collect();
    }
    configurations
}

fn set_integers(instance: &Instance, configuration: &[(u32, i32)]) {
    let (vrs, values): (Vec<u32>, Vec<i32>) = configuration.iter().copied().unzip();
    assert_ok(instance.set_integer(&vrs, &values), "Integer parameters");
}

fn all_real_parameters(fmu: &Fmu) -> Vec<ScalarVariable> {
    fmu.description()
        .variables
        .iter()
        .filter(|v| is_real(v) && v.causality == Causality::Parameter)
        .cloned()
        .collect()
}

/// Input operating points: the generic pattern, and for CvsaDamper points chosen to reach
/// both sides of v = 0, inside and beyond both end stops, currents inside and above the valve's
/// range, the regularisation band of the inverse and feasible force requests on both sides.
fn input_points(fmu: &Fmu) -> Vec<Vec<f64>> {
    let inputs = real_inputs(fmu);
    let mut points: Vec<Vec<f64>> = [0, 3, 7, 11, 19, 23]
        .into_iter()
        .map(|k| input_values(&inputs, k))
        .collect();
    if fmu.model_name() == "CvsaDamper" {
        let names: Vec<&str> = inputs.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "rattle_extension",
                "rattle_velocity",
                "current",
                "force_request"
            ]
        );
        for point in [
            [0.0, 0.3, 0.8, 1500.0],
            [0.12, -0.5, 1.2, -800.0],
            [-0.15, 0.05, 0.5, 600.0],
            [0.05, -1.2, 1.5, -2000.0],
            [0.0, 0.005, 1.0, 100.0],
            [0.0, -0.004, 0.9, -60.0],
            [0.02, 0.4, 1.8, 1000.0],
        ] {
            points.push(point.to_vec());
        }
    }
    points
}

fn outputs_at(instance: &Instance, vrs: &[u32]) -> Vec<f64> {
    let (status, values) = instance.get_real(vrs);
    assert_ok(status, "fmi2GetReal");
    values
}

/// What the comparisons at the operating points found.
#[derive(Default)]
struct Coverage {
    /// Per listed pair: comparisons with a non-zero finite difference.
    nonzero: BTreeMap<(String, String), usize>,
    compared: usize,
}

/// Compares every (unknown, known) pair of `mode` at the instance's current values.
fn check_here(fmu: &Fmu, instance: &Instance, mode: &Mode, coverage: &mut Coverage) {
    let unknown_vrs = vrs(&mode.unknowns);
    let center = outputs_at(instance, &unknown_vrs);
    for known in &mode.knowns {
        let vr = known.value_reference;
        let (_, x) = instance.get_real(&[vr]);
        let x = x[0];
        let h = 1e-6 * known.nominal.unwrap_or(1.0).abs().max(x.abs()).max(1e-3);
        let inside = |y: f64| known.min.is_none_or(|m| y >= m) && known.max.is_none_or(|m| y <= m);
        if !(inside(x - h) && inside(x + h)) {
            continue; // on a bound: no central difference
        }
        assert_ok(instance.set_real(&[vr], &[x + h]), "x + h");
        let plus = outputs_at(instance, &unknown_vrs);
        assert_ok(instance.set_real(&[vr], &[x - h]), "x - h");
        let minus = outputs_at(instance, &unknown_vrs);
        assert_ok(instance.set_real(&[vr], &[x]), "back");
        // All unknowns at once, seed e_j; a seed of 2 doubles the result.
        let (status, dd) = instance.get_directional_derivative(&unknown_vrs, &[vr], &[1.0]);
        assert_ok(
            status,
            &format!(
                "{} {}: fmi2GetDirectionalDerivative w.r.t. {}: {:?}",
                fmu.model_name(),
                mode.name,
                known.name,
                instance.log()
            ),
        );
        let (_, dd2) = instance.get_directional_derivative(&unknown_vrs, &[vr], &[2.0]);
        for (o, unknown) in mode.unknowns.iter().enumerate() {
            let what = format!(
                "{} {}: d {} / d {} at {} = {x}",
                fmu.model_name(),
                mode.name,
                unknown.name,
                known.name,
                known.name
            );
            assert_eq!(dd2[o], 2.0 * dd[o], "{what}: seed linearity");
            // Rounding of a difference quotient: a few ulps of the values over h.
            let noise =
                1e3 * f64::EPSILON * (center[o].abs() + unknown.nominal.unwrap_or(1.0).abs()) / h;
            let forward = (plus[o] - center[o]) / h;
            let backward = (center[o] - minus[o]) / h;
            let central = (plus[o] - minus[o]) / (2.0 * h);
            let pair = (unknown.name.clone(), known.name.clone());
            if !mode.listed.contains(&pair) {
                assert_eq!(dd[o], 0.0, "{what}: not a listed dependency");
                assert!(
                    central.abs() <= noise,
                    "{what}: not a listed dependency, yet the difference is {central}"
                );
                continue;
            }
            if (forward - backward).abs() > 1e-3 * forward.abs().max(backward.abs()) + noise {
                continue; // a kink (saturation, end stop, side switch) within ±h
            }
            assert!(
                (dd[o] - central).abs() <= 1e-5 * central.abs().max(dd[o].abs()) + noise,
                "{what}: directional derivative {}, central difference {central}",
                dd[o]
            );
            coverage.compared += 1;
            if central.abs() > noise {
                *coverage.nonzero.entry(pair).or_default() += 1;
            }
        }
    }
}

/// Every listed pair was compared with a non-zero difference somewhere.
fn assert_covered(fmu: &Fmu, mode: &Mode, coverage: &Coverage) {
    let missing: Vec<&(String, String)> = mode
        .listed
        .iter()
        .filter(|pair| !coverage.nonzero.contains_key(*pair))
        .collect();
    assert!(
        missing.is_empty(),
        "{} {}: listed dependencies never compared with a non-zero difference: {missing:?}",
        fmu.model_name(),
        mode.name
    );
    assert!(coverage.compared > 0);
}

#[test]
fn initialization_mode_derivatives_cover_every_initial_unknown_dependency() {
    for fmu in fmus_with_derivatives() {
        let mode = initialization_mode(&fmu);
        let inputs = real_inputs(&fmu);
        let parameters = all_real_parameters(&fmu);
        let mut coverage = Coverage::default();
        let configurations = integer_configurations(&fmu);
        for (n, point) in input_points(&fmu).iter().enumerate() {
            for configuration in &configurations {
                let instance = instance_in(&fmu, Reachable::InitializationMode, "init derivatives")
                    .expect("Initialization Mode is reachable");
                set_integers(&instance, configuration);
                assert_ok(
                    instance.set_real(&vrs(&parameters), &parameter_values(&parameters, n % 3)),
                    "parameters",
                );
                assert_ok(instance.set_real(&vrs(&inputs), point), "inputs");
                check_here(&fmu, &instance, &mode, &mut coverage);
            }
        }
        assert_covered(&fmu, &mode, &coverage);

        // Unknowns are initial unknowns, knowns are inputs and parameters.
        let instance = instance_in(&fmu, Reachable::InitializationMode, "init refusals").unwrap();
        let unknown = vrs(&mode.unknowns);
        let (input, parameter) = (vrs(&inputs), vrs(&parameters));
        assert_ok(
            instance
                .get_directional_derivative(&unknown, &parameter[..1], &[1.0])
                .0,
            "a parameter is a known in Initialization Mode",
        );
        for (unknowns, knowns) in [(&input[..1], &input[..1]), (&unknown[..1], &unknown[..1])] {
            assert_eq!(
                instance
                    .get_directional_derivative(unknowns, knowns, &[1.0])
                    .0,
                Status::Error
            );
        }
    }
}

#[test]
fn step_mode_derivatives_cover_every_output_dependency() {
    for fmu in fmus_with_derivatives() {
        let mode = step_mode(&fmu);
        let inputs = real_inputs(&fmu);
        let parameters = all_real_parameters(&fmu);
        let mut coverage = Coverage::default();
        let configurations = integer_configurations(&fmu);
        for k in 0..3 {
            for configuration in &configurations {
                let instance = instantiated(&fmu, "step derivatives");
                set_integers(&instance, configuration);
                assert_ok(
                    instance.enter_initialization_mode(),
                    "fmi2EnterInitializationMode",
                );
                assert_ok(
                    instance.set_real(&vrs(&parameters), &parameter_values(&parameters, k)),
                    "parameters",
                );
                assert_ok(
                    instance.exit_initialization_mode(),
                    "fmi2ExitInitializationMode",
                );
                for point in input_points(&fmu) {
                    assert_ok(instance.set_real(&vrs(&inputs), &point), "inputs");
                    check_here(&fmu, &instance, &mode, &mut coverage);
                }
            }
        }
        assert_covered(&fmu, &mode, &coverage);

        // Only outputs as unknowns and inputs as knowns (parameters only during initialization).
        let instance = initialized(&fmu, "step refusals");
        let out = vrs(&mode.unknowns);
        let input = vrs(&inputs);
        for (unknowns, knowns, seed) in [
            (&input[..1], &input[..1], 1.0),
            (&out[..1], &out[..1], 1.0),
            (&out[..1], &vrs(&parameters)[..1], 1.0),
            (&out[..1], &input[..1], f64::NAN),
            (&out[..1], &[unknown_vr(&fmu)][..], 1.0),
        ] {
            assert_eq!(
                instance
                    .get_directional_derivative(unknowns, knowns, &[seed])
                    .0,
                Status::Error,
                "unknowns {unknowns:?}, knowns {knowns:?}, seed {seed}"
            );
        }
    }
}
