//! `waverider envelope --mach A:B:STEP --altitude A:B:STEP [--rigid|--flexible] [--set ...]
//! [--out DIR] [--json]`: the trimmable envelope of `analysis::envelope`, printed as a summary or
//! JSON, and with `--out` written as `envelope.csv`, `envelope.json` and the PNG maps
//! `envelope_*.png` (drawn by `examples/plot_envelope.py`, embedded in the binary, with the
//! interpreter of `waverider paper`: `$WAVERIDER_PYTHON`, else `.venv/bin/python`, else
//! `python3`). With `--margins` the CSV and the JSON gain the columns `disk_alpha_max`,
//! `delay_margin_phi_s`, `delay_margin_delta_e_s`, `delay_margin_both_s` (the sampled loop's, 5 ms,
//! of the scheduled LQI at each flyable point; `analysis::margins::schedule_margins`) and the PNGs
//! their maps; without it the outputs are as before.

use crate::common::{Common, params};
use clap::Args;
use std::io::Write as _;
use std::path::Path;
use waverider::analysis::Weights;
use waverider::analysis::envelope::{Envelope, Options, envelope, envelope_grid_text};
use waverider::analysis::schedule::parse_range;
use waverider::sim::tracking::OUTPUT_LIMITS;

const PLOT_SCRIPT: &str = include_str!("../../../examples/plot_envelope.py");

/// `envelope` takes the grids from the global --mach and --altitude as A:B:STEP (both ends
/// included when (B - A)/STEP is an integer; A:A:STEP is one point).
#[derive(Args, Clone)]
pub(crate) struct EnvelopeArgs {
    /// Write envelope.csv, envelope.json and envelope_*.png into DIR
    #[arg(long, value_name = "DIR")]
    pub(crate) out: Option<std::path::PathBuf>,
    /// Skip the LQR design at each point (`lqr` is then false everywhere)
    #[arg(long)]
    pub(crate) no_lqr: bool,
    /// Add the scheduled LQI's sampled-loop margins at each flyable point
    #[arg(long)]
    pub(crate) margins: bool,
}

pub(crate) fn run(c: &Common, a: &EnvelopeArgs) -> Result<(), String> {
    let grid = |arg: &Option<String>, axis| arg.clone().unwrap_or_else(|| envelope_grid_text(axis));
    let machs = parse_range(&grid(&c.mach_arg, 0)).map_err(|e| format!("--mach {e}"))?;
    let alts = parse_range(&grid(&c.altitude_arg, 1)).map_err(|e| format!("--altitude {e}"))?;
    waverider::settings::check_grid(&machs, &alts)?;
    let p = params(c)?;
    let opt = Options { limits: OUTPUT_LIMITS, lqr: !a.no_lqr, weights: Weights::default() };
    let t0 = std::time::Instant::now();
    let env = envelope(&p, &machs, &alts, &opt)?;
    let elapsed = t0.elapsed().as_secs_f64();
    let mut value = serde_json::to_value(&env).map_err(|e| e.to_string())?;
    let margins = if a.margins { Some(margin_columns(&p, &env)?) } else { None };
    if let Some(cols) = &margins {
        for (pt, row) in value["points"].as_array_mut().expect("points").iter_mut().zip(cols) {
            for (name, v) in MARGIN_COLUMNS.iter().zip(row) {
                pt[*name] = serde_json::json!(v);
            }
        }
    }
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| format!("--out {}: {e}", dir.display()))?;
        std::fs::write(dir.join("envelope.json"), value.to_string())
            .map_err(|e| format!("--out {}: {e}", dir.display()))?;
        write_csv(&dir.join("envelope.csv"), &env, margins.as_deref())
            .map_err(|e| format!("--out {}: {e}", dir.display()))?;
        plot(dir)?;
    }
    if c.json {
        println!("{value}");
    } else {
        let trimmed = env.points.iter().filter(|p| p.trim).count();
        println!(
            "{} envelope: {} points ({} Mach x {} altitudes), {trimmed} trimmed within the controller limits, {:.3} s",
            env.model,
            env.points.len(),
            machs.len(),
            alts.len(),
            elapsed
        );
        let mut causes: Vec<(String, usize)> = vec![];
        for p in env.points.iter().filter_map(|p| p.cause.clone()) {
            match causes.iter_mut().find(|c| c.0 == p) {
                Some(c) => c.1 += 1,
                None => causes.push((p, 1)),
            }
        }
        for (cause, n) in causes {
            println!("  {n:>5} x {cause}");
        }
        for p in env.points.iter().filter(|p| p.note.is_some()) {
            println!("  Ma {} / {} m: {}", p.mach, p.altitude, p.note.as_deref().unwrap_or(""));
        }
        if let Some(dir) = &a.out {
            println!("wrote {}/envelope.csv, envelope.json, envelope_*.png", dir.display());
        }
    }
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// The `--margins` columns (DESIGN.md "Margins"), after the others.
const MARGIN_COLUMNS: [&str; 4] =
    ["disk_alpha_max", "delay_margin_phi_s", "delay_margin_delta_e_s", "delay_margin_both_s"];

