//! Stability margins at the plant input (issue 26): loop-at-a-time gain, phase and delay
//! margins, the balanced MIMO disk margin and the delay margin of one common delay on both
//! inputs, for the continuous loop and for the sampled-data loop of MODEL.md (S-10.5).
//!
//! **The loop.** The plant (A, B) is linearized about its own trim (MODEL.md (S-10.2)); the
//! controller is static state feedback u = K x in the paper's sign (LQR, MODEL.md (S-10.4)), or
//! for the LQI the feedback of the plant states and of the integrators of v and h
//! ([`super::lqi`]). A design on the rigid model acting on the flexible plant sees only the five
//! rigid states: its gain is padded with zeros on the η columns (as the LqrRigid FMU and
//! [`crate::analysis::Lqr::control`] do). The loop model is x' = A x + B u, u = K x, with the
//! integrators (if any) appended to x: int' = (v, h) of x.
//!
//! **The sampled loop** is the one the FMUs fly (gauss-seidel ordering): the plant discretized
//! exactly with a zero-order hold at the step h, Φ = e^{A h}, Γ = ∫₀ʰ e^{A s} ds B, the
//! controller u_k = K x_k applied on [t_k, t_k + h), and the LQI's integrators advanced by
//! forward Euler, int_{k+1} = int_k + h (v_k, h_k) ([`crate::sim::tracking`]). Its frequency
//! response is taken at z = e^{jωh}, ω ∈ (0, π/h].
//!
//! **Definitions** (negative-feedback convention, L = −K (pI − A)⁻¹ B):
//! * loop-at-a-time, input i broken and the other closed: L_i = −K_i (pI − A − B_j K_j)⁻¹ B_i.
//!   Gain crossovers |L_i| = 1: the phase margin is 180° + ∠L_i (wrapped to (−180°, 180°]) at the
//!   crossover of smallest |margin|, `gain_crossover_rad_s` that crossover; the delay margin is
//!   the smallest (PM mod 360°)/ω over all gain crossovers. Phase crossovers (Im L_i = 0, Re L_i
//!   < 0, and at ω = 0 and, in the sampled loop, ω = π/h, where L is real): gain factors g = 1/|L_i|; the upper
//!   gain margin is the smallest g > 1, the lower the largest g < 1 (in dB),
//!   `phase_crossover_rad_s` the crossover of the smaller |dB| of the two;
//! * disk margin (balanced, σ = 0): α_max = 1 / max_ω μ(S − I/2), S = (I + L)⁻¹, μ for two
//!   complex scalar blocks, which for a 2 × 2 matrix equals its D-scaled upper bound
//!   inf_d σ̄(D M D⁻¹) in closed form (the Frobenius norm of D M D⁻¹ is minimal at
//!   d² = |m21|/|m12| and σ̄ rises with it at fixed |det M|). Gain range [(2 − α)/(2 + α),
//!   (2 + α)/(2 − α)] (the upper one null for α ≥ 2), phase margin 2 atan(α/2);
//! * `delay_margin_both_s`: the loop broken at both inputs, one common delay e^{−jωτ}: the
//!   smallest τ with λ(L(jω)) e^{−jωτ} = −1 over the frequencies where an eigenvalue of L has
//!   modulus 1. In the sampled loop the delay enters as e^{−jωτ} at z = e^{jωh}, which is exact
//!   for whole steps (z^{−m}) and to O((ωh)²) for a fraction of a step.
//!
//! **Numerics.** Crossings and the disk-margin peak are found on a logarithmic grid
//! ([`GRID_POINTS`] points over [`W_MIN`]..[`W_MAX`] rad/s, or ..π/h) and refined (bisection to
//! 1e-13 relative in ω for crossings, golden section for the peak), so they are exact to
//! rounding where the grid brackets them; a pair of crossings closer than one grid step (a
//! resonance peak just touching |L| = 1) can be missed.
//!
//! **Unstable loops** have no margins: `stable` false and every margin `None`.
//!
//! No I/O.

use super::lqi::{IntegralWeights, TRACKED, design_lqi};
use super::lqr::{Weights, design};
use super::modes::eigenvalues;
use super::schedule::{InputLimits, Schedule, default_grid};
use super::trim::{linearize, trim};
use crate::model::Vehicle;
use crate::model::actuators::Actuators;
use nalgebra::{Complex, DMatrix};
use serde::Serialize;

