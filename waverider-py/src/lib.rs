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
#![allow(clippy::too_many_arguments, clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

mod margins;

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use waverider::analysis::envelope::{Options as EnvelopeOptions, envelope as rs_envelope};
use waverider::analysis::lqi::INTEGRATOR_NAMES;
use waverider::analysis::schedule::grid_range;
use waverider::analysis::{self, IntegralWeights, LqrError as RsLqrError, TrimError, Weights};
use waverider::model::{
    INPUT_NAMES, Input, ModelError as RsModelError, N_INPUTS, N_STATES, Params, STATE_NAMES, State,
};
use waverider::settings::{self, ControllerKind, FirstInput, Purpose, RunSettings, Validated};
use waverider::sim::closed_loop::step_count;
use waverider::sim::scenario::{
    DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION, ScenarioError, Spelling, StartError, Trajectory,
    judgement_description, nominal_description,
};
use waverider::sim::tracking::OUTPUT_LIMITS;
use waverider::sim::{IntegratorSettings, Ordering, Reference, SimConfig, summary_json};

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
type NewErr = fn(String) -> PyErr;

fn value_error(m: String) -> PyErr {
    PyValueError::new_err(m)
}

fn model_kind(e: &RsModelError) -> NewErr {
    match e {
        // Bad parameters and inputs are bad arguments: a plain ValueError with the CLI's message.
        RsModelError::InvalidParameter { .. }
        | RsModelError::UnknownParameter { .. }
        | RsModelError::InvalidInput { .. } => value_error,
        _ => ModelError::new_err,
    }
}

fn trim_kind(e: &TrimError) -> NewErr {
    match e {
        TrimError::Model(m) => model_kind(m),
        TrimError::NoTrim { .. } => NoTrimError::new_err,
    }
}

fn lqr_kind(e: &RsLqrError) -> NewErr {
    match e {
        RsLqrError::Trim(t) => trim_kind(t),
        RsLqrError::BadWeight { .. } => value_error,
        RsLqrError::Care(_) => LqrError::new_err,
    }
}

fn model_err(e: RsModelError) -> PyErr {
    model_kind(&e)(e.to_string())
}

fn trim_err(e: TrimError) -> PyErr {
    trim_kind(&e)(e.to_string())
}

fn lqr_err(e: RsLqrError) -> PyErr {
    lqr_kind(&e)(e.to_string())
}

/// A scenario's error by its kind (no text matching), with the Python spelling of the message
/// (the CLI's without its `--`) and the kind as the exception's `kind` attribute.
fn scenario_err(e: ScenarioError) -> PyErr {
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
        | ScenarioError::TrajectoryTime { .. } => value_error,
    };
    let err = class(e.message(Spelling::Python));
    // The library's kind as the attribute `kind` (programs branch on it, not on the message).
    Python::attach(|py| match err.value(py).setattr("kind", e.kind()) {
        Ok(()) => err,
        Err(set) => set,
    })
}

/// A float64 vector from any array-like: a contiguous float64 array is read in place, anything
/// else goes through `numpy.asarray(obj, dtype=float)`.
fn vector(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>, out: &mut [f64], allowed: &[usize]) -> PyResult<usize> {
    let shape_err = |got: String| {
        let want = allowed.iter().map(|n| format!("({n},)")).collect::<Vec<_>>().join(" or ");
        PyValueError::new_err(format!("{name}: expected an array of shape {want}, got shape {got}"))
    };
    let mut read = |a: &PyReadonlyArray1<'_, f64>| -> PyResult<usize> {
        let n = a.len();
        if !allowed.contains(&n) {
            return Err(shape_err(format!("({n},)")));
        }
        match a.as_slice() {
            Ok(s) => out[..n].copy_from_slice(s),
            Err(_) => {
                for (i, v) in a.as_array().iter().enumerate() {
                    out[i] = *v;
                }
            }
        }
        Ok(n)
    };
    // A float64 array is read through numpy's borrow checker (PyReadonlyArray1, safe in the
    // free-threaded build too: the module declares gil_used = false); anything else goes through
    // numpy.asarray first.
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        return read(&a);
    }
    let arr = py.import("numpy")?.getattr("asarray")?.call1((obj, py.import("numpy")?.getattr("float64")?))?;
    if let Ok(a) = arr.extract::<PyReadonlyArray1<'_, f64>>() {
        return read(&a);
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    Err(shape_err(format!("{shape:?}").replace('[', "(").replace(']', ")")))
}

/// A float64 vector of any length from any array-like (numpy.asarray).
fn any_vector(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let arr = np.getattr("asarray")?.call1((obj, np.getattr("float64")?))?;
    match arr.extract::<PyReadonlyArray1<'_, f64>>() {
        Ok(a) => Ok(a.as_array().to_vec()),
        Err(_) => {
            let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
            let got = format!("{shape:?}").replace('[', "(").replace(']', ")");
            Err(PyValueError::new_err(format!("{name}: expected an array of shape (N,), got shape {got}")))
        }
    }
}

/// A float64 (N, k) matrix from any array-like, C order, k in `cols`.
fn matrix<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
    cols: &[usize],
) -> PyResult<(PyReadonlyArray2<'py, f64>, usize, usize)> {
    let np = py.import("numpy")?;
    let arr = np.getattr("ascontiguousarray")?.call1((obj, np.getattr("float64")?))?;
    let want = cols.iter().map(|k| format!("(N, {k})")).collect::<Vec<_>>().join(" or ");
    let a: PyReadonlyArray2<'_, f64> = arr.extract().map_err(|_| {
        let shape: Vec<usize> = arr.getattr("shape").and_then(|s| s.extract()).unwrap_or_default();
        PyValueError::new_err(format!("{name}: expected an array of shape {want}, got shape {shape:?}"))
    })?;
    let (n, k) = (a.shape()[0], a.shape()[1]);
    if !cols.contains(&k) {
        return Err(PyValueError::new_err(format!("{name}: expected an array of shape {want}, got shape ({n}, {k})")));
    }
    Ok((a, n, k))
}

/// (A, B) of a linearization.
type Pair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

fn dmatrix_to_py<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let a = Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]);
    a.into_pyarray(py)
}

