//! `waverider/common.rs`: the flags every command takes (the flight condition, the model, `--set`,
//! `--json`: [`Common`], flattened into the parser), the model and controller choices, the
//! weight flags shared by `lqr` and `simulate`, and their translation into the library's run
//! settings ([`base_settings`], [`condition`]).

use clap::{Args, ValueEnum};
use waverider::model::{Params, Vehicle};
use waverider::settings::ScenarioError;
use waverider::settings::{self as settings, ControllerKind, Purpose, RunSettings, Validated};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};

#[derive(Args, Clone)]
pub(crate) struct Common {
    // the help: the design point from its constant (a doc comment would be a literal)
    #[arg(long = "mach", global = true, allow_hyphen_values = true, value_name = "M",
          help = format!("Mach number (default {DESIGN_MACH}); a grid A:B:STEP for envelope, lpv"))]
    pub(crate) mach_arg: Option<String>,
    // the help: as --mach
    #[arg(long = "altitude", global = true, allow_hyphen_values = true, value_name = "H",
          help = format!("Altitude [m] (default {DESIGN_ALTITUDE}); a grid for envelope, lpv"))]
    pub(crate) altitude_arg: Option<String>,
    /// --mach as a number (every command but `envelope`).
    #[arg(skip)]
    pub(crate) mach: f64,
    /// --altitude as a number.
    #[arg(skip)]
    pub(crate) altitude: f64,
    /// The rigid (5-state) model for every model choice of the command
    #[arg(long, global = true, conflicts_with = "flexible")]
    pub(crate) rigid: bool,
    /// The flexible (11-state) model (default)
    #[arg(long, global = true)]
    pub(crate) flexible: bool,
    /// A model parameter, e.g. x_cg=-16.5 (repeatable; MODEL.md §11)
    #[arg(long = "set", global = true, value_name = "NAME=VALUE")]
    pub(crate) set: Vec<String>,
    /// Print one JSON object on stdout
    #[arg(long, global = true)]
    pub(crate) json: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Model {
    Rigid,
    Flexible,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum CtrlKind {
    // The paper's LQR on the rigid design model.
    Rigid,
    // The paper's LQR on the flexible design model.
    Flexible,
    // Single-point LQI (integral action) on the rigid design model.
    LqiRigid,
    // Single-point LQI on the flexible design model.
    LqiFlexible,
    // Gain-scheduled LQI (flexible design model unless --set design_model=rigid).
    LqiScheduled,
    // Open loop.
    None,
}

/// The LQR weights; unset ones are [`Weights::default`] (MODEL.md (S-10.4)), the one definition.
#[derive(Args, Clone)]
pub(crate) struct WeightArgs {
    /// LQR weight of v
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_v: Option<f64>,
    /// LQR weight of alpha
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_alpha: Option<f64>,
    /// LQR weight of q
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_q: Option<f64>,
    /// LQR weight of h
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_h: Option<f64>,
    /// LQR weight of theta
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_theta: Option<f64>,
    /// LQR weight of the modal states
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_eta: Option<f64>,
    /// LQR weight of phi
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) r_phi: Option<f64>,
    /// LQR weight of delta_e
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) r_delta_e: Option<f64>,
}

impl WeightArgs {
    pub(crate) fn given(&self) -> [Option<f64>; 8] {
        [self.q_v, self.q_alpha, self.q_q, self.q_h, self.q_theta, self.q_eta, self.r_phi, self.r_delta_e]
    }
}

/// The LQI integrator weights; unset ones are [`IntegralWeights::default`], the one definition.
#[derive(Args, Clone)]
pub(crate) struct IntegralWeightArgs {
    /// LQI weight of int_v [1/m^2] (default 1e-4)
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_int_v: Option<f64>,
    /// LQI weight of int_h [1/(m s)^2] (default 1e-6)
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub(crate) q_int_h: Option<f64>,
}

/// `--actuator NAME=VALUE` (simulate, linearize, modes, margins).
#[derive(Args, Clone, Default)]
pub(crate) struct ActuatorArgs {
    /// Actuators in series, NAME=VALUE (repeatable); docs/actuators.md
    #[arg(long = "actuator", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub(crate) actuator: Vec<String>,
}

impl ActuatorArgs {
    /// The parameters as given (None: no actuators); the names and ranges are checked by the
    /// run settings ([`settings::check_actuators`]).
    pub(crate) fn given(&self) -> Result<Option<Vec<(String, f64)>>, String> {
        if self.actuator.is_empty() {
            return Ok(None);
        }
        self.actuator
            .iter()
            .map(|s| {
                let (name, value) = s.split_once('=').ok_or_else(|| format!("--actuator {s}: expected NAME=VALUE"))?;
                let v =
                    value.trim().parse::<f64>().map_err(|_| format!("--actuator {s}: '{value}' is not a number"))?;
                Ok((name.trim().to_string(), v))
            })
            .collect::<Result<Vec<_>, String>>()
            .map(Some)
    }

