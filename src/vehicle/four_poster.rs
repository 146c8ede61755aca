//! Road signals of a four-poster rig: the height, rate and curvature of the four wheel posts
//! (FL, FR, RL, RR) as functions of the time since the start of the run.
//!
//! - [`RoadType::WhiteNoise`]: the filtered white noise of "Optimization of mechatronic systems:
//!   application to a modern car equipped with a semi-active suspension", independent per wheel
//!   ([`super::white_noise_road`]).
//! - [`RoadType::Iso8608`]: a road of an ISO 8608 class driven at constant speed, by harmonic
//!   superposition ([`super::road`]); the left and right tracks are independent, and each
//!   rear wheel sees its front wheel's track delayed by wheelbase / speed.

use super::iso8608::{self, N_MAX, N_MIN, WAVINESS};
use super::random::Pcg32;
use super::road::{HarmonicRoad, Iso8608};
use super::white_noise_road::{WhiteNoiseRoad, WhiteNoiseSpec};
use std::sync::Arc;

/// Which road the rig plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadType {
    WhiteNoise,
    Iso8608,
}

impl RoadType {
    /// The FMUs' Integer `road_type`: 0 white noise, 1 ISO 8608.
    pub fn index(self) -> i32 {
        match self {
            RoadType::WhiteNoise => 0,
            RoadType::Iso8608 => 1,
        }
    }

    /// From the FMUs' Integer `road_type` (their descriptions bound it to 0..1).
    pub fn from_index(index: i32) -> Self {
        if index == 0 {
            RoadType::WhiteNoise
        } else {
            RoadType::Iso8608
        }
    }
}

/// Everything a four-poster road is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FourPosterSpec {
    pub road_type: RoadType,
    /// ISO 8608 class 0..7 = A..H: the ISO road's roughness, and the white noise's when unscaled.
    pub class: i32,
    /// Vehicle speed [m/s].
    pub speed: f64,
    pub seed: u64,
    /// White noise: largest |z| of the four wheels [m], 0 = unscaled.
    pub amplitude: f64,
    /// Distance front to rear axle [m] (the ISO road's rear delay).
    pub wheelbase: f64,
    /// White noise: length of the run [s].
    pub duration: f64,
    /// White noise: sample interval of the noise [s].
    pub noise_interval: f64,
    /// White noise: −3 dB frequency of the rig low-pass [Hz].
    pub rig_cutoff: f64,
    /// ISO road: number of harmonics per track.
    pub harmonics: usize,
}

impl FourPosterSpec {
    /// The comfort runs of the paper: white noise, 12 s, max |z| = 4.2 cm, class C at 20 m/s,
    /// the project's sedan (wheelbase 2.843 m).
    pub const PAPER: FourPosterSpec = FourPosterSpec {
        road_type: RoadType::WhiteNoise,
        class: 2,
        speed: 20.0,
        seed: 1,
        amplitude: 0.042,
        wheelbase: 2.843,
        duration: 12.0,
        noise_interval: 1e-3,
        rig_cutoff: 20.0,
        harmonics: 1000,
    };
}

/// The two tracks of an ISO road.
#[derive(Clone, Debug)]
pub struct IsoTracks {
    left: Arc<HarmonicRoad>,
    right: Arc<HarmonicRoad>,
    /// wheelbase / speed [s].
    delay: f64,
}

/// A four-poster road, generated once. Clones share the data.
#[derive(Clone, Debug)]
pub enum FourPosterRoad {
    WhiteNoise(WhiteNoiseRoad),
    Iso(IsoTracks),
}

