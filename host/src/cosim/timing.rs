//! Where a co-simulation run spent its wall time: inside each component's fmi2DoStep, in the
//! value exchange (fmi2SetReal and fmi2GetReal), and in the rest of the master's loop.

use std::fmt;
use std::time::{Duration, Instant};

/// Wall times of one run's stepping loop (initialization excluded).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timing {
    /// Communication steps taken.
    pub steps: u64,
    /// The whole loop, from the first step to the last recorded row.
    pub total: Duration,
    /// Inside fmi2DoStep, per component (in the system's order).
    pub do_step: Vec<(String, Duration)>,
    /// Inside fmi2SetReal and fmi2GetReal of the exchanged and recorded values (with the
    /// gathering of the inputs), all components.
    pub exchange: Duration,
    /// Recording the rows and the loop itself.
    pub recording: Duration,
}

impl Timing {
    pub fn new(components: impl IntoIterator<Item = String>) -> Self {
        Self {
            do_step: components
                .into_iter()
                .map(|c| (c, Duration::ZERO))
                .collect(),
            ..Self::default()
        }
    }

    pub fn in_do_step(&self) -> Duration {
        self.do_step.iter().map(|(_, d)| *d).sum()
    }

    /// What the master itself costs per step: the loop's time outside every fmi2DoStep
    /// (the exchange included), divided by the steps.
    pub fn overhead_per_step(&self) -> Duration {
        let outside = self.total.saturating_sub(self.in_do_step());
        outside / u32::try_from(self.steps.max(1)).unwrap_or(u32::MAX)
    }
}

impl fmt::Display for Timing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let per_step = |d: Duration| 1e6 * d.as_secs_f64() / self.steps.max(1) as f64;
        write!(
            f,
            "{} steps in {:.6} s: fmi2DoStep {:.3} us/step (",
            self.steps,
            self.total.as_secs_f64(),
            per_step(self.in_do_step())
        )?;
        for (i, (name, d)) in self.do_step.iter().enumerate() {
            let separator = if i == 0 { "" } else { ", " };
            write!(f, "{separator}{name} {:.3}", per_step(*d))?;
        }
        write!(
            f,
            "), exchange {:.3} us/step, recording {:.3} us/step, master overhead {:.3} us/step",
            per_step(self.exchange),
            per_step(self.recording),
            1e6 * self.overhead_per_step().as_secs_f64()
        )
    }
}

/// A running clock that charges the time since its last reading to one bucket: one
/// `Instant::now()` per phase of the loop.
pub struct Stopwatch(Instant);

impl Stopwatch {
    pub fn start() -> Self {
        Self(Instant::now())
    }

    /// Adds the time since the last lap to `bucket`.
    pub fn lap(&mut self, bucket: &mut Duration) {
        let now = Instant::now();
        *bucket += now - self.0;
        self.0 = now;
    }
}

#[cfg(test)]
mod tests {
    use super::Timing;
    use std::time::Duration;

    #[test]
    fn the_overhead_is_the_time_outside_the_steps_per_step() {
        let mut t = Timing::new(["a".to_string(), "b".to_string()]);
        t.steps = 4;
        t.total = Duration::from_micros(100);
        t.do_step[0].1 = Duration::from_micros(50);
        t.do_step[1].1 = Duration::from_micros(30);
        t.exchange = Duration::from_micros(12);
        t.recording = Duration::from_micros(4);
        assert_eq!(t.in_do_step(), Duration::from_micros(80));
        assert_eq!(t.overhead_per_step(), Duration::from_micros(5));
        let text = t.to_string();
        assert!(text.contains("4 steps"), "{text}");
        assert!(text.contains("a 12.500, b 7.500"), "{text}");
        assert!(
            text.contains(
                "exchange 3.000 us/step, recording 1.000 us/step, master overhead 5.000 us/step"
            ),
            "{text}"
        );
    }
}
