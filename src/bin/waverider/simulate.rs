//! `waverider simulate`: the native sampled-data closed loop (MODEL.md S-10.5): its flags, their
//! run settings, the run and its summary; [`run_loop`] is shared with `paper`.

use crate::common::{ActuatorArgs, CliResult, Common, CtrlKind, IntegralWeightArgs, Model, WeightArgs, base_settings};
use crate::output::{write_csv, write_csv_refs};
use crate::tables::read_table;
use clap::{Args, ValueEnum};
use waverider::model::{Input, State};
use waverider::settings::{self as settings, Purpose, RunSettings, Validated};
use waverider::sim::{Ordering, Scenario, Segment, SimConfig, SimResult, TrackingResult};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum FirstInput {
    State,
    Trim,
    Zero,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum OrderingArg {
    GaussSeidel,
    Jacobi,
}

#[derive(Args, Clone)]
pub(crate) struct SimArgs {
    /// Plant model (default flexible; --rigid: rigid).
    #[arg(long, value_enum)]
    pub(crate) plant: Option<Model>,
    /// Controller: LQR designed on the rigid or flexible model, LQI, or none (open loop)
    /// (default flexible; --rigid: rigid).
    #[arg(long, value_enum)]
    pub(crate) controller: Option<CtrlKind>,
    /// Communication step h [s], in (0, 0.5] (default 0.005).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) step: Option<f64>,
    /// Horizon T [s] (default 30). When T is not a whole number of steps, the last step is
    /// shorter and ends exactly at T (the JSON's `last_step`).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) duration: Option<f64>,
    /// Master algorithm (default gauss-seidel).
    #[arg(long, value_enum)]
    pub(crate) ordering: Option<OrderingArg>,
    /// Jacobi: the input on the first interval is the controller's trim u* (libcosim's
    /// convention: the plant's first step sees the controller's initialization output) or
    /// u* + K (x(0) - x*) (MODEL.md S-10.5, default), or zero (fmpy's SSP runner: every
    /// connector starts at 0, so the plant's first step sees phi = delta_e = 0).
    #[arg(long, value_enum)]
    pub(crate) first_input: Option<FirstInput>,
    /// Initial speed perturbation [m/s] (default 10; 0 when a command is given).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) dv0: Option<f64>,
    /// Initial angle-of-attack perturbation [rad] (default 0.01; 0 when a command is given).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) dalpha0: Option<f64>,
    /// Initial pitch-rate perturbation [rad/s].
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) dq0: Option<f64>,
    /// Initial altitude perturbation [m].
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) dh0: Option<f64>,
    /// Initial pitch-angle perturbation [rad].
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) dtheta0: Option<f64>,
    /// Open-loop input table (CSV with header time,phi,delta_e), with --controller none.
    #[arg(long)]
    pub(crate) inputs: Option<std::path::PathBuf>,
    /// Integrator tolerance relative to the per-state scale of MODEL.md (S-10.5), in
    /// [1e-14, 1e-3] (default 1e-8).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) tolerance: Option<f64>,
    /// Write the trajectory as CSV.
    #[arg(long)]
    pub(crate) csv: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    #[command(flatten)]
    pub(crate) integral_weights: IntegralWeightArgs,
    /// Targets T:V:H[,T:V:H...]: from time T s on, v = V m/s and h = H m (absolute), shaped by
    /// the rate limits (--rate-v, --rate-h); needs an lqi-* controller.
    #[arg(long, conflicts_with = "command_file", allow_hyphen_values = true)]
    pub(crate) command: Option<String>,
    /// The targets as a CSV with header time,v,h.
    #[arg(long)]
    pub(crate) command_file: Option<std::path::PathBuf>,
    /// Command shaping: largest |dv_ref/dt| [m/s^2] (default 2; lqi-* only).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) rate_v: Option<f64>,
    /// Command shaping: largest |dh_ref/dt| [m/s] (default 20; lqi-* only).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) rate_h: Option<f64>,
    /// Design grid of lqi-scheduled, Mach A:B:STEP (default 7:9:0.5).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) grid_mach: Option<String>,
    /// Design grid of lqi-scheduled, altitude A:B:STEP in m (default 24000:30000:1000).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) grid_altitude: Option<String>,
    #[command(flatten)]
    pub(crate) actuators: ActuatorArgs,
}

/// The open-loop input table of `--inputs`: time,phi,delta_e with φ ≥ 0 (the plant FMU's range).
pub(crate) fn read_inputs(path: &std::path::Path) -> Result<Vec<(f64, Input)>, String> {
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

/// The run settings of `simulate`: every flag as given (unset ones `None`). The tables of
/// --inputs and --command-file are read here, after the checks that do not need them.
pub(crate) fn sim_settings(c: &Common, a: &SimArgs) -> Result<RunSettings, String> {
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
        actuators: a.actuators.given()?,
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

pub(crate) fn cmd_simulate(c: &Common, a: &SimArgs) -> CliResult {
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
pub(crate) fn print_sim(c: &Common, cfg: &SimConfig, r: &SimResult, tracking: Option<&TrackingResult>) {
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
pub(crate) fn command_file(path: &std::path::Path) -> Result<Vec<Segment>, String> {
    let at = format!("--command-file {}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| format!("{at}: {e}"))?;
    waverider::sim::command::read_segments(&text).map_err(|e| format!("{at} {e}"))
}

pub(crate) fn run(c: &Common, a: &SimArgs) -> CliResult {
    cmd_simulate(c, a)
}