/// A serde_json value as the Python object `json.loads` would give.
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match n.as_i64() {
            Some(i) if n.is_i64() => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Parameters from keyword arguments (the names of MODEL.md §11, as `--set`).
fn params_from(modes: i64, elastic_coupling: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Params> {
    let mut p = Params::default();
    p.set_modes(modes).map_err(model_err)?;
    p.set("elastic_coupling", elastic_coupling).map_err(model_err)?;
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            if name == "modes" || name == "elastic_coupling" {
                continue;
            }
            if p.get_real(&name).is_none() {
                return Err(model_err(p.set(&name, "").unwrap_err()));
            }
            let value: f64 = v
                .extract()
                .map_err(|_| PyValueError::new_err(format!("parameter {name} = {v} is not allowed: a number")))?;
            p.set_real(&name, value).map_err(model_err)?;
        }
    }
    p.validate().map_err(model_err)?;
    Ok(p)
}

/// The LQR weights of a `weights` dict, and with `integral` also the LQI integrator weights
/// (`q_int_v`, `q_int_h`, as `waverider lqr --integral --q-int-v ... --q-int-h ...`).
fn weights_and_integral(w: Option<&Bound<'_, PyDict>>, integral: bool) -> PyResult<(Weights, IntegralWeights)> {
    let mut out = Weights::default();
    let mut iw = IntegralWeights::default();
    if let Some(w) = w {
        for (k, v) in w.iter() {
            let name: String = k.extract()?;
            let value: f64 = v.extract()?;
            let slot = match name.as_str() {
                "q_v" => &mut out.q_v,
                "q_alpha" => &mut out.q_alpha,
                "q_q" => &mut out.q_q,
                "q_h" => &mut out.q_h,
                "q_theta" => &mut out.q_theta,
                "q_eta" => &mut out.q_eta,
                "r_phi" => &mut out.r_phi,
                "r_delta_e" => &mut out.r_delta_e,
                "q_int_v" | "q_int_h" if !integral => {
                    return Err(PyValueError::new_err(format!(
                        "LQR weight '{name}' weights an integrator state: it needs integral=True"
                    )));
                }
                "q_int_v" => &mut iw.q_int_v,
                "q_int_h" => &mut iw.q_int_h,
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "unknown LQR weight '{name}'; known weights: q_v, q_alpha, q_q, q_h, q_theta, q_eta, r_phi, r_delta_e{}",
                        if integral { ", q_int_v, q_int_h" } else { "" }
                    )));
                }
            };
            *slot = value;
        }
    }
    // The ranges are the run settings' (the CLI's `lqr` messages without the `--`).
    let w = [out.q_v, out.q_alpha, out.q_q, out.q_h, out.q_theta, out.q_eta, out.r_phi, out.r_delta_e];
    let s = RunSettings {
        weights: w.map(Some),
        integral,
        q_int_v: integral.then_some(iw.q_int_v),
        q_int_h: integral.then_some(iw.q_int_h),
        ..Default::default()
    };
    s.validate(Purpose::Lqr).map_err(scenario_err)?;
    Ok((out, iw))
}

/// A copy of `src` made by one scoped thread per core, in blocks of 64 Ki values.
fn parallel_copy(src: &[f64]) -> Vec<f64> {
    const BLOCK: usize = 1 << 16;
    let mut dst = vec![0.0; src.len()];
    let copied: Result<(), std::convert::Infallible> = waverider::parallel::try_chunks_mut(&mut dst, BLOCK, |c, d| {
        d.copy_from_slice(&src[c * BLOCK..c * BLOCK + d.len()]);
        Ok(())
    });
    match copied {
        Ok(()) => dst,
    }
}

/// The rows of one block of `rhs_batch` (the unit handed to a thread): about 0.2 ms of work,
/// against microseconds of handing out.
const BATCH_BLOCK_ROWS: usize = 256;

/// The vehicle model: validated parameters plus what is precomputed from them.
///
/// Parameters
/// ----------
/// modes : int, default 3
///     Bending modes kept, 0 (the rigid 5-state model) to 3 (11 states).
/// elastic_coupling : {"kinematic", "seed_literal"}, default "kinematic"
///     MODEL.md (S-8.5) or (S-8.5a).
/// **params : float
///     Any model parameter of MODEL.md §11 by name (``m``, ``I_yy``, ``x_cg``, ``zeta``, ...).
///
/// Raises
/// ------
/// ValueError
///     An unknown parameter or a value out of its range, with the CLI's message.
#[pyclass(module = "waverider", subclass, frozen)]
pub struct Vehicle {
    inner: waverider::model::Vehicle,
}

impl Vehicle {
    fn n(&self) -> usize {
        self.inner.n_states()
    }

    /// x of shape (n,) or (11,), u of shape (2,); returns the full state and the given length.
    fn xu(&self, py: Python<'_>, x: &Bound<'_, PyAny>, u: &Bound<'_, PyAny>) -> PyResult<(State, Input, usize)> {
        let mut xs = [0.0; N_STATES];
        let mut us = [0.0; N_INPUTS];
        let n = self.n();
        let allowed: &[usize] = if n == N_STATES { &[N_STATES] } else { &[n, N_STATES] };
        let len = vector(py, "x", x, &mut xs, allowed)?;
        vector(py, "u", u, &mut us, &[N_INPUTS])?;
        Ok((State::from(xs), Input::from(us), len))
    }
}

#[pymethods]
impl Vehicle {
    #[new]
    #[pyo3(signature = (modes = 3, elastic_coupling = "kinematic", **params))]
    fn new(modes: i64, elastic_coupling: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p = params_from(modes, elastic_coupling, params)?;
        let inner = waverider::model::Vehicle::new(p).map_err(model_err)?;
        Ok(Vehicle { inner })
    }

    /// Number of states, 5 + 2·modes.
    #[getter]
    fn n_states(&self) -> usize {
        self.n()
    }

