//! Named parameters: every numeric field of a body, joint or force element is addressed by the
//! path `<name>.<field>`, where `<name>` is the (unique) name of the body, joint or element and
//! `<field>` one of its parameter names. Names may contain dots (`FL.spring.stiffness` is the field
//! `stiffness` of the element `FL.spring`): the longest name that is a prefix of the path wins.
//!
//! - bodies: `mass`, `inertia.xx`, `inertia.yy`, `inertia.zz`, `inertia.xy`, `inertia.xz`,
//!   `inertia.yz` (body axes, about the CoM);
//! - joints: `length` of a distance joint;
//! - force elements: [`crate::mbs::ForceElement::parameters`].
//!
//! A path is resolved once into a [`Parameter`] handle; reading and writing through it is a load
//! and a store (plus the derived quantities: a new mass updates M⁻¹).
use super::{MbsError, System};
use crate::mbs::joint::JointKind;

/// A resolved parameter path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    BodyMass(usize),
    /// Inertia tensor entry (row, column) of a body.
    BodyInertia(usize, usize, usize),
    DistanceLength(usize),
    Element(usize, usize),
}

const INERTIA_FIELDS: [(&str, usize, usize); 6] = [
    ("inertia.xx", 0, 0),
    ("inertia.yy", 1, 1),
    ("inertia.zz", 2, 2),
    ("inertia.xy", 0, 1),
    ("inertia.xz", 0, 2),
    ("inertia.yz", 1, 2),
];

fn unknown(path: &str, reason: impl Into<String>) -> MbsError {
    MbsError::Parameter {
        path: path.to_string(),
        reason: reason.into(),
    }
}

