//! Integrators and the native sampled-data closed loop (MODEL.md (S-10.5)), with the same
//! semantics as a co-simulation of the FMUs: zero-order hold on the control over each
//! communication step, the plant integrated over each hold interval and restarted at every
//! communication point.

pub mod actuators;
pub mod campaign;
pub mod closed_loop;
pub mod command;
pub mod integrator;
pub mod scenario;
pub mod start;
pub mod stream;
pub mod tracking;
pub mod verdict;

pub use closed_loop::{Controller, Ordering, SimConfig, SimResult, simulate, simulate_with};
pub use command::{Command, Segment, Shaping};
pub use integrator::{Dopri5, IntegratorSettings};
pub use scenario::{Drive, Scenario, summary_json};
pub use tracking::{LawSpec, LqiController, Tracking, TrackingResult, TrackingScenario};
pub use verdict::{Reference, SCALE as STATE_SCALE, Verdict, VerdictRule};
