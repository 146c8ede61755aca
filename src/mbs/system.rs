//! The multibody system: equations of motion, assembly, static equilibrium and integration.
use crate::mbs::body::{BodyRef, BodyState, BodyStates, Marker, RigidBody};
use crate::mbs::dense::PivotedCholesky;
use crate::mbs::force::{ElementMeasure, ForceContext, ForceElement, GeneralizedForces};
use crate::mbs::joint::{Joint, JointReaction, Row};
use crate::mbs::signal::Inputs;
use nalgebra::{DMatrix, DVector, Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::fmt;
use std::ops::Range;

/// Errors of the multibody engine; each carries the numbers needed to diagnose it.
#[derive(Debug, Clone, PartialEq)]
pub enum MbsError {
    /// Newton on Φ(q) = 0 did not converge.
    AssemblyFailed { residual: f64, iterations: usize },
    /// Newton on the static equilibrium did not converge (`residual`: largest force/constraint residual).
    EquilibriumFailed { residual: f64, iterations: usize },
    /// Position projection after a step did not reach the tolerance.
    ProjectionFailed {
        time: f64,
        residual: f64,
        iterations: usize,
    },
    /// The state became NaN or infinite.
    NonFinite { time: f64 },
    /// The model is inconsistent (e.g. a joint connecting a body to itself).
    InvalidModel { reason: String },
}

impl fmt::Display for MbsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MbsError::AssemblyFailed {
                residual,
                iterations,
            } => {
                write!(
                    f,
                    "assembly failed: |Φ| = {residual:e} after {iterations} Newton iterations"
                )
            }
            MbsError::EquilibriumFailed {
                residual,
                iterations,
            } => {
                write!(
                    f,
                    "static equilibrium failed: residual {residual:e} after {iterations} Newton iterations"
                )
            }
            MbsError::ProjectionFailed {
                time,
                residual,
                iterations,
            } => {
                write!(
                    f,
                    "constraint projection failed at t = {time}: |Φ| = {residual:e} after {iterations} iterations"
                )
            }
            MbsError::NonFinite { time } => write!(f, "state became non-finite at t = {time}"),
            MbsError::InvalidModel { reason } => write!(f, "invalid model: {reason}"),
        }
    }
}

impl std::error::Error for MbsError {}

/// Definition of a mechanism before it is turned into a [`System`].
#[derive(Default)]
pub struct Model {
    pub bodies: Vec<RigidBody>,
    /// Initial (design) state of every body; markers are defined relative to it.
    pub initial: Vec<BodyState>,
    pub joints: Vec<Joint>,
    pub forces: Vec<Box<dyn ForceElement>>,
    /// Names of the external inputs ([`Inputs`]).
    pub inputs: Vec<String>,
}

impl Model {
    pub fn add_body(&mut self, body: RigidBody, state: BodyState) -> BodyRef {
        self.bodies.push(body);
        self.initial.push(state);
        BodyRef::Body(self.bodies.len() - 1)
    }
    /// Marker at a global design point with global design axes `axes` (columns), fixed to `body`.
    pub fn marker(&self, body: BodyRef, point: Vector3<f64>, axes: Matrix3<f64>) -> Marker {
        match body {
            BodyRef::Ground => Marker {
                body,
                point,
                frame: axes,
            },
            BodyRef::Body(i) => {
                let s = &self.initial[i];
                let at = s.rotation().transpose();
                Marker {
                    body,
                    point: at * (point - s.position()),
                    frame: at * axes,
                }
            }
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Position and velocity constraint tolerance of the projection (2-norm).
    pub projection_tolerance: f64,
    pub max_projection_iterations: usize,
    /// Relative pivot tolerance of the rank-revealing Schur factorisation.
    pub rank_tolerance: f64,
    /// Relative residual |b − S x| / |b| at which iterative refinement of the acceleration solve
    /// stops. The error it leaves in λ moves the accelerations only along the constraint
    /// normals M⁻¹Φ_qᵀ, the directions the projection corrects after the step; λ and the
    /// reactions keep eight digits.
    pub refinement_tolerance: f64,
    /// Refinement sweeps before S is refactorised at the current state.
    pub max_refinements: usize,
    /// Steps one factorisation of S serves before the next dynamics evaluation rebuilds it at the
    /// current poses (1: every step). Refinement keeps every solve exact to
    /// `refinement_tolerance` whatever the factorisation's age; an older one costs sweeps.
    pub refactorization_interval: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            projection_tolerance: 1e-10,
            max_projection_iterations: 10,
            rank_tolerance: 1e-10,
            refinement_tolerance: 1e-8,
            max_refinements: 6,
            refactorization_interval: 4,
        }
    }
}

/// How a Schur solve starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SchurStart {
    /// Direct solve only: exact when the factorisation belongs to the current poses; otherwise
    /// the caller measures what the solution achieves (the velocity projection does).
    Direct,
    /// Direct solve with a factorisation from a nearby state, then refinement.
    Cold,
    /// `x` holds an initial guess (λ of an earlier RK stage), then refinement.
    Guess,
}

/// Work counters of the Schur solves since the system was built.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Factorisations of S (one per step, plus projections and refactorisations).
    pub factorizations: u64,
    /// Iterative-refinement sweeps with a factorisation from a nearby state.
    pub refinements: u64,
    /// Solves whose refinement stalled and that refactorised S.
    pub refactorizations: u64,
}

