//! Gain scheduling of the LQI design over a grid of flight conditions (issue 11).
//!
//! Every grid point (Mach × altitude) gets its own trim, linearization and LQI gain
//! ([`super::lqi`]) on the design model. A point without trim, whose trim fails the flyability
//! rule ([`flyability`], shared with the envelope: thermally choked, or a trim input outside the
//! controller's limits), or whose design fails (no stabilizing CARE solution) is **not flyable**
//! and keeps its cause.
//!
//! **Scheduling variables: the reference**, σ = (Ma_ref, h_ref) with Ma_ref = v_ref / a(h_ref),
//! not the measured Mach and altitude. The reference is exogenous and shaped
//! ([`crate::sim::command`]), so scheduling on it adds no feedback path through the schedule
//! (the gain does not move with the plant's own oscillations, which the measured state would
//! feed back through ∂K/∂σ), and the interpolated trim (x*, u*) is the feedforward of the
//! flight condition being commanded. With a constant reference the gain, x* and u* are
//! constant, so u is continuous (affine) in the state wherever the state is, on either side of a
//! cell boundary: there is no bump. When the reference moves, K, x* and u* are bilinear in σ
//! and hence continuous across cell boundaries (tests/tracking.rs checks both).
//!
//! **Interpolation** is bilinear in (Mach, altitude) over a cell whose four corners are flyable.
//! A σ outside the grid is clamped to the grid's edge; a σ in a cell with a non-flyable corner
//! is clamped into the nearest cell whose corners are all flyable (distance in grid steps). The
//! caller ([`crate::sim::tracking`]) logs one warning the first time either happens.
//!
//! The design of the grid runs on `std::thread::scope` threads (one per available core). No I/O.

use super::lqi::{IntegralWeights, Lqi, design_lqi_at};
use super::lqr::Weights;
use super::trim::{Trim, linearize, trim};
use crate::model::atmosphere::us76;
use crate::model::{Input, State, Vehicle};
use nalgebra::DMatrix;

/// Grid values A, A + STEP, ..., up to B: both ends included when (B − A)/STEP is an integer
/// (to 1e-9), `A:A:STEP` is one point (DESIGN.md "Envelope").
pub fn grid_range(a: f64, b: f64, step: f64) -> Result<Vec<f64>, String> {
    if !(a.is_finite() && b.is_finite() && step.is_finite()) {
        return Err(format!("range {a}:{b}:{step}: expected finite numbers"));
    }
    if b < a {
        return Err(format!("range {a}:{b}:{step}: the end is below the start"));
    }
    if a == b {
        return Ok(vec![a]);
    }
    if !(step > 0.0) {
        return Err(format!("range {a}:{b}:{step}: expected a step > 0"));
    }
    let n = ((b - a) / step + 1e-9).floor() as usize;
    if n > 100_000 {
        return Err(format!("range {a}:{b}:{step}: more than 100000 points"));
    }
    Ok((0..=n)
        .map(|i| if i == n && ((b - a) / step - n as f64).abs() < 1e-9 { b } else { a + i as f64 * step })
        .collect())
}

/// Parse `A:B:STEP`.
pub fn parse_range(s: &str) -> Result<Vec<f64>, String> {
    let f: Vec<&str> = s.split(':').collect();
    if f.len() != 3 {
        return Err(format!("'{s}': expected A:B:STEP"));
    }
    let num = |i: usize| f[i].trim().parse::<f64>().map_err(|_| format!("'{s}': '{}' is not a number", f[i]));
    grid_range(num(0)?, num(1)?, num(2)?)
}

/// The default design grid: Ma 7–9 in steps of 0.5 × 24–30 km in steps of 1 km.
pub fn default_grid() -> (Vec<f64>, Vec<f64>) {
    let g = DEFAULT_GRID;
    (grid_range(g[0], g[1], g[2]).expect("valid"), grid_range(g[3], g[4], g[5]).expect("valid"))
}

/// The default design grid as (Mach min, max, step, altitude min, max, step \[m\]): the one
/// definition behind [`default_grid`] and the LqiScheduled FMU's grid start values.
pub const DEFAULT_GRID: [f64; 6] = [7.0, 9.0, 0.5, 24000.0, 30000.0, 1000.0];

/// Output limits a trim input must lie within to be flyable: [φ_min, φ_max, δe_min, δe_max].
pub type InputLimits = [f64; 4];

/// The cause "thermal choking" (the envelope's name).
pub const THERMAL_CHOKING: &str = "thermal choking";

/// Why a trim is not flyable: the envelope's `cause` and the message.
#[derive(Debug, Clone, PartialEq)]
pub struct Unflyable {
    /// "thermal choking", "phi outside the controller limits" or "delta_e outside the
    /// controller limits" (or "model error at the trim").
    pub cause: &'static str,
    /// Why it cannot be flown (the trim's or the design's error).
    pub detail: String,
}

