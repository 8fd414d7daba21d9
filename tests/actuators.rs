//! The actuators (issue 26): the 11 + 3 linear model against central differences of the nonlinear
//! composite (the plant's right-hand side driven by the actuators' output, the actuators' own), and
//! the native loop without actuators untouched by their code path.

use nalgebra::DMatrix;
use waverider::analysis::actuated::linear_model;
use waverider::analysis::{linearize_exact, trim};
use waverider::model::actuators::Actuators;
use waverider::model::{Params, State, Vehicle};
use waverider::sim::{Ordering, Scenario, SimConfig, simulate};

/// ẋ of the composite at (x, z) with the command `cmd`.
fn composite(veh: &Vehicle, act: &Actuators, xz: &[f64], cmd: &[f64; 2]) -> Vec<f64> {
    let x = State::from_column_slice(&xz[..11]);
    let z = [xz[11], xz[12], xz[13]];
    let u = act.output(&z);
    let f = veh.rhs(&x, &u).unwrap();
    let g = act.rhs(&z, &nalgebra::Vector2::new(cmd[0], cmd[1]));
    f.iter().copied().chain(g).collect()
}

#[test]
fn linear_model_equals_central_differences_of_the_composite() {
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    let act = Actuators { servo_omega: 35.0, servo_zeta: 0.8, valve_tau: 0.07, ..Actuators::default() };
    let (a_p, b_p) = linearize_exact(&veh, &t.x, &t.u).unwrap();
    let (a, b) = linear_model(&a_p, &b_p, &act);
    let z0 = act.rest(&t.u);
    let xz: Vec<f64> = t.x.iter().copied().chain(z0).collect();
    let cmd = [t.u[0], t.u[1]];
    assert!(composite(&veh, &act, &xz, &cmd).iter().all(|v| v.abs() < 1e-9), "trim with the actuators at rest");
    let mut fd = DMatrix::zeros(14, 16);
    for j in 0..16 {
        let h = 1e-6 * if j < 14 { xz[j].abs().max(1e-2) } else { cmd[j - 14].abs().max(1e-2) };
        let (mut cp, mut cm) = (cmd, cmd);
        let (mut xp, mut xm) = (xz.clone(), xz.clone());
        if j < 14 {
            xp[j] += h;
            xm[j] -= h;
        } else {
            cp[j - 14] += h;
            cm[j - 14] -= h;
        }
        let (fp, fm) = (composite(&veh, &act, &xp, &cp), composite(&veh, &act, &xm, &cm));
        for i in 0..14 {
            fd[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    for i in 0..14 {
        for j in 0..16 {
            let exact = if j < 14 { a[(i, j)] } else { b[(i, j - 14)] };
            let scale = fd.row(i).amax().max(1e-12);
            assert!((fd[(i, j)] - exact).abs() <= 1e-5 * scale, "({i}, {j}): {} vs {exact}", fd[(i, j)]);
        }
    }
}

/// With `actuators: Some` at (nearly) ideal values and no delay, the loop stays within the
/// actuators' small lag of the loop without them. With `actuators: None` after an actuated run,
/// the scenario's result is bit for bit a fresh `simulate()` at the default settings: the
/// actuated run leaves no state behind. (That the loop without actuators is the loop of before
/// the actuators existed is the snapshot's job: tools/snapshot.py's simulate fingerprints, with
/// `simulate_jacobi_zero` for the one output issue 26 changed on purpose.)
#[test]
fn ideal_actuators_approach_the_loop_without_them() {
    let s = Scenario::nominal(true, Some(true));
    let setup = s.setup().unwrap();
    let cfg = SimConfig { duration: 5.0, ..SimConfig::default() };
    let fast = Actuators { servo_omega: 5000.0, servo_rate_limit: 1000.0, valve_tau: 1e-4, ..Actuators::default() };
    let (_, act) = s.run(&SimConfig { actuators: Some(fast), ..cfg }).unwrap();
    let (_, plain) = s.run(&SimConfig { actuators: None, ..cfg }).unwrap();
    for ordering in [Ordering::GaussSeidel, Ordering::Jacobi] {
        let base = SimConfig { duration: 5.0, ordering, ..SimConfig::default() };
        let direct = simulate(&setup.plant, &setup.trim.x, &setup.trim.u, &setup.x0, &setup.controller, &base);
        let (_, off) = s.run(&SimConfig { actuators: None, ..base }).unwrap();
        assert_eq!(off, direct, "{ordering:?}: the loop with the actuators off is not the default loop");
        if ordering == Ordering::GaussSeidel {
            assert_eq!(plain, direct);
        }
    }
    assert_eq!(act.verdict, plain.verdict);
    let e = plain.states.iter().zip(&act.states).map(|(a, b)| ((a[1] - b[1]) / 0.01).abs()).fold(0.0, f64::max);
    assert!(e > 0.0 && e < 0.05, "alpha differs by {e} of its scale");
}
