//! `suspension-fmu optimize`: the command line of the optimisation layer, and the main job's
//! Table 1 step.

use super::problem::Method;
use super::table1::{self, Table1Options};
use super::{Options, run_file};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct OptimizeArgs {
    /// The problem file (TOML or JSON; see problems/README.md).
    #[arg(required_unless_present = "table1")]
    pub problem: Option<PathBuf>,
    /// Run Table 1 of the semi-active car (problems/table1_comfort.toml and
    /// problems/table1_handling.toml) instead of one problem.
    #[arg(long)]
    pub table1: bool,
    /// Worker threads (default: the problem's `threads`, else every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Total evaluations (overrides the problem's budget; with --table1, of each optimisation).
    #[arg(long)]
    pub budget: Option<usize>,
    /// Random seed (overrides the problem's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Replace the problem's method: ga+nm, ga, nelder-mead, slsqp, cobyla, doe, monte-carlo.
    #[arg(long)]
    pub method: Option<String>,
    /// With --method doe: the number of Latin-hypercube designs.
    #[arg(long)]
    pub samples: Option<usize>,
    /// With --method monte-carlo: seeds as `1,2,5` or `1-50`.
    #[arg(long)]
    pub seeds: Option<String>,
    /// With --method monte-carlo: the parameter that takes the seeds (or `road.seed`).
    #[arg(long)]
    pub seed_variable: Option<String>,
    /// Directory of the result files.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// `threads` (default), or `stdio`: send the batches over stdout as JSON lines and read
    /// the outcomes from stdin (what the Dask campaign of python/suspension_fmu does).
    #[arg(long, default_value = "threads")]
    pub evaluator: String,
    /// With --evaluator stdio: how many workers the other side has (batch sizes follow it).
    #[arg(long, default_value_t = 2)]
    pub workers: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `1,2,5` or `1-50` (inclusive).
fn parse_seeds(text: &str) -> Result<Vec<f64>, String> {
    let bad = || format!("--seeds {text}: expected `1,2,5` or `1-50`");
    if let Some((a, b)) = text.split_once('-') {
        let (a, b): (u64, u64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        if a > b {
            return Err(bad());
        }
        return Ok((a..=b).map(|s| s as f64).collect());
    }
    text.split(',')
        .map(|s| s.trim().parse::<f64>().map_err(|_| bad()))
        .collect()
}

/// The Table 1 problem files.
fn table1_files() -> (PathBuf, PathBuf) {
    (
        PathBuf::from("problems/table1_comfort.toml"),
        PathBuf::from("problems/table1_handling.toml"),
    )
}

pub fn execute(args: &OptimizeArgs) -> Result<(), String> {
    let external_workers = match args.evaluator.as_str() {
        "threads" => None,
        "stdio" => Some(args.workers),
        other => {
            return Err(format!(
                "--evaluator {other}: expected `threads` or `stdio`"
            ));
        }
    };
    let options = Options {
        threads: args.threads,
        budget: args.budget,
        seed: args.seed,
        out_dir: args.out.clone(),
        // The bar draws on stderr; with --evaluator stdio the summary goes there too.
        progress: !args.quiet,
        method: args.method.as_deref().map(Method::parse).transpose()?,
        samples: args.samples,
        seeds: args.seeds.as_deref().map(parse_seeds).transpose()?,
        seed_variable: args.seed_variable.clone(),
        external_workers,
    };
    if args.table1 {
        let (comfort, handling) = table1_files();
        let result = table1::run(&Table1Options {
            comfort,
            handling,
            comfort_budget: args.budget,
            handling_budget: args.budget,
            run: options,
        })?;
        print!("{}", result.text);
        return Ok(());
    }
    let path = args.problem.as_ref().ok_or("no problem file")?;
    let report = run_file(path, &options)?;
    if external_workers.is_some() {
        eprint!("{}", report.summary());
    } else {
        print!("{}", report.summary());
    }
    Ok(())
}

/// Evaluations of the comfort and the handling optimisation in the main job: with a
/// 12 s run of about 0.3 s, about 50 s of the 2 minutes on 2 cores.
pub const MAIN_JOB_BUDGET: (usize, usize) = (200, 100);

/// The main job's Table 1 step (skipped, with a note, when the SemiActiveCar FMU was not packed).
pub fn main_job_table1(budget: Option<usize>) -> Result<(), String> {
    let (comfort, handling) = table1_files();
    if !table1::available(&comfort) {
        println!(
            "Table 1 skipped: {} names an FMU that was not packed (fmu/SemiActiveCar.fmu)",
            comfort.display()
        );
        return Ok(());
    }
    let result = table1::run(&Table1Options {
        comfort,
        handling,
        comfort_budget: Some(budget.unwrap_or(MAIN_JOB_BUDGET.0)),
        handling_budget: Some(budget.unwrap_or(MAIN_JOB_BUDGET.1)),
        run: Options::default(),
    })?;
    print!("{}", result.text);
    for file in &result.files {
        println!("wrote {}", file.display());
    }
    Ok(())
}
