//! The FMI layer: one core and two faces, in the shape of the Reference FMUs (`fmi2Functions.c`
//! and `fmi3Functions.c` over one `model.h`).
//!
//! - [`core`]: the instance, the state machine with one legality-mask table per standard, the
//!   variable lookup, logging, panic containment, and the operations every export is one call to;
//!   [`description`] (the model descriptions as data), [`fmu_state`] (the FMU-state format),
//!   [`slave`] (the `Slave` trait the core drives) and [`generated`] (the tables build.rs
//!   generates from `modelDescription/*.xml`).
//! - [`slaves`]: the plant, the two regulators, LqiScheduled and the Command, which know neither
//!   standard, and the registry (GUID → constructor) through which the core finds them.
//! - [`fmi2`] and [`fmi3`]: the two faces, the `fmi2*` and `fmi3*` exports; neither imports the
//!   other, and the core is in neither.
//!
//! One `.so` serves every FMU: instantiation picks the slave by GUID (FMI 2.0) or instantiation
//! token (FMI 3.0, the same string). Instances are independent heap objects (no global mutable
//! state), so several instances of every FMU may run in one process and on any thread. `unsafe`
//! lives in this module and nowhere else.

pub mod core;
pub mod description;
// The C names of the standards (fmi2DoStep, ...): #[no_mangle] exempts them from the snake-case
// lint, which they meet without the feature `fmi-exports` (the Python module's build).
#[allow(non_snake_case)]
pub mod fmi2;
#[allow(non_snake_case)]
pub mod fmi3;
pub mod fmu_state;
pub mod generated;
pub mod logging;
pub mod panic;
pub mod slave;
pub mod slaves;
pub mod states;
