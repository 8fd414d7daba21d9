//! Trim, linearization, modes and LQR against `model-vectors.json` "Ma8_26km" (MODEL.md §12-13).

use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use waverider::analysis::{self, Trim, Weights, classify, linearize, trim};
use waverider::model::{ElasticCoupling, Input, Params, State, Vehicle};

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
/// with both couplings; the nominal values match §13 to its printed digits (the seed-literal
/// flexible values: `seed_literal_flexible_trim_values`).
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

/// An independent trim solver for the checks below: plain Newton on the (S-10.1) scaled residual
/// r_s = [v̇/g0, α̇, q̇, η̈_i/ω_i²] with its own central-difference Jacobian, from a start close to
/// the answer (a continuation step). It shares only the definition, `Vehicle::rhs` and a∞ of the
/// atmosphere, with `analysis::trim` (which continues in the elastic coupling, not in Ma or h).
/// Returns z = [α, φ, δe, η_1..η_n] with max |r_s| ≤ 1e-13 (≤ 1e-12 where that is the rounding
/// floor: the Newton step is below 1e-13 relative), or why not.
fn newton_trim(veh: &Vehicle, mach: f64, h: f64, z0: &[f64]) -> Result<Vec<f64>, String> {
    let p = veh.params();
    let n = p.modes as usize;
    let v = mach * waverider::model::atmosphere::us76(h).map_err(|e| e.to_string())?.a;
    let residual = |z: &[f64]| -> Result<Vec<f64>, String> {
        let mut x = State::zeros();
        (x[0], x[1], x[3], x[4]) = (v, z[0], h, z[0]);
        for i in 0..n {
            x[5 + 2 * i] = z[3 + i];
        }
        let xd = veh.rhs(&x, &Input::new(z[1], z[2])).map_err(|e| e.to_string())?;
        let mut r = vec![xd[0] / p.g0, xd[1], xd[2]];
        r.extend((0..n).map(|i| xd[6 + 2 * i] / p.omega()[i].powi(2)));
        Ok(r)
    };
    let mut z = z0.to_vec();
    for _ in 0..20 {
        let r = residual(&z)?;
        if r.iter().all(|v| v.abs() <= 1e-13) {
            return Ok(z);
        }
        let mut jac = DMatrix::zeros(z.len(), z.len());
        for j in 0..z.len() {
            let d = 1e-7 * z[j].abs().max(1.0);
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[j] += d;
            zm[j] -= d;
            let (rp, rm) = (residual(&zp)?, residual(&zm)?);
            for i in 0..z.len() {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * d);
            }
        }
        let norm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let step = jac.lu().solve(&-DVector::from_vec(r)).ok_or("singular Jacobian")?;
        if norm <= 1e-12 && z.iter().zip(step.iter()).all(|(zi, s)| s.abs() <= 1e-13 * zi.abs().max(1.0)) {
            // The rounding floor of the residual (its terms are ~1e3 times larger).
            return Ok(z);
        }
        z.iter_mut().zip(step.iter()).for_each(|(zi, s)| *zi += s);
    }
    Err(format!("no convergence at Ma {mach}, h {h}"))
}

/// z of a library trim, in `newton_trim`'s layout.
fn z_of(t: &Trim, n_modes: usize) -> Vec<f64> {
    let mut z = vec![t.x[1], t.u[0], t.u[1]];
    z.extend((0..n_modes).map(|i| t.x[5 + 2 * i]));
    z
}

/// `newton_trim` continued along the straight line from (Ma, h) = `from` (solved by `z`) to `to`.
fn continue_trim(veh: &Vehicle, from: (f64, f64), to: (f64, f64), z: &[f64], steps: usize) -> Result<Vec<f64>, String> {
    let mut z = z.to_vec();
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        z = newton_trim(veh, from.0 + s * (to.0 - from.0), from.1 + s * (to.1 - from.1), &z)?;
    }
    Ok(z)
}

fn assert_same_trim(a: &[f64], b: &[f64], what: &str) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        // Two solutions of the same equations (measured: 3e-15 relative apart); 1e-9 leaves room
        // for a `trim` that stops at the required max |r_s| <= 1e-10 instead of ~1e-14.
        assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "{what}: z[{i}] {x} vs {y}");
    }
}

