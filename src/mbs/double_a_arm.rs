//! Quarter car with a double A-arm suspension (paper A, `/work/shared/specs/double_a_arm.json`), built
//! from `mechanisms/double_a_arm.json` with parameter overrides, for use by the FMU layer.
//!
//! The road point A is a kinematic input (no body): the FMU sets z_A and dz_A with
//! [`QuarterCar::set_road`] before each communication step; inside the step the input is a first-order
//! hold z_A + dz_A (t − t_set).
//!
//! Suspension travel is defined as the vertical wheel-centre displacement relative to the chassis
//! from the design position, (z_W − z_1) − (z_W − z_1)_design, positive in bump (wheel moving up
//! towards the body). The spring length change from design is available as
//! `spring_length − SPRING_DESIGN_LENGTH`.
use crate::mbs::body::{BodyRef, Marker};
use crate::mbs::file::{FileError, ForceSpec, JointSpec, MechanismFile, SignalSpec};
use crate::mbs::joint::JointReaction;
use crate::mbs::system::{MbsError, System};
use nalgebra::Vector3;

const MECHANISM: &str = include_str!("../../mechanisms/double_a_arm.json");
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
/// Spring length at the design position |S1 − S4| [m].
pub const SPRING_DESIGN_LENGTH: f64 = 0.45276925690687087;

/// Joint between lower arm and chassis at point a.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointA {
    /// Rotation about x only (stable, the default).
    Revolute,
    /// Paper A's table: rotation about and translation along x (statically unstable out of plane).
    Cylindrical,
}

/// Parameters (SI units); defaults are the spec values.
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

/// Outputs at the current time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuarterCarOutputs {
    /// Sprung-mass (chassis) vertical position, velocity, acceleration.
    pub z1: f64,
    pub v1: f64,
    pub a1: f64,
    pub wheel_centre: Vector3<f64>,
    pub spring_length: f64,
    /// Spring-damper tension force (negative in compression).
    pub spring_force: f64,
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
pub struct QuarterCar {
    system: System,
    chassis: usize,
    /// Wheel centre W on the knuckle.
    wheel_centre: Marker,
    spring: usize,
    tyre: usize,
    road: usize,
    joints: [usize; 5],
    design_relative_z: f64,
}

/// Where the road height z_A(t) comes from.
#[derive(Debug, Clone)]
pub enum Road {
    /// Set from outside with [`QuarterCar::set_road`]; the initial height for the equilibrium.
    External { z0: f64 },
    /// A prescribed function of time (e.g. for validation runs against an exact road).
    Function(SignalSpec),
}

/// The quarter-car mechanism file with `params` applied and the tyre on `road`.
pub fn mechanism(params: &QuarterCarParams, road: &Road) -> Result<MechanismFile, FileError> {
    let mut file = MechanismFile::from_json(MECHANISM)?;
    for (name, mass) in [
        ("chassis_quarter", params.m1),
        ("upper_arm", params.m2),
        ("knuckle_wheel", params.m3),
        ("lower_arm", params.m4),
    ] {
        if let Some(b) = file.bodies.iter_mut().find(|b| b.name == name) {
            b.mass = mass;
        }
    }
    for j in &mut file.joints {
        if let JointSpec::Revolute {
            name,
            body1,
            body2,
            point,
            axis,
        }
        | JointSpec::Cylindrical {
            name,
            body1,
            body2,
            point,
            axis,
        } = j
            && name == JOINT_NAMES[4]
        {
            let (name, body1, body2, point, axis) = (
                name.clone(),
                body1.clone(),
                body2.clone(),
                point.clone(),
                *axis,
            );
            *j = match params.joint_a {
                JointA::Revolute => JointSpec::Revolute {
                    name,
                    body1,
                    body2,
                    point,
                    axis,
                },
                JointA::Cylindrical => JointSpec::Cylindrical {
                    name,
                    body1,
                    body2,
                    point,
                    axis,
                },
            };
        }
    }
    file.inputs = vec![ROAD_INPUT.to_string()];
    for f in &mut file.forces {
        match f {
            ForceSpec::SpringDamper {
                stiffness,
                damping,
                free_length,
                ..
            } => {
                (*stiffness, *damping, *free_length) = (params.ks, params.ns, Some(params.ls0));
            }
            ForceSpec::VerticalContact {
                stiffness,
                damping,
                road: road_signal,
                unilateral,
                ..
            } => {
                (*stiffness, *damping, *unilateral) = (params.kt, params.nt, params.tyre_liftoff);
                *road_signal = match road {
                    Road::External { .. } => SignalSpec::Input {
                        name: ROAD_INPUT.to_string(),
                    },
                    Road::Function(f) => f.clone(),
                };
            }
            _ => {}
        }
    }
    Ok(file)
}

fn missing(what: &str) -> FileError {
    FileError::Model(MbsError::InvalidModel {
        reason: format!("quarter-car mechanism lacks {what}"),
    })
}

impl QuarterCar {
    /// Builds the quarter car and brings it to the static equilibrium with the road at its initial
    /// height.
    pub fn new(params: &QuarterCarParams, road: Road) -> Result<Self, FileError> {
        let file = mechanism(params, &road)?;
        let mut system = System::new(file.build_model()?)?;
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
        let spring = find_force(&system, "spring_damper")?;
        let tyre = find_force(&system, "tyre")?;
        if let Road::External { z0 } = road {
            system.inputs_mut().set(road_input, 0.0, z0, 0.0);
        }
        system.static_equilibrium()?;
        Ok(Self {
            system,
            chassis,
            wheel_centre,
            spring,
            tyre,
            road: road_input,
            joints,
            design_relative_z,
        })
    }

    pub fn system(&self) -> &System {
        &self.system
    }
    /// For adding force elements (e.g. an active damper) or changing settings.
    pub fn system_mut(&mut self) -> &mut System {
        &mut self.system
    }
    pub fn time(&self) -> f64 {
        self.system.time()
    }

    /// Road height z_A and its rate at the current time (held as a first-order hold until reset);
    /// only effective with [`Road::External`].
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
        let s = self.system.states();
        let chassis = s.body(self.chassis);
        let wheel = s.marker_position(&self.wheel_centre);
        let spring = self
            .system
            .measure(self.spring)
            .map_or((f64::NAN, f64::NAN), |m| (m.coordinate, m.force));
        let tyre = self.system.measure(self.tyre).map_or(f64::NAN, |m| m.force);
        QuarterCarOutputs {
            z1: chassis.position().z,
            v1: chassis.velocity().z,
            a1: self.system.acceleration(self.chassis)[0].z,
            wheel_centre: wheel,
            spring_length: spring.0,
            spring_force: spring.1,
            tyre_force: tyre,
            suspension_travel: (wheel.z - chassis.position().z) - self.design_relative_z,
            violation: self.system.violation(),
            reactions: self.joints.map(|j| self.system.joint_reaction(j)),
        }
    }
}
