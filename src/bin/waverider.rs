#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]
//! `waverider`: the command line that reproduces the seed paper's analyses (DESIGN.md "The CLI").
//!
//! Every command takes the flight condition (`--mach`, `--altitude`), the model (`--rigid` or
//! `--flexible`, default flexible), any parameter (`--set name=value`, MODEL.md §11 names) and
//! `--json`. Bad input exits with status 2 and one line on stderr.

/// Every line on stdout goes through [`out`]: a reader that closed the pipe (`| head`) ends the
/// command quietly (exit 0) instead of a panic with a backtrace. Defined before the modules so
/// that theirs go through it too.
macro_rules! println {
    () => {
        $crate::out(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::out(format_args!($($arg)*))
    };
}

mod envelope;
mod lpv;
mod margins;
mod paper;

/// Write one line on stdout; a closed pipe (EPIPE) ends the process quietly with status 0, any
/// other write error with status 1 and one line on stderr.
pub(crate) fn out(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let mut o = std::io::stdout().lock();
    if let Err(e) = o.write_fmt(args).and_then(|_| o.write_all(b"\n")) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("waverider: error: stdout: {e}");
        std::process::exit(1);
    }
}

use clap::{Args, Parser, Subcommand, ValueEnum};
use serde_json::{Value, json};
use std::process::ExitCode;
use waverider::analysis::lqi::INTEGRATOR_NAMES;
use waverider::analysis::{self, IntegralWeights, Weights, classify, linearize, trim};
use waverider::model::{INPUT_NAMES, Input, Params, STATE_NAMES, State, Vehicle};
use waverider::settings::{self as settings, ControllerKind, Purpose, RunSettings, Validated};
use waverider::sim::scenario::{DESIGN_ALTITUDE, DESIGN_MACH, ScenarioError, Trajectory};
use waverider::sim::{
    LawSpec, Ordering, Reference, Scenario, Segment, SimConfig, SimResult, TrackingResult, TrackingScenario,
};

#[derive(Parser)]
#[command(
    name = "waverider",
    version,
    about = "Flexible air-breathing hypersonic vehicle model (Xiao, Zhang & Lu 2015 / Bolender-Doman)"
)]
struct Cli {
    #[command(flatten)]
    common: Common,
    #[command(subcommand)]
    command: Command,
}

#[derive(Args, Clone)]
struct Common {
    /// Flight Mach number (default 8); `envelope`: the grid A:B:STEP (default 6:10:0.25).
    #[arg(long = "mach", global = true, allow_hyphen_values = true, value_name = "M")]
    mach_arg: Option<String>,
    /// Geometric altitude [m] (default 26000); `envelope`: the grid A:B:STEP (default
    /// 20000:34000:500).
    #[arg(long = "altitude", global = true, allow_hyphen_values = true, value_name = "H")]
    altitude_arg: Option<String>,
    /// --mach as a number (every command but `envelope`).
    #[arg(skip)]
    mach: f64,
    /// --altitude as a number.
    #[arg(skip)]
    altitude: f64,
    /// Use the rigid (5-state) model. `simulate`: --plant rigid and the LQR on the rigid model
    /// (--controller rigid); `lqr`: --design rigid. Refused together with --plant, --controller
    /// or --design (ambiguous).
    #[arg(long, global = true, conflicts_with = "flexible")]
    rigid: bool,
    /// Use the flexible (11-state) model (default); as --rigid, for the flexible model.
    #[arg(long, global = true)]
    flexible: bool,
    /// Set a model parameter, e.g. --set x_cg=-16.5 (repeatable; MODEL.md §11 names).
    #[arg(long = "set", global = true, value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Print one JSON object on stdout.
    #[arg(long, global = true)]
    json: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Right-hand side and intermediate quantities at a state and input.
    Eval {
        /// State v,alpha,q,h,theta[,eta1,eta1_dot,eta2,eta2_dot,eta3,eta3_dot] (5 values: rigid model).
        #[arg(long, allow_hyphen_values = true)]
        x: String,
        /// Input phi,delta_e.
        #[arg(long, allow_hyphen_values = true)]
        u: String,
    },
    /// Trim state and inputs at the flight condition.
    Trim,
    /// A and B of the linearization about the trim: the central differences of MODEL.md (S-10.2),
    /// or with --exact forward-mode dual numbers (the path of the plant FMU's
    /// fmi2GetDirectionalDerivative).
    Linearize {
        /// Exact derivatives (dual numbers with the implicit-function step across the shock,
        /// Prandtl-Meyer and area-rule solves) instead of (S-10.2) central differences.
        #[arg(long)]
        exact: bool,
    },
    /// Open-loop eigenvalues with damping, natural frequency and mode name.
    Modes,
    /// LQR gain (u = u* + K (x - x*)) and closed-loop eigenvalues.
    Lqr {
        /// Design model (default flexible).
        #[arg(long, value_enum)]
        design: Option<Model>,
        #[command(flatten)]
        weights: WeightArgs,
        /// LQI: augment the design model with the integrals of v - v_ref and h - h_ref (states
        /// int_v, int_h) and print the 2 x (n + 2) gain, u = u* + K [x - x*; int_v; int_h].
        #[arg(long)]
        integral: bool,
        #[command(flatten)]
        integral_weights: IntegralWeightArgs,
    },
    /// Native sampled-data closed loop (MODEL.md S-10.5).
    Simulate(Box<SimArgs>),
    /// The nominal scenario and the verdict rule (the library's one definition), for programs that
    /// fly the loop elsewhere: design condition, perturbation, step, horizon, thresholds, scale.
    Scenario,
    /// The verdict of a trajectory by the rule of MODEL.md S-10.5 (the one definition the native
    /// loop uses): for loops flown elsewhere, e.g. through the FMUs with fmpy.
    Verdict(VerdictArgs),
    /// The trimmable envelope over Mach x altitude: per point the trim or the cause of no trim,
    /// short-period root, aeroelastic modes, thrust margin, LQR existence; CSV, JSON, PNG maps.
    Envelope(EnvelopeArgs),
    /// The LPV model of the envelope: trims and A, B over Mach x altitude (NPZ and JSON).
    Lpv(lpv::LpvArgs),
    /// Stability margins at the plant input (loop-at-a-time, disk, delay), continuous and sampled.
    Margins(margins::MarginsArgs),
    /// The paper's Tables 1-5 and Figs. 5-9 side by side with the model's, as a Markdown report.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: std::path::PathBuf,
    },
}