/// **The flyability rule** of a trim, the one definition the gain schedule (a grid point is
/// flyable) and the envelope (`trim` true, else its `cause`) share. In this order:
/// the combustor must not be thermally choked at φ* (a trim at or past the choking onset has no
/// thrust left to command), then φ* must lie in [φ_min, φ_max] and δe* in [δe_min, δe_max].
pub fn flyability(veh: &Vehicle, t: &Trim, limits: &InputLimits) -> Result<(), Unflyable> {
    let (phi, de) = (t.u[0], t.u[1]);
    let choked = veh.evaluate(&t.x, &t.u).map(|(_, i)| i.choked).map_err(|e| Unflyable {
        cause: "model error at the trim",
        detail: format!("the model fails at the trim state: {e}"),
    })?;
    let outside = |cause: &'static str| Unflyable {
        cause,
        detail: format!(
            "the trim input (phi {phi:.4}, delta_e {de:.4}) is outside the controller limits [{}, {}] x [{}, {}]",
            limits[0], limits[1], limits[2], limits[3]
        ),
    };
    if choked {
        Err(Unflyable {
            cause: THERMAL_CHOKING,
            detail: format!("the combustor is thermally choked at the trim's phi = {phi:.4}"),
        })
    } else if !(limits[0]..=limits[1]).contains(&phi) {
        Err(outside("phi outside the controller limits"))
    } else if !(limits[2]..=limits[3]).contains(&de) {
        Err(outside("delta_e outside the controller limits"))
    } else {
        Ok(())
    }
}

/// A designed gain schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// The grid's Mach numbers, ascending \[1\].
    pub machs: Vec<f64>,
    /// The grid's altitudes, ascending \[m\].
    pub altitudes: Vec<f64>,
    /// Designs in row-major order (mach index i, altitude index j at i · n_alt + j).
    pub points: Vec<Result<Lqi, String>>,
    /// Plant states of the design model (5 or 11).
    pub n: usize,
}

/// The interpolated law at a scheduling point.
#[derive(Debug, Clone, PartialEq)]
pub struct Scheduled {
    /// The LQI gain K (2 x (n + 2)) at the grid point.
    pub k: DMatrix<f64>,
    /// The design model's trim state at the grid point.
    pub x_trim: State,
    /// The design model's trim input at the grid point.
    pub u_trim: Input,
    /// Why σ was clamped, if it was.
    pub clamped: Option<String>,
}

impl Schedule {
    /// Design the schedule on `design` (the vehicle of the design model) over the grid.
    pub fn design(
        design: &Vehicle,
        machs: &[f64],
        altitudes: &[f64],
        w: &Weights,
        iw: &IntegralWeights,
        limits: &InputLimits,
    ) -> Result<Schedule, String> {
        if machs.is_empty() || altitudes.is_empty() {
            return Err("the design grid is empty".into());
        }
        for pair in machs.windows(2).chain(altitudes.windows(2)) {
            if !(pair[1] > pair[0]) {
                return Err(format!("the design grid must increase strictly, got {} then {}", pair[0], pair[1]));
            }
        }
        w.validate().map_err(|e| e.to_string())?;
        iw.validate().map_err(|e| e.to_string())?;
        let conds: Vec<(f64, f64)> = machs.iter().flat_map(|&m| altitudes.iter().map(move |&h| (m, h))).collect();
        let point = |&(m, h): &(f64, f64)| -> Result<Lqi, String> {
            let t = trim(design, m, h).map_err(|e| e.to_string())?;
            flyability(design, &t, limits).map_err(|u| u.detail)?;
            let (a, b) = linearize(design, &t.x, &t.u).map_err(|e| e.to_string())?;
            design_lqi_at(&t, &a, &b, w, iw).map_err(|e| e.to_string())
        };
        let points = crate::parallel::map(&conds, point);
        Ok(Schedule { machs: machs.to_vec(), altitudes: altitudes.to_vec(), points, n: design.n_states() })
    }

    fn at(&self, i: usize, j: usize) -> Option<&Lqi> {
        self.points[i * self.altitudes.len() + j].as_ref().ok()
    }

    /// The number of grid points with a design.
    pub fn flyable_count(&self) -> usize {
        self.points.iter().filter(|p| p.is_ok()).count()
    }

    /// The largest closed-loop real part over the flyable points (NaN if none).
    pub fn max_closed_loop_re(&self) -> f64 {
        self.points.iter().filter_map(|p| p.as_ref().ok()).map(Lqi::max_closed_loop_re).fold(f64::NAN, f64::max)
    }

