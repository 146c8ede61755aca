//! The normal Co-Simulation calling sequence in one call, with the results as a table.

use super::{Fmu, HostError, Instance, Status};
use std::path::Path;
use suspension_fmu::model_description::VariableType;

/// Input values over time.
pub enum Inputs<'a> {
    None,
    /// Called at every communication point (before the step from it) with the time; returns
    /// (variable name, value) pairs. Names built at run time go through [`Inputs::Table`].
    Function(&'a dyn Fn(f64) -> Vec<(&'static str, f64)>),
    /// Zero-order hold over a table: the last row whose time is <= t.
    Table(&'a InputTable),
}

/// Input rows: `rows[k] = (time, one value per name)`, sorted by time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InputTable {
    pub names: Vec<String>,
    pub rows: Vec<(f64, Vec<f64>)>,
}

impl InputTable {
    /// The last row at or before `t` (binary search; a row within 1e-9 s·max(1, |t|) after `t`
    /// counts as at `t`, so decimal times in a file match the host's computed communication
    /// points).
    pub fn at(&self, t: f64) -> Vec<(&str, f64)> {
        let slack = 1e-9 * t.abs().max(1.0);
        let after = self.rows.partition_point(|(time, _)| *time <= t + slack);
        let Some((_, values)) = after.checked_sub(1).map(|k| &self.rows[k]) else {
            return Vec::new();
        };
        self.names
            .iter()
            .map(String::as_str)
            .zip(values.iter().copied())
            .collect()
    }
}

impl InputTable {
    /// Reads a CSV file: a header `time,<input>,...`, then one row of numbers per time point,
    /// times increasing (the format `Table::write_csv` writes and pandas or fmpy read).
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Self, HostError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(HostError::io(format!("read {}", path.display())))?;
        Self::parse_csv(&text).map_err(|e| HostError::Invalid(format!("{}: {e}", path.display())))
    }

    fn parse_csv(text: &str) -> Result<Self, String> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or("the file is empty")?;
        let columns: Vec<String> = header
            .split(',')
            .map(|c| c.trim().trim_matches('"').to_string())
            .collect();
        if columns.first().map(String::as_str) != Some("time") || columns.len() < 2 {
            return Err(format!(
                "line 1: the header must be `time,<input>,...`, found `{header}`"
            ));
        }
        let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
        for (index, line) in lines {
            let number = index + 1;
            let values = line
                .split(',')
                .map(|v| {
                    let v = v.trim();
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| format!("line {number}: `{v}` is not a finite number"))
                })
                .collect::<Result<Vec<f64>, String>>()?;
            if values.len() != columns.len() {
                return Err(format!(
                    "line {number}: {} values for {} columns",
                    values.len(),
                    columns.len()
                ));
            }
            if rows.last().is_some_and(|(t, _)| values[0] <= *t) {
                return Err(format!(
                    "line {number}: time {} does not increase",
                    values[0]
                ));
            }
            rows.push((values[0], values[1..].to_vec()));
        }
        Ok(Self {
            names: columns[1..].to_vec(),
            rows,
        })
    }
}

/// What to simulate.
pub struct SimulationSpec<'a> {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// Set after instantiation, before initialization (parameters, inputs).
    pub start_values: &'a [(&'a str, f64)],
    pub inputs: Inputs<'a>,
    /// Recorded at the start and after every step.
    pub outputs: &'a [&'a str],
}

/// Results: `columns[0]` is `time`, one row per communication point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// The values of one column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let index = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[index]).collect())
    }

    /// CSV with a header row (`time` first), values in Rust's shortest round-trip notation.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), HostError> {
        let path = path.as_ref();
        let quote = |name: &str| {
            if name.contains([',', '"', '\n']) {
                format!("\"{}\"", name.replace('"', "\"\""))
            } else {
                name.to_string()
            }
        };
        let mut text = self
            .columns
            .iter()
            .map(|c| quote(c))
            .collect::<Vec<_>>()
            .join(",");
        text.push('\n');
        for row in &self.rows {
            let line: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
            text.push_str(&line.join(","));
            text.push('\n');
        }
        std::fs::write(path, text).map_err(HostError::io(format!("write {}", path.display())))
    }
}

