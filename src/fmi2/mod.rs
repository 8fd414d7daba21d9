//! FMI 2.0 export (Model Exchange and Co-Simulation): the only `unsafe` code of the crate.
//!
//! One generic layer over the safe [`Slave`] trait, in the shape of the Reference FMUs'
//! `fmi2Functions.c`: every exported function names its legality mask and its safe method and
//! goes through [`call`], which does the null check, the state check against the mask (a call
//! outside it logs "fmi2X: Illegal call sequence." and returns fmi2Error), `catch_unwind` (a
//! panic becomes fmi2Fatal with its location logged, and the instance answers fmi2Error from then
//! on), the log line of a failure and the status mapping.
//!
//! One `.so` serves the three FMUs: `fmi2Instantiate` picks the slave by GUID. Instances are
//! independent heap objects (no global mutable state), so several instances of every FMU may run
//! in one process and on any thread.
//!
//! Not implemented (they log and return fmi2Error; the model descriptions do not declare them):
//! input/output derivatives, `fmi2CancelStep`, directional derivatives of the controllers.

// fmi-sys names its enum constants after the C header (fmi2Status_fmi2OK, ...).
#![allow(non_upper_case_globals)]

pub mod controller;
pub mod description;
pub mod plant;
pub mod slave;

#[allow(clippy::all)]
pub mod generated {
    include!(concat!(env!("OUT_DIR"), "/model_descriptions.rs"));
}

use description::{Causality, Initial, VarType, Variability};
use fmi_sys::fmi2::*;
use slave::{Failure, Fmi2Error, Slave};
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// FMI 2 states (bit set).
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
    /// Interface flags in a mask (not states): the function exists only for that interface.
    pub const ME_ONLY: u16 = 1 << 14;
    pub const CS_ONLY: u16 = 1 << 15;
    pub const ALL_BUT_FATAL: u16 = !(FATAL | ME_ONLY | CS_ONLY);
    pub const ANY: u16 = !(ME_ONLY | CS_ONLY);
}

/// The standard's legality tables (FMI 2.0.5 §3.2.3 Model Exchange, §4.2.4 Co-Simulation), one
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

/// Declared log categories (modelDescription `LogCategories`), in bit order.
pub const LOG_CATEGORIES: [&str; 6] =
    ["logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logFmiCalls"];
const CAT_EVENTS: usize = 0;
const CAT_FMI_CALLS: usize = 5;

/// One FMU instance.
pub struct Instance {
    name: CString,
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    debug: bool,
    categories: u32,
    state: u16,
    slave: Box<dyn Slave>,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    last_successful_time: f64,
    /// The model could not complete a step (fmi2Terminated answers true).
    model_terminated: bool,
    /// Instantiated as Model Exchange.
    model_exchange: bool,
}

// The callbacks' environment pointer belongs to the importer, which may call from any thread.
unsafe impl Send for Instance {}

thread_local! {
    /// Where the last panic on this thread happened, for the fmi2Fatal log line.
    static PANIC_LOCATION: RefCell<Option<String>> = const { RefCell::new(None) };
    /// Depth of FMI calls on this thread's stack: the hook is silent only inside them.
    static IN_FMI_CALL: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

/// The panic hook is process-global, and this library may share its process with a host that
/// has its own (a Rust benchmark, a fuzzer, a Python interpreter with a native module). So it
/// is installed once, at the first `fmi2Instantiate`, and wraps the hook that was in place:
/// a panic inside an FMI call (which `catch_unwind` turns into fmi2Fatal and a log line) only
/// records its location for that line and prints nothing; any other panic goes to the previous
/// hook unchanged, so the host sees its own panics exactly as before.
fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_FMI_CALL.with(|d| d.get()) > 0 {
                let loc = info.location().map(|l| format!("{}:{}", l.file(), l.line()));
                PANIC_LOCATION.with(|p| *p.borrow_mut() = loc);
            } else {
                previous(info);
            }
        }));
    });
}

/// Marks this thread as inside an FMI call while alive (also when unwinding).
struct InFmiCall;

impl InFmiCall {
    fn enter() -> Self {
        IN_FMI_CALL.with(|d| d.set(d.get() + 1));
        InFmiCall
    }
}

impl Drop for InFmiCall {
    fn drop(&mut self) {
        IN_FMI_CALL.with(|d| d.set(d.get().saturating_sub(1)));
    }
}

fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("no NUL")
}

impl Instance {
    /// Log through the importer's logger, always with "%s" as the format.
    fn log(&self, status: fmi2Status, category: &str, msg: &str) {
        if let Some(logger) = self.logger {
            let cat = cstring(category);
            let m = cstring(msg);
            // SAFETY: the logger is the importer's variadic callback; "%s" consumes exactly the
            // one C string passed, and every pointer is valid for the duration of the call.
            unsafe { logger(self.env, self.name.as_ptr(), status, cat.as_ptr(), c"%s".as_ptr(), m.as_ptr()) };
        }
    }

    fn category_on(&self, cat: usize) -> bool {
        self.debug && self.categories & (1 << cat) != 0
    }

    fn log_debug(&self, cat: usize, msg: &str) {
        if self.category_on(cat) {
            self.log(fmi2Status_fmi2OK, LOG_CATEGORIES[cat], msg);
        }
    }

    fn fail(&mut self, func: &str, e: &Fmi2Error) -> fmi2Status {
        match e.status {
            Failure::Discard => {
                self.log(fmi2Status_fmi2Discard, "logStatusDiscard", &format!("{func}: {}", e.message));
                fmi2Status_fmi2Discard
            }
            Failure::Error => {
                self.log(fmi2Status_fmi2Error, "logStatusError", &format!("{func}: {}", e.message));
                self.state = st::ERROR;
                fmi2Status_fmi2Error
            }
        }
    }
}

