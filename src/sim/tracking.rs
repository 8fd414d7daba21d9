//! The tracking loop (issue 11): an LQI controller, single-point or gain-scheduled, flying the
//! shaped velocity and altitude commands of [`super::command`] in the sampled-data loop of
//! [`super::closed_loop`] (same orderings and hold semantics as the regulators).
//!
//! **Control law** at a communication point t_k, with the reference r_k = (v_ref, h_ref) of the
//! command and the law (K, x*, u*) of the design point (single) or interpolated at the scheduling
//! point σ = (v_ref / a(h_ref), h_ref) ([`crate::analysis::schedule`]):
//!
//! u_k = sat(u* + K [x_k − x_r; int_v; int_h]), x_r = x* with v* → v_ref and h* → h_ref,
//!
//! so the proportional part acts on the tracking errors (not on the distance from the design
//! trim) and u = u* + K [x − x*; int] exactly when the reference is the design trim at rest
//! (DESIGN.md's sign). The law reads only what the `LqiScheduled` FMU (issue 12) receives: the
//! plant states, v_ref and h_ref (no rate of the reference, no feedforward of its climb). The
//! integral action removes the steady-state error; on a climb ramp the altitude lags (a type-1
//! loop on a ramp), which the README's tracking figures show. The integrators are updated after
//! the output (forward Euler over the hold interval, as a co-simulation controller that sees
//! only samples does): int ← int + h·(y_k − r_k).
//!
//! **Inputs** ([`LqiController::try_step`]): v_ref must be finite and > 0, h_ref finite, the
//! state finite, the hold interval finite and ≥ 0; anything else is an error naming the value,
//! and the controller's state is left as it was. `LqiController::step` is the same for callers
//! whose inputs are valid by construction (the native loop, fed by [`Command`]; crate-internal).
//!
//! **Anti-windup: conditional integration.** While an output limit binds (the unlimited u_i is
//! outside [min_i, max_i]), each integrator j holds whenever its increment would push a bound
//! output further out, i.e. K[i, n + j]·Δint_j has the sign of the excess of u_i; otherwise it
//! integrates. Integration resumes by itself when the output comes back inside its limits.
//! **Limits**: [`OUTPUT_LIMITS`] (the controller FMUs' defaults, one definition).
//!
//! **Verdict**: the rule of [`VerdictRule`] measured from the reference path x_r(t), the
//! plant's trim at the reference (v_ref(t), h_ref(t)) ([`reference_path`], [`simulate_tracking`]):
//! the thresholds on |α − α_r(t)|, e_final of the end state against the trim at the final
//! command, "converged" at the commanded condition. The tracking metrics are [`Tracking`]. No I/O: the warnings of the schedule's
//! clamp are collected in [`LqiController::warnings`] for the caller to log.

use super::closed_loop::{Ordering, SimConfig, SimResult, simulate_with};
use super::command::check_reference;
use super::command::{Command, Segment, Shaping};
use super::start::{StartError, start_state};
use super::stream::ReferencePath;
use super::verdict::{Reference, VerdictRule, nan_max, scaled_error};
use crate::analysis::lqi::{IntegralWeights, Lqi, design_lqi};
use crate::analysis::schedule::{Schedule, default_grid, scheduling_mach};
use crate::analysis::{Trim, Weights};
use crate::model::{Input, Params, State, Vehicle};
use crate::settings::checks::ScenarioError;
use nalgebra::DMatrix;
use std::borrow::Cow;

/// Zero steady-state error of scenario (a): |v − v_ref| ≤ this [m/s] once settled. A commanded
/// change in v smaller than this counts as no change (no settling time or overshoot).
pub const STEADY_V: f64 = 0.01;
/// Zero steady-state error of scenario (a): |h − h_ref| ≤ this \[m\] once settled (and the
/// smallest change in h that counts as a command).
pub const STEADY_H: f64 = 0.1;

pub use super::closed_loop::OUTPUT_LIMITS;

/// The gain source of an LQI controller.
#[derive(Debug, Clone, PartialEq)]
pub enum Law {
    /// One design point.
    Single(Box<Lqi>),
    /// A gain schedule, interpolated at the reference.
    Scheduled(Box<Schedule>),
}

impl Law {
    /// Plant states of the design model (5 or 11).
    pub fn n(&self) -> usize {
        match self {
            Law::Single(l) => l.n,
            Law::Scheduled(s) => s.n,
        }
    }
}

