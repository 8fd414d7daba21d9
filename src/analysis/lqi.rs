//! LQR with integral action (LQI) for tracking velocity and altitude commands (issue 11).
//!
//! The design model (rigid 5 or flexible 11 states, linearized about its own trim as in
//! MODEL.md (S-10.4)) is augmented with the integrals of the tracking errors, in this order after
//! the plant states (DESIGN.md "Tracking"):
//!
//! * `int_v` = ∫(v − v_ref) dt \[m\],
//! * `int_h` = ∫(h − h_ref) dt [m·s],
//!
//! so that A_aug = [[A, 0], [C, 0]], B_aug = [B; 0] with C the rows selecting v and h. The CARE
//! is solved on (A_aug, B_aug) with Q = diag(Q_plant, q_int_v, q_int_h) and the plant's R, and
//! K = −R⁻¹B_augᵀP (paper sign): u = u* + K [x − x*; int_v; int_h], K of size 2 × (n + 2). The
//! plant weights are those of MODEL.md (S-10.4) ([`Weights::default`]); the integrator weights
//! are [`IntegralWeights::default`].
//!
//! This module owns the design only: no I/O, no simulation ([`crate::sim::tracking`] flies it).

use super::lqr::{LqrError, Weights, gain};
use super::trim::{Trim, TrimError, linearize, trim};
use crate::model::{Input, State, Vehicle};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Names of the two integrator states, after the plant states.
pub const INTEGRATOR_NAMES: [&str; 2] = ["int_v", "int_h"];

/// Indices of the tracked outputs v and h in the state vector.
pub const TRACKED: [usize; 2] = [0, 3];

/// Weights of the integrator states in Q.
///
/// Defaults `q_int_v` = 1e-4 per m², `q_int_h` = 1e-6 per (m·s)², chosen on the linearized
/// flexible design at Ma 8 / 26 km (with the plant weights of MODEL.md (S-10.4)) by the linear
/// closed loop's response to unshaped steps of +30 m/s and +600 m: the velocity step settles
/// (2 %) in 8.4 s with 1.6 % overshoot, the altitude step in 35 s with 14.5 % overshoot (the
/// shaped commands of scenario (a) overshoot less; README "Flying the envelope"); the two new
/// closed-loop roots sit at −0.10 1/s, next to the short-period/phugoid pair at −0.17 ± 0.15i.
/// Ten times larger weights speed the velocity channel no further but raise the altitude
/// overshoot to 30 %; ten times smaller ones leave the altitude error to a 0.03 1/s root
/// (over 200 s to settle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct IntegralWeights {
    /// Weight of ∫(v − v_ref) [1/m²].
    pub q_int_v: f64,
    /// Weight of ∫(h − h_ref) [1/(m·s)²].
    pub q_int_h: f64,
}

impl Default for IntegralWeights {
    fn default() -> Self {
        IntegralWeights { q_int_v: 1e-4, q_int_h: 1e-6 }
    }
}

impl IntegralWeights {
    /// Both weights must be finite and > 0 (a zero weight leaves an integrator undetectable
    /// in the cost and the CARE without a stabilizing solution).
    pub fn validate(&self) -> Result<(), LqrError> {
        use crate::settings::ranges::{Arg, weight_range};
        for (name, arg, value) in [("q_int_v", Arg::QIntV, self.q_int_v), ("q_int_h", Arg::QIntH, self.q_int_h)] {
            weight_range(arg, value).map_err(|allowed| LqrError::BadWeight { name, value, allowed })?;
        }
        Ok(())
    }
}

/// An LQI design about a trim point.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqi {
    /// Gain, paper sign: u = u* + K [x − x*; int_v; int_h], 2 × (n + 2).
    pub k: DMatrix<f64>,
    /// Plant states of the design model (5 or 11).
    pub n: usize,
    /// The trim state of the design model (11 values; the rigid model's flexible states are 0).
    pub x_trim: State,
    /// The trim input [phi, delta_e] of the design model.
    pub u_trim: Input,
    /// Augmented A (n + 2 square) and B ((n + 2) × 2).
    pub a: DMatrix<f64>,
    /// The augmented input matrix B_a ((n + 2) x 2).
    pub b: DMatrix<f64>,
    /// Diagonals of Q (n + 2) and R (2) used.
    pub q: DVector<f64>,
    /// The diagonal of R used (r_phi, r_delta_e).
    pub r: DVector<f64>,
    /// Eigenvalues of A_aug + B_aug K.
    pub closed_loop: Vec<(f64, f64)>,
    /// Riccati residual ||A'P + PA − PBR⁻¹B'P + Q|| relative to ||Q|| \[1\].
    pub relative_residual: f64,
    /// Largest scaled trim residual of the design point \[1\].
    pub trim_residual: f64,
}

impl Lqi {
    /// Largest real part of the closed-loop eigenvalues of the augmented design [1/s].
    pub fn max_closed_loop_re(&self) -> f64 {
        self.closed_loop.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The augmented pair (A_aug, B_aug) of an n-state (A, B): integrators of v and h appended.
pub fn augment(a: &DMatrix<f64>, b: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let mut aa = DMatrix::zeros(n + 2, n + 2);
    aa.view_mut((0, 0), (n, n)).copy_from(a);
    for (i, &j) in TRACKED.iter().enumerate() {
        aa[(n + i, j)] = 1.0;
    }
    let mut ba = DMatrix::zeros(n + 2, 2);
    ba.view_mut((0, 0), (n, 2)).copy_from(b);
    (aa, ba)
}

/// Q diagonal of the augmented design: the plant weights then the integrator weights.
pub fn q_diag(n: usize, w: &Weights, iw: &IntegralWeights) -> DVector<f64> {
    let mut q = w.q_diag(n).as_slice().to_vec();
    q.extend([iw.q_int_v, iw.q_int_h]);
    DVector::from_vec(q)
}

/// LQI design from a trim and the linearization (A, B) about it (n × n, n × 2): the entry point
/// of the gain schedule and the envelope, which trim and linearize themselves.
pub fn design_lqi_at(
    t: &Trim,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    w: &Weights,
    iw: &IntegralWeights,
) -> Result<Lqi, LqrError> {
    w.validate()?;
    iw.validate()?;
    let n = a.nrows();
    let (aa, ba) = augment(a, b);
    let q = q_diag(n, w, iw);
    let r = w.r_diag();
    let g = gain(&aa, &ba, &q, &r, &format!("{w:?}, {iw:?}"))?;
    Ok(Lqi {
        k: g.k,
        n,
        x_trim: t.x,
        u_trim: t.u,
        a: aa,
        b: ba,
        q,
        r,
        closed_loop: g.closed_loop,
        relative_residual: g.relative_residual,
        trim_residual: t.residual_max,
    })
}

/// LQI design on the vehicle's model (rigid if `modes = 0`) at (Mach, h): trim, linearize
/// (MODEL.md (S-10.2)), augment, CARE.
pub fn design_lqi(veh: &Vehicle, mach: f64, altitude: f64, w: &Weights, iw: &IntegralWeights) -> Result<Lqi, LqrError> {
    // Bad weights fail before the trim is computed (design_lqi_at checks them again, cheaply).
    w.validate()?;
    iw.validate()?;
    let t = trim(veh, mach, altitude)?;
    let (a, b) = linearize(veh, &t.x, &t.u).map_err(TrimError::from)?;
    design_lqi_at(&t, &a, &b, w, iw)
}
