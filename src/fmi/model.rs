//! What a model implements to become an FMU, and the tables `build.rs` generates from its
//! model description.
//!
//! The FMI layer validates every call (state, value reference, causality, variability, NaN,
//! min/max) before it reaches the model, so the model's getters and setters are plain loads
//! and stores. Models match the generated value-reference enums without a wildcard arm, so a
//! variable added to the XML but not handled is a compile error.

use super::logger::Logger;
use crate::model_description::{Causality, Initial, Variability};

/// A generated enum of the value references of one base type.
pub trait ValueReference: Copy + 'static {
    /// The variant of this value reference, if the model has one of this type.
    fn from_vr(vr: u32) -> Option<Self>;
}

/// The start value of a variable, typed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    None,
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

/// The base type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariableKind {
    Real,
    Integer,
    Boolean,
    String,
}

/// One scalar variable, as generated from the model description.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VariableInfo {
    pub name: &'static str,
    pub value_reference: u32,
    pub kind: VariableKind,
    pub causality: Causality,
    pub variability: Variability,
    /// With the standard's defaults applied.
    pub initial: Option<Initial>,
    pub start: Start,
    pub min: f64,
    pub max: f64,
    pub unit: &'static str,
}

impl VariableInfo {
    /// May the host set this variable in this state? (FMI 2.0 CS state table, notes 1, 3, 6.)
    pub fn settable_in(&self, state: super::FmiState) -> bool {
        use super::FmiState as S;
        let non_constant = self.variability != Variability::Constant;
        let has_start = matches!(self.initial, Some(Initial::Exact | Initial::Approx));
        match state {
            S::Instantiated => non_constant && (has_start || self.causality == Causality::Input),
            S::InitializationMode => {
                non_constant
                    && (self.initial == Some(Initial::Exact) || self.causality == Causality::Input)
            }
            S::StepComplete => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
            }
            _ => false,
        }
    }
}

/// What the layer knows of a model: generated from its model description.
#[derive(Debug)]
pub struct ModelInfo {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub guid: &'static str,
    /// The model description itself, packed into the FMU as `modelDescription.xml`.
    pub xml: &'static str,
    pub variables: &'static [VariableInfo],
    /// The index in `variables` of a (base type, value reference).
    pub index_of: fn(VariableKind, u32) -> Option<usize>,
    /// The log categories declared in the model description.
    pub log_categories: &'static [&'static str],
    /// `ModelStructure/Outputs`: the unknowns of Step Mode.
    pub outputs: &'static [UnknownInfo],
    /// `ModelStructure/InitialUnknowns`: the unknowns of Initialization Mode.
    pub initial_unknowns: &'static [UnknownInfo],
    /// `providesDirectionalDerivative`: without it fmi2GetDirectionalDerivative is an error.
    pub provides_directional_derivative: bool,
}

/// A Real unknown of the model structure and the Real knowns it depends on, by value reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnknownInfo {
    pub value_reference: u32,
    /// `None`: the description lists no dependencies, which means it may depend on every known.
    pub dependencies: Option<&'static [u32]>,
}

impl UnknownInfo {
    /// May this unknown depend on `known`? Where the description says no, the partial
    /// derivative is zero.
    pub fn depends_on(&self, known: u32) -> bool {
        self.dependencies.is_none_or(|d| d.contains(&known))
    }
}

impl ModelInfo {
    /// The variable of this base type and value reference.
    pub fn variable(&self, kind: VariableKind, vr: u32) -> Option<&'static VariableInfo> {
        (self.index_of)(kind, vr).and_then(|i| self.variables.get(i))
    }
}

/// A model failed to initialise or to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// The parameters or inputs have no consistent solution (e.g. no static equilibrium).
    Infeasible { reason: String },
    /// The model does not provide this function.
    Unsupported { function: &'static str },
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::Infeasible { reason } => write!(f, "{reason}"),
            ModelError::Unsupported { function } => {
                write!(f, "{function} is not supported by this model")
            }
        }
    }
}

