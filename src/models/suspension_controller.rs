//! `SuspensionController`: the semi-active controller of "Optimization of mechatronic systems:
//! application to a modern car equipped with a semi-active suspension" ([`crate::control`]) as
//! an FMU. Variables: `modelDescription/SuspensionController.xml`.
//!
//! The currents are computed from the inputs at the communication point and the integrator
//! states ([`Model::calculate`]); a step advances the integrators over the step with the inputs
//! held and leaves the currents of the new states and the held inputs.

use crate::control::{
    ControllerState, CornerGeometry, Gains, Measurements, ModalTransform, Mode,
    SemiActiveController,
};
use crate::fmi::logger::Logger;
use crate::fmi::model::{InstantiationContext, StateError, StateReader, StateWriter};
use crate::fmi::{Model, ModelError, ModelInfo, StepFailure};
use crate::physics::cvsa_damper::CvsaMap;

/// The value-reference enums and variable table generated from the model description.
pub mod vars {
    include!(concat!(env!("OUT_DIR"), "/SuspensionController.rs"));
}
use vars::{Integer, Real};

/// Parameters, inputs, state and outputs of the controller.
#[derive(Clone, Debug, PartialEq)]
pub struct SuspensionController {
    controller: SemiActiveController,
    /// The corner geometry as set; `controller.transform` is its transform whenever it has one.
    geometry: CornerGeometry,
    state: ControllerState,
    measured: Measurements,
    currents: [f64; 4],
}

impl SuspensionController {
    /// f64 values in the serialized state: 16 parameters, 8 corner coordinates, 8 inputs,
    /// 3 integrator states, 4 currents.
    const STATE_LEN: usize = 39;

    fn fields(&self) -> [f64; Self::STATE_LEN] {
        let (c, g, m) = (
            &self.controller,
            &self.controller.gains,
            &self.controller.map,
        );
        let mut f = [0.0; Self::STATE_LEN];
        let head = [
            g.heave,
            g.pitch,
            g.roll,
            g.cut_frequency,
            g.pitch_proportional,
            g.current_bias,
            c.passive_current,
            m.velocity_regularisation,
            m.knee_force_soft,
            m.knee_force_hard,
            m.slope_soft,
            m.slope_hard,
            m.knee_velocity,
            m.compression_ratio,
            m.current_min,
            m.current_max,
        ];
        let parts: [&[f64]; 7] = [
            &head,
            &self.geometry.x,
            &self.geometry.y,
            &self.measured.body_acceleration,
            &self.measured.rattle_velocity,
            &self.state.modal_velocity,
            &self.currents,
        ];
        let mut at = 0;
        for part in parts {
            f[at..at + part.len()].copy_from_slice(part);
            at += part.len();
        }
        f
    }

    /// Rebuilds the modal transform after a geometry change, if the geometry has one
    /// (fmi2ExitInitializationMode refuses one that has not).
    fn refresh_transform(&mut self) {
        if let Some(transform) = ModalTransform::new(&self.geometry) {
            self.controller.transform = transform;
        }
    }

    fn mode_number(&self) -> i32 {
        match self.controller.mode {
            Mode::Passive => 0,
            Mode::Controller => 1,
        }
    }
}

fn mode_of(number: i32) -> Mode {
    if number == 0 {
        Mode::Passive
    } else {
        Mode::Controller
    }
}

impl Model for SuspensionController {
    type Real = vars::Real;
    type Integer = vars::Integer;
    type Boolean = vars::Boolean;
    type String = vars::String;
    type State = Self;

