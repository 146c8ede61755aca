//! Running ride metrics of the semi-active car, updated at every communication point, over the
//! window [t_start, t] (t_start = 2 s: "this indicator is not observed from the beginning of the
//! simulation to let the car behavior stabilize during two seconds", "Optimization of
//! mechatronic systems: application to a modern car equipped with a semi-active suspension",
//! section 7):
//!
//! - `f_comfort` (the paper's eq. 6): the mean over the four corners of the RMS of the vertical
//!   body acceleration a_i [m/s²];
//! - `f_handling` (eq. 7): the mean over the four wheels of min F_i / F_static,i [%];
//! - `travel_rms`: the mean over the corners of the RMS of the rattle (damper extension) [m];
//! - `tyre_load_rms`: the mean over the wheels of the RMS of F_i − F_static,i [N];
//! - `a_wk_rms`: the RMS of the ISO 2631-1 Wk-weighted vertical acceleration at the body's
//!   centre of gravity [m/s²] (the paper does not say whether its comfort is weighted).
//!
//! Between communication points a signal is taken as linear, and its square is integrated
//! exactly: ∫₀ᴸ (q_a + (q_b − q_a) s/L)² ds = L (q_a² + q_a q_b + q_b²)/3, the window start
//! falling inside an interval included. The Wk filter runs from the first sample on, at the
//! communication step (sub-steps of at most 1 ms with the input interpolated linearly when the
//! step is longer). Until the window opens, the metrics are those of an undisturbed car: RMS 0,
//! handling 100 %.

use super::iso2631::WkFilter;

/// The paper's settling time before the metrics observe the car [s].
pub const WINDOW_START: f64 = 2.0;

/// Longest sub-step of the Wk filter [s] (fs ≥ 1 kHz).
const MAX_FILTER_STEP: f64 = 1e-3;

/// The signals of one communication point, per corner FL, FR, RL, RR.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RideSample {
    /// Vertical body acceleration at the damper top mount [m/s²].
    pub body_acceleration: [f64; 4],
    /// Damper extension from its design length [m].
    pub rattle: [f64; 4],
    /// Vertical tyre force [N].
    pub tyre_force: [f64; 4],
    /// Vertical acceleration of the body's centre of gravity [m/s²].
    pub cog_acceleration: f64,
}

/// The metrics at the last update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideValues {
    pub f_comfort: f64,
    pub f_handling: f64,
    pub travel_rms: f64,
    pub tyre_load_rms: f64,
    pub a_wk_rms: f64,
}

/// The squared quantities: a_i (4), rattle_i (4), F_i − F_static,i (4), Wk-weighted a (1).
const QUANTITIES: usize = 13;

/// What an update needs of the previous one.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Previous {
    time: f64,
    values: [f64; QUANTITIES],
    ratio: [f64; 4],
    cog_acceleration: f64,
}

/// The running metrics: a plain value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideMetrics {
    static_force: [f64; 4],
    wk: WkFilter,
    previous: Option<Previous>,
    /// ∫ q² dt over the window so far.
    integrals: [f64; QUANTITIES],
    /// Length of the window so far [s].
    duration: f64,
    /// min F_i / F_static,i over the window so far (+∞ before it opens).
    min_ratio: [f64; 4],
}

impl RideMetrics {
    /// Metrics of a car with these static tyre loads [N], sampled every `step` [s] (nominal:
    /// the filter adapts to the actual spacing of the updates).
    pub fn new(static_force: [f64; 4], step: f64) -> Self {
        Self {
            static_force,
            wk: WkFilter::new(step.min(MAX_FILTER_STEP)),
            previous: None,
            integrals: [0.0; QUANTITIES],
            duration: 0.0,
            min_ratio: [f64::INFINITY; 4],
        }
    }

    /// Takes the sample of time `t` (after the previous one's).
    pub fn update(&mut self, t: f64, sample: &RideSample) {
        let weighted = self.weight(t, sample.cog_acceleration);
        let values: [f64; QUANTITIES] = std::array::from_fn(|q| match q {
            0..=3 => sample.body_acceleration[q],
            4..=7 => sample.rattle[q - 4],
            8..=11 => sample.tyre_force[q - 8] - self.static_force[q - 8],
            _ => weighted,
        });
        let ratio: [f64; 4] = std::array::from_fn(|i| sample.tyre_force[i] / self.static_force[i]);
        if let Some(p) = self.previous
            && t > WINDOW_START
            && t > p.time
        {
            let from = p.time.max(WINDOW_START);
            let length = t - from;
            // Fraction of the interval before the window: the values at `from` interpolated.
            let s = (from - p.time) / (t - p.time);
            let lerp = |a: f64, b: f64| a + (b - a) * s;
            for ((integral, &old), &b) in self.integrals.iter_mut().zip(&p.values).zip(&values) {
                let a = lerp(old, b);
                *integral += length * (a * a + a * b + b * b) / 3.0;
            }
            // A linear signal's minimum over [from, t] is at an end (the one at `from` is the
            // previous sample itself once the window is open).
            for ((min, &old), &r) in self.min_ratio.iter_mut().zip(&p.ratio).zip(&ratio) {
                *min = min.min(lerp(old, r)).min(r);
            }
            self.duration += length;
        } else if self.previous.is_none() && t >= WINDOW_START {
            // The first sample already lies in the window.
            for (min, &r) in self.min_ratio.iter_mut().zip(&ratio) {
                *min = min.min(r);
            }
        }
        self.previous = Some(Previous {
            time: t,
            values,
            ratio,
            cog_acceleration: sample.cog_acceleration,
        });
    }

