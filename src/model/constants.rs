//! Physical constants of MODEL.md §1 that are not parameters.

/// Ratio of specific heats γ, MODEL.md (C1) \[S\].
pub const GAMMA: f64 = 1.4;
/// Specific gas constant of air R in J/(kg K), MODEL.md (C2). MODEL.md quotes it as
/// 8314.32/28.9644, which is 287.05307; its check values (and US76's tables) use 287.05287, so the
/// literal value is used.
pub const R_AIR: f64 = 287.05287;
/// Standard gravity used by the US76 atmosphere in m/s², MODEL.md (C3). The EOM use the
/// parameter `g0` (same default), so gravity can be changed without changing the atmosphere.
pub const G0_US76: f64 = 9.80665;
/// Earth radius for geopotential altitude in m, MODEL.md (C4), US76.
pub const R0_US76: f64 = 6_356_766.0;
