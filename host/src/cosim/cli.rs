//! `suspension-fmu cosim` (run an SSP system with the master) and `suspension-fmu ssp` (pack a
//! system description into an SSP file).

use super::master::{Algorithm, Experiment, Master};
use super::project::{Description, Packed, pack_systems};
use super::ssp::Ssp;
use super::system::Endpoint;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum AlgorithmArg {
    Jacobi,
    GaussSeidel,
}

/// Arguments of `suspension-fmu cosim`.
#[derive(Debug, clap::Args)]
pub struct CosimArgs {
    /// The SSP 1.0 file (zip with SystemStructure.ssd, the FMUs and the .ssv parameter sets).
    ssp: PathBuf,
    /// Stop time [s] (default: the SSD's DefaultExperiment, else 1).
    #[arg(long)]
    stop_time: Option<f64>,
    /// Communication step [s] (default: the SSD's fixed-step annotation, else 1e-3).
    #[arg(long)]
    step: Option<f64>,
    /// Gauss-Seidel steps the components in the SSD's order, each with the newest outputs;
    /// Jacobi steps all with the outputs of the communication point.
    #[arg(long, value_enum, default_value = "gauss-seidel")]
    algorithm: AlgorithmArg,
    /// A variable to record, `component.variable` (repeatable; default: every Real output).
    #[arg(long = "record")]
    record: Vec<String>,
    /// CSV file to write.
    #[arg(long, default_value = "cosim.csv")]
    out: PathBuf,
}

/// Arguments of `suspension-fmu ssp`.
#[derive(Debug, clap::Args)]
pub struct SspArgs {
    /// A system description (JSON, docs/system_format.md).
    description: PathBuf,
    /// Where the FMUs it names are (`<Model>.fmu`).
    #[arg(long, default_value = "fmu")]
    fmu_dir: PathBuf,
    /// The SSP file to write (default: `<fmu-dir>/<Name>.ssp`).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `cosim`: prints the rows written and where the time went.
pub fn cosim(args: CosimArgs) -> Result<(), String> {
    let ssp = Ssp::open(&args.ssp).map_err(|e| e.to_string())?;
    let record = args
        .record
        .iter()
        .map(|r| Endpoint::parse(r))
        .collect::<Result<Vec<_>, _>>()?;
    let master = Master::new(&ssp, &record).map_err(|e| e.to_string())?;
    let e = ssp.system.experiment;
    let experiment = Experiment {
        start: e.start_time.unwrap_or(0.0),
        stop: args.stop_time.or(e.stop_time).unwrap_or(1.0),
        step: args.step.or(e.step_size).unwrap_or(1e-3),
        algorithm: match args.algorithm {
            AlgorithmArg::Jacobi => Algorithm::Jacobi,
            AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
        },
    };
    let run = master.run(&experiment).map_err(|e| e.to_string())?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    run.table.write_csv(&args.out).map_err(|e| e.to_string())?;
    println!(
        "{} ({:?}, h = {} s): {} rows -> {}\n{}",
        ssp.system.name,
        experiment.algorithm,
        experiment.step,
        run.table.rows.len(),
        args.out.display(),
        run.timing
    );
    Ok(())
}

/// Runs `ssp`.
pub fn ssp(args: SspArgs) -> Result<(), String> {
    let text = std::fs::read_to_string(&args.description)
        .map_err(|e| format!("{}: {e}", args.description.display()))?;
    let description =
        Description::parse(&text).map_err(|e| format!("{}: {e}", args.description.display()))?;
    let out = args
        .out
        .unwrap_or_else(|| args.fmu_dir.join(format!("{}.ssp", description.name())));
    description.pack(&args.fmu_dir, &out)?;
    println!("wrote {}", out.display());
    Ok(())
}

/// The packer's part: every system of the project whose models this library has, into
/// `fmu_dir`, with a line for each.
pub fn pack_project_systems(fmu_dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for packed in pack_systems(fmu_dir)? {
        match packed {
            Packed::Written(path) => {
                println!("wrote {}", path.display());
                written.push(path);
            }
            Packed::MissingModel { system, model } => {
                println!("not written: {system}.ssp (this library has no model {model} yet)")
            }
        }
    }
    Ok(written)
}
