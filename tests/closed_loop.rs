//! MODEL.md §13 "Sampled-data closed loop (S-10.5), nonlinear, 30 s": the whole table, three
//! cases × h = 0.001, 0.005, 0.01 s × both orderings, at Ma 8 / 26 km.

use waverider::model::{ModelError, Params, Surface, Vehicle};
use waverider::sim::{Ordering, Scenario, SimConfig, SimResult, Verdict};

/// The nominal loop of MODEL.md (S-10.5), the library's `Scenario::nominal`: the plant from its
/// own trim + [Δv = 10 m/s, Δα = 0.01 rad], the LQR designed on the rigid or the flexible model
/// (each about its own trim), 30 s, the default integrator.
fn run(flex_plant: bool, flex_ctrl: bool, h: f64, ordering: Ordering) -> SimResult {
    let cfg = SimConfig { step: h, ordering, ..SimConfig::default() };
    Scenario::nominal(flex_plant, Some(flex_ctrl)).run(&cfg).unwrap().1
}

/// What MODEL.md §13 prints for one run.
enum Want {
    /// converged, e(30) as printed (3 significant digits).
    Converged(f64),
    /// diverged in the hold interval from t (printed to 1 ms), elevator windward shock detaches
    /// at (M∞, δ) as printed.
    Detached { t: f64, mach: f64, delta: f64 },
}

use Want::*;

/// (plant flexible, controller flexible, h, gauss_seidel, jacobi), MODEL.md §13.
const TABLE: [(bool, bool, f64, Want, Want); 9] = [
    (false, false, 0.001, Converged(0.00438), Converged(0.00438)),
    (false, false, 0.005, Converged(0.00438), Converged(0.00437)),
    (false, false, 0.01, Converged(0.00438), Converged(0.00437)),
    (
        true,
        false,
        0.001,
        Detached { t: 0.319, mach: 8.01, delta: 0.765 },
        Detached { t: 0.319, mach: 8.01, delta: 0.766 },
    ),
    (
        true,
        false,
        0.005,
        Detached { t: 0.320, mach: 8.01, delta: 0.774 },
        Detached { t: 0.320, mach: 8.01, delta: 0.775 },
    ),
    (
        true,
        false,
        0.01,
        Detached { t: 0.320, mach: 8.01, delta: 0.781 },
        Detached { t: 0.320, mach: 8.01, delta: 0.783 },
    ),
    (true, true, 0.001, Converged(0.0478), Converged(0.0479)),
    (true, true, 0.005, Converged(0.048), Converged(0.0483)),
    (true, true, 0.01, Converged(0.0481), Converged(0.0488)),
];

/// Half a unit in the last of 3 significant digits (MODEL.md prints e(30) with 3, "0.048" being
/// 0.0480): the integrator's error (2e-9 of the scale over 30 s, tests/integrator.rs) is far
/// below it, so the printed digits must be reproduced exactly.
fn half_unit_3_digits(v: f64) -> f64 {
    0.5 * 10f64.powf(v.abs().log10().floor() - 2.0)
}

#[test]
fn verdicts_match_model_md() {
    for (flex_plant, flex_ctrl, h, gs, jac) in &TABLE {
        for (ordering, want) in [(Ordering::GaussSeidel, gs), (Ordering::Jacobi, jac)] {
            let case = format!("flex plant {flex_plant}, flex K {flex_ctrl}, h = {h}, {ordering:?}");
            let r = run(*flex_plant, *flex_ctrl, *h, ordering);
            match *want {
                Converged(e30) => {
                    assert_eq!(r.verdict, Verdict::Converged, "{case}: {:?}", r.reason);
                    assert_eq!(*r.times.last().unwrap(), 30.0, "{case}");
                    let e = *r.errors.last().unwrap();
                    let tol = half_unit_3_digits(e30);
                    eprintln!("{case}: e(30) = {e:.6}");
                    assert!((e - e30).abs() <= tol, "{case}: e(30) = {e} vs MODEL.md {e30} (± {tol:e})");
                }
                Detached { t, mach, delta } => {
                    assert_eq!(r.verdict, Verdict::Diverged, "{case}");
                    // The interval start t_k = k h, printed to the millisecond: exact for these h.
                    let at = r.diverged_at.unwrap();
                    assert!((at - t).abs() <= 1e-9, "{case}: diverged at {at} vs MODEL.md {t}");
                    let why = r.reason.as_deref().unwrap();
                    assert!(why.contains("elevator windward shock detaches"), "{case}: {why}");
                    let Some(ModelError::DetachedShock { surface, mach: m, delta: d, delta_max }) = r.domain_error
                    else {
                        panic!("{case}: not a detached shock: {:?}", r.domain_error);
                    };
                    eprintln!("{case}: t = {at}, M = {m:.5}, delta = {d:.5}, max {delta_max:.5}");
                    // The new input u_k already puts the elevator past θ_max at x(t_k): the first
                    // evaluation of the interval fails, so δ is that of (x(t_k), u_k), which the
                    // integrator's error moves by far less than the printed digit.
                    let plant = Vehicle::new(Params::default()).unwrap();
                    let at_start = plant.rhs(r.states.last().unwrap(), r.inputs.last().unwrap());
                    assert_eq!(at_start.err(), r.domain_error.clone(), "{case}");
                    assert_eq!(surface, Surface::ElevatorWindward, "{case}");
                    assert!(d > delta_max, "{case}: {d} <= {delta_max}");
                    // M∞ printed to 3 significant digits: half a unit.
                    assert!((m - mach).abs() <= 5e-3, "{case}: M = {m} vs MODEL.md {mach}");
                    assert!((d - delta).abs() <= 5e-4, "{case}: delta = {d} vs MODEL.md {delta}");
                }
            }
        }
    }
}
