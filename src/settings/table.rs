//! `settings::table`: the run settings of `simulate` as the table of docs/cli.md lists them, the one
//! list the table is generated from and tested against (tests/settings.rs).

use super::ranges::{Arg, Spelling};

/// One run setting as the table of docs/cli.md lists it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SettingInfo {
    /// The setting.
    pub arg: Arg,
    /// The CLI's value placeholder (`""` for a flag).
    pub value: &'static str,
    /// Its allowed values, in words.
    pub range: &'static str,
    /// Its default, in words.
    pub default: &'static str,
    /// The runs it applies to.
    pub applies: &'static str,
}

/// The settings of `simulate` (CLI) and `waverider.simulate` (Python), in the order of docs/cli.md's table:
/// the one list the table of docs/cli.md is generated from and tested against (tests/settings.rs).
pub const SIMULATE_SETTINGS: &[SettingInfo] = &[
    SettingInfo { arg: Arg::Mach, value: "M", range: "finite, > 1", default: "8", applies: "all" },
    SettingInfo { arg: Arg::Altitude, value: "H", range: "[0, 85999] m (US 1976)", default: "26000", applies: "all" },
    SettingInfo { arg: Arg::Plant, value: "rigid\\|flexible", range: "", default: "flexible", applies: "all" },
    SettingInfo {
        arg: Arg::Controller,
        value: "NAME",
        range: "rigid, flexible, lqi-rigid, lqi-flexible, lqi-scheduled, none",
        default: "flexible",
        applies: "all",
    },
    SettingInfo { arg: Arg::Step, value: "H_S", range: "(0, 0.5] s", default: "0.005", applies: "all" },
    SettingInfo { arg: Arg::Duration, value: "T", range: "> 0 s, at most 1e8 steps", default: "30", applies: "all" },
    SettingInfo { arg: Arg::Tolerance, value: "TOL", range: "[1e-14, 1e-3]", default: "1e-8", applies: "all" },
    SettingInfo {
        arg: Arg::Ordering,
        value: "gauss-seidel\\|jacobi",
        range: "",
        default: "gauss-seidel",
        applies: "all",
    },
    SettingInfo {
        arg: Arg::FirstInput,
        value: "state\\|trim\\|zero",
        range: "trim, zero: Jacobi only",
        default: "state",
        applies: "a controller",
    },
    SettingInfo { arg: Arg::Perturbation(0), value: "V", range: "finite", default: "10 (0 tracking)", applies: "all" },
    SettingInfo {
        arg: Arg::Perturbation(1),
        value: "V",
        range: "finite",
        default: "0.01 (0 tracking)",
        applies: "all",
    },
    SettingInfo { arg: Arg::Perturbation(2), value: "V", range: "finite", default: "0", applies: "all" },
    SettingInfo { arg: Arg::Perturbation(3), value: "V", range: "finite", default: "0", applies: "all" },
    SettingInfo { arg: Arg::Perturbation(4), value: "V", range: "finite", default: "0", applies: "all" },
    SettingInfo {
        arg: Arg::Inputs,
        value: "FILE",
        range: "time,phi,delta_e rows",
        default: "",
        applies: "controller none",
    },
    SettingInfo {
        arg: Arg::Weight(0),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(1),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(2),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(3),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(4),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(5),
        value: "W",
        range: ">= 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(6),
        value: "W",
        range: "> 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo {
        arg: Arg::Weight(7),
        value: "W",
        range: "> 0",
        default: "MODEL.md (S-10.4)",
        applies: "a controller",
    },
    SettingInfo { arg: Arg::QIntV, value: "W", range: "> 0", default: "1e-4", applies: "lqi-*" },
    SettingInfo { arg: Arg::QIntH, value: "W", range: "> 0", default: "1e-6", applies: "lqi-*" },
    SettingInfo {
        arg: Arg::Command,
        value: "T:V:H,...",
        range: "time >= 0, v > 0, h in US 1976",
        default: "hold the trim",
        applies: "lqi-*",
    },
    SettingInfo { arg: Arg::CommandFile, value: "FILE", range: "CSV time,v,h", default: "", applies: "lqi-*" },
    SettingInfo { arg: Arg::RateV, value: "R", range: "> 0 m/s2", default: "2", applies: "lqi-*" },
    SettingInfo { arg: Arg::RateH, value: "R", range: "> 0 m/s", default: "20", applies: "lqi-*" },
    SettingInfo {
        arg: Arg::GridMach,
        value: "A:B:STEP",
        range: "Mach > 1",
        default: "7:9:0.5",
        applies: "lqi-scheduled",
    },
    SettingInfo {
        arg: Arg::GridAltitude,
        value: "A:B:STEP",
        range: "[0, 85999] m",
        default: "24000:30000:1000",
        applies: "lqi-scheduled",
    },
    SettingInfo {
        arg: Arg::DesignModel,
        value: "rigid\\|flexible",
        range: "",
        default: "flexible",
        applies: "lqi-scheduled",
    },
    SettingInfo {
        arg: Arg::Actuators,
        value: "NAME=VALUE",
        range: "repeatable; names and ranges in docs/actuators.md",
        default: "none (off)",
        applies: "all",
    },
];

/// The table of docs/cli.md of [`SIMULATE_SETTINGS`] (Markdown).
pub fn settings_table() -> String {
    let mut t = String::from("| CLI flag | Python keyword | range | default | applies to |\n|---|---|---|---|---|\n");
    for s in SIMULATE_SETTINGS {
        let flag = s.arg.name(Spelling::Cli);
        let flag = if s.arg == Arg::DesignModel {
            format!("`--set design_model={}`", s.value)
        } else {
            format!("`{flag} {}`", s.value)
        };
        t.push_str(&format!(
            "| {flag} | `{}` | {} | {} | {} |\n",
            s.arg.name(Spelling::Python),
            s.range,
            s.default,
            s.applies
        ));
    }
    t
}
