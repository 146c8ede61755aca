//! The starting λ of each stage's constraint solve. The solve refines from it with a
//! factorisation of S from up to `refactorization_interval` steps back, gaining three to four
//! digits per sweep, so a guess within 1e-8 of λ saves every sweep but the residual check.
//!
//! Stage i's predictor P_i is formed from this step's earlier stages: the first stage's is λ at
//! the end of the last step; the second's the first stage's λ; the later ones extrapolate
//! linearly in time through the first stage's λ and the previous stage's. Its error
//! e_i = λ_i − P_i is a smooth function of time: the predictor lags by the same fraction of a
//! step in every step. So the guess is P_i plus e_i extrapolated from the last steps (newest
//! first: e, then 2e − e′, then 3e − 3e′ + e″). Each order of extrapolation removes a factor of
//! about ω h (ω the mechanism's fastest rate) from the guess error but multiplies the noise
//! every λ carries (its solve stops at a relative residual of 1e-8) by the sum of the
//! coefficients' magnitudes (1, 3, 7). Measured on the 81-body chain of four-bar loops
//! (sweeps over 1000 steps of 1 ms): the first stage's predictor lags by nothing and takes one
//! step; the second lags by half a step (e ≈ 1e-2 of λ) and takes three; the others take two.
//! The errors belong to one step size: a step of another size (by more than 1e-6 of it) starts
//! the history again.
//! They are part of the state ([`crate::mbs::system::SolverMemory`]), so that a restored state
//! continues bit-identically.
use super::tableau::MAX_STAGES;
use crate::mbs::system::System;

/// Steps of predictor errors kept per stage.
const DEPTH: [usize; MAX_STAGES] = [1, 3, 2, 2];
/// Vectors of predictor errors kept, all stages together.
pub(crate) const HISTORY_SLOTS: usize = DEPTH[0] + DEPTH[1] + DEPTH[2] + DEPTH[3];
/// Extrapolation coefficients of the newest first errors, by the number of steps used.
const COEFFICIENTS: [&[f64]; 4] = [&[], &[1.0], &[2.0, -1.0], &[3.0, -3.0, 1.0]];

/// The first history slot of stage `i`.
fn first_slot(i: usize) -> usize {
    DEPTH[..i].iter().sum()
}

impl System {
    /// Starts the predictor history again unless it belongs to steps of size `h`.
    pub(super) fn begin_guesses(&mut self, h: f64) {
        let memory = &mut self.state.memory;
        // Hosts' clocks round the step (the car's to whole nanoseconds): equal to 1e-6 is the
        // same step for the extrapolation.
        if (memory.history_step - h).abs() > 1e-6 * h {
            memory.history_steps = 0;
            memory.history_step = h;
        }
    }

    /// `ws.lambda` holds stage `i`'s predictor: keeps it, and adds the extrapolated error.
    pub(super) fn guess_lambda(&mut self, i: usize) {
        let nc = self.ws.lambda.len();
        self.ws.stages.predictor.copy_from_slice(&self.ws.lambda);
        let memory = &self.state.memory;
        let steps = DEPTH[i].min(memory.history_steps as usize);
        let first = first_slot(i);
        for (k, &c) in COEFFICIENTS[steps].iter().enumerate() {
            let slot = first + k;
            let error = &memory.history[slot * nc..(slot + 1) * nc];
            for (l, e) in self.ws.lambda.iter_mut().zip(error) {
                *l += c * e;
            }
        }
    }

    /// Records stage `i`'s predictor error λ − P_i (`ws.lambda` holds its solution).
    pub(super) fn record_guess_error(&mut self, i: usize) {
        let nc = self.ws.lambda.len();
        let first = first_slot(i) * nc;
        let history = &mut self.state.memory.history;
        history.copy_within(first..first + (DEPTH[i] - 1) * nc, first + nc);
        let newest = &mut history[first..first + nc];
        for ((e, l), p) in newest
            .iter_mut()
            .zip(&self.ws.lambda)
            .zip(&self.ws.stages.predictor)
        {
            *e = l - p;
        }
    }

    /// After the last stage: one more step of history.
    pub(super) fn end_guesses(&mut self) {
        let memory = &mut self.state.memory;
        let deepest = *DEPTH.iter().max().expect("stages") as u32;
        memory.history_steps = (memory.history_steps + 1).min(deepest);
    }
}
