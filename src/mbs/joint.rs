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
