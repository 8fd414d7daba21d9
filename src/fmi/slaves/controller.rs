//! The `LqrRigid` and `LqrFlexible` controller slaves (DESIGN.md "The FMUs").
//!
//! At initialization each trims and linearizes its design model (rigid 5-state or flexible
//! 11-state) at (`mach0`, `h0`), solves the CARE and exposes K, x*, u* as calculated parameters.
//! `DoStep(t, h)` samples the inputs set before the step and makes u = u* + K (x − x*), limited
//! to [`phi_min`, `phi_max`] × [`delta_e_min`, `delta_e_max`], its output after the step. Before
//! the first step the outputs are u*, whatever the inputs hold.

use crate::analysis::{Lqr, Weights, design};
use crate::fmi::description::{ModelInfo, VarType, indices, position, str_eq};
use crate::fmi::slave::{Kind, Result, Slave, SlaveError, VarMeta, decode};
use crate::model::params::REAL_PARAMS;
use crate::model::{ElasticCoupling, INPUT_NAMES, Input, Params, STATE_NAMES, State, Vehicle};

use crate::settings::ranges::{LIMIT_NAMES, WEIGHT_NAMES};
/// Output limits: the one definition, [`crate::sim::tracking::OUTPUT_LIMITS`].
pub const LIMIT_DEFAULTS: [f64; 4] = crate::sim::tracking::OUTPUT_LIMITS;

/// A variable of LqrRigid.xml / LqrFlexible.xml, as the slave serves it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    /// Input: the plant state of that index (STATE_NAMES order).
    Input(usize),
    /// Output: the input of that index (phi, delta_e).
    Output(usize),
    /// Parameter: the design model's parameter of that index (MODEL.md §11).
    ModelParam(usize),
    /// Parameter modes: the design model's number of bending modes.
    Modes,
    /// Parameter elastic_coupling of the design model.
    Coupling,
    /// Parameter mach0: the design Mach number \[1\].
    Mach0,
    /// Parameter h0: the design altitude \[m\].
    H0,
    /// Parameter: the LQR weight of that index ([`WEIGHT_NAMES`]).
    Weight(usize),
    /// Parameter: the output limit of that index ([`LIMIT_NAMES`]).
    Limit(usize),
    /// K\[i,j\], 0-based.
    Gain(usize, usize),
    /// Calculated parameter x_trim\[j\]: the design trim state of index j.
    XTrim(usize),
    /// Calculated parameter u_trim\[i\]: the design trim input of index i.
    UTrim(usize),
    /// Calculated parameter: the design's relative Riccati residual \[1\].
    RiccatiResidual,
    /// Calculated parameter: the largest real part of the closed-loop eigenvalues [1/s].
    ClosedLoopMaxRe,
}

const fn resolve(name: &str, n: usize, flexible: bool) -> Option<Var> {
    if let Some(i) = position(&STATE_NAMES, name) {
        return Some(Var::Input(i));
    }
    if let Some(i) = position(&INPUT_NAMES, name) {
        return Some(Var::Output(i));
    }
    if let Some(i) = position(&WEIGHT_NAMES, name) {
        return if i == 5 && !flexible { None } else { Some(Var::Weight(i)) };
    }
    if let Some(i) = position(&LIMIT_NAMES, name) {
        return Some(Var::Limit(i));
    }
    let mut i = 0;
    while i < REAL_PARAMS.len() {
        if str_eq(REAL_PARAMS[i].name, name) {
            return Some(Var::ModelParam(i));
        }
        i += 1;
    }
    if let Some((r, c)) = indices(name, "K") {
        return if r <= 2 && c >= 1 && c <= n { Some(Var::Gain(r - 1, c - 1)) } else { None };
    }
    if let Some((j, 0)) = indices(name, "x_trim") {
        return if j <= n { Some(Var::XTrim(j - 1)) } else { None };
    }
    if let Some((j, 0)) = indices(name, "u_trim") {
        return if j <= 2 { Some(Var::UTrim(j - 1)) } else { None };
    }
    if str_eq(name, "modes") {
        return if flexible { Some(Var::Modes) } else { None };
    }
    if str_eq(name, "elastic_coupling") {
        return Some(Var::Coupling);
    }
    if str_eq(name, "mach0") {
        return Some(Var::Mach0);
    }
    if str_eq(name, "h0") {
        return Some(Var::H0);
    }
    if str_eq(name, "riccati_residual") {
        return Some(Var::RiccatiResidual);
    }
    if str_eq(name, "closed_loop_max_re") {
        return Some(Var::ClosedLoopMaxRe);
    }
    None
}

