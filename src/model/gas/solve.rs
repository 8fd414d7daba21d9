//! The one iterative method of the flow solvers: safeguarded Halley iteration in a bracket, for
//! the weak shock (MODEL.md (S-3.2)), the inverse Prandtl-Meyer function (S-4.2) and the
//! supersonic root of the area rule (S-7.1), (S-7.7). Each solve is a unique root, converged to
//! 1e-14 relative or better, never outside its bracket; none can loop.

const MAX_ITER: usize = 200;

/// A Halley (or Newton) step ends the solve when it is at most this fraction of the iterate:
/// Halley's error after such a step is O(step³), far below 1e-16 relative.
const STEP_DONE: f64 = 1e-7;

/// Safeguarded Halley iteration for the unique root of a function `g` (value, first and second
/// derivative) that is < 0 below the root and > 0 above it, in the bracket (lo, hi); `hi` may be
/// +∞ until an iterate lands above the root. Each iterate narrows the bracket; a step that leaves
/// it bisects (or doubles `lo` while `hi` is open). Converged when a step is ≤ [`STEP_DONE`] of
/// the iterate (cubic convergence: the error left is below 1e-20 relative), or the bracket is 4
/// ulp wide. None after MAX_ITER iterations. Used by the weak shock (S-3.2), the inverse
/// Prandtl-Meyer function (S-4.2) and the area rule (S-7.1, S-7.7).
#[inline]
pub(super) fn bracketed_halley(
    mut x: f64,
    mut lo: f64,
    mut hi: f64,
    g: impl Fn(f64) -> (f64, f64, f64),
) -> Option<f64> {
    if !(x > lo && x < hi) || !x.is_finite() {
        // A start value outside the bracket: its middle, or just above `lo` while hi is open.
        x = if hi.is_finite() { 0.5 * (lo + hi) } else { lo * (1.0 + 1e-3) };
    }
    for _ in 0..MAX_ITER {
        let (v, dv, d2v) = g(x);
        if v == 0.0 {
            return Some(x);
        }
        if v < 0.0 {
            lo = x
        } else {
            hi = x
        }
        // Halley: x − 2 g g′/(2 g′² − g g″), one division.
        let step = 2.0 * v * dv / (2.0 * dv * dv - v * d2v);
        if step.abs() <= STEP_DONE * x.abs() {
            return Some(x - step);
        }
        let mut next = x - step;
        if !(next > lo && next < hi) || !next.is_finite() {
            next = if hi.is_finite() { 0.5 * (lo + hi) } else { 2.0 * lo };
        }
        x = next;
        if hi - lo <= 4.0 * f64::EPSILON * x {
            return Some(x);
        }
    }
    None
}
