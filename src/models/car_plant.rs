//! `CarPlant`: the car on the four-poster rig with its four CVSA dampers, without controller,
//! as an FMU ([`super::car_fmu`]). Variables: `modelDescription/CarPlant.xml`.

use super::car_fmu::{CarFmu, CarFmuState, car_integers, car_lifecycle, car_reals};
use crate::fmi::model::InstantiationContext;
use crate::fmi::{Model, ModelError, ModelInfo};

/// The value-reference enums and variable table generated from the model description.
pub mod vars {
    include!(concat!(env!("OUT_DIR"), "/CarPlant.rs"));
}
use vars::{Boolean, Integer, Real};

/// The car without controller: the valves and (optionally) the road posts are inputs.
#[derive(Clone)]
pub struct CarPlant {
    core: CarFmu,
}

impl Model for CarPlant {
    type Real = Real;
    type Integer = Integer;
    type Boolean = Boolean;
    type String = vars::String;
    type State = CarFmuState;

    fn info() -> &'static ModelInfo {
        &vars::INFO
    }

    fn instantiate(_context: &InstantiationContext) -> Result<Self, ModelError> {
        Ok(Self {
            core: CarFmu::new(false),
        })
    }

    car_reals!(Real, self, c, value, O,
        get {
            Real::IValveFL => c.values.inputs.i_valve[0],
            Real::IValveFR => c.values.inputs.i_valve[1],
            Real::IValveRL => c.values.inputs.i_valve[2],
            Real::IValveRR => c.values.inputs.i_valve[3],
            Real::ZRoadFL => c.values.inputs.z_road[0],
            Real::ZRoadFR => c.values.inputs.z_road[1],
            Real::ZRoadRL => c.values.inputs.z_road[2],
            Real::ZRoadRR => c.values.inputs.z_road[3],
            Real::DzRoadFL => c.values.inputs.dz_road[0],
            Real::DzRoadFR => c.values.inputs.dz_road[1],
            Real::DzRoadRL => c.values.inputs.dz_road[2],
            Real::DzRoadRR => c.values.inputs.dz_road[3],
        },
        set {
            Real::IValveFL => c.values.inputs.i_valve[0] = value,
            Real::IValveFR => c.values.inputs.i_valve[1] = value,
            Real::IValveRL => c.values.inputs.i_valve[2] = value,
            Real::IValveRR => c.values.inputs.i_valve[3] = value,
            Real::ZRoadFL => c.values.inputs.z_road[0] = value,
            Real::ZRoadFR => c.values.inputs.z_road[1] = value,
            Real::ZRoadRL => c.values.inputs.z_road[2] = value,
            Real::ZRoadRR => c.values.inputs.z_road[3] = value,
            Real::DzRoadFL => c.values.inputs.dz_road[0] = value,
            Real::DzRoadFR => c.values.inputs.dz_road[1] = value,
            Real::DzRoadRL => c.values.inputs.dz_road[2] = value,
            Real::DzRoadRR => c.values.inputs.dz_road[3] = value,
        }
    );

    car_integers!(Integer, self, v, value, get {}, set {});

    fn get_boolean(&self, vr: Boolean) -> bool {
        match vr {
            Boolean::UseRoadInputs => self.core.values.use_road_inputs,
        }
    }

    fn set_boolean(&mut self, vr: Boolean, value: bool) {
        match vr {
            Boolean::UseRoadInputs => self.core.values.use_road_inputs = value,
        }
    }

    car_lifecycle!();
}
