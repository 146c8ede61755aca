//! The car FMUs' values: the parameters bound to the mechanism ([`BINDINGS`]) and the values
//! that are not ([`CarValues`]), and what a built rig depends on ([`BuildKey`]).

use crate::control::{Gains, Mode};
use crate::physics::cvsa_damper::CvsaMap;
use crate::vehicle::car::CarStructure;
use crate::vehicle::damper::DamperModel;
use crate::vehicle::four_poster::FourPosterSpec;
use crate::vehicle::rig::RigInputs;

/// The car parameters both descriptions declare, and the mechanism paths each one sets.
pub const BINDINGS: [(&str, &[&str]); 37] = [
    ("chassis_mass", &["chassis.mass"]),
    ("chassis_Ixx", &["chassis.inertia.xx"]),
    ("chassis_Iyy", &["chassis.inertia.yy"]),
    ("chassis_Izz", &["chassis.inertia.zz"]),
    (
        "lower_arm_mass_front",
        &["FL.lower_arm.mass", "FR.lower_arm.mass"],
    ),
    (
        "upper_arm_mass_front",
        &["FL.upper_arm.mass", "FR.upper_arm.mass"],
    ),
    (
        "knuckle_mass_front",
        &["FL.knuckle.mass", "FR.knuckle.mass"],
    ),
    (
        "spring_stiffness_front",
        &["FL.spring.stiffness", "FR.spring.stiffness"],
    ),
    (
        "spring_free_length_front",
        &["FL.spring.free_length", "FR.spring.free_length"],
    ),
    (
        "damping_front",
        &["FL.damper.linear_damping", "FR.damper.linear_damping"],
    ),
    (
        "tyre_stiffness_front",
        &["FL.tyre.vertical_stiffness", "FR.tyre.vertical_stiffness"],
    ),
    (
        "tyre_damping_front",
        &["FL.tyre.vertical_damping", "FR.tyre.vertical_damping"],
    ),
    (
        "tyre_free_radius_front",
        &["FL.tyre.free_radius", "FR.tyre.free_radius"],
    ),
    (
        "tyre_horizontal_stiffness_front",
        &[
            "FL.tyre.horizontal_stiffness",
            "FR.tyre.horizontal_stiffness",
        ],
    ),
    (
        "tyre_horizontal_damping_front",
        &["FL.tyre.horizontal_damping", "FR.tyre.horizontal_damping"],
    ),
    ("anti_roll_bar_front", &["front_arb.rate"]),
    (
        "lower_arm_mass_rear",
        &["RL.lower_arm.mass", "RR.lower_arm.mass"],
    ),
    (
        "upper_arm_mass_rear",
        &["RL.upper_arm.mass", "RR.upper_arm.mass"],
    ),
    ("knuckle_mass_rear", &["RL.knuckle.mass", "RR.knuckle.mass"]),
    (
        "spring_stiffness_rear",
        &["RL.spring.stiffness", "RR.spring.stiffness"],
    ),
    (
        "spring_free_length_rear",
        &["RL.spring.free_length", "RR.spring.free_length"],
    ),
    (
        "damping_rear",
        &["RL.damper.linear_damping", "RR.damper.linear_damping"],
    ),
    (
        "tyre_stiffness_rear",
        &["RL.tyre.vertical_stiffness", "RR.tyre.vertical_stiffness"],
    ),
    (
        "tyre_damping_rear",
        &["RL.tyre.vertical_damping", "RR.tyre.vertical_damping"],
    ),
    (
        "tyre_free_radius_rear",
        &["RL.tyre.free_radius", "RR.tyre.free_radius"],
    ),
    (
        "tyre_horizontal_stiffness_rear",
        &[
            "RL.tyre.horizontal_stiffness",
            "RR.tyre.horizontal_stiffness",
        ],
    ),
    (
        "tyre_horizontal_damping_rear",
        &["RL.tyre.horizontal_damping", "RR.tyre.horizontal_damping"],
    ),
    ("anti_roll_bar_rear", &["rear_arb.rate"]),
    (
        "map_knee_force_soft",
        &[
            "FL.damper.map.knee_force_soft",
            "FR.damper.map.knee_force_soft",
            "RL.damper.map.knee_force_soft",
            "RR.damper.map.knee_force_soft",
        ],
    ),
    (
        "map_knee_force_hard",
        &[
            "FL.damper.map.knee_force_hard",
            "FR.damper.map.knee_force_hard",
            "RL.damper.map.knee_force_hard",
            "RR.damper.map.knee_force_hard",
        ],
    ),
    (
        "map_slope_soft",
        &[
            "FL.damper.map.slope_soft",
            "FR.damper.map.slope_soft",
            "RL.damper.map.slope_soft",
            "RR.damper.map.slope_soft",
        ],
    ),
    (
        "map_slope_hard",
        &[
            "FL.damper.map.slope_hard",
            "FR.damper.map.slope_hard",
            "RL.damper.map.slope_hard",
            "RR.damper.map.slope_hard",
        ],
    ),
    (
        "map_knee_velocity",
        &[
            "FL.damper.map.knee_velocity",
            "FR.damper.map.knee_velocity",
            "RL.damper.map.knee_velocity",
            "RR.damper.map.knee_velocity",
        ],
    ),
    (
        "map_compression_ratio",
        &[
            "FL.damper.map.compression_ratio",
            "FR.damper.map.compression_ratio",
            "RL.damper.map.compression_ratio",
            "RR.damper.map.compression_ratio",
        ],
    ),
    (
        "hydraulic_gas_pressure",
        &[
            "FL.damper.hydraulic.gas_pressure",
            "FR.damper.hydraulic.gas_pressure",
            "RL.damper.hydraulic.gas_pressure",
            "RR.damper.hydraulic.gas_pressure",
        ],
    ),
    (
        "hydraulic_bulk_modulus",
        &[
            "FL.damper.hydraulic.bulk_modulus",
            "FR.damper.hydraulic.bulk_modulus",
            "RL.damper.hydraulic.bulk_modulus",
            "RR.damper.hydraulic.bulk_modulus",
        ],
    ),
    (
        "hydraulic_friction",
        &[
            "FL.damper.hydraulic.friction",
            "FR.damper.hydraulic.friction",
            "RL.damper.hydraulic.friction",
            "RR.damper.hydraulic.friction",
        ],
    ),
];

