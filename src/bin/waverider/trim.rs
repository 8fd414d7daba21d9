//! `waverider trim`: the trim state and inputs at the flight condition, and the trim JSON that
//! `linearize` and `modes` report too.

use crate::common::{ActuatorArgs, CliResult, Common, condition, vehicle};
use crate::output::{model_name, state_slice};
use serde_json::{Value, json};
use waverider::analysis::{self, trim};
use waverider::model::actuators::Actuators;
use waverider::model::{INPUT_NAMES, STATE_NAMES, Vehicle};

pub(crate) fn do_trim(c: &Common) -> Result<(Vehicle, analysis::Trim), String> {
    do_trim_with(c, &ActuatorArgs::default()).map(|(v, t, _)| (v, t))
}

/// [`do_trim`] with the actuators of `--actuator` (linearize, modes).
pub(crate) fn do_trim_with(
    c: &Common,
    act: &ActuatorArgs,
) -> Result<(Vehicle, analysis::Trim, Option<Actuators>), String> {
    let (p, mach, altitude, actuators) = condition(c, act)?;
    let veh = vehicle(p)?;
    let t = trim(&veh, mach, altitude).map_err(|e| e.to_string())?;
    if let Some(a) = &actuators {
        waverider::settings::check_trim_in_actuators(t.u[1], a)?;
    }
    Ok((veh, t, actuators))
}

/// The JSON fields every trim-based command reports: model, flight condition, trim x and u, names.
pub(crate) fn trim_json(c: &Common, n: usize, t: &analysis::Trim) -> serde_json::Map<String, Value> {
    let v = json!({"model": model_name(n), "mach": c.mach, "altitude": c.altitude,
                   "x": state_slice(&t.x, n), "u": [t.u[0], t.u[1]],
                   "states": &STATE_NAMES[..n], "inputs": INPUT_NAMES});
    match v {
        Value::Object(m) => m,
        _ => unreachable!("an object literal"),
    }
}

pub(crate) fn cmd_trim(c: &Common) -> CliResult {
    let (veh, t) = do_trim(c)?;
    let n = veh.n_states();
    if c.json {
        let mut m = trim_json(c, n, &t);
        m.insert("residual".into(), json!(t.residual));
        m.insert("residual_max".into(), json!(t.residual_max));
        println!("{}", Value::Object(m));
    } else {
        println!(
            "{} trim at Mach {}, h = {} m (max scaled residual {:.2e})",
            model_name(n),
            c.mach,
            c.altitude,
            t.residual_max
        );
        for i in 0..n {
            println!("  {:<9} = {:>22.15}", STATE_NAMES[i], t.x[i]);
        }
        println!("  {:<9} = {:>22.15}\n  {:<9} = {:>22.15}", "phi", t.u[0], "delta_e", t.u[1]);
    }
    Ok(())
}

pub(crate) fn run(c: &Common) -> CliResult {
    cmd_trim(c)
}
