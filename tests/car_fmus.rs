//! The car FMUs (`SemiActiveCar`, `CarPlant`) through the Rust host: their bound parameters name
//! the mechanism's values, the standard controller beats the passive car on comfort on the
//! default road and on other road seeds, the dampers only dissipate, and the integrated model
//! equals CarPlant driven by the same currents.

mod common;

use common::{assert_ok, open_model};
use suspension_fmu::models::car_fmu::BINDINGS;
use suspension_fmu::vehicle::car::{Car, CarStructure};
use suspension_fmu_host::{Fmu, Instance};

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.variable(name)
        .unwrap_or_else(|| panic!("{}: no {name}", fmu.model_name()))
        .value_reference
}

/// Initialised at t = 0 (no stop time) with the Integer parameters `integers`.
fn started(fmu: &Fmu, integers: &[(&str, i32)]) -> Instance {
    let instance = fmu.instantiate("car", false).unwrap();
    assert_ok(instance.setup_experiment(None, 0.0, None), "setup");
    for (name, value) in integers {
        assert_ok(instance.set_integer(&[vr(fmu, name)], &[*value]), name);
    }
    assert_ok(instance.enter_initialization_mode(), "enter");
    assert_ok(instance.exit_initialization_mode(), "exit");
    instance
}

fn run(instance: &Instance, steps: usize) {
    for k in 0..steps {
        assert_ok(instance.do_step(k as f64 * 1e-3, 1e-3, true), "doStep");
    }
}

fn outputs(fmu: &Fmu, instance: &Instance, names: &[&str]) -> Vec<f64> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(fmu, n)).collect();
    let (status, values) = instance.get_real(&vrs);
    assert_ok(status, "outputs");
    values
}

#[test]
fn bound_parameters_start_at_the_mechanism_values() {
    let car = Car::build(&CarStructure::default(), &[], [0.0; 4]).unwrap();
    let system = car.system();
    for name in ["CarPlant", "SemiActiveCar"] {
        let fmu = open_model(name).unwrap_or_else(|| panic!("no {name} FMU under test"));
        for (variable, paths) in BINDINGS {
            let start = fmu
                .variable(variable)
                .and_then(|v| v.start_as_f64())
                .unwrap_or_else(|| panic!("{name}: {variable} has no start"));
            for path in paths {
                let p = system
                    .parameter(path)
                    .unwrap_or_else(|e| panic!("{variable} binds to {path}: {e}"));
                assert_eq!(
                    start,
                    system.get_parameter(p),
                    "{name}: {variable} starts at {start}, {path} is {}",
                    system.get_parameter(p)
                );
            }
        }
    }
}

#[test]
fn the_standard_controller_beats_the_passive_car_on_comfort() {
    let fmu = open_model("SemiActiveCar").expect("no SemiActiveCar FMU under test");
    // The default road over the whole 12 s, three other seeds over 6 s.
    for (seed, seconds) in [(1, 12.0), (2, 6.0), (3, 6.0), (4, 6.0)] {
        let comfort = |mode: i32| {
            let i = started(&fmu, &[("controller_mode", mode), ("road_seed", seed)]);
            run(&i, (seconds / 1e-3) as usize);
            outputs(&fmu, &i, &["f_comfort", "f_handling"])
        };
        let (passive, standard) = (comfort(0), comfort(1));
        println!(
            "seed {seed}, {seconds} s: comfort {:.4} -> {:.4} m/s2 ({:+.1} %), handling {:.1} -> {:.1} %",
            passive[0],
            standard[0],
            100.0 * (standard[0] / passive[0] - 1.0),
            passive[1],
            standard[1]
        );
        assert!(
            standard[0] < passive[0],
            "seed {seed}: {standard:?} vs {passive:?}"
        );
    }
}

/// Over the run, every damper absorbs energy: with map dampers F v ≥ 0 at every step (the map
/// resists the motion), checked on the integrated model's outputs.
#[test]
fn the_cars_dampers_only_dissipate() {
    let fmu = open_model("SemiActiveCar").expect("no SemiActiveCar FMU under test");
    let instance = started(&fmu, &[]);
    let names: Vec<String> = ["FL", "FR", "RL", "RR"]
        .iter()
        .flat_map(|c| [format!("damper_force_{c}"), format!("v_rattle_{c}")])
        .collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut work = [0.0; 4];
    for k in 0..3000 {
        assert_ok(instance.do_step(k as f64 * 1e-3, 1e-3, true), "doStep");
        let y = outputs(&fmu, &instance, &names);
        for c in 0..4 {
            let power = y[2 * c] * y[2 * c + 1];
            assert!(power >= 0.0, "corner {c} at step {k}: F v = {power}");
            work[c] += power * 1e-3;
        }
    }
    println!("energy absorbed by the dampers over 3 s: {work:?} J");
    assert!(work.iter().all(|w| *w > 1.0));
}

/// CarPlant driven with the currents SemiActiveCar's controller commands, step by step, on the
/// same embedded road, reproduces the integrated model bitwise: the two FMUs share the car, and
/// the integrated model's controller acts exactly as a Gauss-Seidel host coupling.
#[test]
fn car_plant_with_the_controllers_currents_equals_the_integrated_model() {
    let (closed, plant) = (
        open_model("SemiActiveCar").expect("SemiActiveCar"),
        open_model("CarPlant").expect("CarPlant"),
    );
    let a = started(&closed, &[]);
    let b = started(&plant, &[]);
    let currents = ["i_valve_FL", "i_valve_FR", "i_valve_RL", "i_valve_RR"];
    let compare = ["a_body_FL", "F_tyre_RR", "f_comfort", "pitch_acceleration"];
    let plant_currents: Vec<u32> = currents.iter().map(|n| vr(&plant, n)).collect();
    for k in 0..500 {
        // The integrated model's currents for this step are its outputs at t_k.
        let i = outputs(&closed, &a, &currents);
        assert_ok(b.set_real(&plant_currents, &i), "currents");
        let t = k as f64 * 1e-3;
        assert_ok(a.do_step(t, 1e-3, true), "closed loop");
        assert_ok(b.do_step(t, 1e-3, true), "plant");
        let (ya, yb) = (
            outputs(&closed, &a, &compare),
            outputs(&plant, &b, &compare),
        );
        assert_eq!(
            ya.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            yb.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "step {k}: {ya:?} vs {yb:?}"
        );
    }
}
