//! LQR design, MODEL.md (S-10.4): the continuous algebraic Riccati equation
//! AᵀP + PA − PBR⁻¹BᵀP + Q = 0 solved by the Hamiltonian matrix-sign-function method (with
//! determinant scaling), polished by Newton-Kleinman iterations (Lyapunov equations solved by
//! Bartels-Stewart on the complex Schur form; until issue 11 through their Kronecker form,
//! which cost O(n⁶): 0.85 ms for each 13-state LQI solve). K = −R⁻¹BᵀP in the paper's sign: u = u* + K (x − x*).

use super::modes::eigenvalues;
use super::trim::{TrimError, linearize, trim};
use crate::model::{Input, State, Vehicle};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Required relative Riccati residual of a design (issue 2).
pub const CARE_TOL: f64 = 1e-9;

/// LQR weights (diagonals of Q and R), MODEL.md (S-10.4). The η weight applies to each of
/// η_i and η̇_i of the flexible design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Weights {
    /// Weight on the speed v [1/(m/s)²].
    pub q_v: f64,
    /// Weight on the angle of attack alpha [1/rad²].
    pub q_alpha: f64,
    /// Weight on the pitch rate q [1/(rad/s)²].
    pub q_q: f64,
    /// Weight on the altitude h [1/m²].
    pub q_h: f64,
    /// Weight on the pitch angle theta [1/rad²].
    pub q_theta: f64,
    /// Weight on each modal coordinate and its rate (flexible design only) \[1\].
    pub q_eta: f64,
    /// Weight on the fuel equivalence ratio phi \[1\].
    pub r_phi: f64,
    /// Weight on the elevator deflection delta_e [1/rad²].
    pub r_delta_e: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            q_v: 1e-2,
            q_alpha: 1e-4,
            q_q: 1e-2,
            q_h: 1e-4,
            q_theta: 1e-3,
            q_eta: 1e-4,
            r_phi: 1e3,
            r_delta_e: 1e3,
        }
    }
}

impl Weights {
    /// The diagonal of Q for a design model of `n` states (5 rigid, 11 flexible).
    pub fn q_diag(&self, n: usize) -> DVector<f64> {
        let mut d = vec![self.q_v, self.q_alpha, self.q_q, self.q_h, self.q_theta];
        d.resize(n, self.q_eta);
        DVector::from_vec(d)
    }
    /// The diagonal of R: [r_phi, r_delta_e].
    pub fn r_diag(&self) -> DVector<f64> {
        DVector::from_vec(vec![self.r_phi, self.r_delta_e])
    }
    /// Every weight must be finite; Q ≥ 0 and R > 0.
    pub fn validate(&self) -> Result<(), LqrError> {
        use crate::settings::ranges::{Arg, WEIGHT_NAMES, weight_range};
        let values = [self.q_v, self.q_alpha, self.q_q, self.q_h, self.q_theta, self.q_eta, self.r_phi, self.r_delta_e];
        for (i, value) in values.into_iter().enumerate() {
            weight_range(Arg::Weight(i), value).map_err(|allowed| LqrError::BadWeight {
                name: WEIGHT_NAMES[i],
                value,
                allowed,
            })?;
        }
        Ok(())
    }
}

/// Why an LQR or LQI design failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LqrError {
    #[error(transparent)]
    /// The design point has no trim.
    Trim(#[from] TrimError),
    #[error("LQR weight {name} = {value} is not allowed: {allowed}")]
    /// A weight outside its allowed range.
    #[allow(missing_docs)] // the fields are named in the variant's doc or message
    BadWeight { name: &'static str, value: f64, allowed: &'static str },
    #[error("CARE: {0}")]
    /// The Riccati equation has no stabilizing solution, or the solution failed its checks.
    Care(String),
}

/// Solution of the CARE.
#[derive(Debug, Clone, PartialEq)]
pub struct CareSolution {
    /// The stabilizing solution P of the CARE (n x n, symmetric).
    pub p: DMatrix<f64>,
    /// ‖Res‖_F / (‖AᵀP‖_F + ‖PA‖_F + ‖PGP‖_F + ‖Q‖_F).
    pub relative_residual: f64,
}

