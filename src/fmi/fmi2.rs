//! The FMI 2.0 face (Model Exchange and Co-Simulation): the 44 `fmi2*` exports, each one call
//! into the core (`crate::fmi::core`) with its legality mask from the FMI 2.0 table ([`mask`],
//! in `states.rs`), in the shape of the Reference FMUs' `fmi2Functions.c`. The FMI 3.0 face is
//! `fmi3/` beside this file; neither imports the other, and the slaves (`crate::fmi::slaves`)
//! know neither. `fmi2Instantiate` picks the slave by GUID from the slaves' registry.
//!
//! Not implemented (they log and return fmi2Error; the model descriptions do not declare them):
//! input/output derivatives, `fmi2CancelStep`, directional derivatives of the controllers.

// fmi-sys names its enum constants after the C header (fmi2Status_fmi2OK, ...).
#![allow(non_upper_case_globals)]

use super::core::{self, CallResult, Instance, opt_str, slice, slice_mut, unsupported};
use super::fmu_state;
use super::logging::Logger;
use super::panic::contained;
use super::slave::SlaveError;
use super::states::{Standard, Status, mask, st};
use fmi_sys::fmi2::*;
use std::ffi::{CStr, c_char};

/// The core's wrapper for an FMI 2.0 function.
fn call(c: fmi2Component, func: &str, allowed: u16, body: impl FnOnce(&mut Instance) -> CallResult) -> fmi2Status {
    core::call(c, Standard::Fmi2, func, allowed, body) as fmi2Status
}

// Each export is pinned to its header typedef so a wrong signature cannot compile.
macro_rules! pin {
    ($ty:ident, $f:ident) => {
        const _: $ty = Some($f);
    };
}

/// fmi2GetTypesPlatform: "default".
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}
pin!(fmi2GetTypesPlatformTYPE, fmi2GetTypesPlatform);

/// fmi2GetVersion: "2.0".
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}
pin!(fmi2GetVersionTYPE, fmi2GetVersion);

/// # Safety
/// FMI 2.0 `fmi2Instantiate`: C strings valid or NULL, `functions` valid or NULL.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    contained(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, points to the importer's callback struct; copied, not retained.
        let cb = unsafe { *functions };
        let logger = Logger::Fmi2 { logger: cb.logger, env: cb.componentEnvironment };
        // SAFETY: NUL-terminated strings from the importer, or NULL.
        let name = unsafe { opt_str(instance_name) }.filter(|s| !s.is_empty()).map(CStr::to_owned);
        let guid = unsafe { opt_str(guid) }.map(|s| s.to_string_lossy().into_owned());
        let model_exchange = match fmu_type {
            fmi2Type_fmi2CoSimulation => false,
            fmi2Type_fmi2ModelExchange => true,
            other => {
                let shown = name.clone().unwrap_or_else(|| c"(unnamed)".to_owned());
                logger.log(
                    &shown,
                    Status::Error,
                    "logStatusError",
                    &format!(
                        "fmi2Instantiate: fmuType must be fmi2ModelExchange (0) or fmi2CoSimulation (1), got {other}"
                    ),
                );
                return std::ptr::null_mut();
            }
        };
        core::instantiate(logger, name, guid, model_exchange, logging_on != 0)
            .map_or(std::ptr::null_mut(), |i| Box::into_raw(i) as fmi2Component)
    })
    .unwrap_or(std::ptr::null_mut())
}
pin!(fmi2InstantiateTYPE, fmi2Instantiate);

/// # Safety
/// `c` is NULL or an instance from `fmi2Instantiate`, not used afterwards.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: the caller's contract.
    unsafe { core::free_instance(c) }
}
pin!(fmi2FreeInstanceTYPE, fmi2FreeInstance);

/// # Safety
/// FMI 2.0 `fmi2SetDebugLogging`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call(c, "fmi2SetDebugLogging", mask::SET_DEBUG_LOGGING, |inst| {
        inst.set_debug_logging(on != 0, &unsafe { core::category_names(categories, n) }?)
    })
}
pin!(fmi2SetDebugLoggingTYPE, fmi2SetDebugLogging);

/// # Safety
/// FMI 2.0 `fmi2SetupExperiment`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    call(c, "fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
        inst.setup_experiment(
            "fmi2SetupExperiment",
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
    })
}
pin!(fmi2SetupExperimentTYPE, fmi2SetupExperiment);

/// # Safety
/// FMI 2.0 `fmi2EnterInitializationMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2EnterInitializationMode", mask::ENTER_INITIALIZATION_MODE, |inst| inst.enter_initialization_mode())
}
pin!(fmi2EnterInitializationModeTYPE, fmi2EnterInitializationMode);