/// An LQI controller with its integrator states: a pure stepping struct (the `LqiScheduled`
/// FMU of issue 12 wraps one).
#[derive(Debug, Clone, PartialEq)]
pub struct LqiController {
    law: Law,
    limits: [f64; 4],
    int: [f64; 2],
    limit_bound: bool,
    hold_integration: bool,
    clamp_warned: bool,
    warnings: Vec<String>,
}

impl LqiController {
    /// A controller with zero integrators. The limits are the run settings' output limits
    /// ([`crate::settings::check_limits`]); a schedule must have a flyable cell.
    pub fn new(law: Law, limits: [f64; 4]) -> Result<Self, String> {
        crate::settings::check_limits(&limits)
            .map_err(|e| format!("output limits: {}", e.message(crate::settings::Spelling::Fmu)))?;
        if let Law::Scheduled(s) = &law {
            s.interpolate(s.machs[0], s.altitudes[0])?;
        }
        Ok(LqiController {
            law,
            limits,
            int: [0.0; 2],
            limit_bound: false,
            hold_integration: true,
            clamp_warned: false,
            warnings: vec![],
        })
    }

    /// The control law.
    pub fn law(&self) -> &Law {
        &self.law
    }

    /// (K, x*, u*) at the reference; the first clamp of the schedule is logged once. Err: a
    /// reference [`check_reference`] refuses, or a schedule without a flyable cell (checked in
    /// [`Self::new`]).
    pub fn law_at(&mut self, v_ref: f64, h_ref: f64) -> Result<(Cow<'_, DMatrix<f64>>, State, Input), String> {
        check_reference(v_ref, h_ref).map_err(|e| format!("LQI controller: {e}"))?;
        Ok(match &self.law {
            Law::Single(l) => (Cow::Borrowed(&l.k), l.x_trim, l.u_trim),
            Law::Scheduled(s) => {
                let p = s.interpolate(scheduling_mach(v_ref, h_ref)?, h_ref)?;
                if let Some(why) = p.clamped {
                    if !self.clamp_warned {
                        self.clamp_warned = true;
                        self.warnings.push(format!("gain schedule: {why} (logged once)"));
                    }
                }
                (Cow::Owned(p.k), p.x_trim, p.u_trim)
            }
        })
    }