fn set_value(fmu: &Fmu, instance: &Instance, name: &str, value: f64) -> Result<(), HostError> {
    let variable = fmu
        .variable(name)
        .ok_or_else(|| HostError::UnknownVariable(name.to_string()))?;
    set_typed(
        instance,
        variable.value_reference,
        variable.variable_type,
        name,
        value,
    )
}

/// Sets a number through the fmi2Set function of the variable's type (Integers rounded,
/// Booleans true unless 0); `name` is for the error of a String variable.
pub fn set_typed(
    instance: &Instance,
    vr: u32,
    kind: VariableType,
    name: &str,
    value: f64,
) -> Result<(), HostError> {
    let vr = [vr];
    let (function, status) = match kind {
        VariableType::Real => ("fmi2SetReal", instance.set_real(&vr, &[value])),
        VariableType::Integer | VariableType::Enumeration => (
            "fmi2SetInteger",
            instance.set_integer(&vr, &[value.round() as i32]),
        ),
        VariableType::Boolean => ("fmi2SetBoolean", instance.set_boolean(&vr, &[value != 0.0])),
        VariableType::String => {
            return Err(HostError::Invalid(format!(
                "\"{name}\" is a String variable; only numbers can be set"
            )));
        }
    };
    instance.check(function, status)
}

/// Reads variables of any numeric type as f64.
fn get_values(fmu: &Fmu, instance: &Instance, names: &[&str]) -> Result<Vec<f64>, HostError> {
    let mut out = Vec::with_capacity(names.len());
    for name in names {
        let variable = fmu
            .variable(name)
            .ok_or_else(|| HostError::UnknownVariable(name.to_string()))?;
        let vr = [variable.value_reference];
        let (function, status, value) = match variable.variable_type {
            VariableType::Real => {
                let (s, v) = instance.get_real(&vr);
                ("fmi2GetReal", s, v[0])
            }
            VariableType::Integer | VariableType::Enumeration => {
                let (s, v) = instance.get_integer(&vr);
                ("fmi2GetInteger", s, f64::from(v[0]))
            }
            VariableType::Boolean => {
                let (s, v) = instance.get_boolean(&vr);
                ("fmi2GetBoolean", s, if v[0] { 1.0 } else { 0.0 })
            }
            VariableType::String => {
                return Err(HostError::Invalid(format!(
                    "\"{name}\" is a String variable; simulate records numbers only"
                )));
            }
        };
        instance.check(function, status)?;
        out.push(value);
    }
    Ok(out)
}

fn apply_inputs(fmu: &Fmu, instance: &Instance, inputs: &Inputs, t: f64) -> Result<(), HostError> {
    let values: Vec<(&str, f64)> = match inputs {
        Inputs::None => Vec::new(),
        Inputs::Function(f) => f(t),
        Inputs::Table(table) => table.at(t),
    };
    for (name, value) in values {
        set_value(fmu, instance, name, value)?;
    }
    Ok(())
}

/// Instantiates, sets up (with stopTime), sets the start values, initializes, steps from
/// `start` to `stop` (communication points `start + k * step`, the last one exactly `stop`),
/// terminates and frees. Any status other than fmi2OK/fmi2Warning is an error.
pub fn simulate(fmu: &Fmu, spec: &SimulationSpec) -> Result<Table, HostError> {
    simulate_timed(fmu, spec).map(|(table, _)| table)
}

