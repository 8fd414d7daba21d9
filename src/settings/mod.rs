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
//! The ranges ([`ranges`], checked in [`checks`]) are the only ranges of run settings in the
//! code base: the FMU slaves' SetReal checks call [`check_mach`], [`check_altitude`], [`check_tolerance`], and the FMU
//! model descriptions' `min`/`max` are tested equal to these constants (tests/settings.rs).
//!
//! * Mach: finite, > [`MACH_MIN`] (the model is supersonic throughout).
//! * Altitude: [`ALTITUDE`], the US 1976 atmosphere's range (its own `ALTITUDE_MAX`).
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
//!
//! The layers: [`ranges`] (the named ranges and the settings' names, used by `analysis`, `sim`
//! and the FMU slaves), [`checks`] (the checks and [`ScenarioError`]), this module (the run
//! settings' builder, which builds the `sim` scenarios), [`table`] (the table of docs/cli.md).

pub mod checks;
pub mod ranges;
pub mod table;

pub use checks::{
    ScenarioError, check_actuator, check_actuator_values, check_actuators, check_altitude, check_condition,
    check_config, check_grid, check_horizon, check_input, check_integrator_steps, check_limits, check_mach,
    check_margins_delay, check_margins_step, check_no_delay, check_perturbation, check_rate, check_tolerance,
    check_trim_in_actuators, fmu_message,
};
pub use ranges::{
    ALTITUDE, Applies, Arg, LIMIT_NAMES, MACH_MIN, MAX_STEPS, PERTURBATION_NAMES, STEP_MAX, Spelling, TOLERANCE,
    WEIGHT_NAMES, input_range, value_text, weight_range,
};
pub use table::{SIMULATE_SETTINGS, SettingInfo, settings_table};

use crate::analysis::schedule::{default_grid, parse_range};
use crate::analysis::{IntegralWeights, Weights};
use crate::model::actuators::Actuators;
use crate::model::{Input, Params};
use crate::sim::command::{Segment, Shaping, check_profile, parse_segments};
use crate::sim::scenario::{Drive, Scenario};
use crate::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION};
use crate::sim::tracking::{LawSpec, OUTPUT_LIMITS, TrackingScenario};
use crate::sim::{IntegratorSettings, Ordering, SimConfig};
use checks::invalid;

/// A model choice: `--plant`, `--design`, `--rigid`/`--flexible`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// The rigid model (no bending modes).
    Rigid,
    /// The flexible model (three bending modes).
    Flexible,
}

impl Model {
    /// From "rigid" or "flexible".
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "rigid" => Some(Model::Rigid),
            "flexible" => Some(Model::Flexible),
            _ => None,
        }
    }
    /// "rigid" or "flexible".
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
    /// LQR on the rigid design model.
    Rigid,
    /// LQR on the flexible design model.
    Flexible,
    /// Single-point LQI on the rigid design model.
    LqiRigid,
    /// Single-point LQI on the flexible design model.
    LqiFlexible,
    /// Gain-scheduled LQI.
    LqiScheduled,
    /// No controller: open loop (an input table or the trim input).
    None,
}

impl ControllerKind {
    /// Every controller, in the CLI's order.
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::Rigid,
        ControllerKind::Flexible,
        ControllerKind::LqiRigid,
        ControllerKind::LqiFlexible,
        ControllerKind::LqiScheduled,
        ControllerKind::None,
    ];
    /// From its CLI name (rigid, flexible, lqi-rigid, lqi-flexible, lqi-scheduled, none).
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.as_str() == s)
    }
    /// Its CLI name.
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
    /// Whether it is an LQI (a tracking run).
    pub fn is_lqi(self) -> bool {
        matches!(self, ControllerKind::LqiRigid | ControllerKind::LqiFlexible | ControllerKind::LqiScheduled)
    }
}

/// `--first-input`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FirstInput {
    /// The controller's output for the start state.
    State,
    /// The controller's trim input u* (libcosim's convention).
    Trim,
    /// φ = δe = 0 (fmpy's SSP runner's convention).
    Zero,
}

