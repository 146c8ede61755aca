//! The layout's bookkeeping by hand, and the factor written through it against S = J M⁻¹ Jᵀ built
//! from the joint rows' Jacobians on every body (the hub's part included), not from D and U.
use super::*;
use crate::mbs::test_numbers::numbers;

/// Hub 0; component A: bodies 1 and 2 (joint 0 hub–1, joint 1 body 1–2, joint 4 body 2–ground,
/// 3 + 5 + 2 rows on 12 coordinates), component B: body 3 (joint 2 body 3–hub, joint 3 ground–3,
/// 3 + 2 rows on 6). Without joint 1 joining bodies 1 and 2, body 2 would be a third component.
const JOINTS: [(Option<usize>, Option<usize>); 5] = [
    (Some(0), Some(1)),
    (Some(1), Some(2)),
    (Some(3), Some(0)),
    (None, Some(3)),
    (Some(2), None),
];
const ROWS: [Range<usize>; 5] = [0..3, 3..8, 8..11, 11..13, 13..15];

fn layout() -> HubLayout {
    HubLayout::find(4, &JOINTS, &ROWS, 64).expect("body 0 is a hub")
}

#[test]
fn components_sides_and_block_places_by_hand() {
    let l = layout();
    assert_eq!((l.hub(), l.components(), l.dim()), (0, 2, 15));
    let same = |a, b| l.same_component(a, b);
    assert!(same(0, 1) && same(1, 4) && same(0, 4) && same(2, 3));
    assert!(!same(0, 2) && !same(4, 3) && !same(1, 2));
    let sides: Vec<u8> = (0..5).map(|j| l.hub_side(j)).collect();
    assert_eq!(sides, [1, 0, 2, 0, 0]);
    // Component A: rows 0..3, 3..8, 13..15 at local 0, 3, 8 (n = 10); B after A's 10 × 10
    // block: rows 8..11, 11..13 at local 0, 3 (n = 5).
    assert_eq!(l.block_of(0, 0), (0, 1, 10));
    assert_eq!(l.block_of(1, 4), (8 * 10 + 3, 1, 10));
    assert_eq!(l.block_of(0, 1), (3 * 10, 1, 10));
    assert_eq!(l.block_of(2, 3), (100 + 3 * 5, 1, 5));
    assert_eq!(l.block_of(3, 3), (100 + 3 * 5 + 3, 1, 5));
}

/// Per row of S: its Jacobian on each of the 4 bodies (6 numbers, zero off the joint's bodies).
fn jacobians(seed: u64) -> Vec<[[f64; 6]; 4]> {
    let mut next = numbers(seed);
    let mut rows = vec![[[0.0; 6]; 4]; 15];
    for (&(b1, b2), range) in JOINTS.iter().zip(&ROWS) {
        for row in &mut rows[range.clone()] {
            for b in [b1, b2].into_iter().flatten() {
                row[b] = [0; 6].map(|_| next());
            }
        }
    }
    rows
}

/// The hub's mass 3 and inertia, every other body of unit mass and inertia.
fn hub_inertia() -> Matrix3<f64> {
    Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, 0.2, 0.1, 0.2, 1.0)
}

/// M₀⁻¹ = diag(I / 3, J⁻¹).
fn hub_inverse_mass() -> Matrix6<f64> {
    let mut m = Matrix6::identity() / 3.0;
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&hub_inertia().try_inverse().unwrap());
    m
}

/// Row r's Jacobian on the hub (U's row).
fn on_hub(jac: &[[[f64; 6]; 4]], r: usize) -> Vector6<f64> {
    Vector6::from_row_slice(&jac[r][0])
}

/// S = Σ_b J_b M_b⁻¹ J_bᵀ.
fn s_matrix(jac: &[[[f64; 6]; 4]]) -> Vec<Vec<f64>> {
    let m0 = hub_inverse_mass();
    (0..15)
        .map(|r| {
            (0..15)
                .map(|s| {
                    let own: f64 = (1..4)
                        .map(|b| (0..6).map(|k| jac[r][b][k] * jac[s][b][k]).sum::<f64>())
                        .sum();
                    own + on_hub(jac, r).dot(&(m0 * on_hub(jac, s)))
                })
                .collect()
        })
        .collect()
}