/// The first binding of the damper map (the controller's inverse model reads the map from the
/// `map_*` values in this order).
const MAP_BINDING: usize = 28;

/// The FMU's values that are not bound to the mechanism: the step, the lag, the road, the
/// controller and the inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarValues {
    pub bound: [f64; BINDINGS.len()],
    pub damper: DamperModel,
    pub valve_time_constant: f64,
    pub max_step: f64,
    pub road: FourPosterSpec,
    pub use_road_inputs: bool,
    pub inputs: RigInputs,
    pub gains: Gains,
    pub controller_mode: Mode,
    pub passive_current: f64,
    pub velocity_regularisation: f64,
}

impl CarValues {
    pub fn defaults() -> Self {
        Self {
            bound: [f64::NAN; BINDINGS.len()],
            damper: DamperModel::Map,
            valve_time_constant: 0.0,
            max_step: 1e-3,
            road: FourPosterSpec::PAPER,
            use_road_inputs: false,
            inputs: RigInputs {
                i_valve: [crate::control::PASSIVE_CURRENT; 4],
                ..RigInputs::default()
            },
            gains: Gains::STANDARD,
            controller_mode: Mode::Controller,
            passive_current: crate::control::PASSIVE_CURRENT,
            velocity_regularisation: 0.01,
        }
    }

    /// The index of a bound FMU parameter in [`BINDINGS`].
    pub fn bound_index(name: &str) -> Option<usize> {
        BINDINGS.iter().position(|(n, _)| *n == name)
    }

    /// What a built rig depends on: a change rebuilds it (the inputs and the controller's
    /// tunable values do not).
    pub(super) fn build_key(&self) -> BuildKey {
        BuildKey {
            bound: self.bound,
            structure: CarStructure {
                damper: self.damper,
                valve_time_constant: self.valve_time_constant,
            },
            road: self.road,
            use_road_inputs: self.use_road_inputs,
        }
    }

    pub(super) fn paths(&self) -> Vec<(&'static str, f64)> {
        BINDINGS
            .iter()
            .zip(self.bound)
            .flat_map(|(&(_, paths), value)| paths.iter().map(move |&p| (p, value)))
            .collect()
    }

    /// The damper map the controller's inverse model uses: the cars' own map.
    pub(super) fn map(&self) -> CvsaMap {
        let b = &self.bound[MAP_BINDING..MAP_BINDING + 6];
        CvsaMap {
            knee_force_soft: b[0],
            knee_force_hard: b[1],
            slope_soft: b[2],
            slope_hard: b[3],
            knee_velocity: b[4],
            compression_ratio: b[5],
            velocity_regularisation: self.velocity_regularisation,
            ..CvsaMap::REFERENCE
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct BuildKey {
    bound: [f64; BINDINGS.len()],
    pub(super) structure: CarStructure,
    road: FourPosterSpec,
    use_road_inputs: bool,
}
