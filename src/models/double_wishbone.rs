//! `DoubleWishbone`: the double A-arm quarter car as an FMU, on the multibody engine.
//! Variables: `modelDescription/DoubleWishbone.xml`; mechanism: `mechanisms/double_a_arm.json`.
//!
//! The model description's parameters bind to named parameters of the mechanism
//! ([`BINDINGS`]); the FMU state is a value ([`State`]) holding the variables, the road history,
//! the engine's state and the outputs.

use crate::fmi::logger::Logger;
use crate::fmi::model::{InstantiationContext, StateError, StateReader, StateWriter};
use crate::fmi::{Model, ModelError, ModelInfo, Status, StepFailure};
use crate::mbs::SystemState;
use crate::vehicle::damper::DamperModel;
use crate::vehicle::double_a_arm::{
    JointA, QuarterCar, QuarterCarOutputs, QuarterCarStructure, Road,
};
use crate::vehicle::road_hold::RateHistory;

/// The value-reference enums and variable table generated from the model description.
pub mod vars {
    include!(concat!(env!("OUT_DIR"), "/DoubleWishbone.rs"));
}
use vars::{Boolean, Integer, Real};

/// The model description's numeric parameters and the mechanism paths they set.
pub const BINDINGS: [(Real, &str); 9] = [
    (Real::M1, "chassis_quarter.mass"),
    (Real::M2, "upper_arm.mass"),
    (Real::M3, "knuckle_wheel.mass"),
    (Real::M4, "lower_arm.mass"),
    (Real::Ks, "spring.stiffness"),
    (Real::Ns, "damper.linear_damping"),
    (Real::Kt, "tyre.stiffness"),
    (Real::Nt, "tyre.damping"),
    (Real::Ls0, "spring.free_length"),
];

/// The Boolean parameter `tyre_liftoff` sets this path (0 / 1).
pub const LIFTOFF_PATH: &str = "tyre.unilateral";

/// The variables the host sets (parameters and inputs).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Values {
    /// The values of [`BINDINGS`], in that order.
    bound: [f64; BINDINGS.len()],
    tyre_liftoff: bool,
    joint_a: JointA,
    damper: DamperModel,
    max_step: f64,
    z_road: f64,
    dz_road: f64,
    i_valve: f64,
}

impl Values {
    /// What the built car depends on (the inputs and the step length do not rebuild it).
    fn structure(&self) -> (QuarterCarStructure, [f64; BINDINGS.len()], bool) {
        (
            QuarterCarStructure {
                joint_a: self.joint_a,
                damper: self.damper,
                valve_time_constant: 0.0,
            },
            self.bound,
            self.tyre_liftoff,
        )
    }

    fn paths(&self) -> Vec<(&'static str, f64)> {
        BINDINGS
            .iter()
            .zip(self.bound)
            .map(|(&(_, path), value)| (path, value))
            .chain([(LIFTOFF_PATH, f64::from(u8::from(self.tyre_liftoff)))])
            .collect()
    }

    fn bound_index(vr: Real) -> Option<usize> {
        BINDINGS.iter().position(|(v, _)| *v == vr)
    }
}

/// An FMU state of `DoubleWishbone`.
#[derive(Clone, Debug)]
pub struct State {
    values: Values,
    road_history: RateHistory,
    /// The engine's state (None: the car is not built yet).
    system: Option<SystemState>,
    outputs: Option<QuarterCarOutputs>,
}

/// One quarter car with its FMI variables.
#[derive(Clone)]
pub struct DoubleWishbone {
    values: Values,
    /// dz_road at the last two communication points, for the road's curvature inside a step.
    road_history: RateHistory,
    /// Built (in static equilibrium) when the outputs are first needed after the parameters are final.
    car: Option<QuarterCar>,
    /// What `car` was built with.
    built_with: Option<(QuarterCarStructure, [f64; BINDINGS.len()], bool)>,
    /// Why the last build failed, reported by fmi2ExitInitializationMode.
    build_error: Option<String>,
    outputs: Option<QuarterCarOutputs>,
    /// The engine's state at the start of the current step, to roll back a failed step.
    backup: Option<SystemState>,
}

impl DoubleWishbone {
    fn ensure_built(&mut self) {
        let key = self.values.structure();
        if self.built_with == Some(key) && self.car.is_some() {
            return;
        }
        match QuarterCar::build(
            &key.0,
            &self.values.paths(),
            Road::External {
                z0: self.values.z_road,
            },
        ) {
            Ok(car) => {
                self.backup = Some(car.system().snapshot());
                self.car = Some(car);
                self.build_error = None;
            }
            Err(e) => {
                self.car = None;
                self.outputs = None;
                self.build_error = Some(format!(
                    "the quarter car cannot be built for these parameters: {e}"
                ));
            }
        }
        self.built_with = Some(key);
    }