    /// The output at a communication point (state `x`, reference (`v_ref`, `h_ref`)), then the
    /// integrators advanced over the hold interval `dt` with conditional integration. Refuses a
    /// reference v_ref ≤ 0 or not finite, a non-finite h_ref or state, and a hold interval that is
    /// negative or not finite, with a message naming the value; on an error nothing changes.
    pub fn try_step(&mut self, x: &State, v_ref: f64, h_ref: f64, dt: f64) -> Result<Input, String> {
        check_reference(v_ref, h_ref).map_err(|e| format!("LQI controller: {e}"))?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(format!("LQI controller: hold interval dt = {dt} s is not allowed: expected a finite dt >= 0"));
        }
        let n = self.law.n();
        if let Some(i) = (0..n).find(|&i| !x[i].is_finite()) {
            return Err(format!("LQI controller: state {} = {} is not finite", crate::model::STATE_NAMES[i], x[i]));
        }
        self.step_checked(x, v_ref, h_ref, dt)
    }

    /// [`LqiController::try_step`] for inputs that are valid by construction (the native loop,
    /// whose references come from a validated [`Command`]). Panics, with try_step's message, on
    /// an input it refuses; crate-internal, so an FMU or any caller fed from outside has only
    /// `try_step`.
    pub(crate) fn step(&mut self, x: &State, v_ref: f64, h_ref: f64, dt: f64) -> Input {
        self.try_step(x, v_ref, h_ref, dt).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The law at checked inputs: the output and the integrators' rates ([`Self::evaluate`]),
    /// then the integrators advanced by dt · rate (forward Euler over the hold interval). On an
    /// error of [`Self::law_at`] nothing changes.
    fn step_checked(&mut self, x: &State, v_ref: f64, h_ref: f64, dt: f64) -> Result<Input, String> {
        let (u, rate) = self.evaluate(x, v_ref, h_ref)?;
        for j in 0..2 {
            self.int[j] += dt * rate[j];
        }
        Ok(u)
    }

    /// The output at the state `x` and reference (`v_ref`, `h_ref`) with the current
    /// integrators, and the integrators' rates under conditional integration: d int_j/dt =
    /// (y_j − r_j), or 0 while held (see the module docs). [`LqiController::try_step`] advances
    /// the integrators by dt · rate; the `LqiScheduled` FMU in Model Exchange hands the rates to
    /// the host's integrator as state derivatives. The inputs are not checked here
    /// ([`LqiController::try_step`] and [`check_reference`] do); an error is the schedule's
    /// ([`Self::law_at`]).
    pub fn evaluate(&mut self, x: &State, v_ref: f64, h_ref: f64) -> Result<(Input, [f64; 2]), String> {
        let n = self.law.n();
        let (limits, int, hold) = (self.limits, self.int, self.hold_integration);
        let (k, xs, us) = self.law_at(v_ref, h_ref)?;
        let mut dx = State::zeros();
        for j in 0..n {
            dx[j] = x[j] - xs[j];
        }
        dx[0] = x[0] - v_ref;
        dx[3] = x[3] - h_ref;
        let mut raw = us;
        for i in 0..2 {
            for j in 0..n {
                raw[i] += k[(i, j)] * dx[j];
            }
            raw[i] += k[(i, n)] * int[0] + k[(i, n + 1)] * int[1];
        }
        let u = Input::new(raw[0].clamp(limits[0], limits[1]), raw[1].clamp(limits[2], limits[3]));
        let excess = [raw[0] - u[0], raw[1] - u[1]];
        let err = [dx[0], dx[3]];
        let held: Vec<bool> = (0..2)
            .map(|j| hold && (0..2).any(|i| excess[i] != 0.0 && excess[i].signum() * k[(i, n + j)] * err[j] > 0.0))
            .collect();
        if excess.iter().any(|e| *e != 0.0) {
            self.limit_bound = true;
        }
        let rate = [if held[0] { 0.0 } else { err[0] }, if held[1] { 0.0 } else { err[1] }];
        Ok((u, rate))
    }

    /// The conditional-integration switch, the limit-bound flag and whether the schedule's
    /// clamp has been warned about: with [`LqiController::integrators`], the whole run-time state
    /// (what an FMU state saves).
    pub fn flags(&self) -> (bool, bool, bool) {
        (self.hold_integration, self.limit_bound, self.clamp_warned)
    }

    /// Restore what [`LqiController::flags`] gave.
    pub fn set_flags(&mut self, (hold_integration, limit_bound, clamp_warned): (bool, bool, bool)) {
        (self.hold_integration, self.limit_bound, self.clamp_warned) = (hold_integration, limit_bound, clamp_warned);
    }

    /// Take the warnings collected so far (the schedule's clamp), leaving none.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// The integrator states [int_v, int_h].
    pub fn integrators(&self) -> [f64; 2] {
        self.int
    }

    /// Restore the integrator states (e.g. an FMU's state restore). Err, with nothing changed,
    /// if one is not finite.
    pub fn set_integrators(&mut self, int: [f64; 2]) -> Result<(), String> {
        if let Some(j) = (0..2).find(|&j| !int[j].is_finite()) {
            return Err(format!(
                "LQI controller: integrator {} = {} is not allowed: expected a finite value",
                crate::analysis::lqi::INTEGRATOR_NAMES[j],
                int[j]
            ));
        }
        self.int = int;
        Ok(())
    }

    /// Switch the conditional integration (the anti-windup) on (the default) or off; off, the
    /// integrators always integrate, for comparison runs that show what the anti-windup prevents.
    pub fn set_conditional_integration(&mut self, on: bool) {
        self.hold_integration = on;
    }

    /// Whether an output limit has bound at some step.
    pub fn limit_bound(&self) -> bool {
        self.limit_bound
    }

    /// The warnings raised so far (integrator clamps, schedule edges).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
}

