//! Integrator accuracy against a tight-tolerance reference (docs/model.md "Integrator accuracy").
//! `cargo run --release --example accuracy`
use std::time::Instant;
use waverider::sim::scenario::Setup;
use waverider::sim::{Controller, IntegratorSettings, Ordering, STATE_SCALE, Scenario, SimConfig, simulate};

fn main() {
    for tol in [1e-8, 1e-9, 1e-10] {
        let (worst, evals) = per_step(tol);
        println!(
            "per-step (5 ms DoStep, flexible closed loop, 30 s): tol {tol:e}: max |x - x_ref|/s = {worst:.2e}, {evals:.1} rhs per step"
        );
    }
    for (fp, fc) in [(false, false), (true, true), (true, false)] {
        let Setup { plant, trim: t, controller: ctrl, x0 } = Scenario::nominal(fp, Some(fc)).setup().unwrap();
        let reference = simulate(
            &plant,
            &t.x,
            &t.u,
            &x0,
            &ctrl,
            &SimConfig {
                // The reference is plain Dormand-Prince (no modal integrating factor): independent
                // of the method under test.
                integrator: IntegratorSettings { tolerance: 1e-14, modal_split: false, ..Default::default() },
                ..Default::default()
            },
        );
        for tol in [1e-8, 1e-9, 1e-10, 1e-11, 1e-12] {
            let cfg = SimConfig {
                step: 0.005,
                ordering: Ordering::GaussSeidel,
                integrator: IntegratorSettings { tolerance: tol, ..Default::default() },
                ..Default::default()
            };
            let t0 = Instant::now();
            let r = simulate(&plant, &t.x, &t.u, &x0, &ctrl, &cfg);
            let el = t0.elapsed();
            let mut dmax: f64 = 0.0;
            for (a, b) in r.states.iter().zip(&reference.states) {
                for i in 0..plant.n_states() {
                    dmax = dmax.max((a[i] - b[i]).abs() / STATE_SCALE[i]);
                }
            }
            println!(
                "plant flex={fp} ctrl flex={fc} tol {tol:e}: max |x - x_ref|/s = {dmax:.2e}, {} rhs, {:.1} ms, verdict {} {:?}",
                r.rhs_evaluations,
                el.as_secs_f64() * 1e3,
                r.verdict.as_str(),
                r.reason
            );
        }
    }
}

/// Per-step accuracy of the plant's 5 ms DoStep along the flexible closed loop: each step of the
/// run at tolerance `tol` against a tolerance-1e-14 integration from the same start and input.
#[allow(dead_code)]
pub fn per_step(tol: f64) -> (f64, f64) {
    use waverider::sim::Dopri5;
    let Setup { plant, trim: t, controller, x0: mut x } = Scenario::nominal(true, Some(true)).setup().unwrap();
    let Controller::Lqr(lqr) = controller else { unreachable!("an LQR scenario") };
    // The plant FMU's integrator: the modal integrating factor from the trim, following the flight.
    let mut integ = Dopri5::new(IntegratorSettings { tolerance: tol, ..Default::default() })
        .with_modal_split(&plant, &t.x, &t.u)
        .unwrap();
    let mut worst: f64 = 0.0;
    let evals0 = integ.evaluations;
    for _ in 0..6000 {
        let u = lqr.control(&x);
        let mut reference = x;
        let mut fine = Dopri5::new(IntegratorSettings { tolerance: 1e-14, modal_split: false, ..Default::default() });
        fine.integrate(&plant, &mut reference, &u, 0.005).unwrap();
        integ.integrate(&plant, &mut x, &u, 0.005).unwrap();
        for i in 0..11 {
            worst = worst.max((x[i] - reference[i]).abs() / STATE_SCALE[i]);
        }
    }
    (worst, (integ.evaluations - evals0) as f64 / 6000.0)
}