    /// State names in order (the first ``n_states`` of the 11).
    #[getter]
    fn state_names(&self) -> Vec<&'static str> {
        STATE_NAMES[..self.n()].to_vec()
    }

    /// Input names, ``["phi", "delta_e"]``.
    #[getter]
    fn input_names(&self) -> Vec<&'static str> {
        INPUT_NAMES.to_vec()
    }

    /// Every parameter by its MODEL.md §11 name (a new dict).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.inner.params()).map_err(|e| PyValueError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        let base = Params { modes: p.modes, elastic_coupling: p.elastic_coupling, ..Params::default() };
        let mut changed = Vec::new();
        for info in waverider::model::params::REAL_PARAMS {
            let (a, b) = (p.get_real(info.name).unwrap_or(f64::NAN), base.get_real(info.name).unwrap_or(f64::NAN));
            if a.to_bits() != b.to_bits() {
                changed.push(format!(", {}={a:?}", info.name));
            }
        }
        format!("Vehicle(modes={}, elastic_coupling='{}'{})", p.modes, p.elastic_coupling, changed.concat())
    }

    /// Right-hand side ẋ = f(x, u), MODEL.md (S-9.1)-(S-9.8).
    ///
    /// Parameters
    /// ----------
    /// x : array_like, shape (11,) or (n_states,)
    ///     State ``[v, alpha, q, h, theta, eta1, eta1_dot, ...]`` (SI, rad). A rigid vehicle
    ///     also takes the 5 rigid states alone.
    /// u : array_like, shape (2,)
    ///     Input ``[phi, delta_e]``.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray
    ///     ẋ, the same length as `x`.
    ///
    /// Raises
    /// ------
    /// ModelError
    ///     Outside the model's domain (atmosphere, detached shock, ...).
    /// ValueError
    ///     A wrong shape, or an input outside its range (v <= 0, phi < 0, not finite).
    fn rhs<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (x, u, len) = self.xu(py, x, u)?;
        let xd = self.inner.rhs(&x, &u).map_err(model_err)?;
        Ok(PyArray1::from_slice(py, &xd.as_slice()[..len]))
    }

    /// Right-hand side of many states at once, in parallel with the GIL released.
    ///
    /// Parameters
    /// ----------
    /// X : array_like, shape (N, 11) or (N, n_states)
    /// U : array_like, shape (N, 2)
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape of `X`
    ///
    /// Raises
    /// ------
    /// ModelError, ValueError
    ///     As `rhs`, for the first failing row (named in the message).
    #[pyo3(name = "rhs_batch", signature = (X, U))]
    #[allow(non_snake_case)]
    fn rhs_batch<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
        U: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.n();
        let allowed: &[usize] = if n == N_STATES { &[N_STATES] } else { &[n, N_STATES] };
        let (xa, rows, k) = matrix(py, "X", X, allowed)?;
        let (ua, urows, _) = matrix(py, "U", U, &[N_INPUTS])?;
        if urows != rows {
            return Err(PyValueError::new_err(format!(
                "U: expected an array of shape ({rows}, 2) (one input per row of X), got ({urows}, 2)"
            )));
        }
        // Copied while attached: numpy.ascontiguousarray returns the caller's own buffer when it
        // is already C-contiguous float64, and numpy's borrow checker guards only Rust borrows,
        // so another Python thread could write it while the rows are computed without the GIL
        // (a data race). X is copied by the batch's threads while this thread holds the GIL (which
        // keeps other Python threads out only in a CPython with a GIL; see the module's doc for
        // the free-threaded build): the copy and the result's first touch are memory-bound, about
        // 3 ms on one thread for 100 000 rows.
        let xs = parallel_copy(xa.as_slice()?);
        let us = ua.as_slice()?.to_vec();
        let (xs, us) = (xs.as_slice(), us.as_slice());
        let veh = &self.inner;
        // The result is numpy's own zeroed array (its pages are touched first by the threads
        // that write them), borrowed read-write while the rows are computed: nothing else can
        // reach it before it is returned.
        let result_array = PyArray2::<f64>::zeros(py, (rows, k), false);
        let mut rw = result_array.readwrite();
        let out = rw.as_slice_mut()?;
        // Blocks of rows handed out in order to one scoped thread per core; the error is the first
        // failing row's, as in a sequential loop (`waverider::parallel::try_chunks_mut`).
        let result: Result<(), (usize, RsModelError)> = py.detach(|| {
            waverider::parallel::try_chunks_mut(out, BATCH_BLOCK_ROWS * k, |c, block| {
                for (r, o) in block.chunks_mut(k).enumerate() {
                    let i = c * BATCH_BLOCK_ROWS + r;
                    let mut x = State::zeros();
                    x.as_mut_slice()[..k].copy_from_slice(&xs[i * k..(i + 1) * k]);
                    let xd = veh.rhs(&x, &Input::new(us[2 * i], us[2 * i + 1])).map_err(|e| (i, e))?;
                    o.copy_from_slice(&xd.as_slice()[..k]);
                }
                Ok(())
            })
        });
        drop(rw);
        if let Err((i, e)) = result {
            let err = model_err(e);
            let msg = format!("row {i}: {}", err.value(py));
            return Err(if err.is_instance_of::<ModelError>(py) {
                ModelError::new_err(msg)
            } else {
                PyValueError::new_err(msg)
            });
        }
        Ok(result_array)
    }

    /// ẋ and the plant's diagnostic outputs (the plant FMU's output names).
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``mach``, ``gamma``, ``thrust``, ``lift``, ``drag``, ``pitching_moment`` (float) and
    ///     ``choked`` (bool).
    fn outputs<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (x, u, _) = self.xu(py, x, u)?;
        let (_, o) = self.inner.outputs(&x, &u).map_err(model_err)?;
        let d = PyDict::new(py);
        d.set_item("mach", o.mach)?;
        d.set_item("gamma", o.gamma)?;
        d.set_item("thrust", o.thrust)?;
        d.set_item("lift", o.lift)?;
        d.set_item("drag", o.drag)?;
        d.set_item("pitching_moment", o.pitching_moment)?;
        d.set_item("choked", o.choked)?;
        Ok(d)
    }

    /// The intermediate quantities of one evaluation, under the names of ``waverider eval
    /// --json`` and ``model-vectors.json`` (``M_inf``, ``Ps``, ``M1``, ``Pe``, ``Thrust``, ``L``,
    /// ``D``, ``M_aero``, ``Q``, ``choked``, ...), plus ``xdot``.
    ///
    /// Returns
    /// -------
    /// dict
    fn intermediates<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (x, u, len) = self.xu(py, x, u)?;
        let (xd, inter) = self.inner.evaluate(&x, &u).map_err(model_err)?;
        let mut v = serde_json::to_value(&inter).map_err(|e| PyValueError::new_err(e.to_string()))?;
        v.as_object_mut().expect("struct").insert("xdot".into(), serde_json::json!(xd.as_slice()[..len]));
        json_to_py(py, &v)
    }

    /// Trim at a flight condition, MODEL.md (S-10.1) (GIL released).
    ///
    /// Parameters
    /// ----------
    /// mach : float
    /// altitude : float
    ///     Geometric altitude [m].
    ///
    /// Returns
    /// -------
    /// Trim
    ///     ``x`` (n_states,), ``u`` (2,), ``residual`` (the scaled residual), ``residual_max``.
    ///
    /// Raises
    /// ------
    /// NoTrimError
    ///     No trim; the message gives the cause.
    /// ModelError
    ///     The altitude is outside the atmosphere model.
    /// ValueError
    ///     Mach not a finite number > 1.
    #[pyo3(signature = (mach = DESIGN_MACH, altitude = DESIGN_ALTITUDE),
           text_signature = "(self, /, mach=8.0, altitude=26000.0)")]
    fn trim(&self, py: Python<'_>, mach: f64, altitude: f64) -> PyResult<Trim> {
        settings::check_condition(mach, altitude).map_err(scenario_err)?;
        let t = py.detach(|| analysis::trim(&self.inner, mach, altitude)).map_err(trim_err)?;
        Ok(Trim::from_rust(&t, self.n()))
    }

    /// The reference path x_r(t) of a tracking run, the one `waverider simulate --command` judges
    /// its run against (``sim::tracking::reference_path``): the plant's trim at the reference
    /// (v_ref[k], h_ref[k]) of each row, by continuation from the trim at (mach, altitude), v and
    /// h exactly the reference (GIL released).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (rows, n_states)
    ///
    /// Raises
    /// ------
    /// NoTrimError
    ///     No trim at (mach, altitude) or at a reference along the path (named).
    /// ValueError
    ///     t, v_ref, h_ref of different lengths.
    fn _reference_path<'py>(
        &self,
        py: Python<'py>,
        mach: f64,
        altitude: f64,
        t: Vec<f64>,
        v_ref: Vec<f64>,
        h_ref: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if v_ref.len() != t.len() || h_ref.len() != t.len() {
            return Err(PyValueError::new_err(format!(
                "v_ref, h_ref: expected {} values each (one per time), got {} and {}",
                t.len(),
                v_ref.len(),
                h_ref.len()
            )));
        }
        let n = self.n();
        let veh = &self.inner;
        let start = py.detach(|| analysis::trim(veh, mach, altitude)).map_err(trim_err)?;
        let path = py
            .detach(|| waverider::sim::tracking::reference_path(veh, &start, &t, &v_ref, &h_ref))
            .map_err(NoTrimError::new_err)?;
        let rows = path.len();
        let out: Vec<f64> = path.iter().flat_map(|x| x.iter().take(n).copied().collect::<Vec<_>>()).collect();
        Ok(Array2::from_shape_vec((rows, n), out).expect("shape").into_pyarray(py))
    }

    /// Trims of many flight conditions, in parallel with the GIL released. Row i is
    /// ``trim(machs[i], altitudes[i])``: where `trim` raises ``NoTrimError`` (a valid condition
    /// without a trim) the row has ``ok`` False and the cause; where it raises anything else (bad
    /// input: its own check of the condition) the batch raises that, naming the first such row.
    ///
    /// Parameters
    /// ----------
    /// machs, altitudes : array_like, shape (N,)
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``x`` (N, n_states) and ``u`` (N, 2) (NaN where there is no trim), ``residual_max``
    ///     (N,), ``ok`` (N,) bool, ``cause`` (list of N ``str`` or ``None``: the no-trim message).
    ///
    /// Raises
    /// ------
    /// ValueError, ModelError
    ///     As `trim` for the first row it refuses, the message prefixed with ``row i: ``.
    fn _trim_batch<'py>(&self, py: Python<'py>, machs: Vec<f64>, altitudes: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
        if machs.len() != altitudes.len() {
            return Err(PyValueError::new_err(format!(
                "altitudes: expected an array of shape ({},) like machs, got ({},)",
                machs.len(),
                altitudes.len()
            )));
        }
        let n = self.n();
        let rows = machs.len();
        let veh = &self.inner;
        // One trim per task, handed out in order (a condition without trim fails slowly).
        let conds: Vec<(f64, f64)> = machs.iter().copied().zip(altitudes.iter().copied()).collect();
        let results: Vec<Result<analysis::Trim, TrimError>> =
            py.detach(|| waverider::parallel::map(&conds, |&(m, h)| analysis::trim(veh, m, h)));
        let mut x = Array2::from_elem((rows, n), f64::NAN);
        let mut u = Array2::from_elem((rows, N_INPUTS), f64::NAN);
        let mut res = vec![f64::NAN; rows];
        let mut ok = vec![false; rows];
        // Bad input is trim's error, not a row: the first row whose trim is refused for another
        // reason than "no trim" (trim's own check of the condition, by the error's kind).
        if let Some((i, e)) = results.iter().enumerate().find_map(|(i, r)| match r {
            Err(e @ TrimError::Model(_)) => Some((i, e)),
            _ => None,
        }) {
            return Err(trim_kind(e)(format!("row {i}: {e}")));
        }
        let causes = PyList::empty(py);
        for (i, r) in results.iter().enumerate() {
            match r {
                Ok(t) => {
                    for j in 0..n {
                        x[(i, j)] = t.x[j];
                    }
                    u[(i, 0)] = t.u[0];
                    u[(i, 1)] = t.u[1];
                    res[i] = t.residual_max;
                    ok[i] = true;
                    causes.append(py.None())?;
                }
                Err(e) => causes.append(e.to_string())?,
            }
        }
        let d = PyDict::new(py);
        d.set_item("x", x.into_pyarray(py))?;
        d.set_item("u", u.into_pyarray(py))?;
        d.set_item("residual_max", PyArray1::from_vec(py, res))?;
        d.set_item("ok", PyArray1::from_vec(py, ok))?;
        d.set_item("cause", causes)?;
        Ok(d)
    }

    /// Linearization A = ∂f/∂x, B = ∂f/∂u at (x, u) over the active states.
    ///
    /// Parameters
    /// ----------
    /// x : array_like, shape (11,) or (n_states,)
    /// u : array_like, shape (2,)
    /// exact : bool, default False
    ///     False: the central differences of MODEL.md (S-10.2) (``waverider linearize``);
    ///     True: exact forward-mode derivatives (``waverider linearize --exact``, the plant FMU's
    ///     directional derivatives).
    ///
    /// Returns
    /// -------
    /// (A, B) : tuple of numpy.ndarray, shapes (n_states, n_states) and (n_states, 2)
    #[pyo3(signature = (x, u, exact = false))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        exact: bool,
    ) -> PyResult<Pair<'py>> {
        let (x, u, _) = self.xu(py, x, u)?;
        let lin = if exact { analysis::linearize_exact } else { analysis::linearize };
        let (a, b) = py.detach(|| lin(&self.inner, &x, &u)).map_err(model_err)?;
        Ok((dmatrix_to_py(py, &a), dmatrix_to_py(py, &b)))
    }

    /// The modes of the linearization about the trim (``waverider modes --json``), as a list of
    /// dicts ``re, im, damping, frequency, mode``; ``Vehicle.modes`` makes it a DataFrame.
    #[pyo3(signature = (mach = DESIGN_MACH, altitude = DESIGN_ALTITUDE),
           text_signature = "(self, /, mach=8.0, altitude=26000.0)")]
    fn _modes<'py>(&self, py: Python<'py>, mach: f64, altitude: f64) -> PyResult<Bound<'py, PyAny>> {
        let modes = py
            .detach(|| -> Result<Option<Vec<analysis::Mode>>, PyErrLater> {
                let t = analysis::trim(&self.inner, mach, altitude).map_err(PyErrLater::Trim)?;
                let (a, _) = analysis::linearize(&self.inner, &t.x, &t.u).map_err(PyErrLater::Model)?;
                Ok(analysis::classify(&a))
            })
            .map_err(PyErrLater::into_py)?
            .ok_or_else(|| ModelError::new_err("the eigenvalues of A did not converge (QR iteration)"))?;
        let v = serde_json::to_value(&modes).map_err(|e| PyValueError::new_err(e.to_string()))?;
        json_to_py(py, &v)
    }

    /// LQR design about the trim of this vehicle's model, MODEL.md (S-10.4) (``waverider lqr``);
    /// with ``integral=True`` the LQI tracking design of DESIGN.md "Tracking"
    /// (``waverider lqr --integral``).
    ///
    /// Parameters
    /// ----------
    /// mach, altitude : float
    /// weights : dict, optional
    ///     Any of ``q_v, q_alpha, q_q, q_h, q_theta, q_eta, r_phi, r_delta_e`` (diagonals of Q and
    ///     R), and with ``integral=True`` also ``q_int_v, q_int_h`` (the integrator weights,
    ///     ``--q-int-v``, ``--q-int-h``); the rest keep the defaults of MODEL.md (S-10.4) and of
    ///     the LQI design (1e-4, 1e-6).
    /// integral : bool, default False
    ///     Integral action on v and h: the design model augmented with the states
    ///     ``int_v`` = ∫(v − v_ref) dt and ``int_h`` = ∫(h − h_ref) dt after the plant states,
    ///     A_aug = [[A, 0], [C, 0]], B_aug = [B; 0] (C selects v and h).
    ///
    /// Returns
    /// -------
    /// Lqr
    ///     ``K`` in the paper's sign (u = u* + K (x − x*); with ``integral=True``
    ///     u = u* + K [x − x*; int_v; int_h], K of shape (2, n + 2); python-control's gain is −K),
    ///     ``E`` closed-loop eigenvalues, ``x_trim``, ``u_trim`` (plant states), ``A``, ``B``
    ///     (augmented with ``integral=True``), ``Q``, ``R``, ``states`` (names, ending in
    ///     ``int_v, int_h`` with ``integral=True``), ``integral``, ``riccati_residual``.
    ///
    /// Raises
    /// ------
    /// NoTrimError, ModelError, LqrError, ValueError
    #[pyo3(signature = (mach = DESIGN_MACH, altitude = DESIGN_ALTITUDE, weights = None, integral = false),
           text_signature = "(self, /, mach=8.0, altitude=26000.0, weights=None, integral=False)")]
    fn lqr(
        &self,
        py: Python<'_>,
        mach: f64,
        altitude: f64,
        weights: Option<&Bound<'_, PyDict>>,
        integral: bool,
    ) -> PyResult<Lqr> {
        let (w, iw) = weights_and_integral(weights, integral)?;
        let n = self.n();
        let mut states: Vec<&'static str> = STATE_NAMES[..n].to_vec();
        if integral {
            let l = py.detach(|| analysis::design_lqi(&self.inner, mach, altitude, &w, &iw)).map_err(lqr_err)?;
            states.extend(INTEGRATOR_NAMES);
            return Ok(Lqr {
                k: l.k,
                a: l.a,
                b: l.b,
                q: l.q.as_slice().to_vec(),
                r: l.r.as_slice().to_vec(),
                e: l.closed_loop,
                x_trim: l.x_trim.as_slice()[..n].to_vec(),
                u_trim: l.u_trim.as_slice().to_vec(),
                states,
                integral: true,
                riccati_residual: l.relative_residual,
                // The library's LQI design (analysis::lqi) keeps only K: S is solved on first use.
                s: std::sync::OnceLock::new(),
            });
        }
        let l = py.detach(|| analysis::design(&self.inner, mach, altitude, &w)).map_err(lqr_err)?;
        Ok(Lqr {
            k: l.k.clone(),
            a: l.a.clone(),
            b: l.b.clone(),
            q: w.q_diag(n).as_slice().to_vec(),
            r: w.r_diag().as_slice().to_vec(),
            e: l.closed_loop.clone(),
            x_trim: l.x_trim.as_slice()[..n].to_vec(),
            u_trim: l.u_trim.as_slice().to_vec(),
            states,
            integral: false,
            riccati_residual: l.relative_residual,
            // The CARE solution K was computed from, kept by the library's design.
            s: std::sync::OnceLock::from(Ok(l.s.clone())),
        })
    }
}

