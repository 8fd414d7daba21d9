//! The FMI core both faces (`crate::fmi2`, `crate::fmi3`) are thin layers over: the instance,
//! the state machine with one legality-mask table per standard, the variable lookup (FMI 2.0
//! scalars; FMI 3.0 variables, arrays included, expanded to those scalars), logging with the
//! slaves' notes, panic containment with the chained panic hook, and the operations every
//! export is one call to. The FMU-state format is in `fmu_state.rs`.
//!
//! It knows the standards only through [`Standard`], the two logger callback types and the two
//! mask tables; it never sees physics (that is the [`Slave`]'s) and never exports a symbol.

use super::description::{Causality, Initial, Var3, VarType, Variability};
use super::slave::{self, Failure, Slave, SlaveError};
use super::{command, controller, generated, lqi, plant};
use std::cell::RefCell;
use std::ffi::{CString, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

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

pub type CallResult = Result<Status, SlaveError>;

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

/// Declared log categories (modelDescription `LogCategories`), in bit order.
pub const LOG_CATEGORIES: [&str; 6] =
    ["logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logFmiCalls"];
pub const CAT_EVENTS: usize = 0;
/// Every declared category's bit.
pub const ALL_CATEGORIES: u32 = (1 << LOG_CATEGORIES.len()) - 1;
const CAT_FMI_CALLS: usize = 5;

/// The importer's logger, as each standard passes it.
#[derive(Clone, Copy)]
pub enum Logger {
    /// FMI 2.0: variadic, with the instance name and a format string.
    Fmi2 { logger: fmi_sys::fmi2::fmi2CallbackLogger, env: *mut c_void },
    /// FMI 3.0: a finished message.
    Fmi3 { logger: fmi_sys::fmi3::fmi3LogMessageCallback, env: *mut c_void },
}

impl Logger {
    pub fn standard(&self) -> Standard {
        match self {
            Logger::Fmi2 { .. } => Standard::Fmi2,
            Logger::Fmi3 { .. } => Standard::Fmi3,
        }
    }

    /// Log one line (FMI 2.0 always with "%s" as the format).
    pub fn log(&self, name: &CString, status: Status, category: &str, msg: &str) {
        let cat = cstring(category);
        let m = cstring(msg);
        match *self {
            Logger::Fmi2 { logger: Some(logger), env } => {
                // SAFETY: the importer's variadic callback; "%s" consumes exactly the one C string
                // passed, and every pointer is valid for the duration of the call.
                unsafe { logger(env, name.as_ptr(), status as u32, cat.as_ptr(), c"%s".as_ptr(), m.as_ptr()) };
            }
            Logger::Fmi3 { logger: Some(logger), env } => {
                // SAFETY: the importer's callback; both strings are valid for the call.
                unsafe { logger(env, status as u32, cat.as_ptr(), m.as_ptr()) };
            }
            _ => {}
        }
    }
}

/// One FMU instance, of either standard.
pub struct Instance {
    pub name: CString,
    pub logger: Logger,
    pub debug: bool,
    pub categories: u32,
    pub state: u16,
    pub slave: Box<dyn Slave>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub time: f64,
    pub last_successful_time: f64,
    /// The model could not complete a step (fmi2Terminated answers true).
    pub model_terminated: bool,
    /// Instantiated as Model Exchange.
    pub model_exchange: bool,
}

// The callbacks' environment pointer belongs to the importer, which may call from any thread.
unsafe impl Send for Instance {}

thread_local! {
    /// Where the last panic on this thread happened, for the Fatal log line.
    static PANIC_LOCATION: RefCell<Option<String>> = const { RefCell::new(None) };
    /// Depth of FMI calls on this thread's stack: the hook is silent only inside them.
    static IN_FMI_CALL: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

/// The panic hook is process-global, and this library may share its process with a host that
/// has its own (a Rust benchmark, a fuzzer, a Python interpreter with a native module). So it
/// is installed once, at the first instantiation of either standard, and wraps the hook that
/// was in place: a panic inside an FMI call (which `catch_unwind` turns into Fatal and a log
/// line) only records its location for that line and prints nothing; any other panic goes to
/// the previous hook unchanged, so the host sees its own panics exactly as before.
pub fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The previous hook lives in a static and the new hook is a plain function, so that
        // installing allocates nothing (std's default hook is a zero-sized box): a host that
        // unloads the library (dlclose) is left with no heap block that only the library's
        // statics referenced (valgrind would count it as lost).
        let _ = PREVIOUS_HOOK.set(std::panic::take_hook());
        std::panic::set_hook(Box::new(chained_hook));
    });
}