/// # Safety
/// FMI 2.0 `fmi2ExitInitializationMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2ExitInitializationMode", mask::EXIT_INITIALIZATION_MODE, |inst| {
        inst.exit_initialization_mode("fmi2ExitInitializationMode")
    })
}
pin!(fmi2ExitInitializationModeTYPE, fmi2ExitInitializationMode);

/// # Safety
/// FMI 2.0 `fmi2Terminate`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Terminate", mask::TERMINATE, |inst| inst.enter_state(st::TERMINATED))
}
pin!(fmi2TerminateTYPE, fmi2Terminate);

/// # Safety
/// FMI 2.0 `fmi2Reset`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2Reset", mask::RESET, |inst| inst.reset())
}
pin!(fmi2ResetTYPE, fmi2Reset);

macro_rules! getter {
    ($name:ident, $ty:ident, $cty:ty, $method:ident, $rust:ty, $conv:expr) => {
        /// # Safety
        /// FMI 2.0 getter: `vr` and `value` point to `nvr` elements.
        #[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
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
                let mut values = vec![<$rust>::default(); nvr];
                inst.$method(vrs, &mut values)?;
                for (o, v) in out.iter_mut().zip(values) {
                    *o = $conv(v);
                }
                Ok(Status::Ok)
            })
        }
        pin!($ty, $name);
    };
}

getter!(fmi2GetReal, fmi2GetRealTYPE, fmi2Real, get_reals, f64, |v: f64| v);
getter!(fmi2GetInteger, fmi2GetIntegerTYPE, fmi2Integer, get_integers, i32, |v: i32| v);
getter!(fmi2GetBoolean, fmi2GetBooleanTYPE, fmi2Boolean, get_booleans, bool, |v: bool| v as fmi2Boolean);

macro_rules! setter {
    ($name:ident, $ty:ident, $cty:ty, $method:ident, $conv:expr) => {
        /// # Safety
        /// FMI 2.0 setter: `vr` and `value` point to `nvr` elements.
        #[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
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
                let converted: Vec<_> = vals.iter().map(|&v| $conv(v)).collect();
                inst.$method(vrs, &converted)
            })
        }
        pin!($ty, $name);
    };
}

setter!(fmi2SetReal, fmi2SetRealTYPE, fmi2Real, set_reals, |v: f64| v);
setter!(fmi2SetInteger, fmi2SetIntegerTYPE, fmi2Integer, set_integers, |v: i32| v);
setter!(fmi2SetBoolean, fmi2SetBooleanTYPE, fmi2Boolean, set_booleans, |v: i32| v != 0);

/// No String variables: any value reference is unknown.
fn no_strings(vrs: &[u32]) -> CallResult {
    match vrs.first() {
        None => Ok(Status::Ok),
        Some(r) => {
            Err(SlaveError::error(format!("unknown String value reference {r} (this FMU has no String variables)")))
        }
    }
}

/// # Safety
/// FMI 2.0 `fmi2GetString`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: importer array of nvr elements.
    call(c, "fmi2GetString", mask::GET, |_| no_strings(unsafe { slice(vr, nvr, "vr") }?))
}
pin!(fmi2GetStringTYPE, fmi2GetString);

/// # Safety
/// FMI 2.0 `fmi2SetString`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: importer array of nvr elements.
    call(c, "fmi2SetString", mask::SET, |_| no_strings(unsafe { slice(vr, nvr, "vr") }?))
}
pin!(fmi2SetStringTYPE, fmi2SetString);

/// # Safety
/// FMI 2.0 `fmi2DoStep`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, _no_prior: fmi2Boolean) -> fmi2Status {
    call(c, "fmi2DoStep", mask::DO_STEP, |inst| inst.do_step(t, h))
}
pin!(fmi2DoStepTYPE, fmi2DoStep);

/// # Safety
/// FMI 2.0 `fmi2GetRealStatus`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    call(c, "fmi2GetRealStatus", mask::GET_STATUS, |inst| {
        if s != fmi2StatusKind_fmi2LastSuccessfulTime {
            return Err(SlaveError::error(format!(
                "fmi2GetRealStatus supports fmi2LastSuccessfulTime only, got status kind {s}"
            )));
        }
        // SAFETY: NULL or one fmi2Real.
        unsafe { core::put(value, inst.last_successful_time, "value") }?;
        Ok(Status::Ok)
    })
}
pin!(fmi2GetRealStatusTYPE, fmi2GetRealStatus);

/// # Safety
/// FMI 2.0 `fmi2GetBooleanStatus`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2GetBooleanStatus", mask::GET_STATUS, |inst| {
        if s != fmi2StatusKind_fmi2Terminated {
            return Err(SlaveError::error(format!(
                "fmi2GetBooleanStatus supports fmi2Terminated only, got status kind {s}"
            )));
        }
        // SAFETY: NULL or one fmi2Boolean.
        unsafe { core::put(value, inst.model_terminated as fmi2Boolean, "value") }?;
        Ok(Status::Ok)
    })
}
pin!(fmi2GetBooleanStatusTYPE, fmi2GetBooleanStatus);

