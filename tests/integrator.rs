//! The plant integrator (src/sim/integrator.rs), modal split on (the default) and off, against an
//! independent reference that shares no code with it: the 8th-order Dormand-Prince method DOP853
//! of the `ode_solvers` crate (its own tableau, error norm and step control) at a tolerance of
//! 1e-13, applied to `Vehicle::rhs` alone. Checked on single intervals of awkward lengths and
//! along the whole 30 s flexible closed loop, at the accuracy that src/sim/integrator.rs and the
//! docs/model.md ("Integrator accuracy") state. The remaining tests compare the split with the plain
//! method of the same file (consistency, evaluation counts, the fallback), not with an
//! independent one.

use ode_solvers::dop_shared::OutputType;
use ode_solvers::{Dop853, System};
use waverider::analysis::trim;
use waverider::model::{Input, Params, State, Vehicle};
use waverider::sim::scenario::Setup;
use waverider::sim::{Controller, Dopri5, IntegratorSettings, STATE_SCALE, Scenario, SimConfig, simulate};

fn setup() -> (Vehicle, State, Input) {
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    (veh, t.x, t.u)
}

/// A perturbed state (Δv = 10 m/s, Δα = 0.01 rad, η̇1 = 0.5) with an input off the trim, for the
/// single-interval comparisons.
fn off_trim_start() -> (Vehicle, State, Input, State, Input) {
    let (veh, xt, ut) = setup();
    let mut x0 = xt;
    x0[0] += 10.0;
    x0[1] += 0.01;
    x0[6] += 0.5;
    let u = Input::new(ut[0] + 0.01, ut[1] - 0.005);
    (veh, xt, ut, x0, u)
}

fn scaled_diff(a: &State, b: &State) -> f64 {
    (0..11).map(|i| (a[i] - b[i]).abs() / STATE_SCALE[i]).fold(0.0, f64::max)
}

/// Consistency with the plain method of the same file (not an independent check: it shares the
/// tableau and the step code; `single_intervals_match_dop853` is the independent one). Intervals
/// of lengths that are not powers of two (the h/2^k grid must end exactly at h), from a perturbed
/// state with an input off the trim (open loop, so at most 0.3 s before the unstable short period
/// leaves the domain): the split method agrees with plain Dormand-Prince at tolerance 1e-13 to
/// its own tolerance's accuracy.
#[test]
fn split_matches_plain_reference() {
    let (veh, xt, ut, x0, u) = off_trim_start();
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

// ---- the independent reference: DOP853 of the ode_solvers crate --------------------------------

/// `Vehicle::rhs` with the input held, as an ode_solvers system in the scaled deviation
/// y = (x − x0)/s from the interval's start (s the per-state scale of MODEL.md (S-10.5)), so that
/// the crate's scalar tolerance is "of the scale", as the tolerance of the integrator under test
/// is, and the states' different magnitudes cost no precision.
struct HeldInput<'a> {
    veh: &'a Vehicle,
    u: Input,
    x0: State,
}

fn scale() -> State {
    State::from_column_slice(&STATE_SCALE)
}

impl System<f64, State> for HeldInput<'_> {
    fn system(&self, _t: f64, y: &State, dy: &mut State) {
        let x = self.x0 + y.component_mul(&scale());
        let f = self.veh.rhs(&x, &self.u).expect("the reference trajectory stays inside the model's domain");
        *dy = f.component_div(&scale());
    }
}

/// x(h) from x(0) = x0 with u held over [0, h]: DOP853 (ode_solvers' defaults: safety factor
/// 0.9, step factors 0.333..6) at rtol = atol = `tol` on the scaled deviation.
fn dop853(veh: &Vehicle, x0: &State, u: &Input, h: f64, tol: f64) -> State {
    let system = HeldInput { veh, u: *u, x0: *x0 };
    let (safety, beta, fac_min, fac_max, h_max, h0, n_max, n_stiff) = (0.9, 0.0, 0.333, 6.0, h, 0.0, 1_000_000, 1000);
    let mut solver = Dop853::from_param(
        system,
        0.0,
        h,
        h,
        State::zeros(),
        tol,
        tol,
        safety,
        beta,
        fac_min,
        fac_max,
        h_max,
        h0,
        n_max,
        n_stiff,
        OutputType::Sparse,
    );
    solver.integrate().expect("DOP853 integrates the interval");
    // Sparse output: one row per accepted step, the last one at t = h.
    x0 + solver.y_out().last().expect("at least one step").component_mul(&scale())
}

/// Reference tolerance. Its own error is checked against DOP853 at 1e-12: the two agree to far
/// below every bound asserted against the reference.
const REF_TOL: f64 = 1e-13;

