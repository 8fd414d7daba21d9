//! The trimmable envelope over Mach × altitude (issue 11): at each grid point the trim or the
//! cause of no trim, and for a trim φ*, δe*, α*, η*, the short-period root, the aeroelastic
//! modes, the thrust margin and whether the LQR design exists.
//!
//! **Continuation.** Each Mach column is followed from its highest altitude (lowest dynamic
//! pressure) downward, as MODEL.md (S-10.1) follows its no-trim example: the first trim of a
//! column comes from the full [`trim`] (the rigid trim plus the coupling continuation), every
//! point below from the last trimmed point by [`trim_from`] in altitude steps (a failed step
//! halved up to 6 times). Where the branch ends, the first point below also gets the full solve;
//! a point is "no trim" when both fail, and the points further below are past the end of the
//! branch: no trim, with its cause (they are not solved again).
//! A no-trim point between trimmed neighbours (Mach or altitude) is retried by continuation from
//! those neighbours: if that succeeds the point is trimmed (with a note), else the note says why.
//! Columns run in parallel ([`crate::parallel::map`]).
//!
//! **Causes** (`cause`): the surface whose shock detaches along the branch (`"<surface> shock
//! detaches"`), `"thermal choking"` (the trim needs a fuel ratio at or beyond the combustor's
//! choking onset, or the solve does not converge and, with φ at the choking onset and α, δe
//! balancing lift and moment by the trim's damped Newton, the thrust is below the drag),
//! `"phi outside the controller limits"` / `"delta_e outside the controller limits"` (a trim
//! exists, with an input outside the limits), `"model error at the trim"` (the model fails at
//! the trim state when the rule evaluates it), or `"no convergence"`. For a trim the first,
//! choking and the limits are the flyability rule [`super::schedule::flyability`], the one
//! definition the gain schedule uses too. The full
//! solver message is in `detail`. A no-trim point with trimmed neighbours on both sides (in Mach
//! or in altitude) gets a `note` that says so and why: the continuation from each neighbour and
//! the direct solve fail, with their messages.
//!
//! **Per trimmed point**: `short_period` is the largest real part among the short-period roots
//! (the unstable one of this model), `aeroelastic` the frequency ω_n and damping ζ of each
//! aeroelastic mode (MODEL.md (S-10.3)), `thrust_margin` = φ at choking onset − φ* at the trim
//! state ([`choking_onset`], bisection to 1e-6) with `thrust_margin_status` saying what it is:
//! `"margin"` (> 0), `"already choked"` (the trim sits past the onset, which is searched below
//! φ*: the margin is ≤ 0 and says by how much; such a trim is not flyable), `"no choking up to
//! phi = 10"` ([`PHI_SEARCH_MAX`]; no margin) or `"evaluation error: ..."` (the model failed
//! during the search; no margin). The CSV has the margin only (an empty cell for the last two);
//! the JSON has both. `lqr` is whether the paper's LQR design (MODEL.md (S-10.4) weights) exists there: a stabilizing
//! CARE solution with the residual of [`super::lqr::CARE_TOL`].
//!
//! No I/O: the CLI writes the CSV, the JSON and the maps.

use super::lqr::{Weights, gain};
use super::modes::classify;
use super::schedule::{THERMAL_CHOKING, flyability};
use super::trim::{Trim, TrimError, damped_newton, linearize, trim, trim_from};
use crate::model::{Input, ModelError, Params, State, Vehicle};
use nalgebra::DVector;
use serde::Serialize;

/// Upper end of the fuel-ratio search for the choking onset.
pub const PHI_SEARCH_MAX: f64 = 10.0;

/// The default grid of the envelope and the LPV model as (Mach min, max, step, altitude min, max,
/// step \[m\]): Ma 6–10 in steps of 0.25 × 20–34 km in steps of 500 m (493 points). The one
/// definition behind `waverider envelope`/`lpv` without `--mach`/`--altitude`, their help, and
/// Python's `waverider.envelope`/`lpv` defaults (`waverider.DEFAULTS["grid"]`).
pub const ENVELOPE_GRID: [f64; 6] = [6.0, 10.0, 0.25, 20000.0, 34000.0, 500.0];

/// The default grid's Mach (`axis` 0) or altitude (1) range as the CLI writes it, `A:B:STEP`.
pub fn envelope_grid_text(axis: usize) -> String {
    let g = &ENVELOPE_GRID[3 * axis..3 * axis + 3];
    format!("{}:{}:{}", g[0], g[1], g[2])
}

/// One aeroelastic mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Aeroelastic {
    /// ω_n [rad/s].
    pub frequency: f64,
    /// Damping ratio of the mode \[1\].
    pub damping: f64,
}

