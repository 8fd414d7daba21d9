//! The run settings and their one `validate()` (issue 21; STYLE.md §6 and §8).
//!
//! A run is: the plant model (rigid or flexible, the parameter overrides), the flight condition,
//! the start perturbation, the controller with its weights (the integral weights only with
//! integral action), the command and its shaping (tracking runs only), the communication step,
//! the horizon, the integrator tolerance, the ordering and the first input. [`RunSettings`]
//! holds what a face (the CLI's flags, the Python keywords, a campaign spec) was given, each
//! setting an `Option` (or a flag) so that validate knows what was given explicitly;
//! [`RunSettings::validate`] fills in the defaults and returns a [`Validated`] run, or refuses
//! with a [`ScenarioError`] that names the setting ([`Arg`], spelled for the face by
//! [`Spelling`]), the value and what is allowed.
//!
//! The ranges below are the only ranges of run settings in the code base: the FMU slaves'
//! SetReal checks call [`check_mach`], [`check_altitude`], [`check_tolerance`], and the FMU
//! model descriptions' `min`/`max` are tested equal to these constants (tests/settings.rs).
//!
//! * Mach: finite, > [`MACH_MIN`] (the model is supersonic throughout).
//! * Altitude: [`ALTITUDE`], the US 1976 atmosphere's range (its own [`ALTITUDE_MAX`]).
//! * Tolerance: [`TOLERANCE`] = [1e-14, 1e-3]. Until issue 21 the CLI accepted (0, 1e-2) and the
//!   plant FMU [1e-14, 1e-3]; the FMU's range is kept. Below 1e-14 the requested local error,
//!   relative to the per-state scale (10 m/s for v ≈ 2400 m/s), is below the rounding of the
//!   states themselves (240 · 2.2e-16 ≈ 5e-14 in scale units): the error control can only
//!   shrink the step until it underflows (1e-300 "diverged at 0.0"). Above 1e-3 the error per
//!   step is no longer small against the verdict's e_final = 0.1 (a 30 s run has 6000 steps).
//! * Step: (0, [`STEP_MAX`]] s, at least ten communication points per verdict window (w = 5 s):
//!   a sampled-data loop held for longer is not the paper's loop, and its verdict compares
//!   windows of one or two points (a campaign's `step = 29.0`).
//! * Horizon: > 0 s and at most [`MAX_STEPS`] communication steps.
//! * Perturbation: finite numbers.
//! * Shaping rates and integral weights: finite and > 0; LQR weights: [`Weights::validate`].
//!
//! This module owns no physics and no integration: it builds the `sim` scenarios.

use crate::analysis::schedule::{default_grid, parse_range};
use crate::analysis::{IntegralWeights, Weights};
use crate::model::atmosphere::ALTITUDE_MAX;
use crate::model::{Input, Params};
use crate::sim::command::{Segment, Shaping, parse_segments};
use crate::sim::scenario::{
    DESIGN_ALTITUDE, DESIGN_MACH, Drive, NOMINAL_PERTURBATION, PERTURBATION_NAMES, Scenario, ScenarioError, VerdictRule,
};
use crate::sim::tracking::{LawSpec, OUTPUT_LIMITS, TrackingScenario};
use crate::sim::{IntegratorSettings, Ordering, SimConfig};
use std::ops::RangeInclusive;

/// The Mach number must be above this (exclusive).
pub const MACH_MIN: f64 = 1.0;
/// The altitude range [m]: the US 1976 atmosphere's.
pub const ALTITUDE: RangeInclusive<f64> = 0.0..=ALTITUDE_MAX;
/// The integrator tolerance range (relative to the per-state scale), see the module doc.
pub const TOLERANCE: RangeInclusive<f64> = 1e-14..=1e-3;
/// The largest communication step [s]: a tenth of the verdict's window.
pub const STEP_MAX: f64 = VerdictRule::for_reference(crate::sim::Reference::Trim).window / 10.0;
/// The most communication steps of a horizon.
pub const MAX_STEPS: f64 = 1e8;

/// The names of the LQR weights, in [`Weights`]' order (`--q-v`, `q_v`, the LQR FMUs' names).
pub const WEIGHT_NAMES: [&str; 8] = ["q_v", "q_alpha", "q_q", "q_h", "q_theta", "q_eta", "r_phi", "r_delta_e"];

