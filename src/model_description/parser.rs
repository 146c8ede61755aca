//! The quick-xml reader of `modelDescription.xml` into [`ModelDescription`].

use super::*;
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};

/// Where in the document the parser is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Section {
    Other,
    ModelVariables,
    Outputs,
    InitialUnknowns,
    LogCategories,
}

pub(super) struct Parser<'a> {
    xml: &'a str,
    reader: quick_xml::Reader<&'a [u8]>,
    md: ModelDescription,
    section: Section,
    /// A `<ScalarVariable>` was opened and its type element has not been read yet.
    type_pending: bool,
}

impl<'a> Parser<'a> {
    pub(super) fn new(xml: &'a str) -> Self {
        Self {
            xml,
            reader: quick_xml::Reader::from_str(xml),
            md: ModelDescription::default(),
            section: Section::Other,
            type_pending: false,
        }
    }

    fn line(&self) -> usize {
        let pos = (self.reader.buffer_position() as usize).min(self.xml.len());
        self.xml[..pos].bytes().filter(|&b| b == b'\n').count() + 1
    }

    fn error(&self, message: impl Into<String>) -> DescriptionError {
        DescriptionError {
            line: self.line(),
            message: message.into(),
        }
    }

    pub(super) fn run(mut self) -> Result<ModelDescription, DescriptionError> {
        let mut seen_root = false;
        loop {
            let event = self
                .reader
                .read_event()
                .map_err(|e| self.error(format!("XML syntax: {e}")))?;
            match event {
                Event::Start(e) | Event::Empty(e) if e.name().as_ref() == "fmiModelDescription" => {
                    seen_root = true;
                    self.root(&e)?;
                }
                Event::Start(e) | Event::Empty(e) => self.element(&e)?,
                Event::End(e) => match e.name().as_ref() {
                    "ModelVariables" | "Outputs" | "InitialUnknowns" | "LogCategories" => {
                        self.section = Section::Other
                    }
                    _ => {}
                },
                Event::Eof => break,
                _ => {}
            }
        }
        if !seen_root {
            return Err(self.error("no <fmiModelDescription> element"));
        }
        Ok(self.md)
    }

    fn attributes(&self, e: &BytesStart) -> Result<Vec<(String, String)>, DescriptionError> {
        e.attributes()
            .map(|a| {
                let a = a.map_err(|err| self.error(format!("bad attribute: {err}")))?;
                let value = a
                    .normalized_value(XmlVersion::Implicit1_0)
                    .map_err(|err| self.error(format!("bad attribute value: {err}")))?;
                Ok((a.key.as_ref().to_string(), value.into_owned()))
            })
            .collect()
    }

