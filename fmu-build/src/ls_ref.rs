//! FMI-LS-REF (issue 24): the related files every FMU carries in
//! `extra/org.fmi-standard.fmi-ls-ref/`, the manifest `fmi-ls-manifest.xml` that names them and
//! `documentation/fmi-ls-ref.html`.
//!
//! - `parameter`: `default.ssv`, every parameter with its start value from the FMU's own model
//!   description; the plant's `regulator-start.ssv` (the regulator scenario's perturbed start, the
//!   SSPs' plant bindings) and the Command's `profile.ssv` (a two-segment profile).
//! - `experiment/smoke-test` (and the plant's `experiment/validation` `cross-check`): `<name>.csv`,
//!   a two-column `key,value` table (the form docs/fmi-ls-ref.md describes: fmiType, startTime,
//!   stopTime, stepSize, relativeTolerance, parameterSet, input, reference, tolerance), with the
//!   input trajectory `<name>_in.csv` (role `testcase`) and the reference `<name>_ref.csv`
//!   (role `result`).
//! - `serialized-state/<platform>` in the plant: its FMU state at trim, Co-Simulation and Model
//!   Exchange ([`waverider::fmi::fmu_state::initialized_serialized_state`]).
//!
//! The references are made by the library, never by an FMU: the plant's by the run settings of
//! `waverider simulate --controller none --inputs` (the same [`RunSettings`] and scenario run);
//! the regulators' by [`waverider::analysis::Lqr::control`] on the recorded input, limited; the
//! LqiScheduled's by [`LqiController::try_step`] on a schedule designed as the FMU's defaults
//! say; the Command's by [`Command::advance`]. The experiments are the one definition that
//! `examples/cross_check.py` also reads (out of the FMI 2.0 archives).

use crate::parts::{R, attr, esc, plant_params};
use std::fmt::Write as _;
use waverider::analysis::lqi::IntegralWeights;
use waverider::analysis::margins::default_schedule;
use waverider::analysis::schedule::Schedule;
use waverider::analysis::{Weights, design};
use waverider::fmi::slave::Kind;
use waverider::fmi::states::Standard;
use waverider::model::{INPUT_NAMES, Input, Params, STATE_NAMES, State, Vehicle};
use waverider::settings::{ControllerKind, Model, Purpose, RunSettings, Validated};
use waverider::sim::command::{Command, Segment, Shaping};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION};
use waverider::sim::tracking::{Law, LqiController, OUTPUT_LIMITS};

/// The folder of the layered standard inside the FMU.
pub const DIR: &str = "extra/org.fmi-standard.fmi-ls-ref";
/// The communication step of every experiment (the SSPs' and the cross-check's).
pub const STEP: f64 = 0.005;
/// The plant's constant, off-trim inputs of the cross-check experiment (phi, delta_e).
const CROSS_CHECK_INPUT: (f64, f64) = (0.30, 0.58);
/// The importer's solver tolerance (Model Exchange), the FMI Cross-Check's `RelTol`.
const RELATIVE_TOLERANCE: f64 = 1e-6;
/// The tolerance of the plant's experiments, per nominal. Measured: fmpy's replay (FMI 2.0 and
/// 3.0, Co-Simulation) differs from the reference by at most 2.5e-9 (smoke-test, eta3_dot at
/// 0.49 s; cross-check 6.3e-10), OMSimulator's by 4.9e-9 (h, its CSV's 12 significant digits:
/// 26000 m to 5e-8 m, of the nominal 10 m). 1e-7 leaves a margin of 20 over the larger
/// (tests/python/test_ls_ref.py asserts both the match and the margin).
pub const PLANT_TOLERANCE: f64 = 1e-7;

/// A table with a header: `time` first, then the variables.
#[derive(Clone)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    fn csv(&self) -> String {
        let mut s = self.columns.join(",");
        s.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }
}

/// One experiment: what a host runs, from the FMU's files alone.
pub struct Experiment {
    pub name: &'static str,
    /// `smoke-test` or `validation` (the sub-role of `experiment`).
    pub purpose: &'static str,
    pub description: String,
    /// The SSV file (in [`DIR`]) applied before initialization.
    pub parameter_set: &'static str,
    pub stop: f64,
    /// The largest |host - reference| / nominal allowed at the reference's rows.
    pub tolerance: f64,
    pub input: Option<Table>,
    pub reference: Table,
    /// How the reference was made (the library call), for the manifest and the documentation.
    pub made_by: &'static str,
}

