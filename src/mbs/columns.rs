//! Small dense kernels of the hub solve ([`crate::mbs::hub`]): linear combinations of the
//! columns of a matrix, and the inversion of a symmetric positive definite block by sweeps; each
//! with a variant on 4-wide vectors and fused multiply-adds for CPUs that have AVX2 and FMA,
//! chosen at run time (the build targets baseline x86-64).
//!
//! The matrix is stored column after column, each column padded with zeros to a multiple of 4;
//! the result is accumulated up to 24 rows at a time in registers over all columns, so the work
//! is one broadcast and one (AVX2) or two (SSE2) vector multiply-adds per column and 4 rows, with
//! no horizontal sums and no loops of a few iterations.

/// Which variant [`Columns::combine`] runs; the CPU's, detected once.
#[derive(Clone, Copy, Debug)]
pub struct Columns {
    fused: bool,
}

impl Columns {
    /// The variant for this CPU: AVX2 with FMA where it has both, else the baseline one. The two
    /// differ in rounding only (a fused multiply-add rounds once).
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        let fused = std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let fused = false;
        Self { fused }
    }

    /// `out` = Σ_i `coefficients[i]` · column i, where column i is
    /// `columns[i·s .. (i+1)·s]` with s = `out.len()`, a multiple of 4.
    #[inline]
    pub fn combine(self, columns: &[f64], coefficients: &[f64], out: &mut [f64]) {
        debug_assert!(
            out.len().is_multiple_of(4) && columns.len() >= coefficients.len() * out.len()
        );
        self.dispatch(
            #[inline(always)]
            move |fused| match fused {
                true => combine_tiles::<true>(columns, coefficients, out),
                false => combine_tiles::<false>(columns, coefficients, out),
            },
        );
    }

    /// Runs `f` compiled for AVX2 and FMA where the CPU has them, with `true` (whether fused
    /// multiply-adds are fast), else `f(false)`: what `f` inlines (its body, the
    /// `#[inline(always)]` functions it calls) then runs on 4-wide vectors.
    #[inline(always)]
    pub fn dispatch<R>(self, f: impl FnOnce(bool) -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        #[allow(unsafe_code)]
        if self.fused {
            // SAFETY: `fused` is only set when the CPU has AVX2 and FMA (`detect`).
            return unsafe { run_fused(f) };
        }
        f(false)
    }

    /// Inverts in place the symmetric positive definite n × n matrix in `a` (row-major, full,
    /// rows `stride` apart, `stride` a multiple of 4 and every row's entries from n to `stride`
    /// zero) by symmetric sweeps (Gauss-Jordan elimination), the largest remaining pivot first:
    /// the pivots and their order are those of the pivoted Cholesky factorisation
    /// ([`crate::mbs::dense::PivotedCholesky`]). Returns the smallest pivot relative to its
    /// diagonal before elimination, or `None` (and `a` undefined) when a pivot is at most
    /// `rel_tol` times the largest diagonal. `scratch` holds 2 n + `stride` numbers.
    pub fn invert_spd(
        self,
        a: &mut [f64],
        n: usize,
        stride: usize,
        rel_tol: f64,
        scratch: &mut [f64],
    ) -> Option<f64> {
        debug_assert!(stride.is_multiple_of(4) && stride >= n && a.len() >= n * stride);
        // Not through `dispatch`: inside a closure the slices lose their no-alias guarantee and
        // the sweeps cost a third more.
        #[cfg(target_arch = "x86_64")]
        #[allow(unsafe_code)]
        if self.fused {
            // SAFETY: `fused` is only set when the CPU has AVX2 and FMA (`detect`).
            return unsafe { invert_spd_fused(a, n, stride, rel_tol, scratch) };
        }
        invert_spd_sweeps::<false>(a, n, stride, rel_tol, scratch)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn invert_spd_fused(
    a: &mut [f64],
    n: usize,
    stride: usize,
    rel_tol: f64,
    scratch: &mut [f64],
) -> Option<f64> {
    invert_spd_sweeps::<true>(a, n, stride, rel_tol, scratch)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_fused<R>(f: impl FnOnce(bool) -> R) -> R {
    f(true)
}

/// The sweeps of [`Columns::invert_spd`]. Sweeping pivot k (d = a_kk) maps a_ij to
/// a_ij − a_ik a_kj / d, a_ik and a_kj to a_kj / d, a_kk to −1/d; after all n the matrix is −A⁻¹.
/// The diagonal of the rows not yet swept is that of the Schur complement, so the pivots are
/// the pivoted Cholesky factorisation's squared diagonal.
#[inline(always)]
fn invert_spd_sweeps<const FUSED: bool>(
    a: &mut [f64],
    n: usize,
    stride: usize,
    rel_tol: f64,
    scratch: &mut [f64],
) -> Option<f64> {
    let (original, rest) = scratch.split_at_mut(n);
    let (swept, pivot_row) = rest.split_at_mut(n);
    let pivot_row = &mut pivot_row[..stride];
    for (i, (o, s)) in original.iter_mut().zip(swept.iter_mut()).enumerate() {
        *o = a[i * stride + i];
        *s = 0.0;
    }
    let tol = rel_tol * original.iter().fold(f64::MIN_POSITIVE, |m, &d| m.max(d));
    let mut min_ratio: f64 = 1.0;
    for _ in 0..n {
        let (k, d) = (0..n)
            .filter(|&i| swept[i] == 0.0)
            .map(|i| (i, a[i * stride + i]))
            .fold((0, f64::NEG_INFINITY), |m, x| if x.1 > m.1 { x } else { m });
        if d <= tol {
            return None;
        }
        swept[k] = 1.0;
        min_ratio = min_ratio.min(d / original[k]);
        let inv_d = 1.0 / d;
        for (p, &x) in pivot_row.iter_mut().zip(&a[k * stride..(k + 1) * stride]) {
            *p = x * inv_d;
        }
        for (i, row) in a[..n * stride].chunks_exact_mut(stride).enumerate() {
            if i == k {
                row.copy_from_slice(pivot_row);
                row[k] = -inv_d;
                continue;
            }
            let f = row[k];
            let (row4, _) = row.as_chunks_mut::<4>();
            for (x, p) in row4.iter_mut().zip(pivot_row.as_chunks::<4>().0) {
                for j in 0..4 {
                    x[j] = if FUSED {
                        (-f).mul_add(p[j], x[j])
                    } else {
                        x[j] - f * p[j]
                    };
                }
            }
            row[k] = f * inv_d;
        }
    }
    for x in a[..n * stride].iter_mut() {
        *x = -*x;
    }
    Some(min_ratio)
}

/// The kernel of both variants; inlined into each, so each is compiled for its instruction set.
/// The rows go in groups of up to 24 (six vectors of 4), whose accumulators stay in registers.
#[inline(always)]
fn combine_tiles<const FUSED: bool>(columns: &[f64], coefficients: &[f64], out: &mut [f64]) {
    let quads = out.len() / 4;
    let (columns, _) = columns.as_chunks::<4>();
    let (out, _) = out.as_chunks_mut::<4>();
    let mut first = 0;
    while first < quads {
        first += match quads - first {
            1 => combine_group::<1, FUSED>(columns, quads, first, coefficients, out),
            2 | 3 => combine_group::<2, FUSED>(columns, quads, first, coefficients, out),
            4 | 5 => combine_group::<4, FUSED>(columns, quads, first, coefficients, out),
            _ => combine_group::<6, FUSED>(columns, quads, first, coefficients, out),
        };
    }
}

/// Vectors `first .. first + G` of the combination (each column `quads` vectors of 4 long) into
/// `out`; returns G.
#[inline(always)]
fn combine_group<const G: usize, const FUSED: bool>(
    columns: &[[f64; 4]],
    quads: usize,
    first: usize,
    coefficients: &[f64],
    out: &mut [[f64; 4]],
) -> usize {
    let mut acc = [[0.0; 4]; G];
    for (column, &c) in columns.chunks_exact(quads).zip(coefficients) {
        for (acc, x) in acc.iter_mut().zip(&column[first..first + G]) {
            for k in 0..4 {
                acc[k] = if FUSED {
                    c.mul_add(x[k], acc[k])
                } else {
                    acc[k] + c * x[k]
                };
            }
        }
    }
    out[first..first + G].copy_from_slice(&acc);
    G
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mbs::dense::PivotedCholesky;
    use crate::mbs::test_numbers::numbers;

    /// The baseline variant and this CPU's (the same one where it lacks AVX2 or FMA).
    fn variants() -> [Columns; 2] {
        [Columns { fused: false }, Columns::detect()]
    }

    #[test]
    fn a_combination_of_columns_is_their_weighted_sum() {
        let mut next = numbers(3);
        for kernel in variants() {
            // Every grouping of the rows: 1, 2, 4 and 6 vectors of 4 and their sums.
            for stride in (4..=40).step_by(4) {
                let n = 7;
                let columns: Vec<f64> = (0..n * stride).map(|_| next()).collect();
                let coefficients: Vec<f64> = (0..n).map(|_| next()).collect();
                let mut out = vec![f64::NAN; stride];
                kernel.combine(&columns, &coefficients, &mut out);
                for (r, &o) in out.iter().enumerate() {
                    let sum: f64 = (0..n)
                        .map(|i| coefficients[i] * columns[i * stride + r])
                        .sum();
                    assert!(
                        (o - sum).abs() < 1e-14,
                        "stride {stride}, row {r}: {o} vs {sum}"
                    );
                }
            }
        }
    }

    /// A = B Bᵀ + I/10 (n × n) stored with rows `stride` apart, its padding zero.
    fn spd(n: usize, inner: usize, stride: usize, shift: f64) -> Vec<f64> {
        let mut next = numbers(11);
        let b: Vec<f64> = (0..n * inner).map(|_| next()).collect();
        let mut a = vec![0.0; n * stride];
        for i in 0..n {
            for j in 0..n {
                let v: f64 = (0..inner)
                    .map(|k| b[i * inner + k] * b[j * inner + k])
                    .sum();
                a[i * stride + j] = v + if i == j { shift } else { 0.0 };
            }
        }
        a
    }

    #[test]
    fn the_swept_matrix_times_the_matrix_is_the_identity_with_the_choleskys_pivots() {
        let (n, stride) = (17, 24);
        let a = spd(n, n, stride, 0.1);
        let mut cholesky = PivotedCholesky::new(n, 1e-12);
        for i in 0..n {
            cholesky.matrix_mut()[i * n..(i + 1) * n].copy_from_slice(&a[i * stride..][..n]);
        }
        cholesky.factorize();
        for kernel in variants() {
            let mut x = a.clone();
            let mut scratch = vec![0.0; 2 * n + stride];
            let ratio = kernel.invert_spd(&mut x, n, stride, 1e-12, &mut scratch);
            let ratio = ratio.expect("A is regular");
            assert!((ratio - cholesky.min_ratio()).abs() < 1e-12 * cholesky.min_ratio());
            for i in 0..n {
                for j in 0..n {
                    let ax: f64 = (0..n).map(|k| a[i * stride + k] * x[k * stride + j]).sum();
                    let expected = if i == j { 1.0 } else { 0.0 };
                    assert!((ax - expected).abs() < 1e-10, "({i}, {j}): {ax}");
                }
                assert!(
                    x[i * stride + n..(i + 1) * stride]
                        .iter()
                        .all(|&p| p == 0.0)
                );
            }
        }
    }

    #[test]
    fn a_rank_deficient_matrix_is_refused() {
        // B B^T of a 9 × 5 B has rank 5.
        let (n, stride) = (9, 12);
        for kernel in variants() {
            let mut a = spd(n, 5, stride, 0.0);
            let mut scratch = vec![0.0; 2 * n + stride];
            assert_eq!(
                kernel.invert_spd(&mut a, n, stride, 1e-10, &mut scratch),
                None
            );
        }
    }
}