/// An error computed without the GIL, turned into a Python exception after.
enum PyErrLater {
    Trim(TrimError),
    Model(RsModelError),
}

impl PyErrLater {
    fn into_py(self) -> PyErr {
        match self {
            PyErrLater::Trim(e) => trim_err(e),
            PyErrLater::Model(e) => model_err(e),
        }
    }
}

/// A trim point (``waverider trim --json``).
#[pyclass(module = "waverider", frozen)]
pub struct Trim {
    /// Flight Mach number.
    #[pyo3(get)]
    mach: f64,
    /// Geometric altitude [m].
    #[pyo3(get)]
    altitude: f64,
    x: Vec<f64>,
    u: Vec<f64>,
    residual: Vec<f64>,
    /// max |r_s|.
    #[pyo3(get)]
    residual_max: f64,
    /// Newton iterations.
    #[pyo3(get)]
    iterations: usize,
}

impl Trim {
    fn from_rust(t: &analysis::Trim, n: usize) -> Self {
        Trim {
            mach: t.mach,
            altitude: t.altitude,
            x: t.x.as_slice()[..n].to_vec(),
            u: t.u.as_slice().to_vec(),
            residual: t.residual.clone(),
            residual_max: t.residual_max,
            iterations: t.iterations,
        }
    }
}

