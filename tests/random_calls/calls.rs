//! The calls of a random sequence, as data: every fmi2 function with arguments described
//! abstractly (a legal value of the variable, NaN, a handle of another instance, ...), so a
//! sequence is independent of the model it runs on, shrinks to simpler arguments and fits in
//! a JSON reproducer file (NaN and the other special values are named, never written as numbers).
use proptest::prelude::*;
use proptest::strategy::Union;
use serde::{Deserialize, Serialize};

/// A Real argument, resolved against a variable's [min, max] when the call runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RealArg {
    /// The start value.
    Start,
    /// min + u (max - min) (geometric for wide positive ranges), u in [0, 1].
    Legal(f64),
    Zero,
    NegZero,
    Nan,
    Inf,
    NegInf,
    /// The smallest positive subnormal.
    Subnormal,
    Huge,
    NegHuge,
    /// The next double below min (or -1e308 without min).
    BelowMin,
    AboveMax,
    /// Any bit pattern.
    Bits(u64),
}

/// An Integer or Boolean argument.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum IntArg {
    Start,
    Legal(f64),
    BelowMin,
    AboveMax,
    Raw(i32),
}

/// A value reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum VrArg {
    /// The k-th variable of the called type (mod their number).
    Var(u16),
    /// The k-th variable of any type.
    AnyVar(u16),
    /// Any number (mostly no variable has it).
    Raw(u32),
}

/// The (vr, value) arrays of a getter or setter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Refs {
    pub vrs: Vec<VrArg>,
    /// Pass NULL as the vr array (with its length).
    pub null_vrs: bool,
    /// Pass NULL as the value array.
    pub null_values: bool,
}

/// Which instance pointer a call gets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Target {
    /// The instance in slot k (NULL if the slot is empty).
    Slot(u8),
    /// A pointer of an instance freed earlier (its address may since be reused).
    Stale(u8),
    Null,
    /// A live instance of another FMU (another loaded library).
    Foreign,
    /// A small non-NULL address that is no instance.
    Garbage(u16),
}

/// Which fmi2FMUstate a call gets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum StateArg {
    Null,
    /// The k-th handle any instance of this run received (also freed ones).
    Seen(u8),
    /// A handle of an instance of another FMU.
    Foreign,
    Garbage(u64),
}

/// The bytes given to fmi2DeSerializeFMUstate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BytesArg {
    /// The k-th state serialized in this run.
    Serialized(u8),
    /// It cut to a fraction of its length.
    Truncated(u8, f64),
    /// It with one byte xor-ed (never by 0).
    Flipped(u8, u16, u8),
    /// A state the other FMU serialized.
    Foreign,
    Random(Vec<u8>),
    Empty,
    /// NULL with a non-zero size.
    Null(u16),
}

/// The buffer given to fmi2SerializeFMUstate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BufferArg {
    /// As large as fmi2SerializedFMUstateSize says (asked first).
    Exact,
    /// One byte too small.
    Short,
    /// 1 MiB.
    Large,
    /// NULL with a size of 1 MiB.
    Null,
}

/// A communication step size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum StepArg {
    /// 10^(-5 + 3u) s.
    Normal(f64),
    /// 1e-300, the smallest subnormal, 1e-12.
    Tiny(u8),
    /// 10^e s for e in [3, 308].
    Huge(f64),
    /// To the stop time (0.01 s without one).
    ToStop,
    Zero,
    Negative(f64),
    Nan,
    Inf,
}

/// The currentCommunicationPoint of a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PointArg {
    /// The instance's time.
    Current,
    /// The time plus x max(1, |t|) (x = 1e-12 is within the FMU's rounding tolerance).
    Off(f64),
    Nan,
    Inf,
}

/// A time of fmi2SetupExperiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TimeArg {
    Value(f64),
    Nan,
    Inf,
    NegInf,
}

/// The instance name of fmi2Instantiate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum NameArg {
    Normal,
    Empty,
    Null,
    /// printf directives, which must reach the logger verbatim.
    Percent,
    Long,
}

