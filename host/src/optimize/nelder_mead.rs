//! Nelder-Mead on the unit cube (coefficients 1, 2, 1/2, 1/2 as in Lagarias et al., SIAM J.
//! Optim. 9 (1998); points clamped into the cube), written as ask/tell so that several
//! refinements advance in lockstep and their points form one parallel batch per round.

use super::study::Study;

enum State {
    /// The vertices after the first are asked for.
    Start,
    Reflect,
    Expand {
        xr: Vec<f64>,
        fr: f64,
    },
    ContractOutside {
        fr: f64,
    },
    ContractInside,
    Shrink,
    Done,
}

pub struct NelderMead {
    simplex: Vec<(Vec<f64>, f64)>,
    state: State,
    /// Points asked and not yet told.
    pending: Vec<Vec<f64>>,
    evaluations: usize,
    max_evaluations: usize,
    tolerance: f64,
}

fn clamp(x: Vec<f64>) -> Vec<f64> {
    x.into_iter().map(|v| v.clamp(0.0, 1.0)).collect()
}

fn combine(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    // a + t (b - a)
    clamp(a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect())
}

impl NelderMead {
    /// From `x0` (already evaluated: `f0`), a simplex of edge `step` along the axes (inwards
    /// where a step would leave the cube).
    pub fn new(x0: Vec<f64>, f0: f64, step: f64, max_evaluations: usize, tolerance: f64) -> Self {
        let mut vertices = Vec::new();
        for k in 0..x0.len() {
            let mut v = x0.clone();
            v[k] = if v[k] + step <= 1.0 {
                v[k] + step
            } else {
                v[k] - step
            };
            vertices.push(v);
        }
        Self {
            simplex: vec![(x0, f0)],
            state: State::Start,
            pending: vertices,
            evaluations: 0,
            max_evaluations,
            tolerance,
        }
    }

    pub fn best(&self) -> (&[f64], f64) {
        let best = self
            .simplex
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a simplex has vertices");
        (&best.0, best.1)
    }

    pub fn done(&self) -> bool {
        matches!(self.state, State::Done)
    }

    /// The points to evaluate next (empty when done).
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        if self.done() {
            return Vec::new();
        }
        if self.evaluations + self.pending.len() > self.max_evaluations {
            self.state = State::Done;
            return Vec::new();
        }
        self.pending.clone()
    }

    fn sort(&mut self) {
        self.simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    }

    fn centroid(&self) -> Vec<f64> {
        let n = self.simplex.len() - 1;
        let mut c = vec![0.0; self.simplex[0].0.len()];
        for (x, _) in &self.simplex[..n] {
            for (ci, xi) in c.iter_mut().zip(x) {
                *ci += xi / n as f64;
            }
        }
        c
    }

    fn converged(&self) -> bool {
        let (best, fb) = (&self.simplex[0].0, self.simplex[0].1);
        let f_spread = self
            .simplex
            .iter()
            .map(|(_, f)| (f - fb).abs())
            .fold(0.0, f64::max);
        let x_spread = self
            .simplex
            .iter()
            .flat_map(|(x, _)| x.iter().zip(best).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        f_spread <= self.tolerance * fb.abs().max(1e-12) && x_spread <= 1e-2 || x_spread <= 1e-7
    }

    /// Sorts, checks convergence and asks for the reflection of the worst vertex.
    fn next_iteration(&mut self) {
        self.sort();
        if self.converged() {
            self.state = State::Done;
            self.pending.clear();
            return;
        }
        let c = self.centroid();
        let worst = &self.simplex.last().expect("vertices").0;
        self.pending = vec![combine(&c, worst, -1.0)];
        self.state = State::Reflect;
    }

    fn replace_worst(&mut self, x: Vec<f64>, f: f64) {
        *self.simplex.last_mut().expect("vertices") = (x, f);
        self.next_iteration();
    }

    fn shrink(&mut self) {
        let best = self.simplex[0].0.clone();
        self.pending = self.simplex[1..]
            .iter()
            .map(|(x, _)| combine(&best, x, 0.5))
            .collect();
        self.state = State::Shrink;
    }

    /// The values of the points of the last [`NelderMead::ask`], in order.
    pub fn tell(&mut self, values: &[f64]) {
        let points = std::mem::take(&mut self.pending);
        self.evaluations += values.len();
        if values.len() < points.len() {
            self.state = State::Done;
            return;
        }
        let n = self.simplex[0].0.len();
        match std::mem::replace(&mut self.state, State::Done) {
            State::Start => {
                self.simplex
                    .extend(points.into_iter().zip(values.iter().copied()));
                self.next_iteration();
            }
            State::Reflect => {
                let (xr, fr) = (points.into_iter().next().expect("one point"), values[0]);
                let (f_best, f_second_worst, f_worst) =
                    (self.simplex[0].1, self.simplex[n - 1].1, self.simplex[n].1);
                let c = self.centroid();
                if fr < f_best {
                    self.pending = vec![combine(&c, &xr, 2.0)];
                    self.state = State::Expand { xr, fr };
                } else if fr < f_second_worst {
                    self.replace_worst(xr, fr);
                } else if fr < f_worst {
                    self.pending = vec![combine(&c, &xr, 0.5)];
                    self.state = State::ContractOutside { fr };
                } else {
                    self.pending = vec![combine(&c, &self.simplex[n].0, 0.5)];
                    self.state = State::ContractInside;
                }
            }
            State::Expand { xr, fr } => {
                let (xe, fe) = (points.into_iter().next().expect("one point"), values[0]);
                if fe < fr {
                    self.replace_worst(xe, fe)
                } else {
                    self.replace_worst(xr, fr)
                }
            }
            State::ContractOutside { fr, .. } => {
                let (xc, fc) = (points.into_iter().next().expect("one point"), values[0]);
                if fc <= fr {
                    self.replace_worst(xc, fc)
                } else {
                    self.shrink()
                }
            }
            State::ContractInside => {
                let (xc, fc) = (points.into_iter().next().expect("one point"), values[0]);
                if fc < self.simplex[n].1 {
                    self.replace_worst(xc, fc)
                } else {
                    self.shrink()
                }
            }
            State::Shrink => {
                for (vertex, (x, f)) in self.simplex[1..]
                    .iter_mut()
                    .zip(points.into_iter().zip(values.iter().copied()))
                {
                    *vertex = (x, f);
                }
                self.next_iteration();
            }
            State::Done => {}
        }
    }
}

