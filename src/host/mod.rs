//! A Rust FMI 2.0 Co-Simulation host: opens any FMI 2.0 CS FMU (zip archive), loads its
//! Linux binary with `libloading` and drives it through the standard's C API.
//!
//! - [`archive`]: extraction into a private temporary directory (zip-slip safe).
//! - [`api`]: the 34 fmi2 function pointers with the standard's C signatures.
//! - [`callbacks`]: the logger (through the C shim `logger.c`) that captures every message, and
//!   calloc/free.
//! - [`fmu`]: [`Fmu`]: open, describe, instantiate.
//! - [`instance`]: [`Instance`]: every instance function as a method returning [`Status`].
//! - [`simulate`](mod@simulate): the normal calling sequence in one call; CSV output.
//! - [`uri`]: `file://` URIs for `fmuResourceLocation`.
//!
//! Nothing here is specific to the models of this crate. All `unsafe` of the host is FFI.

pub mod api;
pub mod archive;
pub mod callbacks;
mod error;
pub mod fmu;
pub mod instance;
pub mod simulate;
pub mod uri;

pub use callbacks::{CallbackSet, Log, LogRecord};
pub use error::{HostError, Status};
pub use fmu::{Fmu, FmuType, InstantiateArgs};
pub use instance::{FmuState, Instance, StatusKind};
pub use simulate::{InputTable, Inputs, SimulationSpec, Table, simulate, simulate_timed};
