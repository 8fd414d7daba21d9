//! `waverider lpv --mach A:B:STEP --altitude A:B:STEP [--rigid|--flexible] [--exact] [--out DIR]
//! [--json]`: the LPV model of `analysis::lpv` (the trims and A, B at every grid point; C = I,
//! D = 0), written with `--out` as `DIR/lpv.npz` (numpy arrays `mach` (Nm), `altitude` (Nh), `A`
//! (Nm, Nh, n, n), `B` (Nm, Nh, n, 2), `x_trim` (Nm, Nh, n), `u_trim` (Nm, Nh, 2), `trimmed` and
//! `flyable` (Nm, Nh, bool), `states` (n) and `inputs` (2) as unicode strings; NaN where not
//! trimmed), by the `ndarray-npy` crate, and `DIR/lpv.json` (the same arrays nested, NaN as null,
//! with `cause` per point, `model` and `method`). `--json` prints that JSON on stdout.

use crate::common::Common;
use ndarray::{ArrayD, IxDyn};
use ndarray_npy::{NpzWriter, WritableElement, WriteDataError};
use serde_json::{Value, json};
use std::path::Path;
use waverider::analysis::envelope::envelope_grid_text;
use waverider::analysis::lpv::{Lpv, lpv};
use waverider::analysis::schedule::parse_range;
use waverider::model::{INPUT_NAMES, STATE_NAMES};
use waverider::sim::tracking::OUTPUT_LIMITS;

/// Width of the unicode strings `states` and `inputs` (numpy dtype `<U16`).
const NAME_WIDTH: usize = 16;

/// A name as numpy's fixed-width unicode (`<U16`: UCS-4, little-endian, zero-padded).
struct Name(String);

impl WritableElement for Name {
    fn type_descriptor() -> py_literal::Value {
        py_literal::Value::String(format!("<U{NAME_WIDTH}"))
    }
    fn write<W: std::io::Write>(&self, mut writer: W) -> Result<(), WriteDataError> {
        let mut buf = [0u8; 4 * NAME_WIDTH];
        for (k, c) in self.0.chars().take(NAME_WIDTH).enumerate() {
            buf[4 * k..4 * k + 4].copy_from_slice(&(c as u32).to_le_bytes());
        }
        writer.write_all(&buf).map_err(WriteDataError::from)
    }
    fn write_slice<W: std::io::Write>(slice: &[Self], mut writer: W) -> Result<(), WriteDataError> {
        slice.iter().try_for_each(|s| s.write(&mut writer))
    }
}

/// The LPV grid sub-command's arguments (the grids are the global --mach and --altitude).
#[derive(clap::Args, Clone)]
pub(crate) struct LpvArgs {
    /// Exact derivatives (dual numbers), not (S-10.2) central differences
    #[arg(long)]
    exact: bool,
    /// Write lpv.npz and lpv.json into DIR
    #[arg(long, value_name = "DIR")]
    out: Option<std::path::PathBuf>,
}

pub(crate) fn run(c: &Common, a: &LpvArgs) -> Result<(), String> {
    let grid = |arg: &Option<String>, axis| arg.clone().unwrap_or_else(|| envelope_grid_text(axis));
    let machs = parse_range(&grid(&c.mach_arg, 0)).map_err(|e| format!("--mach {e}"))?;
    let alts = parse_range(&grid(&c.altitude_arg, 1)).map_err(|e| format!("--altitude {e}"))?;
    waverider::settings::check_grid(&machs, &alts)?;
    let p = crate::common::params(c)?;
    let t0 = std::time::Instant::now();
    let l = lpv(&p, &machs, &alts, a.exact, &OUTPUT_LIMITS)?;
    let elapsed = t0.elapsed().as_secs_f64();
    let value = to_json(&l);
    if let Some(dir) = &a.out {
        let err = |e: String| format!("--out {}: {e}", dir.display());
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
        write_npz(&dir.join("lpv.npz"), &l).map_err(err)?;
        std::fs::write(dir.join("lpv.json"), value.to_string()).map_err(|e| err(e.to_string()))?;
    }
    if c.json {
        println!("{value}");
    } else {
        let trimmed = l.trimmed.iter().filter(|t| **t).count();
        println!(
            "{} LPV model ({}): {} points ({} Mach x {} altitudes), {trimmed} trimmed, {} states, {:.3} s",
            l.model,
            l.method,
            l.trimmed.len(),
            machs.len(),
            alts.len(),
            l.n,
            elapsed
        );
        if let Some(dir) = &a.out {
            println!("wrote {}/lpv.npz, lpv.json", dir.display());
        }
    }
    Ok(())
}

