//! The actuators flown in time (issue 26): the states of [`crate::model::actuators`] integrated
//! over each hold interval, behind an exact delay line on the held commands. Used by the native
//! loop ([`super::closed_loop::simulate_with`] with [`super::SimConfig::actuators`]) and by the
//! `Actuators` FMU, so both fly the same code.
//!
//! * **Commands.** A command received at t_k holds on [t_k, t_k+1) (the zero-order hold of a
//!   co-simulation input). The delay line keeps the commands with their times; the command
//!   that drives the actuators at time s is the one held at s − τ. Before the first command
//!   (s − τ < t_0) it is the first command itself.
//! * **Start.** At the first step the actuators are at rest at the first command
//!   ([`Actuators::rest`]): in the native loop and in every host the state at t_0 depends only on
//!   what the actuators were sent, not on a start value the host may or may not set.
//! * **Integration.** An interval is cut at the times t_j + τ where the delayed command changes
//!   (a fraction of a step when τ is not a whole number of steps); each piece is integrated by
//!   classical Runge-Kutta 4 with substeps of at most 0.02 / λ (λ = max(ω, 2ζω, 1/τ_v), the
//!   fastest rate of the linear part), a global error of about 1e-7 of the motion. Breakpoints
//!   within 1e-9 of a step of the interval's ends are taken at the ends.
//!
//! No I/O.

use crate::model::Input;
use crate::model::actuators::{ActuatorState, Actuators};
use std::collections::VecDeque;

/// The actuators with their delay line.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorLoop {
    /// The actuator parameters.
    pub params: Actuators,
    /// The states [`crate::model::actuators::ACTUATOR_STATE_NAMES`].
    pub z: ActuatorState,
    /// The commands received, with the time each holds from, oldest first; the first entry's
    /// time is −∞ (it also stands for the time before the first command). Empty before the
    /// first step.
    pub history: VecDeque<(f64, Input)>,
}

/// RK4 substeps: at most this fraction of the fastest time constant.
const SUBSTEP: f64 = 0.02;

impl ActuatorLoop {
    /// A loop at rest with no command received yet.
    pub fn new(params: Actuators) -> Self {
        ActuatorLoop { params, z: [0.0; 3], history: VecDeque::new() }
    }

    /// Whether the first command has been received.
    pub fn started(&self) -> bool {
        !self.history.is_empty()
    }

    /// At rest at `cmd`, the delay line filled with it.
    pub fn start(&mut self, cmd: &Input) {
        self.z = self.params.rest(cmd);
        self.history.clear();
        self.history.push_back((f64::NEG_INFINITY, *cmd));
    }

    /// The plant's inputs [phi, delta_e] now.
    pub fn output(&self) -> Input {
        self.params.output(&self.z)
    }

    /// The command held at time s − τ.
    fn delayed(&self, s: f64) -> Input {
        let at = s - self.params.input_delay;
        self.history.iter().rev().find(|(t, _)| *t <= at).or(self.history.front()).map_or_else(Input::zeros, |e| e.1)
    }

    /// Receive `cmd` at time `t`, held over [t, t + h), and advance the states to t + h. The first
    /// call starts the actuators at rest at `cmd`.
    pub fn step(&mut self, t: f64, cmd: &Input, h: f64) {
        if !self.started() {
            self.start(cmd);
        }
        while self.history.len() > 1 && self.history.back().is_some_and(|e| e.0 >= t) {
            self.history.pop_back();
        }
        self.history.push_back((t, *cmd));
        let tau = self.params.input_delay;
        let eps = 1e-9 * h;
        while self.history.len() > 1 && self.history[1].0 < t - tau - h {
            self.history.pop_front();
        }
        if !(h > 0.0) {
            return;
        }
        // The cuts as offsets from t: a piece's length is then the same whatever rounding the
        // host's times carry ((t + h) − t need not be h), so an interval without a cut is
        // integrated alike at t = 0.035 and at t = 0.035000000000000003.
        let mut cuts: Vec<f64> = vec![0.0];
        cuts.extend(self.history.iter().map(|e| e.0 + tau - t).filter(|&b| b > eps && b < h - eps));
        cuts.push(h);
        let p = self.params;
        let fastest = p.servo_omega.max(2.0 * p.servo_zeta * p.servo_omega).max(1.0 / p.valve_tau);
        for w in cuts.windows(2) {
            let (s0, s1) = (w[0], w[1]);
            let u = self.delayed(t + 0.5 * (s0 + s1));
            let n = ((s1 - s0) * fastest / SUBSTEP).ceil().max(1.0) as usize;
            let dt = (s1 - s0) / n as f64;
            for _ in 0..n {
                self.z = rk4(&p, &self.z, &u, dt);
            }
        }
    }
}

