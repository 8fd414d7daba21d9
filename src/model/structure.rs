//! Flexible structure, MODEL.md §8: the uniform free-free Euler-Bernoulli beam's mass-normalised
//! mode shapes (S-8.1)-(S-8.3), the elastic angle increments (S-8.5)/(S-8.5a) and the generalized
//! forces (S-8.6). Everything that does not depend on the state (mode shapes at the quadrature
//! nodes, segment integrals, slopes at the nose and the elevator) is precomputed in [`Modes::new`].

use super::params::{ElasticCoupling, Params};
use super::real::Real;

/// β_i L_v of the free-free beam, MODEL.md (S-8.1).
pub const BETA_L: [f64; 3] = [4.730040744862704, 7.853204624095838, 10.995607838001671];

/// Gauss-Legendre order of the aftbody segment integral (S-8.6) outside [`FEW_NODES_K`], and of
/// the tests' reference quadratures.
pub const GAUSS_N: usize = 48;

/// The lower Gauss-Legendre order of the aftbody integral, used for k = P_e/P∞ − 1 in
/// [`FEW_NODES_K`], where the integrand's pole at ξ-offset −L_a/k lies far enough from the
/// segment: there it agrees with Romberg integration to 1e-14 of each modal integral and 2e-15 of
/// the largest, the rounding floor, no farther than 48 nodes do (the
/// `aftbody_quadrature_orders_agree` test); outside, 48 nodes.
pub const GAUSS_FEW: usize = 20;
/// The range of k = P_e/P∞ − 1 where GAUSS_FEW nodes are used \[1\].
pub const FEW_NODES_K: std::ops::RangeInclusive<f64> = -0.6..=4.0;

/// Gauss-Legendre quadrature of the aftbody load (S-8.6) with N nodes: ∫ −P_e/(1 + k s/L_a) Φ_i dξ
/// over the aftbody, the node positions s/L_a and the weights times Φ_i precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct AftQuadrature<const N: usize> {
    /// s_j/L_a at the nodes (s measured from the ramp start).
    pub s: [f64; N],
    /// Weight × Φ_i at the nodes (includes the Jacobian L_a/2); zero for the modes not kept.
    pub w_phi: [[f64; N]; 3],
}

impl<const N: usize> AftQuadrature<N> {
    fn new(p: &Params, shapes: &[ModeShape; 3], n_kept: usize) -> Self {
        let (gx, gw) = gauss_legendre(N);
        let xi0 = p.L_f + p.l_n();
        let s: [f64; N] = std::array::from_fn(|j| 0.5 * (gx[j] + 1.0));
        let w_phi = std::array::from_fn(|i| {
            std::array::from_fn(
                |j| if i < n_kept { 0.5 * p.L_a * gw[j] * shapes[i].phi(xi0 + s[j] * p.L_a) } else { 0.0 },
            )
        });
        AftQuadrature { s, w_phi }
    }

    /// The aftbody term of Q_i for the first `n` modes.
    #[inline]
    fn loads<T: Real>(&self, pe: T, k_aft: T, n: usize) -> [T; 3] {
        let mut load = [T::zero(); N];
        for j in 0..N {
            load[j] = -pe / (k_aft * self.s[j] + 1.0);
        }
        let mut q = [T::zero(); 3];
        for i in 0..n {
            for j in 0..N {
                q[i] += load[j] * self.w_phi[i][j];
            }
        }
        q
    }
}

/// One mode shape Φ_i(ξ) of (S-8.2), written with exponentials so that cosh − σ sinh does not
/// cancel: 1 − σ is evaluated in closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeShape {
    /// β_i [1/m].
    pub beta: f64,
    /// σ_i of the mode shape \[1\].
    pub sigma: f64,
    one_minus_sigma: f64,
    /// Normalisation c = 1/√m_modal.
    pub c: f64,
}