type PanicHook = Box<dyn Fn(&std::panic::PanicHookInfo<'_>) + Send + Sync + 'static>;

static PREVIOUS_HOOK: std::sync::OnceLock<PanicHook> = std::sync::OnceLock::new();

fn chained_hook(info: &std::panic::PanicHookInfo<'_>) {
    if IN_FMI_CALL.with(|d| d.get()) > 0 {
        let loc = info.location().map(|l| format!("{}:{}", l.file(), l.line()));
        PANIC_LOCATION.with(|p| *p.borrow_mut() = loc);
    } else if let Some(previous) = PREVIOUS_HOOK.get() {
        previous(info);
    }
}

/// Marks this thread as inside an FMI call while alive (also when unwinding).
pub struct InFmiCall;

impl InFmiCall {
    pub fn enter() -> Self {
        IN_FMI_CALL.with(|d| d.set(d.get() + 1));
        InFmiCall
    }
}

impl Drop for InFmiCall {
    fn drop(&mut self) {
        IN_FMI_CALL.with(|d| d.set(d.get().saturating_sub(1)));
    }
}

pub fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("no NUL")
}

impl Instance {
    pub fn standard(&self) -> Standard {
        self.logger.standard()
    }

    /// Log one line of a declared category. FMI 2.0 always passes status lines (Warning, Discard,
    /// Error, Fatal) to the logger: FMI 2.0.5 §2.1.5 switches only *debug* logging with loggingOn
    /// and fmi2SetDebugLogging. FMI 3.0 passes a line only if its category is enabled: FMI 3.0.2
    /// §2.3.1, "If loggingOn == fmi3False, then any logging is disabled and the logMessage
    /// callback function is not called by the FMU", and "logMessage should only be called for log
    /// categories that were enabled by a call to fmi3SetDebugLogging or via loggingOn ==
    /// fmi3True in fmi3Instantiate".
    pub fn log(&self, status: Status, category: &str, msg: &str) {
        if self.standard() == Standard::Fmi3
            && let Some(cat) = LOG_CATEGORIES.iter().position(|c| *c == category)
            && self.categories & (1 << cat) == 0
        {
            return;
        }
        self.logger.log(&self.name, status, category, msg);
    }

    /// Is the debug category `cat` on? FMI 2.0: debug logging on and the category selected;
    /// FMI 3.0: the category enabled (FMI 3.0 has no separate debug switch).
    fn category_on(&self, cat: usize) -> bool {
        match self.standard() {
            Standard::Fmi2 => self.debug && self.categories & (1 << cat) != 0,
            Standard::Fmi3 => self.categories & (1 << cat) != 0,
        }
    }

    pub fn log_debug(&self, cat: usize, msg: &str) {
        if self.category_on(cat) {
            self.log(Status::Ok, LOG_CATEGORIES[cat], msg);
        }
    }

    fn fail(&mut self, func: &str, e: &SlaveError) -> Status {
        match e.status {
            Failure::Discard => {
                self.log(Status::Discard, "logStatusDiscard", &format!("{func}: {}", e.message));
                Status::Discard
            }
            Failure::Error => {
                self.log(Status::Error, "logStatusError", &format!("{func}: {}", e.message));
                self.state = st::ERROR;
                Status::Error
            }
        }
    }
}

/// Run a closure with panics contained (instantiation and free, which have no instance yet or
/// any more): a panic gives `None`.
pub fn contained<T>(f: impl FnOnce() -> T) -> Option<T> {
    install_panic_hook();
    let _guard = InFmiCall::enter();
    catch_unwind(AssertUnwindSafe(f)).ok()
}

