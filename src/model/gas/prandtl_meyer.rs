//! The Prandtl-Meyer expansion, MODEL.md §4: the function ν(M) (S-4.1), its inverse by a
//! bracketed solve from Hall's start or from the upstream state (S-4.2), vacuum beyond ν_max
//! (S-4.3) and the flow after the expansion (S-4.4); seed Eqs. (5)-(8), Eq. (5) corrected.

use super::flow::{Flow, GM1, pow_isentropic};
use super::solve::bracketed_halley;
use crate::model::error::ModelError;
use crate::model::real::Real;
use std::f64::consts::PI;

const K_PM: f64 = 2.449489742783178; // √((γ+1)/(γ−1)) = √6 for γ = 1.4

/// Prandtl-Meyer function ν(M), MODEL.md (S-4.1) (the seed's Eq. (5) corrected).
pub fn prandtl_meyer<T: Real>(mach: T) -> T {
    pm_angle(mach).nu
}

/// A flow's Prandtl-Meyer angle ν with b = √(M² − 1) (its real part), from which an expansion
/// by a small turn is solved ([`inverse_pm_from`] takes b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PmAngle<T> {
    b: f64,
    nu: T,
}

/// ν(M) with its b ([`PmAngle`]).
#[inline]
pub(super) fn pm_angle<T: Real>(mach: T) -> PmAngle<T> {
    let b2 = mach * mach - 1.0;
    let b = if b2.re() > 0.0 { b2.sqrt() } else { T::zero() };
    PmAngle { b: b.re(), nu: nu_of_b(b) }
}

/// ν = k atan(b/k) − atan b with b = √(M² − 1), MODEL.md (S-4.1) (b/k as b · (1/k): a
/// multiplication instead of a division ahead of the `atan`).
#[inline]
fn nu_of_b<T: Real>(b: T) -> T {
    (b * (1.0 / K_PM)).atan() * K_PM - b.atan()
}

/// ν_max = (π/2)(k − 1), MODEL.md (S-4.3).
pub const NU_MAX: f64 = 0.5 * PI * (K_PM - 1.0);

/// dν/db and d²ν/db² as functions of b = √(M² − 1) (MODEL.md (S-4.2) in b; rational, no square
/// root): ν′ = (k² − 1) b²/((k² + b²)(1 + b²)) and ν″ = 2 (k² − 1) b (k² − b⁴)/((k² + b²)(1 + b²))²,
/// one division for both.
#[inline]
fn prandtl_meyer_d(b: f64) -> (f64, f64) {
    let b2 = b * b;
    let r = 1.0 / ((K_PM * K_PM + b2) * (1.0 + b2));
    let d = (K_PM * K_PM - 1.0) * b2 * r;
    (d, 2.0 * (K_PM * K_PM - 1.0) * b * (K_PM * K_PM - b2 * b2) * r * r)
}

/// The arguments up to which [`atan_series`]'s five terms are atan to rounding.
const ATAN_SERIES: f64 = 0.02;

/// atan x = x − x³/3 + x⁵/5 − x⁷/7 + x⁹/9 for |x| ≤ [`ATAN_SERIES`]: the first term left out,
/// x¹¹/11, is below 1e-18 of x.
#[inline]
fn atan_series(x: f64) -> f64 {
    let x2 = x * x;
    x * (1.0 - x2 * (1.0 / 3.0 - x2 * (1.0 / 5.0 - x2 * (1.0 / 7.0 - x2 * (1.0 / 9.0)))))
}

/// The arguments of the atan subtraction formula
/// ν(b) − ν(b_p) = k atan(x1) − atan(x2), x1 = k (b − b_p)/(k² + b b_p), x2 = (b − b_p)/(1 + b b_p)
/// (b, b_p ≥ 0, so the formula holds without a branch correction).
#[inline]
fn nu_increment_args(b: f64, b_p: f64) -> (f64, f64) {
    let db = b - b_p;
    (K_PM * db / (K_PM * K_PM + b * b_p), db / (1.0 + b * b_p))
}