impl System {
    /// Resolves a parameter path (see the module documentation).
    pub fn parameter(&self, path: &str) -> Result<Parameter, MbsError> {
        let split = |name: &str| {
            path.strip_prefix(name)
                .and_then(|rest| rest.strip_prefix('.'))
                .map(|field| (name.len(), field))
        };
        let mut best: Option<(usize, Result<Parameter, String>)> = None;
        let mut consider = |len: usize, found: Result<Parameter, String>| {
            if best.as_ref().is_none_or(|(l, _)| len > *l) {
                best = Some((len, found));
            }
        };
        for (i, b) in self.bodies.iter().enumerate() {
            if let Some((len, field)) = split(&b.name) {
                let found = if field == "mass" {
                    Ok(Parameter::BodyMass(i))
                } else {
                    INERTIA_FIELDS
                        .iter()
                        .find(|(f, _, _)| *f == field)
                        .map(|&(_, r, c)| Parameter::BodyInertia(i, r, c))
                        .ok_or_else(|| {
                            format!(
                                "body '{}' has no parameter '{field}' (it has mass, inertia.xx, \
                                 inertia.yy, inertia.zz, inertia.xy, inertia.xz, inertia.yz)",
                                b.name
                            )
                        })
                };
                consider(len, found);
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            if let Some((len, field)) = split(&j.name) {
                let found = match (&j.kind, field) {
                    (JointKind::Distance { .. }, "length") => Ok(Parameter::DistanceLength(i)),
                    _ => Err(format!("joint '{}' has no parameter '{field}'", j.name)),
                };
                consider(len, found);
            }
        }
        for (i, f) in self.forces.iter().enumerate() {
            if let Some((len, field)) = split(f.name()) {
                let names = f.parameters();
                let found = names
                    .iter()
                    .position(|n| *n == field)
                    .map(|k| Parameter::Element(i, k))
                    .ok_or_else(|| {
                        format!(
                            "element '{}' has no parameter '{field}' (it has: {})",
                            f.name(),
                            names.join(", ")
                        )
                    });
                consider(len, found);
            }
        }
        match best {
            Some((_, found)) => found.map_err(|reason| unknown(path, reason)),
            None => Err(unknown(
                path,
                "no body, joint or force element has a name that starts this path",
            )),
        }
    }

    /// Every parameter path of the system with its current value (for listings and tests).
    pub fn parameter_paths(&self) -> Vec<(String, Parameter)> {
        let mut out = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            out.push((format!("{}.mass", b.name), Parameter::BodyMass(i)));
            for (f, r, c) in INERTIA_FIELDS {
                out.push((format!("{}.{f}", b.name), Parameter::BodyInertia(i, r, c)));
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            if matches!(j.kind, JointKind::Distance { .. }) {
                out.push((format!("{}.length", j.name), Parameter::DistanceLength(i)));
            }
        }
        for (i, f) in self.forces.iter().enumerate() {
            for (k, n) in f.parameters().iter().enumerate() {
                out.push((format!("{}.{n}", f.name()), Parameter::Element(i, k)));
            }
        }
        out
    }

    pub fn get_parameter(&self, p: Parameter) -> f64 {
        match p {
            Parameter::BodyMass(i) => self.bodies[i].mass,
            Parameter::BodyInertia(i, r, c) => self.bodies[i].inertia[(r, c)],
            Parameter::DistanceLength(j) => match self.joints[j].kind {
                JointKind::Distance { length } => length,
                _ => f64::NAN,
            },
            Parameter::Element(i, k) => self.forces[i].parameter(k),
        }
    }

    /// Sets a parameter. A value the body or element refuses (not finite, a non-positive mass,
    /// an inertia that is not positive definite, an element's own check) leaves it unchanged.
    pub fn set_parameter(&mut self, p: Parameter, value: f64) -> Result<(), MbsError> {
        let name = |s: &Self| match p {
            Parameter::BodyMass(i) | Parameter::BodyInertia(i, _, _) => s.bodies[i].name.clone(),
            Parameter::DistanceLength(j) => s.joints[j].name.clone(),
            Parameter::Element(i, _) => s.forces[i].name().to_string(),
        };
        let refuse = |s: &Self, reason: String| MbsError::Parameter {
            path: name(s),
            reason,
        };
        if !value.is_finite() {
            return Err(refuse(self, format!("{value} is not a finite number")));
        }
        match p {
            Parameter::BodyMass(i) | Parameter::BodyInertia(i, _, _) => {
                let mut body = self.bodies[i].clone();
                match p {
                    Parameter::BodyInertia(_, r, c) => {
                        body.inertia[(r, c)] = value;
                        body.inertia[(c, r)] = value;
                    }
                    _ => body.mass = value,
                }
                let positive_definite = body.inertia.cholesky().is_some();
                let inverse = Self::inverse_inertia(&body).filter(|_| positive_definite);
                let Some(inverse) = inverse else {
                    return Err(refuse(
                        self,
                        format!(
                            "{value} leaves no positive mass and positive-definite inertia \
                             (mass {}, inertia {:?})",
                            body.mass,
                            body.inertia.as_slice()
                        ),
                    ));
                };
                self.ws.inv_mass[i] = 1.0 / body.mass;
                self.inv_inertia_body[i] = inverse;
                self.bodies[i] = body;
            }
            Parameter::DistanceLength(j) => {
                if value <= 0.0 {
                    return Err(refuse(self, format!("length {value} must be positive")));
                }
                if let JointKind::Distance { length } = &mut self.joints[j].kind {
                    *length = value;
                }
            }
            Parameter::Element(i, k) => {
                let old = self.forces[i].parameter(k);
                let element = &mut self.forces[i];
                if let Err(e) = element
                    .set_parameter(k, value)
                    .and_then(|()| element.validate(k))
                {
                    let _ = element.set_parameter(k, old);
                    return Err(refuse(self, e.0));
                }
            }
        }
        Ok(())
    }

    /// Resolves and sets in one call (for one-off changes; bind a [`Parameter`] for repeated ones).
    pub fn set_parameter_path(&mut self, path: &str, value: f64) -> Result<(), MbsError> {
        let p = self.parameter(path)?;
        self.set_parameter(p, value).map_err(|e| match e {
            MbsError::Parameter { reason, .. } => MbsError::Parameter {
                path: path.to_string(),
                reason,
            },
            other => other,
        })
    }
}
