//! The built-in elements against hand calculations of their force laws on simple poses (a
//! quarter turn about z maps body x to global y and body y to −x), and against physics: the
//! power an element delivers to the bodies is minus the rate of its potential energy minus
//! what its damper dissipates, along general motions (central differences of the energy).
use super::*;
use crate::mbs::body::{BodyState, RigidBody};
use crate::mbs::signal::{Inputs, TimeFunction};
use nalgebra::UnitQuaternion;
use std::f64::consts::FRAC_PI_2;

fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
    (a - Vector3::from(b)).norm() <= 1e-12 * (1.0 + a.norm())
}

fn assert_near(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} != {b}");
}

fn rz(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle)
}

fn marker(body: usize, point: [f64; 3]) -> Marker {
    Marker {
        body: BodyRef::Body(body),
        point: Vector3::from(point),
        frame: Matrix3::identity(),
    }
}

fn body(p: [f64; 3], q: UnitQuaternion<f64>, v: [f64; 3], w: [f64; 3]) -> BodyState {
    BodyState::new(Vector3::from(p), q, Vector3::from(v), Vector3::from(w))
}

/// Masses 2 and 3 kg.
fn rigid_bodies() -> Vec<RigidBody> {
    [2.0, 3.0]
        .map(|mass| RigidBody {
            name: String::new(),
            mass,
            inertia: Matrix3::identity(),
        })
        .to_vec()
}

/// The forces of `e` on two bodies (2 and 3 kg) at `states`, time t.
fn forces(e: &dyn ForceElement, states: &BodyStates, t: f64) -> GeneralizedForces {
    let (inputs, bodies) = (Inputs::default(), rigid_bodies());
    let mut f = GeneralizedForces::new(2);
    e.apply(
        &context(states, t, &inputs, &bodies),
        ElementState::NONE,
        &mut f,
    );
    f
}

fn context<'a>(
    states: &'a BodyStates,
    time: f64,
    inputs: &'a Inputs,
    bodies: &'a [RigidBody],
) -> ForceContext<'a> {
    ForceContext {
        states,
        time,
        inputs,
        bodies,
    }
}

/// (measure, potential energy) of `e` at `states`, time t.
fn measure_and_energy(
    e: &dyn ForceElement,
    states: &BodyStates,
    t: f64,
) -> (Option<ElementMeasure>, f64) {
    let (inputs, bodies) = (Inputs::default(), rigid_bodies());
    let ctx = context(states, t, &inputs, &bodies);
    (
        e.measure(&ctx, ElementState::NONE),
        e.potential_energy(&ctx, ElementState::NONE),
    )
}

fn polynomial(c: &[f64]) -> Signal {
    Signal::Function(TimeFunction::Polynomial(c.to_vec()))
}

#[test]
fn gravity_pulls_each_body_by_its_weight_and_stores_minus_m_g_dot_p() {
    let g = Gravity {
        acceleration: Vector3::new(1.0, -2.0, -10.0),
    };
    let s = BodyStates::new(vec![
        body([1.0, 2.0, 3.0], rz(0.3), [0.0; 3], [1.0, 0.0, 0.0]),
        body([-1.0, 0.5, 2.0], rz(-1.0), [0.0; 3], [0.0; 3]),
    ]);
    let f = forces(&g, &s, 0.0);
    assert_eq!(f.force(0), Vector3::new(2.0, -4.0, -20.0));
    assert_eq!(f.force(1), Vector3::new(3.0, -6.0, -30.0));
    assert_eq!(
        (f.torque(0), f.torque(1)),
        (Vector3::zeros(), Vector3::zeros())
    );
    // −(2 (1 − 4 − 30) + 3 (−1 − 1 − 20)) = 132 J.
    assert_near(measure_and_energy(&g, &s, 0.0).1, 132.0);
    assert_eq!(g.name(), "gravity");
}

/// Slopes −2, 1 and 2 between the knots −1, 0, 1, 3.
fn curve() -> Curve {
    Curve::new(&[[-1.0, 2.0], [0.0, 0.0], [1.0, 1.0], [3.0, 5.0]]).unwrap()
}

