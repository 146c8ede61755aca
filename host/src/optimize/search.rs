//! The methods of a problem on a [`Study`]: which algorithm runs, from where, with how many
//! evaluations. Every method evaluates the standard design first (the penalty's reference).

use super::ga::{self, GaSettings};
use super::gradient::{self, Gradient};
use super::nelder_mead;
use super::problem::{Algorithm, Method};
use super::rng::Rng;
use super::study::Study;
use super::worker::Case;

/// The GA settings and Nelder-Mead evaluations per start after `budget` (if any) is applied:
/// 80 % of it to the GA (whole generations; all of it for the GA alone), the rest shared by
/// the refinements.
pub fn plan(algorithm: &Algorithm) -> (GaSettings, usize) {
    let mut ga = GaSettings {
        population: algorithm.population,
        generations: algorithm.generations,
        elite: algorithm.elite,
        crossover: algorithm.crossover,
        mutation: algorithm.mutation,
    };
    let mut nm_each = algorithm.nm_evaluations;
    if let Some(budget) = algorithm.budget {
        let per_generation = ga.population - ga.elite;
        let share = if algorithm.method == Method::Ga {
            1.0
        } else {
            0.8
        };
        let ga_share = (share * budget as f64) as usize;
        ga.generations = 1 + ga_share.saturating_sub(ga.population) / per_generation.max(1);
        nm_each = budget.saturating_sub(ga.evaluations()) / algorithm.nm_starts.max(1);
    }
    (ga, nm_each)
}

/// The evaluations a method makes at most (the progress bar's length and the study's limit).
pub fn limit(algorithm: &Algorithm, dim: usize) -> usize {
    let (ga, nm_each) = plan(algorithm);
    let nm = algorithm.nm_starts * nm_each;
    match algorithm.method {
        Method::GaNm => ga.evaluations() + nm,
        Method::Ga => ga.evaluations(),
        Method::NelderMead => 1 + algorithm.budget.unwrap_or(algorithm.nm_evaluations),
        Method::Slsqp | Method::Cobyla => algorithm.budget.unwrap_or(30 * (dim + 1)),
        Method::Doe => 1 + algorithm.samples,
        Method::MonteCarlo => algorithm.seeds.len(),
    }
}

/// Runs the problem's method; returns a one-line status.
pub fn search(study: &mut Study, algorithm: &Algorithm, seed: u64) -> String {
    let mut rng = Rng::new(seed);
    let standard = study.standard.clone();
    let dim = standard.len();
    match algorithm.method {
        Method::GaNm | Method::Ga => {
            let (settings, nm_each) = plan(algorithm);
            let all = ga::run(study, &mut rng, &settings, vec![standard]);
            if algorithm.method == Method::Ga || study.remaining() == 0 {
                return format!(
                    "GA: {} generations of {}",
                    settings.generations, settings.population
                );
            }
            let starts: Vec<(Vec<f64>, f64)> = ga::best_distinct(&all, algorithm.nm_starts, 0.05)
                .into_iter()
                .map(|(u, s)| (u, s.fitness))
                .collect();
            let count = starts.len();
            let runs = nelder_mead::refine(
                study,
                starts,
                algorithm.nm_step,
                nm_each,
                algorithm.tolerance,
            );
            let converged = runs.iter().filter(|r| r.done()).count();
            format!(
                "GA: {} generations of {}, then Nelder-Mead from the {count} best distinct GA designs ({converged} finished)",
                settings.generations, settings.population
            )
        }
        Method::NelderMead => {
            study.set_phase("standard");
            let f0 = study
                .evaluate(std::slice::from_ref(&standard))
                .first()
                .map_or(f64::INFINITY, |s| s.fitness);
            let max = study.remaining();
            nelder_mead::refine(
                study,
                vec![(standard, f0)],
                algorithm.nm_step,
                max,
                algorithm.tolerance,
            );
            "Nelder-Mead from the standard design".into()
        }
        Method::Slsqp | Method::Cobyla => {
            study.set_phase("standard");
            study.evaluate(std::slice::from_ref(&standard));
            let method = if algorithm.method == Method::Slsqp {
                Gradient::Slsqp
            } else {
                Gradient::Cobyla
            };
            let status = gradient::run(
                study,
                method,
                &standard,
                algorithm.fd_step,
                algorithm.tolerance,
            );
            format!(
                "{} from the standard design: {status}",
                algorithm.method.name()
            )
        }
        Method::Doe => {
            let mut points = vec![standard];
            points.extend(rng.latin_hypercube(algorithm.samples, dim));
            study.set_phase("doe");
            study.evaluate(&points);
            format!(
                "Latin hypercube of {} designs and the standard design",
                algorithm.samples
            )
        }
        Method::MonteCarlo => {
            let design = study.space.decode(&standard);
            let cases = algorithm
                .seeds
                .iter()
                .map(|&s| Case {
                    design: design.clone(),
                    seed: Some(s),
                })
                .collect();
            let units = vec![standard; algorithm.seeds.len()];
            study.set_phase("monte-carlo");
            study.evaluate_cases(&units, cases);
            format!("the standard design over {} seeds", algorithm.seeds.len())
        }
    }
}
