//! The project's system descriptions (`systems/<Name>.json`) and their packing into SSP files.
//!
//! A description names components by the FMU they instantiate (a model identifier: the file
//! `<fmu_dir>/<Model>.fmu`), their parameter values and the connections as
//! `"component.variable"` pairs; the format is documented in `docs/system_format.md`. The
//! packer reads each FMU's model description to type the parameters and connectors, checks
//! every name, and writes the `.ssp` with the FMUs inside.

use super::ssp;
use super::system::{
    Component, Connection, Connector, ConnectorKind, Endpoint, Experiment, Parameter, System,
    Value, ValueType,
};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use suspension_fmu::model_description::{
    Causality, ModelDescription, ScalarVariable, VariableType,
};

/// The systems of this project, compiled in (the packer writes them next to the FMUs).
pub const SYSTEMS: &[(&str, &str)] = &[(
    "SemiActiveRig",
    include_str!("../../../systems/SemiActiveRig.json"),
)];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentDescription {
    start_time: Option<f64>,
    stop_time: Option<f64>,
    step_size: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ComponentDescription {
    name: String,
    fmu: String,
    #[serde(default)]
    parameters: BTreeMap<String, serde_json::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionDescription {
    from: String,
    to: String,
}

/// One `systems/<Name>.json`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Description {
    name: String,
    description: Option<String>,
    /// The name of the SSV parameter set (default: the system's name).
    parameter_set: Option<String>,
    experiment: Option<ExperimentDescription>,
    components: Vec<ComponentDescription>,
    #[serde(default)]
    connections: Vec<ConnectionDescription>,
}

impl Description {
    pub fn parse(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("system description: {e}"))
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model identifiers of the FMUs the system instantiates.
    pub fn fmus(&self) -> impl Iterator<Item = &str> {
        self.components.iter().map(|c| c.fmu.as_str())
    }
}

/// The SSP connector kind of an FMI variable.
fn kind(v: &ScalarVariable) -> Result<ConnectorKind, String> {
    Ok(match v.causality {
        Causality::Input => ConnectorKind::Input,
        Causality::Output => ConnectorKind::Output,
        Causality::Parameter => ConnectorKind::Parameter,
        Causality::CalculatedParameter => ConnectorKind::CalculatedParameter,
        Causality::Local | Causality::Independent => {
            return Err(format!(
                "\"{}\" has causality {}: only inputs, outputs and parameters can be connected",
                v.name,
                v.causality.as_str()
            ));
        }
    })
}

fn value_type(v: &ScalarVariable) -> Result<ValueType, String> {
    Ok(match v.variable_type {
        VariableType::Real => ValueType::Real,
        VariableType::Integer => ValueType::Integer,
        VariableType::Boolean => ValueType::Boolean,
        VariableType::String => ValueType::String,
        VariableType::Enumeration => {
            return Err(format!("\"{}\" is an Enumeration: not supported", v.name));
        }
    })
}

/// A JSON value as the variable's type.
fn typed(v: &ScalarVariable, json: &serde_json::Value) -> Result<Value, String> {
    let bad = || {
        format!(
            "parameter \"{}\" is a {} variable; {json} does not fit it",
            v.name,
            v.variable_type.as_str()
        )
    };
    Ok(match value_type(v)? {
        ValueType::Real => Value::Real(json.as_f64().ok_or_else(bad)?),
        ValueType::Integer => Value::Integer(
            json.as_i64()
                .and_then(|i| i32::try_from(i).ok())
                .ok_or_else(bad)?,
        ),
        ValueType::Boolean => Value::Boolean(json.as_bool().ok_or_else(bad)?),
        ValueType::String => Value::String(json.as_str().ok_or_else(bad)?.to_string()),
    })
}

/// The model description inside an FMU file.
pub fn model_description(fmu: &Path) -> Result<ModelDescription, String> {
    let bytes =
        crate::archive::read_entry(fmu, "modelDescription.xml").map_err(|e| e.to_string())?;
    let text = String::from_utf8(bytes)
        .map_err(|_| format!("{}: modelDescription.xml is not UTF-8", fmu.display()))?;
    ModelDescription::parse(&text).map_err(|e| format!("{}: {e}", fmu.display()))
}

impl Description {
    /// Where a component's FMU is stored in the package: `resources/<Model>.fmu`, or
    /// `resources/<component>/<Model>.fmu` when several components instantiate the same FMU
    /// (ecos 0.7 shares one model between the components of one source and mixes up their
    /// values; one copy per component keeps every host right).
    fn source(&self, component: &ComponentDescription) -> String {
        let shared = self
            .components
            .iter()
            .filter(|c| c.fmu == component.fmu)
            .count()
            > 1;
        if shared {
            format!("resources/{}/{}.fmu", component.name, component.fmu)
        } else {
            format!("resources/{}.fmu", component.fmu)
        }
    }

    /// The SSP system this describes, with the FMUs of `fmu_dir`, and the FMU file of every
    /// component source.
    pub fn system(&self, fmu_dir: &Path) -> Result<(System, Vec<(String, PathBuf)>), String> {
        let context = |m: String| format!("system {}: {m}", self.name);
        let mut descriptions = Vec::new();
        let mut files = Vec::new();
        for c in &self.components {
            let file = fmu_dir.join(format!("{}.fmu", c.fmu));
            descriptions.push(model_description(&file).map_err(context)?);
            files.push((self.source(c), file));
        }
        let lookup = |end: &Endpoint| -> Result<&ScalarVariable, String> {
            let index = self
                .components
                .iter()
                .position(|c| c.name == end.component)
                .ok_or_else(|| format!("{end}: no component \"{}\"", end.component))?;
            descriptions[index].variable(&end.variable).ok_or_else(|| {
                format!(
                    "{end}: the FMU {} has no variable \"{}\"",
                    self.components[index].fmu, end.variable
                )
            })
        };
        let mut connections = Vec::new();
        for c in &self.connections {
            connections.push(Connection {
                from: Endpoint::parse(&c.from).map_err(context)?,
                to: Endpoint::parse(&c.to).map_err(context)?,
            });
        }
        let mut components = Vec::new();
        for (c, md) in self.components.iter().zip(&descriptions) {
            let mut connectors: Vec<Connector> = Vec::new();
            for connection in &connections {
                for end in [&connection.from, &connection.to] {
                    if end.component != c.name || connectors.iter().any(|k| k.name == end.variable)
                    {
                        continue;
                    }
                    let v = lookup(end).map_err(context)?;
                    connectors.push(Connector {
                        name: v.name.clone(),
                        kind: kind(v).map_err(|m| context(format!("{end}: {m}")))?,
                        value_type: Some(value_type(v).map_err(context)?),
                    });
                }
            }
            let mut parameters = Vec::new();
            for (name, json) in &c.parameters {
                let v = md.variable(name).ok_or_else(|| {
                    context(format!(
                        "component \"{}\": the FMU {} has no variable \"{name}\"",
                        c.name, c.fmu
                    ))
                })?;
                parameters.push(Parameter {
                    name: name.clone(),
                    value: typed(v, json)
                        .map_err(|m| context(format!("component \"{}\": {m}", c.name)))?,
                });
            }
            components.push(Component {
                name: c.name.clone(),
                source: self.source(c),
                connectors,
                parameters,
            });
        }
        let experiment = self
            .experiment
            .as_ref()
            .map_or(Experiment::default(), |e| Experiment {
                start_time: e.start_time,
                stop_time: e.stop_time,
                step_size: e.step_size,
            });
        let system = System {
            name: self.name.clone(),
            description: self.description.clone(),
            components,
            connections,
            experiment,
            parameter_set: self
                .parameter_set
                .clone()
                .unwrap_or_else(|| self.name.clone()),
        };
        system.check().map_err(context)?;
        Ok((system, files))
    }

    /// Writes `<out_dir>/<Name>.ssp` with the FMUs of `fmu_dir`.
    pub fn pack(&self, fmu_dir: &Path, out: &Path) -> Result<(), String> {
        let (system, files) = self.system(fmu_dir)?;
        ssp::write(&system, &files, out)
    }
}

/// What packing the project's systems did.
pub enum Packed {
    Written(PathBuf),
    /// The library has no model of this name, so the system cannot be built yet.
    MissingModel {
        system: String,
        model: String,
    },
}

/// Packs every system of [`SYSTEMS`] whose FMUs are all models of this library into
/// `<fmu_dir>/<Name>.ssp`, from the FMUs already packed in `fmu_dir`.
pub fn pack_systems(fmu_dir: &Path) -> Result<Vec<Packed>, String> {
    let models: Vec<&str> = suspension_fmu::models::REGISTRY
        .iter()
        .map(|e| e.info.model_identifier)
        .collect();
    let mut out = Vec::new();
    for (name, text) in SYSTEMS {
        let description = Description::parse(text).map_err(|e| format!("{name}: {e}"))?;
        if let Some(missing) = description.fmus().find(|m| !models.contains(m)) {
            out.push(Packed::MissingModel {
                system: description.name().to_string(),
                model: missing.to_string(),
            });
            continue;
        }
        let path = fmu_dir.join(format!("{}.ssp", description.name()));
        description.pack(fmu_dir, &path)?;
        out.push(Packed::Written(path));
    }
    Ok(out)
}
