//! `sim::scenario`, the top of `sim`: the closed-loop scenario (MODEL.md (S-10.5), §13), the
//! descriptions of the nominal loop and the trajectories judged elsewhere.
//!
//! Everything that flies "the nominal loop" takes it from here: the CLI (`simulate`, `paper`,
//! `verdict`), fmu-build (the documentation's result plot), the plant FMU (its start state),
//! the tests, the examples and, through `waverider verdict` and the FMU's state nominals (the
//! per-state scale), the Python side.
//!
//! * The design condition Ma 8 / 26 km and the initial perturbation Δv0 = +10 m/s,
//!   Δα0 = +0.01 rad ([`NOMINAL_PERTURBATION`]) and the start state ([`start_state`], shared
//!   with the plant FMU): defined in [`super::start`], re-exported here.
//! * The verdict rule ([`VerdictRule`]): diverged, converged or bounded, measured against a
//!   reference state ([`Reference`]): defined in [`super::verdict`], re-exported here.
//! * The refusals ([`ScenarioError`]): defined in [`crate::settings::checks`].
//!
//! This module owns no physics and no integration: it calls `analysis`, `closed_loop` and
//! `tracking` (the scenarios sit on top of the loops they fly).

use super::closed_loop::{Controller, SimConfig, SimResult, simulate};
use super::verdict::SCALE;
use crate::analysis::{Trim, Weights, design};
use crate::model::{INPUT_NAMES, Input, Params, STATE_NAMES, State, Vehicle};

use super::start::{DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION, StartError, start_state};
use super::verdict::{Judgement, Reference, VerdictRule};
use crate::settings::ranges::PERTURBATION_NAMES;

/// What drives the plant's inputs in a [`Scenario`].
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// An LQR designed on `design` (rigid if `modes = 0`) at the scenario's flight condition.
    /// An LQR designed on `design` (rigid if `modes = 0`) at the scenario's flight condition.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    Lqr { design: Box<Params>, weights: Weights },
    /// Open loop: an input table (time, phi, delta_e), see [`Controller::Table`].
    Table(Vec<(f64, Input)>),
    /// Open loop at the plant's trim input.
    TrimInput,
}

/// A closed-loop scenario: plant, controller, flight condition and initial perturbation.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The plant's parameters.
    pub plant: Params,
    /// What drives the plant's inputs.
    pub drive: Drive,
    /// Flight Mach number of the start trim \[1\].
    pub mach: f64,
    /// Altitude of the start trim \[m\].
    pub altitude: f64,
    /// The start perturbation (dv0 [m/s], dalpha0 \[rad\], dq0 [rad/s], dh0 \[m\], dtheta0 \[rad\]).
    pub perturbation: [f64; 5],
}

/// A scenario made ready to fly: the plant, its trim, the controller and the start state.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The plant.
    pub plant: Vehicle,
    /// Its trim at the scenario's condition.
    pub trim: Trim,
    /// The controller.
    pub controller: Controller,
    /// The start state (the trim plus the perturbation).
    pub x0: State,
}

impl Scenario {
    /// The paper's loop: the nominal plant (flexible or rigid) with the LQR designed on the
    /// nominal flexible or rigid model (`None`: open loop at the trim input), default weights,
    /// Ma 8 / 26 km, Δv0 = +10 m/s, Δα0 = +0.01 rad.
    pub fn nominal(flexible_plant: bool, controller: Option<bool>) -> Self {
        let model = |flex: bool| if flex { Params::default() } else { Params::rigid() };
        Scenario {
            plant: model(flexible_plant),
            drive: match controller {
                Some(flex) => Drive::Lqr { design: Box::new(model(flex)), weights: Weights::default() },
                None => Drive::TrimInput,
            },
            mach: DESIGN_MACH,
            altitude: DESIGN_ALTITUDE,
            perturbation: NOMINAL_PERTURBATION,
        }
    }

