//! The problem against the FMU's model description: every name resolved to a value reference
//! of the right causality, variability and type, the experiment completed from the FMU's
//! default experiment. The result, [`Setup`], is all an evaluator needs.

use super::{Aggregate, InputSpec, Problem, Reuse, RoadSpec};
use crate::simulate::InputTable;
use std::path::PathBuf;
use suspension_fmu::model_description::{
    Causality, ModelDescription, ScalarVariable, Variability, VariableType,
};

/// A variable by value reference and base type.
#[derive(Clone, Debug, PartialEq)]
pub struct VarRef {
    pub name: String,
    pub vr: u32,
    pub kind: VariableType,
}

impl VarRef {
    fn of(v: &ScalarVariable) -> Self {
        Self {
            name: v.name.clone(),
            vr: v.value_reference,
            kind: v.variable_type,
        }
    }
}

/// Where the inputs come from.
#[derive(Clone, Debug, PartialEq)]
pub enum InputSource {
    None,
    Road(RoadSpec),
    Table(InputTable),
}

/// What Monte-Carlo (or a case override) sets to change the road.
#[derive(Clone, Debug, PartialEq)]
pub enum SeedTarget {
    Parameter(VarRef),
    /// The seed of the problem's `[road]`.
    Road,
}

/// Everything needed to evaluate designs of a checked problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    pub fmu: PathBuf,
    pub model_name: String,
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub window_start: f64,
    pub fixed: Vec<(VarRef, f64)>,
    pub design: Vec<VarRef>,
    /// Per design variable: rounded to whole numbers.
    pub integer: Vec<bool>,
    /// The standard design (physical values).
    pub standard: Vec<f64>,
    pub measures: Vec<(VarRef, Aggregate)>,
    /// The input variables, in the order of the input source's values.
    pub inputs: Vec<VarRef>,
    pub input_source: InputSource,
    pub seed_target: Option<SeedTarget>,
    pub record: Vec<VarRef>,
    pub time_limit: f64,
    pub reuse: Reuse,
}

fn start_value(v: &ScalarVariable) -> Option<f64> {
    let text = v.start.as_deref()?.trim();
    match text {
        "true" => Some(1.0),
        "false" => Some(0.0),
        t => t.parse().ok(),
    }
}

fn kind_name(v: &ScalarVariable) -> String {
    let causality = match v.causality {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculated parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local variable",
        Causality::Independent => "independent variable",
    };
    let variability = match v.variability {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    };
    format!("a {variability} {causality}")
}