/// Tracking verdicts of a run (DESIGN.md "Tracking": the JSON `tracking` object).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Tracking {
    /// Final |v − v_ref| [m/s].
    pub v_error: f64,
    /// Final |h − h_ref| \[m\].
    pub h_error: f64,
    /// 2 % settling time of v \[s\], counted from the first command of a change in v: from then on
    /// until the end |v − v_f| ≤ 0.02 |Δv| (v_f the final target, Δv = v_f − v_ref at the start).
    /// None without a change in v (|Δv| < [`STEADY_V`]), or if the run ends outside the band.
    pub settling_time_v: Option<f64>,
    /// The same for h (no change: |Δh| < [`STEADY_H`]).
    pub settling_time_h: Option<f64>,
    /// Largest excursion beyond the final target in the direction of the change, in % of |Δv|
    /// (0 without overshoot; None without a change).
    pub overshoot_v: Option<f64>,
    /// The same for h [%].
    pub overshoot_h: Option<f64>,
    /// max |v − v_ref| over the run [m/s] (the shaped reference).
    pub peak_v_error: f64,
    /// max |h − h_ref| over the run \[m\].
    pub peak_h_error: f64,
    /// max |α − α_r(t)| \[rad\], α_r(t) the α of the plant's trim at the reference
    /// ([`reference_path`]; the start trim's α if that path is missing, which
    /// [`TrackingResult::verdict_reference`] = settle says). The peaks are NaN if a state is.
    pub peak_alpha_error: f64,
    /// Smallest margin to shock detachment over the run \[rad\] ([`Vehicle::detachment_margin`]).
    pub detachment_margin: f64,
    /// The surface where that margin is smallest.
    pub detachment_surface: String,
    /// Whether an output limit bound.
    pub limit_bound: bool,
}

/// A tracking run: the loop's result, the references applied at each communication point, the
/// reference state x_r(t_k) the run is judged against, the metrics and the controller's warnings.
#[derive(Debug, Clone)]
pub struct TrackingResult {
    /// The loop's result; `errors`, `verdict`, `diverged_at` and `reason` are measured from the
    /// reference path `x_ref` (see [`simulate_tracking`]).
    pub sim: SimResult,
    /// The speed reference applied at each communication point [m/s].
    pub v_ref: Vec<f64>,
    /// The altitude reference applied at each communication point \[m\].
    pub h_ref: Vec<f64>,
    /// x_r(t_k): the plant's trim at the reference (v_ref, h_ref) of each row (empty if a trim
    /// along the reference failed; the warning says where).
    pub x_ref: Vec<State>,
    /// What the verdict was measured from: the reference path, or (no trim along the
    /// reference) the settle rule about the start trim.
    pub verdict_reference: VerdictReference,
    /// The tracking metrics.
    pub tracking: Tracking,
    /// The controller's warnings.
    pub warnings: Vec<String>,
}

/// What a tracking run's verdict is measured from (the JSON's `verdict_reference`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum VerdictReference {
    /// The reference path x_r(t) ([`reference_path`]).
    Path,
    /// [`Reference::Settle`] about the start trim: the plant has no trim along the reference.
    Settle,
}

impl VerdictReference {
    /// "path" or "settle" (the JSON's `verdict_reference`).
    pub fn as_str(self) -> &'static str {
        match self {
            VerdictReference::Path => "path",
            VerdictReference::Settle => "settle",
        }
    }
}

pub use super::stream::REFERENCE_TRIM_SPACING;

/// The plant's trim x_r(t_k) at the reference (v_ref\[k\], h_ref\[k\]) of each row: the stream
/// [`ReferencePath`] over the whole trajectory (its docs give the rule). Err names the reference
/// where the plant has no trim.
pub fn reference_path(
    plant: &Vehicle,
    start: &Trim,
    times: &[f64],
    v_ref: &[f64],
    h_ref: &[f64],
) -> Result<Vec<State>, String> {
    let len = times.len().min(v_ref.len()).min(h_ref.len());
    let mut path = Vec::with_capacity(len);
    let mut stream = ReferencePath::new(plant.clone(), start);
    for k in 0..len {
        stream.push(times[k], v_ref[k], h_ref[k], (), &mut |(), x| path.push(x))?;
    }
    stream.finish(&mut |(), x| path.push(x))?;
    Ok(path)
}