/// The GUID of fmi2Instantiate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum GuidArg {
    Own,
    /// The GUID of another model of the same library.
    Other,
    Garbage,
    Null,
}

/// The callback struct of fmi2Instantiate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CallbacksArg {
    Standard,
    NullStruct,
    NullLogger,
    NullMemory,
}

/// The categories of fmi2SetDebugLogging.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CategoryArg {
    /// The k-th declared category.
    Declared(u8),
    Unknown,
    /// A NULL string in the array.
    NullString,
}

/// One step of a sequence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Call {
    Instantiate {
        name: NameArg,
        fmu_type: u32,
        guid: GuidArg,
        resources: bool,
        callbacks: CallbacksArg,
        logging: bool,
    },
    /// Instantiate (normal arguments), fmi2SetupExperiment, Enter and ExitInitializationMode.
    Initialize {
        stop: Option<f64>,
    },
    FreeInstance(Target),
    SetDebugLogging {
        target: Target,
        on: i32,
        categories: Vec<CategoryArg>,
        null_array: bool,
    },
    SetupExperiment {
        target: Target,
        tolerance: Option<TimeArg>,
        start: TimeArg,
        stop: Option<TimeArg>,
    },
    EnterInitializationMode(Target),
    ExitInitializationMode(Target),
    Terminate(Target),
    Reset(Target),
    GetReal(Target, Refs),
    GetInteger(Target, Refs),
    GetBoolean(Target, Refs),
    GetString(Target, Refs),
    SetReal(Target, Refs, Vec<RealArg>),
    SetInteger(Target, Refs, Vec<IntArg>),
    SetBoolean(Target, Refs, Vec<IntArg>),
    SetString(Target, Refs),
    GetFmuState {
        target: Target,
        into: StateArg,
        null_pointer: bool,
    },
    SetFmuState(Target, StateArg),
    FreeFmuState {
        target: Target,
        state: StateArg,
        null_pointer: bool,
    },
    SerializedFmuStateSize {
        target: Target,
        state: StateArg,
        null_size: bool,
    },
    SerializeFmuState(Target, StateArg, BufferArg),
    DeSerializeFmuState {
        target: Target,
        bytes: BytesArg,
        into: StateArg,
        null_pointer: bool,
    },
    GetDirectionalDerivative {
        target: Target,
        unknowns: Refs,
        knowns: Refs,
        seeds: Vec<RealArg>,
    },
    SetRealInputDerivatives(Target, Refs),
    GetRealOutputDerivatives(Target, Refs),
    DoStep {
        target: Target,
        point: PointArg,
        step: StepArg,
    },
    CancelStep(Target),
    /// fmi2Get{,Real,Integer,Boolean,String}Status (which: 0..4) with a status kind.
    GetStatus {
        target: Target,
        which: u8,
        kind: u32,
        null_value: bool,
    },
}

// ----- strategies ---------------------------------------------------------------------------

fn weighted<T: std::fmt::Debug + 'static>(arms: Vec<(u32, BoxedStrategy<T>)>) -> BoxedStrategy<T> {
    Union::new_weighted(arms).boxed()
}

pub fn real_arg() -> BoxedStrategy<RealArg> {
    use RealArg::*;
    weighted(vec![
        (4, Just(Start).boxed()),
        (8, (0.0..=1.0f64).prop_map(Legal).boxed()),
        (1, Just(Zero).boxed()),
        (1, Just(NegZero).boxed()),
        (1, Just(Nan).boxed()),
        (1, Just(Inf).boxed()),
        (1, Just(NegInf).boxed()),
        (1, Just(Subnormal).boxed()),
        (1, Just(Huge).boxed()),
        (1, Just(NegHuge).boxed()),
        (1, Just(BelowMin).boxed()),
        (1, Just(AboveMax).boxed()),
        (1, any::<u64>().prop_map(Bits).boxed()),
    ])
}