#[pymethods]
impl Trim {
    /// Trim state, shape (n_states,).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.x)
    }
    /// Trim input ``[phi, delta_e]``, shape (2,).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.u)
    }
    /// Scaled residual r_s of (S-10.1): ``[v_dot/g0, alpha_dot, q_dot, eta_i_ddot/omega_i^2...]``.
    #[getter]
    fn residual<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.residual)
    }
    fn __repr__(&self) -> String {
        format!(
            "Trim(mach={:?}, altitude={:?}, x={:?}, u={:?}, residual_max={:e})",
            self.mach, self.altitude, self.x, self.u, self.residual_max
        )
    }
}

/// An LQR design (``waverider lqr --json``), or with ``integral`` the LQI design
/// (``waverider lqr --integral --json``) on the augmented model.
#[pyclass(module = "waverider", frozen)]
pub struct Lqr {
    k: nalgebra::DMatrix<f64>,
    a: nalgebra::DMatrix<f64>,
    b: nalgebra::DMatrix<f64>,
    q: Vec<f64>,
    r: Vec<f64>,
    e: Vec<(f64, f64)>,
    x_trim: Vec<f64>,
    u_trim: Vec<f64>,
    /// Names of the design's states in order (the plant's, then ``int_v, int_h`` with integral action).
    #[pyo3(get)]
    states: Vec<&'static str>,
    /// Integral action on v and h (the LQI design, K of shape (2, n + 2)).
    #[pyo3(get)]
    integral: bool,
    /// Relative residual of the Riccati equation.
    #[pyo3(get)]
    riccati_residual: f64,
    /// The CARE solution: the LQR design's own; for the LQI design solved on first use (see `S`).
    s: std::sync::OnceLock<Result<nalgebra::DMatrix<f64>, String>>,
}

