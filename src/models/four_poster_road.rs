//! `FourPosterRoad`: the wheel-post signals of a four-poster rig ([`crate::vehicle::four_poster`])
//! as an FMU. Variables: `modelDescription/FourPosterRoad.xml`.
//!
//! The road is generated at fmi2ExitInitializationMode from the parameters and runs from the
//! start time; the outputs are its heights and rates at the instance's time. An FMU state holds
//! the parameters and the time only: the road is a deterministic function of its parameters,
//! kept when a restored state has the same ones and generated again otherwise.

use crate::fmi::logger::Logger;
use crate::fmi::model::{InstantiationContext, StateError, StateReader, StateWriter};
use crate::fmi::{Model, ModelError, ModelInfo, Status, StepFailure};
use crate::vehicle::four_poster::{self, FourPosterSpec, RoadType};

/// The value-reference enums and variable table generated from the model description.
pub mod vars {
    include!(concat!(env!("OUT_DIR"), "/FourPosterRoad.rs"));
}
use vars::{Integer, Real};

/// Parameters, the generated road and the posts at the current time.
#[derive(Clone, Debug)]
pub struct FourPosterRoad {
    spec: FourPosterSpec,
    start_time: f64,
    time: f64,
    /// Generated at initialization.
    road: Option<four_poster::FourPosterRoad>,
    /// (z, dz, d2z) of FL, FR, RL, RR at `time`.
    posts: [[f64; 3]; 4],
}

/// An FMU state of the road: its parameters and time; the road itself follows from them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadState {
    spec: FourPosterSpec,
    start_time: f64,
    time: f64,
    /// The road was generated (the instance was initialized).
    generated: bool,
}

impl RoadState {
    fn reals(&self) -> [f64; 8] {
        let s = &self.spec;
        [
            s.speed,
            s.amplitude,
            s.wheelbase,
            s.duration,
            s.noise_interval,
            s.rig_cutoff,
            self.start_time,
            self.time,
        ]
    }
}

/// road_type, road_class, road_seed, harmonics as the description's Integers (the description
/// bounds road_seed and harmonics by i32 ranges, so both fit).
fn integers(spec: &FourPosterSpec) -> [i32; 4] {
    [
        RoadType::index(spec.road_type),
        spec.class,
        i32::try_from(spec.seed).unwrap_or(i32::MAX),
        i32::try_from(spec.harmonics).unwrap_or(i32::MAX),
    ]
}

impl Model for FourPosterRoad {
    type Real = vars::Real;
    type Integer = vars::Integer;
    type Boolean = vars::Boolean;
    type String = vars::String;
    type State = RoadState;