/// k atan(x1) − atan(x2) by [`atan_series`], when both arguments are at most [`ATAN_SERIES`].
#[inline]
fn series_increment((x1, x2): (f64, f64)) -> Option<f64> {
    (x1.abs() <= ATAN_SERIES && x2.abs() <= ATAN_SERIES).then(|| K_PM * atan_series(x1) - atan_series(x2))
}

/// ν(b) − ν(b_p) by the subtraction formula: [`series_increment`] when both arguments are at
/// most [`ATAN_SERIES`], else two `atan` calls. Well conditioned (no difference of the two ν).
#[inline]
fn nu_increment(b: f64, b_p: f64) -> f64 {
    let (x1, x2) = nu_increment_args(b, b_p);
    series_increment((x1, x2)).unwrap_or_else(|| K_PM * x1.atan() - x2.atan())
}

/// ν(b) from ν(b_p) at a nearby b_p by the subtraction formula with [`series_increment`]: two
/// divisions and no `atan` once the solve is near its root. None when an argument exceeds
/// [`ATAN_SERIES`].
#[inline]
fn nu_near(b: f64, b_p: f64, nu_p: f64) -> Option<f64> {
    series_increment(nu_increment_args(b, b_p)).map(|d| nu_p + d)
}

/// The residual of the inverse Prandtl-Meyer solve in b, ν(b) − `nu`, with ν′ and ν″. An
/// evaluation near the last one whose ν came from the two `atan` calls takes ν from it by
/// [`nu_near`] (so increments never chain): the Halley iterate that confirms convergence (the
/// second from Hall's start) then costs no `atan`.
pub(super) fn prandtl_meyer_residual(nu: f64) -> impl Fn(f64) -> (f64, f64, f64) {
    let direct = std::cell::Cell::new(None::<(f64, f64)>);
    move |b| {
        let v = direct.get().and_then(|(b_p, nu_p)| nu_near(b, b_p, nu_p)).unwrap_or_else(|| {
            let v = nu_of_b(b);
            direct.set(Some((b, v)));
            v
        });
        let (d, d2) = prandtl_meyer_d(b);
        (v - nu, d, d2)
    }
}

/// ∛r for 0 < r ≤ 1 to about 1e-6 relative, for a start value only: an exponent-thirds bit
/// estimate and two Newton steps (libm's cbrt costs more than the Halley iteration it starts).
#[inline]
fn rough_cbrt(r: f64) -> f64 {
    let mut c = f64::from_bits(r.to_bits() / 3 + (682u64 << 52));
    c = (2.0 * c + r / (c * c)) / 3.0;
    (2.0 * c + r / (c * c)) / 3.0
}

/// Hall's (1975) approximation of the inverse Prandtl-Meyer function, as b = √(M² − 1).
#[inline]
fn hall_start(nu: f64) -> f64 {
    let c = rough_cbrt(nu / NU_MAX);
    let y = c * c;
    let m = (1.0 + y * (1.3604 + y * (0.0962 - 0.5127 * y))) / (1.0 + y * (-0.6722 - 0.3278 * y));
    (m * m - 1.0).max(0.0).sqrt()
}

/// Inverse Prandtl-Meyer function: the M with ν(M) = `nu`, 0 < nu < ν_max, MODEL.md (S-4.2).
/// Started from Hall's (1975) approximation, safeguarded Halley iteration in b = √(M² − 1).
pub fn inverse_prandtl_meyer<T: Real>(nu: T) -> Result<T, ModelError> {
    inverse_prandtl_meyer_above(nu, 1.0)
}

