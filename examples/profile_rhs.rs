//! Micro-timing of the right-hand side's pieces (development aid for the benchmark issue).
//! `cargo run --release --example profile_rhs`
use std::hint::black_box;
use std::time::Instant;
use waverider::model::gas::{self, Flow};
use waverider::model::{Input, Params, State, Surface, Vehicle, atmosphere};

fn time<F: FnMut() -> f64>(name: &str, n: usize, mut f: F) {
    let t = Instant::now();
    let mut s = 0.0;
    for _ in 0..n {
        s += f();
    }
    println!("{name:28} {:8.1} ns  ({s:.3e})", t.elapsed().as_nanos() as f64 / n as f64);
}

fn main() {
    let n = 2_000_000;
    let free = Flow { mach: 8.0, p: 2188.0, t: 222.5 };
    time("us76", n, || atmosphere::us76(black_box(26000.0)).unwrap().p);
    time("shock_angle d=0.17", n, || {
        gas::shock_angle(black_box(8.0), black_box(0.17), Surface::LowerForebody).unwrap()
    });
    time("oblique_shock d=0.17", n, || {
        gas::oblique_shock(black_box(free), black_box(0.17), Surface::LowerForebody).unwrap().p
    });
    time("shock_angle d=0.5", n, || {
        gas::shock_angle(black_box(8.0), black_box(0.5), Surface::ElevatorWindward).unwrap()
    });
    time("expansion 0.5", n, || match gas::expansion(black_box(free), black_box(0.5)).unwrap() {
        gas::Expansion::Flow(f) => f.p,
        _ => 0.0,
    });
    time("expansion 0.003", n, || match gas::expansion(black_box(free), black_box(0.003)).unwrap() {
        gas::Expansion::Flow(f) => f.p,
        _ => 0.0,
    });
    time("nozzle", n, || gas::supersonic_area_mach(black_box(3.07), black_box(6.25), Surface::Nozzle, "x").unwrap());
    let veh = Vehicle::new(Params::default()).unwrap();
    let mut x = State::zeros();
    x.as_mut_slice().copy_from_slice(&[2392.45, 0.0064, 0.0, 26000.0, -0.0036, -11.06, 0.3, -0.29, 0.0, 0.75, 0.0]);
    let u = Input::new(0.2913, 0.5738);
    time("rhs flexible", n, || veh.rhs(black_box(&x), black_box(&u)).unwrap()[0]);
}
