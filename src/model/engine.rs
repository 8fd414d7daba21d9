//! Quasi-one-dimensional scramjet, MODEL.md §7 (seed Eqs. (23)-(31)): isentropic diffuser,
//! Rayleigh-line combustor (supersonic branch in closed form, with the thermal-choking clamp),
//! isentropic inner nozzle, mass flow and thrust.

use super::constants::{GAMMA, R_AIR};
use super::error::{ModelError, Surface};
use super::gas::{Flow, pow_isentropic, supersonic_area_mach};
use super::params::Params;

const GM1: f64 = GAMMA - 1.0;

/// The engine's stations and thrust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scramjet {
    /// Combustor entry (station 2).
    pub st2: Flow,
    /// Combustor exit (station 3).
    pub st3: Flow,
    /// Nozzle exit (station e).
    pub exit: Flow,
    /// Stagnation-temperature rise ΔT_t [K] (S-7.3).
    pub dtt: f64,
    /// Thermal choking: the Rayleigh discriminant is ≤ 0 and M3 is clamped to 1 (S-7.5).
    pub choked: bool,
    /// Captured mass flow ṁ [kg/(s m)] (S-7.9).
    pub mdot: f64,
    /// Exit velocity V_e [m/s] (S-7.10).
    pub v_exit: f64,
    /// Thrust along x_B [N/m] (S-7.11).
    pub thrust: f64,
}

/// Static-to-static ratio across an isentropic change M_a → M_b: r = (1+(γ−1)/2 M_a²)/(1+(γ−1)/2 M_b²).
#[inline]
fn isentropic(up: Flow, mach: f64) -> Flow {
    let r = (1.0 + 0.5 * GM1 * up.mach * up.mach) / (1.0 + 0.5 * GM1 * mach * mach);
    Flow { mach, p: up.p * pow_isentropic(r), t: up.t * r }
}

/// Rayleigh-line combustor exit Mach number, MODEL.md (S-7.4)-(S-7.5).
/// Returns (M3, choked).
pub fn rayleigh_mach(m2: f64, t2: f64, dtt: f64) -> (f64, bool) {
    let a = 1.0 + GAMMA * m2 * m2;
    let k = m2 * m2 * (1.0 + 0.5 * GM1 * m2 * m2) / (a * a) + m2 * m2 / (a * a) * dtt / t2;
    let d = 1.0 - 2.0 * k * (GAMMA + 1.0);
    if d > 0.0 {
        let y = 2.0 * k / ((1.0 - 2.0 * k * GAMMA) - d.sqrt());
        (y.sqrt(), false)
    } else {
        (1.0, true)
    }
}

/// The scramjet from station 1 and φ, MODEL.md (S-7.1)-(S-7.11).
pub fn scramjet(st1: Flow, phi: f64, v: f64, p_inf: f64, p: &Params) -> Result<Scramjet, ModelError> {
    // (S-7.1) diffuser
    let m2 = supersonic_area_mach(st1.mach, p.A_d, Surface::Diffuser, "diffuser area rule (S-7.1)")?;
    let st2 = isentropic(st1, m2);
    // (S-7.2), (S-7.3)
    let tt2 = (1.0 + 0.5 * GM1 * m2 * m2) * st2.t;
    let fphi = p.f_st * phi;
    let dtt = fphi / (1.0 + fphi) * (p.H_f * p.eta_c / p.c_p - tt2);
    // (S-7.4), (S-7.5)
    let (m3, choked) = rayleigh_mach(m2, st2.t, dtt);
    // (S-7.6)
    let ratio = (1.0 + GAMMA * m2 * m2) / (1.0 + GAMMA * m3 * m3);
    let st3 = Flow { mach: m3, p: st2.p * ratio, t: st2.t * ratio * ratio * (m3 / m2).powi(2) };
    // (S-7.7) inner nozzle
    let me = supersonic_area_mach(m3, p.A_n, Surface::Nozzle, "nozzle area rule (S-7.7)")?;
    let exit = isentropic(st3, me);
    // (S-7.8)-(S-7.11)
    let a_i = p.h_i;
    let a_exit = p.A_n * p.A_d * p.h_i;
    let rho1 = st1.p / (R_AIR * st1.t);
    let v1 = st1.mach * (GAMMA * R_AIR * st1.t).sqrt();
    let mdot = rho1 * v1 * a_i;
    let v_exit = me * (GAMMA * R_AIR * exit.t).sqrt();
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
