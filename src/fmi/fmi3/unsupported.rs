//! The FMI 3.0 exports of what these FMUs do not have (the rest of the face is `mod.rs` beside
//! this file; both use `support.rs`): the get/set functions of the types without variables
//! (Float32, Int8, UInt8, Int16, UInt16, UInt32, UInt64, String, Binary: an unknown value
//! reference is fmi3Error, none is fmi3OK), clocks, Configuration Mode, variable
//! dependencies at run time (the descriptions carry them), fmi3EvaluateDiscreteStates (fmi3OK
//! without effect in Event Mode), fmi3ActivateModelPartition and output derivatives. Each
//! unsupported one logs one line and returns fmi3Error. fmi3InstantiateScheduledExecution, which
//! refuses through the face's instantiation, stays in `mod.rs`.

use super::support::{call, pin};
use crate::fmi::core::{CallResult, slice, unsupported};
use crate::fmi::logging::CAT_EVENTS;
use crate::fmi::slave::SlaveError;
use crate::fmi::states::{Status, mask3, st};
use fmi_sys::fmi3::*;

/// Types without variables in these FMUs: no value reference is known (none with nvr = 0).
fn no_variables(ty: &str, vrs: &[u32]) -> CallResult {
    match vrs.first() {
        None => Ok(Status::Ok),
        Some(r) => Err(SlaveError::error(format!("unknown {ty} value reference {r} (this FMU has no {ty} variables)"))),
    }
}

macro_rules! no_type {
    ($get:ident, $get_ty:ident, $set:ident, $set_ty:ident, $cty:ty, $name:expr) => {
        /// # Safety
        /// FMI 3.0 getter of a type these FMUs do not declare.
        #[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
        pub unsafe extern "C" fn $get(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *mut $cty,
            _n_values: usize,
        ) -> fmi3Status {
            // SAFETY: importer array of nvr elements.
            call(c, stringify!($get), mask3::GET, |_| {
                no_variables($name, unsafe { slice(vr, nvr, "valueReferences") }?)
            })
        }
        pin!($get_ty, $get);

        /// # Safety
        /// FMI 3.0 setter of a type these FMUs do not declare.
        #[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
        pub unsafe extern "C" fn $set(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *const $cty,
            _n_values: usize,
        ) -> fmi3Status {
            // SAFETY: importer array of nvr elements.
            call(c, stringify!($set), mask3::SET, |_| {
                no_variables($name, unsafe { slice(vr, nvr, "valueReferences") }?)
            })
        }
        pin!($set_ty, $set);
    };
}

no_type!(fmi3GetFloat32, fmi3GetFloat32TYPE, fmi3SetFloat32, fmi3SetFloat32TYPE, fmi3Float32, "Float32");
no_type!(fmi3GetInt8, fmi3GetInt8TYPE, fmi3SetInt8, fmi3SetInt8TYPE, fmi3Int8, "Int8");
no_type!(fmi3GetUInt8, fmi3GetUInt8TYPE, fmi3SetUInt8, fmi3SetUInt8TYPE, fmi3UInt8, "UInt8");
no_type!(fmi3GetInt16, fmi3GetInt16TYPE, fmi3SetInt16, fmi3SetInt16TYPE, fmi3Int16, "Int16");
no_type!(fmi3GetUInt16, fmi3GetUInt16TYPE, fmi3SetUInt16, fmi3SetUInt16TYPE, fmi3UInt16, "UInt16");
no_type!(fmi3GetUInt32, fmi3GetUInt32TYPE, fmi3SetUInt32, fmi3SetUInt32TYPE, fmi3UInt32, "UInt32");
no_type!(fmi3GetUInt64, fmi3GetUInt64TYPE, fmi3SetUInt64, fmi3SetUInt64TYPE, fmi3UInt64, "UInt64");
no_type!(fmi3GetString, fmi3GetStringTYPE, fmi3SetString, fmi3SetStringTYPE, fmi3String, "String");

/// # Safety
/// FMI 3.0 `fmi3GetBinary`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut fmi3Binary,
    _n_values: usize,
) -> fmi3Status {
    // SAFETY: importer array of nvr elements.
    call(c, "fmi3GetBinary", mask3::GET, |_| no_variables("Binary", unsafe { slice(vr, nvr, "valueReferences") }?))
}
pin!(fmi3GetBinaryTYPE, fmi3GetBinary);

/// # Safety
/// FMI 3.0 `fmi3SetBinary`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *const usize,
    _values: *const fmi3Binary,
    _n_values: usize,
) -> fmi3Status {
    // SAFETY: importer array of nvr elements.
    call(c, "fmi3SetBinary", mask3::SET, |_| no_variables("Binary", unsafe { slice(vr, nvr, "valueReferences") }?))
}
pin!(fmi3SetBinaryTYPE, fmi3SetBinary);

/// # Safety
/// FMI 3.0 `fmi3GetClock`: no clocks.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    call(c, "fmi3GetClock", mask3::UNSUPPORTED, unsupported("fmi3GetClock (clocks)"))
}
pin!(fmi3GetClockTYPE, fmi3GetClock);

/// # Safety
/// FMI 3.0 `fmi3SetClock`: no clocks.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3SetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    call(c, "fmi3SetClock", mask3::UNSUPPORTED, unsupported("fmi3SetClock (clocks)"))
}
pin!(fmi3SetClockTYPE, fmi3SetClock);

// --- Variable dependencies (declared in the model descriptions only) -----------------------

