//! Command-line entry point.
//!
//! - `suspension-fmu` (no arguments): the main job on embedded defaults: packs every FMU into
//!   `fmu/` and runs each one through the Rust FMI host with its default experiment and
//!   start values, writing `results/<Model>.csv`.
//! - `suspension-fmu pack`: writes `fmu/<Model>.fmu` for every model and `fmu/<System>.ssp`
//!   for every system of `systems/` whose models the library has.
//! - `suspension-fmu cosim <file.ssp>`: runs an SSP system with the co-simulation master.
//! - `suspension-fmu ssp <system.json>`: packs a system description into an SSP file.
//! - `suspension-fmu mbs run <file>`: simulates a mechanism file.
//! - `suspension-fmu optimize <problem.toml>`: optimises FMU parameters (see `problems/`).
//!
//! The main job also runs Table 1 of Optimization of mechatronic systems: application to a
//! modern car equipped with a semi-active suspension when `fmu/SemiActiveCar.fmu` exists,
//! with a small budget (`--budget` for longer runs).
#![deny(unsafe_code)]

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "suspension-fmu",
    version,
    about = "FMI 2.0 Co-Simulation FMUs of vehicle suspension models"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Main job: evaluations of each Table 1 optimisation (default: a budget that keeps the
    /// main job under 2 minutes on 2 cores).
    #[arg(long)]
    budget: Option<usize>,
}

#[derive(Subcommand)]
enum Command {
    /// Write fmu/<Model>.fmu for every model.
    Pack {
        /// Directory for the FMUs.
        #[arg(long, default_value = "fmu")]
        out: PathBuf,
        /// The shared library to ship (default: the one built next to this executable).
        #[arg(long)]
        library: Option<PathBuf>,
    },
    /// Simulate any FMI 2.0 Co-Simulation FMU through the Rust host and write its outputs as CSV.
    Run {
        /// The .fmu file.
        fmu: PathBuf,
        /// Stop time [s] (default: the FMU's default experiment).
        #[arg(long)]
        stop_time: Option<f64>,
        /// Communication step [s] (default: the FMU's default experiment, else 1e-3).
        #[arg(long)]
        step: Option<f64>,
        /// Start value of a parameter or input, `name=value` (repeatable).
        #[arg(long = "set", value_parser = parse_start_value)]
        start_values: Vec<(String, f64)>,
        /// Input CSV: header `time,<input>,...`; each input holds its row's value from that
        /// time on (zero-order hold at the communication points).
        #[arg(long)]
        input: Option<PathBuf>,
        /// CSV file to write.
        #[arg(long, default_value = "out.csv")]
        out: PathBuf,
    },
    /// Run an SSP 1.0 system of FMUs with the co-simulation master (fixed step, Jacobi or
    /// Gauss-Seidel) and write the recorded variables as CSV.
    Cosim(suspension_fmu_host::cosim::cli::CosimArgs),
    /// Pack a system description (JSON) and the FMUs it names into an SSP 1.0 file.
    Ssp(suspension_fmu_host::cosim::cli::SspArgs),
    /// Optimise FMU parameters: GA + Nelder-Mead, SLSQP, COBYLA, DOE or Monte-Carlo over any
    /// FMU, by variable names (problem file format: problems/README.md).
    Optimize(suspension_fmu_host::optimize::cli::OptimizeArgs),
    /// Multibody engine: simulate mechanism files.
    Mbs {
        #[command(subcommand)]
        command: suspension_fmu_host::mbs_cli::MbsCommand,
    },
}

fn library(path: Option<PathBuf>) -> Result<PathBuf, String> {
    path.map_or_else(suspension_fmu_host::pack::library_next_to_executable, Ok)
}

fn pack(out: &std::path::Path, library_path: Option<PathBuf>) -> Result<Vec<PathBuf>, String> {
    let written = suspension_fmu_host::pack::pack_all(&library(library_path)?, out)?;
    for path in &written {
        println!("wrote {}", path.display());
    }
    suspension_fmu_host::cosim::cli::pack_project_systems(out)?;
    Ok(written)
}

