//! Hardening through the C ABI (issue 4): the full Co-Simulation state machine, table-driven;
//! Reset; debug-logging categories; bad parameters; a huge step; threads.

mod common;
use common::*;
use fmi_sys::fmi2::*;
use std::ffi::CString;
use std::time::{Duration, Instant};
use waverider::fmi2::generated::{hypersonic_vehicle as hv, lqr_flexible as lf};

const ID: &str = "HypersonicVehicle";

#[derive(Debug, Clone, Copy, PartialEq)]
enum S {
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    AfterReset,
}

const STATES: [S; 7] =
    [S::Instantiated, S::Initialization, S::StepComplete, S::StepFailed, S::Terminated, S::Error, S::AfterReset];

/// An instance of the plant brought into state `s` (time 0.005 after one step where stepping).
fn in_state(s: S, tag: &str) -> Inst {
    let p = Inst::new(ID, hv::GUID, &format!("sm-{tag}"));
    let to_step_complete = |p: &Inst| {
        assert_eq!(p.setup(None), OK);
        assert_eq!(p.enter(), OK);
        assert_eq!(p.exit(), OK);
        assert_eq!(p.do_step(0.0, 0.005), OK);
    };
    match s {
        S::Instantiated => {}
        S::Initialization => {
            assert_eq!(p.setup(None), OK);
            assert_eq!(p.enter(), OK);
        }
        S::StepComplete => to_step_complete(&p),
        S::StepFailed => {
            to_step_complete(&p);
            assert_eq!(p.set_real(&[p.vr(ID, "delta_e")], &[1.3]), OK);
            assert_eq!(p.do_step(0.005, 0.005), DISCARD);
        }
        S::Terminated => {
            to_step_complete(&p);
            assert_eq!(unsafe { p.b.fmi2Terminate(p.c) }, OK);
        }
        S::Error => {
            assert_eq!(p.do_step(0.0, 0.005), ERROR);
        }
        S::AfterReset => {
            to_step_complete(&p);
            assert_eq!(unsafe { p.b.fmi2Reset(p.c) }, OK);
        }
    }
    p
}

type Call = (&'static str, fn(&Inst) -> fmi2Status, &'static [S]);

use S::*;
const INST: &[S] = &[Instantiated, AfterReset];
const GET: &[S] = &[Initialization, StepComplete, StepFailed, Terminated, Error];
const SET: &[S] = &[Instantiated, AfterReset, Initialization, StepComplete];
const ALL: &[S] = &[Instantiated, Initialization, StepComplete, StepFailed, Terminated, Error, AfterReset];
const STATUS: &[S] = &[StepComplete, StepFailed, Terminated];

