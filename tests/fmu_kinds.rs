//! The state machine of every FMU kind through the C ABI (review of issue 12, finding 5): the
//! FMI 2.0.5 §4.2.4 / §3.2.3 rules that `fmu_hardening` checks call by call on the plant, here
//! for all six FMUs: a step before initialization, a fixed parameter after initialization, an
//! input while stepping, a step at the wrong time, a Model Exchange call in Co-Simulation, a
//! step after Terminate, Reset and a second initialization; in Model Exchange the number of
//! continuous states (nx) and a NaN in fmi2SetContinuousStates (refused, the states unchanged).

mod common;
use common::*;
use fmi_sys::fmi2::*;
use waverider::fmi::generated::{
    actuators as ac, command as cm, hypersonic_vehicle as hv, lqi_scheduled as lq, lqr_flexible as lf, lqr_rigid as lr,
};

/// (model identifier, GUID, a fixed Real parameter, a Real input (none for the Command), nx).
const KINDS: [(&str, &str, &str, Option<&str>, usize); 6] = [
    ("HypersonicVehicle", hv::GUID, "L_v", Some("phi"), 11),
    ("LqrRigid", lr::GUID, "L_v", Some("v"), 0),
    ("LqrFlexible", lf::GUID, "L_v", Some("v"), 0),
    ("LqiScheduled", lq::GUID, "mach_min", Some("v"), 2),
    ("Command", cm::GUID, "v0", None, 0),
    ("Actuators", ac::GUID, "servo_omega", Some("phi_cmd"), 3),
];

fn logged(p: &Inst, what: &str) -> bool {
    p.log().iter().any(|l| l.contains(what))
}

fn start(p: &Inst) {
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    assert_eq!(p.exit(), OK, "{:?}", p.log());
}

/// A Co-Simulation instance in stepComplete at t = 0 (an Error puts an instance in the error
/// state, so each refused call below gets its own).
fn cs_started(id: &str, guid: &str, tag: &str) -> Inst {
    let p = Inst::new(id, guid, &format!("kinds-{tag}-{id}"));
    start(&p);
    p
}

fn me_started(id: &str, guid: &str, tag: &str) -> Inst {
    let p = try_instantiate_as(id, guid, &format!("kinds-me-{tag}-{id}"), fmi2Type_fmi2ModelExchange, false)
        .expect("instantiate ME");
    start(&p);
    let mut info = fmi2EventInfo::default();
    unsafe {
        assert_eq!(p.b.fmi2NewDiscreteStates(p.c, &mut info), OK, "{id}");
        assert_eq!(p.b.fmi2EnterContinuousTimeMode(p.c), OK, "{id}");
    }
    p
}

#[test]
fn co_simulation_state_machine_of_every_kind() {
    for (id, guid, param, input, _) in KINDS {
        // Instantiated: no step.
        let p = Inst::new(id, guid, &format!("kinds-inst-{id}"));
        assert_eq!(p.do_step(0.0, 0.005), ERROR, "{id}");
        assert!(logged(&p, "Illegal call sequence"), "{id}: {:?}", p.log());
        // Initialization mode: the fixed parameter may be set.
        let p = Inst::new(id, guid, &format!("kinds-init-{id}"));
        let pv = p.vr(id, param);
        assert_eq!(p.setup(None), OK);
        assert_eq!(p.enter(), OK);
        let (s, v0) = p.get_real(&[pv]);
        assert_eq!(s, OK, "{id}");
        assert_eq!(p.set_real(&[pv], &v0), OK, "{id}: a fixed parameter in initialization mode");
        assert_eq!(p.exit(), OK, "{id}: {:?}", p.log());
        // stepComplete: the fixed parameter is refused (even its own value); the instance is in
        // the error state (no step) until Reset, after which it initializes and steps again.
        assert_eq!(p.set_real(&[pv], &v0), ERROR, "{id}");
        assert!(logged(&p, "cannot be set in state"), "{id}: {:?}", p.log());
        assert_eq!(p.do_step(0.0, 0.005), ERROR, "{id}");
        assert_eq!(unsafe { p.b.fmi2Reset(p.c) }, OK, "{id}");
        start(&p);
        assert_eq!(p.do_step(0.0, 0.005), OK, "{id} after Reset: {:?}", p.log());
        // An input may be set while stepping; a Model Exchange call is illegal.
        let p = cs_started(id, guid, "input");
        if let Some(input) = input {
            let iv = p.vr(id, input);
            let (_, u) = p.get_real(&[iv]);
            assert_eq!(p.set_real(&[iv], &u), OK, "{id}: {:?}", p.log());
            assert_eq!(p.do_step(0.0, 0.005), OK, "{id}: {:?}", p.log());
        }
        let mut info = fmi2EventInfo::default();
        assert_eq!(unsafe { p.b.fmi2NewDiscreteStates(p.c, &mut info) }, ERROR, "{id}");
        assert!(logged(&p, "Illegal call sequence"), "{id}: {:?}", p.log());
        // A step from a time the instance is not at.
        let p = cs_started(id, guid, "time");
        assert_eq!(p.do_step(1.0, 0.005), ERROR, "{id}");
        // No step after Terminate.
        let p = cs_started(id, guid, "term");
        assert_eq!(p.do_step(0.0, 0.005), OK, "{id}: {:?}", p.log());
        assert_eq!(unsafe { p.b.fmi2Terminate(p.c) }, OK, "{id}");
        assert_eq!(p.do_step(0.005, 0.005), ERROR, "{id}");
        assert!(logged(&p, "Illegal call sequence"), "{id}: {:?}", p.log());
    }
}

