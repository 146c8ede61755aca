//! The serialized form of a car FMU's state (fmi2SerializeFMUstate): every value, then the
//! rig's state when the car is built; reading checks every number is finite.

use super::{CarFmu, CarFmuState, CarValues};
use crate::control::{Gains, Mode};
use crate::fmi::model::{StateError, StateReader, StateWriter};
use crate::mbs::SystemState;
use crate::vehicle::car::CarSignals;
use crate::vehicle::damper::DamperModel;
use crate::vehicle::four_poster::{FourPosterSpec, RoadType};
use crate::vehicle::ride_metrics::RideMetrics;
use crate::vehicle::rig::RigState;
use crate::vehicle::road_hold::RateHistory;

impl CarFmu {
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
                    crate::models::write_rate_history(h, out);
                }
                out.f64s(&rig.controller.to_array());
                out.f64s(&rig.currents);
                out.f64s(&rig.metrics.to_values());
                out.f64s(&rig.signals.to_values());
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
                *h = crate::models::read_rate_history(input)?;
            }
            let mut controller = [0.0; 3];
            input.f64s_into(&mut controller)?;
            let mut currents = [0.0; 4];
            input.f64s_into(&mut currents)?;
            let mut metrics = [0.0; RideMetrics::VALUES_LEN];
            input.f64s_into(&mut metrics)?;
            let mut signals = [0.0; CarSignals::VALUES_LEN];
            input.f64s_into(&mut signals)?;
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
            let signals = CarSignals::from_values(&signals)
                .ok_or_else(|| StateError("the car's signals are not finite".to_string()))?;
            Some(RigState {
                car,
                history,
                controller: crate::control::ControllerState::from_array(controller),
                currents,
                metrics,
                signals,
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
