//! Prescribed signals: time functions f(t) with f' and f'', and external inputs set from outside.
use crate::mbs::road::HarmonicRoad;

/// A function of time that also gives its first two derivatives.
#[derive(Debug, Clone)]
pub enum TimeFunction {
    Constant(f64),
    /// Σ c_k t^k.
    Polynomial(Vec<f64>),
    /// offset + amplitude sin(2π frequency (t − start) + phase) for t ≥ start, offset + amplitude sin(phase) before.
    Sine {
        amplitude: f64,
        frequency: f64,
        phase: f64,
        offset: f64,
        start: f64,
    },
    /// Smooth step of `height` from `start` over `duration` with the half-cosine (1 − cos(π τ))/2.
    CosineStep {
        start: f64,
        duration: f64,
        height: f64,
    },
    /// Random road profile (harmonic superposition).
    Road(HarmonicRoad),
}

impl TimeFunction {
    /// (f, f', f'') at time t.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        match self {
            TimeFunction::Constant(c) => [*c, 0.0, 0.0],
            TimeFunction::Polynomial(c) => {
                // Horner for the value and both derivatives at once.
                let (mut f, mut d1, mut d2) = (0.0, 0.0, 0.0);
                for &ck in c.iter().rev() {
                    d2 = d2 * t + 2.0 * d1;
                    d1 = d1 * t + f;
                    f = f * t + ck;
                }
                [f, d1, d2]
            }
            TimeFunction::Sine {
                amplitude,
                frequency,
                phase,
                offset,
                start,
            } => {
                if t < *start {
                    return [offset + amplitude * phase.sin(), 0.0, 0.0];
                }
                let w = 2.0 * std::f64::consts::PI * frequency;
                let arg = w * (t - start) + phase;
                [
                    offset + amplitude * arg.sin(),
                    amplitude * w * arg.cos(),
                    -amplitude * w * w * arg.sin(),
                ]
            }
            TimeFunction::CosineStep {
                start,
                duration,
                height,
            } => {
                if t < *start {
                    [0.0, 0.0, 0.0]
                } else if t >= start + duration {
                    [*height, 0.0, 0.0]
                } else {
                    let w = std::f64::consts::PI / duration;
                    let arg = w * (t - start);
                    [
                        0.5 * height * (1.0 - arg.cos()),
                        0.5 * height * w * arg.sin(),
                        0.5 * height * w * w * arg.cos(),
                    ]
                }
            }
            TimeFunction::Road(road) => road.eval(t),
        }
    }
}

/// External inputs, set from outside between steps (e.g. the road height by the FMU). Each input is
/// held as a second-order polynomial value + rate τ + ½ accel τ² (τ = t − t_set) so RK stages inside
/// a communication step see a smooth, consistent signal. When only value and rate are given
/// ([`Inputs::set`]), the acceleration is estimated from the previous rate, which makes the hold error
/// O(Δt³) instead of O(Δt²) (it matters for stiff tyres: Kt · ½ z'' Δt² is ~10 N on a 10 Hz road).
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    names: Vec<String>,
    values: Vec<Held>,
}

#[derive(Debug, Clone, Copy, Default)]
struct Held {
    t: f64,
    value: f64,
    rate: f64,
    accel: f64,
}