fn int_arg() -> BoxedStrategy<IntArg> {
    use IntArg::*;
    weighted(vec![
        (3, Just(Start).boxed()),
        (4, (0.0..=1.0f64).prop_map(Legal).boxed()),
        (1, Just(BelowMin).boxed()),
        (1, Just(AboveMax).boxed()),
        (
            2,
            prop_oneof![
                Just(0),
                Just(1),
                Just(2),
                Just(-1),
                Just(i32::MIN),
                Just(i32::MAX)
            ]
            .prop_map(Raw)
            .boxed(),
        ),
    ])
}

fn vr_arg() -> BoxedStrategy<VrArg> {
    weighted(vec![
        (12, any::<u16>().prop_map(VrArg::Var).boxed()),
        (1, any::<u16>().prop_map(VrArg::AnyVar).boxed()),
        (
            1,
            prop_oneof![Just(0u32), Just(999_999), Just(u32::MAX), any::<u32>()]
                .prop_map(VrArg::Raw)
                .boxed(),
        ),
    ])
}

fn refs(max: usize) -> BoxedStrategy<Refs> {
    (
        prop::collection::vec(vr_arg(), 0..=max),
        prop::bool::weighted(0.03),
        prop::bool::weighted(0.03),
    )
        .prop_map(|(vrs, null_vrs, null_values)| Refs {
            vrs,
            null_vrs,
            null_values,
        })
        .boxed()
}

fn target() -> BoxedStrategy<Target> {
    weighted(vec![
        (40, (0u8..4).prop_map(Target::Slot).boxed()),
        (1, any::<u8>().prop_map(Target::Stale).boxed()),
        (1, Just(Target::Null).boxed()),
        (1, Just(Target::Foreign).boxed()),
        (1, any::<u16>().prop_map(Target::Garbage).boxed()),
    ])
}

fn state_arg() -> BoxedStrategy<StateArg> {
    weighted(vec![
        (2, Just(StateArg::Null).boxed()),
        (10, any::<u8>().prop_map(StateArg::Seen).boxed()),
        (1, Just(StateArg::Foreign).boxed()),
        (1, any::<u64>().prop_map(StateArg::Garbage).boxed()),
    ])
}

fn bytes_arg() -> BoxedStrategy<BytesArg> {
    use BytesArg::*;
    weighted(vec![
        (8, any::<u8>().prop_map(Serialized).boxed()),
        (
            2,
            (any::<u8>(), 0.0..1.0f64)
                .prop_map(|(k, f)| Truncated(k, f))
                .boxed(),
        ),
        (
            2,
            (any::<u8>(), any::<u16>(), 1u8..=255)
                .prop_map(|(k, at, x)| Flipped(k, at, x))
                .boxed(),
        ),
        (1, Just(Foreign).boxed()),
        (
            1,
            prop::collection::vec(any::<u8>(), 0..64)
                .prop_map(Random)
                .boxed(),
        ),
        (1, Just(Empty).boxed()),
        (1, (1u16..).prop_map(Null).boxed()),
    ])
}

fn step_arg() -> BoxedStrategy<StepArg> {
    use StepArg::*;
    weighted(vec![
        (30, (0.0..=1.0f64).prop_map(Normal).boxed()),
        (1, (0u8..3).prop_map(Tiny).boxed()),
        (1, (3.0..=308.0f64).prop_map(Huge).boxed()),
        (2, Just(ToStop).boxed()),
        (1, Just(Zero).boxed()),
        (1, (1e-9..1e3f64).prop_map(Negative).boxed()),
        (1, Just(Nan).boxed()),
        (1, Just(Inf).boxed()),
    ])
}

fn point_arg() -> BoxedStrategy<PointArg> {
    weighted(vec![
        (30, Just(PointArg::Current).boxed()),
        (
            2,
            prop_oneof![Just(1e-12), Just(1e-6), Just(-1e-3), Just(1.0), Just(-1.0)]
                .prop_map(PointArg::Off)
                .boxed(),
        ),
        (1, Just(PointArg::Nan).boxed()),
        (1, Just(PointArg::Inf).boxed()),
    ])
}

fn time_arg() -> BoxedStrategy<TimeArg> {
    weighted(vec![
        (6, Just(TimeArg::Value(0.0)).boxed()),
        (3, (-2.0..2.0f64).prop_map(TimeArg::Value).boxed()),
        (1, Just(TimeArg::Nan).boxed()),
        (1, Just(TimeArg::Inf).boxed()),
        (1, Just(TimeArg::NegInf).boxed()),
    ])
}