/// Simulates one FMI 2.0 CS FMU (ours or anyone's) through the Rust host: default experiment
/// unless overridden, start values `name=value`, no inputs; writes time and every output.
/// What one `run` did: rows written, wall time in fmi2DoStep and in the whole simulation.
struct RunReport {
    rows: usize,
    in_do_step: std::time::Duration,
    total: std::time::Duration,
}

fn run_fmu(
    path: &std::path::Path,
    stop: Option<f64>,
    step: Option<f64>,
    start_values: &[(String, f64)],
    input: Option<&std::path::Path>,
    csv: &std::path::Path,
) -> Result<RunReport, String> {
    use suspension_fmu::model_description::Causality;
    use suspension_fmu_host::{Fmu, InputTable, Inputs, SimulationSpec, simulate_timed};
    let fmu = Fmu::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let md = fmu.description();
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let outputs: Vec<&str> = md
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.name.as_str())
        .collect();
    let start_values: Vec<(&str, f64)> =
        start_values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let table_input = input
        .map(InputTable::read_csv)
        .transpose()
        .map_err(|e| e.to_string())?;
    let spec = SimulationSpec {
        start: experiment.start_time.unwrap_or(0.0),
        stop: stop.or(experiment.stop_time).unwrap_or(1.0),
        step: step.or(experiment.step_size).unwrap_or(1e-3),
        start_values: &start_values,
        inputs: table_input.as_ref().map_or(Inputs::None, Inputs::Table),
        outputs: &outputs,
    };
    let started = std::time::Instant::now();
    let (table, in_do_step) =
        simulate_timed(&fmu, &spec).map_err(|e| format!("{}: {e}", path.display()))?;
    let total = started.elapsed();
    if let Some(dir) = csv.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    table
        .write_csv(csv)
        .map_err(|e| format!("{}: {e}", csv.display()))?;
    Ok(RunReport {
        rows: table.rows.len(),
        in_do_step,
        total,
    })
}

/// The main job's second half: every packed FMU with its default experiment, into
/// `results/<Model>.csv`.
fn run_defaults(fmus: &[PathBuf], out_dir: &std::path::Path) -> Result<(), String> {
    let progress = indicatif::ProgressBar::new(fmus.len() as u64);
    for path in fmus {
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("model");
        let csv = out_dir.join(format!("{name}.csv"));
        let report = run_fmu(path, None, None, &[], None, &csv)?;
        progress.suspend(|| println!("ran {name}: {} rows -> {}", report.rows, csv.display()));
        progress.inc(1);
    }
    progress.finish_and_clear();
    Ok(())
}

fn parse_start_value(text: &str) -> Result<(String, f64), String> {
    suspension_fmu_host::mbs_cli::assignment(text)
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Pack { out, library }) => pack(&out, library).map(drop),
        Some(Command::Run {
            fmu,
            stop_time,
            step,
            start_values,
            input,
            out,
        }) => run_fmu(&fmu, stop_time, step, &start_values, input.as_deref(), &out).map(|r| {
            println!(
                "{} rows -> {}; wall time {:.6} s, of which {:.6} s inside fmi2DoStep ({:.3} us per step)",
                r.rows,
                out.display(),
                r.total.as_secs_f64(),
                r.in_do_step.as_secs_f64(),
                1e6 * r.in_do_step.as_secs_f64() / r.rows.saturating_sub(1).max(1) as f64
            )
        }),
        Some(Command::Cosim(args)) => suspension_fmu_host::cosim::cli::cosim(args),
        Some(Command::Ssp(args)) => suspension_fmu_host::cosim::cli::ssp(args),
        Some(Command::Mbs { command }) => suspension_fmu_host::mbs_cli::execute(command),
        Some(Command::Optimize(args)) => suspension_fmu_host::optimize::cli::execute(&args),
        None => pack(std::path::Path::new("fmu"), None)
            .and_then(|fmus| run_defaults(&fmus, std::path::Path::new("results")))
            .and_then(|()| suspension_fmu_host::optimize::cli::main_job_table1(cli.budget)),
    };
    if let Err(message) = result {
        eprintln!("error: {message}");
        std::process::exit(1);
    }
}