/// Checks `problem` against `md` (the FMU's model description).
pub fn check(problem: &Problem, md: &ModelDescription) -> Result<Setup, String> {
    let err = |line: usize, message: String| format!("{} line {line}: {message}", problem.file);
    let model = &md.model_name;
    let find = |name: &str, line: usize| {
        md.variable(name).ok_or_else(|| {
            err(
                line,
                format!("unknown variable `{name}`: {model} has no variable of that name"),
            )
        })
    };
    let numeric = |v: &ScalarVariable, line: usize| {
        if v.variable_type == VariableType::String {
            Err(err(
                line,
                format!(
                    "`{}` is a String variable; only numbers can be used",
                    v.name
                ),
            ))
        } else {
            Ok(())
        }
    };
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let start = problem.start_time.or(experiment.start_time).unwrap_or(0.0);
    let stop = problem.stop_time.or(experiment.stop_time).unwrap_or(1.0);
    let step = problem.step.or(experiment.step_size).unwrap_or(1e-3);
    if stop.partial_cmp(&start) != Some(std::cmp::Ordering::Greater) {
        return Err(err(
            1,
            format!("stop time {stop} must be after the start time {start}"),
        ));
    }
    let window_start = problem.window_start.unwrap_or(start);
    if !(start..=stop).contains(&window_start) {
        return Err(err(
            1,
            format!("window_start {window_start} is outside [{start}, {stop}]"),
        ));
    }
    let mut design = Vec::new();
    let mut integer = Vec::new();
    let mut standard = Vec::new();
    for d in &problem.design {
        let v = find(&d.name, d.line)?;
        numeric(v, d.line)?;
        let parameter = v.causality == Causality::Parameter
            && matches!(v.variability, Variability::Fixed | Variability::Tunable);
        if !parameter {
            return Err(err(
                d.line,
                format!(
                    "`{}` is {}, not a tunable or fixed parameter, so it cannot be a design variable",
                    d.name,
                    kind_name(v)
                ),
            ));
        }
        if problem.reuse == Reuse::Snapshot && v.variability != Variability::Tunable {
            return Err(err(
                d.line,
                format!(
                    "`{}` is a fixed parameter: reuse = \"snapshot\" needs tunable design variables (use \"reset\")",
                    d.name
                ),
            ));
        }
        if let Some(min) = v.min.filter(|&m| d.lower < m) {
            return Err(err(
                d.line,
                format!(
                    "`{}`: lower bound {} is below the variable's min {min}",
                    d.name, d.lower
                ),
            ));
        }
        if let Some(max) = v.max.filter(|&m| d.upper > m) {
            return Err(err(
                d.line,
                format!(
                    "`{}`: upper bound {} is above the variable's max {max}",
                    d.name, d.upper
                ),
            ));
        }
        let whole = d.integer || v.variable_type != VariableType::Real;
        if whole && d.lower.ceil() > d.upper.floor() {
            return Err(err(
                d.line,
                format!(
                    "`{}`: no whole number between {} and {}",
                    d.name, d.lower, d.upper
                ),
            ));
        }
        let s = match d.standard.or_else(|| start_value(v)) {
            Some(s) if (d.lower..=d.upper).contains(&s) => s,
            Some(s) => {
                return Err(err(
                    d.line,
                    format!(
                        "`{}`: its start value {s} (the standard design) is outside [{}, {}]; give `standard`",
                        d.name, d.lower, d.upper
                    ),
                ));
            }
            None => {
                return Err(err(
                    d.line,
                    format!("`{}` has no start value; give `standard`", d.name),
                ));
            }
        };
        design.push(VarRef::of(v));
        integer.push(whole);
        standard.push(s);
    }
    let mut fixed = Vec::new();
    for (name, value, line) in &problem.start_values {
        let v = find(name, *line)?;
        numeric(v, *line)?;
        let settable = matches!(v.causality, Causality::Parameter | Causality::Input)
            && v.variability != Variability::Constant;
        if !settable {
            return Err(err(
                *line,
                format!(
                    "`{name}` is {}; only parameters and inputs take start values",
                    kind_name(v)
                ),
            ));
        }
        if let Some(d) = problem.design.iter().find(|d| d.name == *name) {
            return Err(err(
                *line,
                format!(
                    "`{name}` is a design variable (line {}); it cannot also have a start value",
                    d.line
                ),
            ));
        }
        fixed.push((VarRef::of(v), *value));
    }
    let mut measures = Vec::new();
    for (m, line) in problem.measures.iter().zip(&problem.measure_lines) {
        let v = find(&m.output, *line)?;
        numeric(v, *line)?;
        if !matches!(v.causality, Causality::Output | Causality::Local) {
            return Err(err(
                *line,
                format!(
                    "`{}` is {}; measures are taken of outputs",
                    m.output,
                    kind_name(v)
                ),
            ));
        }
        measures.push((VarRef::of(v), m.aggregate));
    }
    let input_var = |name: &str| -> Result<VarRef, String> {
        let v = find(name, problem.inputs_line)?;
        if v.causality != Causality::Input || v.variable_type != VariableType::Real {
            return Err(err(
                problem.inputs_line,
                format!("`{name}` is {}, not a Real input", kind_name(v)),
            ));
        }
        Ok(VarRef::of(v))
    };
    let (inputs, input_source) = match &problem.inputs {
        InputSpec::None => (Vec::new(), InputSource::None),
        InputSpec::Road(road) => {
            let mut inputs = vec![input_var(&road.height)?];
            if let Some(rate) = &road.rate {
                inputs.push(input_var(rate)?);
            }
            (inputs, InputSource::Road(road.clone()))
        }
        InputSpec::Csv(path) => {
            let table =
                InputTable::read_csv(path).map_err(|e| err(problem.inputs_line, e.to_string()))?;
            let inputs = table
                .names
                .iter()
                .map(|n| input_var(n))
                .collect::<Result<_, _>>()?;
            (inputs, InputSource::Table(table))
        }
    };
    let seed_target = match problem.algorithm.seed_variable.as_deref() {
        None => None,
        Some("road.seed") if matches!(input_source, InputSource::Road(_)) => Some(SeedTarget::Road),
        Some("road.seed") => {
            return Err(err(1, "seed_variable \"road.seed\" needs a [road]".into()));
        }
        Some(name) => {
            let v = find(name, 1)?;
            if v.causality != Causality::Parameter {
                return Err(err(
                    1,
                    format!(
                        "seed_variable `{name}` is {}, not a parameter",
                        kind_name(v)
                    ),
                ));
            }
            Some(SeedTarget::Parameter(VarRef::of(v)))
        }
    };
    let mut record = Vec::new();
    let names: Vec<&str> = if problem.record.is_empty() {
        problem.measures.iter().map(|m| m.output.as_str()).collect()
    } else {
        problem.record.iter().map(String::as_str).collect()
    };
    for name in names {
        let v = find(name, 1)?;
        numeric(v, 1)?;
        if !record.iter().any(|r: &VarRef| r.name == name) {
            record.push(VarRef::of(v));
        }
    }
    // A seed variable that only initialisation may set rules the snapshot out.
    let reuse = match &seed_target {
        Some(SeedTarget::Parameter(v))
            if md
                .variable(&v.name)
                .is_some_and(|v| v.variability != Variability::Tunable) =>
        {
            Reuse::Reset
        }
        _ => problem.reuse,
    };
    Ok(Setup {
        fmu: problem.fmu.clone(),
        model_name: model.clone(),
        start,
        stop,
        step,
        window_start,
        fixed,
        design,
        integer,
        standard,
        measures,
        inputs,
        input_source,
        seed_target,
        record,
        time_limit: problem.time_limit,
        reuse,
    })
}
