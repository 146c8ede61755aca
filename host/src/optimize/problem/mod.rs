//! The optimisation problem file (TOML or JSON; see `problems/README.md`): the FMU, the
//! design variables by FMU variable name, the objective and constraints on measures of its
//! outputs, start values, inputs, experiment, algorithm, budget and seed.
//!
//! Reading is in two passes: [`Problem::parse`] checks the file's own structure;
//! [`check`] checks every name against the FMU's model description. Both fail with
//! `<file> line <n>: <what is wrong>`.

pub mod check;
pub mod doc;
mod fields;
pub mod measure;

use doc::Value;
use fields::{Fields, Origin, number};
pub use measure::{Accumulator, Aggregate, Measure};
use std::path::{Path, PathBuf};

/// One design variable: an FMU parameter between bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignVariable {
    pub name: String,
    pub lower: f64,
    pub upper: f64,
    /// Searched on log(value) (bounds > 0).
    pub log: bool,
    /// Rounded to whole numbers (Integer and Enumeration variables always are).
    pub integer: bool,
    /// The "standard value" (default: the FMU's start value): the first design evaluated, the
    /// centre of the failure penalty, the start of the gradient method.
    pub standard: Option<f64>,
    pub line: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    Minimize,
    Maximize,
}

/// `sense` of Σ weight_k · measure_k.
#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    pub sense: Sense,
    /// (weight, index into `Problem::measures`).
    pub terms: Vec<(f64, usize)>,
}

/// lower <= measure <= upper (either may be absent); with `relative`, the bounds are factors
/// of the standard design's value of the measure ("no worse than the standard design").
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    pub measure: usize,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub relative: bool,
    pub line: usize,
}

/// Values of the FMU's inputs over time.
#[derive(Clone, Debug, PartialEq)]
pub enum InputSpec {
    None,
    /// ISO 8608 road by harmonic superposition into a height input (and its rate).
    Road(RoadSpec),
    /// A CSV table `time,<input>,...`, held from each row's time on.
    Csv(PathBuf),
}

#[derive(Clone, Debug, PartialEq)]
pub struct RoadSpec {
    pub height: String,
    pub rate: Option<String>,
    /// Displacement PSD Gd(n0) [m^3] (from `class` A..H or `gd0`).
    pub gd0: f64,
    pub speed: f64,
    pub seed: u64,
    pub fade_in: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Genetic algorithm, then Nelder-Mead from the best GA designs.
    GaNm,
    Ga,
    NelderMead,
    Slsqp,
    Cobyla,
    /// Latin hypercube design of experiments.
    Doe,
    /// The standard design over a list of seeds.
    MonteCarlo,
}

impl Method {
    const NAMES: [(&str, Method); 7] = [
        ("ga+nm", Method::GaNm),
        ("ga", Method::Ga),
        ("nelder-mead", Method::NelderMead),
        ("slsqp", Method::Slsqp),
        ("cobyla", Method::Cobyla),
        ("doe", Method::Doe),
        ("monte-carlo", Method::MonteCarlo),
    ];

    pub fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, m)| *m == self)
            .map_or("?", |(n, _)| n)
    }

    /// The method of a name, or an error listing the names.
    pub fn parse(text: &str) -> Result<Self, String> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == text)
            .map(|(_, m)| *m)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::NAMES.iter().map(|(n, _)| *n).collect();
                format!("unknown method \"{text}\" (one of {})", names.join(", "))
            })
    }
}

/// Algorithm settings (each method reads its own; defaults in [`Algorithm::default`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Algorithm {
    pub method: Method,
    /// Total evaluations; when given it rescales the GA generations (80 %) and Nelder-Mead.
    pub budget: Option<usize>,
    pub population: usize,
    pub generations: usize,
    pub elite: usize,
    pub crossover: f64,
    /// Initial standard deviation of the Gaussian mutation in the unit cube (shrinks to 0).
    pub mutation: f64,
    pub nm_starts: usize,
    /// Evaluations per Nelder-Mead start.
    pub nm_evaluations: usize,
    /// Initial simplex edge in the unit cube.
    pub nm_step: f64,
    /// Penalty of a failed design, relative to |objective of the standard design|.
    pub penalty: f64,
    /// Penalty per unit of relative constraint violation, likewise relative.
    pub constraint_penalty: f64,
    /// Forward-difference step in the unit cube.
    pub fd_step: f64,
    pub tolerance: f64,
    pub samples: usize,
    pub seeds: Vec<f64>,
    /// The FMU parameter (or `road.seed`) that Monte-Carlo varies.
    pub seed_variable: Option<String>,
}

