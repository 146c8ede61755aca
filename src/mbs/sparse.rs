//! Block-sparse rank-revealing Cholesky of the Schur complement S = Φ_q M⁻¹ Φ_qᵀ, for mechanisms
//! too large for the dense kernel of [`crate::mbs::dense`].
//!
//! S has one block row per joint, and block (a, b) is non-zero only when joints a and b share a
//! moving body. [`BlockPattern::new`] orders the joints once (minimum degree on that graph,
//! which eliminates a chain or a tree from its leaves and a chain of closed loops along the
//! chain, so the factor stays O(joints)) and computes the pattern of the factor with its fill.
//! [`BlockCholesky`] holds the numbers: per block a dense Cholesky with diagonal pivoting inside
//! the block, the off-diagonal blocks of L, and the rank decision per row (below).
//!
//! Rank decision: a pivot is the part of its row's diagonal S_ii that the rows eliminated
//! before it do not explain (d / S_ii is the squared sine of the angle, in the M⁻¹ metric, between
//! the row and their span). A pivot with d ≤ `rel_tol` S_ii belongs to a redundant equation: its
//! unknown is set to zero, which solves every consistent right-hand side exactly. The smallest
//! kept ratio is reported ([`BlockCholesky::min_ratio`]): it tends to zero near a singular
//! position of the mechanism.
use std::sync::Arc;

/// Largest number of equations of one joint (a fixed joint has 6).
pub const MAX_BLOCK: usize = 6;

/// The elimination order and the block pattern of the factor; fixed by the mechanism.
#[derive(Debug)]
pub struct BlockPattern {
    /// Per block (in elimination order): first scalar row of S (original numbering), size.
    start: Vec<usize>,
    size: Vec<usize>,
    /// Per block k: the later blocks of column k of L (sorted), `col_ptr[k]..col_ptr[k + 1]`.
    col_ptr: Vec<usize>,
    col_rows: Vec<usize>,
    /// Offset of each stored block in the value array: diagonal blocks (m_k × m_k), then per
    /// column entry (m_i × m_k), row-major.
    diag_offset: Vec<usize>,
    entry_offset: Vec<usize>,
    values: usize,
    /// Per column k and per pair (i ≥ j) of its entries: the offset of block (i, j) (the diagonal
    /// block when i == j), in the order the factorisation visits them.
    update_ptr: Vec<usize>,
    update_target: Vec<usize>,
    /// Scalar dimension of S.
    dim: usize,
    /// Per joint: its block's place in the elimination order.
    position: Vec<usize>,
}