/// The generic wrapper of every instance function.
fn call(
    c: fmi2Component,
    func: &str,
    allowed: u16,
    body: impl FnOnce(&mut Instance) -> Result<fmi2Status, Fmi2Error>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status_fmi2Error;
    }
    // SAFETY: a non-null component is a pointer this library returned from fmi2Instantiate and
    // the importer has not freed (FMI 2.0 §2.1.5); instances are not shared between threads
    // concurrently.
    let inst = unsafe { &mut *(c as *mut Instance) };
    if inst.state == st::FATAL {
        return fmi2Status_fmi2Error;
    }
    let wrong_interface =
        (allowed & st::ME_ONLY != 0 && !inst.model_exchange) || (allowed & st::CS_ONLY != 0 && inst.model_exchange);
    if inst.state & allowed == 0 || wrong_interface {
        inst.log(fmi2Status_fmi2Error, "logStatusError", &format!("{func}: Illegal call sequence."));
        inst.state = st::ERROR;
        return fmi2Status_fmi2Error;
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
                inst.log(fmi2Status_fmi2Warning, "logStatusWarning", &format!("{func}: {n}"));
            }
            match result {
                Ok(status) if !notes.is_empty() && status == fmi2Status_fmi2OK => fmi2Status_fmi2Warning,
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
            inst.log(fmi2Status_fmi2Fatal, "logStatusFatal", &format!("{func}: internal error (panic{loc}): {what}"));
            inst.state = st::FATAL;
            fmi2Status_fmi2Fatal
        }
    }
}

fn unsupported(func: &'static str) -> impl FnOnce(&mut Instance) -> Result<fmi2Status, Fmi2Error> {
    move |_| {
        Err(Fmi2Error::error(format!("{func} is not supported by this FMU (see its modelDescription capabilities)")))
    }
}

/// Checked view of an importer array (null only allowed when n = 0).
///
/// # Safety
/// `p` must point to `n` valid elements when non-null.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Fmi2Error> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Fmi2Error::error(format!("{what} is NULL with nvr = {n}")));
    }
    // SAFETY: the caller guarantees n valid elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// `p` must point to `n` writable elements when non-null.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Fmi2Error> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(Fmi2Error::error(format!("{what} is NULL with nvr = {n}")));
    }
    // SAFETY: the caller guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// May this variable be set in this state? (FMI 2.0.5 §4.2.4, fmi2SetXXX footnotes.)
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

