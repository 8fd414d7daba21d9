//! The safe side of the FMI layer: what every waverider FMU does, as a trait over value
//! references (the FMI 2.0 ones of `modelDescription/*.xml`). It knows neither standard: the core
//! (`core.rs`) does the null checks, the state machine, the per-variable legality of sets, panics
//! and logging for both faces (`fmi2.rs`, `fmi3/`), and never touches physics. The slaves that
//! implement it are in `crate::fmi::slaves`.

use super::description::{Causality, Initial, ModelInfo, VarType, Variability};

/// Status of a failed call: Discard (the step could not be completed, state unchanged) or
/// Error (bad call or bad value).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// The call is discarded (fmi2Discard / fmi3Discard): the step or evaluation could not be done.
    Discard,
    /// The call failed (fmi2Error / fmi3Error).
    Error,
}

/// A failed call with the message the log line shows.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SlaveError {
    /// Discard or error.
    pub status: Failure,
    /// The message logged with the status.
    pub message: String,
}

impl SlaveError {
    /// An error with this message.
    pub fn error(message: impl Into<String>) -> Self {
        SlaveError { status: Failure::Error, message: message.into() }
    }
    /// A Discard with this message.
    pub fn discard(message: impl Into<String>) -> Self {
        SlaveError { status: Failure::Discard, message: message.into() }
    }
    /// An Error refusing the value of variable `name`: `name = value is not allowed: allowed`.
    pub fn refused(name: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        SlaveError::error(format!("{name} = {value} is not allowed: {allowed}"))
    }
    /// An Error refusing a run setting, in the words of the run settings' check
    /// ([`crate::settings::fmu_message`]) under the FMU's variable name `name`.
    pub fn setting(name: &str, e: &crate::settings::ScenarioError) -> Self {
        SlaveError::error(crate::settings::fmu_message(name, e))
    }
}

/// The result of a slave's operation.
pub type Result<T> = std::result::Result<T, SlaveError>;

/// Which of the FMUs an instance is. The discriminant is the kind's byte in a serialized FMU
/// state (`fmu_state`), so it never changes for an existing kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// HypersonicVehicle, the plant.
    Plant = 1,
    /// LqrRigid, the LQR on the rigid design model.
    LqrRigid = 2,
    /// LqrFlexible, the LQR on the flexible design model.
    LqrFlexible = 3,
    /// LqiScheduled, the gain-scheduled LQI.
    LqiScheduled = 4,
    /// Command, the reference generator.
    Command = 5,
    /// Actuators, the elevator servo, fuel valve and input delay.
    Actuators = 6,
}

/// The attributes of a variable that decide where it may be set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VarMeta {
    /// The variable's name.
    pub name: &'static str,
    /// Its causality.
    pub causality: Causality,
    /// Its variability.
    pub variability: Variability,
    /// Its initial attribute.
    pub initial: Initial,
    /// The description gives a start value (the `start` attribute build.rs generated from the
    /// XML): what FMI 3.0 lets a host get in Instantiated.
    pub has_start: bool,
}

/// What a slave asks of its model description, in the slave's terms (here rather than in
/// `description.rs`, which stays plain data and imports nothing).
impl<H: Copy> ModelInfo<H> {
    /// The attributes that decide where the variable may be set.
    pub fn meta(&self, ty: VarType, vr: u32) -> Option<VarMeta> {
        self.find(ty, vr).map(|d| VarMeta {
            name: d.name,
            causality: d.causality,
            variability: d.variability,
            initial: d.initial,
            has_start: d.start.is_some(),
        })
    }

    /// The code that serves the variable, or an fmi2Error naming the unknown value reference.
    pub fn handler(&self, ty: VarType, vr: u32) -> Result<H> {
        self.find(ty, vr)
            .map(|d| d.handler)
            .ok_or_else(|| SlaveError::error(format!("unknown {ty:?} value reference {vr}")))
    }
}

