//! `settings::ranges`, the bottom of the run settings: the named ranges, the names of the
//! settings ([`Arg`], spelled for a face by [`Spelling`]) and where a setting applies
//! ([`Applies`]). It depends on `model` and the verdict rule's window ([`STEP_MAX`]) only, so
//! that `analysis`, `sim` and the FMU slaves can use it; the checks that refuse with a
//! [`crate::settings::checks::ScenarioError`] are in [`crate::settings::checks`], the run
//! settings' builder in [`crate::settings`] (see there for what each range is and why).

use crate::model::actuators::ACTUATOR_NAMES;
use crate::model::atmosphere::ALTITUDE_MAX;
use crate::sim::verdict::{Reference, VerdictRule};
use std::ops::RangeInclusive;

/// The Mach number must be above this (exclusive).
pub const MACH_MIN: f64 = 1.0;
/// The altitude range \[m\]: the US 1976 atmosphere's.
pub const ALTITUDE: RangeInclusive<f64> = 0.0..=ALTITUDE_MAX;
/// The integrator tolerance range (relative to the per-state scale), see the module doc.
pub const TOLERANCE: RangeInclusive<f64> = 1e-14..=1e-3;
/// The default communication step \[s\] (`--step`, `SimConfig::default().step`), also the margins'
/// default sampling step (`analysis::margins::DEFAULT_STEP`): the one definition of the 5 ms.
pub const STEP_DEFAULT: f64 = 0.005;
/// The largest communication step \[s\]: a tenth of the verdict's window.
pub const STEP_MAX: f64 = VerdictRule::for_reference(Reference::Trim).window / 10.0;
/// The longest sampling step of the margins' sampled-data loop \[s\] (`margins --step`).
pub const MARGINS_STEP_MAX: f64 = 1.0;
/// The longest input delay of the margins' sampled-data loop, in its sampling steps (`margins
/// --actuator input_delay=TAU --step H`: ⌈τ/h⌉ at most this). The sampled loop carries the
/// commands still in the delay line as states, two per step (2⌈τ/h⌉ beyond the plant's,
/// the actuators' and the integrators'), and its margins cost O(n³) per frequency: measured on
/// this machine (`waverider margins --actuator input_delay=T --json`, flexible LQR, h = 5 ms)
/// 0.56 s at 200 steps (τ = 1 s, 417 states), 4.1 s at 400, 47 s at 800 and 122 s at 1000 (τ =
/// 0.1 s, h = 0.1 ms). 200 steps keep a run under a second; at the default 5 ms they are 1 s,
/// twelve times the flexible loop's common delay margin (0.082 s), past which the loop is
/// unstable anyway. The continuous loop takes any delay in range (e^{−jωτ}, no states).
pub const MARGINS_DELAY_STEPS_MAX: f64 = 200.0;
/// The most communication steps of a horizon.
pub const MAX_STEPS: f64 = 1e8;

/// The ranges of the actuator parameters, in [`ACTUATOR_NAMES`] order (the `Actuators` FMU's
/// min/max are these): ω in (0, 1e4] rad/s and τ_v in [1e-4, 100] s (their substeps,
/// [`crate::sim::actuators`], stay few), ζ in (0, 10], the rate limit in (0, 1e3] rad/s, the
/// position limits in [−π/2, π/2] rad (and min < max, [`crate::settings::check_actuators`]), the
/// delay in [0, 10] s (its delay line holds τ/h commands). The lower ends of ω, ζ and the rate
/// limit are exclusive (`ACTUATOR_OPEN_BELOW`).
pub const ACTUATOR_RANGES: [RangeInclusive<f64>; 7] = [
    0.0..=1e4,
    0.0..=10.0,
    0.0..=1e3,
    -std::f64::consts::FRAC_PI_2..=std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2..=std::f64::consts::FRAC_PI_2,
    1e-4..=100.0,
    0.0..=10.0,
];
/// Which of [`ACTUATOR_RANGES`] exclude their lower end.
pub const ACTUATOR_OPEN_BELOW: [bool; 7] = [true, true, true, false, false, false, false];
/// What each of [`ACTUATOR_RANGES`] allows, in words.
pub const ACTUATOR_ALLOWED: [&str; 7] = [
    "a natural frequency in (0, 1e4] rad/s",
    "a damping ratio in (0, 10]",
    "a rate limit in (0, 1000] rad/s",
    "a position limit in [-pi/2, pi/2] rad",
    "a position limit in [-pi/2, pi/2] rad",
    "a time constant in [1e-4, 100] s",
    "a delay in [0, 10] s (0: none)",
];

/// The names of the LQR weights, in `Weights`' order (`--q-v`, `q_v`, the LQR FMUs' names).
pub const WEIGHT_NAMES: [&str; 8] = ["q_v", "q_alpha", "q_q", "q_h", "q_theta", "q_eta", "r_phi", "r_delta_e"];

/// Names of the initial perturbations, applied to the first five states (CLI flags and FMU
/// parameters).
pub const PERTURBATION_NAMES: [&str; 5] = ["dv0", "dalpha0", "dq0", "dh0", "dtheta0"];

