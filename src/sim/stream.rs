//! `sim::stream`: a run judged as its rows are produced, in memory that does not grow with the
//! horizon (issue 27; the campaign's bounded memory).
//!
//! * [`KeptRows`]: the rows [`VerdictRule::judge`] reads, kept as they come: every row of the
//!   rule's two windows before the horizon, the last row before them and the earlier one of the
//!   largest |α − α*|, up to the first threshold crossing (later rows do not count). Judging the
//!   kept rows gives the judgement of every row, bit for bit (see [`KeptRows::judge`]).
//! * [`ReferencePath`]: the reference path x_r(t_k) of a tracking run
//!   ([`super::tracking::reference_path`] is this stream over a whole trajectory, the one
//!   definition), evaluated row by row: a row waits only until the next trim of the path,
//!   [`REFERENCE_TRIM_SPACING`] later (200 rows at 5 ms).
//!
//! It knows no loop, no controller and no FMU.

use super::verdict::{Judgement, VerdictRule};
use crate::analysis::Trim;
use crate::analysis::schedule::scheduling_mach;
use crate::analysis::trim::trim_from;
use crate::model::{State, Vehicle};

/// Spacing \[s\] of the plant trims along the reference from which [`ReferencePath`]
/// interpolates x_r(t). The rate-limited reference is piecewise linear in time and the trim
/// smooth in (v, h), so linear interpolation over 1 s is exact to well below the verdict's
/// resolution (the trim's α moves by 7.2e-3 rad from Ma 7.5 / 25 km to Ma 8.5 / 27 km, about
/// 5e-5 rad per second of scenario (b)'s 155 s of shaping; tests/tracking.rs checks x_r against a
/// direct trim mid-ramp).
pub const REFERENCE_TRIM_SPACING: f64 = 1.0;

/// The earliest time whose rows the rule's windows read: T − 2w, less the rule's 1e-9 s
/// tolerance and a margin of 1e-6 s.
pub fn judged_rows_from(rule: &VerdictRule, duration: f64) -> f64 {
    duration - 2.0 * rule.window - 1e-6
}

/// The rows of one run that its judgement reads, kept as the run goes (see the module docs).
#[derive(Debug, Clone)]
pub struct KeptRows {
    rule: VerdictRule,
    x_trim: State,
    n: usize,
    keep_from: f64,
    /// Before `keep_from`: the earlier row of the largest |α − α*| and the latest row.
    peak: Option<(f64, State)>,
    before: Option<(f64, State)>,
    rows: Vec<(f64, State)>,
    crossed: bool,
}

impl KeptRows {
    /// For `rule` about `x_trim` (its first `n` states count) and the horizon `duration`.
    pub fn new(rule: VerdictRule, x_trim: State, n: usize, duration: f64) -> Self {
        let keep_from = judged_rows_from(&rule, duration);
        KeptRows { rule, x_trim, n, keep_from, peak: None, before: None, rows: Vec::new(), crossed: false }
    }

    /// The next row (times increasing). Rows after the first threshold crossing are dropped:
    /// the judgement does not count them.
    pub fn push(&mut self, t: f64, x: &State) {
        if self.crossed {
            return;
        }
        self.crossed = self.rule.threshold_crossed(x, &self.x_trim, self.n).is_some();
        if t >= self.keep_from || self.crossed {
            self.rows.push((t, *x));
            return;
        }
        if let Some(b) = self.before {
            let a = self.x_trim[1];
            // NaN is the peak from then on (nan_max); else the larger |α − α*|, the earlier on a tie.
            let larger = match self.peak {
                None => true,
                Some(p) => !p.1[1].is_nan() && !((b.1[1] - a).abs() <= (p.1[1] - a).abs()),
            };
            if larger {
                self.peak = Some(b);
            }
        }
        self.before = Some((t, *x));
    }

    /// Rows held now (at most the windows' rows plus three): what memory the run costs.
    pub fn len(&self) -> usize {
        self.rows.len() + usize::from(self.peak.is_some()) + usize::from(self.before.is_some())
    }

    /// Whether no row is kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// [`VerdictRule::judge`] of the kept rows; `discard` as there. It equals the judgement of
    /// every row pushed when a discard, if any, is at the last row pushed (a loop ends at its
    /// Discard): the first crossing is kept (and is the last row kept), the windows are kept,
    /// the end state is the last row kept, and the largest |α − α*| up to the divergence is
    /// among the kept rows.
    pub fn judge(&self, discard: Option<(f64, String)>, duration: f64) -> Judgement {
        let all: Vec<(f64, State)> =
            self.peak.into_iter().chain(self.before).chain(self.rows.iter().copied()).collect();
        let times: Vec<f64> = all.iter().map(|r| r.0).collect();
        let states: Vec<State> = all.iter().map(|r| r.1).collect();
        self.rule.judge(&times, &states, &self.x_trim, self.n, discard, duration)
    }
}

/// The reference path of a tracking run, row by row: x_r(t_k), the plant's trim at the reference
/// (v_ref, h_ref) of each row with v and h exactly the reference. Trims by continuation
/// ([`trim_from`]) from `start` (the trim at the first row's reference) at rows
/// [`REFERENCE_TRIM_SPACING`] apart and at the last row ([`Self::finish`]), a row whose
/// reference equals the previous trim's reusing it, linear in time in between. A row is handed
/// back (with its payload `T`) once the next trim of the path is known.
#[derive(Debug, Clone)]
pub struct ReferencePath<T> {
    plant: Vehicle,
    last: Trim,
    last_ref: (f64, f64),
    /// The time and x_r of the latest trim row, which is `pending[0]`.
    sample: (f64, State),
    /// The rows from the latest trim row on: (t, v_ref, h_ref, payload).
    pending: Vec<(f64, f64, f64, T)>,
    started: bool,
}

