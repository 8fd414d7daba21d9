//! The LPV model of the envelope (issue 26): at every grid point (Mach × altitude) the trim and
//! the linearization (A, B) about it (MODEL.md (S-10.2) central differences, or the exact
//! forward-mode Jacobian), C = I and D = 0 for the states; points without a trim are marked
//! (`trimmed` false, NaN arrays).
//!
//! The trims are the envelope's ([`super::envelope::envelope`]: each Mach column continued from
//! its highest altitude down, columns in parallel), so an LPV grid point is trimmed exactly where
//! the envelope has a trim state (also where the trim input lies outside the controller limits:
//! `flyable` says which are inside). The linearizations run in parallel
//! ([`crate::parallel::map`]). No I/O.

use super::envelope::{Options, envelope};
use super::lqr::Weights;
use super::schedule::InputLimits;
use super::trim::{linearize, linearize_exact};
use crate::model::{Input, Params, State, Vehicle};

/// The linear models over the grid; arrays in C order over (mach, altitude, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Lpv {
    /// The grid's Mach numbers, ascending \[1\].
    pub mach: Vec<f64>,
    /// The grid's altitudes, ascending \[m\].
    pub altitude: Vec<f64>,
    /// "rigid" (5 states) or "flexible" (11).
    pub model: &'static str,
    /// States n.
    pub n: usize,
    /// "central-difference" or "exact".
    pub method: &'static str,
    /// (Nm, Nh, n, n).
    pub a: Vec<f64>,
    /// (Nm, Nh, n, 2).
    pub b: Vec<f64>,
    /// (Nm, Nh, n).
    pub x_trim: Vec<f64>,
    /// (Nm, Nh, 2).
    pub u_trim: Vec<f64>,
    /// (Nm, Nh): a trim exists (and the linearization stays in the model's domain).
    pub trimmed: Vec<bool>,
    /// (Nm, Nh): trimmed with the trim input within the controller limits (the envelope's `trim`).
    pub flyable: Vec<bool>,
    /// (Nm, Nh): why not trimmed (None where trimmed).
    pub cause: Vec<Option<String>>,
}

impl Lpv {
    /// The output matrix C = I (n × n, row-major): the outputs y = C x + D u are the states, the
    /// same at every grid point (written once, not per point).
    pub fn c(&self) -> Vec<f64> {
        (0..self.n * self.n).map(|k| if k / self.n == k % self.n { 1.0 } else { 0.0 }).collect()
    }

    /// The feedthrough D = 0 (n × 2), the same at every grid point.
    pub fn d(&self) -> Vec<f64> {
        vec![0.0; self.n * 2]
    }
}

/// The LPV model of the vehicle (rigid if `modes = 0`) over `machs` × `altitudes`.
pub fn lpv(
    params: &Params,
    machs: &[f64],
    altitudes: &[f64],
    exact: bool,
    limits: &InputLimits,
) -> Result<Lpv, String> {
    let veh = Vehicle::new(params.clone()).map_err(|e| e.to_string())?;
    let n = veh.n_states();
    let env =
        envelope(params, machs, altitudes, &Options { limits: *limits, lqr: false, weights: Weights::default() })?;
    let lin = crate::parallel::map(&env.points, |p| {
        let (xv, u) = (p.x.as_ref()?, p.u?);
        let mut x = State::zeros();
        x.as_mut_slice()[..n].copy_from_slice(xv);
        let u = Input::new(u[0], u[1]);
        let r = if exact { linearize_exact(&veh, &x, &u) } else { linearize(&veh, &x, &u) };
        Some(r.map_err(|e| e.to_string()).map(|(a, b)| (x, u, a, b)))
    });
    let pts = env.points.len();
    let nan = f64::NAN;
    let mut out = Lpv {
        mach: machs.to_vec(),
        altitude: altitudes.to_vec(),
        model: env.model,
        n,
        method: if exact { "exact" } else { "central-difference" },
        a: vec![nan; pts * n * n],
        b: vec![nan; pts * n * 2],
        x_trim: vec![nan; pts * n],
        u_trim: vec![nan; pts * 2],
        trimmed: vec![false; pts],
        flyable: vec![false; pts],
        cause: vec![None; pts],
    };
    for (k, (p, l)) in env.points.iter().zip(lin).enumerate() {
        match l {
            Some(Ok((x, u, a, b))) => {
                for i in 0..n {
                    for j in 0..n {
                        out.a[(k * n + i) * n + j] = a[(i, j)];
                    }
                    out.b[(k * n + i) * 2] = b[(i, 0)];
                    out.b[(k * n + i) * 2 + 1] = b[(i, 1)];
                    out.x_trim[k * n + i] = x[i];
                }
                out.u_trim[k * 2] = u[0];
                out.u_trim[k * 2 + 1] = u[1];
                out.trimmed[k] = true;
                out.flyable[k] = p.trim;
            }
            Some(Err(e)) => out.cause[k] = Some(format!("the linearization leaves the model's domain: {e}")),
            None => out.cause[k] = Some(p.cause.clone().unwrap_or_else(|| "no trim".into())),
        }
    }
    Ok(out)
}
