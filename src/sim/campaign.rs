//! `sim::campaign`: one run of a Monte Carlo campaign (the Python package's
//! `waverider.campaign`), flown natively and reduced to its verdict columns as its rows are
//! produced (issue 27).
//!
//! A campaign flies the FMUs' set-up: the sampled plant from its own trim (plus the
//! perturbation), a controller as its FMU designs it with its default parameters (it does not
//! know the sample), in the Gauss-Seidel loop of `waverider.fmu.run` (the FMU engine), with the
//! `Command` FMU's stepping in the `track` scenario. [`fly`] is that loop restated on the
//! library's types, so the native engine's rows equal the FMU engine's bit for bit:
//!
//! * at each communication point t_k the controller is stepped with the hold interval h_k
//!   ([`last_step_length`], also at the last point, as the FMU loop steps it there), its output
//!   limited to [`OUTPUT_LIMITS`] (the regulator FMUs' limits; the LQI law limits itself), the
//!   row (t_k, x(t_k), v_ref, h_ref) goes to the [`RunReducer`], the loop ends at the horizon or
//!   at the rule's divergence threshold about the plant's trim, then the command advances
//!   ([`Command::advance`], the `Command` FMU's DoStep) and the plant integrates over h_k (the
//!   plant FMU's DoStep: [`Dopri5::for_plant`] from the plant's trim); a step the model cannot
//!   complete ends the run with the plant FMU's Discard message ([`step_failure`]).
//! * [`RunReducer`] keeps only the rows the verdicts read ([`KeptRows`]), and for `track` the
//!   reference path row by row ([`ReferencePath`]): its memory does not grow with the horizon.
//!   The FMU engine feeds the same reducer from its fmpy loop (the Python package's
//!   `_RunReducer`), so both engines judge with one definition.
//!
//! The verdicts: `regulate` and a `track` run without a trim along the reference, the rule with
//! the settle reference about the plant's trim (n = 11 states, as the FMU outputs them);
//! `track`, the trim rule on x(t) − x_r(t) over the plant's states (the campaign's; not
//! [`super::tracking::simulate_tracking`]'s, which also keeps the loop's own stop).

use super::closed_loop::{last_step_length, step_count};
use super::command::{Command, same_time};
use super::integrator::{Dopri5, IntegratorSettings};
use super::start::{StartError, start_state};
use super::stream::{KeptRows, ReferencePath};
use super::tracking::{LqiController, OUTPUT_LIMITS};
use super::verdict::{Judgement, Reference, VerdictRule};
use crate::analysis::{Lqr, Trim};
use crate::model::{Input, ModelError, N_STATES, Params, State, Vehicle};

/// The plant FMU's Discard message of a step the model cannot complete (the one definition: the
/// plant slave's DoStep and the native engine).
pub fn step_failure(t: f64, h: f64, e: &ModelError) -> String {
    format!("the step from t = {t} s (h = {h} s) cannot be completed, state left at t = {t} s: {e}")
}

/// The plant's trim as the FMU engine reads it from the plant FMU's calculated parameters
/// (v_trim, alpha_trim, eta*_trim and the start altitude h0): [v, α, 0, h, α, η1, 0, η2, 0, η3, 0].
pub fn trim_state(trim: &Trim, h0: f64) -> State {
    let x = &trim.x;
    State::from_column_slice(&[x[0], x[1], 0.0, h0, x[1], x[5], 0.0, x[7], 0.0, x[9], 0.0])
}

/// A campaign's controller, designed once (by its FMU's defaults) and copied for each run.
#[derive(Debug, Clone)]
pub enum CampaignController {
    /// LqrRigid / LqrFlexible: u = u* + K (x − x*), limited to [`OUTPUT_LIMITS`].
    Lqr(Box<Lqr>),
    /// LqiScheduled: follows the command's v_ref, h_ref; without a command (`regulate`) it
    /// follows `hold`, its FMU's start values of v_ref, h_ref.
    #[allow(missing_docs)] // the fields are named in the variant's doc
    Lqi { law: Box<LqiController>, hold: (f64, f64) },
}

