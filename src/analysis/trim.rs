//! Trim (MODEL.md (S-10.1)) and linearization (S-10.2).
//!
//! Trim unknowns z = [α, φ, δ_e, η_1..η_n] with v = Ma·a∞(h), q = 0, θ = α, η̇ = 0; residual
//! r_s = [v̇/g0, α̇, q̇, η̈_i/ω_i²]. The solver is a damped Newton method with a central-difference
//! Jacobian and a backtracking line search that also backs off from points outside the model's
//! domain (a detached shock, say), so it never returns such a point. The rigid trim starts from
//! z0 = [0.02, 0.3, 0.2].
//!
//! The flexible trim wanted is the one continuous with the rigid trim. It is followed by
//! continuation in the elastic coupling: with the angle increments (S-8.5) scaled by λ, λ = 0 is
//! solved exactly by the rigid trim with η_i = Q_i/ω_i² (MODEL.md's start point), and λ is raised
//! to 1 in steps, each solved by plain (undamped) Newton from the previous point, which must
//! converge quadratically; a failed step is halved. Where the spec's start point is close enough
//! (every nominal case) this is one Newton solve at λ = 1. If the branch meets the model's domain
//! limit before λ = 1, the answer is "no trim" with the cause; a damped Newton could instead jump
//! to a disconnected branch (it does for the (S-10.1) example).

use crate::model::atmosphere::us76;
use crate::model::{Input, ModelError, Params, State, Vehicle};
use nalgebra::{DMatrix, DVector};

/// A trim point.
#[derive(Debug, Clone, PartialEq)]
pub struct Trim {
    /// Flight Mach number of the trim \[1\].
    pub mach: f64,
    /// Altitude of the trim \[m\].
    pub altitude: f64,
    /// Full 11-state vector (η = η̇ = 0 for the rigid model).
    pub x: State,
    /// Trim input [phi \[1\], delta_e \[rad\]].
    pub u: Input,
    /// Scaled residual r_s of (S-10.1).
    pub residual: Vec<f64>,
    /// max |r_s|.
    pub residual_max: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// Why a trim failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    #[error(transparent)]
    /// The model could not be evaluated (outside the atmosphere, a detached shock, ...).
    Model(#[from] ModelError),
    /// `limit`: the model's domain limit that ended the solve or the branch (a detached shock,
    /// say); None when the solver simply did not converge (a stall without a domain error, the
    /// iteration limit, a singular Jacobian, a turning point, a residual above [`TRIM_TOL`]).
    #[error("no trim at Mach {mach}, h = {altitude} m ({model}): {reason}")]
    /// No trim found at the flight condition, with the reason and the domain limit met, if any.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    NoTrim { mach: f64, altitude: f64, model: &'static str, reason: String, limit: Option<Box<ModelError>> },
}

impl TrimError {
    /// The model's error behind the failure: the error itself for [`TrimError::Model`], the
    /// domain limit that ended the solve for [`TrimError::NoTrim`] (None: it did not converge).
    pub fn limit(&self) -> Option<&ModelError> {
        match self {
            TrimError::Model(m) => Some(m),
            TrimError::NoTrim { limit, .. } => limit.as_deref(),
        }
    }
}

/// Why a Newton solve ([`damped_newton`], the coupling continuation) failed: the message, and
/// the model's domain limit that ended it (None: no domain error, the solver did not converge).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SolveError {
    /// What failed.
    pub message: String,
    /// The model's domain limit that stopped the solve, if any.
    pub limit: Option<Box<ModelError>>,
}

impl SolveError {
    fn new(message: String, limit: Option<ModelError>) -> Self {
        SolveError { message, limit: limit.map(Box::new) }
    }
}

/// Required scaled residual, MODEL.md (S-10.1).
pub const TRIM_TOL: f64 = 1e-10;

fn build_state(v: f64, h: f64, z: &[f64], n_modes: usize) -> (State, Input) {
    let mut x = State::zeros();
    x[0] = v;
    x[1] = z[0];
    x[3] = h;
    x[4] = z[0];
    for i in 0..n_modes {
        x[5 + 2 * i] = z[3 + i];
    }
    (x, Input::new(z[1], z[2]))
}

fn scaled_residual(veh: &Vehicle, v: f64, h: f64, z: &[f64]) -> Result<DVector<f64>, ModelError> {
    let p = veh.params();
    let n = p.modes as usize;
    let (x, u) = build_state(v, h, z, n);
    let xd = veh.rhs(&x, &u)?;
    let om = p.omega();
    let mut r = DVector::zeros(3 + n);
    r[0] = xd[0] / p.g0;
    r[1] = xd[1];
    r[2] = xd[2];
    for i in 0..n {
        r[3 + i] = xd[6 + 2 * i] / (om[i] * om[i]);
    }
    Ok(r)
}

