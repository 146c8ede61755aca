//! The controller against independent expectations: analytic integrator responses and a
//! scalar re-derivation of the whole law (normal equations by Cramer's rule, the closed-form
//! inverse of the CVSA map written out from its formula).

use super::*;

const GEOMETRY: CornerGeometry = CornerGeometry::REFERENCE;

fn standard() -> SemiActiveController {
    SemiActiveController::standard(ModalTransform::new(&GEOMETRY).unwrap())
}

fn at_rest() -> ControllerState {
    ControllerState::default()
}

// ----- the independent scalar re-derivation -----------------------------------------------

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Solves m c = r by Cramer's rule.
fn cramer(m: [[f64; 3]; 3], r: [f64; 3]) -> [f64; 3] {
    let d = det3(m);
    std::array::from_fn(|k| {
        let mut mk = m;
        for (row, value) in mk.iter_mut().zip(r) {
            row[k] = value;
        }
        det3(mk) / d
    })
}

/// GᵀG with G rows [1, y, −x].
fn normal_matrix(g: &CornerGeometry) -> [[f64; 3]; 3] {
    let col = |j: usize, i: usize| match j {
        0 => 1.0,
        1 => g.y[i],
        _ => -g.x[i],
    };
    std::array::from_fn(|j| std::array::from_fn(|k| (0..4).map(|i| col(j, i) * col(k, i)).sum()))
}

/// Least-squares modal accelerations: (GᵀG) q = Gᵀ a.
fn scalar_modal(g: &CornerGeometry, a: [f64; 4]) -> [f64; 3] {
    let rhs = [
        a.iter().sum(),
        (0..4).map(|i| g.y[i] * a[i]).sum(),
        (0..4).map(|i| -g.x[i] * a[i]).sum(),
    ];
    cramer(normal_matrix(g), rhs)
}

/// f = G (GᵀG)⁻¹ Q.
fn scalar_corner_forces(g: &CornerGeometry, demand: [f64; 3]) -> [f64; 4] {
    let c = cramer(normal_matrix(g), demand);
    std::array::from_fn(|i| c[0] + g.y[i] * c[1] - g.x[i] * c[2])
}

/// The closed-form inverse of the reference CVSA map (u affine in the force at the regularised
/// velocity), the floor i_min for a request the damper cannot realise, then bias and saturation.
fn scalar_current(force_request: f64, v: f64, bias: f64) -> f64 {
    let command = if force_request * v > 0.0 {
        let v_reg = if v >= 0.0 { v.max(0.01) } else { v.min(-0.01) };
        let th = (v_reg / 0.1).tanh();
        let s = if v_reg >= 0.0 { 1.0 } else { 0.5 };
        let u = (force_request / s - 400.0 * th - 800.0 * v_reg)
            / ((3000.0 - 400.0) * th + (3000.0 - 800.0) * v_reg);
        0.3 + 1.3 * u.clamp(0.0, 1.0)
    } else {
        0.3
    };
    (command + bias).clamp(0.3, 1.6)
}

/// The whole law for the standard gains with K_pitch_p = 300 N m s²/rad.
fn scalar_controller(v_modal: [f64; 3], a: [f64; 4], v: [f64; 4]) -> [f64; 4] {
    let q = scalar_modal(&GEOMETRY, a);
    let demand = [
        -13_000.0 * v_modal[0],
        -7_400.0 * v_modal[1],
        -24_000.0 * v_modal[2] - 300.0 * q[2],
    ];
    let f = scalar_corner_forces(&GEOMETRY, demand);
    std::array::from_fn(|i| scalar_current(-f[i], v[i], 0.1))
}

// ----- tests --------------------------------------------------------------------------------

#[test]
fn the_modal_transform_matches_the_normal_equations() {
    let t = ModalTransform::new(&GEOMETRY).unwrap();
    for a in [[1.0, 2.0, -0.5, 0.3], [-3.0, 0.1, 0.2, 4.0]] {
        let (ours, theirs) = (t.modal(&a), scalar_modal(&GEOMETRY, a));
        for (x, y) in ours.iter().zip(theirs) {
            assert!((x - y).abs() < 1e-12, "{ours:?} vs {theirs:?}");
        }
    }
}

#[test]
fn the_leaky_integrator_follows_the_analytic_step_response() {
    let mut controller = standard();
    let h = 1e-3;
    for f_cut in [0.25, 1.0, 0.0] {
        controller.gains.cut_frequency = f_cut;
        let omega = 2.0 * PI * f_cut;
        // A step of 2 m/s² in heave and of −0.8 rad/s² in pitch at t = 0.
        let a: [f64; 4] = std::array::from_fn(|i| 2.0 - GEOMETRY.x[i] * -0.8);
        let measured = Measurements {
            body_acceleration: a,
            rattle_velocity: [0.0; 4],
        };
        let mut state = at_rest();
        for n in 1..=3000 {
            controller.advance(&mut state, &measured, h);
            let t = n as f64 * h;
            let response = if omega > 0.0 {
                (1.0 - (-omega * t).exp()) / omega
            } else {
                t
            };
            let expected = [2.0 * response, 0.0, -0.8 * response];
            for (x, y) in state.modal_velocity.iter().zip(expected) {
                assert!(
                    (x - y).abs() <= 1e-11 * response.max(1.0),
                    "f_cut {f_cut}, t {t}: {:?} vs {expected:?}",
                    state.modal_velocity
                );
            }
        }
    }
}