/// [`inverse_prandtl_meyer`] knowing that the root lies above `m_lo` (ν(m_lo) ≤ nu). Halley in
/// b = √(M² − 1) from Hall's approximation (within 0.05 % in M; two iterations reach the root),
/// bracket [√(m_lo² − 1), hi] narrowed by every iterate (hi starts open); a step leaving it
/// bisects (or doubles while hi is still open).
pub fn inverse_prandtl_meyer_above<T: Real>(nu_t: T, m_lo: f64) -> Result<T, ModelError> {
    let nu = nu_t.re();
    if !(nu > 0.0 && nu < NU_MAX) {
        return Err(ModelError::NoConvergence {
            equation: "inverse Prandtl-Meyer (S-4.2)",
            what: "target outside (0, nu_max)",
            detail: format!("nu = {nu}"),
        });
    }
    lift_pm_root(inverse_pm_root(nu, m_lo, prandtl_meyer_residual(nu)), nu_t)
}

/// M = √(b² + 1) from the root b of ν(b) = `nu_t` (None: the solve did not converge), lifted to
/// dual numbers by the implicit-function theorem.
#[inline]
fn lift_pm_root<T: Real>(b: Option<f64>, nu_t: T) -> Result<T, ModelError> {
    let b = b.ok_or_else(|| ModelError::NoConvergence {
        equation: "inverse Prandtl-Meyer (S-4.2)",
        what: "bracketed Halley",
        detail: format!("nu = {}", nu_t.re()),
    })?;
    let bt = T::implicit(b, prandtl_meyer_d(b).0, |_| -nu_t);
    Ok((bt * bt + 1.0).sqrt())
}

/// Turns up to which an expansion is solved from its upstream state ([`inverse_pm_from`]), if
/// the upstream b = √(M² − 1) is in [`B_FROM_UPSTREAM`] (M from √2 to 12.04, where the start's
/// accuracy is tested); otherwise from Hall's start.
const TURN_FROM_UPSTREAM: f64 = 0.1;
const B_FROM_UPSTREAM: std::ops::RangeInclusive<f64> = 1.0..=12.0;

/// The root b of `residual` ([`increment_residual`] of `b_up` and `turn`) above `b_up`: the
/// expansion by `turn` of a flow whose b = √(M² − 1) is `b_up`. The residual at b_up is −turn
/// exactly, so the first Halley step from b_up ([`upstream_start`]) is the start: for
/// 2 ≤ b_up ≤ 12, within 5e-7 of the root up to turns of 0.01 rad and 4e-4 up to 0.1, for
/// 1 ≤ b_up < 2 within 1e-5 and 5e-3 (the `expansion_from_upstream_is_the_root` test; Hall's
/// start is within 5e-4). The solve then takes one evaluation for turns up to 0.005 rad from
/// b_up = 2, at most two up to 0.1 (the `solver_iterations` test). Each evaluation is the
/// increment ν(b) − ν(b_up) by [`nu_increment`], whose series replaces the two `atan` calls for
/// small turns (the nacelle's at a small negative α, the upper surface's just above α = τ1u);
/// the solve of [`expansion_from`], and of the `solver_iterations` test.
#[inline]
pub(super) fn inverse_pm_from(b_up: f64, turn: f64, residual: impl Fn(f64) -> (f64, f64, f64)) -> Option<f64> {
    bracketed_halley(upstream_start(b_up, turn), b_up, f64::INFINITY, residual)
}

/// The Halley step from b_up, where the residual of [`increment_residual`] is −`turn`: the
/// start of [`inverse_pm_from`].
#[inline]
fn upstream_start(b_up: f64, turn: f64) -> f64 {
    let (d, d2) = prandtl_meyer_d(b_up);
    b_up + 2.0 * turn * d / (2.0 * d * d + turn * d2)
}

/// The residual of [`inverse_pm_from`]: (ν(b) − ν(b_up)) − `turn`, with ν′ and ν″.
#[inline]
pub(super) fn increment_residual(b_up: f64, turn: f64) -> impl Fn(f64) -> (f64, f64, f64) {
    move |b| {
        let (d, d2) = prandtl_meyer_d(b);
        (nu_increment(b, b_up) - turn, d, d2)
    }
}

