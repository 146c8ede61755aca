//! suspension-fmu: FMI 2.0 Co-Simulation FMUs of mechatronic vehicle suspension models.
//!
//! Layout (each layer knows only the ones below it):
//! - [`fmi`]: the generic FMI 2.0 Co-Simulation layer (C API, state machine, logging, FMU state).
//!   It knows nothing of cars.
//! - [`physics`]: damper maps, hydraulics, ... (no FMI in it).
//! - [`mbs`]: the rigid multibody engine in the Newton-Euler augmented formulation (no FMI in it).
//! - [`control`]: the semi-active suspension controller (no FMI in it).
//! - [`vehicle`]: corners and cars on the engine, the vehicle force elements, roads, the
//!   four-poster road signals and the ride metrics (no FMI).
//! - [`models`]: one file per FMU model, binding physics to its model description.
//! - [`host`]: a Rust FMI 2.0 host (dlopen) that loads and drives any FMI 2.0 CS FMU.
//! - [`pack`]: writes `fmu/<Model>.fmu`.

pub mod control;
pub mod fmi;
pub mod host;
pub mod mbs;
pub mod model_description;
pub mod models;
pub mod pack;
pub mod physics;
pub mod vehicle;
