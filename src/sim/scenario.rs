//! The closed-loop scenario and its verdict: one definition each (MODEL.md (S-10.5), §13).
//!
//! Everything that flies "the nominal loop" takes it from here: the CLI (`simulate`, `paper`,
//! `verdict`), fmu-build (the documentation's result plot), the plant FMU (its start state),
//! the tests, the examples and, through `waverider verdict` and the FMU's state nominals (the
//! per-state scale), the Python side.
//!
//! * The design condition Ma 8 / 26 km and the initial perturbation Δv0 = +10 m/s,
//!   Δα0 = +0.01 rad ([`NOMINAL_PERTURBATION`]).
//! * The start state: the trim of (Ma, h) plus the perturbation, or untrimmed level flight
//!   ([`start_state`], shared with the plant FMU).
//! * The verdict rule ([`VerdictRule`]): diverged, converged or bounded, measured against a
//!   reference state ([`Reference`]).
//!
//! This module owns no physics and no integration: it calls `analysis` and `closed_loop`.

use super::closed_loop::{Controller, SimConfig, SimResult, Verdict, simulate};
use super::integrator::SCALE;
use crate::analysis::{LqrError, Trim, TrimError, Weights, design, trim};
use crate::model::atmosphere::us76;
use crate::model::{Input, ModelError, Params, STATE_NAMES, State, Vehicle};

/// Design flight condition of the paper's controllers: Mach number.
pub const DESIGN_MACH: f64 = 8.0;
/// Design flight condition of the paper's controllers: geometric altitude [m].
pub const DESIGN_ALTITUDE: f64 = 26000.0;
/// Names of the initial perturbations, applied to the first five states (CLI flags and FMU
/// parameters).
pub const PERTURBATION_NAMES: [&str; 5] = ["dv0", "dalpha0", "dq0", "dh0", "dtheta0"];
/// The paper's initial perturbation [Δv0 m/s, Δα0 rad, Δq0 rad/s, Δh0 m, Δθ0 rad].
pub const NOMINAL_PERTURBATION: [f64; 5] = [10.0, 0.01, 0.0, 0.0, 0.0];

/// The verdict of a closed-loop run, MODEL.md (S-10.5).
///
/// * **Diverged**: |α − α*| > `alpha_limit` or |q| > `q_limit` at a communication point
///   (α* the plant's trim), or a model-domain error inside a hold interval.
/// * **Converged**: not diverged, the run reached the horizon T, and, with w = `window`, s the
///   per-state scale [`SCALE`] (the plant FMU's state nominals) and
///   e(t) = maxᵢ |xᵢ(t) − refᵢ| / sᵢ:
///   - reference [`Reference::Trim`] (MODEL.md): ref = x*, e(T) ≤ `e_final` and the largest e
///     on [T − w, T] is below the largest e on [T − 2w, T − w);
///   - reference [`Reference::Settle`]: the motion within each window, d_late = max e on
///     [T − w, T] with ref = x(T) and d_early = max e on [T − 2w, T − w] with ref = x(T − w),
///     shrinks (ρ = d_late/d_early < 1), and the motion from T − w on, extrapolated
///     geometrically, d_late/(1 − ρ), is ≤ `e_final`.
/// * **Bounded**: neither.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct VerdictRule {
    /// |α − α*| above this is divergence [rad].
    pub alpha_limit: f64,
    /// |q| above this is divergence [rad/s].
    pub q_limit: f64,
    /// Largest scaled error at the horizon (trim) or motion still to come (settle).
    pub e_final: f64,
    /// Length w of the two comparison windows [s].
    pub window: f64,
    /// What e is measured from.
    pub reference: Reference,
}

/// The reference state the error e(t) is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Reference {
    /// The plant's trim x* (MODEL.md (S-10.5)): "converged" means back at the trim.
    Trim,
    /// The run's own motion: "converged" means settled at some equilibrium. A regulator
    /// without integral action flying an uncertain plant settles away from the plant's trim;
    /// this asks whether it settled at all. A run drifting at a constant rate moves as much in
    /// the last window as in the one before (ρ = 1) and is not converged; an exponential
    /// settling with time constant τ has ρ = e^(−w/τ).
    Settle,
}

impl Reference {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "trim" => Some(Reference::Trim),
            "settle" => Some(Reference::Settle),
            _ => None,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Reference::Trim => "trim",
            Reference::Settle => "settle",
        }
    }
}