/// # Safety
/// FMI 3.0 `fmi3GetNumberOfVariableDependencies`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: fmi3Instance,
    _vr: fmi3ValueReference,
    _n: *mut usize,
) -> fmi3Status {
    call(
        c,
        "fmi3GetNumberOfVariableDependencies",
        mask3::UNSUPPORTED,
        unsupported("fmi3GetNumberOfVariableDependencies (the ModelStructure declares them)"),
    )
}
pin!(fmi3GetNumberOfVariableDependenciesTYPE, fmi3GetNumberOfVariableDependencies);

/// # Safety
/// FMI 3.0 `fmi3GetVariableDependencies`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: fmi3Instance,
    _dependent: fmi3ValueReference,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _element_indices_of_independents: *mut usize,
    _kinds: *mut fmi3DependencyKind,
    _n: usize,
) -> fmi3Status {
    call(
        c,
        "fmi3GetVariableDependencies",
        mask3::UNSUPPORTED,
        unsupported("fmi3GetVariableDependencies (the ModelStructure declares them)"),
    )
}
pin!(fmi3GetVariableDependenciesTYPE, fmi3GetVariableDependencies);

// --- Configuration Mode, clocks, scheduled execution: not supported -------------------------

/// # Safety
/// FMI 3.0 `fmi3EnterConfigurationMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
    call(
        c,
        "fmi3EnterConfigurationMode",
        mask3::CONFIGURATION_MODE,
        unsupported("fmi3EnterConfigurationMode (no structural parameters)"),
    )
}
pin!(fmi3EnterConfigurationModeTYPE, fmi3EnterConfigurationMode);

/// # Safety
/// FMI 3.0 `fmi3ExitConfigurationMode`.
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3ExitConfigurationMode", mask3::EXIT_CONFIGURATION_MODE, unsupported("fmi3ExitConfigurationMode"))
}
pin!(fmi3ExitConfigurationModeTYPE, fmi3ExitConfigurationMode);

macro_rules! clock_fn {
    ($name:ident, $ty:ident, ($($arg:ident : $aty:ty),*)) => {
        /// # Safety
        /// FMI 3.0 clock function: no clocks (logs, fmi3Error).
        #[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
        pub unsafe extern "C" fn $name(c: fmi3Instance, $($arg: $aty),*) -> fmi3Status {
            $(let _ = $arg;)*
            call(c, stringify!($name), mask3::UNSUPPORTED, unsupported(concat!(stringify!($name), " (clocks)")))
        }
        pin!($ty, $name);
    };
}

clock_fn!(fmi3GetIntervalDecimal, fmi3GetIntervalDecimalTYPE, (_vr: *const fmi3ValueReference, _n: usize, _intervals: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier));
clock_fn!(fmi3GetIntervalFraction, fmi3GetIntervalFractionTYPE, (_vr: *const fmi3ValueReference, _n: usize, _counters: *mut fmi3UInt64, _res: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier));
clock_fn!(fmi3GetShiftDecimal, fmi3GetShiftDecimalTYPE, (_vr: *const fmi3ValueReference, _n: usize, _shifts: *mut fmi3Float64));
clock_fn!(fmi3GetShiftFraction, fmi3GetShiftFractionTYPE, (_vr: *const fmi3ValueReference, _n: usize, _counters: *mut fmi3UInt64, _res: *mut fmi3UInt64));
clock_fn!(fmi3SetIntervalDecimal, fmi3SetIntervalDecimalTYPE, (_vr: *const fmi3ValueReference, _n: usize, _intervals: *const fmi3Float64));
clock_fn!(fmi3SetIntervalFraction, fmi3SetIntervalFractionTYPE, (_vr: *const fmi3ValueReference, _n: usize, _counters: *const fmi3UInt64, _res: *const fmi3UInt64));
clock_fn!(fmi3SetShiftDecimal, fmi3SetShiftDecimalTYPE, (_vr: *const fmi3ValueReference, _n: usize, _shifts: *const fmi3Float64));
clock_fn!(fmi3SetShiftFraction, fmi3SetShiftFractionTYPE, (_vr: *const fmi3ValueReference, _n: usize, _counters: *const fmi3UInt64, _res: *const fmi3UInt64));

/// # Safety
/// FMI 3.0 `fmi3EvaluateDiscreteStates`. These FMUs have no discrete states
/// (`providesEvaluateDiscreteStates` is not declared). FMI 3.0.2 §2.3.6, Event Mode: "If
/// providesEvaluateDiscreteStates is true, then execute state transition function of the model
/// partitions [...] else function is ignored": there it is fmi3OK without effect; anywhere else
/// it is not supported (one log line, fmi3Error).
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
    call(c, "fmi3EvaluateDiscreteStates", mask3::UNSUPPORTED, |inst| {
        if inst.state == st::EVENT_MODE {
            inst.log_debug(CAT_EVENTS, "fmi3EvaluateDiscreteStates: no discrete states, ignored");
            return Ok(Status::Ok);
        }
        unsupported("fmi3EvaluateDiscreteStates (no discrete states, no clocks)")(inst)
    })
}
pin!(fmi3EvaluateDiscreteStatesTYPE, fmi3EvaluateDiscreteStates);
clock_fn!(fmi3ActivateModelPartition, fmi3ActivateModelPartitionTYPE, (_clock: fmi3ValueReference, _time: fmi3Float64));

/// # Safety
/// FMI 3.0 `fmi3GetOutputDerivatives`: not provided (maxOutputDerivativeOrder = 0).
#[cfg_attr(feature = "fmi-exports", unsafe(no_mangle))]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _n_values: usize,
) -> fmi3Status {
    call(c, "fmi3GetOutputDerivatives", mask3::GET_OUTPUT_DERIVATIVES, unsupported("fmi3GetOutputDerivatives"))
}
pin!(fmi3GetOutputDerivativesTYPE, fmi3GetOutputDerivatives);
