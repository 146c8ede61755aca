//! Quarter car (double A-arm) against the spec's hand calculations.
use nalgebra::Vector3;
use suspension_fmu::mbs::SystemState;
use suspension_fmu::mbs::body::rxyz_angles;
use suspension_fmu::mbs::file::{SignalEntry, SignalSpec};
use suspension_fmu::mbs::linear::{Mode, linearize};
use suspension_fmu::mbs::signal::TimeFunction;
use suspension_fmu::mbs::system::Settings;
use suspension_fmu::vehicle::double_a_arm::{JointA, QuarterCar, QuarterCarParams, Road};
use suspension_fmu::vehicle::road::iso8608_entry;

/// Share of a mode shape outside the x = 0 plane (x translation, rotations about y and z).
fn out_of_plane_share(mode: &Mode) -> f64 {
    let total = mode.shape.norm_squared();
    let out: f64 = (0..mode.shape.len() / 6)
        .map(|b| {
            [0, 4, 5]
                .iter()
                .map(|&k| mode.shape[6 * b + k].powi(2))
                .sum::<f64>()
        })
        .sum();
    out / total
}

#[test]
fn static_loads_match_hand_calc() {
    let mut car =
        QuarterCar::new(&QuarterCarParams::default(), Road::External { z0: 0.0 }).unwrap();
    let out = car.outputs();
    println!("{out:?}");
    assert!(
        (out.spring_force + 6421.276850321922).abs() < 1e-3,
        "spring {}",
        out.spring_force
    );
    assert!(
        (out.tyre_force - 4537.125).abs() < 1e-3,
        "tyre {}",
        out.tyre_force
    );
    // The design position is the equilibrium.
    assert!((out.z1 - 0.6).abs() < 1e-7, "z1 {}", out.z1);
    assert!((out.wheel_centre - nalgebra::Vector3::new(0.0, 0.8, 0.31)).norm() < 1e-7);
    assert!(out.violation.0 < 1e-10 && out.violation.1 < 1e-10);
}

#[test]
fn natural_frequencies_match_hand_calc() {
    for joint_a in [JointA::Revolute, JointA::Cylindrical] {
        let mut car = QuarterCar::new(
            &QuarterCarParams {
                joint_a,
                ..Default::default()
            },
            Road::External { z0: 0.0 },
        )
        .unwrap();
        let modes = linearize(car.system_mut()).modes().unwrap();
        for m in &modes {
            println!(
                "{joint_a:?}: w2 = {:.4} f = {:.5} Hz out-of-plane {:.3e}",
                m.omega_squared,
                m.frequency_hz,
                out_of_plane_share(m)
            );
        }
        let planar: Vec<f64> = modes
            .iter()
            .filter(|m| out_of_plane_share(m) < 1e-6)
            .map(|m| m.frequency_hz)
            .collect();
        assert_eq!(planar.len(), 2, "{planar:?}");
        for (f, expected) in planar.iter().zip([1.247005223295297, 13.76552578304789]) {
            // The linearisation with the joints' geometric stiffness matches the hand
            // calculation to 4e-6; leaving that stiffness out moves the wheel hop to
            // 13.780 Hz (1e-3), which this bound refuses.
            assert!(
                (f / expected - 1.0).abs() < 2e-5,
                "{joint_a:?}: {f} Hz vs {expected} Hz"
            );
        }
    }
}

/// Runs the quarter car on `road` with step `h`, returning (a1, tyre force) sampled every `sample`
/// seconds and asserting the constraint violation. `exact`: the tyre evaluates the road function
/// itself; otherwise the road is set from outside every `communication` seconds (as by an FMU).
fn run(
    road: &SignalEntry,
    exact: bool,
    t_end: f64,
    h: f64,
    communication: f64,
    sample: f64,
) -> (Vec<f64>, Vec<f64>) {
    let f = road_function(road);
    let source = if exact {
        Road::Function(road.clone())
    } else {
        Road::External { z0: f.eval(0.0)[0] }
    };
    let mut car = QuarterCar::new(&QuarterCarParams::default(), source).unwrap();
    let (mut a1, mut fz) = (Vec::new(), Vec::new());
    let every = (sample / communication).round() as usize;
    let steps = (t_end / communication).round() as usize;
    let mut worst: (f64, f64) = (0.0, 0.0);
    for k in 0..=steps {
        if k > 0 {
            let [z, dz, _] = f.eval(car.time());
            car.set_road(z, dz);
            car.advance(communication, h).unwrap();
        }
        let (p, v) = car.system().violation();
        worst = (worst.0.max(p), worst.1.max(v));
        if k % every == 0 {
            let out = car.outputs();
            a1.push(out.a1);
            fz.push(out.tyre_force);
        }
    }
    assert!(
        worst.0 < 1e-8 && worst.1 < 1e-8,
        "constraint violation {worst:?}"
    );
    println!("max violation (position, velocity) = {worst:?}");
    (a1, fz)
}

