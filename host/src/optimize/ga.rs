//! The genetic algorithm (a classical real-coded GA, as the MATLAB toolbox that Optimization
//! of mechatronic systems: application to a modern car equipped with a semi-active
//! suspension used): a Latin-hypercube first generation that includes the standard design,
//! elitism, binary tournaments, blend crossover (BLX-0.5) and Gaussian mutation whose spread
//! shrinks linearly to zero over the generations. Each generation is one batch, evaluated in
//! parallel; every random number comes from the study's seeded generator on the calling
//! thread, so the designs do not depend on the number of threads.

use super::rng::Rng;
use super::study::{Score, Study};

#[derive(Clone, Debug)]
pub struct GaSettings {
    pub population: usize,
    /// Including the first one.
    pub generations: usize,
    pub elite: usize,
    /// Probability that a child is a crossover of two parents (else a copy of one).
    pub crossover: f64,
    /// Initial standard deviation of the mutation in the unit cube.
    pub mutation: f64,
}

impl GaSettings {
    /// Evaluations the GA makes.
    pub fn evaluations(&self) -> usize {
        self.population + (self.generations - 1) * (self.population - self.elite)
    }
}

fn tournament<'a>(rng: &mut Rng, population: &'a [(Vec<f64>, Score)]) -> &'a [f64] {
    let a = &population[rng.below(population.len())];
    let b = &population[rng.below(population.len())];
    if a.1.fitness <= b.1.fitness {
        &a.0
    } else {
        &b.0
    }
}

/// Reflects into [0, 1].
fn reflect(u: f64) -> f64 {
    let u = u.rem_euclid(2.0);
    if u > 1.0 { 2.0 - u } else { u }
}

/// Runs the GA from `first` (unit points evaluated as the first generation, the standard
/// design among them, topped up with a Latin hypercube). Returns every evaluated point.
pub fn run(
    study: &mut Study,
    rng: &mut Rng,
    settings: &GaSettings,
    first: Vec<Vec<f64>>,
) -> Vec<(Vec<f64>, Score)> {
    let n = study.space.dim();
    let mut initial = first;
    let missing = settings.population.saturating_sub(initial.len());
    initial.extend(rng.latin_hypercube(missing, n));
    study.set_phase("ga 1");
    let scores = study.evaluate(&initial);
    let mut all: Vec<(Vec<f64>, Score)> = initial.into_iter().zip(scores).collect();
    let mut population = all.clone();
    for generation in 2..=settings.generations {
        if study.remaining() == 0 || population.is_empty() {
            break;
        }
        population.sort_by(|a, b| a.1.fitness.total_cmp(&b.1.fitness));
        let spread =
            settings.mutation * (1.0 - (generation - 1) as f64 / settings.generations as f64);
        let mut children = Vec::with_capacity(settings.population - settings.elite);
        while children.len() < settings.population - settings.elite {
            let p1 = tournament(rng, &population).to_vec();
            let mut child = if rng.uniform() < settings.crossover {
                let p2 = tournament(rng, &population);
                p1.iter()
                    .zip(p2)
                    .map(|(a, b)| {
                        let (lo, hi) = (a.min(*b), a.max(*b));
                        let width = hi - lo;
                        lo - 0.5 * width + rng.uniform() * 2.0 * width
                    })
                    .collect()
            } else {
                p1
            };
            let rate = (1.0 / n as f64).max(0.2);
            for gene in child.iter_mut() {
                if rng.uniform() < rate {
                    *gene += spread * rng.normal();
                }
                *gene = reflect(*gene);
            }
            children.push(child);
        }
        study.set_phase(format!("ga {generation}"));
        let scores = study.evaluate(&children);
        let evaluated: Vec<(Vec<f64>, Score)> = children.into_iter().zip(scores).collect();
        all.extend(evaluated.iter().cloned());
        population.truncate(settings.elite);
        population.extend(evaluated);
    }
    all
}

/// Up to `count` of the best points, each at an RMS unit distance of at least `spacing` from
/// those picked before it (the starts of the Nelder-Mead refinements).
pub fn best_distinct(
    points: &[(Vec<f64>, Score)],
    count: usize,
    spacing: f64,
) -> Vec<(Vec<f64>, Score)> {
    let mut sorted: Vec<&(Vec<f64>, Score)> = points.iter().collect();
    sorted.sort_by(|a, b| a.1.fitness.total_cmp(&b.1.fitness));
    let mut picked: Vec<(Vec<f64>, Score)> = Vec::new();
    for candidate in sorted {
        if picked.len() == count {
            break;
        }
        let far = picked.iter().all(|(p, _)| {
            let d2: f64 = p
                .iter()
                .zip(&candidate.0)
                .map(|(a, b)| (a - b).powi(2))
                .sum();
            (d2 / p.len().max(1) as f64).sqrt() >= spacing
        });
        if far {
            picked.push(candidate.clone());
        }
    }
    picked
}
