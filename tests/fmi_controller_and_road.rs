//! SuspensionController and FourPosterRoad through the Rust host: the controller's currents
//! against a scalar re-derivation (analytic leaky-integrator response, least-norm heave force
//! split, closed-form inverse damper map), the passive mode, the road's amplitude and rear
//! delay, and interleaved instances that differ (the generic concurrency test's input patterns
//! leave both models' outputs alike, see tests/fmi_concurrency.rs).

mod common;

use common::*;
use std::f64::consts::PI;
use suspension_fmu_host::{Fmu, Instance};

const CORNERS: [&str; 4] = ["FL", "FR", "RL", "RR"];

fn names(prefix: &str) -> Vec<String> {
    CORNERS.iter().map(|c| format!("{prefix}_{c}")).collect()
}

fn vrs_of(fmu: &Fmu, names: &[String]) -> Vec<u32> {
    names.iter().map(|n| fmu.vr(n).unwrap()).collect()
}

fn controller() -> Fmu {
    open_model("SuspensionController").expect("SuspensionController is packed")
}

fn road() -> Fmu {
    open_model("FourPosterRoad").expect("FourPosterRoad is packed")
}

/// Instantiated with these Real and Integer start values, then initialized at t = 0.
fn started(fmu: &Fmu, reals: &[(&str, f64)], integers: &[(&str, i32)]) -> Instance {
    let instance = instantiated(fmu, "physics");
    for (name, value) in reals {
        assert_ok(instance.set_real(&[fmu.vr(name).unwrap()], &[*value]), name);
    }
    for (name, value) in integers {
        assert_ok(
            instance.set_integer(&[fmu.vr(name).unwrap()], &[*value]),
            name,
        );
    }
    assert_ok(instance.enter_initialization_mode(), "enter");
    assert_ok(instance.exit_initialization_mode(), "exit");
    instance
}

/// The closed-form inverse of the reference CVSA map with v_eps = 0.01 m/s, floor i_min,
/// plus the bias, saturated.
fn scalar_current(force: f64, v: f64, bias: f64) -> f64 {
    let command = if force * v > 0.0 {
        let v_reg = if v >= 0.0 { v.max(0.01) } else { v.min(-0.01) };
        let th = (v_reg / 0.1).tanh();
        let s = if v_reg >= 0.0 { 1.0 } else { 0.5 };
        let u = (force / s - 400.0 * th - 800.0 * v_reg) / (2600.0 * th + 2200.0 * v_reg);
        0.3 + 1.3 * u.clamp(0.0, 1.0)
    } else {
        0.3
    };
    (command + bias).clamp(0.3, 1.6)
}

#[test]
fn a_held_heave_acceleration_gives_the_skyhook_currents() {
    let fmu = controller();
    let instance = started(&fmu, &[], &[]);
    let (a_vrs, v_vrs, i_vrs) = (
        vrs_of(&fmu, &names("a_body")),
        vrs_of(&fmu, &names("v_rattle")),
        vrs_of(&fmu, &names("i_valve")),
    );
    // The body accelerates upward at 3 m/s² everywhere; the dampers extend at 0.15 m/s.
    assert_ok(instance.set_real(&a_vrs, &[3.0; 4]), "a");
    assert_ok(instance.set_real(&v_vrs, &[0.15; 4]), "v");
    let (h, omega) = (1e-3, 2.0 * PI * 0.25);
    // A pure heave force F = −K_heave v_h with zero moments, split least-norm: each corner
    // carries F x_other / (2 (x_f − x_r)) (x_f = 1.2716, x_r = −1.5714 m from the CoG).
    let (x_f, x_r) = (1.271643072, -1.571356928);
    let share = [-x_r, -x_r, x_f, x_f].map(|x: f64| x / (2.0 * (x_f - x_r)));
    let mut t = 0.0;
    let mut above_floor = 0;
    for n in 0..=600 {
        // The currents read at t_n follow the state at t_n and the inputs held since t_0.
        let v_h = 3.0 * (1.0 - (-omega * t).exp()) / omega;
        let (status, currents) = instance.get_real(&i_vrs);
        assert_ok(status, "currents");
        for (i, current) in currents.iter().enumerate() {
            let expected = scalar_current(13_000.0 * v_h * share[i], 0.15, 0.1);
            assert!(
                (current - expected).abs() < 1e-9,
                "t {t}, corner {}: {current} vs {expected}",
                CORNERS[i]
            );
            above_floor += usize::from(*current > 0.4 + 1e-9);
        }
        assert_ok(instance.do_step(t, h, true), "step");
        t = (n + 1) as f64 * h;
    }
    assert!(
        above_floor > 1000,
        "the skyhook must act: {above_floor} currents above the floor"
    );
}

#[test]
fn the_passive_mode_holds_i_passive_whatever_the_inputs() {
    let fmu = controller();
    let instance = started(&fmu, &[("i_passive", 1.1)], &[("controller_mode", 0)]);
    let inputs: Vec<u32> = [names("a_body"), names("v_rattle")]
        .concat()
        .iter()
        .map(|n| fmu.vr(n).unwrap())
        .collect();
    let outputs = vrs_of(&fmu, &names("i_valve"));
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let u: Vec<f64> = (0..8)
            .map(|j| 5.0 * (0.3 * k as f64 + j as f64).sin())
            .collect();
        assert_ok(instance.set_real(&inputs, &u), "inputs");
        assert_eq!(instance.get_real(&outputs).1, vec![1.1; 4]);
        assert_ok(instance.do_step(t, 1e-3, true), "step");
    }
}

