//! The semi-active suspension controller of "Optimization of mechatronic systems: application
//! to a modern car equipped with a semi-active suspension" (section 5: the model-free structure
//! of Lauwerys et al.). The paper names the structure and its six parameters; the exact form
//! below (leaky integrators, least-norm corner forces, the bias as an additive current) is this
//! project's reading of it. No FMI in here.
//!
//! Inputs: the vertical body accelerations a_i at the four damper top mounts and the rattle
//! velocities v_i (extension positive). Output: four valve currents. Three stages:
//!
//! ```text
//! modal transform   [a_h, a_r, a_p] = G⁺ a                              (modal.rs)
//! leaky integrators v̂_m' = a_m − ω_c v̂_m,  ω_c = 2π f_cut,  m ∈ {h, r, p}
//! integral control  F_h = −K_heave v̂_h,  M_r = −K_roll v̂_r,  M_p = −K_pitch v̂_p − K_pitch_p a_p
//! back to corners   f = G (GᵀG)⁻¹ [F_h, M_r, M_p]     (force on the body, upward positive)
//! inverse actuator  F_req,i = −f_i;  i_cmd = g⁻¹(F_req, v_reg) if F_req v > 0, else i_min
//! bias, saturation  i = sat_[i_min, i_max](i_cmd + i_bias)
//! ```
//!
//! g⁻¹ is the closed-form inverse of the CVSA map, [`CvsaMap::current_for_force`], regularised at
//! v = 0 with v_reg = sign(v) max(|v|, v_ε): the controller and the damper share one physics code.
//! The leaky integrator is the "cut frequency" of the paper: above f_cut it integrates the
//! acceleration into a modal absolute velocity (a skyhook law in modal coordinates), below it
//! it forgets offsets and drift.
//!
//! # Discrete time
//! The controller is sampled at the communication step h. At a sample the currents follow from
//! the inputs of that sample and the integrator states (direct feedthrough, held over the step);
//! then the states advance over the step with the input held, which is the exact zero-order-hold
//! discretisation v̂ ← e^{−ω_c h} v̂ + (1 − e^{−ω_c h})/ω_c · a_m (h · a_m at ω_c = 0).
//!
//! # The standard controller ([`Gains::STANDARD`])
//! Chosen from the car's data before any tuning, to be re-tuned once the car runs:
//! - Skyhook gains for a modal damping ratio ζ = 0.5, K = 2ζ√(k M), from the modal stiffness k
//!   of the ride springs in series with the tyres (wheel rates 30.0/28.0 kN/m, coil-over motion
//!   ratio 0.647, tyres 250 kN/m, anti-roll bars 15/8 kN/m in roll) and the sprung mass 1660 kg,
//!   I_xx 600 kg m², I_yy 2800 kg m²:
//!   heave k = 104 kN/m, 1.26 Hz → K_heave = 13 000 N s/m (the order of the rough estimate
//!   2 · 0.5 · √(4 · 30 kN/m · 1600 kg) ≈ 14 kN s/m); roll k = 90 kN m/rad, 1.95 Hz →
//!   K_roll = 7 400 N m s/rad; pitch k = 211 kN m/rad, 1.38 Hz → K_pitch = 24 000 N m s/rad. ζ = 0.5 rather than the critical 1: the dampers add
//!   passive damping even at i_min (4.8 kN s/m at the damper near v = 0), and the clipped
//!   skyhook acts only in the quadrants where a damper can push.
//! - f_cut = 0.25 Hz: at the body modes (1.26–1.95 Hz) the integrator is within 2 % of a pure
//!   one in gain and 7–11° in phase; its time constant 1/ω_c = 0.64 s lets a start transient
//!   decay to 4 % within the 2 s the ride metrics skip.
//! - K_pitch_p = 0: no proportional pitch-acceleration term (a pure modal skyhook); the term acts
//!   as added pitch inertia and has no physical default before tuning.
//! - i_bias = 0.1 A: the floor current when the skyhook asks for nothing becomes 0.4 A instead of
//!   0.3 A, which raises the damping of the wheel-hop mode (about 46 kg on 280 kN/m, 12.4 Hz)
//!   from ζ ≈ 0.14 to ζ ≈ 0.20 (secant damping of the map at 0.15 m/s, both directions).
//!
//! The passive car ([`Mode::Passive`]) runs at the constant [`PASSIVE_CURRENT`] = 0.75 A, where
//! the map's secant damping at 0.2 m/s (mean of rebound and compression) is close to the linear
//! passive coil-over damper of the project's car (5.96 kN s/m front, 5.25 kN s/m rear: 0.76 and
//! 0.68 A).

pub mod modal;

pub use modal::{CornerGeometry, ModalTransform};

use crate::physics::cvsa_damper::CvsaMap;
use std::f64::consts::PI;

