//! What a new communication step size costs the plant integrator (docs/model.md "Integrator accuracy",
//! variable communication steps): one 5 ms interval near the trim with the exponentials of its
//! h/2^k levels cached, against the same interval with a step size never seen before (its
//! exponentials computed first). `cargo run --release --example step_size_cost`
use std::time::Instant;
use waverider::analysis::trim;
use waverider::model::{Params, Vehicle};
use waverider::sim::{Dopri5, IntegratorSettings};

fn main() {
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    let mut x0 = t.x;
    x0[0] += 1.0;
    let n = 2000;
    let split = || Dopri5::new(IntegratorSettings::default()).with_modal_split(&veh, &t.x, &t.u).unwrap();
    // Cached: the same h every time.
    let mut integ = split();
    let mut x = x0;
    integ.integrate(&veh, &mut x, &t.u, 0.005).unwrap();
    let t0 = Instant::now();
    for _ in 0..n {
        x = x0;
        integ.integrate(&veh, &mut x, &t.u, 0.005).unwrap();
    }
    let cached = t0.elapsed().as_secs_f64() / n as f64;
    // New: a fresh integrator (empty cache) per interval, each with its own h.
    let t0 = Instant::now();
    for k in 0..n {
        let mut integ = split();
        x = x0;
        integ.integrate(&veh, &mut x, &t.u, 0.005 * (1.0 + 1e-6 * k as f64)).unwrap();
    }
    let fresh = t0.elapsed().as_secs_f64() / n as f64;
    // The split's setup alone (the exact Jacobian and B: 13 dual passes, and L⁻¹).
    let t0 = Instant::now();
    for _ in 0..n {
        std::hint::black_box(split());
    }
    let setup = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "one 5 ms interval: cached exponentials {:.1} us; new step size {:.1} us, of which the split's setup {:.1} us, so the exponentials cost {:.1} us",
        cached * 1e6,
        fresh * 1e6,
        setup * 1e6,
        (fresh - setup - cached) * 1e6
    );
}