/// Steps `instance` with inputs `u(k)`, returning the bits of every output after every step.
fn trajectory_step(fmu: &Fmu, instance: &Instance, k: usize, u: &[f64]) -> Vec<u64> {
    let inputs = vrs(&real_inputs(fmu));
    assert_ok(instance.set_real(&inputs, u), "inputs");
    assert_ok(
        instance.do_step(k as f64 * 1e-3, 1e-3, true),
        "interleaved step",
    );
    let (status, y) = instance.get_real(&vrs(&real_outputs(fmu)));
    assert_ok(status, "outputs");
    y.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn interleaved_instances_that_differ_give_their_solo_results() {
    // Controller: two slow, strong input patterns (body motion at 1.3 and 1.7 Hz).
    let fmu = controller();
    let pattern = |f: f64, k: usize| -> Vec<f64> {
        let t = k as f64 * 1e-3;
        let a = 6.0 * (2.0 * PI * f * t).sin();
        let v = 0.1 * (2.0 * PI * f * t).cos();
        vec![a, a, 0.5 * a, 0.5 * a, v, v, v, -v]
    };
    let solo = |f: f64| -> Vec<u64> {
        let i = started(&fmu, &[], &[]);
        (0..400)
            .flat_map(|k| trajectory_step(&fmu, &i, k, &pattern(f, k)))
            .collect()
    };
    let (solo_a, solo_b) = (solo(1.3), solo(1.7));
    assert_ne!(solo_a, solo_b);
    let (a, b) = (started(&fmu, &[], &[]), started(&fmu, &[], &[]));
    let (mut bits_a, mut bits_b) = (Vec::new(), Vec::new());
    for k in 0..400 {
        bits_a.extend(trajectory_step(&fmu, &a, k, &pattern(1.3, k)));
        bits_b.extend(trajectory_step(&fmu, &b, k, &pattern(1.7, k)));
    }
    assert_eq!(bits_a, solo_a);
    assert_eq!(bits_b, solo_b);

    // Road: two seeds.
    let fmu = road();
    let solo = |seed: i32| -> Vec<u64> {
        let i = started(&fmu, &[], &[("road_seed", seed)]);
        (0..400)
            .flat_map(|k| trajectory_step(&fmu, &i, k, &[]))
            .collect()
    };
    let (solo_a, solo_b) = (solo(1), solo(2));
    assert_ne!(solo_a, solo_b);
    let (a, b) = (
        started(&fmu, &[], &[("road_seed", 1)]),
        started(&fmu, &[], &[("road_seed", 2)]),
    );
    let (mut bits_a, mut bits_b) = (Vec::new(), Vec::new());
    for k in 0..400 {
        bits_a.extend(trajectory_step(&fmu, &a, k, &[]));
        bits_b.extend(trajectory_step(&fmu, &b, k, &[]));
    }
    assert_eq!(bits_a, solo_a);
    assert_eq!(bits_b, solo_b);
}

/// z_road of the four posts after every step of `h` over `steps`, from t = 0.
fn road_heights(instance: &Instance, fmu: &Fmu, h: f64, steps: usize) -> Vec<[f64; 4]> {
    let z = vrs_of(fmu, &names("z_road"));
    (0..steps)
        .map(|k| {
            assert_ok(instance.do_step(k as f64 * h, h, true), "step");
            let (status, values) = instance.get_real(&z);
            assert_ok(status, "z");
            [values[0], values[1], values[2], values[3]]
        })
        .collect()
}

#[test]
fn the_white_noise_road_peaks_at_its_amplitude() {
    let fmu = road();
    for (amplitude, seed) in [(0.042, 1), (0.02, 77)] {
        let instance = started(
            &fmu,
            &[("road_amplitude", amplitude)],
            &[("road_seed", seed)],
        );
        let heights = road_heights(&instance, &fmu, 1e-3, 12_000);
        let peak = heights.iter().flatten().fold(0.0f64, |m, z| m.max(z.abs()));
        assert!(
            peak <= amplitude * (1.0 + 1e-12) && peak > 0.995 * amplitude,
            "max |z| {peak} for amplitude {amplitude}"
        );
    }
}

#[test]
fn the_iso_road_rear_posts_repeat_the_front_ones_a_wheelbase_later() {
    let fmu = road();
    // 20 m/s and 2.843 m: 0.14215 s, 2843 steps of 50 µs.
    let instance = started(&fmu, &[], &[("road_type", 1)]);
    let heights = road_heights(&instance, &fmu, 5e-5, 8000);
    let lag = 2843;
    for k in 0..heights.len() - lag {
        let (front, rear) = (heights[k], heights[k + lag]);
        assert!((front[0] - rear[2]).abs() < 1e-9, "left at step {k}");
        assert!((front[1] - rear[3]).abs() < 1e-9, "right at step {k}");
    }
    assert!(heights[6000][0] != 0.0 && heights[6000][0] != heights[6000][1]);
}
