//! The double A-arm quarter car of "Optimization Process for Ride Quality of a Nonlinear
//! Suspension Model Based on Newton-Euler's Augmented Formulation", built from
//! `mechanisms/double_a_arm.json`, with its parameters set by name and the CVSA damper of
//! "Optimization of mechatronic systems: application to a modern car equipped with a
//! semi-active suspension" as a selectable damper.
//!
//! The road point A is a kinematic input (no body): the FMU sets z_A, dz_A and the curvature with
//! [`QuarterCar::set_road_hold`] before each communication step.
//!
//! Suspension travel is the vertical wheel-centre displacement relative to the chassis from the
//! design position, (z_W − z_1) − (z_W − z_1)_design, positive in bump (wheel moving up towards
//! the body).
use super::damper::{CvsaDamperElement, DamperModel, DamperReading};
use crate::mbs::body::{BodyRef, Marker};
use crate::mbs::file::{FileError, ForceEntry, ForceSpec, JointType, MechanismFile, SignalEntry};
use crate::mbs::joint::JointReaction;
use crate::mbs::system::{MbsError, Parameter, System};
use nalgebra::Vector3;

/// The mechanism file, embedded.
pub const MECHANISM: &str = include_str!("../../mechanisms/double_a_arm.json");
/// Joint names in `mechanisms/double_a_arm.json`, in output order.
pub const JOINT_NAMES: [&str; 5] = [
    "J1_translational",
    "J2_revolute_c",
    "J3_spherical_b",
    "J4_spherical_d",
    "J5_a",
];
/// Name of the road input.
pub const ROAD_INPUT: &str = "road";
/// Names of the spring, damper and tyre elements.
pub const SPRING: &str = "spring";
pub const DAMPER: &str = "damper";
pub const TYRE: &str = "tyre";
/// The static equilibrium of a design must lie within this suspension travel of the design
/// position [m]: beyond it the linkage nears its dead point in bump (+0.333 m), where the arms
/// carry the load without the spring, and the model has no bump or rebound stops. Nor may it
/// lie near a dead point inside it (the rebound one, near −0.22 m, where a long stiff spring
/// can push the wheel): there the engine's pivot ratio falls below its singular threshold.
pub const MAX_STATIC_TRAVEL: f64 = 0.3;
/// Spring length at the design position |S1 − S4| [m].
pub const SPRING_DESIGN_LENGTH: f64 = 0.45276925690687087;

/// Joint between lower arm and chassis at point a.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointA {
    /// Rotation about x only (stable, the default).
    Revolute,
    /// The paper's table: rotation about and translation along x (statically unstable out of plane).
    Cylindrical,
}

/// What changes the structure of the quarter car (which element types and states it has).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCarStructure {
    pub joint_a: JointA,
    pub damper: DamperModel,
    /// Valve-current lag [s]: 0 (none) or positive (then the damper owns a lag state).
    pub valve_time_constant: f64,
}

impl Default for QuarterCarStructure {
    fn default() -> Self {
        Self {
            joint_a: JointA::Revolute,
            damper: DamperModel::Linear,
            valve_time_constant: 0.0,
        }
    }
}

/// Parameters (SI units); defaults are the mechanism file's values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCarParams {
    /// Masses of chassis quarter, upper arm, knuckle+wheel, lower arm [kg].
    pub m1: f64,
    pub m2: f64,
    pub m3: f64,
    pub m4: f64,
    pub ks: f64,
    pub ns: f64,
    pub kt: f64,
    pub nt: f64,
    /// Spring free length [m].
    pub ls0: f64,
    pub joint_a: JointA,
    /// Unilateral tyre (Fz = max(0, ·)).
    pub tyre_liftoff: bool,
}

impl Default for QuarterCarParams {
    fn default() -> Self {
        Self {
            m1: 420.0,
            m2: 2.0,
            m3: 36.0,
            m4: 4.5,
            ks: 72000.0,
            ns: 5800.0,
            kt: 250000.0,
            nt: 150.0,
            ls0: 0.5419536576057864,
            joint_a: JointA::Revolute,
            tyre_liftoff: false,
        }
    }
}

impl QuarterCarParams {
    /// Every numeric parameter with its path in the mechanism.
    pub fn paths(&self) -> [(&'static str, f64); 10] {
        [
            ("chassis_quarter.mass", self.m1),
            ("upper_arm.mass", self.m2),
            ("knuckle_wheel.mass", self.m3),
            ("lower_arm.mass", self.m4),
            ("spring.stiffness", self.ks),
            ("damper.linear_damping", self.ns),
            ("tyre.stiffness", self.kt),
            ("tyre.damping", self.nt),
            ("spring.free_length", self.ls0),
            ("tyre.unilateral", f64::from(u8::from(self.tyre_liftoff))),
        ]
    }

    pub fn structure(&self) -> QuarterCarStructure {
        QuarterCarStructure {
            joint_a: self.joint_a,
            ..QuarterCarStructure::default()
        }
    }
}

/// Outputs at the current time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCarOutputs {
    /// Sprung-mass (chassis) vertical position, velocity, acceleration.
    pub z1: f64,
    pub v1: f64,
    pub a1: f64,
    pub wheel_centre: Vector3<f64>,
    pub spring_length: f64,
    /// Spring tension force (negative in compression).
    pub spring_force: f64,
    /// The damper's length, rate, force, current and pressures.
    pub damper: DamperReading,
    /// Vertical tyre force on the wheel.
    pub tyre_force: f64,
    /// See the module documentation.
    pub suspension_travel: f64,
    /// Position and velocity constraint violation norms.
    pub violation: (f64, f64),
    /// Reactions of [`JOINT_NAMES`] in that order.
    pub reactions: [JointReaction; 5],
}

