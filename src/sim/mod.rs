//! Integrators and the native sampled-data closed loop.