fn check_settable(inst: &Instance, ty: VarType, vrs: &[u32]) -> Result<(), Fmi2Error> {
    for &vr in vrs {
        let meta = inst
            .slave
            .describe(ty, vr)
            .ok_or_else(|| Fmi2Error::error(format!("unknown {ty:?} value reference {vr}")))?;
        if !settable(inst.state, meta.causality, meta.variability, meta.initial) {
            return Err(Fmi2Error::error(format!(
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

fn state_name(s: u16) -> &'static str {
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
        _ => "fatal",
    }
}

/// A slave of `kind` at its start values.
fn default_slave(kind: slave::Kind) -> Box<dyn Slave> {
    match kind {
        slave::Kind::Plant => Box::new(plant::PlantSlave::default()),
        slave::Kind::LqrRigid => Box::new(controller::ControllerSlave::new(false)),
        slave::Kind::LqrFlexible => Box::new(controller::ControllerSlave::new(true)),
    }
}

/// The three FMUs this library serves, by GUID.
fn new_slave(guid: &str) -> Option<Box<dyn Slave>> {
    let kind = if guid == generated::hypersonic_vehicle::GUID {
        slave::Kind::Plant
    } else if guid == generated::lqr_rigid::GUID {
        slave::Kind::LqrRigid
    } else if guid == generated::lqr_flexible::GUID {
        slave::Kind::LqrFlexible
    } else {
        return None;
    };
    Some(default_slave(kind))
}

// ---------------------------------------------------------------------------------------------
// Exports. Each is pinned to its header typedef so a wrong signature cannot compile.

macro_rules! pin {
    ($ty:ident, $f:ident) => {
        const _: $ty = Some($f);
    };
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}
pin!(fmi2GetTypesPlatformTYPE, fmi2GetTypesPlatform);

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}
pin!(fmi2GetVersionTYPE, fmi2GetVersion);

/// # Safety
/// FMI 2.0 `fmi2Instantiate`: C strings valid or NULL, `functions` valid or NULL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    install_panic_hook();
    let _guard = InFmiCall::enter();
    let result = catch_unwind(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, points to the importer's callback struct; copied, not retained.
        let cb = unsafe { *functions };
        let name = if instance_name.is_null() {
            c"(unnamed)".to_owned()
        } else {
            // SAFETY: a NUL-terminated string from the importer.
            unsafe { CStr::from_ptr(instance_name) }.to_owned()
        };
        let log_fail = |msg: &str| {
            if let Some(logger) = cb.logger {
                let m = cstring(msg);
                // SAFETY: as in Instance::log.
                unsafe {
                    logger(
                        cb.componentEnvironment,
                        name.as_ptr(),
                        fmi2Status_fmi2Error,
                        c"logStatusError".as_ptr(),
                        c"%s".as_ptr(),
                        m.as_ptr(),
                    )
                };
            }
        };
        if instance_name.is_null() || unsafe { *instance_name } == 0 {
            log_fail("fmi2Instantiate: instanceName must be a non-empty string");
            return std::ptr::null_mut();
        }
        if guid.is_null() {
            log_fail("fmi2Instantiate: GUID is NULL");
            return std::ptr::null_mut();
        }
        // SAFETY: NUL-terminated string from the importer.
        let guid = unsafe { CStr::from_ptr(guid) }.to_string_lossy().into_owned();
        let Some(slave) = new_slave(&guid) else {
            log_fail(&format!(
                "fmi2Instantiate: unknown GUID {guid}; this library serves HypersonicVehicle {}, LqrRigid {}, LqrFlexible {}",
                generated::hypersonic_vehicle::GUID,
                generated::lqr_rigid::GUID,
                generated::lqr_flexible::GUID
            ));
            return std::ptr::null_mut();
        };
        let model_exchange = match fmu_type {
            fmi2Type_fmi2CoSimulation => false,
            fmi2Type_fmi2ModelExchange => true,
            other => {
                log_fail(&format!(
                    "fmi2Instantiate: fmuType must be fmi2ModelExchange (0) or fmi2CoSimulation (1), got {other}"
                ));
                return std::ptr::null_mut();
            }
        };
        let mut slave = slave;
        slave.set_model_exchange(model_exchange);
        let inst = Box::new(Instance {
            name,
            logger: cb.logger,
            env: cb.componentEnvironment,
            debug: logging_on != 0,
            categories: u32::MAX,
            state: st::INSTANTIATED,
            slave,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            last_successful_time: 0.0,
            model_terminated: false,
            model_exchange,
        });
        let kind = inst.slave.kind();
        inst.log_debug(
            CAT_EVENTS,
            &format!("fmi2Instantiate: {kind:?}, {}", if model_exchange { "Model Exchange" } else { "Co-Simulation" }),
        );
        Box::into_raw(inst) as fmi2Component
    });
    result.unwrap_or(std::ptr::null_mut())
}
pin!(fmi2InstantiateTYPE, fmi2Instantiate);

/// # Safety
/// `c` is NULL or an instance from `fmi2Instantiate`, not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _guard = InFmiCall::enter();
    let _ = catch_unwind(|| {
        // SAFETY: created by Box::into_raw in fmi2Instantiate; the importer gives it up here.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    });
}
pin!(fmi2FreeInstanceTYPE, fmi2FreeInstance);

/// # Safety
/// FMI 2.0 `fmi2SetDebugLogging`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call(c, "fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
        // SAFETY: n valid C-string pointers.
        let cats = unsafe { slice(categories, n, "categories") }?;
        let mut bits = 0u32;
        for &p in cats {
            if p.is_null() {
                return Err(Fmi2Error::error("a log category is NULL"));
            }
            // SAFETY: NUL-terminated string from the importer.
            let name = unsafe { CStr::from_ptr(p) }.to_string_lossy();
            let i = LOG_CATEGORIES.iter().position(|c| *c == name).ok_or_else(|| {
                Fmi2Error::error(format!("unknown log category '{name}'; declared: {}", LOG_CATEGORIES.join(", ")))
            })?;
            bits |= 1 << i;
        }
        inst.debug = on != 0;
        inst.categories = if n == 0 { u32::MAX } else { bits };
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2SetDebugLoggingTYPE, fmi2SetDebugLogging);

/// # Safety
/// FMI 2.0 `fmi2SetupExperiment`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    call(c, "fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
        if !start_time.is_finite() {
            return Err(Fmi2Error::error(format!("startTime must be finite but was {start_time}")));
        }
        if stop_time_defined != 0 && !(stop_time.is_finite() && stop_time >= start_time) {
            return Err(Fmi2Error::error(format!(
                "stopTime must be finite and >= startTime = {start_time} but was {stop_time}"
            )));
        }
        inst.start_time = start_time;
        inst.time = start_time;
        inst.stop_time = (stop_time_defined != 0).then_some(stop_time);
        // The host's relative tolerance is a hint the standard lets a Co-Simulation FMU ignore
        // (FMI 2.0.5 §4.2.1, "may be used"); in Model Exchange the host's own integrator uses it.
        // The plant's integrator tolerance is its `tolerance` parameter: an error bound per state
        // relative to the state nominals, in which the FMU's accuracy (and its agreement with
        // `waverider simulate`) is stated, so that a host's default tolerance does not silently
        // change the trajectory. The log line says so (category logEvents).
        if tolerance_defined != 0 && !inst.model_exchange && inst.slave.kind() == slave::Kind::Plant {
            inst.log_debug(
                CAT_EVENTS,
                &format!(
                    "fmi2SetupExperiment: the host's tolerance {tolerance:e} is not used; the integrator tolerance \
                     is the parameter `tolerance` (relative to the state nominals)"
                ),
            );
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2SetupExperimentTYPE, fmi2SetupExperiment);

/// # Safety
/// FMI 2.0 `fmi2EnterInitializationMode`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2EnterInitializationMode", mask::ENTER_INITIALIZATION_MODE, |inst| {
        inst.state = st::INITIALIZATION;
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode);

/// # Safety
/// FMI 2.0 `fmi2ExitInitializationMode`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2ExitInitializationMode", mask::EXIT_INITIALIZATION_MODE, |inst| {
        inst.slave.initialize()?;
        inst.time = inst.start_time;
        inst.last_successful_time = inst.start_time;
        inst.model_terminated = false;
        inst.state = if inst.model_exchange { st::EVENT_MODE } else { st::STEP_COMPLETE };
        inst.log_debug(CAT_EVENTS, "fmi2ExitInitializationMode: initialized");
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode);

/// # Safety
/// FMI 2.0 `fmi2Terminate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Terminate", mask::TERMINATE, |inst| {
        inst.state = st::TERMINATED;
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2TerminateTYPE, fmi2Terminate);

/// # Safety
/// FMI 2.0 `fmi2Reset`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Reset", mask::RESET, |inst| {
        inst.slave.reset();
        inst.start_time = 0.0;
        inst.stop_time = None;
        inst.time = 0.0;
        inst.last_successful_time = 0.0;
        inst.model_terminated = false;
        inst.state = st::INSTANTIATED;
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2ResetTYPE, fmi2Reset);

