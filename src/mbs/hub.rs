//! Star-shaped mechanisms: the Schur complement S = Φ_q M⁻¹ Φ_qᵀ solved by eliminating each
//! branch locally and the hub last (a Woodbury identity), for mechanisms such as a vehicle, whose
//! corners hang on the chassis and touch each other only through it.
//!
//! Take one body as the hub and split the others into the components that remain connected
//! without it (a joint to the ground does not connect). Every joint belongs to the component of
//! its moving non-hub body; with U the rows' Jacobians with respect to the hub (6 columns) and D
//! the part of S through the components' own bodies,
//!
//!   S = D + U M₀⁻¹ Uᵀ,   D = blockdiag(D_c),   M₀ = diag(m I, A J' Aᵀ) of the hub,
//!
//! and (Woodbury) S⁻¹ = D⁻¹ − D⁻¹ U C⁻¹ Uᵀ D⁻¹ with the 6 × 6 capacitance C = M₀ + Uᵀ D⁻¹ U
//! (symmetric positive definite: M₀ is). Factorising S is then a small dense inversion per
//! component (a vehicle corner: 17 rows; symmetric sweeps, [`crate::mbs::columns`]) and one
//! 6 × 6, instead of the dense block that every joint on the hub couples in S; a solve is one
//! combination of columns per component for D_c⁻¹ b_c and W_cᵀ b_c together, one 6 × 6 and one
//! combination per component for W_c C⁻¹ Wᵀ b.
//!
//! D_c must be regular: a component's rows independent in its own coordinates. When some D_c
//! loses rank (a redundant constraint inside a component, a singular position of a branch) the
//! identity does not hold with the pseudo-inverse, and close to that D_c⁻¹ is large and the
//! identity cancels digits. So when a pivot of some D_c falls below `regular_ratio` of its row's
//! diagonal (the engine passes its singular-position threshold), the factorisation falls back to
//! a dense rank-revealing factorisation of the whole S = D + U M₀⁻¹ Uᵀ for as long as that lasts:
//! near singular positions the solve is the one of a mechanism without a hub.
use crate::mbs::columns::Columns;
use crate::mbs::dense::PivotedCholesky;
use crate::mbs::joint::Row;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use std::ops::Range;
use std::sync::Arc;

/// Which body is the hub and how the joints fall into components; fixed by the mechanism.
#[derive(Debug)]
pub struct HubLayout {
    hub: usize,
    /// Per component: its scalar rows of S (original numbering), in joint order.
    rows: Vec<Vec<usize>>,
    /// Per joint: its component and its first row inside the component.
    place: Vec<(usize, usize)>,
    /// Per joint: 0 if it does not touch the hub, else the marker (1 or 2) on the hub.
    hub_side: Vec<u8>,
    dim: usize,
}

impl HubLayout {
    /// The hub that splits the mechanism into at least two components of at most `limit` rows
    /// each, every component with no more rows than coordinates (6 per body), preferring the
    /// smallest Σ n_c³; `None` if no body does. `joints[j]` are the bodies of joint j's markers
    /// (`None`: the ground).
    pub fn find(
        bodies: usize,
        joints: &[(Option<usize>, Option<usize>)],
        joint_rows: &[Range<usize>],
        limit: usize,
    ) -> Option<Self> {
        (0..bodies)
            .filter_map(|hub| Self::with_hub(hub, bodies, joints, joint_rows, limit))
            .min_by_key(|l| (l.rows.iter().map(|r| r.len().pow(3)).sum::<usize>(), l.hub))
    }

