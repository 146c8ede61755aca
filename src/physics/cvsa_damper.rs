//! The quasi-static CVSA damper map g(i, v) of "Optimization of mechatronic systems: application to a modern car equipped with a semi-active suspension"
//! (its Fig. 4: force against rattle velocity for a family of valve currents) and its closed-form
//! inverse. The map's shape follows production CDC/CVSA characteristics (0.5 to 6 kN at 1 m/s
//! over the current range); its coefficients are this project's fit:
//!
//! ```text
//! F(i, v) = s(v) [F_k(u) tanh(v / v_k) + c_h(u) v],   u = (sat(i) - i_min) / (i_max - i_min)
//! F_k(u) = F_k0 + (F_k1 - F_k0) u,  c_h(u) = c_h0 + (c_h1 - c_h0) u,  s = 1 (v >= 0), kappa_c (v < 0)
//! ```
//!
//! v is the rattle velocity, positive in rebound (extension); F resists the motion and has the
//! sign of v. The map is affine in u, so the inverse is closed-form; near v = 0 it uses
//! v_reg = sign(v) max(|v|, v_eps), because there the force does not depend on the current.
//!
//! Derivatives with respect to the coefficients come as a `CvsaMap` (or `EndStops`) whose
//! every field holds the partial derivative with respect to that coefficient.

/// The coefficients of the map.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CvsaMap {
    /// F_k0: knee force at the softest current [N].
    pub knee_force_soft: f64,
    /// F_k1: knee force at the hardest current [N].
    pub knee_force_hard: f64,
    /// c_h0: high-speed slope at the softest current [N s/m].
    pub slope_soft: f64,
    /// c_h1: high-speed slope at the hardest current [N s/m].
    pub slope_hard: f64,
    /// v_k: knee velocity [m/s].
    pub knee_velocity: f64,
    /// kappa_c: compression/rebound force ratio.
    pub compression_ratio: f64,
    /// i-: least restrictive valve current [A].
    pub current_min: f64,
    /// i+: most restrictive valve current [A].
    pub current_max: f64,
    /// v_eps of the inverse's regularisation [m/s].
    pub velocity_regularisation: f64,
}

/// Hydraulic end stops beyond the damper's stroke.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndStops {
    /// Extension at which the rebound stop engages [m].
    pub rebound: f64,
    /// Compression (positive) at which the bump stop engages [m].
    pub compression: f64,
    /// Stiffness beyond the limits [N/m].
    pub stiffness: f64,
}

impl Default for CvsaMap {
    fn default() -> Self {
        Self::REFERENCE
    }
}

impl CvsaMap {
    /// The reference map: knee forces 400 / 3000 N, slopes 800 / 3000 N s/m, knee velocity
    /// 0.1 m/s, compression at half the rebound force, valve current 0.3 to 1.6 A.
    pub const REFERENCE: CvsaMap = CvsaMap {
        knee_force_soft: 400.0,
        knee_force_hard: 3000.0,
        slope_soft: 800.0,
        slope_hard: 3000.0,
        knee_velocity: 0.1,
        compression_ratio: 0.5,
        current_min: 0.3,
        current_max: 1.6,
        velocity_regularisation: 0.01,
    };

    /// The map is usable only with a current range: i_min < i_max (every other function
    /// assumes it; [`CvsaMap::saturate`] would panic in `f64::clamp` without it).
    pub fn check(&self) -> Result<(), String> {
        if self.current_min < self.current_max {
            Ok(())
        } else {
            Err(format!(
                "current_min ({} A) must be below current_max ({} A)",
                self.current_min, self.current_max
            ))
        }
    }

    /// The current the valve actually applies.
    pub fn saturate(&self, current: f64) -> f64 {
        current.clamp(self.current_min, self.current_max)
    }

    fn current_span(&self) -> f64 {
        self.current_max - self.current_min
    }

    /// u in [0, 1].
    pub fn normalised_current(&self, current: f64) -> f64 {
        (self.saturate(current) - self.current_min) / self.current_span()
    }

    fn side_scale(&self, velocity: f64) -> f64 {
        if velocity >= 0.0 {
            1.0
        } else {
            self.compression_ratio
        }
    }