    fn root(&mut self, e: &BytesStart) -> Result<(), DescriptionError> {
        let attrs = self.attributes(e)?;
        let get = |key: &str| attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone());
        self.md.fmi_version = get("fmiVersion")
            .ok_or_else(|| self.error("fmiModelDescription without fmiVersion"))?;
        self.md.model_name =
            get("modelName").ok_or_else(|| self.error("fmiModelDescription without modelName"))?;
        self.md.guid = get("guid").ok_or_else(|| self.error("fmiModelDescription without guid"))?;
        self.md.description = get("description");
        Ok(())
    }

    fn element(&mut self, e: &BytesStart) -> Result<(), DescriptionError> {
        let attrs = self.attributes(e)?;
        let get = |key: &str| {
            attrs
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.as_str())
        };
        let number = |key: &str| -> Result<Option<f64>, DescriptionError> {
            get(key)
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| self.error(format!("{key}=\"{v}\" is not a number")))
                })
                .transpose()
        };
        let flag = |key: &str| get(key) == Some("true");
        match e.name().as_ref() {
            "CoSimulation" => {
                self.md.co_simulation = Some(CoSimulation {
                    model_identifier: get("modelIdentifier")
                        .ok_or_else(|| self.error("CoSimulation without modelIdentifier"))?
                        .to_string(),
                    can_handle_variable_communication_step_size: flag(
                        "canHandleVariableCommunicationStepSize",
                    ),
                    can_get_and_set_fmu_state: flag("canGetAndSetFMUstate"),
                    can_serialize_fmu_state: flag("canSerializeFMUstate"),
                    provides_directional_derivative: flag("providesDirectionalDerivative"),
                    can_be_instantiated_only_once_per_process: flag(
                        "canBeInstantiatedOnlyOncePerProcess",
                    ),
                    can_not_use_memory_management_functions: flag(
                        "canNotUseMemoryManagementFunctions",
                    ),
                })
            }
            "ModelExchange" => self.md.has_model_exchange = true,
            "DefaultExperiment" => {
                self.md.default_experiment = Some(DefaultExperiment {
                    start_time: number("startTime")?,
                    stop_time: number("stopTime")?,
                    tolerance: number("tolerance")?,
                    step_size: number("stepSize")?,
                })
            }
            "LogCategories" => self.section = Section::LogCategories,
            "Category" if self.section == Section::LogCategories => {
                self.md.log_categories.push(LogCategory {
                    name: get("name")
                        .ok_or_else(|| self.error("Category without name"))?
                        .to_string(),
                    description: get("description").map(str::to_string),
                })
            }
            "ModelVariables" => self.section = Section::ModelVariables,
            "Outputs" => self.section = Section::Outputs,
            "InitialUnknowns" => self.section = Section::InitialUnknowns,
            "ScalarVariable" if self.section == Section::ModelVariables => {
                let name = get("name")
                    .ok_or_else(|| self.error("ScalarVariable without name"))?
                    .to_string();
                let vr_text = get("valueReference").ok_or_else(|| {
                    self.error(format!("variable \"{name}\" has no valueReference"))
                })?;
                let value_reference = vr_text
                    .trim()
                    .parse()
                    .map_err(|_| self.error(format!("variable \"{name}\": valueReference \"{vr_text}\" is not an unsigned integer")))?;
                let causality = match get("causality") {
                    None => Causality::Local,
                    Some(c) => Causality::parse(c).ok_or_else(|| {
                        self.error(format!("variable \"{name}\": unknown causality \"{c}\""))
                    })?,
                };
                let variability = match get("variability") {
                    None => Variability::Continuous,
                    Some(v) => Variability::parse(v).ok_or_else(|| {
                        self.error(format!("variable \"{name}\": unknown variability \"{v}\""))
                    })?,
                };
                let initial = get("initial")
                    .map(|i| {
                        Initial::parse(i).ok_or_else(|| {
                            self.error(format!("variable \"{name}\": unknown initial \"{i}\""))
                        })
                    })
                    .transpose()?;
                let line = self.line();
                self.md.variables.push(ScalarVariable {
                    name,
                    value_reference,
                    description: get("description").map(str::to_string),
                    causality,
                    variability,
                    initial,
                    // The type element follows; until then the variable is untyped.
                    variable_type: VariableType::Real,
                    start: None,
                    min: None,
                    max: None,
                    nominal: None,
                    unit: None,
                    line,
                });
                self.type_pending = true;
            }
            tag if self.section == Section::ModelVariables
                && VariableType::parse(tag).is_some()
                && self.type_pending =>
            {
                let variable_type = VariableType::parse(tag).unwrap_or(VariableType::Real);
                let (min, max, nominal) = (number("min")?, number("max")?, number("nominal")?);
                let v = self
                    .md
                    .variables
                    .last_mut()
                    .ok_or_else(|| DescriptionError {
                        line: 0,
                        message: "type element outside ScalarVariable".to_string(),
                    })?;
                v.variable_type = variable_type;
                v.start = get("start").map(str::to_string);
                v.unit = get("unit").map(str::to_string);
                (v.min, v.max, v.nominal) = (min, max, nominal);
                self.type_pending = false;
            }
            "Unknown" if matches!(self.section, Section::Outputs | Section::InitialUnknowns) => {
                let index_text = get("index").ok_or_else(|| self.error("Unknown without index"))?;
                let index = index_text.trim().parse().map_err(|_| {
                    self.error(format!("Unknown index \"{index_text}\" is not a number"))
                })?;
                let dependencies = get("dependencies")
                    .map(|d| {
                        d.split_whitespace()
                            .map(|n| {
                                n.parse().map_err(|_| {
                                    self.error(format!("dependency \"{n}\" is not a number"))
                                })
                            })
                            .collect::<Result<Vec<usize>, _>>()
                    })
                    .transpose()?;
                let unknown = Unknown {
                    index,
                    dependencies,
                };
                if self.section == Section::Outputs {
                    self.md.outputs.push(unknown);
                } else {
                    self.md.initial_unknowns.push(unknown);
                }
            }
            _ => {}
        }
        Ok(())
    }
}