/// `envelope` takes the grids from the global --mach and --altitude as A:B:STEP (both ends
/// included when (B - A)/STEP is an integer; A:A:STEP is one point).
#[derive(Args, Clone)]
struct EnvelopeArgs {
    /// Output directory for envelope.csv, envelope.json and envelope_*.png (no files without it).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Skip the LQR design at each point (`lqr` is then false everywhere).
    #[arg(long)]
    no_lqr: bool,
    /// Add the sampled loop's (5 ms) margins of the scheduled LQI at each flyable point: columns
    /// disk_alpha_max, delay_margin_phi_s, delay_margin_delta_e_s and their maps.
    #[arg(long)]
    margins: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Model {
    Rigid,
    Flexible,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum CtrlKind {
    /// The paper's LQR on the rigid design model.
    Rigid,
    /// The paper's LQR on the flexible design model.
    Flexible,
    /// Single-point LQI (integral action) on the rigid design model.
    LqiRigid,
    /// Single-point LQI on the flexible design model.
    LqiFlexible,
    /// Gain-scheduled LQI (flexible design model unless --set design_model=rigid).
    LqiScheduled,
    /// Open loop.
    None,
}

#[derive(Args, Clone)]
struct VerdictArgs {
    /// Trajectory CSV with a header: `time` and the state columns by name (simulate's CSV;
    /// other columns are ignored); `-` reads stdin.
    #[arg(long)]
    csv: std::path::PathBuf,
    /// `csv`, or `f64`: rows of time and the n states (n = the length of --x-trim) as
    /// little-endian f64, no header (what a program hands over fastest).
    #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
    format: TableFormat,
    /// The plant's trim x*, 5 (rigid) or 11 values: the divergence threshold's α* and, with
    /// --reference trim, the reference of e(t).
    #[arg(long, allow_hyphen_values = true)]
    x_trim: String,
    /// Horizon T [s]: a trajectory that ends before T without diverging is "bounded".
    #[arg(long, default_value_t = SimConfig::default().duration, allow_hyphen_values = true)]
    duration: f64,
    /// What e(t) is measured from: the plant's trim (MODEL.md) or the run's own end state
    /// (settled at some equilibrium; a drift at a constant rate is not).
    #[arg(long, value_enum, default_value_t = ReferenceArg::Trim)]
    reference: ReferenceArg,
    /// The run stopped at a model-domain error in the hold interval from this time (the plant
    /// FMU's fmi2Discard): diverged there unless a threshold was crossed before.
    #[arg(long, allow_hyphen_values = true)]
    discard_at: Option<f64>,
    /// The plant's message for --discard-at.
    #[arg(long, requires = "discard_at")]
    discard_reason: Option<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TableFormat {
    Csv,
    F64,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ReferenceArg {
    Trim,
    Settle,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FirstInput {
    State,
    Trim,
    Zero,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum OrderingArg {
    GaussSeidel,
    Jacobi,
}

/// The LQR weights; unset ones are [`Weights::default`] (MODEL.md (S-10.4)), the one definition.
#[derive(Args, Clone)]
struct WeightArgs {
    /// LQR weight of v (default MODEL.md (S-10.4)).
    #[arg(long, allow_hyphen_values = true)]
    q_v: Option<f64>,
    /// LQR weight of alpha.
    #[arg(long, allow_hyphen_values = true)]
    q_alpha: Option<f64>,
    /// LQR weight of q.
    #[arg(long, allow_hyphen_values = true)]
    q_q: Option<f64>,
    /// LQR weight of h.
    #[arg(long, allow_hyphen_values = true)]
    q_h: Option<f64>,
    /// LQR weight of theta.
    #[arg(long, allow_hyphen_values = true)]
    q_theta: Option<f64>,
    /// LQR weight of the modal states.
    #[arg(long, allow_hyphen_values = true)]
    q_eta: Option<f64>,
    /// LQR weight of phi.
    #[arg(long, allow_hyphen_values = true)]
    r_phi: Option<f64>,
    /// LQR weight of delta_e.
    #[arg(long, allow_hyphen_values = true)]
    r_delta_e: Option<f64>,
}

impl WeightArgs {
    fn given(&self) -> [Option<f64>; 8] {
        [self.q_v, self.q_alpha, self.q_q, self.q_h, self.q_theta, self.q_eta, self.r_phi, self.r_delta_e]
    }
}

/// The LQI integrator weights; unset ones are [`IntegralWeights::default`], the one definition.
#[derive(Args, Clone)]
struct IntegralWeightArgs {
    /// Weight of int_v (LQI) [1/m^2] (default 1e-4).
    #[arg(long, allow_hyphen_values = true)]
    q_int_v: Option<f64>,
    /// Weight of int_h (LQI) [1/(m s)^2] (default 1e-6).
    #[arg(long, allow_hyphen_values = true)]
    q_int_h: Option<f64>,
}

#[derive(Args, Clone)]
struct SimArgs {
    /// Plant model (default flexible; --rigid: rigid).
    #[arg(long, value_enum)]
    plant: Option<Model>,
    /// Controller: LQR designed on the rigid or flexible model, LQI, or none (open loop)
    /// (default flexible; --rigid: rigid).
    #[arg(long, value_enum)]
    controller: Option<CtrlKind>,
    /// Communication step h [s], in (0, 0.5] (default 0.005).
    #[arg(long, allow_hyphen_values = true)]
    step: Option<f64>,
    /// Horizon T [s] (default 30). When T is not a whole number of steps, the last step is
    /// shorter and ends exactly at T (the JSON's `last_step`).
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    /// Master algorithm (default gauss-seidel).
    #[arg(long, value_enum)]
    ordering: Option<OrderingArg>,
    /// Jacobi: the input on the first interval is the controller's trim u* (libcosim's
    /// convention: the plant's first step sees the controller's initialization output) or
    /// u* + K (x(0) - x*) (MODEL.md S-10.5, default), or zero (fmpy's SSP runner: every
    /// connector starts at 0, so the plant's first step sees phi = delta_e = 0).
    #[arg(long, value_enum)]
    first_input: Option<FirstInput>,
    /// Initial speed perturbation [m/s] (default 10; 0 when a command is given).
    #[arg(long, allow_hyphen_values = true)]
    dv0: Option<f64>,
    /// Initial angle-of-attack perturbation [rad] (default 0.01; 0 when a command is given).
    #[arg(long, allow_hyphen_values = true)]
    dalpha0: Option<f64>,
    /// Initial pitch-rate perturbation [rad/s].
    #[arg(long, allow_hyphen_values = true)]
    dq0: Option<f64>,
    /// Initial altitude perturbation [m].
    #[arg(long, allow_hyphen_values = true)]
    dh0: Option<f64>,
    /// Initial pitch-angle perturbation [rad].
    #[arg(long, allow_hyphen_values = true)]
    dtheta0: Option<f64>,
    /// Open-loop input table (CSV with header time,phi,delta_e), with --controller none.
    #[arg(long)]
    inputs: Option<std::path::PathBuf>,
    /// Integrator tolerance relative to the per-state scale of MODEL.md (S-10.5), in
    /// [1e-14, 1e-3] (default 1e-8).
    #[arg(long, allow_hyphen_values = true)]
    tolerance: Option<f64>,
    /// Write the trajectory as CSV.
    #[arg(long)]
    csv: Option<std::path::PathBuf>,
    #[command(flatten)]
    weights: WeightArgs,
    #[command(flatten)]
    integral_weights: IntegralWeightArgs,
    /// Targets T:V:H[,T:V:H...]: from time T s on, v = V m/s and h = H m (absolute), shaped by
    /// the rate limits (--rate-v, --rate-h); needs an lqi-* controller.
    #[arg(long, conflicts_with = "command_file", allow_hyphen_values = true)]
    command: Option<String>,
    /// The targets as a CSV with header time,v,h.
    #[arg(long)]
    command_file: Option<std::path::PathBuf>,
    /// Command shaping: largest |dv_ref/dt| [m/s^2] (default 2; lqi-* only).
    #[arg(long, allow_hyphen_values = true)]
    rate_v: Option<f64>,
    /// Command shaping: largest |dh_ref/dt| [m/s] (default 20; lqi-* only).
    #[arg(long, allow_hyphen_values = true)]
    rate_h: Option<f64>,
    /// Design grid of lqi-scheduled, Mach A:B:STEP (default 7:9:0.5).
    #[arg(long, allow_hyphen_values = true)]
    grid_mach: Option<String>,
    /// Design grid of lqi-scheduled, altitude A:B:STEP in m (default 24000:30000:1000).
    #[arg(long, allow_hyphen_values = true)]
    grid_altitude: Option<String>,
}

type CliResult = Result<(), String>;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("invalid arguments").trim_start_matches("error: ");
            eprintln!("waverider: error: {first} (see waverider --help)");
            return ExitCode::from(2);
        }
    };
    let mut cli = cli;
    if let Err(msg) = resolve_flight_condition(&mut cli) {
        eprintln!("waverider: error: {msg} (see waverider --help)");
        return ExitCode::from(2);
    }
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("waverider: error: {}", msg.replace('\n', " "));
            ExitCode::from(2)
        }
    }
}

/// --mach and --altitude as numbers (every command but `envelope`, whose grids they are), with
/// the design condition as the default.
fn resolve_flight_condition(cli: &mut Cli) -> Result<(), String> {
    if matches!(cli.command, Command::Envelope(_) | Command::Lpv(_)) {
        return Ok(());
    }
    let number = |flag: &str, v: &Option<String>, default: f64| -> Result<f64, String> {
        match v {
            None => Ok(default),
            Some(s) => {
                s.trim().parse::<f64>().map_err(|_| format!("invalid value '{s}' for '--{flag}': expected a number"))
            }
        }
    };
    cli.common.mach = number("mach <M>", &cli.common.mach_arg, DESIGN_MACH)?;
    cli.common.altitude = number("altitude <H>", &cli.common.altitude_arg, DESIGN_ALTITUDE)?;
    Ok(())
}

/// The model parameters of --set as given (`design_model` is a run setting, not a parameter).
fn set_params(common: &Common) -> Result<Params, String> {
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
fn base_settings(c: &Common) -> Result<RunSettings, String> {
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
const DESIGN_MODEL: &str = "design_model";

fn design_model_set(common: &Common) -> Result<Option<settings::Model>, String> {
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
    fn settings(self) -> settings::Model {
        match self {
            Model::Rigid => settings::Model::Rigid,
            Model::Flexible => settings::Model::Flexible,
        }
    }
}

impl CtrlKind {
    fn settings(self) -> ControllerKind {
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

/// The flight condition and model of `trim`, `linearize` and `modes`: validated run settings.
fn condition(c: &Common) -> Result<(Params, f64, f64), String> {
    match base_settings(c)?.validate(Purpose::Condition)? {
        Validated::Condition { params, mach, altitude } => Ok((params, mach, altitude)),
        _ => unreachable!("Purpose::Condition"),
    }
}

/// Commands that take no run setting: --mach, --altitude, --rigid/--flexible and --set would be
/// ignored, so they are refused.
fn refuse_run_flags(c: &Common, command: &str) -> CliResult {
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

fn vehicle(p: Params) -> Result<Vehicle, String> {
    Vehicle::new(p).map_err(|e| e.to_string())
}

fn parse_list(name: &str, s: &str) -> Result<Vec<f64>, String> {
    s.split(',').map(|v| v.trim().parse::<f64>().map_err(|_| format!("--{name}: '{v}' is not a number"))).collect()
}

fn vec_json(v: &[f64]) -> Value {
    json!(v)
}

fn state_slice(x: &State, n: usize) -> Vec<f64> {
    x.as_slice()[..n].to_vec()
}

fn matrix_json(m: &nalgebra::DMatrix<f64>) -> Value {
    Value::Array((0..m.nrows()).map(|i| json!((0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>())).collect())
}

fn model_name(n: usize) -> &'static str {
    if n == 5 { "rigid" } else { "flexible" }
}

fn run(cli: &Cli) -> CliResult {
    let c = &cli.common;
    match &cli.command {
        Command::Envelope(a) => envelope::run(c, a),
        Command::Lpv(a) => lpv::run(c, a),
        Command::Margins(a) => margins::run(c, a),
        Command::Eval { x, u } => cmd_eval(c, x, u),
        Command::Trim => cmd_trim(c),
        Command::Linearize { exact } => cmd_linearize(c, *exact),
        Command::Modes => cmd_modes(c),
        Command::Lqr { design, weights, integral, integral_weights } => {
            let s = RunSettings {
                design: design.map(Model::settings),
                integral: *integral,
                weights: weights.given(),
                q_int_v: integral_weights.q_int_v,
                q_int_h: integral_weights.q_int_h,
                ..base_settings(c)?
            };
            match s.validate(Purpose::Lqr)? {
                Validated::Lqr { design, mach, altitude, weights, integral: None } => {
                    cmd_lqr(c, design, mach, altitude, &weights)
                }
                Validated::Lqr { design, mach, altitude, weights, integral: Some(iw) } => {
                    cmd_lqi(c, design, mach, altitude, &weights, &iw)
                }
                _ => unreachable!("Purpose::Lqr"),
            }
        }
        Command::Simulate(a) => cmd_simulate(c, a),
        Command::Verdict(a) => {
            refuse_run_flags(c, "verdict")?;
            cmd_verdict(c, a)
        }
        Command::Scenario => {
            refuse_run_flags(c, "scenario")?;
            cmd_scenario(c)
        }
        Command::Paper { out } => {
            refuse_run_flags(c, "paper")?;
            paper::write(c.json, out).map_err(|e| e.to_string())
        }
    }
}

fn cmd_eval(c: &Common, xs: &str, us: &str) -> CliResult {
    let xv = parse_list("x", xs)?;
    let uv = parse_list("u", us)?;
    if xv.len() != 5 && xv.len() != 11 {
        return Err(format!("--x: expected 5 (rigid) or 11 (flexible) values, got {}", xv.len()));
    }
    if uv.len() != 2 {
        return Err(format!("--u: expected 2 values (phi,delta_e), got {}", uv.len()));
    }
    if c.mach_arg.is_some() || c.altitude_arg.is_some() {
        return Err("--mach and --altitude do not apply to eval: the state --x holds v and h".into());
    }
    let mut p = params(c)?;
    if xv.len() == 5 {
        p.modes = 0;
    } else if p.modes == 0 {
        return Err("--x has 11 values but the model is rigid (--rigid or modes=0): give 5".into());
    }
    let veh = vehicle(p)?;
    let mut x = State::zeros();
    x.as_mut_slice()[..xv.len()].copy_from_slice(&xv);
    let u = Input::new(uv[0], uv[1]);
    let (xdot, inter) = veh.evaluate(&x, &u).map_err(|e| e.to_string())?;
    let n = xv.len();
    let mut obj = serde_json::to_value(&inter).map_err(|e| e.to_string())?;
    let m = obj.as_object_mut().expect("struct");
    m.insert("model".into(), json!(model_name(n)));
    m.insert("x".into(), vec_json(&xv));
    m.insert("u".into(), vec_json(&uv));
    m.insert("xdot".into(), vec_json(&state_slice(&xdot, n)));
    if c.json {
        println!("{obj}");
    } else {
        println!("{} model", model_name(n));
        for i in 0..n {
            println!("  d{:<9}/dt = {:>24.16e}", STATE_NAMES[i], xdot[i]);
        }
        for (k, v) in m.iter() {
            if !matches!(k.as_str(), "x" | "u" | "xdot" | "model") {
                println!("  {k:<10} = {v}");
            }
        }
    }
    Ok(())
}

fn do_trim(c: &Common) -> Result<(Vehicle, analysis::Trim), String> {
    let (p, mach, altitude) = condition(c)?;
    let veh = vehicle(p)?;
    let t = trim(&veh, mach, altitude).map_err(|e| e.to_string())?;
    Ok((veh, t))
}

/// The JSON fields every trim-based command reports: model, flight condition, trim x and u, names.
fn trim_json(c: &Common, n: usize, t: &analysis::Trim) -> serde_json::Map<String, Value> {
    let v = json!({"model": model_name(n), "mach": c.mach, "altitude": c.altitude,
                   "x": state_slice(&t.x, n), "u": [t.u[0], t.u[1]],
                   "states": &STATE_NAMES[..n], "inputs": INPUT_NAMES});
    match v {
        Value::Object(m) => m,
        _ => unreachable!("an object literal"),
    }
}

fn cmd_trim(c: &Common) -> CliResult {
    let (veh, t) = do_trim(c)?;
    let n = veh.n_states();
    if c.json {
        let mut m = trim_json(c, n, &t);
        m.insert("residual".into(), json!(t.residual));
        m.insert("residual_max".into(), json!(t.residual_max));
        println!("{}", Value::Object(m));
    } else {
        println!(
            "{} trim at Mach {}, h = {} m (max scaled residual {:.2e})",
            model_name(n),
            c.mach,
            c.altitude,
            t.residual_max
        );
        for i in 0..n {
            println!("  {:<9} = {:>22.15}", STATE_NAMES[i], t.x[i]);
        }
        println!("  {:<9} = {:>22.15}\n  {:<9} = {:>22.15}", "phi", t.u[0], "delta_e", t.u[1]);
    }
    Ok(())
}

fn cmd_linearize(c: &Common, exact: bool) -> CliResult {
    let (veh, t) = do_trim(c)?;
    let lin = if exact { analysis::linearize_exact } else { linearize };
    let (a, b) = lin(&veh, &t.x, &t.u).map_err(|e| e.to_string())?;
    let n = veh.n_states();
    let method = if exact { "exact (forward-mode dual numbers)" } else { "central differences (S-10.2)" };
    if c.json {
        let mut m = trim_json(c, n, &t);
        m.insert("method".into(), json!(if exact { "exact" } else { "central-difference" }));
        m.insert("A".into(), matrix_json(&a));
        m.insert("B".into(), matrix_json(&b));
        println!("{}", Value::Object(m));
    } else {
        println!("linearization: {method}");
        println!("A ({n}x{n}), rows and columns {}", STATE_NAMES[..n].join(", "));
        for i in 0..n {
            println!("  {}", (0..n).map(|j| format!("{:>12.5e}", a[(i, j)])).collect::<Vec<_>>().join(" "));
        }
        println!("B ({n}x2), columns phi, delta_e");
        for i in 0..n {
            println!("  {:>12.5e} {:>12.5e}", b[(i, 0)], b[(i, 1)]);
        }
    }
    Ok(())
}

fn modes_json(m: &[analysis::Mode]) -> Value {
    serde_json::to_value(m).expect("modes serialize")
}

fn cmd_modes(c: &Common) -> CliResult {
    let (veh, t) = do_trim(c)?;
    let (a, _) = linearize(&veh, &t.x, &t.u).map_err(|e| e.to_string())?;
    let modes = classify(&a).ok_or("the eigenvalues of A did not converge (QR iteration)")?;
    if c.json {
        println!(
            "{}",
            json!({"model": model_name(veh.n_states()), "mach": c.mach, "altitude": c.altitude, "modes": modes_json(&modes)})
        );
    } else {
        println!("{} model at Mach {}, h = {} m", model_name(veh.n_states()), c.mach, c.altitude);
        println!("  {:<18} {:>12} {:>12} {:>10} {:>10}", "mode", "re", "im", "damping", "omega_n");
        for m in &modes {
            println!("  {:<18} {:>12.5} {:>12.5} {:>10.5} {:>10.5}", m.mode, m.re, m.im, m.damping, m.frequency);
        }
    }
    Ok(())
}

fn cmd_lqr(c: &Common, design: Params, mach: f64, altitude: f64, w: &Weights) -> CliResult {
    debug_assert_eq!((mach, altitude), (c.mach, c.altitude));
    let veh = vehicle(design)?;
    let l = analysis::design(&veh, c.mach, c.altitude, w).map_err(|e| e.to_string())?;
    let n = veh.n_states();
    let cl: Vec<Value> = l.closed_loop.iter().map(|(re, im)| json!({"re": re, "im": im})).collect();
    if c.json {
        println!(
            "{}",
            json!({"design": model_name(n), "mach": c.mach, "altitude": c.altitude,
                   "K": matrix_json(&l.k), "states": &STATE_NAMES[..n], "inputs": INPUT_NAMES,
                   "x_trim": state_slice(&l.x_trim, n), "u_trim": [l.u_trim[0], l.u_trim[1]],
                   "weights": w, "closed_loop": cl, "closed_loop_max_re": l.max_closed_loop_re(),
                   "riccati_residual": l.relative_residual, "A": matrix_json(&l.a), "B": matrix_json(&l.b)})
        );
    } else {
        println!("LQR on the {} model at Mach {}, h = {} m: u = u* + K (x - x*)", model_name(n), c.mach, c.altitude);
        for (i, name) in INPUT_NAMES.iter().enumerate() {
            println!(
                "  K[{name}] = [{}]",
                (0..n).map(|j| format!("{:.6e}", l.k[(i, j)])).collect::<Vec<_>>().join(", ")
            );
        }
        println!(
            "  closed-loop max Re = {:.6}, relative Riccati residual = {:.2e}",
            l.max_closed_loop_re(),
            l.relative_residual
        );
    }
    Ok(())
}

fn cmd_lqi(c: &Common, design: Params, mach: f64, altitude: f64, w: &Weights, iw: &IntegralWeights) -> CliResult {
    debug_assert_eq!((mach, altitude), (c.mach, c.altitude));
    let veh = vehicle(design)?;
    let l = analysis::design_lqi(&veh, c.mach, c.altitude, w, iw).map_err(|e| e.to_string())?;
    let n = l.n;
    let states: Vec<&str> = STATE_NAMES[..n].iter().chain(INTEGRATOR_NAMES.iter()).copied().collect();
    let cl: Vec<Value> = l.closed_loop.iter().map(|(re, im)| json!({"re": re, "im": im})).collect();
    if c.json {
        println!(
            "{}",
            json!({"design": model_name(n), "integral": true, "mach": c.mach, "altitude": c.altitude,
                   "K": matrix_json(&l.k), "Q": l.q.as_slice(), "R": l.r.as_slice(), "states": states,
                   "inputs": INPUT_NAMES, "x_trim": state_slice(&l.x_trim, n), "u_trim": [l.u_trim[0], l.u_trim[1]],
                   "weights": w, "integral_weights": iw, "closed_loop": cl,
                   "closed_loop_max_re": l.max_closed_loop_re(), "riccati_residual": l.relative_residual,
                   "A": matrix_json(&l.a), "B": matrix_json(&l.b)})
        );
    } else {
        println!(
            "LQI on the {} model at Mach {}, h = {} m: u = u* + K [x - x*; int_v; int_h]",
            model_name(n),
            c.mach,
            c.altitude
        );
        println!("  states: {}", states.join(", "));
        for (i, name) in INPUT_NAMES.iter().enumerate() {
            println!(
                "  K[{name}] = [{}]",
                (0..n + 2).map(|j| format!("{:.6e}", l.k[(i, j)])).collect::<Vec<_>>().join(", ")
            );
        }
        println!(
            "  closed-loop max Re = {:.6}, relative Riccati residual = {:.2e}",
            l.max_closed_loop_re(),
            l.relative_residual
        );
    }
    Ok(())
}

/// Read a CSV of rows of `ncols` numbers under a header line starting with `header` (the first
/// column time, non-decreasing). Each bad value is an error naming file, line, column and value.
fn read_table(
    flag: &str,
    path: &std::path::Path,
    header: &str,
    names: &[&str],
    check: impl Fn(usize, f64) -> Option<&'static str>,
) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{flag} {}: {e}", path.display()))?;
    let finite = |j: usize, v: f64| if v.is_finite() { check(j, v) } else { Some("expected a finite number") };
    read_table_text(flag, &path.display().to_string(), &text, header, names, None, finite)
}

/// The rows of a CSV text: every column of `names`, or only those in `used` (the others are
/// NaN and not parsed), each value passed through `check` (None: allowed).
fn read_table_text(
    flag: &str,
    source: &str,
    text: &str,
    header: &str,
    names: &[&str],
    used: Option<&[usize]>,
    check: impl Fn(usize, f64) -> Option<&'static str>,
) -> Result<Vec<Vec<f64>>, String> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || (i == 0 && line.starts_with(header)) {
            continue;
        }
        let at = || format!("{flag} {source} line {}", i + 1);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(format!(
                "{}: expected {} values ({}), got {}",
                at(),
                names.len(),
                names.join(","),
                cells.len()
            ));
        }
        let mut row = Vec::with_capacity(cells.len());
        for (j, cell) in cells.iter().enumerate() {
            if used.is_some_and(|u| !u.contains(&j)) {
                row.push(f64::NAN);
                continue;
            }
            let v: f64 = cell.parse().map_err(|_| format!("{}: {} = '{cell}' is not a number", at(), names[j]))?;
            if let Some(allowed) = check(j, v) {
                return Err(format!("{}: {} = {cell} is not allowed: {allowed}", at(), names[j]));
            }
            row.push(v);
        }
        if let Some(prev) = rows.last() {
            if row[0] < prev[0] {
                return Err(format!(
                    "{}: time {} is before the previous row's {}; times must not decrease",
                    at(),
                    row[0],
                    prev[0]
                ));
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(format!("{flag} {source}: no rows"));
    }
    Ok(rows)
}

/// The open-loop input table of `--inputs`: time,phi,delta_e with φ ≥ 0 (the plant FMU's range).
fn read_inputs(path: &std::path::Path) -> Result<Vec<(f64, Input)>, String> {
    let rows = read_table("--inputs", path, "time", &["time", "phi", "delta_e"], |j, v| {
        (j == 1 && v < 0.0).then_some("the fuel equivalence ratio must be >= 0")
    })?;
    Ok(rows.iter().map(|r| (r[0], Input::new(r[1], r[2]))).collect())
}

/// Run a closed loop as `simulate` does (shared with `paper`): the library's [`Scenario`].
pub(crate) fn run_loop(s: &Scenario, cfg: &SimConfig) -> Result<(State, SimResult), String> {
    let (setup, r) = s.run(cfg)?;
    Ok((setup.trim.x, r))
}

pub(crate) fn write_csv(path: &std::path::Path, r: &SimResult) -> std::io::Result<()> {
    write_csv_refs(path, r, None)
}

/// The trajectory CSV; with references, the columns v_ref,h_ref after delta_e.
pub(crate) fn write_csv_refs(
    path: &std::path::Path,
    r: &SimResult,
    refs: Option<(&[f64], &[f64])>,
) -> std::io::Result<()> {
    use std::io::Write;
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    let extra = if refs.is_some() { ",v_ref,h_ref" } else { "" };
    writeln!(f, "time,{},{}{extra}", STATE_NAMES.join(","), INPUT_NAMES.join(","))?;
    for k in 0..r.times.len() {
        let x = &r.states[k];
        write!(f, "{}", r.times[k])?;
        for v in x.iter() {
            write!(f, ",{v}")?;
        }
        write!(f, ",{},{}", r.inputs[k][0], r.inputs[k][1])?;
        if let Some((v, h)) = refs {
            write!(f, ",{},{}", v[k], h[k])?;
        }
        writeln!(f)?;
    }
    f.flush()
}

/// The run settings of `simulate`: every flag as given (unset ones `None`). The tables of
/// --inputs and --command-file are read here, after the checks that do not need them.
fn sim_settings(c: &Common, a: &SimArgs) -> Result<RunSettings, String> {
    let mut s = RunSettings {
        plant: a.plant.map(Model::settings),
        controller: a.controller.map(CtrlKind::settings),
        weights: a.weights.given(),
        q_int_v: a.integral_weights.q_int_v,
        q_int_h: a.integral_weights.q_int_h,
        step: a.step,
        duration: a.duration,
        tolerance: a.tolerance,
        ordering: a.ordering.map(|o| match o {
            OrderingArg::GaussSeidel => Ordering::GaussSeidel,
            OrderingArg::Jacobi => Ordering::Jacobi,
        }),
        first_input: a.first_input.map(|f| match f {
            FirstInput::State => settings::FirstInput::State,
            FirstInput::Trim => settings::FirstInput::Trim,
            FirstInput::Zero => settings::FirstInput::Zero,
        }),
        perturbation: [a.dv0, a.dalpha0, a.dq0, a.dh0, a.dtheta0],
        command: a.command.clone(),
        rate_v: a.rate_v,
        rate_h: a.rate_h,
        grid_mach: a.grid_mach.clone(),
        grid_altitude: a.grid_altitude.clone(),
        ..base_settings(c)?
    };
    // Validated once without the tables (placeholders of the right kind), so that a table
    // given where it does not apply is refused before the file is read.
    if let Some(path) = &a.command_file {
        s.command_file = Some((path.display().to_string(), vec![]));
    }
    if a.inputs.is_some() {
        s.inputs = Some(vec![(0.0, Input::zeros())]);
    }
    s.validate(Purpose::Simulate)?;
    if let Some(path) = &a.inputs {
        s.inputs = Some(read_inputs(path)?);
    }
    if let Some(path) = &a.command_file {
        s.command_file = Some((path.display().to_string(), command_file(path)?));
    }
    Ok(s)
}

fn cmd_simulate(c: &Common, a: &SimArgs) -> CliResult {
    match sim_settings(c, a)?.validate(Purpose::Simulate)? {
        Validated::Regulate { scenario, config } => {
            let (_, r) = run_loop(&scenario, &config)?;
            if let Some(fallback) = &r.integrator_fallback {
                eprintln!("waverider: warning: {fallback}");
            }
            if let Some(path) = &a.csv {
                write_csv(path, &r).map_err(|e| format!("--csv {}: {e}", path.display()))?;
            }
            print_sim(c, &config, &r, None);
        }
        Validated::Track { scenario, config, .. } => {
            let (_, t) = scenario.run(&config)?;
            for w in t.sim.integrator_fallback.iter().chain(&t.warnings) {
                eprintln!("waverider: warning: {w}");
            }
            if let Some(path) = &a.csv {
                write_csv_refs(path, &t.sim, Some((&t.v_ref, &t.h_ref)))
                    .map_err(|e| format!("--csv {}: {e}", path.display()))?;
            }
            print_sim(c, &config, &t.sim, Some(&t));
        }
        _ => unreachable!("Purpose::Simulate"),
    }
    Ok(())
}

/// The JSON or text summary of a run; `tracking` adds the tracking object and warnings.
fn print_sim(c: &Common, cfg: &SimConfig, r: &SimResult, tracking: Option<&TrackingResult>) {
    let e_final = *r.errors.last().unwrap_or(&f64::NAN);
    if c.json {
        println!("{}", waverider::sim::summary_json(cfg, r, tracking));
    } else {
        println!("verdict: {}", r.verdict.as_str());
        if let (Some(t), Some(why)) = (r.diverged_at, &r.reason) {
            println!("diverged at t = {t:.3} s: {why}");
        }
        println!("steps: {}, e(t_end) = {:.5}", r.steps, e_final);
        if let Some(t) = tracking {
            let m = &t.tracking;
            let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
            println!(
                "tracking: |v - v_ref| = {:.4} m/s, |h - h_ref| = {:.4} m, settling v/h = {} / {} s, overshoot v/h = {} / {} %",
                m.v_error,
                m.h_error,
                opt(m.settling_time_v),
                opt(m.settling_time_h),
                opt(m.overshoot_v),
                opt(m.overshoot_h)
            );
            println!(
                "          peak |alpha - alpha*| = {:.5} rad, detachment margin = {:.4} rad ({}), limit bound: {}",
                m.peak_alpha_error, m.detachment_margin, m.detachment_surface, m.limit_bound
            );
        }
    }
}

/// The targets of --command-file: a CSV `time,v,h` ([`waverider::sim::command::read_segments`]).
fn command_file(path: &std::path::Path) -> Result<Vec<Segment>, String> {
    let at = format!("--command-file {}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| format!("{at}: {e}"))?;
    waverider::sim::command::read_segments(&text).map_err(|e| format!("{at} {e}"))
}

fn cmd_verdict(c: &Common, a: &VerdictArgs) -> CliResult {
    let xt = parse_list("x-trim", &a.x_trim)?;
    Trajectory::check_x_trim(&xt)?; // before reading: its length is the table's width
    let n = xt.len();
    let (source, bytes) = if a.csv.as_os_str() == "-" {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin(), &mut bytes).map_err(|e| format!("--csv -: {e}"))?;
        ("stdin".to_string(), bytes)
    } else {
        let bytes = std::fs::read(&a.csv).map_err(|e| format!("--csv {}: {e}", a.csv.display()))?;
        (a.csv.display().to_string(), bytes)
    };
    // Each row: the time, then the n states in STATE_NAMES order.
    let rows: Vec<Vec<f64>> = match a.format {
        TableFormat::F64 => {
            let width = 8 * (n + 1);
            if bytes.is_empty() || bytes.len() % width != 0 {
                return Err(format!(
                    "--csv {source}: {} bytes is not a whole number of rows of {} f64 (time and {n} states)",
                    bytes.len(),
                    n + 1
                ));
            }
            let values: Vec<f64> =
                bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
            values.chunks_exact(n + 1).map(<[f64]>::to_vec).collect()
        }
        TableFormat::Csv => {
            let text = String::from_utf8(bytes).map_err(|_| format!("--csv {source}: not UTF-8 text"))?;
            let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').map(str::trim).collect();
            if header.first() != Some(&"time") {
                return Err(format!("--csv {source}: the first line must be a header starting with 'time'"));
            }
            let cols: Vec<usize> = STATE_NAMES[..n]
                .iter()
                .map(|name| {
                    header
                        .iter()
                        .position(|h| h == name)
                        .ok_or_else(|| format!("--csv {source}: no column '{name}' in the header"))
                })
                .collect::<Result<_, _>>()?;
            // Only the time and the state columns are read; a non-finite state is a divergence there.
            let used: Vec<usize> = std::iter::once(0).chain(cols.iter().copied()).collect();
            let table = read_table_text("--csv", &source, &text, "time", &header, Some(&used), |j, v| {
                (j == 0 && !v.is_finite()).then_some("expected a finite time in s")
            })?;
            table.iter().map(|r| used.iter().map(|&c| r[c]).collect()).collect()
        }
    };
    let reference = match a.reference {
        ReferenceArg::Trim => Reference::Trim,
        ReferenceArg::Settle => Reference::Settle,
    };
    let refs: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
    let located = |e: ScenarioError| match e {
        ScenarioError::TrajectoryTime { row, value } => {
            format!("--csv {source} row {}: time = {value} is not allowed: expected a finite time in s", row + 1)
        }
        ScenarioError::EmptyTrajectory => format!("--csv {source}: no rows"),
        e => e.to_string(),
    };
    let traj = Trajectory::new(&refs, &xt).map_err(located)?;
    let (rule, j) = traj.judge(a.duration, reference, a.discard_at.map(|t| (t, a.discard_reason.clone())))?;
    if c.json {
        println!("{}", waverider::sim::scenario::judgement_description(&traj, &rule, &j));
    } else {
        println!("verdict: {}", j.verdict.as_str());
        if let (Some(t), Some(why)) = (j.diverged_at, &j.reason) {
            println!("diverged at t = {t:.3} s: {why}");
        }
        println!("e(t_end) from the trim = {:.5}, peak |alpha - alpha*| = {:.5} rad", j.e_final, j.peak_alpha_error);
    }
    Ok(())
}

/// One of the README's tracking scenarios with the `simulate` arguments that fly it.
struct ListedScenario {
    name: &'static str,
    scenario: TrackingScenario,
    horizon: f64,
    controller: &'static str,
    /// `--command`'s value.
    command: String,
    /// The `simulate` arguments (after `waverider`, without `--json`).
    args: Vec<String>,
}

impl ListedScenario {
    /// The command line: `waverider ARGS --json`.
    fn command_line(&self) -> String {
        format!("waverider {} --json", self.args.join(" "))
    }

    fn json(&self) -> Value {
        let s = &self.scenario;
        json!({"name": self.name, "mach": s.mach, "altitude": s.altitude, "plant": "flexible",
               "controller": self.controller, "command": self.command, "segments": s.profile,
               "rate_v": s.shaping.rate_v, "rate_h": s.shaping.rate_h, "duration": self.horizon,
               "args": self.args, "simulate": self.command_line()})
    }
}

/// The README's tracking scenarios ([`TrackingScenario::readme`]) as `simulate` flies them: the
/// flight condition, `--controller`, `--command` (each number in Rust's shortest round-trip
/// form, so it parses back to the same f64), the rate limits and `--duration`. Each argument
/// list is parsed back by simulate's own parser and built by its own builder
/// ([`sim_settings`]); a scenario that does not come back field for field equal (plant,
/// design model, law and grid, weights, integrator weights, limits, start, perturbation,
/// command, shaping) or with another horizon is an error, not a wrong command line.
fn tracking_scenarios() -> Result<Vec<ListedScenario>, String> {
    let mut out = vec![];
    for (name, s, horizon) in TrackingScenario::readme()? {
        let controller = match (&s.law, s.design.modes) {
            (LawSpec::Scheduled { .. }, _) => "lqi-scheduled",
            (LawSpec::Single, 0) => "lqi-rigid",
            (LawSpec::Single, _) => "lqi-flexible",
        };
        let command = s.profile.iter().map(|g| format!("{}:{}:{}", g.time, g.v, g.h)).collect::<Vec<_>>().join(",");
        let args: Vec<String> = [
            "simulate",
            "--mach",
            &s.mach.to_string(),
            "--altitude",
            &s.altitude.to_string(),
            "--controller",
            controller,
            "--command",
            &command,
            "--duration",
            &horizon.to_string(),
            "--rate-v",
            &s.shaping.rate_v.to_string(),
            "--rate-h",
            &s.shaping.rate_h.to_string(),
        ]
        .iter()
        .map(|a| a.to_string())
        .collect();
        let listed = ListedScenario { name, scenario: s, horizon, controller, command, args };
        let back = rebuild(&listed.args).map_err(|e| format!("tracking scenario {name}: {e}"))?;
        if back != (listed.scenario.clone(), horizon) {
            return Err(format!(
                "tracking scenario {name}: not expressible by simulate's flags: `{}` flies {back:?}, the scenario is {:?} for {horizon} s",
                listed.command_line(),
                listed.scenario
            ));
        }
        out.push(listed);
    }
    Ok(out)
}

/// The scenario and horizon that `waverider ARGS` (a `simulate` with an lqi-* controller) flies.
fn rebuild(args: &[String]) -> Result<(TrackingScenario, f64), String> {
    let mut cli = Cli::try_parse_from(std::iter::once("waverider".to_string()).chain(args.iter().cloned()))
        .map_err(|e| e.to_string().lines().next().unwrap_or("invalid arguments").to_string())?;
    resolve_flight_condition(&mut cli)?;
    let Command::Simulate(a) = &cli.command else {
        return Err("not a simulate command".into());
    };
    match sim_settings(&cli.common, a)?.validate(Purpose::Simulate)? {
        Validated::Track { scenario, config, .. } => Ok((*scenario, config.duration)),
        _ => Err("not an lqi-* controller".into()),
    }
}

fn cmd_scenario(c: &Common) -> CliResult {
    let mut v = waverider::sim::scenario::nominal_description();
    v["tracking"] = json!(tracking_scenarios()?.iter().map(ListedScenario::json).collect::<Vec<_>>());
    if c.json {
        println!("{v}");
    } else {
        println!("{}", serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?);
    }
    Ok(())
}
