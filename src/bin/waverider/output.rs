//! `waverider/output.rs`: what the commands print and write: every stdout line through [`out`]
//! (a closed pipe ends the command quietly), the JSON helpers and the trajectory CSV.

use serde_json::{Value, json};
use waverider::model::{INPUT_NAMES, STATE_NAMES, State};
use waverider::sim::SimResult;

/// Write one line on stdout; a closed pipe (EPIPE) ends the process quietly with status 0, any
/// other write error with status 1 and one line on stderr.
pub(crate) fn out(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let mut o = std::io::stdout().lock();
    if let Err(e) = o.write_fmt(args).and_then(|_| o.write_all(b"\n")) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("waverider: error: stdout: {e}");
        std::process::exit(1);
    }
}

pub(crate) fn vec_json(v: &[f64]) -> Value {
    json!(v)
}

pub(crate) fn state_slice(x: &State, n: usize) -> Vec<f64> {
    x.as_slice()[..n].to_vec()
}

pub(crate) fn matrix_json(m: &nalgebra::DMatrix<f64>) -> Value {
    Value::Array((0..m.nrows()).map(|i| json!((0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>())).collect())
}

pub(crate) fn model_name(n: usize) -> &'static str {
    if n == 5 { "rigid" } else { "flexible" }
}

pub(crate) fn write_csv(path: &std::path::Path, r: &SimResult) -> std::io::Result<()> {
    write_csv_refs(path, r, None)
}

/// The trajectory CSV; with references, the columns v_ref,h_ref after delta_e.
pub(crate) fn write_csv_refs(
    path: &std::path::Path,
    r: &SimResult,
    refs: Option<(&[f64], &[f64])>,
) -> std::io::Result<()> {
    use std::io::Write;
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    let extra = if refs.is_some() { ",v_ref,h_ref" } else { "" };
    writeln!(f, "time,{},{}{extra}", STATE_NAMES.join(","), INPUT_NAMES.join(","))?;
    for k in 0..r.times.len() {
        let x = &r.states[k];
        write!(f, "{}", r.times[k])?;
        for v in x.iter() {
            write!(f, ",{v}")?;
        }
        write!(f, ",{},{}", r.inputs[k][0], r.inputs[k][1])?;
        if let Some((v, h)) = refs {
            write!(f, ",{},{}", v[k], h[k])?;
        }
        writeln!(f)?;
    }
    f.flush()
}
