//! The FMI 3.0 face (Model Exchange and Co-Simulation): the 75 `fmi3*` functions of
//! `fmi3Functions.h`, each one call into the core (`crate::fmi::core`) with its legality mask
//! from the FMI 3.0 table ([`mask3`], in `states.rs`), as the Reference FMUs' `fmi3Functions.c`
//! is over `model.h`. The FMI 2.0 face is `fmi2.rs` beside this folder; neither imports the other.
//! This file has what is supported; the exports of what is not are in `unsupported.rs`, and
//! `support.rs` holds what both use (`call`, the `pin!` macro).
//! The same slaves serve both standards; the FMI 3.0 variables (arrays included) are expanded to
//! the FMI 2.0 scalars by the core's lookup, generated from the same `modelDescription/*.xml`.
//!
//! Co-Simulation has no event mode: Initialization Mode → Step Mode, `fmi3DoStep` never returns
//! early and writes all four out-arguments on every return; a step the model cannot complete is
//! fmi3Discard with the state kept, `lastSuccessfulTime` = the step's start,
//! `terminateSimulation` = false and the instance still in Step Mode at that point (FMI 3.0.2
//! §2.2.3; docs/fmi.md). Logging follows the enabled categories only (loggingOn = false: no
//! logger call at all). Model Exchange: 11 continuous states (plant), no event
//! indicators. Not supported (one log line, fmi3Error; the descriptions do not declare them;
//! `unsupported.rs`):
//! clocks, scheduled execution, Configuration Mode (no structural parameters), variable
//! dependencies at run time (the descriptions carry them), output derivatives, Float32, the
//! 8/16/64-bit integer types, String and Binary (no such variables), and derivatives of the
//! controllers.

#![allow(non_upper_case_globals)]

mod support;
mod unsupported;

use super::core::{self, Instance, opt_str, put, slice, slice_mut};
use super::description::VarType;
use super::fmu_state;
use super::logging::Logger;
use super::panic::contained;
use super::slave::SlaveError;
use super::states::{Status, mask3, st};
use fmi_sys::fmi3::*;
use std::ffi::{CStr, c_char};
use support::{call, pin};

pub use super::states::mask3 as mask;
// The exports keep their paths (`fmi3::fmi3GetClock`, ...) as before the split.
pub use unsupported::*;

/// fmi3GetVersion: "3.0".
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}
pin!(fmi3GetVersionTYPE, fmi3GetVersion);

/// # Safety
/// C strings valid or NULL.
unsafe fn instantiate(
    name: fmi3String,
    token: fmi3String,
    logging_on: bool,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    model_exchange: bool,
    refusal: Option<&str>,
) -> fmi3Instance {
    contained(|| {
        let logger = Logger::Fmi3 { logger: log, env };
        // SAFETY: NUL-terminated strings from the importer, or NULL.
        let name = unsafe { opt_str(name) }.filter(|s| !s.is_empty()).map(CStr::to_owned);
        if let Some(why) = refusal {
            let shown = name.clone().unwrap_or_else(|| c"(unnamed)".to_owned());
            logger.log(&shown, Status::Error, "logStatusError", why);
            return std::ptr::null_mut();
        }
        let token = unsafe { opt_str(token) }.map(|s| s.to_string_lossy().into_owned());
        core::instantiate(logger, name, token, model_exchange, logging_on)
            .map_or(std::ptr::null_mut(), |i| Box::into_raw(i) as fmi3Instance)
    })
    .unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// FMI 3.0 `fmi3InstantiateModelExchange`: C strings valid or NULL.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the caller's contract.
    unsafe { instantiate(instance_name, token, logging_on, env, log, true, None) }
}
pin!(fmi3InstantiateModelExchangeTYPE, fmi3InstantiateModelExchange);

/// # Safety
/// FMI 3.0 `fmi3InstantiateCoSimulation`: C strings valid or NULL.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let refusal = if event_mode_used {
        Some("fmi3InstantiateCoSimulation: eventModeUsed = true, but this FMU has no event mode (hasEventMode = false)")
    } else if n_required_intermediate > 0 {
        Some(
            "fmi3InstantiateCoSimulation: intermediate variables were requested, but this FMU provides no intermediate update",
        )
    } else {
        None
    };
    // SAFETY: the caller's contract.
    unsafe { instantiate(instance_name, token, logging_on, env, log, false, refusal) }
}
pin!(fmi3InstantiateCoSimulationTYPE, fmi3InstantiateCoSimulation);

