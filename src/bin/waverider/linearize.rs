//! `waverider linearize`: A and B about the trim, central differences or exact (dual numbers).

use crate::common::{ActuatorArgs, CliResult, Common};
use crate::output::matrix_json;
use crate::trim::{do_trim_with, trim_json};
use clap::Args;
use serde_json::{Value, json};
use waverider::analysis::{self, linearize};
use waverider::model::STATE_NAMES;
use waverider::model::actuators::ACTUATOR_STATE_NAMES;

// `linearize`'s arguments (the subcommand's help is its variant's in cli.rs).
#[derive(Args, Clone)]
pub(crate) struct LinearizeArgs {
    /// Exact derivatives (dual numbers), not (S-10.2) central differences
    #[arg(long)]
    pub(crate) exact: bool,
    #[command(flatten)]
    pub(crate) actuators: ActuatorArgs,
}

pub(crate) fn run(c: &Common, a: &LinearizeArgs) -> CliResult {
    cmd_linearize(c, a.exact, &a.actuators)
}

pub(crate) fn cmd_linearize(c: &Common, exact: bool, act: &ActuatorArgs) -> CliResult {
    let (veh, t, actuators) = do_trim_with(c, act)?;
    let lin = if exact { analysis::linearize_exact } else { linearize };
    let (a, b) = lin(&veh, &t.x, &t.u).map_err(|e| e.to_string())?;
    // With actuators: the plant behind them, states [x, delta_e_act, delta_e_act_dot, phi_act].
    let (a, b) = match &actuators {
        Some(act) => analysis::actuated::linear_model(&a, &b, act),
        None => (a, b),
    };
    let names: Vec<&str> = STATE_NAMES[..veh.n_states()]
        .iter()
        .copied()
        .chain(actuators.iter().flat_map(|_| ACTUATOR_STATE_NAMES))
        .collect();
    let n = names.len();
    let method = if exact { "exact (forward-mode dual numbers)" } else { "central differences (S-10.2)" };
    if c.json {
        let mut m = trim_json(c, veh.n_states(), &t);
        m.insert("method".into(), json!(if exact { "exact" } else { "central-difference" }));
        if let Some(act) = &actuators {
            m.insert("state_names".into(), json!(names));
            m.insert("actuators".into(), json!(act));
        }
        m.insert("A".into(), matrix_json(&a));
        m.insert("B".into(), matrix_json(&b));
        println!("{}", Value::Object(m));
    } else {
        println!("linearization: {method}");
        println!("A ({n}x{n}), rows and columns {}", names.join(", "));
        for i in 0..n {
            println!("  {}", (0..n).map(|j| format!("{:>12.5e}", a[(i, j)])).collect::<Vec<_>>().join(" "));
        }
        println!("B ({n}x2), columns phi, delta_e");
        for i in 0..n {
            println!("  {:>12.5e} {:>12.5e}", b[(i, 0)], b[(i, 1)]);
        }
    }
    Ok(())
}
