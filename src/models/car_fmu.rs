//! What the car FMUs (`SemiActiveCar`, `CarPlant`) share: their variables' values, the bindings
//! of their parameters to the mechanism's named parameters ([`BINDINGS`]), the run on the rig
//! ([`crate::vehicle::rig`]) behind them, and their FMU state as a value.
//!
//! The two models differ only in what drives the valves (the controller or the inputs) and the
//! road (always the rig's generator, or optionally the inputs); their `get_real`/`set_real`
//! come from [`car_reals!`], which matches each model's own value-reference enum with the shared
//! arms plus the model's own, so every variable of either description is handled or the model
//! does not compile.

use crate::control::{CornerGeometry, Gains, ModalTransform, Mode, SemiActiveController};
use crate::fmi::logger::Logger;
use crate::fmi::model::{StateError, StateReader, StateWriter};
use crate::fmi::{ModelError, Status, StepFailure};
use crate::mbs::SystemState;
use crate::physics::cvsa_damper::CvsaMap;
use crate::vehicle::car::CarStructure;
use crate::vehicle::damper::DamperModel;
use crate::vehicle::four_poster::{FourPosterRoad, FourPosterSpec, RoadType};
use crate::vehicle::ride_metrics::RideMetrics;
use crate::vehicle::rig::{RigInputs, RigState, RoadSource};
use crate::vehicle::road_hold::RateHistory;
use std::sync::Arc;

/// The car parameters both descriptions declare, and the mechanism paths each one sets.
pub const BINDINGS: [(&str, &[&str]); 37] = [
    ("chassis_mass", &["chassis.mass"]),
    ("chassis_Ixx", &["chassis.inertia.xx"]),
    ("chassis_Iyy", &["chassis.inertia.yy"]),
    ("chassis_Izz", &["chassis.inertia.zz"]),
    (
        "lower_arm_mass_front",
        &["FL.lower_arm.mass", "FR.lower_arm.mass"],
    ),
    (
        "upper_arm_mass_front",
        &["FL.upper_arm.mass", "FR.upper_arm.mass"],
    ),
    (
        "knuckle_mass_front",
        &["FL.knuckle.mass", "FR.knuckle.mass"],
    ),
    (
        "spring_stiffness_front",
        &["FL.spring.stiffness", "FR.spring.stiffness"],
    ),
    (
        "spring_free_length_front",
        &["FL.spring.free_length", "FR.spring.free_length"],
    ),
    (
        "damping_front",
        &["FL.damper.linear_damping", "FR.damper.linear_damping"],
    ),
    (
        "tyre_stiffness_front",
        &["FL.tyre.vertical_stiffness", "FR.tyre.vertical_stiffness"],
    ),
    (
        "tyre_damping_front",
        &["FL.tyre.vertical_damping", "FR.tyre.vertical_damping"],
    ),
    (
        "tyre_free_radius_front",
        &["FL.tyre.free_radius", "FR.tyre.free_radius"],
    ),
    (
        "tyre_horizontal_stiffness_front",
        &[
            "FL.tyre.horizontal_stiffness",
            "FR.tyre.horizontal_stiffness",
        ],
    ),
    (
        "tyre_horizontal_damping_front",
        &["FL.tyre.horizontal_damping", "FR.tyre.horizontal_damping"],
    ),
    ("anti_roll_bar_front", &["front_arb.rate"]),
    (
        "lower_arm_mass_rear",
        &["RL.lower_arm.mass", "RR.lower_arm.mass"],
    ),
    (
        "upper_arm_mass_rear",
        &["RL.upper_arm.mass", "RR.upper_arm.mass"],
    ),
    ("knuckle_mass_rear", &["RL.knuckle.mass", "RR.knuckle.mass"]),
    (
        "spring_stiffness_rear",
        &["RL.spring.stiffness", "RR.spring.stiffness"],
    ),
    (
        "spring_free_length_rear",
        &["RL.spring.free_length", "RR.spring.free_length"],
    ),
    (
        "damping_rear",
        &["RL.damper.linear_damping", "RR.damper.linear_damping"],
    ),
    (
        "tyre_stiffness_rear",
        &["RL.tyre.vertical_stiffness", "RR.tyre.vertical_stiffness"],
    ),
    (
        "tyre_damping_rear",
        &["RL.tyre.vertical_damping", "RR.tyre.vertical_damping"],
    ),
    (
        "tyre_free_radius_rear",
        &["RL.tyre.free_radius", "RR.tyre.free_radius"],
    ),
    (
        "tyre_horizontal_stiffness_rear",
        &[
            "RL.tyre.horizontal_stiffness",
            "RR.tyre.horizontal_stiffness",
        ],
    ),
    (
        "tyre_horizontal_damping_rear",
        &["RL.tyre.horizontal_damping", "RR.tyre.horizontal_damping"],
    ),
    ("anti_roll_bar_rear", &["rear_arb.rate"]),
    (
        "map_knee_force_soft",
        &[
            "FL.damper.map.knee_force_soft",
            "FR.damper.map.knee_force_soft",
            "RL.damper.map.knee_force_soft",
            "RR.damper.map.knee_force_soft",
        ],
    ),
    (
        "map_knee_force_hard",
        &[
            "FL.damper.map.knee_force_hard",
            "FR.damper.map.knee_force_hard",
            "RL.damper.map.knee_force_hard",
            "RR.damper.map.knee_force_hard",
        ],
    ),
    (
        "map_slope_soft",
        &[
            "FL.damper.map.slope_soft",
            "FR.damper.map.slope_soft",
            "RL.damper.map.slope_soft",
            "RR.damper.map.slope_soft",
        ],
    ),
    (
        "map_slope_hard",
        &[
            "FL.damper.map.slope_hard",
            "FR.damper.map.slope_hard",
            "RL.damper.map.slope_hard",
            "RR.damper.map.slope_hard",
        ],
    ),
    (
        "map_knee_velocity",
        &[
            "FL.damper.map.knee_velocity",
            "FR.damper.map.knee_velocity",
            "RL.damper.map.knee_velocity",
            "RR.damper.map.knee_velocity",
        ],
    ),
    (
        "map_compression_ratio",
        &[
            "FL.damper.map.compression_ratio",
            "FR.damper.map.compression_ratio",
            "RL.damper.map.compression_ratio",
            "RR.damper.map.compression_ratio",
        ],
    ),
    (
        "hydraulic_gas_pressure",
        &[
            "FL.damper.hydraulic.gas_pressure",
            "FR.damper.hydraulic.gas_pressure",
            "RL.damper.hydraulic.gas_pressure",
            "RR.damper.hydraulic.gas_pressure",
        ],
    ),
    (
        "hydraulic_bulk_modulus",
        &[
            "FL.damper.hydraulic.bulk_modulus",
            "FR.damper.hydraulic.bulk_modulus",
            "RL.damper.hydraulic.bulk_modulus",
            "RR.damper.hydraulic.bulk_modulus",
        ],
    ),
    (
        "hydraulic_friction",
        &[
            "FL.damper.hydraulic.friction",
            "FR.damper.hydraulic.friction",
            "RL.damper.hydraulic.friction",
            "RR.damper.hydraulic.friction",
        ],
    ),
];