    fn knee_shape(&self, velocity: f64) -> f64 {
        (velocity / self.knee_velocity).tanh()
    }

    fn knee_shape_derivative(&self, velocity: f64) -> f64 {
        let t = self.knee_shape(velocity);
        (1.0 - t * t) / self.knee_velocity
    }

    /// dT/dv_k of T = tanh(v / v_k).
    fn knee_shape_knee_velocity_derivative(&self, velocity: f64) -> f64 {
        let t = self.knee_shape(velocity);
        -(1.0 - t * t) * velocity / (self.knee_velocity * self.knee_velocity)
    }

    /// (F_k(u), c_h(u)).
    fn knee_and_slope(&self, u: f64) -> (f64, f64) {
        (
            self.knee_force_soft + (self.knee_force_hard - self.knee_force_soft) * u,
            self.slope_soft + (self.slope_hard - self.slope_soft) * u,
        )
    }

    /// Force at u for velocity v: s(v) [F_k(u) T + c_h(u) v].
    fn force_at(&self, u: f64, velocity: f64) -> f64 {
        let (knee, slope) = self.knee_and_slope(u);
        self.side_scale(velocity) * (knee * self.knee_shape(velocity) + slope * velocity)
    }

    /// g(i, v): the damper force [N].
    pub fn force(&self, current: f64, velocity: f64) -> f64 {
        self.force_at(self.normalised_current(current), velocity)
    }

    /// dg/dv at (i, v).
    pub fn force_velocity_derivative(&self, current: f64, velocity: f64) -> f64 {
        let (knee, slope) = self.knee_and_slope(self.normalised_current(current));
        self.side_scale(velocity) * (knee * self.knee_shape_derivative(velocity) + slope)
    }

    /// dg/di at (i, v); zero where the current saturates.
    pub fn force_current_derivative(&self, current: f64, velocity: f64) -> f64 {
        if current <= self.current_min || current >= self.current_max {
            return 0.0;
        }
        let per_u = (self.knee_force_hard - self.knee_force_soft) * self.knee_shape(velocity)
            + (self.slope_hard - self.slope_soft) * velocity;
        self.side_scale(velocity) * per_u / self.current_span()
    }

    /// Every coefficient zero: a gradient to fill in.
    const ZERO: CvsaMap = CvsaMap {
        knee_force_soft: 0.0,
        knee_force_hard: 0.0,
        slope_soft: 0.0,
        slope_hard: 0.0,
        knee_velocity: 0.0,
        compression_ratio: 0.0,
        current_min: 0.0,
        current_max: 0.0,
        velocity_regularisation: 0.0,
    };

    /// ∂g/∂θ at (i, v) for every coefficient θ. Inside the current range
    /// ∂u/∂i_min = (u - 1)/(i_max - i_min) and ∂u/∂i_max = -u/(i_max - i_min); where the current
    /// saturates u is 0 or 1 whatever the bounds. g does not depend on v_eps.
    pub fn force_coefficient_derivatives(&self, current: f64, velocity: f64) -> CvsaMap {
        let u = self.normalised_current(current);
        let (knee, slope) = self.knee_and_slope(u);
        let s = self.side_scale(velocity);
        let t = self.knee_shape(velocity);
        let d_force_d_u = s
            * ((self.knee_force_hard - self.knee_force_soft) * t
                + (self.slope_hard - self.slope_soft) * velocity);
        let (du_d_min, du_d_max) = if current <= self.current_min || current >= self.current_max {
            (0.0, 0.0)
        } else {
            ((u - 1.0) / self.current_span(), -u / self.current_span())
        };
        CvsaMap {
            knee_force_soft: s * (1.0 - u) * t,
            knee_force_hard: s * u * t,
            slope_soft: s * (1.0 - u) * velocity,
            slope_hard: s * u * velocity,
            knee_velocity: s * knee * self.knee_shape_knee_velocity_derivative(velocity),
            compression_ratio: if velocity >= 0.0 {
                0.0
            } else {
                knee * t + slope * velocity
            },
            current_min: d_force_d_u * du_d_min,
            current_max: d_force_d_u * du_d_max,
            velocity_regularisation: 0.0,
        }
    }