/// [`simulate`], also returning the wall time spent inside fmi2DoStep.
pub fn simulate_timed(
    fmu: &Fmu,
    spec: &SimulationSpec,
) -> Result<(Table, std::time::Duration), HostError> {
    if !(spec.step.is_finite() && spec.step > 0.0) {
        return Err(HostError::Invalid(format!(
            "step size {} must be positive",
            spec.step
        )));
    }
    if !(spec.start.is_finite() && spec.stop.is_finite() && spec.stop >= spec.start) {
        return Err(HostError::Invalid(format!(
            "start {} and stop {} must be finite with stop >= start",
            spec.start, spec.stop
        )));
    }
    let instance = fmu.instantiate("simulate", false)?;
    let at = |function: &'static str, status: Status, t: f64| -> Result<(), HostError> {
        instance.check(function, status).map_err(|e| match e {
            HostError::Call {
                function,
                status,
                log,
                ..
            } => HostError::Call {
                function,
                status,
                time: Some(t),
                log,
            },
            other => other,
        })
    };
    at(
        "fmi2SetupExperiment",
        instance.setup_experiment(None, spec.start, Some(spec.stop)),
        spec.start,
    )?;
    for (name, value) in spec.start_values {
        set_value(fmu, &instance, name, *value)?;
    }
    at(
        "fmi2EnterInitializationMode",
        instance.enter_initialization_mode(),
        spec.start,
    )?;
    apply_inputs(fmu, &instance, &spec.inputs, spec.start)?;
    at(
        "fmi2ExitInitializationMode",
        instance.exit_initialization_mode(),
        spec.start,
    )?;
    let mut columns = vec!["time".to_string()];
    columns.extend(spec.outputs.iter().map(|s| s.to_string()));
    let mut rows = Vec::new();
    let record = |t: f64, rows: &mut Vec<Vec<f64>>| -> Result<(), HostError> {
        let mut row = vec![t];
        row.extend(get_values(fmu, &instance, spec.outputs)?);
        rows.push(row);
        Ok(())
    };
    record(spec.start, &mut rows)?;
    let mut t = spec.start;
    let mut k: u64 = 0;
    let mut in_do_step = std::time::Duration::ZERO;
    while t < spec.stop {
        k += 1;
        let mut next = spec.start + k as f64 * spec.step;
        // The last point is stopTime exactly; a remainder below 1e-9 steps is absorbed.
        if next >= spec.stop || spec.stop - next < 1e-9 * spec.step {
            next = spec.stop;
        }
        apply_inputs(fmu, &instance, &spec.inputs, t)?;
        let started = std::time::Instant::now();
        let status = instance.do_step(t, next - t, true);
        in_do_step += started.elapsed();
        at("fmi2DoStep", status, t)?;
        t = next;
        record(t, &mut rows)?;
    }
    at("fmi2Terminate", instance.terminate(), t)?;
    Ok((Table { columns, rows }, in_do_step))
}

#[cfg(test)]
mod tests {
    use super::InputTable;

    #[test]
    fn input_csv_rows_hold_until_the_next_time() {
        let table = InputTable::parse_csv("time,z_road,dz_road\n0,0,1\n0.001,0.001,1\n0.003,2,3\n")
            .unwrap();
        assert_eq!(table.names, ["z_road", "dz_road"]);
        let at = |t: f64| table.at(t).iter().map(|(_, v)| *v).collect::<Vec<_>>();
        assert_eq!(at(0.0), [0.0, 1.0]);
        // 3 * 0.001 is 0.0030000000000000001 > 0.003: still the row of 0.003.
        assert_eq!(at(3.0 * 0.001), [2.0, 3.0]);
        assert_eq!(at(0.002), [0.001, 1.0]);
        assert!(table.at(-1.0).is_empty());
    }

    #[test]
    fn bad_input_csv_names_the_line() {
        for (text, expected) in [
            ("", "empty"),
            ("t,z\n0,1\n", "line 1"),
            ("time,z\n0,1\n0.1,x\n", "line 3: `x`"),
            ("time,z\n0,1\n0.1\n", "line 3: 1 values for 2 columns"),
            ("time,z\n0,1\n0,2\n", "line 3: time 0 does not increase"),
            ("time,z\n0,NaN\n", "line 2"),
        ] {
            let error = InputTable::parse_csv(text).unwrap_err();
            assert!(error.contains(expected), "{text:?}: {error}");
        }
    }
}
