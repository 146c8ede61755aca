//! Rigid bodies, their states (absolute coordinates) and body-fixed markers.
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// A body a marker, joint or force is attached to: the ground (inertial frame) or a moving body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyRef {
    Ground,
    Body(usize),
}

impl BodyRef {
    /// Index of the moving body, `None` for the ground.
    pub fn index(self) -> Option<usize> {
        match self {
            BodyRef::Ground => None,
            BodyRef::Body(i) => Some(i),
        }
    }
}

/// Mass properties of a rigid body.
#[derive(Debug, Clone)]
pub struct RigidBody {
    pub name: String,
    pub mass: f64,
    /// Inertia tensor about the centre of mass in body axes.
    pub inertia: Matrix3<f64>,
}

/// Position and velocity of one body: CoM position, orientation (body to global), CoM velocity and
/// angular velocity, all in the global frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    position: Vector3<f64>,
    orientation: UnitQuaternion<f64>,
    /// Rotation matrix of `orientation`, cached because every marker query needs it.
    rotation: Matrix3<f64>,
    velocity: Vector3<f64>,
    angular_velocity: Vector3<f64>,
}

impl Default for BodyState {
    fn default() -> Self {
        Self::new(
            Vector3::zeros(),
            UnitQuaternion::identity(),
            Vector3::zeros(),
            Vector3::zeros(),
        )
    }
}

impl BodyState {
    pub fn new(
        position: Vector3<f64>,
        orientation: UnitQuaternion<f64>,
        velocity: Vector3<f64>,
        angular_velocity: Vector3<f64>,
    ) -> Self {
        Self {
            position,
            orientation,
            rotation: orientation.to_rotation_matrix().into_inner(),
            velocity,
            angular_velocity,
        }
    }
    pub fn position(&self) -> Vector3<f64> {
        self.position
    }
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        self.orientation
    }
    /// Rotation matrix A (body axes to global).
    pub fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }
    pub fn angular_velocity(&self) -> Vector3<f64> {
        self.angular_velocity
    }
    pub fn set_position(&mut self, position: Vector3<f64>) {
        self.position = position;
    }
    pub fn set_orientation(&mut self, orientation: UnitQuaternion<f64>) {
        self.orientation = orientation;
        self.rotation = orientation.to_rotation_matrix().into_inner();
    }
    pub fn set_velocity(&mut self, velocity: Vector3<f64>) {
        self.velocity = velocity;
    }
    pub fn set_angular_velocity(&mut self, angular_velocity: Vector3<f64>) {
        self.angular_velocity = angular_velocity;
    }
}

/// A body-fixed point and frame. `point` is the position relative to the CoM and `frame` the axes
/// (columns), both in body coordinates; for the ground they are global.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    pub body: BodyRef,
    pub point: Vector3<f64>,
    pub frame: Matrix3<f64>,
}

/// States of all moving bodies; answers marker queries (the ground is at rest at the origin).
#[derive(Debug, Default)]
pub struct BodyStates {
    states: Vec<BodyState>,
}

impl Clone for BodyStates {
    fn clone(&self) -> Self {
        Self {
            states: self.states.clone(),
        }
    }
    /// Reuses the allocation (a derived `clone_from` would allocate a new vector).
    fn clone_from(&mut self, source: &Self) {
        self.states.clone_from(&source.states);
    }
}

const GROUND: BodyState = BodyState {
    position: Vector3::new(0.0, 0.0, 0.0),
    orientation: UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(1.0, 0.0, 0.0, 0.0)),
    rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    velocity: Vector3::new(0.0, 0.0, 0.0),
    angular_velocity: Vector3::new(0.0, 0.0, 0.0),
};

impl BodyStates {
    pub fn new(states: Vec<BodyState>) -> Self {
        Self { states }
    }
    pub fn len(&self) -> usize {
        self.states.len()
    }
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }
    /// State of a body (the ground state for [`BodyRef::Ground`]).
    pub fn get(&self, body: BodyRef) -> &BodyState {
        match body {
            BodyRef::Ground => &GROUND,
            BodyRef::Body(i) => &self.states[i],
        }
    }
    pub fn body(&self, index: usize) -> &BodyState {
        &self.states[index]
    }
    pub fn body_mut(&mut self, index: usize) -> &mut BodyState {
        &mut self.states[index]
    }
    pub fn as_slice(&self) -> &[BodyState] {
        &self.states
    }
    /// Global vector from the body's CoM to the marker point.
    pub fn marker_arm(&self, marker: &Marker) -> Vector3<f64> {
        self.get(marker.body).rotation * marker.point
    }
    pub fn marker_position(&self, marker: &Marker) -> Vector3<f64> {
        let s = self.get(marker.body);
        s.position + s.rotation * marker.point
    }
    pub fn marker_velocity(&self, marker: &Marker) -> Vector3<f64> {
        let s = self.get(marker.body);
        s.velocity + s.angular_velocity.cross(&(s.rotation * marker.point))
    }
    /// Marker axes in global coordinates (columns).
    pub fn marker_frame(&self, marker: &Marker) -> Matrix3<f64> {
        self.get(marker.body).rotation * marker.frame
    }
    pub fn marker_angular_velocity(&self, marker: &Marker) -> Vector3<f64> {
        self.get(marker.body).angular_velocity
    }
}