#[test]
fn a_curve_needs_two_increasing_knots_interpolates_and_extrapolates_linearly() {
    assert!(Curve::new(&[[0.0, 1.0]]).is_none());
    assert!(Curve::new(&[[0.0, 1.0], [0.0, 2.0]]).is_none());
    assert!(Curve::new(&[[0.0, 1.0], [1.0, 2.0], [0.5, 0.0]]).is_none());
    let c = curve();
    for (x, y) in [
        (-2.0, 4.0),
        (-1.0, 2.0),
        (-0.5, 1.0),
        (0.0, 0.0),
        (0.5, 0.5),
        (1.0, 1.0),
        (2.0, 3.0),
        (3.0, 5.0),
        (4.0, 7.0),
    ] {
        assert_near(c.eval(x), y);
    }
}

#[test]
fn a_curves_integral_from_zero_is_the_area_under_its_segments() {
    // Trapezoids by hand: [0, 0.5] 0.125; [0, 1] 0.5, [1, 2] 2, [1, 3] 6, [3, 4] 6;
    // [−0.5, 0] 0.25, [−1, 0] 1, [−2, −1] 3 (negative x: minus the area from x to 0).
    let c = curve();
    for (x, area) in [
        (0.0, 0.0),
        (0.5, 0.125),
        (1.0, 0.5),
        (2.0, 2.5),
        (4.0, 12.5),
        (-0.5, -0.25),
        (-1.0, -1.0),
        (-2.0, -4.0),
    ] {
        assert_near(c.integral_from_zero(x), area);
    }
}

/// Marker 1 at body 0's point (1, 0, 0), body 0 at the origin moving at (0, 0, 0.5); marker 2
/// at body 1's point (0, 0, −1), body 1 at (1, 3, 5) moving at (0, 1, 1) and spinning at
/// (2, 0, 0): its velocity (0, 1, 1) + (2, 0, 0) × (0, 0, −1) = (0, 3, 1). So d = (0, 3, 4),
/// L = 5, e = (0, 0.6, 0.8), L' = e · (0, 3, 0.5) = 2.2.
fn spring_pose() -> (BodyStates, Marker, Marker) {
    let s = BodyStates::new(vec![
        body([0.0; 3], rz(0.0), [0.0, 0.0, 0.5], [0.0; 3]),
        body([1.0, 3.0, 5.0], rz(0.0), [0.0, 1.0, 1.0], [2.0, 0.0, 0.0]),
    ]);
    (s, marker(0, [1.0, 0.0, 0.0]), marker(1, [0.0, 0.0, -1.0]))
}

fn spring(marker1: Marker, marker2: Marker) -> SpringDamper {
    SpringDamper {
        name: "spring".into(),
        marker1,
        marker2,
        stiffness: 100.0,
        damping: 10.0,
        free_length: 2.0,
        stiffness_curve: None,
        damping_curve: None,
        actuator: None,
    }
}

#[test]
fn spring_damper_tension_is_ks_deflection_plus_ns_rate_plus_actuator_along_the_line() {
    let (s, m1, m2) = spring_pose();
    let e = SpringDamper {
        actuator: Some(polynomial(&[1.0, 2.0])),
        ..spring(m1, m2)
    };
    // At t = 3 the actuator pushes 1 + 2·3 = 7 N: F = 100 (5 − 2) + 10 · 2.2 + 7 = 329 N.
    let t = 3.0;
    let f = forces(&e, &s, t);
    assert!(close(f.force(0), [0.0, 197.4, 263.2]), "{}", f.force(0));
    assert!(close(f.force(1), [0.0, -197.4, -263.2]), "{}", f.force(1));
    // (1, 0, 0) × F and (0, 0, −1) × (−F).
    assert!(close(f.torque(0), [0.0, -263.2, 197.4]), "{}", f.torque(0));
    assert!(close(f.torque(1), [-197.4, 0.0, 0.0]), "{}", f.torque(1));
    let (m, energy) = measure_and_energy(&e, &s, t);
    let m = m.unwrap();
    assert_near(m.coordinate, 5.0);
    assert_near(m.rate, 2.2);
    assert_near(m.force, 329.0);
    // Only the spring stores energy: ½ 100 · 3².
    assert_near(energy, 450.0);
    assert_eq!(e.name(), "spring");
}