type C64 = Complex<f64>;

/// The default sampling step of the sampled-data loop \[s\] (`margins --step`, Python's
/// `margins(step=...)`, `envelope --margins`, the paper's section): 5 ms, the step the FMUs'
/// closed loops are flown at: the run settings' default communication step itself
/// ([`crate::settings::ranges::STEP_DEFAULT`], which `SimConfig::default()` takes too).
pub const DEFAULT_STEP: f64 = crate::settings::ranges::STEP_DEFAULT;

/// Lowest frequency of the grid [rad/s].
pub const W_MIN: f64 = 1e-4;
/// Highest frequency of the continuous loop's grid [rad/s] (the sampled loop's is π/h).
pub const W_MAX: f64 = 1e4;
/// Points of the logarithmic frequency grid.
pub const GRID_POINTS: usize = 6000;

/// The linear loop x' = A x + B u, u = K x (paper sign), continuous (`dt` None) or discrete
/// (x_{k+1} = A x_k + B u_k with sample time `dt`).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopModel {
    /// State matrix A (continuous) or Φ (discrete).
    pub a: DMatrix<f64>,
    /// Input matrix B (continuous) or Γ (discrete), n x 2.
    pub b: DMatrix<f64>,
    /// Feedback gain K (2 x n), paper sign u = K x.
    pub k: DMatrix<f64>,
    /// Sample time \[s\] of the discrete loop; None for the continuous one.
    pub dt: Option<f64>,
    /// LQI integrators among the states (0 or 2): with one input broken, the other loop closes at
    /// most one of them, so the broken loop has a pole at ω = 0.
    pub integrators: usize,
    /// A common transport delay τ \[s\] of both inputs, taken exactly as e^{−jωτ} (continuous loop
    /// only; the sampled loop carries a delay in its states, [`super::actuated`]). The closed
    /// loop is then stable iff it is without the delay and τ is below its
    /// `delay_margin_both_s` (the roots move continuously with τ and first reach the imaginary
    /// axis there); `closed_loop_max_re` is not computed (None).
    pub delay: f64,
}

/// Margins of one input channel broken, the other closed (DESIGN.md "Margins").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopMargins {
    /// The input broken: "phi" or "delta_e".
    pub input: &'static str,
    /// [lower, upper] in dB (None where no phase crossover bounds the gain that way).
    pub gain_margin_db: [Option<f64>; 2],
    /// Phase margin \[deg\]; None without a gain crossover.
    pub phase_margin_deg: Option<f64>,
    /// Delay margin \[s\]: the smallest delay at the crossovers that destabilizes the loop.
    pub delay_margin_s: Option<f64>,
    /// Gain crossover frequency [rad/s] where the phase margin is taken.
    pub gain_crossover_rad_s: Option<f64>,
    /// Phase crossover frequency [rad/s] where the gain margin is taken.
    pub phase_crossover_rad_s: Option<f64>,
}

/// The balanced disk margin at the plant input.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiskMargin {
    /// Largest disk size α for which the loop stays stable \[1\]; None where it does not exist.
    pub alpha_max: Option<f64>,
    /// The disk's gain margin [lower, upper] in dB.
    pub gain_margin_db: [Option<f64>; 2],
    /// The disk's phase margin \[deg\].
    pub phase_margin_deg: Option<f64>,
}

/// The margins of one loop (continuous or sampled).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Margins {
    /// The closed loop is stable (continuous: max Re λ(A + BK) < 0; sampled: the spectral
    /// radius of Φ + ΓK < 1). Without it every margin is None.
    pub stable: bool,
    /// max Re λ (continuous) or max |λ| (sampled) of the closed loop.
    pub closed_loop_max_re: Option<f64>,
    /// Spectral radius of the sampled closed loop Φ + ΓK \[1\]; None for the continuous loop.
    pub closed_loop_spectral_radius: Option<f64>,
    /// The loop-at-a-time margins, one per input; None if the loop is unstable.
    pub loops: Option<Vec<LoopMargins>>,
    /// The disk margin; None if the loop is unstable.
    pub disk: Option<DiskMargin>,
    /// Delay margin \[s\] of one common delay on both inputs.
    pub delay_margin_both_s: Option<f64>,
}

