//! Time integration of a [`crate::mbs::System`], apart from the system itself:
//! - [`tableau`]: the methods as data (classical RK4; the additive ARK3(2)4L[2]SA pair);
//! - [`implicit`]: Newton for the implicit stages of stiff element states, and a standalone
//!   ESDIRK step for stiff ODEs outside a multibody system;
//! - [`step`]: the stepping code (stages, stage combinations, projection);
//! - [`guess`]: the starting λ of each stage's constraint solve.
//!
//! # The additive step
//! Bodies and non-stiff element states y are explicit, stiff element states z implicit, with the
//! same stage times c: at stage i the bodies and y are combined from the earlier stages' rates
//! with the explicit coefficients; then each stiff element solves its own stage equation
//! z_i = z_n + h Σ_{j<i} a^I_ij g_j + h a^I_ii g(x_i, z_i) at the stage's body state x_i (a
//! Newton iteration on 2 to 4 states with the element's analytic Jacobian); then the dynamics
//! at (x_i, y_i, z_i) give the body rates. The stiff states couple to the bodies only through
//! their force, so each stage needs one constraint solve, as an explicit stage does, and the
//! L-stable implicit part takes time constants far below the step in its stride.
//!
//! A hand-written Newton serves better here than a general ODE crate (diffsol, for instance):
//! the implicit equations are per element and per stage, coupled to the explicit body stages,
//! 2 to 4 unknowns each, and must not allocate inside fmi2DoStep.

mod guess;
pub mod implicit;
pub mod step;
pub mod tableau;

pub(crate) use guess::HISTORY_SLOTS;
pub use implicit::{MAX_STIFF_STATES, StiffOde, StiffRhs, esdirk_step, solve_stage};
pub use step::StageStorage;
pub use tableau::{ARK3, MAX_STAGES, RK4, Tableau};
