//! The optimisation layer over any FMI 2.0 Co-Simulation FMU (`suspension-fmu optimize
//! problem.toml`): design variables are FMU parameters named in a problem file, the
//! objective and constraints are measures of FMU outputs. Algorithms: a genetic algorithm
//! followed by Nelder-Mead refinements from its best designs (as in Optimization of
//! mechatronic systems: application to a modern car equipped with a semi-active suspension),
//! SLSQP with finite-difference gradients or COBYLA (for the fmincon problem of Optimization
//! Process for Ride Quality of a Nonlinear Suspension Model Based on Newton-Euler's Augmented
//! Formulation), Latin-hypercube DOE and Monte-Carlo over seeds.
//!
//! - [`problem`]: the file, its tree with line numbers, the checks against the FMU.
//! - [`space`], [`rng`]: the unit cube of designs; the seeded random numbers.
//! - [`worker`], [`pool`], [`inputs`]: one evaluation on a reused instance; the thread pool;
//!   the inputs on the communication grid. [`external`]: batches over stdin/stdout (Dask).
//! - [`study`]: penalty, records, best, budget, progress. [`search`]: the methods.
//! - [`ga`], [`nelder_mead`], [`gradient`]: the algorithms.
//! - [`output`], [`plot`]: CSV, JSON, PNG. [`table1`]: the semi-active car's Table 1.

pub mod cli;
pub mod external;
pub mod ga;
pub mod gradient;
pub mod inputs;
pub mod nelder_mead;
pub mod output;
pub mod plot;
pub mod pool;
pub mod problem;
pub mod rng;
pub mod search;
pub mod space;
pub mod study;
pub mod table1;
pub mod worker;

use pool::{Evaluator, InputCache, ThreadPool};
use problem::Problem;
use problem::check::Setup;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use study::{Record, Study};
use worker::{Case, RunInputs, Worker};

/// How to run a problem.
#[derive(Clone, Debug)]
pub struct Options {
    /// Overrides the problem's `threads` (default: every core).
    pub threads: Option<usize>,
    /// Overrides the problem's budget (total evaluations).
    pub budget: Option<usize>,
    /// Overrides the problem's seed.
    pub seed: Option<u64>,
    /// Where the files go.
    pub out_dir: PathBuf,
    pub progress: bool,
    /// Replaces the problem's method (`--method`), with its settings below.
    pub method: Option<problem::Method>,
    pub samples: Option<usize>,
    pub seeds: Option<Vec<f64>>,
    pub seed_variable: Option<String>,
    /// Batches go to another process over stdin/stdout (the Dask campaign) with this many
    /// workers; `None`: the thread pool.
    pub external_workers: Option<usize>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            threads: None,
            budget: None,
            seed: None,
            out_dir: PathBuf::from("results"),
            progress: true,
            method: None,
            samples: None,
            seeds: None,
            seed_variable: None,
            external_workers: None,
        }
    }
}

/// What a run did.
pub struct Report {
    pub problem: Problem,
    pub records: Vec<Record>,
    pub best: Record,
    pub standard: Record,
    pub status: String,
    pub wall: f64,
    pub threads: usize,
    pub files: Vec<PathBuf>,
    /// The standard and the best design's time histories (with `setup.record`).
    pub histories: Option<(crate::simulate::Table, crate::simulate::Table)>,
    /// Messages for the user (e.g. snapshot reuse rejected, a plot that could not be drawn).
    pub notes: Vec<String>,
}

impl Report {
    /// A few lines for the terminal.
    pub fn summary(&self) -> String {
        let p = &self.problem;
        let feasible = self.records.iter().filter(|r| r.feasible()).count();
        let failed = self.records.iter().filter(|r| !r.score.ok).count();
        let mut text = format!(
            "{}: {} on {} ({} evaluations, {feasible} feasible, {failed} failed or discarded) in {:.1} s with {} workers ({:.1} evaluations/s)\n{}\n",
            p.name,
            p.algorithm.method.name(),
            p.fmu.file_name().and_then(|s| s.to_str()).unwrap_or("?"),
            self.records.len(),
            self.wall,
            self.threads,
            self.records.len() as f64 / self.wall.max(1e-9),
            self.status
        );
        let objective = objective_label(p);
        for (label, r) in [("standard", &self.standard), ("best", &self.best)] {
            let design: Vec<String> = p
                .design
                .iter()
                .zip(&r.design)
                .map(|(d, v)| format!("{}={v:.6}", d.name))
                .collect();
            text.push_str(&format!(
                "  {label:8} {objective} = {:.6} ({}{}) {}\n",
                r.objective,
                r.outcome.status.name(),
                if r.feasible() {
                    ", feasible"
                } else {
                    ", infeasible"
                },
                design.join(" ")
            ));
        }
        for note in &self.notes {
            text.push_str(&format!("  note: {note}\n"));
        }
        for file in &self.files {
            text.push_str(&format!("  wrote {}\n", file.display()));
        }
        text
    }
}