/// Input names at the plant input.
pub const INPUTS: [&str; 2] = ["phi", "delta_e"];

impl LoopModel {
    /// The loop of a plant (A_p, B_p) (n_p states) with a gain on the first `k.ncols() − n_int`
    /// plant states (padded with zeros up to n_p) and `n_int` ∈ {0, 2} LQI integrators of v and h.
    pub fn new(a_p: &DMatrix<f64>, b_p: &DMatrix<f64>, k: &DMatrix<f64>, n_int: usize) -> Result<Self, String> {
        let n_p = a_p.nrows();
        let n_d = k.ncols().checked_sub(n_int).ok_or("the gain has fewer columns than integrators")?;
        if n_d > n_p || k.nrows() != 2 || b_p.shape() != (n_p, 2) || !(n_int == 0 || n_int == 2) {
            return Err(format!(
                "gain {}x{} ({n_int} integrators) does not fit the plant ({n_p} states, B {}x{})",
                k.nrows(),
                k.ncols(),
                b_p.nrows(),
                b_p.ncols()
            ));
        }
        let n = n_p + n_int;
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (n_p, n_p)).copy_from(a_p);
        for (r, &i) in TRACKED.iter().enumerate().take(n_int) {
            a[(n_p + r, i)] = 1.0;
        }
        let mut b = DMatrix::zeros(n, 2);
        b.view_mut((0, 0), (n_p, 2)).copy_from(b_p);
        let mut kk = DMatrix::zeros(2, n);
        kk.view_mut((0, 0), (2, n_d)).copy_from(&k.view((0, 0), (2, n_d)));
        if n_int > 0 {
            kk.view_mut((0, n_p), (2, n_int)).copy_from(&k.view((0, n_d), (2, n_int)));
        }
        Ok(LoopModel { a, b, k: kk, dt: None, integrators: n_int, delay: 0.0 })
    }

    /// The sampled-data loop of step h: the plant part discretized exactly with a ZOH
    /// (e^{[[A, B], [0, 0]] h}), the integrators (the rows after the first `n_p`) by forward Euler.
    pub fn sampled(&self, n_p: usize, h: f64) -> Result<Self, String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("step {h} is not allowed: expected a finite number > 0"));
        }
        let n = self.a.nrows();
        let mut m = DMatrix::zeros(n_p + 2, n_p + 2);
        m.view_mut((0, 0), (n_p, n_p)).copy_from(&(self.a.view((0, 0), (n_p, n_p)) * h));
        m.view_mut((0, n_p), (n_p, 2)).copy_from(&(self.b.view((0, 0), (n_p, 2)) * h));
        let e = m.exp();
        let mut a = DMatrix::identity(n, n);
        a.view_mut((0, 0), (n_p, n_p)).copy_from(&e.view((0, 0), (n_p, n_p)));
        for r in n_p..n {
            for c in 0..n_p {
                a[(r, c)] = h * self.a[(r, c)];
            }
        }
        let mut b = DMatrix::zeros(n, 2);
        b.view_mut((0, 0), (n_p, 2)).copy_from(&e.view((0, n_p), (n_p, 2)));
        Ok(LoopModel { a, b, k: self.k.clone(), dt: Some(h), integrators: self.integrators, delay: 0.0 })
    }

    /// The frequency variable at ω: jω or e^{jωh}.
    fn p(&self, w: f64) -> C64 {
        match self.dt {
            None => C64::new(0.0, w),
            Some(h) => C64::from_polar(1.0, w * h),
        }
    }

    /// The top of the frequency grid.
    fn w_top(&self) -> f64 {
        self.dt.map_or(W_MAX, |h| std::f64::consts::PI / h)
    }

    /// −K_rows (pI − F)⁻¹ B_cols with F = A + B_closed K_closed.
    fn loop_matrix(&self, broken: &[usize]) -> DMatrix<f64> {
        let mut f = self.a.clone();
        for j in (0..2).filter(|j| !broken.contains(j)) {
            f += self.b.column(j) * self.k.row(j);
        }
        f
    }

    /// The loop broken at `broken` has a pole at ω = 0: an LQI integrator that the other loop
    /// alone does not close (structural: the two integrators are fed through one input), or an
    /// eigenvalue at s = 0 / z = 1 (to 1e-9).
    fn dc_pole(&self, broken: &[usize]) -> bool {
        let at = if self.dt.is_some() { 1.0 } else { 0.0 };
        self.integrators > 0
            || eigenvalues(&self.loop_matrix(broken))
                .is_none_or(|e| e.iter().any(|&(re, im)| (re - at).hypot(im) <= 1e-9 * at.max(1.0)))
    }

    fn response(&self, w: f64, broken: &[usize]) -> Option<DMatrix<C64>> {
        let n = self.a.nrows();
        let p = self.p(w);
        let (m, bb) = if self.delay > 0.0 && self.dt.is_none() {
            // e^{−jωτ} on every input: on the closed loop's feedback and on the broken inputs.
            let d = C64::from_polar(1.0, -w * self.delay);
            let mut f = self.a.map(|v| C64::new(v, 0.0));
            for j in (0..2).filter(|j| !broken.contains(j)) {
                f += (self.b.column(j) * self.k.row(j)).map(|v| C64::new(v, 0.0) * d);
            }
            let m = DMatrix::from_fn(n, n, |r, c| if r == c { p } else { C64::new(0.0, 0.0) } - f[(r, c)]);
            (m, DMatrix::from_fn(n, broken.len(), |r, c| C64::new(self.b[(r, broken[c])], 0.0) * d))
        } else {
            let f = self.loop_matrix(broken);
            let m =
                DMatrix::from_fn(n, n, |r, c| if r == c { p } else { C64::new(0.0, 0.0) } - C64::new(f[(r, c)], 0.0));
            (m, DMatrix::from_fn(n, broken.len(), |r, c| C64::new(self.b[(r, broken[c])], 0.0)))
        };
        let x = m.lu().solve(&bb)?;
        let kk = DMatrix::from_fn(broken.len(), n, |r, c| C64::new(-self.k[(broken[r], c)], 0.0));
        Some(kk * x)
    }

    /// L_i(ω), input i broken, the other closed.
    pub fn siso(&self, i: usize, w: f64) -> C64 {
        self.response(w, &[i]).map_or(C64::new(f64::NAN, f64::NAN), |m| m[(0, 0)])
    }

    /// L(ω), both inputs broken (2 × 2).
    pub fn mimo(&self, w: f64) -> DMatrix<C64> {
        self.response(w, &[0, 1]).unwrap_or_else(|| DMatrix::from_element(2, 2, C64::new(f64::NAN, f64::NAN)))
    }

    /// The logarithmic frequency grid (the sampled loop's ends exactly at π/h).
    pub fn grid(&self) -> Vec<f64> {
        let (l0, l1) = (W_MIN.ln(), self.w_top().ln());
        let n = GRID_POINTS;
        (0..n)
            .map(|i| if i == n - 1 { self.w_top() } else { (l0 + (l1 - l0) * i as f64 / (n - 1) as f64).exp() })
            .collect()
    }

    /// Eigenvalues of the closed loop A + B K.
    pub fn closed_loop(&self) -> Option<Vec<(f64, f64)>> {
        eigenvalues(&(&self.a + &self.b * &self.k))
    }

    /// All margins of the loop.
    pub fn margins(&self) -> Margins {
        let eig = self.closed_loop();
        let (max_re, rho) = match &eig {
            Some(e) => (
                Some(e.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max)),
                Some(e.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max)),
            ),
            None => (None, None),
        };
        let stable = match self.dt {
            None if self.delay > 0.0 => {
                let free = LoopModel { delay: 0.0, ..self.clone() };
                max_re.is_some_and(|r| r < 0.0) && free.delay_margin_both(&free.grid()).is_none_or(|m| self.delay < m)
            }
            None => max_re.is_some_and(|r| r < 0.0),
            Some(_) => rho.is_some_and(|r| r < 1.0),
        };
        let (max_re, rho) = match self.dt {
            None if self.delay > 0.0 => (None, None),
            None => (max_re, None),
            Some(_) => (None, rho),
        };
        if !stable {
            return Margins {
                stable,
                closed_loop_max_re: max_re,
                closed_loop_spectral_radius: rho,
                loops: None,
                disk: None,
                delay_margin_both_s: None,
            };
        }
        let grid = self.grid();
        let loops = (0..2).map(|i| self.loop_margins(i, &grid)).collect();
        Margins {
            stable,
            closed_loop_max_re: max_re,
            closed_loop_spectral_radius: rho,
            loops: Some(loops),
            disk: Some(self.disk(&grid)),
            delay_margin_both_s: self.delay_margin_both(&grid),
        }
    }

    fn loop_margins(&self, i: usize, grid: &[f64]) -> LoopMargins {
        let l = |w: f64| self.siso(i, w);
        let gain_x = roots(grid, |w| l(w).norm() - 1.0);
        let mut phase_x: Vec<f64> = roots(grid, |w| l(w).im).into_iter().filter(|&w| l(w).re < 0.0).collect();
        let top = *grid.last().expect("grid");
        if self.dt.is_some() && l(top).re < 0.0 && !phase_x.iter().any(|&w| (w - top).abs() <= 1e-9 * top) {
            phase_x.push(top);
        }
        // ω = 0, where L is real (finite unless the loop has a pole at s = 0 / z = 1).
        if !self.dc_pole(&[i]) && l(0.0).re < 0.0 {
            phase_x.insert(0, 0.0);
        }
        // Phase margin at the crossover of smallest |PM|; delay margin over all crossovers.
        let pm = |w: f64| {
            let a = l(w).arg() + std::f64::consts::PI;
            if a > std::f64::consts::PI { a - 2.0 * std::f64::consts::PI } else { a }
        };
        let crit = gain_x.iter().copied().min_by(|a, b| pm(*a).abs().total_cmp(&pm(*b).abs()));
        let delay = gain_x.iter().map(|&w| pm(w).rem_euclid(2.0 * std::f64::consts::PI) / w).reduce(f64::min);
        let db = |w: f64| -20.0 * l(w).norm().log10();
        let upper = phase_x.iter().copied().filter(|&w| db(w) > 0.0).min_by(|a, b| db(*a).total_cmp(&db(*b)));
        let lower = phase_x.iter().copied().filter(|&w| db(w) < 0.0).max_by(|a, b| db(*a).total_cmp(&db(*b)));
        let phase_crit = [lower, upper].into_iter().flatten().min_by(|a, b| db(*a).abs().total_cmp(&db(*b).abs()));
        LoopMargins {
            input: INPUTS[i],
            gain_margin_db: [lower.map(db), upper.map(db)],
            phase_margin_deg: crit.map(|w| pm(w).to_degrees()),
            delay_margin_s: delay,
            gain_crossover_rad_s: crit,
            phase_crossover_rad_s: phase_crit,
        }
    }

    /// μ(S − I/2) at ω (S = (I + L)⁻¹), two complex scalar blocks.
    pub fn disk_mu(&self, w: f64) -> f64 {
        let l = self.mimo(w);
        let ipl = DMatrix::<C64>::identity(2, 2) + l;
        let Some(s) = ipl.try_inverse() else { return f64::INFINITY };
        let m = s - DMatrix::<C64>::identity(2, 2) * C64::new(0.5, 0.0);
        mu_2x2(&m)
    }

    fn disk(&self, grid: &[f64]) -> DiskMargin {
        let mu: Vec<f64> = grid.iter().map(|&w| self.disk_mu(w)).collect();
        // Refine the three highest local maxima of the grid by golden section.
        let mut peaks: Vec<usize> = (0..grid.len())
            .filter(|&k| (k == 0 || mu[k] >= mu[k - 1]) && (k + 1 == grid.len() || mu[k] >= mu[k + 1]))
            .collect();
        peaks.sort_by(|a, b| mu[*b].total_cmp(&mu[*a]));
        let mut best = mu.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for &k in peaks.iter().take(3) {
            let lo = grid[k.saturating_sub(1)].ln();
            let hi = grid[(k + 1).min(grid.len() - 1)].ln();
            best = best.max(golden_max(lo, hi, |x| self.disk_mu(x.exp())));
        }
        if !(best.is_finite() && best > 0.0) {
            return DiskMargin { alpha_max: None, gain_margin_db: [None, None], phase_margin_deg: None };
        }
        disk_from_alpha(1.0 / best)
    }

    fn delay_margin_both(&self, grid: &[f64]) -> Option<f64> {
        let eig = |w: f64| eig_2x2(&self.mimo(w));
        let xs = roots(grid, |w| {
            let (a, b) = eig(w);
            (a.norm() - 1.0) * (b.norm() - 1.0)
        });
        xs.into_iter()
            .map(|w| {
                let (a, b) = eig(w);
                let lam = if (a.norm() - 1.0).abs() <= (b.norm() - 1.0).abs() { a } else { b };
                (lam.arg() - std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) / w
            })
            .reduce(f64::min)
    }
}

