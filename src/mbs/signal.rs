//! Prescribed signals: time functions f(t) with f' and f'', and external inputs set from outside.
use std::sync::Arc;

/// A time function defined outside the engine (e.g. a road profile of the vehicle layer),
/// registered for the file format through [`crate::mbs::file::Extensions`].
pub trait TimeSignal: std::fmt::Debug + Send + Sync {
    /// (f, f', f'') at time t.
    fn eval(&self, t: f64) -> [f64; 3];
}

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
    /// A function defined outside the engine.
    Custom(Arc<dyn TimeSignal>),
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
            TimeFunction::Custom(f) => f.eval(t),
        }
    }
}

/// External inputs, set from outside between steps (e.g. the road height by the FMU). Each input is
/// held as a second-order polynomial value + rate τ + ½ accel τ² (τ = t − t_set) so RK stages inside
/// a communication step see a smooth, consistent signal. When only value and rate are given
/// ([`Inputs::set`]), the acceleration is estimated from the previous rate, which makes the hold error
/// O(Δt³) instead of O(Δt²) (it matters for stiff tyres: Kt · ½ z'' Δt² is ~10 N on a 10 Hz road).
///
/// An input may instead follow a time signal ([`Inputs::follow`]): it is then that signal,
/// evaluated exactly at every time asked (every RK stage), and its held value is unused. The
/// signals are the system's configuration, not its state: restoring a state keeps them.
#[derive(Debug, Default)]
pub struct Inputs {
    /// Shared by every copy: a snapshot of the inputs copies only the held values.
    names: Arc<[String]>,
    values: Vec<HeldInput>,
    /// The signal each input follows (empty: none does), shared by every copy.
    followed: Arc<[Option<Arc<dyn TimeSignal>>]>,
}

impl Clone for Inputs {
    fn clone(&self) -> Self {
        Self {
            names: Arc::clone(&self.names),
            values: self.values.clone(),
            followed: Arc::clone(&self.followed),
        }
    }
    /// Reuses the allocation (snapshots are taken without allocating).
    fn clone_from(&mut self, source: &Self) {
        self.names = Arc::clone(&source.names);
        self.values.clone_from(&source.values);
        self.followed = Arc::clone(&source.followed);
    }
}

/// One input held over a communication step: value + rate τ + ½ accel τ², τ = t − `t`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HeldInput {
    pub t: f64,
    pub value: f64,
    pub rate: f64,
    pub accel: f64,
}

