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
//! road settles to a constant height.
//!
//! Generated a chunk of [`CHUNK`] samples at a time, as time reaches it, from a checkpoint of
//! the four wheels' generators (random stream, first-order state, rig node) at the chunk's
//! first sample, into a buffer allocated with the road: memory and the cost of building the
//! road do not grow with the run, and evaluation allocates nothing. The checkpoints of chunks
//! not yet reached are recorded as the generator passes them; a chunk reached again (a
//! restored FMU state, an RK stage before the chunk boundary) is generated again from its
//! checkpoint, bitwise the same. Only the scaling needs the whole run: it is one pass at
//! generation that keeps no samples (and records every checkpoint on the way).

use super::iso8608::{N_MIN, N0};
use super::random::Pcg32;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex, MutexGuard};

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

    /// The exact discretisation at interval `dt`: u_{k+1} = decay u_k + spread ξ_k.
    fn discretised(&self, dt: f64) -> Discretised {
        Discretised {
            decay: (-self.corner * dt).exp(),
            spread: self.intensity
                * (-(-2.0 * self.corner * dt).exp_m1() / (2.0 * self.corner)).sqrt(),
        }
    }

    /// `count` samples at interval `dt` from u_0 = 0, exactly discretised.
    pub fn samples(&self, rng: &mut Pcg32, dt: f64, count: usize) -> Vec<f64> {
        let step = self.discretised(dt);
        let mut u = 0.0;
        (0..count)
            .map(|_| {
                let sample = u;
                u = step.next(u, rng);
                sample
            })
            .collect()
    }
}

/// u_{k+1} = decay u_k + spread ξ_k.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Discretised {
    decay: f64,
    spread: f64,
}

impl Discretised {
    fn next(&self, u: f64, rng: &mut Pcg32) -> f64 {
        self.decay * u + self.spread * rng.normal()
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
        self.eval_decayed(node, tau, (-self.omega * tau).exp())
    }

    /// (z, z', z'') at τ after the node, with `decay` = e^{−ωτ}.
    fn eval_decayed(&self, node: &Node, tau: f64, decay: f64) -> [f64; 3] {
        let w = self.omega;
        let e = node.z - node.input;
        let c = node.dz + w * e;
        [
            node.input + (e + c * tau) * decay,
            (node.dz - w * c * tau) * decay,
            (-w * (c + node.dz) + w * w * c * tau) * decay,
        ]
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
    /// A scaled road of more samples than this per wheel is refused: its scale needs a pass
    /// over the whole run at generation.
    pub const MAX_SCALED_SAMPLES: usize = 100_000;

    /// The number of noise intervals of the run.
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
        let limit = if self.amplitude > 0.0 {
            Self::MAX_SCALED_SAMPLES as f64
        } else {
            // A bound on the checkpoints' memory only (48 bytes per wheel and chunk: 1.5 GB).
            1e11
        };
        if intervals > limit {
            return Err(format!(
                "a run of {} s at noise interval {} s needs {intervals} samples per wheel, more than {limit} ({})",
                self.duration,
                self.interval,
                if self.amplitude > 0.0 {
                    "its scaling to the amplitude is a pass over the whole run at initialization"
                } else {
                    "the checkpoints' memory"
                }
            ));
        }
        Ok((intervals as usize).max(1))
    }
}

/// Samples per chunk of generated road.
pub const CHUNK: usize = 1024;

/// One wheel's generator at a sample k: its random stream after k draws, u_k and the rig
/// filter's node k (unscaled).
#[derive(Clone, Debug)]
struct Cursor {
    rng: Pcg32,
    u: f64,
    node: Node,
}

/// The recurrence from sample k to k + 1 of every wheel.
#[derive(Clone, Copy, Debug)]
struct Recurrence {
    noise: Discretised,
    filter: RigFilter,
    interval: f64,
    /// e^{−ω Δt} of the rig filter.
    rig_decay: f64,
}

impl Recurrence {
    /// The rig node Δt after the cursor's with the next input held after it.
    fn advance(&self, cursor: &mut Cursor) {
        cursor.u = self.noise.next(cursor.u, &mut cursor.rng);
        let [z, dz, _] = self
            .filter
            .eval_decayed(&cursor.node, self.interval, self.rig_decay);
        cursor.node = Node {
            input: cursor.u,
            z,
            dz,
        };
    }
}

/// The generated part of the road: the checkpoints reached so far and one chunk of nodes.
#[derive(Debug)]
struct Chunks {
    /// The four wheels' cursors at the first sample of chunk j (j < len; its capacity holds
    /// every chunk of the run, so recording one never allocates).
    checkpoints: Vec<[Cursor; 4]>,
    /// The chunk `nodes` holds (scaled), if any.
    held: Option<usize>,
    nodes: Box<[[Node; 4]]>,
}

/// Four independent filtered white-noise road signals (FL, FR, RL, RR). Clones share the
/// generated part.
#[derive(Clone, Debug)]
pub struct WhiteNoiseRoad {
    recurrence: Recurrence,
    /// The index of the last node (the run's intervals); it is held after the run.
    last: usize,
    /// The factor of every wheel (None: not scaled) and the largest |z| it gives.
    scale: Option<f64>,
    peak: Option<f64>,
    chunks: Arc<Mutex<Chunks>>,
}

