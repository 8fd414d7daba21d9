//! `waverider/cli.rs`: the parser: the shared flags ([`Common`]) and one subcommand per module,
//! each variant holding its module's arguments (`paper`'s one flag is inline: `paper` uses
//! `scenario`, whose tracking scenarios parse `simulate` command lines with this parser).

use crate::common::Common;
use clap::{Parser, Subcommand};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};

/// Where the documentation is (the end of every help).
macro_rules! book {
    () => {
        "Documentation: the book in docs/ (make docs: target/book/index.html); commands: docs/cli.md"
    };
}
/// --mach and --altitude for the commands at one flight condition.
macro_rules! point {
    () => {
        "Flight condition: --mach M (default 8) and --altitude H [m] (default 26000), numbers.\n"
    };
}
/// --mach and --altitude for the commands over a grid (the defaults: `analysis::envelope::ENVELOPE_GRID`).
fn grid_help() -> String {
    use waverider::analysis::envelope::envelope_grid_text as grid;
    format!(
        "Grids: --mach A:B:STEP (default {}), --altitude A:B:STEP [m] (default {});\n\
         both ends included when (B - A)/STEP is an integer; A:A:STEP is one point.\n{}",
        grid(0),
        grid(1),
        book!()
    )
}
/// The hidden weight flags of `lqr` and `simulate`, named once.
macro_rules! weights {
    () => {
        "LQR weights (MODEL.md S-10.4): --q-v --q-alpha --q-q --q-h --q-theta --q-eta --r-phi --r-delta-e\n\
         LQI weights: --q-int-v --q-int-h (default 1e-4 [1/m^2], 1e-6 [1/(m s)^2])\n"
    };
}
#[derive(Parser)]
#[command(
    name = "waverider",
    version,
    about = "Flexible air-breathing hypersonic vehicle model (Xiao, Zhang & Lu 2015 / Bolender-Doman)",
    after_help = concat!(
        "Flight condition: --mach, --altitude: numbers, or grids A:B:STEP for envelope, lpv.\n",
        book!()
    )
)]
pub(crate) struct Cli {
    #[command(flatten)]
    pub(crate) common: Common,
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Right-hand side and intermediate quantities at a state and input
    #[command(after_help = concat!("Flight condition: --mach and --altitude are refused (the state --x holds v and h).\n", book!()))]
    Eval(crate::eval::EvalArgs),
    /// Trim state and inputs at the flight condition
    #[command(after_help = concat!(point!(), book!()))]
    Trim,
    /// A and B about the trim: (S-10.2) central differences, or --exact dual numbers
    #[command(after_help = concat!(point!(), book!()))]
    Linearize(crate::linearize::LinearizeArgs),
    /// Open-loop eigenvalues with damping, natural frequency and mode name
    #[command(after_help = concat!(point!(), book!()))]
    Modes(crate::modes::ModesArgs),
    /// LQR (or --integral LQI) gain, u = u* + K (x - x*), and closed-loop eigenvalues
    #[command(after_help = concat!(point!(), weights!(), book!()))]
    Lqr(crate::lqr::LqrArgs),
    /// Native sampled-data closed loop (MODEL.md S-10.5)
    #[command(after_help = concat!(point!(), weights!(), book!()))]
    Simulate(Box<crate::simulate::SimArgs>),
    /// The nominal and tracking scenarios and the verdict rule, for loops flown elsewhere
    #[command(after_help = concat!("Flight condition: --mach and --altitude do not apply (the scenarios' own).\n", book!()))]
    Scenario,
    /// The verdict (MODEL.md S-10.5) of a trajectory flown elsewhere, e.g. with fmpy
    #[command(after_help = concat!("Flight condition: --mach and --altitude do not apply (--x-trim gives the trim).\n", book!()))]
    Verdict(crate::verdict::VerdictArgs),
    /// The trimmable envelope over Mach x altitude (trim, modes, margins); CSV, JSON, PNG
    #[command(after_help = grid_help())]
    Envelope(crate::envelope::EnvelopeArgs),
    /// The LPV model: trims and A, B over Mach x altitude (NPZ and JSON)
    #[command(after_help = grid_help())]
    Lpv(crate::lpv::LpvArgs),
    /// Stability margins at the plant input (loop-at-a-time, disk, delay)
    #[command(after_help = concat!(point!(), book!()))]
    Margins(crate::margins::MarginsArgs),
    /// The paper's Tables 1-5 and Figs. 5-9 beside the model's, as a Markdown report
    #[command(after_help = concat!("Flight condition: --mach and --altitude do not apply (the paper's points).\n", book!()))]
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