/// # Safety
/// FMI 3.0 `fmi3InstantiateScheduledExecution`: not supported (logs, returns NULL).
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback,
    _lock: fmi3LockPreemptionCallback,
    _unlock: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let why = "fmi3InstantiateScheduledExecution: scheduled execution is not supported by this FMU";
    // SAFETY: the caller's contract.
    unsafe { instantiate(instance_name, token, logging_on, env, log, false, Some(why)) }
}
pin!(fmi3InstantiateScheduledExecutionTYPE, fmi3InstantiateScheduledExecution);

/// # Safety
/// `c` is NULL or an instance from this library, not used afterwards.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    // SAFETY: the caller's contract.
    unsafe { core::free_instance(c) }
}
pin!(fmi3FreeInstanceTYPE, fmi3FreeInstance);

/// # Safety
/// FMI 3.0 `fmi3SetDebugLogging`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    call(c, "fmi3SetDebugLogging", mask3::SET_DEBUG_LOGGING, |inst| {
        // SAFETY: n C strings.
        inst.set_debug_logging(on, &unsafe { core::category_names(categories, n) }?)
    })
}
pin!(fmi3SetDebugLoggingTYPE, fmi3SetDebugLogging);

/// # Safety
/// FMI 3.0 `fmi3EnterInitializationMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    call(c, "fmi3EnterInitializationMode", mask3::ENTER_INITIALIZATION_MODE, |inst| {
        inst.setup_experiment(
            "fmi3EnterInitializationMode",
            tolerance_defined.then_some(tolerance),
            start_time,
            stop_time_defined.then_some(stop_time),
        )?;
        inst.enter_initialization_mode()
    })
}
pin!(fmi3EnterInitializationModeTYPE, fmi3EnterInitializationMode);

/// # Safety
/// FMI 3.0 `fmi3ExitInitializationMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3ExitInitializationMode", mask3::EXIT_INITIALIZATION_MODE, |inst| {
        inst.exit_initialization_mode("fmi3ExitInitializationMode")
    })
}
pin!(fmi3ExitInitializationModeTYPE, fmi3ExitInitializationMode);

/// # Safety
/// FMI 3.0 `fmi3EnterEventMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3EnterEventMode", mask3::ENTER_EVENT_MODE, |inst| inst.enter_state(st::EVENT_MODE))
}
pin!(fmi3EnterEventModeTYPE, fmi3EnterEventMode);

/// # Safety
/// FMI 3.0 `fmi3Terminate`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3Terminate", mask3::TERMINATE, |inst| inst.enter_state(st::TERMINATED))
}
pin!(fmi3TerminateTYPE, fmi3Terminate);

/// # Safety
/// FMI 3.0 `fmi3Reset`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3Reset", mask3::RESET, |inst| inst.reset())
}
pin!(fmi3ResetTYPE, fmi3Reset);

// --- Getting and setting values -------------------------------------------------------------

/// The FMI 2.0 scalars of one FMI 3.0 get/set call of a type without `time` (Int32,
/// Enumeration, Boolean: the type check leaves time out).
fn scalars(inst: &Instance, want: &[&str], vrs: &[u32], n_values: usize) -> Result<Vec<u32>, SlaveError> {
    Ok(inst.expand3(want, vrs, n_values)?.scalars)
}

/// # Safety
/// FMI 3.0 `fmi3GetFloat64`: `vr` has `nvr` elements, `values` `n_values`. `time` may come with
/// any other Float64 variables, in any position.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    call(c, "fmi3GetFloat64", mask3::GET, |inst| {
        // SAFETY: importer arrays of the given lengths.
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let out = unsafe { slice_mut(values, n_values, "values") }?;
        let e = inst.expand3(&["Float64"], vrs, n_values)?;
        if e.time_at.is_empty() {
            return inst.get_reals(&e.scalars, out);
        }
        let mut reals = vec![0.0; e.scalars.len()];
        let status = inst.get_reals(&e.scalars, &mut reals)?;
        let mut next = reals.into_iter();
        for (k, o) in out.iter_mut().enumerate() {
            *o = if e.time_at.contains(&k) { inst.time } else { next.next().expect("one value per scalar") };
        }
        Ok(status)
    })
}
pin!(fmi3GetFloat64TYPE, fmi3GetFloat64);

