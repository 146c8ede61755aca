//! The multibody system: its structure (bodies, joints, force elements), its state as a value
//! ([`SystemState`]), and the solvers, one concern per module:
//! - [`dynamics`]: applied forces, constraint rows, the index-1 accelerations and multipliers;
//! - [`schur`]: the constraint solve (factorisation of the Schur complement, refined solves);
//! - [`projection`]: projection of positions and velocities onto the constraint manifold;
//! - [`statics`]: assembly, static equilibrium, Jacobians and tangent matrices;
//! - [`continuation`]: the static equilibrium of other parameters on the same assembly branch;
//! - [`state`]: the state value, snapshots and their serialisation;
//! - [`parameters`]: named parameters (`<name>.<field>` paths) of bodies, joints and elements.
//!
//! Time integration lives apart, in [`crate::mbs::integrator`].
use crate::mbs::body::{BodyRef, BodyState, BodyStates, Marker, RigidBody};
use crate::mbs::force::{
    ElementMeasure, ElementState, ForceContext, ForceElement, GeneralizedForces,
};
use crate::mbs::integrator::StageStorage;
use crate::mbs::joint::{Joint, JointReaction, Row};
use crate::mbs::signal::Inputs;
use nalgebra::{Matrix3, Vector3};
use std::fmt;
use std::ops::Range;

mod continuation;
mod dynamics;
pub mod parameters;
mod projection;
mod schur;
pub mod state;
mod statics;

pub use parameters::Parameter;
pub use state::{SolverMemory, SystemState};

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
    /// The implicit stage equation of an element's stiff states did not converge.
    ElementSolveFailed {
        element: String,
        time: f64,
        residual: f64,
    },
    /// The state became NaN or infinite.
    NonFinite { time: f64 },
    /// The model is inconsistent (e.g. a joint connecting a body to itself).
    InvalidModel { reason: String },
    /// A parameter path that names nothing, or a value it refuses.
    Parameter { path: String, reason: String },
}

impl fmt::Display for MbsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MbsError::AssemblyFailed {
                residual,
                iterations,
            } => write!(
                f,
                "assembly failed: |Φ| = {residual:e} after {iterations} Newton iterations"
            ),
            MbsError::EquilibriumFailed {
                residual,
                iterations,
            } => write!(
                f,
                "static equilibrium failed: residual {residual:e} after {iterations} Newton iterations"
            ),
            MbsError::ProjectionFailed {
                time,
                residual,
                iterations,
            } => write!(
                f,
                "constraint projection failed at t = {time}: |Φ| = {residual:e} after {iterations} iterations"
            ),
            MbsError::ElementSolveFailed {
                element,
                time,
                residual,
            } => write!(
                f,
                "the implicit stage of element '{element}' did not converge at t = {time} (residual {residual:e})"
            ),
            MbsError::NonFinite { time } => write!(f, "state became non-finite at t = {time}"),
            MbsError::InvalidModel { reason } => write!(f, "invalid model: {reason}"),
            MbsError::Parameter { path, reason } => write!(f, "parameter '{path}': {reason}"),
        }
    }
}

impl std::error::Error for MbsError {}

/// Definition of a mechanism before it is turned into a [`System`].
#[derive(Default)]
pub struct Mechanism {
    pub bodies: Vec<RigidBody>,
    /// Initial (design) state of every body; markers are defined relative to it.
    pub initial: Vec<BodyState>,
    pub joints: Vec<Joint>,
    pub forces: Vec<Box<dyn ForceElement>>,
    /// Names of the external inputs ([`Inputs`]).
    pub inputs: Vec<String>,
}

impl Mechanism {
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

/// Which time integrator [`System::step`] uses (tableaus in [`crate::mbs::integrator`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegratorChoice {
    /// Classical RK4 when no element has stiff states, else the additive ARK3(2)4L[2]SA pair.
    Auto,
    /// Classical RK4 (refused when an element has stiff states).
    Rk4,
    /// ARK3(2)4L[2]SA: explicit for the bodies and non-stiff states, L-stable ESDIRK for stiff ones.
    Ark3,
}

