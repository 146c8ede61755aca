//! The block factorisation against S itself: S = J Jᵀ of joint rows J on bodies of 6 coordinates
//! (two joints share a body exactly where S has a block), so every expected value is a product of
//! J's numbers, never the factor's.
use super::*;
use crate::mbs::test_numbers::numbers;

/// Joints given by (size, bodies): rows of random numbers in the 6 columns of each body.
struct Mechanism {
    blocks: Vec<(usize, usize)>,
    adjacent: Vec<(usize, usize)>,
    /// Row-major dim × (6 bodies).
    jac: Vec<Vec<f64>>,
}

impl Mechanism {
    fn new(joints: &[(usize, &[usize])], bodies: usize, seed: u64) -> Self {
        let mut next = numbers(seed);
        let (mut blocks, mut jac) = (Vec::new(), Vec::new());
        for &(size, on) in joints {
            blocks.push((jac.len(), size));
            for _ in 0..size {
                let mut row = vec![0.0; 6 * bodies];
                for &b in on {
                    for x in &mut row[6 * b..6 * b + 6] {
                        *x = next();
                    }
                }
                jac.push(row);
            }
        }
        let adjacent = (0..joints.len())
            .flat_map(|a| (a..joints.len()).map(move |b| (a, b)))
            .filter(|&(a, b)| joints[a].1.iter().any(|x| joints[b].1.contains(x)))
            .collect();
        Self {
            blocks,
            adjacent,
            jac,
        }
    }

    fn s(&self, r: usize, c: usize) -> f64 {
        self.jac[r]
            .iter()
            .zip(&self.jac[c])
            .map(|(a, b)| a * b)
            .sum()
    }

    /// The factorisation of S, written as the engine writes it (the lower triangle's entries at
    /// the places `block_of` gives).
    fn factor(&self, rel_tol: f64) -> BlockCholesky {
        let pattern = Arc::new(BlockPattern::new(&self.blocks, &self.adjacent));
        let mut f = BlockCholesky::new(pattern, rel_tol);
        f.values_mut().fill(f64::NAN);
        f.clear();
        for &(a, b) in &self.adjacent {
            let place = f.pattern().block_of(a, b);
            let ((ra, ma), (rb, mb)) = (self.blocks[a], self.blocks[b]);
            for r in 0..ma {
                for s in (0..mb).filter(|&s| a != b || s >= r) {
                    let at = place.offset + r * place.stride_a + s * place.stride_b;
                    f.values_mut()[at] = self.s(ra + r, rb + s);
                }
            }
        }
        f.factorize();
        f
    }

    /// |S x − b|∞ relative to |b|∞.
    fn residual(&self, x: &[f64], b: &[f64]) -> f64 {
        let n = self.jac.len();
        let r = (0..n)
            .map(|i| ((0..n).map(|j| self.s(i, j) * x[j]).sum::<f64>() - b[i]).abs())
            .fold(0.0, f64::max);
        r / b.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
    }

    /// Solves S x = S x0 for random x0 (consistent whatever the rank) with rel_tol 1e-10, checks
    /// the residual to 1e-12 and returns x.
    fn solve_consistent(&self, seed: u64) -> Vec<f64> {
        let mut f = self.factor(1e-10);
        let mut next = numbers(seed);
        let x0: Vec<f64> = (0..self.jac.len()).map(|_| next()).collect();
        let b = self.rhs(&x0);
        let mut x = b.clone();
        f.solve(&mut x);
        assert!(self.residual(&x, &b) < 1e-12, "{}", self.residual(&x, &b));
        x
    }

    /// b = S x0 (consistent whatever the rank).
    fn rhs(&self, x0: &[f64]) -> Vec<f64> {
        let n = self.jac.len();
        (0..n)
            .map(|i| (0..n).map(|j| self.s(i, j) * x0[j]).sum())
            .collect()
    }
}

/// A chain of five bodies closed into a loop by a joint from body 4 to body 0, a branch to the
/// ground, and blocks of every size 1 to 6 (each size has its own unrolled kernel).
fn chain_with_loop(seed: u64) -> Mechanism {
    let joints: [(usize, &[usize]); 7] = [
        (3, &[0]),
        (5, &[0, 1]),
        (2, &[1, 2]),
        (6, &[2, 3]),
        (1, &[3, 4]),
        (4, &[4, 0]),
        (2, &[2]),
    ];
    Mechanism::new(&joints, 5, seed)
}