/// The standard's table (FMI 2.0.5 §4.2.4): each call with valid arguments and the states in
/// which it is allowed. Functions this FMU does not support (declared so) answer fmi2Error
/// everywhere and are not listed.
fn calls() -> Vec<Call> {
    vec![
        ("fmi2SetDebugLogging", |p| unsafe { p.b.fmi2SetDebugLogging(p.c, 1, 0, std::ptr::null()) }, ALL),
        ("fmi2SetupExperiment", |p| p.setup(None), INST),
        ("fmi2EnterInitializationMode", |p| p.enter(), INST),
        ("fmi2ExitInitializationMode", |p| p.exit(), &[Initialization]),
        ("fmi2Terminate", |p| unsafe { p.b.fmi2Terminate(p.c) }, &[StepComplete, StepFailed]),
        ("fmi2Reset", |p| unsafe { p.b.fmi2Reset(p.c) }, ALL),
        ("fmi2GetReal", |p| p.get_real(&[p.vr(ID, "m")]).0, GET),
        (
            "fmi2GetInteger",
            |p| {
                let vr = p.vr(ID, "modes");
                let mut v = 0;
                unsafe { p.b.fmi2GetInteger(p.c, &vr, 1, &mut v) }
            },
            GET,
        ),
        (
            "fmi2GetBoolean",
            |p| {
                let vr = p.vr(ID, "trim_start");
                let mut v = 0;
                unsafe { p.b.fmi2GetBoolean(p.c, &vr, 1, &mut v) }
            },
            GET,
        ),
        ("fmi2SetReal (input)", |p| p.set_real(&[p.vr(ID, "phi")], &[0.3]), SET),
        (
            "fmi2SetInteger (parameter)",
            |p| p.set_integer(&[p.vr(ID, "modes")], &[3]),
            &[Instantiated, AfterReset, Initialization],
        ),
        (
            "fmi2SetBoolean (parameter)",
            |p| {
                let vr = p.vr(ID, "trim_start");
                let v = 1;
                unsafe { p.b.fmi2SetBoolean(p.c, &vr, 1, &v) }
            },
            &[Instantiated, AfterReset, Initialization],
        ),
        (
            "fmi2GetFMUstate",
            |p| {
                let mut s: fmi2FMUstate = std::ptr::null_mut();
                let r = unsafe { p.b.fmi2GetFMUstate(p.c, &mut s) };
                if !s.is_null() {
                    unsafe { p.b.fmi2FreeFMUstate(p.c, &mut s) };
                }
                r
            },
            ALL,
        ),
        ("fmi2DoStep", |p| p.do_step(0.005, 0.005), &[StepComplete]),
        (
            "fmi2GetRealStatus",
            |p| {
                let mut t = 0.0;
                unsafe { p.b.fmi2GetRealStatus(p.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) }
            },
            STATUS,
        ),
        (
            "fmi2GetBooleanStatus",
            |p| {
                let mut t = 0;
                unsafe { p.b.fmi2GetBooleanStatus(p.c, fmi2StatusKind_fmi2Terminated, &mut t) }
            },
            STATUS,
        ),
        (
            "fmi2GetDirectionalDerivative",
            |p| {
                let (u, k) = (p.vr(ID, "der(v)"), p.vr(ID, "alpha"));
                let (seed, mut out) = (1.0, 0.0);
                unsafe { p.b.fmi2GetDirectionalDerivative(p.c, &u, 1, &k, 1, &seed, &mut out) }
            },
            GET,
        ),
        // Model Exchange functions are illegal in every Co-Simulation state.
        ("fmi2EnterEventMode", |p| unsafe { p.b.fmi2EnterEventMode(p.c) }, &[]),
        (
            "fmi2GetDerivatives",
            |p| {
                let mut dx = [0.0; 11];
                unsafe { p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), 11) }
            },
            &[],
        ),
    ]
}

