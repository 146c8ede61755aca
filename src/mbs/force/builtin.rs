//! The built-in force elements (no states of their own).
use super::{
    ElementMeasure, ElementState, ForceContext, ForceElement, GeneralizedForces, line_kinematics,
};
use crate::element_parameters;
use crate::mbs::body::{BodyRef, BodyStates, Marker};
use crate::mbs::signal::Signal;
use nalgebra::{Matrix3, Vector3};

/// Uniform gravity on every body.
#[derive(Debug, Clone)]
pub struct Gravity {
    pub acceleration: Vector3<f64>,
}

impl ForceElement for Gravity {
    element_parameters!("x" => acceleration.x, "y" => acceleration.y, "z" => acceleration.z);
    fn name(&self) -> &str {
        "gravity"
    }
    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        for (i, b) in ctx.bodies.iter().enumerate() {
            forces.add_force(BodyRef::Body(i), b.mass * self.acceleration);
        }
    }
    fn potential_energy(&self, ctx: &ForceContext, _own: ElementState) -> f64 {
        ctx.bodies
            .iter()
            .zip(ctx.states.as_slice())
            .map(|(b, s)| -b.mass * self.acceleration.dot(&s.position()))
            .sum()
    }
}

/// Piecewise-linear table y(x), linearly extrapolated beyond its ends; x strictly increasing.
#[derive(Debug, Clone)]
pub struct Curve {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Curve {
    /// `None` unless there are at least two points with strictly increasing x.
    pub fn new(points: &[[f64; 2]]) -> Option<Self> {
        if points.len() < 2 || points.windows(2).any(|w| w[1][0] <= w[0][0]) {
            return None;
        }
        Some(Self {
            x: points.iter().map(|p| p[0]).collect(),
            y: points.iter().map(|p| p[1]).collect(),
        })
    }
    pub fn eval(&self, x: f64) -> f64 {
        let k = self
            .x
            .partition_point(|&xi| xi <= x)
            .clamp(1, self.x.len() - 1);
        let (x0, x1, y0, y1) = (self.x[k - 1], self.x[k], self.y[k - 1], self.y[k]);
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }
    /// ∫_0^x y dx (for the potential energy of a nonlinear spring), by the trapezoidal rule on the
    /// table, which is exact for the piecewise-linear curve.
    pub fn integral_from_zero(&self, x: f64) -> f64 {
        let segment = |a: f64, b: f64| 0.5 * (b - a) * (self.eval(a) + self.eval(b));
        let (lo, hi, sign) = if x >= 0.0 {
            (0.0, x, 1.0)
        } else {
            (x, 0.0, -1.0)
        };
        let mut acc = 0.0;
        let mut a = lo;
        for &xi in self.x.iter().filter(|&&xi| xi > lo && xi < hi) {
            acc += segment(a, xi);
            a = xi;
        }
        sign * (acc + segment(a, hi))
    }
}

/// Spring-damper-actuator along the line between two marker points. Tension force
/// F = Ks (L − L0) + Ns L' + F_act (or the tabulated curves of deflection L − L0 and of L').
/// Measure: coordinate = L, rate = L', force = tension F.
#[derive(Debug, Clone)]
pub struct SpringDamper {
    pub name: String,
    pub marker1: Marker,
    pub marker2: Marker,
    pub stiffness: f64,
    pub damping: f64,
    pub free_length: f64,
    /// Replaces `stiffness` if given: force vs deflection L − L0.
    pub stiffness_curve: Option<Curve>,
    /// Replaces `damping` if given: force vs L'.
    pub damping_curve: Option<Curve>,
    pub actuator: Option<Signal>,
}

impl SpringDamper {
    fn tension(&self, ctx: &ForceContext, length: f64, rate: f64) -> f64 {
        let dx = length - self.free_length;
        let spring = self
            .stiffness_curve
            .as_ref()
            .map_or(self.stiffness * dx, |c| c.eval(dx));
        let damper = self
            .damping_curve
            .as_ref()
            .map_or(self.damping * rate, |c| c.eval(rate));
        let actuator = self
            .actuator
            .as_ref()
            .map_or(0.0, |s| s.eval(ctx.time, ctx.inputs)[0]);
        spring + damper + actuator
    }
}

impl ForceElement for SpringDamper {
    element_parameters!("stiffness" => stiffness, "damping" => damping, "free_length" => free_length);
    fn name(&self) -> &str {
        &self.name
    }
    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        let (length, rate, e) = line_kinematics(ctx.states, &self.marker1, &self.marker2);
        let f = self.tension(ctx, length, rate);
        forces.add_line_force(ctx.states, &self.marker1, &self.marker2, e, f);
    }
    fn measure(&self, ctx: &ForceContext, _own: ElementState) -> Option<ElementMeasure> {
        let (length, rate, _) = line_kinematics(ctx.states, &self.marker1, &self.marker2);
        Some(ElementMeasure {
            coordinate: length,
            rate,
            force: self.tension(ctx, length, rate),
        })
    }
    fn potential_energy(&self, ctx: &ForceContext, _own: ElementState) -> f64 {
        // Only the elastic part stores energy (the actuator is an external source).
        let (length, _, _) = line_kinematics(ctx.states, &self.marker1, &self.marker2);
        let dx = length - self.free_length;
        self.stiffness_curve
            .as_ref()
            .map_or(0.5 * self.stiffness * dx * dx, |c| c.integral_from_zero(dx))
    }
}