/// The quarter car, ready to step.
#[derive(Clone)]
pub struct QuarterCar {
    system: System,
    chassis: usize,
    /// Wheel centre W on the knuckle.
    wheel_centre: Marker,
    spring: usize,
    damper: usize,
    tyre: usize,
    road: usize,
    current: Parameter,
    joints: [usize; 5],
    design_relative_z: f64,
}

/// Where the road height z_A(t) comes from.
#[derive(Debug, Clone)]
pub enum Road {
    /// Set from outside with [`QuarterCar::set_road_hold`]; the initial height for the equilibrium.
    External { z0: f64 },
    /// A prescribed function of time (e.g. for validation runs against an exact road).
    Function(SignalEntry),
}

/// The quarter-car mechanism file with `structure` applied and the tyre on `road`.
pub fn mechanism(structure: &QuarterCarStructure, road: &Road) -> Result<MechanismFile, FileError> {
    let mut file = MechanismFile::from_json(MECHANISM)?;
    if let Some(j) = file.joints.iter_mut().find(|j| j.name == JOINT_NAMES[4]) {
        j.kind = match structure.joint_a {
            JointA::Revolute => JointType::Revolute,
            JointA::Cylindrical => JointType::Cylindrical,
        };
    }
    file.inputs = vec![ROAD_INPUT.to_string()];
    if let Some(ForceEntry::Extension(damper)) = file.force_mut(DAMPER) {
        damper
            .fields
            .insert("model".into(), structure.damper.name().into());
        damper.fields.insert(
            "valve_time_constant".into(),
            structure.valve_time_constant.into(),
        );
    }
    if let Some(ForceEntry::Builtin(spec)) = file.force_mut(TYRE)
        && let ForceSpec::VerticalContact {
            road: road_signal, ..
        } = spec.as_mut()
    {
        *road_signal = match road {
            Road::External { .. } => SignalEntry::Builtin(crate::mbs::file::SignalSpec::Input {
                name: ROAD_INPUT.to_string(),
            }),
            Road::Function(f) => f.clone(),
        };
    }
    Ok(file)
}

fn missing(what: &str) -> FileError {
    FileError::Model(MbsError::InvalidModel {
        reason: format!("quarter-car mechanism lacks {what}"),
    })
}

impl QuarterCar {
    /// Builds the quarter car with the numeric parameters `values` (paths and values) and brings
    /// it to the static equilibrium with the road at its initial height: first that of the
    /// mechanism file's design, then, by continuation, that of `values` on the same assembly
    /// branch ([`System::continue_equilibrium`]); a design whose equilibrium that branch does
    /// not reach is an error naming its parameters.
    pub fn build(
        structure: &QuarterCarStructure,
        values: &[(&str, f64)],
        road: Road,
    ) -> Result<Self, FileError> {
        let file = mechanism(structure, &road)?;
        let system = System::new(file.build_model_with(&super::extensions())?)?;
        let targets = values
            .iter()
            .map(|&(path, value)| Ok((system.parameter(path)?, path, value)))
            .collect::<Result<Vec<_>, MbsError>>()?;
        let find_body = |s: &System, n: &str| s.body_index(n).ok_or_else(|| missing(n));
        let find_force = |s: &System, n: &str| s.force_index(n).ok_or_else(|| missing(n));
        let chassis = find_body(&system, "chassis_quarter")?;
        let wheel = find_body(&system, "knuckle_wheel")?;
        let mut joints = [0; 5];
        for (k, name) in JOINT_NAMES.iter().enumerate() {
            joints[k] = system.joint_index(name).ok_or_else(|| missing(name))?;
        }
        let road_input = system
            .inputs()
            .index_of(ROAD_INPUT)
            .ok_or_else(|| missing(ROAD_INPUT))?;
        let w = file
            .points
            .get("W")
            .map(|p| Vector3::from(*p))
            .ok_or_else(|| missing("point W"))?;
        let knuckle = system.states().body(wheel);
        let wheel_centre = Marker {
            body: BodyRef::Body(wheel),
            point: knuckle.rotation().transpose() * (w - knuckle.position()),
            frame: nalgebra::Matrix3::identity(),
        };
        let design_relative_z = w.z - system.states().body(chassis).position().z;
        let damper = find_force(&system, DAMPER)?;
        if system.element::<CvsaDamperElement>(damper).is_none() {
            return Err(missing("a CVSA damper named \"damper\""));
        }
        let current = system.parameter("damper.current")?;
        let mut car = Self {
            spring: find_force(&system, SPRING)?,
            tyre: find_force(&system, TYRE)?,
            system,
            chassis,
            wheel_centre,
            damper,
            road: road_input,
            current,
            joints,
            design_relative_z,
        };
        if let Road::External { .. } = road {
            car.set_road_hold(0.0, 0.0, 0.0);
        }
        car.system.static_equilibrium()?;
        let (chassis, wheel_centre) = (car.chassis, car.wheel_centre);
        car.system.continue_equilibrium(&targets, |system| {
            let s = system.states();
            let travel = (s.marker_position(&wheel_centre).z - s.body(chassis).position().z)
                - design_relative_z;
            let pivot = system.pivot_ratio();
            if travel.abs() > MAX_STATIC_TRAVEL {
                Err(format!(
                    "the static equilibrium lies at {travel:.3} m of suspension travel, beyond \
                     the ±{MAX_STATIC_TRAVEL} m the spring carries the car through (at +0.333 m \
                     the linkage reaches its dead point, where the arms carry the load without \
                     the spring)"
                ))
            } else if system.near_singular() {
                Err(format!(
                    "the static equilibrium (travel {travel:.3} m) lies at the linkage's dead \
                     point: its constraints are nearly dependent (pivot ratio {pivot:.1e}, below \
                     {:.0e}), so the arms, not the spring, carry the load, and every step would \
                     have to refactorise the linkage at every stage",
                    system.settings.singular_pivot_ratio
                ))
            } else {
                Ok(())
            }
        })?;
        if let Road::External { z0 } = road {
            // The road height moves the whole car: the same configuration, raised.
            car.set_road_hold(z0, 0.0, 0.0);
            car.system.static_equilibrium()?;
        }
        Ok(car)
    }