/// Fly `ctrl` with the command `cmd` (both at their start) from `x0`; `start` is the plant's
/// trim at the command's start (the reference of the integrator's modal split and of the loop's
/// stop on divergence).
///
/// **Verdict** (DESIGN.md "Tracking"): the run is judged against the reference path x_r(t)
/// ([`reference_path`]): the rule of MODEL.md (S-10.5) with [`Reference::Trim`] applied to
/// x(t) − x_r(t), so the divergence threshold is on |α − α_r(t)|, e(t) = max_i |x_i − x_r,i| / s_i,
/// e_final compares the end state with the plant's trim at the final command, and "converged"
/// means at the commanded condition at the horizon (e(T) ≤ 0.1) with a falling peak. The
/// loop's own stop on divergence (`cfg.stop_on_divergence`) tests the threshold about `start`,
/// which differs from α_r(t) by the change of trim α along the command (7.2e-3 rad in scenario
/// (b), against the 0.2 rad threshold). If the plant has no trim along the reference, the
/// warning says so and the run keeps the settle verdict of [`Reference::Settle`] about `start`.
pub fn simulate_tracking(
    plant: &Vehicle,
    start: &Trim,
    x0: &State,
    ctrl: &mut LqiController,
    cmd: &mut Command,
    cfg: &SimConfig,
) -> TrackingResult {
    let (v0, h0) = cmd.output();
    // The command's references are valid by construction (Command::new checks them with
    // check_reference), as for `step`.
    let first = if cfg.ordering != Ordering::Jacobi {
        None
    } else if cfg.first_input_zero {
        Some(Input::zeros())
    } else {
        cfg.first_input_trim.then(|| ctrl.law_at(v0, h0).unwrap_or_else(|e| panic!("{e}")).2)
    };
    let rule = VerdictRule::for_reference(Reference::Settle);
    let (mut v_ref, mut h_ref) = (Vec::new(), Vec::new());
    let mut sim = simulate_with(
        plant,
        &start.x,
        &start.u,
        x0,
        &mut |_, x, h| {
            let (vr, hr) = cmd.output();
            v_ref.push(vr);
            h_ref.push(hr);
            let u = ctrl.step(x, vr, hr, h);
            if h > 0.0 {
                cmd.step(h);
            }
            u
        },
        first,
        None,
        &rule,
        cfg,
    );
    v_ref.truncate(sim.times.len());
    h_ref.truncate(sim.times.len());
    let mut warnings = ctrl.warnings().to_vec();
    // The loop's own stop on divergence (about `start`): kept if the judgement along x_r(t) of
    // the rows up to the stop finds none, so an early end is never a verdict without its cause.
    let loop_stop = sim.diverged_at.zip(sim.reason.clone());
    let mut verdict_reference = VerdictReference::Path;
    let x_ref = match reference_path(plant, start, &sim.times, &v_ref, &h_ref) {
        Ok(path) => {
            let n = plant.n_states();
            let shifted: Vec<State> = sim.states.iter().zip(&path).map(|(x, r)| x - r).collect();
            let j = VerdictRule::for_reference(Reference::Trim).judge(
                &sim.times,
                &shifted,
                &State::zeros(),
                n,
                sim.discard.clone(),
                cfg.duration,
            );
            sim.errors = shifted.iter().map(|d| scaled_error(d, &State::zeros(), n)).collect();
            (sim.verdict, sim.diverged_at, sim.reason) = merge_verdict(j, loop_stop);
            path
        }
        Err(e) => {
            warnings.push(format!("tracking verdict: {e}; the run keeps the settle verdict about its start trim"));
            verdict_reference = VerdictReference::Settle;
            vec![]
        }
    };
    let tracking = metrics(plant, &sim, &v_ref, &h_ref, &x_ref, cmd, (v0, h0), &start.x, ctrl.limit_bound());
    TrackingResult { sim, v_ref, h_ref, x_ref, verdict_reference, tracking, warnings }
}

/// The verdict of a tracking run: the judgement along x_r(t), unless it finds no divergence
/// and the loop stopped early on its own threshold about the start trim (`loop_stop`: when and
/// why): then the run is "diverged" at that stop, the reason saying which reference it is about.
fn merge_verdict(
    along_path: super::verdict::Judgement,
    loop_stop: Option<(f64, String)>,
) -> (super::verdict::Verdict, Option<f64>, Option<String>) {
    match (along_path.diverged_at, loop_stop) {
        (None, Some((t, why))) => (
            super::verdict::Verdict::Diverged,
            Some(t),
            Some(format!("{why} (about the start trim, where the loop stopped)")),
        ),
        _ => (along_path.verdict, along_path.diverged_at, along_path.reason),
    }
}

