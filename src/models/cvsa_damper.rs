//! `CvsaDamper`: the CVSA damper of "Optimization of mechatronic systems: application to a
//! modern car equipped with a semi-active suspension" with its inverse, as an FMU: the
//! quasi-static map (`damper_model` 1) or the two-chamber hydraulic damper (2), whose chamber
//! states are integrated by the engine's L-stable implicit stages inside each fmi2DoStep.
//! Variables: `modelDescription/CvsaDamper.xml`.

use crate::fmi::logger::Logger;
use crate::fmi::model::{InstantiationContext, StateError, StateReader, StateWriter};
use crate::fmi::{Model, ModelError, ModelInfo, StepFailure};
use crate::mbs::integrator::{ARK3, StiffOde, esdirk_step};
use crate::physics::cvsa_damper::{CvsaMap, EndStops};
use crate::physics::hydraulic_damper::{Operating, TwoChamber};
use crate::vehicle::damper::DamperModel;

/// The value-reference enums and variable table generated from the model description.
pub mod vars {
    include!(concat!(env!("OUT_DIR"), "/CvsaDamper.rs"));
}
use vars::{Integer, Real};

/// Longest internal step of the hydraulic model's chamber states [s].
const MAX_STEP: f64 = 1e-3;

/// Inputs, parameters and outputs of one damper.
#[derive(Clone, Debug, PartialEq)]
pub struct CvsaDamper {
    map: CvsaMap,
    stops: EndStops,
    extension: f64,
    velocity: f64,
    current: f64,
    force_request: f64,
    force: f64,
    current_for_request: f64,
    power_dissipated: f64,
    current_applied: f64,
    model: DamperModel,
    /// Chamber pressures and gas volume of the hydraulic model.
    chambers: [f64; 3],
    /// The chambers follow the motion (after initialisation); before, they sit at their
    /// steady state of the current extension.
    running: bool,
}

/// The hydraulic damper under the motion the inputs prescribe over a step: extension
/// x + v (t − t_k), velocity v, current held.
struct Stroke<'a> {
    damper: &'a TwoChamber,
    map: &'a CvsaMap,
    start: f64,
    extension: f64,
    velocity: f64,
    current: f64,
}

impl Stroke<'_> {
    fn at(&self, t: f64) -> Operating {
        Operating {
            extension: self.extension + self.velocity * (t - self.start),
            velocity: self.velocity,
            current: self.current,
        }
    }
}

impl StiffOde for Stroke<'_> {
    fn dim(&self) -> usize {
        3
    }
    fn rates(&self, t: f64, y: &[f64], out: &mut [f64]) {
        self.damper.rates(self.map, self.at(t), y, out, None);
    }
    fn jacobian(&self, t: f64, y: &[f64], out: &mut [f64]) {
        let mut r = [0.0; 3];
        self.damper
            .rates(self.map, self.at(t), y, &mut r, Some(out));
    }
    fn tolerance(&self, k: usize) -> f64 {
        if k == 2 { 1e-15 } else { 1e-3 }
    }
}

impl CvsaDamper {
    /// Number of f64 values in the serialized state (every field).
    const STATE_LEN: usize = 25;

    /// The reference two-chamber damper (its valves calibrated to the current map).
    const HYDRAULIC: TwoChamber = TwoChamber::REFERENCE;

    /// Chamber pressure `k` of the hydraulic model, 0 for the map.
    fn pressure(&self, k: usize) -> f64 {
        if self.model == DamperModel::Hydraulic {
            self.chambers[k]
        } else {
            0.0
        }
    }

    /// The static gas force on the rod of the hydraulic model, 0 for the map.
    fn gas_force(&self) -> f64 {
        if self.model == DamperModel::Hydraulic {
            Self::HYDRAULIC.gas_force(&self.chambers)
        } else {
            0.0
        }
    }

