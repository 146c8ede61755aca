//! The constrained gradient method, for the double A-arm problem of Optimization Process for
//! Ride Quality of a Nonlinear Suspension Model Based on Newton-Euler's Augmented Formulation
//! (fmincon there): SLSQP from the `slsqp` crate with forward-difference gradients, the n + 1
//! runs of each gradient one parallel batch; or the derivative-free COBYLA from the `cobyla`
//! crate. Both work on the unit cube with the objective divided by |g_ref| and the
//! constraints as real constraints c_j(u) <= 0 (relative to their bounds).
//!
//! A failed design inside the method gets its penalised value and violated constraints
//! (+1), so the line search steps back from it; a gradient component whose neighbour fails
//! is 0.

use super::study::{Score, Study};
use std::cell::RefCell;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gradient {
    Slsqp,
    Cobyla,
}

/// Values (and, once asked for, forward-difference gradients) at one point.
#[derive(Clone)]
struct Point {
    u: Vec<f64>,
    f: f64,
    c: Vec<f64>,
    grad: Option<(Vec<f64>, Vec<Vec<f64>>)>,
}

struct Cache<'s, 'a> {
    study: &'s mut Study<'a>,
    points: Vec<Point>,
    scale: f64,
    fd_step: f64,
    m: usize,
}

impl Cache<'_, '_> {
    fn values(&self, score: &Score) -> (f64, Vec<f64>) {
        if score.ok {
            (score.objective / self.scale, score.constraints.clone())
        } else {
            (score.fitness / self.scale, vec![1.0; self.m])
        }
    }

    fn find(&self, u: &[f64]) -> Option<usize> {
        self.points.iter().rposition(|p| p.u == u)
    }

    /// The point's values, evaluating it (and its neighbours, for `gradient`) if needed.
    fn point(&mut self, u: &[f64], gradient: bool) -> Point {
        let index = match self.find(u) {
            Some(k) => k,
            None => {
                if self.study.remaining() == 0 {
                    let last = self.points.last().cloned();
                    return last.unwrap_or(Point {
                        u: u.to_vec(),
                        f: f64::INFINITY,
                        c: vec![1.0; self.m],
                        grad: None,
                    });
                }
                let score = self.study.evaluate(&[u.to_vec()]).remove(0);
                let (f, c) = self.values(&score);
                self.points.push(Point {
                    u: u.to_vec(),
                    f,
                    c,
                    grad: None,
                });
                self.points.len() - 1
            }
        };
        if gradient && self.points[index].grad.is_none() {
            let base = self.points[index].clone();
            let steps: Vec<f64> = u
                .iter()
                .map(|&ui| {
                    if ui + self.fd_step <= 1.0 {
                        self.fd_step
                    } else {
                        -self.fd_step
                    }
                })
                .collect();
            let neighbours: Vec<Vec<f64>> = (0..u.len())
                .map(|k| {
                    let mut v = u.to_vec();
                    v[k] += steps[k];
                    v
                })
                .collect();
            let scores = self.study.evaluate(&neighbours);
            let mut grad_f = vec![0.0; u.len()];
            let mut grad_c = vec![vec![0.0; u.len()]; self.m];
            for (k, score) in scores.iter().enumerate() {
                if !score.ok {
                    continue;
                }
                let (f, c) = self.values(score);
                grad_f[k] = (f - base.f) / steps[k];
                for j in 0..self.m {
                    grad_c[j][k] = (c[j] - base.c[j]) / steps[k];
                }
            }
            self.points[index].grad = Some((grad_f, grad_c));
        }
        self.points[index].clone()
    }
}

/// Minimises from the unit point `u0` with at most the study's remaining evaluations.
/// Returns the crate's status text.
pub fn run(
    study: &mut Study,
    method: Gradient,
    u0: &[f64],
    fd_step: f64,
    tolerance: f64,
) -> String {
    let n = u0.len();
    let m = study.constraint_count();
    let remaining = study.remaining();
    let scale = study.reference().map_or(1.0, |g| g.abs().max(1e-12));
    study.set_phase(match method {
        Gradient::Slsqp => "slsqp",
        Gradient::Cobyla => "cobyla",
    });
    let cache = RefCell::new(Cache {
        study,
        points: Vec::new(),
        scale,
        fd_step,
        m,
    });
    let objective = |u: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
        let p = cache.borrow_mut().point(u, grad.is_some());
        if let (Some(g), Some((gf, _))) = (grad, &p.grad) {
            g.copy_from_slice(gf);
        }
        p.f
    };
    let constraint = |j: usize| {
        let cache = &cache;
        move |u: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
            let p = cache.borrow_mut().point(u, grad.is_some());
            if let (Some(g), Some((_, gc))) = (grad, &p.grad) {
                g.copy_from_slice(&gc[j]);
            }
            p.c[j]
        }
    };
    let constraints: Vec<_> = (0..m).map(constraint).collect();
    let bounds = vec![(0.0, 1.0); n];
    match method {
        Gradient::Slsqp => {
            let cons: Vec<&dyn slsqp::Func<()>> = constraints
                .iter()
                .map(|c| c as &dyn slsqp::Func<()>)
                .collect();
            let tols = slsqp::StopTols {
                ftol_rel: tolerance,
                xtol_abs: vec![1e-6; n],
                ..Default::default()
            };
            // Each iteration with a gradient costs n + 1 evaluations.
            let max = (remaining / (n + 1)).max(2);
            match slsqp::minimize(objective, u0, &bounds, &cons, (), max, Some(tols)) {
                Ok((status, _, _)) => format!("{status:?}"),
                Err((status, _, _)) => format!("{status:?}"),
            }
        }
        Gradient::Cobyla => {
            // The cobyla crate wants c(u) >= 0 (Powell's convention), slsqp c(u) <= 0.
            let plain: Vec<_> = constraints
                .iter()
                .map(|c| move |u: &[f64], d: &mut ()| -c(u, None, d))
                .collect();
            let cons: Vec<&dyn cobyla::Func<()>> =
                plain.iter().map(|c| c as &dyn cobyla::Func<()>).collect();
            let tols = cobyla::StopTols {
                ftol_rel: tolerance,
                xtol_abs: vec![1e-10; n],
                ..Default::default()
            };
            let f = |u: &[f64], d: &mut ()| objective(u, None, d);
            match cobyla::minimize(
                f,
                u0,
                &bounds,
                &cons,
                (),
                remaining,
                cobyla::RhoBeg::All(0.1),
                Some(tols),
            ) {
                Ok((status, _, _)) => format!("{status:?}"),
                Err((status, _, _)) => format!("{status:?}"),
            }
        }
    }
}