fn shaped(l: &Lpv, tail: &[usize], v: &[f64]) -> ArrayD<f64> {
    let mut shape = vec![l.mach.len(), l.altitude.len()];
    shape.extend_from_slice(tail);
    ArrayD::from_shape_vec(IxDyn(&shape), v.to_vec()).expect("the library's shape")
}

fn write_npz(path: &Path, l: &Lpv) -> Result<(), String> {
    let f = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut w = NpzWriter::new(f);
    let (nm, nh, n) = (l.mach.len(), l.altitude.len(), l.n);
    let names = |v: &[&str]| ArrayD::from_shape_vec(IxDyn(&[v.len()]), v.iter().map(|s| Name(s.to_string())).collect());
    let e = |e: ndarray_npy::WriteNpzError| e.to_string();
    w.add_array("mach", &ndarray::arr1(&l.mach)).map_err(e)?;
    w.add_array("altitude", &ndarray::arr1(&l.altitude)).map_err(e)?;
    w.add_array("A", &shaped(l, &[n, n], &l.a)).map_err(e)?;
    w.add_array("B", &shaped(l, &[n, 2], &l.b)).map_err(e)?;
    let fixed = |cols: usize, v: Vec<f64>| ndarray::Array2::from_shape_vec((n, cols), v).expect("shape");
    w.add_array("C", &fixed(n, l.c())).map_err(e)?;
    w.add_array("D", &fixed(2, l.d())).map_err(e)?;
    w.add_array("x_trim", &shaped(l, &[n], &l.x_trim)).map_err(e)?;
    w.add_array("u_trim", &shaped(l, &[2], &l.u_trim)).map_err(e)?;
    let bools = |v: &[bool]| ndarray::Array2::from_shape_vec((nm, nh), v.to_vec()).expect("shape");
    w.add_array("trimmed", &bools(&l.trimmed)).map_err(e)?;
    w.add_array("flyable", &bools(&l.flyable)).map_err(e)?;
    w.add_array("states", &names(&STATE_NAMES[..n]).expect("shape")).map_err(e)?;
    w.add_array("inputs", &names(&INPUT_NAMES).expect("shape")).map_err(e)?;
    w.finish().map_err(e)?;
    Ok(())
}

/// An array of the library's C order nested by its shape (NaN becomes null in JSON).
fn nest(v: &[f64], shape: &[usize]) -> Value {
    if shape.len() == 1 {
        return json!(v);
    }
    let inner: usize = shape[1..].iter().product();
    Value::Array(v.chunks(inner.max(1)).take(shape[0]).map(|c| nest(c, &shape[1..])).collect())
}

fn to_json(l: &Lpv) -> Value {
    let (nm, nh, n) = (l.mach.len(), l.altitude.len(), l.n);
    let grid2 = |v: Vec<Value>| Value::Array(v.chunks(nh).map(|c| Value::Array(c.to_vec())).collect());
    json!({
        "model": l.model, "method": l.method, "mach": l.mach, "altitude": l.altitude,
        "states": &STATE_NAMES[..n], "inputs": INPUT_NAMES,
        "A": nest(&l.a, &[nm, nh, n, n]), "B": nest(&l.b, &[nm, nh, n, 2]),
        "C": nest(&l.c(), &[n, n]), "D": nest(&l.d(), &[n, 2]),
        "x_trim": nest(&l.x_trim, &[nm, nh, n]), "u_trim": nest(&l.u_trim, &[nm, nh, 2]),
        "trimmed": grid2(l.trimmed.iter().map(|t| json!(t)).collect()),
        "flyable": grid2(l.flyable.iter().map(|t| json!(t)).collect()),
        "cause": grid2(l.cause.iter().map(|t| json!(t)).collect()),
    })
}
