//! The `Actuators` slave (issue 26): the elevator servo, the fuel valve and the input delay of
//! [`crate::model::actuators`] between a controller and the plant, inputs `phi_cmd`,
//! `delta_e_cmd`, outputs `phi`, `delta_e`, continuous states `delta_e_act`, `delta_e_act_dot`,
//! `phi_act`. The stepping is [`crate::sim::actuators::ActuatorLoop`], the code the native loop
//! flies (`waverider simulate --actuator ...`).
//!
//! **Co-Simulation.** DoStep(t, h) receives the inputs set before it as the command held over
//! [t, t + h) and advances the states to t + h; the outputs are then the actuators' at t + h. The
//! actuators start at rest at the inputs they hold at the end of initialization (the start
//! values, the design trim input, or what the host set before ExitInitializationMode), and the
//! delay line holds those inputs before the first step: the actuators were at rest at that
//! command before the start time, as the native loop's (`ActuatorLoop::start`). Before
//! ExitInitializationMode the outputs are those of rest at the current inputs.
//!
//! **Model Exchange.** The same equations without the delay: `input_delay > 0` is refused at
//! initialization (a transport delay is not an ODE). At ExitInitializationMode the states are at
//! rest at the inputs; the outputs depend on the states only.
//!
//! Every parameter is checked when it is set (the ranges of [`crate::settings::ranges`]); that
//! `servo_limit_min < servo_limit_max` at initialization, since a host may set them in any order.

use crate::fmi::description::{ModelInfo, VarType, str_eq};
use crate::fmi::slave::{Kind, ModelExchange, Result, Slave, SlaveError, VarMeta, decode};
use crate::model::Input;
use crate::model::actuators::{ACTUATOR_NAMES, ActuatorState, Actuators};
use crate::settings::{Arg, check_actuator, check_actuator_values, check_no_delay, fmu_message};
use crate::sim::actuators::ActuatorLoop;

/// The code serving each variable of `Actuators.xml`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    /// The commanded fuel equivalence ratio (input).
    PhiCmd,
    /// The commanded elevator deflection \[rad\] (input).
    DeltaECmd,
    /// The fuel equivalence ratio the plant gets (output).
    Phi,
    /// The elevator deflection the plant gets \[rad\] (output).
    DeltaE,
    /// The states, in [`crate::model::actuators::ACTUATOR_STATE_NAMES`] order.
    State(usize),
    /// The states' derivatives, in the same order.
    Der(usize),
    /// The parameters, in [`ACTUATOR_NAMES`] order.
    Param(usize),
}

/// `Actuators.xml` names (compile-time, see build.rs).
pub const fn resolve(name: &str) -> Option<Var> {
    let table: [(&str, Var); 10] = [
        ("phi_cmd", Var::PhiCmd),
        ("delta_e_cmd", Var::DeltaECmd),
        ("phi", Var::Phi),
        ("delta_e", Var::DeltaE),
        ("delta_e_act", Var::State(0)),
        ("delta_e_act_dot", Var::State(1)),
        ("phi_act", Var::State(2)),
        ("der(delta_e_act)", Var::Der(0)),
        ("der(delta_e_act_dot)", Var::Der(1)),
        ("der(phi_act)", Var::Der(2)),
    ];
    let mut i = 0;
    while i < table.len() {
        if str_eq(table[i].0, name) {
            return Some(table[i].1);
        }
        i += 1;
    }
    let mut i = 0;
    while i < ACTUATOR_NAMES.len() {
        if str_eq(ACTUATOR_NAMES[i], name) {
            return Some(Var::Param(i));
        }
        i += 1;
    }
    None
}

/// Actuators' description (generated from `modelDescription/Actuators.xml`).
pub static INFO: ModelInfo<Var> = crate::fmi::generated::actuators::model_info!(resolve);

/// The inputs' start values: the flexible design trim input at Ma 8 / 26 km (`waverider trim`),
/// so that a host that reads the outputs before any command has arrived (libcosim hands the
/// outputs over after initialization) sees the trim input, not phi = 0.
pub const CMD_START: [f64; 2] = [0.29133893595384003, 0.573798472756015];

/// The Actuators FMU: its parameters, inputs and the loop it steps.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorsSlave {
    /// The actuator parameters (the FMU's parameters).
    pub params: Actuators,
    /// The inputs (phi_cmd, delta_e_cmd).
    cmd: Input,
    act: ActuatorLoop,
    model_exchange: bool,
}

impl Default for ActuatorsSlave {
    fn default() -> Self {
        let params = Actuators::default();
        let cmd = Input::new(CMD_START[0], CMD_START[1]);
        ActuatorsSlave { params, cmd, act: ActuatorLoop::new(params), model_exchange: false }
    }
}

impl ActuatorsSlave {
    fn var(&self, ty: VarType, vr: u32) -> Result<Var> {
        INFO.handler(ty, vr)
    }

