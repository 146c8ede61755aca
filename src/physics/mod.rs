//! Physics of the suspension components. No FMI and no multibody engine in here.
//! - [`cvsa_damper`]: the quasi-static CVSA map g(i, v), its inverse, end stops;
//! - [`hydraulic_damper`]: the two-chamber hydraulic damper (chamber pressures, valves, gas).
pub mod cvsa_damper;
pub mod hydraulic_damper;
