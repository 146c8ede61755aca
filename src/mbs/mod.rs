//! Rigid multibody engine in the Newton-Euler augmented formulation (no FMI in it).
//!
//! The layout follows Exudyn's separation of concerns:
//! - [`body`]: rigid bodies in absolute coordinates, their states and body-fixed [`Marker`]s;
//! - [`force`]: the open [`ForceElement`] trait (elements may own continuous and discrete states
//!   and named parameters) and the built-in force elements;
//! - [`joint`]: joints and drivers as algebraic constraints (Jacobian and acceleration right-hand side);
//! - [`signal`]: time functions and external inputs;
//! - [`system`]: the [`System`]: structure, state value ([`SystemState`]), equations of motion,
//!   constraint solve, projection, assembly and equilibrium, named parameters;
//! - [`integrator`]: the time integrators (tableaus, implicit stages, stepping), apart from the system;
//! - [`linear`]: numerical linearisation about an equilibrium (natural frequencies, mode shapes);
//! - [`file`]: the JSON mechanism format (`docs/mechanism_format.md`) and its extension registry.
//!
//! # Coordinates
//! Each body has 6 absolute coordinates like the double A-arm paper ("Optimization Process for Ride Quality of a Nonlinear Suspension Model Based on Newton-Euler's Augmented Formulation"), q_i = (x, y, z of the centre of mass, orientation),
//! but the orientation is *stored* as a unit quaternion (Euler parameters, renormalised after every step)
//! and the velocity variables are the centre-of-mass velocity and the angular velocity ω, both in the
//! global frame (Nikravesh's Newton-Euler form). Why: z-x-z Euler angles are singular at the identity,
//! which is exactly the design orientation of every suspension body; Cardan x-y-z angles are singular at
//! β = ±90°, which a full crank rotation about y would hit. Quaternions have no singularity, and with
//! ω as velocity the mass matrix is the constant-shape block diag(m I, A J' Aᵀ) with no quadratic
//! velocity terms except the gyroscopic ω × Jω. For output and comparison with Exudyn the orientation is
//! reported as Cardan/Bryant angles in Exudyn's `RotationRxyz` convention (A = Rx(α) Ry(β) Rz(γ)),
//! see [`body::rxyz_angles`].
//!
//! # Equations of motion and sign convention
//! M v̇ + Φ_qᵀ λ = h,  Φ(q, t) = 0, where h holds applied forces, applied torques and −ω × (J ω), and Φ_q
//! is the Jacobian of the constraints with respect to the velocity variables (v, ω). The constraint
//! (reaction) forces on the bodies are therefore −Φ_qᵀ λ. Velocity level: Φ_q v = ν (ν = −∂Φ/∂t),
//! acceleration level: Φ_q v̇ = γ.
//!
//! # Method
//! Index-1 formulation with coordinate projection: each stage of a fixed-step Runge-Kutta method
//! (classical RK4; with stiff element states the additive ARK3(2)4L[2]SA pair, see
//! [`integrator`]) solves the
//! Schur complement (Φ_q M⁻¹ Φ_qᵀ) λ = Φ_q M⁻¹ h − γ (M is block-diagonal, so this is a small dense
//! nc × nc matrix built from the sparse constraint rows) with a rank-revealing pivoted Cholesky
//! factorisation, so redundant constraints do not break the solver (their multipliers are set to zero;
//! accelerations stay unique). After each step the positions are projected back onto Φ = 0 by
//! mass-weighted minimum-norm Newton corrections and the velocities onto Φ_q v = ν, which keeps both
//! violations below the projection tolerance (1e-10 by default).
//!
//! Mechanisms with more than 64 constraint equations factorise S block-sparse
//! ([`sparse`]: one block per joint, a minimum-degree elimination order fixed when the system is
//! built, rank-revealing per row), so the cost per step grows linearly with the bodies of a chain
//! or a vehicle. Near a singular position (a pivot of S tends to zero relative to its row,
//! [`system::Settings::singular_pivot_ratio`]) every stage state is projected onto the
//! constraint manifold before its dynamics are evaluated: off the manifold the index-1 equations
//! follow the sharply bent level sets of Φ there, and the inverse pivot would amplify that bend.
//!
//! One factorisation serves several steps ([`system::Settings::refactorization_interval`], 4 by
//! default): every solve away from the poses it was built at is refined with exact matrix-free
//! products Φ_q M⁻¹ Φ_qᵀ x to a relative residual of 1e-8. The factorisation's poses and age are
//! part of the state value ([`system::SolverMemory`] inside [`SystemState`]).

pub mod body;
pub mod columns;
pub mod dense;
pub mod file;
pub mod force;
pub mod hub;
pub mod integrator;
pub mod joint;
pub mod linear;
pub mod signal;
pub mod sparse;
pub mod system;
#[cfg(test)]
mod test_numbers;

pub use body::{BodyRef, BodyState, BodyStates, Marker, RigidBody};
pub use force::{
    ElementMeasure, ElementState, ForceContext, ForceElement, GeneralizedForces, StateLayout,
};
pub use joint::{Joint, JointKind, JointReaction};
pub use signal::{Inputs, Signal, TimeFunction, TimeSignal};
pub use system::{MbsError, Parameter, System, SystemState};