#[test]
fn every_call_in_every_state() {
    let mut checked = 0;
    for (ci, (name, f, allowed)) in calls().into_iter().enumerate() {
        for s in STATES {
            let p = in_state(s, &format!("{ci}-{s:?}"));
            let status = f(&p);
            if allowed.contains(&s) {
                // Allowed: fmi2OK, or fmi2Discard where the model itself cannot answer (the
                // derivative stencil in stepFailed, whose input keeps the elevator shock detached).
                let ok = status == OK || (status == DISCARD && s == StepFailed);
                assert!(ok, "{name} in {s:?}: expected fmi2OK, got {status}, log {:?}", p.log());
            } else {
                assert_eq!(status, ERROR, "{name} in {s:?}: expected fmi2Error");
                // Outside the function's mask: "Illegal call sequence."; a variable that the state
                // does not allow to be set (a fixed parameter in stepComplete): "cannot be set".
                assert!(
                    p.log().iter().any(|l| l.contains("Illegal call sequence") || l.contains("cannot be set in state")),
                    "{name} in {s:?}: {:?}",
                    p.log()
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, calls().len() * STATES.len());
}

/// The unsupported functions answer fmi2Error with a log line, in any state.
#[test]
fn unsupported_functions_log_and_fail() {
    let p = in_state(StepComplete, "unsupported");
    let vr = 20u32;
    let order = 1;
    let v = 0.0;
    assert_eq!(unsafe { p.b.fmi2SetRealInputDerivatives(p.c, &vr, 1, &order, &v) }, ERROR);
    assert!(p.log().iter().any(|l| l.contains("not supported")));
    let q = in_state(StepComplete, "unsupported-2");
    assert_eq!(unsafe { q.b.fmi2CancelStep(q.c) }, ERROR);
}

fn run_loop(p: &Inst, c: &Inst, steps: usize) -> Vec<u64> {
    let xs = state_vrs(p, ID);
    let cin = state_vrs(c, "LqrFlexible");
    let cout = [c.vr("LqrFlexible", "phi"), c.vr("LqrFlexible", "delta_e")];
    let pin = [p.vr(ID, "phi"), p.vr(ID, "delta_e")];
    let mut bits = Vec::new();
    for k in 0..steps {
        let t = k as f64 * 0.005;
        let (_, x) = p.get_real(&xs);
        bits.extend(x.iter().map(|v| v.to_bits()));
        assert_eq!(c.set_real(&cin, &x), OK);
        assert_eq!(c.do_step(t, 0.005), OK);
        let (_, u) = c.get_real(&cout);
        assert_eq!(p.set_real(&pin, &u), OK);
        assert_eq!(p.do_step(t, 0.005), OK);
    }
    bits
}

fn init(i: &Inst, params: &[(&str, f64)]) {
    assert_eq!(i.setup(None), OK);
    assert_eq!(i.enter(), OK);
    for (n, v) in params {
        assert_eq!(i.set_real(&[i.vr(ID, n)], &[*v]), OK);
    }
    assert_eq!(i.exit(), OK);
}

/// fmi2Reset goes back to instantiated with the start values: a second run equals the first.
#[test]
fn reset_reproduces_the_run() {
    let p = Inst::new(ID, hv::GUID, "reset-plant");
    let c = Inst::new("LqrFlexible", lf::GUID, "reset-ctrl");
    init(&p, &[("dv0", 10.0), ("dalpha0", 0.01)]);
    init(&c, &[]);
    let first = run_loop(&p, &c, 100);
    for i in [&p, &c] {
        assert_eq!(unsafe { i.b.fmi2Reset(i.c) }, OK);
    }
    // start values are back: dv0 = 0
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    assert_eq!(p.get_real(&[p.vr(ID, "dv0")]).1, vec![0.0]);
    assert_eq!(p.set_real(&[p.vr(ID, "dv0"), p.vr(ID, "dalpha0")], &[10.0, 0.01]), OK);
    assert_eq!(p.exit(), OK);
    init(&c, &[]);
    assert_eq!(run_loop(&p, &c, 100), first);
}

#[test]
fn debug_logging_categories() {
    let p = in_state(Instantiated, "cats");
    let good: Vec<CString> =
        ["logEvents", "logFmiCalls", "logStatusError"].iter().map(|s| CString::new(*s).unwrap()).collect();
    let ptrs: Vec<_> = good.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(unsafe { p.b.fmi2SetDebugLogging(p.c, 1, ptrs.len(), ptrs.as_ptr()) }, OK);
    assert_eq!(p.setup(None), OK);
    assert!(p.log().iter().any(|l| l == "fmi2SetupExperiment"), "logFmiCalls logs calls: {:?}", p.log());
    let bad = [CString::new("logEverything").unwrap()];
    let ptrs: Vec<_> = bad.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(unsafe { p.b.fmi2SetDebugLogging(p.c, 1, 1, ptrs.as_ptr()) }, ERROR);
    assert!(p.log().iter().any(|l| l.contains("unknown log category 'logEverything'")));
}

/// Out-of-range parameters: fmi2Error, one clear log line, nothing changed.
#[test]
fn bad_parameters_change_nothing() {
    let real_cases: &[(&str, f64, &str)] = &[
        ("m", 0.0, "parameter m = 0 is not allowed"),
        ("m", -2000.0, "parameter m = -2000 is not allowed"),
        ("zeta", -0.01, "parameter zeta = -0.01 is not allowed"),
        ("I_yy", f64::NAN, "parameter I_yy = NaN is not allowed"),
        ("mach0", 0.5, "mach0 = 0.5 is not allowed"),
        ("h0", 1e6, "h0 = 1000000 is not allowed"),
        ("tolerance", 0.5, "tolerance = 0.5 is not allowed"),
        ("dv0", f64::INFINITY, "dv0 = inf is not allowed"),
    ];
    for (k, (name, value, msg)) in real_cases.iter().enumerate() {
        let p = in_state(Instantiated, &format!("badp-{k}"));
        let vr = [p.vr(ID, name)];
        assert_eq!(p.enter(), OK);
        let (_, before) = p.get_real(&vr);
        assert_eq!(p.set_real(&vr, &[*value]), ERROR, "{name}");
        let lines = p.log();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(lines[0].contains(msg), "{lines:?}");
        assert_eq!(p.get_real(&vr).1, before, "{name} unchanged");
    }
    let int_cases: &[(&str, i32, &str)] = &[
        ("modes", 4, "modes = 4 is not allowed"),
        ("modes", -1, "modes = -1"),
        ("elastic_coupling", 3, "elastic_coupling = 3 is not allowed"),
    ];
    for (k, (name, value, msg)) in int_cases.iter().enumerate() {
        let p = in_state(Instantiated, &format!("badi-{k}"));
        let vr = p.vr(ID, name);
        assert_eq!(p.set_integer(&[vr], &[*value]), ERROR);
        assert!(p.log().iter().any(|l| l.contains(msg)), "{:?}", p.log());
    }
    // A batch with one bad value changes none of them.
    let p = in_state(Initialization, "batch");
    let vrs = [p.vr(ID, "x_cg"), p.vr(ID, "m")];
    let (_, before) = p.get_real(&vrs);
    assert_eq!(p.set_real(&vrs, &[-16.5, -1.0]), ERROR);
    assert_eq!(p.get_real(&vrs).1, before);
    // An inconsistent set (L_n <= 0) is caught at initialization.
    let q = in_state(Initialization, "ln");
    assert_eq!(q.set_real(&[q.vr(ID, "L_a")], &[20.0]), OK);
    assert_eq!(q.exit(), ERROR);
    assert!(q.log().iter().any(|l| l.contains("L_n")), "{:?}", q.log());
}

/// A huge step completes with internal sub-steps or is a Discard; it never hangs.
#[test]
fn huge_step_terminates() {
    let p = in_state(StepComplete, "huge");
    let start = Instant::now();
    let s = p.do_step(0.005, 100.0);
    assert!(s == OK || s == DISCARD, "{s}");
    assert!(start.elapsed() < Duration::from_secs(60));
    if s == DISCARD {
        assert!(!p.log().is_empty());
    }
}

/// A subnormal communication step (found by the call-sequence fuzzer: a tenth of it underflowed
/// to a zero integrator step, which then ran to max_steps for 21 s) completes at once.
#[test]
fn subnormal_step_completes_at_once() {
    let p = in_state(StepComplete, "subnormal");
    let start = Instant::now();
    assert_eq!(p.do_step(0.005, f64::from_bits(1)), OK);
    assert!(start.elapsed() < Duration::from_millis(100), "{:?}", start.elapsed());
}

/// Extreme (finite, allowed) LQR weights: the design fails with a clear error at once. Before the
/// fix a non-finite gain sent nalgebra's unbounded QR iteration into an endless loop (found by
/// the call-sequence fuzzer).
#[test]
fn extreme_weights_fail_fast() {
    for (k, value) in [1e308, 1e-300].into_iter().enumerate() {
        let c = Inst::new("LqrFlexible", lf::GUID, &format!("weights-{k}"));
        assert_eq!(c.setup(None), OK);
        assert_eq!(c.enter(), OK);
        assert_eq!(c.set_real(&[c.vr("LqrFlexible", "q_v"), c.vr("LqrFlexible", "r_phi")], &[value, value]), OK);
        let start = Instant::now();
        assert_eq!(c.exit(), ERROR);
        assert!(start.elapsed() < Duration::from_secs(2), "{:?}", start.elapsed());
        assert!(c.log().iter().any(|l| l.contains("LQR design failed")), "{:?}", c.log());
    }
}

/// 8 plant + controller pairs stepping in parallel threads give the sequential bits.
#[test]
fn threads_match_sequential() {
    let run = |k: usize| {
        let p = Inst::new(ID, hv::GUID, &format!("thr-p{k}"));
        let c = Inst::new("LqrFlexible", lf::GUID, &format!("thr-c{k}"));
        init(&p, &[("dv0", 1.0 + k as f64), ("dalpha0", 0.001 * k as f64)]);
        init(&c, &[]);
        run_loop(&p, &c, 200)
    };
    let sequential: Vec<Vec<u64>> = (0..8).map(run).collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
        (0..8).map(|k| s.spawn(move || run(k))).collect::<Vec<_>>().into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(sequential, parallel);
}

/// Issue 21, "Also" (OpenModelica's OMSimulator calls fmi2Terminate after a refused fmi2SetReal
/// that followed a Discarded step). FMI 2.0.5 §2.1.3: "fmi2Error – the FMU encountered an error.
/// The simulation cannot be continued with this FMU instance. If one of the functions returns
/// fmi2Error, it can be tried to restart the simulation from a formerly stored FMU state by
/// calling fmi2SetFMUstate. [...] If not, the simulation cannot be continued and
/// fmi2FreeInstance or fmi2Reset must be called afterwards." This holds for every fmi2Error, an
/// illegal call included (the Reference FMUs' `CALL(Error)` after their state check moves the
/// instance out of the running states too), and the §4.2.4 table allows fmi2Terminate only in
/// stepComplete and stepFailed. So: SetReal in stepFailed is refused, the instance is then in the
/// error state, fmi2Terminate is refused as well, and fmi2Reset or fmi2SetFMUstate recover it
/// (docs/fmi.md, "State after a refused call").
#[test]
fn refused_call_after_discard_then_terminate() {
    let p = in_state(StepComplete, "oms");
    let mut saved: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { p.b.fmi2GetFMUstate(p.c, &mut saved) }, OK);
    assert_eq!(p.set_real(&[p.vr(ID, "delta_e")], &[1.3]), OK);
    assert_eq!(p.do_step(0.005, 0.005), DISCARD);
    assert_eq!(p.set_real(&[p.vr(ID, "delta_e")], &[0.0]), ERROR);
    assert!(p.log().iter().any(|l| l == "fmi2SetReal: Illegal call sequence."), "{:?}", p.log());
    assert_eq!(unsafe { p.b.fmi2Terminate(p.c) }, ERROR);
    assert_eq!(p.log().last().map(String::as_str), Some("fmi2Terminate: Illegal call sequence."));
    // The error state allows getters (for debugging) and the recoveries.
    assert_eq!(p.get_real(&[p.vr(ID, "v")]).0, OK);
    assert_eq!(unsafe { p.b.fmi2SetFMUstate(p.c, saved) }, OK);
    assert_eq!(p.do_step(0.005, 0.005), OK, "{:?}", p.log());
    assert_eq!(unsafe { p.b.fmi2Terminate(p.c) }, OK);
    assert_eq!(unsafe { p.b.fmi2Reset(p.c) }, OK);
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    assert_eq!(p.exit(), OK);
    assert_eq!(p.do_step(0.0, 0.005), OK);
    assert_eq!(unsafe { p.b.fmi2FreeFMUstate(p.c, &mut saved) }, OK);
}

/// Issue 22 item 4, FMI 2.0 side, kept to FMI 2.0.5 §2.1.5's own text: "If loggingOn = fmi2True,
/// debug logging is enabled, otherwise it is switched off. If loggingOn = fmi2True and
/// nCategories = 0, then all debug messages shall be output. If loggingOn = fmi2True and
/// nCategories > 0, then only debug messages according to the categories argument shall be
/// output." So (true, [logEvents]) then (true, [logFmiCalls]) leaves only logFmiCalls, and
/// (false, [logFmiCalls]) switches all debug logging off. What the switch governs is debug
/// logging: status lines (here fmi2Error's) still reach the logger, with loggingOn = false at
/// fmi2Instantiate too (FMI 3.0 differs: tests/python/test_fmi3.py).
#[test]
fn debug_logging_follows_the_fmi2_text() {
    let cats = |p: &Inst, on: i32, names: &[&str]| {
        let c: Vec<CString> = names.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ptrs: Vec<_> = c.iter().map(|c| c.as_ptr()).collect();
        assert_eq!(unsafe { p.b.fmi2SetDebugLogging(p.c, on, ptrs.len(), ptrs.as_ptr()) }, OK);
    };
    let start = |p: &Inst| {
        assert_eq!(p.setup(None), OK);
        assert_eq!(p.enter(), OK);
        assert_eq!(p.exit(), OK);
    };
    let initialized = |p: &Inst| p.log().iter().any(|l| l == "fmi2ExitInitializationMode: initialized");
    let calls = |p: &Inst| p.log().iter().any(|l| l == "fmi2ExitInitializationMode");
    let p = in_state(Instantiated, "log2-ab");
    cats(&p, 1, &["logEvents"]);
    cats(&p, 1, &["logFmiCalls"]);
    start(&p);
    assert!(calls(&p) && !initialized(&p), "only the last categories: {:?}", p.log());
    let q = in_state(Instantiated, "log2-off");
    cats(&q, 1, &[]);
    cats(&q, 0, &["logFmiCalls"]);
    start(&q);
    assert!(!calls(&q) && !initialized(&q), "debug logging off: {:?}", q.log());
    assert_eq!(q.exit(), ERROR);
    // The switching call itself is logged (debug logging was still on), then only the status line.
    assert_eq!(q.log(), ["fmi2SetDebugLogging", "fmi2ExitInitializationMode: Illegal call sequence."]);
    let r = try_instantiate_as(ID, hv::GUID, "log2-quiet", fmi2Type_fmi2CoSimulation, false).unwrap();
    assert_eq!(r.do_step(0.0, 0.005), ERROR);
    assert_eq!(r.log(), ["fmi2DoStep: Illegal call sequence."]);
}
