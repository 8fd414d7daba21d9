//! The `LqiScheduled` slave (issue 12): the gain-scheduled LQI tracking controller as an FMU,
//! wrapping [`crate::sim::tracking::LqiController`] with a [`crate::sim::tracking::Law::Scheduled`]
//! law designed by [`crate::analysis::schedule::Schedule::design`] (the same code as
//! `waverider simulate --controller lqi-scheduled`).
//!
//! **Initialization** designs the schedule on the design model (`design_model`: 1 rigid, 2
//! flexible, the default vehicle of each) over the grid `mach_min:mach_max:mach_step` ×
//! `altitude_min:altitude_max:altitude_step` (the ranges of `waverider envelope`, at most
//! [`MAX_GRID_POINTS`] points) with the weights and limits; `flyable_points` and
//! `closed_loop_max_re` are its calculated parameters. The outputs before the first step are
//! u* of the law at the reference inputs as they are when read (a host may connect them during
//! initialization, after the controller was designed), limited; with the inputs at their start
//! values, the design trim at Ma 8 / 26 km, that is its trim input.
//!
//! **Co-Simulation.** DoStep(t, h) samples the inputs set before the step, makes
//! u = sat(u* + K [x − x_r; int_v; int_h]) (its output after the step) and advances the
//! integrators by h·rate (`LqiController::try_step`, forward Euler over the hold interval, with
//! conditional integration), exactly the native loop's controller step.
//!
//! **Model Exchange.** The integrators are the FMU's two continuous states (`int_v`, `int_h`),
//! their derivatives the rates of the conditional integration (`der(int_v)`, `der(int_h)`); the
//! outputs are the law at the current inputs and states at every evaluation (no hold), as the
//! LqrRigid / LqrFlexible FMUs do in Model Exchange. The conditional integration (an integrator
//! held while its output limit binds in the direction it would push) switches the derivatives
//! discontinuously; no event indicators are declared for it, so the host's error control meets
//! the jump (it shrinks the step there), as it meets the kinks of the output limits.
//!
//! **Inputs.** A non-finite input is refused at SetReal (Error). A reference the law cannot use
//! (v_ref ≤ 0: no scheduling Mach; `tracking::check_reference`) is refused at the point where it
//! would be used, with a warning naming it: DoStep then holds the outputs and the integrators
//! (Model Exchange: outputs held, integrator derivatives 0), one warning per hold. This is what a
//! host sees that starts its connections at 0 before the first exchange (fmpy's SSP runner): the
//! controller's first step then does nothing, instead of failing the run. Once the law has used
//! a usable reference (a step or an evaluation), an unusable one is an Error; at initialization
//! it is an Error too. A scheduling point outside the grid or in a cell with a non-flyable corner is clamped
//! (a warning, once: `Schedule::interpolate`).
//!
//! **FMU state**: the settings, the inputs, the held outputs, the integrators and the
//! controller's flags; the schedule is designed again on restore (deterministic).

use super::controller::{LIMIT_DEFAULTS, check_limits};
use crate::analysis::Weights;
use crate::analysis::lqi::IntegralWeights;
use crate::analysis::schedule::{Schedule, grid_range};
use crate::fmi::description::{ModelInfo, VarType, position, str_eq};
use crate::fmi::slave::{Kind, ModelExchange, Result, Slave, SlaveError, VarMeta, decode};
use crate::model::{Input, Params, STATE_NAMES, State, Vehicle};
use crate::settings::ranges::{LIMIT_NAMES, WEIGHT_NAMES};
use crate::sim::command::check_reference;
use crate::sim::tracking::{Law, LqiController};

/// The largest design grid the FMU designs (at ~1 ms per point, a few seconds).
pub const MAX_GRID_POINTS: usize = 2500;

/// The design-grid parameters, in [`LqiSettings::grid`] order.
pub const GRID_NAMES: [&str; 6] =
    ["mach_min", "mach_max", "mach_step", "altitude_min", "altitude_max", "altitude_step"];

