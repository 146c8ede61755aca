//! From a [`MechanismFile`] to a [`Mechanism`] and a [`System`]: name resolution with path-aware
//! errors, and the construction of bodies, joints and force elements.
use super::{
    FORCE_TYPES, FileError, ForceEntry, ForceSpec, JointSpec, JointType, MechanismFile, PointSpec,
    SIGNAL_TYPES, SignalEntry, SignalSpec, extensions::Extensions, invalid,
};
use crate::mbs::body::{BodyRef, BodyState, Marker, RigidBody, rxyz_orientation};
use crate::mbs::force::{
    AppliedForce, AppliedTorque, Bushing, Curve, ForceElement, Gravity, RotationalSpringDamper,
    SpringDamper, VerticalContact,
};
use crate::mbs::joint::{Joint, JointKind};
use crate::mbs::signal::{Signal, TimeFunction};
use crate::mbs::system::{Mechanism, System};
use nalgebra::{Matrix3, Vector3};

/// Name resolution while building (bodies, points, inputs, signals) with path-aware errors;
/// extension factories use it for their own keys.
pub struct Resolver<'a> {
    file: &'a MechanismFile,
    mechanism: Mechanism,
    extensions: &'a Extensions,
}

impl Resolver<'_> {
    pub fn body(&self, path: &str, name: &str) -> Result<BodyRef, FileError> {
        if name == "ground" {
            return Ok(BodyRef::Ground);
        }
        self.file
            .bodies
            .iter()
            .position(|b| b.name == name)
            .map(BodyRef::Body)
            .ok_or_else(|| invalid(path, format!("unknown body \"{name}\"")))
    }

    pub fn point(&self, path: &str, p: &PointSpec) -> Result<Vector3<f64>, FileError> {
        match p {
            PointSpec::Coordinates(c) => Ok(Vector3::from(*c)),
            PointSpec::Named(n) => self
                .file
                .points
                .get(n)
                .map(|c| Vector3::from(*c))
                .ok_or_else(|| invalid(path, format!("unknown point \"{n}\""))),
        }
    }

    /// The design position of a body's CoM (the origin for the ground).
    pub fn com(&self, body: BodyRef) -> Vector3<f64> {
        body.index()
            .map_or(Vector3::zeros(), |i| self.mechanism.initial[i].position())
    }

    pub fn signal(&self, path: &str, s: &SignalEntry) -> Result<Signal, FileError> {
        match s {
            SignalEntry::Builtin(SignalSpec::Input { name }) => self
                .file
                .inputs
                .iter()
                .position(|n| n == name)
                .map(Signal::Input)
                .ok_or_else(|| {
                    invalid(format!("{path}.name"), format!("unknown input \"{name}\""))
                }),
            _ => self.time_function(path, s).map(Signal::Function),
        }
    }

    /// The time function of a signal (inputs are not time functions).
    pub fn time_function(&self, path: &str, s: &SignalEntry) -> Result<TimeFunction, FileError> {
        time_function(s, self.extensions, path)
    }

    /// Marker on `body` at a design point with the joint frame of `axis` (z) and optional x axis.
    pub fn marker(
        &self,
        path: &str,
        body: BodyRef,
        point: Vector3<f64>,
        axis: Option<&[f64; 3]>,
        axis_x: Option<&[f64; 3]>,
    ) -> Result<Marker, FileError> {
        let frame = match axis {
            None => Matrix3::identity(),
            Some(a) => joint_frame(a, axis_x).ok_or_else(|| {
                invalid(
                    format!("{path}.axis"),
                    "axes must be non-zero and not parallel",
                )
            })?,
        };
        Ok(self.mechanism.marker(body, point, frame))
    }

    /// Marker at a named or literal point on a named body (`body_key`, `point_key` name the keys
    /// in errors), with the identity frame.
    pub fn point_marker(
        &self,
        path: &str,
        body_key: &str,
        body: &str,
        point_key: &str,
        point: &PointSpec,
    ) -> Result<Marker, FileError> {
        let b = self.body(&format!("{path}.{body_key}"), body)?;
        let p = self.point(&format!("{path}.{point_key}"), point)?;
        self.marker(path, b, p, None, None)
    }
}