#[allow(clippy::too_many_arguments)]
fn metrics(
    plant: &Vehicle,
    r: &SimResult,
    v_ref: &[f64],
    h_ref: &[f64],
    x_ref: &[State],
    cmd: &Command,
    start: (f64, f64),
    x_trim: &State,
    limit_bound: bool,
) -> Tracking {
    let last = r.states.len().saturating_sub(1);
    let (vf, hf) = cmd.final_target();
    let channel = |idx: usize, y0: f64, yf: f64, tol: f64, target_of: fn((f64, f64)) -> f64| {
        let delta = yf - y0;
        if delta.abs() < tol {
            return (None, None);
        }
        let t_cmd = cmd.profile().iter().find(|s| target_of((s.v, s.h)) != y0).map_or(0.0, |s| s.time);
        let band = 0.02 * delta.abs();
        let ys: Vec<f64> = r.states.iter().map(|x| x[idx]).collect();
        let overshoot = ys.iter().map(|y| (y - yf) * delta.signum()).fold(0.0, nan_max) / delta.abs() * 100.0;
        let settled = match ys.iter().rposition(|y| (y - yf).abs() > band) {
            None => Some(0.0),
            Some(k) if k == last => None,
            Some(k) => Some((r.times[k + 1] - t_cmd).max(0.0)),
        };
        (settled, Some(overshoot))
    };
    let (settling_time_v, overshoot_v) = channel(0, start.0, vf, STEADY_V, |t| t.0);
    let (settling_time_h, overshoot_h) = channel(3, start.1, hf, STEADY_H, |t| t.1);
    let mut margin = (f64::INFINITY, String::new());
    for (x, u) in r.states.iter().zip(&r.inputs) {
        match plant.detachment_margin(x, u) {
            Ok((m, s)) if m < margin.0 => margin = (m, s.to_string()),
            Ok(_) => {}
            // A state where the margin cannot be evaluated leaves the smallest margin unknown:
            // NaN with the reason, not the smallest over the states that could be evaluated.
            Err(e) => {
                margin = (f64::NAN, format!("not evaluated at a state of the run: {e}"));
                break;
            }
        }
    }
    let final_x = r.states.last().copied().unwrap_or(*x_trim);
    Tracking {
        v_error: (final_x[0] - v_ref.last().copied().unwrap_or(f64::NAN)).abs(),
        h_error: (final_x[3] - h_ref.last().copied().unwrap_or(f64::NAN)).abs(),
        settling_time_v,
        settling_time_h,
        peak_v_error: r.states.iter().zip(v_ref).map(|(x, v)| (x[0] - v).abs()).fold(0.0, nan_max),
        peak_h_error: r.states.iter().zip(h_ref).map(|(x, h)| (x[3] - h).abs()).fold(0.0, nan_max),
        overshoot_v,
        overshoot_h,
        peak_alpha_error: r
            .states
            .iter()
            .enumerate()
            .map(|(k, x)| (x[1] - x_ref.get(k).map_or(x_trim[1], |r| r[1])).abs())
            .fold(0.0, nan_max),
        detachment_margin: margin.0,
        detachment_surface: margin.1,
        limit_bound,
    }
}

/// Which LQI law a [`TrackingScenario`] flies.
#[derive(Debug, Clone, PartialEq)]
pub enum LawSpec {
    /// One design at the scenario's start condition.
    Single,
    /// A schedule over the grid (Mach values, altitudes \[m\]).
    /// A schedule over the grid (Mach values \[1\], altitudes \[m\]).
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Scheduled { machs: Vec<f64>, altitudes: Vec<f64> },
}

impl LawSpec {
    /// The default design grid: Ma 7–9 step 0.5 × 24–30 km step 1 km.
    pub fn default_schedule() -> Self {
        let (machs, altitudes) = default_grid();
        LawSpec::Scheduled { machs, altitudes }
    }
}

/// A tracking scenario: plant, LQI design, start condition, command.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingScenario {
    /// The plant's parameters.
    pub plant: Params,
    /// The design model (flexible or rigid).
    pub design: Params,
    /// Single-point or scheduled law.
    pub law: LawSpec,
    /// The LQR weights.
    pub weights: Weights,
    /// The integral weights.
    pub integral: IntegralWeights,
    /// The output limits [phi_min, phi_max \[1\], delta_e_min, delta_e_max \[rad\]].
    pub limits: [f64; 4],
    /// Start condition: the plant starts at its trim there (plus `perturbation`).
    pub mach: f64,
    /// Start altitude \[m\].
    pub altitude: f64,
    /// The start perturbation (dv0 [m/s], dalpha0 \[rad\], dq0 [rad/s], dh0 \[m\], dtheta0 \[rad\]).
    pub perturbation: [f64; 5],
    /// The target profile.
    pub profile: Vec<Segment>,
    /// The reference shaping.
    pub shaping: Shaping,
}

/// A tracking scenario made ready to fly.
#[derive(Debug, Clone)]
pub struct TrackingSetup {
    /// The plant.
    pub plant: Vehicle,
    /// Its start trim.
    pub trim: crate::analysis::Trim,
    /// The LQI controller.
    pub controller: LqiController,
    /// The shaped command.
    pub command: Command,
    /// The start state.
    pub x0: State,
}