/// A variable of LqiScheduled.xml, as the slave serves it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    /// Input: the plant state of that index (STATE_NAMES order).
    Input(usize),
    /// Input v_ref [m/s].
    VRef,
    /// Input h_ref \[m\].
    HRef,
    /// Output: the input of that index (phi, delta_e).
    Output(usize),
    /// Continuous state: the integrator int_v (0) or int_h (1).
    Integrator(usize),
    /// Derivative of the integrator of that index.
    IntegratorRate(usize),
    /// Parameter: the design grid's value of that index ([`GRID_NAMES`]).
    Grid(usize),
    /// Parameter: the LQR weight of that index.
    Weight(usize),
    /// Parameter: the integral weight of that index (q_int_v, q_int_h).
    IntegralWeight(usize),
    /// Parameter: the output limit of that index.
    Limit(usize),
    /// Parameter design_model (rigid or flexible).
    DesignModel,
    /// Calculated parameter: the grid points with a design.
    FlyablePoints,
    /// Calculated parameter: the largest closed-loop real part over the grid [1/s].
    ClosedLoopMaxRe,
}

/// `LqiScheduled.xml` names (compile-time, see build.rs).
pub const fn resolve(name: &str) -> Option<Var> {
    if let Some(i) = position(&STATE_NAMES, name) {
        return Some(Var::Input(i));
    }
    if let Some(i) = position(&crate::model::INPUT_NAMES, name) {
        return Some(Var::Output(i));
    }
    if let Some(i) = position(&GRID_NAMES, name) {
        return Some(Var::Grid(i));
    }
    if let Some(i) = position(&WEIGHT_NAMES, name) {
        return Some(Var::Weight(i));
    }
    if let Some(i) = position(&LIMIT_NAMES, name) {
        return Some(Var::Limit(i));
    }
    if let Some(i) = position(&["q_int_v", "q_int_h"], name) {
        return Some(Var::IntegralWeight(i));
    }
    if let Some(i) = position(&["int_v", "int_h"], name) {
        return Some(Var::Integrator(i));
    }
    if let Some(i) = position(&["der(int_v)", "der(int_h)"], name) {
        return Some(Var::IntegratorRate(i));
    }
    if str_eq(name, "v_ref") {
        return Some(Var::VRef);
    }
    if str_eq(name, "h_ref") {
        return Some(Var::HRef);
    }
    if str_eq(name, "design_model") {
        return Some(Var::DesignModel);
    }
    if str_eq(name, "flyable_points") {
        return Some(Var::FlyablePoints);
    }
    if str_eq(name, "closed_loop_max_re") {
        return Some(Var::ClosedLoopMaxRe);
    }
    None
}

/// The inputs' start values: the flexible design trim at Ma 8 / 26 km (`waverider trim
/// --flexible`), then v_ref, h_ref = its v, h.
pub const INPUT_START: [f64; 13] = [
    2392.4506271395016,
    -0.003628744857857257,
    0.0,
    26000.0,
    -0.003628744857857257,
    -11.063641517439228,
    0.0,
    -0.29104049172049473,
    0.0,
    0.749381005562957,
    0.0,
    2392.4506271395016,
    26000.0,
];

pub use super::design_model::{DESIGN_FLEXIBLE, DESIGN_RIGID};

/// The LqiScheduled FMU's parameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LqiSettings {
    /// [mach_min, mach_max, mach_step, altitude_min, altitude_max, altitude_step].
    pub grid: [f64; 6],
    /// The LQR weights of every grid design.
    pub weights: Weights,
    /// The integral weights (q_int_v, q_int_h).
    pub integral: IntegralWeights,
    /// The output limits [phi_min, phi_max \[1\], delta_e_min, delta_e_max \[rad\]].
    pub limits: [f64; 4],
    /// The design model: flexible (true) or rigid.
    pub flexible: bool,
}

