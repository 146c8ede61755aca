//! Linearisation of two mechanisms with closed-form answers: a compound pendulum balanced upright
//! (statically unstable, its stiffness only gravity and the geometric stiffness of the pivot's
//! reaction) beside a slider on a spring-damper.
use super::*;
use crate::mbs::file::MechanismFile;
use nalgebra::Vector3;

const G: f64 = 9.81;
/// Pendulum: mass, inertia about the CoM, CoM above the pivot; slider: mass, spring, damper.
const M_P: f64 = 1.0;
const I_P: f64 = 0.01;
const L_P: f64 = 1.0;
/// A pendulum this long makes Φ_qᵀ Φ_q's largest eigenvalue about 1e5.
const LONG: f64 = 300.0;
const M_S: f64 = 2.0;
const K_S: f64 = 800.0;
const C_S: f64 = 6.0;

fn mechanism(l: f64) -> System {
    let json = format!(
        r#"{{
  "name": "linear_test", "gravity": [0.0, -{G}, 0.0],
  "bodies": [
    {{ "name": "pendulum", "mass": {M_P}, "inertia": [{I_P}, {I_P}, {I_P}], "position": [0.0, {l}, 0.0] }},
    {{ "name": "slider", "mass": {M_S}, "inertia": [0.1, 0.1, 0.1], "position": [5.0, 0.0, 0.0] }}
  ],
  "joints": [
    {{ "type": "revolute", "name": "pivot", "body1": "ground", "body2": "pendulum", "point": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0] }},
    {{ "type": "prismatic", "name": "slide", "body1": "ground", "body2": "slider", "point": [5.0, 0.0, 0.0], "axis": [0.0, 1.0, 0.0] }}
  ],
  "forces": [
    {{ "type": "spring_damper", "name": "spring", "body1": "ground", "point1": [5.0, 1.0, 0.0], "body2": "slider", "point2": [5.0, 0.0, 0.0], "stiffness": {K_S}, "damping": {C_S} }}
  ]
}}"#
    );
    let mut system = MechanismFile::from_json(&json)
        .unwrap()
        .build_system()
        .unwrap();
    system.static_equilibrium().unwrap();
    system
}

/// The pendulum turning about the pivot (ω × r = ẑ × ŷ = −x̂ per unit ω_z) and the slider moving
/// up, as unit vectors of absolute tangent coordinates.
fn tangents(l: f64) -> [DVector<f64>; 2] {
    let mut turn = DVector::zeros(12);
    turn[0] = -l;
    turn[5] = 1.0;
    let turn = &turn / turn.norm();
    let mut slide = DVector::zeros(12);
    slide[7] = 1.0;
    [turn, slide]
}

#[test]
fn the_equilibrium_linearised_about_has_the_spring_sagging_by_its_load() {
    let system = mechanism(L_P);
    let (pendulum, slider) = (system.states().body(0), system.states().body(1));
    assert!((pendulum.position() - Vector3::new(0.0, L_P, 0.0)).amax() < 1e-12);
    let sag = M_S * G / K_S;
    let expected = Vector3::new(5.0, -sag, 0.0);
    assert!(
        (slider.position() - expected).amax() < 1e-12,
        "{}",
        slider.position()
    );
    let (p, v) = system.violation();
    assert!(p < 1e-11 && v < 1e-11);
}

#[test]
fn reduced_matrices_are_the_quadratic_forms_of_the_tangent_motions() {
    let mut system = mechanism(L_P);
    let model = linearize(&mut system);
    assert_eq!(model.basis.shape(), (12, 2));
    let [turn, slide] = tangents(L_P);
    // Both motions lie in the basis' span (orthonormal): N Nᵀ t = t; z = Nᵀ t.
    let z: Vec<DVector<f64>> = [&turn, &slide]
        .iter()
        .map(|t| {
            let z = model.basis.transpose() * *t;
            assert!((&model.basis * &z - *t).amax() < 1e-9, "{t} not tangent");
            z
        })
        .collect();
    let form = |a: &DMatrix<f64>, i: usize, j: usize| (z[i].transpose() * a * &z[j])[0];
    // Turning: ½ (m L² + I) of mass, ½ (−m g L) of stiffness (unstable: gravity above the
    // pivot); sliding: m, Ks, Ns; no coupling.
    let expected = [
        (&model.mass, [0.5 * (M_P * L_P * L_P + I_P), M_S]),
        (&model.stiffness, [-0.5 * M_P * G * L_P, K_S]),
        (&model.damping, [0.0, C_S]),
    ];
    for (a, [e0, e1]) in expected {
        assert!((form(a, 0, 0) - e0).abs() < 1e-6 * (1.0 + e0.abs()), "{a}");
        assert!((form(a, 1, 1) - e1).abs() < 1e-6 * e1, "{a}");
        assert!(form(a, 0, 1).abs() < 1e-6, "{a}");
        assert!((a - a.transpose()).amax() == 0.0, "{a}");
    }
}

#[test]
fn modes_are_sorted_by_signed_omega_squared_with_unit_max_norm_shapes() {
    for l in [L_P, LONG] {
        let modes = linearize(&mut mechanism(l)).modes().unwrap();
        assert_eq!(modes.len(), 2, "L = {l}");
        // The inverted pendulum: ω² = −m g L / (m L² + I); the slider: Ks / m.
        let w2 = [-M_P * G * l / (M_P * l * l + I_P), K_S / M_S];
        for ((mode, w2), t) in modes.iter().zip(w2).zip(tangents(l)) {
            assert!(
                (mode.omega_squared - w2).abs() < 1e-6 * w2.abs(),
                "{mode:?}"
            );
            let f = w2.signum() * w2.abs().sqrt() / (2.0 * std::f64::consts::PI);
            assert!((mode.frequency_hz - f).abs() < 1e-6 * f.abs(), "{mode:?}");
            // The shape is the tangent motion scaled to a largest entry of magnitude 1.
            let scaled = &t / t.amax();
            let sign = mode.shape.dot(&scaled).signum();
            assert!((&mode.shape * sign - scaled).amax() < 1e-6, "{mode:?}");
        }
    }
}

#[test]
fn a_mass_matrix_that_is_not_positive_definite_is_an_error() {
    let mut model = linearize(&mut mechanism(L_P));
    model.mass[(0, 0)] = -1.0;
    let error = model.modes().unwrap_err().to_string();
    assert!(error.contains("not positive definite"), "{error}");
}
