//! Linearisation of the constrained system about a static equilibrium.
//!
//! The tangent space of the constraint manifold is the null space N of Φ_q; with independent
//! coordinates z (δq = N z) the linear equations are (Nᵀ M N) z'' + (Nᵀ C N) z' + (Nᵀ K N) z = 0,
//! where K = −∂(h − Φ_qᵀ λ)/∂q at the static λ includes the geometric stiffness of the constraint
//! forces (the curvature terms of the manifold multiply the vanishing equilibrium residual).
use crate::mbs::system::{MbsError, System};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// One undamped mode: signed ω² (negative means statically unstable), frequency and shape.
#[derive(Debug, Clone)]
pub struct Mode {
    pub omega_squared: f64,
    /// sign(ω²) √|ω²| / 2π.
    pub frequency_hz: f64,
    /// Shape in absolute tangent coordinates (per body: translation, rotation vector), unit max-norm.
    pub shape: DVector<f64>,
}

/// Reduced linear model in independent coordinates.
#[derive(Debug, Clone)]
pub struct LinearModel {
    /// Null-space basis of Φ_q (6n × f).
    pub basis: DMatrix<f64>,
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
}

/// Linearises `system` about its current state, which must be a static equilibrium with current λ
/// (e.g. right after [`System::static_equilibrium`]).
pub fn linearize(system: &mut System) -> LinearModel {
    let lambda = DVector::from_column_slice(system.lambda());
    let jac = system.constraint_jacobian();
    let jtj = jac.transpose() * &jac;
    let eig = SymmetricEigen::new(jtj);
    let max = eig.eigenvalues.amax().max(1.0);
    let null: Vec<usize> = (0..eig.eigenvalues.len())
        .filter(|&i| eig.eigenvalues[i].abs() < 1e-10 * max)
        .collect();
    let basis = DMatrix::from_fn(jac.ncols(), null.len(), |r, c| {
        eig.eigenvectors[(r, null[c])]
    });
    let m = system.mass_matrix();
    let (k, c) = system.tangent_matrices(&lambda);
    let reduce = |a: &DMatrix<f64>| {
        let r = basis.transpose() * a * &basis;
        0.5 * (&r + r.transpose())
    };
    LinearModel {
        mass: reduce(&m),
        damping: reduce(&c),
        stiffness: reduce(&k),
        basis,
    }
}

impl LinearModel {
    /// Undamped modes sorted by ω².
    pub fn modes(&self) -> Result<Vec<Mode>, MbsError> {
        let chol = self
            .mass
            .clone()
            .cholesky()
            .ok_or_else(|| MbsError::InvalidModel {
                reason: "reduced mass matrix is not positive definite".to_string(),
            })?;
        let l_inv = chol
            .l()
            .try_inverse()
            .ok_or_else(|| MbsError::InvalidModel {
                reason: "reduced mass matrix is singular".to_string(),
            })?;
        let a = &l_inv * &self.stiffness * l_inv.transpose();
        let eig = SymmetricEigen::new(0.5 * (&a + a.transpose()));
        let mut modes: Vec<Mode> = (0..eig.eigenvalues.len())
            .map(|i| {
                let w2 = eig.eigenvalues[i];
                let z = l_inv.transpose() * eig.eigenvectors.column(i);
                let shape = &self.basis * z;
                let shape = &shape / shape.amax();
                Mode {
                    omega_squared: w2,
                    frequency_hz: w2.signum() * w2.abs().sqrt() / (2.0 * std::f64::consts::PI),
                    shape,
                }
            })
            .collect();
        modes.sort_by(|a, b| a.omega_squared.total_cmp(&b.omega_squared));
        Ok(modes)
    }
}

#[cfg(test)]
mod tests;
