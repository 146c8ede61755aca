//! Mechanisms as data: the JSON format documented in `docs/mechanism_format.md`.
//!
//! Syntax and type errors come from serde_json with line and column; semantic errors (unknown body or
//! point names, bad curves, ...) name the JSON path of the offending key, e.g. `joints[2].body2`.
//! Element and signal types beyond the built-in ones come from [`Extensions`] (the vehicle layer
//! registers its tyre, CVSA damper, anti-roll bar and road profiles there).
//!
//! - [`build`]: name resolution ([`Resolver`]) and the construction of bodies, joints, elements;
//! - [`extensions`]: the registry of element and signal types defined outside the engine.
use crate::mbs::system::MbsError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

pub mod build;
pub mod extensions;

pub use build::Resolver;
pub use extensions::{ExtensionSpec, Extensions};

/// Errors loading a mechanism file.
#[derive(Debug, Clone, PartialEq)]
pub enum FileError {
    Io {
        file: String,
        message: String,
    },
    /// JSON syntax or schema error (serde_json message with line and column).
    Parse {
        line: usize,
        column: usize,
        message: String,
    },
    /// Semantic error at a JSON path.
    Invalid {
        path: String,
        message: String,
    },
    /// The mechanism could not be assembled or brought to equilibrium.
    Model(MbsError),
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileError::Io { file, message } => write!(f, "{file}: {message}"),
            FileError::Parse { message, .. } => write!(f, "{message}"),
            FileError::Invalid { path, message } => write!(f, "{path}: {message}"),
            FileError::Model(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for FileError {}

impl From<MbsError> for FileError {
    fn from(e: MbsError) -> Self {
        FileError::Model(e)
    }
}

pub fn invalid(path: impl Into<String>, message: impl Into<String>) -> FileError {
    FileError::Invalid {
        path: path.into(),
        message: message.into(),
    }
}

/// A point: a name from `points` or global design coordinates.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PointSpec {
    Named(String),
    Coordinates([f64; 3]),
}

/// A built-in prescribed signal.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SignalSpec {
    Constant {
        value: f64,
    },
    Polynomial {
        coefficients: Vec<f64>,
    },
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        offset: f64,
        #[serde(default)]
        start: f64,
    },
    CosineStep {
        start: f64,
        duration: f64,
        height: f64,
    },
    /// An external input declared in `inputs`.
    Input {
        name: String,
    },
}

/// The built-in signal type names (an entry of another type goes to the extensions).
const SIGNAL_TYPES: [&str; 5] = ["constant", "polynomial", "sine", "cosine_step", "input"];

/// A signal entry: built-in, or of a type an extension defines.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SignalEntry {
    Builtin(SignalSpec),
    Extension(ExtensionSpec),
}

fn default_true() -> bool {
    true
}
fn default_max_step() -> f64 {
    1e-3
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    pub name: String,
    pub mass: f64,
    /// Principal moments (Ixx, Iyy, Izz) about the CoM in body axes.
    pub inertia: [f64; 3],
    /// Products of inertia (Ixy, Ixz, Iyz) in body axes.
    #[serde(default)]
    pub inertia_products: [f64; 3],
    pub position: [f64; 3],
    /// Initial orientation as Rxyz Cardan angles [rad].
    #[serde(default)]
    pub rotation_xyz: [f64; 3],
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Global angular velocity [rad/s].
    #[serde(default)]
    pub angular_velocity: [f64; 3],
}

/// Joint types (the `type` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointType {
    Spherical,
    Revolute,
    Cylindrical,
    Prismatic,
    Universal,
    Distance,
    Fixed,
    PointDriver,
    AngleDriver,
}

impl JointType {
    /// The keys this type needs beyond `type` and `name`, and the ones it may have.
    pub fn keys(self) -> (&'static [&'static str], &'static [&'static str]) {
        match self {
            JointType::Spherical | JointType::Fixed => (&["body1", "body2", "point"], &[]),
            JointType::Revolute | JointType::Cylindrical | JointType::Prismatic => {
                (&["body1", "body2", "point", "axis"], &[])
            }
            JointType::Universal => (&["body1", "body2", "point", "axis", "axis2"], &[]),
            JointType::Distance => (&["body1", "point1", "body2", "point2"], &["length"]),
            JointType::PointDriver => (&["body", "direction", "function"], &["point"]),
            JointType::AngleDriver => (&["body1", "body2", "point", "axis", "function"], &[]),
        }
    }
}

/// A joint: the fields every joint type shares, with the type deciding which are required
/// ([`JointType::keys`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    #[serde(rename = "type")]
    pub kind: JointType,
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body1: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body2: Option<String>,
    /// The body of a point driver.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<PointSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point1: Option<PointSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point2: Option<PointSpec>,
    /// The joint axis (z of the joint frame); for a universal joint the cross axis in body 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// The cross axis of a universal joint in body 2 (perpendicular to `axis`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis2: Option<[f64; 3]>,
    /// A point driver's global direction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// A distance joint's length (default: the design distance).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// A driver's prescribed motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub function: Option<SignalEntry>,
}