/// A run setting (and the verdict's arguments), as the faces name it ([`Spelling`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arg {
    Mach,
    Altitude,
    /// `--rigid` (Python: `model="rigid"`).
    Rigid,
    /// `--flexible` (Python: `model="flexible"`).
    Flexible,
    Plant,
    Controller,
    /// `lqr --design`.
    Design,
    /// `lqr --integral`.
    Integral,
    /// `--set design_model=...` (Python: `design_model`).
    DesignModel,
    /// One of [`WEIGHT_NAMES`].
    Weight(usize),
    QIntV,
    QIntH,
    Step,
    Duration,
    Tolerance,
    Ordering,
    FirstInput,
    /// One of [`PERTURBATION_NAMES`].
    Perturbation(usize),
    Inputs,
    Command,
    CommandFile,
    RateV,
    RateH,
    GridMach,
    GridAltitude,
    XTrim,
    DiscardAt,
}

/// How a face spells an [`Arg`] in its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spelling {
    /// `--step`, `--first-input trim`.
    Cli,
    /// `step`, `first_input 'trim'` (the CLI's message without its `--`).
    Python,
    /// The FMUs' variable names (`mach0`, `h0`, `tolerance`).
    Fmu,
}

impl Arg {
    /// The CLI's name without its `--` (words joined by `-`).
    fn base(self) -> &'static str {
        match self {
            Arg::Mach => "mach",
            Arg::Altitude => "altitude",
            Arg::Rigid => "rigid",
            Arg::Flexible => "flexible",
            Arg::Plant => "plant",
            Arg::Controller => "controller",
            Arg::Design => "design",
            Arg::Integral => "integral",
            Arg::DesignModel => "design-model",
            Arg::Weight(i) => ["q-v", "q-alpha", "q-q", "q-h", "q-theta", "q-eta", "r-phi", "r-delta-e"][i],
            Arg::QIntV => "q-int-v",
            Arg::QIntH => "q-int-h",
            Arg::Step => "step",
            Arg::Duration => "duration",
            Arg::Tolerance => "tolerance",
            Arg::Ordering => "ordering",
            Arg::FirstInput => "first-input",
            Arg::Perturbation(i) => PERTURBATION_NAMES[i],
            Arg::Inputs => "inputs",
            Arg::Command => "command",
            Arg::CommandFile => "command-file",
            Arg::RateV => "rate-v",
            Arg::RateH => "rate-h",
            Arg::GridMach => "grid-mach",
            Arg::GridAltitude => "grid-altitude",
            Arg::XTrim => "x-trim",
            Arg::DiscardAt => "discard-at",
        }
    }

    pub fn name(self, s: Spelling) -> String {
        match (s, self) {
            (Spelling::Cli, Arg::DesignModel) => "--set design_model".into(),
            (Spelling::Cli, a) => format!("--{}", a.base()),
            (Spelling::Fmu, Arg::Mach) => "mach0".into(),
            (Spelling::Fmu, Arg::Altitude) => "h0".into(),
            (_, a) => a.base().replace('-', "_"),
        }
    }
}

/// Which runs a setting applies to (the refusal of one given elsewhere).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Applies {
    /// A controller (not `none`): the LQR weights.
    Controller,
    /// A tracking run: an lqi-* controller.
    Tracking,
    /// The scheduled LQI only.
    Scheduled,
    /// Integral action: `lqr --integral` or an lqi-* controller.
    Integral,
    /// `simulate` only (Python: `waverider.simulate`).
    Simulate,
    /// `lqr` only.
    Lqr,
}

impl Applies {
    pub(crate) fn text(self, s: Spelling) -> &'static str {
        let cli = s == Spelling::Cli;
        match self {
            Applies::Controller if cli => "applies with a controller only (--controller other than none)",
            Applies::Controller => "applies with a controller only (controller other than 'none')",
            Applies::Tracking if cli => {
                "applies to a tracking run only (--controller lqi-rigid, lqi-flexible or lqi-scheduled)"
            }
            Applies::Tracking => {
                "applies to a tracking run only (controller 'lqi-rigid', 'lqi-flexible' or 'lqi-scheduled')"
            }
            Applies::Scheduled if cli => "applies to --controller lqi-scheduled only",
            Applies::Scheduled => "applies to controller 'lqi-scheduled' only",
            Applies::Integral if cli => {
                "applies with integral action only (lqr --integral, or simulate with an lqi-* controller)"
            }
            Applies::Integral => "applies with integral action only (integral=True, or an lqi-* controller)",
            Applies::Simulate => "applies to simulate only",
            Applies::Lqr => "applies to lqr only",
        }
    }
}

/// A model choice: `--plant`, `--design`, `--rigid`/`--flexible`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    Rigid,
    Flexible,
}

