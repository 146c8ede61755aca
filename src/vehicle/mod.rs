//! Vehicle-level signals and measures, no FMI in here: the four-poster road of the semi-active
//! car and its ride metrics.

pub mod four_poster;
pub mod iso2631;
pub mod iso8608;
pub mod random;
pub mod ride_metrics;
pub mod white_noise_road;