#[pymethods]
impl Lqr {
    /// Gain, shape (2, n) (LQI: (2, n + 2)), paper sign: u = u* + K (x − x*) (LQI: K [x − x*; int_v; int_h]).
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dmatrix_to_py(py, &self.k)
    }
    /// Design model A, shape (n, n) (LQI: the augmented A, (n + 2, n + 2)).
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dmatrix_to_py(py, &self.a)
    }
    /// Design model B, shape (n, 2) (LQI: the augmented B, (n + 2, 2)).
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dmatrix_to_py(py, &self.b)
    }
    /// State weight Q (diagonal), shape (n, n) (LQI: (n + 2, n + 2)).
    #[getter(Q)]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dmatrix_to_py(py, &nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&self.q)))
    }
    /// Input weight R (diagonal), shape (2, 2).
    #[getter(R)]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        dmatrix_to_py(py, &nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&self.r)))
    }
    /// Closed-loop eigenvalues of A + B K (complex), shape (n,) (LQI: (n + 2,)).
    #[getter(E)]
    fn e<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let np = py.import("numpy")?;
        let re = PyArray1::from_vec(py, self.e.iter().map(|c| c.0).collect());
        let im = PyArray1::from_vec(py, self.e.iter().map(|c| c.1).collect());
        let j = np.getattr("complex128")?.call1((0.0, 1.0))?;
        re.add(im.mul(j)?)
    }
    /// The solution S of the continuous algebraic Riccati equation
    /// Aᵀ S + S A − S B R⁻¹ Bᵀ S + Q = 0, shape (n, n) (LQI: (n + 2, n + 2)); K = −R⁻¹ Bᵀ S.
    /// For the LQR design S is the design's own (the matrix K was computed from). The library's
    /// LQI design keeps only K, so its S is solved on first use by the same deterministic CARE
    /// solver (`waverider::analysis::lqr::care`) from this design's A, B, Q and R. The lock is
    /// `get_or_init_py_attached`: a thread waiting for another's solve detaches from the
    /// interpreter, so the solving thread (detached while it solves) can reattach.
    #[getter(S)]
    fn s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        use pyo3::sync::OnceLockExt;
        let s = self.s.get_or_init_py_attached(py, || {
            let q = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&self.q));
            let r = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&self.r));
            py.detach(|| analysis::lqr::care(&self.a, &self.b, &q, &r).map(|c| c.p).map_err(|e| e.to_string()))
        });
        match s {
            Ok(m) => Ok(dmatrix_to_py(py, m)),
            Err(e) => Err(LqrError::new_err(e.clone())),
        }
    }
    /// The design model's trim state, shape (n,).
    #[getter]
    fn x_trim<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.x_trim)
    }
    /// The design model's trim input, shape (2,).
    #[getter]
    fn u_trim<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.u_trim)
    }
    fn __repr__(&self) -> String {
        format!("Lqr(n={}, integral={}, riccati_residual={:e})", self.k.ncols(), self.integral, self.riccati_residual)
    }
}

fn model_params(model: &str, set: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<Params> {
    // As the CLI's `params`: the --set values, then modes = 0 for the rigid model.
    let mut p = params_from(3, "kinematic", None)?;
    if let Some(kw) = set {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            let text: String = v.str()?.extract()?;
            p.set(&name, &text).map_err(model_err)?;
        }
    }
    match model {
        "rigid" => p.modes = 0,
        "flexible" => {}
        _ => return Err(PyValueError::new_err(format!("{what}: expected 'rigid' or 'flexible', got '{model}'"))),
    }
    Ok(p)
}