impl Model {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "rigid" => Some(Model::Rigid),
            "flexible" => Some(Model::Flexible),
            _ => None,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Model::Rigid => "rigid",
            Model::Flexible => "flexible",
        }
    }
}

/// `--controller`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    Rigid,
    Flexible,
    LqiRigid,
    LqiFlexible,
    LqiScheduled,
    None,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::Rigid,
        ControllerKind::Flexible,
        ControllerKind::LqiRigid,
        ControllerKind::LqiFlexible,
        ControllerKind::LqiScheduled,
        ControllerKind::None,
    ];
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.as_str() == s)
    }
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerKind::Rigid => "rigid",
            ControllerKind::Flexible => "flexible",
            ControllerKind::LqiRigid => "lqi-rigid",
            ControllerKind::LqiFlexible => "lqi-flexible",
            ControllerKind::LqiScheduled => "lqi-scheduled",
            ControllerKind::None => "none",
        }
    }
    pub fn is_lqi(self) -> bool {
        matches!(self, ControllerKind::LqiRigid | ControllerKind::LqiFlexible | ControllerKind::LqiScheduled)
    }
}

/// `--first-input`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FirstInput {
    State,
    Trim,
    Zero,
}

impl FirstInput {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "state" => Some(FirstInput::State),
            "trim" => Some(FirstInput::Trim),
            "zero" => Some(FirstInput::Zero),
            _ => None,
        }
    }
}

/// What a run is to do: which settings apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// Fly the closed loop (`simulate`).
    Simulate,
    /// Design the LQR or LQI (`lqr`).
    Lqr,
    /// The model at the flight condition only (`trim`, `linearize`, `modes`).
    Condition,
}

/// The settings of a run as given by a face; `None` (or `false`) is "not given".
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSettings {
    pub mach: Option<f64>,
    pub altitude: Option<f64>,
    /// `--rigid` / `--flexible`: the model of every model choice of the command (simulate: the
    /// plant and the controller's design model; lqr: the design model); refused together with
    /// an explicit `--plant`, `--controller` or `--design` (ambiguous).
    pub model: Option<Model>,
    /// The model parameters with the overrides (`--set`) applied; `modes` as given (a rigid
    /// choice sets it to 0).
    pub params: Params,
    pub design_model: Option<Model>,
    pub plant: Option<Model>,
    pub controller: Option<ControllerKind>,
    pub design: Option<Model>,
    pub integral: bool,
    /// The LQR weights in [`WEIGHT_NAMES`] order.
    pub weights: [Option<f64>; 8],
    pub q_int_v: Option<f64>,
    pub q_int_h: Option<f64>,
    pub step: Option<f64>,
    pub duration: Option<f64>,
    pub tolerance: Option<f64>,
    pub ordering: Option<Ordering>,
    pub first_input: Option<FirstInput>,
    pub perturbation: [Option<f64>; 5],
    pub inputs: Option<Vec<(f64, Input)>>,
    /// `--command T:V:H[,...]` as given.
    pub command: Option<String>,
    /// `--command-file`: its name and its rows (time, v, h) as read.
    pub command_file: Option<(String, Vec<Segment>)>,
    pub rate_v: Option<f64>,
    pub rate_h: Option<f64>,
    /// `--grid-mach A:B:STEP` as given.
    pub grid_mach: Option<String>,
    pub grid_altitude: Option<String>,
}

/// A validated run.
#[derive(Debug, Clone, PartialEq)]
pub enum Validated {
    /// A regulator (LQR) or open-loop run.
    Regulate { scenario: Scenario, config: SimConfig },
    /// A tracking run (an lqi-* controller).
    Track { scenario: Box<TrackingScenario>, config: SimConfig, controller: ControllerKind },
    /// An LQR (`integral: None`) or LQI design.
    Lqr { design: Params, mach: f64, altitude: f64, weights: Weights, integral: Option<IntegralWeights> },
    /// A flight condition and a model.
    Condition { params: Params, mach: f64, altitude: f64 },
}

fn invalid(arg: Arg, value: f64, expected: &'static str) -> ScenarioError {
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

/// The range of a weight: an LQR state weight ([`Arg::Weight`] 0..6) finite and >= 0, an input
/// weight (6, 7) and an integral weight ([`Arg::QIntV`], [`Arg::QIntH`]) finite and > 0 (a zero
/// integral weight leaves an integrator undetectable in the cost). `Err` holds what is allowed.
/// [`Weights::validate`] and [`IntegralWeights::validate`] (the FMUs' checks) use it too.
pub fn weight_range(arg: Arg, v: f64) -> Result<(), &'static str> {
    let (ok, allowed) = match arg {
        Arg::Weight(i) if i < 6 => (v >= 0.0, "a finite number >= 0"),
        _ => (v > 0.0, "a finite number > 0"),
    };
    if v.is_finite() && ok { Ok(()) } else { Err(allowed) }
}