    /// [`Self::build`] with the parameters of `params`.
    pub fn new(params: &QuarterCarParams, road: Road) -> Result<Self, FileError> {
        Self::build(&params.structure(), &params.paths(), road)
    }

    pub fn system(&self) -> &System {
        &self.system
    }
    /// For changing settings, parameters or states.
    pub fn system_mut(&mut self) -> &mut System {
        &mut self.system
    }
    pub fn time(&self) -> f64 {
        self.system.time()
    }

    /// The damper's commanded valve current [A].
    pub fn set_valve_current(&mut self, current: f64) -> Result<(), MbsError> {
        self.system.set_parameter(self.current, current)
    }

    /// Road height z_A and its rate at the current time (held with a curvature estimated from
    /// the previous rate); only effective with [`Road::External`].
    pub fn set_road(&mut self, z: f64, dz: f64) {
        let t = self.system.time();
        self.system.inputs_mut().set(self.road, t, z, dz);
    }

    /// Road height z_A, rate and curvature at the current time, held as
    /// z + dz τ + ½ ddz τ² (τ = t − t_set); the motion then depends on the state and these alone.
    pub fn set_road_hold(&mut self, z: f64, dz: f64, ddz: f64) {
        let t = self.system.time();
        self.system
            .inputs_mut()
            .set_with_acceleration(self.road, t, z, dz, ddz);
    }

    /// Advances one communication interval `dt` with internal steps of at most `max_step`.
    pub fn advance(&mut self, dt: f64, max_step: f64) -> Result<(), MbsError> {
        self.system.advance(dt, max_step)
    }

    /// Outputs at the current state (evaluates the dynamics once for a1 and the reactions).
    pub fn outputs(&mut self) -> QuarterCarOutputs {
        self.system.evaluate_dynamics();
        let system = &self.system;
        let s = system.states();
        let chassis = s.body(self.chassis);
        let wheel = s.marker_position(&self.wheel_centre);
        let spring = system
            .measure(self.spring)
            .map_or((f64::NAN, f64::NAN), |m| (m.coordinate, m.force));
        let tyre = system.measure(self.tyre).map_or(f64::NAN, |m| m.force);
        let damper = system
            .element::<CvsaDamperElement>(self.damper)
            .map(|d| {
                d.reading(
                    &system.context(),
                    system.element_state(self.damper).continuous,
                )
            })
            .unwrap_or(DamperReading {
                length: f64::NAN,
                velocity: f64::NAN,
                force: f64::NAN,
                current: f64::NAN,
                p_rebound: f64::NAN,
                p_compression: f64::NAN,
                gas_force: f64::NAN,
            });
        QuarterCarOutputs {
            z1: chassis.position().z,
            v1: chassis.velocity().z,
            a1: system.acceleration(self.chassis)[0].z,
            wheel_centre: wheel,
            spring_length: spring.0,
            spring_force: spring.1,
            damper,
            tyre_force: tyre,
            suspension_travel: (wheel.z - chassis.position().z) - self.design_relative_z,
            violation: system.violation(),
            reactions: self.joints.map(|j| system.joint_reaction(j)),
        }
    }
}