/// Solver settings.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Position and velocity constraint tolerance of the projection (2-norm).
    pub projection_tolerance: f64,
    pub max_projection_iterations: usize,
    /// Relative pivot tolerance of the rank-revealing Schur factorisation (fixed when the
    /// system is built).
    pub rank_tolerance: f64,
    /// Near a singular position (where the constraint Jacobian loses rank, e.g. a parallel
    /// four-bar whose cranks pass horizontal) some pivot of S falls towards zero relative to its
    /// row's diagonal. Below this ratio (the squared sine of the angle between a constraint row
    /// and the span of the others, in the M⁻¹ metric) a step projects every Runge-Kutta stage
    /// state onto the constraint manifold before evaluating its dynamics, and refactorises S at
    /// every evaluation. Off the manifold the index-1 equations follow the level sets of Φ, which
    /// near a singular position bend sharply: unprojected stages would feed that bend, amplified by
    /// the inverse pivot, into the accelerations.
    pub singular_pivot_ratio: f64,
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
    pub integrator: IntegratorChoice,
    /// Newton iterations allowed per implicit stage of an element's stiff states.
    pub max_element_iterations: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            projection_tolerance: 1e-10,
            max_projection_iterations: 10,
            rank_tolerance: 1e-10,
            singular_pivot_ratio: 1e-3,
            refinement_tolerance: 1e-8,
            max_refinements: 6,
            refactorization_interval: 4,
            integrator: IntegratorChoice::Auto,
            max_element_iterations: 30,
        }
    }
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
    /// Newton iterations of the implicit element stages.
    pub element_iterations: u64,
}

/// Where one force element's states live in the state vectors.
#[derive(Debug, Clone)]
pub(crate) struct ElementSlots {
    pub continuous: Range<usize>,
    pub discrete: Range<usize>,
    pub stiff: bool,
}

/// Preallocated scratch of the solvers (nothing in `step` allocates). Nothing a step computes
/// depends on what is left here: whatever carries from one step to the next is in the
/// [`SystemState`].
#[derive(Clone)]
pub(crate) struct Workspace {
    pub forces: GeneralizedForces,
    pub rows: Vec<Row>,
    /// Per body: 1/m and the global inverse inertia A J'⁻¹ Aᵀ.
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<Matrix3<f64>>,
    /// Per row: M⁻¹ Φ_qᵀ for the two bodies.
    pub w1: Vec<[Vector3<f64>; 2]>,
    pub w2: Vec<[Vector3<f64>; 2]>,
    pub rhs: Vec<f64>,
    /// λ of the last dynamics evaluation.
    pub lambda: Vec<f64>,
    /// λ of the first stage of the current step.
    pub lambda_start: Vec<f64>,
    /// Multipliers of a projection correction, and the residual of a refined solve.
    pub correction: Vec<f64>,
    pub residual: Vec<f64>,
    /// Per body: M⁻¹ h, then the accelerations (linear, angular).
    pub acc: Vec<[Vector3<f64>; 2]>,
    /// Per body: M⁻¹ Φ_qᵀ x of a solve or correction.
    pub delta: Vec<[Vector3<f64>; 2]>,
    pub stats: SolverStats,
    pub stages: StageStorage,
}

/// A mechanism ready to simulate.
#[derive(Clone)]
pub struct System {
    pub(crate) bodies: Vec<RigidBody>,
    pub(crate) inv_inertia_body: Vec<Matrix3<f64>>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) joint_rows: Vec<Range<usize>>,
    /// The blocks of S that can be non-zero and where the factor stores them.
    pub(crate) schur_blocks: Vec<schur::SchurBlock>,
    pub(crate) forces: Vec<Box<dyn ForceElement>>,
    pub(crate) slots: Vec<ElementSlots>,
    pub settings: Settings,
    pub(crate) state: SystemState,
    pub(crate) ws: Workspace,
}

#[inline]
pub(crate) fn dot6(a: &[Vector3<f64>; 2], b: &[Vector3<f64>; 2]) -> f64 {
    a[0].dot(&b[0]) + a[1].dot(&b[1])
}

fn invalid(reason: String) -> MbsError {
    MbsError::InvalidModel { reason }
}

