//! A study: the problem's objective, constraints and penalty over an evaluator, with the
//! record of every evaluation, the best design so far, the budget and the progress bar. The
//! algorithms see only [`Study::evaluate`] on points of the unit cube.
//!
//! Penalty (Optimization of mechatronic systems: application to a modern car equipped with a
//! semi-active suspension, section 7): in minimisation form g = ±Σ w m, with g_ref the value
//! of the standard design (evaluated first),
//! - a design that violates constraints scores g + |g_ref| p_c Σ v_j, with v_j the violation
//!   relative to the bound's magnitude;
//! - a design that fails (cannot be assembled, an FMI error, discarded, over time) scores
//!   F_ref + |g_ref| p (1 + d), F_ref the standard design's score and d the RMS distance of its
//!   unit point from the standard one: worse than the standard design, and the worse the
//!   further it strays from the standard values.

use super::pool::Evaluator;
use super::problem::{Problem, Sense};
use super::space::Space;
use super::worker::{Case, EvalStatus, Outcome};

/// A constraint value c_j up to this (relative to its bound) counts as satisfied: methods
/// that reach the constraint from outside (COBYLA) end a rounding error beyond it.
pub const FEASIBILITY_TOLERANCE: f64 = 1e-6;

/// What an algorithm learns of one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Score {
    /// Penalised, to minimise.
    pub fitness: f64,
    /// g (minimisation form); NaN if the evaluation failed.
    pub objective: f64,
    /// c_j <= 0 when satisfied, relative to the bound's magnitude; NaN if failed.
    pub constraints: Vec<f64>,
    pub ok: bool,
}

/// One evaluation as recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub id: usize,
    pub phase: String,
    pub design: Vec<f64>,
    pub seed: Option<f64>,
    pub outcome: Outcome,
    /// In the problem's sense (NaN if failed).
    pub objective: f64,
    pub score: Score,
}

impl Record {
    pub fn feasible(&self) -> bool {
        self.score.ok
            && self
                .score
                .constraints
                .iter()
                .all(|c| *c <= FEASIBILITY_TOLERANCE)
    }
}

pub struct Study<'a> {
    pub problem: &'a Problem,
    pub space: Space,
    evaluator: &'a mut dyn Evaluator,
    pub records: Vec<Record>,
    /// Unit point of the standard design.
    pub standard: Vec<f64>,
    reference: Option<f64>,
    /// The standard design's score (its g and constraint penalty).
    reference_fitness: f64,
    /// Maximum number of evaluations.
    pub limit: usize,
    phase: String,
    progress: indicatif::ProgressBar,
    /// Index into `records` of the best design (lowest fitness).
    best: Option<usize>,
}

