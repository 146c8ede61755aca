//! Allocation-free dense kernels for the per-step Schur complement solve.

/// Rank-revealing Cholesky factorisation P A Pᵀ = L Lᵀ of a symmetric positive semi-definite matrix
/// with full diagonal pivoting, in preallocated storage. Pivots below `rel_tol` times the largest
/// diagonal are treated as zero: the corresponding (redundant) unknowns are set to zero in
/// [`PivotedCholesky::solve`], which gives an exact solution whenever the right-hand side is
/// consistent (as it is for the constraint equations of a redundantly constrained mechanism).
///
/// The factorisation also forms the explicit inverse L⁻ᵀ L⁻¹ of the leading block: the engine
/// solves many times per factorisation (refinement sweeps), and a matrix-vector product has no
/// dependency chain, while triangular substitutions are bound by the latency of each row.
#[derive(Debug)]
pub struct PivotedCholesky {
    n: usize,
    /// Row-major n × n; after factorisation the lower triangle holds L.
    a: Vec<f64>,
    /// Row-major n × n: L⁻¹ (lower triangle), and (P A Pᵀ)⁻¹ of the leading rank × rank block.
    l_inverse: Vec<f64>,
    inverse: Vec<f64>,
    perm: Vec<usize>,
    /// 1 / L_kk: the substitutions multiply, a division on their critical path costs 4x more.
    inv_diag: Vec<f64>,
    work: Vec<f64>,
    /// Row stride of `inverse` and length of `padded`: n rounded up to a multiple of 8, so every
    /// row of the solve's matrix-vector product is whole chunks of 8 (zero-padded).
    stride: usize,
    padded: Vec<f64>,
    rank: usize,
    rel_tol: f64,
    /// Per position: the diagonal, before elimination, of the row pivoted there.
    original: Vec<f64>,
    /// Smallest kept pivot relative to its row's diagonal before elimination.
    min_ratio: f64,
}

impl Clone for PivotedCholesky {
    fn clone(&self) -> Self {
        let mut copy = Self::new(self.n, self.rel_tol);
        copy.clone_from(self);
        copy
    }
    /// Copies what [`Self::solve`] uses (the inverse, permutation and rank); the factorisation's
    /// scratch (L, L⁻¹, work vectors) is only sized, since every factorisation overwrites it.
    /// Into an existing factorisation of the same size this allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        let n = source.n;
        self.n = n;
        self.stride = source.stride;
        self.rank = source.rank;
        self.rel_tol = source.rel_tol;
        self.inverse.clone_from(&source.inverse);
        self.min_ratio = source.min_ratio;
        self.perm.clone_from(&source.perm);
        for (scratch, len) in [
            (&mut self.a, n * n),
            (&mut self.l_inverse, n * n),
            (&mut self.inv_diag, n),
            (&mut self.work, n),
            (&mut self.padded, source.stride),
            (&mut self.original, n),
        ] {
            scratch.resize(len, 0.0);
        }
    }
}

