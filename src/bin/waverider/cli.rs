//! `waverider/cli.rs`: the parser: the shared flags ([`Common`]) and one subcommand per module,
//! each variant holding its module's arguments (`paper`'s one flag is inline: `paper` uses
//! `scenario`, whose tracking scenarios parse `simulate` command lines with this parser).

use crate::common::Common;
use clap::{Parser, Subcommand};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};

#[derive(Parser)]
#[command(
    name = "waverider",
    version,
    about = "Flexible air-breathing hypersonic vehicle model (Xiao, Zhang & Lu 2015 / Bolender-Doman)"
)]
pub(crate) struct Cli {
    #[command(flatten)]
    pub(crate) common: Common,
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Right-hand side and intermediate quantities at a state and input.
    Eval(crate::eval::EvalArgs),
    /// Trim state and inputs at the flight condition.
    Trim,
    /// A and B of the linearization about the trim: the central differences of MODEL.md (S-10.2),
    /// or with --exact forward-mode dual numbers (the path of the plant FMU's
    /// fmi2GetDirectionalDerivative).
    Linearize(crate::linearize::LinearizeArgs),
    /// Open-loop eigenvalues with damping, natural frequency and mode name.
    Modes(crate::modes::ModesArgs),
    /// LQR gain (u = u* + K (x - x*)) and closed-loop eigenvalues.
    Lqr(crate::lqr::LqrArgs),
    /// Native sampled-data closed loop (MODEL.md S-10.5).
    Simulate(Box<crate::simulate::SimArgs>),
    /// The nominal scenario and the verdict rule (the library's one definition), for programs that
    /// fly the loop elsewhere: design condition, perturbation, step, horizon, thresholds, scale.
    Scenario,
    /// The verdict of a trajectory by the rule of MODEL.md S-10.5 (the one definition the native
    /// loop uses): for loops flown elsewhere, e.g. through the FMUs with fmpy.
    Verdict(crate::verdict::VerdictArgs),
    /// The trimmable envelope over Mach x altitude: per point the trim or the cause of no trim,
    /// short-period root, aeroelastic modes, thrust margin, LQR existence; CSV, JSON, PNG maps.
    Envelope(crate::envelope::EnvelopeArgs),
    /// The LPV model of the envelope: trims and A, B over Mach x altitude (NPZ and JSON).
    Lpv(crate::lpv::LpvArgs),
    /// Stability margins at the plant input (loop-at-a-time, disk, delay), continuous and sampled.
    Margins(crate::margins::MarginsArgs),
    /// The paper's Tables 1-5 and Figs. 5-9 side by side with the model's, as a Markdown report.
    Paper {
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: std::path::PathBuf,
    },
}

/// --mach and --altitude as numbers (every command but `envelope`, whose grids they are), with
/// the design condition as the default.
pub(crate) fn resolve_flight_condition(cli: &mut Cli) -> Result<(), String> {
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
