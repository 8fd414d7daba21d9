//! Paths that used to answer something untrue with fmi2OK (issue 10), through the packaged
//! plant FMU's C ABI: FMU states across interface types, the calculated trim without a trimmed
//! start, Model Exchange diagnostics outside the model's domain, the host's tolerance.

mod common;
use common::*;
use fmi_sys::fmi2::*;
use waverider::analysis::trim;
use waverider::fmi::generated::hypersonic_vehicle as hv;
use waverider::model::{Params, Vehicle};

const ID: &str = "HypersonicVehicle";

fn started_as(name: &str, ty: fmi2Type) -> Inst {
    let p = try_instantiate_as(ID, hv::GUID, name, ty, false).expect("instantiate");
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    assert_eq!(p.exit(), OK);
    p
}

fn serialize(i: &Inst, s: fmi2FMUstate) -> Vec<u8> {
    let mut n = 0usize;
    unsafe { assert_eq!(i.b.fmi2SerializedFMUstateSize(i.c, s, &mut n), OK) };
    let mut bytes = vec![0u8; n];
    unsafe { assert_eq!(i.b.fmi2SerializeFMUstate(i.c, s, bytes.as_mut_ptr() as *mut fmi2Byte, n), OK) };
    bytes
}

fn set_bool(i: &Inst, name: &str, v: bool) -> fmi2Status {
    let vr = [i.vr(ID, name)];
    unsafe { i.b.fmi2SetBoolean(i.c, vr.as_ptr(), 1, [v as fmi2Boolean].as_ptr()) }
}

/// A Model Exchange state is refused by a Co-Simulation instance (serialized or in memory),
/// and the other way round, with a log line naming both interfaces; the instance is not changed
/// (it used to accept it and then answer fmi2DoStep with "Illegal call sequence").
#[test]
fn fmu_state_records_the_interface() {
    let me = started_as("iface-me", fmi2Type_fmi2ModelExchange);
    let cs = started_as("iface-cs", fmi2Type_fmi2CoSimulation);
    for (from, to, theirs, mine) in
        [(&me, &cs, "Model Exchange", "Co-Simulation"), (&cs, &me, "Co-Simulation", "Model Exchange")]
    {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        unsafe { assert_eq!(from.b.fmi2GetFMUstate(from.c, &mut s), OK) };
        let bytes = serialize(from, s);
        // The same interface takes it back.
        let mut d: fmi2FMUstate = std::ptr::null_mut();
        unsafe {
            assert_eq!(
                from.b.fmi2DeSerializeFMUstate(from.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut d),
                OK
            );
            assert_eq!(from.b.fmi2SetFMUstate(from.c, d), OK);
            assert_eq!(from.b.fmi2FreeFMUstate(from.c, &mut d), OK);
        }
        // The other refuses it at deserialize time ...
        let other = started_as(
            &format!("iface-{theirs}-to-{mine}"),
            if mine == "Co-Simulation" { fmi2Type_fmi2CoSimulation } else { fmi2Type_fmi2ModelExchange },
        );
        let mut d: fmi2FMUstate = std::ptr::null_mut();
        let st =
            unsafe { other.b.fmi2DeSerializeFMUstate(other.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut d) };
        assert_eq!(st, ERROR);
        assert!(d.is_null());
        let byte = if theirs == "Model Exchange" { 2 } else { 1 };
        let want = format!("it is a {theirs} state (interface byte {byte}), this instance is {mine}");
        assert!(other.log().iter().any(|l| l.contains(&want)), "{want}: {:?}", other.log());
        // ... and at set time (an in-memory state handed across instances).
        unsafe { assert_eq!(to.b.fmi2SetFMUstate(to.c, s), ERROR) };
        let want = format!("the FMU state was taken in {theirs}, this instance is {mine}");
        assert!(to.log().iter().any(|l| l.contains(&want)), "{want}: {:?}", to.log());
        unsafe { assert_eq!(from.b.fmi2FreeFMUstate(from.c, &mut s), OK) };
    }
}