    /// Check the flight condition, the perturbation and that `cfg` goes with the drive, then
    /// build the plant, trim it, design the controller and compute the start state (the plant
    /// FMU's [`start_state`] with `trim_start`). Errors say which part failed, by kind.
    pub fn setup(&self) -> Result<Setup, ScenarioError> {
        check_flight_condition(self.mach, self.altitude)?;
        check_perturbation(&self.perturbation)?;
        self.drive.check()?;
        let plant = Vehicle::new(self.plant.clone()).map_err(ScenarioError::Plant)?;
        let (x0, t) =
            start_state(&plant, self.mach, self.altitude, true, &self.perturbation).map_err(ScenarioError::Start)?;
        let trim = t.map_err(|e| ScenarioError::Start(StartError::Trim(e)))?;
        let controller = match &self.drive {
            Drive::Lqr { design: p, weights } => {
                let dv = Vehicle::new((**p).clone()).map_err(ScenarioError::Controller)?;
                let lqr = design(&dv, self.mach, self.altitude, weights).map_err(ScenarioError::Design)?;
                Controller::Lqr(Box::new(lqr))
            }
            Drive::Table(rows) => Controller::Table(rows.clone()),
            Drive::TrimInput => Controller::Constant(trim.u),
        };
        Ok(Setup { plant, trim, controller, x0 })
    }

    /// Check `cfg` (`SimConfig::check`; the trim first input needs Jacobi and a controller),
    /// set up and fly the scenario.
    pub fn run(&self, cfg: &SimConfig) -> Result<(Setup, SimResult), ScenarioError> {
        check_config(cfg, !matches!(self.drive, Drive::Lqr { .. }))?;
        let s = self.setup()?;
        if let Some(a) = &cfg.actuators {
            crate::settings::checks::check_trim_in_actuators(s.trim.u[1], a)?;
        }
        let r = simulate(&s.plant, &s.trim.x, &s.trim.u, &s.x0, &s.controller, cfg);
        Ok((s, r))
    }
}

impl Drive {
    /// The drive of a front end's arguments: an LQR on `lqr` (design model and weights), the
    /// input table `inputs` (open loop), or neither (open loop at the trim input). Both is
    /// [`ScenarioError::InputsNeedNoController`]. The table is checked ([`Drive::check`]).
    pub fn from_options(
        lqr: Option<(Params, Weights)>,
        inputs: Option<Vec<(f64, Input)>>,
    ) -> Result<Self, ScenarioError> {
        Self::check_combination(lqr.is_some(), inputs.is_some())?;
        let d = match (lqr, inputs) {
            (Some((p, weights)), _) => Drive::Lqr { design: Box::new(p), weights },
            (None, Some(rows)) => Drive::Table(rows),
            (None, None) => Drive::TrimInput,
        };
        d.check()?;
        Ok(d)
    }

    /// A controller (any: LQR or LQI) and an input table exclude each other
    /// ([`ScenarioError::InputsNeedNoController`]); a front end calls this before it reads the
    /// table, [`Drive::from_options`] calls it too.
    pub fn check_combination(controller: bool, inputs: bool) -> Result<(), ScenarioError> {
        if controller && inputs { Err(ScenarioError::InputsNeedNoController) } else { Ok(()) }
    }

    /// An input table needs rows, finite times that do not decrease, and each input in its range
    /// ([`crate::settings::input_range`]: φ ≥ 0, both finite).
    pub fn check(&self) -> Result<(), ScenarioError> {
        let Drive::Table(rows) = self else { return Ok(()) };
        if rows.is_empty() {
            return Err(ScenarioError::InputRow { row: None, message: "no rows".into() });
        }
        let mut previous: Option<f64> = None;
        for (i, (t, u)) in rows.iter().enumerate() {
            let bad = |message: String| Err(ScenarioError::InputRow { row: Some(i), message });
            if !t.is_finite() {
                return bad(format!("time = {t} is not allowed: expected a finite number"));
            }
            for (k, name) in INPUT_NAMES.iter().enumerate() {
                if let Err(allowed) = crate::settings::input_range(k, u[k]) {
                    return bad(format!("{name} = {} is not allowed: expected {allowed}", u[k]));
                }
            }
            if let Some(t0) = previous.filter(|t0| t < t0) {
                return bad(format!("time {t} is before the previous row's {t0}; times must not decrease"));
            }
            previous = Some(*t);
        }
        Ok(())
    }
}

