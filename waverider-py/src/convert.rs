//! `waverider-py/src/convert.rs`: the conversions between Python and the library: float64
//! vectors and matrices from any array-like (checked shapes), JSON to Python objects, model
//! parameters and weights from keyword arguments.

use crate::errors::{model_err, scenario_err};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use waverider::analysis::{IntegralWeights, Weights};
use waverider::model::Params;
use waverider::settings::{Purpose, RunSettings};

/// A float64 vector from any array-like: a contiguous float64 array is read in place, anything
/// else goes through `numpy.asarray(obj, dtype=float)`.
pub(crate) fn vector(
    py: Python<'_>,
    name: &str,
    obj: &Bound<'_, PyAny>,
    out: &mut [f64],
    allowed: &[usize],
) -> PyResult<usize> {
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
pub(crate) fn any_vector(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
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
pub(crate) fn matrix<'py>(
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
pub(crate) type Pair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

pub(crate) fn dmatrix_to_py<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let a = Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]);
    a.into_pyarray(py)
}

/// A serde_json value as the Python object `json.loads` would give.
pub(crate) fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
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
pub(crate) fn params_from(modes: i64, elastic_coupling: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Params> {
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
pub(crate) fn weights_and_integral(
    w: Option<&Bound<'_, PyDict>>,
    integral: bool,
) -> PyResult<(Weights, IntegralWeights)> {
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
pub(crate) fn parallel_copy(src: &[f64]) -> Vec<f64> {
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

pub(crate) fn model_params(model: &str, set: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<Params> {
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
