//! An axle's anti-roll bar as the wheel-rate equivalent force pair. File type `anti_roll_bar`.
//!
//! s_L, s_R: vertical travel of each wheel-centre point relative to the chassis-fixed point that
//! coincides with it at design, positive in bump (s = z_W − z_C). The bar puts −k/2 (s_L − s_R)
//! vertically on the left wheel point and +k/2 (s_L − s_R) on the right one, and the opposite
//! forces on the chassis at C_L and C_R: heave is free, and opposite-phase travel sees the rate k
//! at each wheel. Its potential energy is k/4 (s_L − s_R)².
use crate::element_parameters;
use crate::mbs::Marker;
use crate::mbs::body::BodyStates;
use crate::mbs::file::{ExtensionSpec, FileError, PointSpec, Resolver};
use crate::mbs::force::{ElementState, ForceContext, ForceElement, GeneralizedForces};
use nalgebra::Vector3;
use serde::Deserialize;

#[derive(Clone, Debug)]
pub struct AntiRollBar {
    pub name: String,
    pub rate: f64,
    /// Wheel-centre points W_L, W_R and the chassis points C_L, C_R coinciding with them at design.
    pub left: Marker,
    pub right: Marker,
    pub chassis_left: Marker,
    pub chassis_right: Marker,
}

impl AntiRollBar {
    /// s_L − s_R.
    pub fn differential_travel(&self, states: &BodyStates) -> f64 {
        let travel = |wheel: &Marker, chassis: &Marker| {
            states.marker_position(wheel).z - states.marker_position(chassis).z
        };
        travel(&self.left, &self.chassis_left) - travel(&self.right, &self.chassis_right)
    }
}

impl ForceElement for AntiRollBar {
    element_parameters!("rate" => rate);

    fn name(&self) -> &str {
        &self.name
    }

    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        let f = 0.5 * self.rate * self.differential_travel(ctx.states);
        let up = |x: f64| Vector3::new(0.0, 0.0, x);
        forces.add_force_at_marker(ctx.states, &self.left, up(-f));
        forces.add_force_at_marker(ctx.states, &self.right, up(f));
        forces.add_force_at_marker(ctx.states, &self.chassis_left, up(f));
        forces.add_force_at_marker(ctx.states, &self.chassis_right, up(-f));
    }

    fn potential_energy(&self, ctx: &ForceContext, _own: ElementState) -> f64 {
        0.25 * self.rate * self.differential_travel(ctx.states).powi(2)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BarSpec {
    #[serde(rename = "type")]
    _kind: String,
    name: String,
    chassis: String,
    left_body: String,
    left_point: PointSpec,
    right_body: String,
    right_point: PointSpec,
    rate: f64,
}

/// The factory of file type `anti_roll_bar`.
pub fn build(
    spec: &ExtensionSpec,
    r: &Resolver,
    path: &str,
) -> Result<Box<dyn ForceElement>, FileError> {
    let s: BarSpec = spec.parse(path)?;
    if !(s.rate >= 0.0 && s.rate.is_finite()) {
        return Err(crate::mbs::file::invalid(
            format!("{path}.rate"),
            "must be finite and not negative",
        ));
    }
    Ok(Box::new(AntiRollBar {
        name: s.name,
        rate: s.rate,
        left: r.point_marker(path, "left_body", &s.left_body, "left_point", &s.left_point)?,
        right: r.point_marker(
            path,
            "right_body",
            &s.right_body,
            "right_point",
            &s.right_point,
        )?,
        chassis_left: r.point_marker(path, "chassis", &s.chassis, "left_point", &s.left_point)?,
        chassis_right: r.point_marker(
            path,
            "chassis",
            &s.chassis,
            "right_point",
            &s.right_point,
        )?,
    }))
}
