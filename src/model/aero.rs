//! External aerodynamics on the vehicle's panels, MODEL.md §6: lower forebody, inlet turning
//! force, upper surface, nacelle bottom, aftbody (external nozzle) and elevator.
//!
//! Each panel returns its body-axis force (per metre of span, x forward, z down) and its pitching
//! moment about the CG, M = z F_x − x F_z with (x, z) measured from the CG (seed Eqs. (11), (14), (17)).

use super::constants::GAMMA;
use super::error::{ModelError, Surface};
use super::gas::{Angle, FixedTurn, Flow, Freestream, oblique_shock_by};
use super::params::Params;
use super::real::Real;

/// Force and moment of one panel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Load<T = f64> {
    /// Body-axis force along x_B (forward) [N/m].
    pub fx: T,
    /// Body-axis force along z_B (down) [N/m].
    pub fz: T,
    /// Pitching moment about the CG, nose-up positive [N m/m].
    pub m: T,
}

impl<T: Real> Load<T> {
    /// A force applied at (x, z) relative to the CG.
    #[inline]
    pub fn at(fx: T, fz: T, x: T, z: T) -> Self {
        Load { fx, fz, m: z * fx - x * fz }
    }
}

impl<T: Real> std::ops::Add for Load<T> {
    type Output = Load<T>;
    fn add(self, o: Load<T>) -> Load<T> {
        Load { fx: self.fx + o.fx, fz: self.fz + o.fz, m: self.m + o.m }
    }
}

/// Geometry derived once per parameter set, MODEL.md §5 (nose-origin frame, x fwd, z down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Nose length L_n \[m\] (S-5.1).
    pub l_n: f64,
    /// tan τ1l, the lower forebody angle's tangent \[1\].
    pub tan_tau1l: f64,
    /// tan τ1u, the upper surface angle's tangent \[1\].
    pub tan_tau1u: f64,
    /// Aft ramp inclination τ_a = τ2 + τ1u (S-5.4).
    pub tau_a: f64,
    /// tan τ_a \[1\].
    pub tan_tau_a: f64,
    /// Engine exit / start of the aft ramp E (S-5.3).
    pub x_exit: f64,
    /// z coordinate of the engine exit E \[m\].
    pub z_exit: f64,
    /// The cowl's turning angle [`cowl_turn`] with its sine, cosine and tangent.
    pub cowl: FixedTurn,
}

impl Geometry {
    /// The geometry of a parameter set.
    pub fn new(p: &Params) -> Self {
        let l_n = p.l_n();
        let tau_a = p.tau2 + p.tau1u;
        Geometry {
            l_n,
            tan_tau1l: p.tau1l.tan(),
            tan_tau1u: p.tau1u.tan(),
            tau_a,
            tan_tau_a: tau_a.tan(),
            x_exit: -(p.L_f + l_n),
            z_exit: p.L_f * p.tau1l.tan(),
            cowl: FixedTurn::new(cowl_turn(p)),
        }
    }
}

/// Freestream turning angle of the lower forebody: the bow shock (or expansion) by α_f + τ1l.
#[inline]
pub fn forebody_turn<T: Real>(alpha_f: T, p: &Params) -> T {
    alpha_f + p.tau1l
}

/// Turning angle of the cowl shock, on the flow behind the bow shock: τ1l.
#[inline]
pub fn cowl_turn(p: &Params) -> f64 {
    p.tau1l
}

/// Freestream turning angle of the upper surface: τ1u − α.
#[inline]
pub fn upper_turn<T: Real>(alpha: T, p: &Params) -> T {
    -alpha + p.tau1u
}

/// Freestream turning angle of the nacelle bottom: α.
#[inline]
pub fn nacelle_turn<T: Real>(alpha: T) -> T {
    alpha
}

/// Freestream turning angles of the elevator's windward and leeward faces: ±(α + δ_e,eff).
#[inline]
pub fn elevator_turns<T: Real>(alpha: T, delta_e_eff: T) -> (T, T) {
    let delta_cs = alpha + delta_e_eff;
    (delta_cs, -delta_cs)
}