/// A command shaping rate (`arg`: [`Arg::RateV`] or [`Arg::RateH`]): finite and > 0.
pub fn check_rate(arg: Arg, v: f64) -> Result<f64, ScenarioError> {
    check_positive(arg, v, "a finite rate > 0 (m/s2 for rate_v, m/s for rate_h)")
}

/// A positive finite number (shaping rates, integral weights).
fn check_positive(arg: Arg, v: f64, expected: &'static str) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(invalid(arg, v, expected)) }
}

/// A value as the messages show it: Rust's shortest round-trip form, in exponent notation below
/// 1e-4 and from 1e16 on (`1e-300`, not three hundred zeros).
pub fn value_text(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e16).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

fn text(v: f64) -> String {
    value_text(v)
}

impl RunSettings {
    /// The settings given (the weights, perturbations and the rest), each with its value as text.
    fn given(&self) -> Vec<(Arg, String)> {
        let mut g: Vec<(Arg, String)> = vec![];
        let mut f = |a: Arg, v: Option<String>| {
            if let Some(v) = v {
                g.push((a, v));
            }
        };
        f(Arg::Plant, self.plant.map(|m| m.as_str().into()));
        f(Arg::Controller, self.controller.map(|c| c.as_str().into()));
        f(Arg::Design, self.design.map(|m| m.as_str().into()));
        f(Arg::Integral, self.integral.then(|| "true".into()));
        f(Arg::DesignModel, self.design_model.map(|m| m.as_str().into()));
        for (i, w) in self.weights.iter().enumerate() {
            f(Arg::Weight(i), w.map(text));
        }
        f(Arg::QIntV, self.q_int_v.map(text));
        f(Arg::QIntH, self.q_int_h.map(text));
        f(Arg::Step, self.step.map(text));
        f(Arg::Duration, self.duration.map(text));
        f(Arg::Tolerance, self.tolerance.map(text));
        f(Arg::Ordering, self.ordering.map(|o| o.as_str().into()));
        f(
            Arg::FirstInput,
            self.first_input.map(|i| {
                match i {
                    FirstInput::State => "state",
                    FirstInput::Trim => "trim",
                    FirstInput::Zero => "zero",
                }
                .into()
            }),
        );
        for (i, p) in self.perturbation.iter().enumerate() {
            f(Arg::Perturbation(i), p.map(text));
        }
        f(Arg::Inputs, self.inputs.as_ref().map(|r| format!("({} rows)", r.len())));
        f(Arg::Command, self.command.clone());
        f(Arg::CommandFile, self.command_file.as_ref().map(|c| c.0.clone()));
        f(Arg::RateV, self.rate_v.map(text));
        f(Arg::RateH, self.rate_h.map(text));
        f(Arg::GridMach, self.grid_mach.clone());
        f(Arg::GridAltitude, self.grid_altitude.clone());
        g
    }

    /// Refuse the first given setting for which `applies` is false.
    fn refuse_unless(&self, applies: impl Fn(Arg) -> Option<Applies>) -> Result<(), ScenarioError> {
        for (arg, value) in self.given() {
            if let Some(where_) = applies(arg) {
                return Err(ScenarioError::NotApplicable { arg, value, applies: where_ });
            }
        }
        Ok(())
    }

    /// `model` (--rigid/--flexible) together with an explicit model choice is ambiguous.
    fn model_or(&self, explicit: &[(Arg, bool)]) -> Result<(), ScenarioError> {
        if let Some(m) = self.model {
            if let Some((arg, _)) = explicit.iter().find(|(_, given)| *given) {
                let given = if m == Model::Rigid { Arg::Rigid } else { Arg::Flexible };
                return Err(ScenarioError::Ambiguous { given, with: *arg });
            }
        }
        Ok(())
    }

    fn params_for(&self, model: Model) -> Params {
        let mut p = self.params.clone();
        if model == Model::Rigid {
            p.modes = 0;
        }
        p
    }

