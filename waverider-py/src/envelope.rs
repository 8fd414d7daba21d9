//! `waverider-py/src/envelope.rs`: the native envelope of `waverider envelope` (`_envelope`).

use crate::convert::model_params;
use crate::errors::scenario_err;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use waverider::analysis::envelope::{Options as EnvelopeOptions, envelope as rs_envelope};
use waverider::analysis::schedule::grid_range;
use waverider::analysis::{self, Weights};
use waverider::settings::{self};
use waverider::sim::tracking::OUTPUT_LIMITS;

/// A grid `A:B:STEP` as `waverider envelope --mach/--altitude` (both ends included when
/// (B − A)/STEP is an integer), with the CLI's message (without its `--`).
pub(crate) fn grid(name: &str, r: (f64, f64, f64)) -> PyResult<Vec<f64>> {
    grid_range(r.0, r.1, r.2).map_err(|e| PyValueError::new_err(format!("{name} {e}")))
}

/// The native envelope of ``waverider envelope`` (DESIGN.md "Envelope"); the package's
/// ``waverider.envelope`` makes the DataFrame. Returns the columns of the CLI's envelope.csv
/// (floats with NaN where the CSV is empty, strings or None) and the model name.
#[pyfunction]
#[pyo3(signature = (mach, altitude, model, params, lqr))]
pub(crate) fn _envelope<'py>(
    py: Python<'py>,
    mach: (f64, f64, f64),
    altitude: (f64, f64, f64),
    model: &str,
    params: Option<&Bound<'py, PyDict>>,
    lqr: bool,
) -> PyResult<(Bound<'py, PyDict>, &'static str)> {
    let machs = grid("mach", mach)?;
    let alts = grid("altitude", altitude)?;
    settings::check_grid(&machs, &alts).map_err(scenario_err)?;
    let p = model_params(model, params, "model")?;
    let opt = EnvelopeOptions { limits: OUTPUT_LIMITS, lqr, weights: Weights::default() };
    let env = py.detach(|| rs_envelope(&p, &machs, &alts, &opt)).map_err(PyValueError::new_err)?;
    let pts = &env.points;
    let nan = f64::NAN;
    let col = |f: &dyn Fn(&analysis::envelope::Point) -> Option<f64>| -> Vec<f64> {
        pts.iter().map(|p| f(p).unwrap_or(nan)).collect()
    };
    let xi = |i: usize| move |p: &analysis::envelope::Point| p.x.as_deref().and_then(|x| x.get(i).copied());
    let ae = |k: usize, freq: bool| {
        move |p: &analysis::envelope::Point| p.aeroelastic.get(k).map(|m| if freq { m.frequency } else { m.damping })
    };
    let d = PyDict::new(py);
    d.set_item("mach", PyArray1::from_vec(py, col(&|p| Some(p.mach))))?;
    d.set_item("altitude", PyArray1::from_vec(py, col(&|p| Some(p.altitude))))?;
    d.set_item("trim", pts.iter().map(|p| p.trim).collect::<Vec<_>>())?;
    d.set_item("cause", pts.iter().map(|p| p.cause.clone()).collect::<Vec<_>>())?;
    d.set_item("alpha", PyArray1::from_vec(py, col(&xi(1))))?;
    d.set_item("phi", PyArray1::from_vec(py, col(&|p| p.u.map(|u| u[0]))))?;
    d.set_item("delta_e", PyArray1::from_vec(py, col(&|p| p.u.map(|u| u[1]))))?;
    for (name, i) in [("eta1", 5), ("eta2", 7), ("eta3", 9)] {
        d.set_item(name, PyArray1::from_vec(py, col(&xi(i))))?;
    }
    d.set_item("short_period", PyArray1::from_vec(py, col(&|p| p.short_period)))?;
    for k in 0..3 {
        d.set_item(format!("ae{}_frequency", k + 1), PyArray1::from_vec(py, col(&ae(k, true))))?;
        d.set_item(format!("ae{}_damping", k + 1), PyArray1::from_vec(py, col(&ae(k, false))))?;
    }
    d.set_item("thrust_margin", PyArray1::from_vec(py, col(&|p| p.thrust_margin)))?;
    d.set_item("thrust_margin_status", pts.iter().map(|p| p.thrust_margin_status.clone()).collect::<Vec<_>>())?;
    d.set_item("lqr", pts.iter().map(|p| p.lqr).collect::<Vec<_>>())?;
    d.set_item("method", pts.iter().map(|p| p.method).collect::<Vec<_>>())?;
    d.set_item("note", pts.iter().map(|p| p.note.clone()).collect::<Vec<_>>())?;
    d.set_item("detail", pts.iter().map(|p| p.detail.clone()).collect::<Vec<_>>())?;
    Ok((d, env.model))
}