    fn info() -> &'static ModelInfo {
        &vars::INFO
    }

    fn instantiate(_context: &InstantiationContext) -> Result<Self, ModelError> {
        // Start values come from the model description; these are overwritten at once.
        let geometry = CornerGeometry::REFERENCE;
        let transform = ModalTransform::new(&geometry).ok_or(ModelError::Infeasible {
            reason: "the reference corner geometry has no modal transform".to_string(),
        })?;
        Ok(Self {
            controller: SemiActiveController::standard(transform),
            geometry,
            state: ControllerState::default(),
            measured: Measurements::default(),
            currents: [0.0; 4],
        })
    }

    fn get_real(&self, vr: Real) -> f64 {
        let (c, g, m) = (
            &self.controller,
            &self.controller.gains,
            &self.controller.map,
        );
        let (a, v) = (
            &self.measured.body_acceleration,
            &self.measured.rattle_velocity,
        );
        match vr {
            Real::ABodyFL => a[0],
            Real::ABodyFR => a[1],
            Real::ABodyRL => a[2],
            Real::ABodyRR => a[3],
            Real::VRattleFL => v[0],
            Real::VRattleFR => v[1],
            Real::VRattleRL => v[2],
            Real::VRattleRR => v[3],
            Real::IValveFL => self.currents[0],
            Real::IValveFR => self.currents[1],
            Real::IValveRL => self.currents[2],
            Real::IValveRR => self.currents[3],
            Real::KHeave => g.heave,
            Real::KPitch => g.pitch,
            Real::KRoll => g.roll,
            Real::FCut => g.cut_frequency,
            Real::KPitchP => g.pitch_proportional,
            Real::IBias => g.current_bias,
            Real::IPassive => c.passive_current,
            Real::VEps => m.velocity_regularisation,
            Real::KneeForceSoft => m.knee_force_soft,
            Real::KneeForceHard => m.knee_force_hard,
            Real::SlopeSoft => m.slope_soft,
            Real::SlopeHard => m.slope_hard,
            Real::KneeVelocity => m.knee_velocity,
            Real::CompressionRatio => m.compression_ratio,
            Real::CurrentMin => m.current_min,
            Real::CurrentMax => m.current_max,
            Real::XFL => self.geometry.x[0],
            Real::XFR => self.geometry.x[1],
            Real::XRL => self.geometry.x[2],
            Real::XRR => self.geometry.x[3],
            Real::YFL => self.geometry.y[0],
            Real::YFR => self.geometry.y[1],
            Real::YRL => self.geometry.y[2],
            Real::YRR => self.geometry.y[3],
        }
    }

    fn set_real(&mut self, vr: Real, value: f64) {
        let c = &mut self.controller;
        let (g, m) = (&mut c.gains, &mut c.map);
        let (a, v) = (
            &mut self.measured.body_acceleration,
            &mut self.measured.rattle_velocity,
        );
        let geometry = &mut self.geometry;
        match vr {
            Real::ABodyFL => a[0] = value,
            Real::ABodyFR => a[1] = value,
            Real::ABodyRL => a[2] = value,
            Real::ABodyRR => a[3] = value,
            Real::VRattleFL => v[0] = value,
            Real::VRattleFR => v[1] = value,
            Real::VRattleRL => v[2] = value,
            Real::VRattleRR => v[3] = value,
            // Outputs are calculated; the FMI layer never lets a host set them.
            Real::IValveFL | Real::IValveFR | Real::IValveRL | Real::IValveRR => {}
            Real::KHeave => g.heave = value,
            Real::KPitch => g.pitch = value,
            Real::KRoll => g.roll = value,
            Real::FCut => g.cut_frequency = value,
            Real::KPitchP => g.pitch_proportional = value,
            Real::IBias => g.current_bias = value,
            Real::IPassive => c.passive_current = value,
            Real::VEps => m.velocity_regularisation = value,
            Real::KneeForceSoft => m.knee_force_soft = value,
            Real::KneeForceHard => m.knee_force_hard = value,
            Real::SlopeSoft => m.slope_soft = value,
            Real::SlopeHard => m.slope_hard = value,
            Real::KneeVelocity => m.knee_velocity = value,
            Real::CompressionRatio => m.compression_ratio = value,
            Real::CurrentMin => m.current_min = value,
            Real::CurrentMax => m.current_max = value,
            Real::XFL => geometry.x[0] = value,
            Real::XFR => geometry.x[1] = value,
            Real::XRL => geometry.x[2] = value,
            Real::XRR => geometry.x[3] = value,
            Real::YFL => geometry.y[0] = value,
            Real::YFR => geometry.y[1] = value,
            Real::YRL => geometry.y[2] = value,
            Real::YRR => geometry.y[3] = value,
        }
        if matches!(
            vr,
            Real::XFL
                | Real::XFR
                | Real::XRL
                | Real::XRR
                | Real::YFL
                | Real::YFR
                | Real::YRL
                | Real::YRR
        ) {
            self.refresh_transform();
        }
    }

    fn get_integer(&self, vr: Integer) -> i32 {
        match vr {
            Integer::ControllerMode => self.mode_number(),
        }
    }
    fn set_integer(&mut self, vr: Integer, value: i32) {
        match vr {
            Integer::ControllerMode => self.controller.mode = mode_of(value),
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
        self.currents = self.controller.currents(&self.state, &self.measured);
    }

    fn initialize(&mut self, _start_time: f64, _logger: &Logger) -> Result<(), ModelError> {
        let m = &self.controller.map;
        if m.current_min >= m.current_max {
            return Err(ModelError::Infeasible {
                reason: format!(
                    "current_min ({} A) must be below current_max ({} A)",
                    m.current_min, m.current_max
                ),
            });
        }
        self.controller.transform =
            ModalTransform::new(&self.geometry).ok_or_else(|| ModelError::Infeasible {
                reason: format!(
                    "the corners x = {:?}, y = {:?} m lie on one line: heave, roll and pitch cannot be told apart",
                    self.geometry.x, self.geometry.y
                ),
            })?;
        // The car starts at rest.
        self.state = ControllerState::default();
        Ok(())
    }

    fn do_step(&mut self, _time: f64, step: f64, _logger: &Logger) -> Result<(), StepFailure> {
        self.controller
            .advance(&mut self.state, &self.measured, step);
        self.calculate();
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
        out.i32(state.mode_number());
    }

    fn read_state(input: &mut StateReader) -> Result<Self, StateError> {
        let mut f = [0.0; Self::STATE_LEN];
        input.f64s_into(&mut f)?;
        let mode = input.i32()?;
        if f.iter().any(|x| !x.is_finite()) {
            return Err(StateError(
                "non-finite value in the controller state".to_string(),
            ));
        }
        if !(0..=1).contains(&mode) {
            return Err(StateError(format!("controller_mode {mode} is not 0 or 1")));
        }
        let mut restored = Self::instantiate(&InstantiationContext { resource_dir: None })
            .map_err(|e| StateError(e.to_string()))?;
        let take = |at: usize| -> [f64; 4] { std::array::from_fn(|i| f[at + i]) };
        restored.geometry = CornerGeometry {
            x: take(16),
            y: take(20),
        };
        restored.controller.transform = ModalTransform::new(&restored.geometry)
            .ok_or_else(|| StateError("the corner geometry has no modal transform".to_string()))?;
        let [
            heave,
            pitch,
            roll,
            cut,
            pitch_p,
            bias,
            passive,
            v_eps,
            ks,
            kh,
            ss,
            sh,
            kv,
            kc,
            i_min,
            i_max,
        ] = std::array::from_fn(|i| f[i]);
        if i_min >= i_max {
            return Err(StateError(format!(
                "current_min {i_min} A is not below current_max {i_max} A"
            )));
        }
        let c = &mut restored.controller;
        c.gains = Gains {
            heave,
            pitch,
            roll,
            cut_frequency: cut,
            pitch_proportional: pitch_p,
            current_bias: bias,
        };
        c.passive_current = passive;
        c.map = CvsaMap {
            knee_force_soft: ks,
            knee_force_hard: kh,
            slope_soft: ss,
            slope_hard: sh,
            knee_velocity: kv,
            compression_ratio: kc,
            current_min: i_min,
            current_max: i_max,
            velocity_regularisation: v_eps,
        };
        c.mode = mode_of(mode);
        restored.measured = Measurements {
            body_acceleration: take(24),
            rattle_velocity: take(28),
        };
        restored.state = ControllerState::from_array([f[32], f[33], f[34]]);
        restored.currents = take(35);
        Ok(restored)
    }
}