/// The generic wrapper of every instance function of both faces: null check, standard check,
/// state check against `allowed`, `catch_unwind`, the slave's notes as warnings, status mapping.
pub fn call(
    c: *mut c_void,
    standard: Standard,
    func: &str,
    allowed: u16,
    body: impl FnOnce(&mut Instance) -> CallResult,
) -> Status {
    if c.is_null() {
        return Status::Error;
    }
    // SAFETY: a non-null instance is a pointer this library returned from an instantiate
    // function and the importer has not freed; instances are not shared between threads
    // concurrently (FMI 2.0 §2.1.5, FMI 3.0 §2.2.1).
    let inst = unsafe { &mut *(c as *mut Instance) };
    if inst.state == st::FATAL {
        return Status::Error;
    }
    if inst.standard() != standard {
        inst.log(
            Status::Error,
            "logStatusError",
            &format!("{func}: this instance was created by the {} interface", inst.standard().name()),
        );
        return Status::Error;
    }
    let wrong_interface =
        (allowed & st::ME_ONLY != 0 && !inst.model_exchange) || (allowed & st::CS_ONLY != 0 && inst.model_exchange);
    // An illegal call is an Error like any other, and so changes the state (issue 21, "Also"):
    // FMI 2.0.5 §2.1.3, after fmi2Error "the simulation cannot be continued with this FMU
    // instance" (fmi2SetFMUstate, fmi2Reset or fmi2FreeInstance); FMI 3.0.2 §2.3.1, "If any
    // function called in super state FMU State Setable returns fmi3Error, the FMU enters state
    // Terminated". The Reference FMUs do the same (their state check fails into CALL(Error)).
    if inst.state & allowed == 0 || wrong_interface {
        inst.log(Status::Error, "logStatusError", &format!("{func}: Illegal call sequence."));
        inst.state = st::ERROR;
        return Status::Error;
    }
    inst.log_debug(CAT_FMI_CALLS, func);
    let outcome = {
        let _guard = InFmiCall::enter();
        catch_unwind(AssertUnwindSafe(|| body(inst)))
    };
    match outcome {
        Ok(result) => {
            // What the slave noted while computing (a fallback, a value it could not compute)
            // is a warning: the call did what was asked, but not everything is as usual.
            let notes = inst.slave.take_notes();
            for n in &notes {
                inst.log(Status::Warning, "logStatusWarning", &format!("{func}: {n}"));
            }
            match result {
                Ok(Status::Ok) if !notes.is_empty() => Status::Warning,
                Ok(status) => status,
                Err(e) => inst.fail(func, &e),
            }
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic".into());
            let loc = PANIC_LOCATION.with(|p| p.borrow_mut().take()).map(|l| format!(" at {l}")).unwrap_or_default();
            inst.log(Status::Fatal, "logStatusFatal", &format!("{func}: internal error (panic{loc}): {what}"));
            inst.state = st::FATAL;
            Status::Fatal
        }
    }
}

/// The body of a function whose capability is not declared: one log line, Error.
pub fn unsupported(func: &'static str) -> impl FnOnce(&mut Instance) -> CallResult {
    move |_| {
        Err(SlaveError::error(format!("{func} is not supported by this FMU (see its modelDescription capabilities)")))
    }
}

/// Checked view of an importer array (null only allowed when n = 0).
///
/// # Safety
/// `p` must point to `n` valid elements when non-null.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], SlaveError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(SlaveError::error(format!("{what} is NULL with n = {n}")));
    }
    // SAFETY: the caller guarantees n valid elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// `p` must point to `n` writable elements when non-null.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], SlaveError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(SlaveError::error(format!("{what} is NULL with n = {n}")));
    }
    // SAFETY: the caller guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Write through an importer's out-pointer.
///
/// # Safety
/// `p` is NULL or points to one writable `T`.
pub unsafe fn put<T>(p: *mut T, v: T, what: &str) -> Result<(), SlaveError> {
    if p.is_null() {
        return Err(SlaveError::error(format!("{what} is NULL")));
    }
    // SAFETY: non-null, one writable T (the caller's contract).
    unsafe { *p = v };
    Ok(())
}

