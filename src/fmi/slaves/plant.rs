//! The `HypersonicVehicle` plant slave: a [`Vehicle`] and the [`Dopri5`] integrator of `sim`.
//!
//! At initialization it builds the vehicle from its parameters, trims at (`mach0`, `h0`) and
//! starts at the trim plus the perturbations (`trim_start = true`), or at untrimmed level flight
//! v = mach0·a(h0), α = θ = 0, η = 0 plus the perturbations (`trim_start = false`); the start
//! state is [`crate::sim::start::start_state`], the native simulator's. With
//! `trim_start = false` the trim of (`mach0`, `h0`) is still computed for the calculated
//! parameters (`v_trim` … `trim_residual`); where it does not exist they are NaN and the
//! initialization logs why (a warning). Each `DoStep` integrates over the step with the inputs
//! held; a step the model cannot complete (detached shock, non-finite result) is a Discard with
//! the state unchanged. In Model Exchange the diagnostic outputs (`mach`, `thrust`, …, `choked`)
//! are evaluated at the current state and input; outside the model's domain they are a Discard,
//! as `der(*)` is.

use crate::analysis::Trim;
use crate::fmi::description::{ModelInfo, VarType, position, str_eq};
use crate::fmi::slave::{Kind, ModelExchange, Result, Slave, SlaveError, VarMeta, decode};
use crate::model::params::REAL_PARAMS;
use crate::model::{ElasticCoupling, INPUT_NAMES, Input, Params, STATE_NAMES, State, Vehicle};
use crate::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};
use crate::sim::{Dopri5, IntegratorSettings};

/// Diagnostic outputs, in value-reference order after the states.
pub const DIAG_NAMES: [&str; 6] = ["mach", "gamma", "thrust", "lift", "drag", "pitching_moment"];
/// Derivative variables (Model Exchange), in state order.
pub const DER_NAMES: [&str; 11] = [
    "der(v)",
    "der(alpha)",
    "der(q)",
    "der(h)",
    "der(theta)",
    "der(eta1)",
    "der(eta1_dot)",
    "der(eta2)",
    "der(eta2_dot)",
    "der(eta3)",
    "der(eta3_dot)",
];
/// Perturbation parameters, applied to the first five states.
use crate::settings::ranges::PERTURBATION_NAMES;
/// Calculated trim parameters.
pub const TRIM_NAMES: [&str; 8] =
    ["v_trim", "alpha_trim", "phi_trim", "delta_e_trim", "eta1_trim", "eta2_trim", "eta3_trim", "trim_residual"];
/// Input start values: the nominal flexible trim at Ma 8 / 26 km, so that the plant alone at the
/// nominal condition starts in equilibrium (a test checks them against the trim).
pub const INPUT_START: [f64; 2] = [0.29133893595384974, 0.57379847275604];

/// What a plant variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    /// Output: the state of that index (STATE_NAMES order).
    State(usize),
    /// Model Exchange: the derivative of the state of that index.
    Derivative(usize),
    /// Output: the diagnostic of that index (mach, gamma, thrust, lift, drag, pitching_moment).
    Diag(usize),
    /// Output choked: the combustor is thermally choked.
    Choked,
    /// Input: phi (0) or delta_e (1).
    Input(usize),
    /// Parameter: the model parameter of that index (MODEL.md §11).
    ModelParam(usize),
    /// Parameter modes: the number of bending modes (0 rigid .. 3).
    Modes,
    /// Parameter elastic_coupling.
    Coupling,
    /// Parameter mach0: the start condition's Mach number \[1\].
    Mach0,
    /// Parameter h0: the start condition's altitude \[m\].
    H0,
    /// Parameter trim_start: start at the trim of (mach0, h0).
    TrimStart,
    /// Parameter: the start perturbation of that index (dv0 [m/s], dalpha0 \[rad\], dq0 [rad/s], dh0 \[m\], dtheta0 \[rad\]).
    Perturbation(usize),
    /// Parameter tolerance: the integrator's tolerance \[1\].
    Tolerance,
    /// Parameter max_steps: the integrator's step limit per DoStep.
    MaxSteps,
    /// Calculated parameter: the trim value of that index (alpha_trim, phi_trim, ...).
    Trim(usize),
}