/// The control law whose margins are taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// The LQR of MODEL.md (S-10.4) designed at the condition.
    Lqr,
    /// The LQI of [`super::lqi`] designed at the condition.
    Lqi,
    /// The LQI gain schedule over the default grid ([`default_grid`]), interpolated at the
    /// condition (the LqiScheduled FMU's law with the reference at the condition).
    LqiScheduled,
}

impl Law {
    /// The law's name in the JSON: "lqr", "lqi" or "lqi-scheduled".
    pub fn as_str(self) -> &'static str {
        match self {
            Law::Lqr => "lqr",
            Law::Lqi => "lqi",
            Law::LqiScheduled => "lqi-scheduled",
        }
    }
}

/// Why the margins were not computed: a run setting out of its range (the face spells it,
/// [`MarginsError::message`]) or the analysis' own failure (no trim, no design, ...).
#[derive(Debug, Clone, PartialEq)]
pub enum MarginsError {
    /// A setting the run settings refuse (`settings::check_margins_step`, `check_margins_delay`,
    /// `check_trim_in_actuators`).
    Settings(crate::settings::ScenarioError),
    /// The analysis failed, in words.
    Failed(String),
}

impl MarginsError {
    /// The message in a face's spelling (the settings' names as that face writes them).
    pub fn message(&self, s: crate::settings::Spelling) -> String {
        match self {
            MarginsError::Settings(e) => e.message(s),
            MarginsError::Failed(m) => m.clone(),
        }
    }
}

