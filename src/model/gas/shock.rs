//! The weak oblique shock, MODEL.md §3: the shock angle of the weak branch (S-3.1)-(S-3.2) as the
//! root of a cubic in the normal-Mach excess, the exact detachment test and θ_max (S-3.3), and the
//! flow behind the shock (S-3.4); seed Eqs. (1)-(4).

use super::angle::{Angle, FixedTurn};
use super::flow::{Flow, GM1, GP1};
use super::solve::bracketed_halley;
use crate::model::constants::GAMMA;
use crate::model::error::{ModelError, Surface};
use crate::model::real::Real;
use std::f64::consts::PI;

/// The shock-angle function of (S-3.1) written in x = sin²β (cot β = √((1−x)/x)), used for the
/// exact detachment test of (S-3.3):
/// g(x) = 2 √((1−x)/x) (M² x − 1) − tan δ (M² (γ + 1 − 2x) + 2) = a − tan δ · b,
/// returned as (a, b): at x = x_max they depend on M alone ([`ShockMach`]).
#[inline]
fn shock_g_terms(x: f64, m2: f64) -> (f64, f64) {
    let c = ((1.0 - x) / x).sqrt();
    (2.0 * c * (m2 * x - 1.0), m2 * (GP1 - 2.0 * x) + 2.0)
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

/// (γ+1)²/4.
const K_SHOCK: f64 = 0.25 * GP1 * GP1;

/// The shock relation (S-3.1) as a cubic in z = (M² sin²β − 1)/sin δ, with σ = sin δ:
///
/// G(z) = σ z³/M² + z² (1/M² − 1 − γσ²) + σ z ((γ+1)²/4 M² − γ − 1) + (γ+1)²/4 M²,
///
/// which is the classical cubic in sin²β, x³ + b x² + c x + d = 0 (NACA 1135 Eq. 150), multiplied
/// by M⁴/σ² and written in the normal-Mach excess w = M² x − 1 = σ z. In x the weak root merges
/// with a spurious one at the Mach angle as δ → 0 (a double root, so a solve in x loses half the
/// digits); in z the weak root stays simple and O(1) for every δ > 0 down to the smallest double,
/// and nothing cancels. Roots: one z < 0 (spurious), the weak z in (0, z_max), the strong above.
/// Returns −G, −G′ and −G″ (negative below the weak root). `inv_m2` is 1/M² (computed once per
/// Mach number in the solve: [`ShockMach`]).
#[inline]
pub(super) fn shock_cubic<T: Real>(z: T, m2: T, inv_m2: T, sigma: T) -> (T, T, T) {
    let a3 = sigma * inv_m2;
    let a2 = inv_m2 - sigma * sigma * GAMMA - 1.0;
    let a1 = sigma * (m2 * K_SHOCK - GAMMA - 1.0);
    let a0 = m2 * K_SHOCK;
    let v = ((a3 * z + a2) * z + a1) * z + a0;
    let dv = (a3 * z * 3.0 + a2 * 2.0) * z + a1;
    let d2v = a3 * z * 6.0 + a2 * 2.0;
    (-v, -dv, -d2v)
}

/// The weak-branch normal-Mach excess w = M² sin²β − 1 for deflection `delta` > 0 at Mach `mach`,
/// MODEL.md (S-3.1)-(S-3.3), from sin δ and tan δ.
///
/// Detached iff g(x_max) < 0 for the shock-angle function g of (S-3.1) at x_max = sin²β_max, the
/// exact criterion of (S-3.3). Otherwise the root of [`shock_cubic`] in (0, z_max) by safeguarded
/// Halley iteration from [`weak_shock_start`] (tangent wedge): function evaluations per solve,
/// the last one confirming convergence, 2.01 on average (at most 3) for 2.5 ≤ M ≤ 12 and δ up to
/// half of θ_max, 2.46 (at most 4) up to 0.97 θ_max (the `solver_iterations` test), against the
/// acos and cos of Thompson's closed form (S-3.2), which is therefore not used.
fn weak_shock_w<T: Real>(
    mach_t: T,
    sm: &ShockMach,
    sin_dt: T,
    tan_d: f64,
    delta: f64,
    surface: Surface,
) -> Result<T, ModelError> {
    let (mach, sigma) = (sm.mach, sin_dt.re());
    if !(mach > 1.0) || !mach.is_finite() {
        return Err(ModelError::SubsonicShock { surface, mach });
    }
    let m2 = sm.m2;
    if !(delta > 0.0 && delta < PI / 2.0) || sm.detach_a - tan_d * sm.detach_b < 0.0 {
        return Err(ModelError::DetachedShock { surface, mach, delta, delta_max: theta_max(mach) });
    }
    let z =
        weak_root(sm, sigma, |z| shock_cubic(z, m2, sm.inv_m2, sigma)).ok_or_else(|| ModelError::NoConvergence {
            equation: "weak shock angle (S-3.2)",
            what: "bracketed Halley",
            detail: format!("{surface}: M = {mach}, delta = {delta}"),
        })?;
    let dz = shock_cubic(z, m2, sm.inv_m2, sigma).1;
    Ok(T::implicit(z, dz, |zc| {
        let m2t = mach_t * mach_t;
        shock_cubic(zc, m2t, m2t.recip(), sin_dt).0
    }) * sin_dt)
}

/// What the weak-shock solve needs of the upstream Mach number alone: M², 1/M², x_max = sin²β_max
/// of (S-3.3), the detachment test's g(x_max) = a − tan δ · b ([`shock_g_terms`]), 1/M and
/// 4/(M² − 1). Computed once per Mach number: [`Freestream`](super::Freestream) shares it between
/// the panels that shock the free stream (the lower forebody, the windward elevator face, and
/// the nacelle or the upper surface by the sign of α and of α − τ1u), bit for bit what each
/// would compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ShockMach {
    mach: f64,
    m2: f64,
    inv_m2: f64,
    x_max: f64,
    detach_a: f64,
    detach_b: f64,
    inv: f64,
    four_over_beta2: f64,
}

