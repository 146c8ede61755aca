//! The metrics against closed forms: sines (RMS over [2, T] not a whole number of periods),
//! ramps, steps, and the Wk gain of the ISO 2631-1 table.

use super::*;
use std::f64::consts::PI;

const STATIC: [f64; 4] = [4990.0, 4990.0, 4083.0, 4083.0];

/// RMS of A sin(ω t + φ) over [t0, t1]: mean of A² sin² = A²/2 − A² [sin 2(ωt+φ)]/(4ω (t1 − t0)).
fn sine_rms(a: f64, w: f64, phi: f64, t0: f64, t1: f64) -> f64 {
    let s = |t: f64| (2.0 * (w * t + phi)).sin();
    (a * a / 2.0 - a * a * (s(t1) - s(t0)) / (4.0 * w * (t1 - t0))).sqrt()
}

/// Runs `signal(t)` from 0 to `stop` at step `h` and returns the metrics.
fn run(h: f64, stop: f64, signal: impl Fn(f64) -> RideSample) -> RideValues {
    let mut metrics = RideMetrics::new(STATIC, h);
    let steps = (stop / h).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * h;
        metrics.update(t, &signal(t));
    }
    metrics.values()
}

#[test]
fn sine_rms_and_minimum_match_the_closed_forms() {
    let (w, stop) = (2.0 * PI * 1.3, 11.87);
    let amp_a = [0.5, 0.8, 1.1, 0.3];
    let amp_x = [0.01, 0.02, 0.015, 0.03];
    let depth = [0.2, 0.35, 0.5, 0.1];
    let values = run(1e-3, stop, |t| RideSample {
        body_acceleration: std::array::from_fn(|i| amp_a[i] * (w * t + i as f64).sin()),
        rattle: std::array::from_fn(|i| amp_x[i] * (w * t - 0.3 * i as f64).sin()),
        tyre_force: std::array::from_fn(|i| STATIC[i] * (1.0 + depth[i] * (w * t).cos())),
        cog_acceleration: 0.0,
    });
    let mean = |f: &dyn Fn(usize) -> f64| (0..4).map(f).sum::<f64>() / 4.0;
    let comfort = mean(&|i| sine_rms(amp_a[i], w, i as f64, 2.0, stop));
    let travel = mean(&|i| sine_rms(amp_x[i], w, -0.3 * i as f64, 2.0, stop));
    let load = mean(&|i| sine_rms(STATIC[i] * depth[i], w, PI / 2.0, 2.0, stop));
    // Troughs of cos inside the window: min ratio 1 − depth (to O(h²)).
    let handling = 100.0 * mean(&|i| 1.0 - depth[i]);
    // Linear between 1 ms samples: the mean square is low by about (ω h)²/6 = 1.1e-5.
    let close = |x: f64, y: f64| (x - y).abs() <= 2e-5 * y.abs();
    assert!(close(values.f_comfort, comfort), "{values:?} vs {comfort}");
    assert!(close(values.travel_rms, travel), "{values:?} vs {travel}");
    assert!(close(values.tyre_load_rms, load), "{values:?} vs {load}");
    assert!(
        close(values.f_handling, handling),
        "{values:?} vs {handling}"
    );
    assert_eq!(values.a_wk_rms, 0.0);
}

#[test]
fn nothing_before_two_seconds_counts() {
    // Violent until 1.9 s (wheels off the ground, 50 m/s²), still from 1.95 s on.
    let values = run(1e-3, 5.0, |t| {
        let violent = t < 1.9;
        RideSample {
            body_acceleration: [if violent { 50.0 } else { 0.0 }; 4],
            rattle: [if violent { 0.1 } else { 0.0 }; 4],
            tyre_force: if violent { [0.0; 4] } else { STATIC },
            cog_acceleration: 0.0,
        }
    });
    assert_eq!(values.f_comfort, 0.0);
    assert_eq!(values.travel_rms, 0.0);
    assert_eq!(values.tyre_load_rms, 0.0);
    assert_eq!(values.f_handling, 100.0);
}

#[test]
fn a_window_starting_inside_a_step_integrates_from_two_seconds() {
    // Steps of 0.3 s: 1.8 -> 2.1 straddles the start. A ramp q = t is linear between samples,
    // so its mean square over [2, T] is exact: (T³ − 8) / (3 (T − 2)).
    let stop = 6.0;
    let values = run(0.3, stop, |t| RideSample {
        body_acceleration: [t; 4],
        rattle: [0.0; 4],
        // A dip that is deepest at 1.8 s (before the window) and rises linearly after it:
        // the window sees its value at 2 s first, interpolated.
        tyre_force: std::array::from_fn(|i| STATIC[i] * (0.5 + 0.5 * (t - 1.8).abs().min(1.0))),
        cog_acceleration: 0.0,
    });
    let expected = ((stop.powi(3) - 8.0) / (3.0 * (stop - 2.0))).sqrt();
    assert!(
        (values.f_comfort - expected).abs() < 1e-12 * expected,
        "{} vs {expected}",
        values.f_comfort
    );
    // min over [2, T] of 0.5 + 0.5 (t − 1.8) is at t = 2: 0.6.
    assert!(
        (values.f_handling - 60.0).abs() < 1e-9,
        "{}",
        values.f_handling
    );
}

#[test]
fn before_the_window_the_car_counts_as_undisturbed() {
    let values = run(1e-3, 1.5, |_| RideSample {
        body_acceleration: [3.0; 4],
        rattle: [0.05; 4],
        tyre_force: [100.0; 4],
        cog_acceleration: 3.0,
    });
    assert_eq!(
        values,
        RideValues {
            f_comfort: 0.0,
            f_handling: 100.0,
            travel_rms: 0.0,
            tyre_load_rms: 0.0,
            a_wk_rms: 0.0,
        }
    );
}

#[test]
fn the_weighted_rms_of_a_sine_carries_the_wk_gain() {
    // |Wk| from the ISO 2631-1 table; a sine of amplitude 2 m/s² at the centre of gravity.
    for (f, gain) in [(1.0, 0.482), (5.0, 1.039), (16.0, 0.769)] {
        for h in [1e-3, 2e-3] {
            let w = 2.0 * PI * f;
            let values = run(h, 42.0, |t| RideSample {
                cog_acceleration: 2.0 * (w * t).sin(),
                tyre_force: STATIC,
                ..RideSample::default()
            });
            let expected = gain * sine_rms(2.0, w, 0.0, 2.0, 42.0);
            // 2 ms steps: sub-steps of 1 ms on the linearly interpolated input, whose droop
            // (sinc²(π f h)) is 0.3 % at 16 Hz.
            assert!(
                (values.a_wk_rms / expected - 1.0).abs() < 0.012,
                "{f} Hz, h {h}: {} vs {expected}",
                values.a_wk_rms
            );
        }
    }
}
