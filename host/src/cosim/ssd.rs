//! `SystemStructure.ssd` (SSP 1.0, System Structure Description): written from a [`System`]
//! and read into one.
//!
//! What is written is what both SSP hosts this project is tested with read (libcosim and ecos
//! match element names with their `ssd:`/`ssc:` prefixes, so these exact prefixes are used):
//! one `<ssd:System>` of `<ssd:Component>`s, each connector typed, parameter bindings that
//! reference an SSV file of the package, and the communication step as the Open Simulation
//! Platform's `FixedStepAlgorithm` annotation of the `DefaultExperiment`.
//!
//! The reader accepts any SSP 1.x SSD of FMU components on one level; what it does not
//! support (nested systems, signal dictionaries, connections to the system's own connectors,
//! transformations, parameter mappings) is an error that names it, never silently ignored.

use super::ssv;
use super::system::{
    Component, Connection, Connector, ConnectorKind, Endpoint, Experiment, Parameter, System,
    ValueType,
};
use super::xml::{Element, escape};

/// The annotation type of the Open Simulation Platform (libcosim reads its step size).
const OSP_ANNOTATION: &str = "com.opensimulationplatform";

/// Where the SSV of a component's binding is stored in the package.
pub fn parameter_file(component: &Component) -> String {
    format!("resources/{}.ssv", component.name)
}

/// The SSD text of `system`. Components with parameters get a binding to
/// [`parameter_file`]; the caller stores those files.
pub fn write(system: &System) -> String {
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(
        "<ssd:SystemStructureDescription\n  \
         xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\"\n  \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\"\n  \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\"\n  \
         xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\"\n",
    );
    x.push_str(&format!(
        "  version=\"1.0\" name=\"{}\" generationTool=\"suspension-fmu\">\n",
        escape(&system.name)
    ));
    x.push_str(&format!("  <ssd:System name=\"{}\"", escape(&system.name)));
    if let Some(description) = &system.description {
        x.push_str(&format!(" description=\"{}\"", escape(description)));
    }
    x.push_str(">\n    <ssd:Elements>\n");
    for c in &system.components {
        x.push_str(&format!(
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\" implementation=\"CoSimulation\">\n",
            escape(&c.name),
            escape(&c.source)
        ));
        if !c.connectors.is_empty() {
            x.push_str("        <ssd:Connectors>\n");
            for k in &c.connectors {
                x.push_str(&format!(
                    "          <ssd:Connector name=\"{}\" kind=\"{}\">",
                    escape(&k.name),
                    k.kind.as_str()
                ));
                if let Some(t) = k.value_type {
                    x.push_str(&format!("<ssc:{}/>", t.as_str()));
                }
                x.push_str("</ssd:Connector>\n");
            }
            x.push_str("        </ssd:Connectors>\n");
        }
        if !c.parameters.is_empty() {
            x.push_str(&format!(
                "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding type=\"application/x-ssp-parameter-set\" source=\"{}\"/>\n        </ssd:ParameterBindings>\n",
                escape(&parameter_file(c))
            ));
        }
        x.push_str("      </ssd:Component>\n");
    }
    x.push_str("    </ssd:Elements>\n");
    if !system.connections.is_empty() {
        x.push_str("    <ssd:Connections>\n");
        for c in &system.connections {
            x.push_str(&format!(
                "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n",
                escape(&c.from.component),
                escape(&c.from.variable),
                escape(&c.to.component),
                escape(&c.to.variable)
            ));
        }
        x.push_str("    </ssd:Connections>\n");
    }
    x.push_str("  </ssd:System>\n");
    let e = system.experiment;
    if e.start_time.is_some() || e.stop_time.is_some() || e.step_size.is_some() {
        x.push_str("  <ssd:DefaultExperiment");
        if let Some(t) = e.start_time {
            x.push_str(&format!(" startTime=\"{t:?}\""));
        }
        if let Some(t) = e.stop_time {
            x.push_str(&format!(" stopTime=\"{t:?}\""));
        }
        x.push('>');
        if let Some(h) = e.step_size {
            x.push_str(&format!(
                "\n    <ssd:Annotations>\n      <ssc:Annotation type=\"{OSP_ANNOTATION}\">\n        \
                 <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize=\"{h:?}\"/></osp:Algorithm>\n      \
                 </ssc:Annotation>\n    </ssd:Annotations>\n  "
            ));
        }
        x.push_str("</ssd:DefaultExperiment>\n");
    }
    x.push_str("</ssd:SystemStructureDescription>\n");
    x
}

