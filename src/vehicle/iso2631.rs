//! The ISO 2631-1 frequency weighting Wk (vertical, seated), as a discrete filter.
//!
//! Wk(s) = Hh Hl Ht Hs with the ISO 8041 parameters, ω_i = 2π f_i:
//!
//! ```text
//! Hh = s² / (s² + ω1 s/Q1 + ω1²)                       f1 = 0.4 Hz,  Q1 = 1/√2   band-limiting high-pass
//! Hl = ω2² / (s² + ω2 s/Q2 + ω2²)                      f2 = 100 Hz,  Q2 = 1/√2   band-limiting low-pass
//! Ht = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²)           f3 = f4 = 12.5 Hz, Q4 = 0.63
//! Hs = (s² + ω5 s/Q5 + ω5²) / (s² + ω6 s/Q6 + ω6²)     f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91
//! ```
//!
//! Each section is discretised by the bilinear transform s = c (1 − z⁻¹)/(1 + z⁻¹) at the step h,
//! prewarped, c = ω_p / tan(ω_p h/2), so that it is exact at a frequency f_p of its own: Hh at
//! f1, Hl at f2, Hs at √(f5 f6), and Ht at √((f4² + f_top²)/2) with f_top = 80 Hz, the top of
//! the weighting's table. Ht falls as 1/f above 12.5 Hz, so the bilinear transform's frequency
//! compression is felt over its whole upper band; this prewarp frequency splits that error
//! between the corner and 80 Hz (prewarping Ht at its corner leaves −1.1 % at 80 Hz for
//! fs = 1 kHz, this choice ±0.8 %). Use fs ≥ 1 kHz.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Upper end of the frequency range the discretisation is made for [Hz].
const F_TOP: f64 = 80.0;

/// s-domain coefficients (s², s, 1) of a numerator and a denominator, and the prewarp
/// frequency [Hz].
struct AnalogSection {
    numerator: [f64; 3],
    denominator: [f64; 3],
    prewarp: f64,
}

fn omega(f: f64) -> f64 {
    2.0 * PI * f
}

/// The four sections of Wk.
fn analog_sections() -> [AnalogSection; 4] {
    let (w1, w2, w3, w4, w5, w6) = (
        omega(0.4),
        omega(100.0),
        omega(12.5),
        omega(12.5),
        omega(2.37),
        omega(3.35),
    );
    let (q1, q2, q4, q5, q6) = (FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.63, 0.91, 0.91);
    [
        AnalogSection {
            numerator: [1.0, 0.0, 0.0],
            denominator: [1.0, w1 / q1, w1 * w1],
            prewarp: 0.4,
        },
        AnalogSection {
            numerator: [0.0, 0.0, w2 * w2],
            denominator: [1.0, w2 / q2, w2 * w2],
            prewarp: 100.0,
        },
        AnalogSection {
            numerator: [0.0, 1.0 / w3, 1.0],
            denominator: [1.0 / (w4 * w4), 1.0 / (q4 * w4), 1.0],
            prewarp: (0.5 * (12.5f64.powi(2) + F_TOP * F_TOP)).sqrt(),
        },
        AnalogSection {
            numerator: [1.0, w5 / q5, w5 * w5],
            denominator: [1.0, w6 / q6, w6 * w6],
            prewarp: (2.37f64 * 3.35).sqrt(),
        },
    ]
}

/// A second-order section 1 + a1 z⁻¹ + a2 z⁻² in the denominator, transposed direct form II.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    state: [f64; 2],
}

impl Biquad {
    /// The bilinear transform of `section` at step `h`, keeping the filter state.
    fn design(&mut self, section: &AnalogSection, h: f64) {
        let wp = omega(section.prewarp);
        let c = wp / (0.5 * wp * h).tan();
        // p(s) = p2 s² + p1 s + p0 with s = c (1 − z⁻¹)/(1 + z⁻¹), times (1 + z⁻¹)²:
        // (p2 c² + p1 c + p0) + 2 (p0 − p2 c²) z⁻¹ + (p2 c² − p1 c + p0) z⁻².
        let map = |[p2, p1, p0]: [f64; 3]| {
            let (q2, q1) = (p2 * c * c, p1 * c);
            [q2 + q1 + p0, 2.0 * (p0 - q2), q2 - q1 + p0]
        };
        let (n, d) = (map(section.numerator), map(section.denominator));
        self.b = [n[0] / d[0], n[1] / d[0], n[2] / d[0]];
        self.a = [d[1] / d[0], d[2] / d[0]];
    }

