//! `waverider lqr`: the LQR gain (or with `--integral` the LQI gain) and the closed-loop
//! eigenvalues.

use crate::common::{CliResult, Common, IntegralWeightArgs, Model, WeightArgs, base_settings, vehicle};
use crate::output::{matrix_json, model_name, state_slice};
use clap::Args;
use serde_json::{Value, json};
use waverider::analysis::lqi::INTEGRATOR_NAMES;
use waverider::analysis::{self, IntegralWeights, Weights};
use waverider::model::{INPUT_NAMES, Params, STATE_NAMES};
use waverider::settings::{Purpose, RunSettings, Validated};

// `lqr`'s arguments (the subcommand's help is its variant's in cli.rs).
#[derive(Args, Clone)]
pub(crate) struct LqrArgs {
    /// Design model: rigid|flexible (default flexible)
    #[arg(long, value_enum, value_name = "MODEL", hide_possible_values = true)]
    pub(crate) design: Option<Model>,
    #[command(flatten)]
    pub(crate) weights: WeightArgs,
    /// LQI: add int_v, int_h; u = u* + K [x - x*; int_v; int_h]
    #[arg(long)]
    pub(crate) integral: bool,
    #[command(flatten)]
    pub(crate) integral_weights: IntegralWeightArgs,
}

pub(crate) fn run(c: &Common, a: &LqrArgs) -> CliResult {
    let LqrArgs { design, weights, integral, integral_weights } = a;
    let s = RunSettings {
        design: design.map(Model::settings),
        integral: *integral,
        weights: weights.given(),
        q_int_v: integral_weights.q_int_v,
        q_int_h: integral_weights.q_int_h,
        ..base_settings(c)?
    };
    match s.validate(Purpose::Lqr)? {
        Validated::Lqr { design, mach, altitude, weights, integral: None } => {
            cmd_lqr(c, design, mach, altitude, &weights)
        }
        Validated::Lqr { design, mach, altitude, weights, integral: Some(iw) } => {
            cmd_lqi(c, design, mach, altitude, &weights, &iw)
        }
        _ => unreachable!("Purpose::Lqr"),
    }
}

pub(crate) fn cmd_lqr(c: &Common, design: Params, mach: f64, altitude: f64, w: &Weights) -> CliResult {
    debug_assert_eq!((mach, altitude), (c.mach, c.altitude));
    let veh = vehicle(design)?;
    let l = analysis::design(&veh, c.mach, c.altitude, w).map_err(|e| e.to_string())?;
    let n = veh.n_states();
    let cl: Vec<Value> = l.closed_loop.iter().map(|(re, im)| json!({"re": re, "im": im})).collect();
    if c.json {
        println!(
            "{}",
            json!({"design": model_name(n), "mach": c.mach, "altitude": c.altitude,
                   "K": matrix_json(&l.k), "states": &STATE_NAMES[..n], "inputs": INPUT_NAMES,
                   "x_trim": state_slice(&l.x_trim, n), "u_trim": [l.u_trim[0], l.u_trim[1]],
                   "weights": w, "closed_loop": cl, "closed_loop_max_re": l.max_closed_loop_re(),
                   "riccati_residual": l.relative_residual, "A": matrix_json(&l.a), "B": matrix_json(&l.b)})
        );
    } else {
        println!("LQR on the {} model at Mach {}, h = {} m: u = u* + K (x - x*)", model_name(n), c.mach, c.altitude);
        for (i, name) in INPUT_NAMES.iter().enumerate() {
            println!(
                "  K[{name}] = [{}]",
                (0..n).map(|j| format!("{:.6e}", l.k[(i, j)])).collect::<Vec<_>>().join(", ")
            );
        }
        println!(
            "  closed-loop max Re = {:.6}, relative Riccati residual = {:.2e}",
            l.max_closed_loop_re(),
            l.relative_residual
        );
    }
    Ok(())
}

pub(crate) fn cmd_lqi(
    c: &Common,
    design: Params,
    mach: f64,
    altitude: f64,
    w: &Weights,
    iw: &IntegralWeights,
) -> CliResult {
    debug_assert_eq!((mach, altitude), (c.mach, c.altitude));
    let veh = vehicle(design)?;
    let l = analysis::design_lqi(&veh, c.mach, c.altitude, w, iw).map_err(|e| e.to_string())?;
    let n = l.n;
    let states: Vec<&str> = STATE_NAMES[..n].iter().chain(INTEGRATOR_NAMES.iter()).copied().collect();
    let cl: Vec<Value> = l.closed_loop.iter().map(|(re, im)| json!({"re": re, "im": im})).collect();
    if c.json {
        println!(
            "{}",
            json!({"design": model_name(n), "integral": true, "mach": c.mach, "altitude": c.altitude,
                   "K": matrix_json(&l.k), "Q": l.q.as_slice(), "R": l.r.as_slice(), "states": states,
                   "inputs": INPUT_NAMES, "x_trim": state_slice(&l.x_trim, n), "u_trim": [l.u_trim[0], l.u_trim[1]],
                   "weights": w, "integral_weights": iw, "closed_loop": cl,
                   "closed_loop_max_re": l.max_closed_loop_re(), "riccati_residual": l.relative_residual,
                   "A": matrix_json(&l.a), "B": matrix_json(&l.b)})
        );
    } else {
        println!(
            "LQI on the {} model at Mach {}, h = {} m: u = u* + K [x - x*; int_v; int_h]",
            model_name(n),
            c.mach,
            c.altitude
        );
        println!("  states: {}", states.join(", "));
        for (i, name) in INPUT_NAMES.iter().enumerate() {
            println!(
                "  K[{name}] = [{}]",
                (0..n + 2).map(|j| format!("{:.6e}", l.k[(i, j)])).collect::<Vec<_>>().join(", ")
            );
        }
        println!(
            "  closed-loop max Re = {:.6}, relative Riccati residual = {:.2e}",
            l.max_closed_loop_re(),
            l.relative_residual
        );
    }
    Ok(())
}
