//! `suspension-fmu mbs ...`: simulate a mechanism file and write a CSV.
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use suspension_fmu::mbs::body::rxyz_angles;
use suspension_fmu::mbs::file::MechanismFile;
use suspension_fmu::mbs::system::System;

/// Subcommands of `suspension-fmu mbs`.
#[derive(Debug, clap::Subcommand)]
pub enum MbsCommand {
    /// Simulate a mechanism file and write a CSV of coordinates, velocities, constraint violation
    /// and reactions (optionally joint marker points, accelerations and energies). The integration
    /// step is the file's `solver.max_step` (change it with `--set solver.max_step=...`); the
    /// output interval only decides which instants are written.
    Run {
        /// Mechanism file (JSON, see docs/mechanism_format.md).
        file: PathBuf,
        /// End time [s]; the last row is written exactly there (the last output interval may be
        /// shorter).
        #[arg(long, default_value_t = 1.0)]
        t_end: f64,
        /// Time between CSV rows [s] (not the integration step).
        #[arg(long, default_value_t = 1e-3)]
        output_interval: f64,
        /// PATH=VALUE, repeatable: a file setting (`solver.max_step`, `initial.assemble`,
        /// `initial.static_equilibrium`) or a named parameter `<name>.<field>` (e.g.
        /// `spring.stiffness`, `chassis_quarter.mass`), set before the initial conditions.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Also write the global position of every joint's two marker points.
        #[arg(long)]
        markers: bool,
        /// Also write every body's linear and angular acceleration.
        #[arg(long)]
        accelerations: bool,
        /// Also write the kinetic, potential and total energy.
        #[arg(long)]
        energy: bool,
        /// CSV file to write.
        #[arg(long, default_value = "out.csv")]
        out: PathBuf,
    },
}

/// Optional column groups of the CSV.
#[derive(Debug, Clone, Copy)]
struct Columns {
    markers: bool,
    accelerations: bool,
    energy: bool,
}

