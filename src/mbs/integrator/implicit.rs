//! The implicit stages of a few stiff states: Newton on z − r − hγ g(z) = 0 with the analytic
//! Jacobian, solved in fixed-size storage (no allocation), and a standalone ESDIRK step for a
//! stiff ODE that is not part of a multibody system (the damper FMU uses it with the same
//! tableau as the engine).
use super::tableau::Tableau;

/// Most stiff states one element may own.
pub const MAX_STIFF_STATES: usize = 4;

/// The right-hand side g(z) of a few stiff states, with its Jacobian, at a fixed point of the
/// rest of the system.
pub trait StiffRhs {
    fn dim(&self) -> usize;
    fn rates(&self, z: &[f64], out: &mut [f64]);
    /// ∂g/∂z, row-major dim × dim.
    fn jacobian(&self, z: &[f64], out: &mut [f64]);
    /// A change of state `k` below this is converged.
    fn tolerance(&self, k: usize) -> f64;
}

/// The stage equation did not converge: the largest scaled update of the last iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotConverged {
    pub residual: f64,
}

/// Solves A x = b in place for a small dense A (row-major n × n) by Gaussian elimination with
/// partial pivoting; `false` if A is singular.
fn solve_small(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .unwrap_or(k);
        if a[p * n + k] == 0.0 || !a[p * n + k].is_finite() {
            return false;
        }
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
            b.swap(k, p);
        }
        let pivot = a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] / pivot;
            if f != 0.0 {
                for c in k..n {
                    a[i * n + c] -= f * a[k * n + c];
                }
                b[i] -= f * b[k];
            }
        }
    }
    for k in (0..n).rev() {
        let mut s = b[k];
        for c in k + 1..n {
            s -= a[k * n + c] * b[c];
        }
        b[k] = s / a[k * n + k];
    }
    true
}

/// Solves z = rhs + hγ g(z) for z (which holds the initial guess) by Newton's method with the
/// analytic Jacobian; a step that does not reduce the residual is halved (up to ten times).
/// Returns the number of iterations.
pub fn solve_stage(
    g: &impl StiffRhs,
    rhs: &[f64],
    h_gamma: f64,
    z: &mut [f64],
    max_iterations: usize,
) -> Result<usize, NotConverged> {
    let n = g.dim();
    let mut rates = [0.0; MAX_STIFF_STATES];
    let mut jac = [0.0; MAX_STIFF_STATES * MAX_STIFF_STATES];
    let mut delta = [0.0; MAX_STIFF_STATES];
    let mut trial = [0.0; MAX_STIFF_STATES];
    let residual = |z: &[f64], rates: &mut [f64], out: &mut [f64]| {
        g.rates(z, rates);
        for k in 0..n {
            out[k] = z[k] - rhs[k] - h_gamma * rates[k];
        }
    };
    // Scaled norm: each component relative to its convergence tolerance.
    let scaled = |v: &[f64]| {
        (0..n)
            .map(|k| (v[k] / g.tolerance(k)).abs())
            .fold(0.0, f64::max)
    };
    let mut r = [0.0; MAX_STIFF_STATES];
    residual(z, &mut rates[..n], &mut r[..n]);
    let mut last = f64::INFINITY;
    for iteration in 1..=max_iterations {
        g.jacobian(z, &mut jac[..n * n]);
        for i in 0..n {
            for j in 0..n {
                jac[i * n + j] = -h_gamma * jac[i * n + j] + if i == j { 1.0 } else { 0.0 };
            }
            delta[i] = -r[i];
        }
        if !solve_small(&mut jac[..n * n], &mut delta[..n], n) {
            return Err(NotConverged { residual: last });
        }
        let r_norm = scaled(&r[..n]);
        let mut factor = 1.0;
        let mut r_trial = [0.0; MAX_STIFF_STATES];
        for _ in 0..10 {
            for k in 0..n {
                trial[k] = z[k] + factor * delta[k];
            }
            residual(&trial[..n], &mut rates[..n], &mut r_trial[..n]);
            let t_norm = scaled(&r_trial[..n]);
            if t_norm.is_finite() && (t_norm < r_norm || r_norm <= 1.0) {
                break;
            }
            factor *= 0.5;
        }
        z[..n].copy_from_slice(&trial[..n]);
        r = r_trial;
        for d in &mut delta[..n] {
            *d *= factor;
        }
        last = scaled(&delta[..n]);
        if !last.is_finite() {
            return Err(NotConverged { residual: last });
        }
        if last <= 1.0 {
            return Ok(iteration);
        }
    }
    Err(NotConverged { residual: last })
}

/// A stiff ODE y' = f(t, y) of a few states, with its Jacobian.
pub trait StiffOde {
    fn dim(&self) -> usize;
    fn rates(&self, t: f64, y: &[f64], out: &mut [f64]);
    fn jacobian(&self, t: f64, y: &[f64], out: &mut [f64]);
    fn tolerance(&self, k: usize) -> f64;
}