/// One grid point of the envelope (DESIGN.md "Envelope" field names).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Point {
    /// Flight Mach number of the point \[1\].
    pub mach: f64,
    /// Geometric altitude of the point \[m\].
    pub altitude: f64,
    /// A trim exists with its input inside the controller limits.
    pub trim: bool,
    /// Why not (None with a trim).
    pub cause: Option<String>,
    /// The solver's message for a no-trim point.
    pub detail: Option<String>,
    /// The trim state (5 or 11 values) and input, also where the input is outside the limits.
    pub x: Option<Vec<f64>>,
    /// Trim input [phi, delta_e] (phi \[1\], delta_e \[rad\]); None where no trim was found.
    pub u: Option<[f64; 2]>,
    /// The largest real part among the short-period roots [1/s]; None without a trim.
    pub short_period: Option<f64>,
    /// The aeroelastic modes at the trim (empty for the rigid model or without a trim).
    pub aeroelastic: Vec<Aeroelastic>,
    /// φ at the choking onset − φ* at the trim state ([`ChokingOnset::margin`]): > 0 the margin
    /// left, ≤ 0 already choked (the onset lies below φ*), None where the onset is unknown.
    pub thrust_margin: Option<f64>,
    /// What `thrust_margin` is ([`ChokingOnset::status`]): "margin", "already choked", "no
    /// choking up to phi = 10" or "evaluation error: ..." (None without a trim state).
    pub thrust_margin_status: Option<String>,
    /// Whether the LQR design (MODEL.md (S-10.4) weights) succeeded at the trim.
    pub lqr: bool,
    /// How the trim was found: "continuation" (from the point above) or "direct".
    pub method: Option<&'static str>,
    /// For a no-trim point between trimmed neighbours: why.
    pub note: Option<String>,
}

/// The envelope over a grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Envelope {
    /// The grid's Mach numbers, ascending \[1\].
    pub mach: Vec<f64>,
    /// The grid's altitudes, ascending \[m\].
    pub altitude: Vec<f64>,
    /// The model mapped: "rigid" or "flexible".
    pub model: &'static str,
    /// Row-major: Mach index i, altitude index j at i · n_alt + j.
    pub points: Vec<Point>,
}

/// What to compute besides trim, linearization and modes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Controller limits [φ_min, φ_max, δe_min, δe_max] a trim input must lie within.
    pub limits: [f64; 4],
    /// Design the LQR at each trimmed point (`lqr`); false leaves `lqr` false.
    pub lqr: bool,
    /// The LQR weights.
    pub weights: Weights,
}

/// The cause of a failed trim, by the error's kind (no catch-all, no reading of the text): a
/// model limit the trim meets, directly ([`TrimError::Model`]) or as the `limit` that ended the
/// solver's [`TrimError::NoTrim`] (both by [`limit_cause`]), or "no convergence" for a
/// `NoTrim` without a limit (the solver did not converge). A point outside the model's inputs
/// (the atmosphere, an invalid Mach number, a parameter) is not a cause of "no trim" but bad
/// input: it is returned as the error.
fn cause_of(e: &TrimError) -> Result<String, TrimError> {
    match e.limit() {
        None => Ok(NO_CONVERGENCE.into()),
        Some(m) => limit_cause(m).ok_or_else(|| e.clone()),
    }
}

/// The cause of a model error met by the trim: the surface whose shock detaches, a subsonic
/// upstream flow, an expansion to vacuum, no supersonic area-rule root, a non-finite quantity,
/// or the model's own iteration not converging. None for an input-type error (outside the
/// atmosphere, an invalid input, a parameter), which is no cause of "no trim".
fn limit_cause(m: &ModelError) -> Option<String> {
    use crate::model::ModelError as M;
    Some(match m {
        M::DetachedShock { surface, .. } => format!("{surface} shock detaches"),
        M::SubsonicShock { surface, .. } => format!("{surface}: subsonic upstream flow"),
        M::ExpansionToVacuum { surface, .. } => format!("{surface} flow expands to vacuum"),
        M::NoSupersonicRoot { surface, .. } => format!("{surface}: no supersonic area-rule solution"),
        M::NoConvergence { .. } => NO_CONVERGENCE.into(),
        M::NonFinite { quantity, .. } => format!("{quantity} is not finite"),
        M::OutsideAtmosphere { .. }
        | M::InvalidInput { .. }
        | M::UnknownParameter { .. }
        | M::InvalidParameter { .. } => {
            return None;
        }
    })
}

const NO_CONVERGENCE: &str = "no convergence";

