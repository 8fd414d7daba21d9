//! The scalar type the model is written in: `f64` for simulation, or a forward-mode dual number
//! ([`num_dual::Dual64`]) for exact directional derivatives (issue #4, `waverider linearize
//! --exact`, the plant FMU's `fmi2GetDirectionalDerivative`).
//!
//! Every branch of the model (atmosphere layer, shock or expansion, choking, vacuum) is taken on
//! the real part, and every iterative solve (weak shock, inverse Prandtl-Meyer, area rules) runs
//! in `f64` only. Its root is then lifted to the dual type by the implicit-function theorem,
//! [`Real::implicit`]: for g(x, p) = 0 solved at x*, dx = −(∂g/∂p · dp)/(∂g/∂x), which is one
//! evaluation of g in dual arithmetic at the constant x*. The `f64` instance of the model is the
//! plain simulation code: the lift is the identity there and its closure is never called.

pub use num_dual::Dual64;
use num_dual::DualNum;

/// A model scalar: `f64` or [`Dual64`].
pub trait Real: DualNum<f64> + Copy {
    /// The root `root` of g(x, p) = 0 (found in `f64`) as a function of the parameters p carried
    /// by `Self`: `residual(x)` evaluates g at the constant x with the dual parameters, and
    /// `dg_dx` is ∂g/∂x at the root. The real part is `root` bit for bit.
    fn implicit(root: f64, dg_dx: f64, residual: impl FnOnce(Self) -> Self) -> Self;

    /// The very same number: equal real parts and, for a dual number, equal tangents (num-dual's
    /// `==` compares the real parts only).
    fn same(self, other: Self) -> bool;

    /// A constant (zero tangent).
    #[inline(always)]
    fn c(v: f64) -> Self {
        Self::from(v)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn implicit(root: f64, _dg_dx: f64, _residual: impl FnOnce(f64) -> f64) -> f64 {
        root
    }

    #[inline(always)]
    fn same(self, other: f64) -> bool {
        self == other
    }
}

impl Real for Dual64 {
    #[inline]
    fn implicit(root: f64, dg_dx: f64, residual: impl FnOnce(Dual64) -> Dual64) -> Dual64 {
        let g = residual(Dual64::from_re(root));
        Dual64::new(root, -g.eps / dg_dx)
    }

    #[inline]
    fn same(self, other: Dual64) -> bool {
        self.re == other.re && self.eps == other.eps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x(p) = √p as the root of g = x² − p: dx/dp = 1/(2√p), exactly.
    #[test]
    fn implicit_lift_is_the_implicit_function_derivative() {
        let p = Dual64::new(9.0, 1.0);
        let x = Dual64::implicit(3.0, 6.0, |x| x * x - p);
        assert_eq!(x.re, 3.0);
        assert!((x.eps - 1.0 / 6.0).abs() < 1e-16);
        assert_eq!(f64::implicit(3.0, 6.0, |_| unreachable!()), 3.0);
    }
}
