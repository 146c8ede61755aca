//! The semi-active corner: the double A-arm quarter car with the CVSA damper of "Optimization of
//! mechatronic systems: application to a modern car equipped with a semi-active suspension" (map
//! and two-chamber hydraulic), and the hydraulic damper on its own under prescribed motion.
use suspension_fmu::mbs::integrator::{ARK3, StiffOde, esdirk_step};
use suspension_fmu::physics::cvsa_damper::CvsaMap;
use suspension_fmu::physics::hydraulic_damper::{Operating, TwoChamber};
use suspension_fmu::vehicle::damper::DamperModel;
use suspension_fmu::vehicle::double_a_arm::{
    QuarterCar, QuarterCarParams, QuarterCarStructure, Road,
};
use suspension_fmu::vehicle::road::iso8608_entry;

fn car(model: DamperModel, road: Road) -> QuarterCar {
    let params = QuarterCarParams::default();
    let structure = QuarterCarStructure {
        damper: model,
        ..params.structure()
    };
    QuarterCar::build(&structure, &params.paths(), road).unwrap()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    rms(&d)
}

/// a1 and the damper force every millisecond over `t_end` with internal step `h`, and the
/// largest constraint violation.
fn ride(model: DamperModel, gd0: f64, t_end: f64, h: f64) -> (Vec<f64>, Vec<f64>, f64) {
    let mut c = car(model, Road::Function(iso8608_entry(20.0, 7, gd0, 0.5)));
    let (mut a, mut f, mut worst) = (Vec::new(), Vec::new(), 0.0_f64);
    for _ in 0..(t_end / 1e-3).round() as usize {
        c.advance(1e-3, h).unwrap();
        let o = c.outputs();
        assert!(o.a1.is_finite() && o.damper.force.is_finite());
        a.push(o.a1);
        f.push(o.damper.force);
        worst = worst.max(o.violation.0).max(o.violation.1);
    }
    (a, f, worst)
}

/// On ISO 8608 class C and D roads at 20 m/s the hydraulic damper's stiff chamber pressures
/// (time constants of microseconds) integrate stably in the 1 ms step, and the body
/// acceleration and damper force agree with a reference at a 100 times smaller step.
#[test]
fn hydraulic_corner_is_stable_at_1ms_and_matches_a_100x_finer_reference() {
    for (class, gd0) in [("C", 256e-6), ("D", 1024e-6)] {
        let (a, f, violation) = ride(DamperModel::Hydraulic, gd0, 1.5, 1e-3);
        let (a_ref, f_ref, _) = ride(DamperModel::Hydraulic, gd0, 1.5, 1e-5);
        let (ea, ef) = (
            rms_difference(&a, &a_ref) / rms(&a_ref),
            rms_difference(&f, &f_ref) / rms(&f_ref),
        );
        println!(
            "class {class}: a1 RMS {:.3} m/s², error {ea:.2e}; damper force RMS {:.1} N, error {ef:.2e}; violation {violation:.1e}",
            rms(&a_ref),
            rms(&f_ref)
        );
        assert!(violation < 1e-9, "{class}: violation {violation}");
        assert!(ea < 2e-3 && ef < 2e-3, "class {class}: {ea} {ef}");
    }
}

/// 12 s of the class D road with the hydraulic damper: finite, and the constraints held.
#[test]
fn hydraulic_corner_runs_12_s_on_class_d() {
    let (a, f, violation) = ride(DamperModel::Hydraulic, 1024e-6, 12.0, 1e-3);
    println!(
        "class D 12 s: a1 RMS {:.3}, damper force RMS {:.1} N, violation {violation:.1e}",
        rms(&a),
        rms(&f)
    );
    assert!(violation < 1e-9, "{violation}");
    assert!(rms(&a) > 0.5 && rms(&a) < 20.0);
}