/// The objective as text: `rms(a1)`, `0.5*rms(a1) + 2*std(travel)`.
pub fn objective_label(p: &Problem) -> String {
    p.objective
        .terms
        .iter()
        .map(|(w, m)| {
            let label = p.measures[*m].label();
            if *w == 1.0 {
                label
            } else {
                format!("{w}*{label}")
            }
        })
        .collect::<Vec<_>>()
        .join(" + ")
}

/// Reads a problem and checks it against its FMU.
pub fn load(path: &Path) -> Result<(Problem, Setup), String> {
    load_with(path, &Options::default())
}

/// Reads a problem, applies the command line's replacements, and checks it against its FMU.
pub fn load_with(path: &Path, options: &Options) -> Result<(Problem, Setup), String> {
    let mut problem = Problem::read(path)?;
    let a = &mut problem.algorithm;
    a.budget = options.budget.or(a.budget);
    a.method = options.method.unwrap_or(a.method);
    a.samples = options.samples.unwrap_or(a.samples);
    if let Some(seeds) = &options.seeds {
        a.seeds = seeds.clone();
    }
    if let Some(variable) = &options.seed_variable {
        a.seed_variable = Some(variable.clone());
    }
    if let Some(seed) = options.seed {
        problem.seed = seed;
    }
    problem.check_algorithm()?;
    let fmu = crate::Fmu::open(&problem.fmu)
        .map_err(|e| format!("{}: fmu {}: {e}", problem.file, problem.fmu.display()))?;
    let setup = problem::check::check(&problem, fmu.description())?;
    Ok((problem, setup))
}

fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs a problem file with the thread pool (or the external evaluator) and writes its files.
pub fn run_file(path: &Path, options: &Options) -> Result<Report, String> {
    let (problem, setup) = load_with(path, options)?;
    run_problem(&problem, setup, options)
}

