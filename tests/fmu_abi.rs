//! The packaged FMUs through the real C ABI (issue 3): instantiate, initialize, step, read;
//! wrong GUID; DoStep misuse; bad inputs; the detached-shock Discard; the closed loop against
//! the native simulator.

mod common;
use common::*;
use fmi_sys::fmi2::*;
use waverider::analysis::trim;
use waverider::fmi::generated::{hypersonic_vehicle as hv, lqr_flexible as lf, lqr_rigid as lr};
use waverider::model::{Params, Vehicle};
use waverider::sim::start::NOMINAL_PERTURBATION;
use waverider::sim::{Controller, Ordering, Scenario, SimConfig};

// ---- tests -----------------------------------------------------------------------------------

#[test]
fn instantiate_initialize_step_read() {
    let p = plant("plant-basic", 3, 0.0, 0.0);
    let id = "HypersonicVehicle";
    let xs = state_vrs(&p, id);
    let (s, x0) = p.get_real(&xs);
    assert_eq!(s, OK);
    let t = trim(&Vehicle::new(Params::default()).unwrap(), 8.0, 26000.0).unwrap();
    assert_eq!(x0.as_slice(), t.x.as_slice(), "starts at the trim");
    let (_, trims) = p.get_real(&[p.vr(id, "alpha_trim"), p.vr(id, "phi_trim"), p.vr(id, "delta_e_trim")]);
    assert_eq!(trims, vec![t.x[1], t.u[0], t.u[1]]);
    // The input start values are the nominal trim: the plant alone stays in equilibrium.
    let (_, u) = p.get_real(&[p.vr(id, "phi"), p.vr(id, "delta_e")]);
    assert!((u[0] - t.u[0]).abs() < 1e-12 && (u[1] - t.u[1]).abs() < 1e-12, "{u:?}");
    assert_eq!(p.set_real(&[p.vr(id, "phi"), p.vr(id, "delta_e")], &[t.u[0], t.u[1]]), OK);
    for k in 0..20 {
        assert_eq!(p.do_step(k as f64 * 0.005, 0.005), OK);
    }
    let (_, x1) = p.get_real(&xs);
    for i in 0..11 {
        assert!((x1[i] - x0[i]).abs() <= 1e-8 * waverider::sim::STATE_SCALE[i], "state {i}: {} vs {}", x1[i], x0[i]);
    }
    let (_, mach) = p.get_real(&[p.vr(id, "mach")]);
    assert!((mach[0] - 8.0).abs() < 1e-9);
}

#[test]
fn unknown_guid_gives_null_and_a_log_line() {
    assert!(try_instantiate("HypersonicVehicle", "{00000000-0000-0000-0000-000000000000}", "bad-guid").is_none());
    let log = lines_of("bad-guid");
    assert!(log.iter().any(|l| l.contains("unknown GUID")), "{log:?}");
}

#[test]
fn do_step_wrong_time_or_step() {
    let p = plant("plant-time", 0, 0.0, 0.0);
    assert_eq!(p.do_step(0.5, 0.005), ERROR);
    assert!(
        p.log().iter().any(|l| l.contains("Expected currentCommunicationPoint = 0") && l.contains("but was 0.5")),
        "{:?}",
        p.log()
    );
    let q = plant("plant-h", 0, 0.0, 0.0);
    assert_eq!(q.do_step(0.0, 0.0), ERROR);
    assert!(q.log().iter().any(|l| l.contains("Communication step size must be > 0 but was 0")));
    let r = plant("plant-hneg", 0, 0.0, 0.0);
    assert_eq!(r.do_step(0.0, -0.01), ERROR);
}

#[test]
fn nan_or_negative_phi_is_rejected_and_changes_nothing() {
    let id = "HypersonicVehicle";
    for (k, bad) in [f64::NAN, -0.1, f64::INFINITY].into_iter().enumerate() {
        let p = plant(&format!("plant-phi-{k}"), 3, 0.0, 0.0);
        let vr = [p.vr(id, "phi")];
        let (_, before) = p.get_real(&vr);
        assert_eq!(p.set_real(&vr, &[bad]), ERROR);
        assert!(p.log().iter().any(|l| l.contains("phi =") && l.contains("not allowed")), "{:?}", p.log());
        let (s, after) = p.get_real(&vr);
        assert_eq!(s, OK, "GetReal stays allowed in the error state");
        assert_eq!(before, after);
    }
}

