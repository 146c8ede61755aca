//! ISO 8608 random road profile by harmonic superposition, seeded and reproducible.
use std::f64::consts::PI;

/// Road height z(t) = s(t) Σ A_k sin(ω_k t + φ_k) seen by a vehicle at constant speed, with a
/// half-cosine fade-in s(t) over `fade_in` seconds so the run starts from a flat road.
///
/// The frequencies are equally spaced, ω_k = ω₀ + k Δω, so with c_k = A_k e^{iφ_k} and
/// r = e^{iΔω t} the sum is Im(e^{iω₀ t} Σ c_k r^k): a polynomial in r, evaluated by Horner's
/// rule in complex arithmetic (two `sin_cos` per evaluation instead of one per harmonic; the car
/// evaluates its four posts at every RK stage). z' and z'' are the same polynomials with
/// c_k ω_k and c_k ω_k².
#[derive(Debug, Clone)]
pub struct HarmonicRoad {
    /// ω₀ and Δω [rad/s].
    omega0: f64,
    d_omega: f64,
    /// Per harmonic k: (re, im) of c_k, c_k ω_k and c_k ω_k².
    coefficients: Vec<[f64; 6]>,
    fade_in: f64,
}

/// Parameters of an ISO 8608 road.
#[derive(Debug, Clone, Copy)]
pub struct Iso8608 {
    /// Displacement PSD Gd(n0) [m³]; class C: 256e-6.
    pub gd0: f64,
    /// Waviness w (2 in ISO 8608).
    pub waviness: f64,
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// Spatial frequency band [cycles/m].
    pub n_min: f64,
    pub n_max: f64,
    pub harmonics: usize,
    pub seed: u64,
    pub fade_in: f64,
}

impl Iso8608 {
    /// Class C at `speed`, band 0.011..2.83 cycles/m, 200 harmonics, 1 s fade-in.
    pub fn class_c(speed: f64, seed: u64) -> Self {
        Self {
            gd0: 256e-6,
            waviness: 2.0,
            speed,
            n_min: 0.011,
            n_max: 2.83,
            harmonics: 200,
            seed,
            fade_in: 1.0,
        }
    }
}

/// SplitMix64: tiny, well-mixed, reproducible across platforms (no extra crate for a phase generator).
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl HarmonicRoad {
    pub fn iso8608(p: &Iso8608) -> Self {
        const N0: f64 = 0.1;
        let count = p.harmonics.max(1);
        let dn = (p.n_max - p.n_min) / count as f64;
        let mut rng = p.seed;
        let omega = |k: f64| 2.0 * PI * (p.n_min + (k + 0.5) * dn) * p.speed;
        let coefficients = (0..count)
            .map(|k| {
                let n = p.n_min + (k as f64 + 0.5) * dn;
                let gd = p.gd0 * (n / N0).powf(-p.waviness);
                let amplitude = (2.0 * gd * dn).sqrt();
                let phase = 2.0 * PI * (splitmix64(&mut rng) >> 11) as f64 / (1u64 << 53) as f64;
                let w = omega(k as f64);
                let (s, c) = phase.sin_cos();
                let (re, im) = (amplitude * c, amplitude * s);
                [re, im, re * w, im * w, re * w * w, im * w * w]
            })
            .collect();
        Self {
            omega0: omega(0.0),
            d_omega: omega(1.0) - omega(0.0),
            coefficients,
            fade_in: p.fade_in,
        }
    }

    /// (z, z', z'') at time t.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let (sr, cr) = (self.d_omega * t).sin_cos();
        let mut sum = [0.0; 6];
        for c in self.coefficients.iter().rev() {
            for j in (0..6).step_by(2) {
                let (re, im) = (sum[j], sum[j + 1]);
                sum[j] = re * cr - im * sr + c[j];
                sum[j + 1] = re * sr + im * cr + c[j + 1];
            }
        }
        let (s0, c0) = (self.omega0 * t).sin_cos();
        let im = |j: usize| sum[j] * s0 + sum[j + 1] * c0;
        let re = |j: usize| sum[j] * c0 - sum[j + 1] * s0;
        let (z, dz, ddz) = (im(0), re(2), -im(4));
        let [f, df, ddf] = self.fade(t);
        [f * z, df * z + f * dz, ddf * z + 2.0 * df * dz + f * ddz]
    }

    fn fade(&self, t: f64) -> [f64; 3] {
        if self.fade_in <= 0.0 || t >= self.fade_in {
            return [1.0, 0.0, 0.0];
        }
        if t <= 0.0 {
            return [0.0, 0.0, 0.0];
        }
        let w = PI / self.fade_in;
        let (s, c) = (w * t).sin_cos();
        [0.5 * (1.0 - c), 0.5 * w * s, 0.5 * w * w * c]
    }
}