/// # Safety
/// FMI 3.0 `fmi3SetFloat64`: `vr` has `nvr` elements, `values` `n_values`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    call(c, "fmi3SetFloat64", mask3::SET, |inst| {
        // SAFETY: importer arrays of the given lengths.
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let vals = unsafe { slice(values, n_values, "values") }?;
        let e = inst.expand3(&["Float64"], vrs, n_values)?;
        if !e.time_at.is_empty() {
            return Err(SlaveError::error("time (independent) cannot be set; fmi3SetTime sets it in Model Exchange"));
        }
        inst.set_reals(&e.scalars, vals)
    })
}
pin!(fmi3SetFloat64TYPE, fmi3SetFloat64);

macro_rules! int_access {
    ($get:ident, $get_ty:ident, $set:ident, $set_ty:ident, $cty:ty, $want:expr) => {
        /// # Safety
        /// FMI 3.0 getter: `vr` has `nvr` elements, `values` `n_values`.
        #[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
        pub unsafe extern "C" fn $get(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *mut $cty,
            n_values: usize,
        ) -> fmi3Status {
            call(c, stringify!($get), mask3::GET, |inst| {
                // SAFETY: importer arrays of the given lengths.
                let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
                let out = unsafe { slice_mut(values, n_values, "values") }?;
                let s = scalars(inst, &[$want], vrs, n_values)?;
                let mut v = vec![0i32; s.len()];
                inst.get_integers(&s, &mut v)?;
                for (o, x) in out.iter_mut().zip(v) {
                    *o = x as $cty;
                }
                Ok(Status::Ok)
            })
        }
        pin!($get_ty, $get);

        /// # Safety
        /// FMI 3.0 setter: `vr` has `nvr` elements, `values` `n_values`.
        #[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
        pub unsafe extern "C" fn $set(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: *const $cty,
            n_values: usize,
        ) -> fmi3Status {
            call(c, stringify!($set), mask3::SET, |inst| {
                // SAFETY: importer arrays of the given lengths.
                let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
                let vals = unsafe { slice(values, n_values, "values") }?;
                let s = scalars(inst, &[$want], vrs, n_values)?;
                let v = vals
                    .iter()
                    .map(|&x| i32::try_from(x).map_err(|_| SlaveError::error(format!("value {x} is out of range"))))
                    .collect::<Result<Vec<i32>, _>>()?;
                inst.set_integers(&s, &v)
            })
        }
        pin!($set_ty, $set);
    };
}

int_access!(fmi3GetInt32, fmi3GetInt32TYPE, fmi3SetInt32, fmi3SetInt32TYPE, fmi3Int32, "Int32");
int_access!(fmi3GetInt64, fmi3GetInt64TYPE, fmi3SetInt64, fmi3SetInt64TYPE, fmi3Int64, "Enumeration");

/// # Safety
/// FMI 3.0 `fmi3GetBoolean`: `vr` has `nvr` elements, `values` `n_values`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    call(c, "fmi3GetBoolean", mask3::GET, |inst| {
        // SAFETY: importer arrays of the given lengths.
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let out = unsafe { slice_mut(values, n_values, "values") }?;
        let s = scalars(inst, &["Boolean"], vrs, n_values)?;
        inst.get_booleans(&s, out)
    })
}
pin!(fmi3GetBooleanTYPE, fmi3GetBoolean);

/// # Safety
/// FMI 3.0 `fmi3SetBoolean`: `vr` has `nvr` elements, `values` `n_values`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    call(c, "fmi3SetBoolean", mask3::SET, |inst| {
        // SAFETY: importer arrays of the given lengths.
        let vrs = unsafe { slice(vr, nvr, "valueReferences") }?;
        let vals = unsafe { slice(values, n_values, "values") }?;
        let s = scalars(inst, &["Boolean"], vrs, n_values)?;
        inst.set_booleans(&s, vals)
    })
}
pin!(fmi3SetBooleanTYPE, fmi3SetBoolean);

// --- FMU state -------------------------------------------------------------------------------