/// The command of the `track` scenario: the `Command` FMU at its start (v0, h0 are set per run
/// from the plant's trim).
#[derive(Debug, Clone)]
pub struct TrackCommand {
    /// The command profile (the segments).
    pub profile: Vec<super::command::Segment>,
    /// The command shaping (rate limits).
    pub shaping: super::command::Shaping,
}

/// One run of a campaign: the sampled plant, its start and the loop's settings.
#[derive(Debug, Clone)]
pub struct Flight {
    /// The sampled plant's parameters.
    pub params: Params,
    /// The start trim's Mach number.
    pub mach0: f64,
    /// The start trim's altitude \[m\].
    pub h0: f64,
    /// The start perturbation (dv0 \[m/s\], dalpha0 \[rad\], dq0 \[rad/s\], dh0 \[m\], dtheta0 \[rad\]).
    pub perturbation: [f64; 5],
    /// The horizon \[s\].
    pub duration: f64,
    /// The communication step \[s\].
    pub step: f64,
}

/// Why a run has no judgement.
#[derive(Debug, Clone, PartialEq)]
pub enum FlightError {
    /// The plant has no trim at its start (the campaign's "no trim").
    NoTrim(String),
    /// Anything else (the campaign's "error"): the plant or the controller refused.
    Error(String),
}

/// What a run's row holds besides the sample: the judgement, why the tracking verdict was not
/// measured from the reference path (a track run without a trim along it), the final tracking
/// errors and the most rows held at once.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The verdict's judgement of the run.
    pub judgement: Judgement,
    /// Why the tracking verdict was not measured from the reference path, if it was not.
    pub path_error: Option<String>,
    /// Final |v − v_ref| and |h − h_ref| (track).
    pub errors: Option<(f64, f64)>,
    /// The most rows held at once.
    pub kept_rows: usize,
}

/// A run's rows reduced to its verdicts as they come (see the module docs).
#[derive(Debug, Clone)]
pub struct RunReducer {
    duration: f64,
    settle: KeptRows,
    /// `track`: the reference path (payload: t, x) and the trim rule on x − x_r.
    path: Option<(ReferencePath<(f64, State)>, KeptRows)>,
    path_error: Option<String>,
    last: Option<(State, f64, f64)>,
    track: bool,
    kept_rows: usize,
}

impl RunReducer {
    /// `x_trim`: the plant's trim ([`trim_state`]). For `track`, `path`: the plant and its trim
    /// at the first row's reference (the start trim), from which the reference path starts.
    pub fn new(x_trim: State, duration: f64, path: Option<(Vehicle, &Trim)>) -> Self {
        let track = path.is_some();
        let path = path.map(|(plant, start)| {
            let n = plant.n_states();
            let kept = KeptRows::new(VerdictRule::for_reference(Reference::Trim), State::zeros(), n, duration);
            (ReferencePath::new(plant, start), kept)
        });
        RunReducer {
            duration,
            settle: KeptRows::new(VerdictRule::for_reference(Reference::Settle), x_trim, N_STATES, duration),
            path,
            path_error: None,
            last: None,
            track,
            kept_rows: 0,
        }
    }

    /// The next row: time, the plant's 11 states and (track) the references applied with it.
    pub fn push(&mut self, t: f64, x: &State, v_ref: f64, h_ref: f64) {
        self.settle.push(t, x);
        self.last = Some((*x, v_ref, h_ref));
        if let Some((path, kept)) = &mut self.path {
            let r = path.push(t, v_ref, h_ref, (t, *x), &mut |(t, x), x_r| kept.push(t, &(x - x_r)));
            self.kept_rows = self.kept_rows.max(self.settle.len() + kept.len() + path.pending());
            if let Err(e) = r {
                self.path_error = Some(e);
                self.path = None;
            }
        } else {
            self.kept_rows = self.kept_rows.max(self.settle.len());
        }
    }

