//! The rank decision, the pivot ratios and the copies of [`PivotedCholesky`], on matrices whose
//! factorisation is a line of hand arithmetic.
use super::*;

fn factor(a: &[f64], rel_tol: f64) -> PivotedCholesky {
    let n = (a.len() as f64).sqrt() as usize;
    let mut chol = PivotedCholesky::new(n, rel_tol);
    chol.matrix_mut().copy_from_slice(a);
    chol.factorize();
    chol
}

#[test]
fn pivots_below_rel_tol_of_the_largest_diagonal_are_dropped() {
    // diag(5, 1e-3, 100): the tolerance is 1e-4 · 100 = 1e-2, so the middle unknown is
    // redundant (zero) and the others are b_i / a_ii; with rel_tol 1e-6 all three are kept.
    // The rank-deficient one is factorised after a regular one of the same size (pivoted in the
    // same order, 100 then 5 then the middle row), whose factor must not leak into the dropped
    // unknown.
    let a = [5.0, 0.0, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 100.0];
    let regular = [5.0, 1.0, 0.5, 1.0, 2.0, 0.3, 0.5, 0.3, 100.0];
    let mut chol = factor(&regular, 1e-4);
    assert_eq!(chol.rank(), 3);
    chol.matrix_mut().copy_from_slice(&a);
    chol.factorize();
    assert_eq!((chol.dim(), chol.rank()), (3, 2));
    let mut x = [10.0, 1.0, 50.0];
    chol.solve(&mut x);
    assert_eq!(x[1], 0.0);
    assert!(
        (x[0] - 2.0).abs() < 1e-14 && (x[2] - 0.5).abs() < 1e-15,
        "{x:?}"
    );
    let mut chol = factor(&a, 1e-6);
    assert_eq!(chol.rank(), 3);
    let mut x = [10.0, 1.0, 50.0];
    chol.solve(&mut x);
    for (xi, e) in x.iter().zip([2.0, 1e3, 0.5]) {
        assert!((xi - e).abs() < 1e-12 * e, "{x:?}");
    }
}

#[test]
fn min_ratio_is_the_squared_sine_between_rows() {
    // Rows u = 2 e1 and v = 3 (0.6 e1 + 0.8 e2) in the Gram matrix [[4, 3.6], [3.6, 9]]: v
    // (diagonal 9) is pivoted first, then u keeps 4 − 3.6² / 9 = 2.56 of its 4: 0.64 = sin²θ.
    let mut chol = factor(&[4.0, 3.6, 3.6, 9.0], 1e-12);
    assert!(
        (chol.min_ratio() - 0.64).abs() < 1e-15,
        "{}",
        chol.min_ratio()
    );
    // The permutation maps back: b = A (1, 2) = (11.2, 21.6).
    let mut x = [11.2, 21.6];
    chol.solve(&mut x);
    assert!(
        (x[0] - 1.0).abs() < 1e-14 && (x[1] - 2.0).abs() < 1e-14,
        "{x:?}"
    );
}

#[test]
fn a_copy_solves_as_the_original_whatever_its_former_size() {
    // A = [[4, 2, 0], [2, 5, 1], [0, 1, 3]] (positive definite), b = A (1, −1, 2) = (2, −1, 5).
    let a = [4.0, 2.0, 0.0, 2.0, 5.0, 1.0, 0.0, 1.0, 3.0];
    let original = factor(&a, 1e-12);
    let check = |chol: &mut PivotedCholesky| {
        assert_eq!((chol.dim(), chol.rank()), (3, 3));
        assert_eq!(chol.min_ratio(), original.min_ratio());
        let mut x = [2.0, -1.0, 5.0];
        chol.solve(&mut x);
        for (xi, e) in x.iter().zip([1.0, -1.0, 2.0]) {
            assert!((xi - e).abs() < 1e-14, "{x:?}");
        }
    };
    check(&mut original.clone());
    // Into a factorisation of another size: the copy solves, and it factorises a matrix of the
    // copied size (its storage was resized).
    let mut copy = factor(&[2.0, 0.0, 0.0, 2.0], 1e-12);
    copy.clone_from(&original);
    check(&mut copy);
    copy.matrix_mut().copy_from_slice(&a);
    copy.factorize();
    check(&mut copy);
}