impl BlockPattern {
    /// `blocks[b]` = (first row, size) of joint b's rows; `adjacent` lists the pairs of joints
    /// that share a moving body.
    pub fn new(blocks: &[(usize, usize)], adjacent: &[(usize, usize)]) -> Self {
        let nb = blocks.len();
        let mut neighbours: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); nb];
        for &(a, b) in adjacent {
            if a != b {
                neighbours[a].insert(b);
                neighbours[b].insert(a);
            }
        }
        // Minimum degree (weighted by the rows of the neighbours), with the elimination graph's
        // fill: eliminating a block joins its remaining neighbours into a clique.
        let mut eliminated = vec![false; nb];
        let mut order = Vec::with_capacity(nb);
        let mut columns: Vec<Vec<usize>> = vec![Vec::new(); nb];
        for _ in 0..nb {
            let weight = |b: usize| neighbours[b].iter().map(|&n| blocks[n].1).sum::<usize>();
            let next = (0..nb)
                .filter(|&b| !eliminated[b])
                .min_by_key(|&b| (weight(b), b))
                .expect("a block is left");
            eliminated[next] = true;
            let rest: Vec<usize> = neighbours[next].iter().copied().collect();
            for &a in &rest {
                neighbours[a].remove(&next);
                for &b in &rest {
                    if a != b {
                        neighbours[a].insert(b);
                    }
                }
            }
            columns[next] = rest;
            order.push(next);
        }
        let mut position = vec![0; nb];
        for (k, &b) in order.iter().enumerate() {
            position[b] = k;
        }
        let (mut start, mut size) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        let (mut col_ptr, mut col_rows) = (vec![0], Vec::new());
        for &b in &order {
            start.push(blocks[b].0);
            size.push(blocks[b].1);
            let mut rows: Vec<usize> = columns[b].iter().map(|&n| position[n]).collect();
            rows.sort_unstable();
            col_rows.extend(rows);
            col_ptr.push(col_rows.len());
        }
        let mut values = 0;
        let mut diag_offset = Vec::with_capacity(nb);
        for &m in &size {
            diag_offset.push(values);
            values += m * m;
        }
        let mut entry_offset = Vec::with_capacity(col_rows.len());
        for k in 0..nb {
            for &i in &col_rows[col_ptr[k]..col_ptr[k + 1]] {
                entry_offset.push(values);
                values += size[i] * size[k];
            }
        }
        let mut pattern = Self {
            start,
            size,
            col_ptr,
            col_rows,
            diag_offset,
            entry_offset,
            values,
            update_ptr: vec![0],
            update_target: Vec::new(),
            dim: blocks.iter().map(|b| b.1).sum(),
            position,
        };
        for k in 0..nb {
            let entries = pattern.col_ptr[k]..pattern.col_ptr[k + 1];
            for (p, &i) in entries.clone().zip(&pattern.col_rows[entries.clone()]) {
                for &j in &pattern.col_rows[pattern.col_ptr[k]..=p] {
                    let target = pattern
                        .block_offset(i, j)
                        .expect("the fill of an elimination is in the pattern");
                    pattern.update_target.push(target);
                }
            }
            pattern.update_ptr.push(pattern.update_target.len());
        }
        pattern
    }

    /// Offset of block (i, j), i ≥ j in elimination order, if it is in the pattern.
    fn block_offset(&self, i: usize, j: usize) -> Option<usize> {
        if i == j {
            return Some(self.diag_offset[i]);
        }
        let entries = self.col_ptr[j]..self.col_ptr[j + 1];
        let at = self.col_rows[entries.clone()].binary_search(&i).ok()?;
        Some(self.entry_offset[entries.start + at])
    }

    /// Where the entries (r, s) of S between the rows r of joint `a` and s of joint `b` are
    /// stored (one of (r, s) and (s, r): the lower triangle's).
    pub fn block_of(&self, a: usize, b: usize) -> StoredBlock {
        let (a_pos, b_pos) = (self.position[a], self.position[b]);
        // Block (i, j), i ≥ j, is stored row-major m_i × m_j; a diagonal block is written as
        // entries (r, s) with s ≥ r of joint a, i.e. at (s, r) of its lower triangle.
        if a_pos > b_pos {
            StoredBlock {
                offset: self
                    .block_offset(a_pos, b_pos)
                    .expect("adjacent joints have a block"),
                stride_a: self.size[b_pos],
                stride_b: 1,
            }
        } else {
            StoredBlock {
                offset: self
                    .block_offset(b_pos, a_pos)
                    .expect("adjacent joints have a block"),
                stride_a: 1,
                stride_b: self.size[a_pos],
            }
        }
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Non-zero numbers of the factor (a measure of its cost).
    pub fn stored_values(&self) -> usize {
        self.values
    }
}

/// Where a block of S is stored (see [`BlockPattern::block_of`]).
#[derive(Debug, Clone, Copy)]
pub struct StoredBlock {
    pub offset: usize,
    /// Strides of the first and second joint's local row index.
    pub stride_a: usize,
    pub stride_b: usize,
}

/// The numbers of a block factorisation over a [`BlockPattern`]: allocation-free to refactorise,
/// solve and copy into one of the same pattern.
#[derive(Debug)]
pub struct BlockCholesky {
    pattern: Arc<BlockPattern>,
    /// The matrix before [`Self::factorize`], the factor after.
    values: Vec<f64>,
    /// Per block: the pivot order inside the block (local rows), and how many pivots are kept.
    perm: Vec<[u8; MAX_BLOCK]>,
    kept: Vec<u8>,
    /// Per scalar row (original numbering): its diagonal before elimination.
    original: Vec<f64>,
    /// 1 / L_cc of every kept pivot, per block in pivot order.
    inv_diag: Vec<[f64; MAX_BLOCK]>,
    work: Vec<f64>,
    min_ratio: f64,
    rel_tol: f64,
}

