//! The co-simulation master (`suspension_fmu_host::cosim`) on the packed FMUs: the test system
//! `tests/data/coupled_quarter_cars.json` (two DoubleWishbone quarter cars and a CvsaDamper in
//! loops) packed into an SSP by the project's packer and run by the master must equal, bit for
//! bit, the same coupling written out by hand through the host's `Instance` calls, one value
//! per call; the order of Gauss-Seidel must be the components' order; the loop must allocate
//! nothing.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use suspension_fmu::model_description::VariableType;
use suspension_fmu_host::cosim::project::Description;
use suspension_fmu_host::cosim::{Algorithm, Endpoint, Experiment, Master, Ssp};
use suspension_fmu_host::{Fmu, Instance, Status};

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator unchanged; only counts (per thread, so the other
// tests of this binary do not count).
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const SYSTEM: &str = include_str!("data/coupled_quarter_cars.json");

/// The variables both runs record: every connected output and the inputs they feed.
const RECORD: &[&str] = &[
    "front.travel",
    "front.z_road",
    "front.i_valve",
    "front.v1",
    "front.damper_force",
    "rear.travel",
    "rear.z_road",
    "valve.current_for_request",
    "valve.current_applied",
];

fn fmu_dir() -> PathBuf {
    common::fmu_paths()[0].parent().unwrap().to_path_buf()
}

/// The test system with its components in `order`, packed into an SSP in `dir`.
fn packed(order: &[&str], dir: &Path) -> PathBuf {
    let mut json: serde_json::Value = serde_json::from_str(SYSTEM).unwrap();
    let components = json["components"].as_array().unwrap().clone();
    json["components"] = order
        .iter()
        .map(|name| {
            components
                .iter()
                .find(|c| c["name"] == *name)
                .unwrap()
                .clone()
        })
        .collect();
    let description = Description::parse(&json.to_string()).unwrap();
    let path = dir.join(format!("{}.ssp", order.join("-")));
    description.pack(&fmu_dir(), &path).unwrap();
    path
}

fn master_run(ssp: &Path, algorithm: Algorithm, step: f64, stop: f64) -> Vec<Vec<f64>> {
    let ssp = Ssp::open(ssp).unwrap();
    let record: Vec<Endpoint> = RECORD.iter().map(|r| Endpoint::parse(r).unwrap()).collect();
    let master = Master::new(&ssp, &record).unwrap();
    let run = master
        .run(&Experiment {
            start: 0.0,
            stop,
            step,
            algorithm,
        })
        .unwrap();
    assert_eq!(run.table.columns[1..], *RECORD);
    run.table.rows
}

fn ok(status: Status, what: &str) {
    assert!(status.is_ok(), "{what}: {status}");
}

/// One component of the hand-written coupling.
struct Hand {
    name: String,
    fmu: Fmu,
    instance: Instance,
}

impl Hand {
    fn vr(&self, variable: &str) -> u32 {
        self.fmu.vr(variable).unwrap()
    }
}

/// The system coupled by hand: the same sequence the master documents, written out with one
/// fmi2SetReal and one fmi2GetReal per value.
fn hand_run(order: &[&str], algorithm: Algorithm, step: f64, stop: f64) -> Vec<Vec<f64>> {
    let json: serde_json::Value = serde_json::from_str(SYSTEM).unwrap();
    let spec = |name: &str| {
        json["components"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap()
            .clone()
    };
    let units: Vec<Hand> = order
        .iter()
        .map(|name| {
            let model = spec(name)["fmu"].as_str().unwrap().to_string();
            let fmu = Fmu::open(fmu_dir().join(format!("{model}.fmu"))).unwrap();
            let instance = fmu.instantiate(name, false).unwrap();
            Hand {
                name: name.to_string(),
                fmu,
                instance,
            }
        })
        .collect();
    // (from, to) pairs of "component.variable".
    let connections: Vec<(String, String)> = json["connections"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["from"].as_str().unwrap().to_string(),
                c["to"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let unit = |full: &str| {
        let (c, v) = full.split_once('.').unwrap();
        (
            units.iter().position(|u| u.name == c).unwrap(),
            v.to_string(),
        )
    };
    let mut latest: HashMap<String, f64> = HashMap::new();
    let read = |u: usize, latest: &mut HashMap<String, f64>| {
        let sources = connections.iter().map(|(from, _)| from.as_str());
        for full in sources.chain(RECORD.iter().copied()) {
            let (owner, variable) = unit(full);
            if owner == u {
                let (status, values) = units[u].instance.get_real(&[units[u].vr(&variable)]);
                ok(status, full);
                latest.insert(full.to_string(), values[0]);
            }
        }
    };
    let write = |u: usize, latest: &HashMap<String, f64>| {
        for (from, to) in &connections {
            let (owner, variable) = unit(to);
            if owner == u {
                ok(
                    units[u]
                        .instance
                        .set_real(&[units[u].vr(&variable)], &[latest[from]]),
                    to,
                );
            }
        }
    };
    for u in &units {
        ok(u.instance.setup_experiment(None, 0.0, Some(stop)), "setup");
        let parameters = spec(&u.name)["parameters"].as_object().unwrap().clone();
        for (name, value) in parameters {
            let vr = [u.vr(&name)];
            let status = match u.fmu.variable(&name).unwrap().variable_type {
                VariableType::Real => u.instance.set_real(&vr, &[value.as_f64().unwrap()]),
                VariableType::Integer => u
                    .instance
                    .set_integer(&vr, &[value.as_i64().unwrap() as i32]),
                VariableType::Boolean => u.instance.set_boolean(&vr, &[value.as_bool().unwrap()]),
                other => panic!("{name}: {other:?}"),
            };
            ok(status, &name);
        }
        ok(u.instance.enter_initialization_mode(), "enter init");
    }
    let n = units.len();
    for u in 0..n {
        read(u, &mut latest);
    }
    // Jacobi: all inputs from the same outputs, then all outputs; Gauss-Seidel: unit by unit.
    let exchange = |latest: &mut HashMap<String, f64>, mut between: Box<dyn FnMut(usize) + '_>| {
        match algorithm {
            Algorithm::Jacobi => {
                for u in 0..n {
                    write(u, latest);
                }
                for u in 0..n {
                    between(u);
                }
                for u in 0..n {
                    read(u, latest);
                }
            }
            Algorithm::GaussSeidel => {
                for u in 0..n {
                    write(u, latest);
                    between(u);
                    read(u, latest);
                }
            }
        }
    };
    for _ in 1..n {
        exchange(&mut latest, Box::new(|_| {}));
    }
    for u in &units {
        ok(u.instance.exit_initialization_mode(), "exit init");
    }
    for u in 0..n {
        read(u, &mut latest);
    }
    let row = |t: f64, latest: &HashMap<String, f64>| {
        let mut r = vec![t];
        r.extend(RECORD.iter().map(|v| latest[*v]));
        r
    };
    let steps = (stop / step).round() as usize;
    let mut rows = vec![row(0.0, &latest)];
    for k in 0..steps {
        let t = k as f64 * step;
        let next = if k + 1 == steps {
            stop
        } else {
            (k + 1) as f64 * step
        };
        exchange(
            &mut latest,
            Box::new(|u| ok(units[u].instance.do_step(t, next - t, true), "do_step")),
        );
        rows.push(row(next, &latest));
    }
    rows
}

fn assert_bitwise(a: &[Vec<f64>], b: &[Vec<f64>], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: rows");
    for (k, (ra, rb)) in a.iter().zip(b).enumerate() {
        for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
            assert_eq!(
                x.to_bits(),
                y.to_bits(),
                "{what}: row {k}, column {j}: {x} vs {y}"
            );
        }
    }
}

/// The largest difference of front.travel between two runs, and its range in the first.
fn travel_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64) {
    let column = 1;
    let diff = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x[column] - y[column]).abs())
        .fold(0.0, f64::max);
    let (lo, hi) = a
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| {
            (l.min(r[column]), h.max(r[column]))
        });
    (diff, hi - lo)
}

