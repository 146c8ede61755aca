//! The FMI 2.0 Co-Simulation calling sequence (standard section 4.2.4), as one table of the
//! states in which each function may be called. Every entry point consults [`FmiFunction::allowed_in`].

/// The states of an FMU slave instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum FmiState {
    Instantiated = 0,
    InitializationMode = 1,
    StepComplete = 2,
    StepInProgress = 3,
    StepFailed = 4,
    StepCanceled = 5,
    Terminated = 6,
    Error = 7,
    Fatal = 8,
}

impl FmiState {
    const ALL: [FmiState; 9] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepInProgress,
        FmiState::StepFailed,
        FmiState::StepCanceled,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
    ];

    const fn bit(self) -> u16 {
        1 << self as u8
    }

    /// The state for a byte written by [`FmiState`] `as u8`.
    pub fn from_u8(value: u8) -> Option<Self> {
        Self::ALL.get(usize::from(value)).copied()
    }

    pub fn name(self) -> &'static str {
        match self {
            FmiState::Instantiated => "Instantiated",
            FmiState::InitializationMode => "InitializationMode",
            FmiState::StepComplete => "StepComplete",
            FmiState::StepInProgress => "StepInProgress",
            FmiState::StepFailed => "StepFailed",
            FmiState::StepCanceled => "StepCanceled",
            FmiState::Terminated => "Terminated",
            FmiState::Error => "Error",
            FmiState::Fatal => "Fatal",
        }
    }
}

/// The instance functions of the FMI 2.0 Co-Simulation API.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiFunction {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

use FmiState as S;

const INSTANTIATED: u16 = S::Instantiated.bit();
const INIT: u16 = S::InitializationMode.bit();
const STEP_COMPLETE: u16 = S::StepComplete.bit();
const IN_PROGRESS: u16 = S::StepInProgress.bit();
const FAILED: u16 = S::StepFailed.bit();
const CANCELED: u16 = S::StepCanceled.bit();
const TERMINATED: u16 = S::Terminated.bit();
const ERROR: u16 = S::Error.bit();
const FATAL: u16 = S::Fatal.bit();

/// States after instantiation in which the instance is intact (the standard's "x" columns of
/// fmi2FreeInstance, fmi2Reset and the FMU-state functions).
const ALIVE: u16 = INSTANTIATED | INIT | STEP_COMPLETE | FAILED | CANCELED | TERMINATED | ERROR;
/// Getters: from initialization mode on (values are for debugging only in the failure states).
const READABLE: u16 = INIT | STEP_COMPLETE | FAILED | CANCELED | TERMINATED | ERROR;

impl FmiFunction {
    /// The row of the table: the states in which the function may be called.
    const fn allowed_states(self) -> u16 {
        use FmiFunction as F;
        match self {
            F::SetDebugLogging => ALIVE | IN_PROGRESS,
            // Freeing is always possible, also after fmi2Fatal: a host must be able to clean up.
            F::FreeInstance => ALIVE | FATAL,
            F::SetupExperiment | F::EnterInitializationMode => INSTANTIATED,
            F::ExitInitializationMode => INIT,
            F::Terminate => STEP_COMPLETE | FAILED,
            F::Reset => ALIVE,
            F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => READABLE,
            F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => {
                INSTANTIATED | INIT | STEP_COMPLETE
            }
            F::GetFmuState
            | F::SetFmuState
            | F::FreeFmuState
            | F::SerializedFmuStateSize
            | F::SerializeFmuState
            | F::DeSerializeFmuState => ALIVE,
            F::GetDirectionalDerivative => READABLE,
            F::SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            F::GetRealOutputDerivatives => STEP_COMPLETE | FAILED | CANCELED | TERMINATED | ERROR,
            F::DoStep => STEP_COMPLETE,
            F::CancelStep => IN_PROGRESS,
            F::GetStatus
            | F::GetRealStatus
            | F::GetIntegerStatus
            | F::GetBooleanStatus
            | F::GetStringStatus => STEP_COMPLETE | IN_PROGRESS | FAILED | CANCELED | TERMINATED,
        }
    }