fn instantiate() -> BoxedStrategy<Call> {
    let name = weighted(vec![
        (10, Just(NameArg::Normal).boxed()),
        (1, Just(NameArg::Empty).boxed()),
        (1, Just(NameArg::Null).boxed()),
        (1, Just(NameArg::Percent).boxed()),
        (1, Just(NameArg::Long).boxed()),
    ]);
    let guid = weighted(vec![
        (12, Just(GuidArg::Own).boxed()),
        (2, Just(GuidArg::Other).boxed()),
        (1, Just(GuidArg::Garbage).boxed()),
        (1, Just(GuidArg::Null).boxed()),
    ]);
    let callbacks = weighted(vec![
        (12, Just(CallbacksArg::Standard).boxed()),
        (1, Just(CallbacksArg::NullStruct).boxed()),
        (1, Just(CallbacksArg::NullLogger).boxed()),
        (2, Just(CallbacksArg::NullMemory).boxed()),
    ]);
    let fmu_type = weighted(vec![
        (12, Just(1u32).boxed()),
        (1, prop_oneof![Just(0u32), Just(2), Just(u32::MAX)].boxed()),
    ]);
    (
        name,
        fmu_type,
        guid,
        any::<bool>(),
        callbacks,
        any::<bool>(),
    )
        .prop_map(
            |(name, fmu_type, guid, resources, callbacks, logging)| Call::Instantiate {
                name,
                fmu_type,
                guid,
                resources,
                callbacks,
                logging,
            },
        )
        .boxed()
}

fn values<T: std::fmt::Debug + 'static>(
    element: BoxedStrategy<T>,
) -> BoxedStrategy<(Refs, Vec<T>)> {
    refs(4)
        .prop_flat_map(move |r| {
            let n = r.vrs.len();
            (Just(r), prop::collection::vec(element.clone(), n))
        })
        .boxed()
}

