//! Named parameter bindings: every model-description parameter a model binds to a mechanism path
//! names a parameter that exists, its start value is the mechanism file's value (one value, two
//! views of it, checked here), and the engine's parameter paths behave.
use suspension_fmu::fmi::model::{Start, VariableKind};
use suspension_fmu::mbs::MbsError;
use suspension_fmu::models::double_wishbone::{BINDINGS, LIFTOFF_PATH, vars};
use suspension_fmu::vehicle::double_a_arm::{QuarterCar, QuarterCarStructure, Road};

fn design_car() -> QuarterCar {
    // No parameter set: the mechanism file's own values.
    QuarterCar::build(
        &QuarterCarStructure::default(),
        &[],
        Road::External { z0: 0.0 },
    )
    .unwrap()
}

fn start_of(name: &str) -> Start {
    vars::VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .start
}

#[test]
fn double_wishbone_bindings_name_existing_parameters_with_the_files_values() {
    let car = design_car();
    let system = car.system();
    for (vr, path) in BINDINGS {
        let p = system
            .parameter(path)
            .unwrap_or_else(|e| panic!("{vr:?} binds to {path}: {e}"));
        let info = vars::VARIABLES
            .iter()
            .find(|v| v.value_reference == vr.value_reference() && v.kind == VariableKind::Real)
            .unwrap();
        let Start::Real(start) = info.start else {
            panic!("{} has no Real start", info.name)
        };
        assert_eq!(
            start,
            system.get_parameter(p),
            "{}: start value {start} vs {path} = {} in the mechanism file",
            info.name,
            system.get_parameter(p)
        );
    }
    let liftoff = system.parameter(LIFTOFF_PATH).unwrap();
    assert_eq!(
        start_of("tyre_liftoff"),
        Start::Boolean(system.get_parameter(liftoff) != 0.0)
    );
}

#[test]
fn every_listed_parameter_path_resolves_and_round_trips() {
    let mut car = design_car();
    let paths = car.system().parameter_paths();
    assert!(paths.len() > 30, "{}", paths.len());
    for (path, p) in &paths {
        assert_eq!(car.system().parameter(path).as_ref(), Ok(p), "{path}");
        let value = car.system().get_parameter(*p);
        // Setting the value it has is accepted and changes nothing.
        car.system_mut()
            .set_parameter(*p, value)
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        assert_eq!(car.system().get_parameter(*p).to_bits(), value.to_bits());
    }
}

#[test]
fn unknown_paths_and_refused_values_name_the_path() {
    let mut car = design_car();
    let system = car.system_mut();
    for bad in [
        "sprng.stiffness",
        "spring.stifness",
        "chassis_quarter.weight",
        "",
    ] {
        match system.parameter(bad) {
            Err(MbsError::Parameter { path, reason }) => {
                assert_eq!(path, bad);
                println!("{bad}: {reason}");
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    // A misspelt field names the element and lists its fields.
    let e = system.parameter("spring.stifness").unwrap_err().to_string();
    assert!(e.contains("stiffness") && e.contains("free_length"), "{e}");
    // Refused values leave the parameter unchanged.
    let mass = system.parameter("chassis_quarter.mass").unwrap();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(system.set_parameter(mass, bad).is_err(), "{bad}");
    }
    assert_eq!(system.get_parameter(mass), 420.0);
    let inertia = system.parameter("knuckle_wheel.inertia.xy").unwrap();
    // An off-diagonal product larger than the diagonal: not positive definite.
    assert!(system.set_parameter(inertia, 5.0).is_err());
    let current_min = system.parameter("damper.map.current_min").unwrap();
    assert!(system.set_parameter(current_min, 2.0).is_err());
    assert_eq!(system.get_parameter(current_min), 0.3);
}

/// A parameter set through its path reaches the element: in each static equilibrium the
/// spring's tension is exactly −Ks × (free length − length) with the Ks that was set, and a
/// stiffer spring sags less.
#[test]
fn a_bound_parameter_reaches_the_element() {
    let sag = |ks: f64| {
        let mut car = QuarterCar::build(
            &QuarterCarStructure::default(),
            &[("spring.stiffness", ks), ("spring.free_length", 0.55)],
            Road::External { z0: 0.0 },
        )
        .unwrap();
        let o = car.outputs();
        let compression = 0.55 - o.spring_length;
        assert!(
            (o.spring_force + ks * compression).abs() < 1e-9 * ks,
            "Ks {ks}: tension {} for compression {compression}",
            o.spring_force
        );
        compression
    };
    let (soft, stiff) = (sag(72000.0), sag(144000.0));
    assert!(stiff < 0.6 * soft, "{soft} {stiff}");
}
