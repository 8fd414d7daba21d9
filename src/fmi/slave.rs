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
    Discard,
    Error,
}

/// A failed call with the message the log line shows.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SlaveError {
    pub status: Failure,
    pub message: String,
}

impl SlaveError {
    pub fn error(message: impl Into<String>) -> Self {
        SlaveError { status: Failure::Error, message: message.into() }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        SlaveError { status: Failure::Discard, message: message.into() }
    }
}

pub type Result<T> = std::result::Result<T, SlaveError>;

/// Which of the FMUs an instance is. The discriminant is the kind's byte in a serialized FMU
/// state (`fmu_state`), so it never changes for an existing kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    Plant = 1,
    LqrRigid = 2,
    LqrFlexible = 3,
    LqiScheduled = 4,
    Command = 5,
    Actuators = 6,
}

/// The attributes of a variable that decide where it may be set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VarMeta {
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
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
    fn n_states(&self) -> usize;
    fn set_time(&mut self, t: f64);
    fn set_states(&mut self, x: &[f64]) -> Result<()>;
    fn get_states(&mut self, x: &mut [f64]) -> Result<()>;
    /// A point outside the model's domain is a Discard (the integrator may retry smaller).
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()>;
    fn nominals(&self, x: &mut [f64]);
}

pub trait Slave: Send {
    fn kind(&self) -> Kind;
    /// Whether the slave integrates with a tolerance of its own in Co-Simulation (a parameter),
    /// so that the host's `relativeTolerance` is not used; the core logs that once at setup.
    fn has_own_tolerance(&self) -> bool {
        false
    }
    /// The variable of base type `ty` with value reference `vr`, if any.
    fn describe(&self, ty: VarType, vr: u32) -> Option<VarMeta>;
    fn get_real(&mut self, vr: u32) -> Result<f64>;
    fn get_integer(&mut self, vr: u32) -> Result<i32>;
    fn get_boolean(&mut self, vr: u32) -> Result<bool>;
    /// Set several values atomically: all are checked first, and on error nothing changes.
    /// Only variables the state machine allows reach this call.
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<()>;
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<()>;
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