impl ShockMach {
    /// For any `mach` ([`weak_shock_w`] refuses M ≤ 1 and non-finite M before using the rest).
    pub(super) fn new(mach: f64) -> Self {
        let m2 = mach * mach;
        let x_max = sin2_beta_max(m2);
        let (detach_a, detach_b) = shock_g_terms(x_max, m2);
        Self {
            mach,
            m2,
            inv_m2: 1.0 / m2,
            x_max,
            detach_a,
            detach_b,
            inv: 1.0 / mach,
            four_over_beta2: 4.0 / (m2 - 1.0),
        }
    }
}

/// The weak root of `cubic` ([`shock_cubic`] at M = `sm.mach`, σ = `sigma`) in (0, z_max), z_max
/// from x_max = sin²β_max, from [`weak_shock_start`] (the solve of [`weak_shock_w`], and of the
/// `solver_iterations` test, which counts the evaluations of `cubic`).
#[inline]
pub(super) fn weak_root(sm: &ShockMach, sigma: f64, cubic: impl Fn(f64) -> (f64, f64, f64)) -> Option<f64> {
    bracketed_halley(weak_shock_start(sm, sigma), 0.0, (sm.m2 * sm.x_max - 1.0) / sigma, cubic)
}

/// Start value of the weak-shock solve in z: the tangent-wedge relation of hypersonic
/// small-disturbance theory, w = ((γ+1)/4) M² σ [(γ+1)/2 σ + √(((γ+1)/2)² σ² + 4/(M² − 1))]
/// (with √(M² − 1) for M in the similarity parameter, so that it is exact to first order in σ,
/// w → (γ+1)/2 M² σ/√(M²−1), and tends to the hypersonic limit x → ((γ+1)/2)² σ² for M σ → ∞),
/// times an empirical first-order correction 1 + σ (0.2 + 1/M²)/M fitted over 2.5 ≤ M ≤ 12.
/// For 2.5 ≤ M ≤ 12: within 1e-3 of the root up to a fifth of θ_max, 1 % up to half of it,
/// 13 % near detachment (the `weak_shock_start_is_near_the_root` test), so that two Halley
/// evaluations reach the root over most of the vehicle's flight envelope. Only the start: the
/// root does not depend on it.
#[inline]
fn weak_shock_start(sm: &ShockMach, sigma: f64) -> f64 {
    let tangent_wedge =
        0.25 * GP1 * sm.m2 * (0.5 * GP1 * sigma + (K_SHOCK * sigma * sigma + sm.four_over_beta2).sqrt());
    tangent_wedge * (1.0 + sigma * sm.inv * (0.2 + sm.inv * sm.inv))
}

/// Weak-branch shock angle β for deflection `delta` > 0 at Mach `mach`, MODEL.md (S-3.1)-(S-3.3).
pub fn shock_angle(mach: f64, delta: f64, surface: Surface) -> Result<f64, ModelError> {
    let (sin_d, cos_d) = delta.sin_cos();
    let w = weak_shock_w(mach, &ShockMach::new(mach), sin_d, sin_d / cos_d, delta, surface)?;
    let x = (1.0 + w) / (mach * mach);
    Ok(x.sqrt().atan2((1.0 - x).sqrt()))
}