/// `trim_start = false`: the calculated trim parameters are the trim of (mach0, h0), not 0.0;
/// where there is none they are NaN and initialization warns with the cause.
#[test]
fn calculated_trim_without_a_trimmed_start() {
    let names =
        ["v_trim", "alpha_trim", "phi_trim", "delta_e_trim", "eta1_trim", "eta2_trim", "eta3_trim", "trim_residual"];
    let p = Inst::new(ID, hv::GUID, "untrimmed-start");
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    assert_eq!(set_bool(&p, "trim_start", false), OK);
    assert_eq!(p.exit(), OK);
    let vrs: Vec<u32> = names.iter().map(|n| p.vr(ID, n)).collect();
    let (s, got) = p.get_real(&vrs);
    assert_eq!(s, OK);
    let t = trim(&Vehicle::new(Params::default()).unwrap(), 8.0, 26000.0).unwrap();
    let want = [t.x[0], t.x[1], t.u[0], t.u[1], t.x[5], t.x[7], t.x[9], t.residual_max];
    assert_eq!(got, want, "the trim of (mach0, h0), bit for bit");
    assert!(got[7] <= 1e-10, "MODEL.md (S-10.1) residual {}", got[7]);
    // The start itself is untrimmed level flight: alpha = 0.
    let (_, alpha) = p.get_real(&[p.vr(ID, "alpha")]);
    assert_eq!(alpha, vec![0.0]);

    // MODEL.md (S-10.1) v3: at Ma 8.2147 / 22 600 m this vehicle has no flexible trim.
    let q = Inst::new(ID, hv::GUID, "untrimmed-no-trim");
    assert_eq!(q.setup(None), OK);
    assert_eq!(q.enter(), OK);
    assert_eq!(set_bool(&q, "trim_start", false), OK);
    let set = [("x_cg", -16.109), ("m", 2011.0), ("I_yy", 486297.0), ("mach0", 8.2147), ("h0", 22600.0)];
    for (n, v) in set {
        assert_eq!(q.set_real(&[q.vr(ID, n)], &[v]), OK, "{n}");
    }
    assert_eq!(q.exit(), WARNING);
    let (s, got) = q.get_real(&vrs);
    assert_eq!(s, OK);
    assert!(got.iter().all(|v| v.is_nan()), "{got:?}");
    assert!(
        q.log().iter().any(|l| l.contains("no trim at mach0 = 8.2147, h0 = 22600 m")
            && l.contains("elevator windward shock detaches")
            && l.contains("NaN")),
        "{:?}",
        q.log()
    );
    // With trim_start the same point is an initialization error, as before.
    let r = Inst::new(ID, hv::GUID, "trimmed-no-trim");
    assert_eq!(r.setup(None), OK);
    assert_eq!(r.enter(), OK);
    for (n, v) in set {
        assert_eq!(r.set_real(&[r.vr(ID, n)], &[v]), OK, "{n}");
    }
    assert_eq!(r.exit(), ERROR);
}