/// Any call, weighted towards the ones that move an instance along the calling sequence.
pub fn call() -> BoxedStrategy<Call> {
    let t = target;
    let category = weighted(vec![
        (8, any::<u8>().prop_map(CategoryArg::Declared).boxed()),
        (1, Just(CategoryArg::Unknown).boxed()),
        (1, Just(CategoryArg::NullString).boxed()),
    ]);
    weighted(vec![
        (4, instantiate()),
        (
            4,
            prop::option::weighted(0.7, 0.0..2.0f64)
                .prop_map(|stop| Call::Initialize { stop })
                .boxed(),
        ),
        (2, t().prop_map(Call::FreeInstance).boxed()),
        (
            1,
            (
                t(),
                prop_oneof![Just(0), Just(1), Just(7)],
                prop::collection::vec(category, 0..3),
                prop::bool::weighted(0.05),
            )
                .prop_map(
                    |(target, on, categories, null_array)| Call::SetDebugLogging {
                        target,
                        on,
                        categories,
                        null_array,
                    },
                )
                .boxed(),
        ),
        (
            3,
            (
                t(),
                prop::option::weighted(0.2, time_arg()),
                time_arg(),
                prop::option::weighted(0.6, time_arg()),
            )
                .prop_map(|(target, tolerance, start, stop)| Call::SetupExperiment {
                    target,
                    tolerance,
                    start,
                    stop,
                })
                .boxed(),
        ),
        (3, t().prop_map(Call::EnterInitializationMode).boxed()),
        (3, t().prop_map(Call::ExitInitializationMode).boxed()),
        (1, t().prop_map(Call::Terminate).boxed()),
        (2, t().prop_map(Call::Reset).boxed()),
        (
            10,
            (t(), refs(6))
                .prop_map(|(a, r)| Call::GetReal(a, r))
                .boxed(),
        ),
        (
            2,
            (t(), refs(3))
                .prop_map(|(a, r)| Call::GetInteger(a, r))
                .boxed(),
        ),
        (
            2,
            (t(), refs(3))
                .prop_map(|(a, r)| Call::GetBoolean(a, r))
                .boxed(),
        ),
        (
            1,
            (t(), refs(2))
                .prop_map(|(a, r)| Call::GetString(a, r))
                .boxed(),
        ),
        (
            10,
            (t(), values(real_arg()))
                .prop_map(|(a, (r, v))| Call::SetReal(a, r, v))
                .boxed(),
        ),
        (
            2,
            (t(), values(int_arg()))
                .prop_map(|(a, (r, v))| Call::SetInteger(a, r, v))
                .boxed(),
        ),
        (
            2,
            (t(), values(int_arg()))
                .prop_map(|(a, (r, v))| Call::SetBoolean(a, r, v))
                .boxed(),
        ),
        (
            1,
            (t(), refs(2))
                .prop_map(|(a, r)| Call::SetString(a, r))
                .boxed(),
        ),
        (
            3,
            (t(), state_arg(), prop::bool::weighted(0.05))
                .prop_map(|(target, into, null_pointer)| Call::GetFmuState {
                    target,
                    into,
                    null_pointer,
                })
                .boxed(),
        ),
        (
            3,
            (t(), state_arg())
                .prop_map(|(a, s)| Call::SetFmuState(a, s))
                .boxed(),
        ),
        (
            1,
            (t(), state_arg(), prop::bool::weighted(0.05))
                .prop_map(|(target, state, null_pointer)| Call::FreeFmuState {
                    target,
                    state,
                    null_pointer,
                })
                .boxed(),
        ),
        (
            1,
            (t(), state_arg(), prop::bool::weighted(0.1))
                .prop_map(|(target, state, null_size)| Call::SerializedFmuStateSize {
                    target,
                    state,
                    null_size,
                })
                .boxed(),
        ),
        (
            2,
            (
                t(),
                state_arg(),
                prop_oneof![
                    6 => Just(BufferArg::Exact),
                    1 => Just(BufferArg::Short),
                    1 => Just(BufferArg::Large),
                    1 => Just(BufferArg::Null)
                ],
            )
                .prop_map(|(a, s, b)| Call::SerializeFmuState(a, s, b))
                .boxed(),
        ),
        (
            2,
            (t(), bytes_arg(), state_arg(), prop::bool::weighted(0.05))
                .prop_map(
                    |(target, bytes, into, null_pointer)| Call::DeSerializeFmuState {
                        target,
                        bytes,
                        into,
                        null_pointer,
                    },
                )
                .boxed(),
        ),
        (
            2,
            (
                t(),
                refs(3),
                refs(3),
                prop::collection::vec(real_arg(), 0..4),
            )
                .prop_map(
                    |(target, unknowns, knowns, seeds)| Call::GetDirectionalDerivative {
                        target,
                        unknowns,
                        knowns,
                        seeds,
                    },
                )
                .boxed(),
        ),
        (
            1,
            (t(), refs(2))
                .prop_map(|(a, r)| Call::SetRealInputDerivatives(a, r))
                .boxed(),
        ),
        (
            1,
            (t(), refs(2))
                .prop_map(|(a, r)| Call::GetRealOutputDerivatives(a, r))
                .boxed(),
        ),
        (
            30,
            (t(), point_arg(), step_arg())
                .prop_map(|(target, point, step)| Call::DoStep {
                    target,
                    point,
                    step,
                })
                .boxed(),
        ),
        (1, t().prop_map(Call::CancelStep).boxed()),
        (
            2,
            (
                t(),
                0u8..5,
                prop_oneof![4 => 0u32..4, 1 => Just(4u32), 1 => Just(u32::MAX)],
                prop::bool::weighted(0.05),
            )
                .prop_map(|(target, which, kind, null_value)| Call::GetStatus {
                    target,
                    which,
                    kind,
                    null_value,
                })
                .boxed(),
        ),
    ])
}

/// A sequence of `1..=max` calls.
pub fn sequence(max: usize) -> BoxedStrategy<Vec<Call>> {
    prop::collection::vec(call(), 1..=max).boxed()
}