/// The run settings of keyword arguments named as `waverider simulate`'s flags in snake_case
/// (`None` or absent: not given, the library's default). Only the conversion is done here (the
/// names of the choices, the shapes); every rule on the values is `RunSettings::validate`'s.
fn run_settings<'py>(py: Python<'py>, kw: Option<&Bound<'py, PyDict>>) -> PyResult<RunSettings> {
    let mut s = RunSettings::default();
    let Some(kw) = kw else { return Ok(s) };
    let bad = |m: String| PyValueError::new_err(m);
    let choice = |name: &str, v: &Bound<'py, PyAny>, allowed: &str| -> PyResult<String> {
        v.extract::<String>().map_err(|_| bad(format!("{name}: expected {allowed}, got {v}")))
    };
    for (k, v) in kw.iter() {
        let name: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let num =
            || -> PyResult<f64> { v.extract::<f64>().map_err(|_| bad(format!("{name}: expected a number, got {v}"))) };
        let text = |v: &Bound<'py, PyAny>| -> PyResult<String> {
            // A (start, stop, step) or (t, v, h) sequence as the CLI's text, each number in its
            // shortest round-trip form (parsed back to the same f64).
            if let Ok(t) = v.extract::<String>() {
                return Ok(t);
            }
            let seq: Vec<f64> = v
                .extract()
                .map_err(|_| bad(format!("{name}: expected A:B:STEP text or (start, stop, step), got {v}")))?;
            Ok(seq.iter().map(f64::to_string).collect::<Vec<_>>().join(":"))
        };
        match name.as_str() {
            "mach" => s.mach = Some(num()?),
            "altitude" => s.altitude = Some(num()?),
            "plant" | "design_model" => {
                let m = choice(&name, &v, "'rigid' or 'flexible'")?;
                let m = settings::Model::parse(&m)
                    .ok_or_else(|| bad(format!("{name}: expected 'rigid' or 'flexible', got '{m}'")))?;
                if name == "plant" { s.plant = Some(m) } else { s.design_model = Some(m) }
            }
            "controller" => {
                let allowed = "'rigid', 'flexible', 'lqi-rigid', 'lqi-flexible', 'lqi-scheduled' or 'none'";
                let c = choice(&name, &v, allowed)?;
                s.controller = Some(
                    ControllerKind::parse(&c)
                        .ok_or_else(|| bad(format!("controller: expected {allowed}, got '{c}'")))?,
                );
            }
            "step" => s.step = Some(num()?),
            "duration" => s.duration = Some(num()?),
            "tolerance" => s.tolerance = Some(num()?),
            "ordering" => {
                let o = choice(&name, &v, "'gauss-seidel' or 'jacobi'")?;
                s.ordering = Some(
                    Ordering::parse(&o)
                        .ok_or_else(|| bad(format!("ordering: expected 'gauss-seidel' or 'jacobi', got '{o}'")))?,
                );
            }
            "first_input" => {
                let f = choice(&name, &v, "'state', 'trim' or 'zero'")?;
                s.first_input = Some(
                    FirstInput::parse(&f)
                        .ok_or_else(|| bad(format!("first_input: expected 'state', 'trim' or 'zero', got '{f}'")))?,
                );
            }
            "inputs" => {
                let (arr, n, _) = matrix(py, "inputs", &v, &[3])?;
                let rows = arr.as_slice()?;
                s.inputs = Some((0..n).map(|i| (rows[3 * i], Input::new(rows[3 * i + 1], rows[3 * i + 2]))).collect());
            }
            "q_int_v" => s.q_int_v = Some(num()?),
            "q_int_h" => s.q_int_h = Some(num()?),
            "rate_v" => s.rate_v = Some(num()?),
            "rate_h" => s.rate_h = Some(num()?),
            "grid_mach" => s.grid_mach = Some(text(&v)?),
            "grid_altitude" => s.grid_altitude = Some(text(&v)?),
            "command" => {
                s.command = Some(match v.extract::<String>() {
                    Ok(t) => t,
                    Err(_) => {
                        let segs: Vec<(f64, f64, f64)> = v.extract().map_err(|_| {
                            bad(format!("command: expected 'T:V:H,...' or a sequence of (time, v, h), got {v}"))
                        })?;
                        segs.iter().map(|(t, a, h)| format!("{t}:{a}:{h}")).collect::<Vec<_>>().join(",")
                    }
                })
            }
            "command_file" => {
                let path: std::path::PathBuf = v.extract()?;
                let text =
                    std::fs::read_to_string(&path).map_err(|e| bad(format!("command_file {}: {e}", path.display())))?;
                let rows = waverider::sim::command::read_segments(&text)
                    .map_err(|e| bad(format!("command_file {} {e}", path.display())))?;
                s.command_file = Some((path.display().to_string(), rows));
            }
            "params" => {
                let d = v.cast::<PyDict>().map_err(|_| bad(format!("params: expected a mapping, got {v}")))?;
                let mut p = Params::default();
                for (pk, pv) in d.iter() {
                    let pname: String = pk.extract()?;
                    let ptext: String = pv.str()?.extract()?;
                    p.set(&pname, &ptext).map_err(model_err)?;
                }
                s.params = p;
            }
            n => match settings::WEIGHT_NAMES.iter().position(|w| *w == n) {
                Some(i) => s.weights[i] = Some(num()?),
                None => match waverider::sim::scenario::PERTURBATION_NAMES.iter().position(|w| *w == n) {
                    Some(i) => s.perturbation[i] = Some(num()?),
                    None => return Err(bad(format!("unknown run setting '{n}'"))),
                },
            },
        }
    }
    Ok(s)
}

/// Check run settings (keyword arguments named as `waverider simulate`'s flags in snake_case)
/// with the library's one ``validate()``, and return the run they make with the defaults filled
/// in: ``mach, altitude, plant, controller, step, duration, tolerance, ordering, steps``. What a
/// campaign spec checks before it flies anything.
#[pyfunction]
#[pyo3(signature = (**kwargs))]
fn validate_run<'py>(py: Python<'py>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
    let s = run_settings(py, kwargs)?;
    let (plant, controller, mach, altitude, cfg) = match s.validate(Purpose::Simulate).map_err(scenario_err)? {
        Validated::Regulate { scenario, config } => {
            let c = match &scenario.drive {
                waverider::sim::Drive::Lqr { design, .. } if design.modes == 0 => "rigid",
                waverider::sim::Drive::Lqr { .. } => "flexible",
                _ => "none",
            };
            (scenario.plant.modes, c, scenario.mach, scenario.altitude, config)
        }
        Validated::Track { scenario, config, controller } => {
            (scenario.plant.modes, controller.as_str(), scenario.mach, scenario.altitude, config)
        }
        _ => unreachable!("Purpose::Simulate"),
    };
    let d = serde_json::json!({"mach": mach, "altitude": altitude,
        "plant": if plant == 0 { "rigid" } else { "flexible" }, "controller": controller,
        "step": cfg.step, "duration": cfg.duration, "tolerance": cfg.integrator.tolerance,
        "ordering": cfg.ordering.as_str(), "steps": step_count(cfg.duration, cfg.step)});
    json_to_py(py, &d)
}

