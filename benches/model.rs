//! Criterion benchmarks (issue 2 targets): rhs rigid and flexible (and its exact tangent), the
//! two linearizations, trim rigid and flexible, LQR
//! design, the LQI design and the default gain schedule (issue 11), the 30 s flexible closed loop
//! at h = 5 ms, and one campaign run from a Mach 7.8 start (issue 27). `make bench` or `cargo
//! bench --bench model`.

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use std::time::Duration;
use waverider::analysis::{Weights, design, linearize, linearize_exact, trim};
use waverider::model::{Params, Vehicle};
use waverider::sim::{Scenario, SimConfig, simulate};

fn benches(c: &mut Criterion) {
    let rigid = Vehicle::new(Params::rigid()).unwrap();
    let flex = Vehicle::new(Params::default()).unwrap();
    let tr = trim(&rigid, 8.0, 26000.0).unwrap();
    let tf = trim(&flex, 8.0, 26000.0).unwrap();
    // Off-trim points (non-zero modal rates), so no subnormal numbers appear.
    let mut xr = tr.x;
    xr[1] += 0.01;
    let mut xf = tf.x;
    xf[1] += 0.01;
    xf[6] = 0.3;
    c.bench_function("rhs_rigid", |b| b.iter(|| rigid.rhs(black_box(&xr), black_box(&tr.u)).unwrap()));
    c.bench_function("rhs_flexible", |b| b.iter(|| flex.rhs(black_box(&xf), black_box(&tf.u)).unwrap()));
    let (dx, du) = (waverider::model::State::from_element(1e-3), waverider::model::Input::new(1e-3, 1e-3));
    c.bench_function("rhs_tangent_flexible", |b| {
        b.iter(|| flex.rhs_tangent(black_box(&xf), black_box(&tf.u), black_box(&dx), &du).unwrap())
    });
    c.bench_function("linearize_s10_2_flexible", |b| b.iter(|| linearize(&flex, black_box(&tf.x), &tf.u).unwrap()));
    c.bench_function("linearize_exact_flexible", |b| {
        b.iter(|| linearize_exact(&flex, black_box(&tf.x), &tf.u).unwrap())
    });
    c.bench_function("trim_rigid", |b| b.iter(|| trim(black_box(&rigid), 8.0, 26000.0).unwrap()));
    c.bench_function("trim_flexible", |b| b.iter(|| trim(black_box(&flex), 8.0, 26000.0).unwrap()));
    c.bench_function("lqr_design_rigid", |b| {
        b.iter(|| design(black_box(&rigid), 8.0, 26000.0, &Weights::default()).unwrap())
    });
    c.bench_function("lqr_design_flexible", |b| {
        b.iter(|| design(black_box(&flex), 8.0, 26000.0, &Weights::default()).unwrap())
    });
    // Issue 11: the gain schedule of the default grid (35 points, each trim + linearization +
    // 13-state LQI), as the scheduled controller designs it at initialization.
    let (gm, gh) = waverider::analysis::schedule::default_grid();
    let mut g = c.benchmark_group("schedule");
    g.sample_size(20);
    g.bench_function("schedule_design_default_grid", |b| {
        b.iter(|| {
            waverider::analysis::Schedule::design(
                black_box(&flex),
                &gm,
                &gh,
                &Weights::default(),
                &waverider::analysis::IntegralWeights::default(),
                &waverider::sim::tracking::OUTPUT_LIMITS,
            )
            .unwrap()
        })
    });
    g.bench_function("lqi_design_flexible", |b| {
        b.iter(|| {
            waverider::analysis::design_lqi(
                black_box(&flex),
                8.0,
                26000.0,
                &Weights::default(),
                &waverider::analysis::IntegralWeights::default(),
            )
            .unwrap()
        })
    });
    g.finish();
    // Issue 11: the flexible envelope over Ma 6-10 step 0.1 x 20-34 km step 200 m (2911 points,
    // of which the number printed below have a trim and get linearization, modes and the thrust
    // margin; the others below a branch end take its cause), without and with the LQR design.
    let em = waverider::analysis::schedule::grid_range(6.0, 10.0, 0.1).unwrap();
    let eh = waverider::analysis::schedule::grid_range(20000.0, 34000.0, 200.0).unwrap();
    let opt = waverider::analysis::envelope::Options {
        limits: waverider::sim::tracking::OUTPUT_LIMITS,
        lqr: false,
        weights: Weights::default(),
    };
    let map = waverider::analysis::envelope::envelope(&Params::default(), &em, &eh, &opt).unwrap();
    let trimmed = map.points.iter().filter(|p| p.trim).count();
    eprintln!("envelope benchmark grid: {} points, {trimmed} with a trim", map.points.len());
    let mut g = c.benchmark_group("envelope");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("envelope_flexible_2911_points", |b| {
        b.iter(|| waverider::analysis::envelope::envelope(black_box(&Params::default()), &em, &eh, &opt).unwrap())
    });
    let with_lqr = waverider::analysis::envelope::Options { lqr: true, ..opt };
    g.bench_function("envelope_flexible_2911_points_with_lqr", |b| {
        b.iter(|| waverider::analysis::envelope::envelope(black_box(&Params::default()), &em, &eh, &with_lqr).unwrap())
    });
    g.finish();
    // The nominal scenario (sim::scenario), set up once; the loop alone is timed.
    let s = Scenario::nominal(true, Some(true)).setup().unwrap();
    let cfg = SimConfig::default();
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.bench_function("flexible_flexible_30s_h5ms", |b| {
        b.iter(|| simulate(&s.plant, &s.trim.x, &s.trim.u, black_box(&s.x0), &s.controller, &cfg))
    });
    // Issue 27: one campaign run as the native engine flies it (sim::campaign::fly: the plant's
    // trim, the integrator's set-up and the 30 s loop with LqrFlexible designed at Ma 8, 26 km)
    // from a Mach 7.8 start, the default spec's lower end, where the flight leaves the plant's
    // start trim and the integrator takes about 13 right-hand sides per 5 ms interval (7.3 at
    // the design point).
    let lqr = match &s.controller {
        waverider::sim::Controller::Lqr(l) => l.clone(),
        _ => unreachable!("the nominal scenario has an LQR"),
    };
    let campaign_ctrl = waverider::sim::campaign::CampaignController::Lqr(lqr);
    let flight = waverider::sim::campaign::Flight {
        params: Params::default(),
        mach0: 7.8,
        h0: 26000.0,
        perturbation: waverider::sim::start::NOMINAL_PERTURBATION,
        duration: 30.0,
        step: 0.005,
    };
    g.bench_function("campaign_fly_flexible_30s_mach7_8", |b| {
        b.iter(|| waverider::sim::campaign::fly(black_box(&flight), &campaign_ctrl, None).unwrap())
    });
    g.finish();
}

criterion_group!(model, benches);
criterion_main!(model);