fn relative_rms_error(x: &[f64], reference: &[f64]) -> f64 {
    let mean = reference.iter().sum::<f64>() / reference.len() as f64;
    let err: f64 = x.iter().zip(reference).map(|(a, b)| (a - b).powi(2)).sum();
    let sig: f64 = reference.iter().map(|b| (b - mean).powi(2)).sum();
    (err / sig).sqrt()
}

fn road_function(road: &SignalEntry) -> TimeFunction {
    suspension_fmu::mbs::file::build::time_function(
        road,
        &suspension_fmu::vehicle::extensions(),
        "road",
    )
    .unwrap()
}

fn road_cases() -> Vec<(&'static str, SignalEntry)> {
    vec![
        (
            "step",
            SignalEntry::Builtin(SignalSpec::CosineStep {
                start: 0.5,
                duration: 0.05,
                height: 0.05,
            }),
        ),
        (
            "sine_1Hz",
            SignalEntry::Builtin(SignalSpec::Sine {
                amplitude: 0.02,
                frequency: 1.0,
                phase: 0.0,
                offset: 0.0,
                start: 0.0,
            }),
        ),
        (
            "sine_10Hz",
            SignalEntry::Builtin(SignalSpec::Sine {
                amplitude: 0.02,
                frequency: 10.0,
                phase: 0.0,
                offset: 0.0,
                start: 0.0,
            }),
        ),
        ("iso_C", iso8608_entry(20.0, 7, 256e-6, 1.0)),
    ]
}

#[test]
fn step_size_1ms_is_converged_to_a_fraction_of_the_tolerance() {
    // Self-convergence of the validated step h = 1 ms against h = 0.1 ms, (a) on the exact road
    // function and (b) FMU-like, with the road set from outside every 1 ms (reference: every 0.1 ms).
    // Errors are relative to the RMS of the signal's fluctuation; the budget against Exudyn is 5e-3.
    for (name, road) in road_cases() {
        // The ISO road has content up to 57 Hz, so sampling it every 1 ms costs ~0.6 % in tyre force:
        // that is the input sampling (communication interval), not the integrator.
        let input_limit = if name == "iso_C" { 1e-2 } else { 2.5e-3 };
        for (label, exact, limit) in [
            ("exact road", true, 1e-4),
            ("road input every 1 ms", false, input_limit),
        ] {
            let (a1_ref, fz_ref) = run(
                &road,
                exact,
                2.0,
                1e-4,
                if exact { 1e-3 } else { 1e-4 },
                1e-3,
            );
            let (a1, fz) = run(&road, exact, 2.0, 1e-3, 1e-3, 1e-3);
            let (ea, ef) = (
                relative_rms_error(&a1, &a1_ref),
                relative_rms_error(&fz, &fz_ref),
            );
            println!("{name}, h = 1 ms, {label}: RMS error a1 {ea:.3e}, tyre force {ef:.3e}");
            assert!(ea < limit && ef < limit, "{name} {label}: {ea} {ef}");
        }
    }
}