    fn with_hub(
        hub: usize,
        bodies: usize,
        joints: &[(Option<usize>, Option<usize>)],
        joint_rows: &[Range<usize>],
        limit: usize,
    ) -> Option<Self> {
        let mut parent: Vec<usize> = (0..bodies).collect();
        fn root(parent: &mut [usize], mut b: usize) -> usize {
            while parent[b] != b {
                parent[b] = parent[parent[b]];
                b = parent[b];
            }
            b
        }
        let off_hub = |b: Option<usize>| b.filter(|&b| b != hub);
        for &(b1, b2) in joints {
            match (off_hub(b1), off_hub(b2)) {
                (Some(a), Some(b)) => {
                    let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                    parent[ra] = rb;
                }
                (None, None) => return None,
                _ => {}
            }
        }
        // Components numbered in the order of their first joint.
        let mut component_of_root = vec![usize::MAX; bodies];
        let mut rows: Vec<Vec<usize>> = Vec::new();
        let mut place = Vec::with_capacity(joints.len());
        let mut hub_side = Vec::with_capacity(joints.len());
        for (&(b1, b2), range) in joints.iter().zip(joint_rows) {
            let body = off_hub(b1).or(off_hub(b2)).expect("checked above");
            let r = root(&mut parent, body);
            if component_of_root[r] == usize::MAX {
                component_of_root[r] = rows.len();
                rows.push(Vec::new());
            }
            let c = component_of_root[r];
            place.push((c, rows[c].len()));
            rows[c].extend(range.clone());
            hub_side.push(if b1 == Some(hub) {
                1
            } else if b2 == Some(hub) {
                2
            } else {
                0
            });
        }
        let mut coordinates = vec![0; rows.len()];
        for b in (0..bodies).filter(|&b| b != hub) {
            let r = root(&mut parent, b);
            if let Some(n) = coordinates.get_mut(component_of_root[r]) {
                *n += 6;
            }
        }
        let fits = rows
            .iter()
            .zip(&coordinates)
            .all(|(r, &n)| r.len() <= limit && r.len() <= n);
        (rows.len() >= 2 && fits).then(|| Self {
            hub,
            rows,
            place,
            hub_side,
            dim: joint_rows.last().map_or(0, |r| r.end),
        })
    }