impl PivotedCholesky {
    pub fn new(n: usize, rel_tol: f64) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            l_inverse: vec![0.0; n * n],
            inverse: vec![0.0; n * n.div_ceil(8) * 8],
            perm: (0..n).collect(),
            inv_diag: vec![0.0; n],
            work: vec![0.0; n],
            stride: n.div_ceil(8) * 8,
            padded: vec![0.0; n.div_ceil(8) * 8],
            rank: 0,
            rel_tol,
            original: vec![0.0; n],
            min_ratio: 1.0,
        }
    }
    pub fn dim(&self) -> usize {
        self.n
    }
    /// Numerical rank found by the last factorisation.
    pub fn rank(&self) -> usize {
        self.rank
    }
    /// Smallest kept pivot of the last factorisation relative to its row's diagonal before
    /// elimination: the squared sine of the smallest angle (in the metric of the factorised
    /// matrix) between a kept row and the span of the rows pivoted before it. Near a singular
    /// position of a mechanism it tends to zero.
    pub fn min_ratio(&self) -> f64 {
        self.min_ratio
    }
    /// Storage for the matrix to factorise (row-major, full symmetric).
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factorises the matrix currently stored in [`Self::matrix_mut`] (only the lower triangle is
    /// read; it is overwritten by L), and the inverse used by [`Self::solve`].
    pub fn factorize(&mut self) {
        let n = self.n;
        let a = &mut self.a;
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        let max_diag = (0..n).map(|i| a[i * n + i]).fold(0.0, f64::max);
        for (i, o) in self.original.iter_mut().enumerate() {
            *o = a[i * n + i];
        }
        self.min_ratio = 1.0;
        let tol = self.rel_tol * max_diag.max(f64::MIN_POSITIVE);
        self.rank = n;
        for k in 0..n {
            let (piv, dmax) = (k..n)
                .map(|i| (i, a[i * n + i]))
                .fold((k, f64::NEG_INFINITY), |m, x| if x.1 > m.1 { x } else { m });
            if dmax <= tol {
                self.rank = k;
                break;
            }
            if piv != k {
                // Symmetric swap of rows/columns k and piv in lower-triangular storage.
                self.perm.swap(k, piv);
                self.original.swap(k, piv);
                a.swap(k * n + k, piv * n + piv);
                for j in 0..k {
                    a.swap(k * n + j, piv * n + j);
                }
                for i in k + 1..piv {
                    a.swap(i * n + k, piv * n + i);
                }
                for i in piv + 1..n {
                    a.swap(i * n + k, i * n + piv);
                }
            }
            self.min_ratio = self.min_ratio.min(dmax / self.original[k]);
            let d = dmax.sqrt();
            a[k * n + k] = d;
            self.inv_diag[k] = 1.0 / d;
            // Column k of L, copied contiguous so the update below runs over slices
            // (no strided access, no bounds checks in the inner loop).
            let column = &mut self.work;
            for i in k + 1..n {
                a[i * n + k] *= self.inv_diag[k];
                column[i] = a[i * n + k];
            }
            for i in k + 1..n {
                let lik = column[i];
                if lik != 0.0 {
                    let row = &mut a[i * n + k + 1..=i * n + i];
                    for (x, &l) in row.iter_mut().zip(&column[k + 1..=i]) {
                        *x -= lik * l;
                    }
                }
            }
        }
        self.form_inverse();
    }

    /// L⁻¹ row by row (row i = −(Σ_k L_ik row_k of L⁻¹) / L_ii), then L⁻ᵀ L⁻¹ as a sum of
    /// outer products of the rows of L⁻¹; every inner loop is a contiguous axpy.
    fn form_inverse(&mut self) {
        let (n, r) = (self.n, self.rank);
        let (l, li, acc) = (&self.a, &mut self.l_inverse, &mut self.work);
        for i in 0..r {
            acc[..i].fill(0.0);
            for k in 0..i {
                let lik = l[i * n + k];
                if lik != 0.0 {
                    let row_k = &li[k * n..=k * n + k];
                    for (a, &x) in acc[..=k].iter_mut().zip(row_k) {
                        *a += lik * x;
                    }
                }
            }
            let d = self.inv_diag[i];
            for (x, &a) in li[i * n..i * n + i].iter_mut().zip(&acc[..i]) {
                *x = -d * a;
            }
            li[i * n + i] = d;
        }
        // Lower triangle (X_pq, q ≤ p) as Σ_k row_k[p] row_k[..=p], then mirrored; the columns
        // from the rank up to the stride stay zero.
        let (inv, st) = (&mut self.inverse, self.stride);
        for p in 0..r {
            inv[p * st..(p + 1) * st].fill(0.0);
        }
        for k in 0..r {
            let row_k = &li[k * n..=k * n + k];
            for (p, &c) in row_k.iter().enumerate() {
                if c != 0.0 {
                    for (x, &y) in inv[p * st..=p * st + p].iter_mut().zip(row_k) {
                        *x += c * y;
                    }
                }
            }
        }
        for p in 0..r {
            for q in 0..p {
                inv[q * st + p] = inv[p * st + q];
            }
        }
    }

    /// Solves A x = b in place (`x` holds b on entry); redundant unknowns are zero.
    pub fn solve(&mut self, x: &mut [f64]) {
        let (r, st, y) = (self.rank, self.stride, &mut self.padded);
        for (yi, &p) in y.iter_mut().zip(&self.perm) {
            *yi = x[p];
        }
        for (i, &p) in self.perm.iter().enumerate() {
            x[p] = if i < r {
                dot8(&self.inverse[i * st..(i + 1) * st], y)
            } else {
                0.0
            };
        }
    }
}

/// Dot product of two equally long slices made of whole chunks of 8, with eight independent
/// accumulators: one running sum would be bound by the latency of the floating-point add. The
/// fixed-size chunks let the compiler keep the accumulators in vector registers without shuffles.
fn dot8(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    for (x, y) in a.as_chunks::<8>().0.iter().zip(b.as_chunks::<8>().0) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A = B Bᵀ + I/10 of a 17 × 17 B of deterministic numbers: the solve of A x = e_j gives
    /// column j of A⁻¹, so A times it must give e_j (checked against A itself, not the code).
    #[test]
    fn inverse_of_a_regular_matrix_times_the_matrix_is_the_identity() {
        const N: usize = 17;
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        let b: Vec<f64> = (0..N * N).map(|_| next()).collect();
        let mut chol = PivotedCholesky::new(N, 1e-12);
        let mut a = vec![0.0; N * N];
        for i in 0..N {
            for j in 0..N {
                let v: f64 = (0..N).map(|k| b[i * N + k] * b[j * N + k]).sum();
                a[i * N + j] = v + if i == j { 0.1 } else { 0.0 };
            }
        }
        chol.matrix_mut().copy_from_slice(&a);
        chol.factorize();
        assert_eq!(chol.rank(), N);
        for j in 0..N {
            let mut x = [0.0; N];
            x[j] = 1.0;
            chol.solve(&mut x);
            for i in 0..N {
                let ax: f64 = (0..N).map(|k| a[i * N + k] * x[k]).sum();
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((ax - expected).abs() < 1e-9, "({i}, {j}): {ax}");
            }
        }
    }

    #[test]
    fn solves_rank_deficient_consistent_system() {
        // A = B Bᵀ with B = [[1,0],[0,1],[1,1]] has rank 2.
        let b = [[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
        let mut chol = PivotedCholesky::new(3, 1e-12);
        for i in 0..3 {
            for j in 0..3 {
                chol.matrix_mut()[i * 3 + j] = b[i][0] * b[j][0] + b[i][1] * b[j][1];
            }
        }
        let a: Vec<f64> = chol.matrix_mut().to_vec();
        chol.factorize();
        assert_eq!(chol.rank(), 2);
        // A right-hand side in the range of B (hence of A) is consistent.
        let mut rhs_c = [0.0; 3];
        for i in 0..3 {
            rhs_c[i] = b[i][0] + 2.0 * b[i][1];
        }
        let mut x = rhs_c;
        chol.solve(&mut x);
        for i in 0..3 {
            let ax: f64 = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
            assert!(
                (ax - rhs_c[i]).abs() < 1e-12,
                "row {i}: {ax} vs {}",
                rhs_c[i]
            );
        }
    }
}

#[cfg(test)]
mod pivoting_tests;