impl System {
    pub fn new(mechanism: Mechanism) -> Result<Self, MbsError> {
        let n = mechanism.bodies.len();
        let mut inv_inertia_body = Vec::with_capacity(n);
        for b in &mechanism.bodies {
            inv_inertia_body.push(Self::inverse_inertia(b).ok_or_else(|| {
                invalid(format!(
                    "body '{}' needs a positive mass and an invertible inertia",
                    b.name
                ))
            })?);
        }
        let mut joint_rows = Vec::with_capacity(mechanism.joints.len());
        let mut nc = 0;
        for j in &mechanism.joints {
            let (b1, b2) = (j.marker1.body, j.marker2.body);
            if b1 == b2 {
                return Err(invalid(format!(
                    "joint '{}' connects a body to itself",
                    j.name
                )));
            }
            for b in [b1, b2].into_iter().filter_map(BodyRef::index) {
                if b >= n {
                    return Err(invalid(format!("joint '{}' refers to body {b}", j.name)));
                }
            }
            joint_rows.push(nc..nc + j.kind.equations());
            nc += j.kind.equations();
        }
        let (mut nx, mut nd) = (0, 0);
        let mut slots = Vec::with_capacity(mechanism.forces.len());
        for f in &mechanism.forces {
            let layout = f.layout();
            if layout.stiff && layout.continuous > crate::mbs::integrator::MAX_STIFF_STATES {
                return Err(invalid(format!(
                    "element '{}' has {} stiff states; at most {} are supported",
                    f.name(),
                    layout.continuous,
                    crate::mbs::integrator::MAX_STIFF_STATES
                )));
            }
            slots.push(ElementSlots {
                continuous: nx..nx + layout.continuous,
                discrete: nd..nd + layout.discrete,
                stiff: layout.stiff,
            });
            nx += layout.continuous;
            nd += layout.discrete;
        }
        let ws = Workspace {
            forces: GeneralizedForces::new(n),
            rows: vec![Row::default(); nc],
            inv_mass: mechanism.bodies.iter().map(|b| 1.0 / b.mass).collect(),
            inv_inertia: vec![Matrix3::zeros(); n],
            w1: vec![[Vector3::zeros(); 2]; nc],
            w2: vec![[Vector3::zeros(); 2]; nc],
            rhs: vec![0.0; nc],
            lambda: vec![0.0; nc],
            lambda_start: vec![0.0; nc],
            correction: vec![0.0; nc],
            residual: vec![0.0; nc],
            acc: vec![[Vector3::zeros(); 2]; n],
            delta: vec![[Vector3::zeros(); 2]; n],
            stats: SolverStats::default(),
            stages: StageStorage::new(&mechanism.initial, nx, nc),
        };
        let mut adjacent = Vec::new();
        for (ja, a) in mechanism.joints.iter().enumerate() {
            let (a1, a2) = (a.marker1.body.index(), a.marker2.body.index());
            for (jb, b) in mechanism.joints.iter().enumerate().skip(ja) {
                let (c1, c2) = (b.marker1.body.index(), b.marker2.body.index());
                let shared = |x: Option<usize>, y: Option<usize>| x.is_some() && x == y;
                let pairs = [
                    shared(a1, c1),
                    shared(a1, c2),
                    shared(a2, c1),
                    shared(a2, c2),
                ];
                if pairs.contains(&true) {
                    adjacent.push((ja, jb, pairs));
                }
            }
        }
        let joint_bodies: Vec<_> = mechanism
            .joints
            .iter()
            .map(|j| (j.marker1.body.index(), j.marker2.body.index()))
            .collect();
        let (factor, schur_blocks) = schur::SchurFactor::new(
            n,
            &joint_bodies,
            &joint_rows,
            &adjacent,
            Settings::default().rank_tolerance,
        );
        let state = SystemState::new(
            BodyStates::new(mechanism.initial),
            Inputs::new(mechanism.inputs),
            nx,
            nd,
            factor,
        );
        Ok(Self {
            bodies: mechanism.bodies,
            inv_inertia_body,
            joints: mechanism.joints,
            joint_rows,
            schur_blocks,
            forces: mechanism.forces,
            slots,
            settings: Settings::default(),
            state,
            ws,
        })
    }

    /// J⁻¹ in body axes, if the body has a positive mass and an invertible inertia.
    pub(crate) fn inverse_inertia(body: &RigidBody) -> Option<Matrix3<f64>> {
        body.inertia
            .try_inverse()
            .filter(|_| body.mass > 0.0 && body.mass.is_finite())
    }

    // ----- accessors -----