/// Single intervals of lengths that are not powers of two (the split's h/2^k grid must end
/// exactly at h), from a perturbed state with an input off the trim (open loop, so at most 0.3 s
/// before the unstable short period leaves the domain), modal split on and off, at tolerances
/// 1e-8 (the default) and 1e-10: within tol·(1 + 100 h) of the scale, i.e. about the tolerance
/// for one communication step (src/sim/integrator.rs "Tolerance": the error of each step is
/// measured against the scale) plus the accumulation of local errors over the sub-steps of the
/// longer intervals.
#[test]
fn single_intervals_match_dop853() {
    let (veh, xt, ut, x0, u) = off_trim_start();
    for h in [0.0037, 0.005, 0.0123, 0.1, 0.3] {
        let reference = dop853(&veh, &x0, &u, h, REF_TOL);
        let check = dop853(&veh, &x0, &u, h, 1e-12);
        let self_err = scaled_diff(&check, &reference);
        assert!(self_err <= 1e-11 * (1.0 + 100.0 * h), "h = {h}: DOP853 1e-12 vs 1e-13: {self_err:e}");
        for modal_split in [true, false] {
            for tol in [1e-8, 1e-10] {
                let mut x = x0;
                let mut integ = Dopri5::new(IntegratorSettings { tolerance: tol, modal_split, ..Default::default() })
                    .with_modal_split(&veh, &xt, &ut)
                    .unwrap();
                assert_eq!(integ.modal_split_active(), modal_split);
                integ.integrate(&veh, &mut x, &u, h).unwrap();
                let d = scaled_diff(&x, &reference);
                let bound = tol * (1.0 + 100.0 * h);
                eprintln!("h = {h}, split {modal_split}, tol {tol:e}: {d:.2e} of the scale (bound {bound:.1e})");
                assert!(d <= bound, "h = {h}, split {modal_split}, tol = {tol}: {d:e} > {bound:e}");
            }
        }
    }
}

/// The whole 30 s flexible closed loop of MODEL.md (S-10.5) (flexible plant + flexible LQR,
/// Gauss-Seidel, h = 5 ms, trim + [10 m/s, 0.01 rad]), against the same zero-order-hold loop
/// integrated by DOP853, restarted at every communication point:
/// - one 5 ms step from each reference point (the plant FMU's DoStep, its integrator keeping its
///   step-size memory from step to step) against the reference step;
/// - `simulate` over 30 s against the reference trajectory, at every communication point.
///
/// Stated in src/sim/integrator.rs and docs/model.md "Integrator accuracy" (against plain Dormand-Prince
/// at 1e-14): modal split at the default 1e-8, 3.9e-10 of the scale per step and 8.3e-10 over
/// 30 s; the plain method at 1e-9 (what runs after the split is dropped, and the former default),
/// 8.3e-10 and 2.2e-8. Asserted: each figure within a factor 1.5 of the stated one, either way
/// (the reference's own error is some 1e-12), far inside the requirements (1e-8 per step, 1e-7
/// over 30 s).
#[test]
fn closed_loop_30s_matches_dop853() {
    let Setup { plant, trim: t, controller, x0 } = Scenario::nominal(true, Some(true)).setup().unwrap();
    let Controller::Lqr(lqr) = controller else { unreachable!("an LQR scenario") };
    let (h, n) = (0.005, 6000);
    let split = IntegratorSettings::default();
    let plain = IntegratorSettings { tolerance: 1e-9, modal_split: false, ..Default::default() };
    // (settings, stated per-step figure, stated 30 s figure)
    let cases = [(split, 3.9e-10, 8.3e-10), (plain, 8.3e-10, 2.2e-8)];
    let mut steppers: Vec<Dopri5> =
        cases.iter().map(|c| Dopri5::new(c.0).with_modal_split(&plant, &t.x, &t.u).unwrap()).collect();
    let mut per_step = [0.0f64; 2];
    let mut reference = vec![x0];
    for k in 0..n {
        let x = reference[k];
        let u = lqr.control(&x);
        let next = dop853(&plant, &x, &u, h, REF_TOL);
        for (worst, integ) in per_step.iter_mut().zip(&mut steppers) {
            let mut y = x;
            integ.integrate(&plant, &mut y, &u, h).unwrap();
            *worst = worst.max(scaled_diff(&y, &next));
        }
        reference.push(next);
    }
    let ctrl = Controller::Lqr(lqr);
    for (c, worst_step) in cases.iter().zip(per_step) {
        let (settings, stated_step, stated_30s) = *c;
        let r = simulate(&plant, &t.x, &t.u, &x0, &ctrl, &SimConfig { integrator: settings, ..SimConfig::default() });
        assert_eq!(r.states.len(), n + 1, "{:?}", r.reason);
        let worst_30s = r.states.iter().zip(&reference).map(|(a, b)| scaled_diff(a, b)).fold(0.0, f64::max);
        eprintln!(
            "split {}, tol {:e}: per step {worst_step:.2e} (stated {stated_step:.1e}), \
             30 s {worst_30s:.2e} (stated {stated_30s:.1e})",
            settings.modal_split, settings.tolerance
        );
        // Both ways: a stated figure that no longer describes the method fails too.
        let near = |got: f64, stated: f64| got <= 1.5 * stated && got >= stated / 1.5;
        assert!(near(worst_step, stated_step), "{settings:?}: per step {worst_step:e} vs stated {stated_step:e}");
        assert!(near(worst_30s, stated_30s), "{settings:?}: 30 s {worst_30s:e} vs stated {stated_30s:e}");
    }
}