/// The seed-literal coupling (S-8.5a). MODEL.md §11 (ambiguity table, row "seed-literal
/// coupling") gives its flexible trim at Ma 8 / 26 km: α 0.0317, φ 0.156, δe 0.255, each to half
/// a unit of its last printed digit (the solver's error is some 1e-12). At the other paper
/// conditions MODEL.md prints no seed-literal values; there the trim must be the point on the
/// branch through Ma 8 / 26 km, reached by continuation in (Ma, h) with `newton_trim`, to 1e-9.
#[test]
fn seed_literal_flexible_trim_values() {
    let veh = Vehicle::new(Params { elastic_coupling: ElasticCoupling::SeedLiteral, ..Params::default() }).unwrap();
    let t8 = trim(&veh, 8.0, 26000.0).unwrap();
    for (got, want, half) in [(t8.x[1], 0.0317, 5e-5), (t8.u[0], 0.156, 5e-4), (t8.u[1], 0.255, 5e-4)] {
        assert!((got - want).abs() <= half, "seed_literal Ma 8 / 26 km: {got} vs MODEL.md §11 {want}");
    }
    let z8 = z_of(&t8, 3);
    for to in [(7.0, 24000.0), (7.5, 25000.0), (8.5, 27000.0), (9.0, 28000.0)] {
        let t = trim(&veh, to.0, to.1).unwrap();
        assert!(t.residual_max <= 1e-10);
        let z = continue_trim(&veh, (8.0, 26000.0), to, &z8, 10).unwrap();
        assert_same_trim(&z_of(&t, 3), &z, &format!("seed_literal Ma {} h {}", to.0, to.1));
    }
}

