//! FMU state through the C ABI (issue 4): get/set and serialize/deserialize reproduce the run
//! bit for bit; the serialized form carries a version and a checksum, and truncated, corrupted,
//! foreign or other-FMU bytes give fmi2Error; fmi2GetFMUstate reuses a non-null state.

mod common;
use common::*;
use fmi_sys::fmi2::*;
use waverider::fmi::generated::{hypersonic_vehicle as hv, lqi_scheduled as lq, lqr_flexible as lf, lqr_rigid as lr};

const FMUS: [(&str, &str); 4] =
    [("HypersonicVehicle", hv::GUID), ("LqrRigid", lr::GUID), ("LqrFlexible", lf::GUID), ("LqiScheduled", lq::GUID)];

fn started(id: &str, guid: &str, name: &str) -> Inst {
    let i = Inst::new(id, guid, name);
    assert_eq!(i.setup(None), OK);
    assert_eq!(i.enter(), OK);
    if id == "HypersonicVehicle" {
        assert_eq!(i.set_real(&[i.vr(id, "dv0"), i.vr(id, "dalpha0")], &[5.0, 0.004]), OK);
    }
    assert_eq!(i.exit(), OK);
    i
}

/// Step k .. k+n; controllers get a varying input so their output changes. Returns all outputs.
fn run(i: &Inst, id: &str, k0: usize, n: usize) -> Vec<u64> {
    let outs: Vec<u32> =
        if id == "HypersonicVehicle" { state_vrs(i, id) } else { vec![i.vr(id, "phi"), i.vr(id, "delta_e")] };
    let mut bits = Vec::new();
    for k in k0..k0 + n {
        if id != "HypersonicVehicle" {
            let xs = state_vrs(i, id);
            let mut x = vec![2392.45, 0.02, 0.0, 26000.0, 0.02, -11.0, 0.0, -0.29, 0.0, 0.75, 0.0];
            x[0] += k as f64 * 0.1;
            x[1] += k as f64 * 1e-4;
            assert_eq!(i.set_real(&xs, &x), OK);
        }
        assert_eq!(i.do_step(k as f64 * 0.005, 0.005), OK, "{id} step {k}");
        let (_, v) = i.get_real(&outs);
        bits.extend(v.iter().map(|x| x.to_bits()));
    }
    bits
}

fn serialize(i: &Inst, s: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0usize;
    unsafe { assert_eq!(i.b.fmi2SerializedFMUstateSize(i.c, s, &mut size), OK) };
    let mut buf = vec![0u8; size];
    unsafe { assert_eq!(i.b.fmi2SerializeFMUstate(i.c, s, buf.as_mut_ptr() as *mut fmi2Byte, size), OK) };
    buf
}

fn deserialize(i: &Inst, bytes: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
    unsafe { i.b.fmi2DeSerializeFMUstate(i.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), state) }
}

#[test]
fn get_set_and_serialize_reproduce_bits() {
    for (id, guid) in FMUS {
        let i = started(id, guid, &format!("state-{id}"));
        run(&i, id, 0, 10);
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        unsafe { assert_eq!(i.b.fmi2GetFMUstate(i.c, &mut s), OK) };
        let first = run(&i, id, 10, 10);
        unsafe { assert_eq!(i.b.fmi2SetFMUstate(i.c, s), OK) };
        let again = run(&i, id, 10, 10);
        assert_eq!(first, again, "{id}: get/set");

        // Serialize, deserialize into a fresh state, restore, step: the same bits again.
        let bytes = serialize(&i, s);
        assert_eq!(&bytes[..4], b"WRFS");
        let mut d: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(deserialize(&i, &bytes, &mut d), OK);
        unsafe { assert_eq!(i.b.fmi2SetFMUstate(i.c, d), OK) };
        assert_eq!(run(&i, id, 10, 10), first, "{id}: serialize/deserialize");

        // A second instance restored from the bytes continues identically.
        let j = started(id, guid, &format!("state2-{id}"));
        let mut e: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(deserialize(&j, &bytes, &mut e), OK);
        unsafe { assert_eq!(j.b.fmi2SetFMUstate(j.c, e), OK) };
        assert_eq!(run(&j, id, 10, 10), first, "{id}: other instance");

        // fmi2GetFMUstate with a non-null state reuses it.
        let before = s;
        unsafe { assert_eq!(i.b.fmi2GetFMUstate(i.c, &mut s), OK) };
        assert_eq!(s, before);
        for mut p in [s, d] {
            unsafe { assert_eq!(i.b.fmi2FreeFMUstate(i.c, &mut p), OK) };
            assert!(p.is_null());
        }
        unsafe { assert_eq!(j.b.fmi2FreeFMUstate(j.c, &mut e), OK) };
    }
}

