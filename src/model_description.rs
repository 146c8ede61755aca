//! FMI 2.0 `modelDescription.xml`: the schema types this project uses and a quick-xml parser.
//!
//! One parser serves three users: `build.rs` (which includes this file with `#[path]` and
//! generates the Rust value-reference tables from it), the packager (documentation pages) and
//! the Rust host (which reads third-party FMUs). It depends on nothing but `quick-xml`, so it
//! must not use other modules of the crate.
//!
//! Attribute meanings quote the FMI 2.0 standard (section 2.2) where it helps.

use std::fmt;

// A path relative to this file's directory, the same when `build.rs` includes this file.
#[path = "model_description/parser.rs"]
mod parser;
use parser::Parser;

/// "Enumeration that defines the causality of the variable."
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// "Independent parameter (a data value that is constant during the simulation and is
    /// provided by the environment)."
    Parameter,
    /// "A data value that is constant during the simulation and is computed during
    /// initialization or when tunable parameters change."
    CalculatedParameter,
    /// "The variable value can be provided from another model or slave."
    Input,
    /// "The variable value can be used by another model or slave."
    Output,
    /// "Local variable that is calculated from other variables or is a continuous-time state."
    Local,
    /// "The independent variable (usually time)."
    Independent,
}

/// "Enumeration that defines the time dependency of the variable."
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// "The value of the variable never changes."
    Constant,
    /// "The value of the variable is fixed after initialization."
    Fixed,
    /// "The value of the variable is constant between external events."
    Tunable,
    /// "The value of the variable is constant between internal events."
    Discrete,
    /// "Only a variable of type Real can be continuous."
    Continuous,
}

/// "Enumeration that defines how the variable is initialized."
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// "The variable is initialized with the start value."
    Exact,
    /// "The variable is an iteration variable of an algebraic loop and the iteration at
    /// initialization starts with the start value."
    Approx,
    /// "The variable is calculated from other variables during initialization."
    Calculated,
}

/// The base type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

/// One `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    /// As written in the file; [`ScalarVariable::initial_or_default`] applies the standard's defaults.
    pub initial: Option<Initial>,
    pub variable_type: VariableType,
    /// The start attribute as written.
    pub start: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    pub unit: Option<String>,
    /// The line of the `<ScalarVariable>` element, for error messages.
    pub line: usize,
}

/// `<CoSimulation>` capability flags.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    /// The FMU never calls allocateMemory/freeMemory, so a host may pass NULL for them.
    pub can_not_use_memory_management_functions: bool,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// One `<Unknown>` of the model structure: a 1-based variable index and its dependencies.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unknown {
    pub index: usize,
    /// `None`: the attribute is absent, which means "depends on all knowns".
    pub dependencies: Option<Vec<usize>>,
}

/// `<LogCategories>/<Category>`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogCategory {
    pub name: String,
    pub description: Option<String>,
}

/// The parts of `<fmiModelDescription>` this project reads.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub co_simulation: Option<CoSimulation>,
    pub has_model_exchange: bool,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<ScalarVariable>,
    pub outputs: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

/// Why a model description was rejected: the line and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DescriptionError {
    pub line: usize,
    pub message: String,
}

impl fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for DescriptionError {}

impl Causality {
    fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "parameter" => Self::Parameter,
            "calculatedParameter" => Self::CalculatedParameter,
            "input" => Self::Input,
            "output" => Self::Output,
            "local" => Self::Local,
            "independent" => Self::Independent,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
            Self::Independent => "independent",
        }
    }
}

