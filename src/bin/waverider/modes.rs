//! `waverider modes`: the open-loop eigenvalues with damping, natural frequency and mode name.

use crate::common::{CliResult, Common};
use crate::output::model_name;
use crate::trim::do_trim;
use serde_json::{Value, json};
use waverider::analysis::{self, classify, linearize};

pub(crate) fn modes_json(m: &[analysis::Mode]) -> Value {
    serde_json::to_value(m).expect("modes serialize")
}

pub(crate) fn cmd_modes(c: &Common) -> CliResult {
    let (veh, t) = do_trim(c)?;
    let (a, _) = linearize(&veh, &t.x, &t.u).map_err(|e| e.to_string())?;
    let modes = classify(&a).ok_or("the eigenvalues of A did not converge (QR iteration)")?;
    if c.json {
        println!(
            "{}",
            json!({"model": model_name(veh.n_states()), "mach": c.mach, "altitude": c.altitude, "modes": modes_json(&modes)})
        );
    } else {
        println!("{} model at Mach {}, h = {} m", model_name(veh.n_states()), c.mach, c.altitude);
        println!("  {:<18} {:>12} {:>12} {:>10} {:>10}", "mode", "re", "im", "damping", "omega_n");
        for m in &modes {
            println!("  {:<18} {:>12.5} {:>12.5} {:>10.5} {:>10.5}", m.mode, m.re, m.im, m.damping, m.frequency);
        }
    }
    Ok(())
}

pub(crate) fn run(c: &Common) -> CliResult {
    cmd_modes(c)
}