const ORDER: [&str; 3] = ["front", "valve", "rear"];

#[test]
fn jacobi_and_gauss_seidel_equal_the_hand_coupled_loop_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = packed(&ORDER, dir.path());
    for algorithm in [Algorithm::Jacobi, Algorithm::GaussSeidel] {
        let master = master_run(&ssp, algorithm, 1e-3, 0.3);
        let hand = hand_run(&ORDER, algorithm, 1e-3, 0.3);
        assert_bitwise(&master, &hand, &format!("{algorithm:?}"));
        // The coupling is alive: the cars move by centimetres and the valve switches.
        let (_, range) = travel_difference(&master, &master);
        assert!(range > 0.01, "front travel range {range} m");
        let currents: Vec<f64> = master.iter().map(|r| r[8]).collect();
        assert!(currents.iter().any(|&i| i > 1.0) && currents.iter().any(|&i| i < 0.5));
    }
}

#[test]
fn gauss_seidel_steps_in_the_components_order_and_the_coupling_error_is_first_order() {
    let dir = tempfile::tempdir().unwrap();
    let forward = packed(&ORDER, dir.path());
    let reverse = packed(&["rear", "valve", "front"], dir.path());
    let stop = 0.2;
    let runs = |h: f64| {
        (
            master_run(&forward, Algorithm::GaussSeidel, h, stop),
            master_run(&reverse, Algorithm::GaussSeidel, h, stop),
            master_run(&forward, Algorithm::Jacobi, h, stop),
        )
    };
    let (gs, gs_reverse, jacobi) = runs(1e-3);
    // The reversed order is the order the hand-coupled loop takes too.
    assert_bitwise(
        &gs_reverse,
        &hand_run(
            &["rear", "valve", "front"],
            Algorithm::GaussSeidel,
            1e-3,
            stop,
        ),
        "reversed Gauss-Seidel",
    );
    // Jacobi does not depend on the order.
    let jacobi_reverse = master_run(&reverse, Algorithm::Jacobi, 1e-3, stop);
    assert_bitwise(&jacobi, &jacobi_reverse, "Jacobi in both orders");
    // The schemes differ by their coupling error, which halves with the step. The order of
    // Gauss-Seidel matters less here: the valve is algebraic (stepping it first or after the
    // front car feeds the front car the same current), so only the rear car's one-step lag
    // changes, and the rear car low-passes it.
    let (coarse_gs, _, coarse_jacobi) = runs(2e-3);
    let (d_fine, range) = travel_difference(&gs, &jacobi);
    let (d_coarse, _) = travel_difference(&coarse_gs, &coarse_jacobi);
    let (d_order, _) = travel_difference(&gs, &gs_reverse);
    eprintln!("range {range}, GS-Jacobi {d_fine} at h, {d_coarse} at 2h, GS order {d_order}");
    assert!(
        d_fine > 1e-3 * range,
        "Gauss-Seidel vs Jacobi {d_fine} of {range}"
    );
    assert!(
        d_order > 100.0 * f64::EPSILON * range,
        "order {d_order} of {range}"
    );
    assert!(
        d_fine < 0.5 * range,
        "Gauss-Seidel vs Jacobi {d_fine} of {range}"
    );
    let ratio = d_coarse / d_fine;
    assert!(
        (1.6..2.5).contains(&ratio),
        "coupling error ratio 2h/h = {ratio}"
    );
}

