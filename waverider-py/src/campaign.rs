//! `waverider-py/src/campaign.rs`: the campaign's native engine and its run reducer (issue 27),
//! `waverider.campaign`'s two engines' one judgement.
//!
//! * `_NativeCampaign`: flies campaign runs with the library's loop ([`waverider::sim::campaign::fly`]),
//!   the GIL released, each controller designed once per object by its FMU's defaults (the
//!   controller slaves' settings: the nominal rigid or flexible model at Ma 8 / 26 km, default
//!   weights; LqiScheduled's default grid, limits and start references), and returns the
//!   verdict columns only, never a trajectory.
//! * `_RunReducer`: the same reduction fed row by row by the FMU engine's fmpy loop.

use crate::errors::model_err;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use waverider::analysis::schedule::{Schedule, default_grid};
use waverider::analysis::{IntegralWeights, Weights, design, trim};
use waverider::fmi::slaves::lqi::INPUT_START;
use waverider::model::{ElasticCoupling, N_STATES, Params, State, Vehicle};
use waverider::settings::ranges::PERTURBATION_NAMES;
use waverider::sim::campaign::{CampaignController, Flight, FlightError, Outcome, RunReducer, TrackCommand, fly};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};
use waverider::sim::tracking::{Law, LqiController, OUTPUT_LIMITS, StepKind, TrackingScenario};

/// The campaign's controllers by their FMU names.
pub(crate) const CONTROLLERS: [&str; 3] = ["LqrRigid", "LqrFlexible", "LqiScheduled"];

/// The plant's parameters of a sample: real ones by name, `modes` and `elastic_coupling` (the
/// plant FMU's integer, 1 or 2, or its name) as the plant FMU takes them.
fn plant_params(d: &Bound<'_, PyDict>) -> PyResult<Params> {
    let mut p = Params::default();
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        match name.as_str() {
            "modes" => p.set_modes(v.extract::<i64>()?).map_err(model_err)?,
            "elastic_coupling" => {
                p.elastic_coupling = match v.extract::<i64>() {
                    Ok(i) => ElasticCoupling::from_int(i),
                    Err(_) => ElasticCoupling::parse(&v.extract::<String>()?),
                }
                .ok_or_else(|| PyValueError::new_err(format!("elastic_coupling = {v}: expected 1, 2 or its name")))?
            }
            _ => {
                let value: f64 = v.extract().map_err(|_| PyValueError::new_err(format!("{name} = {v}: a number")))?;
                p.set_real(&name, value).map_err(model_err)?
            }
        }
    }
    p.validate().map_err(model_err)?;
    Ok(p)
}

fn outcome_dict<'py>(py: Python<'py>, o: &Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let j = &o.judgement;
    d.set_item("status", "ok")?;
    d.set_item("verdict", j.verdict.as_str())?;
    d.set_item("diverged_at", j.diverged_at)?;
    d.set_item("reason", j.reason.clone())?;
    d.set_item("e_final", j.e_final)?;
    d.set_item("peak_alpha_error", j.peak_alpha_error)?;
    d.set_item("path_error", o.path_error.clone())?;
    d.set_item("v_error", o.errors.map(|e| e.0))?;
    d.set_item("h_error", o.errors.map(|e| e.1))?;
    d.set_item("kept_rows", o.kept_rows)?;
    Ok(d)
}

/// A campaign run's rows reduced to its verdicts as they come (the FMU engine's):
/// ``_RunReducer(x_trim, duration, params=None, mach0=None, h0=None)``; with ``params`` (the
/// plant's) a ``track`` run, whose reference path starts at the plant's trim at (mach0, h0).
/// ``push(t, x, v_ref, h_ref)`` per row (x: the 11 states), then ``finish(discard_at,
/// discard_reason)`` returns the verdict columns as a dict (``status`` "ok").
#[pyclass(name = "_RunReducer", module = "waverider._native")]
pub(crate) struct PyRunReducer {
    inner: Option<RunReducer>,
    start_error: Option<String>,
}

#[pymethods]
impl PyRunReducer {
    #[new]
    #[pyo3(signature = (x_trim, duration, params = None, mach0 = None, h0 = None))]
    fn new(
        x_trim: [f64; N_STATES],
        duration: f64,
        params: Option<&Bound<'_, PyDict>>,
        mach0: Option<f64>,
        h0: Option<f64>,
    ) -> PyResult<Self> {
        let x_trim = State::from_column_slice(&x_trim);
        let Some(params) = params else {
            return Ok(PyRunReducer { inner: Some(RunReducer::new(x_trim, duration, None)), start_error: None });
        };
        let (Some(mach0), Some(h0)) = (mach0, h0) else {
            return Err(PyValueError::new_err("a track reducer (params given) needs mach0 and h0"));
        };
        let plant = Vehicle::new(plant_params(params)?).map_err(model_err)?;
        Ok(match trim(&plant, mach0, h0) {
            Ok(start) => PyRunReducer {
                inner: Some(RunReducer::new(x_trim, duration, Some((plant, &start)))),
                start_error: None,
            },
            // No trim to start the path from: the settle verdict, with the reason.
            Err(e) => {
                PyRunReducer { inner: Some(RunReducer::new(x_trim, duration, None)), start_error: Some(e.to_string()) }
            }
        })
    }

