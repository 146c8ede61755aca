//! Joints and drivers as algebraic constraints Φ(q, t) = 0.
//!
//! Every joint connects two markers (marker 2 relative to marker 1) and is composed of Nikravesh's
//! primitives: point coincidence along fixed global axes, `dot1` (two body-fixed axes stay
//! perpendicular), `dot2` (a body-fixed axis stays perpendicular to the vector between the points),
//! distance and relative angle. For each scalar row the evaluation gives Φ, the Jacobian row with
//! respect to the velocity variables (v, ω) of both bodies, ν = −∂Φ/∂t and the acceleration
//! right-hand side γ with Φ_q v̇ = γ. Joint frames: the joint axis is the marker's z axis.
use crate::mbs::body::{BodyStates, Marker};
use crate::mbs::force::relative_angle;
use crate::mbs::signal::{Inputs, Signal};
use nalgebra::{Matrix3, Vector3};

/// Joint types. Rotation axes are the markers' z axes; marker frames coincide in the design position.
#[derive(Debug, Clone)]
pub enum JointKind {
    /// Points coincide (3 equations).
    Spherical,
    /// Spherical plus z axes parallel (5).
    Revolute,
    /// Points on the common z axis, z axes parallel (4).
    Cylindrical,
    /// Cylindrical plus no rotation about z: translation along z only (5).
    Prismatic,
    /// Spherical plus marker 1's z axis perpendicular to marker 2's x axis (the cross) (4).
    Universal,
    /// |p2 − p1| = length (massless rod) (1).
    Distance { length: f64 },
    /// Points coincide and frames stay aligned (6).
    Fixed,
    /// direction · (p2 − p1) = f(t), direction global (1). A body coordinate is a point driver on a
    /// marker at the CoM relative to a ground marker at the origin.
    PointDriver {
        direction: Vector3<f64>,
        signal: Signal,
    },
    /// Relative angle of marker 2 about marker 1's z axis = f(t) (1); combine with a revolute joint.
    AngleDriver { signal: Signal },
}

impl JointKind {
    /// Number of scalar constraint equations.
    pub fn equations(&self) -> usize {
        match self {
            JointKind::Spherical => 3,
            JointKind::Revolute | JointKind::Prismatic => 5,
            JointKind::Cylindrical | JointKind::Universal => 4,
            JointKind::Fixed => 6,
            JointKind::Distance { .. }
            | JointKind::PointDriver { .. }
            | JointKind::AngleDriver { .. } => 1,
        }
    }
}

#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub marker1: Marker,
    pub marker2: Marker,
}

/// Reaction of one joint: force and torque (about the marker point) acting on each of its two bodies,
/// global frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointReaction {
    pub force1: Vector3<f64>,
    pub torque1: Vector3<f64>,
    pub force2: Vector3<f64>,
    pub torque2: Vector3<f64>,
}

/// One scalar constraint row: Jacobian entries for (v, ω) of body 1 and body 2 (zero for the ground).
#[derive(Debug, Clone, Copy, Default)]
pub struct Row {
    pub phi: f64,
    pub jac1: [Vector3<f64>; 2],
    pub jac2: [Vector3<f64>; 2],
    pub nu: f64,
    pub gamma: f64,
}

/// Kinematics of a marker pair used by the primitives.
struct Pair<'a> {
    /// Arms (CoM to point) and points, global.
    s1: Vector3<f64>,
    s2: Vector3<f64>,
    d: Vector3<f64>,
    d_dot: Vector3<f64>,
    w1: Vector3<f64>,
    w2: Vector3<f64>,
    /// Centripetal acceleration difference ω2×(ω2×s2) − ω1×(ω1×s1).
    centripetal: Vector3<f64>,
    /// Rotations and markers, for the marker axes: formed one column at a time where a
    /// primitive needs one (the spherical rows need none).
    rotation1: &'a Matrix3<f64>,
    rotation2: &'a Matrix3<f64>,
    m1: &'a Marker,
    m2: &'a Marker,
}

