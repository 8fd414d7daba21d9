//! Gas dynamics for a calorically perfect gas with γ = 1.4: the weak oblique shock (MODEL.md §3),
//! the Prandtl-Meyer expansion and its inverse (§4), the turn operator (S-4.5) and the
//! supersonic root of the isentropic area rule (S-7.1, S-7.7).
//!
//! Every iterative solve is a unique root converged to 1e-14 relative or better, kept inside a
//! bracket (bisection whenever a Newton step leaves it), so no input can make it loop or return a
//! point outside the model's domain.
//!
//! The flow functions are generic over [`Real`]: the solves run on the real parts and their roots
//! are lifted to dual numbers by the implicit-function theorem (see [`super::real`]).

use super::constants::GAMMA;
use super::error::{ModelError, Surface};
use super::real::Real;
use std::f64::consts::PI;

/// A uniform flow state (Mach number, static pressure [Pa], static temperature [K]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow<T = f64> {
    pub mach: T,
    pub p: T,
    pub t: T,
}

const GM1: f64 = GAMMA - 1.0;
const GP1: f64 = GAMMA + 1.0;
const MAX_ITER: usize = 200;

/// Safeguarded Newton for the unique root of a function `g` (value and derivative) that is < 0
/// below the root and > 0 above it, in the bracket (lo, hi); `hi` may be +∞ until an iterate
/// lands above the root. Each iterate narrows the bracket; a step that leaves it bisects (or
/// doubles `lo` while `hi` is open). Converges when a step is ≤ 4 ulp of the root, or the bracket
/// is that narrow. None after MAX_ITER iterations. Used by the weak shock (S-3.2), the inverse
/// Prandtl-Meyer function (S-4.2) and the area rule (S-7.1, S-7.7).
#[inline]
fn bracketed_newton(mut x: f64, mut lo: f64, mut hi: f64, g: impl Fn(f64) -> (f64, f64)) -> Option<f64> {
    if !(x > lo && x < hi) || !x.is_finite() {
        // A start value outside the bracket: its middle, or just above `lo` while hi is open.
        x = if hi.is_finite() { 0.5 * (lo + hi) } else { lo * (1.0 + 1e-3) };
    }
    for _ in 0..MAX_ITER {
        let (v, dv) = g(x);
        if v == 0.0 {
            return Some(x);
        }
        if v < 0.0 {
            lo = x
        } else {
            hi = x
        }
        let mut next = x - v / dv;
        if !(next > lo && next < hi) || !next.is_finite() {
            next = if hi.is_finite() { 0.5 * (lo + hi) } else { 2.0 * lo };
        }
        let step = (next - x).abs();
        x = next;
        if step <= 4.0 * f64::EPSILON * x || hi - lo <= 4.0 * f64::EPSILON * x {
            return Some(x);
        }
    }
    None
}

/// The shock-angle function of (S-3.1) written in x = sin²β (cot β = √((1−x)/x)), so that a
/// Newton step needs one square root and no trigonometric call:
/// g(x) = 2 √((1−x)/x) (M² x − 1) − tan δ (M² (γ + 1 − 2x) + 2), and g′(x).
#[inline]
fn shock_g<T: Real>(x: T, m2: T, tan_d: T) -> (T, T) {
    let c = ((-x + 1.0) / x).sqrt();
    let g = c * (m2 * x - 1.0) * 2.0 - tan_d * (m2 * (-x * 2.0 + GP1) + 2.0);
    let dg = -(m2 * x - 1.0) / (c * x * x) + m2 * (c + tan_d) * 2.0;
    (g, dg)
}

/// sin²β_max of (S-3.3).
#[inline]
fn sin2_beta_max(m2: f64) -> f64 {
    ((GP1 * m2 - 4.0 + (GP1 * (GP1 * m2 * m2 + 8.0 * GM1 * m2 + 16.0)).sqrt()) / (4.0 * GAMMA * m2)).min(1.0)
}

/// Shock angle of maximum deflection β_max, MODEL.md (S-3.3).
pub fn beta_max(mach: f64) -> f64 {
    sin2_beta_max(mach * mach).sqrt().asin()
}