    fn lqr_weights(&self) -> Result<Weights, ScenarioError> {
        let d = Weights::default();
        let w = &self.weights;
        let weights = Weights {
            q_v: w[0].unwrap_or(d.q_v),
            q_alpha: w[1].unwrap_or(d.q_alpha),
            q_q: w[2].unwrap_or(d.q_q),
            q_h: w[3].unwrap_or(d.q_h),
            q_theta: w[4].unwrap_or(d.q_theta),
            q_eta: w[5].unwrap_or(d.q_eta),
            r_phi: w[6].unwrap_or(d.r_phi),
            r_delta_e: w[7].unwrap_or(d.r_delta_e),
        };
        let values = [
            weights.q_v,
            weights.q_alpha,
            weights.q_q,
            weights.q_h,
            weights.q_theta,
            weights.q_eta,
            weights.r_phi,
            weights.r_delta_e,
        ];
        for (i, v) in values.into_iter().enumerate() {
            weight_range(Arg::Weight(i), v).map_err(|expected| invalid(Arg::Weight(i), v, expected))?;
        }
        Ok(weights)
    }

    fn integral_weights(&self) -> Result<IntegralWeights, ScenarioError> {
        let d = IntegralWeights::default();
        let (q_int_v, q_int_h) = (self.q_int_v.unwrap_or(d.q_int_v), self.q_int_h.unwrap_or(d.q_int_h));
        weight_range(Arg::QIntV, q_int_v).map_err(|e| invalid(Arg::QIntV, q_int_v, e))?;
        weight_range(Arg::QIntH, q_int_h).map_err(|e| invalid(Arg::QIntH, q_int_h, e))?;
        Ok(IntegralWeights { q_int_v, q_int_h })
    }

    fn grid(&self, arg: Arg, given: &Option<String>, default: Vec<f64>) -> Result<Vec<f64>, ScenarioError> {
        let Some(s) = given else { return Ok(default) };
        let values = parse_range(s).map_err(|e| ScenarioError::Text { arg, message: e })?;
        for &v in &values {
            let checked = if arg == Arg::GridMach { check_mach(v) } else { check_altitude(v) };
            checked.map_err(|_| ScenarioError::Text {
                arg,
                message: format!(
                    "'{s}': {v} is not allowed: expected {}",
                    if arg == Arg::GridMach { "Mach numbers > 1" } else { "altitudes in [0, 85999] m" }
                ),
            })?;
        }
        Ok(values)
    }

    /// Check every setting's range and that each given setting applies to the run, fill in the
    /// defaults and build the run.
    pub fn validate(&self, purpose: Purpose) -> Result<Validated, ScenarioError> {
        let mach = self.mach.unwrap_or(DESIGN_MACH);
        let altitude = self.altitude.unwrap_or(DESIGN_ALTITUDE);
        check_condition(mach, altitude)?;
        match purpose {
            Purpose::Condition => {
                self.refuse_unless(|a| {
                    Some(match a {
                        Arg::Design | Arg::Integral => Applies::Lqr,
                        Arg::DesignModel => Applies::Scheduled,
                        _ => Applies::Simulate,
                    })
                })?;
                Ok(Validated::Condition {
                    params: self.params_for(self.model.unwrap_or(Model::Flexible)),
                    mach,
                    altitude,
                })
            }
            Purpose::Lqr => self.validate_lqr(mach, altitude),
            Purpose::Simulate => self.validate_simulate(mach, altitude),
        }
    }

    fn validate_lqr(&self, mach: f64, altitude: f64) -> Result<Validated, ScenarioError> {
        self.refuse_unless(|a| match a {
            Arg::Design | Arg::Integral | Arg::Weight(_) => None,
            Arg::QIntV | Arg::QIntH if self.integral => None,
            Arg::QIntV | Arg::QIntH => Some(Applies::Integral),
            Arg::DesignModel => Some(Applies::Scheduled),
            _ => Some(Applies::Simulate),
        })?;
        self.model_or(&[(Arg::Design, self.design.is_some())])?;
        let design = self.design.or(self.model).unwrap_or(Model::Flexible);
        let weights = self.lqr_weights()?;
        let integral = if self.integral { Some(self.integral_weights()?) } else { None };
        Ok(Validated::Lqr { design: self.params_for(design), mach, altitude, weights, integral })
    }