/// The freestream turning angle of every surface that turns the free stream (a positive angle
/// is a compression, whose shock detaches beyond θ_max(M∞)), the one list the panels below and
/// [`crate::model::Vehicle::detachment_margin`] use. The cowl turns the flow behind the bow
/// shock by [`cowl_turn`].
pub fn freestream_turns<T: Real>(alpha: T, alpha_f: T, delta_e_eff: T, p: &Params) -> [(Surface, T); 5] {
    let (windward, leeward) = elevator_turns(alpha, delta_e_eff);
    [
        (Surface::LowerForebody, forebody_turn(alpha_f, p)),
        (Surface::UpperSurface, upper_turn(alpha, p)),
        (Surface::Nacelle, nacelle_turn(alpha)),
        (Surface::ElevatorWindward, windward),
        (Surface::ElevatorLeeward, leeward),
    ]
}

/// Lower forebody, MODEL.md (S-6.1)-(S-6.3): the bow shock (or expansion) by `turn` =
/// [`forebody_turn`] = α_f + τ1l. Returns the post-shock flow (M_s, P_s, T_s) and the load.
pub fn forebody<T: Real>(
    free: &Freestream<T>,
    turn: &Angle<T>,
    p: &Params,
    g: &Geometry,
) -> Result<(Flow<T>, Load<T>), ModelError> {
    let s = free.turn_flow_by(turn, Surface::LowerForebody)?;
    let fx = s.p * (-p.L_f * g.tan_tau1l);
    let fz = s.p * -p.L_f;
    let load = Load::at(fx, fz, T::c(-0.5 * p.L_f - p.x_cg), T::c(0.5 * p.L_f * g.tan_tau1l - p.z_cg));
    Ok((s, load))
}

/// Cowl shock to station 1, MODEL.md (S-6.4), and the inlet flow-turning force (S-6.5)-(S-6.6);
/// `forebody_turn` is the lower forebody's [`forebody_turn`] α_f + τ1l.
pub fn inlet<T: Real>(
    s: Flow<T>,
    forebody_turn: &Angle<T>,
    p: &Params,
    g: &Geometry,
) -> Result<(Flow<T>, Load<T>), ModelError> {
    let st1 = oblique_shock_by(s, &g.cowl, Surface::Cowl)?;
    let mom = st1.mach * st1.mach * st1.p * (GAMMA * p.h_i);
    // The flow at station 1 is turned through the forebody's angle τ1l + α_f (S-6.5).
    let (sin_t, cos_t) = (forebody_turn.sin, forebody_turn.cos);
    let fx = mom * (-cos_t + 1.0);
    let fz = mom * sin_t;
    Ok((st1, Load::at(fx, fz, T::c(-p.L_f - p.x_cg), T::c(g.z_exit - p.z_cg))))
}

/// Upper surface, MODEL.md (S-6.7)-(S-6.9). Returns P_u and the load.
pub fn upper<T: Real>(free: &Freestream<T>, alpha: T, p: &Params, g: &Geometry) -> Result<(T, Load<T>), ModelError> {
    let pu = free.turn(upper_turn(alpha, p), Surface::UpperSurface)?.p;
    let fx = pu * (-p.L_v * g.tan_tau1u);
    let fz = pu * p.L_v;
    Ok((pu, Load::at(fx, fz, T::c(-0.5 * p.L_v - p.x_cg), T::c(-0.5 * p.L_v * g.tan_tau1u - p.z_cg))))
}

/// Nacelle bottom, MODEL.md (S-6.10)-(S-6.12), turned by [`nacelle_turn`] (α: `alpha`'s sine and
/// cosine, for a shock). Returns P_n and the load.
pub fn nacelle<T: Real>(
    free: &Freestream<T>,
    alpha: &Angle<T>,
    p: &Params,
    g: &Geometry,
) -> Result<(T, Load<T>), ModelError> {
    let turn = nacelle_turn(alpha.rad);
    let pn = free.turn_lazy(turn, || Angle::reusing(turn, alpha), Surface::Nacelle)?.p;
    let fz = pn * -g.l_n;
    Ok((pn, Load::at(T::zero(), fz, T::c(-p.L_f - 0.5 * g.l_n - p.x_cg), T::zero())))
}

/// Aftbody pressure law (S-6.13)-(S-6.16): mean pressure P̄ and centre of pressure s̄.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aftbody<T = f64> {
    /// k = P_e/P∞ − 1.
    pub k: T,
    /// Mean pressure P̄ over the aftbody \[Pa\].
    pub p_bar: T,
    /// Centre of pressure s̄ along the aftbody \[m\].
    pub s_bar: T,
}