    pub fn hub(&self) -> usize {
        self.hub
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of components.
    pub fn components(&self) -> usize {
        self.rows.len()
    }

    /// Whether joints `a` and `b` are in the same component.
    pub fn same_component(&self, a: usize, b: usize) -> bool {
        self.place[a].0 == self.place[b].0
    }

    /// Which of a joint's markers (1 or 2) is on the hub, 0 for none.
    pub fn hub_side(&self, joint: usize) -> u8 {
        self.hub_side[joint]
    }

    /// Where entry (r, s) of D between rows of joints a ≤ b of one component is stored:
    /// `offset + local r + n_c · local s` (the lower triangle of the component's row-major block).
    pub fn block_of(&self, a: usize, b: usize) -> (usize, usize, usize) {
        let (c, la) = self.place[a];
        let lb = self.place[b].1;
        let n = self.rows[c].len();
        let offset: usize = self.rows[..c].iter().map(|r| r.len() * r.len()).sum();
        (offset + lb * n + la, 1, n)
    }
}

/// The numbers of a hub factorisation: allocation-free to refactorise, solve and copy into one of
/// the same layout.
#[derive(Debug)]
pub struct HubFactor {
    layout: Arc<HubLayout>,
    /// The blocks D_c, row-major one after the other (lower triangles written by the assembly).
    values: Vec<f64>,
    /// Per component, its n columns [D_c⁻¹ e_i; W_cᵀ e_i] (the inverse is symmetric), each
    /// padded with zeros to `stride(n + 6)`, one component after the other: D_c⁻¹ b_c and
    /// W_cᵀ b_c in one pass.
    inverses: Vec<f64>,
    /// Per component, the 6 columns of W_c = D_c⁻¹ U_c, each padded with zeros to `stride(n)`.
    w: Vec<f64>,
    /// Per scalar row of S: its Jacobian with respect to the hub (U).
    coupling: Vec<Vector6<f64>>,
    kernel: Columns,
    /// The hub's mass matrix M₀ and its inverse (the latter for the fallback).
    hub_mass: Matrix6<f64>,
    hub_inverse_mass: Matrix6<f64>,
    /// The inverse of the capacitance C = M₀ + Uᵀ D⁻¹ U.
    capacitance: Matrix6<f64>,
    /// Dense factorisation of S while some D_c is rank-deficient (`fallback_active`).
    fallback: PivotedCholesky,
    fallback_active: bool,
    /// Scratch: a component's right-hand side in the solve, the sweeps' in the factorisation.
    scratch: Vec<f64>,
    /// Scratch of the solve: a component's combined columns.
    combined: Vec<f64>,
    min_ratio: f64,
    rel_tol: f64,
    regular_ratio: f64,
}

impl Clone for HubFactor {
    fn clone(&self) -> Self {
        let mut copy = Self::new(Arc::clone(&self.layout), self.rel_tol, self.regular_ratio);
        copy.clone_from(self);
        copy
    }
    /// Copies what [`Self::solve`] uses (D_c⁻¹, D⁻¹ U, the capacitance; the dense fallback only
    /// while it is active); the factorisation's scratch is only sized. Into a factor of the same
    /// layout this allocates nothing.
    fn clone_from(&mut self, source: &Self) {
        self.layout = Arc::clone(&source.layout);
        self.inverses.clone_from(&source.inverses);
        self.coupling
            .resize(source.coupling.len(), Vector6::zeros());
        self.w.clone_from(&source.w);
        self.kernel = source.kernel;
        self.hub_mass = source.hub_mass;
        self.hub_inverse_mass = source.hub_inverse_mass;
        self.capacitance = source.capacitance;
        if source.fallback_active {
            self.fallback.clone_from(&source.fallback);
        }
        self.fallback_active = source.fallback_active;
        self.values.resize(source.values.len(), 0.0);
        self.scratch.resize(source.scratch.len(), 0.0);
        self.combined.resize(source.combined.len(), 0.0);
        self.min_ratio = source.min_ratio;
        self.rel_tol = source.rel_tol;
        self.regular_ratio = source.regular_ratio;
    }
}

impl HubFactor {
    /// `rel_tol`: the rank decision of the blocks' sweeps and of the fallback's
    /// [`PivotedCholesky`]; below `regular_ratio` a pivot of some D_c sends the factorisation to
    /// the dense fallback.
    pub fn new(layout: Arc<HubLayout>, rel_tol: f64, regular_ratio: f64) -> Self {
        let n = layout.dim;
        let largest = layout.rows.iter().map(Vec::len).max().unwrap_or(0);
        let stored = layout.rows.iter().map(|r| r.len() * r.len()).sum();
        let stored_inverses = layout.rows.iter().map(|r| r.len() * stride(r.len() + 6));
        let stored_w = layout.rows.iter().map(|r| 6 * stride(r.len()));
        Self {
            values: vec![0.0; stored],
            inverses: vec![0.0; stored_inverses.sum()],
            w: vec![0.0; stored_w.sum()],
            coupling: vec![Vector6::zeros(); n],
            kernel: Columns::detect(),
            hub_mass: Matrix6::identity(),
            hub_inverse_mass: Matrix6::identity(),
            capacitance: Matrix6::identity(),
            fallback: PivotedCholesky::new(n, rel_tol),
            fallback_active: false,
            scratch: vec![0.0; 2 * largest + stride(largest + 6)],
            combined: vec![0.0; stride(largest + 6)],
            min_ratio: 1.0,
            rel_tol,
            regular_ratio,
            layout,
        }
    }

    pub fn layout(&self) -> &HubLayout {
        &self.layout
    }

    /// Storage for the blocks D_c ([`HubLayout::block_of`]); every entry of their lower
    /// triangles is written by the assembly.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    /// Smallest pivot ratio of the last factorisation: of the blocks D_c, or of S in the dense
    /// fallback.
    pub fn min_ratio(&self) -> f64 {
        self.min_ratio
    }