/// Position and orientation of a body: what the constraint Jacobian depends on.
pub type Pose = (Vector3<f64>, UnitQuaternion<f64>);

/// What the next steps' solves depend on besides the body states: the factorisation of S (the
/// poses it was built at, its age) and the multipliers the next step's first solve starts from.
/// Part of a restartable state: with it, [`System::restore_solver_memory`] makes a copy of the
/// system continue bit-identically.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverMemory {
    /// None before the first factorisation.
    pub factorized_poses: Option<Vec<Pose>>,
    pub steps_since_factorization: u32,
    /// λ at the end of the last step (one per constraint row).
    pub lambda: Vec<f64>,
}

/// Time derivative of one body state in an RK stage.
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

/// Preallocated per-step storage (nothing in `step` allocates).
struct Workspace {
    forces: GeneralizedForces,
    rows: Vec<Row>,
    /// Per body: 1/m and the global inverse inertia A J'⁻¹ Aᵀ.
    inv_mass: Vec<f64>,
    inv_inertia: Vec<Matrix3<f64>>,
    /// Per row: M⁻¹ Φ_qᵀ for the two bodies.
    w1: Vec<[Vector3<f64>; 2]>,
    w2: Vec<[Vector3<f64>; 2]>,
    schur: PivotedCholesky,
    /// Body poses the factorisation was built at (None: not built yet). Φ_q, hence S, depends on
    /// the poses only (time and inputs enter Φ, ν and γ): a solve at exactly these poses is direct.
    factorized_poses: Option<Vec<Pose>>,
    /// Steps taken since the factorisation was built.
    steps_since_factorization: u32,
    /// λ of the last stage of the last step: the start of solves with an older factorisation
    /// outside a step (the next step's first stage, the outputs), which then depend on the state
    /// and this memory only, not on what else the workspace last solved.
    lambda_carry: Vec<f64>,
    rhs: Vec<f64>,
    lambda: Vec<f64>,
    /// λ of the first stage of the current step.
    lambda_start: Vec<f64>,
    /// Multipliers of a projection correction, and the residual of a refined solve.
    correction: Vec<f64>,
    residual: Vec<f64>,
    /// Per body: M⁻¹ h, then the accelerations (linear, angular).
    acc: Vec<[Vector3<f64>; 2]>,
    /// Per body: M⁻¹ Φ_qᵀ x of a solve or correction.
    delta: Vec<[Vector3<f64>; 2]>,
    stats: SolverStats,
    start: Vec<BodyState>,
    rates: [Vec<Rate>; 4],
}

/// A mechanism ready to simulate.
pub struct System {
    bodies: Vec<RigidBody>,
    inv_inertia_body: Vec<Matrix3<f64>>,
    joints: Vec<Joint>,
    joint_rows: Vec<Range<usize>>,
    forces: Vec<Box<dyn ForceElement>>,
    inputs: Inputs,
    pub settings: Settings,
    time: f64,
    states: BodyStates,
    violation: (f64, f64),
    ws: Workspace,
}

fn dot6(a: &[Vector3<f64>; 2], b: &[Vector3<f64>; 2]) -> f64 {
    a[0].dot(&b[0]) + a[1].dot(&b[1])
}

impl System {
    pub fn new(model: Model) -> Result<Self, MbsError> {
        let n = model.bodies.len();
        let mut inv_inertia_body = Vec::with_capacity(n);
        for b in &model.bodies {
            let inv = b.inertia.try_inverse().filter(|_| b.mass > 0.0);
            inv_inertia_body.push(inv.ok_or_else(|| MbsError::InvalidModel {
                reason: format!(
                    "body '{}' needs a positive mass and an invertible inertia",
                    b.name
                ),
            })?);
        }
        let mut joint_rows = Vec::with_capacity(model.joints.len());
        let mut nc = 0;
        for j in &model.joints {
            let (b1, b2) = (j.marker1.body, j.marker2.body);
            if b1 == b2 {
                return Err(MbsError::InvalidModel {
                    reason: format!("joint '{}' connects a body to itself", j.name),
                });
            }
            for b in [b1, b2].into_iter().filter_map(BodyRef::index) {
                if b >= n {
                    return Err(MbsError::InvalidModel {
                        reason: format!("joint '{}' refers to body {b}", j.name),
                    });
                }
            }
            joint_rows.push(nc..nc + j.kind.equations());
            nc += j.kind.equations();
        }
        let ws = Workspace {
            forces: GeneralizedForces::new(n),
            rows: vec![Row::default(); nc],
            inv_mass: model.bodies.iter().map(|b| 1.0 / b.mass).collect(),
            inv_inertia: vec![Matrix3::zeros(); n],
            w1: vec![[Vector3::zeros(); 2]; nc],
            w2: vec![[Vector3::zeros(); 2]; nc],
            schur: PivotedCholesky::new(nc, Settings::default().rank_tolerance),
            factorized_poses: None,
            steps_since_factorization: 0,
            lambda_carry: vec![0.0; nc],
            rhs: vec![0.0; nc],
            lambda: vec![0.0; nc],
            lambda_start: vec![0.0; nc],
            correction: vec![0.0; nc],
            residual: vec![0.0; nc],
            acc: vec![[Vector3::zeros(); 2]; n],
            delta: vec![[Vector3::zeros(); 2]; n],
            stats: SolverStats::default(),
            start: model.initial.clone(),
            rates: std::array::from_fn(|_| vec![Rate::default(); n]),
        };
        Ok(Self {
            bodies: model.bodies,
            inv_inertia_body,
            joints: model.joints,
            joint_rows,
            forces: model.forces,
            inputs: Inputs::new(model.inputs),
            settings: Settings::default(),
            time: 0.0,
            states: BodyStates::new(model.initial),
            violation: (0.0, 0.0),
            ws,
        })
    }

