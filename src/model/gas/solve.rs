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

#[cfg(test)]
mod tests {
    use super::super::area::{area_poly, area_residual, area_root};
    use super::super::prandtl_meyer::{
        NU_MAX, increment_residual, inverse_pm_from, inverse_pm_root, prandtl_meyer, prandtl_meyer_residual,
    };
    use super::super::shock::{ShockMach, shock_cubic, theta_max, weak_root};

    /// The iteration counts quoted in the docs and the README (function evaluations per solve,
    /// the last one confirming convergence), over the grids named there:
    /// `cargo test --release --lib solver_iterations -- --nocapture`.
    #[test]
    fn solver_iterations() {
        use std::cell::Cell;
        let stats = |counts: &[usize]| {
            (*counts.iter().max().unwrap(), counts.iter().sum::<usize>() as f64 / counts.len() as f64)
        };
        // The production solve with a counting residual: evaluations per solve.
        type Residual<'a> = &'a dyn Fn(f64) -> (f64, f64, f64);
        let count = |solve: &dyn Fn(Residual) -> Option<f64>, g: Residual| {
            let n = Cell::new(0);
            solve(&|x| {
                n.set(n.get() + 1);
                g(x)
            })
            .unwrap();
            n.get()
        };
        // Weak shock: 2.5 <= M <= 12, 0.005 <= δ/θ_max <= 0.97.
        let (mut shock, mut shock_half) = (Vec::new(), Vec::new());
        for i in 0..30 {
            let mach = 2.5 + 9.5 * i as f64 / 29.0;
            let m2 = mach * mach;
            for j in 0..40 {
                let frac = 0.005 + 0.965 * j as f64 / 39.0;
                let sigma = (frac * theta_max(mach)).sin();
                let n =
                    count(&|g| weak_root(&ShockMach::new(mach), sigma, g), &|z| shock_cubic(z, m2, 1.0 / m2, sigma));
                shock.push(n);
                if frac <= 0.5 {
                    shock_half.push(n);
                }
            }
        }
        // Inverse Prandtl-Meyer: 2 <= M <= 12, turns 0.001 .. 0.4 rad away from vacuum.
        let mut pm = Vec::new();
        for i in 0..40 {
            let mach: f64 = 2.0 + 10.0 * i as f64 / 39.0;
            for j in 0..40 {
                let nu = prandtl_meyer(mach) + 0.001 + 0.399 * j as f64 / 39.0;
                if nu < NU_MAX - 1e-3 {
                    pm.push(count(&|g| inverse_pm_root(nu, mach, g), &prandtl_meyer_residual(nu)));
                }
            }
        }
        // Inverse Prandtl-Meyer from the upstream state: 1 <= b_up <= 12, turns 1e-6 .. 0.1 rad.
        let (mut near, mut near_small) = (Vec::new(), Vec::new());
        for i in 0..40 {
            let b_up: f64 = 1.0 + 11.0 * i as f64 / 39.0;
            for j in 0..=40 {
                let turn = 1e-6 * 1e5f64.powf(j as f64 / 40.0);
                let n = count(&|g| inverse_pm_from(b_up, turn, g), &increment_residual(b_up, turn));
                near.push(n);
                if turn <= 0.005 && b_up >= 2.0 {
                    near_small.push(n);
                }
            }
        }
        let (n_max, n_mean) = stats(&near);
        let (ns_max, ns_mean) = stats(&near_small);
        eprintln!(
            "inverse Prandtl-Meyer from upstream: max {n_max}, mean {n_mean:.2} \
             (turns up to 0.005 from b_up = 2: max {ns_max}, mean {ns_mean:.2})"
        );
        assert!(n_max <= 2 && ns_max <= 1, "from upstream {n_max} {n_mean}; {ns_max} {ns_mean}");
        let (s_max, s_mean) = stats(&shock);
        let (h_max, h_mean) = stats(&shock_half);
        let (p_max, p_mean) = stats(&pm);
        eprintln!(
            "weak shock: max {s_max}, mean {s_mean:.2} (up to half of theta_max: max {h_max}, mean {h_mean:.2}); \
             inverse Prandtl-Meyer: max {p_max}, mean {p_mean:.2}"
        );
        assert!(s_max <= 4 && s_mean <= 2.5, "shock {s_max} {s_mean}");
        assert!(h_max <= 3 && h_mean <= 2.05, "shock up to half of theta_max {h_max} {h_mean}");
        assert!(p_max <= 2, "Prandtl-Meyer {p_max} {p_mean}");
        // Nozzle area rule at the model's A_n = 6.25, 1 <= M3 <= 12, and near A = 1 where the start
        // is M3² (1 + 1e-9 .. 1.001), and for the record 1.01 .. 1000.
        for an in [6.25, 1.0 + 1e-9, 1.0 + 1e-6, 1.0001, 1.001, 1.01, 1.5, 30.0, 1000.0] {
            let mut noz = Vec::new();
            for i in 0..200 {
                let m3: f64 = 1.0 + 11.0 * i as f64 / 199.0;
                let y_in = m3 * m3;
                let c = an * an * area_poly(y_in) / y_in;
                noz.push(count(&|g| area_root(y_in, c, an, g), &|y| area_residual(y, c)));
            }
            let (n_max, n_mean) = stats(&noz);
            eprintln!("nozzle area rule, A_n = {an}: max {n_max}, mean {n_mean:.2}");
            if an == 6.25 {
                assert!(n_max <= 3 && n_mean <= 2.2, "nozzle {n_max} {n_mean}");
            }
            if an <= 1.001 {
                assert!(n_max <= 7 && n_mean <= 2.1, "nozzle near A = 1, A_n = {an}: {n_max} {n_mean}");
            }
        }
    }
}
