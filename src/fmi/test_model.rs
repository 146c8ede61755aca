//! A small model of the generic layer's tests (`#[cfg(test)]`): one variable of every kind the
//! layer treats differently, and a trigger for every failure a model can report. The tests of
//! [`super::component`] and [`super::ffi`] drive it; expected values follow from the few lines
//! below by hand.
//!
//! A point mass moved by its input: x' = u (x starts at `x0`), the output
//! y = gain u + k x + n + (length of `label`), a sum of every settable value (recomputed in
//! `calculate` and after each step, so a stale y shows a missed refresh), and z = x. Failures:
//! - fmi2ExitInitializationMode fails for k > [`STIFF`];
//! - a step with u > [`DISCARD_ABOVE`] stops half-way (fmi2Discard), one with
//!   u < -[`DISCARD_ABOVE`] fails (fmi2Error); steps longer than [`LONGEST_STEP`] are refused;
//! - `flag` makes y non-finite (NaN) with the reason [`NO_Y`];
//! - a state whose label is [`UNREALISABLE`] cannot be restored;
//! - a step of exactly [`PANIC_STEP`] seconds panics.

use super::logger::Logger;
use super::model::{
    InstantiationContext, Model, ModelError, ModelInfo, Start, StateError, StateReader,
    StateWriter, StepFailure, UnknownInfo, ValueReference, VariableInfo, VariableKind,
};
use crate::model_description::{Causality, Initial, Variability};

pub const STIFF: f64 = 9.0;
pub const DISCARD_ABOVE: f64 = 50.0;
pub const LONGEST_STEP: f64 = 100.0;
pub const NO_Y: &str = "flag makes y undefined";
pub const UNREALISABLE: &str = "unrealisable";
pub const PANIC_STEP: f64 = 77.0;

// Value references (Reals; the Integer, Boolean and String have 0).
pub const K: u32 = 0;
pub const GAIN: u32 = 1;
pub const U: u32 = 2;
pub const Y: u32 = 3;
pub const X0: u32 = 4;
pub const Z: u32 = 5;
pub const C: u32 = 6;

#[allow(clippy::too_many_arguments)]
const fn var(
    name: &'static str,
    value_reference: u32,
    kind: VariableKind,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    start: Start,
    range: (f64, f64),
) -> VariableInfo {
    VariableInfo {
        name,
        value_reference,
        kind,
        causality,
        variability,
        initial,
        start,
        min: range.0,
        max: range.1,
        unit: "m",
    }
}

const ANY: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);

/// One row per variable: name, value reference, type, causality, variability, initial, start,
/// [min, max].
#[rustfmt::skip]
static VARIABLES: [VariableInfo; 10] = {
    use Causality as Ca;
    use Variability as V;
    use VariableKind as T;
    use Initial as I;
    [
        var("k", K, T::Real, Ca::Parameter, V::Fixed, Some(I::Exact), Start::Real(2.0), (0.5, 10.0)),
        var("gain", GAIN, T::Real, Ca::Parameter, V::Tunable, Some(I::Exact), Start::Real(1.0), (-5.0, 5.0)),
        var("u", U, T::Real, Ca::Input, V::Continuous, None, Start::Real(0.0), (-100.0, 100.0)),
        var("y", Y, T::Real, Ca::Output, V::Continuous, Some(I::Calculated), Start::None, ANY),
        var("x0", X0, T::Real, Ca::Local, V::Continuous, Some(I::Approx), Start::Real(0.25), ANY),
        var("z", Z, T::Real, Ca::Output, V::Continuous, Some(I::Calculated), Start::None, ANY),
        var("c", C, T::Real, Ca::Local, V::Constant, Some(I::Exact), Start::Real(9.81), ANY),
        var("n", 0, T::Integer, Ca::Parameter, V::Fixed, Some(I::Exact), Start::Integer(3), (1.0, 7.0)),
        var("flag", 0, T::Boolean, Ca::Parameter, V::Tunable, Some(I::Exact), Start::Boolean(false), ANY),
        var("label", 0, T::String, Ca::Parameter, V::Fixed, Some(I::Exact), Start::String("a"), ANY),
    ]
};

fn index_of(kind: VariableKind, vr: u32) -> Option<usize> {
    VARIABLES
        .iter()
        .position(|v| v.kind == kind && v.value_reference == vr)
}

pub static INFO: ModelInfo = ModelInfo {
    model_name: "PointMass",
    model_identifier: "PointMass",
    guid: "{point-mass}",
    xml: "",
    variables: &VARIABLES,
    index_of,
    log_categories: &["logEvents", "logStatusWarning", "logStatusError"],
    // After initialization y depends on u only, z on no input.
    outputs: &[
        UnknownInfo {
            value_reference: Y,
            dependencies: Some(&[U]),
        },
        UnknownInfo {
            value_reference: Z,
            dependencies: Some(&[]),
        },
    ],
    // In Initialization Mode y lists no dependencies (so: every known), z none.
    initial_unknowns: &[
        UnknownInfo {
            value_reference: Y,
            dependencies: None,
        },
        UnknownInfo {
            value_reference: Z,
            dependencies: Some(&[]),
        },
    ],
    provides_directional_derivative: true,
};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Real {
    K,
    Gain,
    U,
    Y,
    X0,
    Z,
    C,
}

impl ValueReference for Real {
    fn from_vr(vr: u32) -> Option<Self> {
        [
            Real::K,
            Real::Gain,
            Real::U,
            Real::Y,
            Real::X0,
            Real::Z,
            Real::C,
        ]
        .get(vr as usize)
        .copied()
    }
}

/// The one variable of the other base types, value reference 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct First;

