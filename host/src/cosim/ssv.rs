//! SSV files (SSP 1.0, System Structure Parameter Values): one `<ssv:ParameterSet>` of typed
//! values, written from and read into [`Parameter`]s.

use super::system::{Parameter, Value};
use super::xml::{Element, escape};

/// The SSV text of the parameter set `name`.
pub fn write(name: &str, parameters: &[Parameter]) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         version=\"1.0\" name=\"{}\" generationTool=\"suspension-fmu\">\n  <ssv:Parameters>\n",
        escape(name)
    ));
    for p in parameters {
        x.push_str(&format!(
            "    <ssv:Parameter name=\"{}\"><ssv:{} value=\"{}\"/></ssv:Parameter>\n",
            escape(&p.name),
            p.value.value_type().as_str(),
            escape(&p.value.to_string())
        ));
    }
    x.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    x
}

fn value(name: &str, e: &Element) -> Result<Value, String> {
    let text = e.required("value")?;
    let bad = || {
        format!(
            "parameter \"{name}\": {} value \"{text}\" is invalid",
            e.name
        )
    };
    Ok(match e.name.as_str() {
        "Real" => Value::Real(
            text.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(bad)?,
        ),
        "Integer" => Value::Integer(text.trim().parse().map_err(|_| bad())?),
        // xs:boolean: true, false, 1, 0.
        "Boolean" => Value::Boolean(match text.trim() {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad()),
        }),
        "String" => Value::String(text.to_string()),
        other => {
            return Err(format!(
                "parameter \"{name}\": {other} values are not supported (Real, Integer, Boolean, String are)"
            ));
        }
    })
}

/// The name and parameters of a `<ParameterSet>` element.
pub fn from_element(set: &Element) -> Result<(String, Vec<Parameter>), String> {
    if set.name != "ParameterSet" {
        return Err(format!("<{}> is not a <ParameterSet>", set.name));
    }
    let version = set.required("version")?;
    if !version.starts_with("1.") {
        return Err(format!("SSV version \"{version}\" is not SSP 1.x"));
    }
    let mut parameters: Vec<Parameter> = Vec::new();
    for p in set
        .child("Parameters")
        .into_iter()
        .flat_map(|ps| ps.children_named("Parameter"))
    {
        let name = p.required("name")?.to_string();
        let typed = p
            .children
            .iter()
            .find(|c| c.name != "Annotations")
            .ok_or_else(|| format!("parameter \"{name}\" has no value"))?;
        let value = value(&name, typed)?;
        if parameters.iter().any(|q| q.name == name) {
            return Err(format!("parameter \"{name}\" is set twice"));
        }
        parameters.push(Parameter { name, value });
    }
    Ok((set.required("name")?.to_string(), parameters))
}

/// Reads an SSV file.
pub fn read(text: &str) -> Result<(String, Vec<Parameter>), String> {
    from_element(&super::xml::parse(text)?)
}

#[cfg(test)]
mod tests {
    use super::{read, write};
    use crate::cosim::system::{Parameter, Value};

    #[test]
    fn every_type_reads_back_exactly() {
        let parameters = vec![
            Parameter {
                name: "k".into(),
                value: Value::Real(0.1 + 0.2),
            },
            Parameter {
                name: "tiny".into(),
                value: Value::Real(-4.9e-324),
            },
            Parameter {
                name: "mode".into(),
                value: Value::Integer(-7),
            },
            Parameter {
                name: "on".into(),
                value: Value::Boolean(true),
            },
            Parameter {
                name: "label".into(),
                value: Value::String("a \"b\" & <c>".into()),
            },
        ];
        let (name, back) = read(&write("Set", &parameters)).unwrap();
        assert_eq!(name, "Set");
        assert_eq!(back, parameters);
    }

    #[test]
    fn the_standard_s_boolean_spellings_and_bad_values() {
        let doc = |body: &str| {
            format!(
                "<ssv:ParameterSet xmlns:ssv=\"urn:ssv\" version=\"1.0\" name=\"S\"><ssv:Parameters>{body}</ssv:Parameters></ssv:ParameterSet>"
            )
        };
        let (_, p) = read(&doc(
            "<ssv:Parameter name=\"a\"><ssv:Boolean value=\"1\"/></ssv:Parameter>\
             <ssv:Parameter name=\"b\"><ssv:Boolean value=\"0\"/></ssv:Parameter>",
        ))
        .unwrap();
        assert_eq!(p[0].value, Value::Boolean(true));
        assert_eq!(p[1].value, Value::Boolean(false));
        for (body, expected) in [
            (
                "<ssv:Parameter name=\"x\"><ssv:Real value=\"NaN\"/></ssv:Parameter>",
                "Real value \"NaN\"",
            ),
            (
                "<ssv:Parameter name=\"x\"><ssv:Integer value=\"1.5\"/></ssv:Parameter>",
                "Integer value",
            ),
            (
                "<ssv:Parameter name=\"x\"><ssv:Enumeration value=\"A\"/></ssv:Parameter>",
                "not supported",
            ),
            ("<ssv:Parameter name=\"x\"/>", "has no value"),
            (
                "<ssv:Parameter name=\"x\"><ssv:Real value=\"1\"/></ssv:Parameter><ssv:Parameter name=\"x\"><ssv:Real value=\"2\"/></ssv:Parameter>",
                "set twice",
            ),
        ] {
            let error = read(&doc(body)).unwrap_err();
            assert!(error.contains(expected), "{body}: {error}");
        }
        assert!(
            read("<ssv:ParameterSet version=\"2.0\" name=\"S\"/>")
                .unwrap_err()
                .contains("not SSP 1.x")
        );
    }
}