/// The first binding of the damper map (the controller's inverse model reads the map from the
/// `map_*` values in this order).
const MAP_BINDING: usize = 28;

/// The FMU's values that are not bound to the mechanism: the step, the lag, the road, the
/// controller and the inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarValues {
    pub bound: [f64; BINDINGS.len()],
    pub damper: DamperModel,
    pub valve_time_constant: f64,
    pub max_step: f64,
    pub road: FourPosterSpec,
    pub use_road_inputs: bool,
    pub inputs: RigInputs,
    pub gains: Gains,
    pub controller_mode: Mode,
    pub passive_current: f64,
    pub velocity_regularisation: f64,
}

impl CarValues {
    pub fn defaults() -> Self {
        Self {
            bound: [f64::NAN; BINDINGS.len()],
            damper: DamperModel::Map,
            valve_time_constant: 0.0,
            max_step: 1e-3,
            road: FourPosterSpec::PAPER,
            use_road_inputs: false,
            inputs: RigInputs {
                i_valve: [crate::control::PASSIVE_CURRENT; 4],
                ..RigInputs::default()
            },
            gains: Gains::STANDARD,
            controller_mode: Mode::Controller,
            passive_current: crate::control::PASSIVE_CURRENT,
            velocity_regularisation: 0.01,
        }
    }

    /// The index of a bound FMU parameter in [`BINDINGS`].
    pub fn bound_index(name: &str) -> Option<usize> {
        BINDINGS.iter().position(|(n, _)| *n == name)
    }

    /// What a built rig depends on: a change rebuilds it (the inputs and the controller's
    /// tunable values do not).
    fn build_key(&self) -> BuildKey {
        BuildKey {
            bound: self.bound,
            structure: CarStructure {
                damper: self.damper,
                valve_time_constant: self.valve_time_constant,
            },
            road: self.road,
            use_road_inputs: self.use_road_inputs,
        }
    }

    fn paths(&self) -> Vec<(&'static str, f64)> {
        BINDINGS
            .iter()
            .zip(self.bound)
            .flat_map(|(&(_, paths), value)| paths.iter().map(move |&p| (p, value)))
            .collect()
    }