impl<'a> Pair<'a> {
    fn new(states: &'a BodyStates, m1: &'a Marker, m2: &'a Marker) -> Self {
        let (b1, b2) = (states.get(m1.body), states.get(m2.body));
        let s1 = b1.rotation() * m1.point;
        let s2 = b2.rotation() * m2.point;
        let (w1, w2) = (b1.angular_velocity(), b2.angular_velocity());
        Self {
            s1,
            s2,
            d: b2.position() + s2 - b1.position() - s1,
            d_dot: b2.velocity() + w2.cross(&s2) - b1.velocity() - w1.cross(&s1),
            w1,
            w2,
            centripetal: w2.cross(&w2.cross(&s2)) - w1.cross(&w1.cross(&s1)),
            rotation1: b1.rotation(),
            rotation2: b2.rotation(),
            m1,
            m2,
        }
    }
    fn axis1(&self, k: usize) -> Vector3<f64> {
        self.rotation1 * self.m1.frame.column(k)
    }
    fn axis2(&self, k: usize) -> Vector3<f64> {
        self.rotation2 * self.m2.frame.column(k)
    }

    /// u · d = 0 with u fixed in the global frame.
    fn along_global(&self, u: Vector3<f64>) -> Row {
        Row {
            phi: u.dot(&self.d),
            jac1: [-u, u.cross(&self.s1)],
            jac2: [u, self.s2.cross(&u)],
            nu: 0.0,
            gamma: -u.dot(&self.centripetal),
        }
    }
    /// dot2: u · d = 0 with u = marker-1 axis k (rotates with body 1).
    fn dot2(&self, k: usize) -> Row {
        let u = self.axis1(k);
        let u_dot = self.w1.cross(&u);
        Row {
            phi: u.dot(&self.d),
            jac1: [-u, u.cross(&(self.d + self.s1))],
            jac2: [u, self.s2.cross(&u)],
            nu: 0.0,
            gamma: -(self.w1.cross(&u_dot).dot(&self.d)
                + 2.0 * u_dot.dot(&self.d_dot)
                + u.dot(&self.centripetal)),
        }
    }
    /// dot1: marker-1 axis i ⟂ marker-2 axis j.
    fn dot1(&self, i: usize, j: usize) -> Row {
        let (u1, u2) = (self.axis1(i), self.axis2(j));
        let (u1_dot, u2_dot) = (self.w1.cross(&u1), self.w2.cross(&u2));
        let c = u1.cross(&u2);
        Row {
            phi: u1.dot(&u2),
            jac1: [Vector3::zeros(), c],
            jac2: [Vector3::zeros(), -c],
            nu: 0.0,
            gamma: -(u1.dot(&self.w2.cross(&u2_dot))
                + u2.dot(&self.w1.cross(&u1_dot))
                + 2.0 * u1_dot.dot(&u2_dot)),
        }
    }
    /// (|d|² − L²) / (2L) = 0: scaled so the Jacobian is a unit-like vector and λ a force.
    fn distance(&self, length: f64) -> Row {
        let d = self.d / length;
        Row {
            phi: 0.5 * (self.d.norm_squared() - length * length) / length,
            jac1: [-d, d.cross(&self.s1)],
            jac2: [d, self.s2.cross(&d)],
            nu: 0.0,
            gamma: -(self.d_dot.norm_squared() + self.d.dot(&self.centripetal)) / length,
        }
    }
    /// The three rows d_k = 0 along the global axes e_k: [`Self::along_global`] with the
    /// products by the unit vectors written out (e_k × s picks two components of s).
    fn spherical(&self, rows: &mut [Row]) {
        let cross = |k: usize, s: &Vector3<f64>| match k {
            0 => Vector3::new(0.0, -s.z, s.y),
            1 => Vector3::new(s.z, 0.0, -s.x),
            _ => Vector3::new(-s.y, s.x, 0.0),
        };
        for (k, row) in rows.iter_mut().enumerate().take(3) {
            let u = Vector3::ith(k, 1.0);
            *row = Row {
                phi: self.d[k],
                jac1: [-u, cross(k, &self.s1)],
                jac2: [u, -cross(k, &self.s2)],
                nu: 0.0,
                gamma: -self.centripetal[k],
            };
        }
    }
}

