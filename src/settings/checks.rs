//! `settings::checks`: the range checks of the run settings and the one refusal type,
//! [`ScenarioError`] (why a scenario, a run's settings or a trajectory handed to the verdict
//! cannot be flown or judged). Above `analysis` (the error kinds it carries) and
//! `sim::closed_loop` (the configuration it checks), below the scenarios that use it; the
//! ranges themselves are in [`crate::settings::ranges`].

use super::ranges::{
    ACTUATOR_ALLOWED, ACTUATOR_OPEN_BELOW, ACTUATOR_RANGES, ALTITUDE, Applies, Arg, MACH_MIN, MAX_STEPS, STEP_MAX,
    Spelling, TOLERANCE, value_text,
};
use crate::analysis::LqrError;
use crate::model::ModelError;
use crate::model::actuators::{ACTUATOR_NAMES, Actuators};
use crate::sim::closed_loop::{Ordering, SimConfig};
use crate::sim::start::StartError;

pub(crate) fn invalid(arg: Arg, value: f64, expected: &'static str) -> ScenarioError {
    ScenarioError::Invalid { arg, value, expected: expected.into() }
}

/// The Mach number: finite and > [`MACH_MIN`].
pub fn check_mach(mach: f64) -> Result<(), ScenarioError> {
    if mach.is_finite() && mach > MACH_MIN { Ok(()) } else { Err(invalid(Arg::Mach, mach, "a finite Mach number > 1")) }
}

/// The altitude: inside [`ALTITUDE`] (the US 1976 atmosphere).
pub fn check_altitude(altitude: f64) -> Result<(), ScenarioError> {
    if ALTITUDE.contains(&altitude) {
        Ok(())
    } else {
        Err(invalid(Arg::Altitude, altitude, "an altitude in [0, 85999] m (the US 1976 atmosphere)"))
    }
}

/// The flight condition: [`check_mach`] and [`check_altitude`].
pub fn check_condition(mach: f64, altitude: f64) -> Result<(), ScenarioError> {
    check_mach(mach)?;
    check_altitude(altitude)
}

/// The grid of an envelope: every point a flight condition ([`check_condition`]).
pub fn check_grid(machs: &[f64], altitudes: &[f64]) -> Result<(), ScenarioError> {
    machs.iter().try_for_each(|m| check_mach(*m))?;
    altitudes.iter().try_for_each(|h| check_altitude(*h))
}

/// The integrator tolerance: inside [`TOLERANCE`].
pub fn check_tolerance(tolerance: f64) -> Result<(), ScenarioError> {
    if TOLERANCE.contains(&tolerance) {
        Ok(())
    } else {
        Err(invalid(Arg::Tolerance, tolerance, "a number in [1e-14, 1e-3]"))
    }
}

/// The horizon a trajectory is judged for (`verdict --duration`): finite and > 0 s.
pub fn check_horizon(duration: f64) -> Result<(), ScenarioError> {
    if duration.is_finite() && duration > 0.0 {
        Ok(())
    } else {
        Err(invalid(Arg::Duration, duration, "a horizon > 0 s"))
    }
}

/// The start perturbation: finite numbers.
pub fn check_perturbation(p: &[f64; 5]) -> Result<(), ScenarioError> {
    match p.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(invalid(Arg::Perturbation(i), p[i], "a finite number")),
        None => Ok(()),
    }
}