/// LqrRigid's description (generated from `modelDescription/LqrRigid.xml`).
pub static INFO_RIGID: ModelInfo<Var> = crate::fmi::generated::lqr_rigid::model_info!(resolve_rigid);
/// LqrFlexible's description (generated from `modelDescription/LqrFlexible.xml`).
pub static INFO_FLEXIBLE: ModelInfo<Var> = crate::fmi::generated::lqr_flexible::model_info!(resolve_flexible);

/// `LqrRigid.xml` names (compile-time, see build.rs).
pub const fn resolve_rigid(name: &str) -> Option<Var> {
    resolve(name, 5, false)
}

/// `LqrFlexible.xml` names (compile-time, see build.rs).
pub const fn resolve_flexible(name: &str) -> Option<Var> {
    resolve(name, 11, true)
}

/// The controller FMU's parameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ControllerSettings {
    /// The design model's parameters.
    pub params: Params,
    /// The design Mach number \[1\].
    pub mach0: f64,
    /// The design altitude \[m\].
    pub h0: f64,
    /// The LQR weights.
    pub weights: Weights,
    /// The output limits [phi_min, phi_max \[1\], delta_e_min, delta_e_max \[rad\]].
    pub limits: [f64; 4],
}

impl ControllerSettings {
    /// The start values of LqrFlexible (`flexible`) or LqrRigid.
    pub fn new(flexible: bool) -> Self {
        ControllerSettings {
            params: if flexible { Params::default() } else { Params::rigid() },
            mach0: crate::sim::start::DESIGN_MACH,
            h0: crate::sim::start::DESIGN_ALTITUDE,
            weights: Weights::default(),
            limits: LIMIT_DEFAULTS,
        }
    }
}

fn weight_mut(w: &mut Weights, i: usize) -> &mut f64 {
    match i {
        0 => &mut w.q_v,
        1 => &mut w.q_alpha,
        2 => &mut w.q_q,
        3 => &mut w.q_h,
        4 => &mut w.q_theta,
        5 => &mut w.q_eta,
        6 => &mut w.r_phi,
        _ => &mut w.r_delta_e,
    }
}

/// The LqrRigid / LqrFlexible FMU: u = u* + K (x − x*) about its design model's trim, limited.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSlave {
    /// LqrFlexible (true) or LqrRigid (false).
    pub flexible: bool,
    /// Its parameters.
    pub settings: ControllerSettings,
    /// The plant state last set on its inputs.
    pub x_in: State,
    /// Its output [phi, delta_e] (u* until the first step).
    pub u_out: Input,
    /// The design, once initialized.
    pub lqr: Option<Box<Lqr>>,
    /// Model Exchange: the outputs follow the inputs at every evaluation (no hold).
    pub model_exchange: bool,
}

impl ControllerSlave {
    /// A controller slave with its start values.
    pub fn new(flexible: bool) -> Self {
        ControllerSlave {
            flexible,
            settings: ControllerSettings::new(flexible),
            x_in: State::zeros(),
            u_out: Input::zeros(),
            lqr: None,
            model_exchange: false,
        }
    }

    fn info(&self) -> &'static ModelInfo<Var> {
        if self.flexible { &INFO_FLEXIBLE } else { &INFO_RIGID }
    }

    fn var(&self, ty: VarType, vr: u32) -> Result<Var> {
        self.info().handler(ty, vr)
    }

    fn limited(&self, u: Input) -> Input {
        let l = &self.settings.limits;
        Input::new(u[0].clamp(l[0], l[1]), u[1].clamp(l[2], l[3]))
    }

    fn lqr(&mut self) -> Result<&Lqr> {
        self.initialize()?;
        Ok(self.lqr.as_deref().expect("initialized"))
    }
}