    /// ∂sat(i)/∂θ: the saturated current moves with the bound it sits on (the convention of
    /// d sat/di = 1 on [i_min, i_max)).
    pub fn saturate_coefficient_derivatives(&self, current: f64) -> CvsaMap {
        if current < self.current_min {
            CvsaMap {
                current_min: 1.0,
                ..Self::ZERO
            }
        } else if current >= self.current_max {
            CvsaMap {
                current_max: 1.0,
                ..Self::ZERO
            }
        } else {
            Self::ZERO
        }
    }

    /// v_reg = sign(v) max(|v|, v_eps), with sign(0) = +1.
    pub fn regularised_velocity(&self, velocity: f64) -> f64 {
        let magnitude = velocity.abs().max(self.velocity_regularisation);
        if velocity >= 0.0 {
            magnitude
        } else {
            -magnitude
        }
    }

    /// The unclipped u that realises `force` at the regularised velocity, or `None` when the
    /// request is not dissipative (F v <= 0: a damper cannot push in the direction of motion,
    /// nor produce a force at rest). The test is on v itself, not on v_reg: at v = 0 the
    /// specification asks for i_min.
    fn inverse_u(&self, force: f64, velocity: f64) -> Option<(f64, f64)> {
        if force * velocity <= 0.0 {
            return None;
        }
        let v = self.regularised_velocity(velocity);
        let t = self.knee_shape(v);
        let numerator = force / self.side_scale(v) - self.knee_force_soft * t - self.slope_soft * v;
        let denominator = (self.knee_force_hard - self.knee_force_soft) * t
            + (self.slope_hard - self.slope_soft) * v;
        Some((numerator / denominator, v))
    }

    /// g⁻¹(F, v): the valve current that realises `force` at `velocity`; the nearest
    /// achievable current where the force is out of reach, i_min where it is not dissipative
    /// (F v <= 0, so also at v = 0: the clipped inverse of the semi-active car paper's
    /// controller) or where the current changes nothing (equal soft and hard coefficients).
    pub fn current_for_force(&self, force: f64, velocity: f64) -> f64 {
        match self.inverse_u(force, velocity) {
            Some((u, _)) if !u.is_nan() => {
                self.current_min + self.current_span() * u.clamp(0.0, 1.0)
            }
            _ => self.current_min,
        }
    }

    /// (d/dF, d/dv) of [`CvsaMap::current_for_force`]; zero where it saturates or is constant.
    pub fn current_for_force_derivatives(&self, force: f64, velocity: f64) -> (f64, f64) {
        let Some((u, v)) = self.inverse_u(force, velocity) else {
            return (0.0, 0.0);
        };
        if !(0.0..1.0).contains(&u) || u == 0.0 {
            return (0.0, 0.0);
        }
        let s = self.side_scale(v);
        let t = self.knee_shape(v);
        let dt = self.knee_shape_derivative(v);
        let dk = self.knee_force_hard - self.knee_force_soft;
        let dc = self.slope_hard - self.slope_soft;
        let numerator = force / s - self.knee_force_soft * t - self.slope_soft * v;
        let denominator = dk * t + dc * v;
        let du_dforce = 1.0 / (s * denominator);
        let du_dv_reg = ((-self.knee_force_soft * dt - self.slope_soft) * denominator
            - numerator * (dk * dt + dc))
            / (denominator * denominator);
        // Inside the regularisation band v_reg is constant.
        let dv_reg_dv = if velocity.abs() > self.velocity_regularisation {
            1.0
        } else {
            0.0
        };
        (
            self.current_span() * du_dforce,
            self.current_span() * du_dv_reg * dv_reg_dv,
        )
    }

