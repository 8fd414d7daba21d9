//! Trim, linearization, modal analysis and LQR design on the model of [`crate::model`]
//! (MODEL.md §10). `analysis` uses `model` and nothing else of this crate.

pub mod lqr;
pub mod modes;
pub mod trim;

pub use lqr::{Lqr, LqrError, Weights, care, design};
pub use modes::{Mode, classify};
pub use trim::{Trim, TrimError, linearize, linearize_exact, trim};
