//! The model behind a [`super::Component`], with value references still untyped: the object-safe
//! [`DynModel`] over every [`Model`], implemented by [`ModelBox`].

use crate::fmi::logger::Logger;
use crate::fmi::model::{
    Model, ModelError, StateError, StateReader, StateWriter, StepFailure, ValueReference,
};
use std::any::Any;

/// The model behind a component, with value references still untyped. Implemented for every
/// [`Model`] by [`ModelBox`].
pub(super) trait DynModel {
    fn get_real(&self, vr: u32) -> Option<f64>;
    fn set_real(&mut self, vr: u32, value: f64);
    fn get_integer(&self, vr: u32) -> Option<i32>;
    fn set_integer(&mut self, vr: u32, value: i32);
    fn get_boolean(&self, vr: u32) -> Option<bool>;
    fn set_boolean(&mut self, vr: u32, value: bool);
    fn get_string(&self, vr: u32) -> Option<&str>;
    fn set_string(&mut self, vr: u32, value: &str);
    fn calculate(&mut self);
    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError>;
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure>;
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, ModelError>;
    fn outputs_unavailable(&self) -> Option<String>;
    fn check_step(&self, step: f64) -> Result<(), String>;
    fn clone_box(&self) -> Box<dyn DynModel>;
    fn save(&self) -> Box<dyn Any + Send>;
    /// Saves into `state` if it is a state of this model type (allocation-free then).
    fn save_into(&self, state: &mut (dyn Any + Send)) -> bool;
    fn restore(&mut self, state: &(dyn Any + Send)) -> Result<(), String>;
    fn write_state(&self, state: &(dyn Any + Send), out: &mut StateWriter);
    fn read_state(&self, input: &mut StateReader) -> Result<Box<dyn Any + Send>, StateError>;
}

pub(super) struct ModelBox<M: Model>(pub(super) M);

impl<M: Model> DynModel for ModelBox<M> {
    fn get_real(&self, vr: u32) -> Option<f64> {
        M::Real::from_vr(vr).map(|r| self.0.get_real(r))
    }
    fn set_real(&mut self, vr: u32, value: f64) {
        if let Some(r) = M::Real::from_vr(vr) {
            self.0.set_real(r, value)
        }
    }
    fn get_integer(&self, vr: u32) -> Option<i32> {
        M::Integer::from_vr(vr).map(|r| self.0.get_integer(r))
    }
    fn set_integer(&mut self, vr: u32, value: i32) {
        if let Some(r) = M::Integer::from_vr(vr) {
            self.0.set_integer(r, value)
        }
    }
    fn get_boolean(&self, vr: u32) -> Option<bool> {
        M::Boolean::from_vr(vr).map(|r| self.0.get_boolean(r))
    }
    fn set_boolean(&mut self, vr: u32, value: bool) {
        if let Some(r) = M::Boolean::from_vr(vr) {
            self.0.set_boolean(r, value)
        }
    }
    fn get_string(&self, vr: u32) -> Option<&str> {
        M::String::from_vr(vr).map(|r| self.0.get_string(r))
    }
    fn set_string(&mut self, vr: u32, value: &str) {
        if let Some(r) = M::String::from_vr(vr) {
            self.0.set_string(r, value)
        }
    }
    fn calculate(&mut self) {
        self.0.calculate()
    }
    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError> {
        self.0.initialize(start_time, logger)
    }
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure> {
        self.0.do_step(time, step, logger)
    }
    fn partial_derivative(&self, unknown: u32, known: u32) -> Result<f64, ModelError> {
        match (M::Real::from_vr(unknown), M::Real::from_vr(known)) {
            (Some(u), Some(k)) => self.0.partial_derivative(u, k),
            _ => Err(ModelError::Unsupported {
                function: "fmi2GetDirectionalDerivative",
            }),
        }
    }
    fn outputs_unavailable(&self) -> Option<String> {
        self.0.outputs_unavailable()
    }
    fn check_step(&self, step: f64) -> Result<(), String> {
        self.0.check_step(step)
    }
    fn clone_box(&self) -> Box<dyn DynModel> {
        Box::new(ModelBox(self.0.clone()))
    }
    fn save(&self) -> Box<dyn Any + Send> {
        Box::new(self.0.save_state())
    }
    fn save_into(&self, state: &mut (dyn Any + Send)) -> bool {
        match state.downcast_mut::<M::State>() {
            Some(s) => {
                self.0.save_state_into(s);
                true
            }
            None => false,
        }
    }
    fn restore(&mut self, state: &(dyn Any + Send)) -> Result<(), String> {
        let state = state
            .downcast_ref::<M::State>()
            .ok_or_else(|| "the FMU state belongs to another model".to_string())?;
        self.0.restore_state(state)
    }
    fn write_state(&self, state: &(dyn Any + Send), out: &mut StateWriter) {
        if let Some(state) = state.downcast_ref::<M::State>() {
            M::write_state(state, out);
        }
    }
    fn read_state(&self, input: &mut StateReader) -> Result<Box<dyn Any + Send>, StateError> {
        Ok(Box::new(M::read_state(input)?))
    }
}