impl Clone for BlockCholesky {
    fn clone(&self) -> Self {
        Self {
            pattern: Arc::clone(&self.pattern),
            values: self.values.clone(),
            perm: self.perm.clone(),
            kept: self.kept.clone(),
            original: self.original.clone(),
            inv_diag: self.inv_diag.clone(),
            work: self.work.clone(),
            min_ratio: self.min_ratio,
            rel_tol: self.rel_tol,
        }
    }
    /// Into a factorisation of the same pattern this allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        self.pattern = Arc::clone(&source.pattern);
        self.values.clone_from(&source.values);
        self.perm.clone_from(&source.perm);
        self.kept.clone_from(&source.kept);
        self.original.clone_from(&source.original);
        self.inv_diag.clone_from(&source.inv_diag);
        self.work.resize(source.work.len(), 0.0);
        self.min_ratio = source.min_ratio;
        self.rel_tol = source.rel_tol;
    }
}

impl BlockCholesky {
    pub fn new(pattern: Arc<BlockPattern>, rel_tol: f64) -> Self {
        let (nb, n, nv) = (pattern.size.len(), pattern.dim, pattern.values);
        Self {
            pattern,
            values: vec![0.0; nv],
            perm: vec![[0; MAX_BLOCK]; nb],
            kept: vec![0; nb],
            original: vec![0.0; n],
            inv_diag: vec![[0.0; MAX_BLOCK]; nb],
            work: vec![0.0; n],
            min_ratio: 1.0,
            rel_tol,
        }
    }

    pub fn pattern(&self) -> &BlockPattern {
        &self.pattern
    }

