//! The CVSA semi-active damper as a force element along the line between two markers (a
//! coil-over's S1 and S4), with the physics of [`crate::physics`]: linear, quasi-static map, or
//! two-chamber hydraulic, and an optional first-order valve-current lag.
//!
//! File type `cvsa_damper` (see `docs/mechanism_format.md`). Tension (positive) resists
//! extension: F = c L' (linear), g(i, L') (map), or the hydraulic rod force.
//!
//! States: the hydraulic model owns (p_r, p_c, V_g); the lag owns the applied current. All are
//! stiff (integrated implicitly): the chamber time constants are microseconds, and a lag may be
//! shorter than the step.
use crate::element_parameters;
use crate::mbs::Marker;
use crate::mbs::file::{ExtensionSpec, FileError, PointSpec, Resolver, invalid};
use crate::mbs::force::{
    ElementMeasure, ElementState, ForceContext, ForceElement, GeneralizedForces, ParameterError,
    StateLayout, line_kinematics,
};
use crate::physics::cvsa_damper::CvsaMap;
use crate::physics::hydraulic_damper::{Operating, TwoChamber};
use serde::Deserialize;

/// Which damper physics the element uses (the FMUs' `damper_model` 0, 1, 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DamperModel {
    Linear,
    #[default]
    Map,
    Hydraulic,
}

impl DamperModel {
    /// From the FMUs' Integer `damper_model`.
    pub fn from_index(index: i32) -> Option<Self> {
        match index {
            0 => Some(Self::Linear),
            1 => Some(Self::Map),
            2 => Some(Self::Hydraulic),
            _ => None,
        }
    }
    pub fn index(self) -> i32 {
        match self {
            Self::Linear => 0,
            Self::Map => 1,
            Self::Hydraulic => 2,
        }
    }
    /// The file's name of the model.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Map => "map",
            Self::Hydraulic => "hydraulic",
        }
    }
}

/// The damper element.
#[derive(Clone, Debug)]
pub struct CvsaDamperElement {
    pub name: String,
    pub marker1: Marker,
    pub marker2: Marker,
    /// Length at which the extension x is zero (the design length).
    pub design_length: f64,
    pub model: DamperModel,
    pub linear_damping: f64,
    /// Commanded valve current [A] (saturated to the map's range).
    pub current: f64,
    /// First-order lag of the applied current [s]; the element has a lag state when it was built
    /// with a positive value.
    pub valve_time_constant: f64,
    lag: bool,
    pub map: CvsaMap,
    pub hydraulic: TwoChamber,
}

/// What the element computes at one state (for outputs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperReading {
    pub length: f64,
    pub velocity: f64,
    /// Tension (positive resists extension).
    pub force: f64,
    /// The current the valve applies (after saturation and lag).
    pub current: f64,
    /// Rebound and compression chamber pressures (hydraulic model; NaN otherwise).
    pub p_rebound: f64,
    pub p_compression: f64,
    /// The static gas force on the rod (hydraulic model; 0 otherwise).
    pub gas_force: f64,
}

impl CvsaDamperElement {
    /// Number of hydraulic states.
    const HYDRAULIC: usize = 3;

    pub fn new(
        name: String,
        markers: (Marker, Marker),
        design_length: f64,
        model: DamperModel,
        valve_time_constant: f64,
    ) -> Self {
        Self {
            name,
            marker1: markers.0,
            marker2: markers.1,
            design_length,
            model,
            linear_damping: 0.0,
            current: 1.0,
            valve_time_constant,
            lag: valve_time_constant > 0.0 && model != DamperModel::Linear,
            map: CvsaMap::REFERENCE,
            hydraulic: TwoChamber::REFERENCE,
        }
    }

    fn hydraulic_states(&self) -> usize {
        if self.model == DamperModel::Hydraulic {
            Self::HYDRAULIC
        } else {
            0
        }
    }

    /// The applied current at these states.
    fn applied_current(&self, own: &[f64]) -> f64 {
        if self.lag {
            own[self.hydraulic_states()]
        } else {
            self.map.saturate(self.current)
        }
    }

    /// Force and the other readings at the current body state with states `own`.
    pub fn reading(&self, ctx: &ForceContext, own: &[f64]) -> DamperReading {
        let (length, velocity, _) = line_kinematics(ctx.states, &self.marker1, &self.marker2);
        self.reading_at(length, velocity, own)
    }

