//! Projection onto the constraint manifold: positions onto Φ = 0 and velocities onto Φ_q v = ν
//! by mass-weighted minimum-norm corrections M⁻¹ Φ_qᵀ S⁻¹ r.
use super::schur::SchurStart;
use super::{MbsError, System};
use crate::mbs::body::BodyState;
use nalgebra::{UnitQuaternion, Vector3};

impl System {
    /// Velocity constraint residual Φ_q v − ν into `ws.rhs`; returns its norm.
    pub(crate) fn velocity_residual(&mut self) -> f64 {
        let mut sum = 0.0;
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = &self.ws.rows[r];
                let s1 = b1.map_or(0.0, |b| {
                    let s = self.state.bodies.body(b);
                    row.jac1[0].dot(&s.velocity()) + row.jac1[1].dot(&s.angular_velocity())
                });
                let s2 = b2.map_or(0.0, |b| {
                    let s = self.state.bodies.body(b);
                    row.jac2[0].dot(&s.velocity()) + row.jac2[1].dot(&s.angular_velocity())
                });
                let res = s1 + s2 - row.nu;
                self.ws.rhs[r] = res;
                sum += res * res;
            }
        }
        sum.sqrt()
    }

    pub(crate) fn position_residual(&self) -> f64 {
        self.ws
            .rows
            .iter()
            .map(|r| r.phi * r.phi)
            .sum::<f64>()
            .sqrt()
    }

    /// Moves a body by a translation and a small global rotation vector.
    pub(crate) fn displace(state: &mut BodyState, dr: Vector3<f64>, dtheta: Vector3<f64>) {
        state.set_position(state.position() + dr);
        state.set_orientation(UnitQuaternion::from_scaled_axis(dtheta) * state.orientation());
    }

    /// Projects positions onto Φ = 0 and velocities onto Φ_q v = ν (mass-weighted minimum-norm
    /// corrections), and records the remaining violation.
    pub fn project(&mut self) -> Result<(), MbsError> {
        self.evaluate_rows();
        self.update_inverse_inertia();
        self.ensure_factorization(true);
        self.project_with_stored_factorization()
    }

    /// [`Self::project`] with the factorisation of a nearby state (see [`Self::solve_schur`]).
    pub(crate) fn project_with_stored_factorization(&mut self) -> Result<(), MbsError> {
        let tol = self.settings.projection_tolerance;
        let mut iterations = 0;
        // Near a singular position |Φ| ≤ tol is not enough: Φ grows only like s x + x² with the
        // distance x along the near-null direction (s the vanishing singular value), so it
        // leaves the state up to tol / s or √tol off the manifold, and that offset, not the
        // step, set the error's floor through the crossings. There the Newton iteration also
        // goes on until its last correction moved the bodies by at most tol (metres and
        // radians), or until the iterations run out with |Φ| ≤ tol.
        let mut moved = f64::INFINITY;
        loop {
            self.evaluate_rows();
            let residual = self.position_residual();
            let settled = moved <= tol
                || iterations == self.settings.max_projection_iterations
                || !self.near_singular();
            if residual <= tol && settled {
                break;
            }
            if iterations == self.settings.max_projection_iterations || !residual.is_finite() {
                return Err(MbsError::ProjectionFailed {
                    time: self.state.time,
                    residual,
                    iterations,
                });
            }
            iterations += 1;
            self.update_inverse_inertia();
            if self.near_singular() {
                self.ensure_factorization(false);
            }
            for (r, row) in self.ws.rows.iter().enumerate() {
                self.ws.rhs[r] = row.phi;
            }
            self.correct(SchurStart::Cold, |s, d| Self::displace(s, -d[0], -d[1]));
            // `correct` leaves the correction M⁻¹ Φ_qᵀ S⁻¹ Φ it applied in `ws.delta`.
            moved = self
                .ws
                .delta
                .iter()
                .map(|d| d[0].norm_squared() + d[1].norm_squared())
                .sum::<f64>()
                .sqrt();
        }
        let residual_pos = self.position_residual();
        // Velocity corrections with unrefined solves, each checked by the velocity residual the
        // violation report needs anyway: one pass usually suffices (two to three digits each).
        // If a few passes do not (an old factorisation on a fast mechanism), a refined solve,
        // which refactorises when refinement stalls, finishes the job.
        const DIRECT_PASSES: usize = 3;
        let mut residual_vel = self.velocity_residual();
        if residual_vel > tol {
            self.update_inverse_inertia();
            if self.near_singular() {
                self.ensure_factorization(false);
            }
        }
        let mut passes = 0;
        while residual_vel > tol && passes <= DIRECT_PASSES {
            let start = if passes < DIRECT_PASSES {
                SchurStart::Direct
            } else {
                SchurStart::Cold
            };
            passes += 1;
            self.correct(start, |s, d| {
                s.set_velocity(s.velocity() - d[0]);
                s.set_angular_velocity(s.angular_velocity() - d[1]);
            });
            residual_vel = self.velocity_residual();
        }
        self.state.violation = (residual_pos, residual_vel);
        Ok(())
    }

    /// Applies `apply(state, M⁻¹ Φ_qᵀ S⁻¹ rhs)` to every body (`ws.rhs` holds rhs), S⁻¹ rhs
    /// solved from `start`.
    pub(crate) fn correct(
        &mut self,
        start: SchurStart,
        apply: impl Fn(&mut BodyState, &[Vector3<f64>; 2]),
    ) {
        let rhs = std::mem::take(&mut self.ws.rhs);
        let mut multiplier = std::mem::take(&mut self.ws.correction);
        // The correction only has to bring the residual well below the projection tolerance.
        let target = 1e-2 * self.settings.projection_tolerance;
        let formed = self.solve_schur(&rhs, &mut multiplier, start, target);
        let mut delta = std::mem::take(&mut self.ws.delta);
        if !formed {
            self.inverse_mass_jacobian_transpose(&multiplier, &mut delta);
        }
        for (i, d) in delta.iter().enumerate() {
            apply(self.state.bodies.body_mut(i), d);
        }
        self.ws.delta = delta;
        self.ws.rhs = rhs;
        self.ws.correction = multiplier;
    }

    /// Recomputes the constraint violation norms at the current state.
    pub fn update_violation(&mut self) {
        self.evaluate_rows();
        self.state.violation = (self.position_residual(), self.velocity_residual());
    }
}
