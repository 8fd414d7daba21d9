//! `sim::start`: the design flight condition, the paper's initial perturbation and the plant's
//! start state ([`start_state`], shared by the scenarios, the tracking loop and the plant FMU).

use crate::analysis::{Trim, TrimError, trim};
use crate::model::atmosphere::us76;
use crate::model::{ModelError, State, Vehicle};

/// Design flight condition of the paper's controllers: Mach number.
pub const DESIGN_MACH: f64 = 8.0;
/// Design flight condition of the paper's controllers: geometric altitude [m].
pub const DESIGN_ALTITUDE: f64 = 26000.0;
/// The paper's initial perturbation [Δv0 m/s, Δα0 rad, Δq0 rad/s, Δh0 m, Δθ0 rad].
pub const NOMINAL_PERTURBATION: [f64; 5] = [10.0, 0.01, 0.0, 0.0, 0.0];

/// Why [`start_state`] has no start state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StartError {
    /// `trim_start` and no trim at the flight condition (or outside the model's domain there).
    #[error("initial trim failed: {0}")]
    Trim(TrimError),
    /// Untrimmed start outside the model's domain (the altitude outside the atmosphere).
    #[error("{0}")]
    Model(ModelError),
}

/// The plant's start state: the trim of (`mach`, `altitude`) plus the perturbation when
/// `trim_start`, else untrimmed level flight v = Ma·a(h), h, α = q = θ = η = 0 plus the
/// perturbation. The trim is attempted in both cases and returned as a `Result`, so that a
/// caller can report it (the plant FMU's calculated parameters); with `trim_start` a failed trim
/// is an error, without it only the start is untrimmed.
pub fn start_state(
    vehicle: &Vehicle,
    mach: f64,
    altitude: f64,
    trim_start: bool,
    perturbation: &[f64; 5],
) -> Result<(State, Result<Trim, TrimError>), StartError> {
    let t = trim(vehicle, mach, altitude);
    let mut x = if trim_start {
        t.as_ref().map_err(|e| StartError::Trim(e.clone()))?.x
    } else {
        let air = us76(altitude).map_err(StartError::Model)?;
        let mut x = State::zeros();
        x[0] = mach * air.a;
        x[3] = altitude;
        x
    };
    for i in 0..5 {
        x[i] += perturbation[i];
    }
    Ok((x, t))
}