    /// The judgement of the run; `discard`: the plant's Discard (its time, the start of the hold
    /// interval, and message), if the run ended at one.
    pub fn finish(mut self, discard: Option<(f64, String)>) -> Outcome {
        let mut judgement = None;
        if let Some((path, mut kept)) = self.path.take() {
            match path.finish(&mut |(t, x), x_r| kept.push(t, &(x - x_r))) {
                Ok(()) => judgement = Some(kept.judge(discard.clone(), self.duration)),
                Err(e) => self.path_error = Some(e),
            }
        }
        let judgement = judgement.unwrap_or_else(|| self.settle.judge(discard, self.duration));
        let errors = self.last.filter(|_| self.track).map(|(x, v, h)| ((x[0] - v).abs(), (x[3] - h).abs()));
        Outcome { judgement, path_error: self.path_error, errors, kept_rows: self.kept_rows }
    }
}

/// Fly one run (see the module docs): `controller` as designed (copied for the run), `command`
/// for the `track` scenario.
pub fn fly(
    flight: &Flight,
    controller: &CampaignController,
    command: Option<&TrackCommand>,
) -> Result<Outcome, FlightError> {
    let plant = Vehicle::new(flight.params.clone()).map_err(|e| FlightError::Error(e.to_string()))?;
    let (mut x, trim) =
        start_state(&plant, flight.mach0, flight.h0, true, &flight.perturbation).map_err(|e| match e {
            StartError::Trim(_) => FlightError::NoTrim(e.to_string()),
            StartError::Model(_) => FlightError::Error(e.to_string()),
        })?;
    let trim = trim.map_err(|e| FlightError::NoTrim(StartError::Trim(e).to_string()))?;
    let x_trim = trim_state(&trim, flight.h0);
    let mut integ = Dopri5::for_plant(IntegratorSettings::default(), &plant, &trim.x, &trim.u);
    let mut cmd = match command {
        Some(c) => Some(
            Command::new(c.profile.clone(), c.shaping, trim.x[0], flight.h0)
                .map_err(|e| FlightError::Error(format!("command: {e}")))?,
        ),
        None => None,
    };
    let start_cmd = cmd.clone();
    let mut ctrl = controller.clone();
    let mut reducer = RunReducer::new(x_trim, flight.duration, command.map(|_| (plant.clone(), &trim)));
    let rule = VerdictRule::for_reference(Reference::Trim);
    let (duration, step) = (flight.duration, flight.step);
    let n = step_count(duration, step);
    let mut discard = None;
    let l = OUTPUT_LIMITS;
    for k in 0..=n {
        let t = if k == n { duration } else { k as f64 * step };
        let h = last_step_length(duration, step, t, k + 1 == n);
        let (v_ref, h_ref) = cmd.as_ref().map_or((f64::NAN, f64::NAN), Command::output);
        let u = match &mut ctrl {
            CampaignController::Lqr(lqr) => {
                let u = lqr.control(&x);
                Input::new(u[0].clamp(l[0], l[1]), u[1].clamp(l[2], l[3]))
            }
            CampaignController::Lqi { law, hold } => {
                let (vr, hr) = if cmd.is_some() { (v_ref, h_ref) } else { *hold };
                law.try_step(&x, vr, hr, h).map_err(FlightError::Error)?
            }
        };
        reducer.push(t, &x, v_ref, h_ref);
        if k == n || rule.threshold_crossed(&x, &x_trim, N_STATES).is_some() {
            break;
        }
        if let (Some(c), Some(start)) = (cmd.as_mut(), start_cmd.as_ref()) {
            // The Command FMU's DoStep(t, h).
            if !same_time(c.time(), t) {
                *c = start.clone();
                c.advance_to(t);
            }
            c.advance(h);
        }
        if let Err(e) = integ.integrate(&plant, &mut x, &u, h) {
            discard = Some((t, step_failure(t, h, &e)));
            break;
        }
    }
    Ok(reducer.finish(discard))
}