fn residual(a: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>, p: &DMatrix<f64>) -> (DMatrix<f64>, f64) {
    let atp = a.transpose() * p;
    let pa = p * a;
    let pgp = p * g * p;
    let res = &atp + &pa - &pgp + q;
    let scale = atp.norm() + pa.norm() + pgp.norm() + q.norm();
    let rel = res.norm() / scale.max(f64::MIN_POSITIVE);
    (res, rel)
}

/// Solve the Lyapunov equation FᵀX + XF = −C exactly via (I⊗Fᵀ + Fᵀ⊗I) vec X = −vec C: the
/// reference [`lyapunov_schur`] is tested against (the CARE used it until issue 11).
#[cfg(test)]
fn lyapunov(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = f.nrows();
    let ft = f.transpose();
    let mut big = DMatrix::zeros(n * n, n * n);
    // vec(FᵀX) = (I ⊗ Fᵀ) vec X ; vec(XF) = (Fᵀ ⊗ I) vec X (column-major vec)
    for j in 0..n {
        for i in 0..n {
            let row = j * n + i;
            for k in 0..n {
                big[(row, j * n + k)] += ft[(i, k)];
                big[(row, k * n + i)] += f[(k, j)];
            }
        }
    }
    let rhs = DVector::from_iterator(n * n, c.iter().map(|v| -v));
    let x = big.lu().solve(&rhs)?;
    let x = DMatrix::from_column_slice(n, n, x.as_slice());
    Some((&x + x.transpose()) * 0.5)
}

/// Solve the Lyapunov equation FᵀX + XF = −C by the complex Schur form (Bartels-Stewart):
/// F = U T Uᴴ, T upper triangular, so Tᴴ Y + Y T = −Uᴴ C U is solved column by column by
/// forward substitution and X = U Y Uᴴ. O(n³) instead of the Kronecker form's O(n⁶); the two
/// agree to rounding (unit test). None if F has eigenvalues λ_i + λ̄_j = 0 (or no Schur form).
fn lyapunov_schur(f: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    use nalgebra::Complex;
    let n = f.nrows();
    let fc: DMatrix<Complex<f64>> = f.map(|v| Complex::new(v, 0.0));
    let (u, t) = nalgebra::linalg::Schur::try_new(fc, f64::EPSILON, 100 * n.max(1))?.unpack();
    // One solve with the factors: X for the right-hand side −C.
    let solve = |c: &DMatrix<f64>| -> Option<DMatrix<f64>> {
        let cc = u.adjoint() * c.map(|v| Complex::new(v, 0.0)) * &u;
        let mut y = DMatrix::<Complex<f64>>::zeros(n, n);
        for j in 0..n {
            // (Tᴴ + t_jj I) y_j = −ĉ_j − Σ_{k<j} t_kj y_k; Tᴴ is lower triangular.
            let mut rhs: Vec<Complex<f64>> = (0..n).map(|i| -cc[(i, j)]).collect();
            for k in 0..j {
                let tkj = t[(k, j)];
                for i in 0..n {
                    rhs[i] -= tkj * y[(i, k)];
                }
            }
            for i in 0..n {
                let mut acc = rhs[i];
                for k in 0..i {
                    acc -= t[(k, i)].conj() * y[(k, j)];
                }
                let d = t[(i, i)].conj() + t[(j, j)];
                if d.norm() <= f64::EPSILON * t[(j, j)].norm().max(1.0) {
                    return None;
                }
                y[(i, j)] = acc / d;
            }
        }
        let x = (&u * y * u.adjoint()).map(|z| z.re);
        x.iter().all(|v| v.is_finite()).then(|| (&x + x.transpose()) * 0.5)
    };
    let mut x = solve(c)?;
    // Iterative refinement: the Schur factors are accurate to a few ulps of ‖F‖ only, which on
    // this model's spread of time scales leaves a residual of ~1e-12; two corrections bring it to
    // rounding.
    for _ in 0..2 {
        let r = f.transpose() * &x + &x * f + c;
        x += solve(&r)?;
    }
    Some(x)
}