fn number(e: &Element, key: &str) -> Result<Option<f64>, String> {
    e.attribute(key)
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("<{}> {key}=\"{v}\" is not a finite number", e.name))
        })
        .transpose()
}

fn experiment(root: &Element) -> Result<Experiment, String> {
    let Some(e) = root.child("DefaultExperiment") else {
        return Ok(Experiment::default());
    };
    let mut step_size = None;
    let annotations = e
        .child("Annotations")
        .map(|a| a.children_named("Annotation"));
    for annotation in annotations.into_iter().flatten() {
        if annotation.attribute("type") != Some(OSP_ANNOTATION) {
            continue;
        }
        let fixed = annotation
            .child("Algorithm")
            .and_then(|a| a.child("FixedStepAlgorithm"));
        if let Some(fixed) = fixed {
            step_size = number(fixed, "baseStepSize")?;
        }
    }
    Ok(Experiment {
        start_time: number(e, "startTime")?,
        stop_time: number(e, "stopTime")?,
        step_size,
    })
}

fn connector(e: &Element) -> Result<Connector, String> {
    let name = e.required("name")?.to_string();
    let kind_text = e.required("kind")?;
    let kind = ConnectorKind::parse(kind_text)
        .ok_or_else(|| format!("connector \"{name}\": unknown kind \"{kind_text}\""))?;
    let mut value_type = None;
    for child in &e.children {
        match child.name.as_str() {
            "ConnectorGeometry" | "Annotations" => {}
            other => {
                value_type = Some(ValueType::parse(other).ok_or_else(|| {
                    format!("connector \"{name}\": type {other} is not supported (Real, Integer, Boolean, String are)")
                })?)
            }
        }
    }
    Ok(Connector {
        name,
        kind,
        value_type,
    })
}

/// The parameters of one `<ParameterBinding>`: its SSV file (through `read`) or its inline
/// `<ParameterValues>`; returns the parameter set's name too.
fn binding(
    e: &Element,
    read: &mut dyn FnMut(&str) -> Result<String, String>,
) -> Result<(String, Vec<Parameter>), String> {
    if let Some(kind) = e.attribute("type")
        && kind != "application/x-ssp-parameter-set"
    {
        return Err(format!(
            "parameter binding of type \"{kind}\" is not supported"
        ));
    }
    if e.attribute("sourceBase") == Some("component") {
        return Err("parameter bindings with sourceBase=\"component\" are not supported".into());
    }
    if e.child("ParameterMapping").is_some() {
        return Err("parameter mappings are not supported".into());
    }
    let (name, mut parameters) = match (e.attribute("source"), e.child("ParameterValues")) {
        (Some(source), None) => {
            let text = read(source)?;
            ssv::read(&text).map_err(|m| format!("{source}: {m}"))?
        }
        (None, Some(inline)) => {
            let set = inline
                .child("ParameterSet")
                .ok_or("<ParameterValues> holds no <ParameterSet>")?;
            ssv::from_element(set)?
        }
        (Some(_), Some(_)) => {
            return Err("a parameter binding has both a source and inline values".into());
        }
        (None, None) => return Err("a parameter binding has neither source nor values".into()),
    };
    if let Some(prefix) = e.attribute("prefix") {
        for p in &mut parameters {
            p.name = p
                .name
                .strip_prefix(prefix)
                .ok_or_else(|| {
                    format!(
                        "parameter \"{}\" lacks the binding's prefix \"{prefix}\"",
                        p.name
                    )
                })?
                .to_string();
        }
    }
    Ok((name, parameters))
}

/// A component and the name of its first parameter set.
fn component(
    e: &Element,
    read: &mut dyn FnMut(&str) -> Result<String, String>,
) -> Result<(Component, Option<String>), String> {
    let name = e.required("name")?.to_string();
    let context = |m: String| format!("component \"{name}\": {m}");
    if let Some(kind) = e.attribute("type")
        && kind != "application/x-fmu-sharedlibrary"
    {
        return Err(context(format!("type \"{kind}\" is not an FMU")));
    }
    if e.attribute("implementation") == Some("ModelExchange") {
        return Err(context(
            "ModelExchange implementation is not supported".into(),
        ));
    }
    let source = e.required("source").map_err(context)?.to_string();
    let connectors = e
        .child("Connectors")
        .map(|c| c.children_named("Connector").map(connector).collect())
        .transpose()
        .map_err(context)?
        .unwrap_or_default();
    let mut parameters = Vec::new();
    let mut set_name = None;
    for b in e
        .child("ParameterBindings")
        .into_iter()
        .flat_map(|b| b.children_named("ParameterBinding"))
    {
        let (name, values) = binding(b, read).map_err(context)?;
        set_name.get_or_insert(name);
        parameters.extend(values);
    }
    Ok((
        Component {
            name,
            source,
            connectors,
            parameters,
        },
        set_name,
    ))
}

