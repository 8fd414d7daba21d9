//! `waverider scenario`: the nominal scenario and the verdict rule as data, with the README's
//! tracking scenarios as `simulate` flies them ([`tracking_scenarios`], shared with `paper`).

use crate::cli::{Command, resolve_flight_condition};
use crate::common::{CliResult, Common, refuse_run_flags};
use crate::simulate::sim_settings;
use serde_json::{Value, json};
use waverider::settings::{Purpose, Validated};
use waverider::sim::{LawSpec, TrackingScenario};

/// One of the README's tracking scenarios with the `simulate` arguments that fly it.
pub(crate) struct ListedScenario {
    pub(crate) name: &'static str,
    pub(crate) scenario: TrackingScenario,
    pub(crate) horizon: f64,
    pub(crate) controller: &'static str,
    /// `--command`'s value.
    pub(crate) command: String,
    /// The `simulate` arguments (after `waverider`, without `--json`).
    pub(crate) args: Vec<String>,
}

impl ListedScenario {
    /// The command line: `waverider ARGS --json`.
    pub(crate) fn command_line(&self) -> String {
        format!("waverider {} --json", self.args.join(" "))
    }

    pub(crate) fn json(&self) -> Value {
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
/// ([`sim_settings`]); a scenario that does not come back field for field equal (plant,
/// design model, law and grid, weights, integrator weights, limits, start, perturbation,
/// command, shaping) or with another horizon is an error, not a wrong command line.
pub(crate) fn tracking_scenarios() -> Result<Vec<ListedScenario>, String> {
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
pub(crate) fn rebuild(args: &[String]) -> Result<(TrackingScenario, f64), String> {
    let mut cli = crate::cli::try_parse_from(std::iter::once("waverider".to_string()).chain(args.iter().cloned()))
        .map_err(|e| e.to_string().lines().next().unwrap_or("invalid arguments").to_string())?;
    resolve_flight_condition(&mut cli)?;
    let Command::Simulate(a) = &cli.command else {
        return Err("not a simulate command".into());
    };
    match sim_settings(&cli.common, a)?.validate(Purpose::Simulate)? {
        Validated::Track { scenario, config, .. } => Ok((*scenario, config.duration)),
        _ => Err("not an lqi-* controller".into()),
    }
}

pub(crate) fn cmd_scenario(c: &Common) -> CliResult {
    let mut v = waverider::sim::scenario::nominal_description();
    v["tracking"] = json!(tracking_scenarios()?.iter().map(ListedScenario::json).collect::<Vec<_>>());
    if c.json {
        println!("{v}");
    } else {
        println!("{}", serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?);
    }
    Ok(())
}

pub(crate) fn run(c: &Common) -> CliResult {
    refuse_run_flags(c, "scenario")?;
    cmd_scenario(c)
}
