//! fmi2GetDirectionalDerivative against central finite differences of the outputs, for every
//! FMU that declares providesDirectionalDerivative.

mod common;

use common::*;
use suspension_fmu::model_description::ScalarVariable;
use suspension_fmu_host::{Fmu, Instance, Status};

fn provides_derivatives(fmu: &Fmu) -> bool {
    fmu.description()
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.provides_directional_derivative)
}

fn outputs_at(instance: &Instance, out_vrs: &[u32]) -> Vec<f64> {
    let (status, values) = instance.get_real(out_vrs);
    assert_ok(status, "fmi2GetReal");
    values
}

/// Checks every (output, input) pair at the operating point `point` (one value per input).
/// Pairs where the forward and backward differences disagree (a kink within ±h) are skipped;
/// returns how many pairs were compared.
fn check_point(fmu: &Fmu, instance: &Instance, inputs: &[ScalarVariable], point: &[f64]) -> usize {
    let in_vrs = vrs(inputs);
    let out_vrs = vrs(&real_outputs(fmu));
    assert_ok(instance.set_real(&in_vrs, point), "operating point");
    let center = outputs_at(instance, &out_vrs);
    let mut compared = 0;
    for (j, input) in inputs.iter().enumerate() {
        let x = point[j];
        let h = 1e-6 * input.nominal.unwrap_or(1.0).abs().max(x.abs()).max(1e-3);
        let inside = |y: f64| input.min.is_none_or(|m| y >= m) && input.max.is_none_or(|m| y <= m);
        if !(inside(x - h) && inside(x + h)) {
            continue; // on a bound: no central difference
        }
        let mut shifted = point.to_vec();
        shifted[j] = x + h;
        assert_ok(instance.set_real(&in_vrs, &shifted), "x + h");
        let plus = outputs_at(instance, &out_vrs);
        shifted[j] = x - h;
        assert_ok(instance.set_real(&in_vrs, &shifted), "x - h");
        let minus = outputs_at(instance, &out_vrs);
        assert_ok(instance.set_real(&in_vrs, point), "back");
        // All unknowns at once, seed e_j.
        let (status, dd) = instance.get_directional_derivative(&out_vrs, &[in_vrs[j]], &[1.0]);
        assert_ok(status, "fmi2GetDirectionalDerivative");
        // A seed of 2 doubles the result (linearity in the seed).
        let (_, dd2) = instance.get_directional_derivative(&out_vrs, &[in_vrs[j]], &[2.0]);
        for (o, output) in real_outputs(fmu).iter().enumerate() {
            let forward = (plus[o] - center[o]) / h;
            let backward = (center[o] - minus[o]) / h;
            let central = (plus[o] - minus[o]) / (2.0 * h);
            let scale = central
                .abs()
                .max(1e-3 * output.nominal.unwrap_or(1.0).abs())
                .max(1e-9);
            if (forward - backward).abs() > 1e-3 * scale.max(forward.abs()) {
                continue; // a kink (saturation, end stop, side switch) within ±h
            }
            assert!(
                (dd[o] - central).abs() <= 1e-4 * scale,
                "{}: d {} / d {} at {point:?}: directional derivative {}, finite difference {central}",
                fmu.model_name(),
                output.name,
                input.name,
                dd[o]
            );
            assert_eq!(
                dd2[o],
                2.0 * dd[o],
                "seed linearity of d {} / d {}",
                output.name,
                input.name
            );
            compared += 1;
        }
    }
    compared
}

#[test]
fn directional_derivatives_match_central_finite_differences() {
    for fmu in open_all().into_iter().filter(provides_derivatives) {
        let instance = initialized(&fmu, "derivatives");
        let inputs = real_inputs(&fmu);
        let mut compared = 0;
        // Generic operating points from the input pattern.
        for k in [0, 3, 7, 11, 19, 23] {
            compared += check_point(&fmu, &instance, &inputs, &input_values(&inputs, k));
        }
        // Operating points chosen for CvsaDamper: both sides of v = 0, inside and beyond the
        // end stops, unsaturated currents and feasible force requests.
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
            let before = compared;
            for point in [
                [0.0, 0.3, 0.8, 1500.0],
                [0.12, -0.5, 1.2, -800.0],
                [-0.15, 0.05, 0.5, 600.0],
                [0.05, -1.2, 1.5, -2000.0],
                [0.0, 0.005, 1.0, 100.0],
            ] {
                compared += check_point(&fmu, &instance, &inputs, &point);
            }
            // 4 outputs x 4 inputs at 5 points, none near a kink.
            assert_eq!(
                compared - before,
                80,
                "every pair compared at the chosen points"
            );
        }
        assert!(compared > 0);
        // Only outputs as unknowns and inputs as knowns.
        let out = vrs(&real_outputs(&fmu));
        let input = vrs(&inputs);
        assert_eq!(
            instance
                .get_directional_derivative(&input[..1], &input[..1], &[1.0])
                .0,
            Status::Error
        );
        assert_eq!(
            instance
                .get_directional_derivative(&out[..1], &out[..1], &[1.0])
                .0,
            Status::Error
        );
        assert_eq!(
            instance
                .get_directional_derivative(&out[..1], &input[..1], &[f64::NAN])
                .0,
            Status::Error
        );
        assert_eq!(
            instance
                .get_directional_derivative(&out[..1], &[unknown_vr(&fmu)], &[1.0])
                .0,
            Status::Error
        );
    }
}
