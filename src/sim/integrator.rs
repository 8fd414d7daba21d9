//! Dormand-Prince 5(4) with error control, restarted at every communication point.
//!
//! The error of each step is measured against the per-state scale s of MODEL.md (S-10.5)
//! (s = (10 m/s, 0.01 rad, 0.01 rad/s, 10 m, 0.01 rad, 0.1, 1/s, ...)): a step is accepted when
//! max_i |err_i| / (tol · s_i) ≤ 1. The default tolerance 1e-9 was chosen by measurement against a
//! tolerance-1e-14 reference (`cargo run --release --example accuracy`, README "Integrator
//! accuracy"): a 5 ms step along the flexible closed loop is within 8.3e-10 of s, and the whole
//! 30 s loop within 2.2e-8 of s, at 13.5 right-hand sides per step (1e-8 would miss the 30 s
//! bound of 1e-7 of s; 1e-10 costs 60 % more).
//!
//! A stage that leaves the model's domain (a detached shock, say) is not an answer: the step is
//! retried with a quarter of the size; only when the step size has shrunk below 1e-9 of the
//! interval is the domain error reported, with the state left at the start of the interval.

use crate::model::vehicle::Outputs;
use crate::model::{Input, ModelError, N_STATES, State, Vehicle};

/// Integrator settings (FMU parameters `tolerance`, `max_steps`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntegratorSettings {
    /// Error tolerance relative to the per-state scale.
    pub tolerance: f64,
    /// Maximum number of accepted + rejected steps per call before giving up (a step the model
    /// cannot complete in that many is reported, so no call can take more than a few seconds;
    /// a 100 s communication step needs about 40 000).
    pub max_steps: usize,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        IntegratorSettings { tolerance: 1e-9, max_steps: 100_000 }
    }
}

/// Per-state error scale, MODEL.md (S-10.5).
pub const SCALE: [f64; N_STATES] = [10.0, 0.01, 0.01, 10.0, 0.01, 0.1, 1.0, 0.1, 1.0, 0.1, 1.0];

/// The error-controlled integrator with its step-size memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5 {
    pub settings: IntegratorSettings,
    /// Step size proposed for the next interval (0 = pick one).
    pub dt_next: f64,
    /// Right-hand-side evaluations so far.
    pub evaluations: u64,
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
    pub fn new(settings: IntegratorSettings) -> Self {
        Dopri5 { settings, dt_next: 0.0, evaluations: 0 }
    }

    /// Integrate ẋ = f(x, u) with u held over [0, h]. On error `x` is unchanged. Returns the
    /// plant's diagnostic outputs at the end state, from the last stage (first-same-as-last, so
    /// they cost no extra evaluation).
    pub fn integrate(&mut self, veh: &Vehicle, x: &mut State, u: &Input, h: f64) -> Result<Outputs, ModelError> {
        let n = veh.n_states();
        let tol = self.settings.tolerance;
        let mut inv_scale = [0.0; N_STATES];
        for i in 0..n {
            inv_scale[i] = 1.0 / (tol * SCALE[i]);
        }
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
                return Err(ModelError::NoConvergence {
                    equation: "plant integration (Dormand-Prince 5(4))",
                    what: "too many steps",
                    detail: format!("{} steps within a {h} s interval", self.settings.max_steps),
                });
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
