//! Typed model errors. Each names the equation of MODEL.md, the surface and the values, so the
//! message a user sees (CLI line, FMU log line) says what failed and where.

use std::fmt;

/// Where in the flow path a gas-dynamic operation was evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// The lower forebody (bow shock).
    LowerForebody,
    /// The cowl.
    Cowl,
    /// The upper surface.
    UpperSurface,
    /// The nacelle (engine underside).
    Nacelle,
    /// The elevator's windward face.
    ElevatorWindward,
    /// The elevator's leeward face.
    ElevatorLeeward,
    /// The diffuser.
    Diffuser,
    /// The combustor.
    Combustor,
    /// The nozzle.
    Nozzle,
}

impl fmt::Display for Surface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Surface::LowerForebody => "lower forebody",
            Surface::Cowl => "inlet cowl",
            Surface::UpperSurface => "upper surface",
            Surface::Nacelle => "nacelle",
            Surface::ElevatorWindward => "elevator windward",
            Surface::ElevatorLeeward => "elevator leeward",
            Surface::Diffuser => "diffuser",
            Surface::Combustor => "combustor",
            Surface::Nozzle => "nozzle",
        })
    }
}

/// Why the model cannot be evaluated at a state, input or parameter set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error(
        "{surface} shock detaches (MODEL.md S-3.3): M = {mach:.4}, deflection {delta:.6} rad > maximum {delta_max:.6} rad"
    )]
    /// An oblique shock detaches: its deflection delta \[rad\] exceeds delta_max \[rad\] at Mach `mach`.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    DetachedShock { surface: Surface, mach: f64, delta: f64, delta_max: f64 },
    #[error("{surface}: upstream flow is not supersonic (M = {mach}), an oblique shock needs M > 1 (MODEL.md S-3.1)")]
    /// An oblique shock with subsonic upstream flow.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    SubsonicShock { surface: Surface, mach: f64 },
    #[error(
        "{surface} flow expands to vacuum (MODEL.md S-4.3): M = {mach:.4}, turning {delta:.4} rad exceeds the Prandtl-Meyer limit, and the downstream flow is needed"
    )]
    /// An expansion to vacuum where the downstream flow is needed.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    ExpansionToVacuum { surface: Surface, mach: f64, delta: f64 },
    #[error(
        "{surface}: no supersonic solution of the area rule ({equation}) for M_in = {mach_in}, area ratio {area_ratio}"
    )]
    /// The area rule has no supersonic root.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    NoSupersonicRoot { surface: Surface, equation: &'static str, mach_in: f64, area_ratio: f64 },
    #[error("{equation} did not converge ({what}) at {detail}")]
    /// An iterative solve did not converge.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    NoConvergence { equation: &'static str, what: &'static str, detail: String },
    #[error(
        "altitude {h} m is outside the US76 atmosphere model (MODEL.md §2): allowed 0 <= h <= 85999.95 m geometric (84852 m geopotential)"
    )]
    /// An altitude h \[m\] outside the atmosphere model.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    OutsideAtmosphere { h: f64 },
    #[error("input {name} = {value} is not allowed: {allowed}")]
    /// An input outside its allowed range.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    InvalidInput { name: &'static str, value: f64, allowed: &'static str },
    #[error("unknown parameter '{name}'; known parameters: {known}")]
    /// A parameter name that does not exist.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    UnknownParameter { name: String, known: String },
    #[error("parameter {name} = {value} is not allowed: {allowed}")]
    /// A parameter value outside its range.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    InvalidParameter { name: String, value: String, allowed: String },
    #[error("{quantity} is not finite ({value}) at {detail}")]
    /// A quantity that is not finite.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    NonFinite { quantity: &'static str, value: f64, detail: String },
}