impl FourPosterRoad {
    pub fn new(spec: &FourPosterSpec) -> Result<Self, String> {
        let gd0 = iso8608::class_gd0(spec.class)
            .ok_or_else(|| format!("road class {} is not one of 0..7 (A..H)", spec.class))?;
        if !(spec.speed.is_finite() && spec.speed > 0.0) {
            return Err(format!("speed {} m/s must be positive", spec.speed));
        }
        match spec.road_type {
            RoadType::WhiteNoise => WhiteNoiseRoad::generate(&WhiteNoiseSpec {
                gd0,
                speed: spec.speed,
                interval: spec.noise_interval,
                rig_cutoff: spec.rig_cutoff,
                duration: spec.duration,
                amplitude: spec.amplitude,
                seed: spec.seed,
            })
            .map(Self::WhiteNoise),
            RoadType::Iso8608 => {
                if !(spec.wheelbase.is_finite() && spec.wheelbase >= 0.0) {
                    return Err(format!("wheelbase {} m must be >= 0", spec.wheelbase));
                }
                if spec.harmonics == 0 {
                    return Err("an ISO road needs at least one harmonic".to_string());
                }
                let track = |stream: u64| {
                    Arc::new(HarmonicRoad::iso8608(&Iso8608 {
                        gd0,
                        waviness: WAVINESS,
                        speed: spec.speed,
                        n_min: N_MIN,
                        n_max: N_MAX,
                        harmonics: spec.harmonics,
                        seed: Pcg32::new(spec.seed, stream).next_u64(),
                        fade_in: 1.0,
                    }))
                };
                Ok(Self::Iso(IsoTracks {
                    left: track(4),
                    right: track(5),
                    delay: spec.wheelbase / spec.speed,
                }))
            }
        }
    }

    /// (z, z', z'') of the posts FL, FR, RL, RR at `t` [s] after the start of the run.
    pub fn eval(&self, t: f64) -> [[f64; 3]; 4] {
        match self {
            Self::WhiteNoise(road) => road.eval(t),
            Self::Iso(_) => std::array::from_fn(|post| self.eval_post(post, t)),
        }
    }

    /// (z, z', z'') of post `post` (0..4: FL, FR, RL, RR) at `t` [s] after the start of the run.
    pub fn eval_post(&self, post: usize, t: f64) -> [f64; 3] {
        match self {
            Self::WhiteNoise(road) => road.eval_wheel(post, t),
            Self::Iso(tracks) => {
                let track = if post.is_multiple_of(2) {
                    &tracks.left
                } else {
                    &tracks.right
                };
                let delay = if post < 2 { 0.0 } else { tracks.delay };
                track.eval(t - delay)
            }
        }
    }
}

/// One post of a four-poster road as a signal of the run's time: the road at the time since
/// `start` (an input of the car that follows it sees the road exactly at every RK stage).
#[derive(Clone, Debug)]
pub struct RoadPost {
    pub road: Arc<FourPosterRoad>,
    pub post: usize,
    /// The run's start time [s].
    pub start: f64,
}

impl crate::mbs::TimeSignal for RoadPost {
    fn eval(&self, t: f64) -> [f64; 3] {
        self.road.eval_post(self.post, t - self.start)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iso(class: i32, seed: u64) -> FourPosterSpec {
        FourPosterSpec {
            road_type: RoadType::Iso8608,
            class,
            seed,
            ..FourPosterSpec::PAPER
        }
    }

    #[test]
    fn the_iso_road_has_the_rms_of_its_class_psd() {
        // σ² = ∫ G_d(n0) (n/n0)⁻² dn over 0.011..2.83 = G_d(n0) n0² (1/0.011 − 1/2.83), class C.
        let expected = (256e-6f64 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83)).sqrt();
        let road = FourPosterRoad::new(&iso(2, 3)).unwrap();
        // 1000 s after the fade-in, every 125 ms: the harmonics (0.056 Hz apart) average out.
        let n = 8000;
        let (mut left, mut right) = (0.0, 0.0);
        for k in 0..n {
            let z = road.eval(2.0 + k as f64 * 0.125);
            left += z[0][0] * z[0][0];
            right += z[1][0] * z[1][0];
        }
        for (track, sum) in [("left", left), ("right", right)] {
            let rms = (sum / n as f64).sqrt();
            eprintln!("{track}: RMS {rms:.5} m, PSD integral {expected:.5} m");
            // 1000 harmonics: the midpoint rule is 0.3 % low for n⁻², the finite run adds ~0.5 %.
            assert!(
                (rms / expected - 1.0).abs() < 0.02,
                "{track}: RMS {rms}, PSD integral {expected}"
            );
        }
    }

    #[test]
    fn the_class_scales_the_road_by_the_root_of_its_psd() {
        // Class F has 4³ = 64 times the PSD of class C: the same phases, 8 times the heights.
        let (c, f) = (
            FourPosterRoad::new(&iso(2, 5)).unwrap(),
            FourPosterRoad::new(&iso(5, 5)).unwrap(),
        );
        for k in 0..50 {
            let t = 0.37 * k as f64;
            let (zc, zf) = (c.eval(t), f.eval(t));
            for j in 0..4 {
                assert!((zf[j][0] - 8.0 * zc[j][0]).abs() < 1e-12, "t {t}, post {j}");
            }
        }
    }