macro_rules! getter {
    ($name:ident, $ty:ident, $cty:ty, $method:ident, $conv:expr, $vt:expr) => {
        /// # Safety
        /// FMI 2.0 getter: `vr` and `value` point to `nvr` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $cty,
        ) -> fmi2Status {
            call(c, stringify!($name), mask::GET, |inst| {
                // SAFETY: importer arrays of nvr elements.
                let vrs = unsafe { slice(vr, nvr, "vr") }?;
                let out = unsafe { slice_mut(value, nvr, "value") }?;
                for (o, &r) in out.iter_mut().zip(vrs) {
                    *o = $conv(inst.slave.$method(r)?);
                }
                Ok(fmi2Status_fmi2OK)
            })
        }
        pin!($ty, $name);
    };
}

getter!(fmi2GetReal, fmi2GetRealTYPE, fmi2Real, get_real, |v: f64| v, VarType::Real);
getter!(fmi2GetInteger, fmi2GetIntegerTYPE, fmi2Integer, get_integer, |v: i32| v, VarType::Integer);
getter!(fmi2GetBoolean, fmi2GetBooleanTYPE, fmi2Boolean, get_boolean, |v: bool| v as fmi2Boolean, VarType::Boolean);

/// # Safety
/// FMI 2.0 `fmi2GetString`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    call(c, "fmi2GetString", mask::GET, |_| {
        // SAFETY: importer array of nvr elements.
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        match vrs.first() {
            None => Ok(fmi2Status_fmi2OK),
            Some(r) => {
                Err(Fmi2Error::error(format!("unknown String value reference {r} (this FMU has no String variables)")))
            }
        }
    })
}
pin!(fmi2GetStringTYPE, fmi2GetString);

macro_rules! setter {
    ($name:ident, $ty:ident, $cty:ty, $method:ident, $conv:expr, $vt:expr) => {
        /// # Safety
        /// FMI 2.0 setter: `vr` and `value` point to `nvr` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $cty,
        ) -> fmi2Status {
            call(c, stringify!($name), mask::SET, |inst| {
                // SAFETY: importer arrays of nvr elements.
                let vrs = unsafe { slice(vr, nvr, "vr") }?;
                let vals = unsafe { slice(value, nvr, "value") }?;
                check_settable(inst, $vt, vrs)?;
                let converted: Vec<_> = vals.iter().map(|&v| $conv(v)).collect();
                inst.slave.$method(vrs, &converted)?;
                Ok(fmi2Status_fmi2OK)
            })
        }
        pin!($ty, $name);
    };
}

setter!(fmi2SetReal, fmi2SetRealTYPE, fmi2Real, set_real, |v: f64| v, VarType::Real);
setter!(fmi2SetInteger, fmi2SetIntegerTYPE, fmi2Integer, set_integer, |v: i32| v, VarType::Integer);
setter!(fmi2SetBoolean, fmi2SetBooleanTYPE, fmi2Boolean, set_boolean, |v: i32| v != 0, VarType::Boolean);

/// # Safety
/// FMI 2.0 `fmi2SetString`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    call(c, "fmi2SetString", mask::SET, |_| {
        // SAFETY: importer array of nvr elements.
        let vrs = unsafe { slice(vr, nvr, "vr") }?;
        match vrs.first() {
            None => Ok(fmi2Status_fmi2OK),
            Some(r) => {
                Err(Fmi2Error::error(format!("unknown String value reference {r} (this FMU has no String variables)")))
            }
        }
    })
}
pin!(fmi2SetStringTYPE, fmi2SetString);

/// # Safety
/// FMI 2.0 `fmi2DoStep`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, _no_prior: fmi2Boolean) -> fmi2Status {
    call(c, "fmi2DoStep", mask::DO_STEP, |inst| {
        let tol = 1e-9 * inst.time.abs().max(1.0);
        if !((t - inst.time).abs() <= tol) {
            return Err(Fmi2Error::error(format!(
                "Expected currentCommunicationPoint = {:.16} but was {t:.16}.",
                inst.time
            )));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(Fmi2Error::error(format!("Communication step size must be > 0 but was {h}.")));
        }
        if let Some(stop) = inst.stop_time {
            if t + h > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(Fmi2Error::error(format!("The step from {t} by {h} s goes past stopTime = {stop}.")));
            }
        }
        match inst.slave.do_step(t, h) {
            Ok(()) => {
                inst.time = t + h;
                inst.last_successful_time = inst.time;
                Ok(fmi2Status_fmi2OK)
            }
            Err(e) if e.status == Failure::Discard => {
                inst.last_successful_time = t;
                inst.model_terminated = true;
                inst.state = st::STEP_FAILED;
                Err(e)
            }
            Err(e) => Err(e),
        }
    })
}
pin!(fmi2DoStepTYPE, fmi2DoStep);

/// # Safety
/// FMI 2.0 `fmi2GetRealStatus`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    call(c, "fmi2GetRealStatus", mask::GET_STATUS, |inst| {
        if value.is_null() {
            return Err(Fmi2Error::error("value is NULL"));
        }
        if s != fmi2StatusKind_fmi2LastSuccessfulTime {
            return Err(Fmi2Error::error(format!(
                "fmi2GetRealStatus supports fmi2LastSuccessfulTime only, got status kind {s}"
            )));
        }
        // SAFETY: non-null pointer to one fmi2Real.
        unsafe { *value = inst.last_successful_time };
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetRealStatusTYPE, fmi2GetRealStatus);

/// # Safety
/// FMI 2.0 `fmi2GetBooleanStatus`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2GetBooleanStatus", mask::GET_STATUS, |inst| {
        if value.is_null() {
            return Err(Fmi2Error::error("value is NULL"));
        }
        if s != fmi2StatusKind_fmi2Terminated {
            return Err(Fmi2Error::error(format!(
                "fmi2GetBooleanStatus supports fmi2Terminated only, got status kind {s}"
            )));
        }
        // SAFETY: non-null pointer to one fmi2Boolean.
        unsafe { *value = inst.model_terminated as fmi2Boolean };
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetBooleanStatusTYPE, fmi2GetBooleanStatus);

