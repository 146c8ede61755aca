//! A co-simulation system as SSP 1.0 describes one: FMU components with their connectors and
//! parameter values, the connections between connectors, and a default experiment.
//!
//! The same value is written to an `.ssp` file ([`super::ssp::write`]) and read back from any
//! SSP 1.0 file ([`super::ssp::Ssp::open`]), and it is what [`super::Master`] runs.

use std::fmt;

/// A typed value of a parameter (SSV `Real`, `Integer`, `Boolean`, `String`).
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// The type of a connector (SSC `Real`, `Integer`, `Boolean`, `String`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueType {
    Real,
    Integer,
    Boolean,
    String,
}

impl ValueType {
    /// The element name SSC and SSV give the type.
    pub fn as_str(self) -> &'static str {
        match self {
            ValueType::Real => "Real",
            ValueType::Integer => "Integer",
            ValueType::Boolean => "Boolean",
            ValueType::String => "String",
        }
    }

    pub fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "Real" => ValueType::Real,
            "Integer" => ValueType::Integer,
            "Boolean" => ValueType::Boolean,
            "String" => ValueType::String,
            _ => return None,
        })
    }
}

impl Value {
    pub fn value_type(&self) -> ValueType {
        match self {
            Value::Real(_) => ValueType::Real,
            Value::Integer(_) => ValueType::Integer,
            Value::Boolean(_) => ValueType::Boolean,
            Value::String(_) => ValueType::String,
        }
    }
}

impl fmt::Display for Value {
    /// The text of an SSV `value` attribute (reals in Rust's shortest round-trip notation).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => f.write_str(s),
        }
    }
}

/// The kind of a connector (SSD `kind`), for FMU components the causality of its variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
    Inout,
}

impl ConnectorKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
            ConnectorKind::Inout => "inout",
        }
    }

    pub fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "input" => ConnectorKind::Input,
            "output" => ConnectorKind::Output,
            "parameter" => ConnectorKind::Parameter,
            "calculatedParameter" => ConnectorKind::CalculatedParameter,
            "inout" => ConnectorKind::Inout,
            _ => return None,
        })
    }
}

/// A variable of a component that connections may use.
#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
    /// `None` when the SSD gives no type (then the FMU's variable decides).
    pub value_type: Option<ValueType>,
}

/// A parameter value applied to a component before its initialization.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The variable's name in the component's FMU.
    pub name: String,
    pub value: Value,
}

/// One FMU in the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// Unique in the system.
    pub name: String,
    /// The FMU, a path relative to the root of the SSP (`resources/<Model>.fmu`).
    pub source: String,
    pub connectors: Vec<Connector>,
    /// The values of the component's parameter binding, in the order they are applied.
    pub parameters: Vec<Parameter>,
}

impl Component {
    pub fn connector(&self, name: &str) -> Option<&Connector> {
        self.connectors.iter().find(|c| c.name == name)
    }
}

/// A variable of a component: `component.variable`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Endpoint {
    pub component: String,
    pub variable: String,
}

impl Endpoint {
    /// Splits `component.variable` at the first dot (component names have none; variable names
    /// may, as in `body.a_z`).
    pub fn parse(text: &str) -> Result<Self, String> {
        match text.split_once('.') {
            Some((component, variable)) if !component.is_empty() && !variable.is_empty() => {
                Ok(Endpoint {
                    component: component.to_string(),
                    variable: variable.to_string(),
                })
            }
            _ => Err(format!("\"{text}\" is not of the form component.variable")),
        }
    }
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.component, self.variable)
    }
}

/// A connection from an output connector to an input connector.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Connection {
    pub from: Endpoint,
    pub to: Endpoint,
}

/// The SSD's `DefaultExperiment`, with the step size of its fixed-step annotation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Experiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
}

/// A whole system: what one `SystemStructure.ssd` with its parameter sets says.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// The SSD's name (also the name of the system element).
    pub name: String,
    pub description: Option<String>,
    /// In the order of the SSD's elements, which is the order of Gauss-Seidel.
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub experiment: Experiment,
    /// The name of the parameter set (SSV) the components' bindings come from.
    pub parameter_set: String,
}