/// # Safety
/// FMI 3.0 `fmi3GetFMUState`: `state` points to NULL or to a state from this library.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the caller's contract.
    call(c, "fmi3GetFMUState", mask3::FMU_STATE, |inst| unsafe { fmu_state::get_fmu_state(inst, state) })
}
pin!(fmi3GetFMUStateTYPE, fmi3GetFMUState);

/// # Safety
/// FMI 3.0 `fmi3SetFMUState`: `state` from this library, not freed.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    // SAFETY: the caller's contract.
    call(c, "fmi3SetFMUState", mask3::FMU_STATE, |inst| unsafe { fmu_state::set_fmu_state(inst, state) })
}
pin!(fmi3SetFMUStateTYPE, fmi3SetFMUState);

/// # Safety
/// FMI 3.0 `fmi3FreeFMUState`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: the caller's contract.
    call(c, "fmi3FreeFMUState", mask3::FMU_STATE, |_| unsafe { fmu_state::free_fmu_state(state) })
}
pin!(fmi3FreeFMUStateTYPE, fmi3FreeFMUState);

/// # Safety
/// FMI 3.0 `fmi3SerializedFMUStateSize`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: the caller's contract.
    call(c, "fmi3SerializedFMUStateSize", mask3::FMU_STATE, |_| unsafe { fmu_state::serialized_size(state, size) })
}
pin!(fmi3SerializedFMUStateSizeTYPE, fmi3SerializedFMUStateSize);

/// # Safety
/// FMI 3.0 `fmi3SerializeFMUState`: `bytes` has `size` writable bytes.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the caller's contract.
    call(c, "fmi3SerializeFMUState", mask3::FMU_STATE, |_| unsafe { fmu_state::serialize(state, bytes, size) })
}
pin!(fmi3SerializeFMUStateTYPE, fmi3SerializeFMUState);

/// # Safety
/// FMI 3.0 `fmi3DeserializeFMUState`: `bytes` has `size` readable bytes.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the caller's contract.
    call(c, "fmi3DeserializeFMUState", mask3::FMU_STATE, |inst| unsafe {
        fmu_state::deserialize(inst, bytes, size, state)
    })
}
pin!(fmi3DeserializeFMUStateTYPE, fmi3DeserializeFMUState);

// --- Derivatives -----------------------------------------------------------------------------

/// The FMI 2.0 Real scalars behind FMI 3.0 unknowns and knowns, checked against the counts.
fn real_scalars(inst: &Instance, vrs: &[u32], n: usize, what: &str) -> Result<Vec<u32>, SlaveError> {
    let e = inst.expand3(&["Float64"], vrs, n).map_err(|e| SlaveError::error(format!("{what}: {}", e.message)))?;
    if !e.time_at.is_empty() {
        return Err(SlaveError::error(format!("{what}: time has no partial derivatives here")));
    }
    debug_assert!(e.scalars.is_empty() || e.ty == VarType::Real, "Float64 variables are Real scalars");
    Ok(e.scalars)
}

/// # Safety
/// FMI 3.0 `fmi3GetDirectionalDerivative`: arrays of the given lengths.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    call(c, "fmi3GetDirectionalDerivative", mask3::DERIVATIVES, |inst| {
        // SAFETY: importer arrays of the given lengths.
        let u = unsafe { slice(unknowns, n_unknowns, "unknowns") }?;
        let k = unsafe { slice(knowns, n_knowns, "knowns") }?;
        let seed = unsafe { slice(seed, n_seed, "seed") }?;
        let out = unsafe { slice_mut(sensitivity, n_sensitivity, "sensitivity") }?;
        let u = real_scalars(inst, u, n_sensitivity, "unknowns (nSensitivity)")?;
        let k = real_scalars(inst, k, n_seed, "knowns (nSeed)")?;
        inst.directional_derivative(&u, &k, seed, out)
    })
}
pin!(fmi3GetDirectionalDerivativeTYPE, fmi3GetDirectionalDerivative);

