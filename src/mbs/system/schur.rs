//! The constraint solve: S = Φ_q M⁻¹ Φ_qᵀ built from the sparse constraint rows, factorised by
//! the rank-revealing pivoted Cholesky of [`crate::mbs::dense`], and solved directly or refined
//! with exact matrix-free products when the factorisation belongs to a nearby state.
use super::{System, dot6};
use nalgebra::Vector3;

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
        let nc = self.ws.rows.len();
        let Self {
            joint_rows,
            joints,
            ws,
            state,
            ..
        } = self;
        let a = state.memory.schur.matrix_mut();
        for (ja, ra) in joint_rows.iter().enumerate() {
            let (a1, a2) = (
                joints[ja].marker1.body.index(),
                joints[ja].marker2.body.index(),
            );
            for (jb, rb) in joint_rows.iter().enumerate().skip(ja) {
                let (c1, c2) = (
                    joints[jb].marker1.body.index(),
                    joints[jb].marker2.body.index(),
                );
                let shared = |x: Option<usize>, y: Option<usize>| x.is_some() && x == y;
                let pairs = [
                    shared(a1, c1),
                    shared(a1, c2),
                    shared(a2, c1),
                    shared(a2, c2),
                ];
                for r in ra.clone() {
                    for s in rb.clone().filter(|&s| ja != jb || s >= r) {
                        let (row, w1, w2) = (&ws.rows[r], &ws.w1[s], &ws.w2[s]);
                        let mut v = 0.0;
                        if pairs[0] {
                            v += dot6(&row.jac1, w1);
                        }
                        if pairs[1] {
                            v += dot6(&row.jac1, w2);
                        }
                        if pairs[2] {
                            v += dot6(&row.jac2, w1);
                        }
                        if pairs[3] {
                            v += dot6(&row.jac2, w2);
                        }
                        // Lower triangle only (s ≥ r within this ordering is not guaranteed).
                        a[r.max(s) * nc + r.min(s)] = v;
                    }
                }
            }
        }
        let memory = &mut state.memory;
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

    /// Factorises S at the current poses when `always` or when the stored factorisation has
    /// served `refactorization_interval` steps; returns whether the stored one is now current.
    pub(crate) fn ensure_factorization(&mut self, always: bool) -> bool {
        if self.factorization_is_current() {
            return true;
        }
        let memory = &self.state.memory;
        let due = !memory.factorized || memory.age >= self.settings.refactorization_interval;
        if always || due {
            self.factorize_schur();
            return true;
        }
        false
    }

    /// `out` = M⁻¹ Φ_qᵀ x per body, from the current rows and inverse inertias.
    pub(crate) fn inverse_mass_jacobian_transpose(&self, x: &[f64], out: &mut [[Vector3<f64>; 2]]) {
        out.fill([Vector3::zeros(); 2]);
        for (j, range) in self.joint_rows.iter().enumerate() {
            let (b1, b2) = self.row_bodies(j);
            for r in range.clone() {
                let row = &self.ws.rows[r];
                for (b, jac) in [(b1, &row.jac1), (b2, &row.jac2)] {
                    if let Some(b) = b {
                        out[b][0] += x[r] * jac[0];
                        out[b][1] += x[r] * jac[1];
                    }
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
    /// |b − S x| ≤ `target`.
    pub(crate) fn solve_schur(&mut self, b: &[f64], x: &mut [f64], start: SchurStart, target: f64) {
        if start != SchurStart::Guess {
            x.copy_from_slice(b);
            self.state.memory.schur.solve(x);
        }
        if start == SchurStart::Direct {
            return;
        }
        let mut residual = std::mem::take(&mut self.ws.residual);
        let mut per_body = std::mem::take(&mut self.ws.delta);
        let mut converged = false;
        for sweep in 0..=self.settings.max_refinements {
            self.inverse_mass_jacobian_transpose(x, &mut per_body);
            let mut sum = 0.0;
            for (j, range) in self.joint_rows.iter().enumerate() {
                let (b1, b2) = self.row_bodies(j);
                for r in range.clone() {
                    residual[r] = b[r] - self.jacobian_times(r, b1, b2, &per_body);
                    sum += residual[r] * residual[r];
                }
            }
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
    }

    /// Φ_q applied to per-body generalized vectors.
    pub(crate) fn jacobian_times(
        &self,
        r: usize,
        b1: Option<usize>,
        b2: Option<usize>,
        v: &[[Vector3<f64>; 2]],
    ) -> f64 {
        let row = &self.ws.rows[r];
        b1.map_or(0.0, |b| dot6(&row.jac1, &v[b])) + b2.map_or(0.0, |b| dot6(&row.jac2, &v[b]))
    }
}