/// A run's configuration: the step in (0, [`STEP_MAX`]], a horizon > 0 s of at most
/// [`MAX_STEPS`] steps, the tolerance ([`check_tolerance`]); the trim or zero first input only
/// with Jacobi and a controller (`open_loop`: none).
pub fn check_config(cfg: &SimConfig, open_loop: bool) -> Result<(), ScenarioError> {
    if !(cfg.step.is_finite() && cfg.step > 0.0 && cfg.step <= STEP_MAX) {
        return Err(invalid(Arg::Step, cfg.step, "a communication step in (0, 0.5] s"));
    }
    if !(cfg.duration.is_finite() && cfg.duration > 0.0) || cfg.duration / cfg.step > MAX_STEPS {
        return Err(invalid(Arg::Duration, cfg.duration, "a horizon > 0 s of at most 1e8 steps"));
    }
    check_tolerance(cfg.integrator.tolerance)?;
    if cfg.first_input_trim && (cfg.ordering != Ordering::Jacobi || open_loop) {
        return Err(ScenarioError::FirstInputTrimNeedsJacobi);
    }
    if cfg.first_input_zero && (cfg.ordering != Ordering::Jacobi || open_loop || cfg.first_input_trim) {
        return Err(ScenarioError::FirstInputZeroNeedsJacobi);
    }
    Ok(())
}

/// A controller's output limits [φ_min, φ_max, δe_min, δe_max] ([`super::ranges::LIMIT_NAMES`]):
/// finite, φ_min >= 0 (φ >= 0), each pair ordered (min <= max). The regulator and LqiScheduled
/// FMUs' parameters and the native tracking controller use it.
pub fn check_limits(l: &[f64; 4]) -> Result<(), ScenarioError> {
    if let Some(i) = l.iter().position(|v| !v.is_finite()) {
        return Err(invalid(Arg::Limit(i), l[i], "a finite number"));
    }
    if l[0] < 0.0 {
        return Err(invalid(Arg::Limit(0), l[0], "a finite number >= 0 (phi >= 0)"));
    }
    for (lo, hi) in [(0, 1), (2, 3)] {
        if l[lo] > l[hi] {
            let expected = format!("a number >= {} = {}", super::ranges::LIMIT_NAMES[lo], value_text(l[lo]));
            return Err(ScenarioError::Invalid { arg: Arg::Limit(hi), value: l[hi], expected: expected.into() });
        }
    }
    Ok(())
}

/// The sampling step of the margins' sampled-data loop: in (0, [`super::ranges::MARGINS_STEP_MAX`]] s.
pub fn check_margins_step(step: f64) -> Result<(), ScenarioError> {
    if step.is_finite() && step > 0.0 && step <= super::ranges::MARGINS_STEP_MAX {
        Ok(())
    } else {
        Err(invalid(Arg::Step, step, "a sampling step in (0, 1] s"))
    }
}

/// The input delay of the margins' sampled-data loop of step `step`: at most
/// [`super::ranges::MARGINS_DELAY_STEPS_MAX`] sampling steps (its delay line is states).
pub fn check_margins_delay(delay: f64, step: f64) -> Result<(), ScenarioError> {
    if (delay / step - 1e-9).ceil() <= super::ranges::MARGINS_DELAY_STEPS_MAX {
        return Ok(());
    }
    let expected = format!(
        "a delay of at most {} sampling steps for margins (--step {} s: input_delay <= {} s), since each \
         step of delay is two states of the sampled loop",
        super::ranges::MARGINS_DELAY_STEPS_MAX,
        value_text(step),
        value_text(super::ranges::MARGINS_DELAY_STEPS_MAX * step)
    );
    Err(ScenarioError::Invalid { arg: Arg::Actuator(6), value: delay, expected: expected.into() })
}

/// The plant integrator's step budget per communication step: at least 1.
pub fn check_integrator_steps(n: i64) -> Result<usize, ScenarioError> {
    if n >= 1 { Ok(n as usize) } else { Err(invalid(Arg::IntegratorSteps, n as f64, "an integer >= 1")) }
}

/// A plant input `i` (0 φ, 1 δe) in its range ([`super::ranges::input_range`]).
pub fn check_input(i: usize, v: f64) -> Result<(), ScenarioError> {
    super::ranges::input_range(i, v).map_err(|allowed| invalid(Arg::Input(i), v, allowed))
}

/// An FMU's message for a refused value of its variable `name` (the words of `e`, the FMU's
/// variable name): `h0 = 90000 is not allowed: expected an altitude in [0, 85999] m (...)`.
pub fn fmu_message(name: &str, e: &ScenarioError) -> String {
    match e {
        ScenarioError::Invalid { value, expected, .. } => {
            format!("{name} = {} is not allowed: expected {expected}", value_text(*value))
        }
        e => format!("{name}: {}", e.message(Spelling::Fmu)),
    }
}

