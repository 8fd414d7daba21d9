//! The sampled-data closed loop of MODEL.md (S-10.5), the reference for every co-simulation of
//! the FMUs.
//!
//! * Gauss-Seidel: u_k = u* + K (x(t_k) − x*) is applied on [t_k, t_k + h) (controller stepped
//!   before the plant).
//! * Jacobi: the u applied on [t_k, t_k + h) is computed from x(t_{k−1}); u_0 from x(0).
//! * The plant starts at its own trim plus the perturbation; each controller regulates about the
//!   trim of its own design model (the rigid gain padded with zeros on the η columns).
//! * A horizon T that is not a whole number of steps h ends with one short step: the
//!   communication points are t_k = k·h for k·h < T (to 1e-9 of h), then T itself, so the last
//!   point is stamped exactly T and the verdict sees the horizon it was asked for.
//! * The verdict is [`VerdictRule`] with the trim reference ([`super::scenario`], the one
//!   definition): diverged at |α − α*| > 0.2 rad or |q| > 2 rad/s at a communication point, or
//!   at a model-domain error inside a hold interval (reported at the interval start t_k);
//!   converged when e(T) ≤ 0.1 and max e on [T−5, T] < max e on [T−10, T−5); bounded otherwise.

use super::actuators::ActuatorLoop;
use super::integrator::{Dopri5, IntegratorSettings};
use super::verdict::{Reference, VerdictRule, scaled_error};
use crate::analysis::Lqr;
use crate::model::{Input, ModelError, State, Vehicle};

/// The order in which a master steps the controller and the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ordering {
    /// Controller first, then the plant with the new input (no delay).
    GaussSeidel,
    /// Both from the previous outputs (one communication step of delay).
    Jacobi,
}

impl Ordering {
    /// From "gauss-seidel" or "jacobi".
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "gauss-seidel" | "gauss_seidel" => Some(Ordering::GaussSeidel),
            "jacobi" => Some(Ordering::Jacobi),
            _ => None,
        }
    }
    /// "gauss-seidel" or "jacobi".
    pub fn as_str(self) -> &'static str {
        match self {
            Ordering::GaussSeidel => "gauss-seidel",
            Ordering::Jacobi => "jacobi",
        }
    }
}

/// What drives the plant's inputs.
#[derive(Debug, Clone, PartialEq)]
pub enum Controller {
    /// An LQR: u = u* + K (x − x*) on its design states.
    Lqr(Box<Lqr>),
    /// Open loop: a fixed input.
    Constant(Input),
    /// Open loop: an input table (time, phi, delta_e), sorted by time, interpolated linearly
    /// at each communication point and held over the step (as fmpy feeds a CS input table);
    /// constant beyond its ends.
    Table(Vec<(f64, Input)>),
}

impl Controller {
    /// The input at time `t` \[s\] for the plant state `x`.
    pub fn output(&self, t: f64, x: &State) -> Input {
        match self {
            Controller::Lqr(l) => l.control(x),
            Controller::Constant(u) => *u,
            Controller::Table(rows) => interpolate(rows, t),
        }
    }
}

fn interpolate(rows: &[(f64, Input)], t: f64) -> Input {
    match rows.iter().position(|r| r.0 > t) {
        None => rows.last().map(|r| r.1).unwrap_or_else(Input::zeros),
        Some(0) => rows[0].1,
        Some(i) => {
            let (t0, u0) = rows[i - 1];
            let (t1, u1) = rows[i];
            if t1 == t0 { u1 } else { u0 + (u1 - u0) * ((t - t0) / (t1 - t0)) }
        }
    }
}

/// Closed-loop run settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Communication step h \[s\].
    pub step: f64,
    /// Horizon T \[s\].
    pub duration: f64,
    /// The master's ordering.
    pub ordering: Ordering,
    /// The plant integrator's settings.
    pub integrator: IntegratorSettings,
    /// Stop at the first divergence (threshold or domain error).
    pub stop_on_divergence: bool,
    /// Jacobi only: on the first interval apply the controller's trim input u* instead of
    /// u* + K (x(0) − x*). This is libcosim's convention: after initialization it hands each
    /// output to the connected inputs, so the plant's first step sees the controller's
    /// initialization output, u* (FMI.md "Host behaviour seen in practice").
    pub first_input_trim: bool,
    /// Jacobi only: on the first interval apply φ = δe = 0. This is fmpy's SSP runner's
    /// convention (`fmpy.ssp.simulation`): every connector starts at 0 and each component's
    /// first step reads its inputs from them, so the plant's first step sees zero inputs (and the
    /// controller's first step zero states: the native LQR samples x = 0 at t = 0, as the LQR
    /// FMUs do there; the LqiScheduled FMU refuses v_ref = 0 and holds u*, which is what the
    /// native law gives at the trim start). With actuators, their first command is 0 too, from
    /// rest at the LQR's u* (the `Actuators` FMU's start values). Not with `first_input_trim`.
    pub first_input_zero: bool,
    /// The actuators and the input delay between the controller and the plant
    /// ([`super::actuators`]; None: the controller drives the plant directly). The actuators
    /// receive the command applied on each hold interval and the plant is driven by their
    /// output, held over the interval as a co-simulation passes it on: gauss-seidel (controller,
    /// actuators, plant stepped in that order) holds their output at the end of the interval,
    /// jacobi their output at its start.
    pub actuators: Option<crate::model::actuators::Actuators>,
}