impl crate::mbs::TimeSignal for HarmonicRoad {
    fn eval(&self, t: f64) -> [f64; 3] {
        HarmonicRoad::eval(self, t)
    }
}

fn default_gd0() -> f64 {
    256e-6
}
fn default_fade_in() -> f64 {
    1.0
}

/// The file entry of signal type `iso8608`.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Iso8608Spec {
    #[serde(rename = "type")]
    _kind: String,
    speed: f64,
    seed: u64,
    #[serde(default = "default_gd0")]
    gd0: f64,
    #[serde(default = "default_fade_in")]
    fade_in: f64,
}

/// The factory of signal type `iso8608` (an ISO 8608 road by harmonic superposition).
pub fn build_signal(
    spec: &crate::mbs::file::ExtensionSpec,
    path: &str,
) -> Result<std::sync::Arc<dyn crate::mbs::TimeSignal>, crate::mbs::file::FileError> {
    let s: Iso8608Spec = spec.parse(path)?;
    for (key, value) in [("speed", s.speed), ("gd0", s.gd0)] {
        crate::mbs::file::build::check_positive(format!("{path}.{key}"), value)?;
    }
    let p = Iso8608 {
        gd0: s.gd0,
        fade_in: s.fade_in,
        ..Iso8608::class_c(s.speed, s.seed)
    };
    Ok(std::sync::Arc::new(HarmonicRoad::iso8608(&p)))
}

/// A file signal entry of type `iso8608` (class C unless `gd0` says otherwise).
pub fn iso8608_entry(
    speed: f64,
    seed: u64,
    gd0: f64,
    fade_in: f64,
) -> crate::mbs::file::SignalEntry {
    let mut fields = serde_json::Map::new();
    fields.insert("speed".into(), speed.into());
    fields.insert("seed".into(), seed.into());
    fields.insert("gd0".into(), gd0.into());
    fields.insert("fade_in".into(), fade_in.into());
    crate::mbs::file::SignalEntry::Extension(crate::mbs::file::ExtensionSpec {
        kind: "iso8608".to_string(),
        name: String::new(),
        fields,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The road's definition summed harmonic by harmonic: z = s Σ A_k sin(ω_k t + φ_k).
    fn direct(p: &Iso8608, t: f64) -> [f64; 3] {
        let dn = (p.n_max - p.n_min) / p.harmonics as f64;
        let mut rng = p.seed;
        let (mut z, mut dz, mut ddz) = (0.0, 0.0, 0.0);
        for k in 0..p.harmonics {
            let n = p.n_min + (k as f64 + 0.5) * dn;
            let a = (2.0 * p.gd0 * (n / 0.1).powf(-p.waviness) * dn).sqrt();
            let phase = 2.0 * PI * (splitmix64(&mut rng) >> 11) as f64 / (1u64 << 53) as f64;
            let w = 2.0 * PI * n * p.speed;
            let (s, c) = (w * t + phase).sin_cos();
            z += a * s;
            dz += a * w * c;
            ddz -= a * w * w * s;
        }
        [z, dz, ddz]
    }

    #[test]
    fn horner_evaluation_equals_the_harmonic_sum() {
        let p = Iso8608 {
            harmonics: 1000,
            fade_in: 0.0,
            ..Iso8608::class_c(20.0, 7)
        };
        let road = HarmonicRoad::iso8608(&p);
        for t in [0.0, 0.37, 3.0001, 11.9995, 250.0, 3600.0] {
            let (fast, exact) = (road.eval(t), direct(&p, t));
            let scale = [0.02, 2.0, 2000.0];
            for i in 0..3 {
                let tol = 1e-11 * scale[i] * (1.0 + t / 100.0);
                assert!(
                    (fast[i] - exact[i]).abs() < tol,
                    "derivative {i} at t = {t}: {} vs {}",
                    fast[i],
                    exact[i]
                );
            }
        }
    }
}