#[test]
fn spring_damper_curves_replace_the_linear_laws_and_the_energy_is_the_curves_integral() {
    let (s, m1, m2) = spring_pose();
    let e = SpringDamper {
        stiffness_curve: Some(curve()),
        damping_curve: Some(curve()),
        ..spring(m1, m2)
    };
    // y(3) = 5 N for the deflection 3 m, y(2.2) = 3.4 N for the rate 2.2 m/s; ∫_0^3 y = 6.5 J.
    let (m, energy) = measure_and_energy(&e, &s, 0.0);
    assert_near(m.unwrap().force, 8.4);
    assert_near(energy, 6.5);
    assert!(close(
        forces(&e, &s, 0.0).force(0),
        [0.0, 8.4 * 0.6, 8.4 * 0.8]
    ));
}

/// Body 0 turned by a general rotation q0 spinning at ω0; marker 1's frame Rz(0.2), marker
/// 2's Rz(−0.4), body 1 turned q0 Rz(0.2) Rz(θ) Rz(0.4): marker 2's frame is marker 1's turned
/// by θ about its z axis q0 e_z. Body 1 spins at ω0 + 1.5 z1 + 0.7 x1 (x1 ⟂ z1): θ' = 1.5.
fn twisted_pose(theta: f64) -> (BodyStates, Marker, Marker, Vector3<f64>) {
    let q0 = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5);
    let frame1 = q0 * rz(0.2);
    let (x1, z1) = (frame1 * Vector3::x(), frame1 * Vector3::z());
    let w0 = Vector3::new(0.7, 0.2, -0.5);
    let w1 = w0 + 1.5 * z1 + 0.7 * x1;
    let s = BodyStates::new(vec![
        body([0.1, 0.2, 0.3], q0, [0.1, 0.0, 0.0], w0.into()),
        body(
            [1.0, -1.0, 0.5],
            frame1 * rz(theta) * rz(0.4),
            [0.0; 3],
            w1.into(),
        ),
    ]);
    let frame = |angle: f64| rz(angle).to_rotation_matrix().into_inner();
    let m1 = Marker {
        frame: frame(0.2),
        ..marker(0, [0.3, 0.0, 0.1])
    };
    let m2 = Marker {
        frame: frame(-0.4),
        ..marker(1, [0.0, -0.2, 0.0])
    };
    (s, m1, m2, z1)
}

#[test]
fn the_relative_angle_is_the_turn_of_marker_2_about_marker_1s_z_axis_in_every_quadrant() {
    for theta in [2.5, -2.0, 0.3, -0.7] {
        let (s, m1, m2, z1) = twisted_pose(theta);
        let (angle, rate, axis) = relative_angle(&s, &m1, &m2);
        assert!((angle - theta).abs() < 1e-12, "{angle} for {theta}");
        assert!((rate - 1.5).abs() < 1e-12, "{rate}");
        assert!((axis - z1).norm() < 1e-15, "{axis}");
    }
}

fn twist(marker1: Marker, marker2: Marker) -> RotationalSpringDamper {
    RotationalSpringDamper {
        name: "twist".into(),
        marker1,
        marker2,
        stiffness: 20.0,
        damping: 4.0,
        free_angle: 0.5,
    }
}

#[test]
fn a_rotational_spring_damper_twists_body_2_back_and_body_1_forward() {
    // M = 20 (2.5 − 0.5) + 4 · 1.5 = 46 N m about z1: −M on body 2, +M on body 1.
    let (s, m1, m2, z1) = twisted_pose(2.5);
    let e = twist(m1, m2);
    let f = forces(&e, &s, 0.0);
    assert!((f.torque(0) - 46.0 * z1).norm() < 1e-12, "{}", f.torque(0));
    assert!((f.torque(1) + 46.0 * z1).norm() < 1e-12, "{}", f.torque(1));
    assert_eq!(
        (f.force(0), f.force(1)),
        (Vector3::zeros(), Vector3::zeros())
    );
    let (m, energy) = measure_and_energy(&e, &s, 0.0);
    let m = m.unwrap();
    assert!((m.coordinate - 2.5).abs() < 1e-12 && (m.rate - 1.5).abs() < 1e-12);
    assert!((m.force - 46.0).abs() < 1e-11, "{}", m.force);
    assert!((energy - 40.0).abs() < 1e-11, "{energy}"); // ½ 20 · 2²
    assert_eq!(e.name(), "twist");
}

