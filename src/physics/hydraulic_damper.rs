//! The two-chamber (twin-tube) hydraulic CVSA damper: chamber pressures from the oil's bulk
//! modulus, valve and check-valve flows, a gas-charged reservoir and seal friction.
//!
//! x is the extension from the design length, v = ẋ (positive in rebound). Chambers: rebound
//! (annulus above the piston) p_r, V_r = V_r0 − A_a x; compression (below the piston) p_c,
//! V_c = V_c0 + A_p x; reservoir gas p_g = p_g0 (V_g0 / V_g)^n. The states are z = (p_r, p_c, V_g):
//!
//! ```text
//! ṗ_r = β/V_r ( A_a v − Q_pv + Q_pc )
//! ṗ_c = β/V_c ( −A_p v + Q_pv − Q_pc − Q_bv + Q_bc )
//! V̇_g = −(Q_bv − Q_bc)
//! F   = p_r A_a − p_c A_p + p_atm A_r + F_fric tanh(v / v_f)     (tension positive)
//! ```
//!
//! Q_pv (piston valve, r → c, either sign) and Q_bv (base valve, c → reservoir) are the
//! current-controlled valves; Q_pc (piston check valve, c → r) and Q_bc (base intake check valve,
//! reservoir → c) open above a cracking pressure:
//! Q_check(Δp) = C_d A √(2/ρ) Δp / (Δp² + Δp_t²)^{1/4} · (h(Δp) − h(0)) / (1 − h(0)) with
//! h(Δp) = ½(1 + tanh((Δp − p_crack)/δ)) for Δp > 0, and no flow back (Δp ≤ 0).
//!
//! Valve laws (`ValveLaw`):
//! - `Map` (default, the consistency option): the valves are calibrated to the quasi-static map
//!   g(i, v) of [`CvsaMap`]. In rebound the annulus flow A_a v passes the piston valve at
//!   Δp = (g − F_fric) / A_a, so Q_pv(Δp) = sign(Δp) A_a v*(|Δp| A_a), with v* the inverse in
//!   velocity of the rebound valve characteristic g_v(v) = g(i, v) − F_fric tanh(v / v_c); in
//!   compression the rod volume A_r |v| passes the base valve at Δp = (κ_c-scaled g − F_fric) / A_r,
//!   so Q_bv(Δp) = A_r v*_c(Δp A_r). The calibration width v_c keeps g_v monotone where the
//!   friction's own tanh(v / v_f) is steep; beyond a few v_c the friction plus the calibrated valves
//!   give back g exactly. In quasi-static flow the model then reproduces the map, and adds only
//!   compressibility lag, the gas force on the rod and the check valves' small losses.
//! - `Orifice`: sharp-edged orifices with current-dependent areas A_v(u), A_bv(u) (linear in the
//!   normalised current u) plus a fixed bleed parallel to the piston valve.
use super::cvsa_damper::CvsaMap;

/// Atmospheric pressure [Pa].
pub const ATMOSPHERE: f64 = 101_325.0;

/// How the controlled valves' flow depends on their pressure drop.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ValveLaw {
    Map,
    Orifice,
}

/// Where the damper is driven: extension x from the design length [m], its rate v [m/s] and the
/// applied valve current [A].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Operating {
    pub extension: f64,
    pub velocity: f64,
    pub current: f64,
}

/// Parameters of the two-chamber damper (SI units).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TwoChamber {
    pub piston_diameter: f64,
    pub rod_diameter: f64,
    pub oil_density: f64,
    pub bulk_modulus: f64,
    pub discharge_coefficient: f64,
    /// Δp_t of the laminar blend near Δp = 0.
    pub transition_pressure: f64,
    pub valve_law: ValveLaw,
    /// Orifice law: piston valve area at the softest and the hardest current [m²].
    pub valve_area_soft: f64,
    pub valve_area_hard: f64,
    pub bleed_area: f64,
    /// Orifice law: base valve area at the softest and the hardest current [m²].
    pub base_valve_area_soft: f64,
    pub base_valve_area_hard: f64,
    /// Check valves (piston and base intake): area [m²] and cracking pressure [Pa].
    pub check_valve_area: f64,
    pub cracking_pressure: f64,
    /// δ of the smooth opening ½(1 + tanh(z/δ)) [Pa].
    pub opening_width: f64,
    pub gas_pressure: f64,
    pub gas_volume: f64,
    pub polytropic_exponent: f64,
    /// Chamber volumes at the design length [m³].
    pub rebound_volume: f64,
    pub compression_volume: f64,
    pub friction: f64,
    pub friction_velocity: f64,
    /// Map law: the calibration width v_c [m/s].
    pub calibration_velocity: f64,
}