fn wrap_angle(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

impl Joint {
    /// Evaluates this joint's rows (`rows.len() == kind.equations()`).
    pub fn evaluate(&self, states: &BodyStates, t: f64, inputs: &Inputs, rows: &mut [Row]) {
        let p = Pair::new(states, &self.marker1, &self.marker2);
        match &self.kind {
            JointKind::Spherical => p.spherical(rows),
            JointKind::Revolute => {
                p.spherical(rows);
                rows[3] = p.dot1(0, 2);
                rows[4] = p.dot1(1, 2);
            }
            JointKind::Cylindrical | JointKind::Prismatic => {
                rows[0] = p.dot2(0);
                rows[1] = p.dot2(1);
                rows[2] = p.dot1(0, 2);
                rows[3] = p.dot1(1, 2);
                if matches!(self.kind, JointKind::Prismatic) {
                    rows[4] = p.dot1(0, 1);
                }
            }
            JointKind::Universal => {
                p.spherical(rows);
                rows[3] = p.dot1(2, 0);
            }
            JointKind::Distance { length } => rows[0] = p.distance(*length),
            JointKind::Fixed => {
                p.spherical(rows);
                rows[3] = p.dot1(0, 1);
                rows[4] = p.dot1(1, 2);
                rows[5] = p.dot1(2, 0);
            }
            JointKind::PointDriver { direction, signal } => {
                let [f, df, ddf] = signal.eval(t, inputs);
                let mut row = p.along_global(*direction);
                row.phi -= f;
                row.nu = df;
                row.gamma += ddf;
                rows[0] = row;
            }
            JointKind::AngleDriver { signal } => {
                let [f, df, ddf] = signal.eval(t, inputs);
                let (angle, _, axis) = relative_angle(states, &self.marker1, &self.marker2);
                rows[0] = Row {
                    phi: wrap_angle(angle - f),
                    jac1: [Vector3::zeros(), -axis],
                    jac2: [Vector3::zeros(), axis],
                    nu: df,
                    gamma: ddf - p.w1.cross(&axis).dot(&(p.w2 - p.w1)),
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! Every joint's rows against finite differences of its own Φ along a motion of both
    //! bodies at constant global velocities (v, ω): there dΦ/dt = J (v, ω) − ν and, the
    //! velocity variables not changing, d²Φ/dt² = −γ (from J v̇ = γ and
    //! Φ̈ = J v̇ + J̇ v + Φ_tt = 0). The angle driver is not among them: it is meant on a
    //! revolute joint's axis, and the driven slider-crank of `tests/mbs_pendulum.rs` runs it.
    use super::*;
    use crate::mbs::body::{BodyRef, BodyState, BodyStates};
    use crate::mbs::signal::TimeFunction;
    use nalgebra::{Matrix3, UnitQuaternion};

    fn frame(angles: [f64; 3]) -> Matrix3<f64> {
        UnitQuaternion::from_euler_angles(angles[0], angles[1], angles[2])
            .to_rotation_matrix()
            .into_inner()
    }

    /// Two moving bodies at a general pose, t seconds along their constant-velocity motion.
    fn states_at(t: f64) -> BodyStates {
        let body = |p: [f64; 3], angles: [f64; 3], v: [f64; 3], w: [f64; 3]| {
            let (v, w) = (Vector3::from(v), Vector3::from(w));
            let q = UnitQuaternion::from_scaled_axis(w * t)
                * UnitQuaternion::from_euler_angles(angles[0], angles[1], angles[2]);
            BodyState::new(Vector3::from(p) + v * t, q, v, w)
        };
        BodyStates::new(vec![
            body(
                [0.1, -0.2, 0.3],
                [0.3, -0.2, 0.5],
                [0.4, -0.1, 0.2],
                [0.7, 0.2, -0.5],
            ),
            body(
                [0.5, 0.1, -0.1],
                [-0.4, 0.6, 0.1],
                [-0.3, 0.5, 0.1],
                [-0.2, 0.9, 0.4],
            ),
        ])
    }

    fn joint(kind: JointKind) -> Joint {
        Joint {
            name: "j".to_string(),
            kind,
            marker1: Marker {
                body: BodyRef::Body(0),
                point: Vector3::new(0.2, -0.1, 0.15),
                frame: frame([0.2, 0.1, -0.3]),
            },
            marker2: Marker {
                body: BodyRef::Body(1),
                point: Vector3::new(-0.1, 0.25, 0.05),
                frame: frame([-0.1, 0.4, 0.2]),
            },
        }
    }

    /// The rows at time t of the motion (the bodies' and, for drivers, the signal's).
    fn rows_at(j: &Joint, t: f64) -> Vec<Row> {
        let mut rows = vec![Row::default(); j.kind.equations()];
        j.evaluate(&states_at(t), t, &Inputs::default(), &mut rows);
        rows
    }

    #[test]
    fn jacobians_and_acceleration_terms_match_finite_differences() {
        let kinds = [
            JointKind::Spherical,
            JointKind::Revolute,
            JointKind::Cylindrical,
            JointKind::Prismatic,
            JointKind::Universal,
            JointKind::Distance { length: 0.7 },
            JointKind::Fixed,
            JointKind::PointDriver {
                direction: Vector3::new(0.6, 0.0, 0.8),
                signal: Signal::Function(TimeFunction::Polynomial(vec![0.1, 0.3, -0.2])),
            },
        ];
        let s = states_at(0.0);
        let (b1, b2) = (s.body(0), s.body(1));
        let h = 1e-4;
        for kind in kinds {
            let j = joint(kind);
            let (minus, now, plus) = (rows_at(&j, -h), rows_at(&j, 0.0), rows_at(&j, h));
            for (r, row) in now.iter().enumerate() {
                let rate = row.jac1[0].dot(&b1.velocity())
                    + row.jac1[1].dot(&b1.angular_velocity())
                    + row.jac2[0].dot(&b2.velocity())
                    + row.jac2[1].dot(&b2.angular_velocity())
                    - row.nu;
                let fd_rate = (plus[r].phi - minus[r].phi) / (2.0 * h);
                let fd_accel = (plus[r].phi - 2.0 * row.phi + minus[r].phi) / (h * h);
                let what = format!("{:?} row {r}", j.kind);
                assert!((rate - fd_rate).abs() < 1e-7, "{what}: {rate} vs {fd_rate}");
                let accel = -row.gamma;
                assert!(
                    (accel - fd_accel).abs() < 1e-5,
                    "{what}: {accel} vs {fd_accel}"
                );
            }
        }
    }

    #[test]
    fn constraint_values_are_the_primitives_of_each_joint() {
        // From the marker positions and frames: d = p2 − p1, axes x, y, z of each marker.
        let s = states_at(0.0);
        let j = joint(JointKind::Spherical);
        let d = s.marker_position(&j.marker2) - s.marker_position(&j.marker1);
        let (f1, f2) = (s.marker_frame(&j.marker1), s.marker_frame(&j.marker2));
        let a1 = |k: usize| -> Vector3<f64> { f1.column(k).into() };
        let a2 = |k: usize| -> Vector3<f64> { f2.column(k).into() };
        let (x, y, z) = (0, 1, 2);
        let cases = [
            (JointKind::Spherical, vec![d.x, d.y, d.z]),
            (
                JointKind::Revolute,
                vec![d.x, d.y, d.z, a1(x).dot(&a2(z)), a1(y).dot(&a2(z))],
            ),
            (
                JointKind::Cylindrical,
                vec![
                    a1(x).dot(&d),
                    a1(y).dot(&d),
                    a1(x).dot(&a2(z)),
                    a1(y).dot(&a2(z)),
                ],
            ),
            (
                JointKind::Prismatic,
                vec![
                    a1(x).dot(&d),
                    a1(y).dot(&d),
                    a1(x).dot(&a2(z)),
                    a1(y).dot(&a2(z)),
                    a1(x).dot(&a2(y)),
                ],
            ),
            (JointKind::Universal, vec![d.x, d.y, d.z, a1(z).dot(&a2(x))]),
            (
                JointKind::Distance { length: 0.7 },
                vec![(d.norm_squared() - 0.49) / 1.4],
            ),
            (
                JointKind::Fixed,
                vec![
                    d.x,
                    d.y,
                    d.z,
                    a1(x).dot(&a2(y)),
                    a1(y).dot(&a2(z)),
                    a1(z).dot(&a2(x)),
                ],
            ),
            (
                JointKind::PointDriver {
                    direction: Vector3::new(0.6, 0.0, 0.8),
                    signal: Signal::Function(TimeFunction::Constant(0.25)),
                },
                vec![0.6 * d.x + 0.8 * d.z - 0.25],
            ),
        ];
        for (kind, expected) in cases {
            let j = joint(kind);
            let phi: Vec<f64> = rows_at(&j, 0.0).iter().map(|r| r.phi).collect();
            assert_eq!(phi.len(), expected.len(), "{:?}", j.kind);
            for (got, want) in phi.iter().zip(&expected) {
                assert!(
                    (got - want).abs() < 1e-14,
                    "{:?}: {phi:?} vs {expected:?}",
                    j.kind
                );
            }
            assert!(
                expected.iter().all(|v| v.abs() > 1e-3),
                "a general pose: {expected:?}"
            );
        }
    }

    #[test]
    fn angles_wrap_into_minus_pi_to_pi() {
        use std::f64::consts::PI;
        // Hand values: a turn more or less is the same angle; π itself maps to −π.
        let cases = [
            (0.5, 0.5),
            (1.5 * PI, -0.5 * PI),
            (-1.5 * PI, 0.5 * PI),
            (2.0 * PI + 0.1, 0.1),
            (PI, -PI),
        ];
        for (a, wrapped) in cases {
            assert!(
                (wrap_angle(a) - wrapped).abs() < 1e-12,
                "{a}: {}",
                wrap_angle(a)
            );
        }
    }

    #[test]
    fn the_angle_driver_follows_its_signal_about_the_common_axis() {
        // Both bodies turn about the global z axis, the markers' common axis: the relative
        // angle is θ2 − θ1 = 1.1 − 0.3 at t = 0 and changes at ω2 − ω1 = −1.1 rad/s.
        let states = |t: f64| {
            let body = |theta: f64, w: f64| {
                let q = UnitQuaternion::from_euler_angles(0.0, 0.0, theta + w * t);
                BodyState::new(
                    Vector3::zeros(),
                    q,
                    Vector3::zeros(),
                    Vector3::new(0.0, 0.0, w),
                )
            };
            BodyStates::new(vec![body(0.3, 0.7), body(1.1, -0.4)])
        };
        let marker = |i| Marker {
            body: BodyRef::Body(i),
            point: Vector3::zeros(),
            frame: Matrix3::identity(),
        };
        let j = Joint {
            name: "drive".to_string(),
            kind: JointKind::AngleDriver {
                signal: Signal::Function(TimeFunction::Polynomial(vec![0.2, 0.1, 0.05])),
            },
            marker1: marker(0),
            marker2: marker(1),
        };
        let row_at = |t: f64| {
            let mut rows = [Row::default()];
            j.evaluate(&states(t), t, &Inputs::default(), &mut rows);
            rows[0]
        };
        let row = row_at(0.0);
        // Φ = (θ2 − θ1) − f(0); ν = f'(0) = 0.1; γ = f''(0) = 0.1 (ω1 along the axis).
        assert!((row.phi - (0.8 - 0.2)).abs() < 1e-12, "{row:?}");
        assert_eq!((row.nu, row.gamma), (0.1, 0.1));
        let rate = row.jac1[1].z * 0.7 + row.jac2[1].z * -0.4 - row.nu;
        let h = 1e-4;
        let fd = (row_at(h).phi - row_at(-h).phi) / (2.0 * h);
        assert!(
            (rate - fd).abs() < 1e-8 && (rate - (-1.1 - 0.1)).abs() < 1e-12,
            "{rate} {fd}"
        );
    }

    #[test]
    fn the_angle_drivers_acceleration_term_is_the_rate_of_its_velocity_equation_as_its_axis_turns()
    {
        // Off a revolute joint's axis (the general pose and motion of the other tests, both
        // bodies at constant v and ω) Φ̇ is not J v − ν, but the integrator needs J v̇ = γ from
        // d/dt (J v − ν) = 0: with v constant, d/dt (J v − ν) = −γ. Marker 1's axis turns
        // with body 1 (ż = ω1 × z, not along z here), which γ must contain.
        let j = joint(JointKind::AngleDriver {
            signal: Signal::Function(TimeFunction::Polynomial(vec![0.1, 0.3, -0.2])),
        });
        let s = states_at(0.0);
        let (b1, b2) = (s.body(0), s.body(1));
        let velocity_residual = |t: f64| {
            let row = rows_at(&j, t)[0];
            row.jac1[0].dot(&b1.velocity())
                + row.jac1[1].dot(&b1.angular_velocity())
                + row.jac2[0].dot(&b2.velocity())
                + row.jac2[1].dot(&b2.angular_velocity())
                - row.nu
        };
        let h = 1e-4;
        let fd = (velocity_residual(h) - velocity_residual(-h)) / (2.0 * h);
        let row = rows_at(&j, 0.0)[0];
        assert!((fd + row.gamma).abs() < 1e-7, "{fd} vs {}", -row.gamma);
        // The axis term is not small here: without it γ would be f'' = −0.4.
        assert!((row.gamma + 0.4).abs() > 0.1, "{}", row.gamma);
    }

    #[test]
    fn each_joint_has_the_documented_number_of_equations() {
        let counts = [
            (JointKind::Spherical, 3),
            (JointKind::Revolute, 5),
            (JointKind::Cylindrical, 4),
            (JointKind::Prismatic, 5),
            (JointKind::Universal, 4),
            (JointKind::Distance { length: 1.0 }, 1),
            (JointKind::Fixed, 6),
        ];
        for (kind, n) in counts {
            assert_eq!(kind.equations(), n, "{kind:?}");
        }
    }
}
