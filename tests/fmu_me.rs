//! Model Exchange and directional derivatives through the C ABI (issue 4).

mod common;
use common::*;
use fmi_sys::fmi2::*;
use std::ffi::CString;
use waverider::analysis::{linearize, linearize_exact, trim};
use waverider::fmi::generated::{hypersonic_vehicle as hv, lqr_rigid as lr};
use waverider::model::{Input, Params, STATE_NAMES, State, Vehicle};

const ID: &str = "HypersonicVehicle";

fn instantiate_me(id: &str, guid: &str, name: &str) -> Inst {
    init_logger();
    let b = binding(id);
    let cb = callbacks();
    let (n, g, loc) = (CString::new(name).unwrap(), CString::new(guid).unwrap(), CString::new("file:///tmp").unwrap());
    let c = unsafe { b.fmi2Instantiate(n.as_ptr(), fmi2Type_fmi2ModelExchange, g.as_ptr(), loc.as_ptr(), &*cb, 0, 0) };
    assert!(!c.is_null());
    Inst { b, c, name: name.into(), _cb: cb }
}

fn me_started(name: &str) -> Inst {
    let p = instantiate_me(ID, hv::GUID, name);
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    assert_eq!(p.exit(), OK);
    let mut info = fmi2EventInfo::default();
    unsafe {
        assert_eq!(p.b.fmi2NewDiscreteStates(p.c, &mut info), OK);
        assert_eq!(p.b.fmi2EnterContinuousTimeMode(p.c), OK);
    }
    p
}

#[test]
fn states_and_derivatives() {
    let p = me_started("me-plant");
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    let mut x = [0.0; 11];
    unsafe { assert_eq!(p.b.fmi2GetContinuousStates(p.c, x.as_mut_ptr(), 11), OK) };
    assert_eq!(&x[..], t.x.as_slice());
    let mut nominal = [0.0; 11];
    unsafe { assert_eq!(p.b.fmi2GetNominalsOfContinuousStates(p.c, nominal.as_mut_ptr(), 11), OK) };
    assert_eq!(nominal, waverider::sim::STATE_SCALE);
    // Set inputs to the trim, move the state, and compare the derivatives with the model's rhs.
    assert_eq!(p.set_real(&[p.vr(ID, "phi"), p.vr(ID, "delta_e")], &[t.u[0], t.u[1]]), OK);
    let mut x1 = t.x;
    x1[1] += 0.003;
    x1[6] = 0.2;
    unsafe {
        assert_eq!(p.b.fmi2SetTime(p.c, 0.1), OK);
        assert_eq!(p.b.fmi2SetContinuousStates(p.c, x1.as_ptr(), 11), OK);
    }
    let mut dx = [0.0; 11];
    unsafe { assert_eq!(p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), 11), OK) };
    let want = veh.rhs(&x1, &t.u).unwrap();
    assert_eq!(&dx[..], want.as_slice());
    // der(...) variables and the state outputs follow the continuous states.
    let (_, d2) = p.get_real(&[p.vr(ID, "der(alpha)"), p.vr(ID, "alpha")]);
    assert_eq!(d2, vec![want[1], x1[1]]);
    let mut enter = 1;
    let mut term = 1;
    unsafe { assert_eq!(p.b.fmi2CompletedIntegratorStep(p.c, 1, &mut enter, &mut term), OK) };
    assert_eq!((enter, term), (0, 0));
    // nx must match; a CS-only call is illegal in Model Exchange.
    unsafe { assert_eq!(p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), 5), ERROR) };
    assert!(p.log().iter().any(|l| l.contains("nx must be 11")));
    let q = me_started("me-plant-2");
    assert_eq!(q.do_step(0.0, 0.005), ERROR);
    assert!(q.log().iter().any(|l| l.contains("Illegal call sequence")));
}

#[test]
fn derivatives_outside_the_domain_are_a_discard() {
    let p = me_started("me-discard");
    assert_eq!(p.set_real(&[p.vr(ID, "delta_e")], &[1.3]), OK);
    let mut dx = [0.0; 11];
    unsafe { assert_eq!(p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), 11), DISCARD) };
    assert!(p.log().iter().any(|l| l.contains("elevator windward shock detaches")));
    // Still in continuous-time mode: a valid input makes the derivatives available again.
    assert_eq!(p.set_real(&[p.vr(ID, "delta_e")], &[0.57]), OK);
    unsafe { assert_eq!(p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), 11), OK) };
}

