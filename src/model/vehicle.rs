//! The vehicle: parameters plus what is precomputed from them, and the right-hand side of the
//! 11-state longitudinal equations of motion, MODEL.md §9 (seed Eq. (37)).
//!
//! State order `[v, alpha, q, h, theta, eta1, eta1_dot, eta2, eta2_dot, eta3, eta3_dot]`; the rigid
//! model (`modes = 0`) is the first five and its modal derivatives are zero. Modes beyond `modes`
//! are held at 0 and drop out of (S-8.5) and (S-8.7).

use super::aero::{self, Aftbody, Geometry, Load};
use super::atmosphere::us76;
use super::engine::{Scramjet, scramjet};
use super::error::ModelError;
use super::error::Surface;
use super::gas::{Angle, Flow, Freestream, theta_max};
use super::params::Params;
use super::real::Real;
use super::structure::Modes;
use nalgebra::SVector;
use num_dual::Dual64;
use serde::Serialize;

/// Number of states of the flexible model.
pub const N_STATES: usize = 11;
/// Number of inputs.
pub const N_INPUTS: usize = 2;
/// A state vector [v, alpha, q, h, theta, eta1, eta1_dot, eta2, eta2_dot, eta3, eta3_dot] (SI, angles in rad).
pub type State = SVector<f64, N_STATES>;
/// An input vector [phi, delta_e] (phi \[1\], delta_e \[rad\]).
pub type Input = SVector<f64, N_INPUTS>;

/// The state names, in the state order.
pub const STATE_NAMES: [&str; N_STATES] =
    ["v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"];
/// The input names, in the input order.
pub const INPUT_NAMES: [&str; N_INPUTS] = ["phi", "delta_e"];

/// Intermediate quantities of one evaluation, named as in `model-vectors.json`.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Intermediates {
    /// Free-stream Mach number \[1\].
    pub M_inf: f64,
    /// Free-stream pressure \[Pa\].
    pub P_inf: f64,
    /// Free-stream temperature \[K\].
    pub T_inf: f64,
    /// Forebody angle of attack α_f \[rad\].
    pub alpha_f: f64,
    /// Effective elevator deflection δe,eff \[rad\].
    pub de_eff: f64,
    /// Pressure behind the bow shock \[Pa\].
    pub Ps: f64,
    /// Mach number behind the bow shock \[1\].
    pub Ms: f64,
    /// Mach number at the inlet (station 1) \[1\].
    pub M1: f64,
    /// Pressure at the inlet \[Pa\].
    pub P1: f64,
    /// Temperature at the inlet \[K\].
    pub T1: f64,
    /// Upper surface pressure \[Pa\].
    pub Pu: f64,
    /// Nacelle pressure \[Pa\].
    pub Pn: f64,
    /// Net pressure on the elevator (control surface) \[Pa\].
    pub Pcs_net: f64,
    /// Mean aftbody pressure \[Pa\].
    pub Pbar_aft: f64,
    /// Mach number at the combustor exit (station 3) \[1\].
    pub M3: f64,
    /// Mach number at the nozzle exit \[1\].
    pub Me: f64,
    /// Pressure at the nozzle exit \[Pa\].
    pub Pe: f64,
    /// Temperature at the nozzle exit \[K\].
    pub Te: f64,
    /// Whether the combustor is thermally choked.
    pub choked: bool,
    /// Engine mass flow per unit span [kg/(s m)].
    pub mdot: f64,
    /// Thrust per unit span [N/m].
    pub Thrust: f64,
    /// Lift per unit span [N/m].
    pub L: f64,
    /// Drag per unit span [N/m].
    pub D: f64,
    /// Aerodynamic pitching moment about the CG per unit span [N m/m].
    pub M_aero: f64,
    /// Generalized forces (only the modes kept; empty for the rigid model).
    pub Q: Option<Vec<f64>>,
    /// Flight-path angle γ = θ − α \[rad\].
    pub gamma: f64,
}

