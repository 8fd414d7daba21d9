//! The physics, in the order the data flows through one right-hand-side evaluation:
//! atmosphere -> gas dynamics -> external aerodynamics -> scramjet -> structure -> vehicle (EOM).
//!
//! Pure functions of (state, input, parameters); no I/O, no FFI, no hidden caches. What does not
//! depend on the state (mode shapes at the quadrature nodes, segment integrals, geometry) is
//! precomputed once per parameter set in [`Vehicle::new`].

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