    /// The states now: the running ones, or rest at the current inputs before the start.
    fn states(&self) -> ActuatorState {
        if self.act.started() { self.act.z } else { self.params.rest(&self.cmd) }
    }
}

impl Slave for ActuatorsSlave {
    fn kind(&self) -> Kind {
        Kind::Actuators
    }

    fn describe(&self, ty: VarType, vr: u32) -> Option<VarMeta> {
        INFO.meta(ty, vr)
    }

    fn get_real(&mut self, vr: u32) -> Result<f64> {
        let z = self.states();
        Ok(match self.var(VarType::Real, vr)? {
            Var::PhiCmd => self.cmd[0],
            Var::DeltaECmd => self.cmd[1],
            Var::Phi => self.params.output(&z)[0],
            Var::DeltaE => self.params.output(&z)[1],
            Var::State(i) => z[i],
            Var::Der(i) => self.params.rhs(&z, &self.cmd)[i],
            Var::Param(i) => self.params.values()[i],
        })
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32> {
        Err(SlaveError::error(format!("unknown Integer value reference {vr}")))
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        Err(SlaveError::error(format!("unknown Boolean value reference {vr}")))
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let (mut params, mut cmd) = (self.params, self.cmd);
        let mut params_changed = false;
        for (&vr, &v) in vrs.iter().zip(values) {
            match self.var(VarType::Real, vr)? {
                Var::PhiCmd | Var::DeltaECmd if !v.is_finite() => {
                    let name = if self.var(VarType::Real, vr)? == Var::PhiCmd { "phi_cmd" } else { "delta_e_cmd" };
                    return Err(SlaveError::error(format!("{name} = {v} is not allowed: expected a finite number")));
                }
                Var::PhiCmd => cmd[0] = v,
                Var::DeltaECmd => cmd[1] = v,
                Var::Param(i) => {
                    check_actuator(i, v).map_err(|e| SlaveError::error(fmu_message(ACTUATOR_NAMES[i], &e)))?;
                    *params.field_mut(i).expect("index") = v;
                    params_changed = true;
                }
                other => return Err(SlaveError::error(format!("{other:?} cannot be set"))),
            }
        }
        self.cmd = cmd;
        if params_changed {
            self.params = params;
            self.act = ActuatorLoop::new(params);
        }
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], _values: &[i32]) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        Err(SlaveError::error(format!("unknown Integer value reference {}", vrs.first().copied().unwrap_or(0))))
    }

    fn set_boolean(&mut self, vrs: &[u32], _values: &[bool]) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        Err(SlaveError::error(format!("unknown Boolean value reference {}", vrs.first().copied().unwrap_or(0))))
    }

    fn initialize(&mut self) -> Result<()> {
        check_actuator_values(&self.params)
            .map_err(|e| SlaveError::error(e.message(crate::settings::Spelling::Fmu)))?;
        if self.model_exchange {
            check_no_delay(&self.params, "Model Exchange").map_err(|e| {
                SlaveError::error(fmu_message(Arg::Actuator(6).name(crate::settings::Spelling::Fmu).as_str(), &e))
            })?;
        }
        if self.act.params != self.params {
            self.act = ActuatorLoop::new(self.params);
        }
        Ok(())
    }

    /// Both interfaces: the states start at rest at the inputs of the end of initialization (in
    /// Co-Simulation the delay line holds them before the first step).
    fn set_start_time(&mut self, _t0: f64) {
        if !self.act.started() {
            self.act.start(&self.cmd);
        }
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        self.initialize()?;
        self.act.step(t, &self.cmd, h);
        Ok(())
    }

    fn reset(&mut self) {
        *self = ActuatorsSlave { model_exchange: self.model_exchange, ..ActuatorsSlave::default() };
    }

    fn set_model_exchange(&mut self, on: bool) {
        self.model_exchange = on;
    }

    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        if self.model_exchange { Some(self) } else { None }
    }

    fn clone_box(&self) -> Box<dyn Slave> {
        Box::new(self.clone())
    }

    fn snapshot(&self) -> serde_json::Value {
        serde_json::to_value(ActuatorsSnapshot {
            params: self.params,
            cmd: [self.cmd[0], self.cmd[1]],
            z: self.act.z,
            // The first entry's time is −∞ (JSON has no infinity): None.
            history: self.act.history.iter().map(|(t, u)| (t.is_finite().then_some(*t), [u[0], u[1]])).collect(),
        })
        .expect("actuators snapshot serializes")
    }

    fn restore(&mut self, snap: serde_json::Value) -> Result<()> {
        let s: ActuatorsSnapshot = decode(snap, "Actuators")?;
        check_actuator_values(&s.params)
            .map_err(|e| SlaveError::error(format!("FMU state: {}", e.message(crate::settings::Spelling::Fmu))))?;
        let finite = s.cmd.iter().chain(&s.z).chain(s.history.iter().flat_map(|h| h.1.iter())).all(|v| v.is_finite())
            && s.history.iter().skip(1).all(|h| h.0.is_some_and(f64::is_finite));
        if !finite {
            return Err(SlaveError::error("FMU state: a non-finite actuator value"));
        }
        let mut act = ActuatorLoop::new(s.params);
        act.z = s.z;
        act.history = s.history.iter().map(|(t, u)| (t.unwrap_or(f64::NEG_INFINITY), Input::new(u[0], u[1]))).collect();
        *self = ActuatorsSlave {
            params: s.params,
            cmd: Input::new(s.cmd[0], s.cmd[1]),
            act,
            model_exchange: self.model_exchange,
        };
        Ok(())
    }
}

