//! Property tests of the gas dynamics (MODEL.md §3-§4), STYLE.md §4.

use proptest::prelude::*;
use waverider::model::gas::{self, Expansion, Flow};
use waverider::model::real::Dual64;
use waverider::model::{ModelError, Surface};

const S: Surface = Surface::LowerForebody;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The weak root lies in (μ, β_max) and solves (S-3.1) to round-off; pressure and
    /// temperature rise and the flow slows across the shock.
    #[test]
    fn weak_shock_in_bracket(mach in 1.05f64..25.0, frac in 1e-6f64..0.999) {
        let delta = frac * gas::theta_max(mach);
        let beta = gas::shock_angle(mach, delta, S).unwrap();
        let mu = (1.0 / mach).asin();
        prop_assert!(beta > mu && beta <= gas::beta_max(mach), "beta {beta} mu {mu}");
        // θ-β-M relation, seed Eq. (1)
        let m2 = mach * mach;
        let s2 = beta.sin().powi(2);
        let tan_d = 2.0 / beta.tan() * (m2 * s2 - 1.0) / (m2 * (1.4 + (2.0 * beta).cos()) + 2.0);
        prop_assert!((tan_d.atan() - delta).abs() <= 1e-12 * delta.max(1e-3), "{} vs {delta}", tan_d.atan());
        let up = Flow { mach, p: 1000.0, t: 250.0 };
        let down = gas::oblique_shock(up, delta, S).unwrap();
        prop_assert!(down.p > up.p && down.t > up.t && down.mach < up.mach);
    }

    /// Beyond θ_max the shock is detached: a typed error, never a spurious root.
    #[test]
    fn detached_beyond_theta_max(mach in 1.05f64..25.0, extra in 1e-9f64..0.5) {
        let delta = gas::theta_max(mach) * (1.0 + extra);
        let detached = matches!(gas::shock_angle(mach, delta, S), Err(ModelError::DetachedShock { .. }));
        prop_assert!(detached);
    }

    /// Linear (Ackeret) theory as the independent limit of the weak shock at vanishing deflection:
    /// dP₂/dδ → γ M² P/√(M² − 1) as δ → 0+. Through the dual-number lift of the cubic in
    /// z = (M² sin²β − 1)/sin δ this holds to O(δ) for every δ down to 1e-300, where a solve in
    /// sin²β would have lost the root in the double root at the Mach angle.
    #[test]
    fn small_deflection_slope_is_ackeret(mach in 1.2f64..25.0, exp in -300.0f64..-7.0) {
        let delta = 10f64.powf(exp);
        let up = Flow { mach: Dual64::from(mach), p: Dual64::from(1.0), t: Dual64::from(1.0) };
        let down = gas::oblique_shock(up, Dual64::new(delta, 1.0), S).unwrap();
        let ackeret = 1.4 * mach * mach / (mach * mach - 1.0).sqrt();
        prop_assert!((down.p.eps / ackeret - 1.0).abs() <= 1e-12 + 100.0 * mach * mach * delta, "{} vs {ackeret}", down.p.eps);
    }

    /// Vanishing deflection: β → μ and P2 → P continuously, down to the smallest doubles.
    #[test]
    fn vanishing_deflection(mach in 1.2f64..25.0, exp in -320.0f64..-3.0) {
        let delta = 10f64.powf(exp).max(f64::from_bits(1));
        let beta = gas::shock_angle(mach, delta, S).unwrap();
        let mu = (1.0 / mach).asin();
        // β is recovered from x = sin²β, so at x = 1/M² it may sit an ulp below asin(1/M).
        prop_assert!(beta >= mu * (1.0 - 4.0 * f64::EPSILON) && beta - mu <= 50.0 * delta.max(1e-300) + 1e-15, "beta-mu {}", beta - mu);
        let up = Flow { mach, p: 1000.0, t: 250.0 };
        let down = gas::oblique_shock(up, delta, S).unwrap();
        prop_assert!((down.p / up.p - 1.0).abs() <= 10.0 * mach * mach * delta + 1e-13);
    }

    /// Expansion lowers pressure and temperature and raises the Mach number; the inverse
    /// Prandtl-Meyer function is exact to 1e-14 relative.
    #[test]
    fn expansion_properties(mach in 1.01f64..25.0, turn in 1e-8f64..0.6) {
        let up = Flow { mach, p: 1000.0, t: 250.0 };
        match gas::expansion(up, turn).unwrap() {
            Expansion::Flow(down) => {
                prop_assert!(down.p < up.p && down.t < up.t && down.mach > up.mach);
                let nu = gas::prandtl_meyer(down.mach);
                prop_assert!((nu - gas::prandtl_meyer(mach) - turn).abs() <= 1e-13 * nu);
            }
            Expansion::Vacuum => prop_assert!(gas::prandtl_meyer(mach) + turn >= gas::NU_MAX),
        }
    }

    /// A zero turn changes nothing; turn() picks shock or expansion by sign.
    #[test]
    fn turn_sign(mach in 3.0f64..20.0, d in -0.3f64..0.3) {
        let up = Flow { mach, p: 1000.0, t: 250.0 };
        let down = gas::turn(up, d, S).unwrap();
        if d == 0.0 { prop_assert_eq!(down, up) }
        else if d > 0.0 { prop_assert!(down.p > up.p) }
        else { prop_assert!(down.p < up.p) }
    }

    /// The dual-number derivatives through the three implicit solves (weak shock, inverse
    /// Prandtl-Meyer, area rule) equal Richardson-extrapolated central differences of the f64
    /// functions (truncation O(d⁴) at d = 1e-3 relative, round-off ~1e-13/d: 1e-8 relative).
    #[test]
    fn implicit_solves_have_exact_derivatives(mach in 2.0f64..15.0, frac in 0.05f64..0.9, turn in 0.01f64..0.4,
                                              an in 1.1f64..20.0, wm in -1.0f64..1.0) {
        let delta = frac * gas::theta_max(mach);
        let rich = |f: &dyn Fn(f64) -> f64, x: f64| {
            let d = 1e-3 * x.abs().max(1.0);
            let c = |d: f64| (f(x + d) - f(x - d)) / (2.0 * d);
            (4.0 * c(d / 2.0) - c(d)) / 3.0
        };
        let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-8 * scale.max(b.abs());
        // Shock: the downstream Mach number along a direction in (M, δ).
        let shock = |s: f64| gas::oblique_shock(Flow { mach: mach + wm * s, p: 1.0, t: 1.0 }, delta + s * 0.01, S).unwrap();
        let up = Flow { mach: Dual64::new(mach, wm), p: Dual64::from(1.0), t: Dual64::from(1.0) };
        let ds = gas::oblique_shock(up, Dual64::new(delta, 0.01), S).unwrap();
        prop_assert!(close(ds.mach.eps, rich(&|s| shock(s).mach, 0.0), 1.0), "{} vs {}", ds.mach.eps, rich(&|s| shock(s).mach, 0.0));
        prop_assert!(close(ds.p.eps, rich(&|s| shock(s).p, 0.0), 1.0));
        // Expansion: downstream Mach and pressure along (M, turn), away from vacuum (where the
        // downstream Mach number grows without bound and differences lose their accuracy).
        let far_from_vacuum = gas::prandtl_meyer(mach + wm.abs() * 1e-3) + turn + 0.01 < gas::NU_MAX - 0.3;
        let exp = |s: f64| match gas::expansion(Flow { mach: mach + wm * s, p: 1.0, t: 1.0 }, turn + 0.01 * s).unwrap() {
            Expansion::Flow(f) => f,
            Expansion::Vacuum => Flow { mach: f64::NAN, p: f64::NAN, t: f64::NAN },
        };
        if let (true, Expansion::Flow(de)) = (far_from_vacuum, gas::expansion(up, Dual64::new(turn, 0.01)).unwrap()) {
            prop_assert!(close(de.mach.eps, rich(&|s| exp(s).mach, 0.0), 1.0), "{} vs {}", de.mach.eps, rich(&|s| exp(s).mach, 0.0));
            prop_assert!(close(de.p.eps, rich(&|s| exp(s).p, 0.0), 1e-3));
        }
        // Area rule: dM_out/dM_in.
        let m_in = 1.0 + 0.3 * mach;
        let dm = gas::supersonic_area_mach(Dual64::new(m_in, 1.0), an, Surface::Nozzle, "test").unwrap();
        let fd = rich(&|m| gas::supersonic_area_mach(m, an, Surface::Nozzle, "test").unwrap(), m_in);
        prop_assert!(close(dm.eps, fd, 1.0), "{} vs {fd}", dm.eps);
    }

    /// The nozzle root is supersonic and satisfies the area rule.
    #[test]
    fn nozzle_root(m3 in 1.0f64..8.0, an in 1.0001f64..50.0) {
        let me = gas::supersonic_area_mach(m3, an, Surface::Nozzle, "test").unwrap();
        prop_assert!(me > m3);
        let lhs = gas::area_function(me) - gas::area_function(m3);
        prop_assert!((lhs - 2.0 * an.ln()).abs() <= 1e-12 * lhs.abs().max(1.0));
    }
}

