//! Trim, linearization, modes and LQR against `model-vectors.json` "Ma8_26km" (MODEL.md §12-13).

use serde_json::Value;
use waverider::analysis::{self, Weights, classify, linearize, trim};
use waverider::model::{ElasticCoupling, Params, Vehicle};

fn vectors() -> Value {
    serde_json::from_str(include_str!("data/model-vectors.json")).unwrap()
}

fn mat(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|e| e.as_f64().unwrap()).collect()).collect()
}

fn case(flex: bool) -> (Vehicle, Value) {
    let d = vectors();
    let key = if flex { "flex" } else { "rigid" };
    let p = if flex { Params::default() } else { Params::rigid() };
    (Vehicle::new(p).unwrap(), d["Ma8_26km"][key].clone())
}

#[test]
fn trim_matches_reference_and_meets_residual() {
    for flex in [false, true] {
        let (veh, r) = case(flex);
        let t = trim(&veh, 8.0, 26000.0).unwrap();
        assert!(t.residual_max <= 1e-10, "{}", t.residual_max);
        let x = mat(&Value::Array(vec![r["trim"]["x"].clone()]))[0].clone();
        for (i, want) in x.iter().enumerate() {
            // Trim is defined by its residual; two solvers agree to ~1e-12 relative.
            assert!((t.x[i] - want).abs() <= 1e-9 * want.abs().max(1.0), "flex={flex} x[{i}] {} vs {want}", t.x[i]);
        }
        for j in 0..2 {
            let want = r["trim"]["u"][j].as_f64().unwrap();
            assert!((t.u[j] - want).abs() <= 1e-9 * want.abs(), "u[{j}] {} vs {want}", t.u[j]);
        }
    }
}

#[test]
fn linearization_matches_reference() {
    for flex in [false, true] {
        let (veh, r) = case(flex);
        let t = trim(&veh, 8.0, 26000.0).unwrap();
        let (a, b) = linearize(&veh, &t.x, &t.u).unwrap();
        let (ar, br) = (mat(&r["A"]), mat(&r["B"]));
        let amax = ar.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                // Central differences with d = 1e-6 carry ~1e-9 relative truncation/round-off noise.
                let tol = 1e-6 * ar[i][j].abs() + 1e-10 * amax;
                assert!((a[(i, j)] - ar[i][j]).abs() <= tol, "flex={flex} A[{i},{j}] {} vs {}", a[(i, j)], ar[i][j]);
            }
            for j in 0..2 {
                let tol = 1e-6 * br[i][j].abs() + 1e-9;
                assert!((b[(i, j)] - br[i][j]).abs() <= tol, "B[{i},{j}] {} vs {}", b[(i, j)], br[i][j]);
            }
        }
    }
}

#[test]
fn modes_match_reference() {
    for flex in [false, true] {
        let (veh, r) = case(flex);
        let t = trim(&veh, 8.0, 26000.0).unwrap();
        let (a, _) = linearize(&veh, &t.x, &t.u).unwrap();
        let modes = classify(&a).unwrap();
        let want = r["modes"].as_array().unwrap();
        assert_eq!(modes.len(), want.len());
        for (m, w) in modes.iter().zip(want) {
            assert_eq!(m.mode, w["mode"].as_str().unwrap());
            let (re, im) = (w["re"].as_f64().unwrap(), w["im"].as_f64().unwrap());
            assert!((m.re - re).abs() <= 1e-6 * m.frequency.max(1e-3), "{} {} vs {re}", m.mode, m.re);
            assert!((m.im - im).abs() <= 1e-6 * m.frequency.max(1e-3), "{} {} vs {im}", m.mode, m.im);
        }
    }
}

