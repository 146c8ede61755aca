//! The car on the four-poster rig as one run: the multibody car ([`super::car`]), its road (the
//! rig's own generator or heights from outside), an optional semi-active controller, and the
//! running ride metrics. The `SemiActiveCar` and `CarPlant` FMUs are thin bindings of this.
//!
//! One communication step from t_k, with the car's signals y_k at t_k:
//! 1. the road posts: the generator's, which the car follows exactly at every RK stage (time
//!    since the run started; the step's ends rounded to whole nanoseconds so that every host
//!    takes the same step), or the inputs' height and rate at t_k with a curvature from their
//!    last two rates ([`RateHistory`]), held over the step;
//! 2. the valve currents at t_k: the controller's i_k = c(x_k, y_k) (direct feedthrough), or
//!    the inputs';
//! 3. the car advances to t_{k+1} with the road held and the currents held;
//! 4. the controller's integrators advance with y_k held (zero-order hold);
//! 5. the signals y_{k+1} and the metrics at t_{k+1}.
//!
//! This is the coupling a Gauss-Seidel master gives the car and the controller FMUs, so the
//! integrated model and the coupled units agree.
use super::car::{Car, CarSignals, CarStructure};
use super::four_poster::{FourPosterRoad, RoadPost};
use super::ride_metrics::{RideMetrics, RideSample, RideValues};
use super::road_hold::RateHistory;
use crate::control::{ControllerState, Measurements, SemiActiveController};
use crate::mbs::{MbsError, SystemState};
use std::sync::Arc;

/// Where the road heights come from.
#[derive(Clone, Debug)]
pub enum RoadSource {
    /// The rig's generator, evaluated exactly wherever the dynamics are (time since the run
    /// started).
    Generator(Arc<FourPosterRoad>),
    /// Heights and rates set from outside before every step.
    Inputs,
}

/// Everything a step needs from outside (used as far as the run's sources say).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigInputs {
    pub z_road: [f64; 4],
    pub dz_road: [f64; 4],
    pub i_valve: [f64; 4],
}

/// The state of a run between steps: a value (with [`SystemState`] for the car).
#[derive(Clone, Debug)]
pub struct RigState {
    pub car: SystemState,
    pub history: [RateHistory; 4],
    pub controller: ControllerState,
    pub currents: [f64; 4],
    pub metrics: RideMetrics,
    /// The signals at the state's time (kept, not recomputed on restore: they were computed with
    /// the valve currents of the step that ended there, which are not part of the car's state).
    pub signals: CarSignals,
    pub start_time: f64,
}

/// A run of the car on the rig.
#[derive(Clone)]
pub struct Rig {
    car: Car,
    road: RoadSource,
    controller: Option<SemiActiveController>,
    state: RigStateParts,
    /// The car's state at the start of the current step, to roll a failed step back.
    backup: SystemState,
}

/// The parts of [`RigState`] besides the car's.
#[derive(Clone, Debug)]
struct RigStateParts {
    history: [RateHistory; 4],
    controller: ControllerState,
    currents: [f64; 4],
    metrics: RideMetrics,
    signals: CarSignals,
    start_time: f64,
}

impl Rig {
    /// Builds the car in its static equilibrium on the road's heights at `start_time`, with the
    /// currents `currents` until a controller or the inputs set others.
    pub fn new(
        structure: &CarStructure,
        values: &[(&str, f64)],
        road: RoadSource,
        controller: Option<SemiActiveController>,
        start_time: f64,
        step: f64,
        inputs: &RigInputs,
    ) -> Result<Self, String> {
        let heights = match &road {
            RoadSource::Generator(generator) => generator.eval(0.0).map(|[z, _, _]| z),
            RoadSource::Inputs => inputs.z_road,
        };
        let mut car = Car::build(structure, values, heights).map_err(|e| e.to_string())?;
        car.system_mut().set_time(start_time);
        follow_generator(&mut car, &road, start_time);
        let signals = car.signals();
        let mut metrics = RideMetrics::new(car.static_loads(), step);
        metrics.update(start_time, &sample(&signals));
        let backup = car.system().snapshot();
        let mut rig = Self {
            car,
            road,
            controller,
            state: RigStateParts {
                history: [RateHistory::default(); 4],
                controller: ControllerState::default(),
                currents: inputs.i_valve,
                metrics,
                signals,
                start_time,
            },
            backup,
        };
        rig.state.currents = rig.currents_at(inputs);
        Ok(rig)
    }

    pub fn car(&self) -> &Car {
        &self.car
    }
    pub fn controller(&self) -> Option<&SemiActiveController> {
        self.controller.as_ref()
    }
    /// Changes the controller's parameters (its integrators keep their state).
    pub fn set_controller(&mut self, controller: SemiActiveController) {
        self.controller = Some(controller);
    }
    pub fn signals(&self) -> &CarSignals {
        &self.state.signals
    }
    pub fn metrics(&self) -> RideValues {
        self.state.metrics.values()
    }
    /// The valve currents for the step from the current time (the controller's at the current
    /// signals, or the inputs').
    pub fn currents(&self) -> [f64; 4] {
        self.state.currents
    }
    pub fn time(&self) -> f64 {
        self.car.time()
    }

