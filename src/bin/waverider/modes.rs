//! `waverider modes`: the open-loop eigenvalues with damping, natural frequency and mode name.

use crate::common::{ActuatorArgs, CliResult, Common};
use crate::output::model_name;
use crate::trim::do_trim_with;
use clap::Args;
use serde_json::{Value, json};
use waverider::analysis::{self, classify, linearize};

pub(crate) fn modes_json(m: &[analysis::Mode]) -> Value {
    serde_json::to_value(m).expect("modes serialize")
}

/// `modes`' arguments.
#[derive(Args, Clone, Default)]
pub(crate) struct ModesArgs {
    #[command(flatten)]
    pub(crate) actuators: ActuatorArgs,
}

pub(crate) fn cmd_modes(c: &Common, args: &ModesArgs) -> CliResult {
    let (veh, t, actuators) = do_trim_with(c, &args.actuators)?;
    let (a, _) = linearize(&veh, &t.x, &t.u).map_err(|e| e.to_string())?;
    let modes = match &actuators {
        Some(act) => analysis::actuated::classify_actuated(&a, act),
        None => classify(&a),
    }
    .ok_or("the eigenvalues of A did not converge (QR iteration)")?;
    if c.json {
        let mut v = json!({"model": model_name(veh.n_states()), "mach": c.mach, "altitude": c.altitude, "modes": modes_json(&modes)});
        if let Some(act) = &actuators {
            v["actuators"] = json!(act);
        }
        println!("{v}");
    } else {
        println!("{} model at Mach {}, h = {} m", model_name(veh.n_states()), c.mach, c.altitude);
        println!("  {:<18} {:>12} {:>12} {:>10} {:>10}", "mode", "re", "im", "damping", "omega_n");
        for m in &modes {
            println!("  {:<18} {:>12.5} {:>12.5} {:>10.5} {:>10.5}", m.mode, m.re, m.im, m.damping, m.frequency);
        }
    }
    Ok(())
}

pub(crate) fn run(c: &Common, a: &ModesArgs) -> CliResult {
    cmd_modes(c, a)
}
