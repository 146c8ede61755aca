//! CvsaDamper through the host's `simulate`: a sweep of current and velocity reproduces the
//! crate's own map bit for bit (a check of the FMI and host plumbing, not of the physics: the
//! map itself is checked against the published force table and an independent model written
//! from the specification in `tests/python/test_cvsa_damper.py`), and the inverse's round trip
//! g⁻¹(g(i, v), v) = i with the specification's i_min where the request cannot be dissipated.

mod common;

use common::open_model;
use suspension_fmu::physics::cvsa_damper::CvsaMap;
use suspension_fmu_host::{InputTable, Inputs, SimulationSpec, simulate};

const MAP: CvsaMap = CvsaMap::REFERENCE;

/// (current, velocity) over a grid: 0..2 A (beyond both saturation limits), -1.5..1.5 m/s.
fn sweep() -> Vec<(f64, f64)> {
    let mut points = Vec::new();
    for a in 0..=20 {
        for b in 0..=30 {
            points.push((0.1 * a as f64, -1.5 + 0.1 * b as f64));
        }
    }
    points
}

#[test]
fn host_simulation_reproduces_the_crate_map_bit_for_bit() {
    let Some(fmu) = open_model("CvsaDamper") else {
        panic!("no CvsaDamper FMU under test");
    };
    let points = sweep();
    let h = 1e-3;
    let table = InputTable {
        names: vec!["current".into(), "rattle_velocity".into()],
        rows: points
            .iter()
            .enumerate()
            .map(|(k, &(i, v))| (k as f64 * h, vec![i, v]))
            .collect(),
    };
    let result = simulate(
        &fmu,
        &SimulationSpec {
            start: 0.0,
            stop: points.len() as f64 * h,
            step: h,
            start_values: &[("rattle_extension", 0.0)],
            inputs: Inputs::Table(&table),
            outputs: &["force", "current_applied", "power_dissipated"],
        },
    )
    .unwrap();
    assert_eq!(
        result.columns,
        ["time", "force", "current_applied", "power_dissipated"]
    );
    assert_eq!(result.rows.len(), points.len() + 1);
    // Row k + 1 holds the outputs after the step from t_k, with the inputs of row k.
    for (k, &(i, v)) in points.iter().enumerate() {
        let row = &result.rows[k + 1];
        let expected = MAP.force(i, v);
        assert_eq!(row[1], expected, "force({i}, {v})");
        assert_eq!(row[2], MAP.saturate(i), "current_applied({i})");
        assert_eq!(row[3], expected * v, "power_dissipated({i}, {v})");
    }
    // The last time is stopTime exactly.
    assert_eq!(result.rows.last().unwrap()[0], points.len() as f64 * h);

    // CSV: header, one line per row, values read back exactly.
    let path = std::env::temp_dir().join(format!("sfmu-cvsa-{}.csv", std::process::id()));
    result.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("time,force,current_applied,power_dissipated")
    );
    let parsed: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(parsed, result.rows);
}

#[test]
fn current_for_request_inverts_the_map() {
    let fmu = open_model("CvsaDamper").expect("no CvsaDamper FMU under test");
    // Feasible requests: the force of the map at (i, v), |v| above the regularisation band.
    let mut points = Vec::new();
    for a in 0..=13 {
        for v in [-1.5, -0.6, -0.2, -0.05, 0.05, 0.2, 0.6, 1.5] {
            let i = 0.3 + 0.1 * a as f64;
            points.push((i, v, MAP.force(i, v)));
        }
    }
    // And infeasible ones: not dissipative, beyond the hardest, inside the regularisation band.
    for (v, f) in [
        (0.3, -500.0),
        (0.3, 1e5),
        (-0.4, 1e4),
        (0.3, 1.0),
        (0.0, 100.0),
        (0.004, 60.0),
    ] {
        points.push((f64::NAN, v, f));
    }
    let inputs = |t: f64| -> Vec<(&'static str, f64)> {
        let k = ((t / 1e-3).round() as usize).min(points.len() - 1);
        vec![
            ("rattle_velocity", points[k].1),
            ("force_request", points[k].2),
        ]
    };
    let result = simulate(
        &fmu,
        &SimulationSpec {
            start: 0.0,
            stop: points.len() as f64 * 1e-3,
            step: 1e-3,
            start_values: &[],
            inputs: Inputs::Function(&inputs),
            outputs: &["current_for_request"],
        },
    )
    .unwrap();
    let currents = result.column("current_for_request").unwrap();
    for (k, &(i, v, f)) in points.iter().enumerate() {
        let got = currents[k + 1];
        assert_eq!(
            got,
            MAP.current_for_force(f, v),
            "same code path at ({f}, {v})"
        );
        if i.is_finite() {
            assert!(
                (got - i).abs() < 1e-12,
                "round trip: i = {i}, v = {v}: {got}"
            );
        } else if f * v <= 0.0 {
            // Not dissipative, at rest included: the softest setting.
            assert_eq!(got, MAP.current_min, "({f}, {v})");
        } else {
            assert!((MAP.current_min..=MAP.current_max).contains(&got), "{got}");
        }
    }
}

#[test]
fn simulate_reports_errors_with_the_failing_call() {
    let fmu = open_model("CvsaDamper").expect("no CvsaDamper FMU under test");
    let out_of_range = |_t: f64| vec![("current", 5.0)];
    let error = simulate(
        &fmu,
        &SimulationSpec {
            start: 0.0,
            stop: 0.01,
            step: 1e-3,
            start_values: &[],
            inputs: Inputs::Function(&out_of_range),
            outputs: &["force"],
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("fmi2SetReal") && error.contains("fmi2Error"),
        "{error}"
    );
    let error = simulate(
        &fmu,
        &SimulationSpec {
            start: 0.0,
            stop: 0.01,
            step: 1e-3,
            start_values: &[],
            inputs: Inputs::None,
            outputs: &["no_such_output"],
        },
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("no_such_output"), "{error}");
}
