//! The FMI 2.0 face (Model Exchange and Co-Simulation): the 44 `fmi2*` exports, each one call
//! into the core (`core.rs`) with its legality mask from the FMI 2.0 table ([`mask`]), in the
//! shape of the Reference FMUs' `fmi2Functions.c`. The FMI 3.0 face is `crate::fmi3`; both are
//! thin layers over one core, and the slaves (`plant.rs`, `controller.rs`) know neither.
//!
//! This module also hosts what both faces share (kept here so that existing paths such as
//! `waverider::fmi2::generated` and `waverider::fmi2::plant` stay): the core, the FMU-state
//! format (`fmu_state.rs`), the `Slave` trait, the slaves and the model descriptions generated
//! by build.rs. `unsafe` lives in `crate::fmi2` and `crate::fmi3` only.
//!
//! One `.so` serves the three FMUs: `fmi2Instantiate` picks the slave by GUID. Instances are
//! independent heap objects (no global mutable state), so several instances of every FMU may run
//! in one process and on any thread.
//!
//! Not implemented (they log and return fmi2Error; the model descriptions do not declare them):
//! input/output derivatives, `fmi2CancelStep`, directional derivatives of the controllers.

// fmi-sys names its enum constants after the C header (fmi2Status_fmi2OK, ...).
#![allow(non_upper_case_globals)]

pub mod command;
pub mod controller;
pub mod core;
pub mod description;
pub mod design_model;
pub mod fmu_state;
pub mod lqi;
pub mod plant;
pub mod slave;

#[allow(clippy::all)]
pub mod generated {
    include!(concat!(env!("OUT_DIR"), "/model_descriptions.rs"));
}

pub use self::core::{LOG_CATEGORIES, mask, st};
pub use fmu_state::{check_serialized_state, example_serialized_state};

use self::core::{CallResult, Instance, Logger, Standard, Status, contained, slice, slice_mut, unsupported};
use fmi_sys::fmi2::*;
use slave::SlaveError;
use std::ffi::{CStr, c_char};

/// The core's wrapper for an FMI 2.0 function.
fn call(c: fmi2Component, func: &str, allowed: u16, body: impl FnOnce(&mut Instance) -> CallResult) -> fmi2Status {
    self::core::call(c, Standard::Fmi2, func, allowed, body) as fmi2Status
}

// Each export is pinned to its header typedef so a wrong signature cannot compile.
macro_rules! pin {
    ($ty:ident, $f:ident) => {
        const _: $ty = Some($f);
    };
}

#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}
pin!(fmi2GetTypesPlatformTYPE, fmi2GetTypesPlatform);

#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}
pin!(fmi2GetVersionTYPE, fmi2GetVersion);

/// A NUL-terminated importer string, or None for NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn opt_str(p: *const c_char) -> Option<&'static CStr> {
    // SAFETY: the caller's contract; the borrow does not outlive the call that passed it.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) })
}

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
        self::core::instantiate(logger, name, guid, model_exchange, logging_on != 0)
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
    unsafe { self::core::free_instance(c) }
}
pin!(fmi2FreeInstanceTYPE, fmi2FreeInstance);