fn max_abs(r: &DVector<f64>) -> f64 {
    r.iter().fold(0.0, |a: f64, b| a.max(b.abs()))
}

/// Central-difference Jacobian of the scaled residual with respect to z (steps 1e-7·max(1, |z_j|)).
fn jacobian(veh: &Vehicle, v: f64, h: f64, z: &DVector<f64>) -> Result<DMatrix<f64>, ModelError> {
    jacobian_of(&|z| scaled_residual(veh, v, h, z), z)
}

/// A residual r(z) of a square system, for [`damped_newton`].
pub type Residual<'a> = dyn Fn(&[f64]) -> Result<DVector<f64>, ModelError> + 'a;

/// Central-difference Jacobian of `residual` at z (steps 1e-7·max(1, |z_j|)).
fn jacobian_of(residual: &Residual<'_>, z: &DVector<f64>) -> Result<DMatrix<f64>, ModelError> {
    let n = z.len();
    let mut jac = DMatrix::zeros(n, n);
    for j in 0..n {
        let d = 1e-7 * z[j].abs().max(1.0);
        let (mut zp, mut zm) = (z.clone(), z.clone());
        zp[j] += d;
        zm[j] -= d;
        let rp = residual(zp.as_slice())?;
        let rm = residual(zm.as_slice())?;
        jac.set_column(j, &((rp - rm) / (2.0 * d)));
    }
    Ok(jac)
}

/// Damped Newton on the scaled trim residual from `z0`.
fn newton(veh: &Vehicle, v: f64, h: f64, z0: Vec<f64>) -> Result<(Vec<f64>, DVector<f64>, usize), SolveError> {
    damped_newton(&|z| scaled_residual(veh, v, h, z), z0, TRIM_TOL)
}

/// The trim's damped Newton on any square `residual` from `z0`: central-difference Jacobian
/// (`jacobian_of`), the step halved (up to 40 times) until max |r| falls, at most 60
/// iterations. Converged at max |r| ≤ 1e-14, or where no step descends any more with max |r| ≤
/// `tol`. Err says why not (a stall, the model's domain limit, a singular Jacobian), with the
/// domain limit met (the model's error at the start point, next to the iterate, or the last one
/// the line search backed off from in a stall) as its `limit`. The trim
/// (tol = [`TRIM_TOL`]) and the envelope's choking diagnosis use it.
pub fn damped_newton(
    residual: &Residual<'_>,
    z0: Vec<f64>,
    tol: f64,
) -> Result<(Vec<f64>, DVector<f64>, usize), SolveError> {
    let mut z = DVector::from_vec(z0);
    let mut r = residual(z.as_slice()).map_err(|e| SolveError::new(format!("start point: {e}"), Some(e)))?;
    let mut last_err: Option<ModelError> = None;
    for it in 0..60 {
        let norm = max_abs(&r);
        if norm <= 1e-14 {
            return Ok((z.as_slice().to_vec(), r, it));
        }
        let jac = jacobian_of(residual, &z)
            .map_err(|e| SolveError::new(format!("the model leaves its domain next to the iterate: {e}"), Some(e)))?;
        let Some(step) = jac.clone().lu().solve(&(-&r)) else {
            return Err(SolveError::new("singular trim Jacobian".into(), None));
        };
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            let zt = &z + &step * lambda;
            match residual(zt.as_slice()) {
                Ok(rt) if max_abs(&rt) < norm || max_abs(&rt) <= 1e-14 => {
                    z = zt;
                    r = rt;
                    accepted = true;
                    break;
                }
                Ok(_) => {}
                Err(e) => last_err = Some(e),
            }
            lambda *= 0.5;
        }
        if !accepted {
            if norm <= tol {
                return Ok((z.as_slice().to_vec(), r, it));
            }
            return Err(match last_err {
                Some(e) => SolveError::new(
                    format!(
                        "Newton stalls at max |r_s| = {norm:.3e}; the trim branch meets the model's domain limit: {e}"
                    ),
                    Some(e),
                ),
                None => {
                    SolveError::new(format!("Newton stalls at max |r_s| = {norm:.3e} (no descent direction)"), None)
                }
            });
        }
    }
    let norm = max_abs(&r);
    if norm <= tol {
        Ok((z.as_slice().to_vec(), r, 60))
    } else {
        Err(SolveError::new(format!("Newton did not converge in 60 iterations (max |r_s| = {norm:.3e})"), None))
    }
}