    /// [`Self::reading`] for a known length and rate.
    fn reading_at(&self, length: f64, velocity: f64, own: &[f64]) -> DamperReading {
        let current = self.applied_current(own);
        let (force, p_rebound, p_compression, gas_force) = match self.model {
            DamperModel::Linear => (self.linear_damping * velocity, f64::NAN, f64::NAN, 0.0),
            DamperModel::Map => (self.map.force(current, velocity), f64::NAN, f64::NAN, 0.0),
            DamperModel::Hydraulic => (
                self.hydraulic.force(velocity, own),
                own[0],
                own[1],
                self.hydraulic.gas_force(own),
            ),
        };
        DamperReading {
            length,
            velocity,
            force,
            current,
            p_rebound,
            p_compression,
            gas_force,
        }
    }

    fn hydraulic_rates(
        &self,
        ctx: &ForceContext,
        own: &[f64],
        out: &mut [f64],
        jacobian: Option<&mut [f64]>,
    ) {
        let (length, velocity, _) = line_kinematics(ctx.states, &self.marker1, &self.marker2);
        let at = Operating {
            extension: length - self.design_length,
            velocity,
            current: self.applied_current(own),
        };
        self.hydraulic.rates(
            &self.map,
            at,
            &own[..Self::HYDRAULIC],
            &mut out[..Self::HYDRAULIC],
            jacobian,
        );
    }

    /// The element's parameters checked together; the hydraulic valves' calibration against the
    /// map (a few thousand valve evaluations) only with `calibration`.
    fn check(&self, calibration: bool) -> Result<(), ParameterError> {
        let m = &self.map;
        let ok = m.current_min < m.current_max
            && m.knee_velocity > 0.0
            && m.compression_ratio > 0.0
            && m.slope_soft > 0.0
            && m.slope_hard > 0.0
            && m.knee_force_soft >= 0.0
            && m.knee_force_hard >= 0.0
            && self.linear_damping >= 0.0
            && self.design_length > 0.0;
        if !ok {
            return Err(ParameterError(format!(
                "damper '{}': the map needs current_min < current_max and positive knee velocity, \
                 slopes and compression ratio; damping and knee forces must not be negative",
                self.name
            )));
        }
        if self.lag != (self.valve_time_constant > 0.0 && self.model != DamperModel::Linear) {
            return Err(ParameterError(format!(
                "damper '{}': switching the valve lag on or off changes the element's states; \
                 rebuild the mechanism instead",
                self.name
            )));
        }
        let h = &self.hydraulic;
        let positive = [
            h.piston_diameter,
            h.oil_density,
            h.bulk_modulus,
            h.discharge_coefficient,
            h.transition_pressure,
            h.check_valve_area,
            h.opening_width,
            h.gas_pressure,
            h.gas_volume,
            h.polytropic_exponent,
            h.rebound_volume,
            h.compression_volume,
            h.friction_velocity,
            h.calibration_velocity,
        ];
        if positive.iter().any(|&x| x <= 0.0)
            || h.rod_diameter >= h.piston_diameter
            || h.cracking_pressure < 0.0
        {
            return Err(ParameterError(format!(
                "damper '{}': hydraulic sizes, oil and gas data must be positive, the rod \
                 thinner than the piston and the check valves' cracking pressure not negative \
                 (their opening is measured from the closed valve at zero pressure drop)",
                self.name
            )));
        }
        if calibration && self.model == DamperModel::Hydraulic {
            h.check_calibration(m)
                .map_err(|e| ParameterError(format!("damper '{}': {e}", self.name)))?;
        }
        Ok(())
    }
}

impl ForceElement for CvsaDamperElement {
    element_parameters!(
        "linear_damping" => linear_damping,
        "current" => current,
        "valve_time_constant" => valve_time_constant,
        "design_length" => design_length,
        "map.knee_force_soft" => map.knee_force_soft,
        "map.knee_force_hard" => map.knee_force_hard,
        "map.slope_soft" => map.slope_soft,
        "map.slope_hard" => map.slope_hard,
        "map.knee_velocity" => map.knee_velocity,
        "map.compression_ratio" => map.compression_ratio,
        "map.current_min" => map.current_min,
        "map.current_max" => map.current_max,
        "map.velocity_regularisation" => map.velocity_regularisation,
        "hydraulic.piston_diameter" => hydraulic.piston_diameter,
        "hydraulic.rod_diameter" => hydraulic.rod_diameter,
        "hydraulic.oil_density" => hydraulic.oil_density,
        "hydraulic.bulk_modulus" => hydraulic.bulk_modulus,
        "hydraulic.discharge_coefficient" => hydraulic.discharge_coefficient,
        "hydraulic.transition_pressure" => hydraulic.transition_pressure,
        "hydraulic.valve_area_soft" => hydraulic.valve_area_soft,
        "hydraulic.valve_area_hard" => hydraulic.valve_area_hard,
        "hydraulic.bleed_area" => hydraulic.bleed_area,
        "hydraulic.base_valve_area_soft" => hydraulic.base_valve_area_soft,
        "hydraulic.base_valve_area_hard" => hydraulic.base_valve_area_hard,
        "hydraulic.check_valve_area" => hydraulic.check_valve_area,
        "hydraulic.cracking_pressure" => hydraulic.cracking_pressure,
        "hydraulic.opening_width" => hydraulic.opening_width,
        "hydraulic.gas_pressure" => hydraulic.gas_pressure,
        "hydraulic.gas_volume" => hydraulic.gas_volume,
        "hydraulic.polytropic_exponent" => hydraulic.polytropic_exponent,
        "hydraulic.rebound_volume" => hydraulic.rebound_volume,
        "hydraulic.compression_volume" => hydraulic.compression_volume,
        "hydraulic.friction" => hydraulic.friction,
        "hydraulic.friction_velocity" => hydraulic.friction_velocity,
        "hydraulic.calibration_velocity" => hydraulic.calibration_velocity,
    );

