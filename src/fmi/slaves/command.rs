//! The `Command` slave (issue 12): the reference generator of the tracking loop as an FMU, with
//! outputs `v_ref` and `h_ref`, wrapping [`crate::sim::command::Command`] (the same stepping code
//! as `waverider simulate --command`).
//!
//! **Profile.** `segments` (0 .. 8, an Integer) segments are used, segment i (1-based) being
//! (`time_i`, `v_i`, `h_i`): from `time_i` s on, the targets are v = `v_i` m/s and h = `h_i` m.
//! Before the first segment (and with `segments = 0`) the targets are the start values `v0`,
//! `h0`; the references start there at t = 0. The shaping is the rate limiter of `sim::command`
//! (`rate_v` m/s², `rate_h` m/s). Each value is checked when it is set (finite, time ≥ 0, v > 0,
//! rates > 0); that the used segments' times do not decrease is checked at
//! ExitInitializationMode, since a host may set them in any order.
//!
//! **Co-Simulation.** The outputs are the references at the current time: (v0, h0) after
//! initialization, and after DoStep(t, h) the references at t + h of the continuous profile,
//! whatever the step grid: moved over the step toward the target in force at t (exactly
//! `Command::step`), cut at any segment time inside the step. The profile's times are absolute: with a
//! start time t0 ≠ 0 the outputs after initialization are the references at t0 (advanced from 0
//! through the segment times), and a step from a time the command is not at restarts it there.
//!
//! **Model Exchange.** No continuous states: the outputs are the exact rate-limited references at
//! the time of the last SetTime, a continuous function of time with kinks (no jumps) at the
//! segment times and where a ramp ends; no events are declared (the host's error control handles
//! the kinks).

use crate::fmi::description::{ModelInfo, VarType, str_eq};
use crate::fmi::slave::{Kind, ModelExchange, Result, Slave, SlaveError, VarMeta, decode};
use crate::sim::command::{Command, MAX_SEGMENTS, Segment, Shaping, same_time};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    VRef,
    HRef,
    V0,
    H0,
    RateV,
    RateH,
    Segments,
    /// time_i, v_i, h_i (0-based i).
    Time(usize),
    V(usize),
    H(usize),
    ShapedEnd,
}

/// "prefix_N" with N in 1 ..= 8 → N − 1.
const fn suffix(name: &str, prefix: &str) -> Option<usize> {
    let (n, p) = (name.as_bytes(), prefix.as_bytes());
    if n.len() != p.len() + 2 {
        return None;
    }
    let mut i = 0;
    while i < p.len() {
        if n[i] != p[i] {
            return None;
        }
        i += 1;
    }
    let d = n[p.len() + 1];
    if n[p.len()] != b'_' || d < b'1' || d > b'0' + MAX_SEGMENTS as u8 {
        return None;
    }
    Some((d - b'1') as usize)
}

/// `Command.xml` names (compile-time, see build.rs).
pub const fn resolve(name: &str) -> Option<Var> {
    if let Some(i) = suffix(name, "time") {
        return Some(Var::Time(i));
    }
    if let Some(i) = suffix(name, "v") {
        return Some(Var::V(i));
    }
    if let Some(i) = suffix(name, "h") {
        return Some(Var::H(i));
    }
    let table: [(&str, Var); 8] = [
        ("v_ref", Var::VRef),
        ("h_ref", Var::HRef),
        ("v0", Var::V0),
        ("h0", Var::H0),
        ("rate_v", Var::RateV),
        ("rate_h", Var::RateH),
        ("segments", Var::Segments),
        ("shaped_end", Var::ShapedEnd),
    ];
    let mut i = 0;
    while i < table.len() {
        if str_eq(table[i].0, name) {
            return Some(table[i].1);
        }
        i += 1;
    }
    None
}

/// The start values: the flexible design trim at Ma 8 / 26 km (`waverider trim --flexible`), so
/// that left at its defaults the command holds the trim the other FMUs start at.
pub const V0_START: f64 = 2392.4506271395016;
pub const H0_START: f64 = 26000.0;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CommandSettings {
    pub v0: f64,
    pub h0: f64,
    pub shaping: Shaping,
    pub segments: usize,
    pub profile: [Segment; MAX_SEGMENTS],
}

impl Default for CommandSettings {
    fn default() -> Self {
        CommandSettings {
            v0: V0_START,
            h0: H0_START,
            shaping: Shaping::default(),
            segments: 0,
            profile: [Segment { time: 0.0, v: V0_START, h: H0_START }; MAX_SEGMENTS],
        }
    }
}

impl CommandSettings {
    /// The command at t = 0 (all of `Command::new`'s checks, the order of the times included).
    pub fn command(&self) -> Result<Command> {
        Command::new(self.profile[..self.segments].to_vec(), self.shaping, self.v0, self.h0)
            .map_err(|e| SlaveError::error(format!("the command profile is not allowed: {e}")))
    }
}