#[test]
fn controller_in_model_exchange_follows_its_inputs() {
    let c = instantiate_me("LqrRigid", lr::GUID, "me-ctrl");
    assert_eq!(c.setup(None), OK);
    assert_eq!(c.enter(), OK);
    assert_eq!(c.exit(), OK);
    let veh = Vehicle::new(Params::rigid()).unwrap();
    let l = waverider::analysis::design(&veh, 8.0, 26000.0, &Default::default()).unwrap();
    let mut x = l.x_trim;
    x[1] += 0.01;
    let xs: Vec<u32> = STATE_NAMES.iter().map(|n| c.vr("LqrRigid", n)).collect();
    assert_eq!(c.set_real(&xs, x.as_slice()), OK);
    let (_, u) = c.get_real(&[c.vr("LqrRigid", "phi"), c.vr("LqrRigid", "delta_e")]);
    let want = l.control(&x);
    assert_eq!(u, vec![want[0], want[1]]);
    let mut none = [0.0; 0];
    unsafe { assert_eq!(c.b.fmi2GetDerivatives(c.c, none.as_mut_ptr(), 0), OK) };
}

/// fmi2GetDirectionalDerivative gives the exact A and B of `linearize_exact` (identical numbers)
/// in ME and CS, and a combined seed gives the combination of columns.
#[test]
fn directional_derivatives_are_the_linearization() {
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    let (a, b) = linearize_exact(&veh, &t.x, &t.u).unwrap();
    for me in [true, false] {
        let p = if me { me_started("dd-me") } else { plant("dd-cs", 3, 0.0, 0.0) };
        assert_eq!(p.set_real(&[p.vr(ID, "phi"), p.vr(ID, "delta_e")], &[t.u[0], t.u[1]]), OK);
        let ders: Vec<u32> = STATE_NAMES.iter().map(|n| p.vr(ID, &format!("der({n})"))).collect();
        let knowns: Vec<u32> =
            STATE_NAMES.iter().map(|n| p.vr(ID, n)).chain([p.vr(ID, "phi"), p.vr(ID, "delta_e")]).collect();
        for (j, &k) in knowns.iter().enumerate() {
            let mut out = [0.0; 11];
            let seed = [1.0];
            unsafe {
                assert_eq!(
                    p.b.fmi2GetDirectionalDerivative(p.c, ders.as_ptr(), 11, &k, 1, seed.as_ptr(), out.as_mut_ptr()),
                    OK
                )
            };
            for i in 0..11 {
                let want = if j < 11 { a[(i, j)] } else { b[(i, j - 11)] };
                assert_eq!(out[i], want, "me={me} d der({})/d known {j}", STATE_NAMES[i]);
            }
        }
        let seed = [0.5, -2.0];
        let k2 = [knowns[1], knowns[12]];
        let mut out = [0.0; 11];
        unsafe {
            assert_eq!(
                p.b.fmi2GetDirectionalDerivative(
                    p.c,
                    ders.as_ptr(),
                    11,
                    k2.as_ptr(),
                    2,
                    seed.as_ptr(),
                    out.as_mut_ptr()
                ),
                OK
            )
        };
        for i in 0..11 {
            let want = 0.5 * a[(i, 1)] - 2.0 * b[(i, 1)];
            assert!((out[i] - want).abs() <= 1e-12 * want.abs().max(1.0));
        }
    }
}

/// Columns of [A B] = ∂f/∂(x, u) by Richardson-extrapolated central differences of `Vehicle::rhs`
/// (steps d and d/2 with d = `d_rel`·max(1, |z_j|); truncation O(d⁴), round-off ~1e-13/d relative):
/// an estimate that shares neither the (S-10.2) stencil nor the dual numbers.
fn richardson(veh: &Vehicle, x: &State, u: &Input, d_rel: f64) -> nalgebra::DMatrix<f64> {
    let n = veh.n_states();
    let mut j_ab = nalgebra::DMatrix::zeros(n, n + 2);
    for j in 0..n + 2 {
        let base = if j < n { x[j] } else { u[j - n] };
        let d = d_rel * base.abs().max(1.0);
        let cd = |h: f64| {
            let (mut xp, mut xm, mut up, mut um) = (*x, *x, *u, *u);
            if j < n {
                xp[j] += h;
                xm[j] -= h;
            } else {
                up[j - n] += h;
                um[j - n] -= h;
            }
            (veh.rhs(&xp, &up).unwrap() - veh.rhs(&xm, &um).unwrap()) / (2.0 * h)
        };
        let rich = (cd(d / 2.0) * 4.0 - cd(d)) / 3.0;
        j_ab.set_column(j, &rich.rows(0, n));
    }
    j_ab
}