/// The native closed loop of ``waverider simulate`` (MODEL.md (S-10.5)) with every option of
/// the CLI ([`run_settings`]); the package's ``waverider.simulate`` wraps it in a DataFrame.
/// Returns (rows of the CLI's CSV: shape (N, 14), (N, 16) with v_ref, h_ref for a tracking run;
/// the CLI's JSON summary as a dict, with ``tracking`` for a tracking run).
#[pyfunction]
#[pyo3(signature = (**kwargs))]
fn _simulate<'py>(
    py: Python<'py>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyAny>)> {
    let s = run_settings(py, kwargs)?;
    let validated = s.validate(Purpose::Simulate).map_err(scenario_err)?;
    let (r, cfg, refs, summary) = match validated {
        Validated::Regulate { scenario, config } => {
            let (_, r) = py.detach(|| scenario.run(&config)).map_err(scenario_err)?;
            let summary = summary_json(&config, &r, None);
            (r, config, None, summary)
        }
        Validated::Track { scenario, config, .. } => {
            let (_, t) = py.detach(|| scenario.run(&config)).map_err(PyValueError::new_err)?;
            let summary = summary_json(&config, &t.sim, Some(&t));
            (t.sim, config, Some((t.v_ref, t.h_ref)), summary)
        }
        _ => unreachable!("Purpose::Simulate"),
    };
    debug_assert_eq!(summary["step"], serde_json::json!(cfg.step));
    let rows = r.times.len();
    let cols = 1 + N_STATES + N_INPUTS + if refs.is_some() { 2 } else { 0 };
    let table = Array2::from_shape_fn((rows, cols), |(i, j)| match j {
        0 => r.times[i],
        j if j <= N_STATES => r.states[i][j - 1],
        j if j <= N_STATES + N_INPUTS => r.inputs[i][j - 1 - N_STATES],
        j => {
            let (v, h) = refs.as_ref().expect("tracking columns");
            if j == N_STATES + N_INPUTS + 1 { v[i] } else { h[i] }
        }
    });
    Ok((table.into_pyarray(py), json_to_py(py, &summary)?))
}

/// A grid `A:B:STEP` as `waverider envelope --mach/--altitude` (both ends included when
/// (B − A)/STEP is an integer), with the CLI's message (without its `--`).
fn grid(name: &str, r: (f64, f64, f64)) -> PyResult<Vec<f64>> {
    grid_range(r.0, r.1, r.2).map_err(|e| PyValueError::new_err(format!("{name} {e}")))
}

/// The native envelope of ``waverider envelope`` (DESIGN.md "Envelope"); the package's
/// ``waverider.envelope`` makes the DataFrame. Returns the columns of the CLI's envelope.csv
/// (floats with NaN where the CSV is empty, strings or None) and the model name.
#[pyfunction]
#[pyo3(signature = (mach, altitude, model, params, lqr))]
fn _envelope<'py>(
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

/// Default values the Python wrappers show in their signatures (the library's definitions).
fn defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mach", DESIGN_MACH)?;
    d.set_item("altitude", DESIGN_ALTITUDE)?;
    d.set_item("perturbation", NOMINAL_PERTURBATION.to_vec())?;
    d.set_item("tolerance", IntegratorSettings::default().tolerance)?;
    d.set_item("step", SimConfig::default().step)?;
    d.set_item("duration", SimConfig::default().duration)?;
    let w = serde_json::to_value(Weights::default()).map_err(|e| PyValueError::new_err(e.to_string()))?;
    d.set_item("weights", json_to_py(py, &w)?)?;
    d.set_item("state_names", STATE_NAMES.to_vec())?;
    d.set_item("input_names", INPUT_NAMES.to_vec())?;
    d.set_item("state_scale", waverider::sim::STATE_SCALE.to_vec())?;
    Ok(d)
}

/// The library's verdict of a trajectory flown elsewhere (``waverider verdict --json``, MODEL.md
/// (S-10.5)); the package's ``waverider.fmu.judge`` wraps it. ``t`` (N,), ``x`` (N, k),
/// ``x_trim`` (n = 5 or 11) of which the first k values are used (k = n, or fewer if those
/// first k are a valid trim too: a rigid trajectory against a flexible plant's trim),
/// ``reference`` "trim" or "settle", ``discard_at``/``discard_reason`` the plant's Discard.
/// Returns the CLI's JSON as a dict.
#[pyfunction]
#[pyo3(signature = (t, x, x_trim, duration, reference = "trim", discard_at = None, discard_reason = None))]
fn _judge<'py>(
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
fn _scenario(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    json_to_py(py, &nominal_description())
}

/// Communication steps of a horizon (as `waverider simulate`: ⌈T/h⌉ with a 1e-9 h tolerance).
#[pyfunction]
fn _step_count(duration: f64, step: f64) -> usize {
    step_count(duration, step)
}

/// The step from communication point `t` (``sim::closed_loop::last_step_length``): `step`, but
/// the `last` one ends exactly at `duration` (unless the horizon is a whole number of steps).
#[pyfunction]
fn _last_step_length(duration: f64, step: f64, t: f64, last: bool) -> f64 {
    waverider::sim::closed_loop::last_step_length(duration, step, t, last)
}

/// The verdict rule's divergence threshold crossed at the plant state `x` (11 values; α* =
/// ``x_trim[1]``), as the reason text, or None (``VerdictRule::threshold_crossed``: the same
/// thresholds for both references; a non-finite state has crossed it).
#[pyfunction]
fn _threshold_crossed(x: [f64; N_STATES], x_trim: [f64; N_STATES]) -> Option<String> {
    waverider::sim::VerdictRule::for_reference(Reference::Trim).threshold_crossed(
        &State::from_column_slice(&x),
        &State::from_column_slice(&x_trim),
        N_STATES,
    )
}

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
    m.add_class::<Vehicle>()?;
    m.add_class::<Trim>()?;
    m.add_class::<Lqr>()?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("NoTrimError", py.get_type::<NoTrimError>())?;
    m.add("LqrError", py.get_type::<LqrError>())?;
    m.add_function(wrap_pyfunction!(_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(validate_run, m)?)?;
    m.add_function(wrap_pyfunction!(_step_count, m)?)?;
    m.add_function(wrap_pyfunction!(_last_step_length, m)?)?;
    m.add_function(wrap_pyfunction!(_threshold_crossed, m)?)?;
    m.add_function(wrap_pyfunction!(_envelope, m)?)?;
    m.add_function(wrap_pyfunction!(_judge, m)?)?;
    m.add_function(wrap_pyfunction!(_scenario, m)?)?;
    margins::register(m)?;
    m.add("DEFAULTS", defaults(py)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
