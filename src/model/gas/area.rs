//! The isentropic area rule, MODEL.md (S-7.1) and (S-7.7): the area function F(M) and the
//! supersonic root M_out ≥ 1 of F(M_out) − F(M_in) = 2 ln(area ratio), solved as a polynomial in
//! y = M² (the diffuser and the scramjet's inner nozzle, MODEL.md §7).

use super::flow::{GM1, GP1};
use super::solve::bracketed_halley;
use crate::model::error::{ModelError, Surface};
use crate::model::real::Real;

/// F(M) = ((γ+1)/(γ−1)) ln(1 + (γ−1)/2 M²) − 2 ln M, MODEL.md (S-7.7).
#[inline]
pub fn area_function<T: Real>(mach: T) -> T {
    (mach * mach * (0.5 * GM1)).ln_1p() * (GP1 / GM1) - mach.ln() * 2.0
}

/// Supersonic root M_out ≥ 1 of F(M_out) − F(M_in) = 2 ln(area_ratio), MODEL.md (S-7.1), (S-7.7).
///
/// Exponentiated, the area rule is the polynomial equation h(y) = (1 + (γ−1)/2 y)⁶ − C y = 0 in
/// y = M² (γ = 1.4: (γ+1)/(γ−1) = 6), with C = area_ratio² (1 + (γ−1)/2 M_in²)⁶/M_in²: no
/// logarithm per iteration. h < 0 between the sonic point y = 1 and the supersonic root, > 0
/// above it; safeguarded Halley iteration from `area_start` (2.15 evaluations on average, at
/// most 3, at A_n = 6.25 for 1 ≤ M_in ≤ 12; the `solver_iterations` test).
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
    let y_in = mach_in * mach_in;
    let c = area_ratio * area_ratio * area_poly(y_in) / y_in;
    // The left side has its minimum (1 + (γ−1)/2)⁶ at M = 1 and grows monotonically for M > 1.
    if !(c >= area_poly(1.0)) || !(mach_in >= 1.0) || !c.is_finite() {
        return Err(ModelError::NoSupersonicRoot { surface, equation, mach_in, area_ratio });
    }
    let h = |y: f64| area_residual(y, c);
    let y = area_root(y_in, c, area_ratio, h).ok_or_else(|| ModelError::NoConvergence {
        equation,
        what: "bracketed Halley",
        detail: format!("{surface}: M_in = {mach_in}, area ratio = {area_ratio}"),
    })?;
    let yt = T::implicit(y, h(y).1, |yc| {
        let y_in = mach_in_t * mach_in_t;
        area_poly(yc) - area_poly(y_in) / y_in * yc * (area_ratio * area_ratio)
    });
    Ok(yt.sqrt())
}

/// The supersonic root y = M² of `residual` ([`area_residual`] of C) from [`area_start`]: above
/// max(M_in², 1) for an area ratio > 1 (the bracket's upper end starts open), between 1 and M_in²
/// otherwise (the solve of [`supersonic_area_mach`], and of the `solver_iterations` test).
#[inline]
pub(super) fn area_root(y_in: f64, c: f64, area_ratio: f64, residual: impl Fn(f64) -> (f64, f64, f64)) -> Option<f64> {
    let (lo, hi) = if area_ratio > 1.0 { (y_in.max(1.0), f64::INFINITY) } else { (1.0, y_in) };
    bracketed_halley(area_start(y_in, c, area_ratio), lo, hi, residual)
}

/// Start value of the area-rule solve for C of [`supersonic_area_mach`]. For an expansion
/// (area ratio > 1), in u = 1 + (γ−1)/2 y the rule reads u⁶ = 5C (u − 1), so the root has
/// u < û = (5C)^(1/5) and u = û (1 − 1/u)^(1/5) ≈ û (1 − e/5 − 2e²/25) with e = 1/û (two terms of
/// the binomial series at u ≈ û): at A_n = 6.25 within 1.1 % of the root at M_in = 1 and
/// 0.04 % from M_in = 5. For an area ratio up to 1.001, whose root lies just above M_in², and
/// for a contraction (the root between 1 and M_in²): M_in² (2.0-2.04 evaluations on average and at
/// most 7 up to 1.001, the `solver_iterations` test; from û the solve took up to 12 at
/// A − 1 = 1e-9).
#[inline]
fn area_start(y_in: f64, c: f64, area_ratio: f64) -> f64 {
    if !(area_ratio > 1.001) {
        return y_in.max(1.0);
    }
    let u_hat = rough_fifth_root(c / (0.5 * GM1));
    let e = 1.0 / u_hat;
    (u_hat * (1.0 - e * (0.2 + 0.08 * e)) - 1.0) / (0.5 * GM1)
}

/// x^(1/5) for a positive normal x to about 1e-4 relative, for a start value only: an
/// exponent-fifths bit estimate (within 6.1 %) and two Newton steps (0.66 %, then 8.7e-5).
#[inline]
fn rough_fifth_root(x: f64) -> f64 {
    // bits/5 + (4/5) 1023 · 2^52: the biased exponent divided by 5 and re-biased.
    let mut c = f64::from_bits(x.to_bits() / 5 + (4092u64 << 52) / 5);
    for _ in 0..2 {
        let c2 = c * c;
        c = 0.8 * c + 0.2 * x / (c2 * c2);
    }
    c
}

/// h(y) = (1 + (γ−1)/2 y)⁶ − C y with h′ and h″: the exponentiated area rule in y = M².
#[inline]
pub(super) fn area_residual(y: f64, c: f64) -> (f64, f64, f64) {
    let a = 1.0 + 0.5 * GM1 * y;
    let a4 = (a * a) * (a * a);
    (a4 * a * a - c * y, 6.0 * 0.5 * GM1 * a4 * a - c, 30.0 * (0.5 * GM1) * (0.5 * GM1) * a4)
}

/// (1 + (γ−1)/2 y)⁶, the area rule's polynomial.
#[inline]
pub(super) fn area_poly<T: Real>(y: T) -> T {
    let a = y * (0.5 * GM1) + 1.0;
    let a2 = a * a;
    a2 * a2 * a2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rough_fifth_root_is_a_good_start() {
        for k in 0..20000 {
            let x = 10f64.powf(-6.0 + 18.0 * k as f64 / 20000.0);
            assert!((rough_fifth_root(x) / x.powf(0.2) - 1.0).abs() < 1e-4, "{x}");
        }
    }

    /// At the model's A_n = 6.25 the start lies within 1.1 % of the supersonic root for
    /// 1 <= M_in <= 12 and within 0.04 % from M_in = 5 (the figures of `area_start`'s doc).
    #[test]
    fn area_start_is_near_the_root() {
        let an = 6.25;
        for i in 0..200 {
            let m_in: f64 = 1.0 + 11.0 * i as f64 / 199.0;
            let m = supersonic_area_mach(m_in, an, Surface::Nozzle, "x").unwrap();
            let y_in = m_in * m_in;
            let err = (area_start(y_in, an * an * area_poly(y_in) / y_in, an) / (m * m) - 1.0).abs();
            assert!(err < if m_in >= 5.0 { 4e-4 } else { 1.1e-2 }, "M_in = {m_in}: {err}");
        }
    }
}