impl VerdictRule {
    /// The rule of MODEL.md (S-10.5) for a reference.
    pub const fn for_reference(reference: Reference) -> Self {
        VerdictRule { alpha_limit: 0.2, q_limit: 2.0, e_final: 0.1, window: 5.0, reference }
    }

    /// The divergence threshold crossed at state `x` (α* = `x_trim[1]`), as the reason text.
    /// A non-finite value among the first `n` states has crossed it.
    pub fn threshold_crossed(&self, x: &State, x_trim: &State, n: usize) -> Option<String> {
        let dalpha = (x[1] - x_trim[1]).abs();
        if let Some(i) = (0..n).find(|&i| !x[i].is_finite()) {
            Some(format!("state {} = {} is not finite", crate::model::STATE_NAMES[i], x[i]))
        } else if !(dalpha <= self.alpha_limit) {
            Some(format!("threshold: |alpha - alpha*| = {dalpha:.4} rad > {} rad", self.alpha_limit))
        } else if !(x[2].abs() <= self.q_limit) {
            Some(format!("threshold: |q| = {:.4} rad/s > {} rad/s", x[2].abs(), self.q_limit))
        } else {
            None
        }
    }

    /// Judge a run: the first communication point where a threshold is crossed, or `discard`
    /// (the time of the hold interval in which the model left its domain, and why), whichever
    /// comes first, is the divergence; rows after it do not count. `states` has the plant states
    /// at `times` (its first `n` count; `x_trim` the plant's trim). The one bookkeeping that the
    /// native loop ([`super::closed_loop::simulate`]) and `waverider verdict` (trajectories
    /// flown elsewhere) share.
    pub fn judge(
        &self,
        times: &[f64],
        states: &[State],
        x_trim: &State,
        n: usize,
        discard: Option<(f64, String)>,
        duration: f64,
    ) -> Judgement {
        debug_assert_eq!(times.len(), states.len());
        let len = times.len().min(states.len());
        let mut diverged = states[..len]
            .iter()
            .enumerate()
            .find_map(|(k, x)| self.threshold_crossed(x, x_trim, n).map(|why| (times[k], why)));
        if let Some((t, why)) = discard {
            if diverged.as_ref().is_none_or(|(d, _)| t < *d) {
                diverged = Some((t, why));
            }
        }
        // The rows up to and including the divergence (at least the first, if there is one).
        let end = match &diverged {
            Some((d, _)) => times[..len].iter().take_while(|t| **t <= *d).count().max(1).min(len),
            None => len,
        };
        let (times, kept) = (&times[..end], &states[..end]);
        let verdict = self.verdict(times, kept, x_trim, n, diverged.is_some(), duration);
        let e_final = kept.last().map_or(f64::NAN, |x| scaled_error(x, x_trim, n));
        let peak_alpha_error = kept.iter().map(|x| (x[1] - x_trim[1]).abs()).fold(0.0, nan_max);
        let (diverged_at, reason) = diverged.map_or((None, None), |(t, why)| (Some(t), Some(why)));
        Judgement { verdict, diverged_at, reason, rows: end, e_final, peak_alpha_error }
    }

    /// The verdict of a run that stopped at `times.last()` with the plant states `states` (its
    /// first `n` count; `x_trim` the plant's trim), diverged or not, for the horizon `duration`.
    /// Communication points are compared with the window bounds to 1e-9 s.
    pub fn verdict(
        &self,
        times: &[f64],
        states: &[State],
        x_trim: &State,
        n: usize,
        diverged: bool,
        duration: f64,
    ) -> Verdict {
        if diverged {
            return Verdict::Diverged;
        }
        let (Some(&last_t), Some(last_x)) = (times.last(), states.last()) else {
            return Verdict::Bounded;
        };
        debug_assert_eq!(times.len(), states.len());
        if (last_t - duration).abs() > 1e-9 || times.len() != states.len() {
            return Verdict::Bounded;
        }
        let (w, eps) = (self.window, 1e-9);
        let late_start = duration - w - eps;
        let early_start = duration - 2.0 * w - eps;
        // max e over the points with t in [a, b) from `reference`; NaN for an empty window.
        let peak = |a: f64, b: f64, reference: &State| {
            let mut window = times.iter().zip(states).filter(|(t, _)| **t >= a && **t < b);
            let first = window.next().map(|(_, x)| scaled_error(x, reference, n));
            first.map_or(f64::NAN, |e0| window.fold(e0, |m, (_, x)| nan_max(m, scaled_error(x, reference, n))))
        };
        // A horizon shorter than 2w has an empty early window (NaN): never "converged".
        let converged = match self.reference {
            Reference::Trim => {
                let late = peak(late_start, f64::INFINITY, x_trim);
                let early = peak(early_start, late_start, x_trim);
                scaled_error(last_x, x_trim, n) <= self.e_final && late < early
            }
            Reference::Settle => {
                // The state at the boundary T − w: the first point of the late window.
                let Some(k) = times.iter().position(|t| *t >= late_start) else {
                    return Verdict::Bounded;
                };
                let late = peak(late_start, f64::INFINITY, last_x);
                let early = peak(early_start, times[k] + eps, &states[k]);
                // At rest over the last window (late = 0): settled.
                let rho = late / early;
                late == 0.0 || (rho < 1.0 && late / (1.0 - rho) <= self.e_final)
            }
        };
        if converged { Verdict::Converged } else { Verdict::Bounded }
    }
}