/// Marker 1: body 0's point (0, 1, 0), body 0 at (1, 0, 0) turned a quarter turn about z, so
/// frame 1 is that turn and the point is the origin, moving at (0.1, 0, 0) + (0, 0, 0.5) ×
/// (−1, 0, 0) = (0.1, −0.5, 0). Marker 2: body 1's centre at (0.02, −0.03, 0.01), turned from
/// frame 1 by the rotation vector (0.01, −0.02, 0.03) (frame-1 axes), moving at (0.3, 0.1, −0.4),
/// spinning at (0.1, 0.2, 0.8). In frame-1 axes (global (x, y, z) is (y, −x, z) there):
/// d = (−0.03, −0.02, 0.01), relative velocity (0.6, −0.2, −0.4), relative spin (0.2, −0.1, 0.3).
fn bushing() -> (Bushing, BodyStates) {
    let quarter = rz(FRAC_PI_2);
    let turn = UnitQuaternion::from_scaled_axis(Vector3::new(0.01, -0.02, 0.03));
    let s = BodyStates::new(vec![
        body([1.0, 0.0, 0.0], quarter, [0.1, 0.0, 0.0], [0.0, 0.0, 0.5]),
        body(
            [0.02, -0.03, 0.01],
            quarter * turn,
            [0.3, 0.1, -0.4],
            [0.1, 0.2, 0.8],
        ),
    ]);
    let e = Bushing {
        name: "bush".into(),
        marker1: marker(0, [0.0, 1.0, 0.0]),
        marker2: marker(1, [0.0; 3]),
        stiffness: [1000.0, 2000.0, 3000.0, 40.0, 50.0, 60.0],
        damping: [10.0, 20.0, 30.0, 0.4, 0.5, 0.6],
    };
    (e, s)
}

#[test]
fn a_bushing_resists_displacement_and_rotation_per_frame_1_axis_and_its_pair_is_moment_free() {
    let (e, s) = bushing();
    // Frame-1 force K d + C d' = (−30 + 6, −40 − 4, 30 − 12) = (−24, −44, 18), globally
    // (44, −24, 18); torque K θ + C θ' = (0.4 + 0.08, −1 − 0.05, 1.8 + 0.18), globally
    // (1.05, 0.48, 1.98). Body 2 takes minus both; body 1 takes the force at marker 2's point:
    // (p2 − c1) × f + t = (−0.98, −0.03, 0.01) × (44, −24, 18) + t.
    let f = forces(&e, &s, 0.0);
    assert!(close(f.force(1), [-44.0, 24.0, -18.0]), "{}", f.force(1));
    assert!(close(f.torque(1), [-1.05, -0.48, -1.98]), "{}", f.torque(1));
    assert!(close(f.force(0), [44.0, -24.0, 18.0]), "{}", f.force(0));
    assert!(close(f.torque(0), [0.75, 18.56, 26.82]), "{}", f.torque(0));
    // No net force and no net moment about the origin (c × F + T summed over the bodies).
    let moment = |i: usize| s.body(i).position().cross(&f.force(i)) + f.torque(i);
    assert!((moment(0) + moment(1)).norm() < 1e-12);
    // ½ Σ k x²: ½ (0.9 + 0.8 + 0.3 + 0.004 + 0.02 + 0.054).
    let (m, energy) = measure_and_energy(&e, &s, 0.0);
    assert!(m.is_none());
    assert_near(energy, 1.039);
    assert_eq!(e.name(), "bush");
}

#[test]
fn an_applied_force_acts_at_its_marker_and_an_applied_torque_on_its_body_scaled_by_a_signal() {
    let (_, s) = bushing();
    let scaled = Some(polynomial(&[0.5, 1.0])); // 2 at t = 1.5
    let force = |scale| AppliedForce {
        name: "push".into(),
        marker: marker(0, [0.0, 1.0, 0.0]),
        force: Vector3::new(1.0, 2.0, 3.0),
        scale,
    };
    // The arm is (−1, 0, 0): (−1, 0, 0) × (2, 4, 6) = (0, 6, −4).
    let f = forces(&force(scaled.clone()), &s, 1.5);
    assert_eq!(
        (f.force(0), f.force(1)),
        (Vector3::new(2.0, 4.0, 6.0), Vector3::zeros())
    );
    assert!(close(f.torque(0), [0.0, 6.0, -4.0]), "{}", f.torque(0));
    let f = forces(&force(None), &s, 1.5);
    assert_eq!(f.force(0), Vector3::new(1.0, 2.0, 3.0));
    assert!(close(f.torque(0), [0.0, 3.0, -2.0]), "{}", f.torque(0));
    let torque = |scale| AppliedTorque {
        name: "twist".into(),
        body: BodyRef::Body(1),
        torque: Vector3::new(0.1, -0.2, 0.3),
        scale,
    };
    let f = forces(&torque(scaled), &s, 1.5);
    assert!(close(f.torque(1), [0.2, -0.4, 0.6]), "{}", f.torque(1));
    assert_eq!(
        (f.force(1), f.torque(0)),
        (Vector3::zeros(), Vector3::zeros())
    );
    assert!(close(
        forces(&torque(None), &s, 1.5).torque(1),
        [0.1, -0.2, 0.3]
    ));
    assert_eq!((force(None).name(), torque(None).name()), ("push", "twist"));
}