    /// ∂g⁻¹/∂θ at (F, v) for every coefficient θ. Where the request is not dissipative or
    /// needs u <= 0, g⁻¹ = i_min; where it needs u >= 1, g⁻¹ = i_max. Between,
    /// g⁻¹ = i_min + (i_max - i_min) u with u = N/D, N = F/s - F_k0 T - c_h0 v_reg,
    /// D = (F_k1 - F_k0) T + (c_h1 - c_h0) v_reg, so ∂u/∂θ = (∂N/∂θ - u ∂D/∂θ)/D; v_reg
    /// moves with v_eps (by sign(v)) inside the regularisation band only.
    pub fn current_for_force_coefficient_derivatives(&self, force: f64, velocity: f64) -> CvsaMap {
        let at_bound = |min: f64, max: f64| CvsaMap {
            current_min: min,
            current_max: max,
            ..Self::ZERO
        };
        let Some((u, v)) = self.inverse_u(force, velocity) else {
            return at_bound(1.0, 0.0);
        };
        if u <= 0.0 {
            return at_bound(1.0, 0.0);
        }
        if u >= 1.0 {
            return at_bound(0.0, 1.0);
        }
        let s = self.side_scale(v);
        let t = self.knee_shape(v);
        let dt_dv = self.knee_shape_derivative(v);
        let dk = self.knee_force_hard - self.knee_force_soft;
        let dc = self.slope_hard - self.slope_soft;
        let denominator = dk * t + dc * v;
        let span = self.current_span();
        // span ∂u/∂θ from ∂N/∂θ and ∂D/∂θ.
        let d_current = |d_numerator: f64, d_denominator: f64| {
            span * (d_numerator - u * d_denominator) / denominator
        };
        let dt_d_knee_velocity = self.knee_shape_knee_velocity_derivative(v);
        let dv_reg_d_eps = if velocity.abs() < self.velocity_regularisation {
            v.signum()
        } else {
            0.0
        };
        CvsaMap {
            knee_force_soft: d_current(-t, -t),
            knee_force_hard: d_current(0.0, t),
            slope_soft: d_current(-v, -v),
            slope_hard: d_current(0.0, v),
            knee_velocity: d_current(
                -self.knee_force_soft * dt_d_knee_velocity,
                dk * dt_d_knee_velocity,
            ),
            compression_ratio: if v >= 0.0 {
                0.0
            } else {
                d_current(-force / (s * s), 0.0)
            },
            current_min: 1.0 - u,
            current_max: u,
            velocity_regularisation: dv_reg_d_eps
                * d_current(
                    -self.knee_force_soft * dt_dv - self.slope_soft,
                    dk * dt_dv + dc,
                ),
        }
    }
}

impl EndStops {
    /// Force of the stops at extension x: tension beyond the rebound limit, compression beyond the bump limit.
    pub fn force(&self, extension: f64) -> f64 {
        if extension > self.rebound {
            self.stiffness * (extension - self.rebound)
        } else if extension < -self.compression {
            self.stiffness * (extension + self.compression)
        } else {
            0.0
        }
    }

    /// ∂F/∂(rebound, compression, stiffness) at `extension`, each in its field.
    pub fn force_coefficient_derivatives(&self, extension: f64) -> EndStops {
        if extension > self.rebound {
            EndStops {
                rebound: -self.stiffness,
                compression: 0.0,
                stiffness: extension - self.rebound,
            }
        } else if extension < -self.compression {
            EndStops {
                rebound: 0.0,
                compression: self.stiffness,
                stiffness: extension + self.compression,
            }
        } else {
            EndStops {
                rebound: 0.0,
                compression: 0.0,
                stiffness: 0.0,
            }
        }
    }

