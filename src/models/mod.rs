//! The models of this library: each one file binding physics to its model description.
//! [`REGISTRY`] is how fmi2Instantiate finds a model by GUID.
pub mod cvsa_damper;
pub mod double_wishbone;
pub mod four_poster_road;
pub mod suspension_controller;

use crate::fmi::Component;
use crate::fmi::ffi::ModelEntry;

/// Every model the shared library can instantiate.
pub static REGISTRY: &[ModelEntry] = &[
    ModelEntry {
        info: &cvsa_damper::vars::INFO,
        instantiate: Component::new::<cvsa_damper::CvsaDamper>,
    },
    ModelEntry {
        info: &double_wishbone::vars::INFO,
        instantiate: Component::new::<double_wishbone::DoubleWishbone>,
    },
    ModelEntry {
        info: &suspension_controller::vars::INFO,
        instantiate: Component::new::<suspension_controller::SuspensionController>,
    },
    ModelEntry {
        info: &four_poster_road::vars::INFO,
        instantiate: Component::new::<four_poster_road::FourPosterRoad>,
    },
];