#[test]
fn lqr_gains_match_reference() {
    for flex in [false, true] {
        let (veh, r) = case(flex);
        let lqr = analysis::design(&veh, 8.0, 26000.0, &Weights::default()).unwrap();
        assert!(lqr.relative_residual <= 1e-9, "residual {}", lqr.relative_residual);
        let kr = mat(&r["K"]);
        let kmax = kr.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, row) in kr.iter().enumerate() {
            for (j, want) in row.iter().enumerate() {
                // MODEL.md (S-10.4): independent CARE solvers agree to 3e-10 (rigid) / 8e-9 (flexible);
                // the A, B differences above add ~1e-8.
                assert!(
                    (lqr.k[(i, j)] - want).abs() <= 1e-6 * kmax,
                    "flex={flex} K[{i},{j}] {} vs {}",
                    lqr.k[(i, j)],
                    kr[i][j]
                );
            }
        }
        let want = r["closed_loop_max_re"].as_f64().unwrap();
        assert!((lqr.max_closed_loop_re() - want).abs() < 1e-6, "{} vs {want}", lqr.max_closed_loop_re());
    }
}

/// MODEL.md §13 Tables 1-2: every paper condition trims to max |r_s| <= 1e-10, rigid and flexible,
/// with both couplings; the nominal values match §13 to its printed digits.
#[test]
fn paper_conditions_trim_both_couplings() {
    let table = [
        (7.0, 24000.0, 0.0103, 0.1823, 0.3613, -0.0100, 0.2480, 0.5350),
        (7.5, 25000.0, 0.0155, 0.1835, 0.3567, -0.0070, 0.2657, 0.5519),
        (8.0, 26000.0, 0.0217, 0.1876, 0.3549, -0.0036, 0.2913, 0.5738),
        (8.5, 27000.0, 0.0290, 0.1954, 0.3560, 0.0002, 0.3258, 0.5990),
        (9.0, 28000.0, 0.0377, 0.2079, 0.3603, 0.0044, 0.3695, 0.6255),
    ];
    for coupling in [ElasticCoupling::Kinematic, ElasticCoupling::SeedLiteral] {
        for &(ma, h, ra, rp, rd, fa, fp, fd) in &table {
            let rigid = Vehicle::new(Params { elastic_coupling: coupling, ..Params::rigid() }).unwrap();
            let flex = Vehicle::new(Params { elastic_coupling: coupling, ..Params::default() }).unwrap();
            let tr = trim(&rigid, ma, h).unwrap();
            let tf = trim(&flex, ma, h).unwrap();
            assert!(tr.residual_max <= 1e-10 && tf.residual_max <= 1e-10);
            assert!((tr.x[1] - ra).abs() <= 5e-5 && (tr.u[0] - rp).abs() <= 5e-5 && (tr.u[1] - rd).abs() <= 5e-5);
            if coupling == ElasticCoupling::Kinematic {
                assert!((tf.x[1] - fa).abs() <= 5e-5, "{ma}: {}", tf.x[1]);
                assert!((tf.u[0] - fp).abs() <= 5e-5 && (tf.u[1] - fd).abs() <= 5e-5);
            }
        }
    }
}

/// MODEL.md (S-10.1) example parameters: the flexible trim branch steepens as h falls and meets
/// the elevator's detachment limit. MODEL.md says it ends at 23 235 m; here it ends near 22 750 m
/// (at 22 984 m, MODEL.md's example point, this model still trims with the windward elevator
/// deflection 0.757 rad < θ_max 0.766 rad; README "Known deviations"). Below the end, rigid trim
/// exists and the flexible trim is reported as "no trim" with the cause.
#[test]
fn no_flexible_trim_is_reported() {
    let p = Params { x_cg: -16.109, m: 2011.0, I_yy: 486297.0, ..Params::default() };
    let flex = Vehicle::new(p.clone()).unwrap();
    let rigid = Vehicle::new(Params { modes: 0, ..p }).unwrap();
    assert!(trim(&flex, 8.2147, 23235.0).is_ok());
    for h in [22600.0, 22000.0] {
        assert!(trim(&rigid, 8.2147, h).is_ok());
        let msg = trim(&flex, 8.2147, h).unwrap_err().to_string();
        assert!(msg.contains("no trim") && msg.contains("elevator windward shock detaches"), "{msg}");
    }
}

