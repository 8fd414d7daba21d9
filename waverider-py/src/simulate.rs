//! `waverider-py/src/simulate.rs`: the run settings of keyword arguments (`validate_run`), the
//! native closed loop (`_simulate`) and the defaults the Python wrappers show (`DEFAULTS`).

use crate::convert::{json_to_py, matrix};
use crate::errors::{model_err, scenario_err};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use waverider::analysis::Weights;
use waverider::model::{INPUT_NAMES, Input, N_INPUTS, N_STATES, Params, STATE_NAMES};
use waverider::settings::{
    self, ControllerKind, FirstInput, Purpose, RunSettings, SIMULATE_SETTINGS, Spelling, Validated,
};
use waverider::sim::closed_loop::step_count;
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION};
use waverider::sim::{IntegratorSettings, Ordering, SimConfig, summary_json};

/// The run settings of keyword arguments named as `waverider simulate`'s flags in snake_case
/// (`None` or absent: not given, the library's default). Only the conversion is done here (the
/// names of the choices, the shapes); every rule on the values is `RunSettings::validate`'s.
pub(crate) fn run_settings<'py>(py: Python<'py>, kw: Option<&Bound<'py, PyDict>>) -> PyResult<RunSettings> {
    let mut s = RunSettings::default();
    let Some(kw) = kw else { return Ok(s) };
    let bad = |m: String| PyValueError::new_err(m);
    let choice = |name: &str, v: &Bound<'py, PyAny>, allowed: &str| -> PyResult<String> {
        v.extract::<String>().map_err(|_| bad(format!("{name}: expected {allowed}, got {v}")))
    };
    for (k, v) in kw.iter() {
        let name: String = k.extract()?;
        // A name is checked even when its value is None (not given): a misspelt keyword is
        // refused, not ignored.
        let known = matches!(name.as_str(), "params" | "model" | "actuators")
            || SIMULATE_SETTINGS.iter().any(|s| s.arg.name(Spelling::Python) == name);
        if !known {
            return Err(bad(format!("unknown run setting '{name}'")));
        }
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
            "model" => {
                let m = choice(&name, &v, "'rigid' or 'flexible'")?;
                s.model = Some(
                    settings::Model::parse(&m)
                        .ok_or_else(|| bad(format!("model: expected 'rigid' or 'flexible', got '{m}'")))?,
                );
            }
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
            "actuators" => s.actuators = Some(actuator_list(&v)?),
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
                None => match waverider::settings::ranges::PERTURBATION_NAMES.iter().position(|w| *w == n) {
                    Some(i) => s.perturbation[i] = Some(num()?),
                    None => return Err(bad(format!("unknown run setting '{n}'"))),
                },
            },
        }
    }
    Ok(s)
}

/// The `actuators` mapping as (name, value) pairs in its order; the names and ranges are the run
/// settings' ([`waverider::settings::check_actuators`]).
pub(crate) fn actuator_list(v: &Bound<'_, PyAny>) -> PyResult<Vec<(String, f64)>> {
    let d = v.cast::<PyDict>().map_err(|_| PyValueError::new_err(format!("actuators: expected a mapping, got {v}")))?;
    d.iter()
        .map(|(k, x)| {
            let name: String =
                k.extract().map_err(|_| PyValueError::new_err(format!("actuators: expected str keys, got {k}")))?;
            let value: f64 = x
                .extract()
                .map_err(|_| PyValueError::new_err(format!("actuators['{name}']: expected a number, got {x}")))?;
            Ok((name, value))
        })
        .collect()
}

/// The actuators of an `actuators` mapping (None: none), checked; `no_delay` names the analysis
/// that refuses an input delay.
pub(crate) fn actuators_of(
    v: Option<&Bound<'_, PyAny>>,
    no_delay: Option<&'static str>,
) -> PyResult<Option<waverider::model::actuators::Actuators>> {
    let Some(v) = v.filter(|v| !v.is_none()) else { return Ok(None) };
    let a = settings::check_actuators(&actuator_list(v)?).map_err(scenario_err)?;
    if let Some(what) = no_delay {
        settings::check_no_delay(&a, what).map_err(scenario_err)?;
    }
    Ok(Some(a))
}

/// Check run settings (keyword arguments named as `waverider simulate`'s flags in snake_case)
/// with the library's one ``validate()``, and return the run they make with the defaults filled
/// in: ``mach, altitude, plant, controller, step, duration, tolerance, ordering, steps``. What a
/// campaign spec checks before it flies anything.
#[pyfunction]
#[pyo3(signature = (**kwargs))]
pub(crate) fn validate_run<'py>(py: Python<'py>, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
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
pub(crate) fn _simulate<'py>(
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
            let (_, t) = py.detach(|| scenario.run(&config)).map_err(scenario_err)?;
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

/// Default values the Python wrappers show in their signatures (the library's definitions).
pub(crate) fn defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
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
    // The actuators' defaults and ranges (settings::ranges; the Actuators FMU's min/max are these):
    // name -> (low, high, low end excluded).
    use waverider::model::actuators::{ACTUATOR_NAMES, Actuators};
    use waverider::settings::ranges::{ACTUATOR_OPEN_BELOW, ACTUATOR_RANGES};
    let (act, ranges) = (PyDict::new(py), PyDict::new(py));
    for (i, name) in ACTUATOR_NAMES.iter().enumerate() {
        act.set_item(name, Actuators::default().values()[i])?;
        let r = &ACTUATOR_RANGES[i];
        ranges.set_item(name, (*r.start(), *r.end(), ACTUATOR_OPEN_BELOW[i]))?;
    }
    d.set_item("actuators", act)?;
    d.set_item("actuator_ranges", ranges)?;
    // The envelope's and the LPV model's default grid, (start, stop, step) per axis, and the
    // margins' default sampling step (analysis::envelope::ENVELOPE_GRID, analysis::margins::DEFAULT_STEP).
    let g = waverider::analysis::envelope::ENVELOPE_GRID;
    let grid = PyDict::new(py);
    grid.set_item("mach", (g[0], g[1], g[2]))?;
    grid.set_item("altitude", (g[3], g[4], g[5]))?;
    d.set_item("grid", grid)?;
    d.set_item("margins_step", waverider::analysis::margins::DEFAULT_STEP)?;
    Ok(d)
}
