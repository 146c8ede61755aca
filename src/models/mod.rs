//! The models of this library: each one file binding physics to its model description.
//! [`REGISTRY`] is how fmi2Instantiate finds a model by GUID.
pub mod car_fmu;
pub mod car_plant;
pub mod cvsa_damper;
pub mod double_wishbone;
pub mod four_poster_road;
pub mod semi_active_car;
pub mod suspension_controller;

use crate::fmi::Component;
use crate::fmi::ffi::ModelEntry;
use crate::fmi::model::{StateError, StateReader, StateWriter};
use crate::vehicle::road_hold::RateHistory;

/// A communication step of the multibody models may take at most this many internal steps
/// (100 s at a max_step of 1 ms, some seconds to half a minute of computing): a longer one is
/// refused, not run for unbounded time.
const MAX_INTERNAL_STEPS: f64 = 1e5;

/// The check of [`crate::fmi::Model::check_step`] for a model whose communication step is
/// split into internal steps no longer than `max_step`.
pub fn check_internal_steps(step: f64, max_step: f64) -> Result<(), String> {
    let internal_steps = step / max_step;
    if internal_steps > MAX_INTERNAL_STEPS {
        return Err(format!(
            "a communication step of {step} s needs {internal_steps:.3e} internal steps of \
             max_step = {max_step} s, more than the {MAX_INTERNAL_STEPS:e} one step may take"
        ));
    }
    Ok(())
}

/// Every model the shared library can instantiate.
pub static REGISTRY: &[ModelEntry] = &[
    ModelEntry {
        info: &cvsa_damper::vars::INFO,
        instantiate: Component::new::<cvsa_damper::CvsaDamper>,
    },
    ModelEntry {
        info: &double_wishbone::vars::INFO,
        instantiate: Component::new::<double_wishbone::DoubleWishbone>,
    },
    ModelEntry {
        info: &suspension_controller::vars::INFO,
        instantiate: Component::new::<suspension_controller::SuspensionController>,
    },
    ModelEntry {
        info: &four_poster_road::vars::INFO,
        instantiate: Component::new::<four_poster_road::FourPosterRoad>,
    },
    ModelEntry {
        info: &car_plant::vars::INFO,
        instantiate: Component::new::<car_plant::CarPlant>,
    },
    ModelEntry {
        info: &semi_active_car::vars::INFO,
        instantiate: Component::new::<semi_active_car::SemiActiveCar>,
    },
];

/// A road-rate history in an FMU state: per sample a presence flag and (time, rate).
pub fn write_rate_history(history: &RateHistory, out: &mut StateWriter) {
    for sample in history.samples() {
        out.bool(sample.is_some());
        let (t, rate) = sample.unwrap_or_default();
        out.f64s(&[t, rate]);
    }
}

/// The reverse of [`write_rate_history`]; a non-finite sample is an error.
pub fn read_rate_history(input: &mut StateReader) -> Result<RateHistory, StateError> {
    let mut samples = [None; 2];
    for sample in &mut samples {
        let present = input.bool()?;
        let mut pair = [0.0; 2];
        input.f64s_into(&mut pair)?;
        if pair.iter().any(|x| !x.is_finite()) {
            return Err(StateError("non-finite road history".to_string()));
        }
        *sample = present.then_some((pair[0], pair[1]));
    }
    Ok(RateHistory::from_samples(samples))
}