/// The names of `n` log categories.
///
/// # Safety
/// `categories` points to `n` C strings (each NULL or NUL-terminated).
pub(crate) unsafe fn category_names(categories: *const *const c_char, n: usize) -> Result<Vec<String>, SlaveError> {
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
        inst.set_debug_logging(on != 0, &unsafe { category_names(categories, n) }?)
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
        unsafe { self::core::put(value, inst.last_successful_time, "value") }?;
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
        unsafe { self::core::put(value, inst.model_terminated as fmi2Boolean, "value") }?;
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
        unsafe { self::core::put(info, fmi2EventInfo::default(), "fmi2EventInfo") }?;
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

#[cfg(test)]
mod tests {
    use super::description::{Start, VarType};
    use super::slave::Slave;
    use super::{command, controller, generated, lqi, plant};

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
        // A floor against a description whose start values are not read at all: the Command,
        // the smallest, declares 29 (v0, h0, rate_v, rate_h, segments, 8 x (time, v, h)), under
        // the former floor of 30 that fitted the plant and the regulators.
        assert!(checked > 20, "{}: {checked}", info.model_identifier);
    }

    #[test]
    fn xml_starts_equal_rust_defaults() {
        check(&generated::hypersonic_vehicle::INFO, plant::PlantSlave::default());
        check(&generated::lqr_rigid::INFO, controller::ControllerSlave::new(false));
        check(&generated::lqr_flexible::INFO, controller::ControllerSlave::new(true));
        check(&generated::lqi_scheduled::INFO, lqi::LqiSlave::default());
        check(&generated::command::INFO, command::CommandSlave::default());
    }

    /// The LqiScheduled inputs and the Command's start values are the flexible design trim at
    /// Ma 8 / 26 km, to the last bit (so left unconnected, each holds that trim).
    #[test]
    fn lqi_and_command_starts_are_the_design_trim() {
        let v = crate::model::Vehicle::new(crate::model::Params::default()).unwrap();
        let t = crate::analysis::trim(&v, 8.0, 26000.0).unwrap();
        for i in 0..11 {
            assert_eq!(t.x[i].to_bits(), lqi::INPUT_START[i].to_bits(), "{}", crate::model::STATE_NAMES[i]);
        }
        assert_eq!((lqi::INPUT_START[11], lqi::INPUT_START[12]), (t.x[0], t.x[3]));
        assert_eq!((command::V0_START, command::H0_START), (t.x[0], t.x[3]));
    }

    /// The plant's input start values are the nominal flexible trim (so it starts in equilibrium).
    #[test]
    fn plant_input_start_is_the_nominal_trim() {
        let v = crate::model::Vehicle::new(crate::model::Params::default()).unwrap();
        let t = crate::analysis::trim(&v, 8.0, 26000.0).unwrap();
        assert!((t.u[0] - plant::INPUT_START[0]).abs() < 1e-12 && (t.u[1] - plant::INPUT_START[1]).abs() < 1e-12);
    }

    /// Every variable of each description resolves (also enforced at compile time), each base
    /// type's index is sorted (the lookup is a binary search), and the value references are
    /// unique over all four base types together (also enforced by build.rs), each in its type's
    /// range (Real 0..=998, Integer 1000..=1999, Boolean 2000..=2999).
    #[test]
    fn value_references_are_unique() {
        for (id, index) in [
            ("HypersonicVehicle", generated::hypersonic_vehicle::INFO.index),
            ("LqrRigid", generated::lqr_rigid::INFO.index),
            ("LqrFlexible", generated::lqr_flexible::INFO.index),
            ("LqiScheduled", generated::lqi_scheduled::INFO.index),
            ("Command", generated::command::INFO.index),
        ] {
            check_unique(id, index);
        }
        fn check_unique(id: &str, ids: [&[(u32, usize)]; 4]) {
            let ranges = [0..=998, 1000..=1999, 2000..=2999, 3000..=3999];
            let mut all = Vec::new();
            for (t, idx) in ids.iter().enumerate() {
                assert!(idx.windows(2).all(|w| w[0].0 < w[1].0), "{id}: index {t} not sorted");
                for e in idx.iter() {
                    assert!(ranges[t].contains(&e.0), "{id}: value reference {} of type {t} out of its range", e.0);
                    all.push(e.0);
                }
            }
            let n = all.len();
            all.sort();
            all.dedup();
            assert_eq!(all.len(), n, "{id}: a value reference is used by two base types");
            assert!(n > 0, "{id}: no variables");
        }
    }

    /// FNV-1a (64 bit) of the variable table: name, value reference, type, causality,
    /// variability and initial of every variable, in order. Stable (not std's DefaultHasher).
    fn table_hash<H>(info: &super::description::ModelInfo<H>) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in info.variables {
            let line =
                format!("{}|{}|{:?}|{:?}|{:?}|{:?}\n", v.name, v.vr, v.ty, v.causality, v.variability, v.initial);
            for b in line.bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
        h
    }

    /// The FMI 2.0 GUID identifies the interface contract: an importer that cached one FMU's
    /// value references must not accept a changed table under the same GUID. Each GUID is
    /// pinned here to the hash of its variable table; a change of the table fails this test
    /// until the GUID in modelDescription/<id>.xml is renewed and the pair below updated.
    #[test]
    fn guid_is_pinned_to_the_variable_table() {
        let pinned = [
            (
                generated::hypersonic_vehicle::INFO.guid,
                table_hash(&generated::hypersonic_vehicle::INFO),
                "HypersonicVehicle",
            ),
            (generated::lqr_rigid::INFO.guid, table_hash(&generated::lqr_rigid::INFO), "LqrRigid"),
            (generated::lqr_flexible::INFO.guid, table_hash(&generated::lqr_flexible::INFO), "LqrFlexible"),
            (generated::lqi_scheduled::INFO.guid, table_hash(&generated::lqi_scheduled::INFO), "LqiScheduled"),
            (generated::command::INFO.guid, table_hash(&generated::command::INFO), "Command"),
        ];
        let want: [(&str, u64); 5] = [
            ("{09a886ee-520f-4a44-b3e6-cd98af2bd7cf}", 0x07c7_e756_8e43_b577),
            ("{53d12356-680c-4337-911e-868b2ba6069b}", 0x0137_1bc1_f9d5_1a4c),
            ("{4f65a0f3-1080-4022-a003-7263b0196201}", 0x29ee_2598_30a6_e5a0),
            ("{3e8b1c47-9a2d-4f6e-b5c3-7d1a0e9f2b64}", 0x4b26_3ed7_5acd_2c64),
            ("{7d3f5a91-2c4e-4b8a-9e61-0f5c2a8d4b31}", 0xddc8_1769_420d_2fa4),
        ];
        for ((guid, hash, id), (g, h)) in pinned.iter().zip(want) {
            assert_eq!(
                (*guid, *hash),
                (g, h),
                "{id}: the variable table (hash {hash:#018x}) or GUID {guid} changed: renew the GUID in modelDescription/{id}.xml and pin the new pair here"
            );
        }
        let mut guids: Vec<&str> = pinned.iter().map(|p| p.0).collect();
        guids.sort();
        guids.dedup();
        assert_eq!(guids.len(), 5, "the five FMUs have distinct GUIDs");
    }

    /// The FMI 3.0 variables stand for every FMI 2.0 scalar exactly once (arrays for `K[i,j]`,
    /// `x_trim[i]`, `u_trim[i]`), plus `time`; their value references are unique and sorted (the
    /// core's lookup is a binary search).
    #[test]
    fn fmi3_variables_cover_every_fmi2_scalar_once() {
        use super::description::Var3;
        type Index = [&'static [(u32, usize)]; 4];
        let fmus: [(&[Var3], Index); 5] = [
            (generated::hypersonic_vehicle::FMI3_VARIABLES, generated::hypersonic_vehicle::INFO.index),
            (generated::lqr_rigid::FMI3_VARIABLES, generated::lqr_rigid::INFO.index),
            (generated::lqr_flexible::FMI3_VARIABLES, generated::lqr_flexible::INFO.index),
            (generated::lqi_scheduled::FMI3_VARIABLES, generated::lqi_scheduled::INFO.index),
            (generated::command::FMI3_VARIABLES, generated::command::INFO.index),
        ];
        for (vars, index) in fmus {
            let mut covered: Vec<(usize, u32)> =
                vars.iter().flat_map(|v| v.elements.iter().map(move |&e| (v.ty as usize, e))).collect();
            covered.sort();
            let mut all: Vec<(usize, u32)> = (0..4).flat_map(|t| index[t].iter().map(move |e| (t, e.0))).collect();
            all.sort();
            assert_eq!(covered, all);
            assert!(vars.windows(2).all(|w| w[0].vr < w[1].vr));
            assert_eq!(vars.iter().filter(|v| v.independent).count(), 1);
        }
        let k = generated::lqr_flexible::FMI3_VARIABLES.iter().find(|v| v.name == "K").unwrap();
        assert_eq!((k.ty3, k.elements.len()), ("Float64", 22));
    }
}