impl FirstInput {
    /// From "state", "trim" or "zero".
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
    /// Flight Mach number \[1\] (`--mach`).
    pub mach: Option<f64>,
    /// Altitude \[m\] (`--altitude`).
    pub altitude: Option<f64>,
    /// `--rigid` / `--flexible`: the model of every model choice of the command (simulate: the
    /// plant and the controller's design model; lqr: the design model); refused together with
    /// an explicit `--plant`, `--controller` or `--design` (ambiguous).
    pub model: Option<Model>,
    /// The model parameters with the overrides (`--set`) applied; `modes` as given (a rigid
    /// choice sets it to 0).
    pub params: Params,
    /// `--set design_model=`: the LQI's design model.
    pub design_model: Option<Model>,
    /// `--plant`: the plant model.
    pub plant: Option<Model>,
    /// `--controller`.
    pub controller: Option<ControllerKind>,
    /// `lqr --design`: the design model.
    pub design: Option<Model>,
    /// `lqr --integral`: the LQI design.
    pub integral: bool,
    /// The LQR weights in [`WEIGHT_NAMES`] order.
    pub weights: [Option<f64>; 8],
    /// Integral weight on int_v [1/m²] (`--set q_int_v=`).
    pub q_int_v: Option<f64>,
    /// Integral weight on int_h [1/(m s)²] (`--set q_int_h=`).
    pub q_int_h: Option<f64>,
    /// Communication step \[s\] (`--step`).
    pub step: Option<f64>,
    /// Horizon \[s\] (`--duration`).
    pub duration: Option<f64>,
    /// The integrator's tolerance \[1\] (`--tolerance`).
    pub tolerance: Option<f64>,
    /// The master's ordering (`--ordering`).
    pub ordering: Option<Ordering>,
    /// The first interval's input of a Jacobi run (`--first-input`).
    pub first_input: Option<FirstInput>,
    /// The start perturbation (`--dv0` [m/s], `--dalpha0` \[rad\], `--dq0` [rad/s], `--dh0` \[m\], `--dtheta0` \[rad\]).
    pub perturbation: [Option<f64>; 5],
    /// `--inputs`: the open-loop input table (time \[s\], [phi, delta_e]).
    pub inputs: Option<Vec<(f64, Input)>>,
    /// `--command T:V:H[,...]` as given.
    pub command: Option<String>,
    /// `--command-file`: its name and its rows (time, v, h) as read.
    pub command_file: Option<(String, Vec<Segment>)>,
    /// The command shaping's rate limit on v [m/s²] (`--rate-v`).
    pub rate_v: Option<f64>,
    /// The command shaping's rate limit on h [m/s] (`--rate-h`).
    pub rate_h: Option<f64>,
    /// `--grid-mach A:B:STEP` as given.
    pub grid_mach: Option<String>,
    /// `--grid-altitude A:B:STEP` as given.
    pub grid_altitude: Option<String>,
    /// `--actuator NAME=VALUE` (Python: `actuators={...}`) as given, in order: the actuators
    /// and input delay between controller and plant ([`check_actuators`]); None: none.
    pub actuators: Option<Vec<(String, f64)>>,
}

/// A validated run.
#[derive(Debug, Clone, PartialEq)]
pub enum Validated {
    /// A regulator (LQR) or open-loop run.
    /// The scenario and the loop's settings.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Regulate { scenario: Scenario, config: SimConfig },
    /// A tracking run (an lqi-* controller).
    /// The scenario, the loop's settings and the LQI controller.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Track { scenario: Box<TrackingScenario>, config: SimConfig, controller: ControllerKind },
    /// An LQR (`integral: None`) or LQI design.
    /// The design model, the design point (Mach \[1\], altitude \[m\]) and the weights.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Lqr { design: Params, mach: f64, altitude: f64, weights: Weights, integral: Option<IntegralWeights> },
    /// A flight condition and a model, with the actuators in series if asked for (their
    /// `input_delay` is 0: a delay is not an ODE, [`check_no_delay`]).
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Condition { params: Params, mach: f64, altitude: f64, actuators: Option<Actuators> },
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
        f(
            Arg::Actuators,
            self.actuators
                .as_ref()
                .map(|a| a.iter().map(|(n, v)| format!("{n}={}", text(*v))).collect::<Vec<_>>().join(",")),
        );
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

    /// The actuators, if given ([`check_actuators`]).
    fn actuators(&self) -> Result<Option<Actuators>, ScenarioError> {
        self.actuators.as_deref().map(check_actuators).transpose()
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
                        Arg::Actuators => return None,
                        Arg::Design | Arg::Integral => Applies::Lqr,
                        Arg::DesignModel => Applies::Scheduled,
                        _ => Applies::Simulate,
                    })
                })?;
                let actuators = self.actuators()?;
                if let Some(a) = &actuators {
                    check_no_delay(a, "linearize and modes")?;
                }
                Ok(Validated::Condition {
                    params: self.params_for(self.model.unwrap_or(Model::Flexible)),
                    mach,
                    altitude,
                    actuators,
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
            Arg::Actuators => Some(Applies::Actuated),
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
            actuators: self.actuators()?,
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
            // The profile's rules are checked here, before any run (a campaign validates only).
            let arg = if self.command_file.is_some() { Arg::CommandFile } else { Arg::Command };
            check_profile(&profile).map_err(|message| ScenarioError::Text { arg, message })?;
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

#[cfg(test)]
mod tests;
