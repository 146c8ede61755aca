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
mod tests;