impl Default for LqiSettings {
    fn default() -> Self {
        LqiSettings {
            grid: crate::analysis::schedule::DEFAULT_GRID,
            weights: Weights::default(),
            integral: IntegralWeights::default(),
            limits: LIMIT_DEFAULTS,
            flexible: true,
        }
    }
}

impl LqiSettings {
    /// The grid axes, checked (`grid_range`: finite, end ≥ start, step > 0) and at most
    /// [`MAX_GRID_POINTS`] points.
    fn axes(&self) -> Result<(Vec<f64>, Vec<f64>)> {
        let g = &self.grid;
        let axis = |a: f64, b: f64, s: f64, what: &str| {
            grid_range(a, b, s).map_err(|e| SlaveError::error(format!("design grid, {what}: {e}")))
        };
        let machs = axis(g[0], g[1], g[2], "mach_min:mach_max:mach_step")?;
        let alts = axis(g[3], g[4], g[5], "altitude_min:altitude_max:altitude_step")?;
        if machs.len() * alts.len() > MAX_GRID_POINTS {
            return Err(SlaveError::error(format!(
                "design grid of {} x {} points is not allowed: at most {MAX_GRID_POINTS} points",
                machs.len(),
                alts.len()
            )));
        }
        Ok((machs, alts))
    }
}

fn weight_mut(w: &mut Weights, i: usize) -> &mut f64 {
    [&mut w.q_v, &mut w.q_alpha, &mut w.q_q, &mut w.q_h, &mut w.q_theta, &mut w.q_eta, &mut w.r_phi, &mut w.r_delta_e]
        .into_iter()
        .nth(i)
        .expect("8 weights")
}

/// The check of a value as it is set: finite (a weight's range is checked with it, the grid's
/// consistency and the limits' rules at initialization, since a host may set them in any order).
fn check_value(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(SlaveError::refused(name, v, "a finite number"));
    }
    Ok(())
}

/// The LqiScheduled FMU: the gain-scheduled LQI with anti-windup.
#[derive(Debug, Clone, PartialEq)]
pub struct LqiSlave {
    /// Its parameters.
    pub settings: LqiSettings,
    /// The 11 states, v_ref, h_ref.
    pub inputs: [f64; 13],
    /// Its output [phi, delta_e].
    pub u_out: Input,
    /// int_v, int_h at initialization (their start values, or set before it).
    int0: [f64; 2],
    /// Co-Simulation: whether a step has been taken (before it, the outputs are u* at the current
    /// reference inputs).
    stepped: bool,
    /// Whether the law has used a reference (a step or an ME evaluation with v_ref > 0): from
    /// then on an unusable reference is an Error, not a hold (the hold is for a host whose
    /// connections start at 0.0 before the first step).
    tracked: bool,
    /// Whether the hold's warning has been given (once, not at every ME evaluation).
    hold_noted: bool,
    ctrl: Option<Box<LqiController>>,
    /// Model Exchange: the integrators are continuous states (outputs follow the inputs).
    model_exchange: bool,
    notes: Vec<String>,
}

impl Default for LqiSlave {
    fn default() -> Self {
        LqiSlave {
            settings: LqiSettings::default(),
            inputs: INPUT_START,
            u_out: Input::zeros(),
            int0: [0.0; 2],
            stepped: false,
            tracked: false,
            hold_noted: false,
            ctrl: None,
            model_exchange: false,
            notes: Vec::new(),
        }
    }
}

/// LqiScheduled's description (generated from `modelDescription/LqiScheduled.xml`).
pub static INFO: ModelInfo<Var> = crate::fmi::generated::lqi_scheduled::model_info!(resolve);

