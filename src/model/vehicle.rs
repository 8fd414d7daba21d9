//! The vehicle: parameters plus what is precomputed from them, and the right-hand side of the
//! 11-state longitudinal equations of motion, MODEL.md §9 (seed Eq. (37)).
//!
//! State order `[v, alpha, q, h, theta, eta1, eta1_dot, eta2, eta2_dot, eta3, eta3_dot]`; the rigid
//! model (`modes = 0`) is the first five and its modal derivatives are zero. Modes beyond `modes`
//! are held at 0 and drop out of (S-8.5) and (S-8.7).

use super::aero::{self, Geometry, Load};
use super::atmosphere::us76;
use super::engine::scramjet;
use super::error::ModelError;
use super::gas::Flow;
use super::params::Params;
use super::structure::Modes;
use nalgebra::SVector;
use serde::Serialize;

pub const N_STATES: usize = 11;
pub const N_INPUTS: usize = 2;
pub type State = SVector<f64, N_STATES>;
pub type Input = SVector<f64, N_INPUTS>;

pub const STATE_NAMES: [&str; N_STATES] =
    ["v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"];
pub const INPUT_NAMES: [&str; N_INPUTS] = ["phi", "delta_e"];

/// Intermediate quantities of one evaluation, named as in `model-vectors.json`.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Intermediates {
    pub M_inf: f64,
    pub P_inf: f64,
    pub T_inf: f64,
    pub alpha_f: f64,
    pub de_eff: f64,
    pub Ps: f64,
    pub Ms: f64,
    pub M1: f64,
    pub P1: f64,
    pub T1: f64,
    pub Pu: f64,
    pub Pn: f64,
    pub Pcs_net: f64,
    pub Pbar_aft: f64,
    pub M3: f64,
    pub Me: f64,
    pub Pe: f64,
    pub Te: f64,
    pub choked: bool,
    pub mdot: f64,
    pub Thrust: f64,
    pub L: f64,
    pub D: f64,
    pub M_aero: f64,
    /// Generalized forces (only the modes kept; empty for the rigid model).
    pub Q: Option<Vec<f64>>,
    /// Flight-path angle γ = θ − α [rad].
    pub gamma: f64,
}

/// The few outputs a co-simulation plant reports beside its state (no allocation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    pub mach: f64,
    /// Flight-path angle γ = θ − α [rad].
    pub gamma: f64,
    pub thrust: f64,
    pub lift: f64,
    pub drag: f64,
    /// Aerodynamic pitching moment about the CG [N m/m].
    pub pitching_moment: f64,
    pub choked: bool,
}

/// A validated parameter set with its precomputed geometry and modal data.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    params: Params,
    geom: Geometry,
    modes: Modes,
}

