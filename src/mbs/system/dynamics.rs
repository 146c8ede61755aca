//! Equations of motion at one state: applied forces, constraint rows, and the index-1 solve for
//! accelerations and multipliers (M v̇ + Φ_qᵀ λ = h, Φ_q v̇ = γ).
use super::schur::SchurStart;
use super::{ElementSlots, System};
use crate::mbs::force::{ElementState, ForceContext};
use nalgebra::Vector3;

/// The state slices of one element inside the system's state vectors.
pub(crate) fn element_view<'a>(
    slot: &ElementSlots,
    continuous: &'a [f64],
    discrete: &'a [f64],
) -> ElementState<'a> {
    ElementState {
        continuous: &continuous[slot.continuous.clone()],
        discrete: &discrete[slot.discrete.clone()],
    }
}

impl System {
    pub(crate) fn evaluate_applied_forces(&mut self) {
        self.ws.forces.clear();
        let ctx = ForceContext {
            states: &self.state.bodies,
            time: self.state.time,
            inputs: &self.state.inputs,
            bodies: &self.bodies,
        };
        for (f, slot) in self.forces.iter().zip(&self.slots) {
            let own = element_view(slot, &self.state.continuous, &self.state.discrete);
            f.apply(&ctx, own, &mut self.ws.forces);
        }
    }

    /// ẋ of every element's continuous states at the current state into `rates`.
    pub(crate) fn element_rates(&self, rates: &mut [f64]) {
        let ctx = self.context();
        for (f, slot) in self.forces.iter().zip(&self.slots) {
            if slot.continuous.is_empty() {
                continue;
            }
            let own = element_view(slot, &self.state.continuous, &self.state.discrete);
            f.rates(&ctx, own, &mut rates[slot.continuous.clone()]);
        }
    }

    pub(crate) fn evaluate_rows(&mut self) {
        for (joint, range) in self.joints.iter().zip(&self.joint_rows) {
            joint.evaluate(
                &self.state.bodies,
                self.state.time,
                &self.state.inputs,
                &mut self.ws.rows[range.clone()],
            );
        }
    }

    #[inline]
    pub(crate) fn row_bodies(&self, j: usize) -> (Option<usize>, Option<usize>) {
        (
            self.joints[j].marker1.body.index(),
            self.joints[j].marker2.body.index(),
        )
    }

    /// M⁻¹ times a generalized vector of one body.
    #[inline]
    pub(crate) fn apply_inv_mass(&self, body: usize, v: &[Vector3<f64>; 2]) -> [Vector3<f64>; 2] {
        [
            self.ws.inv_mass[body] * v[0],
            self.ws.inv_inertia[body] * v[1],
        ]
    }

    /// Global inverse inertia A J'⁻¹ Aᵀ of every body at its current orientation.
    pub(crate) fn update_inverse_inertia(&mut self) {
        for (i, s) in self.state.bodies.as_slice().iter().enumerate() {
            let a = s.rotation();
            self.ws.inv_inertia[i] = a * self.inv_inertia_body[i] * a.transpose();
        }
    }

    /// Solves the index-1 equations at the current state and time: fills accelerations and λ.
    pub fn evaluate_dynamics(&mut self) {
        self.ws.lambda.copy_from_slice(&self.state.memory.lambda);
        self.dynamics(true);
        self.state.memory.lambda.copy_from_slice(&self.ws.lambda);
    }

    /// [`Self::evaluate_dynamics`] from the guess λ in `ws.lambda`; with `refactorize` false the
    /// stored factorisation (from a nearby state) is refined instead of rebuilt.
    pub(crate) fn dynamics(&mut self, refactorize: bool) {
        self.evaluate_applied_forces();
        self.evaluate_rows();
        self.update_inverse_inertia();
        let exact = (refactorize || self.near_singular()) && self.ensure_factorization(false);
        for i in 0..self.bodies.len() {
            let s = self.state.bodies.body(i);
            let w = s.angular_velocity();
            // The angular momentum A J' Aᵀ ω as three matrix-vector products.
            let a = s.rotation();
            let momentum = a * (self.bodies[i].inertia * a.tr_mul(&w));
            let h = [
                self.ws.forces.force(i),
                self.ws.forces.torque(i) - w.cross(&momentum),
            ];
            self.ws.acc[i] = self.apply_inv_mass(i, &h);
        }
        let mut rhs = std::mem::take(&mut self.ws.rhs);
        self.jacobian_times(&self.ws.acc, |r, v| rhs[r] = v - self.ws.rows[r].gamma);
        let mut lambda = std::mem::take(&mut self.ws.lambda);
        let target =
            self.settings.refinement_tolerance * rhs.iter().map(|v| v * v).sum::<f64>().sqrt();
        let start = if exact {
            SchurStart::Direct
        } else {
            SchurStart::Guess
        };
        let formed = self.solve_schur(&rhs, &mut lambda, start, target);
        let mut reaction = std::mem::take(&mut self.ws.delta);
        if !formed {
            self.inverse_mass_jacobian_transpose(&lambda, &mut reaction);
        }
        for (a, d) in self.ws.acc.iter_mut().zip(&reaction) {
            a[0] -= d[0];
            a[1] -= d[1];
        }
        self.ws.delta = reaction;
        self.ws.rhs = rhs;
        self.ws.lambda = lambda;
    }
}