/// Aftbody / external nozzle, MODEL.md (S-6.13)-(S-6.16); seed Eqs. (15)-(17).
pub fn aftbody<T: Real>(p_inf: T, p_e: T, p: &Params, g: &Geometry) -> (Aftbody<T>, Load<T>) {
    let r = p_e / p_inf;
    let k = r - 1.0;
    let kr = k.re();
    // ln r = ln(1 + k): one logarithm for both.
    let (p_bar, s_bar) = if kr.abs() <= 1e-8 {
        (p_inf * (k * 0.5 - k * k / 6.0 + 1.0), T::c(0.5 * p.L_a))
    } else {
        let l = k.ln_1p();
        let s_bar = if kr.abs() > 1e-6 { (k - l) / (k * l) * p.L_a } else { T::c(0.5 * p.L_a) };
        (p_inf * r * l / k, s_bar)
    };
    let fx = p_bar * (p.L_a * g.tan_tau_a);
    let fz = p_bar * -p.L_a;
    let load = Load::at(fx, fz, -s_bar + (g.x_exit - p.x_cg), -s_bar * g.tan_tau_a + (g.z_exit - p.z_cg));
    (Aftbody { k, p_bar, s_bar }, load)
}

/// Elevator as a flat plate in the freestream, MODEL.md (S-6.17)-(S-6.19): windward minus leeward,
/// the faces turned by [`elevator_turns`] ±(α + δ_e,eff) (the windward face's sine and cosine,
/// for a shock, by [`Angle::of_sum`]). Returns the net normal pressure P_cs and the load.
pub fn elevator<T: Real>(
    free: &Freestream<T>,
    alpha: &Angle<T>,
    delta_e_eff: &Angle<T>,
    p: &Params,
) -> Result<(T, Load<T>), ModelError> {
    let (windward, leeward) = elevator_turns(alpha.rad, delta_e_eff.rad);
    let pw = free.turn_lazy(windward, || Angle::of_sum(windward, alpha, delta_e_eff), Surface::ElevatorWindward)?.p;
    let pl = free.turn(leeward, Surface::ElevatorLeeward)?.p;
    let pcs = pw - pl;
    let (s, c) = (delta_e_eff.sin, delta_e_eff.cos);
    let fx = -pcs * s * p.S_e;
    let fz = -pcs * c * p.S_e;
    Ok((pcs, Load::at(fx, fz, T::c(p.x_e - p.x_cg), T::c(p.z_e - p.z_cg))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::testing::romberg;

    /// The aftbody law (S-6.13)-(S-6.16) against its definition integrated numerically: the mean
    /// of P_e/(1 + k σ) over σ in [0, 1] and its centroid, for k on both sides of the thresholds
    /// (1e-8 for P̄, 1e-6 for s̄) and across the model's range. P̄ to 1e-14 relative everywhere.
    /// s̄ as (S-6.16) prescribes it: its closed form (k − ln(1+k))/(k ln(1+k)) loses digits as
    /// |k| → 0 (the difference k − ln(1+k) ≈ k²/2 cancels: about 2.2e-16 · 4/|k| relative, so the
    /// bound is that or 1e-14), and below 1e-6 the specification's L_a/2 is off by about |k|/6.
    #[test]
    fn aftbody_is_its_integral() {
        let p = Params::default();
        let g = Geometry::new(&p);
        let p_inf = 2188.4;
        for k in [-0.5, -0.05, -1e-3, -3e-7, -2e-9, 0.0, 2e-9, 5e-7, 2e-6, 1e-3, 0.05, 0.3, 1.52, 4.0, 10.0] {
            let (a, _) = aftbody(p_inf, p_inf * (1.0 + k), &p, &g);
            let pe = p_inf * (1.0 + k);
            let force = romberg(|s| pe / (1.0 + k * s), 12);
            let centroid = p.L_a * romberg(|s| s * pe / (1.0 + k * s), 12) / force;
            let rel = |x: f64, y: f64| ((x - y) / y).abs();
            assert!(rel(a.p_bar, force) <= 1e-14, "k = {k}: P_bar {} vs {force}", a.p_bar);
            let s_tol = if k.abs() <= 1e-6 { k.abs() / 5.0 } else { (4.0 * f64::EPSILON / k.abs()).max(1e-14) };
            assert!(rel(a.s_bar, centroid) <= s_tol, "k = {k}: s_bar {} vs {centroid}", a.s_bar);
        }
    }
}
