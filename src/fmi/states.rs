//! What both standards share as plain data: which standard an instance was created by, the
//! status of a call, the states of the state machine, and its legality tables, one per standard
//! (a mask per function, written next to each other so that each table can be compared line by
//! line with the standard's). The core (`core.rs`) checks every call against them.

/// Which face created an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    /// Created by the FMI 2.0 face (fmi2Instantiate).
    Fmi2,
    /// Created by the FMI 3.0 face (fmi3Instantiate*).
    Fmi3,
}

impl Standard {
    /// "FMI 2.0" or "FMI 3.0".
    pub fn name(self) -> &'static str {
        match self {
            Standard::Fmi2 => "FMI 2.0",
            Standard::Fmi3 => "FMI 3.0",
        }
    }
}

/// The status of a call; the numbers are fmi2Status and fmi3Status alike (OK 0 … Fatal 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Status {
    /// fmi2OK / fmi3OK.
    Ok = 0,
    /// fmi2Warning / fmi3Warning.
    Warning = 1,
    /// fmi2Discard / fmi3Discard.
    Discard = 2,
    /// fmi2Error / fmi3Error.
    Error = 3,
    /// fmi2Fatal / fmi3Fatal.
    Fatal = 4,
}

/// FMI states (bit set), shared by both standards: FMI 2.0 stepComplete is FMI 3.0 Step Mode;
/// stepFailed is where FMI 2.0 goes after a Discarded step (FMI 3.0 stays in Step Mode); the
/// error state is FMI 2.0's error and, for FMI 3.0, Terminated as an fmi3Error leaves it (FMI
/// 3.0.2 §2.3.1: the masks allow there what Terminated allows).
pub mod st {
    /// Instantiated (after instantiate, before initialization).
    pub const INSTANTIATED: u16 = 1 << 0;
    /// Initialization Mode.
    pub const INITIALIZATION: u16 = 1 << 1;
    /// FMI 2.0 stepComplete, FMI 3.0 Step Mode.
    pub const STEP_COMPLETE: u16 = 1 << 2;
    /// FMI 2.0 stepFailed (after a Discarded step).
    pub const STEP_FAILED: u16 = 1 << 3;
    /// FMI 2.0 stepCanceled (never entered: no asynchronous steps).
    pub const STEP_CANCELED: u16 = 1 << 4;
    /// Terminated.
    pub const TERMINATED: u16 = 1 << 5;
    /// FMI 2.0 error (FMI 3.0: Terminated by an fmi3Error).
    pub const ERROR: u16 = 1 << 6;
    /// Fatal: only fmiFreeInstance is allowed.
    pub const FATAL: u16 = 1 << 7;
    /// Model Exchange.
    pub const EVENT_MODE: u16 = 1 << 8;
    /// Model Exchange Continuous-Time Mode.
    pub const CONTINUOUS_TIME_MODE: u16 = 1 << 9;
    /// FMI 3.0 Configuration Mode (never entered: no structural parameters).
    pub const CONFIGURATION: u16 = 1 << 10;
    /// Interface flags in a mask (not states): the function exists only for that interface.
    pub const ME_ONLY: u16 = 1 << 14;
    /// The function exists only for Co-Simulation.
    pub const CS_ONLY: u16 = 1 << 15;
    /// Every state but Fatal.
    pub const ALL_BUT_FATAL: u16 = !(FATAL | ME_ONLY | CS_ONLY);
    /// Every state.
    pub const ANY: u16 = !(ME_ONLY | CS_ONLY);
}

