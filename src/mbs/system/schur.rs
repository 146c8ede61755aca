//! The constraint solve: S = Φ_q M⁻¹ Φ_qᵀ built from the sparse constraint rows, factorised by
//! the rank-revealing pivoted Cholesky of [`crate::mbs::dense`] (small mechanisms), per branch
//! of a star-shaped mechanism with its hub last ([`crate::mbs::hub`]) or block-sparse
//! ([`crate::mbs::sparse`]), and solved directly or refined with exact matrix-free products when
//! the factorisation belongs to a nearby state.
use super::{Settings, System, dot6};
use crate::mbs::columns::Columns;
use crate::mbs::dense::PivotedCholesky;
use crate::mbs::hub::{HubFactor, HubLayout};
use crate::mbs::sparse::{BlockCholesky, BlockPattern};
use nalgebra::Vector3;
use std::sync::Arc;

/// Mechanisms with at most this many constraint equations factorise S densely (one explicit
/// inverse, solves as matrix-vector products: fastest while S is small); larger ones block-sparse.
pub(crate) const DENSE_LIMIT: usize = 64;

/// One block of S that can be non-zero: joints (a, b), a ≤ b, sharing a moving body; which of
/// their bodies they share (1-1, 1-2, 2-1, 2-2); where entry (r, s) of the block is stored in
/// the factor's matrix: `offset + (r − first row of a) stride_a + (s − first row of b) stride_b`.
#[derive(Debug, Clone)]
pub(crate) struct SchurBlock {
    pub joints: (usize, usize),
    pub shared: [bool; 4],
    pub offset: usize,
    pub stride_a: usize,
    pub stride_b: usize,
}

/// The factorisation of S: dense for small mechanisms, per branch with the hub last for large
/// star-shaped ones, block-sparse for other large ones.
#[derive(Debug)]
pub(crate) enum SchurFactor {
    Dense(PivotedCholesky),
    /// Boxed: its 6 × 6 matrices would make every factor the hub factor's size.
    Hub(Box<HubFactor>),
    Sparse(BlockCholesky),
}

impl Clone for SchurFactor {
    fn clone(&self) -> Self {
        match self {
            Self::Dense(f) => Self::Dense(f.clone()),
            Self::Hub(f) => Self::Hub(f.clone()),
            Self::Sparse(f) => Self::Sparse(f.clone()),
        }
    }
    /// Into a factor of the same kind and size this allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        match (self, source) {
            (Self::Dense(a), Self::Dense(b)) => a.clone_from(b),
            (Self::Hub(a), Self::Hub(b)) => a.clone_from(b),
            (Self::Sparse(a), Self::Sparse(b)) => a.clone_from(b),
            (this, source) => *this = source.clone(),
        }
    }
}

impl SchurFactor {
    /// The factor of S for a mechanism of `bodies` bodies whose joints connect the bodies
    /// `joint_bodies` (`None`: the ground) and have the rows `joint_rows`, with `adjacent` the
    /// pairs of joints that share a moving body, and the storage place of each block.
    pub(crate) fn new(
        bodies: usize,
        joint_bodies: &[(Option<usize>, Option<usize>)],
        joint_rows: &[std::ops::Range<usize>],
        adjacent: &[(usize, usize, [bool; 4])],
        rank_tolerance: f64,
    ) -> (Self, Vec<SchurBlock>) {
        let nc = joint_rows.last().map_or(0, |r| r.end);
        if nc <= DENSE_LIMIT {
            // Every pair of joints, the ones without a shared body too: writing their zeros
            // costs less than clearing the whole matrix before each assembly.
            let nj = joint_rows.len();
            let all = (0..nj)
                .flat_map(|a| (a..nj).map(move |b| (a, b)))
                .map(|(a, b)| {
                    let shared = adjacent
                        .iter()
                        .find(|p| (p.0, p.1) == (a, b))
                        .map_or([false; 4], |p| p.2);
                    (a, b, shared)
                });
            let blocks = all
                .map(|(a, b, shared)| SchurBlock {
                    joints: (a, b),
                    shared,
                    offset: joint_rows[b].start * nc + joint_rows[a].start,
                    stride_a: 1,
                    stride_b: nc,
                })
                .collect();
            return (
                Self::Dense(PivotedCholesky::new(nc, rank_tolerance)),
                blocks,
            );
        }
        if let Some(layout) = HubLayout::find(bodies, joint_bodies, joint_rows, DENSE_LIMIT) {
            return Self::hub(layout, joint_bodies, adjacent, rank_tolerance);
        }
        let sizes: Vec<(usize, usize)> = joint_rows.iter().map(|r| (r.start, r.len())).collect();
        let pairs: Vec<(usize, usize)> = adjacent.iter().map(|&(a, b, _)| (a, b)).collect();
        let pattern = BlockPattern::new(&sizes, &pairs);
        let blocks = adjacent
            .iter()
            .map(|&(a, b, shared)| {
                let place = pattern.block_of(a, b);
                SchurBlock {
                    joints: (a, b),
                    shared,
                    offset: place.offset,
                    stride_a: place.stride_a,
                    stride_b: place.stride_b,
                }
            })
            .collect();
        (
            Self::Sparse(BlockCholesky::new(Arc::new(pattern), rank_tolerance)),
            blocks,
        )
    }

