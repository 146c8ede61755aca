//! The four-poster tyre: a point follower at the wheel centre against a post that follows the road
//! height, vertical stiffness and damping with lift-off, and horizontal springs that hold the car on
//! the rig. File type `tyre`.
//!
//! With W the wheel-centre point, W0 its design position and z_r the road height:
//! Fz = Kt (R0 − (z_W − z_r)) + Nt (ż_r − ż_W), with `unilateral` Fz = max(0, Fz) (never pulling);
//! Fx = −Kh (x_W − x_W0) − Nh ẋ_W, Fy = −Kh (y_W − y_W0) − Nh ẏ_W, all acting on the wheel at W.
use crate::element_parameters;
use crate::mbs::file::{ExtensionSpec, FileError, PointSpec, Resolver, SignalEntry};
use crate::mbs::force::{
    ElementMeasure, ElementState, ForceContext, ForceElement, GeneralizedForces, VerticalContact,
};
use nalgebra::Vector3;
use serde::Deserialize;

/// The tyre: the engine's vertical point-follower contact plus the horizontal rig springs.
#[derive(Clone, Debug)]
pub struct Tyre {
    pub vertical: VerticalContact,
    /// W0.
    pub design_point: Vector3<f64>,
    pub horizontal_stiffness: f64,
    pub horizontal_damping: f64,
}

/// The tyre's forces at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TyreReading {
    /// R0 − (z_W − z_r): positive in compression.
    pub deflection: f64,
    pub deflection_rate: f64,
    /// Fz on the wheel (≥ 0 with lift-off).
    pub vertical: f64,
    pub horizontal: [f64; 2],
}

impl Tyre {
    pub fn reading(&self, ctx: &ForceContext) -> TyreReading {
        let vertical = self.vertical.evaluate(ctx);
        let marker = &self.vertical.marker;
        let p = ctx.states.marker_position(marker);
        let v = ctx.states.marker_velocity(marker);
        let horizontal = [0, 1].map(|k| {
            -self.horizontal_stiffness * (p[k] - self.design_point[k])
                - self.horizontal_damping * v[k]
        });
        TyreReading {
            deflection: vertical.coordinate,
            deflection_rate: vertical.rate,
            vertical: vertical.force,
            horizontal,
        }
    }
}

impl ForceElement for Tyre {
    element_parameters!(
        "vertical_stiffness" => vertical.stiffness,
        "vertical_damping" => vertical.damping,
        "free_radius" => vertical.free_radius,
        "horizontal_stiffness" => horizontal_stiffness,
        "horizontal_damping" => horizontal_damping,
        "unilateral" => vertical.unilateral,
    );

    fn name(&self) -> &str {
        &self.vertical.name
    }

    fn apply(&self, ctx: &ForceContext, _own: ElementState, forces: &mut GeneralizedForces) {
        let r = self.reading(ctx);
        let f = Vector3::new(r.horizontal[0], r.horizontal[1], r.vertical);
        forces.add_force_at_marker(ctx.states, &self.vertical.marker, f);
    }

    fn measure(&self, ctx: &ForceContext, _own: ElementState) -> Option<ElementMeasure> {
        let r = self.reading(ctx);
        Some(ElementMeasure {
            coordinate: r.deflection,
            rate: r.deflection_rate,
            force: r.vertical,
        })
    }

    fn potential_energy(&self, ctx: &ForceContext, own: ElementState) -> f64 {
        let p = ctx.states.marker_position(&self.vertical.marker);
        let horizontal: f64 = (0..2).map(|k| (p[k] - self.design_point[k]).powi(2)).sum();
        self.vertical.potential_energy(ctx, own) + 0.5 * self.horizontal_stiffness * horizontal
    }
}

fn default_true() -> bool {
    true
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TyreSpec {
    #[serde(rename = "type")]
    _kind: String,
    name: String,
    body: String,
    point: PointSpec,
    vertical_stiffness: f64,
    #[serde(default)]
    vertical_damping: f64,
    free_radius: f64,
    #[serde(default)]
    horizontal_stiffness: f64,
    #[serde(default)]
    horizontal_damping: f64,
    road: SignalEntry,
    #[serde(default = "default_true")]
    unilateral: bool,
}

/// The factory of file type `tyre`.
pub fn build(
    spec: &ExtensionSpec,
    r: &Resolver,
    path: &str,
) -> Result<Box<dyn ForceElement>, FileError> {
    let s: TyreSpec = spec.parse(path)?;
    for (key, value) in [
        ("vertical_stiffness", s.vertical_stiffness),
        ("free_radius", s.free_radius),
    ] {
        crate::mbs::file::build::check_positive(format!("{path}.{key}"), value)?;
    }
    Ok(Box::new(Tyre {
        vertical: VerticalContact {
            name: s.name,
            marker: r.point_marker(path, "body", &s.body, "point", &s.point)?,
            stiffness: s.vertical_stiffness,
            damping: s.vertical_damping,
            free_radius: s.free_radius,
            road: r.signal(&format!("{path}.road"), &s.road)?,
            unilateral: s.unilateral,
        },
        design_point: r.point(&format!("{path}.point"), &s.point)?,
        horizontal_stiffness: s.horizontal_stiffness,
        horizontal_damping: s.horizontal_damping,
    }))
}