impl From<String> for MarginsError {
    fn from(m: String) -> Self {
        MarginsError::Failed(m)
    }
}

impl From<&str> for MarginsError {
    fn from(m: &str) -> Self {
        MarginsError::Failed(m.into())
    }
}

impl From<crate::settings::ScenarioError> for MarginsError {
    fn from(e: crate::settings::ScenarioError) -> Self {
        MarginsError::Settings(e)
    }
}

/// The CLI's spelling (a front end that reports errors as strings).
impl From<MarginsError> for String {
    fn from(e: MarginsError) -> Self {
        e.message(crate::settings::Spelling::Cli)
    }
}

/// The LQI gain schedule of `design_model` over the default grid ([`default_grid`]): the one
/// design behind [`Law::LqiScheduled`] in [`analyse`] and [`schedule_margins`] (and the
/// LqiScheduled FMU's, which designs the same grid from its start values).
pub fn default_schedule(
    design_model: &Vehicle,
    w: &Weights,
    iw: &IntegralWeights,
    limits: &InputLimits,
) -> Result<Schedule, String> {
    let (dm, dh) = default_grid();
    Schedule::design(design_model, &dm, &dh, w, iw, limits)
}

/// The margins of a design on a plant at a condition (DESIGN.md "Margins" JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The design model: "rigid" or "flexible".
    pub design: &'static str,
    /// The plant model: "rigid" or "flexible".
    pub plant: &'static str,
    /// The control law ([`Law::as_str`]).
    pub controller: &'static str,
    /// Flight Mach number of the loop \[1\].
    pub mach: f64,
    /// Altitude of the loop \[m\].
    pub altitude: f64,
    /// Sample time of the sampled loop \[s\].
    pub step: f64,
    /// The margins of the continuous loop.
    pub continuous: Margins,
    /// The margins of the sampled loop (zero-order hold).
    pub sampled: Margins,
    /// Why the schedule's point was clamped, if it was (lqi-scheduled).
    pub note: Option<String>,
    /// The actuators between controller and plant, if any (the JSON has the key only then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuators: Option<Actuators>,
    /// The two loop models: continuous, then sampled.
    #[serde(skip)]
    pub loops: [LoopModel; 2],
}