/// # Safety
/// FMI 2.0 `fmi2GetStatus`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    call(c, "fmi2GetStatus", mask::GET_STATUS, |_| {
        Err(SlaveError::error(format!("fmi2GetStatus: status kind {s} is not provided (no asynchronous steps)")))
    })
}
pin!(fmi2GetStatusTYPE, fmi2GetStatus);

/// # Safety
/// FMI 2.0 `fmi2GetIntegerStatus`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, "fmi2GetIntegerStatus", mask::GET_STATUS, |_| {
        Err(SlaveError::error(format!("fmi2GetIntegerStatus: status kind {s} is not provided")))
    })
}
pin!(fmi2GetIntegerStatusTYPE, fmi2GetIntegerStatus);

/// # Safety
/// FMI 2.0 `fmi2GetStringStatus`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    call(c, "fmi2GetStringStatus", mask::GET_STATUS, |_| {
        Err(SlaveError::error(format!("fmi2GetStringStatus: status kind {s} is not provided (no pending status)")))
    })
}
pin!(fmi2GetStringStatusTYPE, fmi2GetStringStatus);

// --- Declared unsupported in the model descriptions: log and return fmi2Error. ---

/// # Safety
/// FMI 2.0.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2CancelStep", st::ALL_BUT_FATAL, unsupported("fmi2CancelStep"))
}
pin!(fmi2CancelStepTYPE, fmi2CancelStep);

/// # Safety
/// FMI 2.0.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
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
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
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

/// # Safety
/// FMI 2.0 `fmi2GetFMUstate`: `state` points to NULL or to a state from this library.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the caller's contract.
    call(c, "fmi2GetFMUstate", mask::FMU_STATE, |inst| unsafe { fmu_state::get_fmu_state(inst, state) })
}
pin!(fmi2GetFMUstateTYPE, fmi2GetFMUstate);

/// # Safety
/// FMI 2.0 `fmi2SetFMUstate`: `state` from this library, not freed.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: the caller's contract.
    call(c, "fmi2SetFMUstate", mask::FMU_STATE, |inst| unsafe { fmu_state::set_fmu_state(inst, state) })
}
pin!(fmi2SetFMUstateTYPE, fmi2SetFMUstate);

/// # Safety
/// FMI 2.0 `fmi2FreeFMUstate`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the caller's contract.
    call(c, "fmi2FreeFMUstate", mask::FMU_STATE, |_| unsafe { fmu_state::free_fmu_state(state) })
}
pin!(fmi2FreeFMUstateTYPE, fmi2FreeFMUstate);

/// # Safety
/// FMI 2.0 `fmi2SerializedFMUstateSize`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    call(c, "fmi2SerializedFMUstateSize", mask::FMU_STATE, |_| unsafe { fmu_state::serialized_size(state, size) })
}
pin!(fmi2SerializedFMUstateSizeTYPE, fmi2SerializedFMUstateSize);

/// # Safety
/// FMI 2.0 `fmi2SerializeFMUstate`: `bytes` has `size` writable bytes.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    call(c, "fmi2SerializeFMUstate", mask::FMU_STATE, |_| unsafe {
        fmu_state::serialize(state, bytes as *mut u8, size)
    })
}
pin!(fmi2SerializeFMUstateTYPE, fmi2SerializeFMUstate);

/// # Safety
/// FMI 2.0 `fmi2DeSerializeFMUstate`: `bytes` has `size` readable bytes; `state` points to NULL
/// or a state from this library.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the caller's contract.
    call(c, "fmi2DeSerializeFMUstate", mask::FMU_STATE, |inst| unsafe {
        fmu_state::deserialize(inst, bytes as *const u8, size, state)
    })
}
pin!(fmi2DeSerializeFMUstateTYPE, fmi2DeSerializeFMUstate);

/// # Safety
/// FMI 2.0 `fmi2GetDirectionalDerivative`: arrays of `nu` and `nk` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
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
        inst.directional_derivative(u, k, seed, out)
    })
}
pin!(fmi2GetDirectionalDerivativeTYPE, fmi2GetDirectionalDerivative);

// --- Model Exchange ------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 `fmi2EnterEventMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2EnterEventMode", mask::ENTER_EVENT_MODE, |inst| inst.enter_state(st::EVENT_MODE))
}
pin!(fmi2EnterEventModeTYPE, fmi2EnterEventMode);