/// Maximum deflection θ_max(M) = θ(β_max), MODEL.md (S-3.3).
pub fn theta_max(mach: f64) -> f64 {
    let b = beta_max(mach);
    let m2 = mach * mach;
    let s2 = b.sin().powi(2);
    (2.0 / b.tan() * (m2 * s2 - 1.0) / (m2 * (GAMMA + (2.0 * b).cos()) + 2.0)).atan()
}

/// Weak-branch x = sin²β for deflection `delta` > 0 at Mach `mach`, MODEL.md (S-3.1)-(S-3.3).
///
/// Thompson's closed form (S-3.2) gives the start value only; the root is then kept in the bracket
/// (sin²μ, sin²β_max) = (1/M², x_max) by safeguarded Newton on g(x), valid for every δ > 0 down to
/// the smallest positive double (g(1/M²) = −tan δ (…) < 0 and g′ stays finite there, so the root is
/// simple however small δ is). Detached iff g(x_max) < 0, the exact criterion of (S-3.3).
fn weak_shock_x<T: Real>(mach_t: T, delta: f64, tan_dt: T, surface: Surface) -> Result<T, ModelError> {
    let (mach, tan_d) = (mach_t.re(), tan_dt.re());
    if !(mach > 1.0) || !mach.is_finite() {
        return Err(ModelError::SubsonicShock { surface, mach });
    }
    let m2 = mach * mach;
    let x_max = sin2_beta_max(m2);
    if !(delta > 0.0 && delta < PI / 2.0) || shock_g(x_max, m2, tan_d).0 < 0.0 {
        return Err(ModelError::DetachedShock { surface, mach, delta, delta_max: theta_max(mach) });
    }
    // Thompson's closed form (S-3.2) as the start value, converted to x = tan²β/(1 + tan²β).
    let a1 = 1.0 + 0.5 * GM1 * m2;
    let t2 = tan_d * tan_d;
    let lam2 = (m2 - 1.0).powi(2) - 3.0 * a1 * (1.0 + 0.5 * GP1 * m2) * t2;
    let mut x = f64::NAN;
    if lam2 > 0.0 {
        let lam = lam2.sqrt();
        let chi =
            (((m2 - 1.0).powi(3) - 9.0 * a1 * (a1 + 0.25 * GP1 * m2 * m2) * t2) / (lam * lam * lam)).clamp(-1.0, 1.0);
        let tb = (m2 - 1.0 + 2.0 * lam * ((4.0 * PI + chi.acos()) / 3.0).cos()) / (3.0 * a1 * tan_d);
        x = tb * tb / (1.0 + tb * tb);
    }
    let x =
        bracketed_newton(x, 1.0 / m2, x_max, |x| shock_g(x, m2, tan_d)).ok_or_else(|| ModelError::NoConvergence {
            equation: "weak shock angle (S-3.2)",
            what: "bracketed Newton",
            detail: format!("{surface}: M = {mach}, delta = {delta}"),
        })?;
    Ok(T::implicit(x, shock_g(x, m2, tan_d).1, |xc| shock_g(xc, mach_t * mach_t, tan_dt).0))
}

/// Weak-branch shock angle β for deflection `delta` > 0 at Mach `mach`, MODEL.md (S-3.1)-(S-3.3).
pub fn shock_angle(mach: f64, delta: f64, surface: Surface) -> Result<f64, ModelError> {
    let x = weak_shock_x(mach, delta, delta.tan(), surface)?;
    Ok(x.sqrt().atan2((1.0 - x).sqrt()))
}

/// Flow behind the weak oblique shock, MODEL.md (S-3.4); seed Eqs. (2)-(4).
pub fn oblique_shock<T: Real>(up: Flow<T>, delta: T, surface: Surface) -> Result<Flow<T>, ModelError> {
    let (sin_d, cos_d) = delta.sin_cos();
    let x = weak_shock_x(up.mach, delta.re(), sin_d / cos_d, surface)?;
    let mn2 = up.mach * up.mach * x;
    let p_ratio = (mn2 - 1.0) * (2.0 * GAMMA / GP1) + 1.0;
    let t_ratio = p_ratio * (mn2 * GM1 + 2.0) / (mn2 * GP1);
    // sin(β − δ) = sin β cos δ − cos β sin δ
    let sin_turned = x.sqrt() * cos_d - (-x + 1.0).sqrt() * sin_d;
    let mach = ((mn2 * (0.5 * GM1) + 1.0) / (mn2 * GAMMA - 0.5 * GM1)).sqrt() / sin_turned;
    Ok(Flow { mach, p: up.p * p_ratio, t: up.t * t_ratio })
}

