//! The shared trigonometry of the turns: an angle with its sine and cosine, computed once for the
//! panels that share it (α, the lower forebody's turn, the effective elevator deflection) or by the
//! addition formulas for a sum of two, and the cowl's constant turn with its tangent. The oblique
//! shock (MODEL.md (S-3.4): sin(β − δ)), its detachment test (S-3.3: tan δ) and the panels' force
//! axes (MODEL.md §6) read them from here.

use crate::model::real::Real;

/// An angle with its sine and cosine, computed once for the panels that share it: the angle of
/// attack (the nacelle's turn and the lift and drag axes), the lower forebody's turn (its bow
/// shock and the inlet's turning force), the effective elevator deflection (the elevator's force
/// axes and, with α, its windward face's turn).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angle<T = f64> {
    /// The angle \[rad\].
    pub rad: T,
    /// Its sine.
    pub sin: T,
    /// Its cosine.
    pub cos: T,
}

/// The magnitude of a sum below which [`Angle::of_sum`] takes `sin_cos` of the sum instead of the
/// addition formulas, whose error is a few ulp of the larger term: from 0.25 rad on that is
/// within 2e-15 of the sum's sine, relative, and of its cosine up to 1.2 rad (the
/// `angle_of_sum_is_its_sin_cos` test), and a sum near zero (a face turned almost parallel to
/// the free stream) keeps a sine of its own sign and relative accuracy.
const SUM_BY_FORMULA: f64 = 0.25;

impl<T: Real> Angle<T> {
    /// The angle `rad` with its sine and cosine.
    #[inline]
    pub fn new(rad: T) -> Self {
        let (sin, cos) = rad.sin_cos();
        Self { rad, sin, cos }
    }

    /// The angle `rad` with the sine and cosine of `known` when `rad` is `known.rad` (bit for
    /// bit, tangent included), else its own `sin_cos`.
    #[inline]
    pub fn reusing(rad: T, known: &Angle<T>) -> Self {
        if rad.same(known.rad) { *known } else { Self::new(rad) }
    }

    /// The angle `rad` that is `a.rad + b.rad` (as the caller computed it), its sine and cosine
    /// by the addition formulas, without `sin_cos`, when it is that sum bit for bit and at least
    /// `SUM_BY_FORMULA` in magnitude; else its own `sin_cos`.
    #[inline]
    pub fn of_sum(rad: T, a: &Angle<T>, b: &Angle<T>) -> Self {
        if rad.re().abs() < SUM_BY_FORMULA || !rad.same(a.rad + b.rad) {
            return Self::new(rad);
        }
        Self { rad, sin: a.sin * b.cos + a.cos * b.sin, cos: a.cos * b.cos - a.sin * b.sin }
    }
}

/// A constant turning angle with its sine, cosine and tangent, computed once (the cowl's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedTurn {
    /// The turn's angle with its sine and cosine.
    pub angle: Angle<f64>,
    pub(super) tan: f64,
}

impl FixedTurn {
    /// A fixed turn by `delta` \[rad\].
    pub fn new(delta: f64) -> Self {
        let angle = Angle::new(delta);
        Self { angle, tan: angle.sin / angle.cos }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::real::Dual64;

    /// An angle of a sum takes the addition formulas from 0.25 rad on, within 2e-15 relative of
    /// the sum's own sine, and of its cosine up to 1.2 rad (1e-15 absolute beyond); below, and
    /// for a `rad` that is not the sum, it is `sin_cos` bit for bit; `reusing` reuses only the
    /// very same angle.
    #[test]
    fn angle_of_sum_is_its_sin_cos() {
        let mut by_formula = 0;
        for i in -60..=60 {
            for j in -60..=60 {
                let (a, b) = (Angle::new(0.02 * i as f64), Angle::new(0.013 * j as f64));
                let rad = a.rad + b.rad;
                let sum = Angle::of_sum(rad, &a, &b);
                let (sin, cos) = rad.sin_cos();
                if rad.abs() < 0.25 {
                    assert_eq!((sum.sin, sum.cos), (sin, cos), "{rad}");
                } else {
                    by_formula += 1;
                    assert!((sum.sin - sin).abs() <= 2e-15 * sin.abs(), "{rad}: {} vs {sin}", sum.sin);
                    // Relative in the cosine while it is at least cos 1.2 (a shock turns less than θ_max < 0.8).
                    let cos_tol = if rad.abs() <= 1.2 { 2e-15 * cos.abs() } else { 1e-15 };
                    assert!((sum.cos - cos).abs() <= cos_tol, "{rad}: {} vs {cos}", sum.cos);
                }
                let other = Angle::of_sum(rad + 1e-3, &a, &b);
                assert_eq!((other.sin, other.cos), (rad + 1e-3).sin_cos());
            }
        }
        assert!(by_formula > 5000, "{by_formula}");
        let a = Angle::new(0.3);
        assert_eq!(Angle::reusing(0.3, &a), a);
        assert_eq!(Angle::reusing(0.30000000000000004, &a), Angle::new(0.30000000000000004));
        // In dual numbers "the very same angle" includes the tangent (num-dual's == does not).
        let (ad, bd) = (Angle::new(Dual64::new(0.3, 1.0)), Angle::new(Dual64::new(0.2, 0.0)));
        let other = Angle::reusing(Dual64::new(0.3, 2.0), &ad);
        assert_eq!((other.sin.eps, other.cos.eps), (2.0 * 0.3f64.cos(), -2.0 * 0.3f64.sin()));
        assert!(Angle::reusing(ad.rad, &ad).sin.same(ad.sin));
        let sum = Angle::of_sum(ad.rad + bd.rad, &ad, &bd);
        assert!((sum.sin.eps - 0.5f64.cos()).abs() <= 2e-15 && (sum.cos.eps + 0.5f64.sin()).abs() <= 2e-15);
        let not_sum = Angle::of_sum(Dual64::new(0.5, 3.0), &ad, &bd);
        assert!((not_sum.sin.eps - 3.0 * 0.5f64.cos()).abs() <= 1e-15);
    }
}
