//! Co-simulation of systems of FMUs: SSP 1.0 packages read and written, and a fixed-step
//! master (Jacobi or Gauss-Seidel) that runs them through this host.
//!
//! - [`system`]: the system as SSP describes it (components, connectors, connections,
//!   parameter values, default experiment).
//! - [`xml`], [`ssd`], [`ssv`], [`ssp`]: the SSP files: `SystemStructure.ssd`, the `.ssv`
//!   parameter sets and the `.ssp` zip package.
//! - [`project`]: the project's own system descriptions (`systems/*.json`) packed into SSP.
//! - [`master`]: the master; [`recorder`] keeps its rows, [`timing`] its wall times.
//! - [`cli`]: the `cosim` and `ssp` subcommands.

pub mod cli;
pub mod master;
pub mod project;
pub mod recorder;
pub mod ssd;
pub mod ssp;
pub mod ssv;
pub mod system;
pub mod timing;
pub mod xml;

pub use master::{Algorithm, Experiment, Master, Run};
pub use ssp::Ssp;
pub use system::{Endpoint, System};