/// The hydraulic damper on its own: extension x(t) prescribed, its states integrated by the
/// engine's L-stable implicit stages (the same ones the CVSA damper FMU uses).
struct Driven<'a> {
    damper: &'a TwoChamber,
    map: &'a CvsaMap,
    current: f64,
    /// (extension, velocity) at time t.
    motion: &'a dyn Fn(f64) -> (f64, f64),
}

impl Driven<'_> {
    fn at(&self, t: f64) -> Operating {
        let (extension, velocity) = (self.motion)(t);
        Operating {
            extension,
            velocity,
            current: self.current,
        }
    }
}

impl StiffOde for Driven<'_> {
    fn dim(&self) -> usize {
        3
    }
    fn rates(&self, t: f64, y: &[f64], out: &mut [f64]) {
        self.damper.rates(self.map, self.at(t), y, out, None);
    }
    fn jacobian(&self, t: f64, y: &[f64], out: &mut [f64]) {
        let mut r = [0.0; 3];
        self.damper
            .rates(self.map, self.at(t), y, &mut r, Some(out));
    }
    fn tolerance(&self, k: usize) -> f64 {
        if k == 2 { 1e-15 } else { 1e-3 }
    }
}

/// (time, velocity, force minus the static gas force, total force) at steps of 0.1 ms over
/// `duration`, and the states at the end.
fn drive(
    current: f64,
    motion: &dyn Fn(f64) -> (f64, f64),
    duration: f64,
) -> (Vec<[f64; 4]>, [f64; 3]) {
    let (damper, map) = (TwoChamber::REFERENCE, CvsaMap::REFERENCE);
    let ode = Driven {
        damper: &damper,
        map: &map,
        current,
        motion,
    };
    let h = 1e-4;
    let mut y = damper.steady_state(0.0);
    let steps = (duration / h).round() as usize;
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * h;
        esdirk_step(&ode, &ARK3, t, h, &mut y, 30).unwrap();
        let v = ode.at(t + h).velocity;
        let force = damper.force(v, &y);
        out.push([t + h, v, force - damper.gas_force(&y), force]);
    }
    (out, y)
}

/// [`drive`] with x = A sin(2π f t) over `cycles` cycles.
fn sweep(current: f64, amplitude: f64, frequency: f64, cycles: usize) -> Vec<[f64; 4]> {
    let w = 2.0 * std::f64::consts::PI * frequency;
    let motion = move |t: f64| (amplitude * (w * t).sin(), amplitude * w * (w * t).cos());
    drive(current, &motion, cycles as f64 / frequency).0
}

/// In slow sinusoidal sweeps the hydraulic model, whose valves are calibrated to the
/// quasi-static map, reproduces the map within 5 % RMS wherever |v| > 0.03 m/s, once the static
/// gas force on the rod is taken out. Expected values: the map itself. At 0.5 Hz this holds up to
/// the middle current; at the hardest current the compression side lags by the chambers'
/// compliance (see the next test), which 0.25 Hz and slower leave within the bound.
#[test]
fn hydraulic_damper_reproduces_the_map_in_slow_sweeps() {
    let map = CvsaMap::REFERENCE;
    let cases = [
        (0.3, 0.05, 0.5),
        (0.95, 0.05, 0.5),
        (0.3, 0.08, 0.25),
        (0.95, 0.08, 0.25),
        (1.6, 0.08, 0.25),
        (1.6, 0.05, 0.25),
        (0.3, 0.07, 0.1),
        (1.6, 0.07, 0.1),
    ];
    for (current, amplitude, frequency) in cases {
        {
            // The second cycle: the first starts from rest.
            let samples = sweep(current, amplitude, frequency, 2);
            let second = &samples[samples.len() / 2..];
            let (mut model, mut reference) = (Vec::new(), Vec::new());
            for &[_, v, f, _] in second.iter().filter(|s| s[1].abs() > 0.03) {
                model.push(f);
                reference.push(map.force(current, v));
            }
            let error = rms_difference(&model, &reference) / rms(&reference);
            println!(
                "i = {current} A, {amplitude} m at {frequency} Hz: {} samples, map RMS {:.1} N, error {:.2} %",
                model.len(),
                rms(&reference),
                100.0 * error
            );
            assert!(model.len() > 1000);
            assert!(error < 0.05, "i = {current}: {:.2} %", 100.0 * error);
        }
    }
}