/// Model Exchange: at a state outside the model's domain the diagnostic outputs are a Discard,
/// like der(*), not the values of the last point that had them.
#[test]
fn model_exchange_diagnostics_outside_the_domain_discard() {
    let p = started_as("me-diag", fmi2Type_fmi2ModelExchange);
    let mut info = fmi2EventInfo::default();
    unsafe {
        assert_eq!(p.b.fmi2NewDiscreteStates(p.c, &mut info), OK);
        assert_eq!(p.b.fmi2EnterContinuousTimeMode(p.c), OK);
    }
    let diag: Vec<u32> =
        ["mach", "gamma", "thrust", "lift", "drag", "pitching_moment"].iter().map(|n| p.vr(ID, n)).collect();
    let (s, at_trim) = p.get_real(&diag);
    assert_eq!(s, OK);
    assert!((at_trim[0] - 8.0).abs() < 1e-9);
    // alpha = theta = 0.5 rad: the elevator's windward shock detaches (deflection 0.87 rad).
    let mut x = vec![0.0; 11];
    unsafe { assert_eq!(p.b.fmi2GetContinuousStates(p.c, x.as_mut_ptr(), 11), OK) };
    x[1] = 0.5;
    x[4] = 0.5;
    unsafe { assert_eq!(p.b.fmi2SetContinuousStates(p.c, x.as_ptr(), 11), OK) };
    let mut dx = vec![0.0; 11];
    unsafe { assert_eq!(p.b.fmi2GetDerivatives(p.c, dx.as_mut_ptr(), 11), DISCARD) };
    for (k, vr) in diag.iter().enumerate() {
        let (s, _) = p.get_real(&[*vr]);
        assert_eq!(s, DISCARD, "diagnostic {k}");
    }
    let choked = [p.vr(ID, "choked")];
    let mut b = [0 as fmi2Boolean];
    unsafe { assert_eq!(p.b.fmi2GetBoolean(p.c, choked.as_ptr(), 1, b.as_mut_ptr()), DISCARD) };
    assert!(p.log().iter().any(|l| l.contains("no diagnostic outputs at this state") && l.contains("shock detaches")));
    // Back inside the domain they answer again.
    x[1] = 0.0;
    x[4] = 0.0;
    unsafe { assert_eq!(p.b.fmi2SetContinuousStates(p.c, x.as_ptr(), 11), OK) };
    assert_eq!(p.get_real(&diag).0, OK);
}

/// fmi2SetupExperiment's tolerance is not used by the plant's integrator (its `tolerance`
/// parameter is): with debug logging on, the log says so.
#[test]
fn host_tolerance_is_logged_as_not_used() {
    let p = try_instantiate_as(ID, hv::GUID, "host-tolerance", fmi2Type_fmi2CoSimulation, true).unwrap();
    assert_eq!(unsafe { p.b.fmi2SetupExperiment(p.c, 1, 1e-4, 0.0, 0, 0.0) }, OK);
    assert!(
        p.log().iter().any(|l| l.contains("the host's tolerance 1e-4 is not used") && l.contains("`tolerance`")),
        "{:?}",
        p.log()
    );
    assert_eq!(p.enter(), OK);
    let (_, tol) = p.get_real(&[p.vr(ID, "tolerance")]);
    assert_eq!(tol, vec![1e-8], "the parameter keeps its value");
}

/// Co-Simulation: a start point outside the model's domain (here an elevator input the host set
/// far off before initialization) has no diagnostic outputs: reading them is a Discard with the
/// cause, not NaN or a never-computed `choked = false` with fmi2OK. A step from a good input
/// computes them.
#[test]
fn co_simulation_diagnostics_before_they_exist_discard() {
    let p = Inst::new(ID, hv::GUID, "cs-diag-start");
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    let de = p.vr(ID, "delta_e");
    assert_eq!(p.set_real(&[de], &[1.2]), OK);
    assert_eq!(p.exit(), OK);
    let mach = p.vr(ID, "mach");
    assert_eq!(p.get_real(&[mach]).0, DISCARD);
    let choked = [p.vr(ID, "choked")];
    let mut b = [0 as fmi2Boolean];
    unsafe { assert_eq!(p.b.fmi2GetBoolean(p.c, choked.as_ptr(), 1, b.as_mut_ptr()), DISCARD) };
    assert!(p.log().iter().any(|l| l.contains("no diagnostic outputs at this state") && l.contains("elevator")));
    // The states are there; with a good input a step computes the diagnostics.
    assert_eq!(p.get_real(&[p.vr(ID, "v")]).0, OK);
    let (_, trim_de) = p.get_real(&[p.vr(ID, "delta_e_trim")]);
    assert_eq!(p.set_real(&[de], &trim_de), OK);
    assert_eq!(p.do_step(0.0, 0.005), OK);
    let (s, m) = p.get_real(&[mach]);
    assert_eq!(s, OK);
    assert!((m[0] - 8.0).abs() < 1e-3, "{m:?}");
}