    /// The hub factor and its blocks: every pair of joints of one component (as the dense
    /// kernel, so that the assembly overwrites each block whole), through the bodies other than
    /// the hub (D); the hub's part U M₀⁻¹ Uᵀ the factor takes from the rows themselves.
    fn hub(
        layout: HubLayout,
        joint_bodies: &[(Option<usize>, Option<usize>)],
        adjacent: &[(usize, usize, [bool; 4])],
        rank_tolerance: f64,
    ) -> (Self, Vec<SchurBlock>) {
        let nj = joint_bodies.len();
        let hub = Some(layout.hub());
        let blocks = (0..nj)
            .flat_map(|a| (a..nj).map(move |b| (a, b)))
            .filter(|&(a, b)| layout.same_component(a, b))
            .map(|(a, b)| {
                let mut shared = adjacent
                    .iter()
                    .find(|p| (p.0, p.1) == (a, b))
                    .map_or([false; 4], |p| p.2);
                // Flags 0, 1 share joint a's body 1; flags 2, 3 its body 2.
                let (a1, a2) = joint_bodies[a];
                if a1 == hub {
                    shared[0] = false;
                    shared[1] = false;
                }
                if a2 == hub {
                    shared[2] = false;
                    shared[3] = false;
                }
                let (offset, stride_a, stride_b) = layout.block_of(a, b);
                SchurBlock {
                    joints: (a, b),
                    shared,
                    offset,
                    stride_a,
                    stride_b,
                }
            })
            .collect();
        (
            Self::Hub(Box::new(HubFactor::new(
                Arc::new(layout),
                rank_tolerance,
                Settings::default().singular_pivot_ratio,
            ))),
            blocks,
        )
    }

    pub fn dim(&self) -> usize {
        match self {
            Self::Dense(f) => f.dim(),
            Self::Hub(f) => f.layout().dim(),
            Self::Sparse(f) => f.pattern().dim(),
        }
    }

    /// See [`PivotedCholesky::min_ratio`].
    pub fn min_ratio(&self) -> f64 {
        match self {
            Self::Dense(f) => f.min_ratio(),
            Self::Hub(f) => f.min_ratio(),
            Self::Sparse(f) => f.min_ratio(),
        }
    }

    /// The matrix storage to assemble S in: the dense one is overwritten whole (its blocks
    /// list every pair of joints), the sparse one zeroed (its fill is accumulated).
    fn clear(&mut self) -> &mut [f64] {
        match self {
            Self::Dense(f) => f.matrix_mut(),
            Self::Hub(f) => f.values_mut(),
            Self::Sparse(f) => {
                f.clear();
                f.values_mut()
            }
        }
    }

    fn factorize(&mut self) {
        match self {
            Self::Dense(f) => f.factorize(),
            Self::Hub(f) => f.factorize(),
            Self::Sparse(f) => f.factorize(),
        }
    }

    /// Solves S x = b in place (`x` holds b).
    pub(crate) fn solve(&mut self, x: &mut [f64]) {
        match self {
            Self::Dense(f) => f.solve(x),
            Self::Hub(f) => f.solve(x),
            Self::Sparse(f) => f.solve(x),
        }
    }
}

