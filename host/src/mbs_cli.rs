//! `suspension-fmu mbs ...`: simulate a mechanism file and write a CSV.
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use suspension_fmu::mbs::body::rxyz_angles;
use suspension_fmu::mbs::file::MechanismFile;
use suspension_fmu::mbs::system::System;

/// Subcommands of `suspension-fmu mbs`.
#[derive(Debug, clap::Subcommand)]
pub enum MbsCommand {
    /// Simulate a mechanism file and write a CSV of coordinates, velocities, constraint violation and reactions.
    Run {
        /// Mechanism file (JSON).
        file: PathBuf,
        /// End time [s].
        #[arg(long, default_value_t = 1.0)]
        t_end: f64,
        /// Output interval [s].
        #[arg(long, default_value_t = 1e-3)]
        dt: f64,
        /// CSV file to write.
        #[arg(long, default_value = "out.csv")]
        out: PathBuf,
    },
}

/// Runs one `mbs` subcommand.
pub fn execute(command: MbsCommand) -> Result<(), String> {
    match command {
        MbsCommand::Run {
            file,
            t_end,
            dt,
            out,
        } => {
            if !(dt > 0.0 && t_end >= 0.0) {
                return Err(format!(
                    "need --dt > 0 and --t-end >= 0 (got dt = {dt}, t_end = {t_end})"
                ));
            }
            let mechanism = MechanismFile::load(&file).map_err(|e| e.to_string())?;
            let mut system = mechanism
                .build_system_with(&suspension_fmu::vehicle::extensions())
                .map_err(|e| format!("{}: {e}", file.display()))?;
            let io = |e: std::io::Error| format!("{}: {e}", out.display());
            let mut w = BufWriter::new(std::fs::File::create(&out).map_err(io)?);
            writeln!(w, "{}", header(&system).join(",")).map_err(io)?;
            let steps = (t_end / dt).round() as usize;
            let mut row = Vec::new();
            // Drawn only on a terminal; a pipe or CI log stays clean.
            let progress = indicatif::ProgressBar::new(steps as u64);
            for k in 0..=steps {
                progress.set_position(k as u64);
                if k > 0 {
                    system
                        .advance(dt, mechanism.solver.max_step)
                        .map_err(|e| e.to_string())?;
                }
                system.evaluate_dynamics();
                record(&system, &mut row);
                let line: Vec<String> = row.iter().map(|x| format!("{x:.10e}")).collect();
                writeln!(w, "{}", line.join(",")).map_err(io)?;
            }
            progress.finish_and_clear();
            w.flush().map_err(io)
        }
    }
}

const BODY_COLUMNS: [&str; 15] = [
    "x", "y", "z", "rx", "ry", "rz", "vx", "vy", "vz", "wx", "wy", "wz", "rx_dot", "ry_dot",
    "rz_dot",
];
const REACTION_COLUMNS: [&str; 12] = [
    "f1x", "f1y", "f1z", "t1x", "t1y", "t1z", "f2x", "f2y", "f2z", "t2x", "t2y", "t2z",
];

/// CSV columns: time; per body position, Rxyz angles, velocity, global angular velocity and Rxyz angle
/// rates; constraint violation; per joint the reaction on both bodies; per force element its measure.
fn header(system: &System) -> Vec<String> {
    let mut h = vec!["time".to_string()];
    for b in system.bodies() {
        h.extend(BODY_COLUMNS.iter().map(|c| format!("{}.{c}", b.name)));
    }
    h.push("violation_position".to_string());
    h.push("violation_velocity".to_string());
    for j in system.joints() {
        h.extend(REACTION_COLUMNS.iter().map(|c| format!("{}.{c}", j.name)));
    }
    for (i, f) in system.force_elements().iter().enumerate() {
        if system.measure(i).is_some() {
            h.extend(
                ["coordinate", "rate", "force"]
                    .iter()
                    .map(|c| format!("{}.{c}", f.name())),
            );
        }
    }
    h
}

fn record(system: &System, row: &mut Vec<f64>) {
    row.clear();
    row.push(system.time());
    for s in system.states().as_slice() {
        let angles = rxyz_angles(s.rotation());
        let rates = suspension_fmu::mbs::body::rxyz_rates(&angles, &s.angular_velocity());
        for v in [
            s.position(),
            angles,
            s.velocity(),
            s.angular_velocity(),
            rates,
        ] {
            row.extend(v.iter());
        }
    }
    let (p, v) = system.violation();
    row.extend([p, v]);
    for j in 0..system.joints().len() {
        let r = system.joint_reaction(j);
        for v in [r.force1, r.torque1, r.force2, r.torque2] {
            row.extend(v.iter());
        }
    }
    for i in 0..system.force_elements().len() {
        if let Some(m) = system.measure(i) {
            row.extend([m.coordinate, m.rate, m.force]);
        }
    }
}