/// The FMI 2.0 legality table (FMI 2.0.5 §3.2.3 Model Exchange, §4.2.4 Co-Simulation), one
/// mask per function. CS and ME states are disjoint, so one mask serves both interfaces.
pub mod mask {
    use super::st::*;
    const ME_RUN: u16 = EVENT_MODE | CONTINUOUS_TIME_MODE;
    /// The states that allow fmi2SetDebugLogging.
    pub const SET_DEBUG_LOGGING: u16 = ALL_BUT_FATAL;
    /// The states that allow fmi2FreeInstance.
    pub const FREE_INSTANCE: u16 = ANY;
    /// The states that allow fmi2SetupExperiment.
    pub const SETUP_EXPERIMENT: u16 = INSTANTIATED;
    /// The states that allow fmi2EnterInitializationMode.
    pub const ENTER_INITIALIZATION_MODE: u16 = INSTANTIATED;
    /// The states that allow fmi2ExitInitializationMode.
    pub const EXIT_INITIALIZATION_MODE: u16 = INITIALIZATION;
    /// The states that allow fmi2Terminate.
    pub const TERMINATE: u16 = STEP_COMPLETE | STEP_FAILED | ME_RUN;
    /// The states that allow fmi2Reset.
    pub const RESET: u16 = ALL_BUT_FATAL;
    /// The states that allow fmi2GetReal, fmi2GetInteger, fmi2GetBoolean and fmi2GetString.
    pub const GET: u16 = INITIALIZATION | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | ME_RUN;
    /// The states that allow fmi2SetReal, fmi2SetInteger, fmi2SetBoolean and fmi2SetString.
    pub const SET: u16 = INSTANTIATED | INITIALIZATION | STEP_COMPLETE | ME_RUN;
    /// The states that allow fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and the (de)serialization functions.
    pub const FMU_STATE: u16 = ALL_BUT_FATAL;
    /// The states that allow fmi2GetDirectionalDerivative.
    pub const DIRECTIONAL_DERIVATIVE: u16 =
        INITIALIZATION | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | ME_RUN;
    /// The states that allow fmi2SetRealInputDerivatives.
    pub const SET_REAL_INPUT_DERIVATIVES: u16 = CS_ONLY | INSTANTIATED | INITIALIZATION | STEP_COMPLETE;
    /// The states that allow fmi2GetRealOutputDerivatives.
    pub const GET_REAL_OUTPUT_DERIVATIVES: u16 =
        CS_ONLY | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    /// The states that allow fmi2DoStep.
    pub const DO_STEP: u16 = CS_ONLY | STEP_COMPLETE;
    /// The states that allow fmi2CancelStep.
    pub const CANCEL_STEP: u16 = CS_ONLY;
    /// The states that allow fmi2GetStatus and its typed variants.
    pub const GET_STATUS: u16 = CS_ONLY | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED;
    /// The states that allow fmi2EnterEventMode.
    pub const ENTER_EVENT_MODE: u16 = ME_ONLY | ME_RUN;
    /// The states that allow fmi2NewDiscreteStates.
    pub const NEW_DISCRETE_STATES: u16 = ME_ONLY | EVENT_MODE;
    /// The states that allow fmi2EnterContinuousTimeMode.
    pub const ENTER_CONTINUOUS_TIME_MODE: u16 = ME_ONLY | EVENT_MODE;
    /// The states that allow fmi2CompletedIntegratorStep.
    pub const COMPLETED_INTEGRATOR_STEP: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// The states that allow fmi2SetTime.
    pub const SET_TIME: u16 = ME_ONLY | ME_RUN;
    /// The states that allow fmi2SetContinuousStates.
    pub const SET_CONTINUOUS_STATES: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// The states that allow fmi2GetDerivatives.
    pub const GET_DERIVATIVES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    /// The states that allow fmi2GetEventIndicators.
    pub const GET_EVENT_INDICATORS: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    /// The states that allow fmi2GetContinuousStates.
    pub const GET_CONTINUOUS_STATES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    /// The states that allow fmi2GetNominalsOfContinuousStates.
    pub const GET_NOMINALS: u16 = ME_ONLY | INSTANTIATED | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
}