/// Flow behind the weak oblique shock, MODEL.md (S-3.4); seed Eqs. (2)-(4).
pub fn oblique_shock<T: Real>(up: Flow<T>, delta: T, surface: Surface) -> Result<Flow<T>, ModelError> {
    shock_at(up, &ShockMach::new(up.mach.re()), &Angle::new(delta), surface)
}

/// [`oblique_shock`] with the upstream Mach number's [`ShockMach`] and the turn's sine and cosine.
#[inline]
pub(super) fn shock_at<T: Real>(
    up: Flow<T>,
    sm: &ShockMach,
    delta: &Angle<T>,
    surface: Surface,
) -> Result<Flow<T>, ModelError> {
    shock_flow(up, sm, delta.sin, delta.cos, delta.sin.re() / delta.cos.re(), delta.rad.re(), surface)
}

/// [`oblique_shock`] by a constant angle, without the sine, cosine and tangent of each call:
/// equal to `oblique_shock(up, T::c(turn.angle.rad), surface)` bit for bit in f64; in dual
/// numbers the constant's cosine carries a +0 tangent where `sin_cos` gives −0, the same value.
pub fn oblique_shock_by<T: Real>(up: Flow<T>, turn: &FixedTurn, surface: Surface) -> Result<Flow<T>, ModelError> {
    let a = &turn.angle;
    shock_flow(up, &ShockMach::new(up.mach.re()), T::c(a.sin), T::c(a.cos), turn.tan, a.rad, surface)
}

/// (S-3.4) from sin δ, cos δ and tan δ (= sin δ / cos δ, for the detachment test).
#[inline]
fn shock_flow<T: Real>(
    up: Flow<T>,
    sm: &ShockMach,
    sin_d: T,
    cos_d: T,
    tan_d: f64,
    delta: f64,
    surface: Surface,
) -> Result<Flow<T>, ModelError> {
    let w = weak_shock_w(up.mach, sm, sin_d, tan_d, delta, surface)?;
    let mn2 = w + 1.0;
    let x = mn2 / (up.mach * up.mach);
    let p_ratio = w * (2.0 * GAMMA / GP1) + 1.0;
    let t_ratio = p_ratio * (mn2 * GM1 + 2.0) / (mn2 * GP1);
    // sin(β − δ) = sin β cos δ − cos β sin δ
    let sin_turned = x.sqrt() * cos_d - (-x + 1.0).sqrt() * sin_d;
    let mach = ((mn2 * (0.5 * GM1) + 1.0) / (mn2 * GAMMA - 0.5 * GM1)).sqrt() / sin_turned;
    Ok(Flow { mach, p: up.p * p_ratio, t: up.t * t_ratio })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tangent-wedge start against the weak root, 2.5 <= M <= 12: the accuracy its doc states.
    #[test]
    fn weak_shock_start_is_near_the_root() {
        for i in 0..40 {
            let mach = 2.5 + 9.5 * i as f64 / 39.0;
            let m2 = mach * mach;
            for j in 1..=97 {
                let frac = 0.01 * j as f64;
                let sigma = (frac * theta_max(mach)).sin();
                let sm = ShockMach::new(mach);
                let z = weak_root(&sm, sigma, |z| shock_cubic(z, m2, 1.0 / m2, sigma)).unwrap();
                let err = (weak_shock_start(&sm, sigma) / z - 1.0).abs();
                let bound = if frac <= 0.2 {
                    1e-3
                } else if frac <= 0.5 {
                    1e-2
                } else {
                    0.13
                };
                assert!(err <= bound, "M = {mach}, delta = {frac} theta_max: {err}");
            }
        }
    }

    #[test]
    fn shock_by_a_fixed_turn_is_the_shock() {
        for i in 0..50 {
            let up = Flow { mach: 2.0 + 0.2 * i as f64, p: 1000.0, t: 230.0 };
            for j in 1..40 {
                let turn = FixedTurn::new(0.02 * j as f64);
                let a = oblique_shock(up, turn.angle.rad, Surface::Cowl);
                let b = oblique_shock_by(up, &turn, Surface::Cowl);
                match (a, b) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!([a.mach, a.p, a.t].map(f64::to_bits), [b.mach, b.p, b.t].map(f64::to_bits))
                    }
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                    (a, b) => panic!("M = {}, delta = {}: {a:?} vs {b:?}", up.mach, turn.angle.rad),
                }
            }
        }
    }
}