/// Resolve a variable name of `HypersonicVehicle.xml` to the code that serves it (build.rs
/// evaluates this at compile time for every variable, so an unserved variable fails the build).
pub const fn resolve(name: &str) -> Option<Var> {
    if let Some(i) = position(&STATE_NAMES, name) {
        return Some(Var::State(i));
    }
    if let Some(i) = position(&DIAG_NAMES, name) {
        return Some(Var::Diag(i));
    }
    if let Some(i) = position(&DER_NAMES, name) {
        return Some(Var::Derivative(i));
    }
    if let Some(i) = position(&INPUT_NAMES, name) {
        return Some(Var::Input(i));
    }
    if let Some(i) = position(&PERTURBATION_NAMES, name) {
        return Some(Var::Perturbation(i));
    }
    if let Some(i) = position(&TRIM_NAMES, name) {
        return Some(Var::Trim(i));
    }
    let mut i = 0;
    while i < REAL_PARAMS.len() {
        if str_eq(REAL_PARAMS[i].name, name) {
            return Some(Var::ModelParam(i));
        }
        i += 1;
    }
    let fixed: [(&str, Var); 8] = [
        ("choked", Var::Choked),
        ("modes", Var::Modes),
        ("elastic_coupling", Var::Coupling),
        ("mach0", Var::Mach0),
        ("h0", Var::H0),
        ("trim_start", Var::TrimStart),
        ("tolerance", Var::Tolerance),
        ("max_steps", Var::MaxSteps),
    ];
    let mut k = 0;
    while k < fixed.len() {
        if str_eq(fixed[k].0, name) {
            return Some(fixed[k].1);
        }
        k += 1;
    }
    None
}

/// The plant's description (generated from `modelDescription/HypersonicVehicle.xml`), each variable
/// served by the handler [`resolve`] names.
pub static INFO: ModelInfo<Var> = crate::fmi::generated::hypersonic_vehicle::model_info!(resolve);

/// Settings (parameters other than the model's).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantSettings {
    /// The model parameters.
    pub params: Params,
    /// The start condition's Mach number \[1\].
    pub mach0: f64,
    /// The start condition's altitude \[m\].
    pub h0: f64,
    /// Start at the trim of (mach0, h0) (else at the states' start values).
    pub trim_start: bool,
    /// The start perturbation (dv0 [m/s], dalpha0 \[rad\], dq0 [rad/s], dh0 \[m\], dtheta0 \[rad\]).
    pub perturbation: [f64; 5],
    /// The integrator's settings.
    pub integrator: IntegratorSettings,
}

impl Default for PlantSettings {
    fn default() -> Self {
        PlantSettings {
            params: Params::default(),
            mach0: DESIGN_MACH,
            h0: DESIGN_ALTITUDE,
            trim_start: true,
            perturbation: [0.0; 5],
            integrator: IntegratorSettings::default(),
        }
    }
}

/// The running plant (after initialization).
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The validated model.
    pub vehicle: Vehicle,
    /// The current state.
    pub x: State,
    /// The co-simulation integrator.
    pub integ: Dopri5,
    /// The trim of (`mach0`, `h0`), or why there is none.
    pub trim: std::result::Result<Trim, String>,
    /// The diagnostic outputs (mach, gamma, thrust, lift, drag, pitching_moment) at the current state.
    pub diag: [f64; 6],
    /// Whether the combustor is choked at the current state.
    pub choked: bool,
    /// Why `diag` and `choked` hold no values (the start point is outside the model's domain,
    /// or a restored state had none): reading them is then a Discard, not NaN with fmi2OK.
    pub diag_error: Option<String>,
}

/// The HypersonicVehicle FMU: the plant.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantSlave {
    /// Its parameters.
    pub settings: PlantSettings,
    /// Its input [phi, delta_e].
    pub u: Input,
    /// The running plant, once initialized.
    pub run: Option<Run>,
    /// Model Exchange: diagnostics are evaluated at the current state and input on demand.
    pub me_mode: bool,
    /// Warnings for the importer's log ([`Slave::take_notes`]).
    pub notes: Vec<String>,
}

impl Default for PlantSlave {
    fn default() -> Self {
        PlantSlave {
            settings: PlantSettings::default(),
            u: Input::new(INPUT_START[0], INPUT_START[1]),
            run: None,
            me_mode: false,
            notes: Vec::new(),
        }
    }
}

/// The plant's start state from its settings: [`crate::sim::start::start_state`], the native
/// simulator's.
pub fn start_state(
    s: &PlantSettings,
    vehicle: &Vehicle,
) -> std::result::Result<(State, std::result::Result<Trim, String>), String> {
    let (x, t) = crate::sim::start::start_state(vehicle, s.mach0, s.h0, s.trim_start, &s.perturbation)
        .map_err(|e| e.to_string())?;
    Ok((x, t.map_err(|e| e.to_string())))
}