impl Default for TwoChamber {
    fn default() -> Self {
        Self::REFERENCE
    }
}

impl TwoChamber {
    /// The reference damper. Sizes, oil and gas follow the two-chamber data of the project's
    /// vehicle data; the check valves are low-loss refill valves (2e-4 m², 5 kPa) so that in
    /// quasi-static flow they add less than a few newtons to the map.
    pub const REFERENCE: TwoChamber = TwoChamber {
        piston_diameter: 0.032,
        rod_diameter: 0.014,
        oil_density: 870.0,
        bulk_modulus: 1.2e9,
        discharge_coefficient: 0.65,
        transition_pressure: 0.05e6,
        valve_law: ValveLaw::Map,
        valve_area_soft: 1.42e-5,
        valve_area_hard: 6.4e-6,
        bleed_area: 3e-7,
        base_valve_area_soft: 2.0e-5,
        base_valve_area_hard: 8e-6,
        check_valve_area: 2e-4,
        cracking_pressure: 5e3,
        opening_width: 2e3,
        gas_pressure: 0.5e6,
        gas_volume: 80e-6,
        polytropic_exponent: 1.0,
        rebound_volume: 6.5e-5,
        compression_volume: 8.0e-5,
        friction: 30.0,
        friction_velocity: 0.005,
        calibration_velocity: 0.02,
    };

    pub fn piston_area(&self) -> f64 {
        0.25 * std::f64::consts::PI * self.piston_diameter * self.piston_diameter
    }
    pub fn rod_area(&self) -> f64 {
        0.25 * std::f64::consts::PI * self.rod_diameter * self.rod_diameter
    }
    pub fn annulus_area(&self) -> f64 {
        self.piston_area() - self.rod_area()
    }