use crate::settings::checks::{ScenarioError, check_config, check_perturbation};
use crate::settings::ranges::Arg;

/// The flight condition of a scenario: [`crate::settings::check_condition`].
pub fn check_flight_condition(mach: f64, altitude: f64) -> Result<(), ScenarioError> {
    crate::settings::checks::check_condition(mach, altitude)
}

/// The nominal scenario and the verdict rule as data (`waverider scenario --json`, the Python
/// package's `scenario()`): mach, altitude, perturbation {dv0 .. dtheta0}, step, duration,
/// ordering, tolerance, states, scale, rule {trim, settle}, and track (scenario (a) of the
/// tracking loop, [`super::tracking::scenario_a_description`]).
pub fn nominal_description() -> serde_json::Value {
    let cfg = SimConfig::default();
    let perturbation: serde_json::Map<String, serde_json::Value> = PERTURBATION_NAMES
        .iter()
        .zip(NOMINAL_PERTURBATION)
        .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
        .collect();
    serde_json::json!({"mach": DESIGN_MACH, "altitude": DESIGN_ALTITUDE, "perturbation": perturbation,
        "step": cfg.step, "duration": cfg.duration, "ordering": cfg.ordering.as_str(),
        "tolerance": cfg.integrator.tolerance, "states": STATE_NAMES, "scale": SCALE,
        "rule": {"trim": VerdictRule::for_reference(Reference::Trim),
                 "settle": VerdictRule::for_reference(Reference::Settle)},
        "track": super::tracking::scenario_a_description()})
}

/// The JSON summary of a native run (`waverider simulate --json`, the Python package's
/// `simulate`): verdict, diverged_at, reason, steps, ordering, step, duration, last_step,
/// e_final, t_final, rhs_evaluations, integrator_fallback; a tracking run adds
/// verdict_reference, tracking (the metrics) and warnings.
pub fn summary_json(
    cfg: &SimConfig,
    r: &SimResult,
    tracking: Option<&super::tracking::TrackingResult>,
) -> serde_json::Value {
    let e_final = *r.errors.last().unwrap_or(&f64::NAN);
    let mut v = serde_json::json!({"verdict": r.verdict.as_str(), "diverged_at": r.diverged_at, "reason": r.reason,
           "steps": r.steps, "ordering": cfg.ordering.as_str(), "step": cfg.step, "duration": cfg.duration,
           "last_step": r.last_step, "e_final": e_final, "t_final": r.times.last(),
           "rhs_evaluations": r.rhs_evaluations, "integrator_fallback": r.integrator_fallback});
    if let Some(a) = &cfg.actuators {
        v["actuators"] = serde_json::json!(a);
    }
    if let Some(t) = tracking {
        v["verdict_reference"] = serde_json::json!(t.verdict_reference);
        v["tracking"] = serde_json::json!(t.tracking);
        v["warnings"] = serde_json::json!(t.warnings);
    }
    v
}

/// The JSON of a judged trajectory (`waverider verdict --json`, the Python package's `judge`).
pub fn judgement_description(traj: &Trajectory, rule: &VerdictRule, j: &Judgement) -> serde_json::Value {
    serde_json::json!({"verdict": j.verdict.as_str(), "diverged_at": j.diverged_at, "reason": j.reason,
        "t_final": traj.times[j.rows - 1], "e_final": j.e_final, "peak_alpha_error": j.peak_alpha_error,
        "rows": j.rows, "rule": rule})
}

/// A trajectory flown elsewhere (an FMU loop, a notebook), ready for [`VerdictRule::judge`].
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The time of each row \[s\].
    pub times: Vec<f64>,
    /// The plant states; beyond the first `n` they are the trim's.
    pub states: Vec<State>,
    /// The plant's trim, the reference of the verdict.
    pub x_trim: State,
    /// States that count: 5 (rigid) or 11.
    pub n: usize,
}