#[test]
fn undamped_free_vibration_conserves_energy() {
    let params = QuarterCarParams {
        ns: 0.0,
        nt: 0.0,
        ..Default::default()
    };
    let mut car = QuarterCar::new(&params, Road::External { z0: 0.0 }).unwrap();
    let static_energy = car.system().kinetic_energy() + car.system().potential_energy();
    // Initial displacement: raise the road by 2 cm (held), releasing the system from the old equilibrium.
    car.set_road(0.02, 0.0);
    let e0 = car.system().kinetic_energy() + car.system().potential_energy();
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        car.advance(1e-3, 1e-3).unwrap();
        let e = car.system().kinetic_energy() + car.system().potential_energy();
        worst = worst.max((e - e0).abs());
    }
    let relative = worst / e0.abs();
    let relative_to_vibration = worst / (e0 - static_energy).abs();
    println!(
        "energy {e0:.6} J, vibration energy {:.6} J, max drift {worst:.3e} J: relative {relative:.3e}, relative to vibration energy {relative_to_vibration:.3e}",
        e0 - static_energy
    );
    assert!(relative < 1e-5, "{relative}");
    assert!(relative_to_vibration < 1e-3, "{relative_to_vibration}");
}

#[test]
fn cylindrical_variant_stays_planar_but_a_tiny_perturbation_grows() {
    let params = QuarterCarParams {
        joint_a: JointA::Cylindrical,
        ..Default::default()
    };
    let lower = |car: &QuarterCar| car.system().body_index("lower_arm").unwrap();
    let out_of_plane = |car: &QuarterCar| {
        let s = car.system().states();
        let x = s.body(lower(car)).position().x.abs();
        let knuckle = s.body(car.system().body_index("knuckle_wheel").unwrap());
        let spin = rxyz_angles(knuckle.rotation());
        x.max(spin.y.abs()).max(spin.z.abs())
    };
    // Planar excitation: road step; the out-of-plane coordinates stay at round-off level.
    let road = TimeFunction::CosineStep {
        start: 0.5,
        duration: 0.05,
        height: 0.05,
    };
    // The road is set from outside here so the same car is reused for the perturbation run below.
    let mut car = QuarterCar::new(&params, Road::External { z0: 0.0 }).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let [z, dz, _] = road.eval(car.time());
        car.set_road(z, dz);
        car.advance(1e-3, 1e-3).unwrap();
        worst = worst.max(out_of_plane(&car));
    }
    println!("planar step, cylindrical joint at a: max out-of-plane motion {worst:.3e}");
    assert!(worst < 1e-12, "{worst}");

    // A 1e-9 rad/s knuckle spin perturbation grows exponentially (statically unstable mode).
    let mut car = QuarterCar::new(&params, Road::External { z0: 0.0 }).unwrap();
    let k = car.system().body_index("knuckle_wheel").unwrap();
    car.system_mut()
        .states_mut()
        .body_mut(k)
        .set_angular_velocity(Vector3::new(0.0, 0.0, 1e-9));
    car.system_mut().project().unwrap();
    let mut grown_at = None;
    for _ in 0..3000 {
        car.advance(1e-3, 1e-3).unwrap();
        if out_of_plane(&car) > 1e-3 {
            grown_at = Some(car.time());
            break;
        }
    }
    println!(
        "cylindrical joint at a: a 1e-9 rad/s out-of-plane perturbation exceeds 1 mm / 1 mrad at t = {grown_at:?} s"
    );
    assert!(
        grown_at.is_some(),
        "the unstable out-of-plane mode did not grow"
    );

    // The revolute variant does not grow.
    let mut car =
        QuarterCar::new(&QuarterCarParams::default(), Road::External { z0: 0.0 }).unwrap();
    car.system_mut()
        .states_mut()
        .body_mut(k)
        .set_angular_velocity(Vector3::new(0.0, 0.0, 1e-9));
    car.system_mut().project().unwrap();
    for _ in 0..3000 {
        car.advance(1e-3, 1e-3).unwrap();
    }
    assert!(
        out_of_plane(&car) < 1e-8,
        "revolute variant: {}",
        out_of_plane(&car)
    );
}

