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

mod angle;
mod area;
mod flow;
mod prandtl_meyer;
mod shock;
mod solve;

pub use angle::{Angle, FixedTurn};
pub use area::{area_function, supersonic_area_mach};
pub use flow::{Flow, pow_isentropic};
pub use prandtl_meyer::{
    Expansion, NU_MAX, expansion, inverse_prandtl_meyer, inverse_prandtl_meyer_above, prandtl_meyer,
};
pub use shock::{beta_max, oblique_shock, oblique_shock_by, shock_angle, theta_max};

use super::error::{ModelError, Surface};
use super::real::Real;
use prandtl_meyer::{PmAngle, expansion_from, pm_angle};
use shock::{ShockMach, shock_at};

/// The turn operator of MODEL.md (S-4.5): shock for δ > 0, expansion for δ < 0, unchanged at 0.
/// δ is the angle by which the flow is turned into the surface. A vacuum expansion gives
/// P = T = 0 and an infinite Mach number; callers that need the downstream flow must use
/// [`turn_flow`].
pub fn turn<T: Real>(up: Flow<T>, delta: T, surface: Surface) -> Result<Flow<T>, ModelError> {
    turn_with(up, || ShockMach::new(up.mach.re()), || pm_angle(up.mach), delta, || Angle::new(delta), surface)
}

/// [`turn`] with the [`ShockMach`] of M_up from `shock_up` and the turn's [`Angle`] from `angle`,
/// both called only for a shock, and ν(M_up) (with its b) from `nu_up`, called only for an
/// expansion.
#[inline]
fn turn_with<T: Real>(
    up: Flow<T>,
    shock_up: impl FnOnce() -> ShockMach,
    nu_up: impl FnOnce() -> PmAngle<T>,
    delta: T,
    angle: impl FnOnce() -> Angle<T>,
    surface: Surface,
) -> Result<Flow<T>, ModelError> {
    let d = delta.re();
    if d > 0.0 {
        let a = angle();
        debug_assert!(a.rad.same(delta), "{surface}: the angle's sine and cosine are not of the turn");
        shock_at(up, &shock_up(), &a, surface)
    } else if d < 0.0 {
        match expansion_from(up, nu_up(), -delta)? {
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
    non_vacuum(up, turn(up, delta, surface)?, delta, surface)
}

fn non_vacuum<T: Real>(up: Flow<T>, f: Flow<T>, delta: T, surface: Surface) -> Result<Flow<T>, ModelError> {
    if f.p.re() == 0.0 {
        return Err(ModelError::ExpansionToVacuum { surface, mach: up.mach.re(), delta: delta.re() });
    }
    Ok(f)
}

/// The free stream that several panels turn (MODEL.md §6), with what depends on M∞ alone
/// computed on first use and reused by the other panels: its Prandtl-Meyer angle ν(M∞) with its
/// b (the leeward elevator face expands, and the nacelle or the upper surface, by the sign of α
/// and of α − τ1u: two `atan` calls less per right-hand side) and the weak-shock solve's
/// [`ShockMach`] (the lower forebody, the windward face and the nacelle or the upper surface
/// shock it: four square roots and eight divisions less). The results equal [`turn`] and
/// [`turn_flow`] on `flow` bit for bit, given the same sine and cosine of the turn (an angle from
/// [`Angle::of_sum`] may differ from `sin_cos` by a few ulp).
#[derive(Debug, Clone)]
pub struct Freestream<T = f64> {
    pub flow: Flow<T>,
    nu: std::cell::OnceCell<PmAngle<T>>,
    shock: std::cell::OnceCell<ShockMach>,
}

impl<T: Real> Freestream<T> {
    pub fn new(flow: Flow<T>) -> Self {
        Self { flow, nu: std::cell::OnceCell::new(), shock: std::cell::OnceCell::new() }
    }

    fn nu(&self) -> PmAngle<T> {
        *self.nu.get_or_init(|| pm_angle(self.flow.mach))
    }

    fn shock(&self) -> ShockMach {
        *self.shock.get_or_init(|| ShockMach::new(self.flow.mach.re()))
    }

    /// [`turn`] of the free stream.
    pub fn turn(&self, delta: T, surface: Surface) -> Result<Flow<T>, ModelError> {
        turn_with(self.flow, || self.shock(), || self.nu(), delta, || Angle::new(delta), surface)
    }

    /// [`Freestream::turn`] by `delta` with its sine and cosine from `angle` (called only for a
    /// shock; its `rad` must be `delta`, checked in debug builds).
    pub fn turn_lazy(
        &self,
        delta: T,
        angle: impl FnOnce() -> Angle<T>,
        surface: Surface,
    ) -> Result<Flow<T>, ModelError> {
        turn_with(self.flow, || self.shock(), || self.nu(), delta, angle, surface)
    }

    /// [`turn_flow`] of the free stream by an [`Angle`].
    pub fn turn_flow_by(&self, delta: &Angle<T>, surface: Surface) -> Result<Flow<T>, ModelError> {
        non_vacuum(self.flow, self.turn_lazy(delta.rad, || *delta, surface)?, delta.rad, surface)
    }
}

#[cfg(test)]
mod tests {
    use super::area::{area_poly, area_residual, area_root};
    use super::prandtl_meyer::{increment_residual, inverse_pm_from, inverse_pm_root, prandtl_meyer_residual};
    use super::shock::{shock_cubic, weak_root};
    use super::*;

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
        let count = |solve: &dyn Fn(&dyn Fn(f64) -> (f64, f64, f64)) -> Option<f64>,
                     g: &dyn Fn(f64) -> (f64, f64, f64)| {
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