/// The FMI 3.0 legality table (FMI 3.0.2 §3.2 Model Exchange, §4.2 Co-Simulation without event
/// mode: Initialization Mode → Step Mode), one mask per function. Step Mode is `STEP_COMPLETE`,
/// also after a Discarded step (FMI 3.0 has no step-failed state); `STEP_FAILED` stays in the masks
/// only for FMU states saved there by earlier builds.
pub mod mask3 {
    use super::st::*;
    const ME_RUN: u16 = EVENT_MODE | CONTINUOUS_TIME_MODE;
    const STEP: u16 = STEP_COMPLETE | STEP_FAILED;
    /// The states that allow fmi3SetDebugLogging.
    pub const SET_DEBUG_LOGGING: u16 = ALL_BUT_FATAL;
    /// The states that allow fmi3FreeInstance.
    pub const FREE_INSTANCE: u16 = ANY;
    /// The states that allow fmi3EnterInitializationMode.
    pub const ENTER_INITIALIZATION_MODE: u16 = INSTANTIATED;
    /// The states that allow fmi3ExitInitializationMode.
    pub const EXIT_INITIALIZATION_MODE: u16 = INITIALIZATION;
    /// The states that allow fmi3EnterEventMode.
    pub const ENTER_EVENT_MODE: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// The states that allow fmi3Terminate.
    pub const TERMINATE: u16 = STEP | ME_RUN;
    /// The states that allow fmi3Reset.
    pub const RESET: u16 = ALL_BUT_FATAL;
    /// Instantiated included: start values (FMI 3.0.2 §2.3.2; see `check_has_start`).
    pub const GET: u16 = INSTANTIATED | INITIALIZATION | STEP | TERMINATED | ERROR | ME_RUN;
    /// The states that allow fmi3SetFloat64 and the other typed setters.
    pub const SET: u16 = INSTANTIATED | INITIALIZATION | STEP_COMPLETE | ME_RUN;
    /// The states that allow fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState and the (de)serialization functions.
    pub const FMU_STATE: u16 = ALL_BUT_FATAL;
    /// The states that allow fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative.
    pub const DERIVATIVES: u16 = INITIALIZATION | STEP | TERMINATED | ERROR | ME_RUN;
    /// The states that allow fmi3EnterConfigurationMode.
    pub const CONFIGURATION_MODE: u16 = INSTANTIATED | STEP_COMPLETE;
    /// The states that allow fmi3ExitConfigurationMode.
    pub const EXIT_CONFIGURATION_MODE: u16 = CONFIGURATION;
    /// The states that allow fmi3UpdateDiscreteStates.
    pub const UPDATE_DISCRETE_STATES: u16 = ME_ONLY | EVENT_MODE;
    /// The states that allow fmi3EnterContinuousTimeMode.
    pub const ENTER_CONTINUOUS_TIME_MODE: u16 = ME_ONLY | EVENT_MODE;
    /// The states that allow fmi3CompletedIntegratorStep.
    pub const COMPLETED_INTEGRATOR_STEP: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// Continuous-Time Mode only: FMI 3.0.2 §3.2.1 lists fmi3SetTime among the calls of
    /// Continuous-Time Mode, and the Event Mode of §2.3.6 does not list it.
    pub const SET_TIME: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// Continuous-Time Mode only (FMI 3.0.2 §3.2.1; Event Mode does not list it, as FMI 2.0's
    /// table does not: a re-initialized state is read with fmi3GetContinuousStates there).
    pub const SET_CONTINUOUS_STATES: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// The states that allow fmi3GetContinuousStateDerivatives.
    pub const GET_CONTINUOUS_STATE_DERIVATIVES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    /// The states that allow fmi3GetEventIndicators.
    pub const GET_EVENT_INDICATORS: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    /// The states that allow fmi3GetContinuousStates.
    pub const GET_CONTINUOUS_STATES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    /// The states that allow fmi3GetNominalsOfContinuousStates.
    pub const GET_NOMINALS: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    /// The states that allow fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
    pub const GET_NUMBER_OF: u16 = ME_ONLY | ALL_BUT_FATAL;
    /// The states that allow fmi3EnterStepMode.
    pub const ENTER_STEP_MODE: u16 = CS_ONLY | EVENT_MODE;
    /// The states that allow fmi3GetOutputDerivatives.
    pub const GET_OUTPUT_DERIVATIVES: u16 = CS_ONLY | STEP | TERMINATED | ERROR;
    /// The states that allow fmi3DoStep.
    pub const DO_STEP: u16 = CS_ONLY | STEP_COMPLETE;
    /// Functions of capabilities the descriptions do not declare (clocks, scheduled execution,
    /// variable dependencies): wherever called, one log line and fmi3Error.
    pub const UNSUPPORTED: u16 = ALL_BUT_FATAL;
}

/// The state's name in the instance's standard: FMI 3.0 calls Step Mode what FMI 2.0 calls
/// stepComplete, and the state an fmi3Error leaves Terminated (FMI 3.0.2 §2.3.1: "If any function
/// called in super state FMU State Setable returns fmi3Error, the FMU enters state Terminated";
/// FMI 2.0.5 §2.1.3 calls it error). FMI 2.0 names as [`state_name`].
pub fn state_name_in(standard: Standard, s: u16) -> &'static str {
    match (standard, s) {
        (Standard::Fmi3, st::STEP_COMPLETE | st::STEP_FAILED) => "stepMode",
        (Standard::Fmi3, st::ERROR) => "terminated",
        _ => state_name(s),
    }
}

/// The state's FMI 2.0 name ("instantiated", "stepComplete", ...).
pub fn state_name(s: u16) -> &'static str {
    match s {
        st::INSTANTIATED => "instantiated",
        st::INITIALIZATION => "initializationMode",
        st::STEP_COMPLETE => "stepComplete",
        st::STEP_FAILED => "stepFailed",
        st::STEP_CANCELED => "stepCanceled",
        st::TERMINATED => "terminated",
        st::ERROR => "error",
        st::EVENT_MODE => "eventMode",
        st::CONTINUOUS_TIME_MODE => "continuousTimeMode",
        st::CONFIGURATION => "configurationMode",
        _ => "fatal",
    }
}
