//! Measures: one number per simulation from one output's time history, and their
//! accumulation step by step (no table of the run is kept).

/// How a time history becomes one number; samples are the communication points at or after
/// the problem's `window_start` (the stop time for `final`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aggregate {
    /// The value at the stop time (for outputs the FMU accumulates itself, e.g. an RMS).
    Final,
    /// sqrt(mean of squares) of the samples.
    Rms,
    Mean,
    Max,
    Min,
    /// max |v|.
    MaxAbs,
    /// Standard deviation sqrt(mean(v^2) - mean(v)^2) (e.g. the dynamic part of a tyre load).
    Std,
}

impl Aggregate {
    const NAMES: [(&str, Aggregate); 7] = [
        ("final", Aggregate::Final),
        ("rms", Aggregate::Rms),
        ("mean", Aggregate::Mean),
        ("max", Aggregate::Max),
        ("min", Aggregate::Min),
        ("max_abs", Aggregate::MaxAbs),
        ("std", Aggregate::Std),
    ];

    pub fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, a)| *a == self)
            .map_or("final", |(n, _)| n)
    }
}

/// `rms(a1)`, `max_abs(travel)`, or a bare output name (its final value).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Measure {
    pub aggregate: Aggregate,
    pub output: String,
}

impl Measure {
    pub fn parse(text: &str) -> Result<Self, String> {
        let text = text.trim();
        let Some((head, rest)) = text.split_once('(') else {
            return Ok(Self {
                aggregate: Aggregate::Final,
                output: text.to_string(),
            });
        };
        let output = rest
            .strip_suffix(')')
            .ok_or_else(|| format!("`{text}`: expected `aggregate(output)`"))?
            .trim();
        let aggregate = Aggregate::NAMES
            .iter()
            .find(|(name, _)| *name == head.trim())
            .map(|(_, a)| *a)
            .ok_or_else(|| {
                let names: Vec<&str> = Aggregate::NAMES.iter().map(|(n, _)| *n).collect();
                format!(
                    "`{text}`: unknown aggregate `{}` (one of {})",
                    head.trim(),
                    names.join(", ")
                )
            })?;
        Ok(Self {
            aggregate,
            output: output.to_string(),
        })
    }

    /// The canonical text (a CSV column name).
    pub fn label(&self) -> String {
        match self.aggregate {
            Aggregate::Final => self.output.clone(),
            a => format!("{}({})", a.name(), self.output),
        }
    }
}

/// A running aggregate. Sums are plain left-to-right f64 sums, so any host that adds the same
/// samples in the same order (the Python campaign does) gets the same bits.
#[derive(Clone, Debug)]
pub struct Accumulator {
    aggregate: Aggregate,
    sum: f64,
    /// Sum of squares (`std`).
    squares: f64,
    count: usize,
    value: f64,
}

impl Accumulator {
    pub fn new(aggregate: Aggregate) -> Self {
        let value = match aggregate {
            Aggregate::Max | Aggregate::MaxAbs => f64::NEG_INFINITY,
            Aggregate::Min => f64::INFINITY,
            _ => f64::NAN,
        };
        Self {
            aggregate,
            sum: 0.0,
            squares: 0.0,
            count: 0,
            value,
        }
    }

    pub fn push(&mut self, v: f64) {
        self.count += 1;
        match self.aggregate {
            Aggregate::Final => self.value = v,
            Aggregate::Rms => self.sum += v * v,
            Aggregate::Mean => self.sum += v,
            Aggregate::Std => {
                self.sum += v;
                self.squares += v * v;
            }
            // A NaN sample makes the result NaN (f64::max would skip it).
            Aggregate::Max => {
                self.value = if v > self.value || v.is_nan() {
                    v
                } else {
                    self.value
                }
            }
            Aggregate::Min => {
                self.value = if v < self.value || v.is_nan() {
                    v
                } else {
                    self.value
                }
            }
            Aggregate::MaxAbs => {
                let a = v.abs();
                self.value = if a > self.value || a.is_nan() {
                    a
                } else {
                    self.value
                }
            }
        }
    }

    /// NaN if no sample was pushed or one was NaN.
    pub fn result(&self) -> f64 {
        if self.count == 0 {
            return f64::NAN;
        }
        match self.aggregate {
            Aggregate::Final => self.value,
            Aggregate::Rms => (self.sum / self.count as f64).sqrt(),
            Aggregate::Mean => self.sum / self.count as f64,
            Aggregate::Std => {
                let n = self.count as f64;
                let mean = self.sum / n;
                // Rounding may make it slightly negative; a NaN stays NaN.
                let variance = self.squares / n - mean * mean;
                if variance < 0.0 { 0.0 } else { variance.sqrt() }
            }
            // A NaN sample stays: no later sample compares greater or smaller.
            Aggregate::Max | Aggregate::Min | Aggregate::MaxAbs => self.value,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Accumulator, Aggregate, Measure};

    #[test]
    fn measures_parse_and_print() {
        let m = Measure::parse(" rms( a1 ) ").unwrap();
        assert_eq!((m.aggregate, m.output.as_str()), (Aggregate::Rms, "a1"));
        assert_eq!(m.label(), "rms(a1)");
        assert_eq!(Measure::parse("f_comfort").unwrap().label(), "f_comfort");
        assert!(
            Measure::parse("median(a1)")
                .unwrap_err()
                .contains("unknown aggregate")
        );
        assert!(Measure::parse("rms(a1").unwrap_err().contains("expected"));
    }

    #[test]
    fn aggregates_of_known_samples() {
        let samples = [3.0, -4.0, 0.0, 1.0];
        let result = |a| {
            let mut acc = Accumulator::new(a);
            samples.iter().for_each(|&v| acc.push(v));
            acc.result()
        };
        assert_eq!(result(Aggregate::Rms), (26.0f64 / 4.0).sqrt());
        assert_eq!(result(Aggregate::Mean), 0.0);
        assert_eq!(result(Aggregate::Max), 3.0);
        assert_eq!(result(Aggregate::Min), -4.0);
        assert_eq!(result(Aggregate::MaxAbs), 4.0);
        assert_eq!(result(Aggregate::Final), 1.0);
        assert_eq!(result(Aggregate::Std), (26.0f64 / 4.0).sqrt());
        assert!(Accumulator::new(Aggregate::Rms).result().is_nan());
        let mut acc = Accumulator::new(Aggregate::Max);
        [1.0, f64::NAN, 0.5].iter().for_each(|&v| acc.push(v));
        assert!(acc.result().is_nan());
    }
}