impl Experiment {
    fn file(&self) -> String {
        let mut s = String::from("key,value\n");
        let mut kv = |k: &str, v: String| {
            let _ = writeln!(s, "{k},{v}");
        };
        kv("fmiType", "CoSimulation".into());
        kv("startTime", format!("{:?}", 0.0));
        kv("stopTime", format!("{:?}", self.stop));
        kv("stepSize", format!("{STEP:?}"));
        kv("relativeTolerance", format!("{RELATIVE_TOLERANCE:e}"));
        kv("parameterSet", self.parameter_set.into());
        if self.input.is_some() {
            kv("input", format!("{}_in.csv", self.name));
        }
        kv("reference", format!("{}_ref.csv", self.name));
        kv("tolerance", format!("{:e}", self.tolerance));
        s
    }
}

fn grid_times(stop: f64) -> Vec<f64> {
    let n = (stop / STEP).round() as usize;
    (0..=n).map(|k| k as f64 * STEP).collect()
}

/// The plant open loop as `waverider simulate --plant flexible --controller none --inputs
/// (constant u) --step 0.005 --duration stop --dv0 .. --dtheta0` runs it.
fn native_open_loop(u: Input, perturbation: [f64; 5], stop: f64) -> R<Table> {
    let s = RunSettings {
        plant: Some(Model::Flexible),
        controller: Some(ControllerKind::None),
        step: Some(STEP),
        duration: Some(stop),
        perturbation: perturbation.map(Some),
        inputs: Some(vec![(0.0, u)]),
        ..Default::default()
    };
    let Validated::Regulate { scenario, config } = s.validate(Purpose::Simulate)? else {
        return Err("an open-loop run is a regulator run".into());
    };
    let (_, r) = scenario.run(&config)?;
    if r.diverged_at.is_some() || r.times.len() != grid_times(stop).len() {
        return Err(format!("the reference run stopped early: {:?}", r.reason).into());
    }
    let mut columns = vec!["time".to_string()];
    columns.extend(STATE_NAMES.iter().map(|s| s.to_string()));
    let rows =
        r.times.iter().zip(&r.states).map(|(t, x)| std::iter::once(*t).chain(x.iter().copied()).collect()).collect();
    Ok(Table { columns, rows })
}

/// The trim input of the flexible plant at the design point (the start of the regulator loop).
fn trim_input() -> R<Input> {
    Ok(waverider::sim::Scenario::nominal(true, None).setup()?.trim.u)
}

fn constant_input(u: Input, stop: f64) -> Table {
    let mut columns = vec!["time".to_string()];
    columns.extend(INPUT_NAMES.iter().map(|s| s.to_string()));
    Table { columns, rows: vec![vec![0.0, u[0], u[1]], vec![stop, u[0], u[1]]] }
}

fn state_of(row: &[f64]) -> State {
    State::from_iterator(row[1..12].iter().copied())
}

fn limited(u: Input) -> Input {
    let l = OUTPUT_LIMITS;
    Input::new(u[0].clamp(l[0], l[1]), u[1].clamp(l[2], l[3]))
}

fn outputs_table(times: &[f64], us: &[Input]) -> Table {
    let mut columns = vec!["time".to_string()];
    columns.extend(INPUT_NAMES.iter().map(|s| s.to_string()));
    Table { columns, rows: times.iter().zip(us).map(|(t, u)| vec![*t, u[0], u[1]]).collect() }
}

/// The regulator's Co-Simulation outputs on the recorded states: u* after initialization, then
/// after the step from t_k the limited law at x(t_k) (the FMU's sampling, DESIGN.md "The FMUs").
fn lqr_reference(flexible: bool, input: &Table) -> R<Table> {
    let v = Vehicle::new(if flexible { Params::default() } else { Params::rigid() })?;
    let lqr = design(&v, DESIGN_MACH, DESIGN_ALTITUDE, &Weights::default())?;
    let mut us = vec![limited(lqr.u_trim)];
    for row in &input.rows[..input.rows.len() - 1] {
        us.push(limited(lqr.control(&state_of(row))));
    }
    let times: Vec<f64> = input.rows.iter().map(|r| r[0]).collect();
    Ok(outputs_table(&times, &us))
}