impl Inputs {
    pub fn new(names: Vec<String>) -> Self {
        let values = vec![Held::default(); names.len()];
        Self { names, values }
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    /// Sets input `index` to `value` with time derivative `rate` at time `t`; the second derivative is
    /// estimated by differencing the rate with the previous call (0 on the first call or if t did not
    /// advance).
    pub fn set(&mut self, index: usize, t: f64, value: f64, rate: f64) {
        let prev = self.values[index];
        let accel = if t > prev.t {
            (rate - prev.rate) / (t - prev.t)
        } else {
            0.0
        };
        self.values[index] = Held {
            t,
            value,
            rate,
            accel,
        };
    }
    /// Sets input `index` with an explicit second derivative.
    pub fn set_with_acceleration(
        &mut self,
        index: usize,
        t: f64,
        value: f64,
        rate: f64,
        accel: f64,
    ) {
        self.values[index] = Held {
            t,
            value,
            rate,
            accel,
        };
    }
    /// (value, rate, acceleration) at time t.
    pub fn eval(&self, index: usize, t: f64) -> [f64; 3] {
        let h = &self.values[index];
        let tau = t - h.t;
        [
            h.value + tau * (h.rate + 0.5 * tau * h.accel),
            h.rate + tau * h.accel,
            h.accel,
        ]
    }
}

/// The rates of a sampled input at its last two sample times, for a curvature estimate at the
/// next sample: the derivative of the parabola through the three latest rates (second-order
/// backward difference, any spacing). With it the hold value + rate τ + ½ curvature τ² over a
/// communication step is accurate to O(Δt³) using past samples only, as a co-simulation slave
/// must (a 1 ms linear hold costs ~2 % of tyre force on an ISO class C road at 20 m/s, this ~0.3 %).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RateHistory {
    /// (time, rate), newest first.
    samples: [Option<(f64, f64)>; 2],
}

impl RateHistory {
    pub fn from_samples(samples: [Option<(f64, f64)>; 2]) -> Self {
        Self { samples }
    }
    pub fn samples(&self) -> [Option<(f64, f64)>; 2] {
        self.samples
    }
    /// Curvature estimate at time `t` where the rate is `rate`; samples not strictly before `t`
    /// are ignored (a restart), with one usable sample it is the first-order difference.
    pub fn curvature(&self, t: f64, rate: f64) -> f64 {
        match self.samples {
            [Some((t1, r1)), Some((t2, r2))] if t2 < t1 && t1 < t => {
                let (h1, h2) = (t - t1, t1 - t2);
                rate * (2.0 * h1 + h2) / (h1 * (h1 + h2)) - r1 * (h1 + h2) / (h1 * h2)
                    + r2 * h1 / (h2 * (h1 + h2))
            }
            [Some((t1, r1)), _] if t1 < t => (rate - r1) / (t - t1),
            _ => 0.0,
        }
    }
    /// Records the sample at `t` (after a successful step from it).
    pub fn push(&mut self, t: f64, rate: f64) {
        self.samples = [Some((t, rate)), self.samples[0]];
    }
}

/// Where a prescribed quantity comes from.
#[derive(Debug, Clone)]
pub enum Signal {
    Function(TimeFunction),
    /// Index into [`Inputs`].
    Input(usize),
}

impl Signal {
    /// (value, first, second derivative) at time t.
    pub fn eval(&self, t: f64, inputs: &Inputs) -> [f64; 3] {
        match self {
            Signal::Function(f) => f.eval(t),
            Signal::Input(i) => inputs.eval(*i, t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::RateHistory;

    #[test]
    fn curvature_is_exact_for_a_cubic_road_at_any_spacing() {
        // z = t³ - 2t²: rate 3t² - 4t, curvature 6t - 4.
        let rate = |t: f64| 3.0 * t * t - 4.0 * t;
        let mut history = RateHistory::default();
        assert_eq!(history.curvature(0.1, rate(0.1)), 0.0);
        history.push(0.1, rate(0.1));
        // One sample: the first-order difference, the curvature at the midpoint.
        let midpoint = history.curvature(0.25, rate(0.25));
        assert!((midpoint - (6.0 * 0.175 - 4.0)).abs() < 1e-12, "{midpoint}");
        history.push(0.25, rate(0.25));
        let t = 0.32;
        let c = history.curvature(t, rate(t));
        assert!((c - (6.0 * t - 4.0)).abs() < 1e-12, "{c}");
        // Samples at or after t (a restart from an earlier state) are not used.
        assert_eq!(history.curvature(0.25, rate(0.25)), 0.0);
    }
}