/// The few outputs a co-simulation plant reports beside its state (no allocation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    /// Free-stream Mach number \[1\].
    pub mach: f64,
    /// Flight-path angle γ = θ − α \[rad\].
    pub gamma: f64,
    /// Thrust per unit span [N/m].
    pub thrust: f64,
    /// Lift per unit span [N/m].
    pub lift: f64,
    /// Drag per unit span [N/m].
    pub drag: f64,
    /// Aerodynamic pitching moment about the CG [N m/m].
    pub pitching_moment: f64,
    /// Whether the combustor is thermally choked.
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

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The modal data.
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
        let (xdot, _) = self.core(&x.data.0[0], &u.data.0[0])?;
        Ok(State::from(xdot))
    }

    /// Right-hand side and the intermediate quantities.
    pub fn evaluate(&self, x: &State, u: &Input) -> Result<(State, Intermediates), ModelError> {
        let (xdot, c) = self.core(&x.data.0[0], &u.data.0[0])?;
        let n = self.modes.n;
        let inter = Intermediates {
            M_inf: c.free.mach,
            P_inf: c.free.p,
            T_inf: c.free.t,
            alpha_f: c.alpha_f,
            de_eff: c.de_eff,
            Ps: c.s.p,
            Ms: c.s.mach,
            M1: c.st1.mach,
            P1: c.st1.p,
            T1: c.st1.t,
            Pu: c.pu,
            Pn: c.pn,
            Pcs_net: c.pcs,
            Pbar_aft: c.aft.p_bar,
            M3: c.eng.st3.mach,
            Me: c.eng.exit.mach,
            Pe: c.eng.exit.p,
            Te: c.eng.exit.t,
            choked: c.eng.choked,
            mdot: c.eng.mdot,
            Thrust: c.eng.thrust,
            L: c.lift,
            D: c.drag,
            M_aero: c.m_aero,
            Q: (n > 0).then(|| c.q[..n].to_vec()),
            gamma: c.gamma,
        };
        Ok((State::from(xdot), inter))
    }

    /// Right-hand side and the plant's diagnostic outputs, without allocating.
    pub fn outputs(&self, x: &State, u: &Input) -> Result<(State, Outputs), ModelError> {
        let (xdot, c) = self.core(&x.data.0[0], &u.data.0[0])?;
        let out = Outputs {
            mach: c.free.mach,
            gamma: c.gamma,
            thrust: c.eng.thrust,
            lift: c.lift,
            drag: c.drag,
            pitching_moment: c.m_aero,
            choked: c.eng.choked,
        };
        Ok((State::from(xdot), out))
    }

    /// The smallest margin to shock detachment at (x, u), MODEL.md (S-3.3): over the surfaces
    /// whose flow turns through an oblique shock (turning angle δ > 0), min (θ_max(M) − δ) \[rad\]
    /// and that surface. The turning angles are the panels' own ([`aero::freestream_turns`]: the
    /// lower forebody, the upper surface, the nacelle and the two elevator faces, at M∞), and the
    /// cowl's [`aero::cowl_turn`] on the forebody flow at M_s. A negative margin cannot occur: the model reports
    /// a detached shock as an error instead.
    pub fn detachment_margin(&self, x: &State, u: &Input) -> Result<(f64, Surface), ModelError> {
        let (_, i) = self.evaluate(x, u)?;
        let p = &self.params;
        let free = aero::freestream_turns(x[1], i.alpha_f, i.de_eff, p);
        let th_inf = theta_max(i.M_inf);
        let mut best = (theta_max(i.Ms) - aero::cowl_turn(p), Surface::Cowl);
        for (surface, delta) in free {
            if delta > 0.0 && th_inf - delta < best.0 {
                best = (th_inf - delta, surface);
            }
        }
        Ok(best)
    }

    /// The right-hand side and its exact directional derivative J·(dx, du), J = ∂f/∂(x, u), by one
    /// forward-mode pass in dual numbers ([`super::real`]): no step size and no truncation error;
    /// the iterative solves contribute through the implicit-function theorem. The value equals
    /// [`Vehicle::rhs`] to rounding (num-dual orders a few real-part operations differently). At a point where f is not differentiable (an atmosphere layer
    /// base, a surface at exactly zero turning, the choking limit) it is the derivative of the
    /// branch the value is computed on.
    pub fn rhs_tangent(&self, x: &State, u: &Input, dx: &State, du: &Input) -> Result<(State, State), ModelError> {
        let xd: [Dual64; N_STATES] = std::array::from_fn(|i| Dual64::new(x[i], dx[i]));
        let ud: [Dual64; N_INPUTS] = std::array::from_fn(|i| Dual64::new(u[i], du[i]));
        let (f, _) = self.core(&xd, &ud)?;
        let value = State::from(f.map(|d| d.re));
        let tangent = State::from(f.map(|d| d.eps));
        if let Some(i) = tangent.iter().position(|d| !d.is_finite()) {
            return Err(ModelError::NonFinite {
                quantity: "directional derivative",
                value: tangent[i],
                detail: format!(
                    "d(d{}/dt) at x = {:?}, u = {:?} (f is not differentiable there)",
                    STATE_NAMES[i],
                    x.as_slice(),
                    u.as_slice()
                ),
            });
        }
        Ok((value, tangent))
    }

    /// The model, generic over the scalar: `f64` for simulation, [`Dual64`] for derivatives.
    #[inline]
    fn core<T: Real>(&self, x: &[T; N_STATES], u: &[T; N_INPUTS]) -> Result<([T; N_STATES], Core<T>), ModelError> {
        let p = &self.params;
        let g = &self.geom;
        let md = &self.modes;
        check_inputs(&x.map(|v| v.re()), &u.map(|v| v.re()))?;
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
            alpha_f += eta[i] * md.nose_slope[i];
            de_eff += eta[i] * md.elevator_slope[i];
        }

        // §6 panels; §7 engine between the inlet and the aftbody. The angles whose sine and
        // cosine several of them share are computed once.
        let stream = Freestream::new(free);
        let alpha_a = Angle::new(alpha);
        let fore_a = Angle::new(aero::forebody_turn(alpha_f, p));
        let de_a = Angle::new(de_eff);
        let (s, l_fore) = aero::forebody(&stream, &fore_a, p, g)?;
        let (st1, l_inlet) = aero::inlet(s, &fore_a, p, g)?;
        let (pu, l_upper) = aero::upper(&stream, alpha, p, g)?;
        let (pn, l_nac) = aero::nacelle(&stream, &alpha_a, p, g)?;
        let eng = scramjet(st1, phi, v, free.p, p)?;
        let (aft, l_aft) = aero::aftbody(free.p, eng.exit.p, p, g);
        let (pcs, l_elev) = aero::elevator(&stream, &alpha_a, &de_a, p)?;

        // (S-6.20), (S-6.21)
        let tot: Load<T> = l_fore + l_inlet + l_upper + l_nac + l_aft + l_elev;
        let (sa, ca) = (alpha_a.sin, alpha_a.cos);
        let lift = tot.fx * sa - tot.fz * ca;
        let drag = -tot.fx * ca - tot.fz * sa;
        let thrust = eng.thrust;

        // §9 equations of motion
        let r = T::c(p.R_E) / (h + p.R_E);
        let grav = r * r * p.g0;
        let gamma = theta - alpha;
        let (sg, cg) = gamma.sin_cos();
        let mut xdot = [T::zero(); N_STATES];
        xdot[0] = (thrust * ca - drag) / p.m - grav * sg;
        xdot[1] = -(lift + thrust * sa) / (v * p.m) + q + (grav / v - v / (h + p.R_E)) * cg;
        xdot[2] = (tot.m + thrust * p.z_T) / p.I_yy;
        xdot[3] = v * sg;
        xdot[4] = q;

        // (S-8.6), (S-8.7)
        let qf = md.generalized_forces(s.p, pu, pn, eng.exit.p, aft.k, l_inlet.fz, l_elev.fz);
        let omega = p.omega();
        for i in 0..md.n {
            xdot[5 + 2 * i] = eta_dot[i];
            xdot[6 + 2 * i] = eta_dot[i] * (-2.0 * p.zeta * omega[i]) - eta[i] * (omega[i] * omega[i]) + qf[i];
        }

        for (i, d) in xdot.iter().enumerate() {
            if !d.re().is_finite() {
                return Err(ModelError::NonFinite {
                    quantity: "state derivative",
                    value: d.re(),
                    detail: format!(
                        "d{}/dt at x = {:?}, u = {:?}",
                        STATE_NAMES[i],
                        x.map(|v| v.re()),
                        u.map(|v| v.re())
                    ),
                });
            }
        }
        let core =
            Core { free, alpha_f, de_eff, s, st1, pu, pn, pcs, aft, eng, lift, drag, m_aero: tot.m, q: qf, gamma };
        Ok((xdot, core))
    }
}

