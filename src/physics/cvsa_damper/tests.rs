//! Unit tests of `cvsa_damper` (expected values by hand, from the specification or by finite differences).
use super::*;

const MAP: CvsaMap = CvsaMap::REFERENCE;

/// The map's characteristic points (current, velocity, force, rounding), computed by hand
/// from the formula and rounded to the digits given.
const TABLE: [(f64, f64, f64, f64); 12] = [
    (0.30, 0.05, 225.0, 0.5),
    (0.30, 0.26, 604.0, 0.5),
    (0.30, 1.0, 1200.0, 5.0),
    (0.30, -1.0, -600.0, 5.0),
    (0.95, 0.05, 881.0, 0.5),
    (0.95, 0.26, 2180.0, 5.0),
    (0.95, 1.0, 3600.0, 5.0),
    (0.95, -1.0, -1800.0, 5.0),
    (1.60, 0.05, 1540.0, 5.0),
    (1.60, 0.26, 3750.0, 5.0),
    (1.60, 1.0, 6000.0, 5.0),
    (1.60, -1.0, -3000.0, 5.0),
];

#[test]
fn reproduces_the_reference_table() {
    for (i, v, expected, rounding) in TABLE {
        let f = MAP.force(i, v);
        assert!(
            (f - expected).abs() <= rounding,
            "F({i}, {v}) = {f}, table {expected}"
        );
    }
}

#[test]
fn slope_at_zero_velocity_matches_the_table() {
    for (i, slope) in [(0.3, 4800.0), (0.95, 18900.0), (1.6, 33000.0)] {
        let d = MAP.force_velocity_derivative(i, 0.0);
        assert!((d - slope).abs() < 50.0, "slope at {i} A = {d}");
    }
}

#[test]
fn force_grows_with_current_and_saturates_outside_the_range() {
    for v in [-1.5, -0.3, -0.01, 0.01, 0.2, 1.5] {
        let mut previous = MAP.force(0.3, v).abs();
        for k in 1..=26 {
            let f = MAP.force(0.3 + 0.05 * k as f64, v).abs();
            assert!(f > previous, "not monotone at v = {v}");
            previous = f;
        }
        assert_eq!(MAP.force(0.0, v), MAP.force(0.3, v));
        assert_eq!(MAP.force(2.0, v), MAP.force(1.6, v));
    }
}

#[test]
fn inverse_is_the_identity_wherever_the_force_is_feasible() {
    for k in 0..=60 {
        let v = -1.5 + 0.05 * k as f64;
        if v.abs() < MAP.velocity_regularisation {
            continue;
        }
        for j in 0..=26 {
            let i = 0.3 + 0.05 * j as f64;
            let back = MAP.current_for_force(MAP.force(i, v), v);
            assert!(
                (back - i).abs() < 1e-12,
                "i = {i}, v = {v}: inverse gives {back}"
            );
        }
    }
}

#[test]
fn infeasible_requests_saturate() {
    // Not dissipative: the softest setting.
    assert_eq!(MAP.current_for_force(-500.0, 0.3), 0.3);
    // More than the hardest setting can give: the hardest setting.
    assert_eq!(MAP.current_for_force(1e6, 0.3), 1.6);
    // Less than the softest setting gives: the softest setting.
    assert_eq!(MAP.current_for_force(1.0, 0.3), 0.3);
    // At rest nothing is dissipated: the softest setting, whatever the request.
    for v in [0.0, -0.0] {
        assert_eq!(MAP.current_for_force(100.0, v), 0.3);
        assert_eq!(MAP.current_for_force(-100.0, v), 0.3);
    }
    // Inside the regularisation band the regularised velocity (v_eps) decides.
    assert!(MAP.current_for_force(100.0, 0.004) > 0.3);
}

