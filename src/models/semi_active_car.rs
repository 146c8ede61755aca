//! `SemiActiveCar`: the integrated model of "Optimization of mechatronic systems: application to
//! a modern car equipped with a semi-active suspension": the car on the four-poster rig, its
//! four CVSA dampers, the semi-active controller and the rig's road in one FMU
//! ([`super::car_fmu`]). Variables: `modelDescription/SemiActiveCar.xml`.

use super::car_fmu::{CarFmu, CarFmuState, car_integers, car_lifecycle, car_reals};
use crate::control::Mode;
use crate::fmi::model::InstantiationContext;
use crate::fmi::{Model, ModelError, ModelInfo};

/// The value-reference enums and variable table generated from the model description.
pub mod vars {
    include!(concat!(env!("OUT_DIR"), "/SemiActiveCar.rs"));
}
use vars::{Boolean, Integer, Real};

/// The closed loop: the controller drives the valves, the rig's generator the road.
#[derive(Clone)]
pub struct SemiActiveCar {
    core: CarFmu,
}

impl SemiActiveCar {
    /// A tunable controller value was set: the running controller takes it at once.
    fn tuned(&mut self) {
        self.core.controller_changed();
    }
}

impl Model for SemiActiveCar {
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
            core: CarFmu::new(true),
        })
    }

    car_reals!(Real, self, c, value, O,
        get {
            Real::IValveFL => c.output(O::Current(0)),
            Real::IValveFR => c.output(O::Current(1)),
            Real::IValveRL => c.output(O::Current(2)),
            Real::IValveRR => c.output(O::Current(3)),
            Real::KHeave => c.values.gains.heave,
            Real::KPitch => c.values.gains.pitch,
            Real::KRoll => c.values.gains.roll,
            Real::FCut => c.values.gains.cut_frequency,
            Real::KPitchP => c.values.gains.pitch_proportional,
            Real::IBias => c.values.gains.current_bias,
            Real::IPassive => c.values.passive_current,
            Real::VEps => c.values.velocity_regularisation,
        },
        set {
            Real::IValveFL | Real::IValveFR | Real::IValveRL | Real::IValveRR => {}
            Real::KHeave => { c.values.gains.heave = value; self.tuned() }
            Real::KPitch => { c.values.gains.pitch = value; self.tuned() }
            Real::KRoll => { c.values.gains.roll = value; self.tuned() }
            Real::FCut => { c.values.gains.cut_frequency = value; self.tuned() }
            Real::KPitchP => { c.values.gains.pitch_proportional = value; self.tuned() }
            Real::IBias => { c.values.gains.current_bias = value; self.tuned() }
            Real::IPassive => { c.values.passive_current = value; self.tuned() }
            Real::VEps => { c.values.velocity_regularisation = value; self.tuned() }
        }
    );

    car_integers!(Integer, self, v, value,
        get {
            Integer::ControllerMode => i32::from(v.controller_mode == Mode::Controller),
        },
        set {
            Integer::ControllerMode => {
                v.controller_mode = if value == 1 { Mode::Controller } else { Mode::Passive };
                self.tuned()
            }
        }
    );

    fn get_boolean(&self, vr: Boolean) -> bool {
        match vr {}
    }

    fn set_boolean(&mut self, vr: Boolean, _value: bool) {
        match vr {}
    }

    car_lifecycle!();
}