    /// The calibration depends on the map and the hydraulic data alone: a new valve current (set
    /// by the controller every step), lag, linear damping or design length leaves it as it was.
    fn validate(&self, changed: usize) -> Result<(), ParameterError> {
        let calibration = self
            .parameters()
            .get(changed)
            .is_none_or(|p| p.starts_with("map.") || p.starts_with("hydraulic."));
        self.check(calibration)
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn layout(&self) -> StateLayout {
        let continuous = self.hydraulic_states() + usize::from(self.lag);
        StateLayout {
            continuous,
            discrete: 0,
            stiff: continuous > 0,
        }
    }

    fn apply(&self, ctx: &ForceContext, own: ElementState, forces: &mut GeneralizedForces) {
        let (length, velocity, e) = line_kinematics(ctx.states, &self.marker1, &self.marker2);
        let f = self.reading_at(length, velocity, own.continuous).force;
        forces.add_line_force(ctx.states, &self.marker1, &self.marker2, e, f);
    }

    fn rates(&self, ctx: &ForceContext, own: ElementState, rates: &mut [f64]) {
        let x = own.continuous;
        if self.model == DamperModel::Hydraulic {
            self.hydraulic_rates(ctx, x, rates, None);
        }
        if self.lag {
            let k = self.hydraulic_states();
            rates[k] = (self.map.saturate(self.current) - x[k]) / self.valve_time_constant;
        }
    }

    fn rate_jacobian(&self, ctx: &ForceContext, own: ElementState, jacobian: &mut [f64]) {
        let x = own.continuous;
        let n = x.len();
        jacobian[..n * n].fill(0.0);
        if self.model == DamperModel::Hydraulic {
            let mut block = [0.0; 9];
            let mut scratch = [0.0; Self::HYDRAULIC];
            self.hydraulic_rates(ctx, x, &mut scratch, Some(&mut block));
            for r in 0..Self::HYDRAULIC {
                jacobian[r * n..r * n + Self::HYDRAULIC].copy_from_slice(&block[3 * r..3 * r + 3]);
            }
            if self.lag {
                // ∂ṗ/∂i through the valves, by central differences in the applied current.
                let k = Self::HYDRAULIC;
                let h = 1e-7 * (1.0 + x[k].abs());
                let (mut plus, mut minus) = ([0.0; 4], [0.0; 4]);
                let (mut up, mut down) = ([0.0; 4], [0.0; 4]);
                up[..n].copy_from_slice(x);
                down[..n].copy_from_slice(x);
                up[k] += h;
                down[k] -= h;
                self.hydraulic_rates(ctx, &up[..n], &mut plus, None);
                self.hydraulic_rates(ctx, &down[..n], &mut minus, None);
                for r in 0..Self::HYDRAULIC {
                    jacobian[r * n + k] = (plus[r] - minus[r]) / (2.0 * h);
                }
            }
        }
        if self.lag {
            let k = self.hydraulic_states();
            jacobian[k * n + k] = -1.0 / self.valve_time_constant;
        }
    }

    fn state_tolerance(&self, index: usize) -> f64 {
        match (self.model, index) {
            // Pressures ~1e5..1e7 Pa: 1e-3 Pa; the gas volume ~1e-4 m³: 1e-15 m³.
            (DamperModel::Hydraulic, 0 | 1) => 1e-3,
            (DamperModel::Hydraulic, 2) => 1e-15,
            _ => 1e-12,
        }
    }

    fn steady_state(&self, ctx: &ForceContext, continuous: &mut [f64], _discrete: &mut [f64]) {
        if self.model == DamperModel::Hydraulic {
            let (length, _, _) = line_kinematics(ctx.states, &self.marker1, &self.marker2);
            continuous[..Self::HYDRAULIC]
                .copy_from_slice(&self.hydraulic.steady_state(length - self.design_length));
        }
        if self.lag {
            continuous[self.hydraulic_states()] = self.map.saturate(self.current);
        }
    }

    fn measure(&self, ctx: &ForceContext, own: ElementState) -> Option<ElementMeasure> {
        let r = self.reading(ctx, own.continuous);
        Some(ElementMeasure {
            coordinate: r.length,
            rate: r.velocity,
            force: r.force,
        })
    }
}

fn default_current() -> f64 {
    1.0
}

/// The file entry of a `cvsa_damper`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DamperSpec {
    #[serde(rename = "type")]
    _kind: String,
    name: String,
    body1: String,
    point1: PointSpec,
    body2: String,
    point2: PointSpec,
    #[serde(default)]
    model: DamperModel,
    #[serde(default)]
    linear_damping: f64,
    #[serde(default = "default_current")]
    current: f64,
    #[serde(default)]
    valve_time_constant: f64,
    /// Defaults to the design distance of the points.
    #[serde(default)]
    design_length: Option<f64>,
    #[serde(default)]
    map: CvsaMap,
    #[serde(default)]
    hydraulic: TwoChamber,
}