/// The commands of scenario (a).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// +30 m/s.
    Velocity,
    /// +600 m.
    Altitude,
    /// Both together.
    Both,
}

/// Scenario (a): start time of the step \[s\], its size in v [m/s] and h \[m\].
pub const STEP_A: (f64, f64, f64) = (1.0, 30.0, 600.0);
/// Scenario (a)'s horizon \[s\].
pub const HORIZON_A: f64 = 150.0;
/// Scenario (b): from Ma 7.5 / 25 km to Ma 8.5 / 27 km (two of the paper's trim points), commanded
/// at t = 1 s, within 200 s.
pub const CLIMB_B: ((f64, f64), (f64, f64)) = ((7.5, 25000.0), (8.5, 27000.0));
/// Scenario (b)'s horizon \[s\].
pub const HORIZON_B: f64 = 200.0;

/// Scenario (a) with both steps (+30 m/s and +600 m), as the campaign's `--scenario track` flies
/// it (part of [`super::scenario::nominal_description`]): `{"a": {mach, altitude, perturbation
/// {dv0 .. dtheta0}, profile [{time, v, h}] (absolute targets), shaping {rate_v, rate_h},
/// horizon}, steady_v, steady_h}`.
pub fn scenario_a_description() -> serde_json::Value {
    use crate::settings::ranges::PERTURBATION_NAMES;
    let a = match TrackingScenario::step_a(StepKind::Both) {
        Ok(a) => a,
        Err(e) => return serde_json::json!({"error": e}),
    };
    let perturbation: serde_json::Map<String, serde_json::Value> =
        PERTURBATION_NAMES.iter().zip(a.perturbation).map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect();
    serde_json::json!({"a": {"mach": a.mach, "altitude": a.altitude, "perturbation": perturbation,
                             "profile": a.profile, "shaping": a.shaping, "horizon": HORIZON_A},
                       "steady_v": STEADY_V, "steady_h": STEADY_H})
}

impl TrackingScenario {
    /// The flexible plant and flexible design model, default weights, limits and shaping, from
    /// the trim of (`mach`, `altitude`) without perturbation.
    pub fn flexible(law: LawSpec, mach: f64, altitude: f64, profile: Vec<Segment>) -> Self {
        TrackingScenario {
            plant: Params::default(),
            design: Params::default(),
            law,
            weights: Weights::default(),
            integral: IntegralWeights::default(),
            limits: OUTPUT_LIMITS,
            mach,
            altitude,
            perturbation: [0.0; 5],
            profile,
            shaping: Shaping::default(),
        }
    }

    /// Scenario (a) at Ma 8 / 26 km on the flexible plant with the single-point flexible LQI.
    pub fn step_a(kind: StepKind) -> Result<Self, String> {
        let (m, h) = (super::start::DESIGN_MACH, super::start::DESIGN_ALTITUDE);
        let v0 = m * crate::model::atmosphere::us76(h).map_err(|e| e.to_string())?.a;
        let (t, dv, dh) = STEP_A;
        let (dv, dh) = match kind {
            StepKind::Velocity => (dv, 0.0),
            StepKind::Altitude => (0.0, dh),
            StepKind::Both => (dv, dh),
        };
        Ok(Self::flexible(LawSpec::Single, m, h, vec![Segment { time: t, v: v0 + dv, h: h + dh }]))
    }

    /// Scenario (b) on the flexible plant: scheduled (default grid) or single-point LQI.
    pub fn climb_b(scheduled: bool) -> Result<Self, String> {
        let ((m0, h0), (m1, h1)) = CLIMB_B;
        let v1 = m1 * crate::model::atmosphere::us76(h1).map_err(|e| e.to_string())?.a;
        let law = if scheduled { LawSpec::default_schedule() } else { LawSpec::Single };
        Ok(Self::flexible(law, m0, h0, vec![Segment { time: 1.0, v: v1, h: h1 }]))
    }

