//! `waverider-py/src/vehicle.rs`: `waverider.Vehicle` (the model's functions and their batch
//! forms: rhs, trim, linearize, modes, LQR/LQI) and its results `Trim` and `Lqr`.

use crate::convert::{
    Pair, dmatrix_to_py, json_to_py, matrix, parallel_copy, params_from, vector, weights_and_integral,
};
use crate::errors::{LqrError, ModelError, NoTrimError, lqr_err, model_err, scenario_err, trim_err, trim_kind};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use waverider::analysis::lqi::INTEGRATOR_NAMES;
use waverider::analysis::{self, TrimError};
use waverider::model::{
    INPUT_NAMES, Input, ModelError as RsModelError, N_INPUTS, N_STATES, Params, STATE_NAMES, State,
};
use waverider::settings::{self};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};

/// The rows of one block of `rhs_batch` (the unit handed to a thread): about 0.2 ms of work,
/// against microseconds of handing out.
pub(crate) const BATCH_BLOCK_ROWS: usize = 256;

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
        // Bad input is `trim`'s error, not a row: every row's condition is checked first by the
        // run settings' check that `trim` calls, and the first refused row is named.
        if let Some((i, e)) =
            conds.iter().enumerate().find_map(|(i, &(m, h))| settings::check_condition(m, h).err().map(|e| (i, e)))
        {
            let err = scenario_err(e);
            let msg = Python::attach(|py| err.value(py).to_string());
            return Err(PyValueError::new_err(format!("row {i}: {msg}")));
        }
        let results: Vec<Result<analysis::Trim, TrimError>> =
            py.detach(|| waverider::parallel::map(&conds, |&(m, h)| analysis::trim(veh, m, h)));
        let mut x = Array2::from_elem((rows, n), f64::NAN);
        let mut u = Array2::from_elem((rows, N_INPUTS), f64::NAN);
        let mut res = vec![f64::NAN; rows];
        let mut ok = vec![false; rows];
        // A valid condition whose trim leaves the model's domain is trim's error too (ModelError).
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
    /// actuators : dict, optional
    ///     The actuators in series before the plant (``--actuator NAME=VALUE``: ``servo_omega``,
    ///     ``servo_zeta``, ``servo_rate_limit``, ``servo_limit_min``, ``servo_limit_max``,
    ///     ``valve_tau``; ``input_delay`` must be 0): the model then has the states
    ///     ``delta_e_act, delta_e_act_dot, phi_act`` after the plant's (linearized inside the
    ///     limits, the plant at ``x``, ``u`` with the actuators at rest at ``u``).
    ///
    /// Returns
    /// -------
    /// (A, B) : tuple of numpy.ndarray, shapes (n_states, n_states) and (n_states, 2)
    #[pyo3(signature = (x, u, exact = false, actuators = None))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        exact: bool,
        actuators: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Pair<'py>> {
        let (x, u, _) = self.xu(py, x, u)?;
        let act = crate::simulate::actuators_of(actuators, Some("linearize and modes"))?;
        if let Some(a) = &act {
            waverider::settings::check_trim_in_actuators(u[1], a).map_err(scenario_err)?;
        }
        let lin = if exact { analysis::linearize_exact } else { analysis::linearize };
        let (a, b) = py.detach(|| lin(&self.inner, &x, &u)).map_err(model_err)?;
        let (a, b) = match &act {
            Some(act) => analysis::actuated::linear_model(&a, &b, act),
            None => (a, b),
        };
        Ok((dmatrix_to_py(py, &a), dmatrix_to_py(py, &b)))
    }

    /// The modes of the linearization about the trim (``waverider modes --json``), as a list of
    /// dicts ``re, im, damping, frequency, mode``; ``Vehicle.modes`` makes it a DataFrame.
    #[pyo3(signature = (mach = DESIGN_MACH, altitude = DESIGN_ALTITUDE, actuators = None),
           text_signature = "(self, /, mach=8.0, altitude=26000.0, actuators=None)")]
    fn _modes<'py>(
        &self,
        py: Python<'py>,
        mach: f64,
        altitude: f64,
        actuators: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let act = crate::simulate::actuators_of(actuators, Some("linearize and modes"))?;
        let (delta_e, modes) = py
            .detach(|| -> Result<(f64, Option<Vec<analysis::Mode>>), PyErrLater> {
                let t = analysis::trim(&self.inner, mach, altitude).map_err(PyErrLater::Trim)?;
                let (a, _) = analysis::linearize(&self.inner, &t.x, &t.u).map_err(PyErrLater::Model)?;
                Ok((
                    t.u[1],
                    match &act {
                        Some(act) => analysis::actuated::classify_actuated(&a, act),
                        None => analysis::classify(&a),
                    },
                ))
            })
            .map_err(PyErrLater::into_py)?;
        if let Some(a) = &act {
            waverider::settings::check_trim_in_actuators(delta_e, a).map_err(scenario_err)?;
        }
        let modes = modes.ok_or_else(|| ModelError::new_err("the eigenvalues of A did not converge (QR iteration)"))?;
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
pub(crate) enum PyErrLater {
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
