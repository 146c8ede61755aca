//! Table 1 of Optimization of mechatronic systems: application to a modern car equipped with
//! a semi-active suspension, on the `SemiActiveCar` FMU: the car without controller (passive
//! dampers at `i_passive`), with the standard controller (the FMU's default parameters), and
//! with the controller optimised by GA + Nelder-Mead for comfort (`f_comfort`, minimised
//! under the handling and travel restrictions of `problems/table1_comfort.toml`) and for
//! handling (`f_handling`, maximised, `problems/table1_handling.toml`).
//!
//! Writes `results/table1.csv` (`configuration,comfort_rms,handling_pct`), the evaluations
//! and best designs of both optimisations, `results/table1_seeds.csv` (the four
//! configurations on road seeds the optimisation did not see) and the figures
//! `table1_comfort.png` (the body-corner accelerations of the four configurations over the
//! run, like the paper's Fig. 7), `table1_handling.png` (each wheel's dynamic-to-static ground
//! force ratio, like its Fig. 9), `table1_bars.png`, and each configuration's time histories
//! as `table1_<configuration>_history.csv`.

use super::pool::{Evaluator, InputCache, ThreadPool};
use super::problem::check::{Setup, VarRef};
use super::worker::{Case, EvalStatus};
use super::{Options, plot, record_case, run_problem};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use suspension_fmu::model_description::VariableType;

/// The outputs Table 1 reads (final values) and the figures draw.
const COMFORT: &str = "f_comfort";
const HANDLING: &str = "f_handling";
/// The paper's Fig. 7: the vertical accelerations of the four body corners (and the running
/// comfort measure).
const FIG7: [&str; 5] = [
    "a_body_FL",
    "a_body_FR",
    "a_body_RL",
    "a_body_RR",
    "f_comfort",
];
/// The paper's Fig. 9: the ratio of each wheel's dynamic to static ground force (derived from
/// these tyre forces, the static one being the force at the start: the car starts in static
/// equilibrium) and the running handling measure.
const FIG9: [&str; 5] = [
    "F_tyre_FL",
    "F_tyre_FR",
    "F_tyre_RL",
    "F_tyre_RR",
    "f_handling",
];
/// Road seeds for the check on roads the optimisation did not see.
const UNSEEN_SEEDS: [f64; 4] = [11.0, 12.0, 13.0, 14.0];

pub struct Table1Options {
    pub comfort: PathBuf,
    pub handling: PathBuf,
    /// Evaluations of each optimisation (None: the problem files' own).
    pub comfort_budget: Option<usize>,
    pub handling_budget: Option<usize>,
    pub run: Options,
}

/// One row of Table 1.
#[derive(Clone, Debug)]
pub struct Row {
    pub configuration: &'static str,
    pub design: Vec<f64>,
    pub comfort: f64,
    pub handling: f64,
}

pub struct Table1 {
    pub rows: Vec<Row>,
    /// Per configuration: mean comfort and handling over the unseen seeds.
    pub unseen: Vec<(f64, f64)>,
    pub text: String,
    pub files: Vec<PathBuf>,
    pub wall: f64,
}

fn var_of(fmu: &crate::Fmu, name: &str) -> Result<VarRef, String> {
    let v = fmu
        .variable(name)
        .ok_or_else(|| format!("{}: no variable `{name}`", fmu.archive().display()))?;
    Ok(VarRef {
        name: name.to_string(),
        vr: v.value_reference,
        kind: v.variable_type,
    })
}

/// The comfort problem's setup measuring comfort and handling (and recording the figures'
/// outputs), with `controller_mode` set to `mode`.
fn table_setup(base: &Setup, fmu: &crate::Fmu, mode: f64) -> Result<Setup, String> {
    let mut setup = base.clone();
    let final_of = |name: &str| var_of(fmu, name).map(|v| (v, super::problem::Aggregate::Final));
    setup.measures = vec![final_of(COMFORT)?, final_of(HANDLING)?];
    setup.record = FIG7
        .iter()
        .chain(&FIG9)
        .map(|n| var_of(fmu, n))
        .collect::<Result<_, _>>()?;
    setup.fixed.retain(|(v, _)| v.name != "controller_mode");
    let mode_var = var_of(fmu, "controller_mode")?;
    if mode_var.kind == VariableType::String {
        return Err("controller_mode is a String".into());
    }
    setup.fixed.push((mode_var, mode));
    setup.seed_target = Some(super::problem::check::SeedTarget::Parameter(var_of(
        fmu,
        "road_seed",
    )?));
    Ok(setup)
}