#[test]
fn theta_max_check_values() {
    // MODEL.md (S-3.3): θ_max = 43.79° at M = 8, 34.07° at M = 3.
    assert!((gas::theta_max(8.0).to_degrees() - 43.79).abs() < 0.005);
    assert!((gas::theta_max(3.0).to_degrees() - 34.07).abs() < 0.005);
}

/// The case that once failed `turn_sign` (seed "mach = 1.5, d = 0.29877955137707574", stored when
/// its Mach range began at 1.5): beyond θ_max(1.5) = 0.21 rad the shock detaches, a typed error
/// and not a sign question. So `turn_sign` starts at Mach 3, where θ_max = 0.595 rad exceeds its
/// |d| ≤ 0.3 (θ_max grows with M), and this test keeps both facts.
#[test]
fn turn_sign_range_is_below_detachment() {
    let up = Flow { mach: 1.5, p: 1000.0, t: 250.0 };
    let r = gas::turn(up, 0.29877955137707574, S);
    assert!(matches!(r, Err(ModelError::DetachedShock { .. })), "{r:?}");
    assert!(gas::theta_max(3.0) > 0.3);
}

#[test]
fn subsonic_and_nan_are_errors() {
    assert!(gas::shock_angle(0.9, 0.1, S).is_err());
    assert!(gas::shock_angle(f64::NAN, 0.1, S).is_err());
    assert!(gas::turn(Flow { mach: 3.0, p: 1.0, t: 1.0 }, f64::NAN, S).is_err());
}