fn bad(name: &str, value: impl std::fmt::Display, allowed: &str) -> SlaveError {
    SlaveError::error(format!("{name} = {value} is not allowed: {allowed}"))
}

/// The check of one value as it is set (the cross-checks are at initialization).
fn check_value(var: Var, v: f64) -> Result<()> {
    let name = |p: &str, i: usize| format!("{p}_{}", i + 1);
    match var {
        Var::V0 | Var::V(_) if !(v.is_finite() && v > 0.0) => {
            let n = if let Var::V(i) = var { name("v", i) } else { "v0".into() };
            Err(bad(&n, v, "a finite speed > 0 m/s"))
        }
        Var::H0 | Var::H(_) if !v.is_finite() => {
            let n = if let Var::H(i) = var { name("h", i) } else { "h0".into() };
            Err(bad(&n, v, "a finite altitude in m"))
        }
        Var::Time(i) if !(v.is_finite() && v >= 0.0) => Err(bad(&name("time", i), v, "a finite time >= 0 s")),
        Var::RateV | Var::RateH => {
            let name = if var == Var::RateV { "rate_v" } else { "rate_h" };
            crate::settings::check_rate(crate::settings::Arg::RateV, v)
                .map(|_| ())
                .map_err(|e| SlaveError::error(crate::settings::fmu_message(name, &e)))
        }
        _ => Ok(()),
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct CommandSlave {
    pub settings: CommandSettings,
    /// The command at t = 0 (set at initialization).
    start: Option<Command>,
    /// The running command (Co-Simulation).
    cmd: Option<Command>,
    model_exchange: bool,
    /// Model Exchange: the time of the last SetTime.
    me_time: f64,
    /// The experiment's start time (told at ExitInitializationMode).
    t0: f64,
}

impl Default for CommandSlave {
    fn default() -> Self {
        CommandSlave {
            settings: CommandSettings::default(),
            start: None,
            cmd: None,
            model_exchange: false,
            me_time: 0.0,
            t0: 0.0,
        }
    }
}

/// Command's description (generated from `modelDescription/Command.xml`).
pub static INFO: ModelInfo<Var> = crate::fmi::generated::command::model_info!(resolve);

impl CommandSlave {
    fn info(&self) -> &'static ModelInfo<Var> {
        &INFO
    }

    fn var(&self, ty: VarType, vr: u32) -> Result<Var> {
        self.info().handler(ty, vr)
    }

    /// (v_ref, h_ref) now.
    fn output(&mut self) -> Result<(f64, f64)> {
        self.initialize()?;
        if self.model_exchange {
            let mut c = self.start.clone().expect("initialized");
            c.advance_to(self.me_time);
            return Ok(c.output());
        }
        Ok(self.cmd.as_ref().expect("initialized").output())
    }
}

impl Slave for CommandSlave {
    fn kind(&self) -> Kind {
        Kind::Command
    }

    fn describe(&self, ty: VarType, vr: u32) -> Option<VarMeta> {
        self.info().meta(ty, vr)
    }

    fn get_real(&mut self, vr: u32) -> Result<f64> {
        let s = &self.settings;
        Ok(match self.var(VarType::Real, vr)? {
            Var::VRef => self.output()?.0,
            Var::HRef => self.output()?.1,
            Var::V0 => s.v0,
            Var::H0 => s.h0,
            Var::RateV => s.shaping.rate_v,
            Var::RateH => s.shaping.rate_h,
            Var::Time(i) => s.profile[i].time,
            Var::V(i) => s.profile[i].v,
            Var::H(i) => s.profile[i].h,
            Var::ShapedEnd => {
                self.initialize()?;
                self.start.as_ref().expect("initialized").shaped_end()
            }
            v => return Err(SlaveError::error(format!("{v:?} is not a Real"))),
        })
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        match self.var(VarType::Integer, vr)? {
            Var::Segments => Ok(self.settings.segments as i32),
            v => Err(SlaveError::error(format!("{v:?} is not an Integer"))),
        }
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        Err(SlaveError::error(format!("unknown Boolean value reference {vr}")))
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let mut s = self.settings.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            let var = self.var(VarType::Real, vr)?;
            check_value(var, v)?;
            match var {
                Var::V0 => s.v0 = v,
                Var::H0 => s.h0 = v,
                Var::RateV => s.shaping.rate_v = v,
                Var::RateH => s.shaping.rate_h = v,
                Var::Time(i) => s.profile[i].time = v,
                Var::V(i) => s.profile[i].v = v,
                Var::H(i) => s.profile[i].h = v,
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        self.settings = s;
        self.start = None;
        self.cmd = None;
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        let mut s = self.settings.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            match self.var(VarType::Integer, vr)? {
                Var::Segments if !(0..=MAX_SEGMENTS as i32).contains(&v) => {
                    return Err(bad("segments", v, &format!("0 .. {MAX_SEGMENTS} (the number of segments used)")));
                }
                Var::Segments => s.segments = v as usize,
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        self.settings = s;
        self.start = None;
        self.cmd = None;
        Ok(())
    }

    fn set_boolean(&mut self, vrs: &[u32], _values: &[bool]) -> Result<()> {
        Err(SlaveError::error(format!("unknown Boolean value reference {}", vrs.first().copied().unwrap_or(0))))
    }

    fn initialize(&mut self) -> Result<()> {
        if self.start.is_some() {
            return Ok(());
        }
        let c = self.settings.command()?;
        let mut running = c.clone();
        running.advance_to(self.t0);
        self.cmd = Some(running);
        self.start = Some(c);
        Ok(())
    }

    fn set_start_time(&mut self, t0: f64) {
        self.t0 = t0;
        self.me_time = t0;
        if let Some(start) = &self.start {
            let mut running = start.clone();
            running.advance_to(t0);
            self.cmd = Some(running);
        }
    }

    /// The references at t + h as the continuous profile gives them, whatever the step grid
    /// (issue 22 item 6): `Command::advance(h)`, cut at the segment times inside the step (one
    /// tolerance, `sim::command::same_time`, for the cuts and the targets), so the ramp starts at
    /// its segment time and not at the next communication point; with no segment time inside, bit
    /// for bit `Command::step` as `waverider simulate --command`. Model Exchange evaluates the
    /// same profile (`Command::advance_to`, the same method).
    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        self.initialize()?;
        let start = self.start.as_ref().expect("initialized");
        let cmd = self.cmd.as_mut().expect("initialized");
        if !same_time(cmd.time(), t) {
            *cmd = start.clone();
            cmd.advance_to(t);
        }
        cmd.advance(h);
        Ok(())
    }

    fn reset(&mut self) {
        *self = CommandSlave { model_exchange: self.model_exchange, ..CommandSlave::default() };
    }

    fn set_model_exchange(&mut self, on: bool) {
        self.model_exchange = on;
    }

    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        if self.model_exchange { Some(self) } else { None }
    }

    fn clone_box(&self) -> Box<dyn Slave> {
        Box::new(self.clone())
    }

    fn snapshot(&self) -> serde_json::Value {
        serde_json::to_value(CommandSnapshot {
            settings: self.settings.clone(),
            running: self.cmd.as_ref().map(|c| c.state()),
            me_time: self.me_time,
            t0: self.t0,
        })
        .expect("command snapshot serializes")
    }

    fn restore(&mut self, snap: serde_json::Value) -> Result<()> {
        let s: CommandSnapshot = decode(snap, "Command")?;
        let st = &s.settings;
        let scalars =
            [(Var::V0, st.v0), (Var::H0, st.h0), (Var::RateV, st.shaping.rate_v), (Var::RateH, st.shaping.rate_h)];
        let segs = st
            .profile
            .iter()
            .enumerate()
            .flat_map(|(i, p)| [(Var::Time(i), p.time), (Var::V(i), p.v), (Var::H(i), p.h)]);
        for (var, v) in scalars.into_iter().chain(segs) {
            check_value(var, v).map_err(|e| SlaveError::error(format!("FMU state: {}", e.message)))?;
        }
        if st.segments > MAX_SEGMENTS || !s.me_time.is_finite() || !s.t0.is_finite() {
            return Err(SlaveError::error("FMU state: segment count or time out of range"));
        }
        let mut next = CommandSlave {
            settings: s.settings.clone(),
            model_exchange: self.model_exchange,
            me_time: s.me_time,
            t0: s.t0,
            ..Default::default()
        };
        if let Some(state) = s.running {
            next.initialize().map_err(|e| SlaveError::error(format!("FMU state: {}", e.message)))?;
            next.cmd
                .as_mut()
                .expect("initialized")
                .set_state(state)
                .map_err(|e| SlaveError::error(format!("FMU state: {e}")))?;
        }
        *self = next;
        Ok(())
    }
}

impl ModelExchange for CommandSlave {
    fn n_states(&self) -> usize {
        0
    }

    fn set_time(&mut self, t: f64) {
        self.me_time = t;
    }

    fn set_states(&mut self, _x: &[f64]) -> Result<()> {
        Ok(())
    }

    fn get_states(&mut self, _x: &mut [f64]) -> Result<()> {
        Ok(())
    }

    fn get_derivatives(&mut self, _dx: &mut [f64]) -> Result<()> {
        Ok(())
    }

    fn nominals(&self, _x: &mut [f64]) {}
}

#[derive(serde::Serialize, serde::Deserialize)]
struct CommandSnapshot {
    settings: CommandSettings,
    /// (t, v_ref, h_ref) of the running command, if initialized.
    running: Option<(f64, f64, f64)>,
    me_time: f64,
    /// The experiment's start time (absent in states of earlier builds: 0).
    #[serde(default)]
    t0: f64,
}