    pub fn time(&self) -> f64 {
        self.state.time
    }
    pub fn set_time(&mut self, t: f64) {
        self.state.time = t;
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
    /// Force element `index` as its concrete type, if it is one.
    pub fn element<T: 'static>(&self, index: usize) -> Option<&T> {
        self.forces.get(index)?.as_any().downcast_ref::<T>()
    }
    pub fn states(&self) -> &BodyStates {
        &self.state.bodies
    }
    pub fn states_mut(&mut self) -> &mut BodyStates {
        &mut self.state.bodies
    }
    pub fn inputs(&self) -> &Inputs {
        &self.state.inputs
    }
    pub fn inputs_mut(&mut self) -> &mut Inputs {
        &mut self.state.inputs
    }
    /// The continuous and discrete states of force element `index`.
    pub fn element_state(&self, index: usize) -> ElementState<'_> {
        let slot = &self.slots[index];
        ElementState {
            continuous: &self.state.continuous[slot.continuous.clone()],
            discrete: &self.state.discrete[slot.discrete.clone()],
        }
    }
    /// Mutable continuous states of element `index` (e.g. to set an initial condition).
    pub fn element_continuous_mut(&mut self, index: usize) -> &mut [f64] {
        let range = self.slots[index].continuous.clone();
        &mut self.state.continuous[range]
    }
    /// Whether any element has stiff states (the step then needs the implicit-explicit pair).
    pub fn has_stiff_states(&self) -> bool {
        self.slots
            .iter()
            .any(|s| s.stiff && !s.continuous.is_empty())
    }
    pub fn constraint_count(&self) -> usize {
        self.ws.rows.len()
    }
    /// Position and velocity constraint violation norms after the last step, projection or
    /// [`Self::update_violation`].
    pub fn violation(&self) -> (f64, f64) {
        self.state.violation
    }
    pub fn solver_stats(&self) -> SolverStats {
        self.ws.stats
    }
    /// The smallest pivot ratio of the last factorisation of S: 1 for mutually orthogonal
    /// constraint rows, towards 0 near a singular position
    /// ([`Settings::singular_pivot_ratio`]).
    pub fn pivot_ratio(&self) -> f64 {
        self.state.memory.schur.min_ratio()
    }
    /// Lagrange multipliers from the last dynamics evaluation.
    pub fn lambda(&self) -> &[f64] {
        &self.ws.lambda
    }
    /// Accelerations (linear, angular; global) of a body from the last dynamics evaluation.
    pub fn acceleration(&self, body: usize) -> [Vector3<f64>; 2] {
        self.ws.acc[body]
    }
    /// Acceleration of a marker point from the last dynamics evaluation:
    /// a + α × s + ω × (ω × s).
    pub fn marker_acceleration(&self, marker: &Marker) -> Vector3<f64> {
        match marker.body {
            BodyRef::Ground => Vector3::zeros(),
            BodyRef::Body(i) => {
                let s = self.state.bodies.marker_arm(marker);
                let w = self.state.bodies.body(i).angular_velocity();
                let [a, alpha] = self.ws.acc[i];
                a + alpha.cross(&s) + w.cross(&w.cross(&s))
            }
        }
    }
    pub(crate) fn context(&self) -> ForceContext<'_> {
        ForceContext {
            states: &self.state.bodies,
            time: self.state.time,
            inputs: &self.state.inputs,
            bodies: &self.bodies,
        }
    }
    /// Output measure of force element `index` at the current state.
    pub fn measure(&self, index: usize) -> Option<ElementMeasure> {
        self.forces[index].measure(&self.context(), self.element_state(index))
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
            |m: &Marker, g: &[Vector3<f64>; 2]| g[1] - self.state.bodies.marker_arm(m).cross(&g[0]);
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
            .zip(self.state.bodies.as_slice())
            .map(|(b, s)| {
                let w_body = s.rotation().transpose() * s.angular_velocity();
                0.5 * b.mass * s.velocity().norm_squared() + 0.5 * w_body.dot(&(b.inertia * w_body))
            })
            .sum()
    }

    pub fn potential_energy(&self) -> f64 {
        let ctx = self.context();
        self.forces
            .iter()
            .enumerate()
            .map(|(i, f)| f.potential_energy(&ctx, self.element_state(i)))
            .sum()
    }
}
