//! FMUs whose models own element states (the two-chamber hydraulic damper, `damper_model` 2):
//! the states are part of the FMU state, so a state taken mid-run continues bit-identically, and
//! one deserialized into a fresh instance, whose inputs were never set, reports the same outputs
//! at once and continues the same. The CvsaDamper FMU's hydraulic model, driven through the C
//! ABI, reproduces the map like the physics does.

mod common;

use common::{assert_ok, instantiated, open_model, real_outputs, vrs};
use suspension_fmu::physics::cvsa_damper::CvsaMap;
use suspension_fmu_host::{Fmu, FmuState, Instance};

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.variable(name)
        .unwrap_or_else(|| panic!("{}: no {name}", fmu.model_name()))
        .value_reference
}

/// Instantiated with the hydraulic damper, initialised at t = 0, no stop time.
fn hydraulic(fmu: &Fmu, name: &str) -> Instance {
    let instance = fmu.instantiate(name, false).unwrap();
    assert_ok(instance.setup_experiment(None, 0.0, None), "setup");
    assert_ok(
        instance.set_integer(&[vr(fmu, "damper_model")], &[2]),
        "damper_model = 2",
    );
    assert_ok(instance.enter_initialization_mode(), "enter");
    assert_ok(instance.exit_initialization_mode(), "exit");
    instance
}

/// Inputs at step k: a stroke for the damper, a road and a valve current for the corner.
fn inputs_at(fmu: &Fmu, k: usize) -> (Vec<u32>, Vec<f64>) {
    let t = k as f64 * 1e-3;
    let w = 2.0 * std::f64::consts::PI * 1.3;
    let pairs: Vec<(&str, f64)> = if fmu.model_name() == "CvsaDamper" {
        vec![
            ("rattle_extension", 0.04 * (w * t).sin()),
            ("rattle_velocity", 0.04 * w * (w * t).cos()),
            ("current", 0.9 + 0.5 * (3.0 * t).sin()),
        ]
    } else {
        vec![
            ("z_road", 0.03 * (w * t).sin()),
            ("dz_road", 0.03 * w * (w * t).cos()),
            ("i_valve", 0.95 + 0.6 * (2.0 * t).sin()),
        ]
    };
    (
        pairs.iter().map(|(n, _)| vr(fmu, n)).collect(),
        pairs.iter().map(|(_, v)| *v).collect(),
    )
}

/// Steps k0..k1 and returns the bits of every Real output after each step.
fn steps(fmu: &Fmu, instance: &Instance, k0: usize, k1: usize) -> Vec<u64> {
    let outputs = vrs(&real_outputs(fmu));
    let mut bits = Vec::new();
    for k in k0..k1 {
        let (v, x) = inputs_at(fmu, k);
        assert_ok(instance.set_real(&v, &x), "set inputs");
        assert_ok(instance.do_step(k as f64 * 1e-3, 1e-3, true), "doStep");
        let (status, y) = instance.get_real(&outputs);
        assert_ok(status, "get outputs");
        assert!(y.iter().all(|x| x.is_finite()), "{y:?}");
        bits.extend(y.iter().map(|x| x.to_bits()));
    }
    bits
}

#[test]
fn hydraulic_states_mid_run_continue_bit_identically_also_in_a_fresh_instance() {
    for name in ["CvsaDamper", "DoubleWishbone"] {
        let fmu = open_model(name).unwrap_or_else(|| panic!("no {name} FMU under test"));
        let a = hydraulic(&fmu, "a");
        steps(&fmu, &a, 0, 377);
        let mut state = FmuState::null();
        assert_ok(a.get_fmu_state(&mut state), "get state");
        let (status, bytes) = a.serialize_fmu_state(state);
        assert_ok(status, "serialize");
        let outputs = vrs(&real_outputs(&fmu));
        let (_, at_snapshot) = a.get_real(&outputs);
        let expected = steps(&fmu, &a, 377, 600);

        // The same instance, back to the state.
        assert_ok(a.set_fmu_state(state), "set state");
        assert_eq!(steps(&fmu, &a, 377, 600), expected, "{name}: set state");

        // A fresh instance (inputs never set, default damper model), from the bytes.
        let b = instantiated(&fmu, "b");
        assert_ok(b.enter_initialization_mode(), "enter");
        assert_ok(b.exit_initialization_mode(), "exit");
        let mut restored = FmuState::null();
        assert_ok(
            b.deserialize_fmu_state(&bytes, &mut restored),
            "deserialize",
        );
        assert_ok(b.set_fmu_state(restored), "set deserialized");
        let (status, now) = b.get_real(&outputs);
        assert_ok(status, "outputs after restore");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&now), bits(&at_snapshot), "{name}: outputs at once");
        assert_eq!(steps(&fmu, &b, 377, 600), expected, "{name}: deserialized");
    }
}

/// The CvsaDamper FMU's hydraulic model under a slow stroke (5 cm at 0.25 Hz, inputs every
/// 1 ms) follows the map it is calibrated to within 5 % RMS where |v| > 0.03 m/s, the static gas
/// force taken out (the FMU reports it in `force`; it is −(p_g − p_atm) A_r, about −62 N here).
#[test]
fn cvsa_damper_fmu_hydraulic_model_follows_the_map() {
    let fmu = open_model("CvsaDamper").expect("no CvsaDamper FMU under test");
    let instance = hydraulic(&fmu, "sweep");
    let (x, v, i, f) = (
        vr(&fmu, "rattle_extension"),
        vr(&fmu, "rattle_velocity"),
        vr(&fmu, "current"),
        vr(&fmu, "force"),
    );
    let (w, amplitude, current) = (2.0 * std::f64::consts::PI * 0.25, 0.05, 1.2);
    let map = CvsaMap::REFERENCE;
    let (mut model, mut reference) = (Vec::new(), Vec::new());
    let (_, rest) = instance.get_real(&[f]);
    let gas = rest[0];
    assert!((gas + 61.37).abs() < 0.1, "static force at rest {gas}");
    for k in 0..8000 {
        let t = k as f64 * 1e-3;
        let velocity = amplitude * w * (w * t).cos();
        assert_ok(
            instance.set_real(&[x, v, i], &[amplitude * (w * t).sin(), velocity, current]),
            "inputs",
        );
        assert_ok(instance.do_step(t, 1e-3, true), "doStep");
        let (_, y) = instance.get_real(&[f]);
        // The second cycle; the force after the step from t with the velocity held.
        if k >= 4000 && velocity.abs() > 0.03 {
            model.push(y[0] - gas);
            reference.push(map.force(current, velocity));
        }
    }
    let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
    let error: Vec<f64> = model.iter().zip(&reference).map(|(a, b)| a - b).collect();
    let relative = rms(&error) / rms(&reference);
    println!(
        "CvsaDamper FMU, hydraulic: {:.2} % RMS off the map",
        100.0 * relative
    );
    assert!(relative < 0.05, "{relative}");
}