impl Trajectory {
    /// From `rows` of time and the first n states (n = `x_trim.len()`, 5 or 11; finite trim,
    /// finite times). What `waverider verdict` and the Python package's `judge` read.
    pub fn new(rows: &[&[f64]], x_trim: &[f64]) -> Result<Self, ScenarioError> {
        let xt = Self::check_x_trim(x_trim)?;
        let n = x_trim.len();
        if rows.is_empty() {
            return Err(ScenarioError::EmptyTrajectory);
        }
        let mut times = Vec::with_capacity(rows.len());
        let mut states = Vec::with_capacity(rows.len());
        for (k, r) in rows.iter().enumerate() {
            debug_assert_eq!(r.len(), n + 1);
            if !r[0].is_finite() {
                return Err(ScenarioError::TrajectoryTime { row: k, value: r[0] });
            }
            let mut x = xt;
            x.as_mut_slice()[..n].copy_from_slice(&r[1..=n]);
            times.push(r[0]);
            states.push(x);
        }
        Ok(Trajectory { times, states, x_trim: xt, n })
    }

    /// The trim x* of a trajectory: 5 (rigid) or 11 finite values, as a state (zeros beyond).
    pub fn check_x_trim(x_trim: &[f64]) -> Result<State, ScenarioError> {
        let n = x_trim.len();
        if n != 5 && n != STATE_NAMES.len() {
            return Err(ScenarioError::XTrim(format!("expected 5 (rigid) or 11 values, got {n}")));
        }
        if let Some(v) = x_trim.iter().find(|v| !v.is_finite()) {
            return Err(ScenarioError::XTrim(format!("{v} is not allowed: expected finite values")));
        }
        let mut xt = State::zeros();
        xt.as_mut_slice()[..n].copy_from_slice(x_trim);
        Ok(xt)
    }