/// The campaign's off-design flights (`sim::campaign`): the plant trimmed at Ma 7.8 or 8.2 and
/// 26 km, started from that trim + [10 m/s, 0.01 rad], regulated by the LQR designed at Ma 8, which
/// flies it some 60 m/s to its own design point. The modal split starts at the plant's trim and
/// follows the flight (`RELINEARIZE_DEVIATION`), so here it is linearized again several times.
/// Against DOP853 along the same zero-order-hold loop over 30 s: within a factor 1.5 of the
/// stated error either way (as `closed_loop_30s_matches_dop853`), the right-hand sides per
/// interval within 0.05 of the stated count. Held at the start trim (`follow: false`, the method
/// before), the same flights take the stated count there, and the Ma 7.8 one has the larger error
/// stated: following is what makes the difference.
#[test]
fn off_design_flights_follow_the_flight_and_match_dop853() {
    let plant = Vehicle::new(Params::default()).unwrap();
    let lqr = waverider::analysis::design(&plant, 8.0, 26000.0, &waverider::analysis::Weights::default()).unwrap();
    let (h, n) = (0.005, 6000);
    // (start Mach number, follow, stated 30 s error, stated right-hand sides per interval)
    let cases =
        [(7.8, true, 7.3e-9, 7.29), (8.2, true, 2.5e-9, 7.18), (7.8, false, 1.5e-8, 12.96), (8.2, false, 0.0, 12.94)];
    for (mach0, follow, stated, stated_rhs) in cases {
        let t = trim(&plant, mach0, 26000.0).unwrap();
        let mut x0 = t.x;
        x0[0] += 10.0;
        x0[1] += 0.01;
        let mut reference = vec![x0];
        if stated > 0.0 {
            for k in 0..n {
                let x = reference[k];
                reference.push(dop853(&plant, &x, &lqr.control(&x), h, REF_TOL));
            }
        }
        let settings = IntegratorSettings { follow, ..IntegratorSettings::default() };
        let mut integ = Dopri5::new(settings).with_modal_split(&plant, &t.x, &t.u).unwrap();
        let mut x = x0;
        let (mut worst, mut moves) = (0.0f64, 0);
        for k in 0..n {
            let before = integ.split_reference();
            let u = lqr.control(&x);
            integ.integrate(&plant, &mut x, &u, h).unwrap();
            moves += usize::from(integ.split_reference() != before);
            if stated > 0.0 {
                worst = worst.max(scaled_diff(&x, &reference[k + 1]));
            }
        }
        let per_interval = integ.evaluations as f64 / n as f64;
        let case = format!("Ma {mach0}, follow {follow}");
        eprintln!(
            "{case}: 30 s {worst:.2e} (stated {stated:.1e}), {per_interval:.2} rhs per interval, {moves} re-linearizations"
        );
        if stated > 0.0 {
            assert!(worst <= 1.5 * stated && worst >= stated / 1.5, "{case}: 30 s {worst:e} vs stated {stated:e}");
        }
        assert!((per_interval - stated_rhs).abs() <= 0.05, "{case}: {per_interval} right-hand sides per interval");
        if follow {
            assert!(moves >= 3, "{case}: the split moved {moves} times");
            // The split's last reference is near the design point the LQR flew the plant to.
            let (x_ref, _) = integ.split_reference().unwrap();
            assert!((x_ref[0] - lqr.x_trim[0]).abs() < 15.0, "{case}: split at v = {}", x_ref[0]);
        } else {
            assert_eq!(moves, 0, "{case}");
        }
    }
}