/// Relative rotation angle of marker 2's frame about marker 1's z axis, measured from marker 1's
/// x axis (atan2 of the projected x axis of marker 2), and its rate. Exact when the z axes stay
/// parallel (as a revolute joint enforces).
pub fn relative_angle(
    states: &BodyStates,
    marker1: &Marker,
    marker2: &Marker,
) -> (f64, f64, Vector3<f64>) {
    let a = states.marker_frame(marker1);
    let b = states.marker_frame(marker2);
    let bx = b.column(0);
    let angle = bx.dot(&a.column(1)).atan2(bx.dot(&a.column(0)));
    let axis: Vector3<f64> = a.column(2).into();
    let rate = axis
        .dot(&(states.marker_angular_velocity(marker2) - states.marker_angular_velocity(marker1)));
    (angle, rate, axis)
}

/// Rotational spring-damper about marker 1's z axis: torque on body 2 = −(k (θ − θ0) + c θ'), reaction
/// on body 1. Measure: coordinate = θ, rate = θ', force = the torque magnitude k (θ − θ0) + c θ'.
#[derive(Debug, Clone)]
pub struct RotationalSpringDamper {
    pub name: String,
    pub marker1: Marker,
    pub marker2: Marker,
    pub stiffness: f64,
    pub damping: f64,
    pub free_angle: f64,
}

impl RotationalSpringDamper {
    fn moment(&self, angle: f64, rate: f64) -> f64 {
        self.stiffness * (angle - self.free_angle) + self.damping * rate
    }
}

impl ForceElement for RotationalSpringDamper {
    element_parameters!("stiffness" => stiffness, "damping" => damping, "free_angle" => free_angle);
    fn name(&self) -> &str {
        &self.name
    }
    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        let (angle, rate, axis) = relative_angle(ctx.states, &self.marker1, &self.marker2);
        let m = self.moment(angle, rate);
        forces.add_torque(self.marker1.body, m * axis);
        forces.add_torque(self.marker2.body, -m * axis);
    }
    fn measure(&self, ctx: &ForceContext, _own: ElementState) -> Option<ElementMeasure> {
        let (angle, rate, _) = relative_angle(ctx.states, &self.marker1, &self.marker2);
        Some(ElementMeasure {
            coordinate: angle,
            rate,
            force: self.moment(angle, rate),
        })
    }
    fn potential_energy(&self, ctx: &ForceContext, _own: ElementState) -> f64 {
        let (angle, _, _) = relative_angle(ctx.states, &self.marker1, &self.marker2);
        0.5 * self.stiffness * (angle - self.free_angle).powi(2)
    }
}

/// Linear 6-dof bushing between two frames: relative displacement and small rotation (rotation vector)
/// of frame 2 with respect to frame 1, in frame-1 axes, with diagonal stiffness and damping
/// (translations first). Force and torque act on body 2 at its marker point, reactions on body 1.
#[derive(Debug, Clone)]
pub struct Bushing {
    pub name: String,
    pub marker1: Marker,
    pub marker2: Marker,
    pub stiffness: [f64; 6],
    pub damping: [f64; 6],
}

impl Bushing {
    /// (displacement, rotation vector, their rates) in frame-1 axes, and frame 1 in global axes.
    fn deformation(&self, states: &BodyStates) -> ([Vector3<f64>; 4], Matrix3<f64>) {
        let a1 = states.marker_frame(&self.marker1);
        let a2 = states.marker_frame(&self.marker2);
        let d = a1.transpose()
            * (states.marker_position(&self.marker2) - states.marker_position(&self.marker1));
        let dd = a1.transpose()
            * (states.marker_velocity(&self.marker2) - states.marker_velocity(&self.marker1));
        let rel = nalgebra::Rotation3::from_matrix_unchecked(a1.transpose() * a2);
        let theta = rel.scaled_axis();
        let dtheta = a1.transpose()
            * (states.marker_angular_velocity(&self.marker2)
                - states.marker_angular_velocity(&self.marker1));
        ([d, theta, dd, dtheta], a1)
    }
}