/// A step the model could not complete.
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    /// The model stopped at `reached_time` (its state is consistent there): fmi2Discard.
    Discard { reached_time: f64, reason: String },
    /// The model state is no longer usable: fmi2Error.
    Error { reason: String },
}

/// Writes the model-specific part of a serialized FMU state.
#[derive(Default)]
pub struct StateWriter {
    pub(crate) bytes: Vec<u8>,
}

impl StateWriter {
    pub fn f64(&mut self, value: f64) {
        self.bytes.extend_from_slice(&value.to_bits().to_le_bytes());
    }

    pub fn f64s(&mut self, values: &[f64]) {
        self.u64(values.len() as u64);
        values.iter().for_each(|&v| self.f64(v));
    }

    pub fn u64(&mut self, value: u64) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub fn i32(&mut self, value: i32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    pub fn bool(&mut self, value: bool) {
        self.bytes.push(u8::from(value));
    }

    pub fn u8(&mut self, value: u8) {
        self.bytes.push(value);
    }
}

/// The serialized state does not fit the model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateError(pub String);

/// Reads what [`StateWriter`] wrote, never past the end.
pub struct StateReader<'a> {
    bytes: &'a [u8],
}

impl<'a> StateReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], StateError> {
        let (head, rest) = self
            .bytes
            .split_first_chunk::<N>()
            .ok_or_else(|| StateError(format!("state ends early: {N} more bytes expected")))?;
        self.bytes = rest;
        Ok(*head)
    }

    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_bits(u64::from_le_bytes(self.take()?)))
    }

    /// Reads a length-prefixed array into `out`, which must have exactly that length.
    pub fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), StateError> {
        let n = self.u64()?;
        if n != out.len() as u64 {
            return Err(StateError(format!(
                "array of {n} values where {} were expected",
                out.len()
            )));
        }
        out.iter_mut().try_for_each(|v| {
            *v = self.f64()?;
            Ok(())
        })
    }

    /// Reads a length-prefixed array of any length; a length beyond the bytes left is an error
    /// before anything is allocated.
    pub fn f64s_vec(&mut self) -> Result<Vec<f64>, StateError> {
        let n = self.u64()?;
        if n > (self.bytes.len() / 8) as u64 {
            return Err(StateError(format!(
                "array of {n} values in a state with {} bytes left",
                self.bytes.len()
            )));
        }
        (0..n).map(|_| self.f64()).collect()
    }

    pub fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take()?))
    }

    pub fn i32(&mut self) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.take()?))
    }

    pub fn u8(&mut self) -> Result<u8, StateError> {
        Ok(self.take::<1>()?[0])
    }

    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.take::<1>()?[0] {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(StateError(format!("byte {other} is not a boolean"))),
        }
    }

    /// Fails unless every byte was read.
    pub fn finish(self) -> Result<(), StateError> {
        if self.bytes.is_empty() {
            Ok(())
        } else {
            Err(StateError(format!(
                "{} unexpected trailing bytes",
                self.bytes.len()
            )))
        }
    }
}

/// Where the instance was created from (fmi2Instantiate's arguments a model may need).
pub struct InstantiationContext<'a> {
    /// `fmuResourceLocation` as a directory, when the host gave a usable file URI.
    pub resource_dir: Option<&'a std::path::Path>,
}