impl ModeShape {
    /// Mode `i` (0-based) of a beam of length `l_v` \[m\] and modal mass `m_modal` \[kg\].
    pub fn new(i: usize, l_v: f64, m_modal: f64) -> Self {
        let bl = BETA_L[i];
        let den = bl.sinh() - bl.sin();
        let sigma = (bl.cosh() - bl.cos()) / den;
        // 1 − σ = (sinh − sin − cosh + cos)/(sinh − sin) = (−e^{−βL} − sin + cos)/(sinh − sin)
        let one_minus_sigma = (-(-bl).exp() - bl.sin() + bl.cos()) / den;
        ModeShape { beta: bl / l_v, sigma, one_minus_sigma, c: 1.0 / m_modal.sqrt() }
    }

    /// Φ_i(ξ), MODEL.md (S-8.2). ξ = −x ∈ [0, L_v] from the nose aft.
    pub fn phi(&self, xi: f64) -> f64 {
        let x = self.beta * xi;
        let (s, co) = x.sin_cos();
        let (ep, em) = (x.exp(), (-x).exp());
        // cosh x − σ sinh x = ((1−σ) e^x + (1+σ) e^{−x})/2
        self.c * (0.5 * (self.one_minus_sigma * ep + (1.0 + self.sigma) * em) + co - self.sigma * s)
    }

    /// Φ_i′(ξ) = dΦ_i/dξ, MODEL.md (S-8.3).
    pub fn dphi(&self, xi: f64) -> f64 {
        let x = self.beta * xi;
        let (s, co) = x.sin_cos();
        let (ep, em) = (x.exp(), (-x).exp());
        // sinh x − σ cosh x = ((1−σ) e^x − (1+σ) e^{−x})/2
        self.c * self.beta * (0.5 * (self.one_minus_sigma * ep - (1.0 + self.sigma) * em) - s - self.sigma * co)
    }

    /// Antiderivative of Φ_i: ∫Φ dξ = (c/β)[sinh + sin − σ(cosh − cos)].
    fn integral_from_zero(&self, xi: f64) -> f64 {
        let f = |x: f64| {
            let (s, co) = x.sin_cos();
            0.5 * (self.one_minus_sigma * x.exp() - (1.0 + self.sigma) * (-x).exp()) + s + self.sigma * co
        };
        self.c / self.beta * (f(self.beta * xi) - f(0.0))
    }

    /// ∫_a^b Φ_i dξ in closed form.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        self.integral_from_zero(b) - self.integral_from_zero(a)
    }
}

/// Gauss-Legendre nodes and weights on [−1, 1] (Newton on P_n from Chebyshev starts).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

/// Precomputed modal data for one parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Number of modes kept (0..=3).
    pub n: usize,
    /// The three mode shapes (only the first `n` are used).
    pub shapes: [ModeShape; 3],
    /// Signed slope factors so that α_f = α + Σ nose_slope_i η_i, MODEL.md (S-8.5)/(S-8.5a).
    pub nose_slope: [f64; 3],
    /// δ_e,eff = δ_e + Σ elevator_slope_i η_i.
    pub elevator_slope: [f64; 3],
    /// ∫Φ_i over the lower forebody [0, L_f].
    pub int_forebody: [f64; 3],
    /// ∫Φ_i over the whole beam [0, L_v] (upper surface; ≈ 0 for free-free modes).
    pub int_upper: [f64; 3],
    /// ∫Φ_i over the nacelle [L_f, L_f + L_n].
    pub int_nacelle: [f64; 3],
    /// Φ_i at the inlet point ξ = L_f.
    pub phi_inlet: [f64; 3],
    /// Φ_i at the elevator ξ = −x_e.
    pub phi_elevator: [f64; 3],
    /// Aftbody quadrature, 48 nodes.
    pub aft: AftQuadrature<GAUSS_N>,
    /// Aftbody quadrature, [`GAUSS_FEW`] nodes (for k in [`FEW_NODES_K`]).
    pub aft_few: AftQuadrature<GAUSS_FEW>,
}

