//! `sim::verdict`, the bottom of `sim`: the verdict of a closed-loop run, MODEL.md (S-10.5),
//! and the per-state scale it measures with. The native loop ([`super::closed_loop`]), the
//! tracking loop ([`super::tracking`]), `waverider verdict` (trajectories flown elsewhere,
//! [`super::scenario::Trajectory`]) and the FMU-loop tests judge with [`VerdictRule::judge`].
//! It knows no loop, no scenario and no controller.

use crate::model::{N_STATES, State};

/// Per-state scale, MODEL.md (S-10.5): the integrator's error weights (an error bound per state
/// relative to these), the verdict's and the scenarios' scaled errors.
pub const SCALE: [f64; N_STATES] = [10.0, 0.01, 0.01, 10.0, 0.01, 0.1, 1.0, 0.1, 1.0, 0.1, 1.0];

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Converged,
    Diverged,
    Bounded,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Converged => "converged",
            Verdict::Diverged => "diverged",
            Verdict::Bounded => "bounded",
        }
    }
}

/// The verdict of a closed-loop run, MODEL.md (S-10.5).
///
/// * **Diverged**: |α − α*| > `alpha_limit` or |q| > `q_limit` at a communication point
///   (α* the plant's trim), or a model-domain error inside a hold interval.
/// * **Converged**: not diverged, the run reached the horizon T, and, with w = `window`, s the
///   per-state scale [`SCALE`] (the plant FMU's state nominals) and
///   e(t) = maxᵢ |xᵢ(t) − refᵢ| / sᵢ:
///   - reference [`Reference::Trim`] (MODEL.md): ref = x*, e(T) ≤ `e_final` and the largest e
///     on [T − w, T] is below the largest e on [T − 2w, T − w);
///   - reference [`Reference::Settle`]: the motion within each window, d_late = max e on
///     [T − w, T] with ref = x(T) and d_early = max e on [T − 2w, T − w] with ref = x(T − w),
///     shrinks (ρ = d_late/d_early < 1), and the motion from T − w on, extrapolated
///     geometrically, d_late/(1 − ρ), is ≤ `e_final`.
/// * **Bounded**: neither.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct VerdictRule {
    /// |α − α*| above this is divergence [rad].
    pub alpha_limit: f64,
    /// |q| above this is divergence [rad/s].
    pub q_limit: f64,
    /// Largest scaled error at the horizon (trim) or motion still to come (settle).
    pub e_final: f64,
    /// Length w of the two comparison windows [s].
    pub window: f64,
    /// What e is measured from.
    pub reference: Reference,
}

/// The reference state the error e(t) is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Reference {
    /// The plant's trim x* (MODEL.md (S-10.5)): "converged" means back at the trim.
    Trim,
    /// The run's own motion: "converged" means settled at some equilibrium. A regulator
    /// without integral action flying an uncertain plant settles away from the plant's trim;
    /// this asks whether it settled at all. A run drifting at a constant rate moves as much in
    /// the last window as in the one before (ρ = 1) and is not converged; an exponential
    /// settling with time constant τ has ρ = e^(−w/τ).
    Settle,
}

impl Reference {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "trim" => Some(Reference::Trim),
            "settle" => Some(Reference::Settle),
            _ => None,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Reference::Trim => "trim",
            Reference::Settle => "settle",
        }
    }
}

impl VerdictRule {
    /// The rule of MODEL.md (S-10.5) for a reference.
    pub const fn for_reference(reference: Reference) -> Self {
        VerdictRule { alpha_limit: 0.2, q_limit: 2.0, e_final: 0.1, window: 5.0, reference }
    }

    /// The divergence threshold crossed at state `x` (α* = `x_trim[1]`), as the reason text.
    /// A non-finite value among the first `n` states has crossed it.
    pub fn threshold_crossed(&self, x: &State, x_trim: &State, n: usize) -> Option<String> {
        let dalpha = (x[1] - x_trim[1]).abs();
        if let Some(i) = (0..n).find(|&i| !x[i].is_finite()) {
            Some(format!("state {} = {} is not finite", crate::model::STATE_NAMES[i], x[i]))
        } else if !(dalpha <= self.alpha_limit) {
            Some(format!("threshold: |alpha - alpha*| = {dalpha:.4} rad > {} rad", self.alpha_limit))
        } else if !(x[2].abs() <= self.q_limit) {
            Some(format!("threshold: |q| = {:.4} rad/s > {} rad/s", x[2].abs(), self.q_limit))
        } else {
            None
        }
    }

