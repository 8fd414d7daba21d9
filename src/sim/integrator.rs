//! Dormand-Prince 5(4) with error control, restarted at every communication point; for the
//! flexible model in Lawson's integrating-factor form about a linearization that follows the
//! flight.
//!
//! **Method.** With the input held over an interval, ẋ = f(x, u) = c(u) + L (x − x_ref) + R(x),
//! where L is the exact Jacobian at the reference, c(u) its affine part and R the remainder,
//! second order in the deviation. The affine and linear parts are integrated exactly (the
//! matrix exponentials e^{±L c_i dt} of the stage offsets), and Runge-Kutta only sees R, which is
//! small and varies on the rigid body's time scale. The aeroelastic oscillators (up to
//! 97.8 rad/s, ω h = 0.49 at 5 ms) then no longer set the step size: 8.1 instead of 13.5
//! right-hand sides per 5 ms interval at the same tolerance (1e-9), with a smaller error. Step sizes are
//! h/2^k (halved on rejection, doubled when the estimate allows and the step lands on the coarser
//! grid), so the exponentials of each level are computed once per reference. A factor built on
//! the structural oscillators alone was measured first (that code was not kept) and was worse
//! than plain Dormand-Prince: the aerodynamic stiffness moves the first mode from 22.2 to
//! 17.6 rad/s, and the pulled-back forcing then oscillates at the sum frequency. The rigid
//! model (and `modal_split: false`) runs plain Dormand-Prince.
//!
//! **The reference follows the flight.** The split starts at the plant's trim (the caller's
//! reference point). At each communication point where v, α or h has moved more than one
//! per-state scale unit from the reference ([`RELINEARIZE_DEVIATION`]), it is linearized again at
//! the current state and input (the affine part then carries f there, which need not vanish).
//! Held at the start trim, R grows with the distance flown, and a flight that a controller
//! designed elsewhere brings to its own design point (the campaigns' off-design starts) or a
//! commanded climb took two steps per interval instead of one. The decision is a function of the
//! state at the communication point, so it is the same in every engine that calls this
//! integrator (the native loops, the plant FMU), and the FMU state carries the current reference
//! ([`Dopri5::split_reference`]).
//!
//! **Tolerance.** The error of each step is measured against the per-state scale s of MODEL.md
//! (S-10.5) (s = (10 m/s, 0.01 rad, 0.01 rad/s, 10 m, 0.01 rad, 0.1, 1/s, ...)): a step is
//! accepted when max_i |err_i| / (tol · s_i) ≤ 1. The default tolerance 1e-8 was chosen by
//! measurement against a plain Dormand-Prince reference at tolerance 1e-14 (`cargo run --release
//! --example accuracy`, docs/model.md "Integrator accuracy"). A 5 ms step along the flexible closed loop
//! is then within 3.9e-10 of s, and the whole 30 s loop within 8.3e-10 of s, at 7.1 right-hand
//! sides per step; the campaigns' off-design flights (Ma 7.8 and 8.2 starts, the Ma 8 LQR) within
//! 7.3e-9 and 2.5e-9 over 30 s (`tests/integrator.rs` asserts all four against DOP853). The
//! bounds (1e-8 per step, issue 6; 1e-7 over 30 s) hold with more than 10x margin, and the
//! errors are smaller than those of the former default (plain, 1e-9: 8.3e-10 and 2.2e-8 at 13.5
//! per step). 1e-9 costs 15 % more.
//!
//! A stage that leaves the model's domain (a detached shock, say) is not an answer: the step is
//! retried with a quarter of the size; only when the step size has shrunk below 1e-9 of the
//! interval is the domain error reported, with the state left at the start of the interval.

use crate::model::vehicle::Outputs;
use crate::model::{Input, ModelError, N_STATES, State, Vehicle};
use nalgebra::SMatrix;

