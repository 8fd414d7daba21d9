//! `waverider eval`: the right-hand side and the intermediate quantities at a state and input.

use crate::common::{CliResult, Common, params, parse_list, vehicle};
use crate::output::{model_name, state_slice, vec_json};
use clap::Args;
use serde_json::json;
use waverider::model::{Input, STATE_NAMES, State};

// `eval`'s arguments (the subcommand's help is its variant's in cli.rs).
#[derive(Args, Clone)]
pub(crate) struct EvalArgs {
    /// State v,alpha,q,h,theta[,eta1,eta1_dot,...,eta3_dot] (5 values: rigid)
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) x: String,
    /// Input phi,delta_e
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) u: String,
}

pub(crate) fn run(c: &Common, a: &EvalArgs) -> CliResult {
    cmd_eval(c, &a.x, &a.u)
}

pub(crate) fn cmd_eval(c: &Common, xs: &str, us: &str) -> CliResult {
    let xv = parse_list("x", xs)?;
    let uv = parse_list("u", us)?;
    if xv.len() != 5 && xv.len() != 11 {
        return Err(format!("--x: expected 5 (rigid) or 11 (flexible) values, got {}", xv.len()));
    }
    if uv.len() != 2 {
        return Err(format!("--u: expected 2 values (phi,delta_e), got {}", uv.len()));
    }
    if c.mach_arg.is_some() || c.altitude_arg.is_some() {
        return Err("--mach and --altitude do not apply to eval: the state --x holds v and h".into());
    }
    let mut p = params(c)?;
    if xv.len() == 5 {
        p.modes = 0;
    } else if p.modes == 0 {
        return Err("--x has 11 values but the model is rigid (--rigid or modes=0): give 5".into());
    }
    let veh = vehicle(p)?;
    let mut x = State::zeros();
    x.as_mut_slice()[..xv.len()].copy_from_slice(&xv);
    let u = Input::new(uv[0], uv[1]);
    let (xdot, inter) = veh.evaluate(&x, &u).map_err(|e| e.to_string())?;
    let n = xv.len();
    let mut obj = serde_json::to_value(&inter).map_err(|e| e.to_string())?;
    let m = obj.as_object_mut().expect("struct");
    m.insert("model".into(), json!(model_name(n)));
    m.insert("x".into(), vec_json(&xv));
    m.insert("u".into(), vec_json(&uv));
    m.insert("xdot".into(), vec_json(&state_slice(&xdot, n)));
    if c.json {
        println!("{obj}");
    } else {
        println!("{} model", model_name(n));
        for i in 0..n {
            println!("  d{:<9}/dt = {:>24.16e}", STATE_NAMES[i], xdot[i]);
        }
        for (k, v) in m.iter() {
            if !matches!(k.as_str(), "x" | "u" | "xdot" | "model") {
                println!("  {k:<10} = {v}");
            }
        }
    }
    Ok(())
}