    /// May this function be called in `state`?
    pub const fn allowed_in(self, state: FmiState) -> bool {
        self.allowed_states() & state.bit() != 0
    }

    /// Every instance function, for exhaustive tests of the table.
    pub const ALL: [FmiFunction; 31] = {
        use FmiFunction as F;
        [
            F::SetDebugLogging,
            F::FreeInstance,
            F::SetupExperiment,
            F::EnterInitializationMode,
            F::ExitInitializationMode,
            F::Terminate,
            F::Reset,
            F::GetReal,
            F::GetInteger,
            F::GetBoolean,
            F::GetString,
            F::SetReal,
            F::SetInteger,
            F::SetBoolean,
            F::SetString,
            F::GetFmuState,
            F::SetFmuState,
            F::FreeFmuState,
            F::SerializedFmuStateSize,
            F::SerializeFmuState,
            F::DeSerializeFmuState,
            F::GetDirectionalDerivative,
            F::SetRealInputDerivatives,
            F::GetRealOutputDerivatives,
            F::DoStep,
            F::CancelStep,
            F::GetStatus,
            F::GetRealStatus,
            F::GetIntegerStatus,
            F::GetBooleanStatus,
            F::GetStringStatus,
        ]
    };

    /// The C name, e.g. `fmi2DoStep`.
    pub fn c_name(self) -> &'static str {
        use FmiFunction as F;
        match self {
            F::SetDebugLogging => "fmi2SetDebugLogging",
            F::FreeInstance => "fmi2FreeInstance",
            F::SetupExperiment => "fmi2SetupExperiment",
            F::EnterInitializationMode => "fmi2EnterInitializationMode",
            F::ExitInitializationMode => "fmi2ExitInitializationMode",
            F::Terminate => "fmi2Terminate",
            F::Reset => "fmi2Reset",
            F::GetReal => "fmi2GetReal",
            F::GetInteger => "fmi2GetInteger",
            F::GetBoolean => "fmi2GetBoolean",
            F::GetString => "fmi2GetString",
            F::SetReal => "fmi2SetReal",
            F::SetInteger => "fmi2SetInteger",
            F::SetBoolean => "fmi2SetBoolean",
            F::SetString => "fmi2SetString",
            F::GetFmuState => "fmi2GetFMUstate",
            F::SetFmuState => "fmi2SetFMUstate",
            F::FreeFmuState => "fmi2FreeFMUstate",
            F::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            F::SerializeFmuState => "fmi2SerializeFMUstate",
            F::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            F::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            F::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            F::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            F::DoStep => "fmi2DoStep",
            F::CancelStep => "fmi2CancelStep",
            F::GetStatus => "fmi2GetStatus",
            F::GetRealStatus => "fmi2GetRealStatus",
            F::GetIntegerStatus => "fmi2GetIntegerStatus",
            F::GetBooleanStatus => "fmi2GetBooleanStatus",
            F::GetStringStatus => "fmi2GetStringStatus",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_sequence_is_allowed() {
        use FmiFunction as F;
        assert!(F::SetupExperiment.allowed_in(S::Instantiated));
        assert!(F::SetReal.allowed_in(S::Instantiated));
        assert!(F::ExitInitializationMode.allowed_in(S::InitializationMode));
        assert!(F::DoStep.allowed_in(S::StepComplete));
        assert!(F::Terminate.allowed_in(S::StepComplete));
        assert!(F::FreeInstance.allowed_in(S::Terminated));
    }

    #[test]
    fn illegal_calls_are_rejected() {
        use FmiFunction as F;
        assert!(!F::DoStep.allowed_in(S::Instantiated));
        assert!(!F::DoStep.allowed_in(S::Terminated));
        assert!(!F::GetReal.allowed_in(S::Instantiated));
        assert!(!F::EnterInitializationMode.allowed_in(S::StepComplete));
        assert!(!F::SetReal.allowed_in(S::Terminated));
        for f in FmiFunction::ALL {
            // In fmi2Fatal nothing but freeing is allowed.
            assert_eq!(
                f.allowed_in(S::Fatal),
                f == F::FreeInstance,
                "{}",
                f.c_name()
            );
        }
    }

    #[test]
    fn state_bytes_round_trip() {
        for s in FmiState::ALL {
            assert_eq!(FmiState::from_u8(s as u8), Some(s));
        }
        assert_eq!(FmiState::from_u8(200), None);
    }

    /// The state table of the FMI 2.0 standard (section 4.2.4, Co-Simulation), typed in from
    /// the standard: one row per function, columns Instantiated, InitializationMode,
    /// StepComplete, StepInProgress, StepFailed, StepCanceled, Terminated, Error, Fatal.
    /// One deliberate deviation: fmi2FreeInstance is also allowed in Fatal (a host must be able
    /// to clean up).
    const STANDARD: [(&str, &str); 31] = [
        ("fmi2SetDebugLogging", "xxxxxxxx-"),
        ("fmi2FreeInstance", "xxx-xxxxx"),
        ("fmi2SetupExperiment", "x--------"),
        ("fmi2EnterInitializationMode", "x--------"),
        ("fmi2ExitInitializationMode", "-x-------"),
        ("fmi2Terminate", "--x-x----"),
        ("fmi2Reset", "xxx-xxxx-"),
        ("fmi2GetReal", "-xx-xxxx-"),
        ("fmi2GetInteger", "-xx-xxxx-"),
        ("fmi2GetBoolean", "-xx-xxxx-"),
        ("fmi2GetString", "-xx-xxxx-"),
        ("fmi2SetReal", "xxx------"),
        ("fmi2SetInteger", "xxx------"),
        ("fmi2SetBoolean", "xxx------"),
        ("fmi2SetString", "xxx------"),
        ("fmi2GetFMUstate", "xxx-xxxx-"),
        ("fmi2SetFMUstate", "xxx-xxxx-"),
        ("fmi2FreeFMUstate", "xxx-xxxx-"),
        ("fmi2SerializedFMUstateSize", "xxx-xxxx-"),
        ("fmi2SerializeFMUstate", "xxx-xxxx-"),
        ("fmi2DeSerializeFMUstate", "xxx-xxxx-"),
        ("fmi2GetDirectionalDerivative", "-xx-xxxx-"),
        ("fmi2SetRealInputDerivatives", "xxx------"),
        ("fmi2GetRealOutputDerivatives", "--x-xxxx-"),
        ("fmi2DoStep", "--x------"),
        ("fmi2CancelStep", "---x-----"),
        ("fmi2GetStatus", "--xxxxx--"),
        ("fmi2GetRealStatus", "--xxxxx--"),
        ("fmi2GetIntegerStatus", "--xxxxx--"),
        ("fmi2GetBooleanStatus", "--xxxxx--"),
        ("fmi2GetStringStatus", "--xxxxx--"),
    ];

    #[test]
    fn the_table_is_the_standards() {
        for f in FmiFunction::ALL {
            let (_, row) = STANDARD
                .iter()
                .find(|(name, _)| *name == f.c_name())
                .unwrap_or_else(|| panic!("{} is not a function of the standard", f.c_name()));
            for (state, mark) in FmiState::ALL.iter().zip(row.chars()) {
                assert_eq!(
                    f.allowed_in(*state),
                    mark == 'x',
                    "{} in {}",
                    f.c_name(),
                    state.name()
                );
            }
        }
        // Every row of the standard is a function of the table, once.
        let mut names: Vec<&str> = FmiFunction::ALL.iter().map(|f| f.c_name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), STANDARD.len());
    }

    #[test]
    fn state_names_are_the_standards() {
        let names = FmiState::ALL.map(FmiState::name);
        assert_eq!(
            names,
            [
                "Instantiated",
                "InitializationMode",
                "StepComplete",
                "StepInProgress",
                "StepFailed",
                "StepCanceled",
                "Terminated",
                "Error",
                "Fatal"
            ]
        );
    }
}
