//! The robustness analysis of issue 26 for Python: ``_margins`` (the JSON of ``waverider
//! margins --json`` as text, which ``waverider.robustness.margins`` parses into the same dict)
//! and ``_lpv`` (the arrays of ``waverider lpv``'s lpv.npz, which ``waverider.robustness.lpv``
//! makes an xarray Dataset). Registered by one line of the module init ([`register`]).

use numpy::ndarray::ArrayD;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use waverider::analysis::actuated::analyse_actuated;
use waverider::analysis::margins::{Law, MarginsError};
use waverider::analysis::{IntegralWeights, Weights};
use waverider::model::Vehicle;
use waverider::sim::tracking::OUTPUT_LIMITS;

/// The margins of ``waverider margins``: ``design``/``plant`` "rigid" or "flexible",
/// ``controller`` "lqr", "lqi" or "lqi-scheduled". Returns the CLI's JSON text.
#[pyfunction]
#[pyo3(signature = (mach, altitude, design, plant, controller, step, params, actuators = None))]
#[allow(clippy::too_many_arguments)]
fn _margins(
    py: Python<'_>,
    mach: f64,
    altitude: f64,
    design: &str,
    plant: &str,
    controller: &str,
    step: f64,
    params: Option<&Bound<'_, PyDict>>,
    actuators: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let actuators = crate::simulate::actuators_of(actuators, None)?;
    waverider::settings::check_condition(mach, altitude).map_err(crate::errors::scenario_err)?;
    let law = match controller {
        "lqr" => Law::Lqr,
        "lqi" => Law::Lqi,
        "lqi-scheduled" => Law::LqiScheduled,
        _ => {
            return Err(PyValueError::new_err(format!(
                "controller: expected 'lqr', 'lqi' or 'lqi-scheduled', got '{controller}'"
            )));
        }
    };
    let veh = |m: &str, what: &str| -> PyResult<Vehicle> {
        Vehicle::new(crate::convert::model_params(m, params, what)?).map_err(|e| PyValueError::new_err(e.to_string()))
    };
    let (d, p) = (veh(design, "design")?, veh(plant, "plant")?);
    let r = py
        .detach(|| {
            analyse_actuated(
                &d,
                &p,
                law,
                mach,
                altitude,
                step,
                &Weights::default(),
                &IntegralWeights::default(),
                &OUTPUT_LIMITS,
                actuators.as_ref(),
            )
        })
        .map_err(|e| match e {
            // The step, the delay, the trim in the servo's limits (checked once, by analyse_actuated).
            MarginsError::Settings(e) => crate::errors::scenario_err(e),
            MarginsError::Failed(m) => PyValueError::new_err(m),
        })?;
    serde_json::to_string(&r).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The LPV model of ``waverider lpv`` over ``mach`` × ``altitude`` (``(start, stop, step)``
/// each): a dict of the NPZ's arrays (``A`` (Nm, Nh, n, n), ``B``, ``x_trim``, ``u_trim``,
/// ``trimmed``, ``flyable``; ``mach``, ``altitude``, ``states``, ``inputs``, ``cause``, ``model``,
/// ``method``).
#[pyfunction]
#[pyo3(signature = (mach, altitude, model, exact, params))]
fn _lpv<'py>(
    py: Python<'py>,
    mach: (f64, f64, f64),
    altitude: (f64, f64, f64),
    model: &str,
    exact: bool,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let machs = crate::envelope::grid("mach", mach)?;
    let alts = crate::envelope::grid("altitude", altitude)?;
    waverider::settings::check_grid(&machs, &alts).map_err(crate::errors::scenario_err)?;
    let p = crate::convert::model_params(model, params, "model")?;
    let l = py
        .detach(|| waverider::analysis::lpv::lpv(&p, &machs, &alts, exact, &OUTPUT_LIMITS))
        .map_err(PyValueError::new_err)?;
    let (nm, nh, n) = (machs.len(), alts.len(), l.n);
    let arr = |shape: Vec<usize>, v: Vec<f64>| ArrayD::from_shape_vec(shape, v).expect("shape").into_pyarray(py);
    let (c_matrix, d_matrix) = (l.c(), l.d());
    let d = PyDict::new(py);
    d.set_item("mach", PyArray1::from_vec(py, l.mach.clone()))?;
    d.set_item("altitude", PyArray1::from_vec(py, l.altitude.clone()))?;
    d.set_item("A", arr(vec![nm, nh, n, n], l.a))?;
    d.set_item("B", arr(vec![nm, nh, n, 2], l.b))?;
    d.set_item("C", arr(vec![n, n], c_matrix))?;
    d.set_item("D", arr(vec![n, 2], d_matrix))?;
    d.set_item("x_trim", arr(vec![nm, nh, n], l.x_trim))?;
    d.set_item("u_trim", arr(vec![nm, nh, 2], l.u_trim))?;
    let bools = |v: Vec<bool>| ArrayD::from_shape_vec(vec![nm, nh], v).expect("shape").into_pyarray(py);
    d.set_item("trimmed", bools(l.trimmed))?;
    d.set_item("flyable", bools(l.flyable))?;
    d.set_item("cause", l.cause)?;
    d.set_item("states", waverider::model::STATE_NAMES[..n].to_vec())?;
    d.set_item("inputs", waverider::model::INPUT_NAMES.to_vec())?;
    d.set_item("model", l.model)?;
    d.set_item("method", l.method)?;
    Ok(d)
}

/// Add this module's functions to the native module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_margins, m)?)?;
    m.add_function(wrap_pyfunction!(_lpv, m)?)
}