impl Inputs {
    pub fn new(names: Vec<String>) -> Self {
        let values = vec![HeldInput::default(); names.len()];
        Self {
            names: names.into(),
            values,
            followed: Arc::default(),
        }
    }
    /// Input `index` follows `signal` from now on (`None`: held again).
    pub fn follow(&mut self, index: usize, signal: Option<Arc<dyn TimeSignal>>) {
        let mut followed: Vec<_> = self.followed.to_vec();
        followed.resize(self.values.len(), None);
        followed[index] = signal;
        self.followed = if followed.iter().all(Option::is_none) {
            Arc::default()
        } else {
            followed.into()
        };
    }
    /// The held value of every input (part of the system's state).
    pub fn held(&self) -> &[HeldInput] {
        &self.values
    }
    pub fn held_mut(&mut self) -> &mut [HeldInput] {
        &mut self.values
    }
    /// Replaces the held values (for a state read back without names).
    pub(crate) fn set_all_held(&mut self, values: Vec<HeldInput>) {
        self.values = values;
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    /// Sets input `index` to `value` with time derivative `rate` at time `t`; the second derivative is
    /// estimated by differencing the rate with the previous call (0 if t did not advance; the first
    /// call differences against the initial hold, rate 0 at time 0, so at t > 0 it gives rate / t).
    pub fn set(&mut self, index: usize, t: f64, value: f64, rate: f64) {
        let prev = self.values[index];
        let accel = if t > prev.t {
            (rate - prev.rate) / (t - prev.t)
        } else {
            0.0
        };
        self.values[index] = HeldInput {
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
        self.values[index] = HeldInput {
            t,
            value,
            rate,
            accel,
        };
    }
    /// (value, rate, acceleration) at time t.
    pub fn eval(&self, index: usize, t: f64) -> [f64; 3] {
        if let Some(Some(signal)) = self.followed.get(index) {
            return signal.eval(t);
        }
        let h = &self.values[index];
        let tau = t - h.t;
        [
            h.value + tau * (h.rate + 0.5 * tau * h.accel),
            h.rate + tau * h.accel,
            h.accel,
        ]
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
    use super::*;

    /// z = t³: a signal whose hold over a step would err (the held curvature is the start's).
    #[derive(Debug)]
    struct Cubic;
    impl TimeSignal for Cubic {
        fn eval(&self, t: f64) -> [f64; 3] {
            [t * t * t, 3.0 * t * t, 6.0 * t]
        }
    }

    fn assert_close(got: [f64; 3], want: [f64; 3]) {
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
                "{got:?} != {want:?}"
            );
        }
    }

    #[test]
    fn time_functions_give_their_value_and_two_derivatives_by_hand() {
        use std::f64::consts::{FRAC_1_SQRT_2, PI};
        assert_eq!(TimeFunction::Constant(2.5).eval(7.0), [2.5, 0.0, 0.0]);
        // 1 − 2t + 3t² + 0.5t³ at t = 2: 1 − 4 + 12 + 4, −2 + 12 + 6, 6 + 6.
        let p = TimeFunction::Polynomial(vec![1.0, -2.0, 3.0, 0.5]);
        assert_close(p.eval(2.0), [13.0, 16.0, 12.0]);
        assert_eq!(TimeFunction::Polynomial(vec![]).eval(2.0), [0.0, 0.0, 0.0]);
        // 1 + 2 sin(π (t − 0.5) + 0.3): before t = 0.5 held at 1 + 2 sin 0.3, from then on moving.
        let sine = TimeFunction::Sine {
            amplitude: 2.0,
            frequency: 0.5,
            phase: 0.3,
            offset: 1.0,
            start: 0.5,
        };
        let (s, c) = 0.3f64.sin_cos();
        assert_close(sine.eval(0.25), [1.0 + 2.0 * s, 0.0, 0.0]);
        assert_close(
            sine.eval(0.5),
            [1.0 + 2.0 * s, 2.0 * PI * c, -2.0 * PI * PI * s],
        );
        // t = 1: the argument is π/2 + 0.3, sin = cos 0.3, cos = −sin 0.3.
        assert_close(
            sine.eval(1.0),
            [1.0 + 2.0 * c, -2.0 * PI * s, -2.0 * PI * PI * c],
        );
        // 3 (1 − cos(π (t − 1) / 2)) / 2 over [1, 3]: 0 before, 3 after, the cosine on [1, 3).
        let step = TimeFunction::CosineStep {
            start: 1.0,
            duration: 2.0,
            height: 3.0,
        };
        let w = PI / 2.0;
        assert_eq!(step.eval(0.5), [0.0, 0.0, 0.0]);
        assert_close(step.eval(1.0), [0.0, 0.0, 1.5 * w * w]);
        assert_close(
            step.eval(1.5),
            [
                1.5 * (1.0 - FRAC_1_SQRT_2),
                1.5 * w * FRAC_1_SQRT_2,
                1.5 * w * w * FRAC_1_SQRT_2,
            ],
        );
        // t = 2.5: the argument is 3π/4.
        assert_close(
            step.eval(2.5),
            [
                1.5 * (1.0 + FRAC_1_SQRT_2),
                1.5 * w * FRAC_1_SQRT_2,
                -1.5 * w * w * FRAC_1_SQRT_2,
            ],
        );
        assert_eq!(step.eval(3.0), [3.0, 0.0, 0.0]);
        assert_eq!(step.eval(4.0), [3.0, 0.0, 0.0]);
        assert_eq!(
            TimeFunction::Custom(Arc::new(Cubic)).eval(2.0),
            [8.0, 12.0, 12.0]
        );
    }

    #[test]
    fn a_held_input_is_a_parabola_whose_curvature_is_estimated_from_the_previous_rate() {
        let mut inputs = Inputs::new(vec!["road".into(), "current".into()]);
        assert_eq!(
            (inputs.names(), inputs.index_of("current")),
            (&["road".to_string(), "current".to_string()][..], Some(1))
        );
        assert_eq!(inputs.index_of("speed"), None);
        // Set at t = 0 (t did not advance: no curvature), then at t = 0.5 with the rate up by
        // 1.5: the curvature is 1.5 / 0.5 = 3.
        inputs.set(0, 0.0, 0.2, 1.0);
        assert_eq!(inputs.eval(0, 0.5), [0.7, 1.0, 0.0]);
        inputs.set(0, 0.5, 0.4, 2.5);
        assert_eq!(
            inputs.held()[0],
            HeldInput {
                t: 0.5,
                value: 0.4,
                rate: 2.5,
                accel: 3.0
            }
        );
        // 0.4 + 2.5 τ + 1.5 τ² at τ = 0.5 (0.4 + 1.25 + 0.375), its rate 2.5 + 3 τ.
        assert_close(inputs.eval(0, 1.0), [2.025, 4.0, 3.0]);
        // Set again at the same time: no curvature.
        inputs.set(0, 0.5, 0.4, 2.0);
        assert_eq!(inputs.held()[0].accel, 0.0);
        // Then half a second later with the rate up by 1.5: 1.5 / (1 − 0.5) = 3.
        inputs.set(0, 1.0, 0.5, 3.5);
        assert_eq!(inputs.held()[0].accel, 3.0);
        // A state read back: −1 + 2 τ + 2 τ² at τ = 0.5 and its rate 2 + 4 τ.
        let held = vec![
            HeldInput {
                t: 1.0,
                value: -1.0,
                rate: 2.0,
                accel: 4.0,
            };
            2
        ];
        inputs.set_all_held(held.clone());
        assert_eq!(inputs.held(), &held[..]);
        assert_eq!(inputs.eval(1, 1.5), [0.5, 4.0, 4.0]);
        inputs.held_mut()[1] = HeldInput {
            value: 9.0,
            ..HeldInput::default()
        };
        assert_eq!(inputs.eval(1, 3.0), [9.0, 0.0, 0.0]);
        assert_eq!(Signal::Input(1).eval(3.0, &inputs), [9.0, 0.0, 0.0]);
        assert_eq!(
            Signal::Function(TimeFunction::Constant(4.0)).eval(3.0, &inputs),
            [4.0, 0.0, 0.0]
        );
    }

    #[test]
    fn a_followed_input_is_its_signal_at_every_time_and_a_copy_follows_it_too() {
        let mut inputs = Inputs::new(vec!["a".into(), "b".into()]);
        inputs.set_with_acceleration(0, 1.0, 5.0, 0.0, 0.0);
        inputs.set_with_acceleration(1, 1.0, 2.0, 1.0, 0.0);
        inputs.follow(0, Some(Arc::new(Cubic)));
        let copy = inputs.clone();
        let mut into = Inputs::new(vec!["x".into()]);
        into.clone_from(&inputs);
        assert_eq!(into.names(), inputs.names());
        for t in [1.0, 1.25, 1.5, 2.0] {
            for i in [&inputs, &copy, &into] {
                assert_eq!(i.eval(0, t), [t * t * t, 3.0 * t * t, 6.0 * t]);
                // The other input stays held: 2 + (t − 1).
                assert_eq!(i.eval(1, t), [2.0 + (t - 1.0), 1.0, 0.0]);
            }
        }
        inputs.follow(0, None);
        assert_eq!(inputs.eval(0, 2.0), [5.0, 0.0, 0.0]);
    }
}