impl Default for Algorithm {
    fn default() -> Self {
        Self {
            method: Method::GaNm,
            budget: None,
            population: 40,
            generations: 25,
            elite: 2,
            crossover: 0.8,
            mutation: 0.15,
            nm_starts: 2,
            nm_evaluations: 100,
            nm_step: 0.05,
            penalty: 1.0,
            constraint_penalty: 10.0,
            fd_step: 1e-3,
            tolerance: 1e-6,
            samples: 20,
            seeds: Vec::new(),
            seed_variable: None,
        }
    }
}

/// How a worker's instance is made ready for the next design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reuse {
    /// fmi2Reset, then the whole initialisation with the design's values.
    Reset,
    /// fmi2SetFMUstate from a snapshot taken after initialisation, then the design's values
    /// (tunable design variables only; checked against a reset run before it is used).
    Snapshot,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The file as given (for messages).
    pub file: String,
    pub name: String,
    pub fmu: PathBuf,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step: Option<f64>,
    pub window_start: Option<f64>,
    pub seed: u64,
    pub threads: Option<usize>,
    /// Wall-time limit of one evaluation [s].
    pub time_limit: f64,
    pub reuse: Reuse,
    pub start_values: Vec<(String, f64, usize)>,
    pub inputs: InputSpec,
    pub inputs_line: usize,
    pub design: Vec<DesignVariable>,
    pub measures: Vec<Measure>,
    /// The line each measure was first named on.
    pub measure_lines: Vec<usize>,
    pub objective: Objective,
    pub constraints: Vec<Constraint>,
    /// Outputs recorded in the best design's time histories (default: the measured ones).
    pub record: Vec<String>,
    pub algorithm: Algorithm,
}