    fn fields(&self) -> [f64; Self::STATE_LEN] {
        let m = &self.map;
        [
            m.knee_force_soft,
            m.knee_force_hard,
            m.slope_soft,
            m.slope_hard,
            m.knee_velocity,
            m.compression_ratio,
            m.current_min,
            m.current_max,
            m.velocity_regularisation,
            self.stops.rebound,
            self.stops.compression,
            self.stops.stiffness,
            self.extension,
            self.velocity,
            self.current,
            self.force_request,
            self.force,
            self.current_for_request,
            self.power_dissipated,
            self.current_applied,
            f64::from(self.model.index()),
            self.chambers[0],
            self.chambers[1],
            self.chambers[2],
            f64::from(u8::from(self.running)),
        ]
    }
}

impl Model for CvsaDamper {
    type Real = vars::Real;
    type Integer = vars::Integer;
    type Boolean = vars::Boolean;
    type String = vars::String;
    type State = CvsaDamper;

    fn info() -> &'static ModelInfo {
        &vars::INFO
    }

    fn instantiate(_context: &InstantiationContext) -> Result<Self, ModelError> {
        // Start values come from the model description; these are overwritten at once.
        Ok(Self {
            map: CvsaMap::REFERENCE,
            stops: EndStops {
                rebound: 0.1,
                compression: 0.1,
                stiffness: 5e5,
            },
            extension: 0.0,
            velocity: 0.0,
            current: 0.3,
            force_request: 0.0,
            force: 0.0,
            current_for_request: 0.3,
            power_dissipated: 0.0,
            current_applied: 0.3,
            model: DamperModel::Map,
            chambers: Self::HYDRAULIC.steady_state(0.0),
            running: false,
        })
    }

    fn get_real(&self, vr: Real) -> f64 {
        match vr {
            Real::RattleExtension => self.extension,
            Real::RattleVelocity => self.velocity,
            Real::Current => self.current,
            Real::ForceRequest => self.force_request,
            Real::Force => self.force,
            Real::CurrentForRequest => self.current_for_request,
            Real::PowerDissipated => self.power_dissipated,
            Real::CurrentApplied => self.current_applied,
            Real::PRebound => self.pressure(0),
            Real::PCompression => self.pressure(1),
            Real::KneeForceSoft => self.map.knee_force_soft,
            Real::KneeForceHard => self.map.knee_force_hard,
            Real::SlopeSoft => self.map.slope_soft,
            Real::SlopeHard => self.map.slope_hard,
            Real::KneeVelocity => self.map.knee_velocity,
            Real::CompressionRatio => self.map.compression_ratio,
            Real::CurrentMin => self.map.current_min,
            Real::CurrentMax => self.map.current_max,
            Real::VelocityRegularisation => self.map.velocity_regularisation,
            Real::StrokeRebound => self.stops.rebound,
            Real::StrokeCompression => self.stops.compression,
            Real::EndStopStiffness => self.stops.stiffness,
        }
    }

    fn set_real(&mut self, vr: Real, value: f64) {
        match vr {
            Real::RattleExtension => self.extension = value,
            Real::RattleVelocity => self.velocity = value,
            Real::Current => self.current = value,
            Real::ForceRequest => self.force_request = value,
            // Outputs are calculated; the FMI layer never lets a host set them.
            Real::Force
            | Real::CurrentForRequest
            | Real::PowerDissipated
            | Real::CurrentApplied
            | Real::PRebound
            | Real::PCompression => {}
            Real::KneeForceSoft => self.map.knee_force_soft = value,
            Real::KneeForceHard => self.map.knee_force_hard = value,
            Real::SlopeSoft => self.map.slope_soft = value,
            Real::SlopeHard => self.map.slope_hard = value,
            Real::KneeVelocity => self.map.knee_velocity = value,
            Real::CompressionRatio => self.map.compression_ratio = value,
            Real::CurrentMin => self.map.current_min = value,
            Real::CurrentMax => self.map.current_max = value,
            Real::VelocityRegularisation => self.map.velocity_regularisation = value,
            Real::StrokeRebound => self.stops.rebound = value,
            Real::StrokeCompression => self.stops.compression = value,
            Real::EndStopStiffness => self.stops.stiffness = value,
        }
    }

    fn get_integer(&self, vr: Integer) -> i32 {
        match vr {
            Integer::DamperModel => self.model.index(),
        }
    }
    fn set_integer(&mut self, vr: Integer, value: i32) {
        match vr {
            Integer::DamperModel => {
                // The layer checked the declared range 1..2.
                if let Some(model) = DamperModel::from_index(value) {
                    self.model = model;
                }
            }
        }
    }
    fn get_boolean(&self, vr: vars::Boolean) -> bool {
        match vr {}
    }
    fn set_boolean(&mut self, vr: vars::Boolean, _value: bool) {
        match vr {}
    }
    fn get_string(&self, vr: vars::String) -> &str {
        match vr {}
    }
    fn set_string(&mut self, vr: vars::String, _value: &str) {
        match vr {}
    }

    fn calculate(&mut self) {
        if self.map.check().is_err() {
            // No valve range: no outputs (the getters report why).
            self.force = f64::NAN;
            self.power_dissipated = f64::NAN;
            self.current_applied = f64::NAN;
            self.current_for_request = f64::NAN;
            return;
        }
        let valve_force = match self.model {
            DamperModel::Hydraulic => {
                if !self.running {
                    self.chambers = Self::HYDRAULIC.steady_state(self.extension);
                }
                Self::HYDRAULIC.force(self.velocity, &self.chambers)
                    - Self::HYDRAULIC.gas_force(&self.chambers)
            }
            DamperModel::Linear | DamperModel::Map => self.map.force(self.current, self.velocity),
        };
        let gas = self.gas_force();
        self.force = valve_force + gas + self.stops.force(self.extension);
        self.power_dissipated = valve_force * self.velocity;
        self.current_applied = self.map.saturate(self.current);
        self.current_for_request = self
            .map
            .current_for_force(self.force_request, self.velocity);
    }

    fn initialize(&mut self, _start_time: f64, _logger: &Logger) -> Result<(), ModelError> {
        self.map
            .check()
            .map_err(|reason| ModelError::Infeasible { reason })?;
        self.running = false;
        self.calculate();
        self.running = true;
        Ok(())
    }

    fn outputs_unavailable(&self) -> Option<String> {
        self.map.check().err()
    }

    /// The map is quasi-static: the outputs follow the inputs held over the step. The hydraulic
    /// chambers follow the prescribed stroke x + v (t − t_k) with the current held.
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure> {
        if self.model == DamperModel::Hydraulic {
            let stroke = Stroke {
                damper: &Self::HYDRAULIC,
                map: &self.map,
                start: time,
                extension: self.extension,
                velocity: self.velocity,
                current: self.map.saturate(self.current),
            };
            let n = (step / MAX_STEP).ceil().max(1.0);
            let h = step / n;
            for k in 0..n as usize {
                esdirk_step(
                    &stroke,
                    &ARK3,
                    time + k as f64 * h,
                    h,
                    &mut self.chambers,
                    30,
                )
                .map_err(|e| StepFailure::Error {
                    reason: format!(
                        "the chamber pressures did not converge (residual {:e})",
                        e.residual
                    ),
                })?;
            }
        }
        self.calculate();
        if self.current != self.current_applied {
            logger.log_with(crate::fmi::Status::Ok, "logModel", || {
                format!(
                    "current {} A saturated to {} A",
                    self.current, self.current_applied
                )
            });
        }
        Ok(())
    }

    fn save_state(&self) -> Self {
        self.clone()
    }

    fn save_state_into(&self, state: &mut Self) {
        state.clone_from(self);
    }

    fn restore_state(&mut self, state: &Self) -> Result<(), String> {
        self.clone_from(state);
        Ok(())
    }

    fn write_state(state: &Self, out: &mut StateWriter) {
        out.f64s(&state.fields());
    }

    fn read_state(input: &mut StateReader) -> Result<Self, StateError> {
        let mut f = [0.0; Self::STATE_LEN];
        input.f64s_into(&mut f)?;
        if f.iter().any(|x| !x.is_finite()) {
            return Err(StateError(
                "non-finite value in the damper state".to_string(),
            ));
        }
        let [
            a,
            b,
            c,
            d,
            e,
            g,
            h,
            i,
            j,
            k,
            l,
            m,
            n,
            o,
            p,
            q,
            r,
            s,
            t,
            u,
            model,
            p_r,
            p_c,
            v_g,
            running,
        ] = f;
        let chambers = [p_r, p_c, v_g];
        if p_r < 0.0 || p_c < 0.0 || v_g <= 0.0 {
            return Err(StateError(format!(
                "chamber state {chambers:?} is not physical (pressures >= 0, gas volume > 0)"
            )));
        }
        if h >= i {
            return Err(StateError(format!(
                "current_min {h} A is not below current_max {i} A"
            )));
        }
        let mut damper = Self::instantiate(&InstantiationContext { resource_dir: None })
            .map_err(|e| StateError(e.to_string()))?;
        damper.map = CvsaMap {
            knee_force_soft: a,
            knee_force_hard: b,
            slope_soft: c,
            slope_hard: d,
            knee_velocity: e,
            compression_ratio: g,
            current_min: h,
            current_max: i,
            velocity_regularisation: j,
        };
        damper.stops = EndStops {
            rebound: k,
            compression: l,
            stiffness: m,
        };
        (
            damper.extension,
            damper.velocity,
            damper.current,
            damper.force_request,
        ) = (n, o, p, q);
        (
            damper.force,
            damper.current_for_request,
            damper.power_dissipated,
            damper.current_applied,
        ) = (r, s, t, u);
        damper.model = DamperModel::from_index(model as i32)
            .filter(|m| *m != DamperModel::Linear && model.fract() == 0.0)
            .ok_or_else(|| StateError(format!("damper_model = {model} is not 1 or 2")))?;
        damper.chambers = chambers;
        damper.running = match running {
            0.0 => false,
            1.0 => true,
            other => return Err(StateError(format!("running flag {other} is not 0 or 1"))),
        };
        Ok(damper)
    }

    /// Exact partial derivatives of the outputs with respect to the inputs and the parameters
    /// (every dependency the model structure lists, and the zeros between).
    fn partial_derivative(&self, unknown: Real, known: Real) -> Result<f64, ModelError> {
        let (i, v, x, f_req) = (
            self.current,
            self.velocity,
            self.extension,
            self.force_request,
        );
        let (map, stops) = (&self.map, &self.stops);
        map.check()
            .map_err(|reason| ModelError::Infeasible { reason })?;
        let known = Known::of(known).ok_or(ModelError::Unsupported {
            function: "fmi2GetDirectionalDerivative with respect to an output",
        })?;
        if matches!(unknown, Real::PRebound | Real::PCompression)
            || (self.model == DamperModel::Hydraulic
                && matches!(unknown, Real::Force | Real::PowerDissipated))
        {
            return Ok(self.hydraulic_partial(unknown, known));
        }
        Ok(match unknown {
            Real::Force => match known {
                Known::Extension => stops.force_derivative(x),
                Known::Velocity => map.force_velocity_derivative(i, v),
                Known::Current => map.force_current_derivative(i, v),
                Known::ForceRequest => 0.0,
                Known::Map(of) => of(&map.force_coefficient_derivatives(i, v)),
                Known::Stops(of) => of(&stops.force_coefficient_derivatives(x)),
            },
            Real::PowerDissipated => match known {
                Known::Velocity => map.force(i, v) + v * map.force_velocity_derivative(i, v),
                Known::Current => v * map.force_current_derivative(i, v),
                Known::Map(of) => v * of(&map.force_coefficient_derivatives(i, v)),
                Known::Extension | Known::ForceRequest | Known::Stops(_) => 0.0,
            },
            Real::CurrentForRequest => match known {
                Known::ForceRequest => map.current_for_force_derivatives(f_req, v).0,
                Known::Velocity => map.current_for_force_derivatives(f_req, v).1,
                Known::Map(of) => of(&map.current_for_force_coefficient_derivatives(f_req, v)),
                Known::Extension | Known::Current | Known::Stops(_) => 0.0,
            },
            Real::CurrentApplied => match known {
                Known::Current => {
                    if (map.current_min..map.current_max).contains(&i) {
                        1.0
                    } else {
                        0.0
                    }
                }
                Known::Map(of) => of(&map.saturate_coefficient_derivatives(i)),
                Known::Extension | Known::Velocity | Known::ForceRequest | Known::Stops(_) => 0.0,
            },
            Real::RattleExtension
            | Real::RattleVelocity
            | Real::Current
            | Real::ForceRequest
            | Real::KneeForceSoft
            | Real::KneeForceHard
            | Real::SlopeSoft
            | Real::SlopeHard
            | Real::KneeVelocity
            | Real::CompressionRatio
            | Real::CurrentMin
            | Real::CurrentMax
            | Real::VelocityRegularisation
            | Real::StrokeRebound
            | Real::StrokeCompression
            | Real::EndStopStiffness => return Err(not_an_output()),
            Real::PRebound | Real::PCompression => 0.0,
        })
    }
}