/// Cardan/Bryant angles (α, β, γ) with A = Rx(α) Ry(β) Rz(γ) (Exudyn `RotationRxyz`).
pub fn rxyz_angles(rotation: &Matrix3<f64>) -> Vector3<f64> {
    // A[0,2] = sin β; A[1,2] = -sin α cos β; A[2,2] = cos α cos β; A[0,1] = -cos β sin γ; A[0,0] = cos β cos γ.
    let beta = rotation[(0, 2)].clamp(-1.0, 1.0).asin();
    let alpha = (-rotation[(1, 2)]).atan2(rotation[(2, 2)]);
    let gamma = (-rotation[(0, 1)]).atan2(rotation[(0, 0)]);
    Vector3::new(alpha, beta, gamma)
}

/// Rotation A = Rx(α) Ry(β) Rz(γ) as a quaternion.
pub fn rxyz_orientation(angles: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angles.x)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angles.y)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angles.z)
}

/// Rates of the Rxyz angles for a global angular velocity ω (singular at β = ±90°).
pub fn rxyz_rates(angles: &Vector3<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
    // ω = ex α' + Rx(α) ey β' + Rx(α)Ry(β) ez γ'; solve the 3x3 system.
    let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angles.x);
    let rxy = rx * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angles.y);
    let g = Matrix3::from_columns(&[Vector3::x(), rx * Vector3::y(), rxy * Vector3::z()]);
    g.lu()
        .solve(omega)
        .unwrap_or_else(|| Vector3::repeat(f64::NAN))
}

/// Second derivatives of the Rxyz angles for a global angular velocity ω and acceleration α:
/// with ω = G(θ) θ̇ (columns g1 = e_x, g2 = Rx e_y, g3 = Rx Ry e_z), α = G θ̈ + Ġ θ̇ where
/// Ġ θ̇ = θ̇_y (θ̇_x e_x × g2) + θ̇_z ((θ̇_x e_x + θ̇_y g2) × g3).
pub fn rxyz_accelerations(
    angles: &Vector3<f64>,
    omega: &Vector3<f64>,
    alpha: &Vector3<f64>,
) -> Vector3<f64> {
    let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angles.x);
    let rxy = rx * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angles.y);
    let (g1, g2, g3) = (Vector3::x(), rx * Vector3::y(), rxy * Vector3::z());
    let g = Matrix3::from_columns(&[g1, g2, g3]);
    let Some(lu) = Some(g.lu()).filter(|lu| lu.is_invertible()) else {
        return Vector3::repeat(f64::NAN);
    };
    let rate = lu.solve(omega).unwrap_or_else(|| Vector3::repeat(f64::NAN));
    let g_dot_rate =
        rate.y * (rate.x * g1).cross(&g2) + rate.z * (rate.x * g1 + rate.y * g2).cross(&g3);
    lu.solve(&(alpha - g_dot_rate))
        .unwrap_or_else(|| Vector3::repeat(f64::NAN))
}

