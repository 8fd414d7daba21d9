//! `waverider-py/src/errors.rs`: the Python exception classes (`waverider.ModelError`,
//! `NoTrimError`, `LqrError`, all `ValueError`s) and the one mapping of each Rust error kind to
//! its class.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use waverider::analysis::{LqrError as RsLqrError, TrimError};
use waverider::model::ModelError as RsModelError;
use waverider::settings::{ScenarioError, Spelling};
use waverider::sim::start::StartError;

create_exception!(
    waverider,
    ModelError,
    PyValueError,
    "A model-domain error: outside the US76 atmosphere, a detached shock, an expansion to vacuum, a non-finite state... (the Rust ModelError)."
);
create_exception!(
    waverider,
    NoTrimError,
    PyValueError,
    "No trim at the flight condition; the message gives the cause (MODEL.md (S-10.1))."
);
create_exception!(waverider, LqrError, PyValueError, "The LQR design failed (CARE not solved, gain not stabilizing).");

/// The Python class of an error kind: `ValueError` for bad arguments, else the module's class.
pub(crate) type NewErr = fn(String) -> PyErr;

pub(crate) fn value_error(m: String) -> PyErr {
    PyValueError::new_err(m)
}

pub(crate) fn model_kind(e: &RsModelError) -> NewErr {
    match e {
        // Bad parameters and inputs are bad arguments: a plain ValueError with the CLI's message.
        RsModelError::InvalidParameter { .. }
        | RsModelError::UnknownParameter { .. }
        | RsModelError::InvalidInput { .. } => value_error,
        _ => ModelError::new_err,
    }
}

pub(crate) fn trim_kind(e: &TrimError) -> NewErr {
    match e {
        TrimError::Model(m) => model_kind(m),
        TrimError::NoTrim { .. } => NoTrimError::new_err,
    }
}

pub(crate) fn lqr_kind(e: &RsLqrError) -> NewErr {
    match e {
        RsLqrError::Trim(t) => trim_kind(t),
        RsLqrError::BadWeight { .. } => value_error,
        RsLqrError::Care(_) => LqrError::new_err,
    }
}

pub(crate) fn model_err(e: RsModelError) -> PyErr {
    model_kind(&e)(e.to_string())
}

pub(crate) fn trim_err(e: TrimError) -> PyErr {
    trim_kind(&e)(e.to_string())
}

pub(crate) fn lqr_err(e: RsLqrError) -> PyErr {
    lqr_kind(&e)(e.to_string())
}

/// A scenario's error by its kind (no text matching), with the Python spelling of the message
/// (the CLI's without its `--`) and the kind as the exception's `kind` attribute.
pub(crate) fn scenario_err(e: ScenarioError) -> PyErr {
    let class = match &e {
        ScenarioError::Plant(m) | ScenarioError::Controller(m) => model_kind(m),
        ScenarioError::Start(StartError::Trim(t)) => trim_kind(t),
        ScenarioError::Start(StartError::Model(m)) => model_kind(m),
        ScenarioError::Design(l) => lqr_kind(l),
        ScenarioError::Invalid { .. }
        | ScenarioError::NotApplicable { .. }
        | ScenarioError::Ambiguous { .. }
        | ScenarioError::Text { .. }
        | ScenarioError::XTrim(_)
        | ScenarioError::EmptyTrajectory
        | ScenarioError::FirstInputTrimNeedsJacobi
        | ScenarioError::FirstInputZeroNeedsJacobi
        | ScenarioError::InputsNeedNoController
        | ScenarioError::InputRow { .. }
        | ScenarioError::Tracking { .. }
        | ScenarioError::TrajectoryTime { .. } => value_error,
    };
    let err = class(e.message(Spelling::Python));
    // The library's kind as the attribute `kind` (programs branch on it, not on the message).
    Python::attach(|py| match err.value(py).setattr("kind", e.kind()) {
        Ok(()) => err,
        Err(set) => set,
    })
}
