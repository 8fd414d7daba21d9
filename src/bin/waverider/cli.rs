//! `waverider/cli.rs`: the parser: the shared flags ([`Common`]) and one subcommand per module,
//! each variant holding its module's arguments (`paper`'s one flag is inline: `paper` uses
//! `scenario`, whose tracking scenarios parse `simulate` command lines with this parser).

use crate::common::Common;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};

/// Where the documentation is (the end of every help).
macro_rules! book {
    () => {
        "Specification: docs/spec/MODEL.md. Commands: docs/cli.md.\n\
         Documentation: the book in docs/ (make docs: target/book/index.html)"
    };
}
/// The after-help of a command at one flight condition: --mach and --altitude with the design
/// point (`sim::start::DESIGN_MACH`, `DESIGN_ALTITUDE`) as the default, then `more` and the book.
fn point_help(more: &str) -> String {
    format!(
        "Flight condition: --mach M (default {DESIGN_MACH}) and --altitude H [m] (default {DESIGN_ALTITUDE}), numbers.\n{more}{}",
        book!()
    )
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
    #[command(after_help = point_help(""))]
    Trim,
    /// A and B about the trim: (S-10.2) central differences, or --exact dual numbers
    #[command(after_help = point_help(""))]
    Linearize(crate::linearize::LinearizeArgs),
    /// Open-loop eigenvalues with damping, natural frequency and mode name
    #[command(after_help = point_help(""))]
    Modes(crate::modes::ModesArgs),
    /// LQR (or --integral LQI) gain, u = u* + K (x - x*), and closed-loop eigenvalues
    #[command(after_help = point_help(weights!()))]
    Lqr(crate::lqr::LqrArgs),
    /// Native sampled-data closed loop (MODEL.md S-10.5)
    #[command(after_help = point_help(weights!()))]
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
    #[command(after_help = point_help(""))]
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

/// The help line of --mach and of --altitude in the subcommand `name`'s own help: the flags are
/// global (one definition in [`Common`], read by [`resolve_flight_condition`]), but what they take
/// differs: a number, a grid (envelope, lpv), or nothing.
/// The defaults are the constants' (the envelope's grid, the design point), so the help cannot drift.
fn condition_help(name: &str) -> (String, String) {
    use waverider::analysis::envelope::envelope_grid_text as grid;
    let both = |text: &str| (text.to_string(), text.to_string());
    match name {
        "envelope" | "lpv" => (
            format!("Mach grid A:B:STEP (default {})", grid(0)),
            format!("Altitude grid A:B:STEP [m] (default {})", grid(1)),
        ),
        "eval" => both("Refused here: the state --x holds v and h"),
        "scenario" | "verdict" | "paper" => both("Does not apply to this command"),
        _ => (format!("Mach number (default {DESIGN_MACH})"), format!("Altitude [m] (default {DESIGN_ALTITUDE})")),
    }
}

/// The parser with each subcommand's own help line for --mach and --altitude ([`condition_help`]):
/// each subcommand gets its own copy of the two global flags (same id, so clap does not propagate
/// the top-level one into it, and its value still reaches [`Common`]) with that help.
pub(crate) fn command() -> clap::Command {
    let mut cmd = Cli::command();
    let flag = |id: &str| cmd.get_arguments().find(|a| a.get_id() == id).cloned().expect("a flag of Common");
    let (mach_flag, altitude_flag) = (flag("mach_arg"), flag("altitude_arg"));
    let names: Vec<String> = cmd.get_subcommands().map(|s| s.get_name().to_string()).collect();
    for name in names {
        let (mach, altitude) = condition_help(&name);
        let (m, a) =
            (mach_flag.clone().help(mach).display_order(0), altitude_flag.clone().help(altitude).display_order(0));
        cmd = cmd.mut_subcommand(name, |s| s.arg(m).arg(a));
    }
    cmd
}

/// `args` (the program name first) parsed by [`command`].
pub(crate) fn try_parse_from<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let mut matches = command().try_get_matches_from(args)?;
    Cli::from_arg_matches_mut(&mut matches)
}

#[cfg(test)]
mod tests {
    /// Every subcommand clap knows (not a hand list) has --mach and --altitude with its own help
    /// line, and it says what the subcommand's own after-help says: a grid for envelope and lpv, a
    /// number elsewhere, refused or not applying where the command takes neither.
    #[test]
    fn each_subcommand_explains_its_flight_condition() {
        let cmd = super::command();
        let mut seen = 0;
        for sub in cmd.get_subcommands() {
            let name = sub.get_name();
            let line = |id: &str| {
                let a = sub.get_arguments().find(|a| a.get_id() == id).unwrap_or_else(|| panic!("{name}: no {id}"));
                a.get_help().map(|h| h.to_string()).unwrap_or_default()
            };
            let (mach, altitude) = (line("mach_arg"), line("altitude_arg"));
            let after = sub.get_after_help().map(|h| h.to_string()).unwrap_or_default();
            match name {
                "envelope" | "lpv" => {
                    assert!(
                        mach.contains("grid A:B:STEP (default 6:10:0.25)") && after.contains("6:10:0.25"),
                        "{name}"
                    );
                    assert!(altitude.contains("20000:34000:500") && after.contains("20000:34000:500"), "{name}");
                }
                "eval" => assert!(mach.starts_with("Refused") && after.contains("refused"), "{name}: {mach}"),
                "scenario" | "verdict" | "paper" => {
                    assert!(mach.starts_with("Does not apply") && after.contains("do not apply"), "{name}: {mach}")
                }
                _ => {
                    assert!(mach == "Mach number (default 8)" && after.contains("--mach M (default 8)"), "{name}");
                    assert!(altitude.contains("(default 26000)") && after.contains("(default 26000)"), "{name}");
                }
            }
            seen += 1;
        }
        assert_eq!(seen, 12, "the subcommands clap lists");
    }
}