/// Parses `PATH=VALUE` of a `--set` (`true`/`false` stand for 1 and 0).
pub fn assignment(text: &str) -> Result<(String, f64), String> {
    let (path, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set {text}: expected PATH=VALUE"))?;
    let value = match value.trim() {
        "true" => 1.0,
        "false" => 0.0,
        v => v
            .parse()
            .map_err(|_| format!("--set {text}: \"{v}\" is not a number"))?,
    };
    Ok((path.trim().to_string(), value))
}

/// The output instants: every multiple of `interval` below `t_end`, then `t_end` itself.
fn output_times(t_end: f64, interval: f64) -> Vec<f64> {
    let n = ((t_end / interval) * (1.0 - 1e-12)).ceil().max(0.0) as usize;
    let mut times: Vec<f64> = (0..n).map(|k| k as f64 * interval).collect();
    times.push(t_end);
    times
}

/// Runs one `mbs` subcommand; mechanism files may use the vehicle layer's element and signal
/// types (tyre, CVSA damper, ...).
pub fn execute(command: MbsCommand) -> Result<(), String> {
    match command {
        MbsCommand::Run {
            file,
            t_end,
            output_interval,
            set,
            markers,
            accelerations,
            energy,
            out,
        } => {
            if !(output_interval > 0.0 && output_interval.is_finite()) {
                return Err(format!(
                    "--output-interval must be positive, got {output_interval}"
                ));
            }
            if !(t_end >= 0.0 && t_end.is_finite()) {
                return Err(format!("--t-end must be zero or positive, got {t_end}"));
            }
            let columns = Columns {
                markers,
                accelerations,
                energy,
            };
            let at = |e: String| format!("{}: {e}", file.display());
            let mut mechanism = MechanismFile::load(&file).map_err(|e| e.to_string())?;
            let mut parameters = Vec::new();
            for text in &set {
                let (path, value) = assignment(text)?;
                if !mechanism
                    .set(&path, value)
                    .map_err(|e| format!("--set {text}: {e}"))?
                {
                    parameters.push((text, path, value));
                }
            }
            let model = mechanism
                .build_model_with(&suspension_fmu::vehicle::extensions())
                .map_err(|e| at(e.to_string()))?;
            let mut system = System::new(model).map_err(|e| at(e.to_string()))?;
            for (text, path, value) in parameters {
                system
                    .set_parameter_path(&path, value)
                    .map_err(|e| format!("--set {text}: {e}"))?;
            }
            mechanism
                .initialize(&mut system)
                .map_err(|e| at(e.to_string()))?;
            let io = |e: std::io::Error| format!("{}: {e}", out.display());
            let mut w = BufWriter::new(std::fs::File::create(&out).map_err(io)?);
            writeln!(w, "{}", header(&system, columns).join(",")).map_err(io)?;
            let times = output_times(t_end, output_interval);
            let max_step = mechanism.solver.max_step;
            let mut row = Vec::new();
            let mut stepping = std::time::Duration::ZERO;
            // Drawn only on a terminal; a pipe or CI log stays clean.
            let progress = indicatif::ProgressBar::new(times.len() as u64);
            for (k, &t) in times.iter().enumerate() {
                progress.set_position(k as u64);
                if k > 0 {
                    let start = std::time::Instant::now();
                    system
                        .advance(t - system.time(), max_step)
                        .map_err(|e| e.to_string())?;
                    stepping += start.elapsed();
                    system.set_time(t);
                }
                system.evaluate_dynamics();
                record(&system, columns, &mut row);
                let line: Vec<String> = row.iter().map(|x| format!("{x:.10e}")).collect();
                writeln!(w, "{}", line.join(",")).map_err(io)?;
            }
            progress.finish_and_clear();
            w.flush().map_err(io)?;
            let steps: usize = times
                .windows(2)
                .map(|p| (((p[1] - p[0]) / max_step) - 1e-9).ceil().max(1.0) as usize)
                .sum();
            println!(
                "{} rows -> {}; {steps} steps of at most {max_step} s in {:.6} s ({:.3} us per step)",
                times.len(),
                out.display(),
                stepping.as_secs_f64(),
                1e6 * stepping.as_secs_f64() / steps.max(1) as f64
            );
            Ok(())
        }
    }
}

const BODY_COLUMNS: [&str; 15] = [
    "x", "y", "z", "rx", "ry", "rz", "vx", "vy", "vz", "wx", "wy", "wz", "rx_dot", "ry_dot",
    "rz_dot",
];
const ACCELERATION_COLUMNS: [&str; 6] = ["ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z"];
const REACTION_COLUMNS: [&str; 12] = [
    "f1x", "f1y", "f1z", "t1x", "t1y", "t1z", "f2x", "f2y", "f2z", "t2x", "t2y", "t2z",
];
const MARKER_COLUMNS: [&str; 6] = ["p1x", "p1y", "p1z", "p2x", "p2y", "p2z"];

/// CSV columns: time; per body position, Rxyz angles, velocity, global angular velocity and Rxyz
/// angle rates (and accelerations); constraint violation; per joint the reaction on both bodies
/// (and both marker points); per force element its measure; (the energies).
fn header(system: &System, columns: Columns) -> Vec<String> {
    let mut h = vec!["time".to_string()];
    for b in system.bodies() {
        h.extend(BODY_COLUMNS.iter().map(|c| format!("{}.{c}", b.name)));
        if columns.accelerations {
            h.extend(
                ACCELERATION_COLUMNS
                    .iter()
                    .map(|c| format!("{}.{c}", b.name)),
            );
        }
    }
    h.push("violation_position".to_string());
    h.push("violation_velocity".to_string());
    for j in system.joints() {
        h.extend(REACTION_COLUMNS.iter().map(|c| format!("{}.{c}", j.name)));
        if columns.markers {
            h.extend(MARKER_COLUMNS.iter().map(|c| format!("{}.{c}", j.name)));
        }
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
    if columns.energy {
        h.extend(["energy_kinetic", "energy_potential", "energy_total"].map(String::from));
    }
    h
}

fn record(system: &System, columns: Columns, row: &mut Vec<f64>) {
    row.clear();
    row.push(system.time());
    for (i, s) in system.states().as_slice().iter().enumerate() {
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
        if columns.accelerations {
            for v in system.acceleration(i) {
                row.extend(v.iter());
            }
        }
    }
    let (p, v) = system.violation();
    row.extend([p, v]);
    for (j, joint) in system.joints().iter().enumerate() {
        let r = system.joint_reaction(j);
        for v in [r.force1, r.torque1, r.force2, r.torque2] {
            row.extend(v.iter());
        }
        if columns.markers {
            for m in [&joint.marker1, &joint.marker2] {
                row.extend(system.states().marker_position(m).iter());
            }
        }
    }
    for i in 0..system.force_elements().len() {
        if let Some(m) = system.measure(i) {
            row.extend([m.coordinate, m.rate, m.force]);
        }
    }
    if columns.energy {
        let (kinetic, potential) = (system.kinetic_energy(), system.potential_energy());
        row.extend([kinetic, potential, kinetic + potential]);
    }
}

#[cfg(test)]
mod tests {
    use super::output_times;

    #[test]
    fn output_ends_exactly_at_the_end_time() {
        assert_eq!(
            output_times(0.03, 0.007),
            [0.0, 0.007, 0.014, 0.021, 0.028, 0.03]
        );
        let t = output_times(1.0, 0.1);
        assert_eq!(t.len(), 11);
        assert_eq!(*t.last().unwrap(), 1.0);
        assert_eq!(output_times(0.0, 0.1), [0.0]);
    }
}
