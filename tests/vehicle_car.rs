//! The full car on the four-poster rig (`mechanisms/full_car.json`): static equilibrium, natural
//! frequencies against the hand models of `tests/data/full_car_hand_model.json` (derived
//! independently in `docs/full_car_hand_model.md`), symmetry, lift-off and dissipation.
use suspension_fmu::mbs::linear::{Mode, linearize};
use suspension_fmu::vehicle::car::{Car, CarStructure};
use suspension_fmu::vehicle::damper::DamperModel;

fn linear_car() -> Car {
    let structure = CarStructure {
        damper: DamperModel::Linear,
        ..CarStructure::default()
    };
    Car::build(&structure, &[], [0.0; 4]).unwrap()
}

fn hand_model(model: &str, mode: &str) -> f64 {
    let text = include_str!("data/full_car_hand_model.json");
    let data: serde_json::Value = serde_json::from_str(text).unwrap();
    let v = if model == "linkage" {
        &data[model][mode]
    } else {
        &data[model]["frequencies"][mode]
    };
    v.as_f64().unwrap_or_else(|| panic!("{model}.{mode}"))
}

#[test]
fn static_equilibrium_carries_the_weight_with_the_specified_axle_split() {
    let car = linear_car();
    let loads = car.static_loads();
    let weight = 9.81 * (1660.0 + 2.0 * (5.0 + 3.0 + 42.0) + 2.0 * (5.0 + 3.0 + 37.0));
    let total: f64 = loads.iter().sum();
    println!("tyre loads {loads:?}, total {total} N, weight {weight} N");
    assert!(
        (total - weight).abs() < 1e-6 * weight,
        "{total} vs {weight}"
    );
    let front = (loads[0] + loads[1]) / total;
    assert!((front - 0.55).abs() < 1e-6, "front share {front}");
    // The design position is the equilibrium at the design load: the specified loads.
    for (k, expected) in [4990.8375, 4990.8375, 4083.4125, 4083.4125]
        .iter()
        .enumerate()
    {
        assert!((loads[k] - expected).abs() < 1e-3, "{k}: {}", loads[k]);
    }
    let (p, v) = car.system().violation();
    assert!(p < 1e-10 && v < 1e-10);
}

/// The body mode whose shape is mostly chassis coordinate `dof` (2 heave, 3 roll, 4 pitch).
fn body_mode(modes: &[Mode], dof: usize) -> f64 {
    modes
        .iter()
        .filter(|m| m.frequency_hz > 0.5)
        .max_by(|a, b| {
            let share = |m: &Mode| m.shape[dof].powi(2) / m.shape.norm_squared();
            share(a).total_cmp(&share(b))
        })
        .unwrap()
        .frequency_hz
}

#[test]
fn heave_pitch_and_roll_frequencies_match_the_hand_models() {
    let mut car = linear_car();
    let chassis = car.system().body_index("chassis").unwrap();
    assert_eq!(
        chassis, 0,
        "the chassis is the first body (shape columns 0..6)"
    );
    let modes = linearize(car.system_mut()).modes().unwrap();
    for (name, dof) in [("heave", 2), ("roll", 3), ("pitch", 4)] {
        let f = body_mode(&modes, dof);
        let (exact, corrected) = (hand_model("linkage", name), hand_model("corrected", name));
        println!(
            "{name}: engine {f:.6} Hz, linkage model {exact:.6} ({:+.1e}), corrected hand model {corrected:.4} ({:+.2} %)",
            f / exact - 1.0,
            100.0 * (f / corrected - 1.0)
        );
        assert!(
            (f / corrected - 1.0).abs() < 0.02,
            "{name}: {f} vs {corrected}"
        );
        assert!((f / exact - 1.0).abs() < 1e-6, "{name}: {f} vs {exact}");
    }
}

#[test]
fn identical_left_and_right_roads_give_no_roll() {
    let mut car = linear_car();
    let mut worst: f64 = 0.0;
    for k in 0..1500 {
        let t = k as f64 * 1e-3;
        let (front, rear) = ((2.0 * t).sin(), (2.0 * t + 1.0).sin());
        let (df, dr) = (2.0 * (2.0 * t).cos(), 2.0 * (2.0 * t + 1.0).cos());
        for (corner, z, dz) in [(0, front, df), (1, front, df), (2, rear, dr), (3, rear, dr)] {
            car.set_road_hold(corner, 0.02 * z, 0.02 * dz, 0.0);
        }
        car.advance(1e-3, 1e-3).unwrap();
        let s = car.signals();
        worst = worst.max(s.body[1].abs()).max(s.body_rate[1].abs());
        assert!((s.a_body[0] - s.a_body[1]).abs() < 1e-9 * s.a_body[0].abs().max(1.0));
    }
    println!("largest roll angle or rate: {worst:e}");
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn a_wheel_lifting_off_stays_finite_and_the_tyre_never_pulls() {
    let mut car = linear_car();
    let mut lifted = 0;
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        // 4 cm at 12 Hz under the front left wheel: near wheel hop, the wheel leaves the post.
        let w = 2.0 * std::f64::consts::PI * 12.0;
        car.set_road_hold(0, 0.04 * (w * t).sin(), 0.04 * w * (w * t).cos(), 0.0);
        car.advance(1e-3, 1e-3).unwrap();
        let s = car.signals();
        assert!(s.f_tyre.iter().all(|f| f.is_finite() && *f >= 0.0), "{s:?}");
        assert!(s.violation.0 < 1e-9 && s.violation.1 < 1e-9);
        if s.f_tyre[0] == 0.0 {
            lifted += 1;
        }
    }
    println!("front left off the post in {lifted} of 2000 steps");
    assert!(lifted > 50, "{lifted}");
}

#[test]
fn a_chassis_of_a_few_centimetres_radius_of_gyration_is_refused_naming_the_axis() {
    // A 9530 kg chassis with I_yy = 11 kg m²: √(11 / 9530) = 0.034 m in pitch, below the
    // 0.3 m of any car body; roll √(600 / 9530) = 0.251 m too, so pitch alone is moved with
    // I_xx raised: √(3000 / 9530) = 0.561 m.
    let values = [
        ("chassis.mass", 9530.0),
        ("chassis.inertia.xx", 3000.0),
        ("chassis.inertia.yy", 11.0),
        ("chassis.inertia.zz", 12_000.0),
    ];
    let Err(e) = Car::build(&CarStructure::default(), &values, [0.0; 4]) else {
        panic!("a 3 cm radius of gyration was accepted");
    };
    let message = e.to_string();
    assert!(
        message.contains("radius of gyration about y (pitch) is 0.034 m"),
        "{message}"
    );
    // The default body (0.60, 1.30, 1.37 m) is a car's.
    assert!(
        Car::build(
            &CarStructure::default(),
            &[("chassis.mass", 1660.0)],
            [0.0; 4]
        )
        .is_ok()
    );
}