#[test]
fn derivatives_match_finite_differences() {
    let h = 1e-6;
    for (i, v) in [(0.5, 0.3), (1.2, -0.4), (0.9, 0.05), (1.5, -1.2)] {
        let fd_v = (MAP.force(i, v + h) - MAP.force(i, v - h)) / (2.0 * h);
        let fd_i = (MAP.force(i + h, v) - MAP.force(i - h, v)) / (2.0 * h);
        assert!((MAP.force_velocity_derivative(i, v) - fd_v).abs() < 1e-4 * fd_v.abs().max(1.0));
        assert!((MAP.force_current_derivative(i, v) - fd_i).abs() < 1e-4 * fd_i.abs().max(1.0));
        let f = MAP.force(i, v);
        let (d_f, d_v) = MAP.current_for_force_derivatives(f, v);
        let fd_f = (MAP.current_for_force(f + h, v) - MAP.current_for_force(f - h, v)) / (2.0 * h);
        let fd_vi = (MAP.current_for_force(f, v + h) - MAP.current_for_force(f, v - h)) / (2.0 * h);
        assert!(
            (d_f - fd_f).abs() < 1e-6 * fd_f.abs().max(1e-3),
            "dI/dF at ({i}, {v})"
        );
        assert!(
            (d_v - fd_vi).abs() < 1e-4 * fd_vi.abs().max(1e-3),
            "dI/dv at ({i}, {v})"
        );
    }
}

#[test]
fn end_stops_engage_beyond_the_stroke() {
    let stops = EndStops {
        rebound: 0.1,
        compression: 0.08,
        stiffness: 1e5,
    };
    assert_eq!(stops.force(0.05), 0.0);
    assert!((stops.force(0.11) - 1000.0).abs() < 1e-9);
    assert!((stops.force(-0.09) + 1000.0).abs() < 1e-9);
}

#[test]
fn check_requires_a_current_range() {
    assert_eq!(MAP.check(), Ok(()));
    for (min, max) in [(1.0, 1.0), (1.6, 0.3)] {
        let map = CvsaMap {
            current_min: min,
            current_max: max,
            ..MAP
        };
        assert!(map.check().is_err(), "[{min}, {max}] accepted");
    }
}

#[test]
fn current_derivative_is_zero_where_the_current_saturates() {
    for v in [-0.4, 0.3] {
        // g is constant below i_min and above i_max: a central difference there is exactly 0.
        for i in [0.1, 2.0] {
            let h = 1e-3;
            assert_eq!(MAP.force(i + h, v) - MAP.force(i - h, v), 0.0);
            assert_eq!(MAP.force_current_derivative(i, v), 0.0, "i = {i}, v = {v}");
        }
    }
}

/// The coefficient θ number `k` of `map` (the order of the struct's fields).
fn coefficient(map: &mut CvsaMap, k: usize) -> &mut f64 {
    match k {
        0 => &mut map.knee_force_soft,
        1 => &mut map.knee_force_hard,
        2 => &mut map.slope_soft,
        3 => &mut map.slope_hard,
        4 => &mut map.knee_velocity,
        5 => &mut map.compression_ratio,
        6 => &mut map.current_min,
        7 => &mut map.current_max,
        _ => &mut map.velocity_regularisation,
    }
}

/// Central differences of `f` with respect to every coefficient against `analytic`.
fn check_coefficient_derivatives(what: &str, f: impl Fn(&CvsaMap) -> f64, analytic: CvsaMap) {
    for k in 0..9 {
        let mut analytic = analytic;
        let an = *coefficient(&mut analytic, k);
        let (mut plus, mut minus) = (MAP, MAP);
        let h = 1e-6 * coefficient(&mut plus, k).abs();
        *coefficient(&mut plus, k) += h;
        *coefficient(&mut minus, k) -= h;
        let fd = (f(&plus) - f(&minus)) / (2.0 * h);
        assert!(
            (fd - an).abs() <= 1e-5 * fd.abs().max(an.abs()) + 1e-9,
            "{what}: coefficient {k}: finite difference {fd}, analytic {an}"
        );
    }
}

#[test]
fn force_coefficient_derivatives_match_finite_differences() {
    // Inside the current range and saturated on either side, in rebound and compression.
    for (i, v) in [
        (0.5, 0.3),
        (1.2, -0.4),
        (0.9, 0.05),
        (0.1, 0.2),
        (2.0, -0.7),
    ] {
        check_coefficient_derivatives(
            &format!("g({i}, {v})"),
            |m| m.force(i, v),
            MAP.force_coefficient_derivatives(i, v),
        );
    }
}

#[test]
fn saturate_coefficient_derivatives_match_finite_differences() {
    for i in [0.1, 0.9, 2.0] {
        check_coefficient_derivatives(
            &format!("sat({i})"),
            |m| m.saturate(i),
            MAP.saturate_coefficient_derivatives(i),
        );
    }
}