impl System {
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    /// Checks what SSP requires of the structure itself: unique component names, every
    /// connection between declared connectors of existing components, from an output kind to
    /// an input kind, each input fed by at most one connection.
    pub fn check(&self) -> Result<(), String> {
        for (i, c) in self.components.iter().enumerate() {
            if c.name.is_empty() || c.name.contains('.') {
                return Err(format!(
                    "component name \"{}\" must be non-empty and without a dot",
                    c.name
                ));
            }
            if self.components[..i].iter().any(|o| o.name == c.name) {
                return Err(format!("two components are named \"{}\"", c.name));
            }
        }
        let connector = |end: &Endpoint| -> Result<&Connector, String> {
            self.component(&end.component)
                .ok_or_else(|| format!("connection names no component \"{}\"", end.component))?
                .connector(&end.variable)
                .ok_or_else(|| {
                    format!(
                        "component \"{}\" declares no connector \"{}\"",
                        end.component, end.variable
                    )
                })
        };
        for (i, c) in self.connections.iter().enumerate() {
            let from = connector(&c.from)?;
            let to = connector(&c.to)?;
            if !matches!(
                from.kind,
                ConnectorKind::Output | ConnectorKind::CalculatedParameter | ConnectorKind::Inout
            ) {
                return Err(format!(
                    "connection {} -> {}: the start connector is of kind {}, not an output",
                    c.from,
                    c.to,
                    from.kind.as_str()
                ));
            }
            if !matches!(to.kind, ConnectorKind::Input | ConnectorKind::Inout) {
                return Err(format!(
                    "connection {} -> {}: the end connector is of kind {}, not an input",
                    c.from,
                    c.to,
                    to.kind.as_str()
                ));
            }
            if let (Some(a), Some(b)) = (from.value_type, to.value_type)
                && a != b
            {
                return Err(format!(
                    "connection {} -> {} joins {} to {}",
                    c.from,
                    c.to,
                    a.as_str(),
                    b.as_str()
                ));
            }
            if self.connections[..i].iter().any(|o| o.to == c.to) {
                return Err(format!("input {} is fed by two connections", c.to));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn connector(name: &str, kind: ConnectorKind) -> Connector {
        Connector {
            name: name.into(),
            kind,
            value_type: Some(ValueType::Real),
        }
    }

    fn two_components() -> System {
        let component = |name: &str| Component {
            name: name.into(),
            source: "resources/M.fmu".into(),
            connectors: vec![
                connector("y", ConnectorKind::Output),
                connector("u", ConnectorKind::Input),
            ],
            parameters: Vec::new(),
        };
        let connection = |from: &str, to: &str| Connection {
            from: Endpoint::parse(from).unwrap(),
            to: Endpoint::parse(to).unwrap(),
        };
        System {
            name: "S".into(),
            description: None,
            components: vec![component("a"), component("b")],
            connections: vec![connection("a.y", "b.u"), connection("b.y", "a.u")],
            experiment: Experiment::default(),
            parameter_set: "S".into(),
        }
    }

    #[test]
    fn endpoints_split_at_the_first_dot() {
        let e = Endpoint::parse("car.body.a_z").unwrap();
        assert_eq!(
            (e.component.as_str(), e.variable.as_str()),
            ("car", "body.a_z")
        );
        assert_eq!(e.to_string(), "car.body.a_z");
        for bad in ["car", ".x", "car.", ""] {
            assert!(Endpoint::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_consistent_system_passes_and_each_defect_is_named() {
        assert_eq!(two_components().check(), Ok(()));
        let mut s = two_components();
        s.components[1].name = "a".into();
        assert!(
            s.check()
                .unwrap_err()
                .contains("two components are named \"a\"")
        );
        let mut s = two_components();
        s.connections[0].to.variable = "v".into();
        assert!(s.check().unwrap_err().contains("no connector \"v\""));
        let mut s = two_components();
        s.connections[0].from.variable = "u".into();
        assert!(s.check().unwrap_err().contains("not an output"));
        let mut s = two_components();
        s.connections[0].to.variable = "y".into();
        assert!(s.check().unwrap_err().contains("not an input"));
        let mut s = two_components();
        s.connections[1].to = s.connections[0].to.clone();
        s.connections[1].from.component = "a".into();
        assert!(s.check().unwrap_err().contains("fed by two connections"));
        let mut s = two_components();
        s.components[1].connectors[1].value_type = Some(ValueType::Integer);
        assert!(s.check().unwrap_err().contains("joins Real to Integer"));
    }
}