    /// The controller's currents for the current signals, or the inputs' without one.
    fn currents_at(&self, inputs: &RigInputs) -> [f64; 4] {
        match &self.controller {
            Some(c) => c.currents(&self.state.controller, &measurements(&self.state.signals)),
            None => inputs.i_valve,
        }
    }

    /// The outputs that feel the inputs at once (the currents), after the host set them.
    pub fn refresh(&mut self, inputs: &RigInputs) {
        self.state.currents = self.currents_at(inputs);
    }

    /// One communication step from `time` by `step` with internal steps of at most `max_step`.
    /// On failure the run is rolled back to `time` and stays usable there.
    pub fn step(
        &mut self,
        time: f64,
        step: f64,
        max_step: f64,
        inputs: &RigInputs,
    ) -> Result<(), MbsError> {
        let (time, step) = self.clock(time, step);
        self.car.system_mut().set_time(time);
        self.car.system().backup_into(&mut self.backup);
        if let RoadSource::Inputs = self.road {
            for k in 0..4 {
                let (z, dz) = (inputs.z_road[k], inputs.dz_road[k]);
                let ddz = self.state.history[k].curvature(time, dz);
                self.car.set_road_hold(k, z, dz, ddz);
            }
        }
        self.state.currents = self.currents_at(inputs);
        for (k, &i) in self.state.currents.iter().enumerate() {
            self.car.set_valve_current(k, i)?;
        }
        if let Err(e) = self.car.advance(step, max_step) {
            let _ = self.car.system_mut().restore(&self.backup);
            return Err(e);
        }
        if let RoadSource::Inputs = self.road {
            for (h, &dz) in self.state.history.iter_mut().zip(&inputs.dz_road) {
                h.push(time, dz);
            }
        }
        if let Some(c) = &self.controller {
            c.advance(
                &mut self.state.controller,
                &measurements(&self.state.signals),
                step,
            );
        }
        self.state.signals = self.car.signals();
        self.state
            .metrics
            .update(time + step, &sample(&self.state.signals));
        // The currents the next step will use, as outputs at the new time.
        self.state.currents = self.currents_at(inputs);
        Ok(())
    }

    /// The step from `time` by `step` as the run counts it: on the generator's road, both ends
    /// on its clock ([`on_road_clock`]: whole nanoseconds since the start), so that hosts whose
    /// communication points and step sizes differ by rounding errors (libcosim counts integer
    /// nanoseconds, ecos adds the step to its clock and drifts by 1e-13 s, fmpy subtracts
    /// communication points) take bitwise the same step; with road inputs the host's (its
    /// inputs hold its own rounding anyway). A step shorter than the clock's resolution stays
    /// the host's.
    fn clock(&self, time: f64, step: f64) -> (f64, f64) {
        if let RoadSource::Inputs = self.road {
            return (time, step);
        }
        let start = self.state.start_time;
        let (t0, t1) = (
            start + on_road_clock(time - start),
            start + on_road_clock(time + step - start),
        );
        if t1 > t0 { (t0, t1 - t0) } else { (time, step) }
    }

    /// The run's state.
    pub fn save(&self) -> RigState {
        let s = &self.state;
        RigState {
            car: self.car.system().snapshot(),
            history: s.history,
            controller: s.controller,
            currents: s.currents,
            metrics: s.metrics,
            signals: s.signals,
            start_time: s.start_time,
        }
    }

    /// The run's state into an existing value, allocation-free.
    pub fn save_into(&self, into: &mut RigState) {
        let s = &self.state;
        self.car.system().snapshot_into(&mut into.car);
        into.history = s.history;
        into.controller = s.controller;
        into.currents = s.currents;
        into.metrics = s.metrics;
        into.signals = s.signals;
        into.start_time = s.start_time;
    }

    /// Back to a saved state of a run of the same car (same structure and parameters).
    pub fn restore(&mut self, state: &RigState) -> Result<(), MbsError> {
        self.car.system_mut().restore(&state.car)?;
        if state.start_time != self.state.start_time {
            follow_generator(&mut self.car, &self.road, state.start_time);
        }
        self.state = RigStateParts {
            history: state.history,
            controller: state.controller,
            currents: state.currents,
            metrics: state.metrics,
            signals: state.signals,
            start_time: state.start_time,
        };
        Ok(())
    }
}

/// The time since the start on the generator's clock: rounded to whole nanoseconds. A
/// communication point that is not a whole number of nanoseconds moves by at most half a
/// nanosecond (the road by z' · 0.5 ns: 3e-10 m on the paper's road).
fn on_road_clock(since_start: f64) -> f64 {
    (since_start * 1e9).round() / 1e9
}

/// The car's wheels follow the generator's posts (a run that started at `start_time`).
fn follow_generator(car: &mut Car, road: &RoadSource, start_time: f64) {
    if let RoadSource::Generator(road) = road {
        for post in 0..4 {
            let signal = RoadPost {
                road: Arc::clone(road),
                post,
                start: start_time,
            };
            car.follow_road(post, Some(Arc::new(signal)));
        }
    }
}

fn measurements(signals: &CarSignals) -> Measurements {
    Measurements {
        body_acceleration: signals.a_body,
        rattle_velocity: signals.v_rattle,
    }
}

fn sample(signals: &CarSignals) -> RideSample {
    RideSample {
        body_acceleration: signals.a_body,
        rattle: signals.rattle,
        tyre_force: signals.f_tyre,
        cog_acceleration: signals.a_cog,
    }
}