/// LqiScheduled's Co-Simulation outputs: the limited u* of the law at the first reference, then
/// [`LqiController::try_step`] at each row (state, v_ref, h_ref) over the step.
fn lqi_reference(schedule: &Schedule, input: &Table) -> R<Table> {
    let mut c = LqiController::new(Law::Scheduled(Box::new(schedule.clone())), OUTPUT_LIMITS)?;
    let first = &input.rows[0];
    let mut us = vec![limited(c.law_at(first[12], first[13])?.2)];
    for row in &input.rows[..input.rows.len() - 1] {
        us.push(c.try_step(&state_of(row), row[12], row[13], STEP)?);
    }
    let times: Vec<f64> = input.rows.iter().map(|r| r[0]).collect();
    Ok(outputs_table(&times, &us))
}

/// The Command's profile experiment: two segments inside the first second, so both rate limits
/// and a reversal show (from the FMU's start values v0, h0 and rates).
fn command_profile(v0: f64, h0: f64) -> Vec<Segment> {
    vec![Segment { time: 0.2, v: v0 + 5.0, h: h0 + 10.0 }, Segment { time: 0.6, v: v0 + 5.0, h: h0 }]
}

fn command_reference(defaults: &[Param], stop: f64) -> R<(Table, Vec<Param>)> {
    let get = |n: &str| -> R<f64> {
        let p = defaults.iter().find(|p| p.name == n).ok_or_else(|| format!("Command has no parameter {n}"))?;
        Ok(p.value.parse()?)
    };
    let (v0, h0) = (get("v0")?, get("h0")?);
    let shaping = Shaping { rate_v: get("rate_v")?, rate_h: get("rate_h")? };
    let profile = command_profile(v0, h0);
    let mut set = vec![Param { name: "segments".into(), ty: "Integer", value: profile.len().to_string() }];
    for (i, s) in profile.iter().enumerate() {
        for (n, v) in [("time", s.time), ("v", s.v), ("h", s.h)] {
            set.push(Param { name: format!("{n}_{}", i + 1), ty: "Real", value: format!("{v:?}") });
        }
    }
    let mut c = Command::new(profile, shaping, v0, h0)?;
    let times = grid_times(stop);
    let mut rows = vec![];
    for (k, t) in times.iter().enumerate() {
        if k > 0 {
            c.advance(STEP);
        }
        let (v, h) = c.output();
        rows.push(vec![*t, v, h]);
    }
    let columns = ["time", "v_ref", "h_ref"].map(String::from).to_vec();
    Ok((Table { columns, rows }, set))
}

/// A parameter of an SSV: name, SSV type (Real, Integer, Boolean, Enumeration), value as text.
#[derive(Clone)]
pub struct Param {
    pub name: String,
    pub ty: &'static str,
    pub value: String,
}