/// The root b of `residual` ([`prandtl_meyer_residual`] of `nu`) above √(m_lo² − 1), from
/// [`hall_start`] (the solve of [`inverse_prandtl_meyer_above`], and of the `solver_iterations`
/// test).
#[inline]
pub(super) fn inverse_pm_root(nu: f64, m_lo: f64, residual: impl Fn(f64) -> (f64, f64, f64)) -> Option<f64> {
    bracketed_halley(hall_start(nu), (m_lo * m_lo - 1.0).max(0.0).sqrt(), f64::INFINITY, residual)
}

/// Outcome of a Prandtl-Meyer expansion: a flow, or vacuum (S-4.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Expansion<T = f64> {
    /// The flow after the expansion.
    Flow(Flow<T>),
    /// ν(M) + |δ| ≥ ν_max: P2 = 0, T2 = 0 and no downstream Mach number.
    Vacuum,
}

/// Prandtl-Meyer expansion by `turn` > 0, MODEL.md (S-4.2)-(S-4.4).
pub fn expansion<T: Real>(up: Flow<T>, turn: T) -> Result<Expansion<T>, ModelError> {
    expansion_from(up, pm_angle(up.mach), turn)
}

/// [`expansion`] from a flow whose Prandtl-Meyer angle `pm_up` = ν(M_up) (with its b) is known:
/// a small turn from the upstream state ([`inverse_pm_from`]), a larger one from Hall's start
/// ([`inverse_prandtl_meyer_above`]).
pub(super) fn expansion_from<T: Real>(up: Flow<T>, pm_up: PmAngle<T>, turn: T) -> Result<Expansion<T>, ModelError> {
    let target = pm_up.nu + turn;
    if target.re() >= NU_MAX {
        return Ok(Expansion::Vacuum);
    }
    let t = turn.re();
    let mach = if t <= TURN_FROM_UPSTREAM && B_FROM_UPSTREAM.contains(&pm_up.b) {
        lift_pm_root(inverse_pm_from(pm_up.b, t, increment_residual(pm_up.b, t)), target)?
    } else {
        inverse_prandtl_meyer_above(target, up.mach.re())?
    };
    let mm = mach * mach;
    let r = (up.mach * up.mach * (0.5 * GM1) + 1.0) / (mm * (0.5 * GM1) + 1.0);
    Ok(Expansion::Flow(Flow { mach, p: up.p * pow_isentropic(r), t: up.t * r }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ν′ and ν″ of the inverse Prandtl-Meyer solve against central differences of ν.
    #[test]
    fn prandtl_meyer_derivatives() {
        for k in 1..200 {
            let b = 0.05 * k as f64;
            let (d, d2) = prandtl_meyer_d(b);
            let h = 1e-5 * b.max(1.0);
            let fd = (nu_of_b(b + h) - nu_of_b(b - h)) / (2.0 * h);
            let fd2 = (prandtl_meyer_d(b + h).0 - prandtl_meyer_d(b - h).0) / (2.0 * h);
            // Central differences at this h: truncation ~1e-10, rounding ~1e-11 (ν, ν′ = O(1)).
            assert!((d - fd).abs() <= 1e-9, "b = {b}: {d} vs {fd}");
            assert!((d2 - fd2).abs() <= 1e-8, "b = {b}: {d2} vs {fd2}");
        }
    }

    /// ν by the subtraction formula equals ν from its two atan calls to rounding (ν ≤ 2.28, so
    /// 4 ulp of 2 is 1.8e-15), over b_p from 0.02 to 200 and relative steps up to 5 %; it is
    /// always taken for k |b − b_p| ≤ 0.02 (1 + b b_p), where both arguments are at most 0.02
    /// (k² + b b_p ≥ 1 + b b_p, and k ≥ 1).
    #[test]
    fn nu_near_is_nu() {
        let mut used = 0;
        for i in 0..400 {
            let b_p = 0.02 * 1.0233f64.powi(i);
            for j in -20..=20 {
                let b = b_p * (1.0 + 0.05 * j as f64 / 20.0);
                match nu_near(b, b_p, nu_of_b(b_p)) {
                    Some(v) => {
                        assert!((v - nu_of_b(b)).abs() <= 1.8e-15, "b_p = {b_p}, b = {b}: {v} vs {}", nu_of_b(b));
                        used += 1;
                    }
                    None => assert!(K_PM * (b - b_p).abs() > 0.02 * (1.0 + b * b_p), "b_p = {b_p}, b = {b}: refused"),
                }
            }
        }
        assert!(used > 10_000, "{used}");
    }

    /// The expansion solved from the upstream state ([`inverse_pm_from`]) is the root of the
    /// direct residual: against the Hall-started solve of ν(b) = ν(b_up) + turn and against ν(b)
    /// from its two atan calls, to the rounding of that target (8 ulp of 1 in ν, the rounding of
    /// ν(b_up) and of the sum; over ν′ in b),
    /// for 1 ≤ b_up ≤ 12 and turns 1e-6 .. 0.1 rad; its start within the bounds its doc states;
    /// both branches of [`nu_increment`] taken.
    #[test]
    fn expansion_from_upstream_is_the_root() {
        let (mut used_series, mut used_atan) = (0, 0);
        for i in 0..80 {
            let b_up: f64 = 1.0 + 11.0 * i as f64 / 79.0;
            for j in 0..=50 {
                let turn = 1e-6 * 1e5f64.powf(j as f64 / 50.0);
                let b = inverse_pm_from(b_up, turn, increment_residual(b_up, turn)).unwrap();
                let nu = nu_of_b(b_up) + turn;
                let b_hall = inverse_pm_root(nu, (b_up * b_up + 1.0).sqrt(), prandtl_meyer_residual(nu)).unwrap();
                let tol = 8.0 * f64::EPSILON / prandtl_meyer_d(b).0 + 2.0 * f64::EPSILON * b;
                assert!((b - b_hall).abs() <= tol, "b_up = {b_up}, turn = {turn}: {b} vs {b_hall}");
                assert!((nu_of_b(b) - nu).abs() <= 8.0 * f64::EPSILON, "b_up = {b_up}, turn = {turn}: residual");
                let err = ((upstream_start(b_up, turn) - b) / b).abs();
                let bound = match (b_up >= 2.0, turn <= 0.01) {
                    (true, true) => 5e-7,
                    (true, false) => 4e-4,
                    (false, true) => 1e-5,
                    (false, false) => 5e-3,
                };
                assert!(err <= bound, "b_up = {b_up}, turn = {turn}: start {err:.1e}");
                if series_increment(nu_increment_args(b, b_up)).is_some() { used_series += 1 } else { used_atan += 1 }
            }
        }
        assert!(used_series > 1000 && used_atan > 100, "{used_series} {used_atan}");
    }

    /// The Hall-started inverse lands on the root of the direct residual: ν(M) of the result (two
    /// atan calls) is the target to rounding, M = 1.05 .. 12, turns 0.001 .. 0.4 rad.
    #[test]
    fn inverse_prandtl_meyer_is_the_root() {
        for i in 0..60 {
            let mach: f64 = 1.05 + 10.95 * i as f64 / 59.0;
            for j in 0..40 {
                let nu = prandtl_meyer(mach) + 0.001 + 0.399 * j as f64 / 39.0;
                if nu < NU_MAX - 1e-3 {
                    let m = inverse_prandtl_meyer_above(nu, mach).unwrap();
                    // |ν(M) − ν| ≤ rounding of ν plus ν′ times half an ulp of M.
                    let tol = 2e-15 + prandtl_meyer_d((m * m - 1.0).sqrt()).0 * m * f64::EPSILON;
                    assert!((prandtl_meyer(m) - nu).abs() <= tol, "M = {mach}, nu = {nu}: {m}");
                }
            }
        }
    }

    #[test]
    fn rough_cbrt_is_a_good_start() {
        for k in 1..2000 {
            let r = k as f64 / 2000.0;
            assert!((rough_cbrt(r) / r.cbrt() - 1.0).abs() < 1e-5, "{r}");
        }
        assert!((rough_cbrt(1e-300) / 1e-100 - 1.0).abs() < 1e-5);
    }
}
