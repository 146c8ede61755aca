//! The vehicle layer: suspension corners and cars built on the multibody engine, the vehicle force
//! elements (CVSA damper, tyre, anti-roll bar), road profiles and how a car holds its road input.
//!
//! - [`damper`], [`tyre`], [`anti_roll_bar`]: force elements, registered for the mechanism file
//!   format by [`extensions`];
//! - [`road`]: ISO 8608 roads by harmonic superposition (file signal type `iso8608`);
//! - [`road_hold`]: the road's curvature estimate from past samples;
//! - [`double_a_arm`]: the double A-arm quarter car;
//! - [`car`]: the full car on a four-poster rig;
//! - [`four_poster`]: the road signals of a four-poster rig ([`white_noise_road`], [`iso8608`]
//!   classes, [`random`] streams);
//! - [`ride_metrics`]: the running ride metrics of the semi-active car, with the ISO 2631-1 Wk
//!   weighting of [`iso2631`].
pub mod anti_roll_bar;
pub mod car;
pub mod damper;
pub mod double_a_arm;
pub mod four_poster;
pub mod iso2631;
pub mod iso8608;
pub mod random;
pub mod ride_metrics;
pub mod rig;
pub mod road;
pub mod road_hold;
pub mod tyre;
pub mod white_noise_road;

use crate::mbs::file::Extensions;

/// The element and signal types of this layer, for [`crate::mbs::file::MechanismFile`].
pub fn extensions() -> Extensions {
    Extensions::default()
        .with_force("cvsa_damper", damper::build)
        .with_force("tyre", tyre::build)
        .with_force("anti_roll_bar", anti_roll_bar::build)
        .with_signal("iso8608", road::build_signal)
}
