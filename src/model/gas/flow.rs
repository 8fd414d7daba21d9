//! A uniform flow state and the isentropic pressure law shared by the flow solvers: the Flow
//! (M, P, T) that every station of MODEL.md §3, §4, §6 and §7 carries, and P2/P = r^(γ/(γ−1))
//! for the temperature ratio r of an isentropic change, (S-4.4) and (S-7.1), (S-7.7). Calorically
//! perfect gas with γ = 1.4 (MODEL.md §1).

use crate::model::constants::GAMMA;
use crate::model::real::Real;

/// A uniform flow state (Mach number, static pressure \[Pa\], static temperature \[K\]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flow<T = f64> {
    /// Mach number \[1\].
    pub mach: T,
    /// Static pressure \[Pa\].
    pub p: T,
    /// Static temperature \[K\].
    pub t: T,
}

pub(super) const GM1: f64 = GAMMA - 1.0;
pub(super) const GP1: f64 = GAMMA + 1.0;

/// r^(γ/(γ−1)) = r^3.5 for γ = 1.4, as r³√r (no `powf`).
#[inline]
pub fn pow_isentropic<T: Real>(r: T) -> T {
    r * r * r * r.sqrt()
}