/// Undamped Newton that must converge fast: the residual must fall every iteration.
fn local_newton(veh: &Vehicle, v: f64, h: f64, z0: &[f64]) -> Result<(Vec<f64>, DVector<f64>, usize), ModelError> {
    let mut z = DVector::from_column_slice(z0);
    let mut r = scaled_residual(veh, v, h, z.as_slice())?;
    let stall = || ModelError::NoConvergence { equation: "trim (S-10.1)", what: "Newton", detail: String::new() };
    for it in 0..12 {
        let norm = max_abs(&r);
        if norm <= 1e-14 {
            return Ok((z.as_slice().to_vec(), r, it));
        }
        let jac = jacobian(veh, v, h, &z)?;
        let step = jac.lu().solve(&(-&r)).ok_or_else(stall)?;
        let zt = &z + step;
        let rt = scaled_residual(veh, v, h, zt.as_slice())?;
        if !(max_abs(&rt) < norm) {
            if norm <= 1e-13 {
                return Ok((z.as_slice().to_vec(), r, it));
            }
            return Err(stall());
        }
        z = zt;
        r = rt;
    }
    if max_abs(&r) <= 1e-13 { Ok((z.as_slice().to_vec(), r, 12)) } else { Err(stall()) }
}

/// Continuation in the elastic coupling scale λ from 0 (solved by `z0`) to 1. Err's `limit`: the
/// last model error other than a failed Newton that stopped a step (None: a turning point).
fn continuation(veh: &Vehicle, v: f64, h: f64, z0: Vec<f64>) -> Result<(Vec<f64>, DVector<f64>, usize), SolveError> {
    let mut lam = 0.0;
    let mut dl: f64 = 1.0;
    let mut z = z0;
    let mut iters = 0;
    let mut last_err: Option<ModelError> = None;
    loop {
        let target = (lam + dl).min(1.0);
        match local_newton(&veh.with_coupling_scale(target), v, h, &z) {
            Ok((zn, r, it)) => {
                iters += it;
                lam = target;
                z = zn;
                if lam >= 1.0 {
                    return Ok((z, r, iters));
                }
                dl = (dl * 2.0).min(1.0 - lam);
            }
            Err(e) => {
                if !matches!(e, ModelError::NoConvergence { .. }) {
                    last_err = Some(e);
                }
                dl *= 0.5;
                if dl < 1e-4 {
                    let cause = match &last_err {
                        Some(e) => format!("the model's domain limit: {e}"),
                        None => "a turning point of the trim equations".into(),
                    };
                    return Err(SolveError::new(
                        format!(
                            "the flexible trim branch continuous with the rigid trim ends at {:.1}% of the elastic coupling, at {cause}",
                            100.0 * lam
                        ),
                        last_err,
                    ));
                }
            }
        }
    }
}

/// The flight condition of a trim: v = Ma·a(h), the number of modes and the model's name.
fn trim_condition(veh: &Vehicle, mach: f64, altitude: f64) -> Result<(f64, usize, &'static str), TrimError> {
    // The run settings' Mach range (crate::settings::checks::check_mach), as the model's input error.
    if !(mach.is_finite() && mach > crate::settings::ranges::MACH_MIN) {
        return Err(ModelError::InvalidInput { name: "mach", value: mach, allowed: "a finite Mach number > 1" }.into());
    }
    let v = mach * us76(altitude)?.a;
    let n = veh.params().modes as usize;
    Ok((v, n, if n == 0 { "rigid" } else { "flexible" }))
}

/// The trim of the converged unknowns `z` (residual `r`), if it meets (S-10.1)'s requirement.
#[allow(clippy::too_many_arguments)]
fn accept_trim(
    mach: f64,
    altitude: f64,
    model: &'static str,
    v: f64,
    n: usize,
    z: &[f64],
    r: &DVector<f64>,
    iterations: usize,
) -> Result<Trim, TrimError> {
    let residual_max = max_abs(r);
    if residual_max > TRIM_TOL {
        let reason = format!("best residual {residual_max:.3e} > {TRIM_TOL:e}");
        return Err(TrimError::NoTrim { mach, altitude, model, reason, limit: None });
    }
    let (x, u) = build_state(v, altitude, z, n);
    Ok(Trim { mach, altitude, x, u, residual: r.as_slice().to_vec(), residual_max, iterations })
}