/// May this variable be set in this state? (FMI 2.0.5 §4.2.4 fmi2SetXXX footnotes; FMI 3.0.2
/// §2.2.9 has the same rules for the variables these FMUs declare.)
fn settable(state: u16, causality: Causality, variability: Variability, initial: Initial) -> bool {
    if variability == Variability::Constant {
        return false;
    }
    match state {
        st::INSTANTIATED => causality == Causality::Input || matches!(initial, Initial::Exact | Initial::Approx),
        st::INITIALIZATION => causality == Causality::Input || initial == Initial::Exact,
        st::STEP_COMPLETE | st::EVENT_MODE => {
            causality == Causality::Input || (causality == Causality::Parameter && variability == Variability::Tunable)
        }
        st::CONTINUOUS_TIME_MODE => causality == Causality::Input && variability == Variability::Continuous,
        _ => false,
    }
}

pub fn check_settable(inst: &Instance, ty: VarType, vrs: &[u32]) -> Result<(), SlaveError> {
    for &vr in vrs {
        let meta = inst
            .slave
            .describe(ty, vr)
            .ok_or_else(|| SlaveError::error(format!("unknown {ty:?} value reference {vr}")))?;
        if !settable(inst.state, meta.causality, meta.variability, meta.initial) {
            return Err(SlaveError::error(format!(
                "variable {} ({:?}, {:?}) cannot be set in state {}",
                meta.name,
                meta.causality,
                meta.variability,
                state_name(inst.state)
            )));
        }
    }
    Ok(())
}

/// Does the variable have a start value (FMI 2.0.5 §2.2.7 defaults of `initial`: parameters
/// and inputs have one, calculated variables do not)?
fn has_start(meta: &super::slave::VarMeta) -> bool {
    match meta.initial {
        Initial::Exact | Initial::Approx => true,
        Initial::Calculated => false,
        Initial::Unset => {
            matches!(meta.causality, Causality::Parameter | Causality::Input)
                || meta.variability == Variability::Constant
        }
    }
}

/// FMI 3.0 allows fmi3Get{VariableType} in Instantiated to read start values (FMI 3.0.2 §2.3.2,
/// state Instantiated: "Get variable start values as defined in modelDescription.xml"; the state
/// table of fmi-standard issue #1278; the Reference FMUs' masks). A variable without a start value
/// (initial = calculated: outputs, calculated parameters) has nothing to return before
/// initialization and is refused with a message naming it. No effect in other states (and in FMI
/// 2.0 the mask keeps Instantiated out: FMI 2.0.5 §4.2.4 does not allow fmi2GetXXX there).
fn check_has_start(inst: &Instance, ty: VarType, vrs: &[u32]) -> Result<(), SlaveError> {
    if inst.state != st::INSTANTIATED {
        return Ok(());
    }
    for &vr in vrs {
        let meta = inst
            .slave
            .describe(ty, vr)
            .ok_or_else(|| SlaveError::error(format!("unknown {ty:?} value reference {vr}")))?;
        if !has_start(&meta) {
            return Err(SlaveError::error(format!(
                "variable {} ({:?}, initial = calculated) has no start value to get in Instantiated; \
                 it is computed from Initialization Mode on",
                meta.name, meta.causality
            )));
        }
    }
    Ok(())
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

/// A slave of `kind` at its start values.
pub fn default_slave(kind: slave::Kind) -> Box<dyn Slave> {
    match kind {
        slave::Kind::Plant => Box::new(plant::PlantSlave::default()),
        slave::Kind::LqrRigid => Box::new(controller::ControllerSlave::new(false)),
        slave::Kind::LqrFlexible => Box::new(controller::ControllerSlave::new(true)),
        slave::Kind::LqiScheduled => Box::new(lqi::LqiSlave::default()),
        slave::Kind::Command => Box::new(command::CommandSlave::default()),
    }
}

/// The FMUs this library serves, by GUID (FMI 2.0) or instantiation token (FMI 3.0, the
/// same string).
fn kind_of(token: &str) -> Option<slave::Kind> {
    if token == generated::hypersonic_vehicle::GUID {
        Some(slave::Kind::Plant)
    } else if token == generated::lqr_rigid::GUID {
        Some(slave::Kind::LqrRigid)
    } else if token == generated::lqr_flexible::GUID {
        Some(slave::Kind::LqrFlexible)
    } else if token == generated::lqi_scheduled::GUID {
        Some(slave::Kind::LqiScheduled)
    } else if token == generated::command::GUID {
        Some(slave::Kind::Command)
    } else {
        None
    }
}

/// The FMI 3.0 variables of an FMU kind.
pub fn fmi3_variables(kind: slave::Kind) -> &'static [Var3] {
    match kind {
        slave::Kind::Plant => generated::hypersonic_vehicle::FMI3_VARIABLES,
        slave::Kind::LqrRigid => generated::lqr_rigid::FMI3_VARIABLES,
        slave::Kind::LqrFlexible => generated::lqr_flexible::FMI3_VARIABLES,
        slave::Kind::LqiScheduled => generated::lqi_scheduled::FMI3_VARIABLES,
        slave::Kind::Command => generated::command::FMI3_VARIABLES,
    }
}