impl Modes {
    /// The modal data of a parameter set.
    pub fn new(p: &Params) -> Self {
        let mm = p.modal_mass();
        let shapes = [0, 1, 2].map(|i| ModeShape::new(i, p.L_v, mm));
        let xi_e = -p.x_e;
        let l_n = p.l_n();
        let sign = match p.elastic_coupling {
            ElasticCoupling::Kinematic => 1.0,
            ElasticCoupling::SeedLiteral => -1.0,
        };
        let n = p.modes as usize;
        let keep = |i: usize, v: f64| if i < n { v } else { 0.0 };
        Modes {
            n,
            shapes,
            nose_slope: std::array::from_fn(|i| keep(i, sign * shapes[i].dphi(0.0))),
            elevator_slope: std::array::from_fn(|i| keep(i, sign * shapes[i].dphi(xi_e))),
            int_forebody: std::array::from_fn(|i| keep(i, shapes[i].integral(0.0, p.L_f))),
            int_upper: std::array::from_fn(|i| keep(i, shapes[i].integral(0.0, p.L_v))),
            int_nacelle: std::array::from_fn(|i| keep(i, shapes[i].integral(p.L_f, p.L_f + l_n))),
            phi_inlet: std::array::from_fn(|i| keep(i, shapes[i].phi(p.L_f))),
            phi_elevator: std::array::from_fn(|i| keep(i, shapes[i].phi(xi_e))),
            aft: AftQuadrature::new(p, &shapes, n),
            aft_few: AftQuadrature::new(p, &shapes, n),
        }
    }

    /// Generalized forces Q_i, MODEL.md (S-8.6). Pressures in Pa, point forces in N/m.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn generalized_forces<T: Real>(&self, ps: T, pu: T, pn: T, pe: T, k_aft: T, fz_in: T, fz_cs: T) -> [T; 3] {
        let mut q = [T::zero(); 3];
        if self.n == 0 {
            return q;
        }
        let aft = if FEW_NODES_K.contains(&k_aft.re()) {
            self.aft_few.loads(pe, k_aft, self.n)
        } else {
            self.aft.loads(pe, k_aft, self.n)
        };
        for i in 0..self.n {
            q[i] = -ps * self.int_forebody[i] + pu * self.int_upper[i] - pn * self.int_nacelle[i]
                + aft[i]
                + fz_in * self.phi_inlet[i]
                + fz_cs * self.phi_elevator[i];
        }
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::testing::romberg;

    /// The two aftbody quadratures against Romberg integration of the same integral
    /// −∫ Φ_i/(1 + k s/L_a) dξ (compensated, so its own rounding is below 1e-15): the 20-node one
    /// over its range of k to 1e-14 of each modal integral (MODEL.md S-8.6) and 2e-15 of the
    /// largest, and no farther from the reference than the 48-node one there; the 48-node one
    /// outside the range, from k = −0.9 and up to k = 30, beyond the flight envelope's nozzle
    /// pressure ratios, to 1e-14 of the largest (their convergence slows towards k = 30; below
    /// −0.6 one modal integral is small: 48 nodes reach 2.2e-14 of it at k = −0.8); the range's
    /// margin (20 nodes still hold at k = 5 and −0.8, not at 7 and −0.9); the generalized forces
    /// pick the quadrature by k.
    #[test]
    fn aftbody_quadrature_orders_agree() {
        let p = Params::default();
        let m = Modes::new(&p);
        let xi0 = p.L_f + p.l_n();
        let reference = |k: f64| -> [f64; 3] {
            std::array::from_fn(|i| -romberg(|s| p.L_a * m.shapes[i].phi(xi0 + s * p.L_a) / (1.0 + k * s), 13))
        };
        let errors = |q: [f64; 3], k: f64| {
            let r = reference(k);
            let scale = r.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let own = (0..3).map(|i| (q[i] - r[i]).abs() / r[i].abs()).fold(0.0, f64::max);
            (own, (0..3).map(|i| (q[i] - r[i]).abs()).fold(0.0, f64::max) / scale)
        };
        let (lo, hi) = (*FEW_NODES_K.start(), *FEW_NODES_K.end());
        let mut worst = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..=40 {
            let k = lo + (hi - lo) * i as f64 / 40.0;
            let (own, e) = errors(m.aft_few.loads(1.0, k, 3), k);
            let (_, e48) = errors(m.aft.loads(1.0, k, 3), k);
            worst = (worst.0.max(own), worst.1.max(e), worst.2.max(e48));
            assert!(own <= 1e-14 && e <= 2e-15, "{GAUSS_FEW} nodes at k = {k}: {own:.1e} {e:.1e}");
        }
        eprintln!(
            "20 nodes on [{lo}, {hi}]: own {:.1e}, scaled {:.1e}; 48 nodes there: {:.1e}",
            worst.0, worst.1, worst.2
        );
        assert!(worst.1 <= worst.2 + 1e-15, "20 nodes {:.1e} against 48 nodes {:.1e}", worst.1, worst.2);
        for i in 0..=40 {
            let k = if i < 6 { -0.9 + (lo + 0.9) * i as f64 / 6.0 } else { hi + (30.0 - hi) * (i - 6) as f64 / 34.0 };
            let (own, e) = errors(m.aft.loads(1.0, k, 3), k);
            assert!(e <= 1e-14, "{GAUSS_N} nodes at k = {k}: {own:.1e} {e:.1e}");
        }
        // The range's margin: 20 nodes still hold at k = 5 and −0.8, no longer at 7 and −0.9.
        let e20 = |k: f64| errors(m.aft_few.loads(1.0, k, 3), k).1;
        assert!(e20(5.0) <= 1e-14 && e20(-0.8) <= 1e-14, "{:.1e} {:.1e}", e20(5.0), e20(-0.8));
        assert!(e20(7.0) > 1e-13 && e20(-0.9) > 1e-12, "{:.1e} {:.1e}", e20(7.0), e20(-0.9));
        let q = |k: f64| m.generalized_forces(0.0, 0.0, 0.0, 1.0, k, 0.0, 0.0);
        assert_eq!(q(1.5), m.aft_few.loads(1.0, 1.5, 3));
        assert_eq!(q(10.0), m.aft.loads(1.0, 10.0, 3));
    }

