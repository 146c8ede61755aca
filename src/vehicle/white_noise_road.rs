//! The filtered white-noise road of "Optimization of mechatronic systems: application to a
//! modern car equipped with a semi-active suspension" (section 7.1: a stochastic profile,
//! different for each wheel, "whose amplitude does not exceed 4.2 cm"), as a four-poster signal.
//!
//! 1. The usual first-order road model driven by white noise:
//!    u' = −a u + b w, w of unit intensity, a = 2π n_min v, b = π n0 √(2 G_d(n0) v), sampled
//!    at a fixed interval Δt with its exact discretisation
//!    u_{k+1} = e^{−aΔt} u_k + b √((1 − e^{−2aΔt})/(2a)) ξ_k, ξ_k ~ N(0, 1), from u_0 = 0.
//!    Its stationary variance is b²/(2a); above the corner a its one-sided PSD 2b²/(a² + ω²)
//!    equals the ISO 8608 spectrum G_d(n0) n0² v / f² of the class (b as written here; the
//!    often quoted b = 2π n0 √(G_d(n0) v) gives twice that PSD).
//! 2. The rig: a critically damped second-order low-pass ω_r²/(s + ω_r)², −3 dB at the rig
//!    cut-off, driven by the samples held over each interval. Its exact solution between
//!    samples, z = u_k + (e + c τ) e^{−ω_r τ} with e = z_k − u_k, c = z'_k + ω_r e, gives a road
//!    height and rate that are continuous everywhere (C¹; the curvature steps at the samples)
//!    and a closed-form extremum per interval (z' vanishes once at most).
//! 3. Scaling: every wheel is multiplied by one factor so that the largest |z| of the four
//!    over the whole signal equals the requested amplitude (0: no scaling).
//!
//! The signal starts flat and at rest at t = 0; after the run the last sample is held, so the
//! road settles to a constant height. Generated once; evaluation is a lookup and a few
//! exponentials, without allocation.

use super::iso8608::{N_MIN, N0};
use super::random::Pcg32;
use std::f64::consts::PI;
use std::sync::Arc;

/// The first-order road model u' = −a u + b w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstOrderRoad {
    /// a [1/s].
    pub corner: f64,
    /// b [m/√s].
    pub intensity: f64,
}

impl FirstOrderRoad {
    /// The model of an ISO 8608 road of displacement PSD `gd0` = G_d(n0) [m³] at `speed` [m/s].
    pub fn iso8608(gd0: f64, speed: f64) -> Self {
        Self {
            corner: 2.0 * PI * N_MIN * speed,
            intensity: PI * N0 * (2.0 * gd0 * speed).sqrt(),
        }
    }

    /// The stationary variance b²/(2a) [m²].
    pub fn variance(&self) -> f64 {
        self.intensity * self.intensity / (2.0 * self.corner)
    }

    /// `count` samples at interval `dt` from u_0 = 0, exactly discretised.
    pub fn samples(&self, rng: &mut Pcg32, dt: f64, count: usize) -> Vec<f64> {
        let decay = (-self.corner * dt).exp();
        let spread =
            self.intensity * (-(-2.0 * self.corner * dt).exp_m1() / (2.0 * self.corner)).sqrt();
        let mut u = 0.0;
        (0..count)
            .map(|_| {
                let sample = u;
                u = decay * u + spread * rng.normal();
                sample
            })
            .collect()
    }
}

/// The rig filter's state at a sample and the input held after it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Node {
    input: f64,
    z: f64,
    dz: f64,
}

/// The critically damped rig low-pass ω²/(s + ω)².
#[derive(Clone, Copy, Debug, PartialEq)]
struct RigFilter {
    omega: f64,
}

impl RigFilter {
    /// −3 dB at `cutoff` [Hz]: |H|² = 1/(1 + (f/f_ω)²)² = 1/2 at f = f_ω √(√2 − 1).
    fn with_cutoff(cutoff: f64) -> Self {
        Self {
            omega: 2.0 * PI * cutoff / (2f64.sqrt() - 1.0).sqrt(),
        }
    }

    /// (z, z', z'') at τ after the node.
    fn eval(&self, node: &Node, tau: f64) -> [f64; 3] {
        let w = self.omega;
        let e = node.z - node.input;
        let c = node.dz + w * e;
        let decay = (-w * tau).exp();
        [
            node.input + (e + c * tau) * decay,
            (node.dz - w * c * tau) * decay,
            (-w * (c + node.dz) + w * w * c * tau) * decay,
        ]
    }

    /// The node `dt` later, with the same input held.
    fn advance(&self, node: &Node, dt: f64, next_input: f64) -> Node {
        let [z, dz, _] = self.eval(node, dt);
        Node {
            input: next_input,
            z,
            dz,
        }
    }

    /// max |z| over τ in [0, span] (span may be infinite).
    fn peak(&self, node: &Node, span: f64) -> f64 {
        let w = self.omega;
        let c = node.dz + w * (node.z - node.input);
        let mut peak = node.z.abs();
        // z' = (z'_k − ω c τ) e^{−ωτ} vanishes once, at τ = z'_k / (ω c).
        if c != 0.0 {
            let tau = node.dz / (w * c);
            if tau > 0.0 && tau < span {
                peak = peak.max(self.eval(node, tau)[0].abs());
            }
        }
        if span.is_infinite() {
            peak = peak.max(node.input.abs());
        }
        peak
    }
}

