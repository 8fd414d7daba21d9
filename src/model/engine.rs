//! Quasi-one-dimensional scramjet, MODEL.md §7 (seed Eqs. (23)-(31)): isentropic diffuser,
//! Rayleigh-line combustor (supersonic branch in closed form, with the thermal-choking clamp),
//! isentropic inner nozzle, mass flow and thrust.

use super::constants::{GAMMA, R_AIR};
use super::error::{ModelError, Surface};
use super::gas::{Flow, pow_isentropic, supersonic_area_mach};
use super::params::Params;
use super::real::Real;

const GM1: f64 = GAMMA - 1.0;

/// The engine's stations and thrust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scramjet<T = f64> {
    /// Combustor entry (station 2).
    pub st2: Flow<T>,
    /// Combustor exit (station 3).
    pub st3: Flow<T>,
    /// Nozzle exit (station e).
    pub exit: Flow<T>,
    /// Stagnation-temperature rise ΔT_t \[K\] (S-7.3).
    pub dtt: T,
    /// Thermal choking: the Rayleigh discriminant is ≤ 0 and M3 is clamped to 1 (S-7.5).
    pub choked: bool,
    /// Captured mass flow ṁ [kg/(s m)] (S-7.9).
    pub mdot: T,
    /// Exit velocity V_e [m/s] (S-7.10).
    pub v_exit: T,
    /// Thrust along x_B [N/m] (S-7.11).
    pub thrust: T,
}

/// Static-to-static ratio across an isentropic change M_a → M_b: r = (1+(γ−1)/2 M_a²)/(1+(γ−1)/2 M_b²).
#[inline]
fn isentropic<T: Real>(up: Flow<T>, mach: T) -> Flow<T> {
    let r = (up.mach * up.mach * (0.5 * GM1) + 1.0) / (mach * mach * (0.5 * GM1) + 1.0);
    Flow { mach, p: up.p * pow_isentropic(r), t: up.t * r }
}

/// Rayleigh-line combustor exit Mach number, MODEL.md (S-7.4)-(S-7.5).
/// Returns (M3, choked).
pub fn rayleigh_mach<T: Real>(m2: T, t2: T, dtt: T) -> (T, bool) {
    let mm = m2 * m2;
    let a = mm * GAMMA + 1.0;
    let k = mm * (mm * (0.5 * GM1) + 1.0) / (a * a) + mm / (a * a) * dtt / t2;
    let d = -k * (2.0 * (GAMMA + 1.0)) + 1.0;
    if d.re() > 0.0 {
        let y = k * 2.0 / ((-k * (2.0 * GAMMA) + 1.0) - d.sqrt());
        (y.sqrt(), false)
    } else {
        (T::one(), true)
    }
}

/// The scramjet from station 1 and φ, MODEL.md (S-7.1)-(S-7.11).
pub fn scramjet<T: Real>(st1: Flow<T>, phi: T, v: T, p_inf: T, p: &Params) -> Result<Scramjet<T>, ModelError> {
    // (S-7.1) diffuser
    let m2 = supersonic_area_mach(st1.mach, p.A_d, Surface::Diffuser, "diffuser area rule (S-7.1)")?;
    let st2 = isentropic(st1, m2);
    // (S-7.2), (S-7.3)
    let tt2 = (m2 * m2 * (0.5 * GM1) + 1.0) * st2.t;
    let fphi = phi * p.f_st;
    let dtt = fphi / (fphi + 1.0) * (-tt2 + p.H_f * p.eta_c / p.c_p);
    // (S-7.4), (S-7.5)
    let (m3, choked) = rayleigh_mach(m2, st2.t, dtt);
    // (S-7.6)
    let ratio = (m2 * m2 * GAMMA + 1.0) / (m3 * m3 * GAMMA + 1.0);
    let st3 = Flow { mach: m3, p: st2.p * ratio, t: st2.t * ratio * ratio * (m3 / m2).powi(2) };
    // (S-7.7) inner nozzle
    let me = supersonic_area_mach(m3, p.A_n, Surface::Nozzle, "nozzle area rule (S-7.7)")?;
    let exit = isentropic(st3, me);
    // (S-7.8)-(S-7.11)
    let a_i = p.h_i;
    let a_exit = p.A_n * p.A_d * p.h_i;
    let rho1 = st1.p / (st1.t * R_AIR);
    let v1 = st1.mach * (st1.t * (GAMMA * R_AIR)).sqrt();
    let mdot = rho1 * v1 * a_i;
    let v_exit = me * (exit.t * (GAMMA * R_AIR)).sqrt();
    let thrust = mdot * (v_exit - v) + (exit.p - p_inf) * a_exit - (st1.p - p_inf) * a_i;
    Ok(Scramjet { st2, st3, exit, dtt, choked, mdot, v_exit, thrust })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (S-7.5): the supersonic branch reaches M3 = 1 exactly at the choking limit D = 0.
    #[test]
    fn rayleigh_branch_meets_one_at_choking() {
        let m2: f64 = 3.0;
        let t2 = 1000.0;
        let a = 1.0 + GAMMA * m2 * m2;
        let k_star = 1.0 / (2.0 * (GAMMA + 1.0));
        let dtt_star = (k_star * a * a / (m2 * m2) - (1.0 + 0.5 * GM1 * m2 * m2)) * t2;
        let (m3, choked) = rayleigh_mach(m2, t2, dtt_star * (1.0 - 1e-12));
        assert!(!choked && (m3 - 1.0).abs() < 2e-5, "{m3}");
        let (m3, choked) = rayleigh_mach(m2, t2, dtt_star * (1.0 + 1e-9));
        assert!(choked && m3 == 1.0);
        let (m3, choked) = rayleigh_mach(m2, t2, 0.0);
        assert!(!choked && (m3 - m2).abs() < 1e-12, "no heat, no change: {m3}");
    }
}