/// The per-state scale has one definition (`sim::verdict::SCALE`); the model description's
/// state nominals, which the Python side reads as the scale, must equal it bit for bit.
#[test]
fn state_nominals_in_the_model_description_are_the_scale() {
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription/HypersonicVehicle.xml"))
        .unwrap();
    for (i, name) in waverider::model::STATE_NAMES.iter().enumerate() {
        let at = xml.find(&format!("<ScalarVariable name=\"{name}\"")).unwrap_or_else(|| panic!("{name}"));
        let block = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
        let nominal: f64 = block.split("nominal=\"").nth(1).and_then(|r| r.split('"').next()).unwrap().parse().unwrap();
        assert_eq!(nominal.to_bits(), waverider::sim::STATE_SCALE[i].to_bits(), "{name}");
    }
}

/// A version-1 FMU state (no interface recorded) is refused with that reason, also with a valid
/// checksum.
#[test]
fn version_1_state_is_refused() {
    let i = started_as("v1-state", fmi2Type_fmi2CoSimulation);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(i.b.fmi2GetFMUstate(i.c, &mut s), OK) };
    let mut bytes = serialize(&i, s);
    bytes[4..6].copy_from_slice(&1u16.to_le_bytes());
    bytes[7] = 0;
    let n = bytes.len();
    let crc = crc32fast::hash(&bytes[..n - 4]);
    bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
    let mut d: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { i.b.fmi2DeSerializeFMUstate(i.c, bytes.as_ptr() as *const fmi2Byte, n, &mut d) }, ERROR);
    assert!(i.log().iter().any(|l| l.contains("format version 1 does not record the interface type")), "{:?}", i.log());
    unsafe { assert_eq!(i.b.fmi2FreeFMUstate(i.c, &mut s), OK) };
}

/// The warning of an untrimmed start is logged once, at initialization: restoring the state
/// (hosts roll back often) answers fmi2OK and logs nothing again.
#[test]
fn restoring_an_untrimmed_state_does_not_warn_again() {
    let q = Inst::new(ID, hv::GUID, "restore-untrimmed");
    assert_eq!(q.setup(None), OK);
    assert_eq!(q.enter(), OK);
    assert_eq!(set_bool(&q, "trim_start", false), OK);
    for (n, v) in [("x_cg", -16.109), ("m", 2011.0), ("I_yy", 486297.0), ("mach0", 8.2147), ("h0", 22600.0)] {
        assert_eq!(q.set_real(&[q.vr(ID, n)], &[v]), OK, "{n}");
    }
    assert_eq!(q.exit(), WARNING);
    let warnings = || q.log().iter().filter(|l| l.contains("no trim at mach0")).count();
    assert_eq!(warnings(), 1);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(q.b.fmi2GetFMUstate(q.c, &mut s), OK) };
    let bytes = serialize(&q, s);
    let mut d: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(q.b.fmi2DeSerializeFMUstate(q.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut d), OK);
        for _ in 0..3 {
            assert_eq!(q.b.fmi2SetFMUstate(q.c, d), OK);
            assert_eq!(q.b.fmi2SetFMUstate(q.c, s), OK);
        }
        assert_eq!(q.b.fmi2FreeFMUstate(q.c, &mut d), OK);
        assert_eq!(q.b.fmi2FreeFMUstate(q.c, &mut s), OK);
    }
    assert_eq!(warnings(), 1);
}

/// Every FMU's documentation names both interfaces it implements.
#[test]
fn documentation_names_both_interfaces() {
    for id in ["HypersonicVehicle", "LqrRigid", "LqrFlexible"] {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/dist/").to_string() + id + ".fmu";
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
        let mut html = String::new();
        std::io::Read::read_to_string(&mut zip.by_name("documentation/index.html").unwrap(), &mut html).unwrap();
        assert!(html.contains("FMI 2.0 Model Exchange and Co-Simulation"), "{id}");
    }
}
