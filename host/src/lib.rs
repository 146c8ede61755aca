//! suspension-fmu-host: a Rust FMI 2.0 Co-Simulation host, the FMU packer and the command
//! line of suspension-fmu. The host opens any FMI 2.0 CS FMU (zip archive), loads its Linux
//! binary with `libloading` and drives it through the standard's C API, whose types it takes
//! from [`suspension_fmu::abi`], the same definitions the exported library is checked against.
//!
//! - [`archive`]: extraction into a private temporary directory (zip-slip safe).
//! - [`api`]: the 34 fmi2 function pointers resolved from a loaded binary.
//! - [`callbacks`]: the logger (through the C shim `logger.c`) that captures every message, and
//!   calloc/free.
//! - [`fmu`]: [`Fmu`]: open, describe, instantiate.
//! - [`instance`]: [`Instance`]: every instance function as a method returning [`Status`].
//! - [`simulate`](mod@simulate): the normal calling sequence in one call; CSV output.
//! - [`uri`]: `file://` URIs for `fmuResourceLocation`.
//! - [`pack`]: writes `fmu/<Model>.fmu` for every model of the library.
//! - [`mbs_cli`]: the `suspension-fmu mbs` subcommands.
//! - [`cosim`]: SSP 1.0 packages and a co-simulation master (Jacobi, Gauss-Seidel) for
//!   systems of FMUs.
//! - [`optimize`]: the optimisation layer over any FMU (`suspension-fmu optimize`).
//!
//! The host modules are not specific to the models of this project; [`pack`], [`mbs_cli`] and
//! [`cosim::project`] are. `unsafe` is denied except in the modules that call through C function pointers or
//! are called by the FMU: [`api`], [`callbacks`], [`fmu`] and [`instance`].
#![deny(unsafe_code)]

#[allow(unsafe_code)]
pub mod api;
pub mod archive;
#[allow(unsafe_code)]
pub mod callbacks;
pub mod cosim;
mod error;
#[allow(unsafe_code)]
pub mod fmu;
#[allow(unsafe_code)]
pub mod instance;
pub mod mbs_cli;
pub mod optimize;
pub mod pack;
pub mod simulate;
pub mod uri;

pub use callbacks::{CallbackSet, Log, LogRecord};
pub use error::{HostError, Status};
pub use fmu::{Fmu, FmuType, InstantiateArgs};
pub use instance::{FmuState, Instance, StatusKind};
pub use simulate::{InputTable, Inputs, SimulationSpec, Table, simulate, simulate_timed};
