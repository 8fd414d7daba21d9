//! `waverider envelope --mach A:B:STEP --altitude A:B:STEP [--rigid|--flexible] [--set ...]
//! [--out DIR] [--json]`: the trimmable envelope of `analysis::envelope`, printed as a summary or
//! JSON, and with `--out` written as `envelope.csv`, `envelope.json` and the PNG maps
//! `envelope_*.png` (drawn by `examples/plot_envelope.py`, embedded in the binary, with the
//! interpreter of `waverider paper`: `$WAVERIDER_PYTHON`, else `.venv/bin/python`, else
//! `python3`).

use crate::{Common, EnvelopeArgs, params};
use std::io::Write as _;
use std::path::Path;
use waverider::analysis::Weights;
use waverider::analysis::envelope::{Envelope, Options, envelope};
use waverider::analysis::schedule::parse_range;
use waverider::sim::tracking::OUTPUT_LIMITS;

const PLOT_SCRIPT: &str = include_str!("../../examples/plot_envelope.py");

pub(crate) fn run(c: &Common, a: &EnvelopeArgs) -> Result<(), String> {
    let machs = parse_range(c.mach_arg.as_deref().unwrap_or("6:10:0.25")).map_err(|e| format!("--mach {e}"))?;
    let alts =
        parse_range(c.altitude_arg.as_deref().unwrap_or("20000:34000:500")).map_err(|e| format!("--altitude {e}"))?;
    waverider::settings::check_grid(&machs, &alts)?;
    let p = params(c)?;
    let opt = Options { limits: OUTPUT_LIMITS, lqr: !a.no_lqr, weights: Weights::default() };
    let t0 = std::time::Instant::now();
    let env = envelope(&p, &machs, &alts, &opt)?;
    let elapsed = t0.elapsed().as_secs_f64();
    let value = serde_json::to_value(&env).map_err(|e| e.to_string())?;
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| format!("--out {}: {e}", dir.display()))?;
        std::fs::write(dir.join("envelope.json"), value.to_string())
            .map_err(|e| format!("--out {}: {e}", dir.display()))?;
        write_csv(&dir.join("envelope.csv"), &env).map_err(|e| format!("--out {}: {e}", dir.display()))?;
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

fn write_csv(path: &Path, env: &Envelope) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        f,
        "mach,altitude,trim,cause,alpha,phi,delta_e,eta1,eta2,eta3,short_period,ae1_frequency,ae1_damping,ae2_frequency,ae2_damping,ae3_frequency,ae3_damping,thrust_margin,thrust_margin_status,lqr,method,note"
    )?;
    for p in &env.points {
        let x = p.x.as_deref();
        let xi = |i: usize| x.and_then(|x| x.get(i).copied());
        let ae = |k: usize, f: bool| p.aeroelastic.get(k).map(|m| if f { m.frequency } else { m.damping });
        let quote = |s: &str| format!("\"{}\"", s.replace('"', "'"));
        writeln!(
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