/// # Safety
/// FMI 2.0 `fmi2GetStatus`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    call(c, "fmi2GetStatus", mask::GET_STATUS, |_| {
        Err(Fmi2Error::error(format!("fmi2GetStatus: status kind {s} is not provided (no asynchronous steps)")))
    })
}
pin!(fmi2GetStatusTYPE, fmi2GetStatus);

/// # Safety
/// FMI 2.0 `fmi2GetIntegerStatus`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, "fmi2GetIntegerStatus", mask::GET_STATUS, |_| {
        Err(Fmi2Error::error(format!("fmi2GetIntegerStatus: status kind {s} is not provided")))
    })
}
pin!(fmi2GetIntegerStatusTYPE, fmi2GetIntegerStatus);

/// # Safety
/// FMI 2.0 `fmi2GetStringStatus`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    call(c, "fmi2GetStringStatus", mask::GET_STATUS, |_| {
        Err(Fmi2Error::error(format!("fmi2GetStringStatus: status kind {s} is not provided (no pending status)")))
    })
}
pin!(fmi2GetStringStatusTYPE, fmi2GetStringStatus);

// --- Declared unsupported in the model descriptions: log and return fmi2Error. ---

/// # Safety
/// FMI 2.0.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2CancelStep", st::ALL_BUT_FATAL, unsupported("fmi2CancelStep"))
}
pin!(fmi2CancelStepTYPE, fmi2CancelStep);

/// # Safety
/// FMI 2.0.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    call(c, "fmi2SetRealInputDerivatives", mask::SET_REAL_INPUT_DERIVATIVES, unsupported("fmi2SetRealInputDerivatives"))
}
pin!(fmi2SetRealInputDerivativesTYPE, fmi2SetRealInputDerivatives);

/// # Safety
/// FMI 2.0.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    call(
        c,
        "fmi2GetRealOutputDerivatives",
        mask::GET_REAL_OUTPUT_DERIVATIVES,
        unsupported("fmi2GetRealOutputDerivatives"),
    )
}
pin!(fmi2GetRealOutputDerivativesTYPE, fmi2GetRealOutputDerivatives);

// --- FMU state ----------------------------------------------------------------------------

/// A saved FMU state: the instance's FMI-level fields and a copy of its slave.
struct Saved {
    kind: slave::Kind,
    /// The interface the state was taken in: a Model Exchange state (event or continuous-time
    /// mode) means nothing to a Co-Simulation instance and the other way round.
    model_exchange: bool,
    state: u16,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    last_successful_time: f64,
    model_terminated: bool,
    slave: Box<dyn Slave>,
}

impl Saved {
    fn of(inst: &Instance) -> Saved {
        Saved {
            kind: inst.slave.kind(),
            model_exchange: inst.model_exchange,
            state: inst.state,
            start_time: inst.start_time,
            stop_time: inst.stop_time,
            time: inst.time,
            last_successful_time: inst.last_successful_time,
            model_terminated: inst.model_terminated,
            slave: inst.slave.clone_box(),
        }
    }
}

/// Serialized form: b"WRFS", version u16, kind u8, interface u8 (1 Co-Simulation, 2 Model
/// Exchange), payload length u32 (all little endian), the JSON payload, CRC-32 of everything
/// before it. Version 1 had no interface byte (0), so it is refused with that reason.
const STATE_MAGIC: &[u8; 4] = b"WRFS";
const STATE_VERSION: u16 = 2;

fn interface_byte(model_exchange: bool) -> u8 {
    if model_exchange { 2 } else { 1 }
}

fn interface_name(model_exchange: bool) -> &'static str {
    if model_exchange { "Model Exchange" } else { "Co-Simulation" }
}

fn kind_byte(k: slave::Kind) -> u8 {
    match k {
        slave::Kind::Plant => 1,
        slave::Kind::LqrRigid => 2,
        slave::Kind::LqrFlexible => 3,
    }
}

fn serialize_saved(s: &Saved) -> Vec<u8> {
    let payload = serde_json::json!({
        "state": s.state, "start_time": s.start_time, "stop_time": s.stop_time, "time": s.time,
        "last_successful_time": s.last_successful_time, "model_terminated": s.model_terminated,
        "slave": s.slave.snapshot(),
    })
    .to_string()
    .into_bytes();
    let mut out = Vec::with_capacity(payload.len() + 16);
    out.extend_from_slice(STATE_MAGIC);
    out.extend_from_slice(&STATE_VERSION.to_le_bytes());
    out.push(kind_byte(s.kind));
    out.push(interface_byte(s.model_exchange));
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Parse serialized bytes into a state for an instance of `inst_slave`'s kind and interface.
fn deserialize_saved(inst_slave: &dyn Slave, model_exchange: bool, bytes: &[u8]) -> Result<Saved, Fmi2Error> {
    let bad = |m: &str| Fmi2Error::error(format!("cannot deserialize the FMU state: {m}"));
    if bytes.len() < 16 {
        return Err(bad(&format!("{} bytes is shorter than the 16-byte frame", bytes.len())));
    }
    if &bytes[..4] != STATE_MAGIC {
        return Err(bad("not a waverider FMU state (bad magic)"));
    }
    let version = u16::from_le_bytes([bytes[4], bytes[5]]);
    if version == 1 {
        return Err(bad(&format!(
            "format version 1 does not record the interface type (Model Exchange or Co-Simulation); this FMU \
             reads version {STATE_VERSION}"
        )));
    }
    if version != STATE_VERSION {
        return Err(bad(&format!("format version {version}, this FMU reads version {STATE_VERSION}")));
    }
    let len = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
    if bytes.len() != 16 + len {
        return Err(bad(&format!("payload length {len} does not match the {} bytes given (truncated?)", bytes.len())));
    }
    let crc = u32::from_le_bytes(bytes[12 + len..].try_into().expect("4 bytes"));
    if crc32fast::hash(&bytes[..12 + len]) != crc {
        return Err(bad("checksum mismatch (corrupted)"));
    }
    let kind = inst_slave.kind();
    if bytes[6] != kind_byte(kind) {
        return Err(bad(&format!("it belongs to another FMU type (kind {}), this instance is {kind:?}", bytes[6])));
    }
    if bytes[7] != interface_byte(model_exchange) {
        let theirs = match bytes[7] {
            1 => "a Co-Simulation",
            2 => "a Model Exchange",
            _ => "an unknown-interface",
        };
        return Err(bad(&format!(
            "it is {theirs} state (interface byte {}), this instance is {}",
            bytes[7],
            interface_name(model_exchange)
        )));
    }
    let v: serde_json::Value = serde_json::from_slice(&bytes[12..12 + len]).map_err(|e| bad(&e.to_string()))?;
    let field = |k: &str| v.get(k).cloned().ok_or_else(|| bad(&format!("field {k} missing")));
    let f64_of = |k: &str| {
        field(k)?.as_f64().filter(|x| x.is_finite()).ok_or_else(|| bad(&format!("field {k} is not a finite number")))
    };
    let state = field("state")?.as_u64().ok_or_else(|| bad("field state"))? as u16;
    if state.count_ones() != 1 || state & st::ALL_BUT_FATAL == 0 {
        return Err(bad(&format!("invalid FMI state {state}")));
    }
    let stop_time = match field("stop_time")? {
        serde_json::Value::Null => None,
        x => Some(x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| bad("field stop_time"))?),
    };
    let mut slave = inst_slave.clone_box();
    slave.restore(field("slave")?)?;
    Ok(Saved {
        kind,
        model_exchange,
        state,
        start_time: f64_of("start_time")?,
        stop_time,
        time: f64_of("time")?,
        last_successful_time: f64_of("last_successful_time")?,
        model_terminated: field("model_terminated")?.as_bool().ok_or_else(|| bad("field model_terminated"))?,
        slave,
    })
}