/// What [`VerdictRule::judge`] finds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Judgement {
    pub verdict: Verdict,
    pub diverged_at: Option<f64>,
    pub reason: Option<String>,
    /// Rows judged (up to and including the divergence).
    pub rows: usize,
    /// e at the last judged row, from the trim.
    pub e_final: f64,
    /// Largest |α − α*| over the judged rows [rad].
    pub peak_alpha_error: f64,
}

/// max that propagates NaN (a NaN error is never "small").
pub(crate) fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

/// e = maxᵢ |xᵢ − refᵢ| / sᵢ over the first `n` states (s the per-state scale); NaN if any
/// term is.
pub fn scaled_error(x: &State, reference: &State, n: usize) -> f64 {
    (0..n).map(|i| (x[i] - reference[i]).abs() / SCALE[i]).fold(0.0, nan_max)
}

/// Why [`start_state`] has no start state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StartError {
    /// `trim_start` and no trim at the flight condition (or outside the model's domain there).
    #[error("initial trim failed: {0}")]
    Trim(TrimError),
    /// Untrimmed start outside the model's domain (the altitude outside the atmosphere).
    #[error("{0}")]
    Model(ModelError),
}

/// The plant's start state: the trim of (`mach`, `altitude`) plus the perturbation when
/// `trim_start`, else untrimmed level flight v = Ma·a(h), h, α = q = θ = η = 0 plus the
/// perturbation. The trim is attempted in both cases and returned as a `Result`, so that a
/// caller can report it (the plant FMU's calculated parameters); with `trim_start` a failed trim
/// is an error, without it only the start is untrimmed.
pub fn start_state(
    vehicle: &Vehicle,
    mach: f64,
    altitude: f64,
    trim_start: bool,
    perturbation: &[f64; 5],
) -> Result<(State, Result<Trim, TrimError>), StartError> {
    let t = trim(vehicle, mach, altitude);
    let mut x = if trim_start {
        t.as_ref().map_err(|e| StartError::Trim(e.clone()))?.x
    } else {
        let air = us76(altitude).map_err(StartError::Model)?;
        let mut x = State::zeros();
        x[0] = mach * air.a;
        x[3] = altitude;
        x
    };
    for i in 0..5 {
        x[i] += perturbation[i];
    }
    Ok((x, t))
}

/// What drives the plant's inputs in a [`Scenario`].
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// An LQR designed on `design` (rigid if `modes = 0`) at the scenario's flight condition.
    Lqr { design: Box<Params>, weights: Weights },
    /// Open loop: an input table (time, phi, delta_e), see [`Controller::Table`].
    Table(Vec<(f64, Input)>),
    /// Open loop at the plant's trim input.
    TrimInput,
}

/// A closed-loop scenario: plant, controller, flight condition and initial perturbation.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub plant: Params,
    pub drive: Drive,
    pub mach: f64,
    pub altitude: f64,
    pub perturbation: [f64; 5],
}

/// A scenario made ready to fly: the plant, its trim, the controller and the start state.
#[derive(Debug, Clone)]
pub struct Setup {
    pub plant: Vehicle,
    pub trim: Trim,
    pub controller: Controller,
    pub x0: State,
}

impl Scenario {
    /// The paper's loop: the nominal plant (flexible or rigid) with the LQR designed on the
    /// nominal flexible or rigid model (`None`: open loop at the trim input), default weights,
    /// Ma 8 / 26 km, Δv0 = +10 m/s, Δα0 = +0.01 rad.
    pub fn nominal(flexible_plant: bool, controller: Option<bool>) -> Self {
        let model = |flex: bool| if flex { Params::default() } else { Params::rigid() };
        Scenario {
            plant: model(flexible_plant),
            drive: match controller {
                Some(flex) => Drive::Lqr { design: Box::new(model(flex)), weights: Weights::default() },
                None => Drive::TrimInput,
            },
            mach: DESIGN_MACH,
            altitude: DESIGN_ALTITUDE,
            perturbation: NOMINAL_PERTURBATION,
        }
    }