/// Create an instance, or log why not and give None. `name` is the importer's instance name
/// (None: NULL or empty), `token` the GUID / instantiation token (None: NULL).
pub fn instantiate(
    logger: Logger,
    name: Option<CString>,
    token: Option<String>,
    model_exchange: bool,
    logging_on: bool,
) -> Option<Box<Instance>> {
    let func = match (logger.standard(), model_exchange) {
        (Standard::Fmi2, _) => "fmi2Instantiate",
        (Standard::Fmi3, true) => "fmi3InstantiateModelExchange",
        (Standard::Fmi3, false) => "fmi3InstantiateCoSimulation",
    };
    let shown = name.clone().unwrap_or_else(|| c"(unnamed)".to_owned());
    let refuse = |msg: String| {
        logger.log(&shown, Status::Error, "logStatusError", &format!("{func}: {msg}"));
        None
    };
    let Some(name) = name else { return refuse("instanceName must be a non-empty string".into()) };
    let what = if logger.standard() == Standard::Fmi2 { "GUID" } else { "instantiationToken" };
    let Some(token) = token else { return refuse(format!("{what} is NULL")) };
    let Some(kind) = kind_of(&token) else {
        return refuse(format!(
            "unknown {what} {token}; this library serves HypersonicVehicle {}, LqrRigid {}, LqrFlexible {}, LqiScheduled {}, Command {}",
            generated::hypersonic_vehicle::GUID,
            generated::lqr_rigid::GUID,
            generated::lqr_flexible::GUID,
            generated::lqi_scheduled::GUID,
            generated::command::GUID
        ));
    };
    let mut slave = default_slave(kind);
    slave.set_model_exchange(model_exchange);
    let inst = Box::new(Instance {
        name,
        logger,
        debug: logging_on,
        // FMI 3.0: loggingOn enables the vendor-defined set (here all declared categories) or
        // none; FMI 2.0: loggingOn is the debug switch, every category selected.
        categories: if logger.standard() == Standard::Fmi3 && !logging_on { 0 } else { ALL_CATEGORIES },
        state: st::INSTANTIATED,
        slave,
        start_time: 0.0,
        stop_time: None,
        time: 0.0,
        last_successful_time: 0.0,
        model_terminated: false,
        model_exchange,
    });
    inst.log_debug(
        CAT_EVENTS,
        &format!(
            "{func}: {kind:?}, {} {}",
            logger.standard().name(),
            if model_exchange { "Model Exchange" } else { "Co-Simulation" }
        ),
    );
    Some(inst)
}

/// Free an instance returned by [`instantiate`] (as a raw pointer).
///
/// # Safety
/// `c` is NULL or such an instance, not used afterwards.
pub unsafe fn free_instance(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    // SAFETY: created by Box::into_raw at instantiation; the importer gives it up here.
    contained(|| drop(unsafe { Box::from_raw(c as *mut Instance) }));
}