/// Serialize the state of a default Co-Simulation instance of `kind` after `steps` communication
/// steps of 5 ms (seed inputs for the fuzzers and tests).
pub fn example_serialized_state(kind: slave::Kind, steps: usize) -> Vec<u8> {
    let mut slave = default_slave(kind);
    slave.initialize().expect("defaults initialize");
    for k in 0..steps {
        slave.do_step(k as f64 * 0.005, 0.005).expect("default steps");
    }
    let time = steps as f64 * 0.005;
    serialize_saved(&Saved {
        kind,
        model_exchange: false,
        state: st::STEP_COMPLETE,
        start_time: 0.0,
        stop_time: None,
        time,
        last_successful_time: time,
        model_terminated: false,
        slave,
    })
}

/// Check serialized FMU-state bytes for an instance of `kind` and interface as
/// `fmi2DeSerializeFMUstate` does (the entry point of the deserialization fuzzer).
pub fn check_serialized_state(kind: slave::Kind, model_exchange: bool, bytes: &[u8]) -> Result<(), Fmi2Error> {
    let mut slave = default_slave(kind);
    slave.set_model_exchange(model_exchange);
    deserialize_saved(slave.as_ref(), model_exchange, bytes).map(|_| ())
}

/// # Safety
/// FMI 2.0 `fmi2GetFMUstate`: `state` points to NULL or to a state from this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call(c, "fmi2GetFMUstate", mask::FMU_STATE, |inst| {
        if state.is_null() {
            return Err(Fmi2Error::error("FMUstate pointer is NULL"));
        }
        let saved = Saved::of(inst);
        // SAFETY: non-null pointer to the importer's fmi2FMUstate variable.
        let slot = unsafe { &mut *state };
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(saved)) as fmi2FMUstate;
        } else {
            // SAFETY: a non-null state came from this library (fmi2GetFMUstate/DeSerialize); reuse it.
            unsafe { *(*slot as *mut Saved) = saved };
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetFMUstateTYPE, fmi2GetFMUstate);

/// # Safety
/// FMI 2.0 `fmi2SetFMUstate`: `state` from this library, not freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    call(c, "fmi2SetFMUstate", mask::FMU_STATE, |inst| {
        if state.is_null() {
            return Err(Fmi2Error::error("FMUstate is NULL"));
        }
        // SAFETY: a state created by this library.
        let saved = unsafe { &*(state as *const Saved) };
        if saved.kind != inst.slave.kind() {
            return Err(Fmi2Error::error(format!(
                "the FMU state belongs to {:?}, this instance is {:?}",
                saved.kind,
                inst.slave.kind()
            )));
        }
        if saved.model_exchange != inst.model_exchange {
            return Err(Fmi2Error::error(format!(
                "the FMU state was taken in {}, this instance is {}",
                interface_name(saved.model_exchange),
                interface_name(inst.model_exchange)
            )));
        }
        inst.slave = saved.slave.clone_box();
        inst.state = saved.state;
        inst.start_time = saved.start_time;
        inst.stop_time = saved.stop_time;
        inst.time = saved.time;
        inst.last_successful_time = saved.last_successful_time;
        inst.model_terminated = saved.model_terminated;
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2SetFMUstateTYPE, fmi2SetFMUstate);

/// # Safety
/// FMI 2.0 `fmi2FreeFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call(c, "fmi2FreeFMUstate", mask::FMU_STATE, |_| {
        if state.is_null() {
            return Ok(fmi2Status_fmi2OK);
        }
        // SAFETY: pointer to the importer's variable holding NULL or a state from this library.
        let slot = unsafe { &mut *state };
        if !slot.is_null() {
            // SAFETY: created by Box::into_raw in this library; freed once, then NULLed.
            drop(unsafe { Box::from_raw(*slot as *mut Saved) });
            *slot = std::ptr::null_mut();
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2FreeFMUstateTYPE, fmi2FreeFMUstate);