impl Problem {
    /// Reads and parses a problem file; relative paths in it are relative to its directory.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let file = path.display().to_string();
        let mut problem = Self::parse(&text, &file)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        problem.fmu = dir.join(&problem.fmu);
        if let InputSpec::Csv(csv) = &mut problem.inputs {
            *csv = dir.join(&*csv);
        }
        if problem.name.is_empty() {
            problem.name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("problem")
                .to_string();
        }
        Ok(problem)
    }

    /// Parses the text of a problem file named `file` (paths stay as written).
    pub fn parse(text: &str, file: &str) -> Result<Self, String> {
        let origin = Origin(file);
        let root = doc::parse(text).map_err(|e| format!("{file} {e}"))?;
        let mut top = Fields::new(origin, &root, "the problem")?;
        let fmu = top
            .string("fmu")?
            .ok_or_else(|| origin.error(1, "missing `fmu = \"path/to/Model.fmu\"`"))?;
        let mut problem = Problem {
            file: file.to_string(),
            name: top.string("name")?.unwrap_or("").to_string(),
            fmu: PathBuf::from(fmu),
            start_time: top.number("start_time")?,
            stop_time: top.positive("stop_time")?,
            step: top.positive("step")?,
            window_start: top.number("window_start")?,
            seed: top.count("seed", 0)?.unwrap_or(1) as u64,
            threads: top.count("threads", 1)?,
            time_limit: top.positive("time_limit")?.unwrap_or(120.0),
            reuse: match top.string("reuse")? {
                None | Some("reset") => Reuse::Reset,
                Some("snapshot") => Reuse::Snapshot,
                Some(other) => {
                    return Err(origin.error(
                        top.take_line("reuse"),
                        format!("`reuse` must be \"reset\" or \"snapshot\", found \"{other}\""),
                    ));
                }
            },
            start_values: Vec::new(),
            inputs: InputSpec::None,
            inputs_line: 0,
            design: Vec::new(),
            measures: Vec::new(),
            measure_lines: Vec::new(),
            objective: Objective {
                sense: Sense::Minimize,
                terms: Vec::new(),
            },
            constraints: Vec::new(),
            record: Vec::new(),
            algorithm: Algorithm::default(),
        };
        if let Some(node) = top.take("start_values") {
            let mut values = Fields::new(origin, node, "[start_values]")?;
            for (name, value) in values.rest() {
                let v = number(origin, value, &format!("start value `{name}`"))?;
                problem.start_values.push((name.to_string(), v, value.line));
            }
        }
        if let Some(csv) = top.string("input_csv")? {
            problem.inputs_line = top.take_line("input_csv");
            problem.inputs = InputSpec::Csv(PathBuf::from(csv));
        }
        if let Some(node) = top.take("road") {
            if problem.inputs != InputSpec::None {
                return Err(origin.error(node.line, "give `road` or `input_csv`, not both"));
            }
            problem.inputs_line = node.line;
            problem.inputs = InputSpec::Road(read_road(Fields::new(origin, node, "[road]")?)?);
        }
        let designs = top
            .array("design")?
            .ok_or_else(|| origin.error(1, "no `[[design]]` variables"))?;
        for (k, node) in designs.iter().enumerate() {
            let variable = read_design(Fields::new(
                origin,
                node,
                &format!("design variable {}", k + 1),
            )?)?;
            if let Some(first) = problem.design.iter().find(|d| d.name == variable.name) {
                return Err(origin.error(
                    variable.line,
                    format!(
                        "`{}` is already a design variable (line {})",
                        variable.name, first.line
                    ),
                ));
            }
            problem.design.push(variable);
        }
        let objective = top
            .take("objective")
            .ok_or_else(|| origin.error(1, "no `[objective]`"))?;
        problem.read_objective(Fields::new(origin, objective, "[objective]")?)?;
        for node in top.array("constraint")?.unwrap_or(&[]) {
            let mut c = Fields::new(origin, node, "[[constraint]]")?;
            let line = c.take_line("measure");
            let text = c
                .string("measure")?
                .ok_or_else(|| c.error(c.line, "a constraint needs `measure`"))?;
            let measure = problem.measure(text, line, origin)?;
            let (lower, upper) = (c.number("lower")?, c.number("upper")?);
            match (lower, upper) {
                (None, None) => {
                    return Err(c.error(c.line, "a constraint needs `lower` or `upper`"));
                }
                (Some(l), Some(u)) if l > u => {
                    return Err(c.error(line, format!("inverted bounds: lower {l} > upper {u}")));
                }
                _ => {}
            }
            let relative = c.boolean("relative")?.unwrap_or(false);
            let line = c.line;
            c.finish()?;
            problem.constraints.push(Constraint {
                measure,
                lower,
                upper,
                relative,
                line,
            });
        }
        for node in top.array("record")?.unwrap_or(&[]) {
            match &node.value {
                Value::Str(s) => problem.record.push(s.clone()),
                other => {
                    return Err(origin.error(
                        node.line,
                        format!("`record` entries must be strings, found {}", other.kind()),
                    ));
                }
            }
        }
        if let Some(node) = top.take("algorithm") {
            problem.algorithm = read_algorithm(Fields::new(origin, node, "[algorithm]")?)?;
        }
        top.finish()?;
        problem.check_algorithm()?;
        Ok(problem)
    }

    /// What a method needs that the file (or the command line) must give.
    pub fn check_algorithm(&self) -> Result<(), String> {
        let a = &self.algorithm;
        if a.method == Method::MonteCarlo && (a.seeds.is_empty() || a.seed_variable.is_none()) {
            return Err(format!(
                "{}: monte-carlo needs `seeds` and `seed_variable` in [algorithm]",
                self.file
            ));
        }
        Ok(())
    }

    /// The index of a measure, added if new.
    fn measure(&mut self, text: &str, line: usize, origin: Origin) -> Result<usize, String> {
        let measure = Measure::parse(text).map_err(|e| origin.error(line, e))?;
        if let Some(index) = self.measures.iter().position(|m| *m == measure) {
            return Ok(index);
        }
        self.measures.push(measure);
        self.measure_lines.push(line);
        Ok(self.measures.len() - 1)
    }

    fn read_objective(&mut self, mut o: Fields) -> Result<(), String> {
        let origin = o.origin();
        let (sense, key, node) = match (o.take("minimize"), o.take("maximize")) {
            (Some(node), None) => (Sense::Minimize, "minimize", node),
            (None, Some(node)) => (Sense::Maximize, "maximize", node),
            _ => {
                return Err(o.error(
                    o.line,
                    "[objective] needs exactly one of `minimize` or `maximize`",
                ));
            }
        };
        self.objective.sense = sense;
        match &node.value {
            Value::Str(text) => {
                let m = self.measure(text, node.line, origin)?;
                self.objective.terms.push((1.0, m));
            }
            Value::Array(terms) => {
                for term in terms {
                    let mut t = Fields::new(origin, term, "an objective term")?;
                    let line = t.take_line("measure");
                    let text = t
                        .string("measure")?
                        .ok_or_else(|| t.error(t.line, "an objective term needs `measure`"))?;
                    let weight = t.number("weight")?.unwrap_or(1.0);
                    t.finish()?;
                    let m = self.measure(text, line, origin)?;
                    self.objective.terms.push((weight, m));
                }
                if terms.is_empty() {
                    return Err(origin.error(node.line, "the objective has no terms"));
                }
            }
            other => {
                return Err(origin.error(
                    node.line,
                    format!("`{key}` must be a measure such as \"rms(a1)\" or an array of {{ measure, weight }}, found {}", other.kind()),
                ));
            }
        }
        o.finish()
    }
}