/// The operations both faces call: one each.
impl Instance {
    pub fn set_debug_logging(&mut self, on: bool, names: &[String]) -> CallResult {
        let mut bits = 0u32;
        for name in names {
            let i = LOG_CATEGORIES.iter().position(|c| c == name).ok_or_else(|| {
                SlaveError::error(format!("unknown log category '{name}'; declared: {}", LOG_CATEGORIES.join(", ")))
            })?;
            bits |= 1 << i;
        }
        match self.standard() {
            // FMI 2.0.5 §2.1.5: "If loggingOn = fmi2True, debug logging is enabled, otherwise
            // it is switched off. If loggingOn = fmi2True and nCategories = 0, then all debug
            // messages shall be output. If loggingOn = fmi2True and nCategories > 0, then only
            // debug messages according to the categories argument shall be output."
            Standard::Fmi2 => {
                self.debug = on;
                self.categories = if names.is_empty() { ALL_CATEGORIES } else { bits };
            }
            // FMI 3.0.2 §2.3.1: "If loggingOn == fmi3True, debug logging is enabled for the log
            // categories specified in categories, otherwise it is disabled. [...] If nCategories
            // == 0, loggingOn applies to all log categories": each call switches the categories
            // it names, and only those.
            Standard::Fmi3 => {
                let named = if names.is_empty() { ALL_CATEGORIES } else { bits };
                self.categories = if on { self.categories | named } else { self.categories & !named };
                self.debug = self.categories != 0;
            }
        }
        Ok(Status::Ok)
    }

