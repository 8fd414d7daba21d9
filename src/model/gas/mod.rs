//! Gas dynamics for a calorically perfect gas with γ = 1.4: the weak oblique shock (MODEL.md §3),
//! the Prandtl-Meyer expansion and its inverse (§4), the turn operator (S-4.5) and the
//! supersonic root of the isentropic area rule (S-7.1, S-7.7).
//!
//! One file per flow solver, each reading as its equations, over the pieces they share:
//!
//! - `shock`: the weak oblique shock, (S-3.1)-(S-3.4);
//! - `prandtl_meyer`: ν(M), its inverse, vacuum and the expanded flow, (S-4.1)-(S-4.4);
//! - `area`: the isentropic area rule of the diffuser and the inner nozzle, (S-7.1), (S-7.7);
//! - `angle`: the shared trigonometry, an angle with its sine and cosine ([`Angle`]) and the
//!   cowl's constant turn ([`FixedTurn`]);
//! - `flow`: the flow state [`Flow`], γ ± 1 and the isentropic pressure law ([`pow_isentropic`]);
//! - `solve`: the bracketed Halley iteration all three solves use.
//!
//! This file holds the turn operator (S-4.5), which picks the shock or the expansion, and
//! [`Freestream`], which shares what depends on M∞ alone between the panels that turn the free
//! stream; it re-exports the solvers' public items, so that `model::gas::X` names them all. The
//! solver files name none of this file's items (no import circle). The Rayleigh line of the
//! combustor (S-7.4)-(S-7.6) is a closed form with no solve and no shared trigonometry: it stays
//! with the scramjet's stations in [`super::engine`].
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
/// computed once and reused by the panels: its Prandtl-Meyer angle ν(M∞) with its
/// b (the leeward elevator face expands, and the nacelle or the upper surface, by the sign of α
/// and of α − τ1u: two `atan` calls less per right-hand side) and the weak-shock solve's
/// `ShockMach` (the lower forebody, the windward face and the nacelle or the upper surface
/// shock it: four square roots and eight divisions less). The results equal [`turn`] and
/// [`turn_flow`] on `flow` bit for bit, given the same sine and cosine of the turn (an angle from
/// [`Angle::of_sum`] may differ from `sin_cos` by a few ulp).
///
/// Both are computed up front rather than on first use: the vehicle always needs both (the
/// elevator's two faces turn the free stream by ±(α + δ_e,eff), one through a shock, the other
/// through an expansion, unless that sum is exactly 0), and the lazy cells' initialisation calls
/// were 2 % of a campaign flight (issue 27). Both are plain arithmetic that cannot fail, so
/// computing one that is not used changes nothing.
#[derive(Debug, Clone)]
pub struct Freestream<T = f64> {
    /// The free-stream flow.
    pub flow: Flow<T>,
    nu: PmAngle<T>,
    shock: ShockMach,
}

impl<T: Real> Freestream<T> {
    /// The free stream of `flow`, with what its expansions and shocks share.
    #[inline]
    pub fn new(flow: Flow<T>) -> Self {
        Self { flow, nu: pm_angle(flow.mach), shock: ShockMach::new(flow.mach.re()) }
    }

    #[inline]
    fn nu(&self) -> PmAngle<T> {
        self.nu
    }

    #[inline]
    fn shock(&self) -> ShockMach {
        self.shock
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