/// The actuator parameters given by name (`--actuator NAME=VALUE`, the Python `actuators`
/// dict, in the order given; a later value of a name wins) over the defaults: each name one of
/// [`ACTUATOR_NAMES`], each value in [`ACTUATOR_RANGES`], and `servo_limit_min` <
/// `servo_limit_max`.
pub fn check_actuators(given: &[(String, f64)]) -> Result<Actuators, ScenarioError> {
    let mut a = Actuators::default();
    for (name, v) in given {
        let Some(i) = ACTUATOR_NAMES.iter().position(|n| n == name) else {
            return Err(ScenarioError::Text {
                arg: Arg::Actuators,
                message: format!(
                    "'{name}' is not an actuator parameter: expected one of {}",
                    ACTUATOR_NAMES.join(", ")
                ),
            });
        };
        *a.field_mut(i).expect("index") = *v;
    }
    check_actuator_values(&a)?;
    Ok(a)
}

/// Every actuator parameter in its range ([`ACTUATOR_RANGES`]) and min < max (the FMU's check
/// at the end of initialization too).
pub fn check_actuator_values(a: &Actuators) -> Result<(), ScenarioError> {
    for (i, v) in a.values().into_iter().enumerate() {
        check_actuator(i, v)?;
    }
    if a.servo_limit_min >= a.servo_limit_max {
        return Err(invalid(Arg::Actuator(3), a.servo_limit_min, "a lower position limit below servo_limit_max"));
    }
    Ok(())
}

/// The actuator parameter of index `i` in [`ACTUATOR_NAMES`] in its range ([`ACTUATOR_RANGES`]).
pub fn check_actuator(i: usize, v: f64) -> Result<(), ScenarioError> {
    let r = &ACTUATOR_RANGES[i];
    if r.contains(&v) && !(ACTUATOR_OPEN_BELOW[i] && v == *r.start()) {
        Ok(())
    } else {
        Err(invalid(Arg::Actuator(i), v, ACTUATOR_ALLOWED[i]))
    }
}

/// A trim the actuators can hold: its elevator deflection `delta_e` \[rad\] inside the servo's
/// position limits (the same `servo_limit_min`/`servo_limit_max` the servo clips to,
/// [`crate::model::actuators`]). Outside them the actuated loop has no equilibrium at the trim
/// (the servo clips it) and the linear model's "inside the limits" does not hold. `Err` names the
/// limit, the trim and what is allowed. (The fuel valve has no limits.)
pub fn check_trim_in_actuators(delta_e: f64, a: &Actuators) -> Result<(), ScenarioError> {
    let (lo, hi) = (a.servo_limit_min, a.servo_limit_max);
    if (lo..=hi).contains(&delta_e) {
        return Ok(());
    }
    let (i, value) = if delta_e < lo { (3, lo) } else { (4, hi) };
    let message = format!(
        "{}: the trim's elevator deflection delta_e = {} rad is outside the servo's position limits [{}, {}] \
         rad, so the actuators cannot hold the trim; expected servo_limit_min <= {} <= servo_limit_max",
        value_text(value),
        value_text(delta_e),
        value_text(lo),
        value_text(hi),
        value_text(delta_e)
    );
    Err(ScenarioError::Text { arg: Arg::Actuator(i), message })
}

/// The input delay is not an ODE: refused where the model must be one (`linearize`, `modes`,
/// the `Actuators` FMU in Model Exchange).
pub fn check_no_delay(a: &Actuators, what: &'static str) -> Result<(), ScenarioError> {
    if a.input_delay == 0.0 {
        return Ok(());
    }
    Err(ScenarioError::Invalid {
        arg: Arg::Actuator(6),
        value: a.input_delay,
        expected: format!(
            "0 for {what}: a transport delay is not an ODE (it has no finite state); margins takes it \
             exactly, simulate and the Actuators FMU in Co-Simulation fly it"
        )
        .into(),
    })
}