/// The time function of a signal entry at JSON path `path` (inputs are not time functions), with
/// the signal types of `extensions`.
pub fn time_function(
    s: &SignalEntry,
    extensions: &Extensions,
    path: &str,
) -> Result<TimeFunction, FileError> {
    let spec = match s {
        SignalEntry::Builtin(spec) => spec,
        SignalEntry::Extension(e) => {
            if SIGNAL_TYPES.contains(&e.kind.as_str()) {
                // A built-in type that did not parse: report its own error.
                return e
                    .parse::<SignalSpec>(path)
                    .and_then(|spec| time_function(&SignalEntry::Builtin(spec), extensions, path));
            }
            let factory = extensions.signal(&e.kind).ok_or_else(|| {
                let mut known: Vec<&str> = SIGNAL_TYPES.to_vec();
                known.extend(extensions.signal_types());
                invalid(
                    format!("{path}.type"),
                    format!(
                        "unknown signal type \"{}\" (known: {})",
                        e.kind,
                        known.join(", ")
                    ),
                )
            })?;
            return factory(e, path).map(TimeFunction::Custom);
        }
    };
    Ok(match spec {
        SignalSpec::Constant { value } => TimeFunction::Constant(*value),
        SignalSpec::Polynomial { coefficients } => TimeFunction::Polynomial(coefficients.clone()),
        SignalSpec::Sine {
            amplitude,
            frequency,
            phase,
            offset,
            start,
        } => TimeFunction::Sine {
            amplitude: *amplitude,
            frequency: *frequency,
            phase: *phase,
            offset: *offset,
            start: *start,
        },
        SignalSpec::CosineStep {
            start,
            duration,
            height,
        } => {
            if *duration <= 0.0 {
                return Err(invalid(format!("{path}.duration"), "must be positive"));
            }
            TimeFunction::CosineStep {
                start: *start,
                duration: *duration,
                height: *height,
            }
        }
        SignalSpec::Input { name } => {
            return Err(invalid(
                path,
                format!("input \"{name}\" is not a function of time"),
            ));
        }
    })
}

/// Orthonormal frame with z along `axis` and x along the part of `x_hint` perpendicular to it (or any
/// perpendicular direction).
fn joint_frame(axis: &[f64; 3], x_hint: Option<&[f64; 3]>) -> Option<Matrix3<f64>> {
    let z = Vector3::from(*axis).try_normalize(1e-12)?;
    let hint = match x_hint {
        Some(x) => Vector3::from(*x),
        None => {
            let k = z.iamin();
            Vector3::ith(k, 1.0)
        }
    };
    let x = (hint - z * z.dot(&hint)).try_normalize(1e-9)?;
    Some(Matrix3::from_columns(&[x, z.cross(&x), z]))
}

pub fn check_positive(path: String, value: f64) -> Result<(), FileError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(invalid(path, format!("must be positive, got {value}")))
    }
}

fn curve(path: String, points: &Option<Vec<[f64; 2]>>) -> Result<Option<Curve>, FileError> {
    points
        .as_ref()
        .map(|p| {
            Curve::new(p).ok_or_else(|| {
                invalid(path, "needs at least two points with strictly increasing x")
            })
        })
        .transpose()
}

/// A required key of a joint entry.
fn required<'a, T>(path: &str, key: &str, value: &'a Option<T>) -> Result<&'a T, FileError> {
    value
        .as_ref()
        .ok_or_else(|| invalid(format!("{path}.{key}"), "is required for this joint type"))
}

impl MechanismFile {
    /// Builds the mechanism (bodies in their file positions, no assembly yet) with the built-in
    /// element types only.
    pub fn build_model(&self) -> Result<Mechanism, FileError> {
        self.build_model_with(&Extensions::default())
    }

