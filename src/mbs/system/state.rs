//! The state of a system as a value: everything a step depends on besides the structure and
//! the parameters. A step is a function of (structure, parameters, state); a copy of the state
//! put back into the same system (or into another system of the same mechanism and parameters)
//! makes it continue bit-identically.
use super::schur::SchurFactor;
use super::{MbsError, System};
use crate::mbs::body::{BodyState, BodyStates};
use crate::mbs::dense::PivotedCholesky;
use crate::mbs::integrator::HISTORY_SLOTS;
use crate::mbs::signal::{HeldInput, Inputs};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Position and orientation of a body: what the constraint Jacobian depends on.
pub type Pose = (Vector3<f64>, UnitQuaternion<f64>);

/// What the next steps' constraint solves depend on besides the body states: the factorisation of
/// S = Φ_q M⁻¹ Φ_qᵀ, the poses it was built at, its age in steps, the multipliers the next
/// step's first solve starts from, and the last steps' errors of the stage predictors of λ
/// ([`crate::mbs::integrator`]) that the next step's guesses extrapolate.
#[derive(Debug)]
pub struct SolverMemory {
    pub(crate) schur: SchurFactor,
    /// Whether `schur` holds a factorisation (built at `poses`).
    pub(crate) factorized: bool,
    pub(crate) poses: Vec<Pose>,
    pub(crate) age: u32,
    /// λ at the end of the last step (one per constraint row).
    pub(crate) lambda: Vec<f64>,
    /// Per stage, the errors λ − predictor of its last steps, newest first
    /// ([`crate::mbs::integrator::HISTORY_SLOTS`] vectors of one number per constraint row).
    pub(crate) history: Vec<f64>,
    /// How many of the last steps `history` holds (at most the deepest stage's), and their step.
    pub(crate) history_steps: u32,
    pub(crate) history_step: f64,
    /// A deserialized state: `schur` is to be rebuilt at `poses` when the state is restored.
    pub(crate) pending: bool,
}

impl Clone for SolverMemory {
    fn clone(&self) -> Self {
        Self {
            schur: self.schur.clone(),
            factorized: self.factorized,
            poses: self.poses.clone(),
            age: self.age,
            lambda: self.lambda.clone(),
            history: self.history.clone(),
            history_steps: self.history_steps,
            history_step: self.history_step,
            pending: self.pending,
        }
    }
    fn clone_from(&mut self, source: &Self) {
        self.schur.clone_from(&source.schur);
        self.copy_without_factor(source);
    }
}

impl SolverMemory {
    /// Everything but the factorisation (which a pending state rebuilds).
    fn copy_without_factor(&mut self, source: &Self) {
        self.factorized = source.factorized;
        self.poses.clone_from(&source.poses);
        self.age = source.age;
        self.lambda.clone_from(&source.lambda);
        self.history.clone_from(&source.history);
        self.history_steps = source.history_steps;
        self.history_step = source.history_step;
        self.pending = source.pending;
    }
}

/// The dynamic state of a [`System`]: time, body states, held inputs, the force elements'
/// continuous and discrete states, the solver memory and the last measured constraint violation.
/// [`Clone::clone_from`] reuses the allocations, so snapshots into an existing value are
/// allocation-free and cost time proportional to the state's size.
#[derive(Debug)]
pub struct SystemState {
    pub(crate) time: f64,
    pub(crate) bodies: BodyStates,
    pub(crate) inputs: Inputs,
    pub(crate) continuous: Vec<f64>,
    pub(crate) discrete: Vec<f64>,
    pub(crate) memory: SolverMemory,
    pub(crate) violation: (f64, f64),
}

