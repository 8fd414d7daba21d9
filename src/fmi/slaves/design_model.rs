// The LqiScheduled FMU's `design_model` Integer (an Enumeration in FMI 3.0): one definition, read
// by the slave (src/fmi/slaves/lqi.rs) and by the build script's FMI 3.0 renderer (build_fmi3.rs,
// through #[path]), so that the items cannot drift from the values the slave accepts.

/// The rigid design model (5 states).
pub const DESIGN_RIGID: i32 = 1;
/// The flexible design model (11 states, 3 modes).
pub const DESIGN_FLEXIBLE: i32 = 2;