    pub fn force_derivative(&self, extension: f64) -> f64 {
        if extension > self.rebound || extension < -self.compression {
            self.stiffness
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAP: CvsaMap = CvsaMap::REFERENCE;

    /// The map's characteristic points (current, velocity, force, rounding), computed by hand
    /// from the formula and rounded to the digits given.
    const TABLE: [(f64, f64, f64, f64); 12] = [
        (0.30, 0.05, 225.0, 0.5),
        (0.30, 0.26, 604.0, 0.5),
        (0.30, 1.0, 1200.0, 5.0),
        (0.30, -1.0, -600.0, 5.0),
        (0.95, 0.05, 881.0, 0.5),
        (0.95, 0.26, 2180.0, 5.0),
        (0.95, 1.0, 3600.0, 5.0),
        (0.95, -1.0, -1800.0, 5.0),
        (1.60, 0.05, 1540.0, 5.0),
        (1.60, 0.26, 3750.0, 5.0),
        (1.60, 1.0, 6000.0, 5.0),
        (1.60, -1.0, -3000.0, 5.0),
    ];

    #[test]
    fn reproduces_the_reference_table() {
        for (i, v, expected, rounding) in TABLE {
            let f = MAP.force(i, v);
            assert!(
                (f - expected).abs() <= rounding,
                "F({i}, {v}) = {f}, table {expected}"
            );
        }
    }

    #[test]
    fn slope_at_zero_velocity_matches_the_table() {
        for (i, slope) in [(0.3, 4800.0), (0.95, 18900.0), (1.6, 33000.0)] {
            let d = MAP.force_velocity_derivative(i, 0.0);
            assert!((d - slope).abs() < 50.0, "slope at {i} A = {d}");
        }
    }

    #[test]
    fn force_grows_with_current_and_saturates_outside_the_range() {
        for v in [-1.5, -0.3, -0.01, 0.01, 0.2, 1.5] {
            let mut previous = MAP.force(0.3, v).abs();
            for k in 1..=26 {
                let f = MAP.force(0.3 + 0.05 * k as f64, v).abs();
                assert!(f > previous, "not monotone at v = {v}");
                previous = f;
            }
            assert_eq!(MAP.force(0.0, v), MAP.force(0.3, v));
            assert_eq!(MAP.force(2.0, v), MAP.force(1.6, v));
        }
    }

    #[test]
    fn inverse_is_the_identity_wherever_the_force_is_feasible() {
        for k in 0..=60 {
            let v = -1.5 + 0.05 * k as f64;
            if v.abs() < MAP.velocity_regularisation {
                continue;
            }
            for j in 0..=26 {
                let i = 0.3 + 0.05 * j as f64;
                let back = MAP.current_for_force(MAP.force(i, v), v);
                assert!(
                    (back - i).abs() < 1e-12,
                    "i = {i}, v = {v}: inverse gives {back}"
                );
            }
        }
    }

    #[test]
    fn infeasible_requests_saturate() {
        // Not dissipative: the softest setting.
        assert_eq!(MAP.current_for_force(-500.0, 0.3), 0.3);
        // More than the hardest setting can give: the hardest setting.
        assert_eq!(MAP.current_for_force(1e6, 0.3), 1.6);
        // Less than the softest setting gives: the softest setting.
        assert_eq!(MAP.current_for_force(1.0, 0.3), 0.3);
        // At rest nothing is dissipated: the softest setting, whatever the request.
        for v in [0.0, -0.0] {
            assert_eq!(MAP.current_for_force(100.0, v), 0.3);
            assert_eq!(MAP.current_for_force(-100.0, v), 0.3);
        }
        // Inside the regularisation band the regularised velocity (v_eps) decides.
        assert!(MAP.current_for_force(100.0, 0.004) > 0.3);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-6;
        for (i, v) in [(0.5, 0.3), (1.2, -0.4), (0.9, 0.05), (1.5, -1.2)] {
            let fd_v = (MAP.force(i, v + h) - MAP.force(i, v - h)) / (2.0 * h);
            let fd_i = (MAP.force(i + h, v) - MAP.force(i - h, v)) / (2.0 * h);
            assert!(
                (MAP.force_velocity_derivative(i, v) - fd_v).abs() < 1e-4 * fd_v.abs().max(1.0)
            );
            assert!((MAP.force_current_derivative(i, v) - fd_i).abs() < 1e-4 * fd_i.abs().max(1.0));
            let f = MAP.force(i, v);
            let (d_f, d_v) = MAP.current_for_force_derivatives(f, v);
            let fd_f =
                (MAP.current_for_force(f + h, v) - MAP.current_for_force(f - h, v)) / (2.0 * h);
            let fd_vi =
                (MAP.current_for_force(f, v + h) - MAP.current_for_force(f, v - h)) / (2.0 * h);
            assert!(
                (d_f - fd_f).abs() < 1e-6 * fd_f.abs().max(1e-3),
                "dI/dF at ({i}, {v})"
            );
            assert!(
                (d_v - fd_vi).abs() < 1e-4 * fd_vi.abs().max(1e-3),
                "dI/dv at ({i}, {v})"
            );
        }
    }

    #[test]
    fn end_stops_engage_beyond_the_stroke() {
        let stops = EndStops {
            rebound: 0.1,
            compression: 0.08,
            stiffness: 1e5,
        };
        assert_eq!(stops.force(0.05), 0.0);
        assert!((stops.force(0.11) - 1000.0).abs() < 1e-9);
        assert!((stops.force(-0.09) + 1000.0).abs() < 1e-9);
    }

    #[test]
    fn check_requires_a_current_range() {
        assert_eq!(MAP.check(), Ok(()));
        for (min, max) in [(1.0, 1.0), (1.6, 0.3)] {
            let map = CvsaMap {
                current_min: min,
                current_max: max,
                ..MAP
            };
            assert!(map.check().is_err(), "[{min}, {max}] accepted");
        }
    }

    #[test]
    fn current_derivative_is_zero_where_the_current_saturates() {
        for v in [-0.4, 0.3] {
            // g is constant below i_min and above i_max: a central difference there is exactly 0.
            for i in [0.1, 2.0] {
                let h = 1e-3;
                assert_eq!(MAP.force(i + h, v) - MAP.force(i - h, v), 0.0);
                assert_eq!(MAP.force_current_derivative(i, v), 0.0, "i = {i}, v = {v}");
            }
        }
    }

    /// The coefficient θ number `k` of `map` (the order of the struct's fields).
    fn coefficient(map: &mut CvsaMap, k: usize) -> &mut f64 {
        match k {
            0 => &mut map.knee_force_soft,
            1 => &mut map.knee_force_hard,
            2 => &mut map.slope_soft,
            3 => &mut map.slope_hard,
            4 => &mut map.knee_velocity,
            5 => &mut map.compression_ratio,
            6 => &mut map.current_min,
            7 => &mut map.current_max,
            _ => &mut map.velocity_regularisation,
        }
    }

    /// Central differences of `f` with respect to every coefficient against `analytic`.
    fn check_coefficient_derivatives(what: &str, f: impl Fn(&CvsaMap) -> f64, analytic: CvsaMap) {
        for k in 0..9 {
            let mut analytic = analytic;
            let an = *coefficient(&mut analytic, k);
            let (mut plus, mut minus) = (MAP, MAP);
            let h = 1e-6 * coefficient(&mut plus, k).abs();
            *coefficient(&mut plus, k) += h;
            *coefficient(&mut minus, k) -= h;
            let fd = (f(&plus) - f(&minus)) / (2.0 * h);
            assert!(
                (fd - an).abs() <= 1e-5 * fd.abs().max(an.abs()) + 1e-9,
                "{what}: coefficient {k}: finite difference {fd}, analytic {an}"
            );
        }
    }

    #[test]
    fn force_coefficient_derivatives_match_finite_differences() {
        // Inside the current range and saturated on either side, in rebound and compression.
        for (i, v) in [
            (0.5, 0.3),
            (1.2, -0.4),
            (0.9, 0.05),
            (0.1, 0.2),
            (2.0, -0.7),
        ] {
            check_coefficient_derivatives(
                &format!("g({i}, {v})"),
                |m| m.force(i, v),
                MAP.force_coefficient_derivatives(i, v),
            );
        }
    }

    #[test]
    fn saturate_coefficient_derivatives_match_finite_differences() {
        for i in [0.1, 0.9, 2.0] {
            check_coefficient_derivatives(
                &format!("sat({i})"),
                |m| m.saturate(i),
                MAP.saturate_coefficient_derivatives(i),
            );
        }
    }

    #[test]
    fn inverse_coefficient_derivatives_match_finite_differences() {
        let feasible = [(0.5, 0.3), (1.2, -0.4), (0.9, 0.05), (1.5, -1.2)];
        for (f, v) in feasible
            .map(|(i, v)| (MAP.force(i, v), v))
            .into_iter()
            // Inside the regularisation band (v_reg = ±v_eps), where v_eps matters.
            .chain([(100.0, 0.004), (-50.0, -0.006)])
            // Not dissipative, below the softest and beyond the hardest setting.
            .chain([(-500.0, 0.3), (1.0, 0.3), (1e6, 0.3), (-1e6, -0.3)])
        {
            check_coefficient_derivatives(
                &format!("g^-1({f}, {v})"),
                |m| m.current_for_force(f, v),
                MAP.current_for_force_coefficient_derivatives(f, v),
            );
        }
    }

    #[test]
    fn end_stop_derivatives_match_finite_differences() {
        let stops = EndStops {
            rebound: 0.1,
            compression: 0.08,
            stiffness: 1e5,
        };
        let h = 1e-7;
        for x in [-0.09, 0.05, 0.11] {
            let fd_x = (stops.force(x + h) - stops.force(x - h)) / (2.0 * h);
            assert!(
                (stops.force_derivative(x) - fd_x).abs() < 1e-3,
                "dF/dx at {x}"
            );
            let d = stops.force_coefficient_derivatives(x);
            let vary = |dr: f64, dc: f64, dk: f64| {
                EndStops {
                    rebound: stops.rebound + dr,
                    compression: stops.compression + dc,
                    stiffness: stops.stiffness + dk,
                }
                .force(x)
            };
            let fd_r = (vary(h, 0.0, 0.0) - vary(-h, 0.0, 0.0)) / (2.0 * h);
            let fd_c = (vary(0.0, h, 0.0) - vary(0.0, -h, 0.0)) / (2.0 * h);
            let fd_k = (vary(0.0, 0.0, 1.0) - vary(0.0, 0.0, -1.0)) / 2.0;
            assert!((d.rebound - fd_r).abs() < 1e-3, "dF/drebound at {x}");
            assert!(
                (d.compression - fd_c).abs() < 1e-3,
                "dF/dcompression at {x}"
            );
            assert!((d.stiffness - fd_k).abs() < 1e-9, "dF/dstiffness at {x}");
        }
    }

    #[test]
    fn inverse_is_the_softest_current_where_the_current_changes_nothing() {
        // Equal soft and hard coefficients: u = 0/0 has no value, g^-1 = i_min.
        let flat = CvsaMap {
            knee_force_hard: MAP.knee_force_soft,
            slope_hard: MAP.slope_soft,
            ..MAP
        };
        assert_eq!(flat.current_for_force(100.0, 0.3), flat.current_min);
        // Without knee forces the request 800 N s/m * 0.25 m/s = 200 N is met by every
        // current exactly: u = 0/0.
        let linear = CvsaMap {
            knee_force_soft: 0.0,
            knee_force_hard: 0.0,
            slope_hard: MAP.slope_soft,
            ..MAP
        };
        assert_eq!(linear.current_for_force(200.0, 0.25), linear.current_min);
    }

    #[test]
    fn the_saturated_current_moves_with_its_bound_only_outside_the_range() {
        // The convention d sat/di = 1 on [i_min, i_max): at i_min the current is not saturated
        // (no bound moves it), at i_max it is.
        assert_eq!(
            MAP.saturate_coefficient_derivatives(MAP.current_min),
            CvsaMap::ZERO
        );
        let at_max = MAP.saturate_coefficient_derivatives(MAP.current_max);
        assert_eq!((at_max.current_min, at_max.current_max), (0.0, 1.0));
    }

    #[test]
    fn inverse_derivatives_vanish_where_the_inverse_is_constant() {
        let h = 1e-6;
        // Saturated below and above, and inside the regularisation band (d/dv only).
        for (f, v) in [(1.0, 0.3), (1e6, 0.3), (100.0, 0.004)] {
            let (d_f, d_v) = MAP.current_for_force_derivatives(f, v);
            let fd_v =
                (MAP.current_for_force(f, v + h) - MAP.current_for_force(f, v - h)) / (2.0 * h);
            assert_eq!(fd_v, 0.0);
            assert_eq!(d_v, 0.0, "dI/dv at ({f}, {v})");
            if v > MAP.velocity_regularisation {
                assert_eq!(d_f, 0.0, "dI/dF at ({f}, {v})");
            }
        }
    }
}