#[test]
fn solve_of_a_regular_matrix_reproduces_the_right_hand_side() {
    let mech = chain_with_loop(3);
    let mut f = mech.factor(1e-12);
    let n = f.pattern().dim();
    assert_eq!(n, 3 + 5 + 2 + 6 + 1 + 4 + 2);
    let mut next = numbers(11);
    let x0: Vec<f64> = (0..n).map(|_| next()).collect();
    let b = mech.rhs(&x0);
    let mut x = b.clone();
    f.solve(&mut x);
    assert!(mech.residual(&x, &b) < 1e-12, "{}", mech.residual(&x, &b));
    // Full rank (23 rows on 30 coordinates of random numbers): the solution is unique.
    for (xi, x0i) in x.iter().zip(&x0) {
        assert!((xi - x0i).abs() < 1e-9, "{xi} vs {x0i}");
    }
    assert!(f.min_ratio() > 0.0 && f.min_ratio() <= 1.0);
    // A copy solves the same (a new one, and one into a factorisation of the same pattern).
    let mut copy = f.clone();
    let mut y = b.clone();
    copy.solve(&mut y);
    assert_eq!(x, y);
    let mut other = chain_with_loop(5).factor(1e-12);
    other.clone_from(&f);
    let mut z = b.clone();
    other.solve(&mut z);
    assert_eq!(x, z);
    assert_eq!(other.min_ratio(), f.min_ratio());
}

#[test]
fn redundant_rows_get_zero_unknowns_and_consistent_systems_are_solved() {
    // Joint 2 repeats the rows of joint 0 (on the same body), and the second row of joint 1
    // repeats its first: rank 9 − 3 − 1 = 5.
    let mut mech = Mechanism::new(&[(3, &[0]), (2, &[0, 1]), (3, &[0]), (1, &[1])], 2, 9);
    for r in 0..3 {
        mech.jac[5 + r] = mech.jac[r].clone();
    }
    mech.jac[4] = mech.jac[3].clone();
    let x = mech.solve_consistent(4);
    assert_eq!(x.iter().filter(|&&xi| xi == 0.0).count(), 4, "{x:?}");
    // One of each pair of repeated rows is dropped, the other kept.
    for (r, s) in [(0, 5), (1, 6), (2, 7), (3, 4)] {
        assert!((x[r] == 0.0) != (x[s] == 0.0), "{r}, {s}: {x:?}");
    }
}

#[test]
fn a_dependent_row_of_a_later_block_is_dropped_alone() {
    // Blocks of 2, 4, 3 rows in a chain, eliminated in that order (weights 4, 5, 4; then 3
    // against 4); the 4-row block's last row is the sum of its first two: only its unknown is
    // zero, and the rows kept in that block (stored after the first block) solve exactly.
    let mut mech = Mechanism::new(&[(2, &[0]), (4, &[0, 1]), (3, &[1])], 2, 6);
    mech.jac[5] = mech.jac[2]
        .iter()
        .zip(&mech.jac[3])
        .map(|(a, b)| a + b)
        .collect();
    let x = mech.solve_consistent(8);
    assert_eq!(x.iter().filter(|&&xi| xi == 0.0).count(), 1, "{x:?}");
    assert!(x[2..6].contains(&0.0), "{x:?}");
}

#[test]
fn a_zero_row_is_dropped_and_the_rest_of_its_block_kept() {
    // Joint 0's first row is zero (no diagonal to compare a pivot with): only its unknown is
    // dropped; the block's other row and joint 1 are solved exactly.
    let mut mech = Mechanism::new(&[(2, &[0]), (1, &[0])], 1, 2);
    mech.jac[0] = vec![0.0; 6];
    let mut f = mech.factor(1e-10);
    let x0 = [0.0, 1.5, -0.5];
    let b = mech.rhs(&x0);
    let mut x = b.clone();
    f.solve(&mut x);
    for (xi, e) in x.iter().zip(x0) {
        assert!((xi - e).abs() < 1e-12, "{x:?}");
    }
}

#[test]
fn min_ratio_is_the_squared_sine_between_rows() {
    // Two one-row joints on one body with unit rows at cos θ = 0.6: S = [[1, 0.6], [0.6, 1]],
    // the second pivot 1 − 0.36 of its diagonal 1.
    let mut mech = Mechanism::new(&[(1, &[0]), (1, &[0])], 1, 1);
    mech.jac[0] = vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    mech.jac[1] = vec![0.6, 0.8, 0.0, 0.0, 0.0, 0.0];
    let f = mech.factor(1e-12);
    assert!((f.min_ratio() - 0.64).abs() < 1e-15, "{}", f.min_ratio());
    // Scaled rows (S_ii = 4 and 9) have the same angle, hence the same ratio.
    mech.jac[0].iter_mut().for_each(|x| *x *= 2.0);
    mech.jac[1].iter_mut().for_each(|x| *x *= 3.0);
    let f = mech.factor(1e-12);
    assert!((f.min_ratio() - 0.64).abs() < 1e-14, "{}", f.min_ratio());
    // Inside one block of two rows the same, and the rows taken in either order.
    let mut mech = Mechanism::new(&[(2, &[0])], 1, 1);
    mech.jac[0] = vec![0.0, 2.0, 0.0, 0.0, 0.0, 0.0];
    mech.jac[1] = vec![0.0, 1.2, 1.6, 0.0, 0.0, 0.0];
    let f = mech.factor(1e-12);
    assert!((f.min_ratio() - 0.64).abs() < 1e-14, "{}", f.min_ratio());
}

