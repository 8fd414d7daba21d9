//! `waverider margins [--design rigid|flexible] [--integral] [--controller lqi-scheduled]
//! [--plant rigid|flexible] [--mach M --altitude H] [--step H_S] [--plot FILE.png] [--json]`:
//! the stability margins at the plant input of `analysis::margins`, continuous and sampled,
//! printed as a table or as the JSON of DESIGN.md "Margins"; with `--plot` a Bode/Nyquist figure
//! of the two loop-at-a-time loop transfers (drawn by `examples/plot_margins.py`, embedded in the
//! binary, with the interpreter of `waverider paper`: `$WAVERIDER_PYTHON`, else
//! `.venv/bin/python`, else `python3`; the frequency responses are handed over on stdin).

use crate::common::{ActuatorArgs, Common, params};
use clap::{Args, ValueEnum};
use serde_json::{Value, json};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use waverider::analysis::actuated::analyse_actuated;
use waverider::analysis::margins::{DEFAULT_STEP, Law, Margins, Report, analyse};
use waverider::analysis::{IntegralWeights, Weights};
use waverider::model::Vehicle;
use waverider::sim::tracking::OUTPUT_LIMITS;

const PLOT_SCRIPT: &str = include_str!("../../../examples/plot_margins.py");

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum MarginModel {
    Rigid,
    Flexible,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum MarginController {
    // The LQI gain schedule over the default grid, interpolated at the condition.
    LqiScheduled,
}

/// `margins`: the design (LQR, or with --integral the LQI, or the scheduled LQI) at the flight
/// condition on the plant.
#[derive(Args, Clone)]
pub(crate) struct MarginsArgs {
    /// Design model of the controller: rigid|flexible (default flexible)
    #[arg(long, value_enum, default_value_t = MarginModel::Flexible, value_name = "MODEL", hide_possible_values = true, hide_default_value = true)]
    design: MarginModel,
    /// The LQI (integrals of v - v_ref and h - h_ref) instead of the LQR
    #[arg(long, conflicts_with = "controller")]
    integral: bool,
    /// lqi-scheduled: the scheduled LQI (default grid), not a design here
    #[arg(long, value_enum, value_name = "CTRL", hide_possible_values = true)]
    controller: Option<MarginController>,
    /// The plant: rigid|flexible (default: the design model)
    #[arg(long, value_enum, value_name = "MODEL", hide_possible_values = true)]
    plant: Option<MarginModel>,
    /// Sample time of the sampled loop (zero-order hold) [s] (default 0.005)
    #[arg(long, default_value_t = DEFAULT_STEP, allow_hyphen_values = true, value_name = "H", hide_default_value = true)]
    step: f64,
    /// Write a Bode/Nyquist figure of the loop transfers to this PNG
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    actuators: ActuatorArgs,
}

fn vehicle(c: &Common, m: MarginModel) -> Result<Vehicle, String> {
    let mut p = params(c)?;
    if m == MarginModel::Rigid {
        p.modes = 0;
    }
    Vehicle::new(p).map_err(|e| e.to_string())
}

pub(crate) fn run(c: &Common, a: &MarginsArgs) -> Result<(), String> {
    if c.rigid || c.flexible {
        return Err("margins takes --design and --plant, not --rigid/--flexible".into());
    }
    waverider::settings::check_condition(c.mach, c.altitude).map_err(|e| e.to_string())?;
    let law = match (a.integral, a.controller) {
        (_, Some(MarginController::LqiScheduled)) => Law::LqiScheduled,
        (true, None) => Law::Lqi,
        (false, None) => Law::Lqr,
    };
    let design = vehicle(c, a.design)?;
    let plant = vehicle(c, a.plant.unwrap_or(a.design))?;
    let actuators = a.actuators.resolve()?;
    // The step, the delay and the trim in the servo's limits are checked by analyse_actuated.
    let r = analyse_actuated(
        &design,
        &plant,
        law,
        c.mach,
        c.altitude,
        a.step,
        &Weights::default(),
        &IntegralWeights::default(),
        &OUTPUT_LIMITS,
        actuators.as_ref(),
    )?;
    if let Some(path) = &a.plot {
        plot(path, &r)?;
    }
    if c.json {
        println!("{}", serde_json::to_value(&r).map_err(|e| e.to_string())?);
        return Ok(());
    }
    println!(
        "{} design ({}) on the {} plant at Ma {} / {} m, margins at the plant input",
        r.design, r.controller, r.plant, r.mach, r.altitude
    );
    if let Some(n) = &r.note {
        println!("  note: {n}");
    }
    for (name, m) in
        [("continuous loop", &r.continuous), (&*format!("sampled loop (ZOH, h = {} s)", r.step), &r.sampled)]
    {
        print_margins(name, m);
    }
    if let Some(path) = &a.plot {
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn f(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn print_margins(name: &str, m: &Margins) {
    let (Some(loops), Some(disk)) = (&m.loops, &m.disk) else {
        let why = match (m.closed_loop_max_re, m.closed_loop_spectral_radius) {
            (Some(re), _) => format!("closed-loop max Re = {re:.4} 1/s"),
            (_, Some(r)) => format!("closed-loop spectral radius = {r:.6}"),
            _ => "closed-loop eigenvalues not computed".into(),
        };
        println!("{name}: UNSTABLE ({why}): no margins");
        return;
    };
    println!("{name}:");
    println!("  input     GM lower [dB]  GM upper [dB]  PM [deg]  delay [s]  w_gc [rad/s]  w_pc [rad/s]");
    for l in loops {
        println!(
            "  {:<8}  {:>13}  {:>13}  {:>8}  {:>9}  {:>12}  {:>12}",
            l.input,
            f(l.gain_margin_db[0], 2),
            f(l.gain_margin_db[1], 2),
            f(l.phase_margin_deg, 2),
            f(l.delay_margin_s, 4),
            f(l.gain_crossover_rad_s, 4),
            f(l.phase_crossover_rad_s, 4)
        );
    }
    println!(
        "  disk margin (both inputs, balanced): alpha_max {}, gain {} .. {} dB, phase +-{} deg",
        f(disk.alpha_max, 4),
        f(disk.gain_margin_db[0], 2),
        f(disk.gain_margin_db[1], 2),
        f(disk.phase_margin_deg, 2)
    );
    println!("  delay margin, one delay on both inputs: {} s", f(m.delay_margin_both_s, 4));
}

/// The loop-at-a-time frequency responses of both loops (continuous and sampled) and the margins,
/// for the plot script.
fn plot_data(r: &Report) -> Value {
    let loops: Vec<Value> = r
        .loops
        .iter()
        .map(|lm| {
            let w: Vec<f64> = lm.grid().into_iter().step_by(4).collect();
            let resp: Vec<Value> = (0..2)
                .map(|i| {
                    let l: Vec<_> = w.iter().map(|&w| lm.siso(i, w)).collect();
                    json!({"re": l.iter().map(|z| z.re).collect::<Vec<_>>(), "im": l.iter().map(|z| z.im).collect::<Vec<_>>()})
                })
                .collect();
            json!({"w": w, "L": resp})
        })
        .collect();
    json!({"report": r, "loops": loops})
}

fn plot(path: &Path, r: &Report) -> Result<(), String> {
    let python = std::env::var("WAVERIDER_PYTHON").ok().unwrap_or_else(|| {
        if Path::new(".venv/bin/python").exists() { ".venv/bin/python".into() } else { "python3".into() }
    });
    let fail = |e: String| {
        format!("--plot {}: '{python}' failed: {e} (needs matplotlib; set WAVERIDER_PYTHON)", path.display())
    };
    let mut child = std::process::Command::new(&python)
        .arg("-c")
        .arg(PLOT_SCRIPT)
        .arg(path)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .map_err(|e| fail(e.to_string()))?;
    child
        .stdin
        .take()
        .expect("piped")
        .write_all(plot_data(r).to_string().as_bytes())
        .map_err(|e| fail(e.to_string()))?;
    match child.wait() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(fail(s.to_string())),
        Err(e) => Err(fail(e.to_string())),
    }
}

/// The paper report's robustness section (`waverider paper`): the margins of the paper's rigid
/// LQR (MODEL.md (S-10.4)) at Ma 8 / 26 km on the rigid and on the flexible plant, beside the
/// flexible LQR on the flexible plant, continuous and sampled at 5 ms.
pub(crate) fn paper_section(mach: f64, altitude: f64) -> Result<String, String> {
    use std::fmt::Write as _;
    let rigid = Vehicle::new(waverider::model::Params::rigid()).map_err(|e| e.to_string())?;
    let flex = Vehicle::new(waverider::model::Params::default()).map_err(|e| e.to_string())?;
    let mut s = format!(
        "\n## Robustness (issue 26): margins at the plant input, Ma {mach} / {} km\n\n\
         Loop-at-a-time (one input broken, the other closed): gain margins lower/upper [dB], phase \
         margin [deg], delay margin [s]; the balanced disk margin α_max of both inputs at once; the \
         delay margin of one delay on both inputs. The sampled loop holds the input for 5 ms (ZOH). \
         The paper's rigid LQR, whose design model has no aeroelastic modes, does not stabilize the \
         flexible plant: it has no margins at all.\n\n\
         | design on plant | loop | φ: GM [dB], PM, delay | δe: GM [dB], PM, delay | disk α_max | delay, both [s] |\n\
         |---|---|---|---|---|---|\n",
        altitude / 1000.0
    );
    let cases = [
        ("rigid LQR on the rigid plant", &rigid, &rigid),
        ("rigid LQR on the flexible plant", &rigid, &flex),
        ("flexible LQR on the flexible plant", &flex, &flex),
    ];
    for (label, d, p) in cases {
        let r = analyse(
            d,
            p,
            Law::Lqr,
            mach,
            altitude,
            DEFAULT_STEP,
            &Weights::default(),
            &IntegralWeights::default(),
            &OUTPUT_LIMITS,
        )?;
        for (kind, m) in [("continuous", &r.continuous), ("sampled, 5 ms", &r.sampled)] {
            let _ = match (&m.loops, &m.disk) {
                (Some(l), Some(disk)) => {
                    let cell = |l: &waverider::analysis::margins::LoopMargins| {
                        format!(
                            "{} / {}, {}°, {} s",
                            f(l.gain_margin_db[0], 2),
                            f(l.gain_margin_db[1], 2),
                            f(l.phase_margin_deg, 1),
                            f(l.delay_margin_s, 4)
                        )
                    };
                    writeln!(
                        s,
                        "| {label} | {kind} | {} | {} | {} | {} |",
                        cell(&l[0]),
                        cell(&l[1]),
                        f(disk.alpha_max, 4),
                        f(m.delay_margin_both_s, 4)
                    )
                }
                _ => {
                    let why = match (m.closed_loop_max_re, m.closed_loop_spectral_radius) {
                        (Some(re), _) => format!("max Re = {re:+.4} 1/s"),
                        (_, Some(rho)) => format!("spectral radius {rho:.6}"),
                        _ => String::new(),
                    };
                    writeln!(s, "| {label} | {kind} | unstable ({why}): no margins | | | |")
                }
            };
        }
    }
    let _ = writeln!(
        s,
        "\nReproduced by `waverider margins --design rigid`, `waverider margins --design rigid --plant flexible` \
         and `waverider margins --design flexible` (`--json` for every field, `--plot FILE.png` for the Bode/Nyquist figure)."
    );
    Ok(s)
}