/// Skew-symmetric cross-product matrix: `skew(a) * b == a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[cfg(test)]
mod tests {
    //! The Cardan angles against the rotation matrices written out by hand, and their rates
    //! and accelerations against finite differences of the orientation itself (ω from the
    //! quaternion's change over ±h, independent of the G(θ) the functions solve with).
    use super::*;

    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn ry(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// Angle sets in every quadrant of α and γ, β on both sides of 0 and away from ±π/2.
    const ANGLES: [[f64; 3]; 4] = [
        [0.3, -0.2, 0.5],
        [2.5, 0.7, -2.9],
        [-1.9, -1.2, 1.7],
        [-0.4, 0.1, 3.0],
    ];

    #[test]
    fn cardan_angles_are_rx_ry_rz_and_are_recovered_from_the_matrix() {
        for a in ANGLES {
            let by_hand = rx(a[0]) * ry(a[1]) * rz(a[2]);
            let q = rxyz_orientation(&Vector3::from(a));
            assert!((q.to_rotation_matrix().into_inner() - by_hand).norm() < 1e-14);
            let back = rxyz_angles(&by_hand);
            assert!((back - Vector3::from(a)).norm() < 1e-13, "{back} for {a:?}");
        }
        // The clamp keeps |A[0, 2]| a hair above 1 from giving NaN.
        let mut r = ry(std::f64::consts::FRAC_PI_2);
        r[(0, 2)] = 1.0 + 1e-15;
        assert_eq!(rxyz_angles(&r).y, std::f64::consts::FRAC_PI_2);
    }

    /// θ(t) = θ0 + θ' t + ½ θ'' t², and the global ω, α of that motion by central differences
    /// of the orientation: ω(t) = log(q(t + h) q(t − h)⁻¹) / 2h.
    fn motion(theta: [f64; 3], rate: [f64; 3], accel: [f64; 3]) -> impl Fn(f64) -> Vector3<f64> {
        let (theta, rate, accel) = (
            Vector3::from(theta),
            Vector3::from(rate),
            Vector3::from(accel),
        );
        let q = move |t: f64| rxyz_orientation(&(theta + rate * t + 0.5 * accel * t * t));
        move |t: f64| {
            let h = 1e-5;
            (q(t + h) * q(t - h).inverse()).scaled_axis() / (2.0 * h)
        }
    }

    #[test]
    fn cardan_rates_and_accelerations_match_the_motion_of_the_orientation() {
        let (rate, accel) = ([0.4, -0.7, 1.1], [-0.3, 0.8, 0.5]);
        for a in ANGLES {
            let omega = motion(a, rate, accel);
            let h = 1e-4;
            let (w, alpha) = (omega(0.0), (omega(h) - omega(-h)) / (2.0 * h));
            let theta = Vector3::from(a);
            let got = rxyz_rates(&theta, &w);
            assert!((got - Vector3::from(rate)).norm() < 1e-8, "{got} for {a:?}");
            let got = rxyz_accelerations(&theta, &w, &alpha);
            assert!(
                (got - Vector3::from(accel)).norm() < 1e-6,
                "{got} for {a:?}"
            );
        }
    }

    #[test]
    fn skew_is_the_cross_product_matrix() {
        let (a, b) = (Vector3::new(0.3, -1.2, 2.0), Vector3::new(-0.7, 0.4, 1.5));
        assert_eq!(skew(&a) * b, a.cross(&b));
        assert_eq!(skew(&a).transpose(), -skew(&a));
    }

    #[test]
    fn markers_move_with_their_body_and_ground_markers_are_global() {
        // A quarter turn about z: body x is global y, body y global −x.
        let quarter =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let mut s = BodyStates::new(vec![BodyState::default(), BodyState::default()]);
        let b = s.body_mut(1);
        b.set_position(Vector3::new(1.0, 2.0, 3.0));
        b.set_orientation(quarter);
        b.set_velocity(Vector3::new(0.1, 0.0, 0.0));
        b.set_angular_velocity(Vector3::new(0.0, 0.0, 2.0));
        assert_eq!(
            (s.len(), s.is_empty(), BodyStates::default().is_empty()),
            (2, false, true)
        );
        assert_eq!(
            (BodyRef::Body(1).index(), BodyRef::Ground.index()),
            (Some(1), None)
        );
        let frame = rx(0.3);
        let m = Marker {
            body: BodyRef::Body(1),
            point: Vector3::new(0.5, 0.0, 0.0),
            frame,
        };
        let close = |a: Vector3<f64>, b: [f64; 3]| (a - Vector3::from(b)).norm() < 1e-15;
        assert!(close(s.marker_arm(&m), [0.0, 0.5, 0.0]));
        assert!(close(s.marker_position(&m), [1.0, 2.5, 3.0]));
        // (0.1, 0, 0) + (0, 0, 2) × (0, 0.5, 0) = (0.1 − 1, 0, 0).
        assert!(close(s.marker_velocity(&m), [-0.9, 0.0, 0.0]));
        assert!((s.marker_frame(&m) - rz(std::f64::consts::FRAC_PI_2) * frame).norm() < 1e-15);
        assert_eq!(s.marker_angular_velocity(&m), Vector3::new(0.0, 0.0, 2.0));
        assert_eq!(s.body(1).orientation(), quarter);
        let ground = Marker {
            body: BodyRef::Ground,
            ..m
        };
        assert_eq!(s.marker_position(&ground), Vector3::new(0.5, 0.0, 0.0));
        assert_eq!(s.marker_velocity(&ground), Vector3::zeros());
        assert_eq!(s.marker_frame(&ground), frame);
        assert_eq!(*s.get(BodyRef::Ground), BodyState::default());
        // A copy into an existing value is the same states.
        let mut copy = BodyStates::new(vec![BodyState::default()]);
        copy.clone_from(&s);
        assert_eq!(
            (copy.as_slice(), s.clone().as_slice()),
            (s.as_slice(), s.as_slice())
        );
    }
}
