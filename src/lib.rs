//! suspension-fmu: FMI 2.0 Co-Simulation FMUs of mechatronic vehicle suspension models.
//!
//! This crate is the shared library every FMU ships (and its rlib); the FMI host, the packer
//! and the command line are the `suspension-fmu-host` crate in `host/`, so the library links
//! none of their dependencies.
//!
//! Layout (each layer knows only the ones below it):
//! - [`abi`]: the C ABI of FMI 2.0 Co-Simulation (types and codes), shared with the host.
//! - [`fmi`]: the generic FMI 2.0 Co-Simulation layer (C API, state machine, logging, FMU state).
//!   It knows nothing of cars.
//! - [`physics`]: damper maps, hydraulics, ... (no FMI in it).
//! - [`mbs`]: the rigid multibody engine in the Newton-Euler augmented formulation (no FMI in it).
//! - [`control`]: the semi-active suspension controller (no FMI in it).
//! - [`vehicle`]: corners and cars on the engine, the vehicle force elements, roads, the
//!   four-poster road signals and the ride metrics (no FMI).
//! - [`models`]: one file per FMU model, binding physics to its model description; the registry.
//! - [`exports`]: `fmi2Instantiate`, which hands the registry to the FMI layer.
//!
//! `unsafe` is denied everywhere except the modules that turn C arguments into Rust values:
//! [`fmi::ffi`], [`fmi::logger`] and [`exports`], and the calls of [`mbs::columns`] into its
//! AVX2 kernels after the CPU was found to have AVX2 and FMA.
#![deny(unsafe_code)]

pub mod abi;
pub mod control;
#[allow(unsafe_code)]
pub mod exports;
pub mod fmi;
pub mod mbs;
pub mod model_description;
pub mod models;
pub mod physics;
pub mod vehicle;