fn not_an_output() -> ModelError {
    ModelError::Unsupported {
        function: "fmi2GetDirectionalDerivative of a variable that is not a listed output",
    }
}

impl CvsaDamper {
    /// The hydraulic model's force and power: its force follows from the chamber states (which no
    /// input changes instantly) plus the seal friction's tanh(v/v_f), the gas and the end stops.
    /// Before the first step (Initialization Mode) the chambers sit at the steady state of the
    /// extension, p = p_g0 (V_g0 / (V_g0 + A_r x))^n: then the pressures and the gas force depend on
    /// the extension through dp/dx = −n p A_r / V_g. The chamber pressures of the map model are 0.
    fn hydraulic_partial(&self, unknown: Real, known: Known) -> f64 {
        if self.model != DamperModel::Hydraulic {
            return 0.0;
        }
        let (v, x) = (self.velocity, self.extension);
        let d = &Self::HYDRAULIC;
        let t = (v / d.friction_velocity).tanh();
        let friction_slope = d.friction * (1.0 - t * t) / d.friction_velocity;
        let valve_force = d.force(v, &self.chambers) - d.gas_force(&self.chambers);
        let dp_dx = if self.running {
            0.0
        } else {
            let (p, v_g) = (self.chambers[0], self.chambers[2]);
            -d.polytropic_exponent * p * d.rod_area() / v_g
        };
        match (unknown, known) {
            (Real::PRebound | Real::PCompression, Known::Extension) => dp_dx,
            (Real::Force, Known::Extension) => {
                self.stops.force_derivative(x) - d.rod_area() * dp_dx
            }
            (Real::Force, Known::Velocity) => friction_slope,
            (Real::Force, Known::Stops(of)) => of(&self.stops.force_coefficient_derivatives(x)),
            (Real::PowerDissipated, Known::Velocity) => valve_force + v * friction_slope,
            _ => 0.0,
        }
    }
}