/// # Safety
/// FMI 3.0 `fmi3GetAdjointDerivative`: arrays of the given lengths.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    call(c, "fmi3GetAdjointDerivative", mask3::DERIVATIVES, |inst| {
        // SAFETY: importer arrays of the given lengths.
        let u = unsafe { slice(unknowns, n_unknowns, "unknowns") }?;
        let k = unsafe { slice(knowns, n_knowns, "knowns") }?;
        let seed = unsafe { slice(seed, n_seed, "seed") }?;
        let out = unsafe { slice_mut(sensitivity, n_sensitivity, "sensitivity") }?;
        let u = real_scalars(inst, u, n_seed, "unknowns (nSeed)")?;
        let k = real_scalars(inst, k, n_sensitivity, "knowns (nSensitivity)")?;
        inst.adjoint_derivative(&u, &k, seed, out)
    })
}
pin!(fmi3GetAdjointDerivativeTYPE, fmi3GetAdjointDerivative);

// --- Model Exchange -----------------------------------------------------------------------------

/// # Safety
/// FMI 3.0 `fmi3UpdateDiscreteStates`: every out-pointer valid.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    call(c, "fmi3UpdateDiscreteStates", mask3::UPDATE_DISCRETE_STATES, |_| {
        // SAFETY: the importer's out-pointers (NULL is refused). No events: nothing changes.
        unsafe {
            put(discrete_states_need_update, false, "discreteStatesNeedUpdate")?;
            put(terminate_simulation, false, "terminateSimulation")?;
            put(nominals_changed, false, "nominalsOfContinuousStatesChanged")?;
            put(values_changed, false, "valuesOfContinuousStatesChanged")?;
            put(next_event_time_defined, false, "nextEventTimeDefined")?;
            put(next_event_time, 0.0, "nextEventTime")?;
        }
        Ok(Status::Ok)
    })
}
pin!(fmi3UpdateDiscreteStatesTYPE, fmi3UpdateDiscreteStates);

/// # Safety
/// FMI 3.0 `fmi3EnterContinuousTimeMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3EnterContinuousTimeMode", mask3::ENTER_CONTINUOUS_TIME_MODE, |inst| {
        inst.enter_state(st::CONTINUOUS_TIME_MODE)
    })
}
pin!(fmi3EnterContinuousTimeModeTYPE, fmi3EnterContinuousTimeMode);

/// # Safety
/// FMI 3.0 `fmi3CompletedIntegratorStep`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: fmi3Instance,
    _no_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    call(c, "fmi3CompletedIntegratorStep", mask3::COMPLETED_INTEGRATOR_STEP, |_| {
        // SAFETY: the importer's out-pointers (NULL is refused).
        unsafe {
            put(enter_event_mode, false, "enterEventMode")?;
            put(terminate_simulation, false, "terminateSimulation")?;
        }
        Ok(Status::Ok)
    })
}
pin!(fmi3CompletedIntegratorStepTYPE, fmi3CompletedIntegratorStep);

/// # Safety
/// FMI 3.0 `fmi3SetTime`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    call(c, "fmi3SetTime", mask3::SET_TIME, |inst| inst.set_time(time))
}
pin!(fmi3SetTimeTYPE, fmi3SetTime);

/// # Safety
/// FMI 3.0 `fmi3SetContinuousStates`: `x` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status {
    call(c, "fmi3SetContinuousStates", mask3::SET_CONTINUOUS_STATES, |inst| {
        // SAFETY: nx readable elements.
        inst.set_continuous_states("fmi3SetContinuousStates", unsafe { slice(x, nx, "continuousStates") }?)
    })
}
pin!(fmi3SetContinuousStatesTYPE, fmi3SetContinuousStates);

/// # Safety
/// FMI 3.0 `fmi3GetContinuousStateDerivatives`: `dx` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: fmi3Instance,
    dx: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    call(c, "fmi3GetContinuousStateDerivatives", mask3::GET_CONTINUOUS_STATE_DERIVATIVES, |inst| {
        // SAFETY: nx writable elements.
        inst.get_derivatives("fmi3GetContinuousStateDerivatives", unsafe { slice_mut(dx, nx, "derivatives") }?)
    })
}
pin!(fmi3GetContinuousStateDerivativesTYPE, fmi3GetContinuousStateDerivatives);

/// # Safety
/// FMI 3.0 `fmi3GetEventIndicators`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, _z: *mut fmi3Float64, nz: usize) -> fmi3Status {
    call(c, "fmi3GetEventIndicators", mask3::GET_EVENT_INDICATORS, |inst| inst.get_event_indicators(nz))
}
pin!(fmi3GetEventIndicatorsTYPE, fmi3GetEventIndicators);