fn rk4(p: &Actuators, z: &ActuatorState, u: &Input, dt: f64) -> ActuatorState {
    let add = |a: &ActuatorState, k: &ActuatorState, f: f64| [a[0] + f * k[0], a[1] + f * k[1], a[2] + f * k[2]];
    let k1 = p.rhs(z, u);
    let k2 = p.rhs(&add(z, &k1, 0.5 * dt), u);
    let k3 = p.rhs(&add(z, &k2, 0.5 * dt), u);
    let k4 = p.rhs(&add(z, &k3, dt), u);
    std::array::from_fn(|i| z[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The servo's step response inside the limits equals the analytic one of
    /// ω² / (s² + 2ζω s + ω²) to 1e-7, and the valve's 1 − e^{−t/τ}; with a delay of 2.4 steps
    /// the response is the same curve shifted by exactly τ.
    #[test]
    fn step_response_and_delay() {
        let p = Actuators { servo_rate_limit: 100.0, ..Actuators::default() };
        let (w, z, tv) = (p.servo_omega, p.servo_zeta, p.valve_tau);
        let analytic = |t: f64| {
            let wd = w * (1.0 - z * z).sqrt();
            if t <= 0.0 {
                (0.0, 0.0)
            } else {
                let servo = 1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
                (servo, 1.0 - (-t / tv).exp())
            }
        };
        let h = 0.005;
        for tau in [0.0, 2.4 * h] {
            let mut a = ActuatorLoop::new(Actuators { input_delay: tau, ..p });
            a.step(-h, &Input::new(0.0, 0.0), h);
            let mut worst: f64 = 0.0;
            for k in 0..100 {
                let t = k as f64 * h;
                a.step(t, &Input::new(0.01, 0.01), h);
                let (s, v) = analytic(t + h - tau);
                worst = worst.max((a.z[0] / 0.01 - s).abs()).max((a.z[2] / 0.01 - v).abs());
            }
            assert!(worst < 1e-7, "tau {tau}: {worst}");
        }
    }

    /// Without a cut inside the interval the step does not depend on the rounding of the
    /// host's time: at t = 0.03 and at the accumulated 0.030000000000000002 (fmpy's runner sums
    /// its steps, and reaches that after six) the states come out the same to the bit. With the cuts taken as absolute times,
    /// (t + h) − t differed from h there, and the substeps with it (found by the fmpy runner's
    /// actuated loop against the native one).
    #[test]
    fn an_interval_does_not_depend_on_the_times_rounding() {
        let h = 0.005;
        let (t, t_acc): (f64, f64) = (0.03, (0..6).map(|_| h).sum());
        assert_eq!(t_acc, f64::from_bits(t.to_bits() + 1));
        assert_ne!((t + h) - t, (t_acc + h) - t_acc, "the two times no longer show the rounding");
        let run = |t: f64| {
            let mut a = ActuatorLoop::new(Actuators::default());
            a.step(t - h, &Input::new(0.3, 0.5), h);
            a.step(t, &Input::new(0.31, 0.52), h);
            a.z
        };
        assert_eq!(run(t), run(t_acc));
    }
}