fn model_name(v: &Vehicle) -> &'static str {
    if v.n_states() == 5 { "rigid" } else { "flexible" }
}

/// The margins of `law` designed on `design_model` and acting on `plant` at (Mach, altitude),
/// continuous and sampled at `step` (checked: `settings::check_margins_step`). The plant is
/// linearized about its own trim; `limits` are the flyability limits of the schedule's grid
/// points (lqi-scheduled).
#[allow(clippy::too_many_arguments)]
pub fn analyse(
    design_model: &Vehicle,
    plant: &Vehicle,
    law: Law,
    mach: f64,
    altitude: f64,
    step: f64,
    w: &Weights,
    iw: &IntegralWeights,
    limits: &InputLimits,
) -> Result<Report, MarginsError> {
    crate::settings::check_margins_step(step)?;
    analyse_with(design_model, plant, law, mach, altitude, step, w, iw, limits, None, None)
}

/// Builds the (continuous, sampled) loops from the plant's (A, B), the gain and the number of
/// integrators ([`super::actuated::analyse_actuated`] passes the loops with the actuators).
pub type LoopBuilder<'a> =
    &'a dyn Fn(&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>, usize) -> Result<(LoopModel, LoopModel), String>;

/// [`analyse`] with the loops of `build` (None: [`LoopModel::new`] and its [`LoopModel::sampled`]
/// at `step`), reporting `actuators`. The settings are the caller's to check ([`analyse`],
/// [`super::actuated::analyse_actuated`]: each check runs once).
#[allow(clippy::too_many_arguments)]
pub(crate) fn analyse_with(
    design_model: &Vehicle,
    plant: &Vehicle,
    law: Law,
    mach: f64,
    altitude: f64,
    step: f64,
    w: &Weights,
    iw: &IntegralWeights,
    limits: &InputLimits,
    actuators: Option<&Actuators>,
    build: Option<LoopBuilder>,
) -> Result<Report, MarginsError> {
    if plant.n_states() < design_model.n_states() {
        return Err("a flexible design cannot act on the rigid plant (it needs the eta states)".into());
    }
    let (k, n_int, note) = match law {
        Law::Lqr => (design(design_model, mach, altitude, w).map_err(|e| e.to_string())?.k, 0, None),
        Law::Lqi => (design_lqi(design_model, mach, altitude, w, iw).map_err(|e| e.to_string())?.k, 2, None),
        Law::LqiScheduled => {
            let p = default_schedule(design_model, w, iw, limits)?.interpolate(mach, altitude)?;
            (p.k, 2, p.clamped)
        }
    };
    let t = trim(plant, mach, altitude).map_err(|e| format!("the plant: {e}"))?;
    let (a, b) = linearize(plant, &t.x, &t.u).map_err(|e| format!("the plant's linearization: {e}"))?;
    let (cont, samp) = match build {
        None => {
            let cont = LoopModel::new(&a, &b, &k, n_int)?;
            let samp = cont.sampled(a.nrows(), step)?;
            (cont, samp)
        }
        Some(build) => build(&a, &b, &k, n_int)?,
    };
    Ok(Report {
        design: model_name(design_model),
        plant: model_name(plant),
        controller: law.as_str(),
        mach,
        altitude,
        step,
        continuous: cont.margins(),
        sampled: samp.margins(),
        note,
        actuators: actuators.copied(),
        loops: [cont, samp],
    })
}

