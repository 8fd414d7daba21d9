//! The plant integrator (src/sim/integrator.rs): the modal integrating factor against plain
//! Dormand-Prince, an independent method, on single intervals of awkward lengths.

use waverider::analysis::trim;
use waverider::model::{Input, Params, State, Vehicle};
use waverider::sim::{Dopri5, IntegratorSettings, STATE_SCALE};

fn setup() -> (Vehicle, State, Input) {
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    (veh, t.x, t.u)
}

fn scaled_diff(a: &State, b: &State) -> f64 {
    (0..11).map(|i| (a[i] - b[i]).abs() / STATE_SCALE[i]).fold(0.0, f64::max)
}

/// Intervals of lengths that are not powers of two (the h/2^k grid must end exactly at h),
/// from a perturbed state with an input off the trim (open loop, so at most 0.3 s before the
/// unstable short period leaves the domain): the split method agrees with plain
/// Dormand-Prince at tolerance 1e-13 to its own tolerance's accuracy.
#[test]
fn split_matches_plain_reference() {
    let (veh, xt, ut) = setup();
    let mut x0 = xt;
    x0[0] += 10.0;
    x0[1] += 0.01;
    x0[6] += 0.5;
    let u = Input::new(ut[0] + 0.01, ut[1] - 0.005);
    for h in [0.0037, 0.005, 0.0123, 0.1, 0.3] {
        let mut reference = x0;
        Dopri5::new(IntegratorSettings { tolerance: 1e-13, modal_split: false, ..Default::default() })
            .integrate(&veh, &mut reference, &u, h)
            .unwrap();
        for tol in [1e-8, 1e-10] {
            let mut x = x0;
            let mut integ = Dopri5::new(IntegratorSettings { tolerance: tol, ..Default::default() })
                .with_modal_split(&veh, &xt, &ut)
                .unwrap();
            integ.integrate(&veh, &mut x, &u, h).unwrap();
            let d = scaled_diff(&x, &reference);
            // Local errors at the tolerance accumulate over the sub-steps of the longer intervals.
            let bound = tol * (1.0 + 100.0 * h);
            assert!(d <= bound, "h = {h}, tol = {tol}: {d:e} > {bound:e}");
        }
    }
}

/// Near the reference the forcing is second order in the deviation, so one 5 ms step per
/// interval suffices: 1 + 6 evaluations (the new input's first stage and one Dormand-Prince step);
/// plain Dormand-Prince needs more for the 97.8 rad/s mode at the same tolerance.
#[test]
fn near_trim_one_step_per_interval() {
    let (veh, xt, ut) = setup();
    let mut x = xt;
    x[0] += 1e-3;
    let mut split = Dopri5::new(IntegratorSettings::default()).with_modal_split(&veh, &xt, &ut).unwrap();
    let mut plain = Dopri5::new(IntegratorSettings { modal_split: false, ..Default::default() });
    let mut xp = x;
    for _ in 0..20 {
        split.integrate(&veh, &mut x, &ut, 0.005).unwrap();
        plain.integrate(&veh, &mut xp, &ut, 0.005).unwrap();
    }
    assert_eq!(split.evaluations, 20 * 7);
    assert!(plain.evaluations > split.evaluations, "{} vs {}", plain.evaluations, split.evaluations);
    assert!(scaled_diff(&x, &xp) <= 1e-8, "{:e}", scaled_diff(&x, &xp));
}

/// Without modes, or with `modal_split: false`, nothing is split: the result is plain
/// Dormand-Prince bit for bit.
#[test]
fn rigid_and_switched_off_are_plain() {
    let veh = Vehicle::new(Params::rigid()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    let mut x0 = t.x;
    x0[1] += 0.01;
    let (mut a, mut b) = (x0, x0);
    Dopri5::new(IntegratorSettings::default())
        .with_modal_split(&veh, &t.x, &t.u)
        .unwrap()
        .integrate(&veh, &mut a, &t.u, 0.005)
        .unwrap();
    Dopri5::new(IntegratorSettings { modal_split: false, ..Default::default() })
        .integrate(&veh, &mut b, &t.u, 0.005)
        .unwrap();
    assert_eq!(a, b);
    let (veh, xt, ut) = setup();
    let (mut a, mut b) = (xt, xt);
    a[1] += 0.01;
    b[1] += 0.01;
    Dopri5::new(IntegratorSettings { modal_split: false, ..Default::default() })
        .with_modal_split(&veh, &xt, &ut)
        .unwrap()
        .integrate(&veh, &mut a, &ut, 0.005)
        .unwrap();
    Dopri5::new(IntegratorSettings { modal_split: false, ..Default::default() })
        .integrate(&veh, &mut b, &ut, 0.005)
        .unwrap();
    assert_eq!(a, b);
}

/// More distinct communication steps than `MAX_STEP_SIZES` drop the split (each new step size
/// costs its exponentials); the run continues with plain Dormand-Prince, still accurate.
#[test]
fn many_distinct_steps_drop_the_split() {
    let (veh, xt, ut) = setup();
    let mut integ = Dopri5::new(IntegratorSettings::default()).with_modal_split(&veh, &xt, &ut).unwrap();
    let mut plain = Dopri5::new(IntegratorSettings { tolerance: 1e-12, modal_split: false, ..Default::default() });
    let (mut x, mut xr) = (xt, xt);
    x[0] += 1.0;
    xr[0] += 1.0;
    for k in 0..=waverider::sim::integrator::MAX_STEP_SIZES + 2 {
        assert_eq!(integ.modal_split_active(), k <= waverider::sim::integrator::MAX_STEP_SIZES, "step {k}");
        let h = 0.005 * (1.0 + 0.01 * k as f64);
        integ.integrate(&veh, &mut x, &ut, h).unwrap();
        plain.integrate(&veh, &mut xr, &ut, h).unwrap();
    }
    assert!(!integ.modal_split_active());
    assert!(scaled_diff(&x, &xr) <= 1e-8, "{:e}", scaled_diff(&x, &xr));
}