/// The largest |entry| of row i of [A B].
fn row_scale(j_ab: &nalgebra::DMatrix<f64>, i: usize) -> f64 {
    j_ab.row(i).iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// fmi2GetDirectionalDerivative through the C ABI (ME and CS), every column of A and B, against
/// the independent Richardson estimate (d = 1e-3): within 1e-9 of each row's scale, the bound
/// tests/analysis.rs holds `linearize_exact` to (README: 3.7e-11 measured over the paper
/// conditions). The identity with `linearize_exact` above shares its code path; this does not.
#[test]
fn directional_derivatives_against_richardson() {
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    let reference = richardson(&veh, &t.x, &t.u, 1e-3);
    for me in [true, false] {
        let p = if me { me_started("dd-rich-me") } else { plant("dd-rich-cs", 3, 0.0, 0.0) };
        assert_eq!(p.set_real(&[p.vr(ID, "phi"), p.vr(ID, "delta_e")], &[t.u[0], t.u[1]]), OK);
        let ders: Vec<u32> = STATE_NAMES.iter().map(|n| p.vr(ID, &format!("der({n})"))).collect();
        let knowns: Vec<u32> =
            STATE_NAMES.iter().map(|n| p.vr(ID, n)).chain([p.vr(ID, "phi"), p.vr(ID, "delta_e")]).collect();
        let mut worst = [0.0f64; 2];
        for (j, &k) in knowns.iter().enumerate() {
            let mut out = [0.0; 11];
            unsafe {
                assert_eq!(
                    p.b.fmi2GetDirectionalDerivative(p.c, ders.as_ptr(), 11, &k, 1, [1.0].as_ptr(), out.as_mut_ptr()),
                    OK
                )
            };
            for i in 0..11 {
                let err = (out[i] - reference[(i, j)]).abs() / row_scale(&reference, i);
                worst[usize::from(j >= 11)] = worst[usize::from(j >= 11)].max(err);
                assert!(
                    err <= 1e-9,
                    "me={me} d der({})/d known {j}: {} vs {}",
                    STATE_NAMES[i],
                    out[i],
                    reference[(i, j)]
                );
            }
        }
        eprintln!(
            "me={me}: directional derivative vs Richardson, of the row scale: A {:.1e}, B {:.1e}",
            worst[0], worst[1]
        );
    }
}

/// Accuracy of the (S-10.2) stencil (`linearize`, d = 1e-6) against Richardson-extrapolated
/// central differences (d = 1e-4), over the entries larger than 1e-6 of the largest entry of
/// their row of [A B]: the largest relative error is below 1e-5 for A (its small entries carry
/// the stencil's round-off, ~1e-16 |f| / d; measured 3.2e-7) and below 1e-8 for B (the input
/// columns have no small entries: truncation d² ~ 1e-12, round-off ~1e-10; measured 3.4e-10), so
/// that a first-order stencil (error ~ d ~ 1e-6) fails.
#[test]
fn linearization_accuracy_against_richardson() {
    let veh = Vehicle::new(Params::default()).unwrap();
    let t = trim(&veh, 8.0, 26000.0).unwrap();
    let (a, b) = linearize(&veh, &t.x, &t.u).unwrap();
    let reference = richardson(&veh, &t.x, &t.u, 1e-4);
    let mut worst = [0.0f64; 2];
    for j in 0..13 {
        for i in 0..11 {
            let (stencil, rich) = (if j < 11 { a[(i, j)] } else { b[(i, j - 11)] }, reference[(i, j)]);
            if rich.abs() > 1e-6 * row_scale(&reference, i) {
                let w = &mut worst[usize::from(j >= 11)];
                *w = w.max((stencil - rich).abs() / rich.abs());
            }
        }
    }
    eprintln!("S-10.2 stencil vs Richardson: worst relative difference A {:.2e}, B {:.2e}", worst[0], worst[1]);
    assert!(worst[0] < 1e-5, "A: worst relative difference {:e}", worst[0]);
    assert!(worst[1] < 1e-8, "B: worst relative difference {:e}", worst[1]);
}