/// Stabilizing solution of AᵀP + PA − P G P + Q = 0 with G = B R⁻¹ Bᵀ.
pub fn care(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<CareSolution, LqrError> {
    let n = a.nrows();
    let r_inv = r.clone().try_inverse().ok_or_else(|| LqrError::Care("R is singular".into()))?;
    let g = b * &r_inv * b.transpose();
    // Hamiltonian H = [[A, −G], [−Q, −Aᵀ]]
    let mut z = DMatrix::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-&g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let mut converged = false;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let log_det: f64 = (0..2 * n).map(|i| lu.u()[(i, i)].abs().ln()).sum();
        let zi = lu.try_inverse().ok_or_else(|| {
            LqrError::Care("Hamiltonian has eigenvalues on the imaginary axis (not stabilizable/detectable)".into())
        })?;
        let c = (log_det / (2 * n) as f64).exp();
        let next = (&z / c + &zi * c) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if change < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(LqrError::Care("matrix sign iteration did not converge".into()));
    }
    // [W12; W22 + I] P = −[W11 + I; W21]
    let mut lhs = DMatrix::zeros(2 * n, n);
    let mut rhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&(z.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(z.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-z.view((n, 0), (n, n))));
    let qr = lhs.qr();
    let qtb = qr.q().transpose() * rhs;
    let mut p =
        qr.r().solve_upper_triangular(&qtb).ok_or_else(|| LqrError::Care("singular sign-function solve".into()))?;
    p = (&p + p.transpose()) * 0.5;
    // Newton-Kleinman polish.
    let (_, mut rel) = residual(a, &g, q, &p);
    for _ in 0..8 {
        if rel < 1e-14 {
            break;
        }
        let k = &r_inv * b.transpose() * &p;
        let f = a - b * &k;
        let c = q + k.transpose() * r * &k;
        let Some(pn) = lyapunov_schur(&f, &c) else { break };
        let (_, rn) = residual(a, &g, q, &pn);
        if rn >= rel {
            break;
        }
        p = pn;
        rel = rn;
    }
    Ok(CareSolution { p, relative_residual: rel })
}

/// An LQR controller about a trim point.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// Gain, paper sign (u = u* + K (x − x*)), 2 × n.
    pub k: DMatrix<f64>,
    /// The trim state of the design model (11 values; the rigid model's flexible states are 0).
    pub x_trim: State,
    /// The trim input [phi, delta_e] of the design model.
    pub u_trim: Input,
    /// The design model's A (n x n) at the trim.
    pub a: DMatrix<f64>,
    /// The design model's B (n x 2) at the trim.
    pub b: DMatrix<f64>,
    /// Eigenvalues of A + B K.
    pub closed_loop: Vec<(f64, f64)>,
    /// The CARE solution S behind K (K = −R⁻¹BᵀS), n × n.
    pub s: DMatrix<f64>,
    /// Riccati residual relative to ||Q|| \[1\].
    pub relative_residual: f64,
    /// Largest scaled trim residual of the design point \[1\].
    pub trim_residual: f64,
}