/// A flight condition (Mach, altitude \[m\]) with the plant's trim (x*, u*), if it has one.
pub type Condition = (f64, f64, Option<(crate::model::State, crate::model::Input)>);

/// The sampled-loop margins (step h) of the LQI schedule of `design_model` over the default grid
/// ([`default_grid`]) at each flight condition with a plant trim (x*, u*) (None: not computed),
/// the gain interpolated (and clamped) at the condition as the LqiScheduled FMU's law with its
/// reference there; the plant linearized about its trim. In parallel ([`crate::parallel::map`]).
/// Err if the schedule has no flyable cell; a point whose linearization or interpolation fails
/// gets None.
pub fn schedule_margins(
    design_model: &Vehicle,
    plant: &Vehicle,
    points: &[Condition],
    step: f64,
    w: &Weights,
    iw: &IntegralWeights,
    limits: &InputLimits,
) -> Result<Vec<Option<Margins>>, String> {
    let s = default_schedule(design_model, w, iw, limits)?;
    Ok(crate::parallel::map(points, |(m, h, t)| {
        let (x, u) = t.as_ref()?;
        let k = s.interpolate(*m, *h).ok()?.k;
        let (a, b) = linearize(plant, x, u).ok()?;
        Some(LoopModel::new(&a, &b, &k, 2).ok()?.sampled(a.nrows(), step).ok()?.margins())
    }))
}