/// The six tunable parameters of the paper's controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// K_heave: heave skyhook gain [N s/m].
    pub heave: f64,
    /// K_roll: roll skyhook gain [N m s/rad].
    pub roll: f64,
    /// K_pitch: pitch skyhook gain [N m s/rad].
    pub pitch: f64,
    /// f_cut: corner frequency of the leaky integrators [Hz].
    pub cut_frequency: f64,
    /// K_pitch_p: proportional pitch-acceleration gain [N m s²/rad].
    pub pitch_proportional: f64,
    /// i_bias: current added to every command before saturation [A].
    pub current_bias: f64,
}

impl Gains {
    /// The standard (untuned) controller; reasons in the module documentation.
    pub const STANDARD: Gains = Gains {
        heave: 13_000.0,
        roll: 7_400.0,
        pitch: 24_000.0,
        cut_frequency: 0.25,
        pitch_proportional: 0.0,
        current_bias: 0.1,
    };
}

/// The constant current of the passive car [A] (see the module documentation).
pub const PASSIVE_CURRENT: f64 = 0.75;

/// What the controller outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// A constant current on every valve: the car "without controller".
    Passive,
    /// The semi-active controller.
    Controller,
}

/// The measurements of one sample, per corner FL, FR, RL, RR.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurements {
    /// Vertical body acceleration at the damper top mount [m/s²].
    pub body_acceleration: [f64; 4],
    /// Damper rattle velocity, extension positive [m/s].
    pub rattle_velocity: [f64; 4],
}

/// The controller's memory: the three modal velocity estimates v̂ (heave [m/s], roll [rad/s],
/// pitch [rad/s]). Zero for a car at rest.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerState {
    pub modal_velocity: [f64; 3],
}

impl ControllerState {
    /// The state as plain numbers, for serialisation.
    pub fn to_array(&self) -> [f64; 3] {
        self.modal_velocity
    }

    pub fn from_array(values: [f64; 3]) -> Self {
        Self {
            modal_velocity: values,
        }
    }
}

/// The controller's parameters; the state is kept apart ([`ControllerState`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SemiActiveController {
    pub gains: Gains,
    /// The damper model the inverse uses; its `velocity_regularisation` is v_ε.
    pub map: CvsaMap,
    pub mode: Mode,
    /// The current of [`Mode::Passive`] [A].
    pub passive_current: f64,
    pub transform: ModalTransform,
}

impl SemiActiveController {
    /// The standard controller on the reference damper map, in controller mode.
    pub fn standard(transform: ModalTransform) -> Self {
        Self {
            gains: Gains::STANDARD,
            map: CvsaMap::REFERENCE,
            mode: Mode::Controller,
            passive_current: PASSIVE_CURRENT,
            transform,
        }
    }

    /// The modal demand [F_h, M_r, M_p] of a sample.
    pub fn modal_demand(&self, state: &ControllerState, measured: &Measurements) -> [f64; 3] {
        let g = &self.gains;
        let [_, _, pitch_acceleration] = self.transform.modal(&measured.body_acceleration);
        let [v_h, v_r, v_p] = state.modal_velocity;
        [
            -g.heave * v_h,
            -g.roll * v_r,
            -g.pitch * v_p - g.pitch_proportional * pitch_acceleration,
        ]
    }

    /// The valve currents at a sample [A], FL, FR, RL, RR.
    pub fn currents(&self, state: &ControllerState, measured: &Measurements) -> [f64; 4] {
        match self.mode {
            Mode::Passive => [self.map.saturate(self.passive_current); 4],
            Mode::Controller => {
                let forces = self
                    .transform
                    .corner_forces(&self.modal_demand(state, measured));
                std::array::from_fn(|i| self.valve_current(-forces[i], measured.rattle_velocity[i]))
            }
        }
    }

    /// The current for a requested damper force (positive in tension, like the damper's own
    /// force) at a rattle velocity: the inverse map where the damper can dissipate that force,
    /// i_min where it cannot (F_req v ≤ 0), then the bias and the valve's saturation.
    pub fn valve_current(&self, force_request: f64, velocity: f64) -> f64 {
        let command = if force_request * velocity > 0.0 {
            self.map.current_for_force(force_request, velocity)
        } else {
            self.map.current_min
        };
        self.map.saturate(command + self.gains.current_bias)
    }

    /// Advances the integrators over a step `h` [s] with the measurements held.
    pub fn advance(&self, state: &mut ControllerState, measured: &Measurements, h: f64) {
        let omega = 2.0 * PI * self.gains.cut_frequency;
        let decay = (-omega * h).exp();
        // (1 − e^{−ωh})/ω, written to stay exact as ω → 0.
        let gain = if omega * h > 0.0 {
            -(-omega * h).exp_m1() / omega
        } else {
            h
        };
        let modal = self.transform.modal(&measured.body_acceleration);
        for (v, a) in state.modal_velocity.iter_mut().zip(modal) {
            *v = decay * *v + gain * a;
        }
    }
}

#[cfg(test)]
mod tests;