impl<'a> Study<'a> {
    /// `standard`: physical values of the standard design.
    pub fn new(
        problem: &'a Problem,
        space: Space,
        standard: &[f64],
        evaluator: &'a mut dyn Evaluator,
        limit: usize,
        show_progress: bool,
    ) -> Self {
        let progress = if show_progress {
            let bar = indicatif::ProgressBar::new(limit as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{bar:30}] {pos}/{len} evaluations | best {msg} | {elapsed_precise}, left ~{eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar
        } else {
            indicatif::ProgressBar::hidden()
        };
        let standard = space.encode(standard);
        Self {
            problem,
            space,
            evaluator,
            records: Vec::new(),
            standard,
            reference: None,
            reference_fitness: 1.0,
            limit,
            phase: String::new(),
            progress,
            best: None,
        }
    }

    pub fn set_phase(&mut self, phase: impl Into<String>) {
        self.phase = phase.into();
    }

    pub fn remaining(&self) -> usize {
        self.limit.saturating_sub(self.records.len())
    }

    pub fn workers(&self) -> usize {
        self.evaluator.workers()
    }

    pub fn best(&self) -> Option<&Record> {
        self.best.map(|k| &self.records[k])
    }

    pub fn finish(&self) {
        self.progress.finish_and_clear();
    }

    /// Prints a line above the progress bar (on stderr: stdout may carry the stdio protocol).
    pub fn say(&self, text: &str) {
        self.progress.suspend(|| eprintln!("{text}"));
    }

    /// g of the standard design (the penalty's reference).
    pub fn reference(&self) -> Option<f64> {
        self.reference
    }

    fn sign(&self) -> f64 {
        match self.problem.objective.sense {
            Sense::Minimize => 1.0,
            Sense::Maximize => -1.0,
        }
    }

    /// (objective in the problem's sense, constraints c_j) of measures.
    fn values(&self, measures: &[f64]) -> (f64, Vec<f64>) {
        let objective = self
            .problem
            .objective
            .terms
            .iter()
            .map(|(w, m)| w * measures[*m])
            .sum();
        let mut constraints = Vec::new();
        for c in &self.problem.constraints {
            let m = measures[c.measure];
            // Relative bounds scale with the standard design's value (its own measures while
            // it is being scored).
            let factor = if c.relative {
                self.records.first().map_or(m, |r| {
                    r.outcome
                        .measures
                        .get(c.measure)
                        .copied()
                        .unwrap_or(f64::NAN)
                })
            } else {
                1.0
            };
            if let Some(u) = c.upper {
                let u = u * factor;
                constraints.push((m - u) / u.abs().max(1e-300));
            }
            if let Some(l) = c.lower {
                let l = l * factor;
                constraints.push((l - m) / l.abs().max(1e-300));
            }
        }
        (objective, constraints)
    }

    /// How many constraint values each score has.
    pub fn constraint_count(&self) -> usize {
        self.problem
            .constraints
            .iter()
            .map(|c| usize::from(c.lower.is_some()) + usize::from(c.upper.is_some()))
            .sum()
    }

    fn score(&self, u: &[f64], outcome: &Outcome) -> (f64, Score) {
        let g_ref = self.reference.unwrap_or(1.0);
        let scale = g_ref.abs().max(1e-12);
        let algorithm = &self.problem.algorithm;
        if outcome.status != EvalStatus::Ok {
            let d = (u
                .iter()
                .zip(&self.standard)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                / u.len().max(1) as f64)
                .sqrt();
            let score = Score {
                fitness: self.reference_fitness + scale * algorithm.penalty * (1.0 + d),
                objective: f64::NAN,
                constraints: vec![f64::NAN; self.constraint_count()],
                ok: false,
            };
            return (f64::NAN, score);
        }
        let (objective, constraints) = self.values(&outcome.measures);
        let g = self.sign() * objective;
        let violation: f64 = constraints.iter().map(|c| c.max(0.0)).sum();
        let score = Score {
            fitness: g + scale * algorithm.constraint_penalty * violation,
            objective: g,
            constraints,
            ok: true,
        };
        (objective, score)
    }

    /// Evaluates cases as they are (physical designs, seeds) and records them.
    pub fn evaluate_cases(&mut self, units: &[Vec<f64>], cases: Vec<Case>) -> Vec<Score> {
        let count = cases.len().min(self.remaining());
        let cases = &cases[..count];
        let progress = self.progress.clone();
        let outcomes = self.evaluator.evaluate(cases, &mut |_, _| progress.inc(1));
        let mut scores = Vec::with_capacity(count);
        for ((u, case), outcome) in units.iter().zip(cases).zip(outcomes) {
            if self.reference.is_none() {
                // The first evaluation is the standard design's.
                self.reference = (outcome.status == EvalStatus::Ok)
                    .then(|| self.sign() * self.values(&outcome.measures).0);
                if self.reference.is_none() {
                    self.say(&format!(
                        "warning: the standard design failed ({}); penalties are relative to 1",
                        outcome.message
                    ));
                    self.reference = Some(1.0);
                }
            }
            let (objective, score) = self.score(u, &outcome);
            if self.records.is_empty() {
                self.reference_fitness = score.fitness;
            }
            let id = self.records.len();
            let better = self
                .best
                .is_none_or(|b| score.fitness < self.records[b].score.fitness);
            self.records.push(Record {
                id,
                phase: self.phase.clone(),
                design: case.design.clone(),
                seed: case.seed,
                outcome,
                objective,
                score: score.clone(),
            });
            if better {
                self.best = Some(id);
                let best = &self.records[id];
                self.progress.set_message(format!(
                    "{:.6} ({})",
                    best.score.fitness * self.sign(),
                    self.phase
                ));
            }
            scores.push(score);
        }
        scores
    }

    /// Evaluates points of the unit cube (as many as the budget allows: the returned scores
    /// may be fewer than the points).
    pub fn evaluate(&mut self, units: &[Vec<f64>]) -> Vec<Score> {
        let cases = units
            .iter()
            .map(|u| Case {
                design: self.space.decode(u),
                seed: None,
            })
            .collect();
        self.evaluate_cases(units, cases)
    }
}