impl ForceElement for Bushing {
    fn name(&self) -> &str {
        &self.name
    }
    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        let ([d, theta, dd, dtheta], a1) = self.deformation(ctx.states);
        let k = &self.stiffness;
        let c = &self.damping;
        let f_local = Vector3::new(
            k[0] * d.x + c[0] * dd.x,
            k[1] * d.y + c[1] * dd.y,
            k[2] * d.z + c[2] * dd.z,
        );
        let t_local = Vector3::new(
            k[3] * theta.x + c[3] * dtheta.x,
            k[4] * theta.y + c[4] * dtheta.y,
            k[5] * theta.z + c[5] * dtheta.z,
        );
        let f = a1 * f_local;
        let t = a1 * t_local;
        forces.add_force_at_marker(ctx.states, &self.marker2, -f);
        forces.add_torque(self.marker2.body, -t);
        // Reaction at the same point (marker 2's) so the pair is moment-free.
        let p2 = ctx.states.marker_position(&self.marker2);
        forces.add_force_at_marker(ctx.states, &self.marker1, f);
        let arm = p2 - ctx.states.marker_position(&self.marker1);
        forces.add_torque(self.marker1.body, t + arm.cross(&f));
    }
    fn potential_energy(&self, ctx: &ForceContext, _own: ElementState) -> f64 {
        let ([d, theta, _, _], _) = self.deformation(ctx.states);
        let k = &self.stiffness;
        0.5 * (0..3)
            .map(|i| k[i] * d[i] * d[i] + k[i + 3] * theta[i] * theta[i])
            .sum::<f64>()
    }
}

/// Applied global force at a marker point, scaled by a signal (1 if none).
#[derive(Debug, Clone)]
pub struct AppliedForce {
    pub name: String,
    pub marker: Marker,
    pub force: Vector3<f64>,
    pub scale: Option<Signal>,
}

/// Applied global torque on a body, scaled by a signal (1 if none).
#[derive(Debug, Clone)]
pub struct AppliedTorque {
    pub name: String,
    pub body: BodyRef,
    pub torque: Vector3<f64>,
    pub scale: Option<Signal>,
}

fn scale_at(scale: &Option<Signal>, ctx: &ForceContext) -> f64 {
    scale
        .as_ref()
        .map_or(1.0, |s| s.eval(ctx.time, ctx.inputs)[0])
}

impl ForceElement for AppliedForce {
    element_parameters!("x" => force.x, "y" => force.y, "z" => force.z);
    fn name(&self) -> &str {
        &self.name
    }
    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        forces.add_force_at_marker(
            ctx.states,
            &self.marker,
            scale_at(&self.scale, ctx) * self.force,
        );
    }
}

impl ForceElement for AppliedTorque {
    element_parameters!("x" => torque.x, "y" => torque.y, "z" => torque.z);
    fn name(&self) -> &str {
        &self.name
    }
    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        forces.add_torque(self.body, scale_at(&self.scale, ctx) * self.torque);
    }
}

/// Point-follower tyre / vertical contact: global z force on a marker from a prescribed road height z_A:
/// Fz = Kt (R0 − (z_W − z_A)) + Nt (z_A' − z_W'), optionally unilateral (max(0, Fz): lift-off).
/// Measure: coordinate = deflection R0 − (z_W − z_A), rate = its rate, force = Fz on the wheel.
#[derive(Debug, Clone)]
pub struct VerticalContact {
    pub name: String,
    pub marker: Marker,
    pub stiffness: f64,
    pub damping: f64,
    pub free_radius: f64,
    pub road: Signal,
    pub unilateral: bool,
}

impl VerticalContact {
    /// Deflection, its rate and Fz at the current state.
    pub fn evaluate(&self, ctx: &ForceContext) -> ElementMeasure {
        let [z_a, dz_a, _] = self.road.eval(ctx.time, ctx.inputs);
        let deflection = self.free_radius - (ctx.states.marker_position(&self.marker).z - z_a);
        let rate = dz_a - ctx.states.marker_velocity(&self.marker).z;
        let f = self.stiffness * deflection + self.damping * rate;
        ElementMeasure {
            coordinate: deflection,
            rate,
            force: if self.unilateral { f.max(0.0) } else { f },
        }
    }
}

impl ForceElement for VerticalContact {
    element_parameters!("stiffness" => stiffness, "damping" => damping, "free_radius" => free_radius, "unilateral" => unilateral);
    fn name(&self) -> &str {
        &self.name
    }
    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        let fz = self.evaluate(ctx).force;
        forces.add_force_at_marker(ctx.states, &self.marker, Vector3::new(0.0, 0.0, fz));
    }
    fn measure(&self, ctx: &ForceContext, _own: ElementState) -> Option<ElementMeasure> {
        Some(self.evaluate(ctx))
    }
    fn potential_energy(&self, ctx: &ForceContext, _own: ElementState) -> f64 {
        let deflection = self.evaluate(ctx).coordinate;
        if self.unilateral && deflection < 0.0 {
            0.0
        } else {
            0.5 * self.stiffness * deflection * deflection
        }
    }
}

#[cfg(test)]
mod tests;