    /// Whether the last factorisation needed the dense fallback.
    pub fn fallback_active(&self) -> bool {
        self.fallback_active
    }

    /// Loads U from the current rows (`joint_rows[j]` are joint j's) and the hub's mass m and
    /// global inertia J, with its inverse J⁻¹.
    pub fn load_hub(
        &mut self,
        rows: &[Row],
        joint_rows: &[Range<usize>],
        mass: f64,
        inertia: &Matrix3<f64>,
        inverse_inertia: &Matrix3<f64>,
    ) {
        for (j, range) in joint_rows.iter().enumerate() {
            for r in range.clone() {
                let jac = match self.layout.hub_side[j] {
                    1 => &rows[r].jac1,
                    2 => &rows[r].jac2,
                    _ => &[Vector3::zeros(); 2],
                };
                self.coupling[r] =
                    Vector6::new(jac[0].x, jac[0].y, jac[0].z, jac[1].x, jac[1].y, jac[1].z);
            }
        }
        let block = |scalar: f64, m: &Matrix3<f64>| {
            let mut out = Matrix6::zeros();
            out.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * scalar));
            out.fixed_view_mut::<3, 3>(3, 3).copy_from(m);
            out
        };
        self.hub_mass = block(mass, inertia);
        self.hub_inverse_mass = block(1.0 / mass, inverse_inertia);
    }

    /// Factorises from the blocks in [`Self::values_mut`] and the hub loaded by
    /// [`Self::load_hub`].
    pub fn factorize(&mut self) {
        let layout = Arc::clone(&self.layout);
        let (mut offset, mut at) = (0, 0);
        self.min_ratio = 1.0;
        let mut regular = true;
        for rows in &layout.rows {
            let (n, st) = (rows.len(), stride(rows.len() + 6));
            let block = &mut self.inverses[at..at + n * st];
            let values = &self.values[offset..offset + n * n];
            for (i, row) in block.chunks_exact_mut(st).enumerate() {
                row.fill(0.0);
                for k in 0..=i {
                    row[k] = values[i * n + k];
                }
                for k in i + 1..n {
                    row[k] = values[k * n + i];
                }
            }
            offset += n * n;
            at += n * st;
            match self
                .kernel
                .invert_spd(block, n, st, self.rel_tol, &mut self.scratch)
            {
                Some(ratio) => {
                    regular &= ratio >= self.regular_ratio;
                    self.min_ratio = self.min_ratio.min(ratio);
                }
                None => regular = false,
            }
        }
        self.fallback_active = !regular;
        if !regular {
            self.factorize_fallback();
            return;
        }
        let mut c = self.hub_mass;
        let (mut at, mut at_w) = (0, 0);
        for rows in &layout.rows {
            let (n, st, sw) = (rows.len(), stride(rows.len() + 6), stride(rows.len()));
            let columns = &mut self.inverses[at..at + n * st];
            let w_columns = &mut self.w[at_w..at_w + 6 * sw];
            at += n * st;
            at_w += 6 * sw;
            for (i, (column, &r)) in columns.chunks_exact_mut(st).zip(rows).enumerate() {
                let mut w = Vector6::zeros();
                for (&d, &s) in column.iter().zip(rows) {
                    w += d * self.coupling[s];
                }
                c += self.coupling[r] * w.transpose();
                column[n..n + 6].copy_from_slice(w.as_slice());
                for (k, &wk) in w.iter().enumerate() {
                    w_columns[k * sw + i] = wk;
                }
            }
        }
        // C is symmetric positive definite (M₀ is, and Uᵀ D⁻¹ U is semi-definite).
        let c = 0.5 * (c + c.transpose());
        self.capacitance = c
            .cholesky()
            .map_or(Matrix6::from_element(f64::NAN), |l| l.inverse());
    }

    /// S = D + U M₀⁻¹ Uᵀ densely into the fallback, factorised there.
    fn factorize_fallback(&mut self) {
        let layout = &self.layout;
        let n = layout.dim;
        let a = self.fallback.matrix_mut();
        for r in 0..n {
            let u = self.hub_inverse_mass * self.coupling[r];
            for s in 0..=r {
                a[r * n + s] = self.coupling[s].dot(&u);
            }
        }
        let mut offset = 0;
        for rows in &layout.rows {
            let m = rows.len();
            for (i, &r) in rows.iter().enumerate() {
                for (k, &s) in rows.iter().enumerate().take(i + 1) {
                    // Local (i, k), k ≤ i, is stored at i·m + k; global rows in joint order.
                    let (hi, lo) = if r >= s { (r, s) } else { (s, r) };
                    a[hi * n + lo] += self.values[offset + i * m + k];
                }
            }
            offset += m * m;
        }
        self.fallback.factorize();
        self.min_ratio = self.fallback.min_ratio();
    }

    /// Solves S x = b in place (`x` holds b).
    pub fn solve(&mut self, x: &mut [f64]) {
        if self.fallback_active {
            self.fallback.solve(x);
            return;
        }
        // x = D⁻¹ b − W C⁻¹ Wᵀ b with W = D⁻¹ U (Uᵀ D⁻¹ b = Wᵀ b: D is symmetric).
        let (b, y) = (&mut self.scratch, &mut self.combined);
        let mut t = Vector6::zeros();
        let mut at = 0;
        for rows in &self.layout.rows {
            let (n, st) = (rows.len(), stride(rows.len() + 6));
            for (bi, &r) in b.iter_mut().zip(rows) {
                *bi = x[r];
            }
            let y = &mut y[..st];
            self.kernel
                .combine(&self.inverses[at..at + n * st], &b[..n], y);
            at += n * st;
            for (&r, &yi) in rows.iter().zip(y.iter()) {
                x[r] = yi;
            }
            t += Vector6::from_column_slice(&y[n..n + 6]);
        }
        let z = self.capacitance * t;
        let mut at = 0;
        for rows in &self.layout.rows {
            let sw = stride(rows.len());
            let y = &mut y[..sw];
            self.kernel
                .combine(&self.w[at..at + 6 * sw], z.as_slice(), y);
            at += 6 * sw;
            for (&r, &yi) in rows.iter().zip(y.iter()) {
                x[r] -= yi;
            }
        }
    }
}