/// # Safety
/// FMI 2.0 `fmi2SerializedFMUstateSize`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call(c, "fmi2SerializedFMUstateSize", mask::FMU_STATE, |_| {
        if state.is_null() || size.is_null() {
            return Err(Fmi2Error::error("FMUstate or size is NULL"));
        }
        // SAFETY: a state created by this library; size points to one usize.
        unsafe { *size = serialize_saved(&*(state as *const Saved)).len() };
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2SerializedFMUstateSizeTYPE, fmi2SerializedFMUstateSize);

/// # Safety
/// FMI 2.0 `fmi2SerializeFMUstate`: `bytes` has `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call(c, "fmi2SerializeFMUstate", mask::FMU_STATE, |_| {
        if state.is_null() {
            return Err(Fmi2Error::error("FMUstate is NULL"));
        }
        // SAFETY: a state created by this library.
        let data = serialize_saved(unsafe { &*(state as *const Saved) });
        if size != data.len() {
            return Err(Fmi2Error::error(format!(
                "size must be {} (fmi2SerializedFMUstateSize) but was {size}",
                data.len()
            )));
        }
        // SAFETY: the importer provides `size` writable bytes.
        let out = unsafe { slice_mut(bytes as *mut u8, size, "serializedState") }?;
        out.copy_from_slice(&data);
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2SerializeFMUstateTYPE, fmi2SerializeFMUstate);

/// # Safety
/// FMI 2.0 `fmi2DeSerializeFMUstate`: `bytes` has `size` readable bytes; `state` points to NULL
/// or a state from this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, "fmi2DeSerializeFMUstate", mask::FMU_STATE, |inst| {
        if state.is_null() {
            return Err(Fmi2Error::error("FMUstate pointer is NULL"));
        }
        // SAFETY: `size` readable bytes.
        let data = unsafe { slice(bytes as *const u8, size, "serializedState") }?;
        let saved = deserialize_saved(inst.slave.as_ref(), inst.model_exchange, data)?;
        // SAFETY: pointer to the importer's variable.
        let slot = unsafe { &mut *state };
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(saved)) as fmi2FMUstate;
        } else {
            // SAFETY: a state created by this library; reuse it.
            unsafe { *(*slot as *mut Saved) = saved };
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2DeSerializeFMUstateTYPE, fmi2DeSerializeFMUstate);

/// # Safety
/// FMI 2.0 `fmi2GetDirectionalDerivative`: arrays of `nu` and `nk` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    nu: usize,
    known: *const fmi2ValueReference,
    nk: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    call(c, "fmi2GetDirectionalDerivative", mask::DIRECTIONAL_DERIVATIVE, |inst| {
        // SAFETY: importer arrays of the given lengths.
        let u = unsafe { slice(unknown, nu, "vUnknown_ref") }?;
        let k = unsafe { slice(known, nk, "vKnown_ref") }?;
        let seed = unsafe { slice(dv_known, nk, "dvKnown") }?;
        let out = unsafe { slice_mut(dv_unknown, nu, "dvUnknown") }?;
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(Fmi2Error::error(format!("dvKnown[{i}] = {} is not finite", seed[i])));
        }
        inst.slave.directional_derivative(u, k, seed, out)?;
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetDirectionalDerivativeTYPE, fmi2GetDirectionalDerivative);

// --- Model Exchange ------------------------------------------------------------------------

/// The number of continuous states of the instance (11 for the plant, 0 for the controllers).
fn n_states(inst: &mut Instance) -> usize {
    inst.slave.model_exchange().map(|m| m.n_states()).unwrap_or(0)
}

fn check_nx(inst: &mut Instance, nx: usize, what: &str) -> Result<(), Fmi2Error> {
    let n = n_states(inst);
    if nx != n {
        return Err(Fmi2Error::error(format!("{what}: nx must be {n} (the number of continuous states) but was {nx}")));
    }
    Ok(())
}

/// # Safety
/// FMI 2.0 `fmi2EnterEventMode`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2EnterEventMode", mask::ENTER_EVENT_MODE, |inst| {
        inst.state = st::EVENT_MODE;
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2EnterEventModeTYPE, fmi2EnterEventMode);

/// # Safety
/// FMI 2.0 `fmi2NewDiscreteStates`: `info` points to an fmi2EventInfo.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    call(c, "fmi2NewDiscreteStates", mask::NEW_DISCRETE_STATES, |_| {
        if info.is_null() {
            return Err(Fmi2Error::error("fmi2EventInfo is NULL"));
        }
        // SAFETY: non-null pointer to the importer's struct. No events: nothing to update.
        unsafe { *info = fmi2EventInfo::default() };
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2NewDiscreteStatesTYPE, fmi2NewDiscreteStates);

/// # Safety
/// FMI 2.0 `fmi2EnterContinuousTimeMode`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2EnterContinuousTimeMode", mask::ENTER_CONTINUOUS_TIME_MODE, |inst| {
        inst.state = st::CONTINUOUS_TIME_MODE;
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2EnterContinuousTimeModeTYPE, fmi2EnterContinuousTimeMode);

/// # Safety
/// FMI 2.0 `fmi2CompletedIntegratorStep`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2CompletedIntegratorStep", mask::COMPLETED_INTEGRATOR_STEP, |_| {
        if enter_event.is_null() || terminate.is_null() {
            return Err(Fmi2Error::error("enterEventMode or terminateSimulation is NULL"));
        }
        // SAFETY: non-null pointers to the importer's booleans.
        unsafe {
            *enter_event = 0;
            *terminate = 0;
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2CompletedIntegratorStepTYPE, fmi2CompletedIntegratorStep);

/// # Safety
/// FMI 2.0 `fmi2SetTime`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    call(c, "fmi2SetTime", mask::SET_TIME, |inst| {
        if !time.is_finite() {
            return Err(Fmi2Error::error(format!("time must be finite but was {time}")));
        }
        inst.time = time;
        if let Some(me) = inst.slave.model_exchange() {
            me.set_time(time);
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2SetTimeTYPE, fmi2SetTime);