/// Output limits [φ_min, φ_max, δe_min, δe_max] of every controller (the FMU parameters'
/// defaults). They never bind in MODEL.md's reference cases (there φ stays in [0.13, 0.30] and
/// δe in [0.23, 0.85] until the rigid-LQR loop's shock detachment); δe ≥ −0.5 rad keeps a
/// controller fed all-zero inputs (fmpy's SSP runner starts every connector at 0.0) from
/// commanding a deflection whose leeward shock detaches at once.
pub const OUTPUT_LIMITS: [f64; 4] = [0.0, 2.0, -0.5, 1.2];

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            step: crate::settings::ranges::STEP_DEFAULT,
            duration: 30.0,
            ordering: Ordering::GaussSeidel,
            integrator: IntegratorSettings::default(),
            stop_on_divergence: true,
            first_input_trim: false,
            first_input_zero: false,
            actuators: None,
        }
    }
}

use super::verdict::Verdict;

/// One row per communication point; `inputs[k]` is the plant's input applied from `times[k]` on
/// (with actuators: their output).
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// The communication points \[s\].
    pub times: Vec<f64>,
    /// The plant state at each communication point.
    pub states: Vec<State>,
    /// The input applied from each communication point on.
    pub inputs: Vec<Input>,
    /// e(t_k) = max_i |x_i − x*_i| / s_i over the plant's states.
    pub errors: Vec<f64>,
    /// The verdict (DESIGN.md: converged, diverged, bounded).
    pub verdict: Verdict,
    /// The start of the hold interval the run diverged in \[s\], if it did.
    pub diverged_at: Option<f64>,
    /// Why it diverged, if it did.
    pub reason: Option<String>,
    /// The model error that ended the run, if any.
    pub domain_error: Option<ModelError>,
    /// With `domain_error`: the start of the hold interval it happened in and the Discard's
    /// reason, as [`VerdictRule::judge`] took it (for a caller that judges the run again
    /// against another reference, as the tracking loop does).
    pub discard: Option<(f64, String)>,
    /// Communication steps completed.
    pub steps: usize,
    /// The last step's length: `step`, or shorter where the horizon is not a whole number of
    /// steps; `None` when no step completed.
    pub last_step: Option<f64>,
    /// Right-hand-side evaluations of the plant integrator.
    pub rhs_evaluations: u64,
    /// Why the integrator runs without its modal split, if it does ([`Dopri5::fallback`]).
    pub integrator_fallback: Option<String>,
}

/// Run the closed loop from `x0` (the plant's trim `x_trim` plus a perturbation). The errors
/// are measured from `x_trim`, and the integrator's modal split is linearized at the plant's
/// trim (`x_trim`, `u_trim`), as the plant FMU does.
pub fn simulate(
    plant: &Vehicle,
    x_trim: &State,
    u_trim: &Input,
    x0: &State,
    ctrl: &Controller,
    cfg: &SimConfig,
) -> SimResult {
    let zero = cfg.first_input_zero && cfg.ordering == Ordering::Jacobi;
    let first = match ctrl {
        _ if zero => Some(Input::zeros()),
        Controller::Lqr(l) if cfg.first_input_trim => Some(l.u_trim),
        _ => None,
    };
    // A Jacobi host's actuators rest at the controller's initialization output u* (libcosim hands
    // it over; fmpy's runner sets nothing before ExitInitializationMode, so their start values, the
    // design trim input, stand).
    let init = match ctrl {
        Controller::Lqr(l) if first.is_some() => Some(l.u_trim),
        _ => None,
    };
    let rule = VerdictRule::for_reference(Reference::Trim);
    // fmpy's runner (`first_input_zero`): the controller's first step reads x = 0 from the connectors.
    let mut control = |t: f64, x: &State, _: f64| {
        if zero && t == 0.0 {
            // The LQR FMUs limit their output (fmpy's x = 0 makes phi < 0): their default limits.
            let u = ctrl.output(t, &State::zeros());
            let l = OUTPUT_LIMITS;
            Input::new(u[0].clamp(l[0], l[1]), u[1].clamp(l[2], l[3]))
        } else {
            ctrl.output(t, x)
        }
    };
    simulate_with(plant, x_trim, u_trim, x0, &mut control, first, init, &rule, cfg)
}