    // ----- accessors -----

    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
    }
    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    pub fn force_elements(&self) -> &[Box<dyn ForceElement>] {
        &self.forces
    }
    pub fn force_index(&self, name: &str) -> Option<usize> {
        self.forces.iter().position(|f| f.name() == name)
    }
    /// Adds a force element (e.g. from another module) to the running system.
    pub fn add_force(&mut self, element: Box<dyn ForceElement>) -> usize {
        self.forces.push(element);
        self.forces.len() - 1
    }
    pub fn states(&self) -> &BodyStates {
        &self.states
    }
    pub fn states_mut(&mut self) -> &mut BodyStates {
        &mut self.states
    }
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    pub fn inputs_mut(&mut self) -> &mut Inputs {
        &mut self.inputs
    }
    pub fn constraint_count(&self) -> usize {
        self.ws.rows.len()
    }
    /// Position and velocity constraint violation norms after the last step, projection or
    /// [`Self::update_violation`].
    pub fn violation(&self) -> (f64, f64) {
        self.violation
    }
    pub fn solver_stats(&self) -> SolverStats {
        self.ws.stats
    }
    /// Lagrange multipliers from the last dynamics evaluation.
    pub fn lambda(&self) -> &[f64] {
        &self.ws.lambda
    }
    /// Accelerations (linear, angular; global) of a body from the last dynamics evaluation.
    pub fn acceleration(&self, body: usize) -> [Vector3<f64>; 2] {
        self.ws.acc[body]
    }
    fn context(&self) -> ForceContext<'_> {
        ForceContext {
            states: &self.states,
            time: self.time,
            inputs: &self.inputs,
            bodies: &self.bodies,
        }
    }
    /// Output measure of force element `index` at the current state.
    pub fn measure(&self, index: usize) -> Option<ElementMeasure> {
        self.forces[index].measure(&self.context())
    }

    // ----- kernels -----

    fn evaluate_applied_forces(&mut self) {
        self.ws.forces.clear();
        let ctx = ForceContext {
            states: &self.states,
            time: self.time,
            inputs: &self.inputs,
            bodies: &self.bodies,
        };
        for f in &self.forces {
            f.apply(&ctx, &mut self.ws.forces);
        }
    }

    fn evaluate_rows(&mut self) {
        for (joint, range) in self.joints.iter().zip(&self.joint_rows) {
            joint.evaluate(
                &self.states,
                self.time,
                &self.inputs,
                &mut self.ws.rows[range.clone()],
            );
        }
    }

    fn row_bodies(&self, j: usize) -> (Option<usize>, Option<usize>) {
        (
            self.joints[j].marker1.body.index(),
            self.joints[j].marker2.body.index(),
        )
    }

    /// M⁻¹ times a generalized vector of one body.
    fn apply_inv_mass(&self, body: usize, v: &[Vector3<f64>; 2]) -> [Vector3<f64>; 2] {
        [
            self.ws.inv_mass[body] * v[0],
            self.ws.inv_inertia[body] * v[1],
        ]
    }

    /// Global inverse inertia A J'⁻¹ Aᵀ of every body at its current orientation.
    fn update_inverse_inertia(&mut self) {
        for (i, s) in self.states.as_slice().iter().enumerate() {
            let a = s.rotation();
            self.ws.inv_inertia[i] = a * self.inv_inertia_body[i] * a.transpose();
        }
    }

    /// Builds and factorises S = Φ_q M⁻¹ Φ_qᵀ from the current rows and inverse inertias.
    fn factorize_schur(&mut self) {
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = self.ws.rows[r];
                self.ws.w1[r] =
                    b1.map_or([Vector3::zeros(); 2], |b| self.apply_inv_mass(b, &row.jac1));
                self.ws.w2[r] =
                    b2.map_or([Vector3::zeros(); 2], |b| self.apply_inv_mass(b, &row.jac2));
            }
        }
        let nc = self.ws.rows.len();
        let Self {
            joint_rows,
            joints,
            ws,
            states,
            ..
        } = self;
        let a = ws.schur.matrix_mut();
        for (ja, ra) in joint_rows.iter().enumerate() {
            let (a1, a2) = (
                joints[ja].marker1.body.index(),
                joints[ja].marker2.body.index(),
            );
            for (jb, rb) in joint_rows.iter().enumerate().skip(ja) {
                let (c1, c2) = (
                    joints[jb].marker1.body.index(),
                    joints[jb].marker2.body.index(),
                );
                let shared = |x: Option<usize>, y: Option<usize>| x.is_some() && x == y;
                let pairs = [
                    shared(a1, c1),
                    shared(a1, c2),
                    shared(a2, c1),
                    shared(a2, c2),
                ];
                for r in ra.clone() {
                    for s in rb.clone().filter(|&s| ja != jb || s >= r) {
                        let (row, w1, w2) = (&ws.rows[r], &ws.w1[s], &ws.w2[s]);
                        let mut v = 0.0;
                        if pairs[0] {
                            v += dot6(&row.jac1, w1);
                        }
                        if pairs[1] {
                            v += dot6(&row.jac1, w2);
                        }
                        if pairs[2] {
                            v += dot6(&row.jac2, w1);
                        }
                        if pairs[3] {
                            v += dot6(&row.jac2, w2);
                        }
                        // Lower triangle only (s ≥ r within this ordering is not guaranteed).
                        a[r.max(s) * nc + r.min(s)] = v;
                    }
                }
            }
        }
        ws.schur.factorize();
        ws.stats.factorizations += 1;
        ws.steps_since_factorization = 0;
        let poses = ws.factorized_poses.get_or_insert_with(Vec::new);
        poses.clear();
        poses.extend(
            states
                .as_slice()
                .iter()
                .map(|s| (s.position(), s.orientation())),
        );
    }

    /// Whether the stored factorisation belongs to exactly the current poses (bitwise, so a
    /// direct solve with it is the same as refactorising).
    fn factorization_is_current(&self) -> bool {
        let same_bits =
            |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        self.ws.factorized_poses.as_ref().is_some_and(|poses| {
            poses
                .iter()
                .zip(self.states.as_slice())
                .all(|(&(r, q), s)| {
                    same_bits(r.as_slice(), s.position().as_slice())
                        && same_bits(q.coords.as_slice(), s.orientation().coords.as_slice())
                })
        })
    }

    /// Factorises S at the current poses when `always` or when the stored factorisation has
    /// served `refactorization_interval` steps; returns whether the stored one is now current.
    fn ensure_factorization(&mut self, always: bool) -> bool {
        if self.factorization_is_current() {
            return true;
        }
        let due = self.ws.factorized_poses.is_none()
            || self.ws.steps_since_factorization >= self.settings.refactorization_interval;
        if always || due {
            self.factorize_schur();
            return true;
        }
        false
    }

    /// The solver's memory (see [`SolverMemory`]).
    pub fn solver_memory(&self) -> SolverMemory {
        SolverMemory {
            factorized_poses: self.ws.factorized_poses.clone(),
            steps_since_factorization: self.ws.steps_since_factorization,
            lambda: self.ws.lambda_carry.clone(),
        }
    }

    /// Takes over `memory` from another system of the same mechanism: rebuilds the factorisation
    /// at its poses (bitwise the one that system had), so this system continues exactly like it.
    pub fn restore_solver_memory(&mut self, memory: &SolverMemory) -> Result<(), MbsError> {
        let poses_ok = memory
            .factorized_poses
            .as_ref()
            .is_none_or(|p| p.len() == self.bodies.len());
        if !poses_ok || memory.lambda.len() != self.ws.rows.len() {
            return Err(MbsError::InvalidModel {
                reason: format!(
                    "solver memory for another mechanism ({} multipliers for {} constraints)",
                    memory.lambda.len(),
                    self.ws.rows.len()
                ),
            });
        }
        match &memory.factorized_poses {
            None => self.ws.factorized_poses = None,
            Some(poses) => {
                let saved = self.states.clone();
                for (i, &(r, q)) in poses.iter().enumerate() {
                    let s = self.states.body_mut(i);
                    s.set_position(r);
                    s.set_orientation(q);
                }
                self.evaluate_rows();
                self.update_inverse_inertia();
                self.factorize_schur();
                self.states = saved;
            }
        }
        self.ws.steps_since_factorization = memory.steps_since_factorization;
        self.ws.lambda_carry.copy_from_slice(&memory.lambda);
        Ok(())
    }

    /// `out` = M⁻¹ Φ_qᵀ x per body, from the current rows and inverse inertias.
    fn inverse_mass_jacobian_transpose(&self, x: &[f64], out: &mut [[Vector3<f64>; 2]]) {
        out.fill([Vector3::zeros(); 2]);
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = &self.ws.rows[r];
                for (b, jac) in [(b1, &row.jac1), (b2, &row.jac2)] {
                    if let Some(b) = b {
                        out[b][0] += x[r] * jac[0];
                        out[b][1] += x[r] * jac[1];
                    }
                }
            }
        }
        for (b, o) in out.iter_mut().enumerate() {
            *o = self.apply_inv_mass(b, o);
        }
    }

    /// Solves S x = b for the S of the current rows. The stored factorisation may belong to a
    /// nearby state (up to `refactorization_interval` steps back): iterative refinement with
    /// exact, matrix-free products S x = Φ_q M⁻¹ Φ_qᵀ x then gains two to four digits per sweep,
    /// so one factorisation serves several RK4 steps, their projections and outputs. If
    /// refinement stalls (a fast-moving mechanism) S is refactorised here. Stops at
    /// |b − S x| ≤ `target`.
    fn solve_schur(&mut self, b: &[f64], x: &mut [f64], start: SchurStart, target: f64) {
        if start != SchurStart::Guess {
            x.copy_from_slice(b);
            self.ws.schur.solve(x);
        }
        if start == SchurStart::Direct {
            return;
        }
        let mut residual = std::mem::take(&mut self.ws.residual);
        let mut per_body = std::mem::take(&mut self.ws.delta);
        let mut converged = false;
        for sweep in 0..=self.settings.max_refinements {
            self.inverse_mass_jacobian_transpose(x, &mut per_body);
            let mut sum = 0.0;
            for (j, range) in self.joint_rows.iter().enumerate() {
                let (b1, b2) = self.row_bodies(j);
                for r in range.clone() {
                    residual[r] = b[r] - self.jacobian_times(r, b1, b2, &per_body);
                    sum += residual[r] * residual[r];
                }
            }
            if sum.sqrt() <= target {
                converged = true;
                break;
            }
            if sweep < self.settings.max_refinements {
                self.ws.schur.solve(&mut residual);
                x.iter_mut().zip(&residual).for_each(|(xi, ri)| *xi += ri);
                self.ws.stats.refinements += 1;
            }
        }
        if !converged {
            self.ws.stats.refactorizations += 1;
            self.factorize_schur();
            x.copy_from_slice(b);
            self.ws.schur.solve(x);
        }
        self.ws.residual = residual;
        self.ws.delta = per_body;
    }

    /// Φ_q applied to per-body generalized vectors.
    fn jacobian_times(
        &self,
        r: usize,
        b1: Option<usize>,
        b2: Option<usize>,
        v: &[[Vector3<f64>; 2]],
    ) -> f64 {
        let row = &self.ws.rows[r];
        b1.map_or(0.0, |b| dot6(&row.jac1, &v[b])) + b2.map_or(0.0, |b| dot6(&row.jac2, &v[b]))
    }

    /// Velocity constraint residual Φ_q v − ν into `ws.rhs`; returns its norm.
    fn velocity_residual(&mut self) -> f64 {
        let mut sum = 0.0;
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = &self.ws.rows[r];
                let s1 = b1.map_or(0.0, |b| {
                    let s = self.states.body(b);
                    row.jac1[0].dot(&s.velocity()) + row.jac1[1].dot(&s.angular_velocity())
                });
                let s2 = b2.map_or(0.0, |b| {
                    let s = self.states.body(b);
                    row.jac2[0].dot(&s.velocity()) + row.jac2[1].dot(&s.angular_velocity())
                });
                let res = s1 + s2 - row.nu;
                self.ws.rhs[r] = res;
                sum += res * res;
            }
        }
        sum.sqrt()
    }

    fn position_residual(&self) -> f64 {
        self.ws
            .rows
            .iter()
            .map(|r| r.phi * r.phi)
            .sum::<f64>()
            .sqrt()
    }

    /// Solves the index-1 equations at the current state and time: fills accelerations and λ.
    pub fn evaluate_dynamics(&mut self) {
        self.dynamics(true);
    }

    /// [`Self::evaluate_dynamics`]; with `refactorize` false the stored factorisation (from a
    /// nearby state) is refined instead of rebuilt.
    fn dynamics(&mut self, refactorize: bool) {
        self.evaluate_applied_forces();
        self.evaluate_rows();
        self.update_inverse_inertia();
        let exact = refactorize && self.ensure_factorization(false);
        for i in 0..self.bodies.len() {
            let s = self.states.body(i);
            let w = s.angular_velocity();
            let a = s.rotation();
            let inertia = a * self.bodies[i].inertia * a.transpose();
            let h = [
                self.ws.forces.force(i),
                self.ws.forces.torque(i) - w.cross(&(inertia * w)),
            ];
            self.ws.acc[i] = self.apply_inv_mass(i, &h);
        }
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                self.ws.rhs[r] =
                    self.jacobian_times(r, b1, b2, &self.ws.acc) - self.ws.rows[r].gamma;
            }
        }
        let rhs = std::mem::take(&mut self.ws.rhs);
        let mut lambda = std::mem::take(&mut self.ws.lambda);
        if refactorize && !exact {
            lambda.copy_from_slice(&self.ws.lambda_carry);
        }
        let target =
            self.settings.refinement_tolerance * rhs.iter().map(|v| v * v).sum::<f64>().sqrt();
        // With a factorisation from earlier poses, a solve outside the RK stages starts from λ at
        // the end of the last step, not from what the workspace last solved.
        let start = if exact {
            SchurStart::Direct
        } else {
            SchurStart::Guess
        };
        self.solve_schur(&rhs, &mut lambda, start, target);
        let mut reaction = std::mem::take(&mut self.ws.delta);
        self.inverse_mass_jacobian_transpose(&lambda, &mut reaction);
        for (a, d) in self.ws.acc.iter_mut().zip(&reaction) {
            a[0] -= d[0];
            a[1] -= d[1];
        }
        self.ws.delta = reaction;
        self.ws.rhs = rhs;
        self.ws.lambda = lambda;
    }

    /// Moves a body by a translation and a small global rotation vector.
    fn displace(state: &mut BodyState, dr: Vector3<f64>, dtheta: Vector3<f64>) {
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
    fn project_with_stored_factorization(&mut self) -> Result<(), MbsError> {
        let tol = self.settings.projection_tolerance;
        let mut iterations = 0;
        loop {
            self.evaluate_rows();
            let residual = self.position_residual();
            if residual <= tol {
                break;
            }
            if iterations == self.settings.max_projection_iterations || !residual.is_finite() {
                return Err(MbsError::ProjectionFailed {
                    time: self.time,
                    residual,
                    iterations,
                });
            }
            iterations += 1;
            self.update_inverse_inertia();
            for (r, row) in self.ws.rows.iter().enumerate() {
                self.ws.rhs[r] = row.phi;
            }
            self.correct(SchurStart::Cold, |s, d| Self::displace(s, -d[0], -d[1]));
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
        self.violation = (residual_pos, residual_vel);
        Ok(())
    }

    /// Applies `apply(state, M⁻¹ Φ_qᵀ S⁻¹ rhs)` to every body (`ws.rhs` holds rhs), S⁻¹ rhs
    /// solved from `start`.
    fn correct(&mut self, start: SchurStart, apply: impl Fn(&mut BodyState, &[Vector3<f64>; 2])) {
        let rhs = std::mem::take(&mut self.ws.rhs);
        let mut multiplier = std::mem::take(&mut self.ws.correction);
        // The correction only has to bring the residual well below the projection tolerance.
        let target = 1e-2 * self.settings.projection_tolerance;
        self.solve_schur(&rhs, &mut multiplier, start, target);
        let mut delta = std::mem::take(&mut self.ws.delta);
        self.inverse_mass_jacobian_transpose(&multiplier, &mut delta);
        for (i, d) in delta.iter().enumerate() {
            apply(self.states.body_mut(i), d);
        }
        self.ws.delta = delta;
        self.ws.rhs = rhs;
        self.ws.correction = multiplier;
    }

    /// Recomputes the constraint violation norms at the current state.
    pub fn update_violation(&mut self) {
        self.evaluate_rows();
        self.violation = (self.position_residual(), self.velocity_residual());
    }

    // ----- integration -----

    /// RK stage `k`; only the first stage of a step may factorise S, when the factorisation is
    /// due (see [`Settings::refactorization_interval`] and [`Self::solve_schur`]).
    /// The refinement of stage k starts from λ of stage k − 1, the last stage's (at t + h) from
    /// the linear extrapolation 2 λ(t + h/2) − λ(t).
    fn stage_rates(&mut self, k: usize) {
        if k == 3 {
            for (l, l0) in self.ws.lambda.iter_mut().zip(&self.ws.lambda_start) {
                *l = 2.0 * *l - l0;
            }
        }
        self.dynamics(k == 0);
        if k == 0 {
            self.ws.lambda_start.copy_from_slice(&self.ws.lambda);
        }
        for i in 0..self.bodies.len() {
            let s = self.states.body(i);
            let w = s.angular_velocity();
            self.ws.rates[k][i] = Rate {
                velocity: s.velocity(),
                orientation: Quaternion::from_imag(0.5 * w) * s.orientation().into_inner(),
                acceleration: self.ws.acc[i][0],
                angular_acceleration: self.ws.acc[i][1],
            };
        }
    }

    /// Sets the working state to start + Σ c_k h k_k.
    fn combine(&mut self, coefficients: &[(usize, f64)]) {
        for i in 0..self.bodies.len() {
            let s0 = &self.ws.start[i];
            let (mut r, mut q, mut v, mut w) = (
                s0.position(),
                s0.orientation().into_inner(),
                s0.velocity(),
                s0.angular_velocity(),
            );
            for &(k, c) in coefficients {
                let rate = &self.ws.rates[k][i];
                r += c * rate.velocity;
                q += rate.orientation * c;
                v += c * rate.acceleration;
                w += c * rate.angular_acceleration;
            }
            *self.states.body_mut(i) = BodyState::new(r, UnitQuaternion::new_normalize(q), v, w);
        }
    }

    /// One classical RK4 step from t to t + h followed by constraint projection. Allocation-free.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), MbsError> {
        self.ws.start.copy_from_slice(self.states.as_slice());
        self.time = t;
        self.stage_rates(0);
        self.time = t + 0.5 * h;
        self.combine(&[(0, 0.5 * h)]);
        self.stage_rates(1);
        self.combine(&[(1, 0.5 * h)]);
        self.stage_rates(2);
        self.time = t + h;
        self.combine(&[(2, h)]);
        self.stage_rates(3);
        self.ws.lambda_carry.copy_from_slice(&self.ws.lambda);
        let c = h / 6.0;
        self.combine(&[(0, c), (1, 2.0 * c), (2, 2.0 * c), (3, c)]);
        let finite = self.states.as_slice().iter().all(|s| {
            s.position()
                .iter()
                .chain(s.velocity().iter())
                .chain(s.angular_velocity().iter())
                .all(|x| x.is_finite())
        });
        if !finite {
            return Err(MbsError::NonFinite { time: self.time });
        }
        self.ws.steps_since_factorization = self.ws.steps_since_factorization.saturating_add(1);
        self.project_with_stored_factorization()
    }

    /// Advances by a communication interval `dt` in equal substeps no longer than `max_step`.
    pub fn advance(&mut self, dt: f64, max_step: f64) -> Result<(), MbsError> {
        let n = ((dt / max_step) - 1e-9).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        let t0 = self.time;
        for k in 0..n {
            self.step(t0 + k as f64 * h, h)?;
        }
        self.time = t0 + dt;
        Ok(())
    }

    // ----- initial conditions -----

    /// Dense constraint Jacobian Φ_q (nc × 6n, columns per body: v then ω) at the current state.
    pub fn constraint_jacobian(&mut self) -> DMatrix<f64> {
        self.evaluate_rows();
        let mut jac = DMatrix::zeros(self.ws.rows.len(), 6 * self.bodies.len());
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = &self.ws.rows[r];
                for (b, e) in [(b1, &row.jac1), (b2, &row.jac2)] {
                    if let Some(b) = b {
                        for k in 0..3 {
                            jac[(r, 6 * b + k)] += e[0][k];
                            jac[(r, 6 * b + 3 + k)] += e[1][k];
                        }
                    }
                }
            }
        }
        jac
    }

    /// Block-diagonal mass matrix diag(m I, A J' Aᵀ) (6n × 6n) at the current state.
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        let n = self.bodies.len();
        let mut m = DMatrix::zeros(6 * n, 6 * n);
        for (i, (b, s)) in self.bodies.iter().zip(self.states.as_slice()).enumerate() {
            let inertia = s.rotation() * b.inertia * s.rotation().transpose();
            for k in 0..3 {
                m[(6 * i + k, 6 * i + k)] = b.mass;
                for l in 0..3 {
                    m[(6 * i + 3 + k, 6 * i + 3 + l)] = inertia[(k, l)];
                }
            }
        }
        m
    }

    /// Newton corrections of the dense pseudo-inverse solves with round-off entries removed: a
    /// correction entry below 1e-13 of the largest carries no information, and dropping it keeps
    /// exactly decoupled coordinates (e.g. the out-of-plane ones of a planar suspension) exactly zero,
    /// which matters when they belong to a statically unstable mode.
    fn chopped(mut delta: DVector<f64>) -> DVector<f64> {
        let threshold = 1e-13 * delta.amax();
        delta
            .iter_mut()
            .filter(|x| x.abs() < threshold)
            .for_each(|x| *x = 0.0);
        delta
    }

    fn displace_all(&mut self, delta: &DVector<f64>) {
        for i in 0..self.bodies.len() {
            let dr = Vector3::new(delta[6 * i], delta[6 * i + 1], delta[6 * i + 2]);
            let dt = Vector3::new(delta[6 * i + 3], delta[6 * i + 4], delta[6 * i + 5]);
            Self::displace(self.states.body_mut(i), dr, dt);
        }
    }

    fn constraint_vector(&self) -> DVector<f64> {
        DVector::from_iterator(self.ws.rows.len(), self.ws.rows.iter().map(|r| r.phi))
    }

    /// Assembles the mechanism from approximate positions (Newton on Φ = 0 with minimum-norm
    /// corrections), then makes the velocities consistent (mass-weighted projection).
    pub fn assemble(&mut self) -> Result<(), MbsError> {
        const MAX_ITERATIONS: usize = 50;
        let tol = 0.1 * self.settings.projection_tolerance;
        let mut residual = f64::INFINITY;
        for iteration in 0..=MAX_ITERATIONS {
            let jac = self.constraint_jacobian();
            let phi = self.constraint_vector();
            residual = phi.norm();
            if residual <= tol {
                self.project()?;
                return Ok(());
            }
            if iteration == MAX_ITERATIONS || !residual.is_finite() {
                break;
            }
            let pinv = jac
                .pseudo_inverse(1e-12)
                .map_err(|_| MbsError::AssemblyFailed {
                    residual,
                    iterations: iteration,
                })?;
            self.displace_all(&Self::chopped(-(pinv * phi)));
        }
        Err(MbsError::AssemblyFailed {
            residual,
            iterations: MAX_ITERATIONS,
        })
    }

    /// Generalized force residual h(q, v) − Φ_qᵀ λ (6n) at the current state.
    fn force_residual(&mut self, lambda: &DVector<f64>) -> DVector<f64> {
        self.evaluate_applied_forces();
        let jac = self.constraint_jacobian();
        let n = self.bodies.len();
        let mut h = DVector::zeros(6 * n);
        for i in 0..n {
            let s = self.states.body(i);
            let w = s.angular_velocity();
            let inertia = s.rotation() * self.bodies[i].inertia * s.rotation().transpose();
            let torque = self.ws.forces.torque(i) - w.cross(&(inertia * w));
            for k in 0..3 {
                h[6 * i + k] = self.ws.forces.force(i)[k];
                h[6 * i + 3 + k] = torque[k];
            }
        }
        h - jac.transpose() * lambda
    }

    /// Tangent matrices at the current state for fixed λ by central differences:
    /// K = −∂(h − Φ_qᵀλ)/∂q (position perturbations: translations and global rotation vectors) and
    /// C = −∂h/∂v.
    pub fn tangent_matrices(&mut self, lambda: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let n6 = 6 * self.bodies.len();
        let saved: Vec<BodyState> = self.states.as_slice().to_vec();
        let mut k = DMatrix::zeros(n6, n6);
        let mut c = DMatrix::zeros(n6, n6);
        for col in 0..n6 {
            let (body, dof) = (col / 6, col % 6);
            let eps = 1e-6;
            for (matrix, velocity) in [(&mut k, false), (&mut c, true)] {
                let eval = |sign: f64, sys: &mut Self| {
                    let mut delta = DVector::zeros(n6);
                    delta[col] = sign * eps;
                    if velocity {
                        let s = sys.states.body_mut(body);
                        let mut v = [s.velocity(), s.angular_velocity()];
                        v[dof / 3][dof % 3] += sign * eps;
                        s.set_velocity(v[0]);
                        s.set_angular_velocity(v[1]);
                    } else {
                        sys.displace_all(&delta);
                    }
                    let r = sys.force_residual(lambda);
                    for (i, s) in saved.iter().enumerate() {
                        *sys.states.body_mut(i) = *s;
                    }
                    r
                };
                let plus = eval(1.0, self);
                let minus = eval(-1.0, self);
                matrix.set_column(col, &(-(plus - minus) / (2.0 * eps)));
            }
        }
        (k, c)
    }

    /// Static equilibrium at the current time: zero velocities, h(q) − Φ_qᵀ λ = 0 and Φ(q) = 0, by
    /// Newton with a finite-difference tangent and minimum-norm (pseudo-inverse) corrections, so
    /// neutral directions and redundant constraints are harmless. Leaves λ and accelerations current.
    pub fn static_equilibrium(&mut self) -> Result<(), MbsError> {
        const MAX_ITERATIONS: usize = 50;
        self.assemble()?;
        let n = self.bodies.len();
        for i in 0..n {
            let s = self.states.body_mut(i);
            s.set_velocity(Vector3::zeros());
            s.set_angular_velocity(Vector3::zeros());
        }
        self.evaluate_dynamics();
        let mut lambda = DVector::from_column_slice(&self.ws.lambda);
        let (n6, nc) = (6 * n, self.ws.rows.len());
        let scale = self.bodies.iter().map(|b| b.mass).sum::<f64>().max(1.0) * 10.0;
        let mut residual = f64::INFINITY;
        for iteration in 0..=MAX_ITERATIONS {
            let r1 = self.force_residual(&lambda);
            let phi = self.constraint_vector();
            residual = (r1.amax() / scale).max(phi.amax());
            if residual < 1e-11 {
                self.project()?;
                self.evaluate_dynamics();
                return Ok(());
            }
            if iteration == MAX_ITERATIONS || !residual.is_finite() {
                break;
            }
            let jac = self.constraint_jacobian();
            let (k, _) = self.tangent_matrices(&lambda);
            let mut a = DMatrix::zeros(n6 + nc, n6 + nc);
            a.view_mut((0, 0), (n6, n6)).copy_from(&k);
            a.view_mut((0, n6), (n6, nc)).copy_from(&jac.transpose());
            a.view_mut((n6, 0), (nc, n6)).copy_from(&jac);
            let mut b = DVector::zeros(n6 + nc);
            b.rows_mut(0, n6).copy_from(&r1);
            b.rows_mut(n6, nc).copy_from(&(-phi));
            // K δ + Φ_qᵀ Δλ = r1 and Φ_q δ = −Φ (from r1 − K δ − Φ_qᵀ Δλ = 0).
            let pinv = a
                .pseudo_inverse(1e-12)
                .map_err(|_| MbsError::EquilibriumFailed {
                    residual,
                    iterations: iteration,
                })?;
            let x = Self::chopped(pinv * b);
            self.displace_all(&x.rows(0, n6).into_owned());
            lambda += x.rows(n6, nc);
        }
        Err(MbsError::EquilibriumFailed {
            residual,
            iterations: MAX_ITERATIONS,
        })
    }

    // ----- outputs -----

    /// Reaction of joint `j` from the last dynamics evaluation: −Φ_qᵀ λ restricted to the joint,
    /// as force and torque about each marker point.
    pub fn joint_reaction(&self, j: usize) -> JointReaction {
        let joint = &self.joints[j];
        let mut generalized = [[Vector3::zeros(); 2]; 2];
        for r in self.joint_rows[j].clone() {
            let (row, l) = (&self.ws.rows[r], self.ws.lambda[r]);
            for (g, jac) in generalized.iter_mut().zip([&row.jac1, &row.jac2]) {
                g[0] -= l * jac[0];
                g[1] -= l * jac[1];
            }
        }
        let about_point =
            |m: &Marker, g: &[Vector3<f64>; 2]| g[1] - self.states.marker_arm(m).cross(&g[0]);
        JointReaction {
            force1: generalized[0][0],
            torque1: about_point(&joint.marker1, &generalized[0]),
            force2: generalized[1][0],
            torque2: about_point(&joint.marker2, &generalized[1]),
        }
    }

    pub fn kinetic_energy(&self) -> f64 {
        self.bodies
            .iter()
            .zip(self.states.as_slice())
            .map(|(b, s)| {
                let w_body = s.rotation().transpose() * s.angular_velocity();
                0.5 * b.mass * s.velocity().norm_squared() + 0.5 * w_body.dot(&(b.inertia * w_body))
            })
            .sum()
    }

    pub fn potential_energy(&self) -> f64 {
        let ctx = self.context();
        self.forces.iter().map(|f| f.potential_energy(&ctx)).sum()
    }
}