    /// The law at the scheduling point (Mach, altitude), interpolated bilinearly, clamped as the
    /// module docs say. Err if no cell of the grid is flyable.
    pub fn interpolate(&self, mach: f64, altitude: f64) -> Result<Scheduled, String> {
        let (nm, nh) = (self.machs.len(), self.altitudes.len());
        // Cells: index ranges [i, i + 1] (or [0, 0] for a one-point axis).
        let cells = |len: usize| if len == 1 { vec![0] } else { (0..len - 1).collect::<Vec<_>>() };
        let (cm, ch) = (cells(nm), cells(nh));
        let hi = |i: usize, len: usize| if len == 1 { 0 } else { i + 1 };
        let flyable = |i: usize, j: usize| {
            [(i, j), (hi(i, nm), j), (i, hi(j, nh)), (hi(i, nm), hi(j, nh))]
                .iter()
                .all(|&(a, b)| self.at(a, b).is_some())
        };
        // Position in grid steps along each axis (fractional index).
        let frac = |v: f64, axis: &[f64]| -> f64 {
            if axis.len() == 1 {
                return 0.0;
            }
            let k = axis.partition_point(|&a| a <= v).clamp(1, axis.len() - 1) - 1;
            k as f64 + (v - axis[k]) / (axis[k + 1] - axis[k])
        };
        let finite_or = |v: f64, edge: f64| if v.is_finite() { v } else { edge };
        let (fm, fh) = (
            frac(finite_or(mach, self.machs[0]), &self.machs),
            frac(finite_or(altitude, self.altitudes[0]), &self.altitudes),
        );
        let mut clamped = None;
        let (fm_c, fh_c) = (fm.clamp(0.0, (nm - 1) as f64), fh.clamp(0.0, (nh - 1) as f64));
        if fm_c != fm || fh_c != fh || !mach.is_finite() || !altitude.is_finite() {
            clamped = Some(format!(
                "the scheduling point (Ma {mach:.4}, h {altitude:.1} m) is outside the design grid (Ma {}..{}, h {}..{} m): clamped to its edge",
                self.machs[0],
                self.machs[nm - 1],
                self.altitudes[0],
                self.altitudes[nh - 1]
            ));
        }
        let cell_of =
            |f: f64, cs: &[usize]| cs.iter().copied().find(|&i| f <= (i + 1) as f64).unwrap_or(cs[cs.len() - 1]);
        let (mut i, mut j) = (cell_of(fm_c, &cm), cell_of(fh_c, &ch));
        let (mut fm_c, mut fh_c) = (fm_c, fh_c);
        if !flyable(i, j) {
            // The nearest fully flyable cell, σ clamped into it.
            let dist = |a: usize, b: usize| {
                let dm = (fm_c - fm_c.clamp(a as f64, hi(a, nm) as f64)).abs();
                let dh = (fh_c - fh_c.clamp(b as f64, hi(b, nh) as f64)).abs();
                dm.hypot(dh)
            };
            let best = cm
                .iter()
                .flat_map(|&a| ch.iter().map(move |&b| (a, b)))
                .filter(|&(a, b)| flyable(a, b))
                .min_by(|p, q| dist(p.0, p.1).total_cmp(&dist(q.0, q.1)))
                .ok_or_else(|| "no cell of the design grid has four flyable corners".to_string())?;
            let on_boundary = dist(best.0, best.1) == 0.0;
            (i, j) = best;
            fm_c = fm_c.clamp(i as f64, hi(i, nm) as f64);
            fh_c = fh_c.clamp(j as f64, hi(j, nh) as f64);
            // On the boundary of a flyable cell σ needs no clamp.
            clamped = clamped.or((!on_boundary).then(|| format!(
                "the scheduling point (Ma {mach:.4}, h {altitude:.1} m) is in a cell with a non-flyable grid point: clamped into the nearest flyable cell (Ma {}..{}, h {}..{} m)",
                self.machs[i],
                self.machs[hi(i, nm)],
                self.altitudes[j],
                self.altitudes[hi(j, nh)]
            )));
        }
        let (s, r) = ((fm_c - i as f64).clamp(0.0, 1.0), (fh_c - j as f64).clamp(0.0, 1.0));
        let corners = [
            ((1.0 - s) * (1.0 - r), i, j),
            (s * (1.0 - r), hi(i, nm), j),
            ((1.0 - s) * r, i, hi(j, nh)),
            (s * r, hi(i, nm), hi(j, nh)),
        ];
        let mut k = DMatrix::zeros(2, self.n + 2);
        let mut x_trim = State::zeros();
        let mut u_trim = Input::zeros();
        for (wgt, a, b) in corners {
            let p = self.at(a, b).expect("flyable corner");
            k += &p.k * wgt;
            x_trim += p.x_trim * wgt;
            u_trim += p.u_trim * wgt;
        }
        Ok(Scheduled { k, x_trim, u_trim, clamped })
    }
}

/// The scheduling Mach number of a reference: Ma_ref = v_ref / a(h_ref) (US76).
pub fn scheduling_mach(v_ref: f64, h_ref: f64) -> Result<f64, String> {
    Ok(v_ref / us76(h_ref).map_err(|e| e.to_string())?.a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        assert_eq!(grid_range(7.0, 9.0, 0.5).unwrap(), vec![7.0, 7.5, 8.0, 8.5, 9.0]);
        assert_eq!(grid_range(1.0, 1.0, 0.3).unwrap(), vec![1.0]);
        assert_eq!(grid_range(0.0, 1.0, 0.3).unwrap().len(), 4);
        assert_eq!(*grid_range(20000.0, 34000.0, 100.0).unwrap().last().unwrap(), 34000.0);
        assert!(grid_range(2.0, 1.0, 0.5).is_err() && grid_range(1.0, 2.0, 0.0).is_err());
        assert!(parse_range("6:10:0.5").unwrap().len() == 9 && parse_range("6:10").is_err());
    }
}