/// Every intermediate quantity of one evaluation, in the model's scalar type.
struct Core<T> {
    free: Flow<T>,
    alpha_f: T,
    de_eff: T,
    s: Flow<T>,
    st1: Flow<T>,
    pu: T,
    pn: T,
    pcs: T,
    aft: Aftbody<T>,
    eng: Scramjet<T>,
    lift: T,
    drag: T,
    m_aero: T,
    q: [T; 3],
    gamma: T,
}

/// Reject non-finite or out-of-domain states and inputs before any physics is evaluated.
#[inline]
fn check_inputs(x: &[f64; N_STATES], u: &[f64; N_INPUTS]) -> Result<(), ModelError> {
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(ModelError::InvalidInput { name: STATE_NAMES[i], value: *v, allowed: "a finite number" });
        }
    }
    if !(x[0] > 0.0) {
        return Err(ModelError::InvalidInput { name: "v", value: x[0], allowed: "a flight speed > 0 m/s" });
    }
    for (i, name) in INPUT_NAMES.iter().enumerate() {
        input_range(i, u[i]).map_err(|allowed| ModelError::InvalidInput { name, value: u[i], allowed })?;
    }
    Ok(())
}

/// The range of input `i` (0 φ, 1 δe): φ a finite fuel equivalence ratio >= 0, δe a finite
/// deflection. `Err` holds what is allowed. The one definition: the model's input check, the run
/// settings' ([`crate::settings::input_range`]: the `--inputs` table, the plant FMU's inputs).
pub fn input_range(i: usize, v: f64) -> Result<(), &'static str> {
    match i {
        0 if v.is_finite() && v >= 0.0 => Ok(()),
        0 => Err("a finite fuel equivalence ratio >= 0"),
        1 if v.is_finite() => Ok(()),
        1 => Err("a finite deflection in rad"),
        _ => unreachable!("input {i}: the plant has two inputs, phi (0) and delta_e (1)"),
    }
}
