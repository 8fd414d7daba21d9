//! The actuators between the controller and the plant (issue 26; DESIGN.md "Actuators and
//! delay"): an elevator servo of second order with position and rate limits, a first-order lag
//! of the fuel valve, and (integrated in [`crate::sim::actuators`], not here: it is not an ODE) a
//! transport delay of both commands. Off unless asked for: nothing else in the model reads this.
//!
//! **Equations** (states z = [`delta_e_act`, `delta_e_act_dot`, `phi_act`], inputs the commands
//! `phi_cmd`, `delta_e_cmd`, outputs the plant's `phi`, `delta_e`):
//!
//! * servo, the rate-limited second-order form (the rate command saturated, then a first-order
//!   lag of the rate): δ̇ = δ̇_act, δ̈ = 2ζω (sat_R(ω/(2ζ) (sat_P(δ_cmd) − δ)) − δ̇), where sat_R
//!   clips to ±`servo_rate_limit` and sat_P to [`servo_limit_min`, `servo_limit_max`]. Inside
//!   the limits this is the servo δ̈ = ω² (δ_cmd − δ) − 2ζω δ̇, of transfer function
//!   ω² / (s² + 2ζω s + ω²); the rate stays within ±R once it starts there (it lags a clipped
//!   target). The output δ_e is δ clipped to the position limits (a 2nd-order overshoot past a
//!   limit is not passed on).
//! * fuel valve: φ̇_act = (φ_cmd − φ_act) / τ_v, output φ = φ_act.
//!
//! The defaults: ω = 50 rad/s and ζ = 0.7 (a servo bandwidth well above the short period and
//! the first aeroelastic mode, 17.6 rad/s); R = 1 rad/s (57 °/s); position limits [−0.5, 1.2]
//! rad, those of the controllers' outputs ([`crate::sim::tracking::OUTPUT_LIMITS`]: the trim
//! deflection is 0.574 rad at Ma 8 / 26 km); τ_v = 0.05 s; no delay. The ranges are in
//! [`crate::settings::ranges`].
//!
//! Pure functions, no I/O.

use super::vehicle::Input;
use nalgebra::{DMatrix, SMatrix};

/// The actuators' parameter names, in [`Actuators::values`] order (CLI `--actuator NAME=VALUE`,
/// the Python `actuators` keys, the `Actuators` FMU's parameters).
pub const ACTUATOR_NAMES: [&str; 7] =
    ["servo_omega", "servo_zeta", "servo_rate_limit", "servo_limit_min", "servo_limit_max", "valve_tau", "input_delay"];

/// The actuators' states, appended after the plant's in the linear models.
pub const ACTUATOR_STATE_NAMES: [&str; 3] = ["delta_e_act", "delta_e_act_dot", "phi_act"];

/// The actuators' states [`ACTUATOR_STATE_NAMES`].
pub type ActuatorState = [f64; 3];

/// The actuator parameters (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Actuators {
    /// Servo natural frequency ω [rad/s].
    pub servo_omega: f64,
    /// Servo damping ratio ζ \[1\].
    pub servo_zeta: f64,
    /// Servo rate limit R [rad/s].
    pub servo_rate_limit: f64,
    /// Servo position limits \[rad\]: the lower one.
    pub servo_limit_min: f64,
    /// The upper servo position limit \[rad\].
    pub servo_limit_max: f64,
    /// Fuel-valve time constant τ_v \[s\].
    pub valve_tau: f64,
    /// Transport delay of both commands τ \[s\] (0: none).
    pub input_delay: f64,
}

impl Default for Actuators {
    fn default() -> Self {
        Actuators {
            servo_omega: 50.0,
            servo_zeta: 0.7,
            servo_rate_limit: 1.0,
            servo_limit_min: -0.5,
            servo_limit_max: 1.2,
            valve_tau: 0.05,
            input_delay: 0.0,
        }
    }
}

impl Actuators {
    /// The values in [`ACTUATOR_NAMES`] order.
    pub fn values(&self) -> [f64; 7] {
        [
            self.servo_omega,
            self.servo_zeta,
            self.servo_rate_limit,
            self.servo_limit_min,
            self.servo_limit_max,
            self.valve_tau,
            self.input_delay,
        ]
    }

    /// The parameter of index `i` in [`ACTUATOR_NAMES`].
    pub fn field_mut(&mut self, i: usize) -> Option<&mut f64> {
        Some(match i {
            0 => &mut self.servo_omega,
            1 => &mut self.servo_zeta,
            2 => &mut self.servo_rate_limit,
            3 => &mut self.servo_limit_min,
            4 => &mut self.servo_limit_max,
            5 => &mut self.valve_tau,
            6 => &mut self.input_delay,
            _ => return None,
        })
    }