impl LqiSlave {
    fn info(&self) -> &'static ModelInfo<Var> {
        &INFO
    }

    fn var(&self, ty: VarType, vr: u32) -> Result<Var> {
        self.info().handler(ty, vr)
    }

    fn x(&self) -> State {
        State::from_column_slice(&self.inputs[..11])
    }

    fn reference(&self) -> (f64, f64) {
        (self.inputs[11], self.inputs[12])
    }

    fn ctrl(&mut self) -> Result<&mut LqiController> {
        self.initialize()?;
        Ok(self.ctrl.as_deref_mut().expect("initialized"))
    }

    fn schedule(&mut self) -> Result<&Schedule> {
        match self.ctrl()?.law() {
            Law::Scheduled(s) => Ok(s),
            Law::Single(_) => unreachable!("the FMU designs a schedule"),
        }
    }

    /// The reference if the law can use it, else a note naming it (`what`: what is held; one
    /// note per hold).
    fn usable_reference(&mut self, what: &str) -> Option<(f64, f64)> {
        let (vr, hr) = self.reference();
        match check_reference(vr, hr) {
            Ok(()) => Some((vr, hr)),
            Err(e) => {
                if !self.hold_noted {
                    self.notes.push(format!("{e}; {what}"));
                    self.hold_noted = true;
                }
                None
            }
        }
    }

    /// The reference the law is about to use: usable, or a hold (`None`, with one warning) until
    /// the law has used a usable one, after which an unusable reference is an Error.
    fn tracking_reference(&mut self, what: &str) -> Result<Option<(f64, f64)>> {
        let (vr, hr) = self.reference();
        match check_reference(vr, hr) {
            Ok(()) => {
                self.tracked = true;
                self.hold_noted = false;
                Ok(Some((vr, hr)))
            }
            Err(e) if self.tracked => Err(SlaveError::error(format!(
                "{e}; the controller has tracked a usable reference, so this is an error (the \
                 outputs are held only before the first usable reference, for a host whose \
                 connections start at 0)"
            ))),
            Err(_) => Ok(self.usable_reference(what)),
        }
    }

    /// The output before the first step: u* of the law at the reference inputs as they are now
    /// (a host may connect them after the controller was initialized), limited; the last one if
    /// the reference is not usable.
    fn initial_output(&mut self) -> Result<Input> {
        let held = self.u_out;
        let Some((vr, hr)) = self.usable_reference("the output keeps u* of the last usable reference") else {
            return Ok(held);
        };
        let l = self.settings.limits;
        let u = self.ctrl()?.law_at(vr, hr).map_err(|e| SlaveError::error(format!("gain schedule: {e}")))?.2;
        Ok(Input::new(u[0].clamp(l[0], l[1]), u[1].clamp(l[2], l[3])))
    }

    /// Model Exchange: outputs and integrator rates at the current inputs and states.
    fn me_evaluate(&mut self) -> Result<(Input, [f64; 2])> {
        let x = self.x();
        match self.tracking_reference("the outputs are held and the integrators do not move")? {
            Some((vr, hr)) => {
                let (u, rate) =
                    self.ctrl()?.evaluate(&x, vr, hr).map_err(|e| SlaveError::error(format!("gain schedule: {e}")))?;
                self.u_out = u;
                Ok((u, rate))
            }
            None => Ok((self.u_out, [0.0; 2])),
        }
    }
}

impl Slave for LqiSlave {
    fn kind(&self) -> Kind {
        Kind::LqiScheduled
    }

    fn describe(&self, ty: VarType, vr: u32) -> Option<VarMeta> {
        self.info().meta(ty, vr)
    }

