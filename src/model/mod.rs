//! The physics, in the order the data flows through one right-hand-side evaluation:
//! atmosphere -> gas dynamics -> external aerodynamics -> scramjet -> structure -> vehicle (EOM).
//!
//! Pure functions of (state, input, parameters); no I/O, no FFI, no hidden caches. What does not
//! depend on the state (mode shapes at the quadrature nodes, segment integrals, geometry) is
//! precomputed once per parameter set in [`Vehicle::new`].

pub mod actuators;
pub mod aero;
pub mod atmosphere;
pub mod constants;
pub mod engine;
pub mod error;
pub mod gas;
pub mod params;
pub mod real;
pub mod structure;
pub mod vehicle;

pub use error::{ModelError, Surface};
pub use params::{ElasticCoupling, Params};
pub use vehicle::{INPUT_NAMES, Input, Intermediates, N_INPUTS, N_STATES, STATE_NAMES, State, Vehicle};

/// Helpers of the model's unit tests.
#[cfg(test)]
pub(crate) mod testing {
    /// Romberg integration of f over [0, 1] (trapezoid sums of 2^levels intervals, compensated,
    /// Richardson extrapolated): a reference that shares no node, weight or table with the model's
    /// quadratures.
    pub fn romberg(f: impl Fn(f64) -> f64, levels: usize) -> f64 {
        let mut r = vec![0.5 * (f(0.0) + f(1.0))];
        for l in 1..=levels {
            let n = 1usize << l;
            let h = 1.0 / n as f64;
            // Neumaier's compensated sum: thousands of terms, summed to rounding.
            let (mut mid, mut carry) = (0.0f64, 0.0f64);
            for m in 0..n / 2 {
                let v = f((2 * m + 1) as f64 * h);
                let t = mid + v;
                carry += if mid.abs() >= v.abs() { (mid - t) + v } else { (v - t) + mid };
                mid = t;
            }
            let mid = mid + carry;
            let mut row = vec![0.5 * r[0] + h * mid];
            for c in 1..=l {
                let q = 4f64.powi(c as i32);
                row.push(row[c - 1] + (row[c - 1] - r[c - 1]) / (q - 1.0));
            }
            r = row;
        }
        r[levels]
    }
}