    /// Check the flight condition, the perturbation and that `cfg` goes with the drive, then
    /// build the plant, trim it, design the controller and compute the start state (the plant
    /// FMU's [`start_state`] with `trim_start`). Errors say which part failed, by kind.
    pub fn setup(&self) -> Result<Setup, ScenarioError> {
        check_flight_condition(self.mach, self.altitude)?;
        check_perturbation(&self.perturbation)?;
        self.drive.check()?;
        let plant = Vehicle::new(self.plant.clone()).map_err(ScenarioError::Plant)?;
        let (x0, t) =
            start_state(&plant, self.mach, self.altitude, true, &self.perturbation).map_err(ScenarioError::Start)?;
        let trim = t.map_err(|e| ScenarioError::Start(StartError::Trim(e)))?;
        let controller = match &self.drive {
            Drive::Lqr { design: p, weights } => {
                let dv = Vehicle::new((**p).clone()).map_err(ScenarioError::Controller)?;
                let lqr = design(&dv, self.mach, self.altitude, weights).map_err(ScenarioError::Design)?;
                Controller::Lqr(Box::new(lqr))
            }
            Drive::Table(rows) => Controller::Table(rows.clone()),
            Drive::TrimInput => Controller::Constant(trim.u),
        };
        Ok(Setup { plant, trim, controller, x0 })
    }

    /// Check `cfg` ([`SimConfig::check`]; the trim first input needs Jacobi and a controller),
    /// set up and fly the scenario.
    pub fn run(&self, cfg: &SimConfig) -> Result<(Setup, SimResult), ScenarioError> {
        check_config(cfg, !matches!(self.drive, Drive::Lqr { .. }))?;
        let s = self.setup()?;
        let r = simulate(&s.plant, &s.trim.x, &s.trim.u, &s.x0, &s.controller, cfg);
        Ok((s, r))
    }
}

impl Drive {
    /// The drive of a front end's arguments: an LQR on `lqr` (design model and weights), the
    /// input table `inputs` (open loop), or neither (open loop at the trim input). Both is
    /// [`ScenarioError::InputsNeedNoController`]. The table is checked ([`Drive::check`]).
    pub fn from_options(
        lqr: Option<(Params, Weights)>,
        inputs: Option<Vec<(f64, Input)>>,
    ) -> Result<Self, ScenarioError> {
        Self::check_combination(lqr.is_some(), inputs.is_some())?;
        let d = match (lqr, inputs) {
            (Some((p, weights)), _) => Drive::Lqr { design: Box::new(p), weights },
            (None, Some(rows)) => Drive::Table(rows),
            (None, None) => Drive::TrimInput,
        };
        d.check()?;
        Ok(d)
    }

    /// A controller (any: LQR or LQI) and an input table exclude each other
    /// ([`ScenarioError::InputsNeedNoController`]); a front end calls this before it reads the
    /// table, [`Drive::from_options`] calls it too.
    pub fn check_combination(controller: bool, inputs: bool) -> Result<(), ScenarioError> {
        if controller && inputs { Err(ScenarioError::InputsNeedNoController) } else { Ok(()) }
    }

    /// An input table needs rows, finite values, phi ≥ 0 and times that do not decrease.
    pub fn check(&self) -> Result<(), ScenarioError> {
        let Drive::Table(rows) = self else { return Ok(()) };
        if rows.is_empty() {
            return Err(ScenarioError::InputRow { row: None, message: "no rows".into() });
        }
        let mut previous: Option<f64> = None;
        for (i, (t, u)) in rows.iter().enumerate() {
            let bad = |message: String| Err(ScenarioError::InputRow { row: Some(i), message });
            for (name, v) in [("time", *t), ("phi", u[0]), ("delta_e", u[1])] {
                if !v.is_finite() {
                    return bad(format!("{name} = {v} is not allowed: expected a finite number"));
                }
            }
            if u[0] < 0.0 {
                return bad(format!("phi = {} is not allowed: the fuel equivalence ratio must be >= 0", u[0]));
            }
            if let Some(t0) = previous.filter(|t0| t < t0) {
                return bad(format!("time {t} is before the previous row's {t0}; times must not decrease"));
            }
            previous = Some(*t);
        }
        Ok(())
    }
}

