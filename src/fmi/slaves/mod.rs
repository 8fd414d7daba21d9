//! The slaves: what each FMU computes, over the FMI 2.0 value references of its model
//! description, knowing neither standard (the core in `crate::fmi::core` drives them through the
//! `Slave` trait).

pub mod command;
pub mod controller;
pub mod design_model;
pub mod lqi;
pub mod plant;