/// What a white-noise road is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WhiteNoiseSpec {
    /// G_d(n0) of the first-order model [m³] (matters only without scaling).
    pub gd0: f64,
    /// Vehicle speed the road is seen at [m/s].
    pub speed: f64,
    /// Sample interval Δt of the white noise [s].
    pub interval: f64,
    /// −3 dB frequency of the rig low-pass [Hz].
    pub rig_cutoff: f64,
    /// Length of the run [s].
    pub duration: f64,
    /// Largest |z| of the four wheels after scaling [m]; 0: not scaled.
    pub amplitude: f64,
    pub seed: u64,
}

impl WhiteNoiseSpec {
    /// More samples than this per wheel are refused (24 MB of road data).
    pub const MAX_SAMPLES: usize = 1_000_000;

    fn check(&self) -> Result<usize, String> {
        let positive = [
            ("speed", self.speed),
            ("noise interval", self.interval),
            ("rig cut-off", self.rig_cutoff),
            ("run length", self.duration),
            ("G_d(n0)", self.gd0),
        ];
        if let Some((name, value)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(format!("the road's {name} must be positive, not {value}"));
        }
        if !(self.amplitude.is_finite() && self.amplitude >= 0.0) {
            return Err(format!("road amplitude {} must be >= 0", self.amplitude));
        }
        let intervals = (self.duration / self.interval).ceil();
        if intervals > Self::MAX_SAMPLES as f64 {
            return Err(format!(
                "a run of {} s at noise interval {} s needs {intervals} samples per wheel, more than {}",
                self.duration,
                self.interval,
                Self::MAX_SAMPLES
            ));
        }
        Ok((intervals as usize).max(1))
    }
}

/// Four independent filtered white-noise road signals (FL, FR, RL, RR). Clones share the data.
#[derive(Clone, Debug)]
pub struct WhiteNoiseRoad {
    interval: f64,
    filter: RigFilter,
    /// Node k of every wheel at t = k Δt; the last one is held after the run.
    nodes: Arc<[[Node; 4]]>,
}

impl WhiteNoiseRoad {
    /// Generates the four signals; wheel j draws from stream j of the seed.
    pub fn generate(spec: &WhiteNoiseSpec) -> Result<Self, String> {
        let intervals = spec.check()?;
        let model = FirstOrderRoad::iso8608(spec.gd0, spec.speed);
        let filter = RigFilter::with_cutoff(spec.rig_cutoff);
        let tracks: [Vec<Node>; 4] = std::array::from_fn(|wheel| {
            let mut rng = Pcg32::new(spec.seed, wheel as u64);
            let mut node = Node::default();
            let inputs = model.samples(&mut rng, spec.interval, intervals + 1);
            inputs
                .iter()
                .enumerate()
                .map(|(k, &input)| {
                    if k > 0 {
                        node = filter.advance(&node, spec.interval, input);
                    }
                    node
                })
                .collect()
        });
        let mut nodes: Vec<[Node; 4]> = (0..=intervals)
            .map(|k| std::array::from_fn(|wheel| tracks[wheel][k]))
            .collect();
        if spec.amplitude > 0.0 {
            let peak = peak_of(&filter, spec.interval, &nodes);
            if peak > 0.0 {
                let scale = spec.amplitude / peak;
                for node in nodes.iter_mut().flatten() {
                    *node = Node {
                        input: node.input * scale,
                        z: node.z * scale,
                        dz: node.dz * scale,
                    };
                }
            }
        }
        Ok(Self {
            interval: spec.interval,
            filter,
            nodes: Arc::from(nodes),
        })
    }

    /// The largest |z| of the four wheels over all time [m] (exact: per interval in closed form).
    pub fn peak(&self) -> f64 {
        peak_of(&self.filter, self.interval, &self.nodes)
    }

    /// (z, z', z'') of each wheel at `t` [s] from the start of the run.
    pub fn eval(&self, t: f64) -> [[f64; 3]; 4] {
        let (k, tau) = self.interval_of(t);
        let wheels = &self.nodes[k];
        std::array::from_fn(|j| self.filter.eval(&wheels[j], tau))
    }

    /// (z, z', z'') of wheel `wheel` (0..4) at `t` [s] from the start of the run. z and z' are
    /// continuous at the nodes, so a time one rounding error early or late moves them by a
    /// rounding error only (z'' steps there).
    pub fn eval_wheel(&self, wheel: usize, t: f64) -> [f64; 3] {
        let (k, tau) = self.interval_of(t);
        self.filter.eval(&self.nodes[k][wheel], tau)
    }

    /// The noise interval that holds `t` (the last one after the run) and the time into it.
    fn interval_of(&self, t: f64) -> (usize, f64) {
        let last = self.nodes.len() - 1;
        let t = t.max(0.0);
        let k = ((t / self.interval).floor() as usize).min(last);
        (k, t - k as f64 * self.interval)
    }
}

/// max |z| over every interval of every wheel; the last node is held for ever.
fn peak_of(filter: &RigFilter, interval: f64, nodes: &[[Node; 4]]) -> f64 {
    let last = nodes.len() - 1;
    nodes
        .iter()
        .enumerate()
        .flat_map(|(k, wheels)| {
            let span = if k == last { f64::INFINITY } else { interval };
            wheels.iter().map(move |node| filter.peak(node, span))
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests;