impl Clone for SystemState {
    fn clone(&self) -> Self {
        Self {
            time: self.time,
            bodies: self.bodies.clone(),
            inputs: self.inputs.clone(),
            continuous: self.continuous.clone(),
            discrete: self.discrete.clone(),
            memory: self.memory.clone(),
            violation: self.violation,
        }
    }
    fn clone_from(&mut self, source: &Self) {
        self.time = source.time;
        self.bodies.clone_from(&source.bodies);
        self.inputs.clone_from(&source.inputs);
        self.continuous.clone_from(&source.continuous);
        self.discrete.clone_from(&source.discrete);
        self.memory.clone_from(&source.memory);
        self.violation = source.violation;
    }
}

/// Numbers per body in the flat form: position 3, quaternion 4, velocity 3, angular velocity 3.
const BODY_LEN: usize = 13;
/// Numbers per held input: time, value, rate, curvature.
const INPUT_LEN: usize = 4;
/// Numbers per factorisation pose: position 3, quaternion 4.
const POSE_LEN: usize = 7;

impl SystemState {
    pub(crate) fn new(
        bodies: BodyStates,
        inputs: Inputs,
        continuous: usize,
        discrete: usize,
        schur: SchurFactor,
    ) -> Self {
        let n = bodies.len();
        let constraints = schur.dim();
        Self {
            time: 0.0,
            bodies,
            inputs,
            continuous: vec![0.0; continuous],
            discrete: vec![0.0; discrete],
            memory: SolverMemory {
                schur,
                factorized: false,
                poses: Vec::with_capacity(n),
                age: 0,
                lambda: vec![0.0; constraints],
                history: vec![0.0; HISTORY_SLOTS * constraints],
                history_steps: 0,
                history_step: 0.0,
                pending: false,
            },
            violation: (0.0, 0.0),
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// The state as a flat list of numbers (for serialised FMU states): the counts (bodies,
    /// inputs, continuous and discrete element states, constraints), time, bodies, held inputs,
    /// element states, the factorisation's poses and age, λ, the stage predictors' history (its
    /// steps, their step size, its numbers), the violation. The factorisation
    /// itself is not written: restoring a state read with [`SystemState::from_values`] rebuilds
    /// it at the stored poses, bitwise the same.
    pub fn to_values(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(
            8 + BODY_LEN * self.bodies.len()
                + INPUT_LEN * self.inputs.held().len()
                + self.continuous.len()
                + self.discrete.len()
                + POSE_LEN * self.memory.poses.len()
                + self.memory.lambda.len()
                + 2
                + self.memory.history.len(),
        );
        for count in [
            self.bodies.len(),
            self.inputs.held().len(),
            self.continuous.len(),
            self.discrete.len(),
            self.memory.lambda.len(),
        ] {
            v.push(count as f64);
        }
        v.push(self.time);
        for s in self.bodies.as_slice() {
            let (r, q, u, w) = (
                s.position(),
                s.orientation(),
                s.velocity(),
                s.angular_velocity(),
            );
            v.extend_from_slice(&[
                r.x, r.y, r.z, q.w, q.i, q.j, q.k, u.x, u.y, u.z, w.x, w.y, w.z,
            ]);
        }
        for h in self.inputs.held() {
            v.extend_from_slice(&[h.t, h.value, h.rate, h.accel]);
        }
        v.extend_from_slice(&self.continuous);
        v.extend_from_slice(&self.discrete);
        let factorized = self.memory.factorized || self.memory.pending;
        v.push(if factorized { 1.0 } else { 0.0 });
        if factorized {
            for (r, q) in &self.memory.poses {
                v.extend_from_slice(&[r.x, r.y, r.z, q.w, q.i, q.j, q.k]);
            }
        }
        v.push(f64::from(self.memory.age));
        v.extend_from_slice(&self.memory.lambda);
        v.push(f64::from(self.memory.history_steps));
        v.push(self.memory.history_step);
        v.extend_from_slice(&self.memory.history);
        v.push(self.violation.0);
        v.push(self.violation.1);
        v
    }
}

/// Reads the flat form, never past its end.
struct Cursor<'a> {
    values: &'a [f64],
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [f64], MbsError> {
        if self.values.len() < n {
            return Err(MbsError::InvalidModel {
                reason: "the stored state is shorter than this mechanism's state".to_string(),
            });
        }
        let (head, rest) = self.values.split_at(n);
        self.values = rest;
        Ok(head)
    }
}

fn quaternion(q: &[f64]) -> UnitQuaternion<f64> {
    // Stored as written: renormalising would change the bits and break bit-identical restarts.
    UnitQuaternion::new_unchecked(Quaternion::new(q[0], q[1], q[2], q[3]))
}

impl SystemState {
    /// A state read back from [`SystemState::to_values`]. Its factorisation is rebuilt when it is
    /// restored into a system ([`System::restore`]), which also checks it fits the mechanism.
    pub fn from_values(values: &[f64]) -> Result<SystemState, MbsError> {
        let bad = |reason: String| MbsError::InvalidModel { reason };
        if let Some(x) = values.iter().find(|x| !x.is_finite()) {
            return Err(bad(format!(
                "the stored state holds the non-finite number {x}"
            )));
        }
        let mut c = Cursor { values };
        let mut counts = [0usize; 5];
        for (k, count) in counts.iter_mut().enumerate() {
            let x = c.take(1)?[0];
            if !(0.0..=1e7).contains(&x) || x.fract() != 0.0 {
                return Err(bad(format!("count {k} of the stored state is {x}")));
            }
            *count = x as usize;
        }
        let [nb, ni, nx, nd, nc] = counts;
        let time = c.take(1)?[0];
        let mut bodies = Vec::with_capacity(nb.min(values.len()));
        for _ in 0..nb {
            let b = c.take(BODY_LEN)?;
            bodies.push(BodyState::new(
                Vector3::new(b[0], b[1], b[2]),
                quaternion(&b[3..7]),
                Vector3::new(b[7], b[8], b[9]),
                Vector3::new(b[10], b[11], b[12]),
            ));
        }
        let mut inputs = Inputs::new(Vec::new());
        let mut held = Vec::with_capacity(ni.min(values.len()));
        for _ in 0..ni {
            let h = c.take(INPUT_LEN)?;
            held.push(HeldInput {
                t: h[0],
                value: h[1],
                rate: h[2],
                accel: h[3],
            });
        }
        inputs.set_all_held(held);
        let continuous = c.take(nx)?.to_vec();
        let discrete = c.take(nd)?.to_vec();
        let factorized = match c.take(1)?[0] {
            0.0 => false,
            1.0 => true,
            other => {
                return Err(bad(format!(
                    "factorisation flag {other} is neither 0 nor 1"
                )));
            }
        };
        let mut poses = Vec::new();
        if factorized {
            for _ in 0..nb {
                let p = c.take(POSE_LEN)?;
                poses.push((Vector3::new(p[0], p[1], p[2]), quaternion(&p[3..7])));
            }
        }
        let age = c.take(1)?[0];
        if !(0.0..=f64::from(u32::MAX)).contains(&age) || age.fract() != 0.0 {
            return Err(bad(format!("factorisation age {age} is not a step count")));
        }
        let lambda = c.take(nc)?.to_vec();
        let history_steps = c.take(1)?[0];
        if !(0.0..=f64::from(u32::MAX)).contains(&history_steps) || history_steps.fract() != 0.0 {
            return Err(bad(format!(
                "stage predictor history of {history_steps} steps is not a step count"
            )));
        }
        let history_step = c.take(1)?[0];
        let history = c.take(HISTORY_SLOTS * nc)?.to_vec();
        let v = c.take(2)?;
        if !c.values.is_empty() {
            return Err(bad(format!(
                "the stored state has {} numbers too many",
                c.values.len()
            )));
        }
        Ok(SystemState {
            time,
            bodies: BodyStates::new(bodies),
            inputs,
            continuous,
            discrete,
            memory: SolverMemory {
                // A placeholder of the right size: restoring rebuilds the system's own factor.
                schur: SchurFactor::Dense(PivotedCholesky::new(nc, 0.0)),
                factorized: false,
                poses,
                age: age as u32,
                lambda,
                history,
                history_steps: history_steps as u32,
                history_step,
                pending: factorized,
            },
            violation: (v[0], v[1]),
        })
    }
}

impl System {
    /// A copy of the current state.
    pub fn snapshot(&self) -> SystemState {
        self.state.clone()
    }