/// Integrator settings (FMU parameters `tolerance`, `max_steps`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorSettings {
    /// Error tolerance relative to the per-state scale.
    pub tolerance: f64,
    /// Maximum number of accepted + rejected steps per call before giving up (a step the model
    /// cannot complete in that many is reported, so no call can take more than a few seconds;
    /// a 100 s communication step needs about 40 000).
    pub max_steps: usize,
    /// Integrate the aeroelastic modes exactly by the modal integrating factor
    /// ([`Dopri5::with_modal_split`]) where the caller provides a reference point; `false` is
    /// plain Dormand-Prince (the independent reference of `examples/accuracy.rs`).
    #[serde(default = "yes")]
    pub modal_split: bool,
    /// Linearize the modal split again as the flight moves away from its reference
    /// ([`RELINEARIZE_DEVIATION`]); `false` holds it at the caller's reference point (the method
    /// before it followed the flight, kept for the measurements that compare the two:
    /// `examples/profile_rhs.rs`, `tests/integrator.rs`).
    #[serde(default = "yes")]
    pub follow: bool,
}

fn yes() -> bool {
    true
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        IntegratorSettings { tolerance: 1e-8, max_steps: 100_000, modal_split: true, follow: true }
    }
}

/// The per-state scale the error is weighed with (defined with the verdict, which measures
/// with it too).
use super::verdict::SCALE;

/// The error-controlled integrator with its step-size memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5 {
    /// Tolerance and step limit.
    pub settings: IntegratorSettings,
    /// Step size proposed for the next interval (0 = pick one).
    pub dt_next: f64,
    /// Right-hand-side evaluations so far.
    pub evaluations: u64,
    /// The distinct communication steps h seen so far (at most [`MAX_STEP_SIZES`] + 1). Each
    /// needs its own exponentials (about 50 µs per h/2^k level), so a host that keeps changing
    /// h would pay that on most steps: with more than [`MAX_STEP_SIZES`] distinct h the split is
    /// dropped and the plain method continues. A function of the call history only (kept in the
    /// FMU state), so a restored run takes the same path.
    pub step_sizes: Vec<f64>,
    /// The aeroelastic oscillators integrated exactly (Lawson's integrating factor), if set.
    split: Option<Box<ModalSplit>>,
    /// Why the modal split was asked for ([`Dopri5::for_plant`]) but could not be set up. The
    /// plain method then runs at a tenth of the tolerance, as after the split is dropped.
    fallback: Option<String>,
}

/// How far, in units of the per-state scale ([`SCALE`]: 10 m/s, 0.01 rad, 10 m), the flight may
/// move from the modal split's reference in v, α or h before the split is linearized again at
/// the communication point. `cargo run --release --example profile_rhs -- evals` prints the
/// right-hand sides per 5 ms interval and the re-linearizations, following and held
/// ([`IntegratorSettings::follow`]): held at the start trim, a flight from Ma 7.8 or 8.2 that the
/// Ma 8 LQR brings to its design point took about 13 instead of 7.3 (the remainder's error at one
/// 5 ms step then just exceeds the tolerance, and every interval takes two); following at one
/// scale unit, 7.1 to 7.3 at some ten re-linearizations per 30 s flight
/// (`tests/integrator.rs::off_design_flights_follow_the_flight_and_match_dop853` asserts both
/// sides). The tracking climb went from 11.9 to 7.0 (the changelog, 2026-12-24). Two units were
/// tried while choosing and left some starts at 9 to 10 (not kept as a setting). The states that
/// set the aerodynamics (v, α, h) decide; q, θ and the modes only move the point within them.
pub const RELINEARIZE_DEVIATION: f64 = 1.0;

/// The states whose distance from the split's reference decides ([`RELINEARIZE_DEVIATION`]):
/// v, α, h.
const RELINEARIZE_STATES: [usize; 3] = [0, 1, 3];

/// Distinct communication steps served with the modal split.
pub const MAX_STEP_SIZES: usize = 8;

