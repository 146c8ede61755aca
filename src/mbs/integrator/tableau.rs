//! Butcher tableaus of the engine's one-step methods, as data.
//!
//! A [`Tableau`] has an explicit part (a strictly lower, b, c) for the bodies and the non-stiff
//! element states, and optionally an implicit ESDIRK partner with the same stage times for the
//! stiff element states (an additive, implicit-explicit Runge-Kutta pair).

/// Most stages any tableau here has.
pub const MAX_STAGES: usize = 4;

/// An explicit Runge-Kutta method, optionally paired with an ESDIRK method (same c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau {
    pub name: &'static str,
    pub stages: usize,
    /// Order of accuracy of the (paired) method.
    pub order: usize,
    pub c: [f64; MAX_STAGES],
    /// Explicit coefficients, strictly lower triangular.
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    pub b: [f64; MAX_STAGES],
    pub implicit: Option<Implicit>,
}

/// The implicit partner: lower triangular with a zero first row (explicit first stage).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Implicit {
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    pub b: [f64; MAX_STAGES],
}

/// Classical fourth-order Runge-Kutta (explicit only).
pub const RK4: Tableau = Tableau {
    name: "RK4",
    stages: 4,
    order: 4,
    c: [0.0, 0.5, 0.5, 1.0],
    a: [
        [0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    b: [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    implicit: None,
};

/// γ of ARK3(2)4L[2]SA.
const G: f64 = 1767732205903.0 / 4055673282236.0;

/// Kennedy and Carpenter's ARK3(2)4L[2]SA (Applied Numerical Mathematics 44, 2003): third
/// order, four stages, the ESDIRK part L-stable and stiffly accurate (b = its last row), the
/// explicit and implicit parts sharing b and c.
pub const ARK3: Tableau = Tableau {
    name: "ARK3(2)4L[2]SA",
    stages: 4,
    order: 3,
    c: [0.0, 1767732205903.0 / 2027836641118.0, 0.6, 1.0],
    a: [
        [0.0, 0.0, 0.0, 0.0],
        [1767732205903.0 / 2027836641118.0, 0.0, 0.0, 0.0],
        [
            5535828885825.0 / 10492691773637.0,
            788022342437.0 / 10882634858940.0,
            0.0,
            0.0,
        ],
        [
            6485989280629.0 / 16251701735622.0,
            -4246266847089.0 / 9704473918619.0,
            10755448449292.0 / 10357097424841.0,
            0.0,
        ],
    ],
    b: ARK3_B,
    implicit: Some(Implicit {
        a: [
            [0.0, 0.0, 0.0, 0.0],
            [G, G, 0.0, 0.0],
            [
                2746238789719.0 / 10658868560708.0,
                -640167445237.0 / 6845629431997.0,
                G,
                0.0,
            ],
            ARK3_B,
        ],
        b: ARK3_B,
    }),
};

const ARK3_B: [f64; 4] = [
    1471266399579.0 / 7840856788654.0,
    -4482444167858.0 / 7529755066697.0,
    11266239266428.0 / 11593286722821.0,
    G,
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions up to order 3 of a tableau (a, b, c) with row sums c.
    fn order_conditions(a: &[[f64; 4]; 4], b: &[f64; 4], c: &[f64; 4], s: usize) -> [f64; 4] {
        let bc: f64 = (0..s).map(|i| b[i] * c[i]).sum();
        let bcc: f64 = (0..s).map(|i| b[i] * c[i] * c[i]).sum();
        let bac: f64 = (0..s)
            .map(|i| b[i] * (0..s).map(|j| a[i][j] * c[j]).sum::<f64>())
            .sum();
        let sum_b: f64 = b[..s].iter().sum();
        [sum_b - 1.0, bc - 0.5, bcc - 1.0 / 3.0, bac - 1.0 / 6.0]
    }

    fn row_sums_are_c(a: &[[f64; 4]; 4], c: &[f64; 4]) {
        for (row, ci) in a.iter().zip(c) {
            assert!(
                (row.iter().sum::<f64>() - ci).abs() < 1e-14,
                "{row:?} vs {ci}"
            );
        }
    }

    #[test]
    fn rk4_meets_the_fourth_order_conditions() {
        let t = RK4;
        row_sums_are_c(&t.a, &t.c);
        for e in order_conditions(&t.a, &t.b, &t.c, 4) {
            assert!(e.abs() < 1e-15, "{e}");
        }
        // Fourth-order conditions: Σ b c³ = 1/4, Σ b c a c = 1/8, Σ b a c² = 1/12, Σ b a a c = 1/24.
        let (a, b, c) = (&t.a, &t.b, &t.c);
        let ac = |i: usize| (0..4).map(|j| a[i][j] * c[j]).sum::<f64>();
        let acc = |i: usize| (0..4).map(|j| a[i][j] * c[j] * c[j]).sum::<f64>();
        let aac = |i: usize| (0..4).map(|j| a[i][j] * ac(j)).sum::<f64>();
        let sums = [
            (0..4).map(|i| b[i] * c[i].powi(3)).sum::<f64>() - 0.25,
            (0..4).map(|i| b[i] * c[i] * ac(i)).sum::<f64>() - 0.125,
            (0..4).map(|i| b[i] * acc(i)).sum::<f64>() - 1.0 / 12.0,
            (0..4).map(|i| b[i] * aac(i)).sum::<f64>() - 1.0 / 24.0,
        ];
        for e in sums {
            assert!(e.abs() < 1e-15, "{e}");
        }
    }

    #[test]
    fn ark3_parts_and_their_coupling_meet_the_third_order_conditions() {
        let t = ARK3;
        let imp = t.implicit.unwrap();
        row_sums_are_c(&t.a, &t.c);
        row_sums_are_c(&imp.a, &t.c);
        for e in order_conditions(&t.a, &t.b, &t.c, 4)
            .into_iter()
            .chain(order_conditions(&imp.a, &imp.b, &t.c, 4))
        {
            assert!(e.abs() < 1e-11, "{e}");
        }
        // Coupling conditions of order 3: Σ b_i (A^I c)_i = Σ b_i (A^E c)_i = 1/6 with either b
        // (the two parts share b here), checked with the other part's matrix.
        let mixed = |a: &[[f64; 4]; 4]| {
            (0..4)
                .map(|i| imp.b[i] * (0..4).map(|j| a[i][j] * t.c[j]).sum::<f64>())
                .sum::<f64>()
                - 1.0 / 6.0
        };
        assert!(mixed(&t.a).abs() < 1e-11);
        assert!(mixed(&imp.a).abs() < 1e-11);
        // Stiffly accurate: the last implicit row is b.
        assert_eq!(imp.a[3], imp.b);
    }

    #[test]
    fn ark3_implicit_part_is_l_stable() {
        // Stability function R(z) of y' = λy (z = hλ): stage k solves
        // Y_k = 1 + z Σ_{j<k} a_kj Y_j + z γ Y_k. L-stable: |R| ≤ 1 on the left half plane and
        // R(z) → 0 as z → −∞.
        let imp = ARK3.implicit.unwrap();
        let r = |z: nalgebra::Complex<f64>| {
            let one = nalgebra::Complex::new(1.0, 0.0);
            let mut y = [one; 4];
            for k in 1..4 {
                let mut sum = one;
                for (a, yj) in imp.a[k].iter().zip(&y).take(k) {
                    sum += z * a * yj;
                }
                y[k] = sum / (one - z * imp.a[k][k]);
            }
            y[3]
        };
        for re in [-1e-3, -0.1, -1.0, -10.0, -1e3, -1e6] {
            for im in [0.0, 0.5, 2.0, 30.0, 1e4] {
                let m = r(nalgebra::Complex::new(re, im)).norm();
                assert!(m <= 1.0 + 1e-12, "|R({re}+{im}i)| = {m}");
            }
        }
        assert!(r(nalgebra::Complex::new(-1e9, 0.0)).norm() < 1e-8);
    }
}