/// # Safety
/// FMI 2.0 `fmi2SetContinuousStates`: `x` has `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    call(c, "fmi2SetContinuousStates", mask::SET_CONTINUOUS_STATES, |inst| {
        check_nx(inst, nx, "fmi2SetContinuousStates")?;
        // SAFETY: nx readable elements.
        let xs = unsafe { slice(x, nx, "x") }?;
        if let Some(me) = inst.slave.model_exchange() {
            me.set_states(xs)?;
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2SetContinuousStatesTYPE, fmi2SetContinuousStates);

/// # Safety
/// FMI 2.0 `fmi2GetDerivatives`: `dx` has `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status {
    call(c, "fmi2GetDerivatives", mask::GET_DERIVATIVES, |inst| {
        check_nx(inst, nx, "fmi2GetDerivatives")?;
        // SAFETY: nx writable elements.
        let out = unsafe { slice_mut(dx, nx, "derivatives") }?;
        if let Some(me) = inst.slave.model_exchange() {
            me.get_derivatives(out)?;
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetDerivativesTYPE, fmi2GetDerivatives);

/// # Safety
/// FMI 2.0 `fmi2GetEventIndicators`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: fmi2Component, _z: *mut fmi2Real, nz: usize) -> fmi2Status {
    call(c, "fmi2GetEventIndicators", mask::GET_EVENT_INDICATORS, |_| {
        if nz != 0 {
            return Err(Fmi2Error::error(format!(
                "this FMU has no event indicators (numberOfEventIndicators = 0), nz was {nz}"
            )));
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetEventIndicatorsTYPE, fmi2GetEventIndicators);

/// # Safety
/// FMI 2.0 `fmi2GetContinuousStates`: `x` has `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    call(c, "fmi2GetContinuousStates", mask::GET_CONTINUOUS_STATES, |inst| {
        check_nx(inst, nx, "fmi2GetContinuousStates")?;
        // SAFETY: nx writable elements.
        let out = unsafe { slice_mut(x, nx, "x") }?;
        if let Some(me) = inst.slave.model_exchange() {
            me.get_states(out)?;
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetContinuousStatesTYPE, fmi2GetContinuousStates);

/// # Safety
/// FMI 2.0 `fmi2GetNominalsOfContinuousStates`: `x` has `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    call(c, "fmi2GetNominalsOfContinuousStates", mask::GET_NOMINALS, |inst| {
        check_nx(inst, nx, "fmi2GetNominalsOfContinuousStates")?;
        // SAFETY: nx writable elements.
        let out = unsafe { slice_mut(x, nx, "x_nominal") }?;
        if let Some(me) = inst.slave.model_exchange() {
            me.nominals(out);
        }
        Ok(fmi2Status_fmi2OK)
    })
}
pin!(fmi2GetNominalsOfContinuousStatesTYPE, fmi2GetNominalsOfContinuousStates);

/// The value of an `fmi2Status` for tests and tools.
#[allow(non_upper_case_globals)]
pub fn status_name(s: fmi2Status) -> &'static str {
    match s {
        fmi2Status_fmi2OK => "fmi2OK",
        fmi2Status_fmi2Warning => "fmi2Warning",
        fmi2Status_fmi2Discard => "fmi2Discard",
        fmi2Status_fmi2Error => "fmi2Error",
        fmi2Status_fmi2Fatal => "fmi2Fatal",
        _ => "fmi2Pending",
    }
}

#[cfg(test)]
mod tests {
    use super::description::{Start, VarType};
    use super::slave::Slave;
    use super::{controller, generated, plant};

    /// Every start value of the three model descriptions equals the Rust default it stands for
    /// (`Params::default()`, the controller defaults), so XML and code cannot drift.
    fn check<H>(info: &super::description::ModelInfo<H>, mut slave: impl Slave) {
        let mut checked = 0;
        for v in info.variables {
            let Some(start) = v.start else { continue };
            let ok = match (start, v.ty) {
                (Start::Real(s), VarType::Real) => slave.get_real(v.vr).unwrap().to_bits() == s.to_bits(),
                (Start::Integer(s), VarType::Integer) => slave.get_integer(v.vr).unwrap() == s,
                (Start::Boolean(s), VarType::Boolean) => slave.get_boolean(v.vr).unwrap() == s,
                _ => false,
            };
            assert!(ok, "{}: start of {} differs from the Rust default", info.model_identifier, v.name);
            checked += 1;
        }
        assert!(checked > 30, "{checked}");
    }

    #[test]
    fn xml_starts_equal_rust_defaults() {
        check(&generated::hypersonic_vehicle::INFO, plant::PlantSlave::default());
        check(&generated::lqr_rigid::INFO, controller::ControllerSlave::new(false));
        check(&generated::lqr_flexible::INFO, controller::ControllerSlave::new(true));
    }

    /// The plant's input start values are the nominal flexible trim (so it starts in equilibrium).
    #[test]
    fn plant_input_start_is_the_nominal_trim() {
        let v = crate::model::Vehicle::new(crate::model::Params::default()).unwrap();
        let t = crate::analysis::trim(&v, 8.0, 26000.0).unwrap();
        assert!((t.u[0] - plant::INPUT_START[0]).abs() < 1e-12 && (t.u[1] - plant::INPUT_START[1]).abs() < 1e-12);
    }

    /// Every variable of each description resolves (also enforced at compile time) and the
    /// value references are unique per base type (also enforced by build.rs).
    #[test]
    fn value_references_are_unique() {
        for ids in [
            generated::hypersonic_vehicle::INFO.index,
            generated::lqr_rigid::INFO.index,
            generated::lqr_flexible::INFO.index,
        ] {
            for idx in ids {
                assert!(idx.windows(2).all(|w| w[0].0 < w[1].0));
            }
        }
    }
}