    /// The experiment (fmi2SetupExperiment; the arguments of fmi3EnterInitializationMode).
    pub fn setup_experiment(
        &mut self,
        func: &str,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> CallResult {
        if !start_time.is_finite() {
            return Err(SlaveError::error(format!("startTime must be finite but was {start_time}")));
        }
        if let Some(stop) = stop_time
            && !(stop.is_finite() && stop >= start_time)
        {
            return Err(SlaveError::error(format!(
                "stopTime must be finite and >= startTime = {start_time} but was {stop}"
            )));
        }
        self.start_time = start_time;
        self.time = start_time;
        self.stop_time = stop_time;
        // The host's relative tolerance is a hint the standard lets a Co-Simulation FMU ignore
        // (FMI 2.0.5 §4.2.1, "may be used"); in Model Exchange the host's own integrator uses it.
        // The plant's integrator tolerance is its `tolerance` parameter: an error bound per state
        // relative to the state nominals, in which the FMU's accuracy (and its agreement with
        // `waverider simulate`) is stated, so that a host's default tolerance does not silently
        // change the trajectory. The log line says so (category logEvents).
        if let Some(tolerance) = tolerance
            && !self.model_exchange
            && self.slave.kind() == slave::Kind::Plant
        {
            self.log_debug(
                CAT_EVENTS,
                &format!(
                    "{func}: the host's tolerance {tolerance:e} is not used; the integrator tolerance \
                     is the parameter `tolerance` (relative to the state nominals)"
                ),
            );
        }
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.state = st::INITIALIZATION;
        Ok(Status::Ok)
    }

    pub fn exit_initialization_mode(&mut self, func: &str) -> CallResult {
        self.slave.initialize()?;
        self.slave.set_start_time(self.start_time);
        if let Some(me) = self.slave.model_exchange() {
            me.set_time(self.start_time);
        }
        self.time = self.start_time;
        self.last_successful_time = self.start_time;
        self.model_terminated = false;
        self.state = if self.model_exchange { st::EVENT_MODE } else { st::STEP_COMPLETE };
        self.log_debug(CAT_EVENTS, &format!("{func}: initialized"));
        Ok(Status::Ok)
    }

    pub fn enter_state(&mut self, state: u16) -> CallResult {
        self.state = state;
        Ok(Status::Ok)
    }

    pub fn reset(&mut self) -> CallResult {
        self.slave.reset();
        self.start_time = 0.0;
        self.stop_time = None;
        self.time = 0.0;
        self.last_successful_time = 0.0;
        self.model_terminated = false;
        self.state = st::INSTANTIATED;
        Ok(Status::Ok)
    }

    /// Scalar getters by FMI 2.0 value reference.
    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        check_has_start(self, VarType::Real, vrs)?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = self.slave.get_real(r)?;
        }
        Ok(Status::Ok)
    }

    pub fn get_integers(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        check_has_start(self, VarType::Integer, vrs)?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = self.slave.get_integer(r)?;
        }
        Ok(Status::Ok)
    }

    pub fn get_booleans(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        check_has_start(self, VarType::Boolean, vrs)?;
        for (o, &r) in out.iter_mut().zip(vrs) {
            *o = self.slave.get_boolean(r)?;
        }
        Ok(Status::Ok)
    }

    /// Scalar setters by FMI 2.0 value reference: legality of each variable in this state first,
    /// then the slave's atomic set.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        check_settable(self, VarType::Real, vrs)?;
        self.slave.set_real(vrs, values)?;
        Ok(Status::Ok)
    }

    pub fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        check_settable(self, VarType::Integer, vrs)?;
        self.slave.set_integer(vrs, values)?;
        Ok(Status::Ok)
    }

    pub fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        check_settable(self, VarType::Boolean, vrs)?;
        self.slave.set_boolean(vrs, values)?;
        Ok(Status::Ok)
    }

    /// One communication step. On a Discard the model state stays at `t` and
    /// `last_successful_time` is `t`; what follows depends on the standard:
    ///
    /// - FMI 2.0: the instance is in stepFailed (FMI 2.0.5 §4.2.4: after fmi2Discard only
    ///   fmi2Terminate, fmi2Reset, the status getters, fmi2GetXXX and fmi2SetFMUstate), and
    ///   fmi2Terminated answers true, since this state machine has no way back to stepComplete
    ///   but fmi2SetFMUstate.
    /// - FMI 3.0: the instance stays in Step Mode at the same communication point, and
    ///   terminateSimulation is false. FMI 3.0.2 §2.2.3: "fmi3Discard: The call was not
    ///   successful and the FMU is in the same state as before the call. The output argument
    ///   values are not defined, but the computation can continue. [...] Advanced simulation
    ///   algorithms can try alternative approaches to drive the simulation by calling the
    ///   function with different arguments or calling another function." FMI 3.0 has no
    ///   step-failed state (§4.2), so a retry from `t` with a smaller step, or new inputs, are
    ///   answered as in Step Mode. The state at `t` is one the model completed, so a smaller step
    ///   from it may succeed: terminateSimulation is never true here.
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !((t - self.time).abs() <= tol) {
            return Err(SlaveError::error(format!(
                "Expected currentCommunicationPoint = {:.16} but was {t:.16}.",
                self.time
            )));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(SlaveError::error(format!("Communication step size must be > 0 but was {h}.")));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + 1e-9 * stop.abs().max(1.0)
        {
            return Err(SlaveError::error(format!("The step from {t} by {h} s goes past stopTime = {stop}.")));
        }
        match self.slave.do_step(t, h) {
            Ok(()) => {
                self.time = t + h;
                self.last_successful_time = self.time;
                Ok(Status::Ok)
            }
            Err(e) if e.status == Failure::Discard => {
                self.last_successful_time = t;
                if self.standard() == Standard::Fmi2 {
                    self.model_terminated = true;
                    self.state = st::STEP_FAILED;
                }
                Err(e)
            }
            Err(e) => Err(e),
        }
    }

    /// Σ_j seed_j ∂unknown_i/∂known_j, by FMI 2.0 value reference (Real).
    pub fn directional_derivative(
        &mut self,
        unknown: &[u32],
        known: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> CallResult {
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(SlaveError::error(format!("seed[{i}] = {} is not finite", seed[i])));
        }
        self.slave.directional_derivative(unknown, known, seed, out)?;
        Ok(Status::Ok)
    }

    /// vᵀ ∂unknowns/∂knowns: one value per known, exactly the transpose of the forward
    /// derivatives (each column J·e_j comes from the slave's exact directional derivative).
    pub fn adjoint_derivative(&mut self, unknown: &[u32], known: &[u32], seed: &[f64], out: &mut [f64]) -> CallResult {
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(SlaveError::error(format!("seed[{i}] = {} is not finite", seed[i])));
        }
        let mut unit = vec![0.0; known.len()];
        let mut column = vec![0.0; unknown.len()];
        for j in 0..known.len() {
            unit.iter_mut().for_each(|u| *u = 0.0);
            unit[j] = 1.0;
            self.slave.directional_derivative(unknown, known, &unit, &mut column)?;
            out[j] = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        }
        Ok(Status::Ok)
    }

    /// The number of continuous states (11 for the plant, 0 for the controllers).
    pub fn n_states(&mut self) -> usize {
        self.slave.model_exchange().map(|m| m.n_states()).unwrap_or(0)
    }

    fn check_nx(&mut self, nx: usize, what: &str) -> Result<(), SlaveError> {
        let n = self.n_states();
        if nx != n {
            return Err(SlaveError::error(format!(
                "{what}: nx must be {n} (the number of continuous states) but was {nx}"
            )));
        }
        Ok(())
    }

    pub fn set_time(&mut self, time: f64) -> CallResult {
        if !time.is_finite() {
            return Err(SlaveError::error(format!("time must be finite but was {time}")));
        }
        self.time = time;
        if let Some(me) = self.slave.model_exchange() {
            me.set_time(time);
        }
        Ok(Status::Ok)
    }

    pub fn set_continuous_states(&mut self, func: &str, x: &[f64]) -> CallResult {
        self.check_nx(x.len(), func)?;
        if let Some(me) = self.slave.model_exchange() {
            me.set_states(x)?;
        }
        Ok(Status::Ok)
    }

    pub fn get_continuous_states(&mut self, func: &str, x: &mut [f64]) -> CallResult {
        self.check_nx(x.len(), func)?;
        if let Some(me) = self.slave.model_exchange() {
            me.get_states(x)?;
        }
        Ok(Status::Ok)
    }

    pub fn get_derivatives(&mut self, func: &str, dx: &mut [f64]) -> CallResult {
        self.check_nx(dx.len(), func)?;
        if let Some(me) = self.slave.model_exchange() {
            me.get_derivatives(dx)?;
        }
        Ok(Status::Ok)
    }

    pub fn get_nominals(&mut self, func: &str, x: &mut [f64]) -> CallResult {
        self.check_nx(x.len(), func)?;
        if let Some(me) = self.slave.model_exchange() {
            me.nominals(x);
        }
        Ok(Status::Ok)
    }

    pub fn get_event_indicators(&mut self, nz: usize) -> CallResult {
        if nz != 0 {
            return Err(SlaveError::error(format!("this FMU has no event indicators, n was {nz}")));
        }
        Ok(Status::Ok)
    }
}

