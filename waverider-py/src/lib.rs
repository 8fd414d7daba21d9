//! `waverider._native`: the PyO3 face of the waverider library (STYLE.md §7).
//!
//! Thin by design: each function converts its arguments (numpy float64 arrays, checked shapes),
//! calls the Rust library and converts the answer back. No physics, no rule of its own: trim,
//! linearization, modes, LQR, the closed loop and its verdict are the library's
//! (`waverider::analysis`, `waverider::sim`). Anything longer than a microsecond runs with the GIL
//! released (`Python::detach`); the batch forms also run in parallel on scoped threads
//! (`waverider::parallel`: none outlives the call, so a `fork()` of the process is safe).
//!
//! Errors map one Rust type to one Python class: the model's `ModelError` (a model-domain error: outside the
//! atmosphere, a detached shock, ...) to `waverider.ModelError`, the no-trim case of
//! [`TrimError`] to `waverider.NoTrimError`, a failed CARE to `waverider.LqrError`; all three
//! subclass `ValueError`. Bad arguments (a parameter out of range, a wrong shape) raise
//! `ValueError` with the CLI's message. The pure-Python package (`python/waverider`) adds the
//! pandas and python-control conversions.
//!
//! The modules, by what they expose: [`vehicle`] (`Vehicle` with its batch forms, `Trim`,
//! `Lqr`), [`simulate`] (`_simulate`, `validate_run`, `DEFAULTS`), [`envelope`], [`fmu`] (the
//! helpers of `waverider.fmu`), [`campaign`] (the campaign's native engine and run reducer), [`errors`] (the exception classes) and [`convert`] (arrays,
//! JSON, keyword arguments). The registration below is the one place that names what the
//! module `waverider._native` holds.

#![allow(clippy::too_many_arguments, clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

mod campaign;
mod convert;
mod envelope;
mod errors;
mod fmu;
mod margins;
mod simulate;
mod vehicle;

use pyo3::prelude::*;

/// `gil_used = false` (PyO3 0.30's default, stated here): the module holds no global state,
/// reads numpy arrays only through numpy's borrow checker (no `unsafe` access) and only while
/// attached, copying what it computes on without the GIL (`rhs_batch`), and its lazy state (the
/// LQI `Lqr.S`) is behind pyo3's `get_or_init_py_attached`. The borrow checker does not stop
/// Python code in another thread from writing an array while it is read (under the GIL or, in a
/// free-threaded CPython, at any time): as for any numpy consumer, an argument written
/// concurrently gives unspecified values, which the caller must avoid.
#[pymodule(gil_used = false)]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<vehicle::Vehicle>()?;
    m.add_class::<vehicle::Trim>()?;
    m.add_class::<vehicle::Lqr>()?;
    m.add_class::<campaign::PyRunReducer>()?;
    m.add_class::<campaign::NativeCampaign>()?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("NoTrimError", py.get_type::<errors::NoTrimError>())?;
    m.add("LqrError", py.get_type::<errors::LqrError>())?;
    m.add_function(wrap_pyfunction!(simulate::_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::validate_run, m)?)?;
    m.add_function(wrap_pyfunction!(fmu::_step_count, m)?)?;
    m.add_function(wrap_pyfunction!(fmu::_last_step_length, m)?)?;
    m.add_function(wrap_pyfunction!(fmu::_threshold_crossed, m)?)?;
    m.add_function(wrap_pyfunction!(envelope::_envelope, m)?)?;
    m.add_function(wrap_pyfunction!(fmu::_judge, m)?)?;
    m.add_function(wrap_pyfunction!(fmu::_scenario, m)?)?;
    margins::register(m)?;
    m.add("DEFAULTS", simulate::defaults(py)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
