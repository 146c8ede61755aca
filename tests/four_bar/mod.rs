//! The exact motion of a chain of `loops` parallel four-bar loops (`bench/four_bar_chain.py`):
//! all cranks keep one angle θ and the couplers translate, so the chain is a rigid pendulum,
//! I θ'' = −g G cos θ, with I = (n+1)(J_c + m_c L²/4) + n m_k L² and G = (n+1) m_c L/2 + n m_k L.
#![allow(dead_code)] // each test file uses a different part

pub const CRANK_LENGTH: f64 = 0.5;
const CRANK_MASS: f64 = 1.0;
const COUPLER_MASS: f64 = 2.0;
const G: f64 = 9.81;

/// θ at every multiple of `interval` up to `steps` intervals from (θ0, θ0'), by RK4 on the
/// pendulum equation with `substeps` steps per interval.
pub fn crank_angle(
    loops: usize,
    start: [f64; 2],
    interval: f64,
    steps: usize,
    substeps: usize,
) -> Vec<f64> {
    let (n, l) = (loops as f64, CRANK_LENGTH);
    let crank_about_pivot = CRANK_MASS * l * l / 12.0 + CRANK_MASS * l * l / 4.0;
    let inertia = (n + 1.0) * crank_about_pivot + n * COUPLER_MASS * l * l;
    let gg = G * ((n + 1.0) * CRANK_MASS * l / 2.0 + n * COUPLER_MASS * l);
    let f = |y: [f64; 2]| [y[1], -gg * y[0].cos() / inertia];
    let h = interval / substeps as f64;
    let (mut y, mut out) = (start, vec![start[0]]);
    for _ in 0..steps {
        for _ in 0..substeps {
            let k1 = f(y);
            let k2 = f([y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]]);
            let k3 = f([y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]]);
            let k4 = f([y[0] + h * k3[0], y[1] + h * k3[1]]);
            for k in 0..2 {
                y[k] += h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
            }
        }
        out.push(y[0]);
    }
    out
}