/// `linearize_exact` (forward-mode dual numbers with the implicit-function step across the shock,
/// Prandtl-Meyer and area-rule solves) against two independent finite-difference estimates, at
/// the five paper conditions, rigid and flexible:
/// - Richardson-extrapolated central differences (d = 1e-3 and 5e-4 of max(1, |x_j|); truncation
///   O(d⁴), round-off ~1e-12/d): the exact columns agree to 1e-9 of each row's scale, at least
///   10x better than the (S-10.2) stencil does;
/// - the (S-10.2) stencil itself, to its truncation and round-off error (1e-6 of the row scale).
///
/// The value returned with the tangent equals `rhs` to rounding.
#[test]
fn exact_linearization_matches_finite_differences() {
    let conds = [(8.0, 26000.0), (7.0, 25000.0), (8.5, 26000.0), (8.0, 27000.0), (9.0, 28000.0)];
    let (mut worst_exact, mut worst_fd) = (0.0f64, 0.0f64);
    for flex in [false, true] {
        let veh = Vehicle::new(if flex { Params::default() } else { Params::rigid() }).unwrap();
        let n = veh.n_states();
        for &(mach, h) in &conds {
            let t = trim(&veh, mach, h).unwrap();
            let (a, b) = analysis::linearize_exact(&veh, &t.x, &t.u).unwrap();
            let (af, bf) = linearize(&veh, &t.x, &t.u).unwrap();
            // Off the trim point the value equals rhs to rounding (num-dual orders a few real-part
            // operations differently, e.g. powf).
            let mut xo = t.x;
            xo[1] += 0.01;
            xo[2] += 0.01;
            let (v, _) = veh.rhs_tangent(&xo, &t.u, &t.x, &t.u).unwrap();
            let f = veh.rhs(&xo, &t.u).unwrap();
            assert!((v - f).amax() <= 1e-13 * f.amax(), "value {v} vs rhs {f}");
            // Columns of [A B] by Richardson extrapolation.
            let col = |j: usize, d: f64| {
                let (mut xp, mut xm, mut up, mut um) = (t.x, t.x, t.u, t.u);
                if j < n {
                    xp[j] += d;
                    xm[j] -= d;
                } else {
                    up[j - n] += d;
                    um[j - n] -= d;
                }
                (veh.rhs(&xp, &up).unwrap() - veh.rhs(&xm, &um).unwrap()) / (2.0 * d)
            };
            for j in 0..n + 2 {
                let base = if j < n { t.x[j] } else { t.u[j - n] };
                let d = 1e-3 * base.abs().max(1.0);
                let rich = (col(j, d / 2.0) * 4.0 - col(j, d)) / 3.0;
                for i in 0..n {
                    let row =
                        (0..n).map(|k| a[(i, k)].abs()).chain((0..2).map(|k| b[(i, k)].abs())).fold(0.0, f64::max);
                    let (ex, fd) = if j < n { (a[(i, j)], af[(i, j)]) } else { (b[(i, j - n)], bf[(i, j - n)]) };
                    worst_exact = worst_exact.max((ex - rich[i]).abs() / row);
                    worst_fd = worst_fd.max((fd - rich[i]).abs() / row);
                    assert!(
                        (ex - fd).abs() <= 1e-6 * row,
                        "flex={flex} Ma {mach} h {h}: d f{i}/d z{j}: exact {ex} vs S-10.2 {fd}"
                    );
                }
            }
        }
    }
    eprintln!("exact vs Richardson: {worst_exact:.2e} of the row scale; S-10.2 vs Richardson: {worst_fd:.2e}");
    assert!(worst_exact <= 1e-9, "exact vs Richardson {worst_exact:e}");
    assert!(worst_exact * 10.0 <= worst_fd, "exact {worst_exact:e} is not clearly better than S-10.2 {worst_fd:e}");
}