/// The disk margin's gain range and phase margin from α (balanced, σ = 0).
pub fn disk_from_alpha(alpha: f64) -> DiskMargin {
    let lower = 20.0 * ((2.0 - alpha) / (2.0 + alpha)).log10();
    let upper = (alpha < 2.0).then(|| 20.0 * ((2.0 + alpha) / (2.0 - alpha)).log10());
    DiskMargin {
        alpha_max: Some(alpha),
        gain_margin_db: [(alpha < 2.0).then_some(lower), upper],
        phase_margin_deg: Some((2.0 * (alpha / 2.0).atan()).to_degrees()),
    }
}

/// μ of a 2 × 2 complex matrix for two complex scalar blocks: inf_d σ̄(diag(d, 1) M diag(1/d, 1)).
pub fn mu_2x2(m: &DMatrix<C64>) -> f64 {
    let (a, b, c, d) = (m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    let f = a.norm_sqr() + d.norm_sqr() + 2.0 * b.norm() * c.norm();
    let det = (a * d - b * c).norm();
    ((f + (f * f - 4.0 * det * det).max(0.0).sqrt()) / 2.0).sqrt()
}

/// The two eigenvalues of a 2 × 2 complex matrix.
fn eig_2x2(m: &DMatrix<C64>) -> (C64, C64) {
    let tr = m[(0, 0)] + m[(1, 1)];
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let disc = (tr * tr - det * 4.0).sqrt();
    ((tr + disc) / 2.0, (tr - disc) / 2.0)
}

/// The zeros of f over the grid: each sign change between neighbours refined by bisection in
/// log ω (to 1e-13 relative). A sign change across a non-finite value is skipped.
fn roots(grid: &[f64], f: impl Fn(f64) -> f64) -> Vec<f64> {
    let v: Vec<f64> = grid.iter().map(|&w| f(w)).collect();
    let mut out = vec![];
    for k in 0..grid.len() - 1 {
        let (fa, fb) = (v[k], v[k + 1]);
        if !(fa.is_finite() && fb.is_finite()) {
            continue;
        }
        if fa == 0.0 {
            out.push(grid[k]);
            continue;
        }
        if fa.signum() == fb.signum() || fb == 0.0 && k + 2 < grid.len() {
            continue;
        }
        let (mut lo, mut hi, mut flo) = (grid[k].ln(), grid[k + 1].ln(), fa);
        while hi - lo > 1e-13 {
            let mid = 0.5 * (lo + hi);
            let fm = f(mid.exp());
            if fm == 0.0 {
                lo = mid;
                hi = mid;
                break;
            }
            if fm.signum() == flo.signum() {
                lo = mid;
                flo = fm;
            } else {
                hi = mid;
            }
        }
        out.push((0.5 * (lo + hi)).exp());
    }
    out
}

/// The maximum of f on [lo, hi] by golden-section search (f unimodal there), to 1e-12 in x.
fn golden_max(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > 1e-12 {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        }
    }
    f1.max(f2).max(f(lo)).max(f(hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// μ of a 2 × 2 matrix equals its D-scaled σ̄ minimized by a fine scan over d, and is
    /// between the spectral radius and σ̄.
    #[test]
    fn mu_closed_form() {
        let m = DMatrix::from_row_slice(
            2,
            2,
            &[C64::new(0.3, -0.2), C64::new(1.7, 0.4), C64::new(-0.05, 0.1), C64::new(0.6, 0.9)],
        );
        let scan = (-4000..=4000)
            .map(|i| {
                let d = (i as f64 * 1e-3).exp();
                let mut s = m.clone();
                s[(0, 1)] *= d;
                s[(1, 0)] /= d;
                s.singular_values()[0]
            })
            .fold(f64::INFINITY, f64::min);
        let mu = mu_2x2(&m);
        assert!((mu - scan).abs() <= 1e-6 * scan, "{mu} vs {scan}");
        let (a, b) = eig_2x2(&m);
        assert!(mu >= a.norm().max(b.norm()) - 1e-12 && mu <= m.singular_values()[0] + 1e-12);
    }
}
