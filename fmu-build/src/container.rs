//! The FMI-LS-REF files of the container FMU `ClosedLoopLqrFlexible` (HypersonicVehicle +
//! LqrFlexible, which `examples/make_container.py` builds with fmpy after fmu-build has run).
//! They are written by the same code as every other FMU's ([`ls_ref::assemble`]) into
//! `<out>/ls-ref/ClosedLoopLqrFlexible/` (paths as inside the FMU); make_container.py copies that
//! tree into the container, so the two cannot drift.
//!
//! - `default.ssv`: the container's parameters (mach0, h0, dv0, dalpha0) at the regulator
//!   scenario's start (make_container.py checks that its start values are these).
//! - `smoke-test.csv`: the closed loop for 1 s at the communication step; reference made by the
//!   library as `waverider simulate --plant flexible --controller flexible --ordering jacobi
//!   --first-input trim` runs it (the convention of fmpy's container runtime: both components
//!   step from the previous outputs, the controller's first output is its trim input).

use crate::ls_ref::{self, Experiment, PLANT_TOLERANCE, Param, STEP, Table};
use crate::parts::R;
use std::path::{Path, PathBuf};
use waverider::model::{INPUT_NAMES, STATE_NAMES};
use waverider::settings::{ControllerKind, FirstInput, Model, Purpose, RunSettings, Validated};
use waverider::sim::closed_loop::Ordering;
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION};

/// The container FMU's model identifier.
pub const ID: &str = "ClosedLoopLqrFlexible";
/// The smoke test's stop time [s].
const STOP: f64 = 1.0;
const MADE_BY: &str = "waverider simulate --plant flexible --controller flexible --ordering jacobi --first-input trim \
                       --step 0.005 --duration 1 at the parameter set";

/// The container's parameters and their start values (the regulator scenario's start).
fn parameters() -> Vec<Param> {
    let [dv0, dalpha0, ..] = NOMINAL_PERTURBATION;
    [("mach0", DESIGN_MACH), ("h0", DESIGN_ALTITUDE), ("dv0", dv0), ("dalpha0", dalpha0)]
        .into_iter()
        .map(|(name, v)| Param { name: name.into(), ty: "Real", value: format!("{v:?}") })
        .collect()
}

/// The smoke test's reference: time, the 11 states and the control, at every communication point.
fn reference() -> R<Table> {
    let [dv0, dalpha0, ..] = NOMINAL_PERTURBATION;
    let s = RunSettings {
        mach: Some(DESIGN_MACH),
        altitude: Some(DESIGN_ALTITUDE),
        plant: Some(Model::Flexible),
        controller: Some(ControllerKind::Flexible),
        ordering: Some(Ordering::Jacobi),
        first_input: Some(FirstInput::Trim),
        step: Some(STEP),
        duration: Some(STOP),
        perturbation: [Some(dv0), Some(dalpha0), None, None, None],
        ..Default::default()
    };
    let Validated::Regulate { scenario, config } = s.validate(Purpose::Simulate)? else {
        return Err("the container's smoke test is a regulator run".into());
    };
    let (_, r) = scenario.run(&config)?;
    if r.diverged_at.is_some() {
        return Err(format!("the container's reference run stopped early: {:?}", r.reason).into());
    }
    let mut columns = vec!["time".to_string()];
    columns.extend(STATE_NAMES.iter().chain(&INPUT_NAMES).map(|s| s.to_string()));
    let rows = (0..r.times.len())
        .map(|k| {
            std::iter::once(r.times[k]).chain(r.states[k].iter().copied()).chain(r.inputs[k].iter().copied()).collect()
        })
        .collect();
    Ok(Table { columns, rows })
}

/// Writes the container's FMI-LS-REF files under `<out>/ls-ref/ClosedLoopLqrFlexible/`; returns
/// that directory.
pub fn write(out: &Path) -> R<PathBuf> {
    let exps = [Experiment {
        name: "smoke-test",
        purpose: "smoke-test",
        description: format!("the closed loop for {STOP} s from the regulator scenario's start"),
        parameter_set: "default.ssv",
        stop: STOP,
        tolerance: PLANT_TOLERANCE,
        input: None,
        reference: reference()?,
        made_by: MADE_BY,
    }];
    let dir = out.join("ls-ref").join(ID);
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    for (name, bytes) in ls_ref::assemble(ID, &parameters(), &exps, &[], false)? {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().ok_or("a file without a folder")?)?;
        std::fs::write(path, bytes)?;
    }
    Ok(dir)
}