/// The Schur complement is factorised once per `refactorization_interval` steps (shared by the
/// steps' four stages, their projections and the outputs through iterative refinement), never
/// refactorised on a random road, and refining instead of refactorising changes the response no
/// more than the refinement tolerance allows.
#[test]
fn one_factorisation_per_refactorization_interval() {
    let f = road_function(&iso8608_entry(20.0, 7, 256e-6, 0.2));
    let run = |refine: bool| {
        let mut car =
            QuarterCar::new(&QuarterCarParams::default(), Road::External { z0: 0.0 }).unwrap();
        if !refine {
            // A zero refinement budget makes every solve away from the factorised state refactorise.
            car.system_mut().settings.max_refinements = 0;
        }
        let before = car.system().solver_stats();
        let mut a1 = Vec::new();
        for k in 0..2000 {
            let [z, dz, _] = f.eval(k as f64 * 1e-3);
            car.set_road_hold(z, dz, 0.0);
            car.advance(1e-3, 1e-3).unwrap();
            a1.push(car.outputs().a1);
            let (p, v) = car.system().violation();
            assert!(p < 1e-8 && v < 1e-8, "violation {p:e} {v:e}");
        }
        let after = car.system().solver_stats();
        (a1, after.factorizations - before.factorizations, after)
    };
    let (refined, factorizations, stats) = run(true);
    println!("2000 steps with outputs: {stats:?}");
    let interval = u64::from(Settings::default().refactorization_interval);
    assert!(
        factorizations <= 2000 / interval + 1,
        "{factorizations} factorisations for interval {interval}: {stats:?}"
    );
    assert_eq!(stats.refactorizations, 0, "{stats:?}");
    let (direct, direct_factorizations, direct_stats) = run(false);
    println!("without refinement: {direct_stats:?}");
    assert!(direct_factorizations > 3 * 2000, "{direct_stats:?}");
    let rms = (direct.iter().map(|x| x * x).sum::<f64>() / direct.len() as f64).sqrt();
    let diff = (refined
        .iter()
        .zip(&direct)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / direct.len() as f64)
        .sqrt();
    println!(
        "refined vs refactorised: RMS difference of a1 {:.2e} of RMS",
        diff / rms
    );
    // λ is refined to a relative residual of 1e-8 (Settings::refinement_tolerance).
    assert!(diff < 1e-7 * rms, "{diff} vs {rms}");
}

/// A factorisation serves several steps and the next step's first solve starts from the last λ,
/// so a copy of a running system continues bit-identically only with its whole state value
/// (bodies, solver memory): the body states alone are not enough. The flat (serialised) form of
/// the state does the same, with the factorisation rebuilt at its poses.
#[test]
fn state_value_makes_a_copy_continue_bit_identically() {
    let f = road_function(&iso8608_entry(20.0, 3, 256e-6, 0.1));
    let new_car =
        || QuarterCar::new(&QuarterCarParams::default(), Road::External { z0: 0.0 }).unwrap();
    let steps = |car: &mut QuarterCar, from: usize, to: usize| -> Vec<u64> {
        (from..to)
            .map(|k| {
                let [z, dz, _] = f.eval(k as f64 * 1e-3);
                car.set_road_hold(z, dz, 0.0);
                car.advance(1e-3, 1e-3).unwrap();
                car.outputs().a1.to_bits()
            })
            .collect()
    };
    let mut original = new_car();
    // After 502 steps the factorisation in use is older than the last step (interval 4).
    steps(&mut original, 0, 502);
    let snapshot = original.system().snapshot();
    let flat = snapshot.to_values();
    let mut with_state = new_car();
    with_state.system_mut().restore(&snapshot).unwrap();
    let mut from_flat = new_car();
    from_flat
        .system_mut()
        .restore(&SystemState::from_values(&flat).unwrap())
        .unwrap();
    let mut states_only = new_car();
    for (i, s) in original.system().states().as_slice().iter().enumerate() {
        *states_only.system_mut().states_mut().body_mut(i) = *s;
    }
    states_only.system_mut().set_time(original.time());
    let expected = steps(&mut original, 502, 600);
    assert_eq!(steps(&mut with_state, 502, 600), expected);
    assert_eq!(steps(&mut from_flat, 502, 600), expected);
    assert_ne!(steps(&mut states_only, 502, 600), expected);
    // A truncated or foreign flat state is refused.
    assert!(SystemState::from_values(&flat[..flat.len() - 1]).is_err());
    let pendulum = suspension_fmu::mbs::file::MechanismFile::from_json(include_str!(
        "../mechanisms/pendulum.json"
    ))
    .unwrap()
    .build_system()
    .unwrap();
    assert!(new_car().system_mut().restore(pendulum.state()).is_err());
}