    /// Storage for the matrix to factorise: zero it with [`Self::clear`], then write the lower
    /// triangle of S at the places [`BlockPattern::block_of`] gives.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    pub fn clear(&mut self) {
        self.values.fill(0.0);
    }

    /// See [`crate::mbs::dense::PivotedCholesky::min_ratio`].
    pub fn min_ratio(&self) -> f64 {
        self.min_ratio
    }

    /// Factorises the matrix in [`Self::values_mut`] in place.
    pub fn factorize(&mut self) {
        let p = Arc::clone(&self.pattern);
        let v = &mut self.values;
        self.min_ratio = 1.0;
        for k in 0..p.size.len() {
            let (m, d0) = (p.size[k], p.diag_offset[k]);
            for r in 0..m {
                self.original[p.start[k] + r] = v[d0 + r * m + r];
            }
        }
        for k in 0..p.size.len() {
            let (m, d0) = (p.size[k], p.diag_offset[k]);
            // Dense pivoted Cholesky of the (updated) diagonal block, in place, lower triangle;
            // pivots chosen by the largest ratio to the row's original diagonal.
            let perm = &mut self.perm[k];
            for (c, x) in perm.iter_mut().enumerate() {
                *x = c as u8;
            }
            let mut kept = m;
            for c in 0..m {
                let ratio = |r: usize, v: &[f64]| {
                    let o = self.original[p.start[k] + perm[r] as usize];
                    if o > 0.0 { v[d0 + r * m + r] / o } else { 0.0 }
                };
                let best = (c..m)
                    .max_by(|&a, &b| ratio(a, v).total_cmp(&ratio(b, v)))
                    .expect("c < m");
                let best_ratio = ratio(best, v);
                if best_ratio.is_nan() || best_ratio <= self.rel_tol {
                    kept = c;
                    break;
                }
                if best != c {
                    swap_symmetric(v, d0, m, c, best);
                    perm.swap(c, best);
                    let off = &p.entry_offset[p.col_ptr[k]..p.col_ptr[k + 1]];
                    for (&i, &o) in p.col_rows[p.col_ptr[k]..p.col_ptr[k + 1]].iter().zip(off) {
                        for r in 0..p.size[i] {
                            v.swap(o + r * m + c, o + r * m + best);
                        }
                    }
                }
                self.min_ratio = self.min_ratio.min(best_ratio);
                let l = v[d0 + c * m + c].sqrt();
                let inv = 1.0 / l;
                self.inv_diag[k][c] = inv;
                v[d0 + c * m + c] = l;
                for r in c + 1..m {
                    v[d0 + r * m + c] *= inv;
                }
                for r in c + 1..m {
                    let lrc = v[d0 + r * m + c];
                    for s in c + 1..=r {
                        v[d0 + r * m + s] -= lrc * v[d0 + s * m + c];
                    }
                }
                // The entries below the block: L_ic = A_ic / l after the earlier pivots' parts.
                let off = &p.entry_offset[p.col_ptr[k]..p.col_ptr[k + 1]];
                for (&i, &o) in p.col_rows[p.col_ptr[k]..p.col_ptr[k + 1]].iter().zip(off) {
                    for r in 0..p.size[i] {
                        let mut x = v[o + r * m + c];
                        for q in 0..c {
                            x -= v[o + r * m + q] * v[d0 + c * m + q];
                        }
                        v[o + r * m + c] = x * inv;
                    }
                }
            }
            self.kept[k] = kept as u8;
            // Dropped pivots: their rows and columns of L are zero.
            for c in kept..m {
                for r in 0..m {
                    v[d0 + r * m + c] = 0.0;
                    v[d0 + c * m + r] = 0.0;
                }
                let off = &p.entry_offset[p.col_ptr[k]..p.col_ptr[k + 1]];
                for (&i, &o) in p.col_rows[p.col_ptr[k]..p.col_ptr[k + 1]].iter().zip(off) {
                    for r in 0..p.size[i] {
                        v[o + r * m + c] = 0.0;
                    }
                }
            }
            match m {
                1 => schur_update::<1>(&p, v, k),
                2 => schur_update::<2>(&p, v, k),
                3 => schur_update::<3>(&p, v, k),
                4 => schur_update::<4>(&p, v, k),
                5 => schur_update::<5>(&p, v, k),
                6 => schur_update::<6>(&p, v, k),
                _ => {}
            }
        }
    }

    /// Solves S x = b in place (`x` holds b on entry); the unknowns of dropped pivots are zero.
    pub fn solve(&mut self, x: &mut [f64]) {
        let factor = Factor {
            p: &self.pattern,
            v: &self.values,
            perm: &self.perm,
            kept: &self.kept,
            inv_diag: &self.inv_diag,
        };
        let y = &mut self.work;
        y.copy_from_slice(x);
        // Forward: L z = P b, z stored in pivot order in y's block slots.
        for k in 0..factor.p.size.len() {
            match factor.p.size[k] {
                1 => factor.forward::<1>(k, y),
                2 => factor.forward::<2>(k, y),
                3 => factor.forward::<3>(k, y),
                4 => factor.forward::<4>(k, y),
                5 => factor.forward::<5>(k, y),
                6 => factor.forward::<6>(k, y),
                _ => {}
            }
        }
        // Backward: Lᵀ (P x) = z; x in original row order.
        for k in (0..factor.p.size.len()).rev() {
            match factor.p.size[k] {
                1 => factor.backward::<1>(k, y, x),
                2 => factor.backward::<2>(k, y, x),
                3 => factor.backward::<3>(k, y, x),
                4 => factor.backward::<4>(k, y, x),
                5 => factor.backward::<5>(k, y, x),
                6 => factor.backward::<6>(k, y, x),
                _ => {}
            }
        }
    }
}

/// The parts of a [`BlockCholesky`] a solve reads. Its kernels take the block size as a
/// constant, so that the products with the blocks of L are unrolled with z in registers.
struct Factor<'a> {
    p: &'a BlockPattern,
    v: &'a [f64],
    perm: &'a [[u8; MAX_BLOCK]],
    kept: &'a [u8],
    inv_diag: &'a [[f64; MAX_BLOCK]],
}