    /// Copies the current state into `into` without allocating (when `into` came from this system).
    pub fn snapshot_into(&self, into: &mut SystemState) {
        into.clone_from(&self.state);
    }

    /// Copies the current state into `into` except the factorisation itself, which restoring
    /// `into` rebuilds at the stored poses (bitwise the same): the cheap backup of a step that
    /// may have to be rolled back. `into` must come from this system.
    pub fn backup_into(&self, into: &mut SystemState) {
        let (s, m) = (&self.state, &self.state.memory);
        into.time = s.time;
        into.bodies.clone_from(&s.bodies);
        into.inputs.clone_from(&s.inputs);
        into.continuous.clone_from(&s.continuous);
        into.discrete.clone_from(&s.discrete);
        into.violation = s.violation;
        into.memory.factorized = false;
        into.memory.pending = m.factorized || m.pending;
        into.memory.poses.clone_from(&m.poses);
        into.memory.age = m.age;
        into.memory.lambda.clone_from(&m.lambda);
        into.memory.history.clone_from(&m.history);
        into.memory.history_steps = m.history_steps;
        into.memory.history_step = m.history_step;
    }

    /// The current state.
    pub fn state(&self) -> &SystemState {
        &self.state
    }

    /// Puts a state back: afterwards the system continues exactly as the one the state came from.
    /// The state must come from a system of the same mechanism (same bodies, inputs, elements and
    /// constraints); restoring into an equal-shaped state allocates nothing.
    pub fn restore(&mut self, state: &SystemState) -> Result<(), MbsError> {
        let s = &mut self.state;
        let compatible = state.bodies.len() == s.bodies.len()
            && state.inputs.held().len() == s.inputs.held().len()
            && state.continuous.len() == s.continuous.len()
            && state.discrete.len() == s.discrete.len()
            && state.memory.lambda.len() == s.memory.lambda.len()
            && state.memory.history.len() == s.memory.history.len()
            && state.memory.schur.dim() == s.memory.schur.dim()
            && (state.memory.poses.is_empty() || state.memory.poses.len() == s.bodies.len());
        if !compatible {
            return Err(MbsError::InvalidModel {
                reason: "the state belongs to another mechanism".to_string(),
            });
        }
        s.time = state.time;
        s.bodies.clone_from(&state.bodies);
        s.inputs.held_mut().copy_from_slice(state.inputs.held());
        s.continuous.copy_from_slice(&state.continuous);
        s.discrete.copy_from_slice(&state.discrete);
        if state.memory.pending {
            s.memory.copy_without_factor(&state.memory);
        } else {
            s.memory.clone_from(&state.memory);
        }
        s.violation = state.violation;
        if s.memory.pending {
            // Rebuild the factorisation at the stored poses: the same operations on the same
            // numbers as when it was first built.
            let age = s.memory.age;
            let current = s.bodies.clone();
            let poses = s.memory.poses.clone();
            for (i, &(r, q)) in poses.iter().enumerate() {
                let b = self.state.bodies.body_mut(i);
                b.set_position(r);
                b.set_orientation(q);
            }
            self.evaluate_rows();
            self.update_inverse_inertia();
            self.factorize_schur();
            self.state.bodies = current;
            self.state.memory.age = age;
            self.state.memory.pending = false;
        }
        Ok(())
    }
}
