//! Trim, linearization, modal analysis and LQR design on the model of [`crate::model`]
//! (MODEL.md §10). `analysis` uses `model` and nothing else of this crate.

pub mod actuated;
pub mod envelope;
pub mod lpv;
pub mod lqi;
pub mod lqr;
pub mod margins;
pub mod modes;
pub mod schedule;
pub mod trim;

pub use lqi::{IntegralWeights, Lqi, design_lqi, design_lqi_at};
pub use lqr::{Lqr, LqrError, Weights, care, design};
pub use modes::{Mode, classify};
pub use schedule::{Schedule, Scheduled};
pub use trim::{Trim, TrimError, linearize, linearize_exact, trim, trim_from};
