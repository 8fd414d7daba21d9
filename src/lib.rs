//! waverider: a control-oriented model of a flexible air-breathing hypersonic vehicle.
//!
//! The model is the rigid/aeroelastic longitudinal model of Xiao, Zhang & Lu (2015), an SI
//! restatement of the Bolender-Doman model, specified equation by equation in MODEL.md.
//!
//! Data flows one way: [`model`] (pure physics) knows nothing of [`analysis`] (trim,
//! linearization, modes, LQR) or [`sim`] (integrators, the sampled-data closed loop); both use
//! `model`. The FMI layer and the CLI use all three.
#![deny(unsafe_op_in_unsafe_fn)]
// Every public item has a doc comment: an undocumented one fails every build of the library
// (`cargo build`, `make test`), not only `make docs`.
#![deny(missing_docs)]
// Index loops mirror the equations (i over modes, j over states); negated comparisons are the
// NaN-rejecting form of range checks (`!(x > 0.0)` is true for NaN).
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord, clippy::nonminimal_bool)]

pub mod analysis;
pub mod fmi;
pub mod model;
pub mod parallel;
pub mod settings;
pub mod sim;