fn read_design(mut d: Fields) -> Result<DesignVariable, String> {
    let name_line = d.take_line("name");
    let name = d
        .string("name")?
        .ok_or_else(|| d.error(d.line, "a design variable needs `name`"))?
        .to_string();
    let bounds_line = d.take_line("lower");
    let (lower, upper) = match (d.number("lower")?, d.number("upper")?) {
        (Some(l), Some(u)) => (l, u),
        _ => {
            return Err(d.error(
                d.line,
                format!("design variable `{name}` needs `lower` and `upper`"),
            ));
        }
    };
    if !(lower.is_finite() && upper.is_finite()) {
        return Err(d.error(bounds_line, format!("`{name}`: bounds must be finite")));
    }
    if lower >= upper {
        return Err(d.error(
            bounds_line,
            format!("`{name}`: inverted bounds: lower {lower} >= upper {upper}"),
        ));
    }
    let scale_line = d.take_line("scale");
    let log = match d.string("scale")? {
        None | Some("linear") => false,
        Some("log") => true,
        Some(other) => {
            return Err(d.error(
                scale_line,
                format!("`scale` must be \"linear\" or \"log\", found \"{other}\""),
            ));
        }
    };
    if log && lower <= 0.0 {
        return Err(d.error(
            scale_line,
            format!("`{name}`: a log scale needs lower > 0, found {lower}"),
        ));
    }
    let standard_line = d.take_line("standard");
    let standard = d.number("standard")?;
    if let Some(s) = standard.filter(|s| !(lower..=upper).contains(s)) {
        return Err(d.error(
            standard_line,
            format!("`{name}`: standard value {s} outside [{lower}, {upper}]"),
        ));
    }
    let integer = d.boolean("integer")?.unwrap_or(false);
    d.finish()?;
    Ok(DesignVariable {
        name,
        lower,
        upper,
        log,
        integer,
        standard,
        line: name_line,
    })
}

fn read_road(mut r: Fields) -> Result<RoadSpec, String> {
    let height = r
        .string("height")?
        .ok_or_else(|| {
            r.error(
                r.line,
                "[road] needs `height`, the input that receives the road height",
            )
        })?
        .to_string();
    let rate = r.string("rate")?.map(str::to_string);
    let class_line = r.take_line("class");
    let gd0 = match (r.string("class")?, r.positive("gd0")?) {
        (Some(_), Some(_)) => return Err(r.error(class_line, "give `class` or `gd0`, not both")),
        (None, Some(gd0)) => gd0,
        (None, None) => 256e-6,
        (Some(class), None) => {
            // ISO 8608: Gd(n0) = 16e-6 * 4^k m^3 for classes A (k = 0) to H (k = 7).
            let k = "ABCDEFGH"
                .find(class)
                .filter(|_| class.len() == 1)
                .ok_or_else(|| {
                    r.error(
                        class_line,
                        format!("`class` must be one of A..H, found \"{class}\""),
                    )
                })?;
            16e-6 * 4f64.powi(k as i32)
        }
    };
    let speed = r.positive("speed")?.unwrap_or(20.0);
    let seed = r.count("seed", 0)?.unwrap_or(1) as u64;
    let fade_in = r.number("fade_in")?.unwrap_or(1.0);
    r.finish()?;
    Ok(RoadSpec {
        height,
        rate,
        gd0,
        speed,
        seed,
        fade_in,
    })
}

fn read_algorithm(mut a: Fields) -> Result<Algorithm, String> {
    let mut out = Algorithm::default();
    let method_line = a.take_line("method");
    if let Some(method) = a.string("method")? {
        out.method = Method::parse(method).map_err(|e| a.error(method_line, e))?;
    }
    out.budget = a.count("budget", 1)?;
    macro_rules! set {
        ($field:ident, count $min:expr) => {
            if let Some(v) = a.count(stringify!($field), $min)? {
                out.$field = v;
            }
        };
        ($field:ident, positive) => {
            if let Some(v) = a.positive(stringify!($field))? {
                out.$field = v;
            }
        };
    }
    set!(population, count 4);
    set!(generations, count 1);
    set!(elite, count 0);
    set!(nm_starts, count 1);
    set!(nm_evaluations, count 2);
    set!(samples, count 1);
    set!(crossover, positive);
    set!(mutation, positive);
    set!(nm_step, positive);
    set!(penalty, positive);
    set!(constraint_penalty, positive);
    set!(fd_step, positive);
    set!(tolerance, positive);
    if out.elite >= out.population {
        return Err(a.error(
            a.take_line("elite"),
            "`elite` must be smaller than `population`",
        ));
    }
    if let Some(seeds) = a.array("seeds")? {
        for node in seeds {
            out.seeds.push(number(a.origin(), node, "a seed")?);
        }
    }
    out.seed_variable = a.string("seed_variable")?.map(str::to_string);
    a.finish()?;
    Ok(out)
}