/// r^(γ/(γ−1)) = r^3.5 for γ = 1.4, as r³√r (no `powf`).
#[inline]
pub fn pow_isentropic<T: Real>(r: T) -> T {
    r * r * r * r.sqrt()
}

const K_PM: f64 = 2.449489742783178; // √((γ+1)/(γ−1)) = √6 for γ = 1.4

/// Prandtl-Meyer function ν(M), MODEL.md (S-4.1) (the seed's Eq. (5) corrected).
pub fn prandtl_meyer<T: Real>(mach: T) -> T {
    let b2 = mach * mach - 1.0;
    let b = if b2.re() > 0.0 { b2.sqrt() } else { T::zero() };
    (b / K_PM).atan() * K_PM - b.atan()
}

/// ν_max = (π/2)(k − 1), MODEL.md (S-4.3).
pub const NU_MAX: f64 = 0.5 * PI * (K_PM - 1.0);

/// dν/dM, MODEL.md (S-4.2).
#[inline]
fn d_prandtl_meyer(mach: f64) -> f64 {
    (mach * mach - 1.0).sqrt() / (mach * (1.0 + 0.5 * GM1 * mach * mach))
}

/// Inverse Prandtl-Meyer function: the M with ν(M) = `nu`, 0 < nu < ν_max, MODEL.md (S-4.2).
/// Started from Hall's (1975) approximation, safeguarded Newton in [1, 2^n].
pub fn inverse_prandtl_meyer<T: Real>(nu: T) -> Result<T, ModelError> {
    inverse_prandtl_meyer_above(nu, 1.0)
}

/// [`inverse_prandtl_meyer`] knowing that the root lies above `m_lo` (ν(m_lo) ≤ nu). Newton from
/// Hall's approximation; the bracket [m_lo, hi] is narrowed by every iterate (hi starts open), and
/// a step leaving it bisects (or doubles while hi is still open).
pub fn inverse_prandtl_meyer_above<T: Real>(nu_t: T, m_lo: f64) -> Result<T, ModelError> {
    let nu = nu_t.re();
    if !(nu > 0.0 && nu < NU_MAX) {
        return Err(ModelError::NoConvergence {
            equation: "inverse Prandtl-Meyer (S-4.2)",
            what: "target outside (0, nu_max)",
            detail: format!("nu = {nu}"),
        });
    }
    let y = (nu / NU_MAX).cbrt().powi(2);
    let m = (1.0 + y * (1.3604 + y * (0.0962 - 0.5127 * y))) / (1.0 + y * (-0.6722 - 0.3278 * y));
    let m = bracketed_newton(m, m_lo.max(1.0), f64::INFINITY, |m| (prandtl_meyer(m) - nu, d_prandtl_meyer(m)))
        .ok_or_else(|| ModelError::NoConvergence {
            equation: "inverse Prandtl-Meyer (S-4.2)",
            what: "bracketed Newton",
            detail: format!("nu = {nu}"),
        })?;
    Ok(T::implicit(m, d_prandtl_meyer(m), |_| -nu_t))
}

/// Outcome of a Prandtl-Meyer expansion: a flow, or vacuum (S-4.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Expansion<T = f64> {
    Flow(Flow<T>),
    /// ν(M) + |δ| ≥ ν_max: P2 = 0, T2 = 0 and no downstream Mach number.
    Vacuum,
}