/// Runs one refinement per start, in lockstep (each round's points are one batch).
pub fn refine(
    study: &mut Study,
    starts: Vec<(Vec<f64>, f64)>,
    step: f64,
    max_each: usize,
    tolerance: f64,
) -> Vec<NelderMead> {
    let mut runs: Vec<NelderMead> = starts
        .into_iter()
        .map(|(x, f)| NelderMead::new(x, f, step, max_each, tolerance))
        .collect();
    let label = if runs.len() == 1 {
        "nelder-mead".to_string()
    } else {
        format!("nelder-mead x{}", runs.len())
    };
    study.set_phase(label);
    loop {
        let asks: Vec<Vec<Vec<f64>>> = runs.iter_mut().map(NelderMead::ask).collect();
        let batch: Vec<Vec<f64>> = asks.iter().flatten().cloned().collect();
        if batch.is_empty() || study.remaining() == 0 {
            break;
        }
        let scores = study.evaluate(&batch);
        let mut values = scores.iter().map(|s| s.fitness);
        for (run, asked) in runs.iter_mut().zip(&asks) {
            if asked.is_empty() {
                continue;
            }
            let told: Vec<f64> = values.by_ref().take(asked.len()).collect();
            run.tell(&told);
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::NelderMead;

    /// Drives one refinement on a function of the unit cube.
    pub fn minimise(f: impl Fn(&[f64]) -> f64, x0: Vec<f64>, max: usize) -> (Vec<f64>, f64, usize) {
        let f0 = f(&x0);
        let mut nm = NelderMead::new(x0, f0, 0.1, max, 1e-12);
        loop {
            let points = nm.ask();
            if points.is_empty() {
                break;
            }
            let values: Vec<f64> = points.iter().map(|p| f(p)).collect();
            nm.tell(&values);
        }
        let (x, fx) = nm.best();
        (x.to_vec(), fx, nm.evaluations)
    }

    #[test]
    fn finds_the_rosenbrock_minimum() {
        // Rosenbrock on [-2, 2]^2 mapped to the unit cube: minimum 0 at (1, 1), u = (0.75, 0.75).
        let rosenbrock = |u: &[f64]| {
            let (x, y) = (4.0 * u[0] - 2.0, 4.0 * u[1] - 2.0);
            (1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2)
        };
        let (u, f, evaluations) = minimise(rosenbrock, vec![0.2, 0.6], 2000);
        assert!(f < 1e-10, "f = {f}");
        assert!(
            (u[0] - 0.75).abs() < 1e-5 && (u[1] - 0.75).abs() < 1e-5,
            "{u:?}"
        );
        assert!(evaluations < 2000);
    }

    #[test]
    fn stays_in_the_cube_at_a_bound_minimum() {
        // The minimum of (u0 + 1)^2 + (u1 - 0.3)^2 over the cube is on the face u0 = 0.
        let (u, _, _) = minimise(
            |u| (u[0] + 1.0).powi(2) + (u[1] - 0.3).powi(2),
            vec![0.5, 0.5],
            500,
        );
        assert!(u[0].abs() < 1e-6 && (u[1] - 0.3).abs() < 1e-4, "{u:?}");
    }
}
