//! The FMI core both faces (`fmi2.rs`, `fmi3/`) are thin layers over: the instance, the
//! generic wrapper every export goes through (null check, the state check against the standard's
//! mask table in `states.rs`, panic containment from `panic.rs`, logging through `logging.rs`
//! with the slaves' notes, status mapping), the variable lookup (FMI 2.0 scalars; FMI 3.0
//! variables, arrays included, expanded to those scalars), and the operations every export is
//! one call to. The FMU-state format is in `fmu_state.rs`.
//!
//! It knows the standards only through [`Standard`], the two logger callback types and the two
//! mask tables; it finds the slaves through their registry (`slaves::REGISTRY`), never sees
//! physics (that is the [`Slave`]'s) and never exports a symbol.

use super::description::{Causality, Initial, Var3, VarType, Variability};
use super::logging::{ALL_CATEGORIES, CAT_EVENTS, CAT_FMI_CALLS, FMI3_DEFAULT_CATEGORIES, LOG_CATEGORIES, Logger};
use super::panic::{InFmiCall, contained, take_panic_location};
use super::slave::{self, Failure, Slave, SlaveError};
use super::slaves;
use super::states::{Standard, Status, st, state_name_in};
use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

pub type CallResult = Result<Status, SlaveError>;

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
            let loc = take_panic_location().map(|l| format!(" at {l}")).unwrap_or_default();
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

/// A NUL-terminated importer string, or None for NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub unsafe fn opt_str(p: *const c_char) -> Option<&'static CStr> {
    // SAFETY: the caller's contract; the borrow does not outlive the call that passed it.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) })
}

/// The names of `n` log categories.
///
/// # Safety
/// `categories` points to `n` C strings (each NULL or NUL-terminated).
pub unsafe fn category_names(categories: *const *const c_char, n: usize) -> Result<Vec<String>, SlaveError> {
    // SAFETY: n valid C-string pointers.
    let cats = unsafe { slice(categories, n, "categories") }?;
    cats.iter()
        .map(|&p| {
            // SAFETY: NUL-terminated string from the importer, or NULL.
            unsafe { opt_str(p) }
                .map(|s| s.to_string_lossy().into_owned())
                .ok_or_else(|| SlaveError::error("a log category is NULL"))
        })
        .collect()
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
                state_name_in(inst.standard(), inst.state)
            )));
        }
    }
    Ok(())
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
        // The description's own word (its `start` attribute, generated by build.rs), not a
        // re-derivation from the defaults of `initial` (FMI 2.0.5 §2.2.7: a variable with
        // initial = calculated has no start, and FMI 3.0.2 the same).
        if !meta.has_start {
            return Err(SlaveError::error(format!(
                "variable {} ({:?}, initial = calculated) has no start value to get in Instantiated; \
                 it is computed from Initialization Mode on",
                meta.name, meta.causality
            )));
        }
    }
    Ok(())
}

/// A slave of `kind` at its start values.
pub fn default_slave(kind: slave::Kind) -> Box<dyn Slave> {
    (slaves::by_kind(kind).new)()
}

/// The FMI 3.0 variables of an FMU kind.
pub fn fmi3_variables(kind: slave::Kind) -> &'static [Var3] {
    slaves::by_kind(kind).fmi3_variables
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
    let Some(entry) = slaves::by_token(&token) else {
        let served: Vec<String> =
            slaves::REGISTRY.iter().map(|e| format!("{} {}", e.model_identifier, e.guid)).collect();
        return refuse(format!("unknown {what} {token}; this library serves {}", served.join(", ")));
    };
    let kind = entry.kind;
    let mut slave = (entry.new)();
    slave.set_model_exchange(model_exchange);
    let inst = Box::new(Instance {
        name,
        logger,
        debug: logging_on,
        // FMI 3.0: loggingOn enables the vendor-defined set or none (FMI 3.0.2 §2.3.1: "the
        // FMU enables a vendor defined set of <LogCategories>. This set should typically contain
        // categories for messages that explain execution errors, like fmi3Discard, fmi3Error and
        // fmi3Fatal"): the status categories and logEvents, not logFmiCalls (a line per call),
        // which only fmi3SetDebugLogging enables. FMI 2.0: loggingOn is the debug switch, every
        // category selected.
        categories: match (logger.standard(), logging_on) {
            (Standard::Fmi3, false) => 0,
            (Standard::Fmi3, true) => FMI3_DEFAULT_CATEGORIES,
            (Standard::Fmi2, _) => ALL_CATEGORIES,
        },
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
            && self.slave.has_own_tolerance()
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