impl Factor<'_> {
    /// The entries (block row, offset of L_ik) of column k of L.
    #[inline]
    fn column(&self, k: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let entries = self.p.col_ptr[k]..self.p.col_ptr[k + 1];
        self.p.col_rows[entries.clone()]
            .iter()
            .copied()
            .zip(self.p.entry_offset[entries].iter().copied())
    }

    /// Block k (of size M): its first row, diagonal block of L, kept pivots, pivot order and the
    /// inverses of its kept pivots.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn block<const M: usize>(
        &self,
        k: usize,
    ) -> (usize, &[f64], usize, &[u8; MAX_BLOCK], &[f64; MAX_BLOCK]) {
        let d0 = self.p.diag_offset[k];
        (
            self.p.start[k],
            &self.v[d0..d0 + M * M],
            self.kept[k] as usize,
            &self.perm[k],
            &self.inv_diag[k],
        )
    }

    /// Block k (of size M) of the forward substitution.
    fn forward<const M: usize>(&self, k: usize, y: &mut [f64]) {
        let (s0, diag, kept, perm, inv) = self.block::<M>(k);
        let mut z = [0.0; M];
        for c in 0..kept {
            let mut t = y[s0 + perm[c] as usize];
            for q in 0..c {
                t -= diag[c * M + q] * z[q];
            }
            z[c] = t * inv[c];
        }
        // The columns of dropped pivots are zero in L, and so are their z.
        for (i, o) in self.column(k) {
            let (si, mi) = (self.p.start[i], self.p.size[i]);
            for (yr, row) in y[si..si + mi]
                .iter_mut()
                .zip(self.v[o..o + mi * M].chunks_exact(M))
            {
                let mut t = 0.0;
                for (l, z) in row.iter().zip(&z) {
                    t += l * z;
                }
                *yr -= t;
            }
        }
        y[s0..s0 + M].copy_from_slice(&z);
    }

    /// Block k (of size M) of the backward substitution: `y` holds z, `x` the solution's later
    /// blocks.
    fn backward<const M: usize>(&self, k: usize, y: &[f64], x: &mut [f64]) {
        let (s0, diag, kept, perm, inv) = self.block::<M>(k);
        let mut z = [0.0; M];
        z.copy_from_slice(&y[s0..s0 + M]);
        for (i, o) in self.column(k) {
            let (si, mi) = (self.p.start[i], self.p.size[i]);
            for (&xr, row) in x[si..si + mi]
                .iter()
                .zip(self.v[o..o + mi * M].chunks_exact(M))
            {
                for (zq, l) in z.iter_mut().zip(row) {
                    *zq -= l * xr;
                }
            }
        }
        for c in (0..kept).rev() {
            let mut t = z[c];
            for q in c + 1..kept {
                t -= diag[q * M + c] * z[q];
            }
            z[c] = t * inv[c];
        }
        x[s0..s0 + M].fill(0.0);
        for c in 0..kept {
            x[s0 + perm[c] as usize] = z[c];
        }
    }
}

/// Schur updates of the blocks after block k (of size M): A_ij −= L_ik L_jkᵀ for the entries
/// i ≥ j of column k of L (whose columns of dropped pivots are zero), with the rows of L_ik
/// unrolled.
fn schur_update<const M: usize>(p: &BlockPattern, v: &mut [f64], k: usize) {
    let entries = p.col_ptr[k]..p.col_ptr[k + 1];
    let mut t = p.update_ptr[k];
    for a in entries.clone() {
        let (i, oi) = (p.col_rows[a], p.entry_offset[a]);
        for b in entries.start..=a {
            let (j, oj) = (p.col_rows[b], p.entry_offset[b]);
            let target = p.update_target[t];
            t += 1;
            let mj = p.size[j];
            for r in 0..p.size[i] {
                let mut li = [0.0; M];
                li.copy_from_slice(&v[oi + r * M..oi + (r + 1) * M]);
                let cols = if i == j { r + 1 } else { mj };
                for s in 0..cols {
                    let lj = &v[oj + s * M..oj + (s + 1) * M];
                    let x: f64 = li.iter().zip(lj).fold(0.0, |x, (l, m)| x + l * m);
                    v[target + r * mj + s] -= x;
                }
            }
        }
    }
}

/// Swaps rows/columns c and b (c < b) of the symmetric m × m block at `d0` (lower triangle).
fn swap_symmetric(v: &mut [f64], d0: usize, m: usize, c: usize, b: usize) {
    let at = |r: usize, s: usize| d0 + r * m + s;
    v.swap(at(c, c), at(b, b));
    for s in 0..c {
        v.swap(at(c, s), at(b, s));
    }
    for r in c + 1..b {
        v.swap(at(r, c), at(b, r));
    }
    for r in b + 1..m {
        v.swap(at(r, c), at(r, b));
    }
}

#[cfg(test)]
mod tests;