/// The wheel marker: body 0's point (0.1, 0.2, −0.05), body 0 at height `z` moving at `vz`
/// and rolling at (1, 0, 0): z_W = z − 0.05, z_W' = vz + (1, 0, 0) × (0.1, 0.2, −0.05) · e_z =
/// vz + 0.2. The road 0.01 + 0.1 t: at t = 0.5, z_A = 0.06 and z_A' = 0.1. R0 = 0.3 m.
fn contact(z: f64, vz: f64, unilateral: bool) -> (VerticalContact, BodyStates) {
    let s = BodyStates::new(vec![
        body([0.0, 0.0, z], rz(0.0), [0.0, 0.0, vz], [1.0, 0.0, 0.0]),
        BodyState::default(),
    ]);
    let e = VerticalContact {
        name: "tyre".into(),
        marker: marker(0, [0.1, 0.2, -0.05]),
        stiffness: 2e5,
        damping: 500.0,
        free_radius: 0.3,
        road: polynomial(&[0.01, 0.1]),
        unilateral,
    };
    (e, s)
}

/// (force on body 0, torque on it, measure, energy) at t = 0.5.
fn contact_at(
    z: f64,
    vz: f64,
    unilateral: bool,
) -> (Vector3<f64>, Vector3<f64>, ElementMeasure, f64) {
    let (e, s) = contact(z, vz, unilateral);
    let f = forces(&e, &s, 0.5);
    assert_eq!(
        (f.force(1), f.torque(1)),
        (Vector3::zeros(), Vector3::zeros())
    );
    let (m, energy) = measure_and_energy(&e, &s, 0.5);
    (f.force(0), f.torque(0), m.unwrap(), energy)
}

#[test]
fn a_vertical_contact_pushes_kt_deflection_plus_nt_rate_up_at_the_wheel() {
    // Deflection 0.3 − (0.25 − 0.06) = 0.11 m, rate 0.1 − (−0.4 + 0.2) = 0.3 m/s:
    // Fz = 2e5 · 0.11 + 500 · 0.3 = 22150 N, its moment (0.2 Fz, −0.1 Fz, 0), energy ½ Kt 0.11².
    for unilateral in [false, true] {
        let (force, torque, m, energy) = contact_at(0.3, -0.4, unilateral);
        assert!(close(force, [0.0, 0.0, 22150.0]), "{force}");
        assert!(close(torque, [4430.0, -2215.0, 0.0]), "{torque}");
        assert_near(m.coordinate, 0.11);
        assert_near(m.rate, 0.3);
        assert_near(m.force, 22150.0);
        assert_near(energy, 1210.0);
    }
    assert_eq!(contact(0.3, 0.0, true).0.name(), "tyre");
}

#[test]
fn a_unilateral_contact_lifts_off_and_a_bilateral_one_pulls_the_wheel_down() {
    // Lifted: deflection 0.3 − (0.45 − 0.06) = −0.09 m, Fz = −18000 + 150 = −17850 N.
    let (force, _, m, energy) = contact_at(0.5, -0.4, false);
    assert!(close(force, [0.0, 0.0, -17850.0]), "{force}");
    assert_near(m.force, -17850.0);
    assert_near(energy, 810.0);
    let (force, torque, m, energy) = contact_at(0.5, -0.4, true);
    assert_eq!(
        (force, torque, m.force, energy),
        (Vector3::zeros(), Vector3::zeros(), 0.0, 0.0)
    );
    assert_near(m.coordinate, -0.09);
    // Compressed but leaving fast: rate 0.1 − 50.2, Fz = 22000 − 25050 < 0, so no force, while
    // the spring still holds ½ Kt 0.11².
    let (force, _, m, energy) = contact_at(0.3, 50.0, true);
    assert_eq!((force, m.force), (Vector3::zeros(), 0.0));
    assert_near(energy, 1210.0);
}