#[test]
fn inverse_coefficient_derivatives_match_finite_differences() {
    let feasible = [(0.5, 0.3), (1.2, -0.4), (0.9, 0.05), (1.5, -1.2)];
    for (f, v) in feasible
        .map(|(i, v)| (MAP.force(i, v), v))
        .into_iter()
        // Inside the regularisation band (v_reg = ±v_eps), where v_eps matters.
        .chain([(100.0, 0.004), (-50.0, -0.006)])
        // Not dissipative, below the softest and beyond the hardest setting.
        .chain([(-500.0, 0.3), (1.0, 0.3), (1e6, 0.3), (-1e6, -0.3)])
    {
        check_coefficient_derivatives(
            &format!("g^-1({f}, {v})"),
            |m| m.current_for_force(f, v),
            MAP.current_for_force_coefficient_derivatives(f, v),
        );
    }
}

#[test]
fn end_stop_derivatives_match_finite_differences() {
    let stops = EndStops {
        rebound: 0.1,
        compression: 0.08,
        stiffness: 1e5,
    };
    let h = 1e-7;
    for x in [-0.09, 0.05, 0.11] {
        let fd_x = (stops.force(x + h) - stops.force(x - h)) / (2.0 * h);
        assert!(
            (stops.force_derivative(x) - fd_x).abs() < 1e-3,
            "dF/dx at {x}"
        );
        let d = stops.force_coefficient_derivatives(x);
        let vary = |dr: f64, dc: f64, dk: f64| {
            EndStops {
                rebound: stops.rebound + dr,
                compression: stops.compression + dc,
                stiffness: stops.stiffness + dk,
            }
            .force(x)
        };
        let fd_r = (vary(h, 0.0, 0.0) - vary(-h, 0.0, 0.0)) / (2.0 * h);
        let fd_c = (vary(0.0, h, 0.0) - vary(0.0, -h, 0.0)) / (2.0 * h);
        let fd_k = (vary(0.0, 0.0, 1.0) - vary(0.0, 0.0, -1.0)) / 2.0;
        assert!((d.rebound - fd_r).abs() < 1e-3, "dF/drebound at {x}");
        assert!(
            (d.compression - fd_c).abs() < 1e-3,
            "dF/dcompression at {x}"
        );
        assert!((d.stiffness - fd_k).abs() < 1e-9, "dF/dstiffness at {x}");
    }
}

#[test]
fn inverse_is_the_softest_current_where_the_current_changes_nothing() {
    // Equal soft and hard coefficients: u = 0/0 has no value, g^-1 = i_min.
    let flat = CvsaMap {
        knee_force_hard: MAP.knee_force_soft,
        slope_hard: MAP.slope_soft,
        ..MAP
    };
    assert_eq!(flat.current_for_force(100.0, 0.3), flat.current_min);
    // Without knee forces the request 800 N s/m * 0.25 m/s = 200 N is met by every
    // current exactly: u = 0/0.
    let linear = CvsaMap {
        knee_force_soft: 0.0,
        knee_force_hard: 0.0,
        slope_hard: MAP.slope_soft,
        ..MAP
    };
    assert_eq!(linear.current_for_force(200.0, 0.25), linear.current_min);
}

#[test]
fn the_saturated_current_moves_with_its_bound_only_outside_the_range() {
    // The convention d sat/di = 1 on [i_min, i_max): at i_min the current is not saturated
    // (no bound moves it), at i_max it is.
    assert_eq!(
        MAP.saturate_coefficient_derivatives(MAP.current_min),
        CvsaMap::ZERO
    );
    let at_max = MAP.saturate_coefficient_derivatives(MAP.current_max);
    assert_eq!((at_max.current_min, at_max.current_max), (0.0, 1.0));
}

#[test]
fn inverse_derivatives_vanish_where_the_inverse_is_constant() {
    let h = 1e-6;
    // Saturated below and above, and inside the regularisation band (d/dv only).
    for (f, v) in [(1.0, 0.3), (1e6, 0.3), (100.0, 0.004)] {
        let (d_f, d_v) = MAP.current_for_force_derivatives(f, v);
        let fd_v = (MAP.current_for_force(f, v + h) - MAP.current_for_force(f, v - h)) / (2.0 * h);
        assert_eq!(fd_v, 0.0);
        assert_eq!(d_v, 0.0, "dI/dv at ({f}, {v})");
        if v > MAP.velocity_regularisation {
            assert_eq!(d_f, 0.0, "dI/dF at ({f}, {v})");
        }
    }
}