/// Where the combustor's thermal choking sets in, with the rest of a trim (x, δe) held.
#[derive(Debug, Clone, PartialEq)]
pub enum ChokingOnset {
    /// Not choked at φ*, choked from this φ on (> φ*): the thrust margin is φ − φ* > 0.
    Above(f64),
    /// Already choked at φ*: the onset lies at this φ ≤ φ* (found below it), so the margin
    /// φ − φ* ≤ 0 says how far past the onset the trim sits.
    AlreadyChoked(f64),
    /// Not choked anywhere in [φ*, the search's end] (this end, [`PHI_SEARCH_MAX`]): no margin.
    NotUpTo(f64),
    /// The model failed to evaluate during the search (the message): the onset is unknown.
    Error(String),
}

impl ChokingOnset {
    /// The thrust margin φ_onset − φ* (None when the onset is not known).
    pub fn margin(&self, phi: f64) -> Option<f64> {
        match self {
            ChokingOnset::Above(c) | ChokingOnset::AlreadyChoked(c) => Some(c - phi),
            ChokingOnset::NotUpTo(_) | ChokingOnset::Error(_) => None,
        }
    }

    /// The `thrust_margin_status` of an envelope point.
    pub fn status(&self) -> String {
        match self {
            ChokingOnset::Above(_) => "margin".into(),
            ChokingOnset::AlreadyChoked(_) => "already choked".into(),
            ChokingOnset::NotUpTo(m) => format!("no choking up to phi = {m}"),
            ChokingOnset::Error(e) => format!("evaluation error: {e}"),
        }
    }
}

/// φ at the combustor's choking onset with the rest of the trim held, searched up to
/// [`PHI_SEARCH_MAX`] ([`choking_onset_upto`]).
pub fn choking_onset(veh: &Vehicle, x: &State, u: &Input) -> ChokingOnset {
    choking_onset_upto(veh, x, u, PHI_SEARCH_MAX)
}