/// # Safety
/// FMI 2.0 `fmi2NewDiscreteStates`: `info` points to an fmi2EventInfo.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    call(c, "fmi2NewDiscreteStates", mask::NEW_DISCRETE_STATES, |_| {
        // SAFETY: NULL or the importer's struct. No events: nothing to update.
        unsafe { core::put(info, fmi2EventInfo::default(), "fmi2EventInfo") }?;
        Ok(Status::Ok)
    })
}
pin!(fmi2NewDiscreteStatesTYPE, fmi2NewDiscreteStates);

/// # Safety
/// FMI 2.0 `fmi2EnterContinuousTimeMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    call(c, "fmi2EnterContinuousTimeMode", mask::ENTER_CONTINUOUS_TIME_MODE, |inst| {
        inst.enter_state(st::CONTINUOUS_TIME_MODE)
    })
}
pin!(fmi2EnterContinuousTimeModeTYPE, fmi2EnterContinuousTimeMode);

/// # Safety
/// FMI 2.0 `fmi2CompletedIntegratorStep`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, "fmi2CompletedIntegratorStep", mask::COMPLETED_INTEGRATOR_STEP, |_| {
        if enter_event.is_null() || terminate.is_null() {
            return Err(SlaveError::error("enterEventMode or terminateSimulation is NULL"));
        }
        // SAFETY: non-null pointers to the importer's booleans.
        unsafe {
            *enter_event = 0;
            *terminate = 0;
        }
        Ok(Status::Ok)
    })
}
pin!(fmi2CompletedIntegratorStepTYPE, fmi2CompletedIntegratorStep);

/// # Safety
/// FMI 2.0 `fmi2SetTime`: Continuous-Time Mode, and Event Mode only for an FMU without
/// continuous states (FMI 2.0.5 §3.2.3: the table's Event Mode entry for fmi2SetTime carries the
/// footnote added by fmi-standard issue #394, only for a pure discrete-time FMU, the variant of
/// §3.1 whose time advances by fmi2SetTime in Event Mode because it has no continuous-time
/// equations). The Command and the regulators have no states; the plant and LqiScheduled have,
/// so for them it is an illegal call there.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    call(c, "fmi2SetTime", mask::SET_TIME, |inst| {
        let nx = inst.n_states();
        if inst.state == st::EVENT_MODE && nx > 0 {
            return Err(SlaveError::error(format!(
                "Illegal call sequence. In Event Mode fmi2SetTime is allowed only for an FMU without \
                 continuous states; this one has {nx} (FMI 2.0.5 §3.2.3)"
            )));
        }
        inst.set_time(time)
    })
}
pin!(fmi2SetTimeTYPE, fmi2SetTime);

/// # Safety
/// FMI 2.0 `fmi2SetContinuousStates`: `x` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    call(c, "fmi2SetContinuousStates", mask::SET_CONTINUOUS_STATES, |inst| {
        // SAFETY: nx readable elements.
        inst.set_continuous_states("fmi2SetContinuousStates", unsafe { slice(x, nx, "x") }?)
    })
}
pin!(fmi2SetContinuousStatesTYPE, fmi2SetContinuousStates);

/// # Safety
/// FMI 2.0 `fmi2GetDerivatives`: `dx` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status {
    call(c, "fmi2GetDerivatives", mask::GET_DERIVATIVES, |inst| {
        // SAFETY: nx writable elements.
        inst.get_derivatives("fmi2GetDerivatives", unsafe { slice_mut(dx, nx, "derivatives") }?)
    })
}
pin!(fmi2GetDerivativesTYPE, fmi2GetDerivatives);

/// # Safety
/// FMI 2.0 `fmi2GetEventIndicators`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: fmi2Component, _z: *mut fmi2Real, nz: usize) -> fmi2Status {
    call(c, "fmi2GetEventIndicators", mask::GET_EVENT_INDICATORS, |inst| inst.get_event_indicators(nz))
}
pin!(fmi2GetEventIndicatorsTYPE, fmi2GetEventIndicators);

/// # Safety
/// FMI 2.0 `fmi2GetContinuousStates`: `x` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    call(c, "fmi2GetContinuousStates", mask::GET_CONTINUOUS_STATES, |inst| {
        // SAFETY: nx writable elements.
        inst.get_continuous_states("fmi2GetContinuousStates", unsafe { slice_mut(x, nx, "x") }?)
    })
}
pin!(fmi2GetContinuousStatesTYPE, fmi2GetContinuousStates);

/// # Safety
/// FMI 2.0 `fmi2GetNominalsOfContinuousStates`: `x` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    call(c, "fmi2GetNominalsOfContinuousStates", mask::GET_NOMINALS, |inst| {
        // SAFETY: nx writable elements.
        inst.get_nominals("fmi2GetNominalsOfContinuousStates", unsafe { slice_mut(x, nx, "x_nominal") }?)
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