    /// The damper map the controller's inverse model uses: the cars' own map.
    fn map(&self) -> CvsaMap {
        let b = &self.bound[MAP_BINDING..MAP_BINDING + 6];
        CvsaMap {
            knee_force_soft: b[0],
            knee_force_hard: b[1],
            slope_soft: b[2],
            slope_hard: b[3],
            knee_velocity: b[4],
            compression_ratio: b[5],
            velocity_regularisation: self.velocity_regularisation,
            ..CvsaMap::REFERENCE
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct BuildKey {
    bound: [f64; BINDINGS.len()],
    structure: CarStructure,
    road: FourPosterSpec,
    use_road_inputs: bool,
}

/// One car FMU's model: the values, and the run once it is built.
#[derive(Clone)]
pub struct CarFmu {
    pub values: CarValues,
    /// `true` for SemiActiveCar (controller and generator), `false` for CarPlant.
    controlled: bool,
    rig: Option<crate::vehicle::rig::Rig>,
    built_with: Option<BuildKey>,
    /// The generated road of the current road parameters (shared by copies and states).
    road: Option<(FourPosterSpec, Arc<FourPosterRoad>)>,
    build_error: Option<String>,
    start_time: f64,
}

/// An FMU state of a car model: its values and the run's state.
#[derive(Clone, Debug)]
pub struct CarFmuState {
    values: CarValues,
    rig: Option<RigState>,
    start_time: f64,
}

/// The outputs both car FMUs have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    BodyAcceleration(usize),
    RattleVelocity(usize),
    Rattle(usize),
    TyreForce(usize),
    DamperForce(usize),
    Current(usize),
    Heave,
    Roll,
    Pitch,
    HeaveRate,
    RollRate,
    PitchRate,
    HeaveAcceleration,
    RollAcceleration,
    PitchAcceleration,
    Comfort,
    Handling,
    TravelRms,
    TyreLoadRms,
    WkRms,
    ConstraintViolation,
    VelocityViolation,
}

impl CarFmu {
    pub fn new(controlled: bool) -> Self {
        Self {
            values: CarValues::defaults(),
            controlled,
            rig: None,
            built_with: None,
            road: None,
            build_error: None,
            start_time: 0.0,
        }
    }

    fn controller(&self, geometry: &CornerGeometry) -> Option<SemiActiveController> {
        let v = &self.values;
        self.controlled.then(|| SemiActiveController {
            gains: v.gains,
            map: v.map(),
            mode: v.controller_mode,
            passive_current: v.passive_current,
            transform: ModalTransform::new(geometry).unwrap_or_else(|| {
                ModalTransform::new(&CornerGeometry::REFERENCE).expect("the reference geometry")
            }),
        })
    }

    /// The road of the current parameters, generated again only when they changed.
    fn road(&mut self) -> Result<Arc<FourPosterRoad>, String> {
        let spec = self.values.road;
        if let Some((built, road)) = &self.road
            && *built == spec
        {
            return Ok(Arc::clone(road));
        }
        let road = Arc::new(FourPosterRoad::new(&spec)?);
        self.road = Some((spec, Arc::clone(&road)));
        Ok(road)
    }

    fn ensure_built(&mut self) {
        let key = self.values.build_key();
        if self.built_with == Some(key) && self.rig.is_some() {
            return;
        }
        self.built_with = Some(key);
        let source = if self.values.use_road_inputs && !self.controlled {
            Ok(RoadSource::Inputs)
        } else {
            self.road().map(RoadSource::Generator)
        };
        let source = source.map_err(|e| format!("the road cannot be generated: {e}"));
        let result = source.and_then(|source| {
            let structure = key.structure;
            let values = self.values.paths();
            let mut rig = crate::vehicle::rig::Rig::new(
                &structure,
                &values,
                source,
                None,
                self.start_time,
                self.values.max_step,
                &self.values.inputs,
            )
            .map_err(|e| format!("the car cannot be built for these parameters: {e}"))?;
            if let Some(c) = self.controller(&rig.car().corner_geometry()) {
                rig.set_controller(c);
                rig.refresh(&self.values.inputs);
            }
            Ok(rig)
        });
        match result {
            Ok(rig) => {
                self.rig = Some(rig);
                self.build_error = None;
            }
            Err(e) => {
                self.rig = None;
                self.build_error = Some(e);
            }
        }
    }

    /// After a tunable controller value changed: the running controller takes it.
    pub fn controller_changed(&mut self) {
        if let Some(rig) = &self.rig
            && let Some(c) = self.controller(&rig.car().corner_geometry())
            && let Some(rig) = self.rig.as_mut()
        {
            rig.set_controller(c);
        }
    }

    pub fn output(&self, o: Output) -> f64 {
        let Some(rig) = &self.rig else {
            return f64::NAN;
        };
        let s = rig.signals();
        let m = rig.metrics();
        match o {
            Output::BodyAcceleration(k) => s.a_body[k],
            Output::RattleVelocity(k) => s.v_rattle[k],
            Output::Rattle(k) => s.rattle[k],
            Output::TyreForce(k) => s.f_tyre[k],
            Output::DamperForce(k) => s.damper[k].force,
            Output::Current(k) => rig.currents()[k],
            Output::Heave => s.body[0],
            Output::Roll => s.body[1],
            Output::Pitch => s.body[2],
            Output::HeaveRate => s.body_rate[0],
            Output::RollRate => s.body_rate[1],
            Output::PitchRate => s.body_rate[2],
            Output::HeaveAcceleration => s.body_acceleration[0],
            Output::RollAcceleration => s.body_acceleration[1],
            Output::PitchAcceleration => s.body_acceleration[2],
            Output::Comfort => m.f_comfort,
            Output::Handling => m.f_handling,
            Output::TravelRms => m.travel_rms,
            Output::TyreLoadRms => m.tyre_load_rms,
            Output::WkRms => m.a_wk_rms,
            Output::ConstraintViolation => s.violation.0,
            Output::VelocityViolation => s.violation.1,
        }
    }

    /// The outputs that feel the inputs at once: the controller's or the inputs' currents.
    pub fn calculate(&mut self) {
        self.ensure_built();
        if let Some(rig) = self.rig.as_mut() {
            rig.refresh(&self.values.inputs);
        }
    }

    pub fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError> {
        if self.start_time != start_time {
            self.start_time = start_time;
            self.rig = None;
        }
        self.ensure_built();
        if let Some(reason) = &self.build_error {
            return Err(ModelError::Infeasible {
                reason: reason.clone(),
            });
        }
        logger.log_with(Status::Ok, "logModel", || {
            format!(
                "static equilibrium: tyre loads {:.1} {:.1} {:.1} {:.1} N",
                self.output(Output::TyreForce(0)),
                self.output(Output::TyreForce(1)),
                self.output(Output::TyreForce(2)),
                self.output(Output::TyreForce(3))
            )
        });
        Ok(())
    }

    pub fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure> {
        let (inputs, max_step) = (self.values.inputs, self.values.max_step);
        let Some(rig) = self.rig.as_mut() else {
            return Err(StepFailure::Error {
                reason: "the car was never built".to_string(),
            });
        };
        rig.step(time, step, max_step, &inputs).map_err(|e| {
            logger.log_with(Status::Discard, "logStatusDiscard", || {
                format!("multibody step failed: {e}")
            });
            StepFailure::Discard {
                reached_time: time,
                reason: e.to_string(),
            }
        })
    }

    pub fn save_state(&self) -> CarFmuState {
        CarFmuState {
            values: self.values,
            rig: self.rig.as_ref().map(|r| r.save()),
            start_time: self.start_time,
        }
    }

    pub fn save_state_into(&self, state: &mut CarFmuState) {
        state.values = self.values;
        state.start_time = self.start_time;
        match (&self.rig, &mut state.rig) {
            (Some(rig), Some(into)) => rig.save_into(into),
            (rig, into) => *into = rig.as_ref().map(|r| r.save()),
        }
    }

    pub fn restore_state(&mut self, state: &CarFmuState) -> Result<(), String> {
        let previous = (self.values, self.start_time);
        self.values = state.values;
        self.start_time = state.start_time;
        let Some(saved) = &state.rig else {
            self.rig = None;
            self.built_with = None;
            return Ok(());
        };
        self.ensure_built();
        let restored = match self.rig.as_mut() {
            Some(rig) => rig.restore(saved).map_err(|e| e.to_string()),
            None => Err(self
                .build_error
                .clone()
                .unwrap_or_else(|| "the car could not be built".to_string())),
        };
        if restored.is_err() {
            (self.values, self.start_time) = previous;
        }
        restored
    }

    pub fn write_state(state: &CarFmuState, out: &mut StateWriter) {
        let v = &state.values;
        out.f64s(&v.bound);
        let r = &v.road;
        let g = &v.gains;
        out.f64s(&[
            v.valve_time_constant,
            v.max_step,
            r.speed,
            r.amplitude,
            r.wheelbase,
            r.duration,
            r.noise_interval,
            r.rig_cutoff,
            g.heave,
            g.pitch,
            g.roll,
            g.cut_frequency,
            g.pitch_proportional,
            g.current_bias,
            v.passive_current,
            v.velocity_regularisation,
            state.start_time,
        ]);
        let inputs = &v.inputs;
        out.f64s(&[inputs.z_road, inputs.dz_road, inputs.i_valve].concat());
        out.i32(v.damper.index());
        out.i32(r.road_type.index());
        out.i32(r.class);
        out.u64(r.seed);
        out.u64(r.harmonics as u64);
        out.bool(v.use_road_inputs);
        out.bool(v.controller_mode == Mode::Controller);
        match &state.rig {
            None => out.bool(false),
            Some(rig) => {
                out.bool(true);
                out.f64s(&rig.car.to_values());
                for h in &rig.history {
                    for sample in h.samples() {
                        out.bool(sample.is_some());
                        let (t, rate) = sample.unwrap_or_default();
                        out.f64s(&[t, rate]);
                    }
                }
                out.f64s(&rig.controller.to_array());
                out.f64s(&rig.currents);
                out.f64s(&rig.metrics.to_values());
                out.f64(rig.start_time);
            }
        }
    }

    pub fn read_state(input: &mut StateReader) -> Result<CarFmuState, StateError> {
        let bad = |what: &str| StateError(format!("the car state holds a non-finite {what}"));
        let mut values = CarValues::defaults();
        input.f64s_into(&mut values.bound)?;
        let mut f = [0.0; 17];
        input.f64s_into(&mut f)?;
        let mut io = [0.0; 12];
        input.f64s_into(&mut io)?;
        if values
            .bound
            .iter()
            .chain(&f)
            .chain(&io)
            .any(|x| !x.is_finite())
        {
            return Err(bad("value"));
        }
        let [
            tau,
            max_step,
            speed,
            amplitude,
            wheelbase,
            duration,
            interval,
            cutoff,
            kh,
            kp,
            kr,
            fc,
            kpp,
            bias,
            passive,
            v_eps,
            start_time,
        ] = f;
        values.valve_time_constant = tau;
        values.max_step = max_step;
        values.gains = Gains {
            heave: kh,
            pitch: kp,
            roll: kr,
            cut_frequency: fc,
            pitch_proportional: kpp,
            current_bias: bias,
        };
        values.passive_current = passive;
        values.velocity_regularisation = v_eps;
        values.inputs.z_road.copy_from_slice(&io[..4]);
        values.inputs.dz_road.copy_from_slice(&io[4..8]);
        values.inputs.i_valve.copy_from_slice(&io[8..]);
        let damper = input.i32()?;
        values.damper = DamperModel::from_index(damper)
            .ok_or_else(|| StateError(format!("damper_model = {damper} is not 0, 1 or 2")))?;
        let road_type = input.i32()?;
        let class = input.i32()?;
        let seed = input.u64()?;
        let harmonics = input.u64()?;
        values.road = FourPosterSpec {
            road_type: match road_type {
                0 | 1 => RoadType::from_index(road_type),
                other => return Err(StateError(format!("road_type = {other} is not 0 or 1"))),
            },
            class,
            speed,
            seed,
            amplitude,
            wheelbase,
            duration,
            noise_interval: interval,
            rig_cutoff: cutoff,
            harmonics: usize::try_from(harmonics)
                .map_err(|_| StateError("harmonics out of range".to_string()))?,
        };
        values.use_road_inputs = input.bool()?;
        values.controller_mode = if input.bool()? {
            Mode::Controller
        } else {
            Mode::Passive
        };
        let rig = if input.bool()? {
            let car = SystemState::from_values(&input.f64s_vec()?)
                .map_err(|e| StateError(e.to_string()))?;
            let mut history = [RateHistory::default(); 4];
            for h in &mut history {
                let mut samples = [None; 2];
                for sample in &mut samples {
                    let present = input.bool()?;
                    let mut pair = [0.0; 2];
                    input.f64s_into(&mut pair)?;
                    if pair.iter().any(|x| !x.is_finite()) {
                        return Err(bad("road history"));
                    }
                    *sample = present.then_some((pair[0], pair[1]));
                }
                *h = RateHistory::from_samples(samples);
            }
            let mut controller = [0.0; 3];
            input.f64s_into(&mut controller)?;
            let mut currents = [0.0; 4];
            input.f64s_into(&mut currents)?;
            let mut metrics = [0.0; RideMetrics::VALUES_LEN];
            input.f64s_into(&mut metrics)?;
            let rig_start = input.f64()?;
            if controller
                .iter()
                .chain(&currents)
                .chain(&metrics)
                .chain(&[rig_start])
                .any(|x| !x.is_finite())
            {
                return Err(bad("controller, current or metric"));
            }
            let metrics = RideMetrics::from_values(&metrics)
                .ok_or_else(|| StateError("the metrics' state is not one".to_string()))?;
            Some(RigState {
                car,
                history,
                controller: crate::control::ControllerState::from_array(controller),
                currents,
                metrics,
                signals: None,
                start_time: rig_start,
            })
        } else {
            None
        };
        Ok(CarFmuState {
            values,
            rig,
            start_time,
        })
    }
}

/// `get_real` and `set_real` of a car model whose core is `self.core` ([`CarFmu`]): the shared
/// arms (outputs, bound parameters, step, lag and road values) and the model's own (`get { ... }`
/// and `set { ... }` match arms, which name the receiver, the core, the value and the output enum
/// as the invocation's identifiers say). Every variant must be named, so a variable the description
/// adds and no arm handles does not compile.
macro_rules! car_reals {
    ($R:ident, $this:ident, $c:ident, $value:ident, $O:ident, get { $($get:tt)* }, set { $($set:tt)* }) => {
        fn get_real(&$this, vr: $R) -> f64 {
            use $crate::models::car_fmu::Output as $O;
            let $c = &$this.core;
            match vr {
                $R::ABodyFL => $c.output($O::BodyAcceleration(0)),
                $R::ABodyFR => $c.output($O::BodyAcceleration(1)),
                $R::ABodyRL => $c.output($O::BodyAcceleration(2)),
                $R::ABodyRR => $c.output($O::BodyAcceleration(3)),
                $R::VRattleFL => $c.output($O::RattleVelocity(0)),
                $R::VRattleFR => $c.output($O::RattleVelocity(1)),
                $R::VRattleRL => $c.output($O::RattleVelocity(2)),
                $R::VRattleRR => $c.output($O::RattleVelocity(3)),
                $R::RattleFL => $c.output($O::Rattle(0)),
                $R::RattleFR => $c.output($O::Rattle(1)),
                $R::RattleRL => $c.output($O::Rattle(2)),
                $R::RattleRR => $c.output($O::Rattle(3)),
                $R::FTyreFL => $c.output($O::TyreForce(0)),
                $R::FTyreFR => $c.output($O::TyreForce(1)),
                $R::FTyreRL => $c.output($O::TyreForce(2)),
                $R::FTyreRR => $c.output($O::TyreForce(3)),
                $R::DamperForceFL => $c.output($O::DamperForce(0)),
                $R::DamperForceFR => $c.output($O::DamperForce(1)),
                $R::DamperForceRL => $c.output($O::DamperForce(2)),
                $R::DamperForceRR => $c.output($O::DamperForce(3)),
                $R::Heave => $c.output($O::Heave),
                $R::Roll => $c.output($O::Roll),
                $R::Pitch => $c.output($O::Pitch),
                $R::HeaveRate => $c.output($O::HeaveRate),
                $R::RollRate => $c.output($O::RollRate),
                $R::PitchRate => $c.output($O::PitchRate),
                $R::HeaveAcceleration => $c.output($O::HeaveAcceleration),
                $R::RollAcceleration => $c.output($O::RollAcceleration),
                $R::PitchAcceleration => $c.output($O::PitchAcceleration),
                $R::FComfort => $c.output($O::Comfort),
                $R::FHandling => $c.output($O::Handling),
                $R::TravelRms => $c.output($O::TravelRms),
                $R::TyreLoadRms => $c.output($O::TyreLoadRms),
                $R::AWkRms => $c.output($O::WkRms),
                $R::ConstraintViolation => $c.output($O::ConstraintViolation),
                $R::VelocityViolation => $c.output($O::VelocityViolation),
                $R::ChassisMass => $c.values.bound[0],
                $R::ChassisIxx => $c.values.bound[1],
                $R::ChassisIyy => $c.values.bound[2],
                $R::ChassisIzz => $c.values.bound[3],
                $R::LowerArmMassFront => $c.values.bound[4],
                $R::UpperArmMassFront => $c.values.bound[5],
                $R::KnuckleMassFront => $c.values.bound[6],
                $R::SpringStiffnessFront => $c.values.bound[7],
                $R::SpringFreeLengthFront => $c.values.bound[8],
                $R::DampingFront => $c.values.bound[9],
                $R::TyreStiffnessFront => $c.values.bound[10],
                $R::TyreDampingFront => $c.values.bound[11],
                $R::TyreFreeRadiusFront => $c.values.bound[12],
                $R::TyreHorizontalStiffnessFront => $c.values.bound[13],
                $R::TyreHorizontalDampingFront => $c.values.bound[14],
                $R::AntiRollBarFront => $c.values.bound[15],
                $R::LowerArmMassRear => $c.values.bound[16],
                $R::UpperArmMassRear => $c.values.bound[17],
                $R::KnuckleMassRear => $c.values.bound[18],
                $R::SpringStiffnessRear => $c.values.bound[19],
                $R::SpringFreeLengthRear => $c.values.bound[20],
                $R::DampingRear => $c.values.bound[21],
                $R::TyreStiffnessRear => $c.values.bound[22],
                $R::TyreDampingRear => $c.values.bound[23],
                $R::TyreFreeRadiusRear => $c.values.bound[24],
                $R::TyreHorizontalStiffnessRear => $c.values.bound[25],
                $R::TyreHorizontalDampingRear => $c.values.bound[26],
                $R::AntiRollBarRear => $c.values.bound[27],
                $R::MapKneeForceSoft => $c.values.bound[28],
                $R::MapKneeForceHard => $c.values.bound[29],
                $R::MapSlopeSoft => $c.values.bound[30],
                $R::MapSlopeHard => $c.values.bound[31],
                $R::MapKneeVelocity => $c.values.bound[32],
                $R::MapCompressionRatio => $c.values.bound[33],
                $R::HydraulicGasPressure => $c.values.bound[34],
                $R::HydraulicBulkModulus => $c.values.bound[35],
                $R::HydraulicFriction => $c.values.bound[36],
                $R::ValveTimeConstant => $c.values.valve_time_constant,
                $R::MaxStep => $c.values.max_step,
                $R::Speed => $c.values.road.speed,
                $R::RoadAmplitude => $c.values.road.amplitude,
                $R::Wheelbase => $c.values.road.wheelbase,
                $R::RunLength => $c.values.road.duration,
                $R::NoiseInterval => $c.values.road.noise_interval,
                $R::RigCutoff => $c.values.road.rig_cutoff,
                $($get)*
            }
        }

        fn set_real(&mut $this, vr: $R, $value: f64) {
            let $c = &mut $this.core;
            match vr {
                // Outputs are calculated; the FMI layer never lets a host set them.
                $R::ABodyFL | $R::ABodyFR | $R::ABodyRL | $R::ABodyRR | $R::VRattleFL | $R::VRattleFR | $R::VRattleRL | $R::VRattleRR | $R::RattleFL | $R::RattleFR | $R::RattleRL | $R::RattleRR | $R::FTyreFL | $R::FTyreFR | $R::FTyreRL | $R::FTyreRR | $R::DamperForceFL | $R::DamperForceFR | $R::DamperForceRL | $R::DamperForceRR | $R::Heave | $R::Roll | $R::Pitch | $R::HeaveRate | $R::RollRate | $R::PitchRate | $R::HeaveAcceleration | $R::RollAcceleration | $R::PitchAcceleration | $R::FComfort | $R::FHandling | $R::TravelRms | $R::TyreLoadRms | $R::AWkRms | $R::ConstraintViolation | $R::VelocityViolation => {}
                $R::ChassisMass => $c.values.bound[0] = $value,
                $R::ChassisIxx => $c.values.bound[1] = $value,
                $R::ChassisIyy => $c.values.bound[2] = $value,
                $R::ChassisIzz => $c.values.bound[3] = $value,
                $R::LowerArmMassFront => $c.values.bound[4] = $value,
                $R::UpperArmMassFront => $c.values.bound[5] = $value,
                $R::KnuckleMassFront => $c.values.bound[6] = $value,
                $R::SpringStiffnessFront => $c.values.bound[7] = $value,
                $R::SpringFreeLengthFront => $c.values.bound[8] = $value,
                $R::DampingFront => $c.values.bound[9] = $value,
                $R::TyreStiffnessFront => $c.values.bound[10] = $value,
                $R::TyreDampingFront => $c.values.bound[11] = $value,
                $R::TyreFreeRadiusFront => $c.values.bound[12] = $value,
                $R::TyreHorizontalStiffnessFront => $c.values.bound[13] = $value,
                $R::TyreHorizontalDampingFront => $c.values.bound[14] = $value,
                $R::AntiRollBarFront => $c.values.bound[15] = $value,
                $R::LowerArmMassRear => $c.values.bound[16] = $value,
                $R::UpperArmMassRear => $c.values.bound[17] = $value,
                $R::KnuckleMassRear => $c.values.bound[18] = $value,
                $R::SpringStiffnessRear => $c.values.bound[19] = $value,
                $R::SpringFreeLengthRear => $c.values.bound[20] = $value,
                $R::DampingRear => $c.values.bound[21] = $value,
                $R::TyreStiffnessRear => $c.values.bound[22] = $value,
                $R::TyreDampingRear => $c.values.bound[23] = $value,
                $R::TyreFreeRadiusRear => $c.values.bound[24] = $value,
                $R::TyreHorizontalStiffnessRear => $c.values.bound[25] = $value,
                $R::TyreHorizontalDampingRear => $c.values.bound[26] = $value,
                $R::AntiRollBarRear => $c.values.bound[27] = $value,
                $R::MapKneeForceSoft => $c.values.bound[28] = $value,
                $R::MapKneeForceHard => $c.values.bound[29] = $value,
                $R::MapSlopeSoft => $c.values.bound[30] = $value,
                $R::MapSlopeHard => $c.values.bound[31] = $value,
                $R::MapKneeVelocity => $c.values.bound[32] = $value,
                $R::MapCompressionRatio => $c.values.bound[33] = $value,
                $R::HydraulicGasPressure => $c.values.bound[34] = $value,
                $R::HydraulicBulkModulus => $c.values.bound[35] = $value,
                $R::HydraulicFriction => $c.values.bound[36] = $value,
                $R::ValveTimeConstant => $c.values.valve_time_constant = $value,
                $R::MaxStep => $c.values.max_step = $value,
                $R::Speed => $c.values.road.speed = $value,
                $R::RoadAmplitude => $c.values.road.amplitude = $value,
                $R::Wheelbase => $c.values.road.wheelbase = $value,
                $R::RunLength => $c.values.road.duration = $value,
                $R::NoiseInterval => $c.values.road.noise_interval = $value,
                $R::RigCutoff => $c.values.road.rig_cutoff = $value,
                $($set)*
            }
        }
    };
}
pub(crate) use car_reals;

/// `get_integer` and `set_integer` of a car model: damper model and road Integers, and the
/// model's own arms.
macro_rules! car_integers {
    ($I:ident, $this:ident, $v:ident, $value:ident, get { $($get:tt)* }, set { $($set:tt)* }) => {
        fn get_integer(&$this, vr: $I) -> i32 {
            let $v = &$this.core.values;
            match vr {
                $I::DamperModel => $v.damper.index(),
                $I::RoadType => $v.road.road_type.index(),
                $I::RoadClass => $v.road.class,
                $I::RoadSeed => i32::try_from($v.road.seed).unwrap_or(i32::MAX),
                $I::Harmonics => i32::try_from($v.road.harmonics).unwrap_or(i32::MAX),
                $($get)*
            }
        }

        fn set_integer(&mut $this, vr: $I, $value: i32) {
            let $v = &mut $this.core.values;
            // The layer checked each value against the description's range.
            match vr {
                $I::DamperModel => {
                    $v.damper = $crate::vehicle::damper::DamperModel::from_index($value)
                        .unwrap_or($v.damper)
                }
                $I::RoadType => {
                    $v.road.road_type = $crate::vehicle::four_poster::RoadType::from_index($value)
                }
                $I::RoadClass => $v.road.class = $value,
                $I::RoadSeed => $v.road.seed = u64::try_from($value).unwrap_or(0),
                $I::Harmonics => $v.road.harmonics = usize::try_from($value).unwrap_or(1),
                $($set)*
            }
        }
    };
}
pub(crate) use car_integers;

/// The life cycle and FMU-state functions of a car model, delegated to its [`CarFmu`] core.
macro_rules! car_lifecycle {
    () => {
        fn calculate(&mut self) {
            self.core.calculate();
        }

        fn initialize(
            &mut self,
            start_time: f64,
            logger: &$crate::fmi::logger::Logger,
        ) -> Result<(), $crate::fmi::ModelError> {
            self.core.initialize(start_time, logger)
        }

        fn check_step(&self, step: f64) -> Result<(), String> {
            $crate::models::check_internal_steps(step, self.core.values.max_step)
        }

        fn do_step(
            &mut self,
            time: f64,
            step: f64,
            logger: &$crate::fmi::logger::Logger,
        ) -> Result<(), $crate::fmi::StepFailure> {
            self.core.do_step(time, step, logger)
        }

        fn save_state(&self) -> $crate::models::car_fmu::CarFmuState {
            self.core.save_state()
        }

        fn save_state_into(&self, state: &mut $crate::models::car_fmu::CarFmuState) {
            self.core.save_state_into(state)
        }

        fn restore_state(
            &mut self,
            state: &$crate::models::car_fmu::CarFmuState,
        ) -> Result<(), String> {
            self.core.restore_state(state)
        }

        fn write_state(
            state: &$crate::models::car_fmu::CarFmuState,
            out: &mut $crate::fmi::model::StateWriter,
        ) {
            $crate::models::car_fmu::CarFmu::write_state(state, out)
        }

        fn read_state(
            input: &mut $crate::fmi::model::StateReader,
        ) -> Result<$crate::models::car_fmu::CarFmuState, $crate::fmi::model::StateError> {
            $crate::models::car_fmu::CarFmu::read_state(input)
        }

        fn get_string(&self, vr: vars::String) -> &str {
            match vr {}
        }

        fn set_string(&mut self, vr: vars::String, _value: &str) {
            match vr {}
        }
    };
}
pub(crate) use car_lifecycle;
