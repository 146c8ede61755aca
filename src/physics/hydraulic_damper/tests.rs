//! Unit tests of `hydraulic_damper` (expected values by hand, from the specification or by finite differences).
use super::*;

const D: TwoChamber = TwoChamber::REFERENCE;
const MAP: CvsaMap = CvsaMap::REFERENCE;

fn op(extension: f64, velocity: f64, current: f64) -> Operating {
    Operating {
        extension,
        velocity,
        current,
    }
}

#[test]
fn areas_match_the_piston_and_rod_diameters() {
    // 32 mm piston, 14 mm rod: 8.04e-4, 1.54e-4, 6.50e-4 m².
    assert!((D.piston_area() - 8.0425e-4).abs() < 1e-7);
    assert!((D.rod_area() - 1.5394e-4).abs() < 1e-7);
    assert!((D.annulus_area() - 6.5031e-4).abs() < 1e-7);
}

#[test]
fn steady_state_has_no_flow() {
    for x in [-0.05, 0.0, 0.04] {
        let z = D.steady_state(x);
        let mut r = [0.0; 3];
        D.rates(&MAP, op(x, 0.0, 1.0), &z, &mut r, None);
        assert!(
            r[0].abs() < 1e-3 && r[1].abs() < 1e-3 && r[2].abs() < 1e-15,
            "{r:?}"
        );
        // Static force: −(p_g − p_atm) A_r, about −62 N at the design length.
        let f = D.force(0.0, &z);
        assert!((f - D.gas_force(&z)).abs() < 1e-9);
    }
    assert!((D.force(0.0, &D.steady_state(0.0)) + 61.36).abs() < 0.1);
}

#[test]
fn valve_inverse_is_exact() {
    for side in [1.0, 0.5] {
        for i in [0.3, 0.9, 1.6] {
            for v in [1e-4, 0.01, 0.05, 0.3, 1.2] {
                let (f, _) = D.valve_characteristic(&MAP, i, v, side);
                let (back, _) = D.valve_velocity(&MAP, i, f, side);
                assert!(
                    (back - v).abs() < 1e-10 * (1.0 + v),
                    "{side} {i} {v}: {back}"
                );
            }
        }
    }
}

#[test]
fn valve_inverse_meets_the_requested_force() {
    // From the force side, at forces whose bracket (F + F_fric) / (s c_h) is not round.
    for side in [1.0, 0.5] {
        for i in [0.3, 0.9, 1.6] {
            for force in [0.01, 1.0, 370.5, 1570.5, 3e4] {
                let (v, _) = D.valve_velocity(&MAP, i, force, side);
                let (g, _) = D.valve_characteristic(&MAP, i, v, side);
                assert!(
                    (g - force).abs() < 1e-9 * force.max(1.0),
                    "{side} {i} {force}: g_v({v}) = {g}"
                );
            }
        }
    }
}

#[test]
fn jacobian_matches_central_differences() {
    for law in [ValveLaw::Map, ValveLaw::Orifice] {
        let d = TwoChamber {
            valve_law: law,
            ..D
        };
        for (x, v, z, columns, tolerance) in [
            (0.01, 0.3, [1.6e6, 0.52e6, 80.5e-6], 0..3, 1e-5),
            (-0.02, -0.4, [0.49e6, 0.9e6, 79.0e-6], 0..3, 1e-5),
            // Near rest, off the base valve's closing kink at p_c = p_g.
            (0.0, 0.0, [0.5e6, 0.501e6, 80e-6], 0..3, 1e-5),
            // Rebound with the base intake check valve open (p_g - p_c = 50 kPa).
            (0.01, 0.3, [2e6, 0.45e6, 80e-6], 0..3, 1e-5),
            // At rest exactly (no pressure drop across the piston): d/dp_r only, the
            // base valve's kink sits at p_c = p_g; the difference straddles the piston check
            // valve's closing at Δp = 0, where its flow's curvature jumps from 0 to
            // 2 q'(0) h'(0) / (1 − h(0)) = 3.7e-13 m³/(s Pa²): an error of that times h / 4
            // (h = 0.5 Pa) times β / V_r, 0.86 1/s against the valves' 378 1/s.
            (0.0, 0.0, D.steady_state(0.0), 0..1, 3e-3),
        ] {
            let mut j = [0.0; 9];
            let mut r = [0.0; 3];
            d.rates(&MAP, op(x, v, 1.1), &z, &mut r, Some(&mut j));
            for col in columns {
                let h = 1e-6 * z[col].abs();
                let (mut zp, mut zm) = (z, z);
                zp[col] += h;
                zm[col] -= h;
                let (mut rp, mut rm) = ([0.0; 3], [0.0; 3]);
                d.rates(&MAP, op(x, v, 1.1), &zp, &mut rp, None);
                d.rates(&MAP, op(x, v, 1.1), &zm, &mut rm, None);
                for row in 0..3 {
                    let fd = (rp[row] - rm[row]) / (2.0 * h);
                    let an = j[row * 3 + col];
                    assert!(
                        (fd - an).abs() <= tolerance * fd.abs().max(an.abs()) + 1e-9,
                        "{law:?} ({x}, {v}) d{row}/d{col}: fd {fd}, analytic {an}"
                    );
                }
            }
        }
    }
}