/// The parameters with a start value (causality parameter, not calculated) of a model
/// description, FMI 2.0 or 3.0, with the SSV type of each (an FMI 3.0 enumeration by item name).
pub fn default_parameters(xml: &str) -> R<Vec<Param>> {
    use quick_xml::Reader;
    use quick_xml::events::Event;
    let mut reader = Reader::from_str(xml);
    let attr = |e: &quick_xml::events::BytesStart, k: &str| attr(e, k);
    let mut items: Vec<(String, String, String)> = vec![]; // (type, value, item name)
    let mut enum_type = String::new();
    let mut out = vec![];
    let mut pending: Option<String> = None; // FMI 2.0: the ScalarVariable's name
    loop {
        match reader.read_event()? {
            Event::Start(e) | Event::Empty(e) => {
                let tag = e.name().as_ref().to_vec();
                match tag.as_slice() {
                    b"EnumerationType" => enum_type = attr(&e, "name"),
                    b"Item" => items.push((enum_type.clone(), attr(&e, "value"), attr(&e, "name"))),
                    b"ScalarVariable" => {
                        pending = (attr(&e, "causality") == "parameter").then(|| attr(&e, "name"));
                    }
                    b"Real" | b"Integer" | b"Boolean" if pending.is_some() => {
                        let start = attr(&e, "start");
                        let name = pending.take().expect("pending");
                        if !start.is_empty() {
                            let ty = match tag.as_slice() {
                                b"Real" => "Real",
                                b"Integer" => "Integer",
                                _ => "Boolean",
                            };
                            out.push(Param { name, ty, value: start });
                        }
                    }
                    t @ (b"Float64" | b"Int32" | b"Boolean" | b"Enumeration")
                        if attr(&e, "causality") == "parameter" =>
                    {
                        let start = attr(&e, "start");
                        if start.is_empty() {
                            continue;
                        }
                        let (ty, value) = match t {
                            b"Float64" => ("Real", start),
                            b"Int32" => ("Integer", start),
                            b"Boolean" => ("Boolean", start),
                            _ => {
                                let declared = attr(&e, "declaredType");
                                let item = items
                                    .iter()
                                    .find(|(ty, v, _)| *ty == declared && *v == start)
                                    .ok_or_else(|| format!("no item {start} in enumeration type {declared}"))?;
                                ("Enumeration", item.2.clone())
                            }
                        };
                        out.push(Param { name: attr(&e, "name"), ty, value });
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

/// A parameter set of FMI-LS-REF ([`crate::parts::ssv`], with its description).
fn ssv(name: &str, description: &str, params: &[Param]) -> String {
    crate::parts::ssv(name, Some(description), params.iter().map(|p| (p.name.as_str(), p.ty, p.value.as_str())))
}

/// What several FMUs' files share: the plant's open-loop input of the cross-check and its
/// reference (the controllers' input), the trim input, and the flexible design's gain schedule on
/// the default grid ([`default_schedule`]: LqiScheduled's defaults), designed once for
/// LqiScheduled's reference and its documentation's table.
pub struct Shared {
    cross_check: Table,
    trim: Input,
    pub schedule: Schedule,
}

pub fn shared() -> R<Shared> {
    let (p, d) = CROSS_CHECK_INPUT;
    Ok(Shared {
        cross_check: native_open_loop(Input::new(p, d), [0.0; 5], 1.0)?,
        trim: trim_input()?,
        schedule: default_design(Params::default())?,
    })
}

/// The LQI gain schedule of the design model `p` on the default grid with the default weights
/// and limits (LqiScheduled's defaults).
pub fn default_design(p: Params) -> R<Schedule> {
    Ok(default_schedule(&Vehicle::new(p)?, &Weights::default(), &IntegralWeights::default(), &OUTPUT_LIMITS)?)
}

const MADE_BY_PLANT: &str = "waverider simulate --plant flexible --controller none --inputs <name>_in.csv --step 0.005 \
                             --duration <stopTime> --dv0 .. --dtheta0 (the parameter set's perturbation)";

/// A parameter set besides `default.ssv`: file name, description, values.
pub type ParameterSet = (&'static str, String, Vec<Param>);

/// The experiments of FMU `id` and the parameter sets besides `default.ssv`.
fn experiments(id: &str, sh: &Shared, defaults: &[Param]) -> R<(Vec<Experiment>, Vec<ParameterSet>)> {
    let regulator = |d: &str| format!("{d} (the recorded open-loop plant run of HypersonicVehicle's cross-check)");
    Ok(match id {
        "HypersonicVehicle" => {
            let stop = 0.5;
            let start = plant_params()
                .into_iter()
                .map(|(n, ty, value)| Param {
                    name: n.to_string(),
                    ty: if ty == "Integer" { "Integer" } else { "Real" },
                    value,
                })
                .collect();
            let smoke = Experiment {
                name: "smoke-test",
                purpose: "smoke-test",
                description: format!(
                    "open loop for {stop} s from the regulator scenario's perturbed start (dv0 = +10 m/s, dalpha0 = +0.01 rad) \
                     at the trim inputs held (the open-loop short period grows at about +5 /s: by 0.69 s alpha leaves trim by 0.2 rad)"
                ),
                parameter_set: "regulator-start.ssv",
                stop,
                tolerance: PLANT_TOLERANCE,
                input: Some(constant_input(sh.trim, stop)),
                reference: native_open_loop(sh.trim, NOMINAL_PERTURBATION, stop)?,
                made_by: MADE_BY_PLANT,
            };
            let (p, d) = CROSS_CHECK_INPUT;
            let cross = Experiment {
                name: "cross-check",
                purpose: "validation",
                description: "open loop for 1 s from the trim (default parameters) at the constant inputs phi = 0.30, \
                              delta_e = 0.58 rad (the FMI Cross-Check experiment, examples/cross_check.py)"
                    .into(),
                parameter_set: "default.ssv",
                stop: 1.0,
                tolerance: PLANT_TOLERANCE,
                input: Some(constant_input(Input::new(p, d), 1.0)),
                reference: sh.cross_check.clone(),
                made_by: MADE_BY_PLANT,
            };
            let sets = vec![(
                "regulator-start.ssv",
                "the regulator scenario's start (the SSPs' plant bindings): Ma 8 / 26 km trim, dv0 = +10 m/s, dalpha0 = +0.01 rad, 3 modes".to_string(),
                start,
            )];
            (vec![smoke, cross], sets)
        }
        "LqrRigid" | "LqrFlexible" => {
            let flexible = id == "LqrFlexible";
            let input = sh.cross_check.clone();
            let smoke = Experiment {
                name: "smoke-test",
                purpose: "smoke-test",
                description: regulator("the default design (Ma 8 / 26 km) on 1 s of recorded plant states"),
                parameter_set: "default.ssv",
                stop: 1.0,
                tolerance: 1e-9,
                reference: lqr_reference(flexible, &input)?,
                input: Some(input),
                made_by: "waverider::analysis::design at (mach0, h0) with the default weights, then Lqr::control on each \
                          recorded state, limited (fmu-build, fmu-build/src/ls_ref.rs)",
            };
            (vec![smoke], vec![])
        }
        "LqiScheduled" => {
            let mut input = sh.cross_check.clone();
            let (v_ref, h_ref) = (input.rows[0][1], input.rows[0][4]);
            input.columns.push("v_ref".into());
            input.columns.push("h_ref".into());
            for r in &mut input.rows {
                r.push(v_ref);
                r.push(h_ref);
            }
            let smoke = Experiment {
                name: "smoke-test",
                purpose: "smoke-test",
                description: regulator(
                    "the default schedule, holding the Ma 8 / 26 km trim (v_ref, h_ref constant) on 1 s of recorded plant states",
                ),
                parameter_set: "default.ssv",
                stop: 1.0,
                tolerance: 1e-9,
                reference: lqi_reference(&sh.schedule, &input)?,
                input: Some(input),
                made_by: "waverider::analysis::schedule::Schedule::design on the default grid and weights, then \
                          LqiController::try_step on each recorded row (fmu-build, fmu-build/src/ls_ref.rs)",
            };
            (vec![smoke], vec![])
        }
        "Command" => {
            let (reference, set) = command_reference(defaults, 1.0)?;
            let smoke = Experiment {
                name: "smoke-test",
                purpose: "smoke-test",
                description:
                    "the two-segment profile of profile.ssv for 1 s (v_ref +5 m/s and h_ref +10 m from 0.2 s, \
                              h_ref back from 0.6 s, rate-limited)"
                        .into(),
                parameter_set: "profile.ssv",
                stop: 1.0,
                // v_ref ~ 2400 m/s: a host writing 12 significant digits (OMSimulator's CSV)
                // rounds it by up to 5e-9.
                tolerance: 1e-7,
                input: None,
                reference,
                made_by: "waverider::sim::command::Command::advance over each step (the code of waverider simulate \
                          --command; fmu-build, fmu-build/src/ls_ref.rs)",
            };
            let sets = vec![("profile.ssv", "a two-segment profile inside the first second".to_string(), set)];
            (vec![smoke], sets)
        }
        "Actuators" => {
            let (input, reference) = actuators_reference()?;
            let smoke = Experiment {
                name: "smoke-test",
                purpose: "smoke-test",
                description: "the design trim command, stepped by +0.05 (phi_cmd) and +0.1 rad (delta_e_cmd) at \
                              0.2 s, for 1 s (the servo's rate limit binds, the valve lags)"
                    .into(),
                parameter_set: "default.ssv",
                stop: 1.0,
                tolerance: 1e-9,
                input: Some(input),
                reference,
                made_by: "waverider::sim::actuators::ActuatorLoop::step over each step with the default parameters \
                          (the native loop's actuators; fmu-build, fmu-build/src/ls_ref.rs)",
            };
            (vec![smoke], vec![])
        }
        other => return Err(format!("no experiments for {other}").into()),
    })
}

/// The Actuators' smoke test: the commands (the design trim input, stepped at 0.2 s) and the
/// Co-Simulation outputs the library's actuator loop gives on them (at rest at the first
/// command, then after each step from t_k the output at t_k + h).
fn actuators_reference() -> R<(Table, Table)> {
    let trim = waverider::analysis::trim(&Vehicle::new(Params::default())?, DESIGN_MACH, DESIGN_ALTITUDE)?;
    let p = waverider::model::actuators::Actuators::default();
    let times: Vec<f64> = (0..=200).map(|k| k as f64 * STEP).collect();
    let cmds: Vec<Input> = times
        .iter()
        .map(|&t| if t < 0.2 - 1e-12 { trim.u } else { Input::new(trim.u[0] + 0.05, trim.u[1] + 0.1) })
        .collect();
    let mut act = waverider::sim::actuators::ActuatorLoop::new(p);
    let mut us = vec![p.output(&p.rest(&cmds[0]))];
    for k in 0..times.len() - 1 {
        act.step(times[k], &cmds[k], STEP);
        us.push(act.output());
    }
    let input = Table {
        columns: vec!["time".into(), "phi_cmd".into(), "delta_e_cmd".into()],
        rows: times.iter().zip(&cmds).map(|(t, u)| vec![*t, u[0], u[1]]).collect(),
    };
    Ok((input, outputs_table(&times, &us)))
}

fn kind_of(id: &str) -> R<Kind> {
    Ok(match id {
        "HypersonicVehicle" => Kind::Plant,
        "LqrRigid" => Kind::LqrRigid,
        "LqrFlexible" => Kind::LqrFlexible,
        "LqiScheduled" => Kind::LqiScheduled,
        "Command" => Kind::Command,
        "Actuators" => Kind::Actuators,
        other => return Err(format!("unknown FMU {other}").into()),
    })
}

struct Related {
    ty: &'static str,
    source: String,
    role: String,
    description: String,
    labels: Vec<(String, String)>,
}

/// The files of FMU `id` (path in the archive, bytes): the manifest, what it names, and
/// `documentation/fmi-ls-ref.html`. `xml` is the FMU's model description.
pub fn files(id: &str, xml: &str, fmi3: bool, sh: &Shared) -> R<Vec<(String, Vec<u8>)>> {
    let defaults = default_parameters(xml)?;
    let (exps, sets) = experiments(id, sh, &defaults)?;
    assemble(id, &defaults, &exps, &sets, fmi3)
}

/// The files of FMU `id` from its default parameters, experiments and further parameter sets:
/// the one writer of every FMU's FMI-LS-REF files (the container's too: `container.rs`).
pub fn assemble(
    id: &str,
    defaults: &[Param],
    exps: &[Experiment],
    sets: &[ParameterSet],
    fmi3: bool,
) -> R<Vec<(String, Vec<u8>)>> {
    let (platform, standard) = if fmi3 { ("x86_64-linux", Standard::Fmi3) } else { ("linux64", Standard::Fmi2) };
    let mut out: Vec<(String, Vec<u8>)> = vec![];
    let mut related: Vec<Related> = vec![];
    let mut put = |name: String, bytes: Vec<u8>| out.push((format!("{DIR}/{name}"), bytes));
    let label =
        |e: &Experiment| vec![(format!("experiment:{}", e.name), format!("a file of the experiment {}.csv", e.name))];
    let default_description =
        format!("{id}'s default parameters (every parameter's start value in modelDescription.xml)");
    put("default.ssv".into(), ssv("default", &default_description, defaults).into_bytes());
    related.push(Related {
        ty: "application/x-ssp-parameter-set",
        source: "default.ssv".into(),
        role: "parameter".into(),
        description: default_description,
        labels: vec![("variant:default".into(), "the FMU's start values".into())],
    });
    for (file, description, params) in sets {
        put(file.to_string(), ssv(file.trim_end_matches(".ssv"), description, params).into_bytes());
        related.push(Related {
            ty: "application/x-ssp-parameter-set",
            source: file.to_string(),
            role: "parameter".into(),
            description: description.clone(),
            labels: vec![],
        });
    }
    for e in exps {
        put(format!("{}.csv", e.name), e.file().into_bytes());
        related.push(Related {
            ty: "text/csv",
            source: format!("{}.csv", e.name),
            role: format!("experiment/{}", e.purpose),
            description: format!(
                "{}: {} (Co-Simulation, {} s at {STEP} s; key,value form, documentation/fmi-ls-ref.html)",
                e.name, e.description, e.stop
            ),
            labels: label(e),
        });
        if let Some(input) = &e.input {
            put(format!("{}_in.csv", e.name), input.csv().into_bytes());
            related.push(Related {
                ty: "text/csv",
                source: format!("{}_in.csv", e.name),
                role: "testcase".into(),
                description: format!(
                    "the input of the experiment {} (time, then the inputs; linear between rows)",
                    e.name
                ),
                labels: label(e),
            });
        }
        put(format!("{}_ref.csv", e.name), e.reference.csv().into_bytes());
        related.push(Related {
            ty: "text/csv",
            source: format!("{}_ref.csv", e.name),
            role: "result".into(),
            description: format!(
                "the reference result of the experiment {}, made by the library ({}); a host matches it when |y - y_ref| <= \
                 {:e} x the variable's nominal (1 where none) at every row",
                e.name, e.made_by, e.tolerance
            ),
            labels: label(e),
        });
    }
    if id == "HypersonicVehicle" {
        for (me, iface) in [(false, "CoSimulation"), (true, "ModelExchange")] {
            let file = format!("trim-state-{}.bin", if me { "me" } else { "cs" });
            let bytes = waverider::fmi::fmu_state::initialized_serialized_state(kind_of(id)?, standard, me)
                .map_err(|e| format!("serialized state: {}", e.message))?;
            put(file.clone(), bytes);
            related.push(Related {
                ty: "application/octet-stream",
                source: file,
                role: format!("serialized-state/{platform}"),
                description: format!(
                    "the FMU state just after initialization at the default parameters (the Ma 8 / 26 km trim), {iface} \
                     instance, start time 0 (DeSerializeFMUstate, then SetFMUstate, restores it)"
                ),
                labels: vec![(format!("interface:{iface}"), format!("for a {iface} instance"))],
            });
        }
    }
    related.push(Related {
        ty: "text/html",
        source: "../../documentation/fmi-ls-ref.html".into(),
        role: "document".into(),
        description: "what these files are and how a host replays the experiments".into(),
        labels: vec![],
    });
    out.push((format!("{DIR}/fmi-ls-manifest.xml"), manifest(&related).into_bytes()));
    out.push(("documentation/fmi-ls-ref.html".into(), html(id, exps, sets, fmi3).into_bytes()));
    Ok(out)
}

fn manifest(related: &[Related]) -> String {
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiReferences xmlns:fmi-ls=\"http://fmi-standard.org/fmi-ls-manifest\" \
         fmi-ls:fmi-ls-name=\"org.fmi-standard.fmi-ls-ref\" fmi-ls:fmi-ls-version=\"1.0.0-alpha.1\" \
         fmi-ls:fmi-ls-description=\"Layered Standard providing information on related files included in an FMU.\">\n",
    );
    for r in related {
        let _ = write!(
            x,
            "  <Related type=\"{}\" source=\"{}\" role=\"{}\" description=\"{}\"",
            r.ty,
            esc(&r.source),
            r.role,
            esc(&r.description).replace('"', "&quot;")
        );
        if r.labels.is_empty() {
            x.push_str("/>\n");
        } else {
            x.push_str(">\n");
            for (n, d) in &r.labels {
                let _ = writeln!(x, "    <Label name=\"{}\" description=\"{}\"/>", esc(n), esc(d));
            }
            x.push_str("  </Related>\n");
        }
    }
    x.push_str("</fmiReferences>\n");
    x
}

fn html(id: &str, exps: &[Experiment], sets: &[ParameterSet], fmi3: bool) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}: reference files (FMI-LS-REF)</title></head><body>\n\
         <h1>{id}: reference files (FMI-LS-REF)</h1>\n<p>Everything here is in <code>{DIR}/</code> and named in its \
         <code>fmi-ls-manifest.xml</code> (FMI-LS-REF 1.0.0-alpha.1). Back to <a href=\"index.html\">index.html</a>.</p>\n\
         <h2>Parameter sets (SSP 1.0 SSV)</h2>\n<ul><li><code>default.ssv</code>: every parameter's start value.</li>\n"
    );
    for (f, d, _) in sets {
        let _ = writeln!(h, "<li><code>{f}</code>: {}.</li>", esc(d));
    }
    h.push_str(
        "</ul>\n<p>A set is applied as SSP applies a parameter binding without prefix: each value to the variable of the same \
         name, before initialization, on top of the start values.</p>\n<h2>Experiments</h2>\n\
         <p>The MA-HS experiment format is not available here, so each experiment is a two-column CSV <code>key,value</code> \
         (header <code>key,value</code>): <code>fmiType</code> (CoSimulation), <code>startTime</code>, <code>stopTime</code>, \
         <code>stepSize</code> (the communication step; the reference has one row per communication point, the first after \
         initialization), <code>relativeTolerance</code> (a hint for a Model Exchange solver; the FMI Cross-Check's RelTol), \
         <code>parameterSet</code> (an SSV beside it), <code>input</code> (a CSV beside it, absent for an FMU without inputs: \
         time, then the inputs by name, linear between rows; at the rows, the values), <code>reference</code> (a CSV: time, then \
         variables by name) and <code>tolerance</code>: a host's result matches when |y - y_ref| &lt;= tolerance x nominal of \
         the variable (its <code>nominal</code> in modelDescription.xml, 1 where none) at every row of the reference. The \
         numeric keys map one to one to the FMI Cross-Check's <code>_ref.opt</code> (StartTime, StopTime, StepSize, RelTol), \
         which examples/cross_check.py writes from these files.</p>\n<table border=\"1\"><tr><th>file</th><th>role</th>\
         <th>parameter set</th><th>stop [s]</th><th>tolerance</th><th>what</th><th>reference made by</th></tr>\n",
    );
    for e in exps {
        let _ = writeln!(
            h,
            "<tr><td><code>{}.csv</code></td><td>experiment/{}</td><td>{}</td><td>{}</td><td>{:e}</td><td>{}</td><td>{}</td></tr>",
            e.name,
            e.purpose,
            e.parameter_set,
            e.stop,
            e.tolerance,
            esc(&e.description),
            esc(e.made_by)
        );
    }
    h.push_str("</table>\n");
    if id == "HypersonicVehicle" {
        let (p, call) = if fmi3 {
            ("x86_64-linux", "fmi3DeserializeFMUState, then fmi3SetFMUState")
        } else {
            ("linux64", "fmi2DeSerializeFMUstate, then fmi2SetFMUstate")
        };
        let _ = writeln!(
            h,
            "<h2>Serialized states (serialized-state/{p})</h2>\n<p><code>trim-state-cs.bin</code> (Co-Simulation) and \
             <code>trim-state-me.bin</code> (Model Exchange): the FMU state just after initialization at the default \
             parameters, that is at the Ma 8 / 26 km trim, at time 0. {call} restores it in an instance of the same \
             interface (the other interface's state is refused, naming both). The bytes are waverider's FMU-state frame \
             (docs/fmi.md), not portable to other FMUs.</p>"
        );
    }
    h.push_str(
        "<h2>Replaying an experiment</h2>\n<p>In fmpy: read the experiment's keys, apply the parameter set as start values, \
         simulate_fmu(fmu, fmi_type='CoSimulation', start_time, stop_time, output_interval=stepSize, input=the input CSV, \
         output=the reference's columns) and compare at the reference's rows. waverider's tests/python/test_ls_ref.py does this \
         from the archive alone, and in OMSimulator for FMI 2.0.</p>\n</body></html>\n",
    );
    h
}