    #[test]
    fn the_rear_wheels_follow_the_front_delayed_by_wheelbase_over_speed() {
        let road = FourPosterRoad::new(&iso(2, 1)).unwrap();
        let delay = 2.843 / 20.0;
        // Exact up to the rounding of t + delay − delay (a few ulp of the phase).
        for k in 0..200 {
            let t = 0.05 * k as f64;
            let (front, rear) = (road.eval(t), road.eval(t + delay));
            for (f, r) in [(front[0], rear[2]), (front[1], rear[3])] {
                for d in 0..3 {
                    assert!(
                        (f[d] - r[d]).abs() <= 1e-9 * (1.0 + f[d].abs()),
                        "t {t}: front {f:?}, rear {r:?}"
                    );
                }
            }
        }
        // Before the front road reaches them the rear posts are flat.
        assert_eq!(road.eval(delay * 0.999)[2][0], 0.0);
    }

    #[test]
    fn left_and_right_tracks_are_independent() {
        // Two tracks on one frequency grid with independent uniform phases: their time-averaged
        // correlation is ρ = Σ w_k cos(φ_k − ψ_k), w_k = G_d(n_k) / Σ G_d(n_j), so over seeds
        // E[ρ] = 0 and E[ρ²] = ½ Σ w_k² (grid: the midpoints of 200 equal bands).
        let harmonics = 200;
        let dn = (2.83 - 0.011) / harmonics as f64;
        let g: Vec<f64> = (0..harmonics)
            .map(|k| (0.011 + (k as f64 + 0.5) * dn).powi(-2))
            .collect();
        let total: f64 = g.iter().sum();
        let expected_rho2 = 0.5 * g.iter().map(|x| (x / total).powi(2)).sum::<f64>();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let seeds = 30;
        let rhos: Vec<f64> = (0..seeds)
            .map(|seed| {
                let spec = FourPosterSpec {
                    harmonics,
                    ..iso(2, 100 + seed)
                };
                let road = FourPosterRoad::new(&spec).unwrap();
                // 125 s: far longer than the 3.5 s beat of neighbouring harmonics.
                let (l, r): (Vec<f64>, Vec<f64>) = (0..2000)
                    .map(|k| {
                        let z = road.eval(2.0 + k as f64 * 0.0625);
                        (z[0][0], z[1][0])
                    })
                    .unzip();
                dot(&l, &r) / (dot(&l, &l) * dot(&r, &r)).sqrt()
            })
            .collect();
        let mean = rhos.iter().sum::<f64>() / seeds as f64;
        let mean_sq = rhos.iter().map(|r| r * r).sum::<f64>() / seeds as f64;
        // Standard errors over 30 seeds: √(E[ρ²]/30) for the mean, about E[ρ²] √(2/30) for ρ².
        let sigma = (expected_rho2 / seeds as f64).sqrt();
        assert!(
            mean.abs() < 4.0 * sigma,
            "mean correlation {mean}, σ {sigma}"
        );
        assert!(
            mean_sq > 0.4 * expected_rho2 && mean_sq < 2.0 * expected_rho2,
            "E[ρ²] {mean_sq}, expected {expected_rho2}"
        );
    }

    #[test]
    fn a_seed_gives_one_road_for_either_type() {
        for road_type in [RoadType::WhiteNoise, RoadType::Iso8608] {
            let spec = FourPosterSpec {
                road_type,
                ..FourPosterSpec::PAPER
            };
            let (a, b) = (
                FourPosterRoad::new(&spec).unwrap(),
                FourPosterRoad::new(&spec).unwrap(),
            );
            let c = FourPosterRoad::new(&FourPosterSpec { seed: 2, ..spec }).unwrap();
            for k in 0..500 {
                let t = 0.0231 * k as f64;
                assert_eq!(a.eval(t), b.eval(t));
            }
            assert_ne!(a.eval(5.0), c.eval(5.0));
        }
    }

    #[test]
    fn bad_specifications_are_refused() {
        for spec in [
            FourPosterSpec {
                class: 8,
                ..FourPosterSpec::PAPER
            },
            FourPosterSpec {
                speed: 0.0,
                ..iso(2, 1)
            },
            FourPosterSpec {
                harmonics: 0,
                ..iso(2, 1)
            },
        ] {
            assert!(FourPosterRoad::new(&spec).is_err(), "{spec:?}");
        }
    }
}