#[test]
fn the_discretisation_is_exact_for_any_step() {
    // One step of 0.1 s and a hundred of 1 ms reach the same state for a held input.
    let controller = standard();
    let measured = Measurements {
        body_acceleration: [1.0, 1.5, -0.5, 0.2],
        rattle_velocity: [0.0; 4],
    };
    let (mut one, mut many) = (at_rest(), at_rest());
    controller.advance(&mut one, &measured, 0.1);
    for _ in 0..100 {
        controller.advance(&mut many, &measured, 1e-3);
    }
    for (x, y) in one.modal_velocity.iter().zip(many.modal_velocity) {
        assert!((x - y).abs() < 1e-14, "{one:?} vs {many:?}");
    }
}

#[test]
fn a_request_the_damper_cannot_realise_gives_the_biased_floor_current() {
    let mut controller = standard();
    for (bias, expected) in [(0.1, 0.4), (0.0, 0.3), (1.5, 1.6), (-0.2, 0.3)] {
        controller.gains.current_bias = bias;
        for (force, v) in [(500.0, -0.2), (-500.0, 0.2), (800.0, 0.0), (-800.0, 0.0)] {
            let i = controller.valve_current(force, v);
            assert!(
                (i - expected).abs() < 1e-15,
                "bias {bias}, F {force}, v {v}: {i}"
            );
        }
    }
}

#[test]
fn a_feasible_request_gets_the_current_that_realises_it() {
    let mut controller = standard();
    controller.gains.current_bias = 0.0;
    for (i, v) in [(0.8, 0.3), (1.2, -0.4), (0.5, 0.02)] {
        let force = controller.map.force(i, v);
        assert!((controller.valve_current(force, v) - i).abs() < 1e-12);
    }
}

#[test]
fn the_whole_controller_matches_the_scalar_re_derivation() {
    let mut controller = standard();
    controller.gains.pitch_proportional = 300.0;
    let cases = [
        // body rising in heave, all dampers extending: every request feasible
        (
            [0.08, 0.0, 0.0],
            [0.5, 0.4, -0.2, 0.1],
            [0.15, 0.12, 0.2, 0.18],
        ),
        // mixed directions: some corners fall back to the floor
        (
            [-0.05, 0.1, 0.02],
            [-1.0, 2.0, 0.3, -0.4],
            [0.3, -0.25, -0.05, 0.004],
        ),
        // a large demand that saturates at i_max
        (
            [0.6, -0.3, 0.2],
            [3.0, -2.0, 1.0, 0.0],
            [0.02, 0.5, 0.01, -0.3],
        ),
        // at rest
        ([0.0, 0.0, 0.0], [0.0; 4], [0.0; 4]),
    ];
    for (v_modal, a, v) in cases {
        let state = ControllerState::from_array(v_modal);
        let measured = Measurements {
            body_acceleration: a,
            rattle_velocity: v,
        };
        let ours = controller.currents(&state, &measured);
        let theirs = scalar_controller(v_modal, a, v);
        for (x, y) in ours.iter().zip(theirs) {
            assert!((x - y).abs() < 1e-9, "{v_modal:?}: {ours:?} vs {theirs:?}");
        }
    }
}

#[test]
fn the_proportional_pitch_gain_acts_on_the_pitch_acceleration() {
    let mut controller = standard();
    controller.gains.pitch_proportional = 500.0;
    // Pitch acceleration 2 rad/s², no velocity estimate: M_p = −1000 N m.
    let a: [f64; 4] = std::array::from_fn(|i| -GEOMETRY.x[i] * 2.0);
    let measured = Measurements {
        body_acceleration: a,
        rattle_velocity: [0.0; 4],
    };
    let demand = controller.modal_demand(&at_rest(), &measured);
    assert!((demand[2] + 1000.0).abs() < 1e-9, "{demand:?}");
    assert_eq!((demand[0], demand[1]), (0.0, 0.0));
    // The nose is accelerating downward (θ'' > 0): the corner forces lift the front and pull
    // the rear down.
    let f = scalar_corner_forces(&GEOMETRY, demand);
    assert!(
        f[0] > 0.0 && f[1] > 0.0 && f[2] < 0.0 && f[3] < 0.0,
        "{f:?}"
    );
}

#[test]
fn skyhook_stiffens_only_the_dampers_that_can_oppose_the_body_velocity() {
    let controller = standard();
    // Body rising at 0.5 m/s: the controller wants downward forces of about 1.6 kN per corner,
    // i.e. damper tension, which an extending damper gives and a compressing one cannot.
    let state = ControllerState::from_array([0.5, 0.0, 0.0]);
    let measured = Measurements {
        body_acceleration: [0.0; 4],
        rattle_velocity: [0.2, 0.2, -0.2, -0.2],
    };
    let i = controller.currents(&state, &measured);
    assert!(i[0] > 0.4 && i[1] > 0.4, "{i:?}");
    assert_eq!([i[2], i[3]], [0.4, 0.4]);
}

#[test]
fn passive_mode_outputs_the_passive_current_whatever_the_inputs() {
    let mut controller = standard();
    controller.mode = Mode::Passive;
    let state = ControllerState::from_array([0.3, -0.1, 0.2]);
    let measured = Measurements {
        body_acceleration: [1.0, -2.0, 3.0, 0.5],
        rattle_velocity: [0.4, -0.3, 0.1, 0.0],
    };
    assert_eq!(controller.currents(&state, &measured), [0.75; 4]);
    controller.passive_current = 2.0;
    assert_eq!(controller.currents(&state, &measured), [1.6; 4]);
}