/// The factory of file type `cvsa_damper`.
pub fn build(
    spec: &ExtensionSpec,
    r: &Resolver,
    path: &str,
) -> Result<Box<dyn ForceElement>, FileError> {
    let s: DamperSpec = spec.parse(path)?;
    let (p1, p2) = (
        r.point(&format!("{path}.point1"), &s.point1)?,
        r.point(&format!("{path}.point2"), &s.point2)?,
    );
    let markers = (
        r.point_marker(path, "body1", &s.body1, "point1", &s.point1)?,
        r.point_marker(path, "body2", &s.body2, "point2", &s.point2)?,
    );
    if !(s.valve_time_constant >= 0.0 && s.valve_time_constant.is_finite()) {
        return Err(invalid(
            format!("{path}.valve_time_constant"),
            "must be 0 (no lag) or positive",
        ));
    }
    let mut element = CvsaDamperElement::new(
        s.name,
        markers,
        s.design_length.unwrap_or((p2 - p1).norm()),
        s.model,
        s.valve_time_constant,
    );
    element.linear_damping = s.linear_damping;
    element.current = s.current;
    element.map = s.map;
    element.hydraulic = s.hydraulic;
    element.check(true).map_err(|e| invalid(path, e.0))?;
    Ok(Box::new(element))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mbs::BodyRef;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn a_new_valve_current_leaves_the_calibration_unchecked_a_map_or_hydraulic_change_checks_it() {
        // A 60 N seal friction is steeper at rest than the reference map's softest compression
        // valve (2400 N s/m against 60 N / 0.02 m/s = 3000 N s/m; the hydraulic damper's
        // tests): refused wherever the calibration is checked. A controller sets the current
        // every step; the calibration (a few thousand valve evaluations) does not depend on it.
        let at = |body| Marker {
            body,
            point: Vector3::zeros(),
            frame: Matrix3::identity(),
        };
        let markers = (at(BodyRef::Ground), at(BodyRef::Body(0)));
        let mut e = CvsaDamperElement::new("d".into(), markers, 0.5, DamperModel::Hydraulic, 0.0);
        assert_eq!(e.check(true), Ok(()));
        e.hydraulic.friction = 60.0;
        let names = e.parameters();
        let index = |name: &str| names.iter().position(|p| *p == name).unwrap();
        for changed in [
            "hydraulic.friction",
            "hydraulic.valve_area_soft",
            "map.slope_soft",
        ] {
            let refused = e.validate(index(changed)).unwrap_err().0;
            assert!(
                refused.contains("seal friction (60 N)"),
                "{changed}: {refused}"
            );
        }
        for changed in [
            "current",
            "valve_time_constant",
            "linear_damping",
            "design_length",
        ] {
            assert_eq!(e.validate(index(changed)), Ok(()), "{changed}");
        }
        // A negative cracking pressure would leave the check valves no closed state to open
        // from (their opening is measured from the valve at zero pressure drop).
        e.hydraulic.friction = 40.0;
        e.hydraulic.cracking_pressure = -1e6;
        let refused = e
            .validate(index("hydraulic.cracking_pressure"))
            .unwrap_err()
            .0;
        assert!(
            refused.contains("cracking pressure not negative"),
            "{refused}"
        );
        e.hydraulic.cracking_pressure = 0.0;
        assert_eq!(e.validate(index("hydraulic.cracking_pressure")), Ok(()));
        e.hydraulic.friction = 60.0;
        // The map and linear models have no hydraulic valves to calibrate.
        e.model = DamperModel::Map;
        assert_eq!(e.validate(index("hydraulic.friction")), Ok(()));
    }
}