    /// The verdict of MODEL.md (S-10.5) against `reference` for the horizon `duration` (> 0),
    /// with the plant's Discard (time, message; no message: a model-domain error in the hold
    /// interval from then) if the run ended at one.
    pub fn judge(
        &self,
        duration: f64,
        reference: Reference,
        discard: Option<(f64, Option<String>)>,
    ) -> Result<(VerdictRule, Judgement), ScenarioError> {
        crate::settings::checks::check_horizon(duration)?;
        // Trajectory::new refuses an empty table: the first and last times exist.
        let (t0, t_final) = (self.times[0], self.times[self.times.len() - 1]);
        if let Some((t, _)) = discard.as_ref().filter(|(t, _)| !(*t >= t0 && *t <= t_final)) {
            return Err(ScenarioError::Invalid {
                arg: Arg::DiscardAt,
                value: *t,
                expected: format!("a time in [{t0}, {t_final}] s (the trajectory's first and last times)").into(),
            });
        }
        let discard = discard.map(|(t, why)| {
            (t, why.unwrap_or_else(|| format!("model domain error in the hold interval from t = {t:.3} s")))
        });
        let rule = VerdictRule::for_reference(reference);
        let j = rule.judge(&self.times, &self.states, &self.x_trim, self.n, discard, duration);
        Ok((rule, j))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ranges::Spelling;
    use crate::sim::verdict::Verdict;

    /// Times 0..T every h, and states whose v (scale 10 m/s) follows `v(t)`.
    fn run(duration: f64, h: f64, v: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<State>) {
        let n = (duration / h).round() as usize;
        let times: Vec<f64> = (0..=n).map(|k| k as f64 * h).collect();
        let states = times
            .iter()
            .map(|t| {
                let mut x = State::zeros();
                x[0] = v(*t);
                x
            })
            .collect();
        (times, states)
    }

    /// The checks moved here from the front ends: each kind, and its two spellings.
    #[test]
    fn scenario_errors_by_kind_and_spelling() {
        let mut cfg = SimConfig { step: 0.0, ..SimConfig::default() };
        let e = check_config(&cfg, false).unwrap_err();
        assert_eq!(
            e,
            ScenarioError::Invalid {
                arg: Arg::Step,
                value: 0.0,
                expected: "a communication step in (0, 0.5] s".into()
            }
        );
        assert_eq!(e.message(Spelling::Cli), "--step 0: expected a communication step in (0, 0.5] s");
        assert_eq!(e.message(Spelling::Python), "step 0: expected a communication step in (0, 0.5] s");
        cfg.step = 0.005;
        cfg.first_input_trim = true;
        assert_eq!(check_config(&cfg, false), Err(ScenarioError::FirstInputTrimNeedsJacobi));
        cfg.ordering = super::super::Ordering::Jacobi;
        assert_eq!(check_config(&cfg, false), Ok(()));
        assert_eq!(check_config(&cfg, true), Err(ScenarioError::FirstInputTrimNeedsJacobi));
        // The zero first input (fmpy's SSP convention): Jacobi, a controller, not with trim.
        assert_eq!(
            check_config(&SimConfig { first_input_zero: true, ..cfg }, false),
            Err(ScenarioError::FirstInputZeroNeedsJacobi)
        );
        cfg.first_input_trim = false;
        cfg.first_input_zero = true;
        assert_eq!(check_config(&cfg, false), Ok(()));
        assert_eq!(check_config(&cfg, true), Err(ScenarioError::FirstInputZeroNeedsJacobi));
        let gs = SimConfig { ordering: super::super::Ordering::GaussSeidel, ..cfg };
        assert_eq!(check_config(&gs, false), Err(ScenarioError::FirstInputZeroNeedsJacobi));
        assert_eq!(
            ScenarioError::FirstInputZeroNeedsJacobi.message(Spelling::Python),
            "first_input 'zero' needs ordering 'jacobi' and a controller"
        );
        let e = check_perturbation(&[0.0, 0.0, f64::NAN, 0.0, 0.0]).unwrap_err();
        assert_eq!(e.message(Spelling::Python), "dq0 NaN: expected a finite number");
        let table = vec![(1.0, Input::new(0.3, 0.0)), (0.5, Input::new(0.3, 0.0))];
        let e = Drive::from_options(None, Some(table)).unwrap_err();
        assert_eq!(
            e.message(Spelling::Cli),
            "--inputs row 2: time 0.5 is before the previous row's 1; times must not decrease"
        );
        let lqr = Some((Params::default(), Weights::default()));
        assert_eq!(Drive::from_options(lqr, Some(vec![])), Err(ScenarioError::InputsNeedNoController));
        // A start outside the atmosphere (90 km) is bad input, refused with the run settings'
        // altitude range before any trim (issue 21; before, a Start error).
        let s = Scenario { altitude: 90000.0, ..Scenario::nominal(true, None) };
        match s.setup() {
            Err(ScenarioError::Invalid { arg: Arg::Altitude, value: 90000.0, .. }) => {}
            other => panic!("{other:?}"),
        }
        let e = Trajectory::new(&[&[f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0]], &[0.0; 5]).unwrap_err();
        assert_eq!(e, ScenarioError::TrajectoryTime { row: 0, value: f64::INFINITY });
        assert_eq!(
            Trajectory::check_x_trim(&[0.0; 4]).unwrap_err().message(Spelling::Python),
            "x_trim: expected 5 (rigid) or 11 values, got 4"
        );
    }

    /// A slow constant drift settles nowhere: the settle reference does not call it converged,
    /// although it moves only 0.05 of the scale per window. The same run settling
    /// exponentially (τ = 4 s) has.
    #[test]
    fn drift_is_not_settled() {
        let rule = VerdictRule::for_reference(Reference::Settle);
        let xt = State::zeros();
        let (t, x) = run(30.0, 0.005, |t| 0.1 * t);
        assert_eq!(rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Bounded);
        // A drift that slows down, but not enough to stop within 0.1 of the scale.
        let (t, x) = run(30.0, 0.005, |t| 20.0 * (1.0 - (-t / 60.0f64).exp()));
        assert_eq!(rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Bounded);
        let (t, x) = run(30.0, 0.005, |t| 37.0 + 10.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Converged);
        // The trim reference calls that one bounded: it settled 3.7 scales away from the trim.
        let trim_rule = VerdictRule::for_reference(Reference::Trim);
        assert_eq!(trim_rule.verdict(&t, &x, &xt, 5, false, 30.0), Verdict::Bounded);
    }

    /// MODEL.md (S-10.5): converged needs e(T) ≤ 0.1 and a falling peak; a run that stopped
    /// before the horizon is bounded unless it diverged.
    #[test]
    fn trim_rule_edges() {
        let rule = VerdictRule::for_reference(Reference::Trim);
        let xt = State::zeros();
        let (t, x) = run(30.0, 0.01, |t| 5.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 30.0), Verdict::Converged);
        assert_eq!(rule.verdict(&t, &x, &xt, 11, true, 30.0), Verdict::Diverged);
        assert_eq!(rule.verdict(&t[..2000], &x[..2000], &xt, 11, false, 30.0), Verdict::Bounded);
        let (t, x) = run(30.0, 0.01, |t| 1.0 + 5.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 30.0), Verdict::Bounded);
        let (t, x) = run(30.0, 0.01, |t| 1e-2 * t);
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 30.0), Verdict::Bounded);
        // Shorter than one window: no early window to compare with.
        let (t, x) = run(4.0, 0.01, |t| 5.0 * (-t / 4.0f64).exp());
        assert_eq!(rule.verdict(&t, &x, &xt, 11, false, 4.0), Verdict::Bounded);
        assert_eq!(
            VerdictRule::for_reference(Reference::Settle).verdict(&t, &x, &xt, 11, false, 4.0),
            Verdict::Bounded
        );
    }

    /// The first of a threshold crossing and a Discard is the divergence; rows after it do not
    /// count; a non-finite state diverges there.
    #[test]
    fn judge_takes_the_first_divergence() {
        let rule = VerdictRule::for_reference(Reference::Trim);
        let xt = State::zeros();
        let (t, mut x) = run(30.0, 0.01, |_| 0.0);
        x[1000][1] = 0.3; // t = 10 s
        let j = rule.judge(&t, &x, &xt, 11, None, 30.0);
        assert_eq!((j.verdict, j.diverged_at, j.rows), (Verdict::Diverged, Some(10.0), 1001));
        assert!(j.reason.unwrap().contains("alpha"));
        assert_eq!(j.peak_alpha_error, 0.3);
        let j = rule.judge(&t, &x, &xt, 11, Some((5.0, "discard".into())), 30.0);
        assert_eq!((j.diverged_at, j.reason.as_deref(), j.rows), (Some(5.0), Some("discard"), 501));
        assert_eq!(j.peak_alpha_error, 0.0, "the crossing after the discard does not count");
        let j = rule.judge(&t, &x, &xt, 11, Some((20.0, "discard".into())), 30.0);
        assert_eq!(j.diverged_at, Some(10.0));
        x[1000][1] = 0.0;
        x[2000][9] = f64::NAN;
        let j = rule.judge(&t, &x, &xt, 11, None, 30.0);
        assert_eq!((j.verdict, j.diverged_at), (Verdict::Diverged, Some(20.0)));
        assert!(j.e_final.is_nan());
        x[2000][9] = 0.0;
        let j = rule.judge(&t, &x, &xt, 11, None, 30.0);
        assert_eq!(
            (j.verdict, j.diverged_at, j.rows),
            (Verdict::Bounded, None, 3001),
            "at rest on the trim: no falling peak"
        );
        assert_eq!(
            VerdictRule::for_reference(Reference::Settle).judge(&t, &x, &xt, 11, None, 30.0).verdict,
            Verdict::Converged
        );
    }

    #[test]
    fn thresholds() {
        let rule = VerdictRule::for_reference(Reference::Trim);
        let xt = State::zeros();
        let mut x = State::zeros();
        x[1] = 0.2;
        assert_eq!(rule.threshold_crossed(&x, &xt, 11), None);
        x[1] = 0.2001;
        assert!(rule.threshold_crossed(&x, &xt, 11).unwrap().contains("alpha"));
        x[1] = f64::NAN;
        assert!(rule.threshold_crossed(&x, &xt, 11).is_some(), "a NaN state has crossed");
        x[1] = 0.0;
        x[7] = f64::INFINITY;
        assert!(rule.threshold_crossed(&x, &xt, 11).unwrap().contains("eta2 = inf is not finite"));
        assert_eq!(rule.threshold_crossed(&x, &xt, 5), None, "only the first n states count");
        x[7] = 0.0;
        x[2] = -2.5;
        assert!(rule.threshold_crossed(&x, &xt, 11).unwrap().contains("|q|"));
    }
}