    /// The Wk-weighted acceleration at `t`: sub-steps of at most 1 ms since the previous sample.
    fn weight(&mut self, t: f64, acceleration: f64) -> f64 {
        let Some(p) = self.previous else {
            return self.wk.filter(acceleration);
        };
        let span = t - p.time;
        if span.is_nan() || span <= 0.0 {
            return p.values[QUANTITIES - 1];
        }
        let substeps = (span / MAX_FILTER_STEP * (1.0 - 1e-9)).ceil().max(1.0);
        let h = span / substeps;
        if (h - self.wk.step()).abs() > 1e-9 * h {
            self.wk.set_step(h);
        }
        let n = substeps as usize;
        let mut y = 0.0;
        for j in 1..=n {
            let x = p.cog_acceleration + (acceleration - p.cog_acceleration) * j as f64 / n as f64;
            y = self.wk.filter(x);
        }
        y
    }

    /// Length of [`Self::to_values`].
    pub const VALUES_LEN: usize = 4 + 1 + 8 + 1 + 1 + QUANTITIES + 4 + 1 + QUANTITIES + 1 + 4;

    /// The metrics' state as plain numbers (for serialised FMU states).
    pub fn to_values(&self) -> [f64; Self::VALUES_LEN] {
        let mut v = Vec::with_capacity(Self::VALUES_LEN);
        v.extend_from_slice(&self.static_force);
        v.push(self.wk.step());
        v.extend_from_slice(&self.wk.state());
        match &self.previous {
            Some(p) => {
                v.push(1.0);
                v.push(p.time);
                v.extend_from_slice(&p.values);
                v.extend_from_slice(&p.ratio);
                v.push(p.cog_acceleration);
            }
            None => {
                v.push(0.0);
                v.extend(std::iter::repeat_n(0.0, 1 + QUANTITIES + 4 + 1));
            }
        }
        v.extend_from_slice(&self.integrals);
        v.push(self.duration);
        v.extend(
            self.min_ratio
                .iter()
                .map(|r| if r.is_finite() { *r } else { -1.0 }),
        );
        v.try_into().unwrap_or([f64::NAN; Self::VALUES_LEN])
    }

    /// The metrics back from [`Self::to_values`]; `None` for numbers no metrics have.
    pub fn from_values(v: &[f64; Self::VALUES_LEN]) -> Option<Self> {
        let take = |at: &mut usize, n: usize| {
            let slice = &v[*at..*at + n];
            *at += n;
            slice
        };
        let mut at = 0;
        let static_force: [f64; 4] = take(&mut at, 4).try_into().ok()?;
        let step = take(&mut at, 1)[0];
        if !(step > 0.0 && step.is_finite()) || static_force.iter().any(|f| *f <= 0.0) {
            return None;
        }
        let mut wk = WkFilter::new(step);
        wk.set_state(take(&mut at, 8).try_into().ok()?);
        let present = take(&mut at, 1)[0];
        let time = take(&mut at, 1)[0];
        let values: [f64; QUANTITIES] = take(&mut at, QUANTITIES).try_into().ok()?;
        let ratio: [f64; 4] = take(&mut at, 4).try_into().ok()?;
        let cog_acceleration = take(&mut at, 1)[0];
        let previous = match present {
            0.0 => None,
            1.0 => Some(Previous {
                time,
                values,
                ratio,
                cog_acceleration,
            }),
            _ => return None,
        };
        let integrals: [f64; QUANTITIES] = take(&mut at, QUANTITIES).try_into().ok()?;
        let duration = take(&mut at, 1)[0];
        let min_ratio: [f64; 4] = take(&mut at, 4).try_into().ok()?;
        Some(Self {
            static_force,
            wk,
            previous,
            integrals,
            duration,
            min_ratio: min_ratio.map(|r| if r < 0.0 { f64::INFINITY } else { r }),
        })
    }

    /// The metrics over the window so far.
    pub fn values(&self) -> RideValues {
        let rms = |q: usize| {
            if self.duration > 0.0 {
                (self.integrals[q] / self.duration).sqrt()
            } else {
                0.0
            }
        };
        let mean = |range: std::ops::Range<usize>| range.map(rms).sum::<f64>() / 4.0;
        let handling = self
            .min_ratio
            .iter()
            .map(|r| if r.is_finite() { *r } else { 1.0 })
            .sum::<f64>()
            / 4.0;
        RideValues {
            f_comfort: mean(0..4),
            f_handling: 100.0 * handling,
            travel_rms: mean(4..8),
            tyre_load_rms: mean(8..12),
            a_wk_rms: rms(12),
        }
    }
}

#[cfg(test)]
mod tests;