    /// Judge a run: the first communication point where a threshold is crossed, or `discard`
    /// (the time of the hold interval in which the model left its domain, and why), whichever
    /// comes first, is the divergence; rows after it do not count. `states` has the plant states
    /// at `times` (its first `n` count; `x_trim` the plant's trim). The one bookkeeping that the
    /// native loop ([`super::closed_loop::simulate`]) and `waverider verdict` (trajectories
    /// flown elsewhere) share.
    pub fn judge(
        &self,
        times: &[f64],
        states: &[State],
        x_trim: &State,
        n: usize,
        discard: Option<(f64, String)>,
        duration: f64,
    ) -> Judgement {
        debug_assert_eq!(times.len(), states.len());
        let len = times.len().min(states.len());
        let mut diverged = states[..len]
            .iter()
            .enumerate()
            .find_map(|(k, x)| self.threshold_crossed(x, x_trim, n).map(|why| (times[k], why)));
        if let Some((t, why)) = discard {
            if diverged.as_ref().is_none_or(|(d, _)| t < *d) {
                diverged = Some((t, why));
            }
        }
        // The rows up to and including the divergence (at least the first, if there is one).
        let end = match &diverged {
            Some((d, _)) => times[..len].iter().take_while(|t| **t <= *d).count().max(1).min(len),
            None => len,
        };
        let (times, kept) = (&times[..end], &states[..end]);
        let verdict = self.verdict(times, kept, x_trim, n, diverged.is_some(), duration);
        let e_final = kept.last().map_or(f64::NAN, |x| scaled_error(x, x_trim, n));
        let peak_alpha_error = kept.iter().map(|x| (x[1] - x_trim[1]).abs()).fold(0.0, nan_max);
        let (diverged_at, reason) = diverged.map_or((None, None), |(t, why)| (Some(t), Some(why)));
        Judgement { verdict, diverged_at, reason, rows: end, e_final, peak_alpha_error }
    }

    /// The verdict of a run that stopped at `times.last()` with the plant states `states` (its
    /// first `n` count; `x_trim` the plant's trim), diverged or not, for the horizon `duration`.
    /// Communication points are compared with the window bounds to 1e-9 s.
    pub fn verdict(
        &self,
        times: &[f64],
        states: &[State],
        x_trim: &State,
        n: usize,
        diverged: bool,
        duration: f64,
    ) -> Verdict {
        if diverged {
            return Verdict::Diverged;
        }
        let (Some(&last_t), Some(last_x)) = (times.last(), states.last()) else {
            return Verdict::Bounded;
        };
        debug_assert_eq!(times.len(), states.len());
        if (last_t - duration).abs() > 1e-9 || times.len() != states.len() {
            return Verdict::Bounded;
        }
        let (w, eps) = (self.window, 1e-9);
        let late_start = duration - w - eps;
        let early_start = duration - 2.0 * w - eps;
        // max e over the points with t in [a, b) from `reference`; NaN for an empty window.
        let peak = |a: f64, b: f64, reference: &State| {
            let mut window = times.iter().zip(states).filter(|(t, _)| **t >= a && **t < b);
            let first = window.next().map(|(_, x)| scaled_error(x, reference, n));
            first.map_or(f64::NAN, |e0| window.fold(e0, |m, (_, x)| nan_max(m, scaled_error(x, reference, n))))
        };
        // A horizon shorter than 2w has an empty early window (NaN): never "converged".
        let converged = match self.reference {
            Reference::Trim => {
                let late = peak(late_start, f64::INFINITY, x_trim);
                let early = peak(early_start, late_start, x_trim);
                scaled_error(last_x, x_trim, n) <= self.e_final && late < early
            }
            Reference::Settle => {
                // The state at the boundary T − w: the first point of the late window.
                let Some(k) = times.iter().position(|t| *t >= late_start) else {
                    return Verdict::Bounded;
                };
                let late = peak(late_start, f64::INFINITY, last_x);
                let early = peak(early_start, times[k] + eps, &states[k]);
                // At rest over the last window (late = 0): settled.
                let rho = late / early;
                late == 0.0 || (rho < 1.0 && late / (1.0 - rho) <= self.e_final)
            }
        };
        if converged { Verdict::Converged } else { Verdict::Bounded }
    }
}

/// What [`VerdictRule::judge`] finds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Judgement {
    pub verdict: Verdict,
    pub diverged_at: Option<f64>,
    pub reason: Option<String>,
    /// Rows judged (up to and including the divergence).
    pub rows: usize,
    /// e at the last judged row, from the trim.
    pub e_final: f64,
    /// Largest |α − α*| over the judged rows [rad].
    pub peak_alpha_error: f64,
}

/// max that propagates NaN (a NaN error is never "small").
pub(crate) fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

/// e = maxᵢ |xᵢ − refᵢ| / sᵢ over the first `n` states (s the per-state scale); NaN if any
/// term is.
pub fn scaled_error(x: &State, reference: &State, n: usize) -> f64 {
    (0..n).map(|i| (x[i] - reference[i]).abs() / SCALE[i]).fold(0.0, nan_max)
}