impl ValueReference for First {
    fn from_vr(vr: u32) -> Option<Self> {
        (vr == 0).then_some(First)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct PointMass {
    k: f64,
    gain: f64,
    u: f64,
    x: f64,
    y: f64,
    n: i32,
    flag: bool,
    label: String,
}

impl PointMass {
    fn output(&self) -> f64 {
        if self.flag {
            f64::NAN
        } else {
            self.gain * self.u + self.k * self.x + f64::from(self.n) + self.label.len() as f64
        }
    }
}

impl Model for PointMass {
    type Real = Real;
    type Integer = First;
    type Boolean = First;
    type String = First;
    type State = PointMass;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn instantiate(_: &InstantiationContext) -> Result<Self, ModelError> {
        // Not the start values: the layer applies those.
        Ok(PointMass {
            k: -1.0,
            gain: -1.0,
            u: -1.0,
            x: -1.0,
            y: -1.0,
            n: -1,
            flag: true,
            label: String::new(),
        })
    }

    fn get_real(&self, vr: Real) -> f64 {
        match vr {
            Real::K => self.k,
            Real::Gain => self.gain,
            Real::U => self.u,
            Real::Y => self.y,
            Real::X0 | Real::Z => self.x,
            Real::C => 9.81,
        }
    }

    fn set_real(&mut self, vr: Real, value: f64) {
        match vr {
            Real::K => self.k = value,
            Real::Gain => self.gain = value,
            Real::U => self.u = value,
            Real::X0 => self.x = value,
            Real::Y | Real::Z | Real::C => {}
        }
    }

    fn get_integer(&self, _: First) -> i32 {
        self.n
    }

    fn set_integer(&mut self, _: First, value: i32) {
        self.n = value;
    }

    fn get_boolean(&self, _: First) -> bool {
        self.flag
    }

    fn set_boolean(&mut self, _: First, value: bool) {
        self.flag = value;
    }

    fn get_string(&self, _: First) -> &str {
        &self.label
    }

    fn set_string(&mut self, _: First, value: &str) {
        self.label = value.to_string();
    }

    fn calculate(&mut self) {
        self.y = self.output();
    }

    fn initialize(&mut self, _: f64, _: &Logger) -> Result<(), ModelError> {
        if self.k > STIFF {
            return Err(ModelError::Infeasible {
                reason: format!("k = {} is stiffer than {STIFF}", self.k),
            });
        }
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, _: &Logger) -> Result<(), StepFailure> {
        assert!(
            step != PANIC_STEP,
            "the fixture panics on a step of {PANIC_STEP} s"
        );
        if self.u < -DISCARD_ABOVE {
            return Err(StepFailure::Error {
                reason: "u far below the range".to_string(),
            });
        }
        if self.u > DISCARD_ABOVE {
            self.x += self.u * step / 2.0;
            self.y = self.output();
            return Err(StepFailure::Discard {
                reached_time: time + step / 2.0,
                reason: "u far above the range".to_string(),
            });
        }
        self.x += self.u * step;
        self.y = self.output();
        Ok(())
    }

    fn save_state(&self) -> PointMass {
        self.clone()
    }

    fn restore_state(&mut self, state: &PointMass) -> Result<(), String> {
        if state.label == UNREALISABLE {
            return Err(format!("label \"{UNREALISABLE}\" cannot be realised"));
        }
        self.clone_from(state);
        Ok(())
    }

    fn write_state(state: &PointMass, out: &mut StateWriter) {
        out.f64s(&[state.k, state.gain, state.u, state.x, state.y]);
        out.i32(state.n);
        out.bool(state.flag);
        out.u64(state.label.len() as u64);
        state.label.bytes().for_each(|b| out.u8(b));
    }

    fn read_state(input: &mut StateReader) -> Result<PointMass, StateError> {
        let mut reals = [0.0; 5];
        input.f64s_into(&mut reals)?;
        let [k, gain, u, x, y] = reals;
        let n = input.i32()?;
        let flag = input.bool()?;
        let len = input.u64()?;
        let bytes = (0..len)
            .map(|_| input.u8())
            .collect::<Result<Vec<u8>, _>>()?;
        let label = String::from_utf8(bytes).map_err(|e| StateError(e.to_string()))?;
        Ok(PointMass {
            k,
            gain,
            u,
            x,
            y,
            n,
            flag,
            label,
        })
    }

    fn outputs_unavailable(&self) -> Option<String> {
        self.flag.then(|| NO_Y.to_string())
    }

    fn check_step(&self, step: f64) -> Result<(), String> {
        if step > LONGEST_STEP {
            Err(format!(
                "a step of {step} s is longer than {LONGEST_STEP} s"
            ))
        } else {
            Ok(())
        }
    }

    /// Only the pairs the model structure lists: anything else is an error, so a layer that
    /// asks for an independent pair fails.
    fn partial_derivative(&self, unknown: Real, known: Real) -> Result<f64, ModelError> {
        match (unknown, known) {
            (Real::Y, Real::U) => Ok(self.gain),
            (Real::Y, Real::Gain) => Ok(self.u),
            (Real::Y, Real::K) => Ok(self.x),
            _ => Err(ModelError::Infeasible {
                reason: format!("d{unknown:?}/d{known:?} asked for"),
            }),
        }
    }
}

/// A new instance of the fixture, with a silent logger.
pub fn instance() -> super::Component {
    let logger = Logger::silent(INFO.log_categories);
    super::Component::new::<PointMass>(logger, &InstantiationContext { resource_dir: None })
        .expect("the fixture instantiates")
}

/// An instance after fmi2SetupExperiment(start) and Initialization Mode: in StepComplete.
pub fn stepping(start: f64) -> super::Component {
    let mut c = instance();
    c.setup_experiment(None, start, None).unwrap();
    c.enter_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    c
}