impl<T> ReferencePath<T> {
    /// The path of `plant` (owned: a stream outlives its caller's borrow) from `start`.
    pub fn new(plant: Vehicle, start: &Trim) -> Self {
        ReferencePath {
            plant,
            last: start.clone(),
            last_ref: (f64::NAN, f64::NAN),
            sample: (f64::NAN, start.x),
            pending: Vec::new(),
            started: false,
        }
    }

    /// The next row. `emit(payload, x_r)` is called for every row whose x_r is now known, in
    /// order. Err names the reference where the plant has no trim (then the path ends).
    pub fn push(
        &mut self,
        t: f64,
        v_ref: f64,
        h_ref: f64,
        payload: T,
        emit: &mut dyn FnMut(T, State),
    ) -> Result<(), String> {
        if !self.started {
            // The first row: x_r is the start trim.
            self.started = true;
            self.last_ref = (v_ref, h_ref);
            self.sample.0 = t;
            self.pending.push((t, v_ref, h_ref, payload));
            return Ok(());
        }
        self.pending.push((t, v_ref, h_ref, payload));
        if t - self.sample.0 >= REFERENCE_TRIM_SPACING - 1e-9 {
            self.trim_row(emit)?;
        }
        Ok(())
    }

    /// The end of the run: the last row is a trim row; every row left is handed back.
    pub fn finish(mut self, emit: &mut dyn FnMut(T, State)) -> Result<(), String> {
        if self.pending.len() > 1 {
            self.trim_row(emit)?;
        }
        if let Some((_, v, h, p)) = self.pending.pop() {
            let mut x = self.sample.1;
            (x[0], x[3]) = (v, h);
            emit(p, x);
        }
        Ok(())
    }

    /// The latest pending row becomes a trim row: the rows before it get x_r interpolated
    /// between the two trims.
    fn trim_row(&mut self, emit: &mut dyn FnMut(T, State)) -> Result<(), String> {
        let (tb, vb, hb, _) = self.pending[self.pending.len() - 1];
        if (vb, hb) != self.last_ref {
            let mach = scheduling_mach(vb, hb)?;
            self.last = trim_from(&self.plant, mach, hb, &self.last).map_err(|e| {
                format!("no plant trim at the reference v_ref = {vb:.3} m/s, h_ref = {hb:.1} m (t = {tb:.3} s): {e}")
            })?;
            self.last_ref = (vb, hb);
        }
        let (ta, xa) = self.sample;
        let xb = self.last.x;
        let keep = self.pending.pop().expect("the trim row");
        for (t, v, h, p) in self.pending.drain(..) {
            let w = (t - ta) / (tb - ta);
            let mut x = xa * (1.0 - w) + xb * w;
            (x[0], x[3]) = (v, h);
            emit(p, x);
        }
        self.pending.push(keep);
        self.sample = (tb, xb);
        Ok(())
    }

    /// Rows waiting for the next trim (what memory the path costs).
    pub fn pending(&self) -> usize {
        self.pending.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::verdict::Reference;

    /// A decaying oscillation about a trim, 40 s at 5 ms, with a kick that crosses the α
    /// threshold at t = 7 s in the second case (rows go on after it, as a tracking run's do).
    fn trajectory(kick: bool) -> (Vec<f64>, Vec<State>, State) {
        let mut x_trim = State::zeros();
        x_trim[0] = 2400.0;
        x_trim[1] = 0.02;
        let (mut times, mut states) = (vec![], vec![]);
        for k in 0..=8000 {
            let t = k as f64 * 0.005;
            let mut x = x_trim;
            x[0] += 10.0 * (-t / 3.0).exp() * (2.0 * t).cos();
            x[1] += 0.01 * (-t / 2.0).exp() * (3.0 * t).sin() + if kick && t >= 7.0 { 0.3 } else { 0.0 };
            times.push(t);
            states.push(x);
        }
        (times, states, x_trim)
    }

    /// The kept rows' judgement is the judgement of every row, bit for bit, for both references,
    /// with and without a threshold crossing before the windows; and the rows kept stay within
    /// the windows' rows plus three.
    #[test]
    fn kept_rows_judge_as_every_row() {
        for kick in [false, true] {
            let (times, states, x_trim) = trajectory(kick);
            for reference in [Reference::Trim, Reference::Settle] {
                let rule = VerdictRule::for_reference(reference);
                let mut kept = KeptRows::new(rule, x_trim, 11, 40.0);
                for (t, x) in times.iter().zip(&states) {
                    kept.push(*t, x);
                }
                let all = rule.judge(&times, &states, &x_trim, 11, None, 40.0);
                // Everything but the count of rows judged.
                let j = Judgement { rows: all.rows, ..kept.judge(None, 40.0) };
                assert_eq!(j, all, "kick {kick}, {reference:?}");
                assert!(kept.len() <= 2003, "{}", kept.len());
                assert_eq!(all.diverged_at.is_some(), kick);
            }
        }
    }
}