/// # Safety
/// FMI 3.0 `fmi3GetContinuousStates`: `x` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
    call(c, "fmi3GetContinuousStates", mask3::GET_CONTINUOUS_STATES, |inst| {
        // SAFETY: nx writable elements.
        inst.get_continuous_states("fmi3GetContinuousStates", unsafe { slice_mut(x, nx, "continuousStates") }?)
    })
}
pin!(fmi3GetContinuousStatesTYPE, fmi3GetContinuousStates);

/// # Safety
/// FMI 3.0 `fmi3GetNominalsOfContinuousStates`: `x` has `nx` elements.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: fmi3Instance,
    x: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    call(c, "fmi3GetNominalsOfContinuousStates", mask3::GET_NOMINALS, |inst| {
        // SAFETY: nx writable elements.
        inst.get_nominals("fmi3GetNominalsOfContinuousStates", unsafe { slice_mut(x, nx, "nominals") }?)
    })
}
pin!(fmi3GetNominalsOfContinuousStatesTYPE, fmi3GetNominalsOfContinuousStates);

/// # Safety
/// FMI 3.0 `fmi3GetNumberOfEventIndicators`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
    call(c, "fmi3GetNumberOfEventIndicators", mask3::GET_NUMBER_OF, |_| {
        // SAFETY: NULL or one writable usize.
        unsafe { put(n, 0, "nEventIndicators") }?;
        Ok(Status::Ok)
    })
}
pin!(fmi3GetNumberOfEventIndicatorsTYPE, fmi3GetNumberOfEventIndicators);

/// # Safety
/// FMI 3.0 `fmi3GetNumberOfContinuousStates`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
    call(c, "fmi3GetNumberOfContinuousStates", mask3::GET_NUMBER_OF, |inst| {
        // SAFETY: NULL or one writable usize.
        unsafe { put(n, inst.n_states(), "nContinuousStates") }?;
        Ok(Status::Ok)
    })
}
pin!(fmi3GetNumberOfContinuousStatesTYPE, fmi3GetNumberOfContinuousStates);

// --- Co-Simulation ------------------------------------------------------------------------------

/// # Safety
/// FMI 3.0 `fmi3EnterStepMode`: only after Event Mode, which Co-Simulation here does not have.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3EnterStepMode", mask3::ENTER_STEP_MODE, |inst| inst.enter_state(st::STEP_COMPLETE))
}
pin!(fmi3EnterStepModeTYPE, fmi3EnterStepMode);

/// # Safety
/// FMI 3.0 `fmi3DoStep`: the out-pointers are valid (NULL ones are refused before the step).
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    call(c, "fmi3DoStep", mask3::DO_STEP, |inst| {
        if event_handling_needed.is_null()
            || terminate_simulation.is_null()
            || early_return.is_null()
            || last_successful_time.is_null()
        {
            return Err(SlaveError::error(
                "an out-argument (eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) is NULL",
            ));
        }
        let result = inst.do_step(t, h);
        // SAFETY: non-null out-pointers of the importer, written on every return.
        unsafe {
            *event_handling_needed = false;
            // Never true: a Discarded step leaves Step Mode at its start, from which a smaller
            // step may succeed (FMI 3.0.2 §2.2.3; issue 22 item 1), and no other outcome of
            // these models requires the importer to stop (FMI 3.0.2 §4.2.1: terminateSimulation
            // is the FMU's request to end the simulation). `model_terminated` is FMI 2.0's
            // (fmi2Terminated), which FMI 3.0 instances never set.
            *terminate_simulation = false;
            *early_return = false;
            *last_successful_time = inst.last_successful_time;
        }
        result
    })
}
pin!(fmi3DoStepTYPE, fmi3DoStep);

/// The value of an `fmi3Status` for tests and tools.
pub fn status_name(s: fmi3Status) -> &'static str {
    match s {
        fmi3Status_fmi3OK => "fmi3OK",
        fmi3Status_fmi3Warning => "fmi3Warning",
        fmi3Status_fmi3Discard => "fmi3Discard",
        fmi3Status_fmi3Error => "fmi3Error",
        _ => "fmi3Fatal",
    }
}