#[test]
fn the_master_loop_allocates_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = Ssp::open(packed(&ORDER, dir.path())).unwrap();
    let record: Vec<Endpoint> = RECORD.iter().map(|r| Endpoint::parse(r).unwrap()).collect();
    let master = Master::new(&ssp, &record).unwrap();
    let count = |steps: u32| {
        let experiment = Experiment {
            start: 0.0,
            stop: f64::from(steps) * 1e-3,
            step: 1e-3,
            algorithm: Algorithm::GaussSeidel,
        };
        let before = ALLOCATIONS.with(Cell::get);
        let run = master.run(&experiment).unwrap();
        let after = ALLOCATIONS.with(Cell::get);
        assert_eq!(run.table.rows.len(), steps as usize + 1);
        after - before
    };
    // Doubling the steps adds exactly one allocation per added row: the final table's rows,
    // built after the loop. The loop itself allocates nothing.
    let (short, long) = (count(50), count(100));
    assert_eq!(
        long - short,
        50,
        "allocations: {short} for 50 steps, {long} for 100"
    );
}

#[test]
fn names_and_types_the_fmus_do_not_have_are_refused_with_the_name() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = Ssp::open(packed(&ORDER, dir.path())).unwrap();
    for (record, expected) in [
        ("front.no_such", "no variable \"no_such\""),
        ("back.travel", "no component \"back\""),
        ("front.damper_model", "Integer variable"),
    ] {
        let error = Master::new(&ssp, &[Endpoint::parse(record).unwrap()])
            .err()
            .unwrap_or_else(|| panic!("{record} was accepted"))
            .to_string();
        assert!(error.contains(expected), "{record}: {error}");
    }
    let pack_error = |change: &dyn Fn(&mut serde_json::Value)| {
        let mut json: serde_json::Value = serde_json::from_str(SYSTEM).unwrap();
        change(&mut json);
        Description::parse(&json.to_string())
            .unwrap()
            .pack(&fmu_dir(), &dir.path().join("bad.ssp"))
            .unwrap_err()
    };
    let error = pack_error(&|j| j["components"][0]["parameters"]["damper_model"] = 1.5.into());
    assert!(
        error.contains("damper_model") && error.contains("Integer"),
        "{error}"
    );
    let error = pack_error(&|j| j["connections"][0]["to"] = "front.Ks".into());
    assert!(
        error.contains("front.Ks") && error.contains("not an input"),
        "{error}"
    );
}
