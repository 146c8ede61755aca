//! The stepping code: one Runge-Kutta step of a [`System`] with a [`Tableau`] (stages, stage
//! combinations, the implicit stages of stiff element states), then the constraint projection
//! and the elements' discrete updates.
use super::implicit::{MAX_STIFF_STATES, StiffRhs, solve_stage};
use super::tableau::{ARK3, MAX_STAGES, RK4, Tableau};
use crate::mbs::body::BodyState;
use crate::mbs::force::{ElementState, ForceContext, ForceElement};
use crate::mbs::system::{IntegratorChoice, MbsError, System};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Time derivative of one body state in a stage.
#[derive(Debug, Clone, Copy)]
struct Rate {
    velocity: Vector3<f64>,
    orientation: Quaternion<f64>,
    acceleration: Vector3<f64>,
    angular_acceleration: Vector3<f64>,
}

impl Default for Rate {
    fn default() -> Self {
        Self {
            velocity: Vector3::zeros(),
            orientation: Quaternion::new(0.0, 0.0, 0.0, 0.0),
            acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}

/// Preallocated stage storage of a step (scratch: a step overwrites all of it before use).
#[derive(Debug, Clone)]
pub struct StageStorage {
    start: Vec<BodyState>,
    body_rates: [Vec<Rate>; MAX_STAGES],
    start_continuous: Vec<f64>,
    element_rates: [Vec<f64>; MAX_STAGES],
    /// The explicit part of the current implicit stage equation, z_n + h Σ_{j<i} a^I_ij g_j.
    stage_rhs: Vec<f64>,
    /// The current stage's predictor of λ (see [`super::guess`]).
    pub(super) predictor: Vec<f64>,
}

impl StageStorage {
    pub fn new(bodies: &[BodyState], continuous: usize, constraints: usize) -> Self {
        let n = bodies.len();
        Self {
            start: bodies.to_vec(),
            body_rates: std::array::from_fn(|_| vec![Rate::default(); n]),
            start_continuous: vec![0.0; continuous],
            element_rates: std::array::from_fn(|_| vec![0.0; continuous]),
            stage_rhs: vec![0.0; continuous],
            predictor: vec![0.0; constraints],
        }
    }
}

/// One stiff element's stage right-hand side at a fixed body state.
struct ElementStage<'a> {
    element: &'a dyn ForceElement,
    ctx: &'a ForceContext<'a>,
    discrete: &'a [f64],
}

impl StiffRhs for ElementStage<'_> {
    fn dim(&self) -> usize {
        self.element.layout().continuous
    }
    fn rates(&self, z: &[f64], out: &mut [f64]) {
        let own = ElementState {
            continuous: z,
            discrete: self.discrete,
        };
        self.element.rates(self.ctx, own, out);
    }
    fn jacobian(&self, z: &[f64], out: &mut [f64]) {
        let own = ElementState {
            continuous: z,
            discrete: self.discrete,
        };
        self.element.rate_jacobian(self.ctx, own, out);
    }
    fn tolerance(&self, k: usize) -> f64 {
        self.element.state_tolerance(k)
    }
}