#[test]
fn bad_bytes_are_rejected() {
    let (id, guid) = FMUS[0];
    let src = started(id, guid, "state-src");
    run(&src, id, 0, 3);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(src.b.fmi2GetFMUstate(src.c, &mut s), OK) };
    let good = serialize(&src, s);
    let mut corrupted = good.clone();
    let mid = good.len() / 2;
    corrupted[mid] ^= 0x20;
    let mut bad_version = good.clone();
    bad_version[4] = 9;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("truncated", good[..good.len() - 7].to_vec(), "truncated"),
        ("corrupted", corrupted, "checksum"),
        ("foreign", b"this is not an FMU state at all, just bytes".to_vec(), "bad magic"),
        ("empty-ish", vec![0u8; 3], "shorter"),
        ("version", bad_version, "version"),
    ];
    for (k, (what, bytes, msg)) in cases.into_iter().enumerate() {
        let i = started(id, guid, &format!("state-bad-{k}"));
        let mut d: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(deserialize(&i, &bytes, &mut d), ERROR, "{what}");
        assert!(d.is_null());
        assert!(i.log().iter().any(|l| l.contains(msg)), "{what}: {:?}", i.log());
    }
    // A plant state given to a controller instance (bytes and in-memory state).
    let c = started("LqrRigid", lr::GUID, "state-other");
    let mut d: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(deserialize(&c, &good, &mut d), ERROR);
    assert!(c.log().iter().any(|l| l.contains("another FMU type")), "{:?}", c.log());
    let c2 = started("LqrRigid", lr::GUID, "state-other2");
    unsafe { assert_eq!(c2.b.fmi2SetFMUstate(c2.c, s), ERROR) };
    assert!(c2.log().iter().any(|l| l.contains("belongs to Plant")), "{:?}", c2.log());
    unsafe { assert_eq!(src.b.fmi2FreeFMUstate(src.c, &mut s), OK) };
}

/// A host that changes the communication step every time: the plant drops its modal
/// integrating factor after `MAX_STEP_SIZES` distinct steps (sim::integrator), and a state saved
/// before or after that point still continues bit for bit (the distinct steps are part of the
/// FMU state).
#[test]
fn variable_communication_steps_restore_bit_for_bit() {
    let id = "HypersonicVehicle";
    let i = started(id, hv::GUID, "state-variable-h");
    let xs = state_vrs(&i, id);
    let h = |k: usize| 0.005 * (1.0 + 0.01 * k as f64);
    let t0 = |k: usize| (0..k).map(h).sum::<f64>();
    let steps = |k0: usize, n: usize| {
        let mut bits = Vec::new();
        for k in k0..k0 + n {
            assert_eq!(i.do_step(t0(k), h(k)), OK, "step {k}");
            bits.extend(i.get_real(&xs).1.iter().map(|x| x.to_bits()));
        }
        bits
    };
    steps(0, 5);
    for (save_at, total) in [(5, 20), (12, 20)] {
        // Bring the instance to `save_at`, save, run on, restore, run on again.
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        if save_at == 12 {
            steps(5, 7);
        }
        unsafe { assert_eq!(i.b.fmi2GetFMUstate(i.c, &mut s), OK) };
        let bytes = serialize(&i, s);
        let first = steps(save_at, total - save_at);
        let mut d: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(deserialize(&i, &bytes, &mut d), OK);
        unsafe { assert_eq!(i.b.fmi2SetFMUstate(i.c, d), OK) };
        assert_eq!(steps(save_at, total - save_at), first, "restored at step {save_at}");
        unsafe { assert_eq!(i.b.fmi2SetFMUstate(i.c, s), OK) };
        for mut p in [s, d] {
            unsafe { assert_eq!(i.b.fmi2FreeFMUstate(i.c, &mut p), OK) };
        }
    }
}

