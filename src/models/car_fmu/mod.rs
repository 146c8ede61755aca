//! What the car FMUs (`SemiActiveCar`, `CarPlant`) share: their variables' values, the bindings
//! of their parameters to the mechanism's named parameters ([`BINDINGS`]), the run on the rig
//! ([`crate::vehicle::rig`]) behind them, and their FMU state as a value.
//!
//! The two models differ only in what drives the valves (the controller or the inputs) and the
//! road (always the rig's generator, or optionally the inputs); their `get_real`/`set_real`
//! come from [`car_reals!`], which matches each model's own value-reference enum with the shared
//! arms plus the model's own, so every variable of either description is handled or the model
//! does not compile.
//!
//! Split by concern: `values` (the variables' values and the parameters' bindings),
//! `state_format` (the FMU state's serialized form) and `macros` (the models' shared
//! `get_*`/`set_*` and life cycle); this file holds the core: build, outputs, steps and states.

mod macros;
mod state_format;
mod values;

pub(crate) use macros::{car_integers, car_lifecycle, car_reals};
pub use values::{BINDINGS, CarValues};

use crate::control::{CornerGeometry, ModalTransform, SemiActiveController};
use crate::fmi::logger::Logger;
use crate::fmi::{ModelError, Status, StepFailure};
use crate::vehicle::four_poster::{FourPosterRoad, FourPosterSpec};
use crate::vehicle::rig::{RigState, RoadSource};
use std::sync::Arc;
use values::BuildKey;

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
}