/// A pose t seconds along a motion at constant (v, ω) from (p, q0).
type Motion = [([f64; 3], UnitQuaternion<f64>, [f64; 3], [f64; 3]); 2];

fn moving(motion: &Motion, t: f64) -> BodyStates {
    BodyStates::new(
        motion
            .iter()
            .map(|&(p, q, v, w)| {
                let (v, w) = (Vector3::from(v), Vector3::from(w));
                let q = UnitQuaternion::from_scaled_axis(w * t) * q;
                BodyState::new(Vector3::from(p) + v * t, q, v, w)
            })
            .collect(),
    )
}

/// Σ F·v + T·ω = −dV/dt − c (rate)², with c the element's damping (rate from its measure).
fn assert_power_balance(e: &dyn ForceElement, motion: &Motion, damping: f64) {
    let (t, h) = (0.3, 1e-4);
    let s = moving(motion, t);
    let f = forces(e, &s, t);
    let power: f64 = (0..2)
        .map(|i| {
            f.force(i).dot(&s.body(i).velocity()) + f.torque(i).dot(&s.body(i).angular_velocity())
        })
        .sum();
    let energy = |t: f64| measure_and_energy(e, &moving(motion, t), t).1;
    let energy_rate = (energy(t + h) - energy(t - h)) / (2.0 * h);
    let rate = measure_and_energy(e, &s, t).0.map_or(0.0, |m| m.rate);
    let expected = -energy_rate - damping * rate * rate;
    assert!(
        (power - expected).abs() <= 1e-6 * (1.0 + power.abs()),
        "{}: power {power}, −dV/dt − c rate² {expected}",
        e.name()
    );
    assert!(
        power.abs() > 1e-3,
        "{}: a motion that does no work",
        e.name()
    );
}

#[test]
fn every_elements_power_is_minus_its_energy_rate_minus_its_dissipation() {
    let general: Motion = [
        (
            [0.1, -0.2, 0.3],
            UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
            [0.4, -0.1, 0.2],
            [0.7, 0.2, -0.5],
        ),
        (
            [0.5, 0.1, -0.1],
            UnitQuaternion::from_euler_angles(-0.4, 0.6, 0.1),
            [-0.3, 0.5, 0.1],
            [-0.2, 0.9, 0.4],
        ),
    ];
    let (m1, m2) = (marker(0, [0.2, -0.1, 0.15]), marker(1, [-0.1, 0.25, 0.05]));
    let gravity = Gravity {
        acceleration: Vector3::new(1.0, -2.0, -10.0),
    };
    assert_power_balance(&gravity, &general, 0.0);
    let linear = SpringDamper {
        free_length: 0.2,
        ..spring(m1, m2)
    };
    assert_power_balance(&linear, &general, 10.0);
    let tabulated = SpringDamper {
        stiffness_curve: Some(curve()),
        damping: 0.0,
        ..linear.clone()
    };
    assert_power_balance(&tabulated, &general, 0.0);
    // The road at rest: the contact's rate is −z_W'.
    let (mut tyre, _) = contact(0.0, 0.0, false);
    tyre.road = polynomial(&[0.0]);
    tyre.marker = m1;
    assert_power_balance(&tyre, &general, 500.0);
    // Translational stiffness only (the torque of a rotation vector is no gradient of its
    // energy at finite rotations): the reaction at marker 2's point makes the pair conservative.
    let (mut bush, _) = bushing();
    (bush.marker1, bush.marker2) = (m1, m2);
    bush.stiffness[3..].fill(0.0);
    bush.damping = [0.0; 6];
    assert_power_balance(&bush, &general, 0.0);
    // Both bodies turning about the same axis q e_z, as a revolute joint would keep them.
    let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5);
    let axis = q * Vector3::z();
    let coaxial: Motion = [
        (
            [0.1, -0.2, 0.3],
            q * rz(0.1),
            [0.4, -0.1, 0.2],
            (0.8 * axis).into(),
        ),
        (
            [0.5, 0.1, -0.1],
            q * rz(1.2),
            [-0.3, 0.5, 0.1],
            (-0.6 * axis).into(),
        ),
    ];
    assert_power_balance(&twist(m1, m2), &coaxial, 4.0);
}