    /// The actuators, checked ([`settings::check_actuators`]).
    pub(crate) fn resolve(&self) -> Result<Option<waverider::model::actuators::Actuators>, String> {
        Ok(self.given()?.as_deref().map(settings::check_actuators).transpose()?)
    }
}

pub(crate) type CliResult = Result<(), String>;

/// The model parameters of --set as given (`design_model` is a run setting, not a parameter).
pub(crate) fn set_params(common: &Common) -> Result<Params, String> {
    let mut p = Params::default();
    for s in &common.set {
        let (name, value) = s.split_once('=').ok_or_else(|| format!("--set {s}: expected NAME=VALUE"))?;
        if name.trim() == DESIGN_MODEL {
            continue;
        }
        p.set(name.trim(), value).map_err(|e| format!("--set {s}: {e}"))?;
    }
    Ok(p)
}

/// The parameters of --set with `modes` forced to 0 by --rigid: the model of `eval` and
/// `envelope`, which take no other run setting (`--set design_model` is refused).
pub(crate) fn params(common: &Common) -> Result<Params, String> {
    if let Some(m) = design_model_set(common)? {
        return Err(ScenarioError::NotApplicable {
            arg: settings::Arg::DesignModel,
            value: m.as_str().into(),
            applies: settings::Applies::Scheduled,
        }
        .into());
    }
    let mut p = set_params(common)?;
    if common.rigid {
        p.modes = 0;
    }
    Ok(p)
}

/// The run settings every command shares: the flight condition (as given), --rigid/--flexible,
/// --set (and --set design_model).
pub(crate) fn base_settings(c: &Common) -> Result<RunSettings, String> {
    Ok(RunSettings {
        mach: c.mach_arg.is_some().then_some(c.mach),
        altitude: c.altitude_arg.is_some().then_some(c.altitude),
        model: if c.rigid {
            Some(settings::Model::Rigid)
        } else if c.flexible {
            Some(settings::Model::Flexible)
        } else {
            None
        },
        params: set_params(c)?,
        design_model: design_model_set(c)?,
        ..Default::default()
    })
}

/// `--set design_model=rigid|flexible`: the design model of `simulate --controller lqi-scheduled`.
pub(crate) const DESIGN_MODEL: &str = "design_model";

pub(crate) fn design_model_set(common: &Common) -> Result<Option<settings::Model>, String> {
    let mut m = None;
    for s in &common.set {
        if let Some((name, value)) = s.split_once('=') {
            if name.trim() == DESIGN_MODEL {
                m = Some(settings::Model::parse(value.trim()).ok_or_else(|| {
                    format!("--set {s}: design_model = '{}' is not allowed: expected rigid or flexible", value.trim())
                })?);
            }
        }
    }
    Ok(m)
}

impl Model {
    pub(crate) fn settings(self) -> settings::Model {
        match self {
            Model::Rigid => settings::Model::Rigid,
            Model::Flexible => settings::Model::Flexible,
        }
    }
}

impl CtrlKind {
    pub(crate) fn settings(self) -> ControllerKind {
        match self {
            CtrlKind::Rigid => ControllerKind::Rigid,
            CtrlKind::Flexible => ControllerKind::Flexible,
            CtrlKind::LqiRigid => ControllerKind::LqiRigid,
            CtrlKind::LqiFlexible => ControllerKind::LqiFlexible,
            CtrlKind::LqiScheduled => ControllerKind::LqiScheduled,
            CtrlKind::None => ControllerKind::None,
        }
    }
}

/// The flight condition and model of `trim`, `linearize` and `modes`, with the actuators of
/// `--actuator` if given: validated run settings.
pub(crate) fn condition(c: &Common, act: &ActuatorArgs) -> Result<Condition, String> {
    let s = RunSettings { actuators: act.given()?, ..base_settings(c)? };
    match s.validate(Purpose::Condition)? {
        Validated::Condition { params, mach, altitude, actuators } => Ok((params, mach, altitude, actuators)),
        _ => unreachable!("Purpose::Condition"),
    }
}

/// The model, the flight condition and the actuators.
pub(crate) type Condition = (Params, f64, f64, Option<waverider::model::actuators::Actuators>);

/// Commands that take no run setting: --mach, --altitude, --rigid/--flexible and --set would be
/// ignored, so they are refused.
pub(crate) fn refuse_run_flags(c: &Common, command: &str) -> CliResult {
    let given = [
        ("--mach", c.mach_arg.is_some()),
        ("--altitude", c.altitude_arg.is_some()),
        ("--rigid", c.rigid),
        ("--flexible", c.flexible),
        ("--set", !c.set.is_empty()),
    ];
    match given.iter().find(|g| g.1) {
        Some((flag, _)) => Err(format!("{flag} does not apply to {command}: it takes no flight condition or model")),
        None => Ok(()),
    }
}

pub(crate) fn vehicle(p: Params) -> Result<Vehicle, String> {
    Vehicle::new(p).map_err(|e| e.to_string())
}

pub(crate) fn parse_list(name: &str, s: &str) -> Result<Vec<f64>, String> {
    s.split(',').map(|v| v.trim().parse::<f64>().map_err(|_| format!("--{name}: '{v}' is not a number"))).collect()
}