/// `--margins`: the sampled loop's (5 ms) disk margin, loop-at-a-time delay margins and common
/// delay margin of both inputs of the scheduled LQI (designed on the envelope's model over the
/// default grid) at each flyable point, i.e. with `trim` true (a trim inside the controller limits,
/// not choked: `analysis::schedule::flyability`); None elsewhere, and where a margin does not
/// exist or the loop is unstable.
fn margin_columns(p: &waverider::model::Params, env: &Envelope) -> Result<Vec<[Option<f64>; 4]>, String> {
    use waverider::model::{Input, State, Vehicle};
    let veh = Vehicle::new(p.clone()).map_err(|e| e.to_string())?;
    let points: Vec<_> = env
        .points
        .iter()
        .map(|pt| {
            let trim = pt.trim.then(|| {
                let mut x = State::zeros();
                let xv = pt.x.as_deref().expect("a flyable point has a trim state");
                x.as_mut_slice()[..xv.len()].copy_from_slice(xv);
                let u = pt.u.expect("a flyable point has a trim input");
                (x, Input::new(u[0], u[1]))
            });
            (pt.mach, pt.altitude, trim)
        })
        .collect();
    let m = waverider::analysis::margins::schedule_margins(
        &veh,
        &veh,
        &points,
        waverider::analysis::margins::DEFAULT_STEP,
        &Weights::default(),
        &waverider::analysis::IntegralWeights::default(),
        &OUTPUT_LIMITS,
    )?;
    Ok(m.into_iter()
        .map(|m| {
            let Some(m) = m else { return [None; 4] };
            let delay = |i: usize| m.loops.as_ref().and_then(|l| l[i].delay_margin_s);
            [m.disk.as_ref().and_then(|d| d.alpha_max), delay(0), delay(1), m.delay_margin_both_s]
        })
        .collect())
}

fn write_csv(path: &Path, env: &Envelope, margins: Option<&[[Option<f64>; 4]]>) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    write!(
        f,
        "mach,altitude,trim,cause,alpha,phi,delta_e,eta1,eta2,eta3,short_period,ae1_frequency,ae1_damping,ae2_frequency,ae2_damping,ae3_frequency,ae3_damping,thrust_margin,thrust_margin_status,lqr,method,note"
    )?;
    if margins.is_some() {
        write!(f, ",{}", MARGIN_COLUMNS.join(","))?;
    }
    writeln!(f)?;
    for (k, p) in env.points.iter().enumerate() {
        let x = p.x.as_deref();
        let xi = |i: usize| x.and_then(|x| x.get(i).copied());
        let ae = |k: usize, f: bool| p.aeroelastic.get(k).map(|m| if f { m.frequency } else { m.damping });
        let quote = |s: &str| format!("\"{}\"", s.replace('"', "'"));
        write!(
            f,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            p.mach,
            p.altitude,
            p.trim,
            p.cause.as_deref().map(quote).unwrap_or_default(),
            opt(xi(1)),
            opt(p.u.map(|u| u[0])),
            opt(p.u.map(|u| u[1])),
            opt(xi(5)),
            opt(xi(7)),
            opt(xi(9)),
            opt(p.short_period),
            opt(ae(0, true)),
            opt(ae(0, false)),
            opt(ae(1, true)),
            opt(ae(1, false)),
            opt(ae(2, true)),
            opt(ae(2, false)),
            opt(p.thrust_margin),
            p.thrust_margin_status.as_deref().map(quote).unwrap_or_default(),
            p.lqr,
            p.method.unwrap_or(""),
            p.note.as_deref().map(quote).unwrap_or_default()
        )?;
        if let Some(m) = margins {
            write!(f, ",{},{},{},{}", opt(m[k][0]), opt(m[k][1]), opt(m[k][2]), opt(m[k][3]))?;
        }
        writeln!(f)?;
    }
    f.flush()
}

fn plot(dir: &Path) -> Result<(), String> {
    let script = dir.join("plot_envelope.py");
    std::fs::write(&script, PLOT_SCRIPT).map_err(|e| format!("--out {}: {e}", dir.display()))?;
    let python = std::env::var("WAVERIDER_PYTHON").ok().unwrap_or_else(|| {
        if Path::new(".venv/bin/python").exists() { ".venv/bin/python".into() } else { "python3".into() }
    });
    let status = std::process::Command::new(&python).arg(&script).arg(dir).stdout(std::process::Stdio::null()).status();
    match status {
        Ok(s) if s.success() => Ok(()),
        _ => Err(format!(
            "envelope.csv and envelope.json written, but the maps were not: '{python} {}' failed (needs matplotlib; set WAVERIDER_PYTHON)",
            script.display()
        )),
    }
}