/// Prandtl-Meyer expansion by `turn` > 0, MODEL.md (S-4.2)-(S-4.4).
pub fn expansion<T: Real>(up: Flow<T>, turn: T) -> Result<Expansion<T>, ModelError> {
    let target = prandtl_meyer(up.mach) + turn;
    if target.re() >= NU_MAX {
        return Ok(Expansion::Vacuum);
    }
    let mach = inverse_prandtl_meyer_above(target, up.mach.re())?;
    let r = (up.mach * up.mach * (0.5 * GM1) + 1.0) / (mach * mach * (0.5 * GM1) + 1.0);
    Ok(Expansion::Flow(Flow { mach, p: up.p * pow_isentropic(r), t: up.t * r }))
}

/// The turn operator of MODEL.md (S-4.5): shock for δ > 0, expansion for δ < 0, unchanged at 0.
/// δ is the angle by which the flow is turned into the surface. A vacuum expansion gives
/// P = T = 0 and an infinite Mach number; callers that need the downstream flow must use
/// [`turn_flow`].
pub fn turn<T: Real>(up: Flow<T>, delta: T, surface: Surface) -> Result<Flow<T>, ModelError> {
    let d = delta.re();
    if d > 0.0 {
        oblique_shock(up, delta, surface)
    } else if d < 0.0 {
        match expansion(up, -delta)? {
            Expansion::Flow(f) => Ok(f),
            Expansion::Vacuum => Ok(Flow { mach: T::c(f64::INFINITY), p: T::zero(), t: T::zero() }),
        }
    } else if d == 0.0 {
        Ok(up)
    } else {
        Err(ModelError::NonFinite { quantity: "turn angle", value: d, detail: surface.to_string() })
    }
}

/// [`turn`] for surfaces whose downstream flow feeds further stations: vacuum is an error.
pub fn turn_flow<T: Real>(up: Flow<T>, delta: T, surface: Surface) -> Result<Flow<T>, ModelError> {
    let f = turn(up, delta, surface)?;
    if f.p.re() == 0.0 {
        return Err(ModelError::ExpansionToVacuum { surface, mach: up.mach.re(), delta: delta.re() });
    }
    Ok(f)
}

/// F(M) = ((γ+1)/(γ−1)) ln(1 + (γ−1)/2 M²) − 2 ln M, MODEL.md (S-7.7).
#[inline]
pub fn area_function<T: Real>(mach: T) -> T {
    (mach * mach * (0.5 * GM1)).ln_1p() * (GP1 / GM1) - mach.ln() * 2.0
}

/// dF/dM of (S-7.7).
#[inline]
fn d_area_function(m: f64) -> f64 {
    2.0 * (m * m - 1.0) / (m * (1.0 + 0.5 * GM1 * m * m))
}

/// Supersonic root M_out ≥ 1 of F(M_out) − F(M_in) = 2 ln(area_ratio), MODEL.md (S-7.1), (S-7.7).
/// Newton with a step that would go below the bracket replaced by bisection.
pub fn supersonic_area_mach<T: Real>(
    mach_in_t: T,
    area_ratio: f64,
    surface: Surface,
    equation: &'static str,
) -> Result<T, ModelError> {
    if area_ratio == 1.0 {
        return Ok(mach_in_t);
    }
    let mach_in = mach_in_t.re();
    let target = area_function(mach_in) + 2.0 * area_ratio.ln();
    // F has its minimum F(1) at M = 1 and grows monotonically for M > 1.
    if !(target >= area_function(1.0)) || !(mach_in >= 1.0) {
        return Err(ModelError::NoSupersonicRoot { surface, equation, mach_in, area_ratio });
    }
    // The root lies above max(M_in, 1) for area_ratio > 1; the bracket's upper end starts open.
    let (lo, hi) = if area_ratio > 1.0 { (mach_in.max(1.0), f64::INFINITY) } else { (1.0, mach_in) };
    // Large-M asymptote A ∝ M^(2/(γ−1)) as the start value.
    let m = mach_in * area_ratio.powf(0.5 * GM1);
    let g = |m: f64| (area_function(m) - target, d_area_function(m));
    let m = bracketed_newton(m, lo, hi, g).ok_or_else(|| ModelError::NoConvergence {
        equation,
        what: "bracketed Newton",
        detail: format!("{surface}: M_in = {mach_in}, area ratio = {area_ratio}"),
    })?;
    Ok(T::implicit(m, d_area_function(m), |_| -area_function(mach_in_t)))
}