/// FMI 3.0 variable lookup: each value reference names one variable (scalar or array) that
/// stands for FMI 2.0 scalars of one base type, in row-major order; `time` (the independent
/// variable, FMI 3.0 only) stands for itself.
pub struct Elements {
    /// The base type of the scalars (Real when there are none).
    pub ty: VarType,
    /// The FMI 2.0 value references, in the order of the values, time left out.
    pub scalars: Vec<u32>,
    /// The positions in the values array that are `time`.
    pub time_at: Vec<usize>,
}

impl Instance {
    /// The FMI 2.0 scalars behind FMI 3.0 value references of type `want` (the name of the FMI
    /// 3.0 type for messages); `n_values` must be their total count. Any mix of value references
    /// is allowed in one call, `time` included (FMI 3.0.2 §2.2.6.2: the arrays hold the values of
    /// the `nValueReferences` variables in their order, with no rule against any of them).
    pub fn expand3(&self, want: &[&str], vrs: &[u32], n_values: usize) -> Result<Elements, SlaveError> {
        let vars = fmi3_variables(self.slave.kind());
        let mut base = None;
        let mut scalars = Vec::new();
        let mut time_at = Vec::new();
        for &vr in vrs {
            let v = vars
                .binary_search_by_key(&vr, |v| v.vr)
                .map(|i| &vars[i])
                .map_err(|_| SlaveError::error(format!("unknown {} value reference {vr}", want[0])))?;
            if !want.contains(&v.ty3) {
                return Err(SlaveError::error(format!(
                    "value reference {vr} is {} {}, not {}",
                    v.ty3,
                    v.name,
                    want.join(" or ")
                )));
            }
            if v.independent {
                time_at.push(scalars.len() + time_at.len());
            } else {
                base = Some(v.ty);
                scalars.extend_from_slice(v.elements);
            }
        }
        let count = scalars.len() + time_at.len();
        if count != n_values {
            return Err(SlaveError::error(format!(
                "nValues = {n_values} but the {} value references hold {count} values",
                vrs.len()
            )));
        }
        Ok(Elements { ty: base.unwrap_or(VarType::Real), scalars, time_at })
    }
}