/// The sampled-data loop of [`simulate`] with any controller: `control(t_k, x(t_k), h_k)` is
/// called once per communication point, in order, with the length h_k of the hold interval
/// that follows (0 at the last point), and returns the controller's output at t_k; a stateful
/// controller (integral action, a command generator) advances its state by h_k in that call.
/// Jacobi applies the output of the previous point; on the first interval it applies `first`
/// if given (libcosim's convention, [`SimConfig::first_input_trim`]), else the output at t = 0;
/// with actuators `first` is then also their first command (every connector of the host starts
/// at it). `init`: the command the actuators rest at before the start (a host's inputs to the
/// `Actuators` FMU at the end of its initialization); None: the first command they receive.
/// `cfg.first_input_trim` is not read here: the caller resolves it into `first`.
#[allow(clippy::too_many_arguments)]
pub fn simulate_with(
    plant: &Vehicle,
    x_trim: &State,
    u_trim: &Input,
    x0: &State,
    control: &mut dyn FnMut(f64, &State, f64) -> Input,
    first: Option<Input>,
    init: Option<Input>,
    rule: &VerdictRule,
    cfg: &SimConfig,
) -> SimResult {
    let n = plant.n_states();
    let n_steps = step_count(cfg.duration, cfg.step);
    let mut integ = Dopri5::for_plant(cfg.integrator, plant, x_trim, u_trim);
    let mut x = *x0;
    let mut res = SimResult {
        times: Vec::with_capacity(n_steps + 1),
        states: Vec::with_capacity(n_steps + 1),
        inputs: Vec::with_capacity(n_steps + 1),
        errors: Vec::with_capacity(n_steps + 1),
        verdict: Verdict::Bounded,
        diverged_at: None,
        reason: None,
        domain_error: None,
        discard: None,
        steps: 0,
        last_step: None,
        rhs_evaluations: 0,
        integrator_fallback: integ.fallback().map(str::to_owned),
    };
    let mut discard = None;
    // Jacobi: the controller output computed at the previous point.
    let mut u_prev = first;
    let mut actuators = cfg.actuators.map(ActuatorLoop::new);
    for k in 0..=n_steps {
        let t = if k == n_steps { cfg.duration } else { k as f64 * cfg.step };
        // The step from t (0 at the last point), see `last_step_length`.
        let h = if k == n_steps { 0.0 } else { last_step_length(cfg.duration, cfg.step, t, k + 1 == n_steps) };
        let u_now = control(t, &x, h);
        let u = match cfg.ordering {
            Ordering::GaussSeidel => u_now,
            Ordering::Jacobi => u_prev.unwrap_or(u_now),
        };
        u_prev = Some(u_now);
        let u = match actuators.as_mut() {
            None => u,
            Some(a) if cfg.ordering == Ordering::GaussSeidel => {
                a.step(t, &u, h);
                a.output()
            }
            Some(a) => {
                if !a.started() {
                    a.start(&init.unwrap_or(u));
                }
                let y = a.output();
                a.step(t, &u, h);
                // The plant's first interval: the host's first input where it has one.
                if k == 0 { first.unwrap_or(y) } else { y }
            }
        };
        res.times.push(t);
        res.states.push(x);
        res.inputs.push(u);
        res.errors.push(scaled_error(&x, x_trim, n));
        if cfg.stop_on_divergence && rule.threshold_crossed(&x, x_trim, n).is_some() {
            break;
        }
        if k == n_steps {
            break;
        }
        if let Err(e) = integ.integrate(plant, &mut x, &u, h) {
            discard = Some((t, format!("model domain error in the hold interval from t = {t:.3} s: {e}")));
            res.domain_error = Some(e);
            break;
        }
        res.steps += 1;
        res.last_step = Some(h);
    }
    res.rhs_evaluations = integ.evaluations;
    res.discard.clone_from(&discard);
    let j = rule.judge(&res.times, &res.states, x_trim, n, discard, cfg.duration);
    (res.verdict, res.diverged_at, res.reason) = (j.verdict, j.diverged_at, j.reason);
    res
}

/// The step from `t`: `step`, but the last one (`last`) ends exactly at `duration`. Where the
/// horizon is a whole number of steps (to 1e-9 of a step) the last step is `step` itself, as a
/// fixed-step host takes it, not `duration − t` with its rounding.
pub fn last_step_length(duration: f64, step: f64, t: f64, last: bool) -> f64 {
    let rest = duration - t;
    if last && (rest - step).abs() > 1e-9 * step { rest } else { step }
}

/// Communication steps for a horizon: ⌈T/h⌉, where a remainder below 1e-9 of h does not make a
/// step of its own (30 s at 5 ms is 6000 steps, not 6001).
pub fn step_count(duration: f64, step: f64) -> usize {
    (duration / step - 1e-9).ceil().max(0.0) as usize
}