    /// Builds the mechanism with the element and signal types of `extensions`.
    pub fn build_model_with(&self, extensions: &Extensions) -> Result<Mechanism, FileError> {
        let mut r = Resolver {
            file: self,
            mechanism: Mechanism {
                inputs: self.inputs.clone(),
                ..Mechanism::default()
            },
            extensions,
        };
        let mut names: Vec<(String, String)> = Vec::new();
        let mut claim = |path: String, name: &str| {
            if name == "ground" || name.is_empty() {
                return Err(invalid(path, format!("reserved name \"{name}\"")));
            }
            if let Some((_, other)) = names.iter().find(|(n, _)| *n == name) {
                return Err(invalid(
                    path,
                    format!("the name \"{name}\" is already used at {other}"),
                ));
            }
            names.push((name.to_string(), path));
            Ok(())
        };
        check_positive("solver.max_step".to_string(), self.solver.max_step)?;
        for (i, b) in self.bodies.iter().enumerate() {
            let path = format!("bodies[{i}]");
            claim(format!("{path}.name"), &b.name)?;
            check_positive(format!("{path}.mass"), b.mass)?;
            for (k, &ii) in b.inertia.iter().enumerate() {
                check_positive(format!("{path}.inertia[{k}]"), ii)?;
            }
            let [ixy, ixz, iyz] = b.inertia_products;
            let inertia = Matrix3::new(
                b.inertia[0],
                ixy,
                ixz,
                ixy,
                b.inertia[1],
                iyz,
                ixz,
                iyz,
                b.inertia[2],
            );
            if inertia.cholesky().is_none() {
                return Err(invalid(
                    format!("{path}.inertia_products"),
                    "the inertia tensor is not positive definite",
                ));
            }
            let state = BodyState::new(
                Vector3::from(b.position),
                rxyz_orientation(&Vector3::from(b.rotation_xyz)),
                Vector3::from(b.velocity),
                Vector3::from(b.angular_velocity),
            );
            r.mechanism.add_body(
                RigidBody {
                    name: b.name.clone(),
                    mass: b.mass,
                    inertia,
                },
                state,
            );
        }
        for (i, j) in self.joints.iter().enumerate() {
            let path = format!("joints[{i}]");
            claim(format!("{path}.name"), &j.name)?;
            let joint = build_joint(&r, &path, j)?;
            r.mechanism.joints.push(joint);
        }
        if let Some(g) = self.gravity {
            claim("gravity".to_string(), "gravity")?;
            r.mechanism.forces.push(Box::new(Gravity {
                acceleration: Vector3::from(g),
            }));
        }
        for (i, f) in self.forces.iter().enumerate() {
            let path = format!("forces[{i}]");
            let element = build_force(&r, &path, f)?;
            claim(format!("{path}.name"), element.name())?;
            r.mechanism.forces.push(element);
        }
        Ok(r.mechanism)
    }

    /// Builds the system and applies `initial` (assembly, static equilibrium).
    pub fn build_system(&self) -> Result<System, FileError> {
        self.build_system_with(&Extensions::default())
    }

    /// [`Self::build_system`] with the element and signal types of `extensions`.
    pub fn build_system_with(&self, extensions: &Extensions) -> Result<System, FileError> {
        let mut system = System::new(self.build_model_with(extensions)?)?;
        self.initialize(&mut system)?;
        Ok(system)
    }

    /// Applies `initial` to a system built from this file (e.g. after parameter changes).
    pub fn initialize(&self, system: &mut System) -> Result<(), FileError> {
        if self.initial.static_equilibrium {
            system.static_equilibrium()?;
        } else if self.initial.assemble {
            system.assemble()?;
        }
        system.update_violation();
        Ok(())
    }
}