impl Lqr {
    /// Control u = u* + K (x − x*) on the design's states (the first n of x).
    #[inline]
    pub fn control(&self, x: &State) -> Input {
        let mut u = self.u_trim;
        let n = self.k.ncols();
        for j in 0..n {
            let dx = x[j] - self.x_trim[j];
            u[0] += self.k[(0, j)] * dx;
            u[1] += self.k[(1, j)] * dx;
        }
        u
    }
    /// Largest real part of the closed-loop eigenvalues λ(A + BK) [1/s].
    pub fn max_closed_loop_re(&self) -> f64 {
        self.closed_loop.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Design an LQR on the vehicle's model (rigid if `modes = 0`) at (Mach, h): trim, linearize,
/// CARE, MODEL.md (S-10.4).
pub fn design(veh: &Vehicle, mach: f64, altitude: f64, w: &Weights) -> Result<Lqr, LqrError> {
    w.validate()?;
    let t = trim(veh, mach, altitude)?;
    let (a, b) = linearize(veh, &t.x, &t.u).map_err(TrimError::from)?;
    let n = a.nrows();
    let g = gain(&a, &b, &w.q_diag(n), &w.r_diag(), &format!("{w:?}"))?;
    Ok(Lqr {
        k: g.k,
        x_trim: t.x,
        u_trim: t.u,
        a,
        b,
        closed_loop: g.closed_loop,
        s: g.p,
        relative_residual: g.relative_residual,
        trim_residual: t.residual_max,
    })
}

/// A stabilizing gain K = −R⁻¹BᵀP of (A, B) with diagonal weights, checked: finite, Riccati
/// residual ≤ [`CARE_TOL`], closed loop A + BK stable. `weights` names the weights in errors.
pub(crate) struct Gain {
    pub k: DMatrix<f64>,
    /// The CARE solution the gain is computed from.
    pub p: DMatrix<f64>,
    pub closed_loop: Vec<(f64, f64)>,
    pub relative_residual: f64,
}

pub(crate) fn gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q_diag: &DVector<f64>,
    r_diag: &DVector<f64>,
    weights: &str,
) -> Result<Gain, LqrError> {
    let q = DMatrix::from_diagonal(q_diag);
    let r = DMatrix::from_diagonal(r_diag);
    let sol = care(a, b, &q, &r)?;
    let r_inv = DMatrix::from_diagonal(&r_diag.map(|v| 1.0 / v));
    let k = -(r_inv * b.transpose() * &sol.p);
    if !k.iter().all(|v| v.is_finite()) {
        return Err(LqrError::Care(format!("the gain is not finite (weights {weights})")));
    }
    if !(sol.relative_residual <= CARE_TOL) {
        return Err(LqrError::Care(format!(
            "the solution's relative Riccati residual is {:.3e} > {CARE_TOL:e} (weights {weights})",
            sol.relative_residual
        )));
    }
    let closed_loop = eigenvalues(&(a + b * &k))
        .ok_or_else(|| LqrError::Care("the closed-loop eigenvalues do not converge (QR iteration)".into()))?;
    if let Some(re) = closed_loop.iter().map(|e| e.0).filter(|re| !(*re < 0.0)).reduce(f64::max) {
        return Err(LqrError::Care(format!(
            "the gain does not stabilize the design model (closed-loop max Re = {re:.4})"
        )));
    }
    Ok(Gain { k, p: sol.p, closed_loop, relative_residual: sol.relative_residual })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Schur-form Lyapunov solver against the Kronecker form on a stable closed loop of the
    /// flexible model (11 states) and its LQI augmentation (13): the same X to 1e-11 relative.
    #[test]
    fn lyapunov_schur_equals_kronecker() {
        let veh = Vehicle::new(crate::model::Params::default()).unwrap();
        let t = trim(&veh, 8.0, 26000.0).unwrap();
        let (a, b) = linearize(&veh, &t.x, &t.u).unwrap();
        let w = Weights::default();
        for (a, b, q) in [(a.clone(), b.clone(), w.q_diag(11)), {
            let (aa, ba) = crate::analysis::lqi::augment(&a, &b);
            let q = crate::analysis::lqi::q_diag(11, &w, &crate::analysis::IntegralWeights::default());
            (aa, ba, q)
        }] {
            let r = DMatrix::from_diagonal(&w.r_diag());
            let p = care(&a, &b, &DMatrix::from_diagonal(&q), &r).unwrap().p;
            let k = r.clone().try_inverse().unwrap() * b.transpose() * &p;
            let f = &a - &b * &k;
            let c = DMatrix::from_diagonal(&q) + k.transpose() * &r * &k;
            let x1 = lyapunov(&f, &c).unwrap();
            let x2 = lyapunov_schur(&f, &c).unwrap();
            let res = |x: &DMatrix<f64>| {
                (f.transpose() * x + x * &f + &c).norm() / (2.0 * (f.transpose() * x).norm() + c.norm())
            };
            let (r1, r2) = (res(&x1), res(&x2));
            eprintln!(
                "n = {}: residual Kronecker {r1:.2e}, Schur {r2:.2e}, |dX|/|X| {:.2e}",
                a.nrows(),
                (&x1 - &x2).norm() / x1.norm()
            );
            assert!(r2 <= 1e-14 && r2 <= 10.0 * r1.max(1e-16), "{r1:e} {r2:e}");
            assert!((&x1 - &x2).norm() <= 1e-10 * x1.norm());
        }
    }
}