/// Loads and factorises `f` as the engine does: D's lower triangles (the part of S through the
/// components' own bodies) through `block_of`, U from the rows.
fn load(f: &mut HubFactor, jac: &[[[f64; 6]; 4]]) {
    let layout = layout();
    let (s, m0) = (s_matrix(jac), hub_inverse_mass());
    for (a, rows_a) in ROWS.iter().enumerate() {
        for b in (a..5).filter(|&b| layout.same_component(a, b)) {
            let (offset, sa, sb) = layout.block_of(a, b);
            for (i, r) in rows_a.clone().enumerate() {
                for (k, q) in ROWS[b]
                    .clone()
                    .enumerate()
                    .filter(|&(_, q)| a != b || q >= r)
                {
                    let d = s[r][q] - on_hub(jac, r).dot(&(m0 * on_hub(jac, q)));
                    f.values_mut()[offset + i * sa + k * sb] = d;
                }
            }
        }
    }
    let mut rows = vec![Row::default(); 15];
    for (j, range) in ROWS.iter().enumerate() {
        for r in range.clone() {
            let h = jac[r][0];
            let jac = [
                Vector3::new(h[0], h[1], h[2]),
                Vector3::new(h[3], h[4], h[5]),
            ];
            match layout.hub_side(j) {
                1 => rows[r].jac1 = jac,
                2 => rows[r].jac2 = jac,
                _ => {}
            }
        }
    }
    let inertia = hub_inertia();
    f.load_hub(&rows, &ROWS, 3.0, &inertia, &inertia.try_inverse().unwrap());
    f.factorize();
}

fn factor(jac: &[[[f64; 6]; 4]]) -> HubFactor {
    let mut f = HubFactor::new(Arc::new(layout()), 1e-12, 1e-6);
    load(&mut f, jac);
    f
}

/// |S x − b|∞ for b = (1, 2, …, 15) / 15 after `f` solved it.
fn residual(f: &mut HubFactor, jac: &[[[f64; 6]; 4]]) -> f64 {
    let b: Vec<f64> = (1..=15).map(|i| i as f64 / 15.0).collect();
    let mut x = b.clone();
    f.solve(&mut x);
    let s = s_matrix(jac);
    (0..15)
        .map(|r| ((0..15).map(|q| s[r][q] * x[q]).sum::<f64>() - b[r]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_factor_written_through_the_layout_solves_s() {
    let jac = jacobians(21);
    let mut f = factor(&jac);
    assert!(!f.fallback_active());
    let r = residual(&mut f, &jac);
    assert!(r < 1e-11, "{r}");
}

#[test]
fn a_copy_solves_as_the_original_and_refactorises_in_its_layout() {
    let jac = jacobians(21);
    let f = factor(&jac);
    assert!(residual(&mut f.clone(), &jac) < 1e-11);
    // Into a factor of another layout (three components of one row each): it solves, and it
    // factorises other numbers in the copied layout.
    let joints = [(Some(0), Some(1)), (Some(0), Some(2)), (Some(3), Some(0))];
    let other = HubLayout::find(4, &joints, &[0..1, 1..2, 2..3], 64).unwrap();
    assert_eq!(other.components(), 3);
    let mut copy = HubFactor::new(Arc::new(other), 1e-12, 1e-6);
    copy.clone_from(&f);
    assert!(residual(&mut copy, &jac) < 1e-11);
    let jac = jacobians(5);
    load(&mut copy, &jac);
    assert!(residual(&mut copy, &jac) < 1e-11);
}

#[test]
fn min_ratio_is_the_smallest_of_the_components_or_of_s_in_the_fallback() {
    // Hub 0; component A: body 1 with rows e1 (joint to the hub) and cos θ e1 + sin θ e2 (to
    // the ground), D_A = [[1, cos θ], [cos θ, 1]]; component B: one row of unit length. No hub
    // coupling (U = 0), so S = D and the smallest ratio is sin²θ.
    let joints = [(Some(0), Some(1)), (Some(1), None), (Some(2), Some(0))];
    let rows = [0..1, 1..2, 2..3];
    let layout = Arc::new(HubLayout::find(3, &joints, &rows, 64).unwrap());
    for (cos, fallback) in [(0.6, false), (1.0 - 1e-8, true)] {
        let mut f = HubFactor::new(Arc::clone(&layout), 1e-12, 1e-6);
        for ((a, b), value) in [((0, 0), 1.0), ((0, 1), cos), ((1, 1), 1.0), ((2, 2), 1.0)] {
            f.values_mut()[layout.block_of(a, b).0] = value;
        }
        let inertia = hub_inertia();
        let inverse = inertia.try_inverse().unwrap();
        f.load_hub(&[Row::default(); 3], &rows, 3.0, &inertia, &inverse);
        f.factorize();
        assert_eq!(f.fallback_active(), fallback);
        // 1 − cos² to a few ulps of 1 relative to 2e-8 in the fallback's case.
        let sin2 = 1.0 - cos * cos;
        let error = (f.min_ratio() / sin2 - 1.0).abs();
        assert!(error < 1e-6, "{cos}: {} vs {sin2}", f.min_ratio());
    }
}