/// The root of a decreasing `f` in [lo, hi], by bisection.
fn decreasing_root(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The states of steady flow at constant velocity: ṗ_r = ṗ_c = 0 at fixed extension and
/// gas volume. ṗ_r falls with p_r (the piston valves' flows depend on p_r - p_c only) and,
/// once ṗ_r = 0, ṗ_c falls with p_c (the base valves'): nested bisections.
fn steady_flow(d: &TwoChamber, at: Operating) -> [f64; 3] {
    let v_g = d.steady_state(at.extension)[2];
    let rate = |z: [f64; 3], row: usize| {
        let mut r = [0.0; 3];
        d.rates(&MAP, at, &z, &mut r, None);
        r[row]
    };
    let p_r_for = |p_c: f64| decreasing_root(|p_r| rate([p_r, p_c, v_g], 0), p_c - 5e7, p_c + 5e7);
    let p_c = decreasing_root(|p_c| rate([p_r_for(p_c), p_c, v_g], 1), -5e6, 5e7);
    [p_r_for(p_c), p_c, v_g]
}

#[test]
fn steady_flow_reproduces_the_map() {
    // The module's claim for the map law: in quasi-static flow F = g(i, v) plus the gas
    // force on the rod, up to the check valves' losses. Beyond a few v_c and v_f, away
    // from the friction's and the calibration's tanh.
    for (v, i) in [
        (0.3, 1.0),
        (1.0, 0.3),
        (0.15, 1.6),
        (-0.3, 1.0),
        (-1.0, 0.5),
    ] {
        let at = op(0.01, v, i);
        let z = steady_flow(&D, at);
        let mut r = [0.0; 3];
        D.rates(&MAP, at, &z, &mut r, None);
        assert!(
            r[0].abs() < 1.0 && r[1].abs() < 1.0,
            "v = {v}: not steady: {r:?} at {z:?}"
        );
        let expected = MAP.force(i, v) + D.gas_force(&z);
        let f = D.force(v, &z);
        // The check valves' losses: a few newtons, 16 N at 1 m/s in compression.
        assert!(
            (f - expected).abs() < 5.0 + 0.02 * expected.abs(),
            "v = {v}, i = {i}: F = {f}, g + gas = {expected}"
        );
    }
}

#[test]
fn friction_and_gas_add_to_the_pressure_force() {
    // F = p_r A_a - p_c A_p + p_atm A_r + F_fric tanh(v / v_f), by hand at p_r = 2 MPa,
    // p_c = 1 MPa, v = 0.1 m/s (tanh(20) = 1 to 1e-17).
    let z = [2e6, 1e6, 80e-6];
    let expected = 2e6 * 6.5031e-4 - 1e6 * 8.0425e-4 + ATMOSPHERE * 1.5394e-4 + 30.0;
    assert!((D.force(0.1, &z) - expected).abs() < 0.2);
    assert!((D.force(-0.1, &z) - (expected - 60.0)).abs() < 0.2);
    // Gas force at V_g = 40 cm³ (isothermal, n = 1): p_g = 1 MPa.
    let z = [0.0, 0.0, 40e-6];
    assert!((D.gas_force(&z) + (1e6 - ATMOSPHERE) * 1.5394e-4).abs() < 0.02);
    let adiabatic = TwoChamber {
        polytropic_exponent: 1.4,
        ..D
    };
    let (p, dp) = adiabatic.gas(40e-6);
    assert!((p - 0.5e6 * 2f64.powf(1.4)).abs() < 1e-6);
    assert!((dp + 1.4 * p / 40e-6).abs() < 1e-3);
}

#[test]
fn rod_displacement_compresses_the_gas() {
    // 5 cm of compression pushes A_r * 0.05 = 7.697e-6 m³ of rod into the damper: the gas
    // volume shrinks to 72.303 cm³, the pressure rises isothermally to 0.5 MPa * 80/72.303.
    let [p_r, p_c, v_g] = D.steady_state(-0.05);
    assert!((v_g - 72.303e-6).abs() < 1e-9, "{v_g}");
    assert!(
        (p_r - 0.5e6 * 80.0 / 72.303).abs() < 10.0 && p_c == p_r,
        "{p_r} {p_c}"
    );
}

#[test]
fn pressure_rates_are_the_bulk_modulus_over_the_chamber_volumes() {
    // At the steady state of extension x no valve passes anything; moving at v the chambers
    // are compressed at A_a v and -A_p v: ṗ_r = β A_a v / V_r, ṗ_c = -β A_p v / V_c, with
    // V_r = V_r0 - A_a x, V_c = V_c0 + A_p x, and never below 1e-3 of the design volumes.
    let (a_a, a_p) = (6.5031e-4, 8.0425e-4);
    for (x, v, v_r, v_c) in [
        (0.02, 0.1, 6.5e-5 - a_a * 0.02, 8.0e-5 + a_p * 0.02),
        (-0.03, -0.2, 6.5e-5 + a_a * 0.03, 8.0e-5 - a_p * 0.03),
        (0.2, 0.1, 6.5e-8, 8.0e-5 + a_p * 0.2),
        (-0.2, 0.1, 6.5e-5 + a_a * 0.2, 8.0e-8),
    ] {
        let mut r = [0.0; 3];
        D.rates(&MAP, op(x, v, 1.0), &D.steady_state(x), &mut r, None);
        let expected = [1.2e9 * a_a * v / v_r, -1.2e9 * a_p * v / v_c, 0.0];
        for k in 0..2 {
            assert!(
                (r[k] - expected[k]).abs() < 1e-4 * expected[k].abs(),
                "x = {x}, v = {v}: rate {k} = {}, expected {}",
                r[k],
                expected[k]
            );
        }
        assert_eq!(r[2], 0.0);
    }
}

/// The sharp-edged orifice law by hand: C_d A sqrt(2 Δp / ρ) far above Δp_t = 0.05 MPa,
/// C_d A sqrt(2 / ρ) Δp / sqrt(Δp_t) far below.
fn turbulent(area: f64, dp: f64) -> f64 {
    0.65 * area * (2.0 * dp / 870.0).sqrt()
}

#[test]
fn orifice_is_turbulent_above_and_laminar_below_the_transition() {
    let area = 1e-5;
    let (q, _) = D.orifice(area, 5e6);
    assert!((q / turbulent(area, 5e6) - 1.0).abs() < 5e-5, "{q}");
    let (q, _) = D.orifice(area, 100.0);
    let laminar = 0.65 * area * (2.0f64 / 870.0).sqrt() * 100.0 / 0.05e6f64.sqrt();
    assert!((q / laminar - 1.0).abs() < 1e-5, "{q}");
    let (q, _) = D.orifice(area, -5e6);
    assert!((q / turbulent(area, 5e6) + 1.0).abs() < 5e-5, "{q}");
}

#[test]
fn check_valves_open_smoothly_above_the_cracking_pressure() {
    // (h − h(0)) / (1 − h(0)) of the orifice flow, h = ½(1 + tanh((Δp − 5 kPa) / 2 kPa)),
    // h(0) = ½(1 + tanh(−2.5)) = 0.0066929 (tanh 2.5 = 0.98661): 0.49663 at 5 kPa, 0.72925 at
    // 6 kPa (tanh 0.5 = 0.46212), 1.0 at 25 kPa, and 6.6962e-6 at 1 Pa (h = 0.0066995: it
    // rises from 0 at Δp = 0 with the slope h'(0) / (1 − h(0)) = 6.693e-6 1/Pa).
    let orifice = |dp: f64| {
        0.65 * 2e-4 * (2.0f64 / 870.0).sqrt() * dp / (dp * dp + 0.05e6f64 * 0.05e6).powf(0.25)
    };
    for (dp, opening) in [
        (5e3, 0.49663),
        (6e3, 0.72925),
        (1.0, 6.6962e-6),
        (25e3, 1.0),
    ] {
        let (q, _) = D.check(dp);
        assert!(
            (q - opening * orifice(dp)).abs() <= 1e-4 * opening * orifice(dp),
            "Δp = {dp}: {q}, expected {}",
            opening * orifice(dp)
        );
    }
}

#[test]
fn a_check_valve_passes_no_flow_back_and_more_flow_at_a_larger_drop() {
    // A check valve blocks reverse flow: nothing at Δp ≤ 0 (the signed orifice times the
    // opening's tail gave −6.8e-8 m³/s at −1.1 kPa), and its flow never falls as Δp rises.
    for dp in [-1e6, -5e3, -1.1e3, -1.0, 0.0] {
        assert_eq!(D.check(dp), (0.0, 0.0), "Δp = {dp}");
    }
    let mut last = 0.0;
    for k in 0..=500 {
        let dp = -20e3 + 100.0 * k as f64;
        let (q, dq) = D.check(dp);
        assert!(
            q >= last && dq >= 0.0,
            "Δp = {dp}: {q} after {last}, slope {dq}"
        );
        last = q;
    }
}

#[test]
fn a_chamber_pressure_rising_never_raises_its_own_inflow() {
    // Every flow of the damper rises with its own pressure drop, so a chamber's pressure rate
    // falls as its pressure rises: ∂ṗ_r/∂p_r ≤ 0 and ∂ṗ_c/∂p_c ≤ 0. A CarPlant design of the
    // sweep (4.97 MPa gas, 2.5 GPa oil, 71 N seals, a 0.42 to 8.7 kN knee at 23 mm/s) whose
    // piston came to rest 93 mm into compression, 7 mm from the end of its 99.5 mm stroke
    // (V_c = 5.4e-6 m³, β / V_c = 4.6e14 Pa/m³), with the base valve just open (p_c − p_g =
    // 1 kPa): there the reverse flows of the closed check valves gave ∂ṗ_c/∂p_c up to
    // +6.8e3 1/s (and ∂ṗ_r/∂p_r = +126 1/s), and the stage equation of a 0.22 ms step
    // (1 − hγ ∂ṗ_c/∂p_c) folded over.
    let map = CvsaMap {
        knee_force_soft: 417.77,
        knee_force_hard: 8713.4,
        slope_soft: 4248.3,
        slope_hard: 3569.2,
        knee_velocity: 0.022743,
        compression_ratio: 0.77309,
        ..MAP
    };
    let d = TwoChamber {
        gas_pressure: 4.9693e6,
        bulk_modulus: 2.5059e9,
        friction: 71.388,
        ..D
    };
    let at = op(-0.092746, -6.5653e-5, 0.94482);
    let v_g = 6.5723e-5;
    let p_g = d.gas(v_g).0;
    for k in 0..=80 {
        let p_c = p_g - 3e3 + 100.0 * k as f64;
        let z = [p_c + 4.3e3, p_c, v_g];
        let (mut rates, mut j) = ([0.0; 3], [0.0; 9]);
        d.rates(&map, at, &z, &mut rates, Some(&mut j));
        assert!(
            j[0] <= 0.0 && j[4] <= 0.0,
            "p_c - p_g = {:.0} Pa: ∂ṗ_r/∂p_r = {:e}, ∂ṗ_c/∂p_c = {:e}",
            p_c - p_g,
            j[0],
            j[4]
        );
    }
}

#[test]
fn orifice_valve_areas_follow_the_current() {
    let d = TwoChamber {
        valve_law: ValveLaw::Orifice,
        ..D
    };
    let dp = 5e6;
    // Piston valve: A_v(u) plus the 3e-7 m² bleed; base valve: A_bv(u); u = 0, ½, 1.
    for (i, piston, base) in [
        (0.3, 1.42e-5 + 3e-7, 2.0e-5),
        (0.95, 1.03e-5 + 3e-7, 1.4e-5),
        (1.6, 6.4e-6 + 3e-7, 8e-6),
    ] {
        let (q, _) = d.piston_valve(&MAP, i, dp);
        assert!(
            (q / turbulent(piston, dp) - 1.0).abs() < 5e-5,
            "piston at {i} A: {q}"
        );
        let (q, _) = d.base_valve(&MAP, i, dp);
        assert!(
            (q / turbulent(base, dp) - 1.0).abs() < 5e-5,
            "base at {i} A: {q}"
        );
    }
    // The base valve does not pass flow back from the reservoir.
    assert_eq!(d.base_valve(&MAP, 1.0, -dp), (0.0, 0.0));
}

#[test]
fn a_seal_friction_steeper_than_the_map_at_rest_is_refused() {
    // At rest the map's compression slope at the softest current is
    // κ (F_k / v_k + c_h) = 0.5 (400 / 0.1 + 800) = 2400 N s/m; the friction's is F / v_c
    // (v_c = 0.02 m/s): 2000 N s/m at 40 N passes, 3000 N s/m at 60 N does not.
    let with = |friction| TwoChamber { friction, ..D };
    assert_eq!(with(40.0).check_calibration(&MAP), Ok(()));
    let refused = with(60.0).check_calibration(&MAP).unwrap_err();
    assert!(
        refused.contains("seal friction (60 N)")
            && refused.contains("compression valve can take up at 0.3 A"),
        "{refused}"
    );
    // The orifice law is not calibrated to the map.
    let orifice = TwoChamber {
        valve_law: ValveLaw::Orifice,
        ..with(60.0)
    };
    assert_eq!(orifice.check_calibration(&MAP), Ok(()));
}
