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
    /// Plant model: rigid|flexible (default flexible)
    #[arg(long, value_enum, value_name = "MODEL", hide_possible_values = true)]
    pub(crate) plant: Option<Model>,
    /// rigid|flexible (LQR), lqi-rigid|lqi-flexible|lqi-scheduled, none
    #[arg(long, value_enum, value_name = "CTRL", hide_possible_values = true)]
    pub(crate) controller: Option<CtrlKind>,
    /// Communication step [s], in (0, 0.5] (default 0.005)
    #[arg(long, allow_hyphen_values = true, value_name = "H")]
    pub(crate) step: Option<f64>,
    /// Horizon [s] (default 30; a shorter last step ends at T)
    #[arg(long, allow_hyphen_values = true, value_name = "T")]
    pub(crate) duration: Option<f64>,
    /// Master: gauss-seidel (default) or jacobi
    #[arg(long, value_enum, value_name = "ORDER", hide_possible_values = true)]
    pub(crate) ordering: Option<OrderingArg>,
    /// Jacobi's 1st input: state (default), trim (libcosim), zero (fmpy)
    #[arg(long, value_enum, value_name = "U0", hide_possible_values = true)]
    pub(crate) first_input: Option<FirstInput>,
    /// Start perturbation of v [m/s] (default 10; 0 with a command)
    #[arg(long, allow_hyphen_values = true, value_name = "DV")]
    pub(crate) dv0: Option<f64>,
    /// Start perturbation of alpha [rad] (default 0.01; 0 with a command)
    #[arg(long, allow_hyphen_values = true, value_name = "DA")]
    pub(crate) dalpha0: Option<f64>,
    /// Start perturbation of q [rad/s] (default 0)
    #[arg(long, allow_hyphen_values = true, value_name = "DQ")]
    pub(crate) dq0: Option<f64>,
    /// Start perturbation of h [m] (default 0)
    #[arg(long, allow_hyphen_values = true, value_name = "DH")]
    pub(crate) dh0: Option<f64>,
    /// Start perturbation of theta [rad] (default 0)
    #[arg(long, allow_hyphen_values = true, value_name = "DT")]
    pub(crate) dtheta0: Option<f64>,
    /// Open-loop input table, CSV time,phi,delta_e (--controller none)
    #[arg(long, value_name = "FILE")]
    pub(crate) inputs: Option<std::path::PathBuf>,
    /// Integrator tolerance, in [1e-14, 1e-3] (default 1e-8)
    #[arg(long, allow_hyphen_values = true, value_name = "TOL")]
    pub(crate) tolerance: Option<f64>,
    /// Write the trajectory as CSV
    #[arg(long, value_name = "FILE")]
    pub(crate) csv: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    #[command(flatten)]
    pub(crate) integral_weights: IntegralWeightArgs,
    /// Targets T:V:H[,...]: from T [s] on v = V [m/s], h = H [m] (lqi-*)
    #[arg(long, conflicts_with = "command_file", allow_hyphen_values = true, value_name = "T:V:H")]
    pub(crate) command: Option<String>,
    /// The targets as a CSV time,v,h
    #[arg(long, value_name = "FILE")]
    pub(crate) command_file: Option<std::path::PathBuf>,
    /// Command shaping: largest |dv_ref/dt| [m/s^2] (default 2)
    #[arg(long, allow_hyphen_values = true, value_name = "R")]
    pub(crate) rate_v: Option<f64>,
    /// Command shaping: largest |dh_ref/dt| [m/s] (default 20)
    #[arg(long, allow_hyphen_values = true, value_name = "R")]
    pub(crate) rate_h: Option<f64>,
    /// lqi-scheduled's Mach grid (default 7:9:0.5)
    #[arg(long, allow_hyphen_values = true, value_name = "A:B:STEP")]
    pub(crate) grid_mach: Option<String>,
    /// lqi-scheduled's altitude grid [m] (default 24000:30000:1000)
    #[arg(long, allow_hyphen_values = true, value_name = "A:B:STEP")]
    pub(crate) grid_altitude: Option<String>,
    #[command(flatten)]
    pub(crate) actuators: ActuatorArgs,
}

/// The open-loop input table of `--inputs`: time,phi,delta_e, each input in the run settings'
/// range ([`waverider::settings::input_range`], the plant FMU's).
pub(crate) fn read_inputs(path: &std::path::Path) -> Result<Vec<(f64, Input)>, String> {
    let rows = read_table("--inputs", path, "time", &["time", "phi", "delta_e"], |j, v| {
        if j == 0 { None } else { waverider::settings::input_range(j - 1, v).err() }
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
