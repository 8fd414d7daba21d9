#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]
//! `waverider`: the command line that reproduces the seed paper's analyses (DESIGN.md "The CLI").
//!
//! Every command takes the flight condition (`--mach`, `--altitude`), the model (`--rigid` or
//! `--flexible`, default flexible), any parameter (`--set name=value`, MODEL.md §11 names) and
//! `--json`. Bad input exits with status 2 and one line on stderr.
//!
//! `src/bin/waverider/main.rs` only dispatches: the parser is `cli.rs`, the shared flags
//! `common.rs`, the printing `output.rs`, and each subcommand its own module beside this file.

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

mod cli;
mod common;
mod envelope;
mod eval;
mod linearize;
mod lpv;
mod lqr;
mod margins;
mod modes;
mod output;
mod paper;
mod scenario;
mod simulate;
mod tables;
mod trim;
mod verdict;

pub(crate) use output::out;

use cli::{Cli, Command, resolve_flight_condition};
use common::{CliResult, refuse_run_flags};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match cli::try_parse_from(std::env::args_os()) {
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

/// The one dispatch: each subcommand to its module's `run`.
fn run(cli: &Cli) -> CliResult {
    let c = &cli.common;
    match &cli.command {
        Command::Eval(a) => eval::run(c, a),
        Command::Trim => trim::run(c),
        Command::Linearize(a) => linearize::run(c, a),
        Command::Modes(a) => modes::run(c, a),
        Command::Lqr(a) => lqr::run(c, a),
        Command::Simulate(a) => simulate::run(c, a),
        Command::Scenario => scenario::run(c),
        Command::Verdict(a) => verdict::run(c, a),
        Command::Envelope(a) => envelope::run(c, a),
        Command::Lpv(a) => lpv::run(c, a),
        Command::Margins(a) => margins::run(c, a),
        Command::Paper { out } => {
            refuse_run_flags(c, "paper")?;
            paper::write(c.json, out).map_err(|e| e.to_string())
        }
    }
}