    fn validate_simulate(&self, mach: f64, altitude: f64) -> Result<Validated, ScenarioError> {
        self.model_or(&[(Arg::Plant, self.plant.is_some()), (Arg::Controller, self.controller.is_some())])?;
        let plant_model = self.plant.or(self.model).unwrap_or(Model::Flexible);
        let controller = self.controller.unwrap_or(match self.model {
            Some(Model::Rigid) => ControllerKind::Rigid,
            _ => ControllerKind::Flexible,
        });
        let lqi = controller.is_lqi();
        let scheduled = controller == ControllerKind::LqiScheduled;
        let open_loop = controller == ControllerKind::None;
        self.refuse_unless(|a| match a {
            Arg::Design | Arg::Integral => Some(Applies::Lqr),
            Arg::Weight(_) if open_loop => Some(Applies::Controller),
            Arg::QIntV | Arg::QIntH if !lqi => Some(Applies::Integral),
            Arg::Command | Arg::CommandFile | Arg::RateV | Arg::RateH if !lqi => Some(Applies::Tracking),
            Arg::GridMach | Arg::GridAltitude | Arg::DesignModel if !scheduled => Some(Applies::Scheduled),
            _ => None,
        })?;
        if self.inputs.is_some() && !open_loop {
            return Err(ScenarioError::InputsNeedNoController);
        }
        let first = self.first_input.unwrap_or(FirstInput::State);
        let config = SimConfig {
            step: self.step.unwrap_or(SimConfig::default().step),
            duration: self.duration.unwrap_or(SimConfig::default().duration),
            ordering: self.ordering.unwrap_or(Ordering::GaussSeidel),
            integrator: IntegratorSettings {
                tolerance: self.tolerance.unwrap_or(IntegratorSettings::default().tolerance),
                ..Default::default()
            },
            stop_on_divergence: true,
            first_input_trim: first == FirstInput::Trim,
            first_input_zero: first == FirstInput::Zero,
        };
        check_config(&config, open_loop)?;
        let tracking = self.command.is_some() || self.command_file.is_some();
        let mut perturbation = if tracking { [0.0; 5] } else { NOMINAL_PERTURBATION };
        for (i, v) in self.perturbation.iter().enumerate() {
            if let Some(v) = v {
                perturbation[i] = *v;
            }
        }
        check_perturbation(&perturbation)?;
        let plant = self.params_for(plant_model);
        if lqi {
            let design_model = match controller {
                ControllerKind::LqiRigid => Model::Rigid,
                ControllerKind::LqiFlexible => Model::Flexible,
                _ => self.design_model.unwrap_or(Model::Flexible),
            };
            let law = if scheduled {
                let (dm, dh) = default_grid();
                LawSpec::Scheduled {
                    machs: self.grid(Arg::GridMach, &self.grid_mach, dm)?,
                    altitudes: self.grid(Arg::GridAltitude, &self.grid_altitude, dh)?,
                }
            } else {
                LawSpec::Single
            };
            let d = Shaping::default();
            let shaping = Shaping {
                rate_v: check_rate(Arg::RateV, self.rate_v.unwrap_or(d.rate_v))?,
                rate_h: check_rate(Arg::RateH, self.rate_h.unwrap_or(d.rate_h))?,
            };
            let profile = match (&self.command, &self.command_file) {
                (Some(_), Some(_)) => {
                    return Err(ScenarioError::Ambiguous { given: Arg::Command, with: Arg::CommandFile });
                }
                (Some(s), None) => {
                    parse_segments(s).map_err(|message| ScenarioError::Text { arg: Arg::Command, message })?
                }
                (None, Some((_, rows))) => rows.clone(),
                (None, None) => vec![],
            };
            let scenario = TrackingScenario {
                plant,
                design: self.params_for(design_model),
                law,
                weights: self.lqr_weights()?,
                integral: self.integral_weights()?,
                limits: OUTPUT_LIMITS,
                mach,
                altitude,
                perturbation,
                profile,
                shaping,
            };
            return Ok(Validated::Track { scenario: Box::new(scenario), config, controller });
        }
        let lqr = match controller {
            ControllerKind::Rigid => Some((self.params_for(Model::Rigid), self.lqr_weights()?)),
            ControllerKind::Flexible => Some((self.params_for(Model::Flexible), self.lqr_weights()?)),
            _ => None,
        };
        let drive = Drive::from_options(lqr, self.inputs.clone())?;
        Ok(Validated::Regulate { scenario: Scenario { plant, drive, mach, altitude, perturbation }, config })
    }
}

/// One run setting as the README's table lists it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SettingInfo {
    pub arg: Arg,
    /// The CLI's value placeholder (`""` for a flag).
    pub value: &'static str,
    pub range: &'static str,
    pub default: &'static str,
    pub applies: &'static str,
}