fn domain(e: crate::model::ModelError) -> SlaveError {
    SlaveError::discard(format!("the directional derivative cannot be evaluated at this point: {e}"))
}

/// Range checks of the plant's own settings (the model parameters check themselves), shared by
/// fmi2SetReal/fmi2SetInteger and the FMU-state restore.
fn check_settings(s: &PlantSettings) -> Result<()> {
    // The run settings' ranges (crate::settings), in the FMU's variable names.
    use crate::settings::{Spelling, check_altitude, check_mach, check_perturbation, check_tolerance};
    let fmu = |e: crate::settings::ScenarioError| SlaveError::error(e.message(Spelling::Fmu));
    check_mach(s.mach0).map_err(fmu)?;
    check_altitude(s.h0).map_err(fmu)?;
    check_perturbation(&s.perturbation).map_err(fmu)?;
    check_tolerance(s.integrator.tolerance).map_err(fmu)?;
    let steps = i64::try_from(s.integrator.max_steps).unwrap_or(i64::MAX);
    crate::settings::check_integrator_steps(steps).map_err(|e| SlaveError::setting("max_steps", &e))?;
    Ok(())
}

impl PlantSlave {
    /// The diagnostic outputs at the current state and input; outside the model's domain they
    /// are marked as not available (reading them is a Discard with this reason).
    fn update_diag(run: &mut Run, u: &Input) -> Result<()> {
        match run.vehicle.outputs(&run.x, u) {
            Ok((_, o)) => {
                run.diag = [o.mach, o.gamma, o.thrust, o.lift, o.drag, o.pitching_moment];
                run.choked = o.choked;
                run.diag_error = None;
                Ok(())
            }
            Err(e) => {
                let why = format!("no diagnostic outputs at this state: {e}");
                run.diag_error = Some(why.clone());
                Err(SlaveError::discard(why))
            }
        }
    }

    /// Co-Simulation: the diagnostics of the last step (or of the start), if there are any.
    fn diag_available(run: &Run) -> Result<()> {
        match &run.diag_error {
            Some(why) => Err(SlaveError::discard(why.clone())),
            None => Ok(()),
        }
    }

    fn var(&self, ty: VarType, vr: u32) -> Result<Var> {
        INFO.handler(ty, vr)
    }

    fn run(&mut self) -> Result<&mut Run> {
        self.initialize()?;
        Ok(self.run.as_mut().expect("initialized"))
    }
}

impl Slave for PlantSlave {
    fn kind(&self) -> Kind {
        Kind::Plant
    }

    fn has_own_tolerance(&self) -> bool {
        true
    }

    fn describe(&self, ty: VarType, vr: u32) -> Option<VarMeta> {
        INFO.meta(ty, vr)
    }