/// A command shaping rate (`arg`: [`Arg::RateV`] or [`Arg::RateH`]): finite and > 0.
pub fn check_rate(arg: Arg, v: f64) -> Result<f64, ScenarioError> {
    check_positive(arg, v, "a finite rate > 0 (m/s2 for rate_v, m/s for rate_h)")
}

/// A positive finite number (shaping rates, integral weights).
fn check_positive(arg: Arg, v: f64, expected: &'static str) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(invalid(arg, v, expected)) }
}

/// Why a scenario (or a trajectory handed to the verdict) cannot be flown or judged, by kind:
/// the front ends map kinds to their errors (the CLI to its message, the Python package to
/// `ValueError`, `NoTrimError`, `ModelError`, `LqrError`) without reading the text.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioError {
    /// `arg` = `value` is outside what is allowed, `expected`.
    /// `arg` = `value` is outside what is allowed, `expected`.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Invalid { arg: Arg, value: f64, expected: std::borrow::Cow<'static, str> },
    /// `arg` (given as `value`) does not apply to this run ([`Applies`] says where it does).
    /// `arg` (given as `value`) does not apply to this run.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    NotApplicable { arg: Arg, value: String, applies: Applies },
    /// `given` together with `with`: which one counts is not clear.
    /// `given` together with `with`: ambiguous.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Ambiguous { given: Arg, with: Arg },
    /// A setting given as text that does not parse or names a value outside its range.
    /// A setting given as text that does not parse.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Text { arg: Arg, message: String },
    /// The trim x* handed to the verdict has a wrong length or a non-finite value.
    XTrim(String),
    /// A trajectory handed to the verdict without rows.
    EmptyTrajectory,
    /// The trim first input (libcosim's convention) with Gauss-Seidel or without a controller.
    FirstInputTrimNeedsJacobi,
    /// The zero first input (fmpy's SSP convention) with Gauss-Seidel, without a controller or
    /// together with the trim first input.
    FirstInputZeroNeedsJacobi,
    /// An input table together with a controller.
    InputsNeedNoController,
    /// A row of the input table (`None`: the table as a whole) that is not allowed. `row` is
    /// the 0-based index; the message counts rows from 1, as for [`ScenarioError::TrajectoryTime`].
    /// A row of the input table that is not allowed.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    InputRow { row: Option<usize>, message: String },
    /// A row of a trajectory handed to the verdict whose time is not finite (`row` 0-based, the
    /// message counts from 1).
    /// A trajectory row whose time is not finite.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    TrajectoryTime { row: usize, value: f64 },
    /// The plant's parameters.
    Plant(ModelError),
    /// The plant's start: no trim (or outside the model's domain) at the flight condition.
    Start(StartError),
    /// The controller's design model's parameters.
    Controller(ModelError),
    /// The LQR design (a bad weight, no trim of the design model, the CARE).
    Design(LqrError),
    /// The tracking loop's controller schedule or law, or its command, refused (`part`:
    /// "controller" or "command"; the message of the library part that refused it).
    /// The tracking loop's controller or command refused.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Tracking { part: &'static str, message: String },
}