/// What a known is to the damper's derivatives: an input, or a coefficient of the map or of the
/// end stops (with the field of a gradient that holds its derivative).
#[derive(Clone, Copy)]
enum Known {
    Extension,
    Velocity,
    Current,
    ForceRequest,
    Map(fn(&CvsaMap) -> f64),
    Stops(fn(&EndStops) -> f64),
}

impl Known {
    /// `None` for the outputs, which are never knowns.
    fn of(vr: Real) -> Option<Known> {
        Some(match vr {
            Real::RattleExtension => Known::Extension,
            Real::RattleVelocity => Known::Velocity,
            Real::Current => Known::Current,
            Real::ForceRequest => Known::ForceRequest,
            Real::KneeForceSoft => Known::Map(|g| g.knee_force_soft),
            Real::KneeForceHard => Known::Map(|g| g.knee_force_hard),
            Real::SlopeSoft => Known::Map(|g| g.slope_soft),
            Real::SlopeHard => Known::Map(|g| g.slope_hard),
            Real::KneeVelocity => Known::Map(|g| g.knee_velocity),
            Real::CompressionRatio => Known::Map(|g| g.compression_ratio),
            Real::CurrentMin => Known::Map(|g| g.current_min),
            Real::CurrentMax => Known::Map(|g| g.current_max),
            Real::VelocityRegularisation => Known::Map(|g| g.velocity_regularisation),
            Real::StrokeRebound => Known::Stops(|g| g.rebound),
            Real::StrokeCompression => Known::Stops(|g| g.compression),
            Real::EndStopStiffness => Known::Stops(|g| g.stiffness),
            Real::Force
            | Real::CurrentForRequest
            | Real::PowerDissipated
            | Real::CurrentApplied
            | Real::PRebound
            | Real::PCompression => {
                return None;
            }
        })
    }
}