    fn get_real(&mut self, vr: u32) -> Result<f64> {
        let s = &self.settings;
        Ok(match self.var(VarType::Real, vr)? {
            Var::Input(i) => self.u[i],
            Var::ModelParam(i) => s.params.get_real(REAL_PARAMS[i].name).expect("listed"),
            Var::Mach0 => s.mach0,
            Var::H0 => s.h0,
            Var::Perturbation(i) => s.perturbation[i],
            Var::Tolerance => s.integrator.tolerance,
            Var::State(i) => self.run()?.x[i],
            Var::Derivative(i) => {
                let u = self.u;
                let run = self.run()?;
                run.vehicle.rhs(&run.x, &u).map_err(|e| SlaveError::discard(e.to_string()))?[i]
            }
            Var::Diag(i) => {
                let me = self.me_mode;
                let u = self.u;
                let run = self.run()?;
                if me {
                    Self::update_diag(run, &u)?;
                }
                Self::diag_available(run)?;
                run.diag[i]
            }
            Var::Trim(i) => {
                let run = self.run()?;
                match &run.trim {
                    Err(_) => f64::NAN,
                    Ok(t) => match i {
                        0 => t.x[0],
                        1 => t.x[1],
                        2 => t.u[0],
                        3 => t.u[1],
                        4..=6 => t.x[5 + 2 * (i - 4)],
                        _ => t.residual_max,
                    },
                }
            }
            v => return Err(SlaveError::error(format!("{v:?} is not a Real"))),
        })
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        Ok(match self.var(VarType::Integer, vr)? {
            Var::Modes => self.settings.params.modes as i32,
            Var::Coupling => self.settings.params.elastic_coupling.as_int(),
            Var::MaxSteps => self.settings.integrator.max_steps.min(i32::MAX as usize) as i32,
            v => return Err(SlaveError::error(format!("{v:?} is not an Integer"))),
        })
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        Ok(match self.var(VarType::Boolean, vr)? {
            Var::TrimStart => self.settings.trim_start,
            Var::Choked => {
                let me = self.me_mode;
                let u = self.u;
                let run = self.run()?;
                if me {
                    Self::update_diag(run, &u)?;
                }
                Self::diag_available(run)?;
                run.choked
            }
            v => return Err(SlaveError::error(format!("{v:?} is not a Boolean"))),
        })
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let mut s = self.settings.clone();
        let mut u = self.u;
        let mut params_changed = false;
        for (&vr, &v) in vrs.iter().zip(values) {
            let var = self.var(VarType::Real, vr)?;
            match var {
                Var::Input(i) => {
                    crate::settings::check_input(i, v).map_err(|e| SlaveError::setting(INPUT_NAMES[i], &e))?;
                    u[i] = v;
                }
                Var::ModelParam(i) => {
                    s.params.set_real(REAL_PARAMS[i].name, v).map_err(|e| SlaveError::error(e.to_string()))?;
                    params_changed = true;
                }
                Var::Mach0 => s.mach0 = v,
                Var::H0 => s.h0 = v,
                Var::Perturbation(i) => s.perturbation[i] = v,
                Var::Tolerance => s.integrator.tolerance = v,
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
            if !matches!(var, Var::Input(_)) {
                params_changed = true;
            }
        }
        check_settings(&s)?;
        self.settings = s;
        self.u = u;
        if params_changed {
            self.run = None;
        }
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        let mut s = self.settings.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            match self.var(VarType::Integer, vr)? {
                Var::Modes => s.params.set_modes(v as i64).map_err(|e| SlaveError::error(e.to_string()))?,
                Var::Coupling => {
                    s.params.elastic_coupling = ElasticCoupling::from_int(v as i64).ok_or_else(|| {
                        SlaveError::refused("elastic_coupling", v, "1 (kinematic) or 2 (seed_literal)")
                    })?
                }
                Var::MaxSteps => {
                    s.integrator.max_steps = crate::settings::check_integrator_steps(v.into())
                        .map_err(|e| SlaveError::setting("max_steps", &e))?;
                }
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        self.settings = s;
        self.run = None;
        Ok(())
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        let mut s = self.settings.clone();
        for (&vr, &v) in vrs.iter().zip(values) {
            match self.var(VarType::Boolean, vr)? {
                Var::TrimStart => s.trim_start = v,
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        self.settings = s;
        self.run = None;
        Ok(())
    }

    fn initialize(&mut self) -> Result<()> {
        if self.run.is_some() {
            return Ok(());
        }
        let s = &self.settings;
        let vehicle = Vehicle::new(s.params.clone()).map_err(|e| SlaveError::error(e.to_string()))?;
        let (x, trim) = start_state(s, &vehicle).map_err(SlaveError::error)?;
        if let Err(why) = &trim {
            self.notes.push(format!(
                "no trim at mach0 = {}, h0 = {} m ({why}); the calculated parameters v_trim .. trim_residual are NaN \
                 and the integrator's modal split is linearized at the start point",
                s.mach0, s.h0
            ));
        }
        // The integrator factors out the aeroelastic modes linearized at the trim (or at the start
        // point and input without one), and linearizes again as the flight moves away
        // (`sim::integrator::RELINEARIZE_DEVIATION`); where the first setup fails, plain
        // Dormand-Prince at a tenth of the tolerance, logged.
        let (x_ref, u_ref) = trim.as_ref().map_or((x, self.u), |t| (t.x, t.u));
        let integ = Dopri5::for_plant(s.integrator, &vehicle, &x_ref, &u_ref);
        if let Some(why) = integ.fallback() {
            self.notes.push(why.to_owned());
        }
        let mut run = Run { vehicle, x, integ, trim, diag: [f64::NAN; 6], choked: false, diag_error: None };
        // The start point may be outside the domain (an untrimmed start, an input the host set
        // far off): reading the diagnostics is then a Discard until a step has them; the start
        // itself is allowed (the host may still change the state or the input).
        if Self::update_diag(&mut run, &self.u).is_err() {
            debug_assert!(run.diag_error.is_some());
        }
        self.run = Some(run);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        let u = self.u;
        let run = self.run()?;
        let mut x = run.x;
        // A Discard leaves the instance as it was before the call (FMI 3.0.2 §2.2.3, "the FMU is
        // in the same state as before the call"): the integrator's step-size memory included,
        // so that a retry from t is the run a restored FMU state would give.
        let integ_before = run.integ.clone();
        match run.integ.integrate(&run.vehicle, &mut x, &u, h) {
            Ok(o) => {
                run.x = x;
                run.diag = [o.mach, o.gamma, o.thrust, o.lift, o.drag, o.pitching_moment];
                run.choked = o.choked;
                run.diag_error = None;
                Ok(())
            }
            Err(e) => {
                run.integ = integ_before;
                Err(SlaveError::discard(crate::sim::campaign::step_failure(t, h, &e)))
            }
        }
    }

    fn reset(&mut self) {
        *self = PlantSlave { me_mode: self.me_mode, ..PlantSlave::default() };
    }

    fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    fn set_model_exchange(&mut self, on: bool) {
        self.me_mode = on;
    }

    /// The A and B blocks of the linearization at the current (x, u), exact: the seed is one
    /// direction (dx, du) and J·(dx, du) comes from one forward-mode dual-number pass through the
    /// model (`Vehicle::rhs_tangent`, the path of `waverider linearize --exact`). Unknowns: the
    /// derivatives der(x_i) and the state outputs x_i; knowns: the states and the inputs.
    fn directional_derivative(&mut self, unknown: &[u32], known: &[u32], seed: &[f64], out: &mut [f64]) -> Result<()> {
        let unknowns: Vec<Var> = unknown.iter().map(|&vr| self.var(VarType::Real, vr)).collect::<Result<_>>()?;
        let knowns: Vec<Var> = known.iter().map(|&vr| self.var(VarType::Real, vr)).collect::<Result<_>>()?;
        for v in &unknowns {
            if !matches!(v, Var::Derivative(_) | Var::State(_)) {
                return Err(SlaveError::error(format!(
                    "{v:?} is not an unknown with a directional derivative (derivatives and states are)"
                )));
            }
        }
        if let Some(s) = seed.iter().find(|s| !s.is_finite()) {
            return Err(SlaveError::error(format!("seed value {s} is not allowed: seeds must be finite")));
        }
        let u = self.u;
        let run = self.run()?;
        let (x, veh) = (run.x, &run.vehicle);
        let mut dstate = State::zeros();
        let mut dinput = Input::zeros();
        for (k, s) in knowns.iter().zip(seed) {
            match *k {
                Var::State(j) => dstate[j] += s,
                Var::Input(j) => dinput[j] += s,
                other => return Err(SlaveError::error(format!("{other:?} is not a known (states and inputs are)"))),
            }
        }
        let (_, dxdot) = veh.rhs_tangent(&x, &u, &dstate, &dinput).map_err(domain)?;
        for (o, v) in out.iter_mut().zip(&unknowns) {
            *o = match *v {
                Var::Derivative(i) => dxdot[i],
                Var::State(i) => dstate[i],
                _ => unreachable!("checked above"),
            };
        }
        Ok(())
    }

    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        Some(self)
    }

    fn clone_box(&self) -> Box<dyn Slave> {
        Box::new(self.clone())
    }

    fn snapshot(&self) -> serde_json::Value {
        let run = self.run.as_ref().map(|r| RunSnapshot {
            x: r.x.as_slice().try_into().expect("11 states"),
            dt_next: r.integ.dt_next,
            evaluations: r.integ.evaluations,
            step_sizes: r.integ.step_sizes.clone(),
            // NaN (not yet evaluated) has no JSON form: it travels as null.
            diag: r.diag_error.is_none().then_some(r.diag),
            diag_error: r.diag_error.clone(),
            choked: r.choked,
            split_reference: r
                .integ
                .split_reference()
                .map(|(x, u)| (x.as_slice().try_into().expect("11 states"), [u[0], u[1]])),
        });
        serde_json::to_value(PlantSnapshot { settings: self.settings.clone(), u: [self.u[0], self.u[1]], run })
            .expect("plant snapshot serializes")
    }

    fn restore(&mut self, snap: serde_json::Value) -> Result<()> {
        let s: PlantSnapshot = decode(snap, "HypersonicVehicle")?;
        let finite =
            s.u.iter()
                .chain(s.run.iter().flat_map(|r| {
                    let split = r.split_reference.iter().flat_map(|(x, u)| x.iter().chain(u.iter()));
                    r.x.iter().chain(r.diag.iter().flatten()).chain(split)
                }))
                .all(|v| v.is_finite());
        let step_sizes_ok = s.run.as_ref().is_none_or(|r| {
            r.step_sizes.len() <= crate::sim::integrator::MAX_STEP_SIZES + 1
                && r.step_sizes.iter().all(|h| h.is_finite() && *h > 0.0)
        });
        let inputs_ok = (0..2).all(|i| crate::settings::input_range(i, s.u[i]).is_ok());
        if !finite || !inputs_ok || !step_sizes_ok {
            return Err(SlaveError::error("FMU state holds non-finite or out-of-range values"));
        }
        s.settings.params.validate().map_err(|e| SlaveError::error(format!("FMU state: {e}")))?;
        check_settings(&s.settings).map_err(|e| SlaveError::error(format!("FMU state: {}", e.message)))?;
        let mut next = PlantSlave {
            settings: s.settings,
            u: Input::new(s.u[0], s.u[1]),
            run: None,
            me_mode: self.me_mode,
            notes: Vec::new(),
        };
        if let Some(r) = s.run {
            next.initialize()?;
            let run = next.run.as_mut().expect("initialized");
            run.x = State::from_column_slice(&r.x);
            run.integ.dt_next = r.dt_next;
            run.integ.evaluations = r.evaluations;
            run.integ.step_sizes = r.step_sizes.clone();
            if let Some((x_ref, u_ref)) = &r.split_reference {
                let (x_ref, u_ref) = (State::from_column_slice(x_ref), Input::new(u_ref[0], u_ref[1]));
                run.integ
                    .restore_split_reference(&run.vehicle, &x_ref, &u_ref)
                    .map_err(|e| SlaveError::error(format!("FMU state: the integrator's modal split: {e}")))?;
            }
            run.diag = r.diag.unwrap_or([f64::NAN; 6]);
            run.choked = r.choked;
            run.diag_error = match (&r.diag, r.diag_error) {
                (Some(_), _) => None,
                (None, Some(why)) => Some(why),
                (None, None) => Some("no diagnostic outputs at this state (none were saved)".into()),
            };
        }
        // What initializing the restored run noted (no trim, an integrator fallback) was logged
        // when the instance that saved the state initialized; a restore, which hosts may repeat
        // at every rollback, does not log it again.
        next.notes.clear();
        *self = next;
        Ok(())
    }
}

impl ModelExchange for PlantSlave {
    fn n_states(&self) -> usize {
        11
    }

    fn set_time(&mut self, _t: f64) {}

    fn set_states(&mut self, x: &[f64]) -> Result<()> {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(SlaveError::refused(STATE_NAMES[i], x[i], "a finite number"));
        }
        let run = self.run()?;
        run.x.as_mut_slice().copy_from_slice(x);
        Ok(())
    }

    fn get_states(&mut self, x: &mut [f64]) -> Result<()> {
        x.copy_from_slice(self.run()?.x.as_slice());
        Ok(())
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        let u = self.u;
        let run = self.run()?;
        let xd = run
            .vehicle
            .rhs(&run.x, &u)
            .map_err(|e| SlaveError::discard(format!("no derivatives at this state: {e}")))?;
        dx.copy_from_slice(xd.as_slice());
        Ok(())
    }

    fn nominals(&self, x: &mut [f64]) {
        x.copy_from_slice(&crate::sim::STATE_SCALE);
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct RunSnapshot {
    x: [f64; 11],
    dt_next: f64,
    evaluations: u64,
    #[serde(default)]
    step_sizes: Vec<f64>,
    diag: Option<[f64; 6]>,
    #[serde(default)]
    diag_error: Option<String>,
    choked: bool,
    /// Where the integrator's modal split is linearized now (it follows the flight:
    /// `sim::integrator::RELINEARIZE_DEVIATION`); absent in states saved before it did, and
    /// where the split is not in use.
    #[serde(default)]
    split_reference: Option<([f64; 11], [f64; 2])>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct PlantSnapshot {
    settings: PlantSettings,
    u: [f64; 2],
    run: Option<RunSnapshot>,
}