/// Model Exchange: continuous states and their derivatives (the plant: 11; LqiScheduled: its two
/// integrators; the regulators and the Command: none, the core then reports 0 states).
pub trait ModelExchange {
    /// The number of continuous states (0 for slaves without).
    fn n_states(&self) -> usize;
    /// Set the time \[s\].
    fn set_time(&mut self, t: f64);
    /// Set the continuous states.
    fn set_states(&mut self, x: &[f64]) -> Result<()>;
    /// Get the continuous states.
    fn get_states(&mut self, x: &mut [f64]) -> Result<()>;
    /// A point outside the model's domain is a Discard (the integrator may retry smaller).
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()>;
    /// The states' nominal values (their scale).
    fn nominals(&self, x: &mut [f64]);
}

/// What every FMU does, whichever standard created it: get and set by value reference, initialize, reset, FMU state to bytes and back.
pub trait Slave: Send {
    /// Which FMU this slave is.
    fn kind(&self) -> Kind;
    /// Whether the slave integrates with a tolerance of its own in Co-Simulation (a parameter),
    /// so that the host's `relativeTolerance` is not used; the core logs that once at setup.
    fn has_own_tolerance(&self) -> bool {
        false
    }
    /// The variable of base type `ty` with value reference `vr`, if any.
    fn describe(&self, ty: VarType, vr: u32) -> Option<VarMeta>;
    /// The Real variable `vr`.
    fn get_real(&mut self, vr: u32) -> Result<f64>;
    /// The Integer variable `vr`.
    fn get_integer(&mut self, vr: u32) -> Result<i32>;
    /// The Boolean variable `vr`.
    fn get_boolean(&mut self, vr: u32) -> Result<bool>;
    /// Set several values atomically: all are checked first, and on error nothing changes.
    /// Only variables the state machine allows reach this call.
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<()>;
    /// Set the Integer variables `vr` to `values`.
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<()>;
    /// Set the Boolean variables `vr` to `values`.
    fn set_boolean(&mut self, vr: &[u32], values: &[bool]) -> Result<()>;
    /// Compute what initialization computes (trim, design). Idempotent until a parameter changes.
    fn initialize(&mut self) -> Result<()>;
    /// The experiment's start time (fmi2SetupExperiment's startTime, fmi3EnterInitializationMode's),
    /// told at ExitInitializationMode after `initialize`: a slave whose outputs depend on time
    /// starts there (the Command). The others ignore it.
    fn set_start_time(&mut self, _t0: f64) {}
    /// One communication step [t, t + h] (t already checked against the instance's time).
    fn do_step(&mut self, t: f64, h: f64) -> Result<()>;
    /// Back to the start values.
    fn reset(&mut self);
    /// Directional derivative: Σ_j seed_j ∂unknown_i/∂known_j at the current point.
    fn directional_derivative(
        &mut self,
        _unknown: &[u32],
        _known: &[u32],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<()> {
        Err(SlaveError::error(
            "directional derivatives are not provided by this FMU (providesDirectionalDerivative = false)",
        ))
    }
    /// Switch to Model Exchange semantics (outputs evaluated at the current inputs and states).
    fn set_model_exchange(&mut self, on: bool);
    /// What the slave noted during the last call and the importer should hear (a fallback that
    /// changes how something is computed, a value it could not compute). The FMI layer logs each
    /// as a warning and answers Warning instead of OK.
    fn take_notes(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// The Model Exchange interface, if the slave has continuous states.
    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        None
    }
    /// A copy (for GetFMUState).
    fn clone_box(&self) -> Box<dyn Slave>;
    /// Everything needed to restore this slave bit for bit; derived data (vehicle, trim, gain)
    /// is recomputed deterministically on restore.
    fn snapshot(&self) -> serde_json::Value;
    /// Replace this slave's state by a snapshot; on error nothing changes.
    fn restore(&mut self, snap: serde_json::Value) -> Result<()>;
}

/// Decode a snapshot, mapping serde's message to an Error.
pub fn decode<T: serde::de::DeserializeOwned>(v: serde_json::Value, what: &str) -> Result<T> {
    serde_json::from_value(v).map_err(|e| SlaveError::error(format!("FMU state is not a valid {what} state: {e}")))
}
