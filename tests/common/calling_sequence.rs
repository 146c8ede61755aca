//! The FMI 2.0 Co-Simulation calling sequence as the standard tabulates it, shared by the
//! conformance tests and the random call sequences (an independent transcription: the
//! crate's own table, `src/fmi/state_machine.rs`, is what these tests check).

use super::Reachable;

/// The instance functions (fmi2FreeInstance, allowed in every reachable state, is exercised
/// by every test's Drop).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum F {
    SetDebugLogging,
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

pub const ALL_FUNCTIONS: [F; 30] = [
    F::SetDebugLogging,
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
];

/// FMI 2.0.4, section 4.2.4, the table of the Co-Simulation calling sequence, columns
/// instantiated, initializationMode, stepComplete, stepFailed, terminated, error ("x" =
/// allowed), transcribed from the standard (not from the crate).
pub fn standard_allows(f: F, s: Reachable) -> bool {
    use Reachable::*;
    let (inst, init, step, failed, term, err) = match f {
        F::SetDebugLogging => (1, 1, 1, 1, 1, 1),
        F::SetupExperiment => (1, 0, 0, 0, 0, 0),
        F::EnterInitializationMode => (1, 0, 0, 0, 0, 0),
        F::ExitInitializationMode => (0, 1, 0, 0, 0, 0),
        F::Terminate => (0, 0, 1, 1, 0, 0),
        F::Reset => (1, 1, 1, 1, 1, 1),
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => (0, 1, 1, 1, 1, 1),
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => (1, 1, 1, 0, 0, 0),
        F::GetFmuState
        | F::SetFmuState
        | F::FreeFmuState
        | F::SerializedFmuStateSize
        | F::SerializeFmuState
        | F::DeSerializeFmuState => (1, 1, 1, 1, 1, 1),
        F::GetDirectionalDerivative => (0, 1, 1, 1, 1, 1),
        F::SetRealInputDerivatives => (1, 1, 1, 0, 0, 0),
        F::GetRealOutputDerivatives => (0, 0, 1, 1, 1, 1),
        F::DoStep => (0, 0, 1, 0, 0, 0),
        // Only in stepInProgress, which a synchronous FMU never reaches.
        F::CancelStep => (0, 0, 0, 0, 0, 0),
        F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => (0, 0, 1, 1, 1, 0),
    };
    let flag = match s {
        Instantiated => inst,
        InitializationMode => init,
        StepComplete => step,
        StepFailed => failed,
        Terminated => term,
        Error => err,
    };
    flag == 1
}
