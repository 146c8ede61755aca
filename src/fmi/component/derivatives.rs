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

#[cfg(test)]
mod tests {
    use crate::fmi::test_model::{self as t, instance, stepping};

    #[test]
    fn after_initialization_the_outputs_are_differentiated_by_the_inputs() {
        // y = gain u + ...: dy = gain du; z = x does not depend on u (the model structure says
        // so, and the fixture errs if it is asked).
        let mut c = stepping(0.0);
        c.set_real(&[t::GAIN], &[1.5]).unwrap();
        let mut dv = [f64::NAN; 2];
        c.directional_derivative(&[t::Y, t::Z], &[t::U], &[2.0], &mut dv)
            .unwrap();
        assert_eq!(dv, [3.0, 0.0]);
        // Parameters cannot change after initialization: they are no knowns.
        let e = c
            .directional_derivative(&[t::Y], &[t::GAIN], &[1.0], &mut dv[..1])
            .unwrap_err();
        assert!(e.message.contains("known \"gain\""), "{e:?}");
        // A local is no unknown of ModelStructure/Outputs.
        let e = c
            .directional_derivative(&[t::X0], &[t::U], &[1.0], &mut dv[..1])
            .unwrap_err();
        assert!(e.message.contains("ModelStructure/Outputs"), "{e:?}");
        assert!(
            c.directional_derivative(&[t::Y], &[t::U], &[f64::NAN], &mut dv[..1])
                .is_err()
        );
        // A finite seed whose product overflows has no finite derivative.
        c.set_real(&[t::GAIN], &[5.0]).unwrap();
        assert!(
            c.directional_derivative(&[t::Y], &[t::U], &[1e308], &mut dv[..1])
                .is_err()
        );
    }

    #[test]
    fn in_initialization_mode_parameters_are_knowns_too() {
        // Initial unknown y lists no dependencies, so every known counts:
        // dy = x dk + u dgain + gain du = 0.25 + 2 + 1 for unit seeds, u = 2.
        let mut c = instance();
        c.enter_initialization_mode().unwrap();
        c.set_real(&[t::U], &[2.0]).unwrap();
        let mut dv = [f64::NAN; 2];
        c.directional_derivative(
            &[t::Y, t::Z],
            &[t::K, t::GAIN, t::U],
            &[1.0, 1.0, 1.0],
            &mut dv,
        )
        .unwrap();
        assert_eq!(dv, [3.25, 0.0]);
        // x0 (a local, settable only before Initialization Mode) is no known.
        assert!(
            c.directional_derivative(&[t::Y], &[t::X0], &[1.0], &mut dv[..1])
                .is_err()
        );
        let e = c
            .directional_derivative(&[t::X0], &[t::U], &[1.0], &mut dv[..1])
            .unwrap_err();
        assert!(
            e.message.contains("ModelStructure/InitialUnknowns"),
            "{e:?}"
        );
    }
}