/// φ at the choking onset (bisection to 1e-6) with x and δe = u\[1\] held: above φ* = u\[0\] up to
/// `phi_max` if the trim is not choked, else below φ* (down to 0, where no heat is added and
/// the flow cannot choke).
pub fn choking_onset_upto(veh: &Vehicle, x: &State, u: &Input, phi_max: f64) -> ChokingOnset {
    let choked = |phi: f64| {
        veh.evaluate(x, &Input::new(phi, u[1])).map(|(_, i)| i.choked).map_err(|e| format!("at phi = {phi}: {e}"))
    };
    let bisect = |mut lo: f64, mut hi: f64| -> Result<f64, String> {
        while hi - lo > 1e-6 {
            let mid = 0.5 * (lo + hi);
            if choked(mid)? {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Ok(hi)
    };
    let found = (|| {
        if choked(u[0])? {
            return bisect(0.0, u[0]).map(ChokingOnset::AlreadyChoked);
        }
        if !choked(phi_max)? {
            return Ok(ChokingOnset::NotUpTo(phi_max));
        }
        bisect(u[0], phi_max).map(ChokingOnset::Above)
    })();
    found.unwrap_or_else(ChokingOnset::Error)
}

/// For a point where the trim solve does not converge: does the combustor choke before its
/// thrust balances the drag? With φ held at the choking onset (the most thrust the engine
/// gives), α and δe are solved for α̇ = q̇ = 0 in level flight at v = Ma·a(h) (the trim's
/// [`damped_newton`], the η of `hint`, the column's last trim, else 0); if then v̇ < 0, no φ
/// trims the speed equation and the cause is thermal choking. Returns the explanation (None: not
/// choking, v̇ ≥ 0), or why the diagnosis could not be made (the caller appends it to the detail).
fn choking_diagnosis(veh: &Vehicle, mach: f64, altitude: f64, hint: Option<&Trim>) -> Result<Option<String>, String> {
    let a = crate::model::atmosphere::us76(altitude).map_err(|e| e.to_string())?.a;
    let base = hint.map_or_else(State::zeros, |t| t.x);
    let start = hint.map_or((0.02, 0.3), |t| (t.x[1], t.u[1]));
    let eval = |alpha: f64, de: f64| -> Result<(State, f64), ModelError> {
        let mut x = base;
        (x[0], x[1], x[2], x[3], x[4]) = (mach * a, alpha, 0.0, altitude, alpha);
        let phi_c = match choking_onset(veh, &x, &Input::new(0.0, de)) {
            ChokingOnset::Above(c) | ChokingOnset::AlreadyChoked(c) => c,
            other => {
                return Err(ModelError::NoConvergence {
                    equation: "choking onset",
                    what: "bisection",
                    detail: other.status(),
                });
            }
        };
        Ok((veh.rhs(&x, &Input::new(phi_c, de))?, phi_c))
    };
    // α̇ = q̇ = 0 in (α, δe), by the trim's damped Newton.
    let residual = |z: &[f64]| eval(z[0], z[1]).map(|(f, _)| DVector::from_vec(vec![f[1], f[2]]));
    let (z, _, _) = damped_newton(&residual, vec![start.0, start.1], DIAGNOSIS_TOL)
        .map_err(|e| format!("alpha, delta_e balancing lift and moment at the choking onset: {e}"))?;
    let (alpha, de) = (z[0], z[1]);
    let (f, phi_c) = eval(alpha, de).map_err(|e| format!("at alpha = {alpha:.4}, delta_e = {de:.4}: {e}"))?;
    Ok((f[0] < 0.0).then(|| {
        format!(
            "thermal choking: with phi at the choking onset ({phi_c:.4}) and alpha = {alpha:.4}, delta_e = {de:.4} balancing lift and moment, dv/dt = {:.3} m/s^2 < 0: the most thrust the combustor gives cannot balance the drag",
            f[0]
        )
    }))
}

/// Largest |α̇|, |q̇| [1/s, 1/s²] the choking diagnosis accepts as balanced (the bisected onset
/// φ_c, to 1e-6, makes the residual step-like below about this).
const DIAGNOSIS_TOL: f64 = 1e-8;

fn analyse(veh: &Vehicle, t: &Trim, method: &'static str, opt: &Options) -> Point {
    let n = veh.n_states();
    let (phi, de) = (t.u[0], t.u[1]);
    let onset = choking_onset(veh, &t.x, &t.u);
    let cause = flyability(veh, t, &opt.limits).err().map(|u| u.cause.to_string());
    let mut p = Point {
        mach: t.mach,
        altitude: t.altitude,
        trim: cause.is_none(),
        cause,
        detail: None,
        x: Some(t.x.as_slice()[..n].to_vec()),
        u: Some([phi, de]),
        short_period: None,
        aeroelastic: vec![],
        thrust_margin: onset.margin(phi),
        thrust_margin_status: Some(onset.status()),
        lqr: false,
        method: Some(method),
        note: None,
    };
    let Ok((a, b)) = linearize(veh, &t.x, &t.u) else {
        p.detail = Some("the linearization leaves the model's domain".into());
        return p;
    };
    if let Some(modes) = classify(&a) {
        p.short_period = modes.iter().filter(|m| m.mode == "short period").map(|m| m.re).reduce(f64::max);
        p.aeroelastic = modes
            .iter()
            .filter(|m| m.mode.ends_with("aeroelastic"))
            .map(|m| Aeroelastic { frequency: m.frequency, damping: m.damping })
            .collect();
    }
    if opt.lqr {
        p.lqr = gain(&a, &b, &opt.weights.q_diag(n), &opt.weights.r_diag(), "default").is_ok();
    }
    p
}

fn no_trim(mach: f64, altitude: f64, e: &TrimError, cause: String) -> Point {
    Point {
        mach,
        altitude,
        trim: false,
        cause: Some(cause),
        detail: Some(e.to_string()),
        x: None,
        u: None,
        short_period: None,
        aeroelastic: vec![],
        thrust_margin: None,
        thrust_margin_status: None,
        lqr: false,
        method: None,
        note: None,
    }
}

/// Sub-steps of the altitude continuation: a failed step is halved down to 1/2^this of the
/// grid step before the branch is declared ended.
const MAX_HALVINGS: u32 = 6;

/// Continue the trim `from` (same Mach) to `altitude`, halving a failed step (in altitude) up to
/// [`MAX_HALVINGS`] times. Err: the first failure that could not be bridged, with the altitude
/// the branch was last trimmed at.
fn continue_to(veh: &Vehicle, from: &Trim, altitude: f64) -> Result<Trim, (f64, TrimError)> {
    let mut cur = from.clone();
    let full = altitude - from.altitude;
    let mut dh = full;
    let min = full.abs() / f64::from(1u32 << MAX_HALVINGS);
    while (altitude - cur.altitude).abs() > 1e-9 {
        let target = if (altitude - cur.altitude).abs() <= dh.abs() { altitude } else { cur.altitude + dh };
        match trim_from(veh, cur.mach, target, &cur) {
            Ok(t) => {
                cur = t;
                dh = (dh * 2.0).abs().min(full.abs()) * full.signum();
            }
            Err(e) => {
                if dh.abs() * 0.5 < min * 0.999 {
                    return Err((cur.altitude, e));
                }
                dh *= 0.5;
            }
        }
    }
    Ok(cur)
}

/// One Mach column, from the highest altitude down: the direct solve until a first trim, then
/// the branch continued in altitude ([`continue_to`]). Where the branch ends, the first point
/// below also gets the direct solve (which may find a trim the continuation does not reach); if
/// that fails too, the points further below are past the end of the branch and share its cause.
fn column(veh: &Vehicle, mach: f64, altitudes: &[f64], opt: &Options) -> Result<Vec<Point>, TrimError> {
    let model = if veh.n_states() == 5 { "rigid" } else { "flexible" };
    let mut out: Vec<Option<Point>> = vec![None; altitudes.len()];
    let mut last: Option<Trim> = None;
    // The point where the branch ended (cause, message), once it has.
    let mut ended: Option<(String, String)> = None;
    for j in (0..altitudes.len()).rev() {
        let h = altitudes[j];
        if let Some((cause, detail)) = &ended {
            let blank = TrimError::NoTrim { mach, altitude: h, model, reason: String::new(), limit: None };
            let mut p = no_trim(mach, h, &blank, cause.clone());
            p.detail = Some(format!("below the end of the trim branch: {detail}"));
            out[j] = Some(p);
            continue;
        }
        let found = match &last {
            None => match trim(veh, mach, h) {
                Ok(t) => Ok((t, "direct")),
                Err(e) => {
                    let c = cause_of(&e)?;
                    Err((e, c))
                }
            },
            Some(from) => match continue_to(veh, from, h) {
                Ok(t) => Ok((t, "continuation")),
                Err((h_end, e)) => {
                    let end = TrimError::NoTrim {
                        mach,
                        altitude: h,
                        model,
                        reason: format!(
                            "the trim branch continued down from h = {} m ends below h = {h_end} m: {e}",
                            from.altitude
                        ),
                        limit: e.limit().cloned().map(Box::new),
                    };
                    match trim(veh, mach, h) {
                        Ok(t) => Ok((t, "direct")),
                        Err(direct) => {
                            // The continuation stalls at the branch's end; the direct solve names
                            // the domain limit the branch meets, if it does. The point's limit is
                            // the one whose cause is taken.
                            let (cause, limit) = [(cause_of(&direct)?, &direct), (cause_of(&end)?, &end)]
                                .into_iter()
                                .find(|(c, _)| c != NO_CONVERGENCE)
                                .map_or_else(
                                    || (NO_CONVERGENCE.into(), None),
                                    |(c, e)| (c, e.limit().cloned().map(Box::new)),
                                );
                            let e = TrimError::NoTrim {
                                mach,
                                altitude: h,
                                model,
                                reason: format!("{end}; the direct solve: {direct}"),
                                limit,
                            };
                            ended = Some((cause.clone(), e.to_string()));
                            Err((e, cause))
                        }
                    }
                }
            },
        };
        out[j] = Some(match found {
            Ok((t, method)) => {
                let p = analyse(veh, &t, method, opt);
                last = Some(t);
                p
            }
            Err((e, cause)) => {
                let mut p = no_trim(mach, h, &e, cause);
                if p.cause.as_deref() == Some(NO_CONVERGENCE) {
                    match choking_diagnosis(veh, mach, h, last.as_ref()) {
                        Ok(Some(why)) => {
                            p.cause = Some(THERMAL_CHOKING.into());
                            p.detail = Some(format!("{e}; {why}"));
                            if let Some(end) = ended.as_mut() {
                                end.0 = THERMAL_CHOKING.into();
                            }
                        }
                        Ok(None) => {}
                        Err(why) => p.detail = Some(format!("{e}; choking diagnosis not made: {why}")),
                    }
                }
                p
            }
        });
    }
    Ok(out.into_iter().map(|p| p.expect("every altitude visited")).collect())
}

/// The envelope of the vehicle (rigid if `modes = 0`) over `machs` × `altitudes`.
pub fn envelope(params: &Params, machs: &[f64], altitudes: &[f64], opt: &Options) -> Result<Envelope, String> {
    let veh = Vehicle::new(params.clone()).map_err(|e| e.to_string())?;
    if machs.is_empty() || altitudes.is_empty() {
        return Err("the envelope grid is empty".into());
    }
    let cols = crate::parallel::map(machs, |&m| column(&veh, m, altitudes, opt));
    let cols = cols.into_iter().collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    let mut points: Vec<Point> = cols.into_iter().flatten().collect();
    explain_gaps(&veh, machs, altitudes, opt, &mut points);
    Ok(Envelope {
        mach: machs.to_vec(),
        altitude: altitudes.to_vec(),
        model: if veh.n_states() == 5 { "rigid" } else { "flexible" },
        points,
    })
}

/// A no-trim point between two trimmed neighbours (Mach or altitude): try the continuation from
/// each neighbour and say what it gives.
fn explain_gaps(veh: &Vehicle, machs: &[f64], altitudes: &[f64], opt: &Options, points: &mut [Point]) {
    let nh = altitudes.len();
    let idx = |i: usize, j: usize| i * nh + j;
    let trimmed = |p: &Point| p.x.is_some();
    let mut notes = vec![];
    let mut found = vec![];
    for i in 0..machs.len() {
        for j in 0..nh {
            let p = &points[idx(i, j)];
            if trimmed(p) {
                continue;
            }
            let pairs = [
                (i > 0 && i + 1 < machs.len()).then(|| (idx(i - 1, j), idx(i + 1, j), "Mach")),
                (j > 0 && j + 1 < nh).then(|| (idx(i, j - 1), idx(i, j + 1), "altitude")),
            ];
            for (a, b, axis) in pairs.into_iter().flatten() {
                if !(trimmed(&points[a]) && trimmed(&points[b])) {
                    continue;
                }
                let mut why = vec![];
                let mut trimmed_here = None;
                for k in [a, b] {
                    let n = &points[k];
                    let t = trim_point(n);
                    let msg = match trim_from(veh, p.mach, p.altitude, &t) {
                        Ok(t) => {
                            trimmed_here.get_or_insert(t);
                            "succeeds".to_string()
                        }
                        Err(e) => e.to_string(),
                    };
                    why.push(format!("from Ma {} / {} m: {msg}", n.mach, n.altitude));
                }
                if let Some(t) = trimmed_here {
                    // The trim exists: the neighbour's branch reaches it across the grid.
                    let mut q = analyse(veh, &t, "continuation", opt);
                    q.note = Some(format!(
                        "trimmed by continuation in {axis} from a neighbour, after the column's solve failed ({})",
                        p.detail.as_deref().unwrap_or("no trim")
                    ));
                    found.push((idx(i, j), q));
                    break;
                }
                notes.push((
                    idx(i, j),
                    format!(
                        "no trim between trimmed neighbours in {axis}: {}; continuation {}",
                        p.detail.as_deref().unwrap_or("no trim"),
                        why.join("; ")
                    ),
                ));
                break;
            }
        }
    }
    for (k, note) in notes {
        points[k].note = Some(note);
    }
    for (k, q) in found {
        points[k] = q;
    }
}

/// The trim of an envelope point with a trim state (rebuilt from its x and u).
fn trim_point(p: &Point) -> Trim {
    let x_v = p.x.as_ref().expect("trimmed");
    let mut x = State::zeros();
    x.as_mut_slice()[..x_v.len()].copy_from_slice(x_v);
    let u = p.u.expect("trimmed");
    Trim {
        mach: p.mach,
        altitude: p.altitude,
        x,
        u: Input::new(u[0], u[1]),
        residual: vec![],
        residual_max: 0.0,
        iterations: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::tracking::OUTPUT_LIMITS;

    fn opt() -> Options {
        Options { limits: OUTPUT_LIMITS, lqr: false, weights: Weights::default() }
    }

    /// The choking onset's four outcomes at the rigid Ma 8 / 26 km trim, where MODEL.md (S-7.5)
    /// puts the onset at φ = 0.8606: a margin above φ*; the same onset found from below for a
    /// trim input past it (a negative margin, "already choked", not 0); no onset within a
    /// search that ends below it (no margin, not "0"); and an evaluation error (the elevator's
    /// shock detaches at δe = 1.5), which is not "never chokes".
    #[test]
    fn choking_onset_outcomes() {
        let veh = Vehicle::new(Params::rigid()).unwrap();
        let t = trim(&veh, 8.0, 26000.0).unwrap();
        let phi = t.u[0];
        let ChokingOnset::Above(c) = choking_onset(&veh, &t.x, &t.u) else { panic!("not choked at the trim") };
        assert!((c - 0.8606).abs() <= 5e-5, "{c}");
        assert_eq!(choking_onset(&veh, &t.x, &t.u).margin(phi), Some(c - phi));
        let past = Input::new(0.95, t.u[1]);
        let o = choking_onset(&veh, &t.x, &past);
        let ChokingOnset::AlreadyChoked(c2) = o else { panic!("{o:?}") };
        assert!((c2 - c).abs() <= 2e-6, "{c2} vs {c}");
        assert!((o.margin(0.95).unwrap() - (c - 0.95)).abs() <= 2e-6 && o.margin(0.95).unwrap() < -0.08);
        assert_eq!(o.status(), "already choked");
        let short = choking_onset_upto(&veh, &t.x, &t.u, 0.5);
        assert_eq!(short, ChokingOnset::NotUpTo(0.5));
        assert_eq!((short.margin(phi), short.status().as_str()), (None, "no choking up to phi = 0.5"));
        let bad = choking_onset(&veh, &t.x, &Input::new(phi, 1.5));
        let ChokingOnset::Error(e) = &bad else { panic!("{bad:?}") };
        assert!(e.contains("shock detaches"), "{e}");
        assert!(bad.margin(phi).is_none() && bad.status().starts_with("evaluation error: at phi = "));
        // An envelope point of a trim past the onset: not flyable (thermal choking), with the
        // negative margin and its status.
        let mut choked = t.clone();
        choked.u[0] = 0.95;
        let p = analyse(&veh, &choked, "direct", &opt());
        assert!(!p.trim && p.cause.as_deref() == Some(THERMAL_CHOKING));
        assert_eq!(p.thrust_margin_status.as_deref(), Some("already choked"));
        assert!(p.thrust_margin.unwrap() < -0.08);
        let q = analyse(&veh, &t, "direct", &opt());
        assert!(q.trim && q.thrust_margin_status.as_deref() == Some("margin") && q.thrust_margin == Some(c - phi));
    }

    /// The flyability rule, one definition for the schedule and the envelope, in its order:
    /// choked, then φ, then δe outside the limits.
    #[test]
    fn flyability_rule() {
        let veh = Vehicle::new(Params::rigid()).unwrap();
        let t = trim(&veh, 8.0, 26000.0).unwrap();
        assert_eq!(flyability(&veh, &t, &OUTPUT_LIMITS), Ok(()));
        let mut choked = t.clone();
        choked.u[0] = 0.95;
        assert_eq!(flyability(&veh, &choked, &[0.0, 0.5, -0.5, 0.0]).unwrap_err().cause, THERMAL_CHOKING);
        let e = flyability(&veh, &t, &[0.0, t.u[0] - 0.01, -0.5, 0.0]).unwrap_err();
        assert_eq!(e.cause, "phi outside the controller limits");
        assert!(e.detail.contains("outside the controller limits"), "{}", e.detail);
        let e = flyability(&veh, &t, &[0.0, 2.0, -0.5, t.u[1] - 0.01]).unwrap_err();
        assert_eq!(e.cause, "delta_e outside the controller limits");
    }

    /// The gap note, both ways. (1) On a real column (flexible Ma 8, 26–27 km) whose middle
    /// point is blanked as if its column's solve had failed, the retry by continuation from its
    /// trimmed neighbours trims it (the same trim) and says so. (2) A constructed column: the
    /// point Ma 8.2147 / 22 700 m of MODEL.md (S-10.1)'s no-trim example (below the branch's
    /// end, between 22 775 and 22 800 m) placed between two trimmed neighbours (22 800 m and
    /// 22 984 m): the continuation from each fails and the note says why, with both messages.
    #[test]
    fn gaps_between_trimmed_neighbours_are_explained() {
        let veh = Vehicle::new(Params::default()).unwrap();
        let alts = [26000.0, 26500.0, 27000.0];
        let env = envelope(&Params::default(), &[8.0], &alts, &opt()).unwrap();
        let mut pts = env.points.clone();
        let orig = pts[1].x.clone().unwrap();
        let fail = TrimError::NoTrim {
            mach: 8.0,
            altitude: 26500.0,
            model: "flexible",
            reason: "blanked".into(),
            limit: None,
        };
        pts[1] = no_trim(8.0, 26500.0, &fail, NO_CONVERGENCE.into());
        explain_gaps(&veh, &[8.0], &alts, &opt(), &mut pts);
        let p = &pts[1];
        assert!(p.trim, "{p:?}");
        assert!(p.note.as_deref().unwrap().starts_with("trimmed by continuation in altitude from a neighbour"));
        let x = p.x.as_ref().unwrap();
        assert!((0..11).all(|i| (x[i] - orig[i]).abs() <= 1e-8 * orig[i].abs().max(1.0)), "{x:?} vs {orig:?}");

        let mut params = Params::default();
        params.set("x_cg", "-16.109").unwrap();
        params.set("m", "2011.0").unwrap();
        params.set("I_yy", "486297").unwrap();
        let veh = Vehicle::new(params).unwrap();
        let m = 8.2147;
        let above = trim(&veh, m, 22984.0).unwrap();
        let near = continue_to(&veh, &above, 22800.0).unwrap();
        let fail = trim(&veh, m, 22700.0).unwrap_err();
        let mut pts = vec![
            analyse(&veh, &near, "continuation", &opt()),
            no_trim(m, 22700.0, &fail, cause_of(&fail).unwrap()),
            analyse(&veh, &above, "direct", &opt()),
        ];
        assert!(pts[0].x.is_some() && pts[2].x.is_some());
        explain_gaps(&veh, &[m], &[22800.0, 22700.0, 22984.0], &opt(), &mut pts);
        let p = &pts[1];
        assert!(!p.trim && p.x.is_none());
        let note = p.note.as_deref().unwrap();
        assert!(note.starts_with("no trim between trimmed neighbours in altitude: "), "{note}");
        for from in ["from Ma 8.2147 / 22800 m: no trim", "from Ma 8.2147 / 22984 m: no trim"] {
            assert!(note.contains(from), "{from}: {note}");
        }
        assert!(note.contains(&fail.to_string()), "{note}");
    }

    /// Bad input is an error, not a cause; each kind of model limit is its own cause, directly or
    /// as the limit that ended the solver's NoTrim (by its structure: a detachment only in the
    /// text of a NoTrim without a limit is the solver's "no convergence").
    #[test]
    fn cause_of_has_no_catch_all() {
        use crate::model::{ModelError, Surface};
        let outside = TrimError::Model(ModelError::OutsideAtmosphere { h: 90000.0 });
        assert_eq!(cause_of(&outside), Err(outside.clone()));
        let e = envelope(&Params::default(), &[8.0], &[90000.0], &opt()).unwrap_err();
        assert!(e.contains("outside the US76 atmosphere"), "{e}");
        let detached = ModelError::DetachedShock { surface: Surface::Cowl, mach: 8.0, delta: 0.5, delta_max: 0.4 };
        let cowl = format!("{} shock detaches", Surface::Cowl);
        assert_eq!(cause_of(&TrimError::Model(detached.clone())).unwrap(), cowl);
        let no_trim = |reason: &str, limit: Option<Box<ModelError>>| TrimError::NoTrim {
            mach: 8.0,
            altitude: 26000.0,
            model: "flexible",
            reason: reason.into(),
            limit,
        };
        // The limit, not the text, gives the cause.
        assert_eq!(cause_of(&no_trim("stalled", Some(Box::new(detached)))).unwrap(), cowl);
        assert_eq!(cause_of(&no_trim("stalled", None)).unwrap(), NO_CONVERGENCE);
        let text = format!("Newton stalls; {cowl} (MODEL.md S-3.3), said the text");
        assert_eq!(cause_of(&no_trim(&text, None)).unwrap(), NO_CONVERGENCE);
        let subsonic = ModelError::SubsonicShock { surface: Surface::Nacelle, mach: 0.9 };
        assert_eq!(
            cause_of(&no_trim("stalled", Some(Box::new(subsonic)))).unwrap(),
            format!("{}: subsonic upstream flow", Surface::Nacelle)
        );
        // An input-type limit is no cause either.
        let bad = no_trim("stalled", Some(Box::new(ModelError::OutsideAtmosphere { h: 90000.0 })));
        assert_eq!(cause_of(&bad), Err(bad.clone()));
    }

    /// A real no-trim point of the default envelope (flexible Ma 8 / 22 km, below the branch's
    /// end): the direct solve's and the altitude continuation's NoTrim carry the elevator's
    /// detachment as their limit, and the envelope's cause is that limit's.
    #[test]
    fn real_no_trim_carries_its_limit() {
        use crate::model::{ModelError, Surface};
        let veh = Vehicle::new(Params::default()).unwrap();
        let windward = |e: &TrimError| {
            assert!(matches!(e, TrimError::NoTrim { .. }), "{e:?}");
            matches!(e.limit(), Some(ModelError::DetachedShock { surface: Surface::ElevatorWindward, .. }))
        };
        let direct = trim(&veh, 8.0, 22000.0).unwrap_err();
        assert!(windward(&direct), "{direct:?}");
        let above = trim(&veh, 8.0, 22500.0).unwrap();
        let (_, cont) = continue_to(&veh, &above, 22000.0).unwrap_err();
        assert!(windward(&cont), "{cont:?}");
        let cause = format!("{} shock detaches", Surface::ElevatorWindward);
        assert_eq!(cause_of(&direct).unwrap(), cause);
        let env = envelope(&Params::default(), &[8.0], &[22000.0, 22500.0], &opt()).unwrap();
        assert!(env.points[1].trim, "{:?}", env.points[1]);
        assert_eq!(env.points[0].cause.as_deref(), Some(cause.as_str()));
    }
}