/// How a Schur solve starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SchurStart {
    /// Direct solve only: exact when the factorisation belongs to the current poses; otherwise
    /// the caller measures what the solution achieves (the velocity projection does).
    Direct,
    /// Direct solve with a factorisation from a nearby state, then refinement.
    Cold,
    /// `x` holds an initial guess (λ of an earlier RK stage), then refinement.
    Guess,
}

impl System {
    /// Builds and factorises S = Φ_q M⁻¹ Φ_qᵀ from the current rows and inverse inertias.
    pub(crate) fn factorize_schur(&mut self) {
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = self.ws.rows[r];
                self.ws.w1[r] =
                    b1.map_or([Vector3::zeros(); 2], |b| self.apply_inv_mass(b, &row.jac1));
                self.ws.w2[r] =
                    b2.map_or([Vector3::zeros(); 2], |b| self.apply_inv_mass(b, &row.jac2));
            }
        }
        let Self {
            bodies,
            joint_rows,
            schur_blocks,
            ws,
            state,
            ..
        } = self;
        let factor = &mut state.memory.schur;
        let a = factor.clear();
        for block in schur_blocks.iter() {
            let (ra, rb) = (
                joint_rows[block.joints.0].clone(),
                joint_rows[block.joints.1].clone(),
            );
            let same = block.joints.0 == block.joints.1;
            for r in ra.clone() {
                for s in rb.clone().filter(|&s| !same || s >= r) {
                    let (row, w1, w2) = (&ws.rows[r], &ws.w1[s], &ws.w2[s]);
                    let mut v = 0.0;
                    if block.shared[0] {
                        v += dot6(&row.jac1, w1);
                    }
                    if block.shared[1] {
                        v += dot6(&row.jac1, w2);
                    }
                    if block.shared[2] {
                        v += dot6(&row.jac2, w1);
                    }
                    if block.shared[3] {
                        v += dot6(&row.jac2, w2);
                    }
                    let at = block.offset
                        + (r - ra.start) * block.stride_a
                        + (s - rb.start) * block.stride_b;
                    a[at] = v;
                }
            }
        }
        let memory = &mut state.memory;
        if let SchurFactor::Hub(f) = &mut memory.schur {
            let hub = f.layout().hub();
            let a = state.bodies.body(hub).rotation();
            let inertia = a * bodies[hub].inertia * a.transpose();
            let (mass, inverse) = (bodies[hub].mass, ws.inv_inertia[hub]);
            f.load_hub(&ws.rows, joint_rows, mass, &inertia, &inverse);
        }
        memory.schur.factorize();
        ws.stats.factorizations += 1;
        memory.factorized = true;
        memory.age = 0;
        memory.poses.clear();
        memory.poses.extend(
            state
                .bodies
                .as_slice()
                .iter()
                .map(|s| (s.position(), s.orientation())),
        );
    }

    /// Whether the stored factorisation belongs to exactly the current poses (bitwise, so a
    /// direct solve with it is the same as refactorising).
    pub(crate) fn factorization_is_current(&self) -> bool {
        let same_bits =
            |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        let memory = &self.state.memory;
        memory.factorized
            && memory
                .poses
                .iter()
                .zip(self.state.bodies.as_slice())
                .all(|(&(r, q), s)| {
                    same_bits(r.as_slice(), s.position().as_slice())
                        && same_bits(q.coords.as_slice(), s.orientation().coords.as_slice())
                })
    }

    /// Whether the last factorisation found the mechanism near a singular position
    /// ([`crate::mbs::system::Settings::singular_pivot_ratio`]).
    pub(crate) fn near_singular(&self) -> bool {
        let memory = &self.state.memory;
        memory.factorized && memory.schur.min_ratio() < self.settings.singular_pivot_ratio
    }

    /// Factorises S at the current poses when `always`, when the stored factorisation has
    /// served `refactorization_interval` steps or when it is near a singular position; returns
    /// whether the stored one is now current.
    pub(crate) fn ensure_factorization(&mut self, always: bool) -> bool {
        if self.factorization_is_current() {
            return true;
        }
        let memory = &self.state.memory;
        let due = !memory.factorized
            || memory.age >= self.settings.refactorization_interval
            || self.near_singular();
        if always || due {
            self.factorize_schur();
            return true;
        }
        false
    }

    /// `out` = M⁻¹ Φ_qᵀ x per body, from the current rows and inverse inertias. Each joint's
    /// rows are summed first (its two bodies' sums stay in registers), then added to its bodies.
    #[inline(always)]
    pub(crate) fn inverse_mass_jacobian_transpose(&self, x: &[f64], out: &mut [[Vector3<f64>; 2]]) {
        out.fill([Vector3::zeros(); 2]);
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            let mut sums = [[Vector3::zeros(); 2]; 2];
            for (row, &xr) in self.ws.rows[range.clone()].iter().zip(&x[range.clone()]) {
                for (sum, jac) in sums.iter_mut().zip([&row.jac1, &row.jac2]) {
                    sum[0] += xr * jac[0];
                    sum[1] += xr * jac[1];
                }
            }
            for (b, sum) in [b1, b2].into_iter().zip(&sums) {
                if let Some(b) = b {
                    out[b][0] += sum[0];
                    out[b][1] += sum[1];
                }
            }
        }
        for (b, o) in out.iter_mut().enumerate() {
            *o = self.apply_inv_mass(b, o);
        }
    }

    /// Solves S x = b for the S of the current rows. The stored factorisation may belong to a
    /// nearby state (up to `refactorization_interval` steps back): iterative refinement with
    /// exact, matrix-free products S x = Φ_q M⁻¹ Φ_qᵀ x then gains two to four digits per sweep,
    /// so one factorisation serves several RK4 steps, their projections and outputs. If
    /// refinement stalls (a fast-moving mechanism) S is refactorised here. Stops at
    /// |b − S x| ≤ `target`. Returns whether `ws.delta` holds M⁻¹ Φ_qᵀ x of the returned x (the
    /// refinement's last product, which the caller then need not form again).
    pub(crate) fn solve_schur(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        start: SchurStart,
        target: f64,
    ) -> bool {
        if start != SchurStart::Guess {
            x.copy_from_slice(b);
            self.state.memory.schur.solve(x);
        }
        if start == SchurStart::Direct {
            return false;
        }
        let mut residual = std::mem::take(&mut self.ws.residual);
        let mut per_body = std::mem::take(&mut self.ws.delta);
        let mut converged = false;
        let kernel = Columns::detect();
        for sweep in 0..=self.settings.max_refinements {
            // The product and the residual on the CPU's widest vectors.
            let sum = kernel.dispatch(
                #[inline(always)]
                |_| {
                    self.inverse_mass_jacobian_transpose(x, &mut per_body);
                    let mut sum = 0.0;
                    self.jacobian_times(&per_body, |r, v| {
                        residual[r] = b[r] - v;
                        sum += residual[r] * residual[r];
                    });
                    sum
                },
            );
            if sum.sqrt() <= target {
                converged = true;
                break;
            }
            if sweep < self.settings.max_refinements {
                self.state.memory.schur.solve(&mut residual);
                x.iter_mut().zip(&residual).for_each(|(xi, ri)| *xi += ri);
                self.ws.stats.refinements += 1;
            }
        }
        if !converged {
            self.ws.stats.refactorizations += 1;
            self.factorize_schur();
            x.copy_from_slice(b);
            self.state.memory.schur.solve(x);
        }
        self.ws.residual = residual;
        self.ws.delta = per_body;
        converged
    }

    /// Φ_q applied to per-body generalized vectors: `each(r, (Φ_q v)_r)` for every row r, joint
    /// by joint (each joint's two body vectors loaded once; the ground's is zero).
    #[inline(always)]
    pub(crate) fn jacobian_times(&self, v: &[[Vector3<f64>; 2]], mut each: impl FnMut(usize, f64)) {
        let zero = [Vector3::zeros(); 2];
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            let (v1, v2) = (b1.map_or(&zero, |b| &v[b]), b2.map_or(&zero, |b| &v[b]));
            for (r, row) in range.clone().zip(&self.ws.rows[range.clone()]) {
                each(r, dot6(&row.jac1, v1) + dot6(&row.jac2, v2));
            }
        }
    }
}