/// Two step sizes the exponential cache treats as one (relative 1e-12).
#[inline]
fn same_step(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

type M6 = SMatrix<f64, N_STATES, N_STATES>;

/// Stage offsets c of Dormand-Prince 5(4) that need an exponential (c = 0 needs none).
const C_EXP: [f64; 5] = [C2, C3, C4, C5, 1.0];

/// The finest step level: dt ≥ h/2^30 (about 1e-9 h, as for the plain method); positions are
/// counted in units of h/2^K_MAX.
const K_MAX: u32 = 40;

/// How many step sizes keep their exponentials.
const CACHE_LEVELS: usize = 48;

/// The linear modal block split off by the integrating factor.
#[derive(Debug, Clone, PartialEq)]
struct ModalSplit {
    /// L = ∂f/∂x, the exact Jacobian at the reference point: the aeroelastic oscillators (the
    /// structural ones with the aerodynamic stiffness and damping) and all their couplings with
    /// the rigid-body states, so that no fast oscillation is left in the forcing.
    l: M6,
    /// The reference state: L acts on the deviation from it, so that the forcing vanishes there
    /// (an affine split; with L x the constant part L x*, pulled back by e^{−Lτ}, would
    /// oscillate at the modal frequencies).
    x_ref: State,
    /// The affine part's data: f(x_ref, u_ref), u_ref and B = ∂f/∂u there, so that
    /// c(u) = f(x_ref, u_ref) + B (u − u_ref) costs no evaluation (the remainder keeps the rest).
    f_ref: State,
    u_ref: Input,
    b: SMatrix<f64, N_STATES, 2>,
    /// L⁻¹, to put the affine part exactly into the linear one (None if L is singular).
    l_inv: Option<M6>,
    /// Per step size dt: e^{L c dt} and e^{−L c dt} for c in [`C_EXP`].
    cache: Vec<(f64, [M6; 5], [M6; 5])>,
}

impl ModalSplit {
    /// The split linearized at (`x_ref`, `u_ref`): L and B by exact derivatives
    /// ([`Vehicle::rhs_tangent`]), f there, and L⁻¹. Fails where the point is outside the model's
    /// domain or its linearization is not finite.
    fn at(veh: &Vehicle, x_ref: &State, u_ref: &Input) -> Result<ModalSplit, ModelError> {
        let mut l = M6::zeros();
        let mut b = SMatrix::<f64, N_STATES, 2>::zeros();
        let mut f_ref = State::zeros();
        for j in 0..veh.n_states() + 2 {
            let (mut dx, mut du) = (State::zeros(), Input::zeros());
            if j < veh.n_states() {
                dx[j] = 1.0;
            } else {
                du[j - veh.n_states()] = 1.0;
            }
            let (f, col) = veh.rhs_tangent(x_ref, u_ref, &dx, &du)?;
            f_ref = f;
            if j < veh.n_states() {
                l.set_column(j, &col);
            } else {
                b.set_column(j - veh.n_states(), &col);
            }
        }
        if let Some(v) = l.iter().chain(b.iter()).chain(f_ref.iter()).find(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                quantity: "the linearization of the modal split",
                value: *v,
                detail: format!("the reference point x = {:?}, u = {:?}", x_ref.as_slice(), u_ref.as_slice()),
            });
        }
        let l_inv = l.try_inverse().filter(|m| m.iter().all(|v| v.is_finite()));
        Ok(ModalSplit { l, x_ref: *x_ref, f_ref, u_ref: *u_ref, b, l_inv, cache: Vec::new() })
    }

    /// The cache slot of step size `dt`, computing its exponentials on first use.
    fn level(&mut self, dt: f64) -> usize {
        // A step size within 1e-12 of a cached one uses its exponentials: hosts whose
        // communication times carry rounding (integer nanoseconds, accumulated sums) pass h that
        // differ in the last bits, and the mismatch perturbs the method by 1e-12 relative, far
        // below any tolerance.
        if let Some(i) = self.cache.iter().position(|(d, _, _)| same_step(*d, dt)) {
            return i;
        }
        let fwd = C_EXP.map(|c| (self.l * (c * dt)).exp());
        let inv = C_EXP.map(|c| (self.l * (-c * dt)).exp());
        if self.cache.len() == CACHE_LEVELS {
            self.cache.remove(0);
        }
        self.cache.push((dt, fwd, inv));
        self.cache.len() - 1
    }
}