struct AtTime<'a, O: StiffOde> {
    ode: &'a O,
    t: f64,
}

impl<O: StiffOde> StiffRhs for AtTime<'_, O> {
    fn dim(&self) -> usize {
        self.ode.dim()
    }
    fn rates(&self, z: &[f64], out: &mut [f64]) {
        self.ode.rates(self.t, z, out)
    }
    fn jacobian(&self, z: &[f64], out: &mut [f64]) {
        self.ode.jacobian(self.t, z, out)
    }
    fn tolerance(&self, k: usize) -> f64 {
        self.ode.tolerance(k)
    }
}

/// One step of the implicit part of `tableau` (an ESDIRK method) for y' = f(t, y) from t to
/// t + h, in place; allocation-free. Returns the Newton iterations used.
pub fn esdirk_step(
    ode: &impl StiffOde,
    tableau: &Tableau,
    t: f64,
    h: f64,
    y: &mut [f64],
    max_iterations: usize,
) -> Result<usize, NotConverged> {
    let implicit = tableau
        .implicit
        .as_ref()
        .ok_or(NotConverged { residual: f64::NAN })?;
    let n = ode.dim();
    let mut k = [[0.0; MAX_STIFF_STATES]; super::tableau::MAX_STAGES];
    let mut y0 = [0.0; MAX_STIFF_STATES];
    y0[..n].copy_from_slice(&y[..n]);
    let mut z = y0;
    let mut iterations = 0;
    for i in 0..tableau.stages {
        let ti = t + tableau.c[i] * h;
        let gamma = implicit.a[i][i];
        let mut rhs = y0;
        for (j, kj) in k.iter().enumerate().take(i) {
            for m in 0..n {
                rhs[m] += h * implicit.a[i][j] * kj[m];
            }
        }
        if gamma == 0.0 {
            z = rhs;
            ode.rates(ti, &z[..n], &mut k[i][..n]);
        } else {
            let at = AtTime { ode, t: ti };
            iterations += solve_stage(&at, &rhs[..n], h * gamma, &mut z[..n], max_iterations)?;
            for m in 0..n {
                k[i][m] = (z[m] - rhs[m]) / (h * gamma);
            }
        }
    }
    for m in 0..n {
        y[m] = y0[m]
            + h * (0..tableau.stages)
                .map(|i| implicit.b[i] * k[i][m])
                .sum::<f64>();
    }
    Ok(iterations)
}

#[cfg(test)]
mod tests {
    use super::super::tableau::ARK3;
    use super::*;

    /// y1' = −1000 (y1 − cos t), y2' = −y2: one very stiff and one mild component.
    struct Test;
    impl StiffOde for Test {
        fn dim(&self) -> usize {
            2
        }
        fn rates(&self, t: f64, y: &[f64], out: &mut [f64]) {
            out[0] = -1000.0 * (y[0] - t.cos());
            out[1] = -y[1];
        }
        fn jacobian(&self, _t: f64, _y: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[-1000.0, 0.0, 0.0, -1.0]);
        }
        fn tolerance(&self, _k: usize) -> f64 {
            1e-12
        }
    }

    /// Exact solution of [`Test`] from y(0) = (0, 1).
    fn exact(t: f64) -> [f64; 2] {
        // y1 = A cos t + B sin t + C e^{-1000 t} with A = 1000²/(1000²+1), B = 1000/(1000²+1).
        let k = 1000.0_f64;
        let a = k * k / (k * k + 1.0);
        let b = k / (k * k + 1.0);
        [a * t.cos() + b * t.sin() - a * (-k * t).exp(), (-t).exp()]
    }

    fn integrate(h: f64) -> [f64; 2] {
        let mut y = [0.0, 1.0];
        let steps = (1.0 / h).round() as usize;
        for s in 0..steps {
            esdirk_step(&Test, &ARK3, s as f64 * h, h, &mut y, 20).unwrap();
        }
        y
    }

    #[test]
    fn stiff_component_is_stable_and_the_error_falls_at_third_order() {
        // h λ = −10 and −5 for the stiff component: an explicit method would blow up.
        let e = |h: f64| {
            let y = integrate(h);
            let x = exact(1.0);
            (y[0] - x[0]).abs().max((y[1] - x[1]).abs())
        };
        let (e1, e2) = (e(0.01), e(0.005));
        assert!(e1 < 1e-5, "{e1}");
        let order = (e1 / e2).log2();
        assert!(order > 2.5, "observed order {order} ({e1} -> {e2})");
    }

    #[test]
    fn small_solver_pivots() {
        let mut a = [0.0, 1.0, 2.0, 3.0];
        let mut b = [1.0, 5.0];
        assert!(solve_small(&mut a, &mut b, 2));
        // 0 x + y = 1, 2x + 3y = 5 -> y = 1, x = 1.
        assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 1.0).abs() < 1e-15);
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert!(!solve_small(&mut singular, &mut [1.0, 1.0], 2));
    }
}
