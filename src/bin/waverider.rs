#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]
//! `waverider`: the command line that reproduces the seed paper's analyses (DESIGN.md "The CLI").
//!
//! Every command takes the flight condition (`--mach`, `--altitude`), the model (`--rigid` or
//! `--flexible`, default flexible), any parameter (`--set name=value`, MODEL.md §11 names) and
//! `--json`. Bad input exits with status 2 and one line on stderr.

mod envelope;
mod lpv;
mod margins;
mod paper;

use clap::{Args, Parser, Subcommand, ValueEnum};
use serde_json::{Value, json};
use std::process::ExitCode;
use waverider::analysis::lqi::INTEGRATOR_NAMES;
use waverider::analysis::schedule::{default_grid, parse_range};
use waverider::analysis::{self, IntegralWeights, Weights, classify, linearize, trim};
use waverider::model::{INPUT_NAMES, Input, Params, STATE_NAMES, State, Vehicle};
use waverider::sim::command::parse_segments;
use waverider::sim::scenario::{
    DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION, ScenarioError, Trajectory, check_config,
    check_flight_condition, check_perturbation,
};
use waverider::sim::tracking::OUTPUT_LIMITS;
use waverider::sim::{
    Drive, IntegratorSettings, LawSpec, Ordering, Reference, Scenario, Segment, Shaping, SimConfig, SimResult,
    TrackingResult, TrackingScenario,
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
    /// Use the rigid (5-state) model.
    #[arg(long, global = true, conflicts_with = "flexible")]
    rigid: bool,
    /// Use the flexible (11-state) model (default).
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
        /// Design model.
        #[arg(long, value_enum, default_value_t = Model::Flexible)]
        design: Model,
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

impl CtrlKind {
    fn is_lqi(self) -> bool {
        matches!(self, CtrlKind::LqiRigid | CtrlKind::LqiFlexible | CtrlKind::LqiScheduled)
    }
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

/// The LQR weights; defaults are [`Weights::default`] (MODEL.md (S-10.4)), the one definition.
#[derive(Args, Clone)]
struct WeightArgs {
    #[arg(long, default_value_t = Weights::default().q_v, allow_hyphen_values = true)]
    q_v: f64,
    #[arg(long, default_value_t = Weights::default().q_alpha, allow_hyphen_values = true)]
    q_alpha: f64,
    #[arg(long, default_value_t = Weights::default().q_q, allow_hyphen_values = true)]
    q_q: f64,
    #[arg(long, default_value_t = Weights::default().q_h, allow_hyphen_values = true)]
    q_h: f64,
    #[arg(long, default_value_t = Weights::default().q_theta, allow_hyphen_values = true)]
    q_theta: f64,
    #[arg(long, default_value_t = Weights::default().q_eta, allow_hyphen_values = true)]
    q_eta: f64,
    #[arg(long, default_value_t = Weights::default().r_phi, allow_hyphen_values = true)]
    r_phi: f64,
    #[arg(long, default_value_t = Weights::default().r_delta_e, allow_hyphen_values = true)]
    r_delta_e: f64,
}

/// The LQI integrator weights; defaults are [`IntegralWeights::default`], the one definition.
#[derive(Args, Clone)]
struct IntegralWeightArgs {
    /// Weight of int_v (LQI) [1/m^2].
    #[arg(long, default_value_t = IntegralWeights::default().q_int_v, allow_hyphen_values = true)]
    q_int_v: f64,
    /// Weight of int_h (LQI) [1/(m s)^2].
    #[arg(long, default_value_t = IntegralWeights::default().q_int_h, allow_hyphen_values = true)]
    q_int_h: f64,
}

impl IntegralWeightArgs {
    fn weights(&self) -> IntegralWeights {
        IntegralWeights { q_int_v: self.q_int_v, q_int_h: self.q_int_h }
    }
}

impl WeightArgs {
    fn weights(&self) -> Weights {
        Weights {
            q_v: self.q_v,
            q_alpha: self.q_alpha,
            q_q: self.q_q,
            q_h: self.q_h,
            q_theta: self.q_theta,
            q_eta: self.q_eta,
            r_phi: self.r_phi,
            r_delta_e: self.r_delta_e,
        }
    }
}

#[derive(Args, Clone)]
struct SimArgs {
    /// Plant model.
    #[arg(long, value_enum, default_value_t = Model::Flexible)]
    plant: Model,
    /// Controller: LQR designed on the rigid or flexible model, or none (open loop).
    #[arg(long, value_enum, default_value_t = CtrlKind::Flexible)]
    controller: CtrlKind,
    /// Communication step h [s].
    #[arg(long, default_value_t = SimConfig::default().step, allow_hyphen_values = true)]
    step: f64,
    /// Horizon T [s]. When T is not a whole number of steps, the last step is shorter and ends
    /// exactly at T (the JSON's `last_step`).
    #[arg(long, default_value_t = SimConfig::default().duration, allow_hyphen_values = true)]
    duration: f64,
    /// Master algorithm.
    #[arg(long, value_enum, default_value_t = OrderingArg::GaussSeidel)]
    ordering: OrderingArg,
    /// Jacobi: the input on the first interval is the controller's trim u* (libcosim's
    /// convention: the plant's first step sees the controller's initialization output) or
    /// u* + K (x(0) - x*) (MODEL.md S-10.5, default), or zero (fmpy's SSP runner: every
    /// connector starts at 0, so the plant's first step sees phi = delta_e = 0).
    #[arg(long, value_enum, default_value_t = FirstInput::State)]
    first_input: FirstInput,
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
    /// Integrator tolerance relative to the per-state scale of MODEL.md (S-10.5).
    #[arg(long, default_value_t = IntegratorSettings::default().tolerance, allow_hyphen_values = true)]
    tolerance: f64,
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
    /// Command shaping: largest |dv_ref/dt| [m/s^2].
    #[arg(long, default_value_t = Shaping::default().rate_v, allow_hyphen_values = true)]
    rate_v: f64,
    /// Command shaping: largest |dh_ref/dt| [m/s].
    #[arg(long, default_value_t = Shaping::default().rate_h, allow_hyphen_values = true)]
    rate_h: f64,
    /// Design grid of lqi-scheduled, Mach A:B:STEP (default 7:9:0.5).
    #[arg(long)]
    grid_mach: Option<String>,
    /// Design grid of lqi-scheduled, altitude A:B:STEP in m (default 24000:30000:1000).
    #[arg(long)]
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

/// Parameters from --set, with `modes` forced to 0 for the rigid model.
fn params(common: &Common, model: Option<Model>) -> Result<Params, String> {
    let mut p = Params::default();
    for s in &common.set {
        let (name, value) = s.split_once('=').ok_or_else(|| format!("--set {s}: expected NAME=VALUE"))?;
        if name.trim() == DESIGN_MODEL {
            continue;
        }
        p.set(name.trim(), value).map_err(|e| format!("--set {s}: {e}"))?;
    }
    let rigid = match model {
        Some(m) => m == Model::Rigid,
        None => common.rigid,
    };
    if rigid {
        p.modes = 0;
    }
    Ok(p)
}

/// `--set design_model=rigid|flexible`: the design model of `simulate --controller lqi-scheduled`.
const DESIGN_MODEL: &str = "design_model";

fn design_model_set(common: &Common) -> Result<Option<Model>, String> {
    let mut m = None;
    for s in &common.set {
        if let Some((name, value)) = s.split_once('=') {
            if name.trim() == DESIGN_MODEL {
                m = Some(match value.trim() {
                    "rigid" => Model::Rigid,
                    "flexible" => Model::Flexible,
                    v => {
                        return Err(format!(
                            "--set {s}: design_model = '{v}' is not allowed: expected rigid or flexible"
                        ));
                    }
                });
            }
        }
    }
    Ok(m)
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
    if let Command::Envelope(a) = &cli.command {
        return envelope::run(c, a);
    }
    if let Command::Lpv(a) = &cli.command {
        return lpv::run(c, a);
    }
    check_flight_condition(c.mach, c.altitude)?;
    let lqi_scheduled = matches!(&cli.command, Command::Simulate(a) if a.controller == CtrlKind::LqiScheduled);
    if design_model_set(c)?.is_some() && !lqi_scheduled {
        return Err("--set design_model applies to simulate --controller lqi-scheduled only".into());
    }
    match &cli.command {
        Command::Eval { x, u } => cmd_eval(c, x, u),
        Command::Trim => cmd_trim(c),
        Command::Linearize { exact } => cmd_linearize(c, *exact),
        Command::Modes => cmd_modes(c),
        Command::Lqr { design, weights, integral: false, .. } => cmd_lqr(c, *design, &weights.weights()),
        Command::Lqr { design, weights, integral: true, integral_weights } => {
            cmd_lqi(c, *design, &weights.weights(), &integral_weights.weights())
        }
        Command::Simulate(a) => cmd_simulate(c, a),
        Command::Verdict(a) => cmd_verdict(c, a),
        Command::Scenario => cmd_scenario(c),
        Command::Envelope(_) | Command::Lpv(_) => unreachable!("handled above"),
        Command::Margins(a) => margins::run(c, a),
        Command::Paper { out } => paper::write(c.json, out).map_err(|e| e.to_string()),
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
    let mut p = params(c, None)?;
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
    let veh = vehicle(params(c, None)?)?;
    let t = trim(&veh, c.mach, c.altitude).map_err(|e| e.to_string())?;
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

fn cmd_lqr(c: &Common, design: Model, w: &Weights) -> CliResult {
    let veh = vehicle(params(c, Some(design))?)?;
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

fn cmd_lqi(c: &Common, design: Model, w: &Weights, iw: &IntegralWeights) -> CliResult {
    let veh = vehicle(params(c, Some(design))?)?;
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

fn cmd_simulate(c: &Common, a: &SimArgs) -> CliResult {
    let cfg = sim_config(a);
    let open_loop = a.controller == CtrlKind::None;
    check_config(&cfg, open_loop)?;
    let tracking = a.command.is_some() || a.command_file.is_some();
    if tracking && !a.controller.is_lqi() {
        return Err("--command and --command-file need an lqi-* controller".into());
    }
    let perturbation = perturbation(a, tracking)?;
    let plant = params(c, Some(a.plant))?;
    let lqr = match a.controller {
        CtrlKind::Rigid => Some((params(c, Some(Model::Rigid))?, a.weights.weights())),
        CtrlKind::Flexible => Some((params(c, Some(Model::Flexible))?, a.weights.weights())),
        CtrlKind::None => None,
        CtrlKind::LqiRigid | CtrlKind::LqiFlexible | CtrlKind::LqiScheduled => {
            Drive::check_combination(true, a.inputs.is_some())?;
            return cmd_track(c, a, plant, perturbation);
        }
    };
    // Before the table is read: the conflict is the error, not a missing file.
    Drive::check_combination(lqr.is_some(), a.inputs.is_some())?;
    let inputs = a.inputs.as_ref().map(|p| read_inputs(p)).transpose()?;
    let drive = Drive::from_options(lqr, inputs)?;
    let scenario = Scenario { plant, drive, mach: c.mach, altitude: c.altitude, perturbation };
    let (_, r) = run_loop(&scenario, &cfg)?;
    if let Some(fallback) = &r.integrator_fallback {
        eprintln!("waverider: warning: {fallback}");
    }
    if let Some(path) = &a.csv {
        write_csv(path, &r).map_err(|e| format!("--csv {}: {e}", path.display()))?;
    }
    print_sim(c, a, &cfg, &r, None);
    Ok(())
}

/// The start perturbation: --dv0 .. --dtheta0 over the nominal one (none for a tracking run).
fn perturbation(a: &SimArgs, tracking: bool) -> Result<[f64; 5], String> {
    let given = [a.dv0, a.dalpha0, a.dq0, a.dh0, a.dtheta0];
    let mut perturbation = if tracking { [0.0; 5] } else { NOMINAL_PERTURBATION };
    for (i, v) in given.iter().enumerate() {
        if let Some(v) = v {
            perturbation[i] = *v;
        }
    }
    check_perturbation(&perturbation)?;
    Ok(perturbation)
}

fn sim_config(a: &SimArgs) -> SimConfig {
    SimConfig {
        step: a.step,
        duration: a.duration,
        ordering: match a.ordering {
            OrderingArg::GaussSeidel => Ordering::GaussSeidel,
            OrderingArg::Jacobi => Ordering::Jacobi,
        },
        integrator: IntegratorSettings { tolerance: a.tolerance, ..Default::default() },
        stop_on_divergence: true,
        first_input_trim: a.first_input == FirstInput::Trim,
        first_input_zero: a.first_input == FirstInput::Zero,
    }
}

/// The JSON or text summary of a run; `tracking` adds the tracking object and warnings.
fn print_sim(c: &Common, a: &SimArgs, cfg: &SimConfig, r: &SimResult, tracking: Option<&TrackingResult>) {
    let e_final = *r.errors.last().unwrap_or(&f64::NAN);
    if c.json {
        let mut v = json!({"verdict": r.verdict.as_str(), "diverged_at": r.diverged_at, "reason": r.reason,
               "steps": r.steps, "ordering": cfg.ordering.as_str(), "step": a.step, "duration": a.duration,
               "last_step": r.last_step, "e_final": e_final, "t_final": r.times.last(),
               "rhs_evaluations": r.rhs_evaluations, "integrator_fallback": r.integrator_fallback});
        if let Some(t) = tracking {
            v["verdict_reference"] = json!(t.verdict_reference);
            v["tracking"] = json!(t.tracking);
            v["warnings"] = json!(t.warnings);
        }
        println!("{v}");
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

/// The targets of --command or --command-file (none: hold the start trim).
fn command_segments(a: &SimArgs) -> Result<Vec<Segment>, String> {
    if let Some(s) = &a.command {
        return parse_segments(s).map_err(|e| format!("--command {e}"));
    }
    if let Some(path) = &a.command_file {
        let rows = read_table("--command-file", path, "time", &["time", "v", "h"], |j, v| match j {
            0 if v < 0.0 => Some("expected a time >= 0"),
            1 if v <= 0.0 => Some("expected a speed > 0"),
            _ => None,
        })?;
        return Ok(rows.iter().map(|r| Segment { time: r[0], v: r[1], h: r[2] }).collect());
    }
    Ok(vec![])
}

/// `simulate` with an LQI controller: the tracking loop of `sim::tracking`.
fn cmd_track(c: &Common, a: &SimArgs, plant: Params, perturbation: [f64; 5]) -> CliResult {
    let scenario = tracking_scenario(c, a, plant, perturbation)?;
    let cfg = sim_config(a);
    let (_, t) = scenario.run(&cfg)?;
    for w in t.sim.integrator_fallback.iter().chain(&t.warnings) {
        eprintln!("waverider: warning: {w}");
    }
    if let Some(path) = &a.csv {
        write_csv_refs(path, &t.sim, Some((&t.v_ref, &t.h_ref)))
            .map_err(|e| format!("--csv {}: {e}", path.display()))?;
    }
    print_sim(c, a, &cfg, &t.sim, Some(&t));
    Ok(())
}

/// The tracking scenario that `simulate` with an lqi-* controller flies: the one builder of
/// `cmd_track` and of [`tracking_scenarios`]' round trip.
fn tracking_scenario(
    c: &Common,
    a: &SimArgs,
    plant: Params,
    perturbation: [f64; 5],
) -> Result<TrackingScenario, String> {
    let design_model = match a.controller {
        CtrlKind::LqiRigid => Model::Rigid,
        CtrlKind::LqiFlexible => Model::Flexible,
        _ => design_model_set(c)?.unwrap_or(Model::Flexible),
    };
    let law = if a.controller == CtrlKind::LqiScheduled {
        let (dm, dh) = default_grid();
        let machs = a.grid_mach.as_deref().map(parse_range).transpose().map_err(|e| format!("--grid-mach {e}"))?;
        let alts =
            a.grid_altitude.as_deref().map(parse_range).transpose().map_err(|e| format!("--grid-altitude {e}"))?;
        LawSpec::Scheduled { machs: machs.unwrap_or(dm), altitudes: alts.unwrap_or(dh) }
    } else {
        if a.grid_mach.is_some() || a.grid_altitude.is_some() {
            return Err("--grid-mach and --grid-altitude need --controller lqi-scheduled".into());
        }
        LawSpec::Single
    };
    Ok(TrackingScenario {
        plant,
        design: params(c, Some(design_model))?,
        law,
        weights: a.weights.weights(),
        integral: a.integral_weights.weights(),
        limits: OUTPUT_LIMITS,
        mach: c.mach,
        altitude: c.altitude,
        perturbation,
        profile: command_segments(a)?,
        shaping: Shaping { rate_v: a.rate_v, rate_h: a.rate_h },
    })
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
/// ([`tracking_scenario`]); a scenario that does not come back field for field equal (plant,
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
    if !a.controller.is_lqi() {
        return Err("not an lqi-* controller".into());
    }
    let plant = params(&cli.common, Some(a.plant))?;
    let perturbation = perturbation(a, true)?;
    Ok((tracking_scenario(&cli.common, a, plant, perturbation)?, a.duration))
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