    /// Set the parameter `name` (unchecked: the ranges are checked by
    /// [`crate::settings::check_actuators`]). Err names the allowed names.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), String> {
        let i = ACTUATOR_NAMES.iter().position(|n| *n == name).ok_or_else(|| {
            format!("unknown actuator parameter '{name}': expected one of {}", ACTUATOR_NAMES.join(", "))
        })?;
        *self.field_mut(i).expect("index") = value;
        Ok(())
    }

    fn clip_position(&self, d: f64) -> f64 {
        d.clamp(self.servo_limit_min, self.servo_limit_max)
    }

    /// ż of the states z with the (delayed) command `cmd` = [phi_cmd, delta_e_cmd] (module doc).
    pub fn rhs(&self, z: &ActuatorState, cmd: &Input) -> ActuatorState {
        let (w, zeta, r) = (self.servo_omega, self.servo_zeta, self.servo_rate_limit);
        let rate_cmd = (w / (2.0 * zeta) * (self.clip_position(cmd[1]) - z[0])).clamp(-r, r);
        [z[1], 2.0 * zeta * w * (rate_cmd - z[1]), (cmd[0] - z[2]) / self.valve_tau]
    }

    /// The plant's inputs [phi, delta_e] from the states.
    pub fn output(&self, z: &ActuatorState) -> Input {
        Input::new(z[2], self.clip_position(z[0]))
    }

    /// At rest at the command: δ = sat_P(δ_cmd), δ̇ = 0, φ = φ_cmd.
    pub fn rest(&self, cmd: &Input) -> ActuatorState {
        [self.clip_position(cmd[1]), 0.0, cmd[0]]
    }

    /// The linear model inside the limits: ż = A z + B cmd, (phi, delta_e) = C z.
    pub fn linear(&self) -> (SMatrix<f64, 3, 3>, SMatrix<f64, 3, 2>, SMatrix<f64, 2, 3>) {
        let (w, zeta, tv) = (self.servo_omega, self.servo_zeta, self.valve_tau);
        let a = SMatrix::<f64, 3, 3>::new(0.0, 1.0, 0.0, -w * w, -2.0 * zeta * w, 0.0, 0.0, 0.0, -1.0 / tv);
        let b = SMatrix::<f64, 3, 2>::new(0.0, 0.0, 0.0, w * w, 1.0 / tv, 0.0);
        let c = SMatrix::<f64, 2, 3>::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0);
        (a, b, c)
    }

    /// The plant (A_p, B_p) in series behind the actuators (inside the limits, without the delay):
    /// states `[x_p, z]`, `A = [[A_p, B_p C], [0, A_a]]`, `B = [[0], [B_a]]`.
    pub fn augment(&self, a_p: &DMatrix<f64>, b_p: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = a_p.nrows();
        let (aa, ba, ca) = self.linear();
        let mut a = DMatrix::zeros(n + 3, n + 3);
        a.view_mut((0, 0), (n, n)).copy_from(a_p);
        a.view_mut((0, n), (n, 3)).copy_from(&(b_p * DMatrix::from_fn(2, 3, |r, c| ca[(r, c)])));
        a.view_mut((n, n), (3, 3)).copy_from(&aa);
        let mut b = DMatrix::zeros(n + 3, 2);
        b.view_mut((n, 0), (3, 2)).copy_from(&ba);
        (a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inside the limits the nonlinear right-hand side is the linear model, exactly (it is
    /// affine there), and at rest it is zero.
    #[test]
    fn linear_inside_the_limits() {
        let act = Actuators::default();
        let (a, b, _) = act.linear();
        let z = [0.57, 0.3, 0.29];
        let cmd = Input::new(0.31, 0.575);
        let f = act.rhs(&z, &cmd);
        let lin = a * nalgebra::Vector3::from(z) + b * cmd;
        for i in 0..3 {
            assert!((f[i] - lin[i]).abs() <= 1e-12 * lin[i].abs().max(1.0), "{i}: {} vs {}", f[i], lin[i]);
        }
        assert_eq!(act.rhs(&act.rest(&cmd), &cmd), [0.0, 0.0, 0.0]);
        // A large step saturates the rate target at R.
        let f = act.rhs(&[0.0, 0.0, 0.0], &Input::new(0.0, 1.0));
        assert_eq!(f[1], 2.0 * act.servo_zeta * act.servo_omega * act.servo_rate_limit);
    }
}
