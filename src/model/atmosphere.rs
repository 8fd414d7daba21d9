//! US Standard Atmosphere 1976, 0-84.852 km geopotential, MODEL.md §2.

use super::constants::{G0_US76, GAMMA, R_AIR, R0_US76};
use super::error::ModelError;
use super::real::Real;
use std::sync::LazyLock;

/// Layer bases (H_b [m'], T_b [K], L_b [K/m']), MODEL.md (S-2.2).
const LAYERS: [(f64, f64, f64); 8] = [
    (0.0, 288.15, -0.0065),
    (11000.0, 216.65, 0.0),
    (20000.0, 216.65, 0.001),
    (32000.0, 228.65, 0.0028),
    (47000.0, 270.65, 0.0),
    (51000.0, 270.65, -0.0028),
    (71000.0, 214.65, -0.002),
    (84852.0, 186.946, 0.0),
];

/// Top of the model in geopotential metres.
pub const H_TOP: f64 = 84852.0;

/// Top of the model as a geometric altitude \[m\] (about 85 999 m): the inverse of (S-2.1) at
/// [`H_TOP`], rounded down to a whole metre so that [`us76`] accepts it (tested). The run
/// settings' altitude range ends here (`crate::settings::ALTITUDE`).
pub const ALTITUDE_MAX: f64 = ((H_TOP * R0_US76 / (R0_US76 - H_TOP)) as u64) as f64;

/// Base pressures, propagated once in double precision from 101325 Pa (S-2.2).
static BASE_PRESSURES: LazyLock<[f64; 8]> = LazyLock::new(|| {
    let mut p = [0.0; 8];
    p[0] = 101_325.0;
    for i in 1..8 {
        let (hb, tb, lb) = LAYERS[i - 1];
        p[i] = layer_pressure(p[i - 1], tb, lb, LAYERS[i].0 - hb);
    }
    p
});

/// (S-2.4)/(S-2.5): pressure at height dh above a layer base.
#[inline]
fn layer_pressure<T: Real>(pb: f64, tb: f64, lb: f64, dh: T) -> T {
    if lb != 0.0 {
        let t = dh * lb + tb;
        (T::c(tb) / t).powf(G0_US76 / (R_AIR * lb)) * pb
    } else {
        (dh * (-G0_US76 / (R_AIR * tb))).exp() * pb
    }
}

/// The atmosphere at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air<T = f64> {
    /// Static temperature T \[K\].
    pub t: T,
    /// Static pressure P \[Pa\].
    pub p: T,
    /// Density ρ [kg/m³].
    pub rho: T,
    /// Speed of sound a [m/s].
    pub a: T,
}

/// The US76 atmosphere at geometric altitude `h` \[m\], MODEL.md (S-2.1)-(S-2.6).
pub fn us76<T: Real>(h_t: T) -> Result<Air<T>, ModelError> {
    let h = h_t.re();
    if !h.is_finite() || h < 0.0 {
        return Err(ModelError::OutsideAtmosphere { h });
    }
    let hgp_t = h_t * R0_US76 / (h_t + R0_US76); // (S-2.1)
    let hgp = hgp_t.re();
    if hgp > H_TOP {
        return Err(ModelError::OutsideAtmosphere { h });
    }
    let i = LAYERS.iter().rposition(|l| hgp >= l.0).unwrap_or(0); // (S-2.3)
    let (hb, tb, lb) = LAYERS[i];
    let dh = hgp_t - hb;
    let t = dh * lb + tb;
    let p = layer_pressure(BASE_PRESSURES[i], tb, lb, dh);
    Ok(Air { t, p, rho: p / (t * R_AIR), a: (t * (GAMMA * R_AIR)).sqrt() }) // (S-2.6)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL.md §2 check values at 26 km (10 significant digits given; 1e-9 relative).
    #[test]
    fn check_values_26km() {
        let air = us76(26_000.0).unwrap();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(rel(air.t, 222.54408980) < 1e-9, "{}", air.t);
        assert!(rel(air.p, 2188.3715587) < 1e-9, "{}", air.p);
        assert!(rel(air.rho, 0.0342565090) < 1e-8, "{}", air.rho);
        assert!(rel(air.a, 299.05632839) < 1e-9, "{}", air.a);
    }

    #[test]
    fn outside_is_an_error() {
        assert!(matches!(us76(-1.0), Err(ModelError::OutsideAtmosphere { .. })));
        assert!(matches!(us76(90_000.0), Err(ModelError::OutsideAtmosphere { .. })));
        assert!(matches!(us76(f64::NAN), Err(ModelError::OutsideAtmosphere { .. })));
        assert!(us76(0.0).is_ok());
        assert!(us76(ALTITUDE_MAX).is_ok() && us76(ALTITUDE_MAX + 1.0).is_err());
    }

    #[test]
    fn pressure_is_continuous_at_layer_bases() {
        for &(hb, _, _) in &LAYERS[1..7] {
            let h = R0_US76 * hb / (R0_US76 - hb);
            let below = us76(h * (1.0 - 1e-12)).unwrap().p;
            let above = us76(h * (1.0 + 1e-12)).unwrap().p;
            assert!(((below - above) / above).abs() < 1e-9);
        }
    }
}