impl System {
    /// The tableau [`System::step`] uses with the current settings and elements.
    pub fn tableau(&self) -> Result<&'static Tableau, MbsError> {
        match (self.settings.integrator, self.has_stiff_states()) {
            (IntegratorChoice::Auto, false) | (IntegratorChoice::Rk4, false) => Ok(&RK4),
            (IntegratorChoice::Auto, true) | (IntegratorChoice::Ark3, _) => Ok(&ARK3),
            (IntegratorChoice::Rk4, true) => Err(MbsError::InvalidModel {
                reason: "RK4 cannot integrate stiff element states; use the ARK3 pair".to_string(),
            }),
        }
    }

    /// Stage `i`'s derivatives at the current (stage) state. Only the first stage of a step may
    /// factorise S, when the factorisation is due (see
    /// [`crate::mbs::system::Settings::refactorization_interval`]). The refinement of a stage
    /// starts from its predictor (the first stage: λ at the end of the last step; the others: λ
    /// of the previous stage extrapolated linearly in time through the first stage's λ, for RK4
    /// λ(t + h) ≈ 2 λ(t + h/2) − λ(t)) plus the predictor's error extrapolated from the last
    /// steps ([`super::guess`]).
    fn stage_rates(&mut self, tableau: &Tableau, i: usize, h: f64) {
        if i == 0 {
            self.ws.lambda.copy_from_slice(&self.state.memory.lambda);
        } else {
            let (c0, c1, c) = (tableau.c[0], tableau.c[i - 1], tableau.c[i]);
            if c1 > c0 && c != c1 {
                let f = (c - c1) / (c1 - c0);
                for (l, l0) in self.ws.lambda.iter_mut().zip(&self.ws.lambda_start) {
                    *l += f * (*l - l0);
                }
            }
        }
        self.guess_lambda(i);
        self.dynamics(i == 0);
        self.record_guess_error(i);
        if i == 0 {
            self.ws.lambda_start.copy_from_slice(&self.ws.lambda);
        }
        for b in 0..self.bodies.len() {
            let s = self.state.bodies.body(b);
            let w = s.angular_velocity();
            self.ws.stages.body_rates[i][b] = Rate {
                velocity: s.velocity(),
                orientation: Quaternion::from_imag(0.5 * w) * s.orientation().into_inner(),
                acceleration: self.ws.acc[b][0],
                angular_acceleration: self.ws.acc[b][1],
            };
        }
        if self.state.continuous.is_empty() {
            return;
        }
        let mut rates = std::mem::take(&mut self.ws.stages.element_rates[i]);
        self.element_rates(&mut rates);
        // Stiff states: the stage derivative follows from the stage equation itself,
        // (z_i − r_i) / (h a^I_ii), which keeps Newton's remaining error out of the next stages.
        if let Some(implicit) = &tableau.implicit {
            let gamma = implicit.a[i][i];
            if gamma != 0.0 {
                for slot in self.slots.iter().filter(|s| s.stiff) {
                    for k in slot.continuous.clone() {
                        rates[k] =
                            (self.state.continuous[k] - self.ws.stages.stage_rhs[k]) / (h * gamma);
                    }
                }
            }
        }
        self.ws.stages.element_rates[i] = rates;
    }

    /// Sets the bodies and the non-stiff element states to start + h Σ_j coefficient_j k_j.
    fn combine_explicit(&mut self, coefficients: &[f64], stiff_too: bool, h: f64) {
        let stages = &self.ws.stages;
        for b in 0..self.bodies.len() {
            let s0 = &stages.start[b];
            let (mut r, mut q, mut v, mut w) = (
                s0.position(),
                s0.orientation().into_inner(),
                s0.velocity(),
                s0.angular_velocity(),
            );
            for (j, &a) in coefficients.iter().enumerate() {
                if a == 0.0 {
                    continue;
                }
                let c = a * h;
                let rate = &stages.body_rates[j][b];
                r += c * rate.velocity;
                q += rate.orientation * c;
                v += c * rate.acceleration;
                w += c * rate.angular_acceleration;
            }
            *self.state.bodies.body_mut(b) =
                BodyState::new(r, UnitQuaternion::new_normalize(q), v, w);
        }
        for slot in self.slots.iter().filter(|s| stiff_too || !s.stiff) {
            for k in slot.continuous.clone() {
                let mut x = stages.start_continuous[k];
                for (j, &a) in coefficients.iter().enumerate() {
                    if a != 0.0 {
                        x += a * h * stages.element_rates[j][k];
                    }
                }
                self.state.continuous[k] = x;
            }
        }
    }

    /// Solves the implicit stage equations of the stiff elements at the current stage body state.
    fn implicit_stage(&mut self, coefficients: &[f64], gamma: f64, h: f64) -> Result<(), MbsError> {
        let ctx = ForceContext {
            states: &self.state.bodies,
            time: self.state.time,
            inputs: &self.state.inputs,
            bodies: &self.bodies,
        };
        let stages = &mut self.ws.stages;
        for (f, slot) in self.forces.iter().zip(&self.slots) {
            if !slot.stiff || slot.continuous.is_empty() {
                continue;
            }
            let range = slot.continuous.clone();
            for k in range.clone() {
                let mut r = stages.start_continuous[k];
                for (j, &a) in coefficients.iter().enumerate() {
                    if a != 0.0 {
                        r += a * h * stages.element_rates[j][k];
                    }
                }
                stages.stage_rhs[k] = r;
            }
            let stage = ElementStage {
                element: f.as_ref(),
                ctx: &ctx,
                discrete: &self.state.discrete[slot.discrete.clone()],
            };
            let mut z = [0.0; MAX_STIFF_STATES];
            let n = range.len();
            // Start Newton from the previous stage's value.
            z[..n].copy_from_slice(&self.state.continuous[range.clone()]);
            let iterations = solve_stage(
                &stage,
                &stages.stage_rhs[range.clone()],
                h * gamma,
                &mut z[..n],
                self.settings.max_element_iterations,
            )
            .map_err(|e| MbsError::ElementSolveFailed {
                element: f.name().to_string(),
                time: self.state.time,
                residual: e.residual,
            })?;
            self.ws.stats.element_iterations += iterations as u64;
            self.state.continuous[range].copy_from_slice(&z[..n]);
        }
        Ok(())
    }

    /// One step from t to t + h with the tableau of [`Self::tableau`], then the constraint
    /// projection and the discrete updates of the elements. Allocation-free.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), MbsError> {
        let tableau = self.tableau()?;
        self.ws
            .stages
            .start
            .copy_from_slice(self.state.bodies.as_slice());
        self.ws
            .stages
            .start_continuous
            .copy_from_slice(&self.state.continuous);
        self.begin_guesses(h);
        for i in 0..tableau.stages {
            self.state.time = t + tableau.c[i] * h;
            if i > 0 {
                self.combine_explicit(&tableau.a[i][..i], false, h);
                if let Some(implicit) = &tableau.implicit {
                    self.implicit_stage(&implicit.a[i][..i], implicit.a[i][i], h)?;
                }
                // Near a singular position the stage state goes onto the constraint manifold
                // first (see `Settings::singular_pivot_ratio`).
                if self.near_singular() {
                    self.project_with_stored_factorization()?;
                }
            }
            self.stage_rates(tableau, i, h);
        }
        self.end_guesses();
        self.state.memory.lambda.copy_from_slice(&self.ws.lambda);
        self.state.time = t + h;
        self.combine_explicit(&tableau.b[..tableau.stages], false, h);
        if let Some(implicit) = &tableau.implicit {
            let b = &implicit.b[..tableau.stages];
            let stages = &self.ws.stages;
            for slot in self.slots.iter().filter(|s| s.stiff) {
                for k in slot.continuous.clone() {
                    let mut x = stages.start_continuous[k];
                    for (j, &bj) in b.iter().enumerate() {
                        x += bj * h * stages.element_rates[j][k];
                    }
                    self.state.continuous[k] = x;
                }
            }
        }
        let finite = self.state.bodies.as_slice().iter().all(|s| {
            s.position()
                .iter()
                .chain(s.velocity().iter())
                .chain(s.angular_velocity().iter())
                .all(|x| x.is_finite())
        }) && self.state.continuous.iter().all(|x| x.is_finite());
        if !finite {
            return Err(MbsError::NonFinite {
                time: self.state.time,
            });
        }
        self.state.memory.age = self.state.memory.age.saturating_add(1);
        self.project_with_stored_factorization()?;
        self.update_discrete();
        Ok(())
    }

    /// The elements' discrete updates at the end of a step.
    fn update_discrete(&mut self) {
        if self.state.discrete.is_empty() {
            return;
        }
        let ctx = ForceContext {
            states: &self.state.bodies,
            time: self.state.time,
            inputs: &self.state.inputs,
            bodies: &self.bodies,
        };
        for (f, slot) in self.forces.iter().zip(&self.slots) {
            if !slot.discrete.is_empty() {
                f.update_discrete(
                    &ctx,
                    &self.state.continuous[slot.continuous.clone()],
                    &mut self.state.discrete[slot.discrete.clone()],
                );
            }
        }
    }

    /// Advances by a communication interval `dt` in equal substeps no longer than `max_step`.
    pub fn advance(&mut self, dt: f64, max_step: f64) -> Result<(), MbsError> {
        if !(max_step > 0.0 && max_step.is_finite() && dt >= 0.0 && dt.is_finite()) {
            return Err(MbsError::InvalidModel {
                reason: format!(
                    "cannot advance by {dt} s in steps of at most {max_step} s (both must be \
                     finite, the step positive)"
                ),
            });
        }
        let n = ((dt / max_step) - 1e-9).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        let t0 = self.state.time;
        for k in 0..n {
            self.step(t0 + k as f64 * h, h)?;
        }
        self.state.time = t0 + dt;
        Ok(())
    }
}
