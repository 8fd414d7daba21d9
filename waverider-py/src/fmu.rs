//! `waverider-py/src/fmu.rs`: the helpers of `waverider.fmu` (loops flown through the FMUs):
//! the verdict of a trajectory (`_judge`), the nominal scenario, the step count and last step,
//! the divergence threshold.

use crate::convert::{any_vector, json_to_py, matrix};
use crate::errors::scenario_err;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use waverider::model::{N_STATES, State};
use waverider::sim::Reference;
use waverider::sim::closed_loop::step_count;
use waverider::sim::scenario::{Trajectory, judgement_description, nominal_description};

/// The library's verdict of a trajectory flown elsewhere (``waverider verdict --json``, MODEL.md
/// (S-10.5)); the package's ``waverider.fmu.judge`` wraps it. ``t`` (N,), ``x`` (N, k),
/// ``x_trim`` (n = 5 or 11) of which the first k values are used (k = n, or fewer if those
/// first k are a valid trim too: a rigid trajectory against a flexible plant's trim),
/// ``reference`` "trim" or "settle", ``discard_at``/``discard_reason`` the plant's Discard.
/// Returns the CLI's JSON as a dict.
#[pyfunction]
#[pyo3(signature = (t, x, x_trim, duration, reference = "trim", discard_at = None, discard_reason = None))]
pub(crate) fn _judge<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    x_trim: Vec<f64>,
    duration: f64,
    reference: &str,
    discard_at: Option<f64>,
    discard_reason: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let reference = Reference::parse(reference)
        .ok_or_else(|| PyValueError::new_err(format!("reference: expected 'trim' or 'settle', got '{reference}'")))?;
    Trajectory::check_x_trim(&x_trim).map_err(scenario_err)?;
    // x's column counts: those whose leading part of x_trim the library accepts as a trim.
    let cols: Vec<usize> = (1..=x_trim.len()).filter(|&k| Trajectory::check_x_trim(&x_trim[..k]).is_ok()).collect();
    let ts = any_vector(py, "t", t)?;
    let (xa, rows, n) = matrix(py, "x", x, &cols)?;
    let x_trim = &x_trim[..n];
    if ts.len() != rows {
        return Err(PyValueError::new_err(format!("t: expected {rows} times (one per row of x), got {}", ts.len())));
    }
    let xs = xa.as_slice()?;
    let table: Vec<Vec<f64>> =
        (0..rows).map(|k| std::iter::once(ts[k]).chain(xs[k * n..(k + 1) * n].iter().copied()).collect()).collect();
    let refs: Vec<&[f64]> = table.iter().map(Vec::as_slice).collect();
    let traj = Trajectory::new(&refs, x_trim).map_err(scenario_err)?;
    let (rule, j) = traj.judge(duration, reference, discard_at.map(|t| (t, discard_reason))).map_err(scenario_err)?;
    json_to_py(py, &judgement_description(&traj, &rule, &j))
}

/// The nominal scenario and the verdict rule (``waverider scenario --json``) as a dict.
#[pyfunction]
pub(crate) fn _scenario(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    json_to_py(py, &nominal_description())
}

/// Communication steps of a horizon (as `waverider simulate`: ⌈T/h⌉ with a 1e-9 h tolerance).
#[pyfunction]
pub(crate) fn _step_count(duration: f64, step: f64) -> usize {
    step_count(duration, step)
}

/// The step from communication point `t` (``sim::closed_loop::last_step_length``): `step`, but
/// the `last` one ends exactly at `duration` (unless the horizon is a whole number of steps).
#[pyfunction]
pub(crate) fn _last_step_length(duration: f64, step: f64, t: f64, last: bool) -> f64 {
    waverider::sim::closed_loop::last_step_length(duration, step, t, last)
}

/// The verdict rule's divergence threshold crossed at the plant state `x` (11 values; α* =
/// ``x_trim[1]``), as the reason text, or None (``VerdictRule::threshold_crossed``: the same
/// thresholds for both references; a non-finite state has crossed it).
#[pyfunction]
pub(crate) fn _threshold_crossed(x: [f64; N_STATES], x_trim: [f64; N_STATES]) -> Option<String> {
    waverider::sim::VerdictRule::for_reference(Reference::Trim).threshold_crossed(
        &State::from_column_slice(&x),
        &State::from_column_slice(&x_trim),
        N_STATES,
    )
}
