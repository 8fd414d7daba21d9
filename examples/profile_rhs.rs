//! Micro-timing of the right-hand side's pieces (development aid for the benchmark issue), and a
//! campaign-like workload for profiling (issue 27).
//!
//! `cargo run --release --example profile_rhs`: the pieces.
//! `... -- campaign [ROUNDS]`: LqrFlexible (designed at Ma 8, 26 km) regulating flexible plants
//! whose start Mach number, mass, inertia and CG are spread over the default spec's ranges (a
//! fixed grid, not the spec's draw), 30 s at 5 ms, through `sim::campaign::fly`, ROUNDS times the
//! ten flights; prints the time per flight and a checksum of the verdicts (bit-sensitive), for
//! `perf record` and before/after comparisons.
//! `... -- evals`: right-hand sides per 5 ms interval of that loop (nominal plant) from starts at
//! Ma 7.8 .. 8.2, and the time of one right-hand side, with the modal split following the flight
//! (the default) and held at the start trim.
//! `... -- options`: the same counts, the split held, with the options that were weighed against
//! following the flight (the split held at the design condition, looser tolerances;
//! docs/performance.md).
use std::hint::black_box;
use std::time::Instant;
use waverider::analysis::{Weights, design};
use waverider::model::gas::{self, Flow};
use waverider::model::{Input, Params, State, Surface, Vehicle, atmosphere};
use waverider::sim::campaign::{CampaignController, Flight, fly};

fn time<F: FnMut() -> f64>(name: &str, n: usize, mut f: F) {
    let t = Instant::now();
    let mut s = 0.0;
    for _ in 0..n {
        s += f();
    }
    println!("{name:28} {:8.1} ns  ({s:.3e})", t.elapsed().as_nanos() as f64 / n as f64);
}

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("campaign") => campaign(std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or(1)),
        Some("evals") => evals(),
        Some("options") => options(),
        Some(other) => eprintln!("unknown mode {other}: none, campaign [ROUNDS], evals or options"),
        None => pieces(),
    }
}

fn pieces() {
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

fn evals() {
    {
        let v = Vehicle::new(Params::default()).unwrap();
        let lqr = design(&v, 8.0, 26000.0, &Weights::default()).unwrap();
        for follow in [true, false] {
            println!(
                "the modal split {}:",
                if follow { "following the flight (the default)" } else { "held at the start trim" }
            );
            for mach0 in [7.8, 7.9, 8.0, 8.1, 8.2] {
                let (e, t) = evaluations_with(mach0, &lqr, None, 1e-8, follow).unwrap();
                println!(
                    "mach0 {mach0}: {e:.2} right-hand sides per 5 ms interval, {:.0} ns a right-hand side",
                    t * 1e9
                );
            }
        }
    }
}

fn options() {
    {
        let v = Vehicle::new(Params::default()).unwrap();
        let lqr = design(&v, 8.0, 26000.0, &Weights::default()).unwrap();
        for mach0 in [7.8, 8.2] {
            for (r, tol) in [(None, 1e-8), (Some(8.0), 1e-8), (None, 2e-8), (None, 5e-8)] {
                let (e, _) = evaluations_with(mach0, &lqr, r, tol, false).unwrap();
                println!("mach0 {mach0}, reference {r:?}, tolerance {tol:e}: {e:.2} right-hand sides per interval");
            }
        }
    }
}

fn campaign(rounds: usize) {
    let v = Vehicle::new(Params::default()).unwrap();
    let ctrl = CampaignController::Lqr(Box::new(design(&v, 8.0, 26000.0, &Weights::default()).unwrap()));
    let mut flights = Vec::new();
    for i in 0..10 {
        let f = i as f64 / 9.0;
        let params = Params {
            m: 2000.0 + 60.0 * (f - 0.5),
            I_yy: 5.0e5 * (1.0 + 0.05 * (0.5 - f)),
            x_cg: -17.3 + f,
            ..Params::default()
        };
        flights.push(Flight {
            params,
            mach0: 7.8 + 0.4 * ((i * 7) % 10) as f64 / 9.0,
            h0: 26000.0,
            perturbation: [10.0, 0.01, 0.0, 0.0, 0.0],
            duration: 30.0,
            step: 0.005,
        });
    }
    let t0 = Instant::now();
    let mut sum = 0.0;
    let mut n = 0;
    for _ in 0..rounds {
        for fl in &flights {
            let o = fly(fl, &ctrl, None).unwrap();
            sum += o.judgement.e_final + o.judgement.peak_alpha_error + o.judgement.rows as f64;
            n += 1;
        }
    }
    let dt = t0.elapsed().as_secs_f64();
    println!("{n} flights in {dt:.3} s: {:.1} ms a flight (checksum {sum:?})", 1e3 * dt / n as f64);
}

/// The right-hand sides per 5 ms interval of the nominal loop from `mach0` (the campaign's loop
/// without the verdict) and the time of one right-hand side at the start state, with the modal
/// split's reference at `reference` (mach, or None: the plant's start trim), the tolerance `tol`
/// and the split following the flight or not; prints the re-linearizations and (off the default)
/// the final state.
fn evaluations_with(
    mach0: f64,
    ctrl: &waverider::analysis::Lqr,
    reference: Option<f64>,
    tol: f64,
    follow: bool,
) -> Option<(f64, f64)> {
    use waverider::model::Input;
    use waverider::sim::integrator::{Dopri5, IntegratorSettings};
    let plant = Vehicle::new(Params::default()).unwrap();
    let (mut x, trim) =
        waverider::sim::start::start_state(&plant, mach0, 26000.0, true, &[10.0, 0.01, 0.0, 0.0, 0.0]).unwrap();
    let trim = trim.unwrap();
    let settings = IntegratorSettings { tolerance: tol, follow, ..IntegratorSettings::default() };
    let mut integ = match reference {
        None => Dopri5::for_plant(settings, &plant, &trim.x, &trim.u),
        Some(m) => {
            let r = waverider::analysis::trim(&plant, m, 26000.0).unwrap();
            Dopri5::for_plant(settings, &plant, &r.x, &r.u)
        }
    };
    let u0 = ctrl.control(&x);
    let n = 200_000;
    let t0 = Instant::now();
    let mut s = 0.0;
    for _ in 0..n {
        s += plant.outputs(std::hint::black_box(&x), &u0).unwrap().0[0];
    }
    let per_rhs = t0.elapsed().as_secs_f64() / n as f64;
    std::hint::black_box(s);
    let l = waverider::sim::tracking::OUTPUT_LIMITS;
    let mut relinearized = 0;
    for _ in 0..6000 {
        let u = ctrl.control(&x);
        let u = Input::new(u[0].clamp(l[0], l[1]), u[1].clamp(l[2], l[3]));
        let before = integ.split_reference();
        integ.integrate(&plant, &mut x, &u, 0.005).unwrap();
        relinearized += usize::from(integ.split_reference() != before);
    }
    println!("  {relinearized} re-linearizations of the modal split");
    if reference.is_some() || tol != 1e-8 || !follow {
        println!("  x(30 s) = {:?}", x.as_slice());
    }
    Some((integ.evaluations as f64 / 6000.0, per_rhs))
}
