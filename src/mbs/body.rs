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