/// The compression lag of the twin-tube layout: in compression only the rod displaces oil, so
/// both chambers' compliance C = (V_c + V_r)/β must fill through the base valve, whose low-flow
/// resistance is R = κ_c g_v'(0) / A_r² (the map's slope at rest, less the friction's
/// calibration). After a compression stroke stops, the chamber pressure above the gas settles
/// with the time constant R C: the measured decay agrees with it.
#[test]
fn compression_lag_has_the_time_constant_of_the_chamber_compliance() {
    let (damper, map) = (TwoChamber::REFERENCE, CvsaMap::REFERENCE);
    let current = 1.6;
    // Compress at 0.1 m/s for 0.3 s (to x = −0.03 m), then hold still.
    let motion = |t: f64| {
        if t < 0.3 {
            (-0.1 * t, -0.1)
        } else {
            (-0.03, 0.0)
        }
    };
    let (samples, _) = drive(current, &motion, 0.9);
    // The force above its final (static) value decays like exp(−t/τ) in the linear tail.
    let final_force = samples.last().unwrap()[3];
    let excess: Vec<(f64, f64)> = samples
        .iter()
        .filter(|s| s[0] > 0.3)
        .map(|s| (s[0], (s[3] - final_force).abs()))
        .collect();
    let peak = excess[0].1;
    let at = |fraction: f64| excess.iter().find(|(_, e)| *e < fraction * peak).unwrap().0;
    let measured = (at(0.01) - at(0.04)) / (4.0f64).ln();
    let x = -0.03;
    let compliance = (damper.rebound_volume - damper.annulus_area() * x
        + damper.compression_volume
        + damper.piston_area() * x)
        / damper.bulk_modulus;
    let slope = map.compression_ratio * map.force_velocity_derivative(current, 0.0)
        - damper.friction / damper.calibration_velocity;
    let expected = compliance * slope / damper.rod_area().powi(2);
    println!("compression lag: measured τ = {measured:.4} s, R C = {expected:.4} s");
    assert!(
        (measured / expected - 1.0).abs() < 0.05,
        "{measured} vs {expected}"
    );
}

/// A damper only dissipates: over every cycle of a sweep the work the damper absorbs,
/// ∮ F v dt, is positive for the hydraulic model (gas force included), and F v ≥ 0 at every
/// instant for the map and linear laws.
#[test]
fn dampers_only_dissipate() {
    for current in [0.3, 1.6] {
        let samples = sweep(current, 0.05, 2.0, 4);
        let per_cycle = samples.len() / 4;
        for cycle in samples.chunks(per_cycle) {
            let work: f64 = cycle.iter().map(|s| s[3] * s[1] * 1e-4).sum();
            assert!(work > 0.0, "i = {current}: cycle work {work} J");
        }
        let map = CvsaMap::REFERENCE;
        for k in -200..=200 {
            let v = k as f64 * 0.01;
            assert!(map.force(current, v) * v >= 0.0);
        }
    }
}

/// The quarter car with the map damper responds to the valve current: a harder valve means a
/// stiffer-damped body, so less suspension travel on the same road.
#[test]
fn map_corner_travel_falls_with_the_valve_current() {
    let travel = |current: f64| {
        let mut c = car(
            DamperModel::Map,
            Road::Function(iso8608_entry(20.0, 3, 256e-6, 0.5)),
        );
        c.set_valve_current(current).unwrap();
        let mut x = Vec::new();
        for _ in 0..3000 {
            c.advance(1e-3, 1e-3).unwrap();
            x.push(c.outputs().suspension_travel);
        }
        rms(&x)
    };
    let (soft, hard) = (travel(0.3), travel(1.6));
    println!("travel RMS: {soft:.4} m soft, {hard:.4} m hard");
    assert!(hard < 0.9 * soft, "{soft} {hard}");
}