    /// The README's tracking scenarios by name, with their horizons \[s\]: (a) `a_velocity`,
    /// `a_altitude`, `a_both` ([`Self::step_a`], [`HORIZON_A`]) and (b) `b_scheduled`,
    /// `b_single_point` ([`Self::climb_b`], [`HORIZON_B`]). The one definition that
    /// tests/tracking.rs, `waverider scenario --json` (its `tracking` list) and, through that,
    /// examples/scenarios.py fly.
    pub fn readme() -> Result<Vec<(&'static str, Self, f64)>, String> {
        Ok(vec![
            ("a_velocity", Self::step_a(StepKind::Velocity)?, HORIZON_A),
            ("a_altitude", Self::step_a(StepKind::Altitude)?, HORIZON_A),
            ("a_both", Self::step_a(StepKind::Both)?, HORIZON_A),
            ("b_scheduled", Self::climb_b(true)?, HORIZON_B),
            ("b_single_point", Self::climb_b(false)?, HORIZON_B),
        ])
    }

    /// Build the plant, trim it, design the controller, make the command. Errors name the part,
    /// by kind as the regulator's [`super::Scenario::setup`] does (no trim is a `Start` error).
    pub fn setup(&self) -> Result<TrackingSetup, ScenarioError> {
        let part = |part: &'static str| move |message: String| ScenarioError::Tracking { part, message };
        let plant = Vehicle::new(self.plant.clone()).map_err(ScenarioError::Plant)?;
        let (x0, t) =
            start_state(&plant, self.mach, self.altitude, true, &self.perturbation).map_err(ScenarioError::Start)?;
        let trim_point = t.map_err(|e| ScenarioError::Start(StartError::Trim(e)))?;
        let dv = Vehicle::new(self.design.clone()).map_err(ScenarioError::Controller)?;
        let law = match &self.law {
            LawSpec::Single => Law::Single(Box::new(
                design_lqi(&dv, self.mach, self.altitude, &self.weights, &self.integral)
                    .map_err(ScenarioError::Design)?,
            )),
            LawSpec::Scheduled { machs, altitudes } => Law::Scheduled(Box::new(
                Schedule::design(&dv, machs, altitudes, &self.weights, &self.integral, &self.limits)
                    .map_err(part("controller"))?,
            )),
        };
        let controller = LqiController::new(law, self.limits).map_err(part("controller"))?;
        let command = Command::new(self.profile.clone(), self.shaping, trim_point.x[0], trim_point.x[3])
            .map_err(part("command"))?;
        Ok(TrackingSetup { plant, trim: trim_point, controller, command, x0 })
    }

    /// Set up and fly; the setup returned holds the controller and command as they ended.
    pub fn run(&self, cfg: &SimConfig) -> Result<(TrackingSetup, TrackingResult), ScenarioError> {
        let mut s = self.setup()?;
        if let Some(a) = &cfg.actuators {
            crate::settings::checks::check_trim_in_actuators(s.trim.u[1], a)?;
        }
        let (mut c, mut cmd) = (s.controller.clone(), s.command.clone());
        let r = simulate_tracking(&s.plant, &s.trim, &s.x0, &mut c, &mut cmd, cfg);
        (s.controller, s.command) = (c, cmd);
        Ok((s, r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::verdict::Judgement;
    use crate::sim::verdict::Verdict;

    /// An early stop of the loop (its threshold about the start trim) that the judgement along
    /// x_r(t) does not see as a divergence (there the run is merely cut short: "bounded") keeps
    /// its time and cause; a divergence along x_r(t) is the verdict as judged; without a stop
    /// the judgement stands.
    #[test]
    fn an_early_stop_keeps_its_cause() {
        let judged = |verdict, diverged_at: Option<f64>, reason: Option<&str>| Judgement {
            verdict,
            diverged_at,
            reason: reason.map(str::to_owned),
            rows: 10,
            e_final: 0.5,
            peak_alpha_error: 0.1,
        };
        let stop = Some((12.5, "threshold: |alpha - alpha*| = 0.2100 rad > 0.2 rad".to_string()));
        let (v, t, why) = merge_verdict(judged(Verdict::Bounded, None, None), stop.clone());
        assert_eq!((v, t), (Verdict::Diverged, Some(12.5)));
        assert_eq!(
            why.as_deref(),
            Some("threshold: |alpha - alpha*| = 0.2100 rad > 0.2 rad (about the start trim, where the loop stopped)")
        );
        let (v, t, why) = merge_verdict(judged(Verdict::Diverged, Some(11.0), Some("threshold: |q|")), stop);
        assert_eq!((v, t, why.as_deref()), (Verdict::Diverged, Some(11.0), Some("threshold: |q|")));
        let (v, t, why) = merge_verdict(judged(Verdict::Converged, None, None), None);
        assert_eq!((v, t, why), (Verdict::Converged, None, None));
    }
}