impl Variability {
    fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "constant" => Self::Constant,
            "fixed" => Self::Fixed,
            "tunable" => Self::Tunable,
            "discrete" => Self::Discrete,
            "continuous" => Self::Continuous,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

impl Initial {
    fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "exact" => Self::Exact,
            "approx" => Self::Approx,
            "calculated" => Self::Calculated,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

impl VariableType {
    fn parse(tag: &str) -> Option<Self> {
        Some(match tag {
            "Real" => Self::Real,
            "Integer" => Self::Integer,
            "Boolean" => Self::Boolean,
            "String" => Self::String,
            "Enumeration" => Self::Enumeration,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration => "Enumeration",
        }
    }
}

impl ScalarVariable {
    /// The `initial` attribute with the defaults of the standard's table (section 2.2.7).
    pub fn initial_or_default(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        use Causality as C;
        use Variability as V;
        match (self.causality, self.variability) {
            (C::Parameter, _) => Some(Initial::Exact),
            (C::CalculatedParameter, _) => Some(Initial::Calculated),
            (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
            (C::Output | C::Local, _) => Some(Initial::Calculated),
            (C::Input | C::Independent, _) => None,
        }
    }

    /// Checks the causality/variability/initial combination and the start value against the
    /// standard's tables (section 2.2.7). Returns the reason for the first violation.
    pub fn check_combination(&self) -> Result<(), String> {
        use Causality as C;
        use Variability as V;
        let legal = match (self.variability, self.causality) {
            (V::Constant, C::Output | C::Local) => true,
            (V::Constant, _) => false,
            (V::Fixed | V::Tunable, C::Parameter | C::CalculatedParameter | C::Local) => true,
            (V::Fixed | V::Tunable, _) => false,
            (V::Discrete | V::Continuous, C::Input | C::Output | C::Local) => true,
            (V::Continuous, C::Independent) => true,
            (V::Discrete | V::Continuous, _) => false,
        };
        if !legal {
            return Err(format!(
                "causality=\"{}\" with variability=\"{}\" is not allowed by FMI 2.0",
                self.causality.as_str(),
                self.variability.as_str()
            ));
        }
        if self.variability == V::Continuous && self.variable_type != VariableType::Real {
            return Err("only Real variables can be continuous".to_string());
        }
        if let Some(initial) = self.initial {
            let allowed: &[Initial] = match (self.causality, self.variability) {
                (C::Parameter, _) => &[Initial::Exact],
                (C::CalculatedParameter, _) => &[Initial::Approx, Initial::Calculated],
                (C::Output | C::Local, V::Constant) => &[Initial::Exact],
                (C::Output | C::Local, _) => {
                    &[Initial::Exact, Initial::Approx, Initial::Calculated]
                }
                (C::Input | C::Independent, _) => &[],
            };
            if !allowed.contains(&initial) {
                return Err(format!(
                    "initial=\"{}\" is not allowed for causality=\"{}\", variability=\"{}\"",
                    initial.as_str(),
                    self.causality.as_str(),
                    self.variability.as_str()
                ));
            }
        }
        let needs_start = self.causality == C::Input
            || matches!(
                self.initial_or_default(),
                Some(Initial::Exact | Initial::Approx)
            );
        let forbids_start = self.causality == C::Independent
            || self.initial_or_default() == Some(Initial::Calculated);
        match (&self.start, needs_start, forbids_start) {
            (None, true, _) => Err("a start value is required here".to_string()),
            (Some(_), _, true) => {
                Err("a start value is not allowed here (initial is calculated)".to_string())
            }
            _ => Ok(()),
        }
    }

    /// The start value parsed as a number (`true`/`false` count as 1/0).
    pub fn start_as_f64(&self) -> Option<f64> {
        let text = self.start.as_deref()?.trim();
        match text {
            "true" => Some(1.0),
            "false" => Some(0.0),
            _ => text.parse().ok(),
        }
    }
}

impl ModelDescription {
    /// Parses the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, DescriptionError> {
        Parser::new(xml).run()
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The model identifier of the Co-Simulation interface, if any.
    pub fn model_identifier(&self) -> Option<&str> {
        self.co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.as_str())
    }

    /// Structural checks that the standard requires and a schema cannot express:
    /// unique value references per base type, legal attribute combinations, required start
    /// values, every output listed in `ModelStructure/Outputs`, indices in range.
    pub fn check(&self) -> Result<(), DescriptionError> {
        let err = |line: usize, message: String| Err(DescriptionError { line, message });
        for (i, v) in self.variables.iter().enumerate() {
            if let Err(reason) = v.check_combination() {
                return err(v.line, format!("variable \"{}\": {reason}", v.name));
            }
            if let Some(other) = self.variables[..i].iter().find(|o| o.name == v.name) {
                return err(
                    v.line,
                    format!(
                        "variable name \"{}\" already used on line {}",
                        v.name, other.line
                    ),
                );
            }
            if let Some(other) = self.variables[..i].iter().find(|o| {
                o.value_reference == v.value_reference && o.variable_type == v.variable_type
            }) {
                return err(
                    v.line,
                    format!(
                        "duplicate valueReference {} of \"{}\": already used by \"{}\" on line {}",
                        v.value_reference, v.name, other.name, other.line
                    ),
                );
            }
            if let (Some(min), Some(max)) = (v.min, v.max)
                && min > max
            {
                return err(
                    v.line,
                    format!("variable \"{}\": min {min} > max {max}", v.name),
                );
            }
        }
        let index_ok = |u: &Unknown| {
            (1..=self.variables.len()).contains(&u.index)
                && u.dependencies
                    .iter()
                    .flatten()
                    .all(|d| (1..=self.variables.len()).contains(d))
        };
        if let Some(bad) = self
            .outputs
            .iter()
            .chain(&self.initial_unknowns)
            .find(|u| !index_ok(u))
        {
            return err(
                0,
                format!(
                    "ModelStructure refers to variable index {} (or a dependency) out of range",
                    bad.index
                ),
            );
        }
        for (i, v) in self.variables.iter().enumerate() {
            if v.causality == Causality::Output && !self.outputs.iter().any(|u| u.index == i + 1) {
                return err(
                    v.line,
                    format!(
                        "output \"{}\" (index {}) is missing from ModelStructure/Outputs",
                        v.name,
                        i + 1
                    ),
                );
            }
        }
        if let Some(u) = self
            .outputs
            .iter()
            .find(|u| self.variables[u.index - 1].causality != Causality::Output)
        {
            return err(
                0,
                format!(
                    "ModelStructure/Outputs lists index {}, which is not an output",
                    u.index
                ),
            );
        }
        Ok(())
    }
}