    /// MODEL.md (S-8.3) check values at m = 2000 (given to 6-9 digits).
    #[test]
    fn mode_shape_check_values() {
        let p = Params::default();
        let m = Modes::new(&p);
        for s in &m.shapes {
            assert!((s.phi(0.0) - 0.0447213595).abs() < 1e-10);
        }
        let d0 = [-0.00681865, -0.01153146, -0.01613261];
        let de = [0.00647574, -0.00930128, 0.00892873];
        for i in 0..3 {
            assert!((m.shapes[i].dphi(0.0) - d0[i]).abs() < 1e-8, "{}", m.shapes[i].dphi(0.0));
            assert!((m.shapes[i].dphi(25.9) - de[i]).abs() < 1e-8, "{}", m.shapes[i].dphi(25.9));
        }
    }

    /// ∫(m/L)Φ_i Φ_j dξ = δ_ij (mass normalisation, (S-8.2)) and ∫Φ_i = 0 (free-free), by quadrature.
    #[test]
    fn orthonormal_and_free_free() {
        let p = Params::default();
        let m = Modes::new(&p);
        let (x, w) = gauss_legendre(GAUSS_N);
        for i in 0..3 {
            for j in 0..3 {
                let mut s = 0.0;
                for k in 0..GAUSS_N {
                    let xi = 0.5 * p.L_v * (x[k] + 1.0);
                    s += 0.5 * p.L_v * w[k] * m.shapes[i].phi(xi) * m.shapes[j].phi(xi);
                }
                let expect = if i == j { 1.0 } else { 0.0 };
                assert!((s * p.m / p.L_v - expect).abs() < 1e-12, "{i}{j}: {s}");
            }
            assert!(m.int_upper[i].abs() < 1e-12, "{}", m.int_upper[i]);
        }
    }

    #[test]
    fn closed_form_integral_matches_quadrature() {
        let p = Params::default();
        let m = Modes::new(&p);
        let (x, w) = gauss_legendre(GAUSS_N);
        for i in 0..3 {
            let (a, b) = (0.0, p.L_f);
            let q: f64 =
                (0..GAUSS_N).map(|k| 0.5 * (b - a) * w[k] * m.shapes[i].phi(a + 0.5 * (b - a) * (x[k] + 1.0))).sum();
            assert!((q - m.int_forebody[i]).abs() < 1e-14 * q.abs().max(1e-3), "{q} {}", m.int_forebody[i]);
        }
    }
}