/// A run setting (and the verdict's arguments), as the faces name it ([`Spelling`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arg {
    /// `--mach`.
    Mach,
    /// `--altitude`.
    Altitude,
    /// `--rigid` (Python: `model="rigid"`).
    Rigid,
    /// `--flexible` (Python: `model="flexible"`).
    Flexible,
    /// `--plant`.
    Plant,
    /// `--controller`.
    Controller,
    /// `lqr --design`.
    Design,
    /// `lqr --integral`.
    Integral,
    /// `--set design_model=...` (Python: `design_model`).
    DesignModel,
    /// One of [`WEIGHT_NAMES`].
    Weight(usize),
    /// `--set q_int_v`.
    QIntV,
    /// `--set q_int_h`.
    QIntH,
    /// `--step`.
    Step,
    /// `--duration`.
    Duration,
    /// `--tolerance`.
    Tolerance,
    /// `--ordering`.
    Ordering,
    /// `--first-input`.
    FirstInput,
    /// One of [`PERTURBATION_NAMES`].
    Perturbation(usize),
    /// `--inputs`.
    Inputs,
    /// `--command`.
    Command,
    /// `--command-file`.
    CommandFile,
    /// `--rate-v`.
    RateV,
    /// `--rate-h`.
    RateH,
    /// `--grid-mach`.
    GridMach,
    /// `--grid-altitude`.
    GridAltitude,
    /// The verdict's `--x-trim`.
    XTrim,
    /// The verdict's `--discard-at`.
    DiscardAt,
    /// A plant input: 0 φ, 1 δe (the open-loop `--inputs` table's columns, the plant FMU's
    /// inputs).
    Input(usize),
    /// A controller's output limit, one of [`LIMIT_NAMES`].
    Limit(usize),
    /// The plant integrator's step budget per communication step (the plant FMU's `max_steps`).
    IntegratorSteps,
    /// `--actuator NAME=VALUE` as a whole (Python: `actuators`).
    Actuators,
    /// One of [`ACTUATOR_NAMES`] (`--actuator servo_omega`, `actuators['servo_omega']`,
    /// the `Actuators` FMU's `servo_omega`).
    Actuator(usize),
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
            Arg::Input(i) => ["phi", "delta-e"][i],
            Arg::Limit(i) => ["phi-min", "phi-max", "delta-e-min", "delta-e-max"][i],
            Arg::IntegratorSteps => "max-steps",
            Arg::Actuators => "actuator",
            Arg::Actuator(i) => ACTUATOR_NAMES[i],
        }
    }

    /// The setting's name as the face `s` spells it.
    pub fn name(self, s: Spelling) -> String {
        match (s, self) {
            (Spelling::Cli, Arg::DesignModel) => "--set design_model".into(),
            (Spelling::Cli, Arg::Actuator(i)) => format!("--actuator {}", ACTUATOR_NAMES[i]),
            (Spelling::Python, Arg::Actuator(i)) => format!("actuators['{}']", ACTUATOR_NAMES[i]),
            (Spelling::Python, Arg::Actuators) => "actuators".into(),
            (Spelling::Fmu, Arg::Actuator(i)) => ACTUATOR_NAMES[i].into(),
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
    /// `simulate`, `linearize`, `modes` and `margins` (the actuators).
    Actuated,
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
            Applies::Actuated => "applies to simulate, linearize, modes and margins only",
        }
    }
}

/// The range of a weight: an LQR state weight ([`Arg::Weight`] 0..6) finite and >= 0, an input
/// weight (6, 7) and an integral weight ([`Arg::QIntV`], [`Arg::QIntH`]) finite and > 0 (a zero
/// integral weight leaves an integrator undetectable in the cost). `Err` holds what is allowed.
/// `Weights::validate` and `IntegralWeights::validate` (the FMUs' checks) use it too.
pub fn weight_range(arg: Arg, v: f64) -> Result<(), &'static str> {
    let (ok, allowed) = match arg {
        Arg::Weight(i) if i < 6 => (v >= 0.0, "a finite number >= 0"),
        _ => (v > 0.0, "a finite number > 0"),
    };
    if v.is_finite() && ok { Ok(()) } else { Err(allowed) }
}

/// The names of a controller's output limits [φ_min, φ_max, δe_min, δe_max] (the controller
/// FMUs' parameters).
pub const LIMIT_NAMES: [&str; 4] = ["phi_min", "phi_max", "delta_e_min", "delta_e_max"];

/// The range of a plant input `i` (0 φ, 1 δe): the model's ([`crate::model::vehicle::input_range`]).
/// The open-loop input table (CLI `--inputs`, [`crate::sim::scenario::Drive::check`]) and the
/// plant FMU's inputs use it.
pub use crate::model::vehicle::input_range;

/// A value as the messages show it: Rust's shortest round-trip form, in exponent notation below
/// 1e-4 and from 1e16 on (`1e-300`, not three hundred zeros).
pub fn value_text(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e16).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}