#[test]
fn model_exchange_states_of_every_kind() {
    for (id, guid, param, _, nx) in KINDS {
        // A fixed parameter in continuous-time mode is refused.
        let p = me_started(id, guid, "param");
        let pv = p.vr(id, param);
        let (_, v0) = p.get_real(&[pv]);
        assert_eq!(p.set_real(&[pv], &v0), ERROR, "{id}");
        assert!(logged(&p, "cannot be set in state"), "{id}: {:?}", p.log());
        // nx must be the number of continuous states; nx + 1 is an Error naming it.
        let p = me_started(id, guid, "nx");
        let mut x = vec![0.0; nx + 1];
        assert_eq!(unsafe { p.b.fmi2GetContinuousStates(p.c, x.as_mut_ptr(), nx) }, OK, "{id}: {:?}", p.log());
        let mut dx = vec![f64::NAN; nx + 1];
        assert_eq!(unsafe { p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), nx) }, OK, "{id}: {:?}", p.log());
        assert!(dx[..nx].iter().all(|d| d.is_finite()), "{id}: {dx:?}");
        assert_eq!(unsafe { p.b.fmi2GetContinuousStates(p.c, x.as_mut_ptr(), nx + 1) }, ERROR, "{id}");
        assert!(logged(&p, &format!("nx must be {nx}")), "{id}: {:?}", p.log());
        let p = me_started(id, guid, "nxd");
        assert_eq!(unsafe { p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), nx + 1) }, ERROR, "{id}");
        assert!(logged(&p, &format!("nx must be {nx}")), "{id}: {:?}", p.log());
        if nx > 0 {
            // A NaN is refused by name and changes nothing.
            let p = me_started(id, guid, "nan");
            let mut before = vec![0.0; nx];
            assert_eq!(unsafe { p.b.fmi2GetContinuousStates(p.c, before.as_mut_ptr(), nx) }, OK);
            let mut bad = before.clone();
            bad[nx - 1] = f64::NAN;
            assert_eq!(unsafe { p.b.fmi2SetContinuousStates(p.c, bad.as_ptr(), nx) }, ERROR, "{id}");
            assert!(logged(&p, "a finite number"), "{id}: {:?}", p.log());
            let mut after = vec![0.0; nx];
            assert_eq!(unsafe { p.b.fmi2GetContinuousStates(p.c, after.as_mut_ptr(), nx) }, OK);
            assert_eq!(after, before, "{id}: states changed by a refused call");
        }
        // A Co-Simulation call in Model Exchange.
        let p = me_started(id, guid, "cs");
        assert_eq!(p.do_step(0.0, 0.005), ERROR, "{id}");
        assert!(logged(&p, "Illegal call sequence"), "{id}: {:?}", p.log());
    }
}

/// A Model Exchange instance in Event Mode after initialization.
fn me_in_event_mode(id: &str, guid: &str, tag: &str) -> Inst {
    let p = try_instantiate_as(id, guid, &format!("kinds-ev-{tag}-{id}"), fmi2Type_fmi2ModelExchange, false)
        .expect("instantiate ME");
    start(&p);
    p
}

/// Issue 22 item 7, FMI 2.0 side: fmi2SetTime in Event Mode is allowed only for an FMU without
/// continuous states (FMI 2.0.5 §3.2.3, the calling-sequence table of Model Exchange); in
/// Continuous-Time Mode always. The plant (11 states) and LqiScheduled (2) refuse it in Event Mode
/// with "Illegal call sequence."; the regulators and the Command (0) accept it.
#[test]
fn set_time_in_event_mode_only_without_states() {
    for (id, guid, _, _, nx) in KINDS {
        let p = me_in_event_mode(id, guid, "settime");
        let s = unsafe { p.b.fmi2SetTime(p.c, 0.0) };
        if nx > 0 {
            assert_eq!(s, ERROR, "{id}");
            assert!(logged(&p, "fmi2SetTime: Illegal call sequence."), "{id}: {:?}", p.log());
        } else {
            assert_eq!(s, OK, "{id}: {:?}", p.log());
        }
        let q = me_started(id, guid, "settime-ct");
        assert_eq!(unsafe { q.b.fmi2SetTime(q.c, 0.01) }, OK, "{id}: {:?}", q.log());
    }
}

/// Pinned (issue 22 item 3, no change): a continuous state is set with fmi2SetContinuousStates,
/// not fmi2SetReal. FMI 2.0.5 §3.2.3 allows fmi2SetReal in Continuous-Time Mode only for
/// "variables with causality = input and variability = continuous" (FMI 3.0.2 §2.4: "In super
/// state Initialized, fmi3Set{VariableType} must not be called on any of the local variables").
/// The plant's state outputs and LqiScheduled's integrator int_v are refused there, by name.
#[test]
fn states_are_not_set_with_set_real() {
    for (id, guid, var) in [
        ("HypersonicVehicle", hv::GUID, "v"),
        ("HypersonicVehicle", hv::GUID, "theta"),
        ("LqiScheduled", lq::GUID, "int_v"),
    ] {
        let p = me_started(id, guid, &format!("setstate-{var}"));
        let vr = p.vr(id, var);
        let (_, before) = p.get_real(&[vr]);
        assert_eq!(p.set_real(&[vr], &[before[0] + 1.0]), ERROR, "{id} {var}");
        assert!(
            logged(&p, &format!("variable {var} ")) && logged(&p, "cannot be set in state continuousTimeMode"),
            "{id} {var}: {:?}",
            p.log()
        );
    }
}