fn build_joint(r: &Resolver, path: &str, spec: &JointSpec) -> Result<Joint, FileError> {
    let (needed, optional) = spec.kind.keys();
    let present: [(&str, bool); 11] = [
        ("body1", spec.body1.is_some()),
        ("body2", spec.body2.is_some()),
        ("body", spec.body.is_some()),
        ("point", spec.point.is_some()),
        ("point1", spec.point1.is_some()),
        ("point2", spec.point2.is_some()),
        ("axis", spec.axis.is_some()),
        ("axis2", spec.axis2.is_some()),
        ("direction", spec.direction.is_some()),
        ("length", spec.length.is_some()),
        ("function", spec.function.is_some()),
    ];
    for (key, here) in present {
        if here && !needed.contains(&key) && !optional.contains(&key) {
            return Err(invalid(
                format!("{path}.{key}"),
                format!("is not a key of a {:?} joint", spec.kind),
            ));
        }
        if !here && needed.contains(&key) {
            return Err(invalid(
                format!("{path}.{key}"),
                "is required for this joint type",
            ));
        }
    }
    let body = |key: &str, name: &Option<String>| {
        r.body(&format!("{path}.{key}"), required(path, key, name)?)
    };
    let point = |key: &str, p: &Option<PointSpec>| {
        r.point(&format!("{path}.{key}"), required(path, key, p)?)
    };
    let signal = || {
        r.signal(
            &format!("{path}.function"),
            required(path, "function", &spec.function)?,
        )
    };
    let joint = |kind, m1: Marker, m2: Marker| Joint {
        name: spec.name.clone(),
        kind,
        marker1: m1,
        marker2: m2,
    };
    // The common case: two bodies meeting at one point, the joint frame along `axis`.
    let pair = |kind, x: Option<&[f64; 3]>| -> Result<Joint, FileError> {
        let (b1, b2) = (body("body1", &spec.body1)?, body("body2", &spec.body2)?);
        let p = point("point", &spec.point)?;
        let axis = spec.axis.as_ref();
        Ok(joint(
            kind,
            r.marker(path, b1, p, axis, x)?,
            r.marker(path, b2, p, axis, x)?,
        ))
    };
    match spec.kind {
        JointType::Spherical => pair(JointKind::Spherical, None),
        JointType::Revolute => pair(JointKind::Revolute, None),
        JointType::Cylindrical => pair(JointKind::Cylindrical, None),
        JointType::Prismatic => pair(JointKind::Prismatic, None),
        JointType::Fixed => pair(JointKind::Fixed, None),
        JointType::AngleDriver => pair(JointKind::AngleDriver { signal: signal()? }, None),
        JointType::Universal => {
            let (a, a2) = (
                required(path, "axis", &spec.axis)?,
                required(path, "axis2", &spec.axis2)?,
            );
            let dot = Vector3::from(*a)
                .normalize()
                .dot(&Vector3::from(*a2).normalize());
            if dot.abs() > 1e-9 || !dot.is_finite() {
                return Err(invalid(
                    format!("{path}.axis2"),
                    "must be perpendicular to axis",
                ));
            }
            pair(JointKind::Universal, Some(a2))
        }
        JointType::Distance => {
            let (b1, b2) = (body("body1", &spec.body1)?, body("body2", &spec.body2)?);
            let (p1, p2) = (
                point("point1", &spec.point1)?,
                point("point2", &spec.point2)?,
            );
            let length = spec.length.unwrap_or((p2 - p1).norm());
            check_positive(format!("{path}.length"), length)?;
            Ok(joint(
                JointKind::Distance { length },
                r.marker(path, b1, p1, None, None)?,
                r.marker(path, b2, p2, None, None)?,
            ))
        }
        JointType::PointDriver => {
            let b = body("body", &spec.body)?;
            let p = match &spec.point {
                Some(p) => r.point(&format!("{path}.point"), p)?,
                None => r.com(b),
            };
            let direction = Vector3::from(*required(path, "direction", &spec.direction)?)
                .try_normalize(1e-12)
                .ok_or_else(|| invalid(format!("{path}.direction"), "must be non-zero"))?;
            Ok(joint(
                JointKind::PointDriver {
                    direction,
                    signal: signal()?,
                },
                r.marker(path, BodyRef::Ground, Vector3::zeros(), None, None)?,
                r.marker(path, b, p, None, None)?,
            ))
        }
    }
}

