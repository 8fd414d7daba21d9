//! What both standards share as plain data: which standard an instance was created by, the
//! status of a call, the states of the state machine, and its legality tables, one per standard
//! (a mask per function, written next to each other so that each table can be compared line by
//! line with the standard's). The core (`core.rs`) checks every call against them.

/// Which face created an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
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
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// FMI states (bit set), shared by both standards: FMI 2.0 stepComplete is FMI 3.0 Step Mode;
/// stepFailed is where FMI 2.0 goes after a Discarded step (FMI 3.0 stays in Step Mode); the
/// error state is FMI 2.0's error and, for FMI 3.0, Terminated as an fmi3Error leaves it (FMI
/// 3.0.2 §2.3.1: the masks allow there what Terminated allows).
pub mod st {
    pub const INSTANTIATED: u16 = 1 << 0;
    pub const INITIALIZATION: u16 = 1 << 1;
    pub const STEP_COMPLETE: u16 = 1 << 2;
    pub const STEP_FAILED: u16 = 1 << 3;
    pub const STEP_CANCELED: u16 = 1 << 4;
    pub const TERMINATED: u16 = 1 << 5;
    pub const ERROR: u16 = 1 << 6;
    pub const FATAL: u16 = 1 << 7;
    /// Model Exchange.
    pub const EVENT_MODE: u16 = 1 << 8;
    pub const CONTINUOUS_TIME_MODE: u16 = 1 << 9;
    /// FMI 3.0 Configuration Mode (never entered: no structural parameters).
    pub const CONFIGURATION: u16 = 1 << 10;
    /// Interface flags in a mask (not states): the function exists only for that interface.
    pub const ME_ONLY: u16 = 1 << 14;
    pub const CS_ONLY: u16 = 1 << 15;
    pub const ALL_BUT_FATAL: u16 = !(FATAL | ME_ONLY | CS_ONLY);
    pub const ANY: u16 = !(ME_ONLY | CS_ONLY);
}

/// The FMI 2.0 legality table (FMI 2.0.5 §3.2.3 Model Exchange, §4.2.4 Co-Simulation), one
/// mask per function. CS and ME states are disjoint, so one mask serves both interfaces.
pub mod mask {
    use super::st::*;
    const ME_RUN: u16 = EVENT_MODE | CONTINUOUS_TIME_MODE;
    pub const SET_DEBUG_LOGGING: u16 = ALL_BUT_FATAL;
    pub const FREE_INSTANCE: u16 = ANY;
    pub const SETUP_EXPERIMENT: u16 = INSTANTIATED;
    pub const ENTER_INITIALIZATION_MODE: u16 = INSTANTIATED;
    pub const EXIT_INITIALIZATION_MODE: u16 = INITIALIZATION;
    pub const TERMINATE: u16 = STEP_COMPLETE | STEP_FAILED | ME_RUN;
    pub const RESET: u16 = ALL_BUT_FATAL;
    pub const GET: u16 = INITIALIZATION | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | ME_RUN;
    pub const SET: u16 = INSTANTIATED | INITIALIZATION | STEP_COMPLETE | ME_RUN;
    pub const FMU_STATE: u16 = ALL_BUT_FATAL;
    pub const DIRECTIONAL_DERIVATIVE: u16 =
        INITIALIZATION | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | ME_RUN;
    pub const SET_REAL_INPUT_DERIVATIVES: u16 = CS_ONLY | INSTANTIATED | INITIALIZATION | STEP_COMPLETE;
    pub const GET_REAL_OUTPUT_DERIVATIVES: u16 =
        CS_ONLY | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    pub const DO_STEP: u16 = CS_ONLY | STEP_COMPLETE;
    pub const CANCEL_STEP: u16 = CS_ONLY;
    pub const GET_STATUS: u16 = CS_ONLY | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED;
    pub const ENTER_EVENT_MODE: u16 = ME_ONLY | ME_RUN;
    pub const NEW_DISCRETE_STATES: u16 = ME_ONLY | EVENT_MODE;
    pub const ENTER_CONTINUOUS_TIME_MODE: u16 = ME_ONLY | EVENT_MODE;
    pub const COMPLETED_INTEGRATOR_STEP: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    pub const SET_TIME: u16 = ME_ONLY | ME_RUN;
    pub const SET_CONTINUOUS_STATES: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    pub const GET_DERIVATIVES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    pub const GET_EVENT_INDICATORS: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    pub const GET_CONTINUOUS_STATES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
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
    pub const SET_DEBUG_LOGGING: u16 = ALL_BUT_FATAL;
    pub const FREE_INSTANCE: u16 = ANY;
    pub const ENTER_INITIALIZATION_MODE: u16 = INSTANTIATED;
    pub const EXIT_INITIALIZATION_MODE: u16 = INITIALIZATION;
    pub const ENTER_EVENT_MODE: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    pub const TERMINATE: u16 = STEP | ME_RUN;
    pub const RESET: u16 = ALL_BUT_FATAL;
    /// Instantiated included: start values (FMI 3.0.2 §2.3.2; see `check_has_start`).
    pub const GET: u16 = INSTANTIATED | INITIALIZATION | STEP | TERMINATED | ERROR | ME_RUN;
    pub const SET: u16 = INSTANTIATED | INITIALIZATION | STEP_COMPLETE | ME_RUN;
    pub const FMU_STATE: u16 = ALL_BUT_FATAL;
    pub const DERIVATIVES: u16 = INITIALIZATION | STEP | TERMINATED | ERROR | ME_RUN;
    pub const CONFIGURATION_MODE: u16 = INSTANTIATED | STEP_COMPLETE;
    pub const EXIT_CONFIGURATION_MODE: u16 = CONFIGURATION;
    pub const UPDATE_DISCRETE_STATES: u16 = ME_ONLY | EVENT_MODE;
    pub const ENTER_CONTINUOUS_TIME_MODE: u16 = ME_ONLY | EVENT_MODE;
    pub const COMPLETED_INTEGRATOR_STEP: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// Continuous-Time Mode only: FMI 3.0.2 §3.2.1 lists fmi3SetTime among the calls of
    /// Continuous-Time Mode, and the Event Mode of §2.3.6 does not list it.
    pub const SET_TIME: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    /// Continuous-Time Mode only (FMI 3.0.2 §3.2.1; Event Mode does not list it, as FMI 2.0's
    /// table does not: a re-initialized state is read with fmi3GetContinuousStates there).
    pub const SET_CONTINUOUS_STATES: u16 = ME_ONLY | CONTINUOUS_TIME_MODE;
    pub const GET_CONTINUOUS_STATE_DERIVATIVES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    pub const GET_EVENT_INDICATORS: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    pub const GET_CONTINUOUS_STATES: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    pub const GET_NOMINALS: u16 = ME_ONLY | INITIALIZATION | ME_RUN | TERMINATED | ERROR;
    pub const GET_NUMBER_OF: u16 = ME_ONLY | ALL_BUT_FATAL;
    pub const ENTER_STEP_MODE: u16 = CS_ONLY | EVENT_MODE;
    pub const GET_OUTPUT_DERIVATIVES: u16 = CS_ONLY | STEP | TERMINATED | ERROR;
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
