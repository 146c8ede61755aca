//! The SemiActiveRig system (`systems/SemiActiveRig.json`): FourPosterRoad, CarPlant and
//! SuspensionController connected, against SemiActiveCar, the same closed loop in one FMU.
//!
//! The description must name only variables the models have, with their types and
//! causalities, for every model the library has. The comparison with SemiActiveCar runs when
//! the library has all four models (`suspension_fmu::models::REGISTRY`); until then it says
//! which one is missing and checks nothing else.

mod common;

use std::path::PathBuf;
use suspension_fmu::model_description::{Causality, ModelDescription, VariableType};
use suspension_fmu::models::REGISTRY;
use suspension_fmu_host::cosim::project::{Description, SYSTEMS};
use suspension_fmu_host::cosim::{Algorithm, Endpoint, Experiment, Master, Ssp};

const MODELS: [&str; 4] = [
    "FourPosterRoad",
    "CarPlant",
    "SuspensionController",
    "SemiActiveCar",
];

fn rig_json() -> serde_json::Value {
    let (_, text) = SYSTEMS
        .iter()
        .find(|(name, _)| *name == "SemiActiveRig")
        .expect("the project describes SemiActiveRig");
    serde_json::from_str(text).unwrap()
}

fn description_of(model: &str) -> Option<ModelDescription> {
    REGISTRY
        .iter()
        .find(|e| e.info.model_identifier == model)
        .map(|e| ModelDescription::parse(e.info.xml).unwrap())
}

#[test]
fn the_rig_names_only_variables_its_models_have() {
    let json = rig_json();
    let components = json["components"].as_array().unwrap();
    let model = |name: &str| {
        components
            .iter()
            .find(|c| c["name"] == name)
            .map(|c| c["fmu"].as_str().unwrap().to_string())
            .unwrap_or_else(|| panic!("no component {name}"))
    };
    let mut checked = 0;
    for c in components {
        let md = description_of(c["fmu"].as_str().unwrap()).expect("a model of the library");
        for (name, value) in c["parameters"].as_object().unwrap() {
            let v = md
                .variable(name)
                .unwrap_or_else(|| panic!("{}: no {name}", md.model_name));
            assert_eq!(v.causality, Causality::Parameter, "{name}");
            let fits = match v.variable_type {
                VariableType::Real => value.is_number(),
                VariableType::Integer => value.is_i64(),
                VariableType::Boolean => value.is_boolean(),
                _ => false,
            };
            assert!(fits, "{}.{name} = {value}", md.model_name);
            checked += 1;
        }
    }
    for connection in json["connections"].as_array().unwrap() {
        for (key, causality) in [("from", Causality::Output), ("to", Causality::Input)] {
            let end = Endpoint::parse(connection[key].as_str().unwrap()).unwrap();
            let md = description_of(&model(&end.component)).expect("a model of the library");
            let v = md
                .variable(&end.variable)
                .unwrap_or_else(|| panic!("{}: no {}", md.model_name, end.variable));
            assert_eq!(
                (v.causality, v.variable_type),
                (causality, VariableType::Real),
                "{end}"
            );
            checked += 1;
        }
    }
    // Every component's model is in the library: 20 connection ends and the parameters.
    assert!(checked >= 23, "only {checked} names checked");
}

fn missing_models() -> Vec<&'static str> {
    MODELS
        .iter()
        .copied()
        .filter(|m| description_of(m).is_none())
        .collect()
}

fn fmu_dir() -> PathBuf {
    common::fmu_paths()[0].parent().unwrap().to_path_buf()
}

const METRICS: [&str; 2] = ["f_comfort", "f_handling"];

/// SemiActiveCar alone, as a system of one component (the same loop, the same timing).
fn integrated_json() -> serde_json::Value {
    serde_json::json!({
        "name": "SemiActiveCarAlone",
        "components": [{"name": "car", "fmu": "SemiActiveCar"}],
    })
}

/// f_comfort and f_handling of the component `car` after 12 s at 1 ms, and the loop's time.
fn in_master(json: &serde_json::Value, algorithm: Algorithm) -> ([f64; 2], std::time::Duration) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rig.ssp");
    Description::parse(&json.to_string())
        .unwrap()
        .pack(&fmu_dir(), &path)
        .unwrap();
    let ssp = Ssp::open(&path).unwrap();
    let record: Vec<Endpoint> = METRICS
        .iter()
        .map(|m| Endpoint::parse(&format!("car.{m}")).unwrap())
        .collect();
    let run = Master::new(&ssp, &record)
        .unwrap()
        .run(&Experiment {
            start: 0.0,
            stop: 12.0,
            step: 1e-3,
            algorithm,
        })
        .unwrap();
    eprintln!("{algorithm:?}: {}", run.timing);
    let last = run.table.rows.last().unwrap();
    ([last[1], last[2]], run.timing.total)
}

#[test]
fn the_rig_in_the_master_gives_the_metrics_of_semi_active_car_within_one_percent() {
    let missing = missing_models();
    assert!(missing.is_empty(), "the library has no model {missing:?}");
    let (reference, alone) = in_master(&integrated_json(), Algorithm::GaussSeidel);
    for algorithm in [Algorithm::GaussSeidel, Algorithm::Jacobi] {
        let (metrics, _) = in_master(&rig_json(), algorithm);
        for ((name, got), want) in METRICS.iter().zip(metrics).zip(reference) {
            assert!(
                (got - want).abs() <= 0.01 * want.abs(),
                "{algorithm:?}: {name} = {got}, SemiActiveCar {want}"
            );
        }
    }
    // CarPlant on its embedded road with SuspensionController: the integrated loop split in
    // two FMUs (its cost against SemiActiveCar's is reported, not asserted: wall times on a
    // shared machine).
    let mut json = rig_json();
    json["components"] = json["components"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["name"] != "road")
        .cloned()
        .map(|mut c| {
            if c["name"] == "car" {
                c["parameters"] = serde_json::json!({});
            }
            c
        })
        .collect();
    json["connections"] = json["connections"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| !c["from"].as_str().unwrap().starts_with("road."))
        .cloned()
        .collect();
    let (metrics, split) = in_master(&json, Algorithm::GaussSeidel);
    for ((name, got), want) in METRICS.iter().zip(metrics).zip(reference) {
        assert!(
            (got - want).abs() <= 0.01 * want.abs(),
            "split: {name} = {got}, SemiActiveCar {want}"
        );
    }
    eprintln!(
        "12 s: SemiActiveCar {:.3} s, CarPlant + SuspensionController in the master {:.3} s ({:+.1} %)",
        alone.as_secs_f64(),
        split.as_secs_f64(),
        100.0 * (split.as_secs_f64() / alone.as_secs_f64() - 1.0)
    );
}