fn build_force(
    r: &Resolver,
    path: &str,
    entry: &ForceEntry,
) -> Result<Box<dyn ForceElement>, FileError> {
    let spec = match entry {
        ForceEntry::Builtin(spec) => spec.as_ref(),
        ForceEntry::Extension(e) => {
            if FORCE_TYPES.contains(&e.kind.as_str()) {
                // A built-in type that did not parse: report its own error.
                let spec = e.parse::<ForceSpec>(path)?;
                return build_force(r, path, &ForceEntry::Builtin(Box::new(spec)));
            }
            let factory = r.extensions.force(&e.kind).ok_or_else(|| {
                let mut known: Vec<&str> = FORCE_TYPES.to_vec();
                known.extend(r.extensions.force_types());
                invalid(
                    format!("{path}.type"),
                    format!(
                        "unknown force type \"{}\" (known: {})",
                        e.kind,
                        known.join(", ")
                    ),
                )
            })?;
            return factory(e, r, path);
        }
    };
    let body = |key: &str, name: &str| r.body(&format!("{path}.{key}"), name);
    let point = |key: &str, p: &PointSpec| r.point(&format!("{path}.{key}"), p);
    let signal = |key: &str, s: &Option<SignalEntry>| {
        s.as_ref()
            .map(|s| r.signal(&format!("{path}.{key}"), s))
            .transpose()
    };
    Ok(match spec {
        ForceSpec::SpringDamper {
            name,
            body1,
            point1,
            body2,
            point2,
            stiffness,
            damping,
            free_length,
            stiffness_curve,
            damping_curve,
            actuator,
        } => {
            let (p1, p2) = (point("point1", point1)?, point("point2", point2)?);
            Box::new(SpringDamper {
                name: name.clone(),
                marker1: r.point_marker(path, "body1", body1, "point1", point1)?,
                marker2: r.point_marker(path, "body2", body2, "point2", point2)?,
                stiffness: *stiffness,
                damping: *damping,
                free_length: free_length.unwrap_or((p2 - p1).norm()),
                stiffness_curve: curve(format!("{path}.stiffness_curve"), stiffness_curve)?,
                damping_curve: curve(format!("{path}.damping_curve"), damping_curve)?,
                actuator: signal("actuator", actuator)?,
            })
        }
        ForceSpec::RotationalSpringDamper {
            name,
            body1,
            body2,
            point: p,
            axis,
            stiffness,
            damping,
            free_angle,
        } => {
            let (b1, b2, p) = (
                body("body1", body1)?,
                body("body2", body2)?,
                point("point", p)?,
            );
            Box::new(RotationalSpringDamper {
                name: name.clone(),
                marker1: r.marker(path, b1, p, Some(axis), None)?,
                marker2: r.marker(path, b2, p, Some(axis), None)?,
                stiffness: *stiffness,
                damping: *damping,
                free_angle: *free_angle,
            })
        }
        ForceSpec::Bushing {
            name,
            body1,
            body2,
            point: p,
            stiffness,
            damping,
        } => Box::new(Bushing {
            name: name.clone(),
            marker1: r.point_marker(path, "body1", body1, "point", p)?,
            marker2: r.point_marker(path, "body2", body2, "point", p)?,
            stiffness: *stiffness,
            damping: *damping,
        }),
        ForceSpec::Force {
            name,
            body: b,
            point: p,
            force,
            scale,
        } => {
            let b = body("body", b)?;
            let p = p
                .as_ref()
                .map(|p| point("point", p))
                .transpose()?
                .unwrap_or(r.com(b));
            Box::new(AppliedForce {
                name: name.clone(),
                marker: r.marker(path, b, p, None, None)?,
                force: Vector3::from(*force),
                scale: signal("scale", scale)?,
            })
        }
        ForceSpec::Torque {
            name,
            body: b,
            torque,
            scale,
        } => Box::new(AppliedTorque {
            name: name.clone(),
            body: body("body", b)?,
            torque: Vector3::from(*torque),
            scale: signal("scale", scale)?,
        }),
        ForceSpec::VerticalContact {
            name,
            body: b,
            point: p,
            stiffness,
            damping,
            free_radius,
            road,
            unilateral,
        } => Box::new(VerticalContact {
            name: name.clone(),
            marker: r.point_marker(path, "body", b, "point", p)?,
            stiffness: *stiffness,
            damping: *damping,
            free_radius: *free_radius,
            road: r.signal(&format!("{path}.road"), road)?,
            unilateral: *unilateral,
        }),
    })
}