/// Runs a checked problem.
pub fn run_problem(problem: &Problem, setup: Setup, options: &Options) -> Result<Report, String> {
    let setup = Arc::new(setup);
    let cache = Arc::new(InputCache::new(Arc::clone(&setup)));
    let threads = options
        .threads
        .or(problem.threads)
        .unwrap_or_else(default_threads);
    let started = std::time::Instant::now();
    let mut notes = Vec::new();
    let (records, status, workers) = match options.external_workers {
        Some(workers) => {
            let mut stdio = external::Stdio::new(Arc::clone(&setup), Arc::clone(&cache), workers)?;
            let result = run_study(problem, &setup, &mut stdio, options.progress);
            stdio.finish();
            (result.0, result.1, workers)
        }
        None => {
            let mut pool = ThreadPool::new(Arc::clone(&setup), Arc::clone(&cache), threads);
            let result = run_study(problem, &setup, &mut pool, options.progress);
            if pool
                .snapshot_rejected
                .load(std::sync::atomic::Ordering::Relaxed)
            {
                notes.push("snapshot reuse gave other measures than a reset run: every worker fell back to fmi2Reset".into());
            }
            (result.0, result.1, threads)
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let standard = records.first().cloned().ok_or("no evaluation was made")?;
    // The best feasible design, else the best of those that ran.
    let by_fitness = |a: &&Record, b: &&Record| a.score.fitness.total_cmp(&b.score.fitness);
    let best = records
        .iter()
        .filter(|r| r.feasible())
        .min_by(by_fitness)
        .or_else(|| records.iter().filter(|r| r.score.ok).min_by(by_fitness))
        .unwrap_or(&standard)
        .clone();
    let mut report = Report {
        problem: problem.clone(),
        records,
        best,
        standard,
        status,
        wall,
        threads: workers,
        files: Vec::new(),
        histories: None,
        notes,
    };
    write_files(&mut report, &setup, &cache, &options.out_dir)?;
    Ok(report)
}

fn run_study(
    problem: &Problem,
    setup: &Setup,
    evaluator: &mut dyn Evaluator,
    progress: bool,
) -> (Vec<Record>, String) {
    let space = space::Space::new(&problem.design, &setup.integer);
    let limit = search::limit(&problem.algorithm, space.dim());
    let mut study = Study::new(problem, space, &setup.standard, evaluator, limit, progress);
    let status = search::search(&mut study, &problem.algorithm, problem.seed);
    study.finish();
    (study.records, status)
}

/// Re-runs a case on the main thread recording `setup.record`.
pub fn record_case(
    setup: &Setup,
    cache: &InputCache,
    case: &Case,
) -> Result<crate::simulate::Table, String> {
    let mut worker = Worker::open(setup)?;
    let rows = cache.rows(case);
    let inputs = RunInputs {
        times: &cache.times,
        values: &rows,
    };
    let (outcome, table) = worker.evaluate(setup, &inputs, case, true);
    table.ok_or_else(|| format!("{}: {}", outcome.status.name(), outcome.message))
}

fn write_files(
    report: &mut Report,
    setup: &Setup,
    cache: &InputCache,
    dir: &Path,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let p = &report.problem;
    let name = &p.name;
    let csv = dir.join(format!("{name}_evaluations.csv"));
    output::write_evaluations(&csv, p, &report.records)?;
    report.files.push(csv);
    let summary = serde_json::json!({
        "status": report.status,
        "evaluations": report.records.len(),
        "feasible": report.records.iter().filter(|r| r.feasible()).count(),
        "failed": report.records.iter().filter(|r| !r.score.ok).count(),
        "wall_s": report.wall,
        "workers": report.threads,
        "seed": p.seed,
    });
    let json = dir.join(format!("{name}_best.json"));
    output::write_best(&json, p, &report.best, &report.standard, summary)?;
    report.files.push(json);
    let maximize = p.objective.sense == problem::Sense::Maximize;
    let png = dir.join(format!("{name}_convergence.png"));
    match plot::convergence(
        &png,
        &format!("{name}: {}", p.algorithm.method.name()),
        &report.records,
        "objective",
        maximize,
    ) {
        Ok(()) => report.files.push(png),
        Err(e) => report
            .notes
            .push(format!("convergence plot not drawn: {e}")),
    }
    let case = |r: &Record| Case {
        design: r.design.clone(),
        seed: r.seed,
    };
    let histories = record_case(setup, cache, &case(&report.standard))
        .and_then(|s| Ok((s, record_case(setup, cache, &case(&report.best))?)));
    match histories {
        Ok((standard, best)) => {
            let history_csv = dir.join(format!("{name}_best_history.csv"));
            best.write_csv(&history_csv).map_err(|e| e.to_string())?;
            report.files.push(history_csv);
            let columns: Vec<String> = setup.record.iter().map(|v| v.name.clone()).collect();
            let png = dir.join(format!("{name}_histories.png"));
            let title = format!("{name}: standard and best design");
            match plot::histories(
                &png,
                &title,
                &columns,
                &[("standard", &standard), ("best", &best)],
            ) {
                Ok(()) => report.files.push(png),
                Err(e) => report.notes.push(format!("time histories not drawn: {e}")),
            }
            report.histories = Some((standard, best));
        }
        Err(e) => report
            .notes
            .push(format!("time histories not recorded: {e}")),
    }
    Ok(())
}

/// An evaluator of a Rust function of the physical design (measures in the problem's
/// order): analytic problems, and tests of the algorithms without an FMU. Evaluates on the
/// calling thread.
pub struct FnEvaluator<F: FnMut(&[f64]) -> Result<Vec<f64>, String>>(pub F);

impl<F: FnMut(&[f64]) -> Result<Vec<f64>, String>> Evaluator for FnEvaluator<F> {
    fn workers(&self) -> usize {
        1
    }

    fn evaluate(
        &mut self,
        cases: &[Case],
        done: &mut dyn FnMut(usize, &worker::Outcome),
    ) -> Vec<worker::Outcome> {
        cases
            .iter()
            .enumerate()
            .map(|(k, case)| {
                let outcome = match (self.0)(&case.design) {
                    Ok(measures) => worker::Outcome {
                        measures,
                        status: worker::EvalStatus::Ok,
                        message: String::new(),
                        wall: 0.0,
                    },
                    Err(message) => worker::Outcome {
                        measures: Vec::new(),
                        status: worker::EvalStatus::Failed,
                        message,
                        wall: 0.0,
                    },
                };
                done(k, &outcome);
                outcome
            })
            .collect()
    }
}