/// MODEL.md (S-10.1), revision 3, the no-trim example: Ma 8.2147, x_cg = −16.109 m,
/// m = 2011.0 kg/m, I_yy = 486 297 kg·m²/m. Continued down in altitude from 24 km, the flexible
/// branch passes h = 22 984 m (α = −0.05152, φ = 0.65087, δe = 0.96454, η1 = −28.129), ends
/// between 22 800 m and 22 775 m where the elevator's windward shock detaches, and at 22 600 m
/// there is a rigid trim but no flexible trim.
///
/// 22 984 m: `trim` gives the point continued down from 24 km (`newton_trim` in ~20 m steps, to
/// 1e-9). MODEL.md prints h to the metre but the trim to 5 digits, and on this steep part of the
/// branch ∂φ/∂h = −2.5e-4 per metre, so the printed h fixes φ only to ±1.3e-4. Asserted: some h
/// within the metre's rounding, [22 983.5, 22 984.5] m (scanned in 5 mm steps), reproduces all
/// four printed values to half a unit of their last digit. (Here that is h = 22 984.215-22 984.230
/// m; at 22 984.000 m the trim is α −0.051528, φ 0.650930, δe 0.964575, η1 −28.1311.)
///
/// The end, with `newton_trim` from `trim`'s point at 22 800 m (the same branch) in 1 m steps,
/// then bisected to 1 cm: the branch ends where the windward elevator deflection α + δe,eff
/// reaches θ_max(M∞) (within 1e-6 rad at the last trim), MODEL.md's cause. Near θ_max the
/// elevator pressure varies like the square root of the remaining margin, so the branch meets the
/// limit tangentially, in a fold: the margin falls quadratically (1.4e-4 rad at 22 796 m, 3.9e-6
/// rad at 22 776 m; its square root is linear in h, asserted to 1 %), and the fold is where that
/// line reaches 0. **Deviation from MODEL.md:** here the end is between 22 775 m and 22 770 m
/// (fold at 22 772.1 m; Newton converges down to 22 773.05 m), not above 22 775 m: at 22 775 m a
/// trim exists (max |r_s| ≤ 1e-12, 2.1e-6 rad from detachment; asserted). The rounding of the
/// printed inputs cannot explain 2 m: MODEL.md's own values at 22 984 m put its branch 0.22 m
/// from this one. A continuation with a coarser step fails a few metres above such a fold, which
/// would explain MODEL.md's bracket and its δ = 0.76604 rad (above θ_max = 0.765881 rad, so the
/// value of a failed iterate, not of the end). `trim` itself reports "no trim" from 22 780 m down
/// (its continuation in the coupling leaves the domain near the fold, as (S-10.1) allows a direct
/// solve to do), so it is not asserted between 22 790 m and the end. Below the end, at 22 770,
/// 22 600 and 22 000 m, `trim` reports "no trim" with the cause, and the rigid trims exist.
#[test]
fn no_flexible_trim_is_reported() {
    let ma = 8.2147;
    let p = Params { x_cg: -16.109, m: 2011.0, I_yy: 486297.0, ..Params::default() };
    let flex = Vehicle::new(p.clone()).unwrap();
    let rigid = Vehicle::new(Params { modes: 0, ..p }).unwrap();
    // θ_max(M∞) − (α + δe,eff) at a trim (S-3.3, S-6.17).
    let margin = |z: &[f64], h: f64| {
        let mut x = State::zeros();
        (x[0], x[1], x[3], x[4]) = (ma * waverider::model::atmosphere::us76(h).unwrap().a, z[0], h, z[0]);
        (x[5], x[7], x[9]) = (z[3], z[4], z[5]);
        let (_, i) = flex.evaluate(&x, &Input::new(z[1], z[2])).unwrap();
        waverider::model::gas::theta_max(i.M_inf) - (z[0] + i.de_eff)
    };

    // 22 984 m.
    let t24 = trim(&flex, ma, 24000.0).unwrap();
    let t = trim(&flex, ma, 22984.0).unwrap();
    assert!(t.residual_max <= 1e-10);
    let z = continue_trim(&flex, (ma, 24000.0), (ma, 22984.0), &z_of(&t24, 3), 51).unwrap();
    assert_same_trim(&z_of(&t, 3), &z, "22 984 m");
    let printed = [(-0.05152, 5e-6), (0.65087, 5e-6), (0.96454, 5e-6), (-28.129, 5e-4)];
    let matches = |z: &[f64]| printed.iter().enumerate().all(|(i, (want, half))| (z[i] - want).abs() <= *half);
    let mut z_scan = newton_trim(&flex, ma, 22983.5, &z).unwrap();
    let mut hits = Vec::new();
    for k in 0..=200 {
        let h = 22983.5 + 0.005 * k as f64;
        z_scan = newton_trim(&flex, ma, h, &z_scan).unwrap();
        if matches(&z_scan) {
            hits.push(h);
        }
    }
    assert!(!hits.is_empty(), "no h in [22983.5, 22984.5] m reproduces MODEL.md's values; at 22984 m: {z:?}");
    eprintln!("MODEL.md's 22 984 m values reproduced at h = {:.3}..{:.3} m", hits[0], hits[hits.len() - 1]);

    // 22 800 m, on the same branch.
    let t800 = trim(&flex, ma, 22800.0).unwrap();
    assert!(t800.residual_max <= 1e-10);
    let z800 = continue_trim(&flex, (ma, 22984.0), (ma, 22800.0), &z, 8).unwrap();
    assert_same_trim(&z_of(&t800, 3), &z800, "22 800 m");

    // The end: 1 m steps, then bisection.
    let (mut h_ok, mut z_ok) = (22800.0, z800);
    let mut path = Vec::new();
    while let Ok(zn) = newton_trim(&flex, ma, h_ok - 1.0, &z_ok) {
        (h_ok, z_ok) = (h_ok - 1.0, zn);
        path.push((h_ok, margin(&z_ok, h_ok)));
        assert!(path.last().unwrap().1 > 0.0);
    }
    assert!(h_ok <= 22775.0, "the branch ends at {h_ok} m, above 22 775 m");
    let mut h_bad = h_ok - 1.0;
    while h_ok - h_bad > 0.01 {
        let h = 0.5 * (h_ok + h_bad);
        match newton_trim(&flex, ma, h, &z_ok) {
            Ok(zn) => (h_ok, z_ok) = (h, zn),
            Err(_) => h_bad = h,
        }
    }
    let m = margin(&z_ok, h_ok);
    assert!(m > 0.0 && m <= 1e-6, "at the last trim ({h_ok} m) the elevator is {m:e} rad from detachment");
    // The fold: √margin is linear in h (to 1 % over the last 20 m); where it vanishes is the end.
    let at = |h: f64| path.iter().find(|p| p.0 == h).unwrap().1.sqrt();
    let slope = (at(22780.0) - at(22776.0)) / 4.0;
    assert!(((at(22796.0) - at(22780.0)) / 16.0 / slope - 1.0).abs() <= 0.01, "not a fold");
    let h_end = 22776.0 - at(22776.0) / slope;
    eprintln!(
        "at 22 775 m, {:.2e} rad from detachment; Newton converges down to {h_ok:.2} m ({m:.1e} rad); \
         fold at {h_end:.2} m",
        path.iter().find(|p| p.0 == 22775.0).unwrap().1
    );
    assert!(h_end > 22770.0 && h_end < h_ok, "the branch ends at {h_end} m");

    // Below the end.
    for h in [22770.0, 22600.0, 22000.0] {
        assert!(trim(&rigid, ma, h).is_ok(), "rigid trim at {h} m");
        let msg = trim(&flex, ma, h).unwrap_err().to_string();
        assert!(msg.contains("no trim") && msg.contains("elevator windward shock detaches"), "{h} m: {msg}");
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