/// e v, summed as nalgebra's `e * v` sums it (its `gemv`: y = e₀ v₀, then y += e_j v_j column
/// by column), so bit for bit the same, but inlined into the step: the matrix-vector products
/// were 6 % of a campaign flight as calls into nalgebra (issue 27).
#[inline(always)]
fn apply(e: &M6, v: &State) -> State {
    let (m, v) = (&e.data.0, &v.data.0[0]);
    let mut y = [0.0; N_STATES];
    for i in 0..N_STATES {
        y[i] = m[0][i] * v[0];
    }
    for j in 1..N_STATES {
        for i in 0..N_STATES {
            y[i] += m[j][i] * v[j];
        }
    }
    State::from(y)
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

impl Dopri5 {
    /// An integrator with these settings.
    pub fn new(settings: IntegratorSettings) -> Self {
        Dopri5 { settings, dt_next: 0.0, evaluations: 0, step_sizes: Vec::new(), split: None, fallback: None }
    }

    /// The plant's integrator: the modal split linearized at (`x_ref`, `u_ref`) when the model
    /// has modes and `settings.modal_split` is on. Where the split cannot be set up (the
    /// reference is outside the model's domain, or its linearization is not finite or not
    /// invertible), plain Dormand-Prince at a tenth of the tolerance, which keeps the split's
    /// accuracy ([`Dopri5::fallback`] says why; callers log it once).
    pub fn for_plant(settings: IntegratorSettings, veh: &Vehicle, x_ref: &State, u_ref: &Input) -> Self {
        match Dopri5::new(settings).with_modal_split(veh, x_ref, u_ref) {
            Ok(integ) => integ,
            Err(e) => Dopri5 {
                fallback: Some(format!(
                    "the modal integrating factor cannot be set up at the reference point ({e}); plain \
                     Dormand-Prince 5(4) at a tenth of the tolerance ({:e}) is used instead",
                    0.1 * settings.tolerance
                )),
                ..Dopri5::new(settings)
            },
        }
    }

    /// Why the requested modal split is not in use ([`Dopri5::for_plant`]), if it is not.
    pub fn fallback(&self) -> Option<&str> {
        self.fallback.as_deref()
    }

    /// 1/(tol·s_i) for the first `n` states (the error norm's weights). After the split has been
    /// dropped, or where it could not be set up, the plain method runs at a tenth of the
    /// tolerance, which gives it the split's
    /// accuracy over a 30 s loop (docs/model.md "Integrator accuracy": plain at 1e-9 is within 2.2e-8
    /// of the scale, plain at 1e-8 only within 2.1e-7).
    fn inv_scale(&self, n: usize) -> [f64; N_STATES] {
        let tol = if self.split_dropped() || self.fallback.is_some() {
            0.1 * self.settings.tolerance
        } else {
            self.settings.tolerance
        };
        let mut w = [0.0; N_STATES];
        for i in 0..n {
            w[i] = 1.0 / (tol * SCALE[i]);
        }
        w
    }

    /// The split was set up and then dropped (too many distinct communication steps).
    fn split_dropped(&self) -> bool {
        self.step_sizes.len() > MAX_STEP_SIZES
    }

    fn too_many_steps(&self, h: f64) -> ModelError {
        ModelError::NoConvergence {
            equation: if self.split.is_some() {
                "plant integration (Dormand-Prince 5(4), modal integrating factor)"
            } else {
                "plant integration (Dormand-Prince 5(4))"
            },
            what: "too many steps",
            detail: format!("{} steps within a {h} s interval", self.settings.max_steps),
        }
    }

    /// Whether the modal split is in use.
    pub fn modal_split_active(&self) -> bool {
        self.split.is_some()
    }

    /// Integrate the aeroelastic modes of `veh` exactly: their linear block L at (x_ref, u_ref)
    /// (exact derivatives, [`Vehicle::rhs_tangent`]) is factored out (Lawson's method), so the
    /// Runge-Kutta stages only see the forcing N(x) = f(x) − L x_m, which varies on the rigid
    /// body's time scale. Step sizes are h/2^k, so the exponentials of each are computed once.
    /// Without modes nothing changes. Any reference gives the same solution (to the tolerance);
    /// the trim makes the forcing smallest. Fails where the reference is outside the model's
    /// domain or its linearization is not finite ([`Dopri5::for_plant`] falls back).
    pub fn with_modal_split(mut self, veh: &Vehicle, x_ref: &State, u_ref: &Input) -> Result<Self, ModelError> {
        if veh.params().modes == 0 || !self.settings.modal_split {
            return Ok(self);
        }
        self.split = Some(Box::new(ModalSplit::at(veh, x_ref, u_ref)?));
        Ok(self)
    }

    /// The point the modal split is linearized at now, if the split is in use: the reference it
    /// was set up with, or the point of its last re-linearization ([`RELINEARIZE_DEVIATION`]).
    /// The FMU state carries it, so that a restored run takes the same path.
    pub fn split_reference(&self) -> Option<(State, Input)> {
        self.split.as_ref().map(|sp| (sp.x_ref, sp.u_ref))
    }

    /// Put the modal split back at (`x_ref`, `u_ref`), a point [`Dopri5::split_reference`] gave
    /// (restoring a saved run); its exponentials are computed again on first use, to the same
    /// bits. Fails where the split is not in use or cannot be set up there.
    pub fn restore_split_reference(&mut self, veh: &Vehicle, x_ref: &State, u_ref: &Input) -> Result<(), ModelError> {
        if self.split.is_none() {
            return Err(ModelError::NoConvergence {
                equation: "plant integration (Dormand-Prince 5(4))",
                what: "no modal split to restore",
                detail: "the saved run had a modal split reference but this integrator has no split".into(),
            });
        }
        self.split = Some(Box::new(ModalSplit::at(veh, x_ref, u_ref)?));
        Ok(())
    }

    /// At a communication point: linearize the split again at (`x`, `u`) when the flight has
    /// moved more than [`RELINEARIZE_DEVIATION`] from its reference. Where the new point cannot
    /// be linearized, the old split stays (the method stays exact; only the remainder the
    /// stages see is larger), and the next interval tries again: a cost (13 tangent passes per
    /// interval, about the price of two intervals) while the state stays there, not a change of
    /// path. A flight that moves a scale unit per interval (|α̇| above 2 rad/s at 5 ms, which the
    /// verdict's q limit ends first) is linearized at every interval; with a 0.5 s host step a
    /// climb of 20 m/s does that, at about a fifth of the interval's own cost.
    fn follow(&mut self, veh: &Vehicle, x: &State, u: &Input) {
        let Some(sp) = self.split.as_ref().filter(|_| self.settings.follow) else { return };
        let moved = RELINEARIZE_STATES.iter().any(|&i| (x[i] - sp.x_ref[i]).abs() > RELINEARIZE_DEVIATION * SCALE[i]);
        if moved && let Ok(next) = ModalSplit::at(veh, x, u) {
            self.split = Some(Box::new(next));
        }
    }

    /// Integrate ẋ = f(x, u) with u held over [0, h]. On error `x` is unchanged. Returns the
    /// plant's diagnostic outputs at the end state, from the last stage (first-same-as-last, so
    /// they cost no extra evaluation).
    pub fn integrate(&mut self, veh: &Vehicle, x: &mut State, u: &Input, h: f64) -> Result<Outputs, ModelError> {
        if self.split.is_some()
            && !self.step_sizes.iter().any(|s| same_step(*s, h))
            && self.step_sizes.len() <= MAX_STEP_SIZES
        {
            self.step_sizes.push(h);
        }
        if self.step_sizes.len() > MAX_STEP_SIZES {
            self.split = None;
        }
        if self.split.is_some() {
            self.follow(veh, x, u);
            // The exponentials are those of the first h seen that this one equals to 1e-12
            // ([`same_step`]): a host whose times carry rounding gets the same factors at every
            // step, also after the split has been linearized again and its cache emptied.
            let h_exp = self.step_sizes.iter().copied().find(|s| same_step(*s, h)).unwrap_or(h);
            return self.integrate_split(veh, x, u, h, h_exp);
        }
        let n = veh.n_states();
        let inv_scale = self.inv_scale(n);
        let mut y = *x;
        let mut t = 0.0;
        let mut dt = if self.dt_next > 0.0 { self.dt_next.min(h) } else { (h * 0.1).min(1e-3) };
        if !(dt > 0.0) {
            // h so small that a tenth of it underflows (subnormal h): take it in one step.
            dt = h;
        }
        let mut k1 = veh.rhs(&y, u)?;
        let mut evals = 1u64;
        let mut steps = 0usize;
        let mut last_err: Option<ModelError> = None;
        let mut proposal = dt;
        let mut outputs = Outputs::default();
        while t < h {
            steps += 1;
            if steps > self.settings.max_steps {
                self.evaluations += evals;
                return Err(self.too_many_steps(h));
            }
            let last = t + dt >= h * (1.0 - 1e-12) || !(dt > 0.0);
            let dt_try = if last { h - t } else { dt };
            match self.try_step(veh, &y, &k1, u, dt_try, &inv_scale[..n], &mut evals) {
                Ok((y_new, k7, out, err)) => {
                    if err <= 1.0 {
                        t = if last { h } else { t + dt_try };
                        y = y_new;
                        k1 = k7;
                        outputs = out;
                        let fac = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
                        if !last || dt_try >= dt * 0.5 {
                            proposal = dt_try * fac;
                        }
                        dt = dt_try * fac;
                    } else {
                        dt = dt_try * (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
                    }
                }
                Err(e) => {
                    last_err = Some(e);
                    dt = dt_try * 0.25;
                }
            }
            if dt < 1e-9 * h {
                self.evaluations += evals;
                return Err(last_err.unwrap_or(ModelError::NoConvergence {
                    equation: "plant integration (Dormand-Prince 5(4))",
                    what: "step size underflow",
                    detail: format!("t = {t} within a {h} s interval"),
                }));
            }
        }
        self.evaluations += evals;
        self.dt_next = proposal;
        *x = y;
        Ok(outputs)
    }

    /// [`Dopri5::integrate`] with the modal integrating factor: step sizes h/2^k (halved on a
    /// rejection or a domain error, doubled when the error estimate allows it and the step lands
    /// on the coarser grid), so that the exponentials are reused; those of level k are the ones
    /// of `h_exp`/2^k (`h_exp` equals h to 1e-12).
    fn integrate_split(
        &mut self,
        veh: &Vehicle,
        x: &mut State,
        u: &Input,
        h: f64,
        h_exp: f64,
    ) -> Result<Outputs, ModelError> {
        let n = veh.n_states();
        let inv_scale = self.inv_scale(n);
        let sp = self.split.as_ref().expect("split");
        let (l, x_ref) = (sp.l, sp.x_ref);
        // With the input held, ẋ = c + L d + R(d) for d = x − x_ref, the affine part
        // c = f(x_ref, u_ref) + B (u − u_ref) and R the remainder (second order in d and u − u_ref).
        // The affine part is exact in w = d − d_eq with L d_eq = −c: ẇ = L w + R(d), so the
        // stages only see R.
        let c = sp.f_ref + sp.b * (u - sp.u_ref);
        let d_eq = sp.l_inv.map(|li| -(li * c)).filter(|d| d.iter().all(|v| v.is_finite()));
        let (d_eq, c) = match d_eq {
            Some(d) => (d, c),
            None => (State::zeros(), State::zeros()),
        };
        let base = x_ref + d_eq;
        let forcing = |w: &State| -> Result<(State, Outputs), ModelError> {
            let (f, out) = veh.outputs(&(w + base), u)?;
            Ok((f - c - apply(&l, &(w + d_eq)), out))
        };
        // Level k: dt = h / 2^k. The first interval starts at dt <= 5 ms, later ones where the
        // last one ended.
        let start_dt = if self.dt_next > 0.0 { self.dt_next } else { 0.005 };
        let mut k = (h / start_dt).log2().ceil().clamp(0.0, 30.0) as u32;
        let mut y = *x - base;
        // The first stage at x itself (not at y + base, which can differ in the last bit): a
        // domain error at the interval's start is then that of (x, u), as the plain method
        // reports it.
        let mut k1 = veh.outputs(x, u)?.0 - c - apply(&l, &(y + d_eq));
        let mut evals = 1u64;
        let mut steps = 0usize;
        // Position in units of h/2^K_MAX: exact, so the interval ends exactly at h.
        let mut pos: u64 = 0;
        let mut last_err: Option<ModelError> = None;
        let mut outputs = Outputs::default();
        while pos < 1u64 << K_MAX {
            steps += 1;
            if steps > self.settings.max_steps {
                self.evaluations += evals;
                return Err(self.too_many_steps(h));
            }
            let dt = h * 0.5f64.powi(k as i32);
            if k > 30 || dt == 0.0 {
                let t = h * pos as f64 / (1u64 << K_MAX) as f64;
                self.evaluations += evals;
                return Err(last_err.unwrap_or(ModelError::NoConvergence {
                    equation: "plant integration (Dormand-Prince 5(4), modal integrating factor)",
                    what: "step size underflow",
                    detail: format!("t = {t} within a {h} s interval"),
                }));
            }
            let slot = self.split.as_mut().expect("split").level(h_exp * 0.5f64.powi(k as i32));
            let (_, fwd, inv) = &self.split.as_ref().expect("split").cache[slot];
            match lawson_step(&forcing, fwd, inv, &y, &k1, dt, &inv_scale[..n], &mut evals) {
                Ok((y_new, k7, out, err)) if err <= 1.0 => {
                    pos += 1u64 << (K_MAX - k);
                    y = y_new;
                    k1 = k7;
                    outputs = out;
                    // Doubling multiplies a 5th-order error by 32: allowed below 0.6/32, on the grid.
                    if k > 0 && err <= 0.6 / 32.0 && pos % (1u64 << (K_MAX - k + 1)) == 0 {
                        k -= 1;
                    }
                }
                Ok(_) => k += 1,
                Err(e) => {
                    last_err = Some(e);
                    k += 2;
                }
            }
        }
        self.evaluations += evals;
        self.dt_next = h * 0.5f64.powi(k as i32);
        *x = y + base;
        Ok(outputs)
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn try_step(
        &self,
        veh: &Vehicle,
        y: &State,
        k1: &State,
        u: &Input,
        dt: f64,
        inv_scale: &[f64],
        evals: &mut u64,
    ) -> Result<(State, State, Outputs, f64), ModelError> {
        let _ = (C2, C3, C4, C5);
        let k2 = veh.rhs(&(y + k1 * (dt * A21)), u)?;
        let k3 = veh.rhs(&(y + (k1 * A31 + k2 * A32) * dt), u)?;
        let k4 = veh.rhs(&(y + (k1 * A41 + k2 * A42 + k3 * A43) * dt), u)?;
        let k5 = veh.rhs(&(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * dt), u)?;
        let k6 = veh.rhs(&(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * dt), u)?;
        let y_new = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * dt;
        let (k7, out) = veh.outputs(&y_new, u)?;
        *evals += 6;
        let e = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * dt;
        let mut err: f64 = 0.0;
        for (i, s) in inv_scale.iter().enumerate() {
            err = err.max((e[i] * s).abs());
        }
        Ok((y_new, k7, out, err))
    }
}

/// One Lawson-Dormand-Prince step: the method runs on y(τ) = e^{−Lτ} x(τ), y′ = e^{−Lτ} N(e^{Lτ} y);
/// stage i is evaluated at X_i = e^{L c_i dt} Y_i and contributes K_i = e^{−L c_i dt} N(X_i); the
/// new state and the error estimate are mapped back with e^{L dt}. Returns the new state, N there
/// (the next step's first stage), the outputs there and the scaled error.
#[allow(clippy::too_many_arguments)]
#[inline]
fn lawson_step(
    forcing: &impl Fn(&State) -> Result<(State, Outputs), ModelError>,
    fwd: &[M6; 5],
    inv: &[M6; 5],
    y: &State,
    k1: &State,
    dt: f64,
    inv_scale: &[f64],
    evals: &mut u64,
) -> Result<(State, State, Outputs, f64), ModelError> {
    // Stage s at Y: X = e^{L c_s dt} Y, N(X) and K = e^{−L c_s dt} N(X), and X (the last
    // stage's X is the new state: not computed twice).
    let stage = |s: usize, yy: State| -> Result<(State, State, Outputs, State), ModelError> {
        let x = apply(&fwd[s], &yy);
        let (f, out) = forcing(&x)?;
        Ok((apply(&inv[s], &f), f, out, x))
    };
    let k2 = stage(0, y + k1 * (dt * A21))?.0;
    let k3 = stage(1, y + (k1 * A31 + k2 * A32) * dt)?.0;
    let k4 = stage(2, y + (k1 * A41 + k2 * A42 + k3 * A43) * dt)?.0;
    let k5 = stage(3, y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * dt)?.0;
    let k6 = stage(4, y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * dt)?.0;
    let y_new = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * dt;
    let (k7, n7, out, x_new) = stage(4, y_new)?;
    *evals += 6;
    let e = apply(&fwd[4], &((k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * dt));
    let mut err: f64 = 0.0;
    for (i, s) in inv_scale.iter().enumerate() {
        err = err.max((e[i] * s).abs());
    }
    Ok((x_new, n7, out, err))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::trim;
    use crate::model::Params;

    /// Where the modal split cannot be set up (here: a reference point whose elevator shock has
    /// detached), the plant's integrator says why and runs plain Dormand-Prince at a tenth of the
    /// tolerance: bit for bit the plain method at tol/10, not at tol.
    #[test]
    fn fallback_runs_plain_at_a_tenth_of_the_tolerance() {
        let veh = Vehicle::new(Params::default()).unwrap();
        let t = trim(&veh, 8.0, 26000.0).unwrap();
        let bad_u = Input::new(t.u[0], 1.2);
        assert!(Dopri5::new(IntegratorSettings::default()).with_modal_split(&veh, &t.x, &bad_u).is_err());
        let settings = IntegratorSettings::default();
        let mut fallback = Dopri5::for_plant(settings, &veh, &t.x, &bad_u);
        let why = fallback.fallback().expect("a fallback").to_owned();
        assert!(why.contains("elevator windward shock detaches") && why.contains("tenth of the tolerance"), "{why}");
        assert!(!fallback.modal_split_active());
        let tight = IntegratorSettings { tolerance: 0.1 * settings.tolerance, modal_split: false, ..settings };
        let loose = IntegratorSettings { modal_split: false, ..settings };
        let (mut a, mut b, mut c) = (t.x, t.x, t.x);
        a[0] += 10.0;
        b[0] += 10.0;
        c[0] += 10.0;
        let (mut plain_tight, mut plain_loose) = (Dopri5::new(tight), Dopri5::new(loose));
        for _ in 0..20 {
            fallback.integrate(&veh, &mut a, &t.u, 0.005).unwrap();
            plain_tight.integrate(&veh, &mut b, &t.u, 0.005).unwrap();
            plain_loose.integrate(&veh, &mut c, &t.u, 0.005).unwrap();
        }
        assert_eq!(a, b);
        assert_ne!(a, c);
        // A good reference sets the split up, with no fallback.
        let ok = Dopri5::for_plant(settings, &veh, &t.x, &t.u);
        assert!(ok.modal_split_active() && ok.fallback().is_none());
    }
}