    fn get_real(&mut self, vr: u32) -> Result<f64> {
        let s = &self.settings;
        Ok(match self.var(VarType::Real, vr)? {
            Var::Input(i) => self.inputs[i],
            Var::VRef => self.inputs[11],
            Var::HRef => self.inputs[12],
            Var::Grid(i) => s.grid[i],
            Var::Weight(i) => {
                let mut w = s.weights;
                *weight_mut(&mut w, i)
            }
            Var::IntegralWeight(0) => s.integral.q_int_v,
            Var::IntegralWeight(_) => s.integral.q_int_h,
            Var::Limit(i) => s.limits[i],
            Var::Output(i) => {
                self.initialize()?;
                if self.model_exchange {
                    self.me_evaluate()?;
                } else if !self.stepped {
                    self.u_out = self.initial_output()?;
                }
                self.u_out[i]
            }
            Var::Integrator(i) => self.ctrl.as_deref().map_or(self.int0, |c| c.integrators())[i],
            Var::IntegratorRate(i) => {
                self.initialize()?;
                if self.model_exchange {
                    self.me_evaluate()?.1[i]
                } else {
                    // Co-Simulation: the rate the next step would integrate with.
                    let x = self.x();
                    match self.usable_reference("the integrators would not move") {
                        Some((vr, hr)) => {
                            let mut probe = self.ctrl()?.clone();
                            probe.evaluate(&x, vr, hr).map_err(|e| SlaveError::error(format!("gain schedule: {e}")))?.1
                                [i]
                        }
                        None => 0.0,
                    }
                }
            }
            Var::ClosedLoopMaxRe => self.schedule()?.max_closed_loop_re(),
            v => return Err(SlaveError::error(format!("{v:?} is not a Real"))),
        })
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        Ok(match self.var(VarType::Integer, vr)? {
            Var::DesignModel => {
                if self.settings.flexible {
                    DESIGN_FLEXIBLE
                } else {
                    DESIGN_RIGID
                }
            }
            Var::FlyablePoints => self.schedule()?.flyable_count() as i32,
            v => return Err(SlaveError::error(format!("{v:?} is not an Integer"))),
        })
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        Err(SlaveError::error(format!("unknown Boolean value reference {vr}")))
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let mut s = self.settings.clone();
        let mut inputs = self.inputs;
        let mut design_changed = false;
        let mut integrators = None;
        for (&vr, &v) in vrs.iter().zip(values) {
            let var = self.var(VarType::Real, vr)?;
            let name = self.info().find(VarType::Real, vr).map_or("?", |d| d.name);
            match var {
                Var::Input(i) => {
                    check_value(name, v)?;
                    inputs[i] = v;
                }
                Var::VRef | Var::HRef => {
                    check_value(name, v)?;
                    inputs[if var == Var::VRef { 11 } else { 12 }] = v;
                }
                Var::Integrator(i) => {
                    check_value(name, v)?;
                    integrators.get_or_insert([f64::NAN; 2])[i] = v;
                }
                Var::Grid(i) => {
                    check_value(name, v)?;
                    // The run settings' ranges (crate::settings) for the grid's ends.
                    let range = match i {
                        0 | 1 => crate::settings::check_mach(v),
                        3 | 4 => crate::settings::check_altitude(v),
                        _ => Ok(()),
                    };
                    range.map_err(|e| SlaveError::setting(name, &e))?;
                    s.grid[i] = v;
                    design_changed = true;
                }
                Var::Weight(i) => {
                    // The run settings' weight range (q_* >= 0, r_* > 0), as `Weights::validate`.
                    crate::settings::weight_range(crate::settings::Arg::Weight(i), v)
                        .map_err(|allowed| SlaveError::refused(name, v, allowed))?;
                    *weight_mut(&mut s.weights, i) = v;
                    design_changed = true;
                }
                Var::IntegralWeight(i) => {
                    let arg = if i == 0 { crate::settings::Arg::QIntV } else { crate::settings::Arg::QIntH };
                    crate::settings::weight_range(arg, v).map_err(|allowed| SlaveError::refused(name, v, allowed))?;
                    if i == 0 {
                        s.integral.q_int_v = v
                    } else {
                        s.integral.q_int_h = v
                    }
                    design_changed = true;
                }
                Var::Limit(i) => {
                    check_value(name, v)?;
                    s.limits[i] = v;
                    design_changed = true;
                }
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        if design_changed {
            s.weights.validate().map_err(|e| SlaveError::error(e.to_string()))?;
            s.integral.validate().map_err(|e| SlaveError::error(e.to_string()))?;
        }
        if let Some(int) = integrators {
            // int_v / int_h (initial = exact): the state machine lets them be set before the end
            // of initialization only, so they are the integrators' start.
            for j in 0..2 {
                if !int[j].is_nan() {
                    self.int0[j] = int[j];
                }
            }
            if let Some(c) = self.ctrl.as_deref_mut() {
                c.set_integrators(self.int0).map_err(SlaveError::error)?;
            }
        }
        self.settings = s;
        self.inputs = inputs;
        if design_changed {
            self.ctrl = None;
        }
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        let mut s = self.settings.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            match self.var(VarType::Integer, vr)? {
                Var::DesignModel => match v {
                    DESIGN_RIGID => s.flexible = false,
                    DESIGN_FLEXIBLE => s.flexible = true,
                    _ => return Err(SlaveError::refused("design_model", v, "1 (rigid) or 2 (flexible)")),
                },
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        self.settings = s;
        self.ctrl = None;
        Ok(())
    }

    fn set_boolean(&mut self, vrs: &[u32], _values: &[bool]) -> Result<()> {
        Err(SlaveError::error(format!("unknown Boolean value reference {}", vrs.first().copied().unwrap_or(0))))
    }

    fn initialize(&mut self) -> Result<()> {
        if self.ctrl.is_some() {
            return Ok(());
        }
        let s = &self.settings;
        let (machs, alts) = s.axes()?;
        let l = &s.limits;
        check_limits(l)?;
        let design = Vehicle::new(if s.flexible { Params::default() } else { Params::rigid() })
            .map_err(|e| SlaveError::error(e.to_string()))?;
        let schedule = Schedule::design(&design, &machs, &alts, &s.weights, &s.integral, &s.limits)
            .map_err(|e| SlaveError::error(format!("gain schedule design failed: {e}")))?;
        let mut ctrl = LqiController::new(Law::Scheduled(Box::new(schedule)), s.limits)
            .map_err(|e| SlaveError::error(format!("gain schedule: {e}")))?;
        ctrl.set_integrators(self.int0).map_err(SlaveError::error)?;
        let (vr, hr) = self.reference();
        check_reference(vr, hr).map_err(|e| SlaveError::error(format!("at initialization: {e}")))?;
        let u = ctrl.law_at(vr, hr).map_err(|e| SlaveError::error(format!("gain schedule: {e}")))?.2;
        self.notes.extend(ctrl.take_warnings());
        self.u_out = Input::new(u[0].clamp(l[0], l[1]), u[1].clamp(l[2], l[3]));
        self.ctrl = Some(Box::new(ctrl));
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<()> {
        self.initialize()?;
        let x = self.x();
        self.stepped = true;
        let Some((vr, hr)) = self.tracking_reference("this step holds the outputs and the integrators")? else {
            return Ok(());
        };
        self.u_out = self.ctrl()?.try_step(&x, vr, hr, h).map_err(SlaveError::error)?;
        Ok(())
    }

    fn reset(&mut self) {
        *self = LqiSlave { model_exchange: self.model_exchange, ..LqiSlave::default() };
    }

    fn set_model_exchange(&mut self, on: bool) {
        self.model_exchange = on;
    }

    fn take_notes(&mut self) -> Vec<String> {
        let mut notes = std::mem::take(&mut self.notes);
        if let Some(c) = self.ctrl.as_deref_mut() {
            notes.extend(c.take_warnings());
        }
        notes
    }

    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        if self.model_exchange { Some(self) } else { None }
    }

    fn clone_box(&self) -> Box<dyn Slave> {
        Box::new(self.clone())
    }

    fn snapshot(&self) -> serde_json::Value {
        serde_json::to_value(LqiSnapshot {
            settings: self.settings.clone(),
            inputs: self.inputs,
            u_out: [self.u_out[0], self.u_out[1]],
            int0: self.int0,
            stepped: self.stepped,
            tracked: self.tracked,
            running: self.ctrl.as_deref().map(|c| (c.integrators(), c.flags())),
        })
        .expect("LqiScheduled snapshot serializes")
    }

    fn restore(&mut self, snap: serde_json::Value) -> Result<()> {
        let s: LqiSnapshot = decode(snap, "LqiScheduled")?;
        let finite = s
            .inputs
            .iter()
            .chain(&s.u_out)
            .chain(&s.int0)
            .chain(s.running.iter().flat_map(|r| r.0.iter()))
            .all(|v| v.is_finite());
        if !finite {
            return Err(SlaveError::error("FMU state holds non-finite values"));
        }
        let st = &s.settings;
        if !st.grid.iter().chain(&st.limits).all(|v| v.is_finite()) {
            return Err(SlaveError::error("FMU state: the grid or the limits are not finite"));
        }
        st.weights.validate().map_err(|e| SlaveError::error(format!("FMU state: {e}")))?;
        st.integral.validate().map_err(|e| SlaveError::error(format!("FMU state: {e}")))?;
        let mut next = LqiSlave {
            settings: s.settings,
            inputs: s.inputs,
            u_out: Input::zeros(),
            int0: s.int0,
            stepped: s.stepped,
            tracked: s.tracked,
            hold_noted: false,
            ctrl: None,
            model_exchange: self.model_exchange,
            notes: Vec::new(),
        };
        if let Some((int, flags)) = s.running {
            // The reference at initialization was valid (else it failed); designed again here
            // from the settings, then the run-time state put back.
            let reference = (next.inputs[11], next.inputs[12]);
            next.inputs[11] = INPUT_START[11];
            next.inputs[12] = INPUT_START[12];
            next.initialize().map_err(|e| SlaveError::error(format!("FMU state: {}", e.message)))?;
            (next.inputs[11], next.inputs[12]) = reference;
            let c = next.ctrl.as_deref_mut().expect("initialized");
            c.set_integrators(int).map_err(|e| SlaveError::error(format!("FMU state: {e}")))?;
            c.set_flags(flags);
            next.notes.clear();
        }
        next.u_out = Input::new(s.u_out[0], s.u_out[1]);
        *self = next;
        Ok(())
    }
}

impl ModelExchange for LqiSlave {
    fn n_states(&self) -> usize {
        2
    }

    fn set_time(&mut self, _t: f64) {}

    fn set_states(&mut self, x: &[f64]) -> Result<()> {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(SlaveError::refused(["int_v", "int_h"][i], x[i], "a finite number"));
        }
        self.ctrl()?.set_integrators([x[0], x[1]]).map_err(SlaveError::error)?;
        Ok(())
    }

    fn get_states(&mut self, x: &mut [f64]) -> Result<()> {
        x.copy_from_slice(&self.ctrl()?.integrators());
        Ok(())
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        dx.copy_from_slice(&self.me_evaluate()?.1);
        Ok(())
    }

    fn nominals(&self, x: &mut [f64]) {
        // int_v [m] and int_h [m·s]: the integrals of a 1 m/s and a 10 m error over 10 s.
        x.copy_from_slice(&[10.0, 100.0]);
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct LqiSnapshot {
    settings: LqiSettings,
    inputs: [f64; 13],
    u_out: [f64; 2],
    int0: [f64; 2],
    stepped: bool,
    /// Whether a usable reference has been used (absent in states of earlier builds: false).
    #[serde(default)]
    tracked: bool,
    /// Integrators and flags of the controller, if designed.
    running: Option<([f64; 2], (bool, bool, bool))>,
}