/// A model behind an FMU. Getters and setters are loads and stores; the layer has checked the
/// call already.
///
/// FMU states are values: [`Model::State`] holds everything a step and the outputs depend on
/// (inputs, parameters, the model's internal state and cached outputs), so restoring one makes
/// the instance report the same outputs at once and continue bit-identically.
pub trait Model: Clone + Send + 'static {
    type Real: ValueReference;
    type Integer: ValueReference;
    type Boolean: ValueReference;
    type String: ValueReference;
    /// An FMU state of this model.
    type State: Clone + Send + 'static;

    /// The generated description of this model.
    fn info() -> &'static ModelInfo;

    /// A new instance. The layer then applies every start value of the model description.
    fn instantiate(context: &InstantiationContext) -> Result<Self, ModelError>;

    fn get_real(&self, vr: Self::Real) -> f64;
    fn set_real(&mut self, vr: Self::Real, value: f64);
    fn get_integer(&self, vr: Self::Integer) -> i32;
    fn set_integer(&mut self, vr: Self::Integer, value: i32);
    fn get_boolean(&self, vr: Self::Boolean) -> bool;
    fn set_boolean(&mut self, vr: Self::Boolean, value: bool);
    fn get_string(&self, vr: Self::String) -> &str;
    fn set_string(&mut self, vr: Self::String, value: &str);

    /// Recomputes the outputs that depend directly on inputs and parameters, after the host
    /// has set values. Called lazily, before a getter reads an output.
    fn calculate(&mut self);

    /// fmi2ExitInitializationMode: compute the initial state (e.g. static equilibrium).
    fn initialize(&mut self, start_time: f64, logger: &Logger) -> Result<(), ModelError>;

    /// Advances from `time` by `step` (> 0) with the inputs as last set ([`Model::calculate`] is not
    /// called first), and leaves the outputs consistent with the new state. Must not allocate.
    fn do_step(&mut self, time: f64, step: f64, logger: &Logger) -> Result<(), StepFailure>;

    /// The current state as a value.
    fn save_state(&self) -> Self::State;

    /// The current state into an existing value; implementations reuse its allocations
    /// (`clone_from`), so that taking a state into an existing one is allocation-free.
    fn save_state_into(&self, state: &mut Self::State) {
        *state = self.save_state();
    }

    /// Makes `state` the current state. Fails only when the state cannot be realised (its
    /// parameters have no consistent initial state); the model is then unchanged.
    fn restore_state(&mut self, state: &Self::State) -> Result<(), String>;

    /// The serialized form of a state: everything [`Model::read_state`] needs.
    fn write_state(state: &Self::State, out: &mut StateWriter);
    fn read_state(input: &mut StateReader) -> Result<Self::State, StateError>;

    /// Why the outputs have no value now, if they have none (e.g. no static equilibrium for
    /// these parameters). The layer names it when a getter meets a non-finite value, which it
    /// never returns with fmi2OK.
    fn outputs_unavailable(&self) -> Option<String> {
        None
    }

    /// Refuses a communication step of `step` seconds that the model cannot take in bounded
    /// time (e.g. more internal steps than it allows): fmi2Error, the instance unchanged.
    fn check_step(&self, step: f64) -> Result<(), String> {
        let _ = step;
        Ok(())
    }

    /// The partial derivative d unknown / d known at the current point. The layer asks only
    /// for the pairs the model structure lists as dependencies (an absent list: every known):
    /// in Initialization Mode an initial unknown with respect to an input or a parameter,
    /// after it an output with respect to an input.
    fn partial_derivative(
        &self,
        unknown: Self::Real,
        known: Self::Real,
    ) -> Result<f64, ModelError> {
        let _ = (unknown, known);
        Err(ModelError::Unsupported {
            function: "fmi2GetDirectionalDerivative",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::FmiState as S;

    fn variable(
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
    ) -> VariableInfo {
        VariableInfo {
            name: "x",
            value_reference: 7,
            kind: VariableKind::Real,
            causality,
            variability,
            initial,
            start: Start::Real(1.0),
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            unit: "",
        }
    }

    #[test]
    fn settability_follows_the_standards_state_table() {
        use Causality as C;
        use Variability as V;
        // (variable, settable in Instantiated, InitializationMode, StepComplete): FMI 2.0 CS
        // state table, fmi2SetReal row, notes 1, 3 and 6.
        let cases = [
            (
                variable(C::Parameter, V::Fixed, Some(Initial::Exact)),
                [true, true, false],
            ),
            (
                variable(C::Parameter, V::Tunable, Some(Initial::Exact)),
                [true, true, true],
            ),
            (variable(C::Input, V::Continuous, None), [true, true, true]),
            (
                variable(C::Local, V::Continuous, Some(Initial::Approx)),
                [true, false, false],
            ),
            (
                variable(C::Output, V::Constant, Some(Initial::Exact)),
                [false, false, false],
            ),
            (
                variable(C::Output, V::Continuous, Some(Initial::Calculated)),
                [false, false, false],
            ),
        ];
        for (v, expected) in cases {
            let states = [S::Instantiated, S::InitializationMode, S::StepComplete];
            for (state, settable) in states.into_iter().zip(expected) {
                assert_eq!(v.settable_in(state), settable, "{v:?} in {state:?}");
            }
            assert!(!v.settable_in(S::Terminated), "{v:?} in Terminated");
        }
    }

    #[test]
    fn an_absent_dependency_list_means_every_known() {
        let listed = UnknownInfo {
            value_reference: 1,
            dependencies: Some(&[2, 5]),
        };
        assert!(listed.depends_on(5) && !listed.depends_on(3));
        let unlisted = UnknownInfo {
            value_reference: 1,
            dependencies: None,
        };
        assert!(unlisted.depends_on(3));
    }

    #[test]
    fn model_errors_name_their_cause() {
        let infeasible = ModelError::Infeasible {
            reason: "no equilibrium".into(),
        };
        assert_eq!(infeasible.to_string(), "no equilibrium");
        let unsupported = ModelError::Unsupported {
            function: "fmi2GetDirectionalDerivative",
        };
        assert_eq!(
            unsupported.to_string(),
            "fmi2GetDirectionalDerivative is not supported by this model"
        );
    }

    #[test]
    fn states_are_written_little_endian_and_read_back() {
        let mut w = StateWriter::default();
        w.f64(1.0);
        w.f64s(&[-2.5, 3.0]);
        w.u64(258);
        w.i32(-2);
        w.bool(true);
        w.bool(false);
        w.u8(9);
        // Hand-encoded: 1.0 = 0x3ff0_0000_0000_0000, -2.5 = 0xc004_0000_0000_0000,
        // 3.0 = 0x4008_0000_0000_0000, 258 = 0x0102, -2 = 0xffff_fffe.
        let mut expected = vec![0, 0, 0, 0, 0, 0, 0xf0, 0x3f];
        expected.extend([2, 0, 0, 0, 0, 0, 0, 0]);
        expected.extend([0, 0, 0, 0, 0, 0, 0x04, 0xc0]);
        expected.extend([0, 0, 0, 0, 0, 0, 0x08, 0x40]);
        expected.extend([2, 1, 0, 0, 0, 0, 0, 0]);
        expected.extend([0xfe, 0xff, 0xff, 0xff]);
        expected.extend([1, 0, 9]);
        assert_eq!(w.bytes, expected);

        let mut r = StateReader::new(&expected);
        assert_eq!(r.f64(), Ok(1.0));
        let mut pair = [0.0; 2];
        assert_eq!(r.f64s_into(&mut pair), Ok(()));
        assert_eq!(pair, [-2.5, 3.0]);
        assert_eq!(r.u64(), Ok(258));
        assert_eq!(r.i32(), Ok(-2));
        assert_eq!(r.bool(), Ok(true));
        assert_eq!(r.bool(), Ok(false));
        assert_eq!(r.u8(), Ok(9));
        assert_eq!(r.finish(), Ok(()));

        let mut r = StateReader::new(&expected[8..8 + 24]);
        assert_eq!(r.f64s_vec(), Ok(vec![-2.5, 3.0]));
        assert_eq!(r.finish(), Ok(()));
    }

    #[test]
    fn malformed_states_are_refused() {
        // An array of the wrong length.
        let mut w = StateWriter::default();
        w.f64s(&[1.0, 2.0]);
        assert!(StateReader::new(&w.bytes).f64s_into(&mut [0.0; 3]).is_err());
        // A length beyond the bytes left (2 values announced, 1 present), and one exactly
        // at the bytes left.
        // The length is refused before any value is read.
        let mut short = w.bytes.clone();
        short.truncate(16);
        let refused = StateReader::new(&short).f64s_vec().unwrap_err();
        assert!(refused.0.contains("array of 2 values"), "{refused:?}");
        let mut r = StateReader::new(&w.bytes);
        assert_eq!(r.f64s_vec(), Ok(vec![1.0, 2.0]));
        // Fewer values than the bytes left: the rest is for the next reader.
        let mut one = StateWriter::default();
        one.f64s(&[1.0]);
        one.u64(0);
        let mut r = StateReader::new(&one.bytes);
        assert_eq!(r.f64s_vec(), Ok(vec![1.0]));
        assert_eq!(r.u64(), Ok(0));
        // A byte that is no boolean, bytes left over, too few bytes.
        assert!(StateReader::new(&[2]).bool().is_err());
        assert!(StateReader::new(&[0]).finish().is_err());
        assert!(StateReader::new(&[0; 7]).f64().is_err());
        assert!(StateReader::new(&[]).u8().is_err());
    }

    /// A model with one Real and no other variables that overrides nothing it need not.
    #[derive(Clone)]
    struct Counter(f64);

    #[derive(Clone, Copy)]
    struct Only;

    impl ValueReference for Only {
        fn from_vr(vr: u32) -> Option<Self> {
            (vr == 0).then_some(Only)
        }
    }

    #[derive(Clone, Copy)]
    enum Nothing {}

    impl ValueReference for Nothing {
        fn from_vr(_: u32) -> Option<Self> {
            None
        }
    }

    static COUNTER: ModelInfo = ModelInfo {
        model_name: "Counter",
        model_identifier: "Counter",
        guid: "{counter}",
        xml: "",
        variables: &[],
        index_of: |_, _| None,
        log_categories: &[],
        outputs: &[],
        initial_unknowns: &[],
        provides_directional_derivative: false,
    };

    impl Model for Counter {
        type Real = Only;
        type Integer = Nothing;
        type Boolean = Nothing;
        type String = Nothing;
        type State = f64;
        fn info() -> &'static ModelInfo {
            &COUNTER
        }
        fn instantiate(_: &InstantiationContext) -> Result<Self, ModelError> {
            Ok(Counter(0.0))
        }
        fn get_real(&self, _: Only) -> f64 {
            self.0
        }
        fn set_real(&mut self, _: Only, value: f64) {
            self.0 = value;
        }
        fn get_integer(&self, vr: Nothing) -> i32 {
            match vr {}
        }
        fn set_integer(&mut self, vr: Nothing, _: i32) {
            match vr {}
        }
        fn get_boolean(&self, vr: Nothing) -> bool {
            match vr {}
        }
        fn set_boolean(&mut self, vr: Nothing, _: bool) {
            match vr {}
        }
        fn get_string(&self, vr: Nothing) -> &str {
            match vr {}
        }
        fn set_string(&mut self, vr: Nothing, _: &str) {
            match vr {}
        }
        fn calculate(&mut self) {}
        fn initialize(&mut self, _: f64, _: &Logger) -> Result<(), ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, step: f64, _: &Logger) -> Result<(), StepFailure> {
            self.0 += step;
            Ok(())
        }
        fn save_state(&self) -> f64 {
            self.0
        }
        fn restore_state(&mut self, state: &f64) -> Result<(), String> {
            self.0 = *state;
            Ok(())
        }
        fn write_state(state: &f64, out: &mut StateWriter) {
            out.f64(*state);
        }
        fn read_state(input: &mut StateReader) -> Result<f64, StateError> {
            input.f64()
        }
    }

    #[test]
    fn the_defaults_of_a_model_promise_nothing_more() {
        let mut m = Counter::instantiate(&InstantiationContext { resource_dir: None }).unwrap();
        m.set_real(Only, 2.5);
        let mut state = 0.0;
        m.save_state_into(&mut state);
        assert_eq!(state, 2.5);
        assert_eq!(m.outputs_unavailable(), None);
        assert_eq!(m.check_step(1e9), Ok(()));
        assert_eq!(
            m.partial_derivative(Only, Only),
            Err(ModelError::Unsupported {
                function: "fmi2GetDirectionalDerivative"
            })
        );
    }
}