impl ModelExchange for ActuatorsSlave {
    fn n_states(&self) -> usize {
        3
    }

    fn set_time(&mut self, _t: f64) {}

    fn set_states(&mut self, x: &[f64]) -> Result<()> {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = crate::model::actuators::ACTUATOR_STATE_NAMES[i];
            return Err(SlaveError::error(format!("{name} = {} is not allowed: expected a finite number", x[i])));
        }
        if !self.act.started() {
            self.act.start(&self.cmd);
        }
        self.act.z = [x[0], x[1], x[2]];
        Ok(())
    }

    fn get_states(&mut self, x: &mut [f64]) -> Result<()> {
        x.copy_from_slice(&self.states());
        Ok(())
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        dx.copy_from_slice(&self.params.rhs(&self.states(), &self.cmd));
        Ok(())
    }

    fn nominals(&self, x: &mut [f64]) {
        // 0.01 rad, 0.1 rad/s, 0.01: the scale of a regulator's deflections and their rates.
        x.copy_from_slice(&[0.01, 0.1, 0.01]);
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct ActuatorsSnapshot {
    params: Actuators,
    cmd: [f64; 2],
    z: ActuatorState,
    history: Vec<(Option<f64>, [f64; 2])>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inputs start at the design trim to the last bit, and every start value of the XML is the
    /// Rust default it stands for.
    #[test]
    fn starts() {
        let v = crate::model::Vehicle::new(crate::model::Params::default()).unwrap();
        let t = crate::analysis::trim(&v, 8.0, 26000.0).unwrap();
        assert_eq!((t.u[0].to_bits(), t.u[1].to_bits()), (CMD_START[0].to_bits(), CMD_START[1].to_bits()));
        let mut s = ActuatorsSlave::default();
        let mut n = 0;
        for var in INFO.variables {
            if let Some(crate::fmi::description::Start::Real(x)) = var.start {
                assert_eq!(s.get_real(var.vr).unwrap().to_bits(), x.to_bits(), "{}", var.name);
                n += 1;
            }
        }
        assert_eq!(n, 9);
    }

    /// Co-Simulation starts at rest at the inputs of the end of initialization, and the delay line
    /// holds them: with a delay of two steps the first two steps' outputs are those inputs exactly
    /// whatever the steps' commands; the states then follow the native loop started there.
    #[test]
    fn co_simulation_starts_at_the_initialization_inputs() {
        let mut s = ActuatorsSlave::default();
        let vr = |n: &str| INFO.variables.iter().find(|v| v.name == n).unwrap().vr;
        let (pc, dc, po, de) = (vr("phi_cmd"), vr("delta_e_cmd"), vr("phi"), vr("delta_e"));
        s.set_real(&[vr("input_delay"), pc, dc], &[0.01, 0.3, 0.6]).unwrap();
        s.initialize().unwrap();
        s.set_start_time(0.0);
        let mut native = ActuatorLoop::new(s.params);
        native.start(&Input::new(0.3, 0.6));
        for k in 0..4 {
            let t = k as f64 * 0.005;
            s.set_real(&[pc, dc], &[0.0, 0.0]).unwrap();
            s.do_step(t, 0.005).unwrap();
            native.step(t, &Input::zeros(), 0.005);
            let (phi, delta_e) = (s.get_real(po).unwrap(), s.get_real(de).unwrap());
            assert_eq!([phi, delta_e], [native.output()[0], native.output()[1]], "step {k}");
            if k < 2 {
                assert_eq!([phi, delta_e], [0.3, 0.6], "step {k}");
            } else {
                assert!(phi < 0.3 && delta_e < 0.6, "step {k}: {phi} {delta_e}");
            }
        }
    }

    /// Model Exchange refuses a delay at initialization; Co-Simulation flies it.
    #[test]
    fn model_exchange_refuses_a_delay() {
        let mut s = ActuatorsSlave::default();
        let vr = INFO.variables.iter().find(|v| v.name == "input_delay").unwrap().vr;
        s.set_real(&[vr], &[0.01]).unwrap();
        s.set_model_exchange(true);
        let e = s.initialize().unwrap_err();
        assert!(
            e.message.contains("input_delay = 0.01 is not allowed: expected 0 for Model Exchange"),
            "{}",
            e.message
        );
        s.set_model_exchange(false);
        s.initialize().unwrap();
        assert!(s.set_real(&[vr], &[-1.0]).unwrap_err().message.contains("input_delay = -1 is not allowed"));
    }
}