/// The plant's modal split follows the flight (sim::integrator::RELINEARIZE_DEVIATION), so the
/// point it is linearized at is part of the run: a state saved after the flight has moved away
/// from the start trim carries it, and a second instance restored from the bytes continues bit
/// for bit. Negative control: the same bytes without the saved reference (its old form, the
/// checksum recomputed) restore a split at the start trim, and the continuation differs.
#[test]
fn a_followed_modal_split_restores_bit_for_bit() {
    let id = "HypersonicVehicle";
    let i = Inst::new(id, hv::GUID, "state-follow");
    assert_eq!(i.setup(None), OK);
    assert_eq!(i.enter(), OK);
    // Open loop at the trim inputs from 0.01 rad above the trim: the flight path bends down and
    // h moves by more than its 10 m scale
    // within the 0.5 s before the save (the open loop diverges at about 0.8 s).
    assert_eq!(i.set_real(&[i.vr(id, "dalpha0")], &[0.01]), OK);
    assert_eq!(i.exit(), OK);
    let xs = state_vrs(&i, id);
    let steps = |inst: &Inst, k0: usize, n: usize| {
        let mut bits = Vec::new();
        for k in k0..k0 + n {
            assert_eq!(inst.do_step(k as f64 * 0.005, 0.005), OK, "step {k}");
            bits.extend(inst.get_real(&xs).1.iter().map(|x| x.to_bits()));
        }
        bits
    };
    let (_, start) = i.get_real(&xs);
    steps(&i, 0, 100);
    let (_, now) = i.get_real(&xs);
    assert!((now[3] - start[3]).abs() > 10.0, "h moved {} m only", now[3] - start[3]);
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    unsafe { assert_eq!(i.b.fmi2GetFMUstate(i.c, &mut s), OK) };
    let bytes = serialize(&i, s);
    let first = steps(&i, 100, 40);

    let payload = std::str::from_utf8(&bytes[12..bytes.len() - 4]).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(payload).unwrap();
    let saved = json["slave"]["run"]["split_reference"].take();
    let saved_h = saved[0][3].as_f64().expect("a saved split reference");
    assert!((saved_h - start[3]).abs() > 10.0, "the split still at the start: h {saved_h}");

    let fresh = |name: &str, bytes: &[u8]| {
        let j = Inst::new(id, hv::GUID, name);
        assert_eq!(j.setup(None), OK);
        assert_eq!(j.enter(), OK);
        assert_eq!(j.exit(), OK);
        let mut e: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(deserialize(&j, bytes, &mut e), OK, "{:?}", j.log());
        unsafe { assert_eq!(j.b.fmi2SetFMUstate(j.c, e), OK) };
        j
    };
    let j = fresh("state-follow-2", &bytes);
    assert_eq!(steps(&j, 100, 40), first, "restored in another instance");

    let stripped = serde_json::to_vec(&json).unwrap();
    let mut old_form = bytes[..12].to_vec();
    old_form[8..12].copy_from_slice(&(stripped.len() as u32).to_le_bytes());
    old_form.extend_from_slice(&stripped);
    let crc = crc32fast::hash(&old_form);
    old_form.extend_from_slice(&crc.to_le_bytes());
    let k = fresh("state-follow-3", &old_form);
    assert_ne!(steps(&k, 100, 40), first, "the saved reference made no difference");
    unsafe { assert_eq!(i.b.fmi2FreeFMUstate(i.c, &mut s), OK) };
}