/// The settings of `simulate` (CLI) and `waverider.simulate` (Python), in the README's order:
/// the one list the README's table is generated from and tested against (tests/settings.rs).
pub const SIMULATE_SETTINGS: &[SettingInfo] = &[
    SettingInfo { arg: Arg::Mach, value: "M", range: "finite, > 1", default: "8", applies: "all" },
    SettingInfo { arg: Arg::Altitude, value: "H", range: "[0, 85999] m (US 1976)", default: "26000", applies: "all" },
    SettingInfo { arg: Arg::Plant, value: "rigid\\|flexible", range: "", default: "flexible", applies: "all" },
    SettingInfo {
        arg: Arg::Controller,
        value: "NAME",
        range: "rigid, flexible, lqi-rigid, lqi-flexible, lqi-scheduled, none",
        default: "flexible",
        applies: "all",
    },
    SettingInfo { arg: Arg::Step, value: "H_S", range: "(0, 0.5] s", default: "0.005", applies: "all" },
    SettingInfo { arg: Arg::Duration, value: "T", range: "> 0 s, at most 1e8 steps", default: "30", applies: "all" },
    SettingInfo { arg: Arg::Tolerance, value: "TOL", range: "[1e-14, 1e-3]", default: "1e-8", applies: "all" },
    SettingInfo {
        arg: Arg::Ordering,
        value: "gauss-seidel\\|jacobi",
        range: "",
        default: "gauss-seidel",
        applies: "all",
    },
    SettingInfo {
        arg: Arg::FirstInput,
        value: "state\\|trim\\|zero",
        range: "trim, zero: Jacobi only",
        default: "state",
        applies: "a controller",
    },
    SettingInfo { arg: Arg::Perturbation(0), value: "V", range: "finite", default: "10 (0 tracking)", applies: "all" },
    SettingInfo {
        arg: Arg::Perturbation(1),
        value: "V",
        range: "finite",
        default: "0.01 (0 tracking)",
        applies: "all",
    },
    SettingInfo { arg: Arg::Perturbation(2), value: "V", range: "finite", default: "0", applies: "all" },
    SettingInfo { arg: Arg::Perturbation(3), value: "V", range: "finite", default: "0", applies: "all" },
    SettingInfo { arg: Arg::Perturbation(4), value: "V", range: "finite", default: "0", applies: "all" },
    SettingInfo {
        arg: Arg::Inputs,
        value: "FILE",
        range: "time,phi,delta_e rows",
        default: "",
        applies: "controller none",
    },
    SettingInfo {
        arg: Arg::Weight(0),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(1),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(2),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(3),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(4),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(5),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(6),
        value: "W",
        range: "> 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(7),
        value: "W",
        range: "> 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo { arg: Arg::QIntV, value: "W", range: "> 0", default: "1e-4", applies: "lqi-*" },
    SettingInfo { arg: Arg::QIntH, value: "W", range: "> 0", default: "1e-6", applies: "lqi-*" },
    SettingInfo {
        arg: Arg::Command,
        value: "T:V:H,...",
        range: "time >= 0, v > 0, h in US 1976",
        default: "hold the trim",
        applies: "lqi-*",
    },
    SettingInfo { arg: Arg::CommandFile, value: "FILE", range: "CSV time,v,h", default: "", applies: "lqi-*" },
    SettingInfo { arg: Arg::RateV, value: "R", range: "> 0 m/s2", default: "2", applies: "lqi-*" },
    SettingInfo { arg: Arg::RateH, value: "R", range: "> 0 m/s", default: "20", applies: "lqi-*" },
    SettingInfo {
        arg: Arg::GridMach,
        value: "A:B:STEP",
        range: "Mach > 1",
        default: "7:9:0.5",
        applies: "lqi-scheduled",
    },
    SettingInfo {
        arg: Arg::GridAltitude,
        value: "A:B:STEP",
        range: "[0, 85999] m",
        default: "24000:30000:1000",
        applies: "lqi-scheduled",
    },
    SettingInfo {
        arg: Arg::DesignModel,
        value: "rigid\\|flexible",
        range: "",
        default: "flexible",
        applies: "lqi-scheduled",
    },
];

/// The README's table of [`SIMULATE_SETTINGS`] (Markdown).
pub fn settings_table() -> String {
    let mut t = String::from("| CLI flag | Python keyword | range | default | applies to |\n|---|---|---|---|---|\n");
    for s in SIMULATE_SETTINGS {
        let flag = s.arg.name(Spelling::Cli);
        let flag = if s.arg == Arg::DesignModel {
            format!("`--set design_model={}`", s.value)
        } else {
            format!("`{flag} {}`", s.value)
        };
        t.push_str(&format!(
            "| {flag} | `{}` | {} | {} | {} |\n",
            s.arg.name(Spelling::Python),
            s.range,
            s.default,
            s.applies
        ));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_spellings() {
        assert!(check_tolerance(1e-300).is_err() && check_tolerance(1e-14).is_ok() && check_tolerance(1e-3).is_ok());
        assert_eq!(
            check_tolerance(1e-2).unwrap_err().message(Spelling::Cli),
            "--tolerance 0.01: expected a number in [1e-14, 1e-3]"
        );
        assert_eq!(
            check_altitude(90000.0).unwrap_err().message(Spelling::Fmu),
            "h0 = 90000 is not allowed: expected an altitude in [0, 85999] m (the US 1976 atmosphere)"
        );
        assert!(check_altitude(ALTITUDE_MAX).is_ok() && check_altitude(-1.0).is_err());
        assert_eq!(STEP_MAX, 0.5);
    }

    /// The table's defaults are the library's.
    #[test]
    fn listed_defaults_are_the_defaults() {
        let cfg = SimConfig::default();
        let (shaping, iw) = (Shaping::default(), IntegralWeights::default());
        let want = [
            (Arg::Mach, DESIGN_MACH),
            (Arg::Altitude, DESIGN_ALTITUDE),
            (Arg::Step, cfg.step),
            (Arg::Duration, cfg.duration),
            (Arg::Tolerance, cfg.integrator.tolerance),
            (Arg::RateV, shaping.rate_v),
            (Arg::RateH, shaping.rate_h),
            (Arg::QIntV, iw.q_int_v),
            (Arg::QIntH, iw.q_int_h),
            (Arg::Perturbation(2), 0.0),
        ];
        for (arg, v) in want {
            let s = SIMULATE_SETTINGS.iter().find(|s| s.arg == arg).unwrap();
            assert_eq!(s.default.parse::<f64>().unwrap(), v, "{arg:?}");
        }
        let dv0 = SIMULATE_SETTINGS.iter().find(|s| s.arg == Arg::Perturbation(0)).unwrap();
        assert!(dv0.default.starts_with(&format!("{} ", NOMINAL_PERTURBATION[0])));
        let (dm, dh) = default_grid();
        let grid = |a: Arg| parse_range(SIMULATE_SETTINGS.iter().find(|s| s.arg == a).unwrap().default).unwrap();
        assert_eq!((grid(Arg::GridMach), grid(Arg::GridAltitude)), (dm, dh));
        assert_eq!(ALTITUDE_MAX, 85999.0, "the table's and messages' 85999");
    }

    #[test]
    fn refusals() {
        let s = RunSettings { rate_v: Some(-5.0), ..Default::default() };
        let e = s.validate(Purpose::Simulate).unwrap_err();
        assert_eq!(
            e.message(Spelling::Cli),
            "--rate-v -5: applies to a tracking run only (--controller lqi-rigid, lqi-flexible or lqi-scheduled)"
        );
        let s = RunSettings { q_int_v: Some(f64::NAN), ..Default::default() };
        assert_eq!(
            s.validate(Purpose::Lqr).unwrap_err().message(Spelling::Python),
            "q_int_v NaN: applies with integral action only (integral=True, or an lqi-* controller)"
        );
        let s = RunSettings { model: Some(Model::Rigid), plant: Some(Model::Flexible), ..Default::default() };
        assert_eq!(
            s.validate(Purpose::Simulate).unwrap_err().message(Spelling::Cli),
            "--rigid together with --plant is ambiguous: --rigid means --plant rigid and a controller on the rigid model; give --plant and --controller instead"
        );
        match (RunSettings { model: Some(Model::Rigid), ..Default::default() }).validate(Purpose::Simulate).unwrap() {
            Validated::Regulate { scenario, .. } => {
                assert_eq!(scenario.plant.modes, 0);
                assert!(matches!(scenario.drive, Drive::Lqr { ref design, .. } if design.modes == 0));
            }
            v => panic!("{v:?}"),
        }
        // The defaults are the nominal scenario, bit for bit.
        match RunSettings::default().validate(Purpose::Simulate).unwrap() {
            Validated::Regulate { scenario, config } => {
                assert_eq!(scenario, Scenario::nominal(true, Some(true)));
                assert_eq!(config, SimConfig::default());
            }
            v => panic!("{v:?}"),
        }
    }
}