/// Length of a stored column of n entries: n rounded up to a multiple of 4 ([`Columns`]).
fn stride(n: usize) -> usize {
    n.div_ceil(4) * 4
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mbs::test_numbers::numbers;

    /// A star of three bodies: body 0 the hub; joint 0 (3 rows) hub-body 1, joint 1 (2 rows)
    /// body 1-ground, joint 2 (4 rows) body 2-hub. D_c = B_c B_cᵀ with B_c of `inner` columns,
    /// U random; checks the hub solve against a dense solve of S = D + U M₀⁻¹ Uᵀ.
    fn check(inner: [usize; 2], expect_fallback: bool) {
        let joints = [(Some(0), Some(1)), (Some(1), None), (Some(2), Some(0))];
        let joint_rows = [0..3, 3..5, 5..9];
        let layout = HubLayout::find(3, &joints, &joint_rows, 64).expect("body 0 is a hub");
        assert_eq!((layout.hub(), layout.components()), (0, 2));
        let mut f = HubFactor::new(Arc::new(layout), 1e-10, 1e-6);
        let mut next = numbers(7);
        let sizes = [5, 4];
        let mut offset = 0;
        let mut d = [[0.0; 9]; 9];
        for (c, &n) in sizes.iter().enumerate() {
            let first = [0, 5][c];
            let b: Vec<Vec<f64>> = (0..n)
                .map(|_| (0..inner[c]).map(|_| next()).collect())
                .collect();
            for i in 0..n {
                for k in 0..n {
                    let v: f64 = (0..inner[c]).map(|q| b[i][q] * b[k][q]).sum();
                    f.values_mut()[offset + i * n + k] = v;
                    d[first + i][first + k] = v;
                }
            }
            offset += n * n;
        }
        let mut rows = [Row::default(); 9];
        for (j, range) in joint_rows.iter().enumerate() {
            for r in range.clone() {
                let v = [0; 6].map(|_| next());
                let jac = [
                    Vector3::new(v[0], v[1], v[2]),
                    Vector3::new(v[3], v[4], v[5]),
                ];
                match joints[j] {
                    (Some(0), _) => rows[r].jac1 = jac,
                    (_, Some(0)) => rows[r].jac2 = jac,
                    _ => {}
                }
            }
        }
        let inertia = Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, 0.2, 0.1, 0.2, 1.0);
        let inverse = inertia.try_inverse().unwrap();
        f.load_hub(&rows, &joint_rows, 3.0, &inertia, &inverse);
        f.factorize();
        assert_eq!(f.fallback_active(), expect_fallback);
        // The same S densely, M₀⁻¹ = diag(I / m, J⁻¹).
        let mut m_inv = Matrix6::zeros();
        m_inv.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(1.0 / 3.0);
        m_inv.fixed_view_mut::<3, 3>(3, 3).copy_from(&inverse);
        let joint_of_row = [0, 0, 0, 1, 1, 2, 2, 2, 2];
        let u: Vec<Vector6<f64>> = (0..9)
            .map(|r| {
                let jac = match joints[joint_of_row[r]] {
                    (Some(0), _) => rows[r].jac1,
                    (_, Some(0)) => rows[r].jac2,
                    _ => [Vector3::zeros(); 2],
                };
                Vector6::new(jac[0].x, jac[0].y, jac[0].z, jac[1].x, jac[1].y, jac[1].z)
            })
            .collect();
        let mut dense = PivotedCholesky::new(9, 1e-12);
        for (r, (dr, ur)) in d.iter().zip(&u).enumerate() {
            for (s, (drs, us)) in dr.iter().zip(&u).enumerate() {
                dense.matrix_mut()[r * 9 + s] = drs + ur.dot(&(m_inv * us));
            }
        }
        dense.factorize();
        assert_eq!(dense.rank(), 9);
        let b = [0; 9].map(|_| next());
        let (mut x_hub, mut x_dense) = (b, b);
        f.solve(&mut x_hub);
        dense.solve(&mut x_dense);
        for (h, d) in x_hub.iter().zip(&x_dense) {
            assert!((h - d).abs() < 1e-9 * (1.0 + d.abs()), "{h} vs {d}");
        }
    }

    #[test]
    fn hub_solve_equals_the_dense_solve_of_s() {
        check([7, 6], false);
    }

    #[test]
    fn rank_deficient_branch_falls_back_to_the_dense_factorisation() {
        // D of the first branch has rank 3 of 5; U's rows complete it.
        check([3, 6], true);
    }

    #[test]
    fn a_hub_needs_two_branches_within_the_limit() {
        // A chain ground-0-1-2: body 1 splits it into {0} (6 rows) and {2} (3 rows); body 0 has
        // a joint to the ground, body 2 leaves one branch.
        let joints = [(None, Some(0)), (Some(0), Some(1)), (Some(1), Some(2))];
        let joint_rows = [0..3, 3..6, 6..9];
        let layout = HubLayout::find(3, &joints, &joint_rows, 64).expect("body 1 is a hub");
        assert_eq!((layout.hub(), layout.components()), (1, 2));
        assert!(HubLayout::find(3, &joints, &joint_rows, 5).is_none());
    }
}

#[cfg(test)]
mod layout_tests;