    fn output(&self, pick: impl Fn(&QuarterCarOutputs) -> f64) -> f64 {
        self.outputs.as_ref().map_or(f64::NAN, pick)
    }

    fn reaction(&self, joint: usize, axis: usize) -> f64 {
        self.output(|o| o.reactions[joint].force2[axis])
    }

    /// A chamber pressure of the hydraulic damper, 0 for the other damper models.
    fn pressure(&self, pick: impl Fn(&QuarterCarOutputs) -> f64) -> f64 {
        if self.values.damper == DamperModel::Hydraulic {
            self.output(pick)
        } else {
            0.0
        }
    }

    /// The inputs as the car sees them at the current time: road hold and valve current.
    fn apply_inputs(&mut self, curvature: f64) -> Result<(), String> {
        let v = self.values;
        let car = self
            .car
            .as_mut()
            .ok_or_else(|| "the quarter car was never built".to_string())?;
        car.set_road_hold(v.z_road, v.dz_road, curvature);
        car.set_valve_current(v.i_valve).map_err(|e| e.to_string())
    }
}

fn joint_a_from(value: i32) -> JointA {
    if value == 1 {
        JointA::Cylindrical
    } else {
        JointA::Revolute
    }
}

impl Model for DoubleWishbone {
    type Real = Real;
    type Integer = Integer;
    type Boolean = Boolean;
    type String = vars::String;
    type State = State;