/// Runs the experiment; the FMU is the comfort problem's.
pub fn run(options: &Table1Options) -> Result<Table1, String> {
    let started = std::time::Instant::now();
    let (mut comfort_problem, comfort_setup) = super::load(&options.comfort)?;
    let (mut handling_problem, handling_setup) = super::load(&options.handling)?;
    if comfort_problem
        .design
        .iter()
        .map(|d| &d.name)
        .ne(handling_problem.design.iter().map(|d| &d.name))
    {
        return Err("the comfort and handling problems must have the same design variables".into());
    }
    comfort_problem.algorithm.budget = options.comfort_budget.or(comfort_problem.algorithm.budget);
    handling_problem.algorithm.budget = options
        .handling_budget
        .or(handling_problem.algorithm.budget);
    let fmu = crate::Fmu::open(&comfort_setup.fmu).map_err(|e| e.to_string())?;
    let dir = &options.run.out_dir;
    let mut files = Vec::new();
    let comfort = run_problem(&comfort_problem, comfort_setup.clone(), &options.run)?;
    let handling = run_problem(&handling_problem, handling_setup, &options.run)?;
    files.extend(comfort.files.iter().cloned());
    files.extend(handling.files.iter().cloned());
    let configurations: [(&'static str, f64, Vec<f64>); 4] = [
        ("passive", 0.0, comfort_setup.standard.clone()),
        ("standard", 1.0, comfort_setup.standard.clone()),
        ("optimised_comfort", 1.0, comfort.best.design.clone()),
        ("optimised_handling", 1.0, handling.best.design.clone()),
    ];
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let threads = options.run.threads.unwrap_or_else(super::default_threads);
    let mut rows = Vec::new();
    let mut unseen = Vec::new();
    let mut histories = Vec::new();
    for (configuration, mode, design) in configurations {
        let setup = Arc::new(table_setup(&comfort_setup, &fmu, mode)?);
        let cache = Arc::new(InputCache::new(Arc::clone(&setup)));
        let mut cases = vec![Case {
            design: design.clone(),
            seed: None,
        }];
        cases.extend(UNSEEN_SEEDS.iter().map(|&s| Case {
            design: design.clone(),
            seed: Some(s),
        }));
        let mut pool = ThreadPool::new(Arc::clone(&setup), Arc::clone(&cache), threads);
        let outcomes = pool.evaluate(&cases, &mut |_, _| {});
        if let Some(bad) = outcomes.iter().find(|o| o.status != EvalStatus::Ok) {
            return Err(format!(
                "{configuration}: {} ({})",
                bad.message,
                bad.status.name()
            ));
        }
        let mean = |k: usize| {
            outcomes[1..].iter().map(|o| o.measures[k]).sum::<f64>() / UNSEEN_SEEDS.len() as f64
        };
        unseen.push((mean(0), mean(1)));
        rows.push(Row {
            configuration,
            design: design.clone(),
            comfort: outcomes[0].measures[0],
            handling: outcomes[0].measures[1],
        });
        let mut history = record_case(&setup, &cache, &cases[0])?;
        add_force_ratios(&mut history)?;
        let csv = dir.join(format!("table1_{configuration}_history.csv"));
        history.write_csv(&csv).map_err(|e| e.to_string())?;
        files.push(csv);
        histories.push((configuration, history));
    }
    let csv = dir.join("table1.csv");
    let mut text = String::from("configuration,comfort_rms,handling_pct\n");
    for r in &rows {
        text.push_str(&format!(
            "{},{:?},{:?}\n",
            r.configuration, r.comfort, r.handling
        ));
    }
    std::fs::write(&csv, text).map_err(|e| format!("{}: {e}", csv.display()))?;
    files.push(csv);
    let seeds_csv = dir.join("table1_seeds.csv");
    let mut text = String::from("configuration,seeds,comfort_rms_mean,handling_pct_mean\n");
    let seeds: Vec<String> = UNSEEN_SEEDS.iter().map(|s| s.to_string()).collect();
    for (r, (c, h)) in rows.iter().zip(&unseen) {
        text.push_str(&format!(
            "{},{},{c:?},{h:?}\n",
            r.configuration,
            seeds.join(" ")
        ));
    }
    std::fs::write(&seeds_csv, text).map_err(|e| format!("{}: {e}", seeds_csv.display()))?;
    files.push(seeds_csv);
    let runs: Vec<(&str, &crate::simulate::Table)> =
        histories.iter().map(|(c, t)| (*c, t)).collect();
    for (file, title, columns) in [
        (
            "table1_comfort.png",
            "Comfort: passive, standard and optimised controllers",
            &FIG7[..],
        ),
        (
            "table1_handling.png",
            "Handling: passive, standard and optimised controllers",
            &FIG9[..],
        ),
    ] {
        let path = dir.join(file);
        let columns: Vec<String> = columns
            .iter()
            .map(|s| match s.strip_prefix("F_tyre_") {
                Some(corner) => ratio_column(corner),
                None => s.to_string(),
            })
            .collect();
        plot::histories(&path, title, &columns, &runs)?;
        files.push(path);
    }
    let labels: Vec<&str> = rows.iter().map(|r| r.configuration).collect();
    let bars = dir.join("table1_bars.png");
    let comfort_values: Vec<f64> = rows.iter().map(|r| r.comfort).collect();
    plot::bars(
        &bars,
        "Table 1: comfort RMS acceleration",
        "comfort RMS [m/s2]",
        &labels,
        &comfort_values,
    )?;
    files.push(bars);
    let text = format_table(&rows, &unseen, comfort.wall, handling.wall);
    Ok(Table1 {
        rows,
        unseen,
        text,
        files,
        wall: started.elapsed().as_secs_f64(),
    })
}

/// The name of the derived column of a wheel's dynamic-to-static ground force ratio.
fn ratio_column(corner: &str) -> String {
    format!("F_dynamic/F_static_{corner} [%]")
}

/// Appends, per wheel, 100 F_tyre(t) / F_tyre(0) (the static force: the run starts in static
/// equilibrium), the quantity of the paper's eq. 7 and Fig. 9.
fn add_force_ratios(table: &mut crate::simulate::Table) -> Result<(), String> {
    let mut forces = Vec::new();
    for name in &FIG9[..4] {
        let index = table
            .columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| format!("the recorded history has no `{name}`"))?;
        let initial = table.rows.first().map_or(f64::NAN, |r| r[index]);
        if initial.is_nan() || initial <= 0.0 {
            return Err(format!(
                "{name} at the start is {initial} N, not a static load"
            ));
        }
        forces.push((index, initial));
        table.columns.push(ratio_column(&name["F_tyre_".len()..]));
    }
    for row in &mut table.rows {
        for &(index, initial) in &forces {
            row.push(100.0 * row[index] / initial);
        }
    }
    Ok(())
}