    fn info() -> &'static ModelInfo {
        &vars::INFO
    }

    fn instantiate(_context: &InstantiationContext) -> Result<Self, ModelError> {
        // Start values come from the model description; these are overwritten at once.
        Ok(Self {
            spec: FourPosterSpec::PAPER,
            start_time: 0.0,
            time: 0.0,
            road: None,
            posts: [[0.0; 3]; 4],
        })
    }

    fn get_real(&self, vr: Real) -> f64 {
        let (p, s) = (&self.posts, &self.spec);
        match vr {
            Real::ZRoadFL => p[0][0],
            Real::ZRoadFR => p[1][0],
            Real::ZRoadRL => p[2][0],
            Real::ZRoadRR => p[3][0],
            Real::DzRoadFL => p[0][1],
            Real::DzRoadFR => p[1][1],
            Real::DzRoadRL => p[2][1],
            Real::DzRoadRR => p[3][1],
            Real::Speed => s.speed,
            Real::RoadAmplitude => s.amplitude,
            Real::Wheelbase => s.wheelbase,
            Real::RunLength => s.duration,
            Real::NoiseInterval => s.noise_interval,
            Real::RigCutoff => s.rig_cutoff,
        }
    }

    fn set_real(&mut self, vr: Real, value: f64) {
        let s = &mut self.spec;
        match vr {
            // Outputs are calculated; the FMI layer never lets a host set them.
            Real::ZRoadFL
            | Real::ZRoadFR
            | Real::ZRoadRL
            | Real::ZRoadRR
            | Real::DzRoadFL
            | Real::DzRoadFR
            | Real::DzRoadRL
            | Real::DzRoadRR => {}
            Real::Speed => s.speed = value,
            Real::RoadAmplitude => s.amplitude = value,
            Real::Wheelbase => s.wheelbase = value,
            Real::RunLength => s.duration = value,
            Real::NoiseInterval => s.noise_interval = value,
            Real::RigCutoff => s.rig_cutoff = value,
        }
    }

    fn get_integer(&self, vr: Integer) -> i32 {
        let [road_type, class, seed, harmonics] = integers(&self.spec);
        match vr {
            Integer::RoadType => road_type,
            Integer::RoadClass => class,
            Integer::RoadSeed => seed,
            Integer::Harmonics => harmonics,
        }
    }

    fn set_integer(&mut self, vr: Integer, value: i32) {
        let s = &mut self.spec;
        // The layer has checked the description's min/max: no negative seed or count arrives.
        match vr {
            Integer::RoadType => s.road_type = RoadType::from_index(value),
            Integer::RoadClass => s.class = value,
            Integer::RoadSeed => s.seed = u64::try_from(value).unwrap_or(0),
            Integer::Harmonics => s.harmonics = usize::try_from(value).unwrap_or(1),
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
        self.posts = match &self.road {
            Some(road) => road.eval(self.time - self.start_time),
            None => [[0.0; 3]; 4],
        };
    }

    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError> {
        let road = four_poster::FourPosterRoad::new(&self.spec)
            .map_err(|reason| ModelError::Infeasible { reason })?;
        if let four_poster::FourPosterRoad::WhiteNoise(noise) = &road
            && let Some(peak) = noise.peak()
        {
            logger.log_with(Status::Ok, "logModel", || {
                format!(
                    "white-noise road over {} s: largest |z| of the four posts {peak} m",
                    self.spec.duration,
                )
            });
        }
        self.road = Some(road);
        self.start_time = start_time;
        self.time = start_time;
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, _logger: &Logger) -> Result<(), StepFailure> {
        self.time = time + step;
        self.calculate();
        Ok(())
    }

    fn save_state(&self) -> RoadState {
        RoadState {
            spec: self.spec,
            start_time: self.start_time,
            time: self.time,
            generated: self.road.is_some(),
        }
    }

    /// Regenerates the road only when the state's parameters differ from the current road's.
    fn restore_state(&mut self, state: &RoadState) -> Result<(), String> {
        let road = match (state.generated, &self.road) {
            (false, _) => None,
            (true, Some(road)) if state.spec == self.spec => Some(road.clone()),
            (true, _) => Some(four_poster::FourPosterRoad::new(&state.spec)?),
        };
        self.spec = state.spec;
        self.road = road;
        self.start_time = state.start_time;
        self.time = state.time;
        self.calculate();
        Ok(())
    }

    fn write_state(state: &RoadState, out: &mut StateWriter) {
        out.f64s(&state.reals());
        for value in integers(&state.spec) {
            out.i32(value);
        }
        out.bool(state.generated);
    }

    fn read_state(input: &mut StateReader) -> Result<RoadState, StateError> {
        let mut reals = [0.0; 8];
        input.f64s_into(&mut reals)?;
        let integers = [input.i32()?, input.i32()?, input.i32()?, input.i32()?];
        let generated = input.bool()?;
        if reals.iter().any(|x| !x.is_finite()) {
            return Err(StateError("non-finite value in the road state".to_string()));
        }
        let [
            speed,
            amplitude,
            wheelbase,
            duration,
            noise_interval,
            rig_cutoff,
            start_time,
            time,
        ] = reals;
        let [road_type, class, seed, harmonics] = integers;
        if !(0..=1).contains(&road_type) || seed < 0 || harmonics < 1 {
            return Err(StateError(format!(
                "road_type {road_type}, road_seed {seed} or harmonics {harmonics} out of range"
            )));
        }
        Ok(RoadState {
            spec: FourPosterSpec {
                road_type: RoadType::from_index(road_type),
                class,
                speed,
                seed: seed as u64,
                amplitude,
                wheelbase,
                duration,
                noise_interval,
                rig_cutoff,
                harmonics: harmonics as usize,
            },
            start_time,
            time,
            generated,
        })
    }
}
