//! ISO 8608 random road profile by harmonic superposition, seeded and reproducible.
use std::f64::consts::PI;

/// Road height z(t) = s(t) Σ A_k sin(ω_k t + φ_k) seen by a vehicle at constant speed, with a
/// half-cosine fade-in s(t) over `fade_in` seconds so the run starts from a flat road.
#[derive(Debug, Clone)]
pub struct HarmonicRoad {
    amplitudes: Vec<f64>,
    /// Temporal circular frequencies ω_k = 2π n_k v.
    omegas: Vec<f64>,
    phases: Vec<f64>,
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
        let mut road = Self {
            amplitudes: Vec::new(),
            omegas: Vec::new(),
            phases: Vec::new(),
            fade_in: p.fade_in,
        };
        for k in 0..count {
            let n = p.n_min + (k as f64 + 0.5) * dn;
            let gd = p.gd0 * (n / N0).powf(-p.waviness);
            road.amplitudes.push((2.0 * gd * dn).sqrt());
            road.omegas.push(2.0 * PI * n * p.speed);
            road.phases
                .push(2.0 * PI * (splitmix64(&mut rng) >> 11) as f64 / (1u64 << 53) as f64);
        }
        road
    }

    /// (z, z', z'') at time t.
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let (mut z, mut dz, mut ddz) = (0.0, 0.0, 0.0);
        for ((a, w), p) in self.amplitudes.iter().zip(&self.omegas).zip(&self.phases) {
            let (s, c) = (w * t + p).sin_cos();
            z += a * s;
            dz += a * w * c;
            ddz -= a * w * w * s;
        }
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