impl Vehicle {
    /// Validate the parameters and precompute what does not depend on the state.
    pub fn new(params: Params) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Vehicle { geom: Geometry::new(&params), modes: Modes::new(&params), params })
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn modes(&self) -> &Modes {
        &self.modes
    }

    /// The same vehicle with the elastic angle increments (S-8.5) scaled by `s` ∈ [0, 1]: at 0 the
    /// bending does not feed back on the aerodynamics. Used by the trim continuation, which
    /// follows the flexible trim branch from the rigid trim (s = 0) to the model (s = 1).
    pub fn with_coupling_scale(&self, s: f64) -> Vehicle {
        let mut v = self.clone();
        for i in 0..3 {
            v.modes.nose_slope[i] *= s;
            v.modes.elevator_slope[i] *= s;
        }
        v
    }

    /// Number of active states: 5 + 2·modes.
    pub fn n_states(&self) -> usize {
        5 + 2 * self.params.modes as usize
    }

    /// Right-hand side ẋ = f(x, u), MODEL.md (S-9.1)-(S-9.8).
    #[inline]
    pub fn rhs(&self, x: &State, u: &Input) -> Result<State, ModelError> {
        self.eval_inner(x, u, false).map(|(xdot, _)| xdot)
    }

    /// Right-hand side and the intermediate quantities.
    pub fn evaluate(&self, x: &State, u: &Input) -> Result<(State, Intermediates), ModelError> {
        self.eval_inner(x, u, true).map(|(xdot, i)| (xdot, i.expect("requested")))
    }

    /// Right-hand side and the plant's diagnostic outputs, without allocating.
    pub fn outputs(&self, x: &State, u: &Input) -> Result<(State, Outputs), ModelError> {
        let mut out = Outputs::default();
        let xdot = self.eval_core(x, u, &mut out, false).map(|(xdot, _)| xdot)?;
        Ok((xdot, out))
    }

    fn eval_inner(&self, x: &State, u: &Input, want: bool) -> Result<(State, Option<Intermediates>), ModelError> {
        let mut out = Outputs::default();
        self.eval_core(x, u, &mut out, want)
    }

    fn eval_core(
        &self,
        x: &State,
        u: &Input,
        out: &mut Outputs,
        want: bool,
    ) -> Result<(State, Option<Intermediates>), ModelError> {
        let p = &self.params;
        let g = &self.geom;
        let md = &self.modes;
        check_inputs(x, u)?;
        let (v, alpha, q, h, theta) = (x[0], x[1], x[2], x[3], x[4]);
        let eta = [x[5], x[7], x[9]];
        let eta_dot = [x[6], x[8], x[10]];
        let (phi, delta_e) = (u[0], u[1]);

        // §2 freestream
        let air = us76(h)?;
        let free = Flow { mach: v / air.a, p: air.p, t: air.t };

        // (S-6.0), (S-8.5): elastic increments (zero for modes not kept)
        let mut alpha_f = alpha;
        let mut de_eff = delta_e;
        for i in 0..md.n {
            alpha_f += md.nose_slope[i] * eta[i];
            de_eff += md.elevator_slope[i] * eta[i];
        }

        // §6 panels; §7 engine between the inlet and the aftbody
        let (s, l_fore) = aero::forebody(free, alpha_f, p, g)?;
        let (st1, l_inlet) = aero::inlet(s, alpha_f, p, g)?;
        let (pu, l_upper) = aero::upper(free, alpha, p, g)?;
        let (pn, l_nac) = aero::nacelle(free, alpha, p, g)?;
        let eng = scramjet(st1, phi, v, free.p, p)?;
        let (aft, l_aft) = aero::aftbody(free.p, eng.exit.p, p, g);
        let (pcs, l_elev) = aero::elevator(free, alpha, de_eff, p)?;

        // (S-6.20), (S-6.21)
        let tot: Load = l_fore + l_inlet + l_upper + l_nac + l_aft + l_elev;
        let (sa, ca) = alpha.sin_cos();
        let lift = tot.fx * sa - tot.fz * ca;
        let drag = -tot.fx * ca - tot.fz * sa;
        let thrust = eng.thrust;

        // §9 equations of motion
        let r = p.R_E / (p.R_E + h);
        let grav = p.g0 * r * r;
        let gamma = theta - alpha;
        let (sg, cg) = gamma.sin_cos();
        let mut xdot = State::zeros();
        xdot[0] = (thrust * ca - drag) / p.m - grav * sg;
        xdot[1] = -(lift + thrust * sa) / (p.m * v) + q + (grav / v - v / (p.R_E + h)) * cg;
        xdot[2] = (tot.m + thrust * p.z_T) / p.I_yy;
        xdot[3] = v * sg;
        xdot[4] = q;

        // (S-8.6), (S-8.7)
        let qf = md.generalized_forces(s.p, pu, pn, eng.exit.p, aft.k, l_inlet.fz, l_elev.fz);
        let omega = p.omega();
        for i in 0..md.n {
            xdot[5 + 2 * i] = eta_dot[i];
            xdot[6 + 2 * i] = -2.0 * p.zeta * omega[i] * eta_dot[i] - omega[i] * omega[i] * eta[i] + qf[i];
        }

        for (i, d) in xdot.iter().enumerate() {
            if !d.is_finite() {
                return Err(ModelError::NonFinite {
                    quantity: "state derivative",
                    value: *d,
                    detail: format!("d{}/dt at x = {:?}, u = {:?}", STATE_NAMES[i], x.as_slice(), u.as_slice()),
                });
            }
        }

        *out = Outputs { mach: free.mach, gamma, thrust, lift, drag, pitching_moment: tot.m, choked: eng.choked };
        let inter = want.then(|| Intermediates {
            M_inf: free.mach,
            P_inf: free.p,
            T_inf: free.t,
            alpha_f,
            de_eff,
            Ps: s.p,
            Ms: s.mach,
            M1: st1.mach,
            P1: st1.p,
            T1: st1.t,
            Pu: pu,
            Pn: pn,
            Pcs_net: pcs,
            Pbar_aft: aft.p_bar,
            M3: eng.st3.mach,
            Me: eng.exit.mach,
            Pe: eng.exit.p,
            Te: eng.exit.t,
            choked: eng.choked,
            mdot: eng.mdot,
            Thrust: thrust,
            L: lift,
            D: drag,
            M_aero: tot.m,
            Q: (md.n > 0).then(|| qf[..md.n].to_vec()),
            gamma,
        });
        Ok((xdot, inter))
    }
}

/// Reject non-finite or out-of-domain states and inputs before any physics is evaluated.
#[inline]
fn check_inputs(x: &State, u: &Input) -> Result<(), ModelError> {
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(ModelError::InvalidInput { name: STATE_NAMES[i], value: *v, allowed: "a finite number" });
        }
    }
    if !(x[0] > 0.0) {
        return Err(ModelError::InvalidInput { name: "v", value: x[0], allowed: "a flight speed > 0 m/s" });
    }
    if !(u[0] >= 0.0 && u[0].is_finite()) {
        return Err(ModelError::InvalidInput {
            name: "phi",
            value: u[0],
            allowed: "a finite fuel equivalence ratio >= 0",
        });
    }
    if !u[1].is_finite() {
        return Err(ModelError::InvalidInput {
            name: "delta_e",
            value: u[1],
            allowed: "a finite elevator angle in rad",
        });
    }
    Ok(())
}