impl WhiteNoiseRoad {
    /// The road of `spec`; wheel j draws from stream j of the seed. Scaled, one pass over the
    /// run finds its peak; unscaled, nothing is generated before it is evaluated.
    pub fn generate(spec: &WhiteNoiseSpec) -> Result<Self, String> {
        let last = spec.check()?;
        let filter = RigFilter::with_cutoff(spec.rig_cutoff);
        let recurrence = Recurrence {
            noise: FirstOrderRoad::iso8608(spec.gd0, spec.speed).discretised(spec.interval),
            filter,
            interval: spec.interval,
            rig_decay: (-filter.omega * spec.interval).exp(),
        };
        let mut checkpoints = Vec::with_capacity(last / CHUNK + 1);
        checkpoints.push(std::array::from_fn(|wheel| Cursor {
            rng: Pcg32::new(spec.seed, wheel as u64),
            u: 0.0,
            node: Node::default(),
        }));
        let mut road = Self {
            recurrence,
            last,
            scale: None,
            peak: None,
            chunks: Arc::new(Mutex::new(Chunks {
                checkpoints,
                held: None,
                nodes: vec![[Node::default(); 4]; CHUNK.min(last + 1)].into(),
            })),
        };
        if spec.amplitude > 0.0 {
            let mut peak: f64 = 0.0;
            road.walk(
                &mut road.lock().checkpoints,
                0,
                last / CHUNK,
                |k, wheels| {
                    let span = if k == last {
                        f64::INFINITY
                    } else {
                        spec.interval
                    };
                    for node in wheels {
                        peak = peak.max(filter.peak(node, span));
                    }
                },
            );
            if peak > 0.0 {
                road.scale = Some(spec.amplitude / peak);
                road.peak = Some(spec.amplitude / peak * peak);
            }
        }
        Ok(road)
    }

    /// The largest |z| of the four wheels over all time [m] of a scaled road (exact, per
    /// interval in closed form, to the rounding of the scaling); None unscaled (it would need
    /// the whole run).
    pub fn peak(&self) -> Option<f64> {
        self.peak
    }

    /// (z, z', z'') of each wheel at `t` [s] from the start of the run.
    pub fn eval(&self, t: f64) -> [[f64; 3]; 4] {
        let (k, tau) = self.interval_of(t);
        let wheels = self.node(k);
        std::array::from_fn(|j| self.recurrence.filter.eval(&wheels[j], tau))
    }

    /// (z, z', z'') of wheel `wheel` (0..4) at `t` [s] from the start of the run. z and z' are
    /// continuous at the nodes, so a time one rounding error early or late moves them by a
    /// rounding error only (z'' steps there).
    pub fn eval_wheel(&self, wheel: usize, t: f64) -> [f64; 3] {
        let (k, tau) = self.interval_of(t);
        self.recurrence.filter.eval(&self.node(k)[wheel], tau)
    }

    /// The noise interval that holds `t` (the last one after the run) and the time into it.
    fn interval_of(&self, t: f64) -> (usize, f64) {
        let t = t.max(0.0);
        let k = ((t / self.recurrence.interval).floor() as usize).min(self.last);
        (k, t - k as f64 * self.recurrence.interval)
    }

    /// The lock of the generated part (a panic while it was held, which the generation does
    /// not raise, left it whole: every write completes before the lock is released).
    fn lock(&self) -> MutexGuard<'_, Chunks> {
        self.chunks.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Node k of the four wheels (scaled), its chunk generated if it is not held.
    fn node(&self, k: usize) -> [Node; 4] {
        let (chunk, at) = (k / CHUNK, k % CHUNK);
        let mut guard = self.lock();
        let Chunks {
            checkpoints,
            held,
            nodes,
        } = &mut *guard;
        if *held != Some(chunk) {
            let from = chunk.min(checkpoints.len() - 1);
            let scale = self.scale;
            self.walk(checkpoints, from, chunk, |k, wheels| {
                if k / CHUNK == chunk {
                    nodes[k % CHUNK] = wheels.map(|n| match scale {
                        Some(s) => Node {
                            input: n.input * s,
                            z: n.z * s,
                            dz: n.dz * s,
                        },
                        None => n,
                    });
                }
            });
            *held = Some(chunk);
        }
        nodes[at]
    }

    /// Runs the generators from the checkpoint of chunk `from` to the end of chunk `to` (or
    /// of the run), handing every node k with the four wheels' nodes to `visit` and recording
    /// the checkpoint of every chunk entered that has none yet, the one after `to` included
    /// (one sample more), so that the next chunk starts from its own.
    fn walk(
        &self,
        checkpoints: &mut Vec<[Cursor; 4]>,
        from: usize,
        to: usize,
        mut visit: impl FnMut(usize, &[Node; 4]),
    ) {
        let mut cursors = checkpoints[from].clone();
        let end = ((to + 1) * CHUNK).min(self.last + 1);
        for k in from * CHUNK..end {
            if k > from * CHUNK {
                for cursor in &mut cursors {
                    self.recurrence.advance(cursor);
                }
                if k % CHUNK == 0 && k / CHUNK == checkpoints.len() {
                    checkpoints.push(cursors.clone());
                }
            }
            visit(k, &cursors.each_ref().map(|c| c.node));
        }
        if end <= self.last && end / CHUNK == checkpoints.len() {
            for cursor in &mut cursors {
                self.recurrence.advance(cursor);
            }
            checkpoints.push(cursors);
        }
    }
}

#[cfg(test)]
mod tests;