fn connection(e: &Element) -> Result<Connection, String> {
    let end = |element: &str, connector: &str| -> Result<Endpoint, String> {
        let component = e.attribute(element).ok_or_else(|| {
            format!(
                "a connection without {element} (to the system's own connectors) is not supported"
            )
        })?;
        Ok(Endpoint {
            component: component.to_string(),
            variable: e.required(connector)?.to_string(),
        })
    };
    let c = Connection {
        from: end("startElement", "startConnector")?,
        to: end("endElement", "endConnector")?,
    };
    if let Some(t) = e
        .children
        .iter()
        .find(|t| t.name != "ConnectionGeometry" && t.name != "Annotations")
    {
        return Err(format!(
            "connection {} -> {}: <{}> transformations are not supported",
            c.from, c.to, t.name
        ));
    }
    Ok(c)
}

/// Reads an SSD; `read` returns the text of a file of the package (the SSV files its bindings
/// reference), given the URI relative to the SSD.
pub fn read(
    text: &str,
    read: &mut dyn FnMut(&str) -> Result<String, String>,
) -> Result<System, String> {
    let root = super::xml::parse(text)?;
    if root.name != "SystemStructureDescription" {
        return Err(format!(
            "the root element is <{}>, not <SystemStructureDescription>",
            root.name
        ));
    }
    let version = root.required("version")?;
    if !version.starts_with("1.") {
        return Err(format!("SSD version \"{version}\" is not SSP 1.x"));
    }
    let system = root.child("System").ok_or("no <System>")?;
    let mut components = Vec::new();
    let mut parameter_set = None;
    for e in system
        .child("Elements")
        .into_iter()
        .flat_map(|e| e.children.iter())
    {
        match e.name.as_str() {
            "Component" => {
                let (c, set) = component(e, read)?;
                if parameter_set.is_none() {
                    parameter_set = set;
                }
                components.push(c);
            }
            other => {
                return Err(format!(
                    "<{other}> elements are not supported (components only)"
                ));
            }
        }
    }
    let connections = system
        .child("Connections")
        .into_iter()
        .flat_map(|c| c.children_named("Connection"))
        .map(connection)
        .collect::<Result<Vec<_>, _>>()?;
    let name = root.required("name")?.to_string();
    let out = System {
        parameter_set: parameter_set.unwrap_or_else(|| name.clone()),
        name,
        description: system.attribute("description").map(str::to_string),
        components,
        connections,
        experiment: experiment(&root)?,
    };
    out.check()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::{read, write};
    use crate::cosim::ssv;
    use crate::cosim::system::{
        Component, Connection, Connector, ConnectorKind, Endpoint, Experiment, Parameter, System,
        Value, ValueType,
    };
    use std::collections::HashMap;

    fn system() -> System {
        let connector = |name: &str, kind, value_type| Connector {
            name: name.into(),
            kind,
            value_type: Some(value_type),
        };
        System {
            name: "Rig & <test>".into(),
            description: Some("a \"quoted\" description".into()),
            components: vec![
                Component {
                    name: "car".into(),
                    source: "resources/Car.fmu".into(),
                    connectors: vec![
                        connector("y", ConnectorKind::Output, ValueType::Real),
                        connector("u", ConnectorKind::Input, ValueType::Real),
                    ],
                    parameters: vec![
                        Parameter {
                            name: "on".into(),
                            value: Value::Boolean(true),
                        },
                        Parameter {
                            name: "k".into(),
                            value: Value::Real(1.0 / 3.0),
                        },
                    ],
                },
                Component {
                    name: "ctl".into(),
                    source: "resources/Ctl.fmu".into(),
                    connectors: vec![
                        connector("u", ConnectorKind::Input, ValueType::Real),
                        connector("y", ConnectorKind::Output, ValueType::Real),
                    ],
                    parameters: Vec::new(),
                },
            ],
            connections: vec![
                Connection {
                    from: Endpoint::parse("car.y").unwrap(),
                    to: Endpoint::parse("ctl.u").unwrap(),
                },
                Connection {
                    from: Endpoint::parse("ctl.y").unwrap(),
                    to: Endpoint::parse("car.u").unwrap(),
                },
            ],
            experiment: Experiment {
                start_time: Some(0.0),
                stop_time: Some(12.0),
                step_size: Some(1e-3),
            },
            parameter_set: "Set".into(),
        }
    }

    /// The SSV files of `system`, as the package writer stores them.
    fn files(system: &System) -> HashMap<String, String> {
        system
            .components
            .iter()
            .filter(|c| !c.parameters.is_empty())
            .map(|c| {
                (
                    super::parameter_file(c),
                    ssv::write(&system.parameter_set, &c.parameters),
                )
            })
            .collect()
    }

    #[test]
    fn a_written_system_reads_back_equal() {
        let s = system();
        let files = files(&s);
        let mut reader = |uri: &str| files.get(uri).cloned().ok_or_else(|| format!("no {uri}"));
        let back = read(&write(&s), &mut reader).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn other_prefixes_inline_values_and_prefixed_bindings_are_read() {
        let text = r#"<?xml version="1.0"?>
<a:SystemStructureDescription xmlns:a="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:b="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:c="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="S">
  <a:System name="S">
    <a:Elements>
      <a:Component name="m" source="resources/M.fmu">
        <a:Connectors><a:Connector name="x" kind="output"/></a:Connectors>
        <a:ParameterBindings>
          <a:ParameterBinding prefix="m.">
            <a:ParameterValues>
              <c:ParameterSet version="1.0" name="inline">
                <c:Parameters>
                  <c:Parameter name="m.n"><c:Integer value="3"/></c:Parameter>
                </c:Parameters>
              </c:ParameterSet>
            </a:ParameterValues>
          </a:ParameterBinding>
        </a:ParameterBindings>
      </a:Component>
    </a:Elements>
  </a:System>
  <a:DefaultExperiment stopTime="2"/>
</a:SystemStructureDescription>"#;
        let s = read(text, &mut |uri: &str| Err(format!("unexpected {uri}"))).unwrap();
        assert_eq!(s.parameter_set, "inline");
        assert_eq!(
            s.components[0].parameters,
            [Parameter {
                name: "n".into(),
                value: Value::Integer(3)
            }]
        );
        assert_eq!(s.components[0].connectors[0].value_type, None);
        assert_eq!(s.experiment.stop_time, Some(2.0));
        assert_eq!(s.experiment.step_size, None);
    }

    #[test]
    fn what_the_reader_does_not_support_is_named() {
        let s = system();
        let good = write(&s);
        let files = files(&s);
        for (from, to, expected) in [
            (
                "<ssd:Connection startElement=\"car\" startConnector=\"y\"",
                "<ssd:Connection startConnector=\"y\"",
                "system's own connectors",
            ),
            (
                "endConnector=\"u\"/>\n      <ssd:Connection startElement=\"ctl\"",
                "endConnector=\"u\"><ssc:LinearTransformation factor=\"2\"/></ssd:Connection>\n      <ssd:Connection startElement=\"ctl\"",
                "<LinearTransformation> transformations are not supported",
            ),
            (
                "<ssc:Real/>",
                "<ssc:Enumeration name=\"E\"/>",
                "type Enumeration is not supported",
            ),
            (
                "version=\"1.0\" name=\"Rig",
                "version=\"2.0\" name=\"Rig",
                "not SSP 1.x",
            ),
            (
                "<ssd:Elements>",
                "<ssd:Elements><ssd:System name=\"inner\"/>",
                "<System> elements are not supported",
            ),
            (
                "source=\"resources/car.ssv\"",
                "source=\"resources/missing.ssv\"",
                "no resources/missing.ssv",
            ),
            (
                "kind=\"input\"",
                "kind=\"sideways\"",
                "unknown kind \"sideways\"",
            ),
            (
                "endElement=\"ctl\" endConnector=\"u\"",
                "endElement=\"ctl\" endConnector=\"y\"",
                "not an input",
            ),
        ] {
            assert!(good.contains(from), "{from}");
            let bad = good.replacen(from, to, 1);
            let mut reader = |uri: &str| files.get(uri).cloned().ok_or_else(|| format!("no {uri}"));
            let error = read(&bad, &mut reader).unwrap_err();
            assert!(error.contains(expected), "{expected}: {error}");
        }
    }
}