    fn push(&mut self, t: f64, x: [f64; N_STATES], v_ref: f64, h_ref: f64) -> PyResult<()> {
        let r = self.inner.as_mut().ok_or_else(|| PyValueError::new_err("push after finish"))?;
        r.push(t, &State::from_column_slice(&x), v_ref, h_ref);
        Ok(())
    }

    #[pyo3(signature = (discard_at = None, discard_reason = None))]
    fn finish<'py>(
        &mut self,
        py: Python<'py>,
        discard_at: Option<f64>,
        discard_reason: Option<String>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let r = self.inner.take().ok_or_else(|| PyValueError::new_err("finish called twice"))?;
        let discard = discard_at.map(|t| (t, discard_reason.unwrap_or_else(|| "fmi2Discard".into())));
        let mut o = r.finish(discard);
        if o.path_error.is_none() {
            o.path_error.clone_from(&self.start_error);
        }
        outcome_dict(py, &o)
    }
}

/// The native engine: ``_NativeCampaign().fly(controller, params, start, scenario, duration,
/// step)`` flies one run (``params``: the plant's parameters of the sample; ``start``: mach0, h0,
/// dv0 .. dtheta0) and returns the verdict columns as a dict: ``status`` "ok", "no trim" or
/// "error" (with ``message``). The controllers are designed on first use and kept.
#[pyclass(name = "_NativeCampaign", module = "waverider._native")]
pub(crate) struct NativeCampaign {
    designs: HashMap<String, CampaignController>,
    command: TrackCommand,
}

fn designed(name: &str) -> Result<CampaignController, String> {
    let nominal = |flexible: bool| Vehicle::new(if flexible { Params::default() } else { Params::rigid() });
    match name {
        "LqrRigid" | "LqrFlexible" => {
            let v = nominal(name == "LqrFlexible").map_err(|e| e.to_string())?;
            let lqr = design(&v, DESIGN_MACH, DESIGN_ALTITUDE, &Weights::default())
                .map_err(|e| format!("LQR design failed: {e}"))?;
            Ok(CampaignController::Lqr(Box::new(lqr)))
        }
        "LqiScheduled" => {
            let v = nominal(true).map_err(|e| e.to_string())?;
            let (machs, alts) = default_grid();
            let s =
                Schedule::design(&v, &machs, &alts, &Weights::default(), &IntegralWeights::default(), &OUTPUT_LIMITS)
                    .map_err(|e| format!("gain schedule design failed: {e}"))?;
            let mut law = LqiController::new(Law::Scheduled(Box::new(s)), OUTPUT_LIMITS)
                .map_err(|e| format!("gain schedule: {e}"))?;
            law.set_integrators([0.0; 2])?;
            Ok(CampaignController::Lqi { law: Box::new(law), hold: (INPUT_START[11], INPUT_START[12]) })
        }
        _ => Err(format!("unknown controller '{name}'; allowed: {}", CONTROLLERS.join(", "))),
    }
}

#[pymethods]
impl NativeCampaign {
    #[new]
    fn new() -> PyResult<Self> {
        let a = TrackingScenario::step_a(StepKind::Both).map_err(PyValueError::new_err)?;
        Ok(NativeCampaign { designs: HashMap::new(), command: TrackCommand { profile: a.profile, shaping: a.shaping } })
    }

    /// Design `controller` (one of LqrRigid, LqrFlexible, LqiScheduled) now, if not yet: a
    /// worker's run process does it at its start, before its first run's timeout starts.
    fn design(&mut self, py: Python<'_>, controller: &str) -> PyResult<()> {
        if !self.designs.contains_key(controller) {
            let c = py.detach(|| designed(controller)).map_err(PyValueError::new_err)?;
            self.designs.insert(controller.to_string(), c);
        }
        Ok(())
    }

    fn fly<'py>(
        &mut self,
        py: Python<'py>,
        controller: &str,
        params: &Bound<'py, PyDict>,
        start: &Bound<'py, PyDict>,
        scenario: &str,
        duration: f64,
        step: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let track = match scenario {
            "regulate" => false,
            "track" => true,
            s => return Err(PyValueError::new_err(format!("scenario '{s}': expected 'regulate' or 'track'"))),
        };
        self.design(py, controller)?;
        let get = |k: &str| -> PyResult<f64> {
            start.get_item(k)?.ok_or_else(|| PyValueError::new_err(format!("start: {k} is missing")))?.extract()
        };
        let mut perturbation = [0.0; 5];
        for (i, k) in PERTURBATION_NAMES.iter().enumerate() {
            perturbation[i] = get(k)?;
        }
        let flight = Flight {
            params: plant_params(params)?,
            mach0: get("mach0")?,
            h0: get("h0")?,
            perturbation,
            duration,
            step,
        };
        let ctrl = &self.designs[controller];
        let command = track.then_some(&self.command);
        let r = py.detach(|| fly(&flight, ctrl, command));
        match r {
            Ok(o) => outcome_dict(py, &o),
            Err(e) => {
                let d = PyDict::new(py);
                let (status, message) = match e {
                    FlightError::NoTrim(m) => ("no trim", m),
                    FlightError::Error(m) => ("error", m),
                };
                d.set_item("status", status)?;
                d.set_item("message", message)?;
                Ok(d)
            }
        }
    }
}