    fn info() -> &'static ModelInfo {
        &vars::INFO
    }

    fn instantiate(_context: &InstantiationContext) -> Result<Self, ModelError> {
        // Start values come from the model description; these are overwritten at once.
        Ok(Self {
            values: Values {
                bound: [f64::NAN; BINDINGS.len()],
                tyre_liftoff: false,
                joint_a: JointA::Revolute,
                damper: DamperModel::Linear,
                max_step: 1e-3,
                z_road: 0.0,
                dz_road: 0.0,
                i_valve: 1.0,
            },
            road_history: RateHistory::default(),
            car: None,
            built_with: None,
            build_error: None,
            outputs: None,
            backup: None,
        })
    }

    fn get_real(&self, vr: Real) -> f64 {
        let v = &self.values;
        match vr {
            Real::ZRoad => v.z_road,
            Real::DzRoad => v.dz_road,
            Real::IValve => v.i_valve,
            Real::Z1 => self.output(|o| o.z1),
            Real::V1 => self.output(|o| o.v1),
            Real::A1 => self.output(|o| o.a1),
            Real::ZWheel => self.output(|o| o.wheel_centre.z),
            Real::SpringLength => self.output(|o| o.spring_length),
            Real::SpringForce => self.output(|o| o.spring_force),
            Real::DamperForce => self.output(|o| o.damper.force),
            Real::PRebound => self.pressure(|o| o.damper.p_rebound),
            Real::PCompression => self.pressure(|o| o.damper.p_compression),
            Real::TyreForce => self.output(|o| o.tyre_force),
            Real::Travel => self.output(|o| o.suspension_travel),
            Real::ConstraintViolation => self.output(|o| o.violation.0),
            Real::VelocityViolation => self.output(|o| o.violation.1),
            Real::ReactionJ1X => self.reaction(0, 0),
            Real::ReactionJ1Y => self.reaction(0, 1),
            Real::ReactionJ1Z => self.reaction(0, 2),
            Real::ReactionJ2X => self.reaction(1, 0),
            Real::ReactionJ2Y => self.reaction(1, 1),
            Real::ReactionJ2Z => self.reaction(1, 2),
            Real::ReactionJ3X => self.reaction(2, 0),
            Real::ReactionJ3Y => self.reaction(2, 1),
            Real::ReactionJ3Z => self.reaction(2, 2),
            Real::ReactionJ4X => self.reaction(3, 0),
            Real::ReactionJ4Y => self.reaction(3, 1),
            Real::ReactionJ4Z => self.reaction(3, 2),
            Real::ReactionJ5X => self.reaction(4, 0),
            Real::ReactionJ5Y => self.reaction(4, 1),
            Real::ReactionJ5Z => self.reaction(4, 2),
            Real::MaxStep => v.max_step,
            Real::M1
            | Real::M2
            | Real::M3
            | Real::M4
            | Real::Ks
            | Real::Ns
            | Real::Kt
            | Real::Nt
            | Real::Ls0 => Values::bound_index(vr).map_or(f64::NAN, |k| v.bound[k]),
        }
    }

    fn set_real(&mut self, vr: Real, value: f64) {
        let v = &mut self.values;
        match vr {
            Real::ZRoad => v.z_road = value,
            Real::DzRoad => v.dz_road = value,
            Real::IValve => v.i_valve = value,
            Real::MaxStep => v.max_step = value,
            Real::M1
            | Real::M2
            | Real::M3
            | Real::M4
            | Real::Ks
            | Real::Ns
            | Real::Kt
            | Real::Nt
            | Real::Ls0 => {
                if let Some(k) = Values::bound_index(vr) {
                    v.bound[k] = value;
                }
            }
            // Outputs are calculated; the FMI layer never lets a host set them.
            Real::Z1
            | Real::V1
            | Real::A1
            | Real::ZWheel
            | Real::SpringLength
            | Real::SpringForce
            | Real::DamperForce
            | Real::PRebound
            | Real::PCompression
            | Real::TyreForce
            | Real::Travel
            | Real::ConstraintViolation
            | Real::VelocityViolation
            | Real::ReactionJ1X
            | Real::ReactionJ1Y
            | Real::ReactionJ1Z
            | Real::ReactionJ2X
            | Real::ReactionJ2Y
            | Real::ReactionJ2Z
            | Real::ReactionJ3X
            | Real::ReactionJ3Y
            | Real::ReactionJ3Z
            | Real::ReactionJ4X
            | Real::ReactionJ4Y
            | Real::ReactionJ4Z
            | Real::ReactionJ5X
            | Real::ReactionJ5Y
            | Real::ReactionJ5Z => {}
        }
    }

    fn get_integer(&self, vr: Integer) -> i32 {
        match vr {
            Integer::JointA => i32::from(self.values.joint_a == JointA::Cylindrical),
            Integer::DamperModel => self.values.damper.index(),
        }
    }

    fn set_integer(&mut self, vr: Integer, value: i32) {
        match vr {
            Integer::JointA => self.values.joint_a = joint_a_from(value),
            Integer::DamperModel => {
                // The layer checked the declared range 0..2.
                if let Some(model) = DamperModel::from_index(value) {
                    self.values.damper = model;
                }
            }
        }
    }

    fn get_boolean(&self, vr: Boolean) -> bool {
        match vr {
            Boolean::TyreLiftoff => self.values.tyre_liftoff,
        }
    }

    fn set_boolean(&mut self, vr: Boolean, value: bool) {
        match vr {
            Boolean::TyreLiftoff => self.values.tyre_liftoff = value,
        }
    }

    fn get_string(&self, vr: vars::String) -> &str {
        match vr {}
    }

    fn set_string(&mut self, vr: vars::String, _value: &str) {
        match vr {}
    }

    /// Outputs at the current state with the current inputs (tyre force, damper force and a1
    /// feel them at once).
    fn calculate(&mut self) {
        self.ensure_built();
        if self.apply_inputs(0.0).is_ok() {
            self.outputs = self.car.as_mut().map(QuarterCar::outputs);
        }
    }

    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError> {
        self.ensure_built();
        if let Some(reason) = &self.build_error {
            return Err(ModelError::Infeasible {
                reason: reason.clone(),
            });
        }
        if let Some(car) = self.car.as_mut() {
            car.system_mut().set_time(start_time);
        }
        self.calculate();
        logger.log_with(Status::Ok, "logModel", || {
            format!(
                "static equilibrium: z1 = {:.6} m, spring force {:.3} N, tyre force {:.3} N",
                self.get_real(Real::Z1),
                self.get_real(Real::SpringForce),
                self.get_real(Real::TyreForce)
            )
        });
        Ok(())
    }

    fn outputs_unavailable(&self) -> Option<String> {
        self.outputs.is_none().then(|| {
            self.build_error
                .clone()
                .unwrap_or_else(|| "the quarter car is not built yet".to_string())
        })
    }

    fn check_step(&self, step: f64) -> Result<(), String> {
        super::check_internal_steps(step, self.values.max_step)
    }

    /// Inside the step the road follows z_road + dz_road τ + ½ c τ² (τ = t − t_k), with the
    /// curvature c estimated from dz_road at this and the last two communication points
    /// ([`RateHistory`]); the valve current is held.
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure> {
        let (dz, max_step) = (self.values.dz_road, self.values.max_step);
        let curvature = self.road_history.curvature(time, dz);
        if let (Some(car), Some(backup)) = (self.car.as_mut(), self.backup.as_mut()) {
            car.system_mut().set_time(time);
            car.system().backup_into(backup);
        }
        self.apply_inputs(curvature)
            .map_err(|reason| StepFailure::Error { reason })?;
        let Some(car) = self.car.as_mut() else {
            return Err(StepFailure::Error {
                reason: "the quarter car was never built".to_string(),
            });
        };
        match car.advance(step, max_step) {
            Ok(()) => {
                self.road_history.push(time, dz);
                self.outputs = Some(car.outputs());
                Ok(())
            }
            Err(e) => {
                // Roll back to the start of the step: the instance stays usable there.
                if let Some(backup) = &self.backup {
                    // Same mechanism: restoring cannot fail.
                    let _ = car.system_mut().restore(backup);
                }
                self.outputs = Some(car.outputs());
                logger.log_with(Status::Discard, "logStatusDiscard", || {
                    format!("multibody step failed: {e}")
                });
                Err(StepFailure::Discard {
                    reached_time: time,
                    reason: e.to_string(),
                })
            }
        }
    }

    fn save_state(&self) -> State {
        State {
            values: self.values,
            road_history: self.road_history,
            system: self.car.as_ref().map(|c| c.system().snapshot()),
            outputs: self.outputs,
        }
    }

    fn save_state_into(&self, state: &mut State) {
        state.values = self.values;
        state.road_history = self.road_history;
        state.outputs = self.outputs;
        match (&self.car, &mut state.system) {
            (Some(car), Some(system)) => car.system().snapshot_into(system),
            (car, system) => *system = car.as_ref().map(|c| c.system().snapshot()),
        }
    }

    /// Same structure and parameters: copies the engine's state into the built car (time
    /// proportional to its size); otherwise rebuilds the car first.
    fn restore_state(&mut self, state: &State) -> Result<(), String> {
        let previous = (self.values, self.road_history);
        self.values = state.values;
        self.road_history = state.road_history;
        if let Some(system) = &state.system {
            self.ensure_built();
            let restored = match self.car.as_mut() {
                Some(car) => car.system_mut().restore(system).map_err(|e| e.to_string()),
                None => Err(self
                    .build_error
                    .clone()
                    .unwrap_or_else(|| "the car could not be built".to_string())),
            };
            if let Err(e) = restored {
                (self.values, self.road_history) = previous;
                return Err(e);
            }
            self.outputs = state.outputs;
            if self.outputs.is_none() {
                // A deserialized state: the outputs follow from the state and the inputs.
                self.outputs = self.car.as_mut().map(QuarterCar::outputs);
            }
        } else {
            self.car = None;
            self.built_with = None;
            self.outputs = None;
        }
        Ok(())
    }

    fn write_state(state: &State, out: &mut StateWriter) {
        let v = &state.values;
        out.f64s(&v.bound);
        out.f64s(&[v.max_step, v.z_road, v.dz_road, v.i_valve]);
        out.bool(v.tyre_liftoff);
        out.i32(i32::from(v.joint_a == JointA::Cylindrical));
        out.i32(v.damper.index());
        super::write_rate_history(&state.road_history, out);
        match &state.system {
            None => out.bool(false),
            Some(system) => {
                out.bool(true);
                out.f64s(&system.to_values());
            }
        }
    }

    fn read_state(input: &mut StateReader) -> Result<State, StateError> {
        let mut bound = [0.0; BINDINGS.len()];
        input.f64s_into(&mut bound)?;
        let mut f = [0.0; 4];
        input.f64s_into(&mut f)?;
        if bound.iter().chain(&f).any(|x| !x.is_finite()) {
            return Err(StateError(
                "non-finite parameter in the quarter-car state".to_string(),
            ));
        }
        let [max_step, z_road, dz_road, i_valve] = f;
        let tyre_liftoff = input.bool()?;
        let joint_a = match input.i32()? {
            0 => JointA::Revolute,
            1 => JointA::Cylindrical,
            other => return Err(StateError(format!("joint_a = {other} is neither 0 nor 1"))),
        };
        let damper = {
            let index = input.i32()?;
            DamperModel::from_index(index)
                .ok_or_else(|| StateError(format!("damper_model = {index} is not 0, 1 or 2")))?
        };
        let road_history = super::read_rate_history(input)?;
        let system = if input.bool()? {
            let values = input.f64s_vec()?;
            Some(SystemState::from_values(&values).map_err(|e| StateError(e.to_string()))?)
        } else {
            None
        };
        Ok(State {
            values: Values {
                bound,
                tyre_liftoff,
                joint_a,
                damper,
                max_step,
                z_road,
                dz_road,
                i_valve,
            },
            road_history,
            system,
            outputs: None,
        })
    }
}