#[test]
fn detached_shock_is_a_discard_with_outputs_unchanged() {
    let id = "HypersonicVehicle";
    let p = plant("plant-detach", 3, 0.0, 0.0);
    let xs = state_vrs(&p, id);
    assert_eq!(p.do_step(0.0, 0.005), OK);
    let (_, before) = p.get_real(&xs);
    assert_eq!(p.set_real(&[p.vr(id, "delta_e")], &[1.3]), OK);
    assert_eq!(p.do_step(0.005, 0.005), DISCARD);
    assert!(p.log().iter().any(|l| l.contains("elevator windward shock detaches")), "{:?}", p.log());
    let (_, after) = p.get_real(&xs);
    assert_eq!(before, after, "state unchanged");
    let mut last = f64::NAN;
    let mut term: fmi2Boolean = 0;
    unsafe {
        assert_eq!(p.b.fmi2GetRealStatus(p.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut last), OK);
        assert_eq!(p.b.fmi2GetBooleanStatus(p.c, fmi2StatusKind_fmi2Terminated, &mut term), OK);
    }
    assert_eq!(last, 0.005);
    assert_eq!(term, 1);
    // stepFailed: another DoStep is an illegal call; Terminate is allowed.
    assert_eq!(p.do_step(0.005, 0.005), ERROR);
}

#[test]
fn stop_time_is_enforced() {
    let p = Inst::new("HypersonicVehicle", hv::GUID, "plant-stop");
    assert_eq!(p.setup(Some(0.01)), OK);
    assert_eq!(p.enter(), OK);
    assert_eq!(p.exit(), OK);
    assert_eq!(p.do_step(0.0, 0.005), OK);
    assert_eq!(p.do_step(0.005, 0.005), OK);
    assert_eq!(p.do_step(0.01, 0.005), ERROR);
    assert!(p.log().iter().any(|l| l.contains("past stopTime")));
}

/// The FMU closed loop (controller stepped first) equals `sim::simulate` Gauss-Seidel to 1e-15 of the scale.
#[test]
fn fmu_closed_loop_equals_native() {
    for (ctrl_id, guid, modes, flexible_design) in
        [("LqrFlexible", lf::GUID, 3, true), ("LqrRigid", lr::GUID, 3, false), ("LqrRigid", lr::GUID, 0, false)]
    {
        let tag = format!("{ctrl_id}-{modes}");
        let p = plant_perturbed(&format!("plant-loop-{tag}"), modes, &NOMINAL_PERTURBATION);
        let c = Inst::new(ctrl_id, guid, &format!("ctrl-loop-{tag}"));
        assert_eq!(c.setup(None), OK);
        assert_eq!(c.enter(), OK);
        assert_eq!(c.exit(), OK);
        let xs = state_vrs(&p, "HypersonicVehicle");
        let cin = state_vrs(&c, ctrl_id);
        let cout = [c.vr(ctrl_id, "phi"), c.vr(ctrl_id, "delta_e")];
        let pin = [p.vr("HypersonicVehicle", "phi"), p.vr("HypersonicVehicle", "delta_e")];
        // Before any step the controller outputs u* whatever its inputs.
        let (_, u_init) = c.get_real(&cout);

        // The native reference: the library's nominal scenario with the plant's modes.
        let mut scenario = Scenario::nominal(true, Some(flexible_design));
        scenario.plant.modes = modes as u8;
        let cfg = SimConfig { step: 0.005, duration: 5.0, ordering: Ordering::GaussSeidel, ..SimConfig::default() };
        let (setup, reference) = scenario.run(&cfg).unwrap();
        let Controller::Lqr(lqr) = &setup.controller else { unreachable!("an LQR scenario") };
        assert_eq!(u_init.as_slice(), lqr.u_trim.as_slice());

        let mut k = 0;
        loop {
            let t = k as f64 * 0.005;
            let (_, x) = p.get_real(&xs);
            let want = &reference.states[k];
            for i in 0..11 {
                // docs/model.md "Integrator accuracy": identical inputs agree to 1e-15 of the scale.
                assert!(
                    (x[i] - want[i]).abs() <= 1e-15 * waverider::sim::STATE_SCALE[i],
                    "{tag} t={t} x[{i}]: {} vs {}",
                    x[i],
                    want[i]
                );
            }
            let last = k + 1 == reference.states.len();
            if last && reference.domain_error.is_none() {
                break;
            }
            assert_eq!(c.set_real(&cin, &x), OK);
            assert_eq!(c.do_step(t, 0.005), OK);
            let (_, u) = c.get_real(&cout);
            assert!((u[0] - reference.inputs[k][0]).abs() <= 1e-12 && (u[1] - reference.inputs[k][1]).abs() <= 1e-12);
            assert_eq!(p.set_real(&pin, &u), OK);
            let s = p.do_step(t, 0.005);
            if last {
                // Native stopped with a domain error in this hold interval: the FMU discards it.
                assert_eq!(s, DISCARD, "{tag}");
                assert_eq!(reference.diverged_at, Some(t));
                assert!(p.log().iter().any(|l| l.contains("elevator windward shock detaches")));
                break;
            }
            assert_eq!(s, OK, "{tag} t={t}");
            k += 1;
        }
    }
}
