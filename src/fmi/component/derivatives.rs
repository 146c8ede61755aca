//! fmi2GetDirectionalDerivative of a [`Component`] (FMI 2.0, 2.1.9): which variables are the
//! unknowns and the knowns in the current mode, and J dv from the model's partial derivatives
//! and the dependencies of the model structure.

use super::Component;
use crate::fmi::model::{UnknownInfo, VariableInfo, VariableKind};
use crate::fmi::{FmiError, FmiResult, FmiState};
use crate::model_description::Causality;

impl Component {
    /// The row of the model structure of `vr` in the current mode (FMI 2.0, 2.1.9): the
    /// InitialUnknowns in Initialization Mode, the Outputs after it.
    fn unknown_info(&self, function: &str, vr: u32) -> FmiResult<&'static UnknownInfo> {
        let v = self.lookup(function, VariableKind::Real, vr)?;
        let (rows, section) = if self.clock.state == FmiState::InitializationMode {
            (self.info.initial_unknowns, "InitialUnknowns")
        } else {
            (self.info.outputs, "Outputs")
        };
        rows.iter()
            .find(|u| u.value_reference == vr)
            .ok_or_else(|| {
                FmiError::error(format!(
                    "{function}: unknown \"{}\" is not listed under ModelStructure/{section} \
                     (state {})",
                    v.name,
                    self.clock.state.name()
                ))
            })
    }

    /// May `v` be a known in the current mode? The Real variables whose value can change in
    /// it (FMI 2.0, 2.1.9): in Initialization Mode what the host may set there (inputs and
    /// parameters), after it the inputs.
    fn is_known(&self, v: &VariableInfo) -> bool {
        if self.clock.state == FmiState::InitializationMode {
            v.settable_in(FmiState::InitializationMode)
        } else {
            v.causality == Causality::Input
        }
    }

    /// dv_unknown = J dv_known, J the partial derivatives of the unknowns with respect to the
    /// knowns: the model's for every pair the model structure lists as a dependency, zero for
    /// the pairs it declares independent.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> FmiResult {
        const F: &str = "fmi2GetDirectionalDerivative";
        if !self.info.provides_directional_derivative {
            return Err(FmiError::error(format!(
                "{F}: not provided (providesDirectionalDerivative = false)"
            )));
        }
        for &vr in unknowns {
            self.unknown_info(F, vr)?;
        }
        for (&vr, &dv) in knowns.iter().zip(dv_known) {
            let v = self.lookup(F, VariableKind::Real, vr)?;
            if !self.is_known(v) {
                return Err(FmiError::error(format!(
                    "{F}: known \"{}\" (causality {}) cannot change in state {}: knowns are \
                     inputs, and in Initialization Mode also parameters",
                    v.name,
                    v.causality.as_str(),
                    self.clock.state.name()
                )));
            }
            if !dv.is_finite() {
                return Err(FmiError::error(format!(
                    "{F}: seed {dv} for \"{}\" is not finite",
                    v.name
                )));
            }
        }
        self.refresh();
        for (&unknown, slot) in unknowns.iter().zip(dv_unknown.iter_mut()) {
            let row = self.unknown_info(F, unknown)?;
            let mut sum = 0.0;
            for (&known, &dv) in knowns.iter().zip(dv_known) {
                if row.depends_on(known) {
                    sum += self
                        .model
                        .partial_derivative(unknown, known)
                        .map_err(|e| FmiError::error(format!("{F}: {e}")))?
                        * dv;
                }
            }
            if !sum.is_finite() {
                return Err(self.not_finite(F, self.lookup(F, VariableKind::Real, unknown)?.name));
            }
            *slot = sum;
        }
        Ok(())
    }
}