    /// With the map valve law: whether the valves can give the map's force less the seal
    /// friction at every speed, i.e. whether the valve characteristic g_v(v) = s g(i, v) −
    /// F_fric tanh(v / v_c) rises with v on both sides at both ends of the current range (g is
    /// affine in the normalised current, so is its slope). Where it falls, the valve flow jumps
    /// with the pressure drop and the chambers' implicit stage cannot converge. Both slopes,
    /// the map's and the friction's, fall with v ≥ 0, so on [a, b] g_v' ≥ g'(b) − F'(a): the
    /// check holds on a grid of [0, 20 v_c] (beyond it the friction's slope is 1e-17 of its
    /// value at 0). Err names the side, the current and the speed.
    pub fn check_calibration(&self, map: &CvsaMap) -> Result<(), String> {
        const INTERVALS: usize = 400;
        if self.valve_law != ValveLaw::Map {
            return Ok(());
        }
        let v_c = self.calibration_velocity;
        let friction_slope = |v: f64| {
            let t = (v / v_c).tanh();
            self.friction * (1.0 - t * t) / v_c
        };
        for (side, name) in [(1.0, "rebound"), (map.compression_ratio, "compression")] {
            for current in [map.current_min, map.current_max] {
                for k in 0..INTERVALS {
                    let (a, b) = (
                        20.0 * v_c * k as f64 / INTERVALS as f64,
                        20.0 * v_c * (k + 1) as f64 / INTERVALS as f64,
                    );
                    let map_slope = side * map.force_velocity_derivative(current, b);
                    if map_slope.is_nan() || map_slope <= friction_slope(a) {
                        return Err(format!(
                            "the seal friction ({} N) exceeds what the {name} valve can take up \
                             at {current} A: the map's force less the friction falls with speed \
                             between {a:.4} and {b:.4} m/s, so no valve opening gives the map",
                            self.friction
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Reservoir gas pressure and its derivative with respect to the gas volume.
    pub fn gas(&self, volume: f64) -> (f64, f64) {
        let p = self.gas_pressure * (self.gas_volume / volume).powf(self.polytropic_exponent);
        (p, -self.polytropic_exponent * p / volume)
    }

    /// Steady state at rest at extension x: no flow, all pressures equal to the gas pressure, the
    /// gas volume displaced by the rod (V_g = V_g0 + A_r x).
    pub fn steady_state(&self, extension: f64) -> [f64; 3] {
        let v_g = self.gas_volume + self.rod_area() * extension;
        let (p, _) = self.gas(v_g);
        [p, p, v_g]
    }

    /// Force on the rod (tension positive) at states z.
    pub fn force(&self, velocity: f64, z: &[f64]) -> f64 {
        z[0] * self.annulus_area() - z[1] * self.piston_area()
            + ATMOSPHERE * self.rod_area()
            + self.friction * (velocity / self.friction_velocity).tanh()
    }

    /// The gas part of the force at states z: −(p_g − p_atm) A_r (the static force on the rod).
    pub fn gas_force(&self, z: &[f64]) -> f64 {
        -(self.gas(z[2]).0 - ATMOSPHERE) * self.rod_area()
    }

    /// ż = f(x, v, i, z) into `out`, and with `jacobian` ∂f/∂z (row-major 3 × 3).
    pub fn rates(
        &self,
        map: &CvsaMap,
        at: Operating,
        z: &[f64],
        out: &mut [f64],
        jacobian: Option<&mut [f64]>,
    ) {
        let Operating {
            extension,
            velocity,
            current,
        } = at;
        let (a_p, a_r) = (self.piston_area(), self.rod_area());
        let a_a = a_p - a_r;
        let (p_r, p_c, v_g) = (z[0], z[1], z[2]);
        let (p_g, dpg) = self.gas(v_g);
        let v_r = (self.rebound_volume - a_a * extension).max(1e-3 * self.rebound_volume);
        let v_c = (self.compression_volume + a_p * extension).max(1e-3 * self.compression_volume);
        let (q_pv, dq_pv) = self.piston_valve(map, current, p_r - p_c);
        let (q_pc, dq_pc) = self.check(p_c - p_r);
        let (q_bv, dq_bv) = self.base_valve(map, current, p_c - p_g);
        let (q_bc, dq_bc) = self.check(p_g - p_c);
        let (kr, kc) = (self.bulk_modulus / v_r, self.bulk_modulus / v_c);
        out[0] = kr * (a_a * velocity - q_pv + q_pc);
        out[1] = kc * (-a_p * velocity + q_pv - q_pc - q_bv + q_bc);
        out[2] = -(q_bv - q_bc);
        if let Some(j) = jacobian {
            // Flows as functions of (p_r, p_c, V_g) through their pressure drops.
            // q_pv(p_r − p_c), q_pc(p_c − p_r), q_bv(p_c − p_g(V_g)), q_bc(p_g(V_g) − p_c).
            j[0] = kr * (-dq_pv - dq_pc);
            j[1] = kr * (dq_pv + dq_pc);
            j[2] = 0.0;
            j[3] = kc * (dq_pv + dq_pc);
            j[4] = kc * (-dq_pv - dq_pc - dq_bv - dq_bc);
            j[5] = kc * (dq_bv + dq_bc) * dpg;
            j[6] = 0.0;
            j[7] = -(dq_bv + dq_bc);
            j[8] = (dq_bv + dq_bc) * dpg;
        }
    }

    /// Sharp-edged orifice with laminar blend: C_d A √(2/ρ) Δp / (Δp² + Δp_t²)^{1/4}, and d/dΔp.
    fn orifice(&self, area: f64, dp: f64) -> (f64, f64) {
        let k = self.discharge_coefficient * area * (2.0 / self.oil_density).sqrt();
        let t2 = self.transition_pressure * self.transition_pressure;
        let s = dp * dp + t2;
        let q = k * dp / s.powf(0.25);
        let dq = k * (0.5 * dp * dp + t2) / s.powf(1.25);
        (q, dq)
    }

    /// A check valve opening above the cracking pressure, flow and d/dΔp. It passes no flow
    /// back (Δp ≤ 0), and its opening rises from 0 at Δp = 0 (h̃ = (h − h(0)) / (1 − h(0)) of
    /// h = ½(1 + tanh((Δp − p_crack)/δ)), so that flow and slope are continuous there). The
    /// signed orifice law times h gave a reverse flow that grew as Δp rose towards 0
    /// (−6.8e-8 m³/s at −1.1 kPa, 400 times the base valve's forward flow beside it): a
    /// negative conductance that made a nearly bottomed-out compression chamber's stage
    /// equation fold over (no root near the state; Newton stalled at a residual of 87 Pa).
    fn check(&self, dp: f64) -> (f64, f64) {
        if dp <= 0.0 {
            return (0.0, 0.0);
        }
        let (q, dq) = self.orifice(self.check_valve_area, dp);
        let opening =
            |dp: f64| 0.5 * (1.0 + ((dp - self.cracking_pressure) / self.opening_width).tanh());
        let closed = opening(0.0);
        let t = ((dp - self.cracking_pressure) / self.opening_width).tanh();
        let h = (opening(dp) - closed) / (1.0 - closed);
        let dh = 0.5 * (1.0 - t * t) / self.opening_width / (1.0 - closed);
        (q * h, dq * h + q * dh)
    }

    fn area_at(&self, map: &CvsaMap, current: f64, soft: f64, hard: f64) -> f64 {
        soft + (hard - soft) * map.normalised_current(current)
    }

    /// Piston valve flow r → c at Δp = p_r − p_c, and d/dΔp.
    fn piston_valve(&self, map: &CvsaMap, current: f64, dp: f64) -> (f64, f64) {
        match self.valve_law {
            ValveLaw::Map => {
                let a_a = self.annulus_area();
                let (v, dv) = self.valve_velocity(map, current, dp.abs() * a_a, 1.0);
                (dp.signum() * a_a * v, a_a * a_a * dv)
            }
            ValveLaw::Orifice => {
                let area = self.area_at(map, current, self.valve_area_soft, self.valve_area_hard);
                let (q, dq) = self.orifice(area + self.bleed_area, dp);
                (q, dq)
            }
        }
    }

    /// Base valve flow c → reservoir at Δp = p_c − p_g (closed for Δp ≤ 0), and d/dΔp.
    fn base_valve(&self, map: &CvsaMap, current: f64, dp: f64) -> (f64, f64) {
        if dp <= 0.0 {
            return (0.0, 0.0);
        }
        match self.valve_law {
            ValveLaw::Map => {
                let a_r = self.rod_area();
                let (v, dv) = self.valve_velocity(map, current, dp * a_r, map.compression_ratio);
                (a_r * v, a_r * a_r * dv)
            }
            ValveLaw::Orifice => {
                let area = self.area_at(
                    map,
                    current,
                    self.base_valve_area_soft,
                    self.base_valve_area_hard,
                );
                self.orifice(area, dp)
            }
        }
    }

    /// The valve characteristic g_v(v) = s [F_k tanh(v/v_k) + c_h v] − F_fric tanh(v/v_c) for
    /// v ≥ 0 (s = 1 rebound, κ_c compression) and its slope.
    fn valve_characteristic(&self, map: &CvsaMap, current: f64, v: f64, side: f64) -> (f64, f64) {
        let g = side * map.force(current, v);
        let dg = side * map.force_velocity_derivative(current, v);
        let t = (v / self.calibration_velocity).tanh();
        (
            g - self.friction * t,
            dg - self.friction * (1.0 - t * t) / self.calibration_velocity,
        )
    }

    /// v* ≥ 0 with g_v(v*) = force (≥ 0), and dv*/dforce, by Newton safeguarded with bisection.
    fn valve_velocity(&self, map: &CvsaMap, current: f64, force: f64, side: f64) -> (f64, f64) {
        if force <= 0.0 {
            let (_, slope) = self.valve_characteristic(map, current, 0.0, side);
            return (0.0, 1.0 / slope);
        }
        // g_v(v) ≥ s c_h v − F_fric, so the root lies below (force + F_fric) / (s c_h).
        let slope_min = side * map.slope_soft.min(map.slope_hard);
        let (mut lo, mut hi) = (0.0, (force + self.friction) / slope_min);
        let mut v = 0.5 * hi;
        let mut slope = 1.0;
        for _ in 0..60 {
            let (g, dg) = self.valve_characteristic(map, current, v, side);
            slope = dg;
            let r = g - force;
            if r > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            let mut next = v - r / dg;
            if !(next > lo && next < hi && next.is_finite()) {
                next = 0.5 * (lo + hi);
            }
            if (next - v).abs() <= 1e-13 * (1.0 + v) {
                v = next;
                break;
            }
            v = next;
        }
        (v, 1.0 / slope)
    }
}

#[cfg(test)]
mod tests;