/// The table as printed.
pub fn format_table(
    rows: &[Row],
    unseen: &[(f64, f64)],
    comfort_wall: f64,
    handling_wall: f64,
) -> String {
    let names = [
        "without controller",
        "with standard controller",
        "optimised for comfort",
        "optimised for handling",
    ];
    let mut text = format!(
        "Table 1 (Optimization of mechatronic systems: application to a modern car equipped with a semi-active suspension)\n{:28} {:>14} {:>14}   {:>14} {:>14}\n",
        "", "comfort [m/s2]", "handling [%]", "unseen comfort", "unseen handl."
    );
    for ((r, name), (c, h)) in rows.iter().zip(names).zip(unseen) {
        text.push_str(&format!(
            "{name:28} {:>14.4} {:>14.2}   {c:>14.4} {h:>14.2}\n",
            r.comfort, r.handling
        ));
    }
    if let [passive, standard, comfort, ..] = rows {
        text.push_str(&format!(
            "comfort gain of the optimised controller: {:.1} % over passive, {:.1} % over standard (optimisations: {comfort_wall:.1} s and {handling_wall:.1} s)\n",
            100.0 * (1.0 - comfort.comfort / passive.comfort),
            100.0 * (1.0 - comfort.comfort / standard.comfort),
        ));
    }
    text
}

/// Whether the experiment's FMU exists (the main job skips Table 1 without it).
pub fn available(comfort: &Path) -> bool {
    super::problem::Problem::read(comfort).is_ok_and(|p| p.fmu.is_file())
}