impl ScenarioError {
    /// The kind, a stable identifier for programs (the Python exceptions' `kind` attribute).
    pub fn kind(&self) -> &'static str {
        match self {
            ScenarioError::Invalid { .. } | ScenarioError::Text { .. } => "invalid",
            ScenarioError::NotApplicable { .. } => "not_applicable",
            ScenarioError::Ambiguous { .. } => "ambiguous",
            ScenarioError::XTrim(_) => "x_trim",
            ScenarioError::FirstInputTrimNeedsJacobi => "first_input_trim_needs_jacobi",
            ScenarioError::FirstInputZeroNeedsJacobi => "first_input_zero_needs_jacobi",
            ScenarioError::InputsNeedNoController => "inputs_need_no_controller",
            ScenarioError::InputRow { .. } => "input_row",
            ScenarioError::EmptyTrajectory => "empty_trajectory",
            ScenarioError::TrajectoryTime { .. } => "trajectory_time",
            ScenarioError::Plant(_) => "plant",
            ScenarioError::Start(_) => "start",
            ScenarioError::Controller(_) => "controller",
            ScenarioError::Design(_) => "design",
            ScenarioError::Tracking { part, .. } => part,
        }
    }

    /// The message, with the argument names spelled for the front end.
    pub fn message(&self, s: Spelling) -> String {
        let cli = s == Spelling::Cli;
        match self {
            ScenarioError::Invalid { arg, value, expected } if s == Spelling::Fmu => {
                format!("{} = {} is not allowed: expected {expected}", arg.name(s), value_text(*value))
            }
            ScenarioError::Invalid { arg, value, expected } => {
                format!("{} {}: expected {expected}", arg.name(s), value_text(*value))
            }
            ScenarioError::Text { arg, message } => format!("{} {message}", arg.name(s)),
            ScenarioError::NotApplicable { arg, value, applies } => {
                format!("{} {value}: {}", arg.name(s), applies.text(s))
            }
            ScenarioError::Ambiguous { given, with } => {
                let (g, w) = (given.name(s), with.name(s));
                let m = if *given == Arg::Rigid { "rigid" } else { "flexible" };
                match (given, with) {
                    (Arg::Rigid | Arg::Flexible, Arg::Design) => {
                        format!("{g} together with {w} is ambiguous: {g} means {w} {m}; give one of them")
                    }
                    (Arg::Rigid | Arg::Flexible, _) => format!(
                        "{g} together with {w} is ambiguous: {g} means {} {m} and a controller on the {m} model; give {} and {} instead",
                        Arg::Plant.name(s),
                        Arg::Plant.name(s),
                        Arg::Controller.name(s)
                    ),
                    _ => format!("{g} together with {w} is ambiguous: give one of them"),
                }
            }
            ScenarioError::XTrim(m) => format!("{}: {m}", Arg::XTrim.name(s)),
            ScenarioError::FirstInputTrimNeedsJacobi if cli => {
                "--first-input trim needs --ordering jacobi and a controller".into()
            }
            ScenarioError::FirstInputTrimNeedsJacobi => {
                "first_input 'trim' needs ordering 'jacobi' and a controller".into()
            }
            ScenarioError::FirstInputZeroNeedsJacobi if cli => {
                "--first-input zero needs --ordering jacobi and a controller".into()
            }
            ScenarioError::FirstInputZeroNeedsJacobi => {
                "first_input 'zero' needs ordering 'jacobi' and a controller".into()
            }
            ScenarioError::InputsNeedNoController if cli => "--inputs needs --controller none".into(),
            ScenarioError::InputsNeedNoController => "inputs needs controller 'none'".into(),
            ScenarioError::InputRow { row, message } => {
                let at = if cli { "--inputs" } else { "inputs" };
                match row {
                    Some(i) => format!("{at} row {}: {message}", i + 1),
                    None => format!("{at}: {message}"),
                }
            }
            ScenarioError::EmptyTrajectory => format!("{}: no rows", if cli { "--csv" } else { "t" }),
            ScenarioError::TrajectoryTime { row, value } => {
                let at = if cli { "--csv" } else { "t" };
                format!("{at} row {}: time = {value} is not allowed: expected a finite time in s", row + 1)
            }
            ScenarioError::Plant(e) => format!("plant: {e}"),
            ScenarioError::Start(e) => format!("plant: {e}"),
            ScenarioError::Controller(e) => format!("controller: {e}"),
            ScenarioError::Design(e) => format!("controller: {e}"),
            ScenarioError::Tracking { part, message } => format!("{part}: {message}"),
        }
    }
}

/// The CLI's spelling.
impl std::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message(Spelling::Cli))
    }
}

impl std::error::Error for ScenarioError {}

impl From<ScenarioError> for String {
    fn from(e: ScenarioError) -> String {
        e.to_string()
    }
}