    fn step(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.state[0];
        self.state[0] = self.b[1] * x - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// The Wk weighting at a fixed sample step. A plain value; starts at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WkFilter {
    step: f64,
    sections: [Biquad; 4],
}

impl WkFilter {
    /// The filter for samples `step` [s] apart (> 0; fs = 1/step should be ≥ 1 kHz).
    pub fn new(step: f64) -> Self {
        let mut filter = Self {
            step,
            sections: [Biquad::default(); 4],
        };
        filter.set_step(step);
        filter
    }

    pub fn step(&self) -> f64 {
        self.step
    }

    /// Re-designs the coefficients for another sample step; the filter state is kept.
    pub fn set_step(&mut self, step: f64) {
        self.step = step;
        for (biquad, section) in self.sections.iter_mut().zip(analog_sections()) {
            biquad.design(&section, step);
        }
    }

    /// Filters the next sample.
    pub fn filter(&mut self, x: f64) -> f64 {
        self.sections.iter_mut().fold(x, |v, s| s.step(v))
    }

    /// The filter state (two numbers per section), for serialisation.
    pub fn state(&self) -> [f64; 8] {
        std::array::from_fn(|i| self.sections[i / 2].state[i % 2])
    }

    pub fn set_state(&mut self, state: [f64; 8]) {
        for (i, value) in state.into_iter().enumerate() {
            self.sections[i / 2].state[i % 2] = value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    /// The check values of |Wk|, the ISO 2631-1 table.
    const CHECK: [(f64, f64); 11] = [
        (0.5, 0.418),
        (1.0, 0.482),
        (2.0, 0.531),
        (4.0, 0.967),
        (5.0, 1.039),
        (6.3, 1.054),
        (8.0, 1.036),
        (10.0, 0.988),
        (16.0, 0.769),
        (31.5, 0.405),
        (80.0, 0.132),
    ];

    /// |H(e^{jωh})| of the cascade, from its coefficients.
    fn discrete_gain(filter: &WkFilter, f: f64) -> f64 {
        let z1 = Complex::from_polar(1.0, -omega(f) * filter.step);
        let z2 = z1 * z1;
        filter
            .sections
            .iter()
            .map(|s| (z2 * s.b[2] + z1 * s.b[1] + s.b[0]) / (z2 * s.a[1] + z1 * s.a[0] + 1.0))
            .product::<Complex<f64>>()
            .norm()
    }

    #[test]
    fn the_discrete_response_meets_the_check_values_within_one_percent() {
        for fs in [1000.0, 2000.0, 10_000.0] {
            let filter = WkFilter::new(1.0 / fs);
            for (f, expected) in CHECK {
                let gain = discrete_gain(&filter, f);
                let error = gain / expected - 1.0;
                eprintln!(
                    "fs {fs} Hz, {f} Hz: |Wk| {gain:.4}, table {expected}, {:+.2} %",
                    100.0 * error
                );
                assert!(error.abs() < 0.01, "fs {fs}, {f} Hz: {gain} vs {expected}");
            }
        }
    }

    #[test]
    fn simulated_sines_come_out_with_the_check_gains() {
        let h = 1e-3;
        for (f, expected) in CHECK {
            let mut filter = WkFilter::new(h);
            // Settle for 40 s (the 0.4 Hz high-pass decays with τ ≈ 0.56 s), then measure the
            // RMS over a whole number of periods.
            let periods = (20.0 * f).ceil();
            let settle = (40.0 / h) as usize;
            let measured = (periods / f / h).round() as usize;
            let mut sum = 0.0;
            for k in 0..settle + measured {
                let y = filter.filter((omega(f) * k as f64 * h).sin());
                if k >= settle {
                    sum += y * y;
                }
            }
            let gain = (2.0 * sum / measured as f64).sqrt();
            assert!(
                (gain / expected - 1.0).abs() < 0.01,
                "{f} Hz: simulated gain {gain}, table {expected}"
            );
        }
    }

    #[test]
    fn the_weighting_is_band_limited() {
        let filter = WkFilter::new(1e-3);
        // DC is blocked by the high-pass, Nyquist by the bilinear low-pass.
        assert!(discrete_gain(&filter, 1e-4) < 1e-6);
        assert!(discrete_gain(&filter, 499.999) < 1e-6);
    }

    #[test]
    fn a_new_step_redesigns_the_coefficients() {
        let mut filter = WkFilter::new(1e-3);
        filter.set_step(5e-4);
        assert_eq!(filter, WkFilter::new(5e-4));
    }
}