pub use crate::settings::{Applies, Arg, Spelling, check_config, check_perturbation};

/// Why a scenario (or a trajectory handed to the verdict) cannot be flown or judged, by kind:
/// the front ends map kinds to their errors (the CLI to its message, the Python package to
/// `ValueError`, `NoTrimError`, `ModelError`, `LqrError`) without reading the text.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioError {
    /// `arg` = `value` is outside what is allowed, `expected`.
    Invalid { arg: Arg, value: f64, expected: std::borrow::Cow<'static, str> },
    /// `arg` (given as `value`) does not apply to this run ([`Applies`] says where it does).
    NotApplicable { arg: Arg, value: String, applies: Applies },
    /// `given` together with `with`: which one counts is not clear.
    Ambiguous { given: Arg, with: Arg },
    /// A setting given as text that does not parse or names a value outside its range.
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
    InputRow { row: Option<usize>, message: String },
    /// A row of a trajectory handed to the verdict whose time is not finite (`row` 0-based, the
    /// message counts from 1).
    TrajectoryTime { row: usize, value: f64 },
    /// The plant's parameters.
    Plant(ModelError),
    /// The plant's start: no trim (or outside the model's domain) at the flight condition.
    Start(StartError),
    /// The controller's design model's parameters.
    Controller(ModelError),
    /// The LQR design (a bad weight, no trim of the design model, the CARE).
    Design(LqrError),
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
        }
    }

    /// The message, with the argument names spelled for the front end.
    pub fn message(&self, s: Spelling) -> String {
        let cli = s == Spelling::Cli;
        match self {
            ScenarioError::Invalid { arg, value, expected } if s == Spelling::Fmu => {
                format!("{} = {} is not allowed: expected {expected}", arg.name(s), crate::settings::value_text(*value))
            }
            ScenarioError::Invalid { arg, value, expected } => {
                format!("{} {}: expected {expected}", arg.name(s), crate::settings::value_text(*value))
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

/// The flight condition of a scenario: [`crate::settings::check_condition`].
pub fn check_flight_condition(mach: f64, altitude: f64) -> Result<(), ScenarioError> {
    crate::settings::check_condition(mach, altitude)
}

/// The nominal scenario and the verdict rule as data (`waverider scenario --json`, the Python
/// package's `scenario()`): mach, altitude, perturbation {dv0 .. dtheta0}, step, duration,
/// ordering, tolerance, states, scale, rule {trim, settle}, and track (scenario (a) of the
/// tracking loop, [`super::tracking::scenario_a_description`]).
pub fn nominal_description() -> serde_json::Value {
    let cfg = SimConfig::default();
    let perturbation: serde_json::Map<String, serde_json::Value> = PERTURBATION_NAMES
        .iter()
        .zip(NOMINAL_PERTURBATION)
        .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
        .collect();
    serde_json::json!({"mach": DESIGN_MACH, "altitude": DESIGN_ALTITUDE, "perturbation": perturbation,
        "step": cfg.step, "duration": cfg.duration, "ordering": cfg.ordering.as_str(),
        "tolerance": cfg.integrator.tolerance, "states": STATE_NAMES, "scale": SCALE,
        "rule": {"trim": VerdictRule::for_reference(Reference::Trim),
                 "settle": VerdictRule::for_reference(Reference::Settle)},
        "track": super::tracking::scenario_a_description()})
}

/// The JSON summary of a native run (`waverider simulate --json`, the Python package's
/// `simulate`): verdict, diverged_at, reason, steps, ordering, step, duration, last_step,
/// e_final, t_final, rhs_evaluations, integrator_fallback; a tracking run adds
/// verdict_reference, tracking (the metrics) and warnings.
pub fn summary_json(
    cfg: &SimConfig,
    r: &SimResult,
    tracking: Option<&super::tracking::TrackingResult>,
) -> serde_json::Value {
    let e_final = *r.errors.last().unwrap_or(&f64::NAN);
    let mut v = serde_json::json!({"verdict": r.verdict.as_str(), "diverged_at": r.diverged_at, "reason": r.reason,
           "steps": r.steps, "ordering": cfg.ordering.as_str(), "step": cfg.step, "duration": cfg.duration,
           "last_step": r.last_step, "e_final": e_final, "t_final": r.times.last(),
           "rhs_evaluations": r.rhs_evaluations, "integrator_fallback": r.integrator_fallback});
    if let Some(t) = tracking {
        v["verdict_reference"] = serde_json::json!(t.verdict_reference);
        v["tracking"] = serde_json::json!(t.tracking);
        v["warnings"] = serde_json::json!(t.warnings);
    }
    v
}

/// The JSON of a judged trajectory (`waverider verdict --json`, the Python package's `judge`).
pub fn judgement_description(traj: &Trajectory, rule: &VerdictRule, j: &Judgement) -> serde_json::Value {
    serde_json::json!({"verdict": j.verdict.as_str(), "diverged_at": j.diverged_at, "reason": j.reason,
        "t_final": traj.times[j.rows - 1], "e_final": j.e_final, "peak_alpha_error": j.peak_alpha_error,
        "rows": j.rows, "rule": rule})
}

/// A trajectory flown elsewhere (an FMU loop, a notebook), ready for [`VerdictRule::judge`].
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub times: Vec<f64>,
    /// The plant states; beyond the first `n` they are the trim's.
    pub states: Vec<State>,
    pub x_trim: State,
    /// States that count: 5 (rigid) or 11.
    pub n: usize,
}

impl Trajectory {
    /// From `rows` of time and the first n states (n = `x_trim.len()`, 5 or 11; finite trim,
    /// finite times). What `waverider verdict` and the Python package's `judge` read.
    pub fn new(rows: &[&[f64]], x_trim: &[f64]) -> Result<Self, ScenarioError> {
        let xt = Self::check_x_trim(x_trim)?;
        let n = x_trim.len();
        if rows.is_empty() {
            return Err(ScenarioError::EmptyTrajectory);
        }
        let mut times = Vec::with_capacity(rows.len());
        let mut states = Vec::with_capacity(rows.len());
        for (k, r) in rows.iter().enumerate() {
            debug_assert_eq!(r.len(), n + 1);
            if !r[0].is_finite() {
                return Err(ScenarioError::TrajectoryTime { row: k, value: r[0] });
            }
            let mut x = xt;
            x.as_mut_slice()[..n].copy_from_slice(&r[1..=n]);
            times.push(r[0]);
            states.push(x);
        }
        Ok(Trajectory { times, states, x_trim: xt, n })
    }

    /// The trim x* of a trajectory: 5 (rigid) or 11 finite values, as a state (zeros beyond).
    pub fn check_x_trim(x_trim: &[f64]) -> Result<State, ScenarioError> {
        let n = x_trim.len();
        if n != 5 && n != STATE_NAMES.len() {
            return Err(ScenarioError::XTrim(format!("expected 5 (rigid) or 11 values, got {n}")));
        }
        if let Some(v) = x_trim.iter().find(|v| !v.is_finite()) {
            return Err(ScenarioError::XTrim(format!("{v} is not allowed: expected finite values")));
        }
        let mut xt = State::zeros();
        xt.as_mut_slice()[..n].copy_from_slice(x_trim);
        Ok(xt)
    }

    /// The verdict of MODEL.md (S-10.5) against `reference` for the horizon `duration` (> 0),
    /// with the plant's Discard (time, message; no message: a model-domain error in the hold
    /// interval from then) if the run ended at one.
    pub fn judge(
        &self,
        duration: f64,
        reference: Reference,
        discard: Option<(f64, Option<String>)>,
    ) -> Result<(VerdictRule, Judgement), ScenarioError> {
        crate::settings::check_horizon(duration)?;
        // Trajectory::new refuses an empty table: the first and last times exist.
        let (t0, t_final) = (self.times[0], self.times[self.times.len() - 1]);
        if let Some((t, _)) = discard.as_ref().filter(|(t, _)| !(*t >= t0 && *t <= t_final)) {
            return Err(ScenarioError::Invalid {
                arg: Arg::DiscardAt,
                value: *t,
                expected: format!("a time in [{t0}, {t_final}] s (the trajectory's first and last times)").into(),
            });
        }
        let discard = discard.map(|(t, why)| {
            (t, why.unwrap_or_else(|| format!("model domain error in the hold interval from t = {t:.3} s")))
        });
        let rule = VerdictRule::for_reference(reference);
        let j = rule.judge(&self.times, &self.states, &self.x_trim, self.n, discard, duration);
        Ok((rule, j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Times 0..T every h, and states whose v (scale 10 m/s) follows `v(t)`.
    fn run(duration: f64, h: f64, v: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<State>) {
        let n = (duration / h).round() as usize;
        let times: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
        let states = times
            .iter()
            .map(|t| {
                let mut x = State::zeros();
                x[0] = v(*t);
                x
            })
            .collect();
        (times, states)
    }

    /// The checks moved here from the front ends: each kind, and its two spellings.
    #[test]
    fn scenario_errors_by_kind_and_spelling() {
        let mut cfg = SimConfig { step: 0.0, ..SimConfig::default() };
        let e = check_config(&cfg, false).unwrap_err();
        assert_eq!(
            e,
            ScenarioError::Invalid {
                arg: Arg::Step,
                value: 0.0,
                expected: "a communication step in (0, 0.5] s".into()
            }
        );
        assert_eq!(e.message(Spelling::Cli), "--step 0: expected a communication step in (0, 0.5] s");
        assert_eq!(e.message(Spelling::Python), "step 0: expected a communication step in (0, 0.5] s");
        cfg.step = 0.005;
        cfg.first_input_trim = true;
        assert_eq!(check_config(&cfg, false), Err(ScenarioError::FirstInputTrimNeedsJacobi));
        cfg.ordering = super::super::Ordering::Jacobi;
        assert_eq!(check_config(&cfg, false), Ok(()));
        assert_eq!(check_config(&cfg, true), Err(ScenarioError::FirstInputTrimNeedsJacobi));
        // The zero first input (fmpy's SSP convention): Jacobi, a controller, not with trim.
        assert_eq!(
            check_config(&SimConfig { first_input_zero: true, ..cfg }, false),
            Err(ScenarioError::FirstInputZeroNeedsJacobi)
        );
        cfg.first_input_trim = false;
        cfg.first_input_zero = true;
        assert_eq!(check_config(&cfg, false), Ok(()));
        assert_eq!(check_config(&cfg, true), Err(ScenarioError::FirstInputZeroNeedsJacobi));
        let gs = SimConfig { ordering: super::super::Ordering::GaussSeidel, ..cfg };
        assert_eq!(check_config(&gs, false), Err(ScenarioError::FirstInputZeroNeedsJacobi));
        assert_eq!(
            ScenarioError::FirstInputZeroNeedsJacobi.message(Spelling::Python),
            "first_input 'zero' needs ordering 'jacobi' and a controller"
        );
        let e = check_perturbation(&[0.0, 0.0, f64::NAN, 0.0, 0.0]).unwrap_err();
        assert_eq!(e.message(Spelling::Python), "dq0 NaN: expected a finite number");
        let table = vec![(1.0, Input::new(0.3, 0.0)), (0.5, Input::new(0.3, 0.0))];
        let e = Drive::from_options(None, Some(table)).unwrap_err();
        assert_eq!(
            e.message(Spelling::Cli),
            "--inputs row 2: time 0.5 is before the previous row's 1; times must not decrease"
        );
        let lqr = Some((Params::default(), Weights::default()));
        assert_eq!(Drive::from_options(lqr, Some(vec![])), Err(ScenarioError::InputsNeedNoController));
        // A start outside the atmosphere (90 km) is bad input, refused with the run settings'
        // altitude range before any trim (issue 21; before, a Start error).
        let s = Scenario { altitude: 90000.0, ..Scenario::nominal(true, None) };
        match s.setup() {
            Err(ScenarioError::Invalid { arg: Arg::Altitude, value: 90000.0, .. }) => {}
            other => panic!("{other:?}"),
        }
        let e = Trajectory::new(&[&[f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0]], &[0.0; 5]).unwrap_err();
        assert_eq!(e, ScenarioError::TrajectoryTime { row: 0, value: f64::INFINITY });
        assert_eq!(
            Trajectory::check_x_trim(&[0.0; 4]).unwrap_err().message(Spelling::Python),
            "x_trim: expected 5 (rigid) or 11 values, got 4"
        );
    }

    /// A slow constant drift settles nowhere: the settle reference does not call it converged,
    /// although it moves only 0.05 of the scale per window. The same run settling
    /// exponentially (τ = 4 s) has.
    #[test]
    fn drift_is_not_settled() {
        let rule = VerdictRule::for_reference(Reference::Settle);
        let xt = State::zeros();
        let (t, x) = run(30.0, 0.005, |t| 0.1 * t);
        assert_eq!(rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Bounded);
        // A drift that slows down, but not enough to stop within 0.1 of the scale.
        let (t, x) = run(30.0, 0.005, |t| 20.0 * (1.0 - (-t / 60.0f64).exp()));
        assert_eq!(rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Bounded);
        let (t, x) = run(30.0, 0.005, |t| 37.0 + 10.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Converged);
        // The trim reference calls that one bounded: it settled 3.7 scales away from the trim.
        let trim_rule = VerdictRule::for_reference(Reference::Trim);
        assert_eq!(trim_rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Bounded);
    }

    /// MODEL.md (S-10.5): converged needs e(T) ≤ 0.1 and a falling peak; a run that stopped
    /// before the horizon is bounded unless it diverged.
    #[test]
    fn trim_rule_edges() {
        let rule = VerdictRule::for_reference(Reference::Trim);
        let xt = State::zeros();
        let (t, x) = run(30.0, 0.01, |t| 5.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 30.0), Verdict::Converged);
        assert_eq!(rule.verdict(&t, &x, &xt, 11, true, 30.0), Verdict::Diverged);
        assert_eq!(rule.verdict(&t[..2000], &x[..2000], &xt, 11, false, 30.0), Verdict::Bounded);
        let (t, x) = run(30.0, 0.01, |t| 1.0 + 5.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 30.0), Verdict::Bounded);
        let (t, x) = run(30.0, 0.01, |t| 1e-2 * t);
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 30.0), Verdict::Bounded);
        // Shorter than one window: no early window to compare with.
        let (t, x) = run(4.0, 0.01, |t| 5.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 4.0), Verdict::Bounded);
        assert_eq!(
            VerdictRule::for_reference(Reference::Settle).verdict(&t, &x, &xt, 11, false, 4.0),
            Verdict::Bounded
        );
    }

    /// The first of a threshold crossing and a Discard is the divergence; rows after it do not
    /// count; a non-finite state diverges there.
    #[test]
    fn judge_takes_the_first_divergence() {
        let rule = VerdictRule::for_reference(Reference::Trim);
        let xt = State::zeros();
        let (t, mut x) = run(30.0, 0.01, |_| 0.0);
        x[1000][1] = 0.3; // t = 10 s
        let j = rule.judge(&t, &x, &xt, 11, None, 30.0);
        assert_eq!((j.verdict, j.diverged_at, j.rows), (Verdict::Diverged, Some(10.0), 1001));
        assert!(j.reason.unwrap().contains("alpha"));
        assert_eq!(j.peak_alpha_error, 0.3);
        let j = rule.judge(&t, &x, &xt, 11, Some((5.0, "discard".into())), 30.0);
        assert_eq!((j.diverged_at, j.reason.as_deref(), j.rows), (Some(5.0), Some("discard"), 501));
        assert_eq!(j.peak_alpha_error, 0.0, "the crossing after the discard does not count");
        let j = rule.judge(&t, &x, &xt, 11, Some((20.0, "discard".into())), 30.0);
        assert_eq!(j.diverged_at, Some(10.0));
        x[1000][1] = 0.0;
        x[2000][9] = f64::NAN;
        let j = rule.judge(&t, &x, &xt, 11, None, 30.0);
        assert_eq!((j.verdict, j.diverged_at), (Verdict::Diverged, Some(20.0)));
        assert!(j.e_final.is_nan());
        x[2000][9] = 0.0;
        let j = rule.judge(&t, &x, &xt, 11, None, 30.0);
        assert_eq!(
            (j.verdict, j.diverged_at, j.rows),
            (Verdict::Bounded, None, 3001),
            "at rest on the trim: no falling peak"
        );
        assert_eq!(
            VerdictRule::for_reference(Reference::Settle).judge(&t, &x, &xt, 11, None, 30.0).verdict,
            Verdict::Converged
        );
    }

    #[test]
    fn thresholds() {
        let rule = VerdictRule::for_reference(Reference::Trim);
        let xt = State::zeros();
        let mut x = State::zeros();
        x[1] = 0.2;
        assert_eq!(rule.threshold_crossed(&x, &xt, 11), None);
        x[1] = 0.2001;
        assert!(rule.threshold_crossed(&x, &xt, 11).unwrap().contains("alpha"));
        x[1] = f64::NAN;
        assert!(rule.threshold_crossed(&x, &xt, 11).is_some(), "a NaN state has crossed");
        x[1] = 0.0;
        x[7] = f64::INFINITY;
        assert!(rule.threshold_crossed(&x, &xt, 11).unwrap().contains("eta2 = inf is not finite"));
        assert_eq!(rule.threshold_crossed(&x, &xt, 5), None, "only the first n states count");
        x[7] = 0.0;
        x[2] = -2.5;
        assert!(rule.threshold_crossed(&x, &xt, 11).unwrap().contains("|q|"));
    }
}