#[test]
fn pivots_are_chosen_by_their_ratio_to_the_original_diagonal() {
    // Block 0 (rows e1, e4) is eliminated first (both blocks weigh 2, the lower index wins);
    // what it leaves of block 1's rows: of 10 e1 + e2 a diagonal of 1 out of 101 (ratio 1/101),
    // of 0.5 e3 all its 0.25 (ratio 1). The pivot of the larger ratio goes first, though its
    // diagonal is the smaller; every ratio is kept with rel_tol = 0.5 / 101.
    let mut mech = Mechanism::new(&[(2, &[0]), (2, &[0])], 1, 1);
    let unit = |i: usize, x: f64| (0..6).map(|j| if j == i { x } else { 0.0 }).collect();
    mech.jac[0] = unit(0, 1.0);
    mech.jac[1] = unit(3, 1.0);
    mech.jac[2] = vec![10.0, 1.0, 0.0, 0.0, 0.0, 0.0];
    mech.jac[3] = unit(2, 0.5);
    let x0 = [1.0, 2.0, 3.0, 4.0];
    let b = mech.rhs(&x0);
    let mut f = mech.factor(0.5 / 101.0);
    assert!(
        (f.min_ratio() - 1.0 / 101.0).abs() < 1e-15,
        "{}",
        f.min_ratio()
    );
    let mut x = b.clone();
    f.solve(&mut x);
    for (xi, e) in x.iter().zip(x0) {
        assert!((xi - e).abs() < 1e-12, "{x:?}");
    }
    // With rel_tol = 2 / 101 the row 10 e1 + e2 is redundant: its unknown alone is zero (taken
    // first, it would end the block and drop 0.5 e3 too).
    let mut f = mech.factor(2.0 / 101.0);
    let mut x = b.clone();
    f.solve(&mut x);
    assert_eq!(x[2], 0.0);
    assert!(x[0] != 0.0 && x[1] != 0.0 && x[3] != 0.0, "{x:?}");
}

#[test]
fn minimum_degree_orders_leaves_first_and_counts_the_fill() {
    // A chain of blocks of 2, 3, 1 rows (joints 0-1 and 1-2 share a body): weights 3, 3, 3,
    // block 0 goes first (lowest index), then 1 (weight 1 then); no fill: diagonals 4 + 9 + 1
    // and L_10 (3 × 2), L_21 (1 × 3).
    let chain = Mechanism::new(&[(2, &[0]), (3, &[0, 1]), (1, &[1])], 2, 1);
    let p = BlockPattern::new(&chain.blocks, &chain.adjacent);
    assert_eq!((p.dim(), p.stored_values()), (6, 14 + 6 + 3));
    // A star: a centre on bodies 0, 1, 2 and a leaf on each body.
    let star = |centre: usize, leaf: usize| {
        let joints = [
            (centre, &[0, 1, 2][..]),
            (leaf, &[0]),
            (leaf, &[1]),
            (leaf, &[2]),
        ];
        Mechanism::new(&joints, 3, 1)
    };
    // A centre of 1 row and leaves of 2: the leaves (weight 1) go before the centre (weight 6),
    // no fill: diagonals 1 + 3 · 4, three 1 × 2 blocks.
    let small_centre = star(1, 2);
    let p = BlockPattern::new(&small_centre.blocks, &small_centre.adjacent);
    assert_eq!(p.stored_values(), 13 + 6);
    // A centre of 3 rows and leaves of 1 row: weights 3 all, the centre (index 0) first, and its
    // leaves become a clique: diagonals 9 + 3, column 0: three 1 × 3, then fill 1 × 1 twice
    // and once.
    let star = star(3, 1);
    let p = BlockPattern::new(&star.blocks, &star.adjacent);
    assert_eq!(p.stored_values(), 12 + 9 + 2 + 1);
    // Both orders solve their matrix.
    let mut f = star.factor(1e-12);
    let b = star.rhs(&[1.0, -2.0, 3.0, 0.5, -1.5, 2.5]);
    let mut x = b.clone();
    f.solve(&mut x);
    assert!(star.residual(&x, &b) < 1e-12);
}