/// Range checks of the controller's own settings (the model parameters check themselves),
/// shared by fmi2SetReal and the FMU-state restore.
fn check_settings(c: &ControllerSettings) -> Result<()> {
    // The run settings' ranges (crate::settings), in the FMU's variable names.
    use crate::settings::{Spelling, check_altitude, check_mach};
    let fmu = |e: crate::settings::ScenarioError| SlaveError::error(e.message(Spelling::Fmu));
    check_mach(c.mach0).map_err(fmu)?;
    check_altitude(c.h0).map_err(fmu)?;
    c.weights.validate().map_err(|e| SlaveError::error(e.to_string()))?;
    check_limits(&c.limits)
}

/// The output limits [phi_min, phi_max, delta_e_min, delta_e_max] of a controller FMU (the
/// regulators and LqiScheduled): the run settings' [`crate::settings::check_limits`].
pub(super) fn check_limits(l: &[f64; 4]) -> Result<()> {
    crate::settings::check_limits(l).map_err(|e| SlaveError::error(e.message(crate::settings::Spelling::Fmu)))
}

impl Slave for ControllerSlave {
    fn kind(&self) -> Kind {
        if self.flexible { Kind::LqrFlexible } else { Kind::LqrRigid }
    }

    fn describe(&self, ty: VarType, vr: u32) -> Option<VarMeta> {
        self.info().meta(ty, vr)
    }