/// Trim at (Mach, h), MODEL.md (S-10.1). The vehicle's `modes` selects rigid (0) or flexible.
pub fn trim(veh: &Vehicle, mach: f64, altitude: f64) -> Result<Trim, TrimError> {
    let (v, n, model) = trim_condition(veh, mach, altitude)?;
    let no_trim =
        |reason: String, limit: Option<Box<ModelError>>| TrimError::NoTrim { mach, altitude, model, reason, limit };

    let rigid_veh;
    let rigid_ref = if n == 0 {
        veh
    } else {
        rigid_veh = Vehicle::new(Params { modes: 0, ..veh.params().clone() })?;
        &rigid_veh
    };
    let (zr, rr, itr) = newton(rigid_ref, v, altitude, vec![0.02, 0.3, 0.2]).map_err(|e| {
        if n == 0 { no_trim(e.message, e.limit) } else { no_trim(format!("no rigid trim to start from: {e}"), e.limit) }
    })?;
    let (z, r, it) = if n == 0 {
        (zr, rr, itr)
    } else {
        let (x, u) = build_state(v, altitude, &zr, 0);
        let (_, inter) = veh.evaluate(&x, &u)?;
        let q = inter.Q.expect("flexible vehicle has Q");
        let om = veh.params().omega();
        let mut z0 = zr.clone();
        for i in 0..n {
            z0.push(q[i] / (om[i] * om[i]));
        }
        let (z, r, it) = continuation(veh, v, altitude, z0).map_err(|e| no_trim(e.message, e.limit))?;
        (z, r, it + itr)
    };
    accept_trim(mach, altitude, model, v, n, &z, &r, it)
}

/// Trim at (Mach, h) by continuation from a neighbouring trim `from` (of the same vehicle): the
/// undamped, quadratically converging Newton of the coupling continuation, started at the
/// neighbour's unknowns z = [α, φ, δ_e, η]. It stays on the neighbour's branch or fails (it does
/// not jump to another branch as a damped Newton could); the envelope follows the flexible branch
/// across its grid with it. The residual requirement is that of [`trim`].
pub fn trim_from(veh: &Vehicle, mach: f64, altitude: f64, from: &Trim) -> Result<Trim, TrimError> {
    let (v, n, model) = trim_condition(veh, mach, altitude)?;
    let mut z0 = vec![from.x[1], from.u[0], from.u[1]];
    for i in 0..n {
        z0.push(from.x[5 + 2 * i]);
    }
    let (z, r, it) = local_newton(veh, v, altitude, &z0).map_err(|e| TrimError::NoTrim {
        mach,
        altitude,
        model,
        reason: format!("continuation from the trim at Mach {}, h = {} m fails: {e}", from.mach, from.altitude),
        // local_newton's NoConvergence is its own stall, not a domain limit.
        limit: (!matches!(e, ModelError::NoConvergence { .. })).then(|| Box::new(e)),
    })?;
    accept_trim(mach, altitude, model, v, n, &z, &r, it)
}

/// Central-difference linearization A = ∂f/∂x, B = ∂f/∂u at (x, u), MODEL.md (S-10.2):
/// d_j = 1e-6·max(1, |x_j|), over the vehicle's active states (5 + 2·modes).
pub fn linearize(veh: &Vehicle, x: &State, u: &Input) -> Result<(DMatrix<f64>, DMatrix<f64>), ModelError> {
    let n = veh.n_states();
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 2);
    for j in 0..n {
        let d = 1e-6 * x[j].abs().max(1.0);
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += d;
        xm[j] -= d;
        let df = (veh.rhs(&xp, u)? - veh.rhs(&xm, u)?) / (2.0 * d);
        a.set_column(j, &df.rows(0, n));
    }
    for j in 0..2 {
        let d = 1e-6 * u[j].abs().max(1.0);
        let (mut up, mut um) = (*u, *u);
        up[j] += d;
        um[j] -= d;
        let df = (veh.rhs(x, &up)? - veh.rhs(x, &um)?) / (2.0 * d);
        b.set_column(j, &df.rows(0, n));
    }
    Ok((a, b))
}

/// Exact linearization A = ∂f/∂x, B = ∂f/∂u at (x, u): one forward-mode dual-number pass per
/// column ([`Vehicle::rhs_tangent`]), over the vehicle's active states. `waverider linearize
/// --exact` and the plant FMU's `fmi2GetDirectionalDerivative` use this path; it agrees with the
/// central differences of (S-10.2) to their truncation and rounding error (about 1e-7 of each
/// column's scale; tests/analysis.rs).
pub fn linearize_exact(veh: &Vehicle, x: &State, u: &Input) -> Result<(DMatrix<f64>, DMatrix<f64>), ModelError> {
    let n = veh.n_states();
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 2);
    for j in 0..n + 2 {
        let (mut dx, mut du) = (State::zeros(), Input::zeros());
        if j < n {
            dx[j] = 1.0;
        } else {
            du[j - n] = 1.0;
        }
        let (_, t) = veh.rhs_tangent(x, u, &dx, &du)?;
        if j < n {
            a.set_column(j, &t.rows(0, n));
        } else {
            b.set_column(j - n, &t.rows(0, n));
        }
    }
    Ok((a, b))
}