/// A built-in force element.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ForceSpec {
    SpringDamper {
        name: String,
        body1: String,
        point1: PointSpec,
        body2: String,
        point2: PointSpec,
        #[serde(default)]
        stiffness: f64,
        #[serde(default)]
        damping: f64,
        /// Defaults to the design length (no preload).
        #[serde(default)]
        free_length: Option<f64>,
        /// [[deflection, force], ...] replacing `stiffness`.
        #[serde(default)]
        stiffness_curve: Option<Vec<[f64; 2]>>,
        /// [[velocity, force], ...] replacing `damping`.
        #[serde(default)]
        damping_curve: Option<Vec<[f64; 2]>>,
        #[serde(default)]
        actuator: Option<SignalEntry>,
    },
    RotationalSpringDamper {
        name: String,
        body1: String,
        body2: String,
        point: PointSpec,
        axis: [f64; 3],
        #[serde(default)]
        stiffness: f64,
        #[serde(default)]
        damping: f64,
        #[serde(default)]
        free_angle: f64,
    },
    Bushing {
        name: String,
        body1: String,
        body2: String,
        point: PointSpec,
        stiffness: [f64; 6],
        #[serde(default)]
        damping: [f64; 6],
    },
    Force {
        name: String,
        body: String,
        #[serde(default)]
        point: Option<PointSpec>,
        force: [f64; 3],
        #[serde(default)]
        scale: Option<SignalEntry>,
    },
    Torque {
        name: String,
        body: String,
        torque: [f64; 3],
        #[serde(default)]
        scale: Option<SignalEntry>,
    },
    /// Vertical point-follower contact on a road height signal.
    VerticalContact {
        name: String,
        body: String,
        point: PointSpec,
        stiffness: f64,
        #[serde(default)]
        damping: f64,
        free_radius: f64,
        road: SignalEntry,
        #[serde(default)]
        unilateral: bool,
    },
}

/// The built-in force type names (an entry of another type goes to the extensions).
const FORCE_TYPES: [&str; 6] = [
    "spring_damper",
    "rotational_spring_damper",
    "bushing",
    "force",
    "torque",
    "vertical_contact",
];

/// A force entry: built-in, or of a type an extension defines.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ForceEntry {
    Builtin(Box<ForceSpec>),
    Extension(ExtensionSpec),
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Newton assembly from the approximate positions (and consistent velocities).
    #[serde(default = "default_true")]
    pub assemble: bool,
    /// Start in the static equilibrium (zero velocities).
    #[serde(default)]
    pub static_equilibrium: bool,
}

impl Default for InitialSpec {
    fn default() -> Self {
        Self {
            assemble: true,
            static_equilibrium: false,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Largest internal step [s].
    #[serde(default = "default_max_step")]
    pub max_step: f64,
}

impl Default for SolverSpec {
    fn default() -> Self {
        Self {
            max_step: default_max_step(),
        }
    }
}

/// A mechanism file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismFile {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
    /// Named global design points.
    #[serde(default)]
    pub points: BTreeMap<String, [f64; 3]>,
    /// Names of external inputs (set from outside, e.g. the road by an FMU).
    #[serde(default)]
    pub inputs: Vec<String>,
    pub bodies: Vec<BodySpec>,
    #[serde(default)]
    pub joints: Vec<JointSpec>,
    #[serde(default)]
    pub forces: Vec<ForceEntry>,
    #[serde(default)]
    pub initial: InitialSpec,
    #[serde(default)]
    pub solver: SolverSpec,
}

impl MechanismFile {
    pub fn from_json(text: &str) -> Result<Self, FileError> {
        serde_json::from_str(text).map_err(|e| FileError::Parse {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })
    }

    pub fn load(path: &Path) -> Result<Self, FileError> {
        let text = std::fs::read_to_string(path).map_err(|e| FileError::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_json(&text).map_err(|e| match e {
            FileError::Parse {
                line,
                column,
                message,
            } => FileError::Parse {
                line,
                column,
                message: format!("{}: {message}", path.display()),
            },
            other => other,
        })
    }

    /// Sets a file-level setting by its JSON path (`solver.max_step`, `initial.assemble`,
    /// `initial.static_equilibrium`; booleans as 0 or 1). Returns false for a path outside
    /// `solver` and `initial` (a parameter of the system, see
    /// [`crate::mbs::System::set_parameter_path`]); an unknown key inside them is an error.
    pub fn set(&mut self, path: &str, value: f64) -> Result<bool, FileError> {
        let flag = |value: f64| match value {
            0.0 => Ok(false),
            1.0 => Ok(true),
            other => Err(invalid(
                path,
                format!("must be 0 or 1 (false or true), got {other}"),
            )),
        };
        match path {
            "solver.max_step" => {
                build::check_positive(path.to_string(), value)?;
                self.solver.max_step = value;
            }
            "initial.assemble" => self.initial.assemble = flag(value)?,
            "initial.static_equilibrium" => self.initial.static_equilibrium = flag(value)?,
            _ if path.starts_with("solver.") || path.starts_with("initial.") => {
                return Err(invalid(
                    path,
                    "unknown setting (solver.max_step, initial.assemble, initial.static_equilibrium)",
                ));
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// The force entry named `name`.
    pub fn force_mut(&mut self, name: &str) -> Option<&mut ForceEntry> {
        self.forces.iter_mut().find(|f| f.name() == name)
    }
}

impl ForceEntry {
    pub fn name(&self) -> &str {
        match self {
            ForceEntry::Builtin(spec) => spec.name(),
            ForceEntry::Extension(e) => &e.name,
        }
    }
}

impl ForceSpec {
    pub fn name(&self) -> &str {
        match self {
            ForceSpec::SpringDamper { name, .. }
            | ForceSpec::RotationalSpringDamper { name, .. }
            | ForceSpec::Bushing { name, .. }
            | ForceSpec::Force { name, .. }
            | ForceSpec::Torque { name, .. }
            | ForceSpec::VerticalContact { name, .. } => name,
        }
    }
}