    fn get_real(&mut self, vr: u32) -> Result<f64> {
        let s = &self.settings;
        Ok(match self.var(VarType::Real, vr)? {
            Var::Input(i) => self.x_in[i],
            Var::ModelParam(i) => s.params.get_real(REAL_PARAMS[i].name).expect("listed"),
            Var::Mach0 => s.mach0,
            Var::H0 => s.h0,
            Var::Weight(i) => {
                let mut w = s.weights;
                *weight_mut(&mut w, i)
            }
            Var::Limit(i) => s.limits[i],
            Var::Output(i) => {
                self.initialize()?;
                if self.model_exchange && self.lqr.is_some() {
                    let x = self.x_in;
                    let u = self.lqr()?.control(&x);
                    self.u_out = self.limited(u);
                }
                self.u_out[i]
            }
            Var::Gain(i, j) => {
                let modes = s.params.modes;
                let k = &self.lqr()?.k;
                if j >= k.ncols() {
                    // The design model has 5 + 2 modes states: with modes < 3 the last columns of
                    // the description's K[2, 11] do not exist (they panicked here before).
                    return Err(SlaveError::error(format!(
                        "K[{},{}] does not exist: the design model with modes = {} has {} states (K is 2 x {})",
                        i + 1,
                        j + 1,
                        modes,
                        k.ncols(),
                        k.ncols()
                    )));
                }
                k[(i, j)]
            }
            Var::XTrim(j) => self.lqr()?.x_trim[j],
            Var::UTrim(i) => self.lqr()?.u_trim[i],
            Var::RiccatiResidual => self.lqr()?.relative_residual,
            Var::ClosedLoopMaxRe => self.lqr()?.max_closed_loop_re(),
            v => return Err(SlaveError::error(format!("{v:?} is not a Real"))),
        })
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        Ok(match self.var(VarType::Integer, vr)? {
            Var::Modes => self.settings.params.modes as i32,
            Var::Coupling => self.settings.params.elastic_coupling.as_int(),
            v => return Err(SlaveError::error(format!("{v:?} is not an Integer"))),
        })
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        Err(SlaveError::error(format!("unknown Boolean value reference {vr}")))
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let mut s = self.settings.clone();
        let mut x = self.x_in;
        let mut design_changed = false;
        for (&vr, &v) in vrs.iter().zip(values) {
            match self.var(VarType::Real, vr)? {
                Var::Input(i) if !v.is_finite() => {
                    return Err(SlaveError::refused(STATE_NAMES[i], v, "a finite number"));
                }
                Var::Input(i) => {
                    x[i] = v;
                    continue;
                }
                Var::ModelParam(i) => {
                    s.params.set_real(REAL_PARAMS[i].name, v).map_err(|e| SlaveError::error(e.to_string()))?
                }
                Var::Mach0 => s.mach0 = v,
                Var::H0 => s.h0 = v,
                Var::Weight(i) => *weight_mut(&mut s.weights, i) = v,
                Var::Limit(i) => s.limits[i] = v,
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
            design_changed = true;
        }
        check_settings(&s)?;
        self.settings = s;
        self.x_in = x;
        if design_changed {
            self.lqr = None;
        }
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        let mut s = self.settings.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            match self.var(VarType::Integer, vr)? {
                Var::Modes if !(1..=3).contains(&v) => {
                    return Err(SlaveError::refused("modes", v, "1 .. 3 bending modes in the flexible design model"));
                }
                Var::Modes => s.params.modes = v as u8,
                Var::Coupling => {
                    s.params.elastic_coupling = ElasticCoupling::from_int(v as i64).ok_or_else(|| {
                        SlaveError::refused("elastic_coupling", v, "1 (kinematic) or 2 (seed_literal)")
                    })?
                }
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        self.settings = s;
        self.lqr = None;
        Ok(())
    }

    fn set_boolean(&mut self, vrs: &[u32], _values: &[bool]) -> Result<()> {
        Err(SlaveError::error(format!("unknown Boolean value reference {}", vrs.first().copied().unwrap_or(0))))
    }

    fn initialize(&mut self) -> Result<()> {
        if self.lqr.is_some() {
            return Ok(());
        }
        let s = &self.settings;
        let vehicle = Vehicle::new(s.params.clone()).map_err(|e| SlaveError::error(e.to_string()))?;
        let lqr = design(&vehicle, s.mach0, s.h0, &s.weights)
            .map_err(|e| SlaveError::error(format!("LQR design failed: {e}")))?;
        self.u_out = self.limited(lqr.u_trim);
        self.lqr = Some(Box::new(lqr));
        Ok(())
    }

    fn do_step(&mut self, _t: f64, _h: f64) -> Result<()> {
        let x = self.x_in;
        let u = self.lqr()?.control(&x);
        self.u_out = self.limited(u);
        Ok(())
    }

    fn reset(&mut self) {
        *self = ControllerSlave { model_exchange: self.model_exchange, ..ControllerSlave::new(self.flexible) };
    }

    fn set_model_exchange(&mut self, on: bool) {
        self.model_exchange = on;
    }

    fn clone_box(&self) -> Box<dyn Slave> {
        Box::new(self.clone())
    }

    fn snapshot(&self) -> serde_json::Value {
        serde_json::to_value(ControllerSnapshot {
            flexible: self.flexible,
            settings: self.settings.clone(),
            x_in: self.x_in.as_slice().try_into().expect("11 inputs"),
            u_out: [self.u_out[0], self.u_out[1]],
            designed: self.lqr.is_some(),
        })
        .expect("controller snapshot serializes")
    }

    fn restore(&mut self, snap: serde_json::Value) -> Result<()> {
        let s: ControllerSnapshot = decode(snap, if self.flexible { "LqrFlexible" } else { "LqrRigid" })?;
        if s.flexible != self.flexible {
            return Err(SlaveError::error("FMU state belongs to the other controller FMU"));
        }
        if !s.x_in.iter().chain(s.u_out.iter()).all(|v| v.is_finite()) {
            return Err(SlaveError::error("FMU state holds non-finite values"));
        }
        s.settings.params.validate().map_err(|e| SlaveError::error(format!("FMU state: {e}")))?;
        check_settings(&s.settings).map_err(|e| SlaveError::error(format!("FMU state: {}", e.message)))?;
        if (s.settings.params.modes >= 1) != s.flexible {
            return Err(SlaveError::error("FMU state: the design model's modes do not match this controller"));
        }
        let mut next = ControllerSlave {
            flexible: s.flexible,
            settings: s.settings,
            x_in: State::from_column_slice(&s.x_in),
            u_out: Input::zeros(),
            lqr: None,
            model_exchange: self.model_exchange,
        };
        if s.designed {
            next.initialize()?;
        }
        next.u_out = Input::new(s.u_out[0], s.u_out[1]);
        *self = next;
        Ok(())
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct ControllerSnapshot {
    flexible: bool,
    settings: ControllerSettings,
    x_in: [f64; 11],
    u_out: [f64; 2],
    designed: bool,
}
