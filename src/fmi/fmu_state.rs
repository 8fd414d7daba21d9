//! The FMU-state format of both standards: in-memory states (Get/Set/FreeFMUState) and the
//! versioned, checksummed serialized form.
//!
//! Serialized form: b"WRFS", version u16, kind u8, face u8, payload length u32 (all little
//! endian), the JSON payload, CRC-32 of everything before it. The face byte records the
//! interface and the standard: 1 FMI 2.0 Co-Simulation, 2 FMI 2.0 Model Exchange (so FMI 2.0
//! bytes are those of version 2 before FMI 3.0 existed here), 0x11 FMI 3.0 Co-Simulation, 0x12
//! FMI 3.0 Model Exchange. A state is refused by an instance of the other interface or standard.
//! Version 1 had no interface byte (0), so it is refused with that reason.

use super::core::{Instance, default_slave, slice, slice_mut};
use super::slave::{self, Slave, SlaveError};
use super::states::{Standard, Status, st};
use std::ffi::c_void;

/// A saved FMU state: the instance's FMI-level fields and a copy of its slave.
struct Saved {
    kind: slave::Kind,
    standard: Standard,
    /// The interface the state was taken in: a Model Exchange state (event or continuous-time
    /// mode) means nothing to a Co-Simulation instance and the other way round.
    model_exchange: bool,
    state: u16,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    last_successful_time: f64,
    model_terminated: bool,
    slave: Box<dyn Slave>,
}

impl Saved {
    fn of(inst: &Instance) -> Saved {
        Saved {
            kind: inst.slave.kind(),
            standard: inst.standard(),
            model_exchange: inst.model_exchange,
            state: inst.state,
            start_time: inst.start_time,
            stop_time: inst.stop_time,
            time: inst.time,
            last_successful_time: inst.last_successful_time,
            model_terminated: inst.model_terminated,
            slave: inst.slave.clone_box(),
        }
    }
}

const STATE_MAGIC: &[u8; 4] = b"WRFS";
const STATE_VERSION: u16 = 2;

fn face_byte(standard: Standard, model_exchange: bool) -> u8 {
    let interface = if model_exchange { 2 } else { 1 };
    match standard {
        Standard::Fmi2 => interface,
        Standard::Fmi3 => 0x10 | interface,
    }
}

fn interface_name(model_exchange: bool) -> &'static str {
    if model_exchange { "Model Exchange" } else { "Co-Simulation" }
}

fn face_name(standard: Standard, model_exchange: bool) -> String {
    format!("{} {}", standard.name(), interface_name(model_exchange))
}

fn kind_byte(k: slave::Kind) -> u8 {
    k as u8
}

fn serialize_saved(s: &Saved) -> Vec<u8> {
    let payload = serde_json::json!({
        "state": s.state, "start_time": s.start_time, "stop_time": s.stop_time, "time": s.time,
        "last_successful_time": s.last_successful_time, "model_terminated": s.model_terminated,
        "slave": s.slave.snapshot(),
    })
    .to_string()
    .into_bytes();
    let mut out = Vec::with_capacity(payload.len() + 16);
    out.extend_from_slice(STATE_MAGIC);
    out.extend_from_slice(&STATE_VERSION.to_le_bytes());
    out.push(kind_byte(s.kind));
    out.push(face_byte(s.standard, s.model_exchange));
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Parse serialized bytes into a state for an instance of `inst_slave`'s kind, `standard` and
/// interface.
fn deserialize_saved(
    inst_slave: &dyn Slave,
    standard: Standard,
    model_exchange: bool,
    bytes: &[u8],
) -> Result<Saved, SlaveError> {
    let bad = |m: &str| SlaveError::error(format!("cannot deserialize the FMU state: {m}"));
    if bytes.len() < 16 {
        return Err(bad(&format!("{} bytes is shorter than the 16-byte frame", bytes.len())));
    }
    if &bytes[..4] != STATE_MAGIC {
        return Err(bad("not a waverider FMU state (bad magic)"));
    }
    let version = u16::from_le_bytes([bytes[4], bytes[5]]);
    if version == 1 {
        return Err(bad(&format!(
            "format version 1 does not record the interface type (Model Exchange or Co-Simulation); this FMU \
             reads version {STATE_VERSION}"
        )));
    }
    if version != STATE_VERSION {
        return Err(bad(&format!("format version {version}, this FMU reads version {STATE_VERSION}")));
    }
    let len = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
    if bytes.len() != 16 + len {
        return Err(bad(&format!("payload length {len} does not match the {} bytes given (truncated?)", bytes.len())));
    }
    let crc = u32::from_le_bytes(bytes[12 + len..].try_into().expect("4 bytes"));
    if crc32fast::hash(&bytes[..12 + len]) != crc {
        return Err(bad("checksum mismatch (corrupted)"));
    }
    let kind = inst_slave.kind();
    if bytes[6] != kind_byte(kind) {
        return Err(bad(&format!("it belongs to another FMU type (kind {}), this instance is {kind:?}", bytes[6])));
    }
    if bytes[7] != face_byte(standard, model_exchange) {
        // Within one standard the message names the interfaces only (as before FMI 3.0 was here).
        let same_standard = (bytes[7] & 0x10 != 0) == (standard == Standard::Fmi3);
        let theirs = match (bytes[7], same_standard) {
            (1, true) | (0x11, true) => "a Co-Simulation",
            (2, true) | (0x12, true) => "a Model Exchange",
            (1, false) => "an FMI 2.0 Co-Simulation",
            (2, false) => "an FMI 2.0 Model Exchange",
            (0x11, false) => "an FMI 3.0 Co-Simulation",
            (0x12, false) => "an FMI 3.0 Model Exchange",
            _ => "an unknown-interface",
        };
        let mine = if same_standard {
            interface_name(model_exchange).to_string()
        } else {
            face_name(standard, model_exchange)
        };
        return Err(bad(&format!("it is {theirs} state (interface byte {}), this instance is {mine}", bytes[7])));
    }
    let v: serde_json::Value = serde_json::from_slice(&bytes[12..12 + len]).map_err(|e| bad(&e.to_string()))?;
    let field = |k: &str| v.get(k).cloned().ok_or_else(|| bad(&format!("field {k} missing")));
    let f64_of = |k: &str| {
        field(k)?.as_f64().filter(|x| x.is_finite()).ok_or_else(|| bad(&format!("field {k} is not a finite number")))
    };
    let state = field("state")?.as_u64().ok_or_else(|| bad("field state"))? as u16;
    if state.count_ones() != 1 || state & st::ALL_BUT_FATAL == 0 {
        return Err(bad(&format!("invalid FMI state {state}")));
    }
    let stop_time = match field("stop_time")? {
        serde_json::Value::Null => None,
        x => Some(x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| bad("field stop_time"))?),
    };
    let mut slave = inst_slave.clone_box();
    slave.restore(field("slave")?)?;
    Ok(Saved {
        kind,
        standard,
        model_exchange,
        state,
        start_time: f64_of("start_time")?,
        stop_time,
        time: f64_of("time")?,
        last_successful_time: f64_of("last_successful_time")?,
        model_terminated: field("model_terminated")?.as_bool().ok_or_else(|| bad("field model_terminated"))?,
        slave,
    })
}

/// Serialize the state of a default FMI 2.0 Co-Simulation instance of `kind` after `steps`
/// communication steps of 5 ms (seed inputs for the fuzzers and tests).
pub fn example_serialized_state(kind: slave::Kind, steps: usize) -> Vec<u8> {
    let mut slave = default_slave(kind);
    slave.initialize().expect("defaults initialize");
    for k in 0..steps {
        slave.do_step(k as f64 * 0.005, 0.005).expect("default steps");
    }
    let time = steps as f64 * 0.005;
    serialize_saved(&Saved {
        kind,
        standard: Standard::Fmi2,
        model_exchange: false,
        state: st::STEP_COMPLETE,
        start_time: 0.0,
        stop_time: None,
        time,
        last_successful_time: time,
        model_terminated: false,
        slave,
    })
}

/// Check serialized FMU-state bytes for an FMI 2.0 instance of `kind` and interface as
/// `fmi2DeSerializeFMUstate` does (the entry point of the deserialization fuzzer).
pub fn check_serialized_state(kind: slave::Kind, model_exchange: bool, bytes: &[u8]) -> Result<(), SlaveError> {
    let mut slave = default_slave(kind);
    slave.set_model_exchange(model_exchange);
    deserialize_saved(slave.as_ref(), Standard::Fmi2, model_exchange, bytes).map(|_| ())
}

// The operations of both faces. `slot` is the importer's FMU-state variable (fmi2FMUstate* or
// fmi3FMUState*), holding NULL or a state from this library.

/// Get/SetFMUState's `slot`: a new state, or the reused one.
///
/// # Safety
/// `slot` is NULL or points to NULL or a state from this library.
unsafe fn store(slot: *mut *mut c_void, saved: Saved) -> Result<(), SlaveError> {
    if slot.is_null() {
        return Err(SlaveError::error("FMUState pointer is NULL"));
    }
    // SAFETY: non-null pointer to the importer's variable.
    let slot = unsafe { &mut *slot };
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(saved)) as *mut c_void;
    } else {
        // SAFETY: a non-null state came from this library (Get/DeserializeFMUState); reuse it.
        unsafe { *(*slot as *mut Saved) = saved };
    }
    Ok(())
}

/// # Safety
/// As [`store`].
pub unsafe fn get_fmu_state(inst: &mut Instance, slot: *mut *mut c_void) -> Result<Status, SlaveError> {
    // SAFETY: the caller's contract.
    unsafe { store(slot, Saved::of(inst)) }?;
    Ok(Status::Ok)
}

/// # Safety
/// `state` is NULL or a state from this library, not freed.
pub unsafe fn set_fmu_state(inst: &mut Instance, state: *mut c_void) -> Result<Status, SlaveError> {
    if state.is_null() {
        return Err(SlaveError::error("FMUState is NULL"));
    }
    // SAFETY: a state created by this library.
    let saved = unsafe { &*(state as *const Saved) };
    if saved.kind != inst.slave.kind() {
        return Err(SlaveError::error(format!(
            "the FMU state belongs to {:?}, this instance is {:?}",
            saved.kind,
            inst.slave.kind()
        )));
    }
    if saved.standard != inst.standard() {
        return Err(SlaveError::error(format!(
            "the FMU state was taken in {}, this instance is {}",
            face_name(saved.standard, saved.model_exchange),
            face_name(inst.standard(), inst.model_exchange)
        )));
    }
    if saved.model_exchange != inst.model_exchange {
        return Err(SlaveError::error(format!(
            "the FMU state was taken in {}, this instance is {}",
            interface_name(saved.model_exchange),
            interface_name(inst.model_exchange)
        )));
    }
    inst.slave = saved.slave.clone_box();
    inst.state = saved.state;
    inst.start_time = saved.start_time;
    inst.stop_time = saved.stop_time;
    inst.time = saved.time;
    inst.last_successful_time = saved.last_successful_time;
    inst.model_terminated = saved.model_terminated;
    // An FMI 3.0 state saved in stepFailed by an earlier build (before issue 22 item 1) is
    // restored as Step Mode at the same point: FMI 3.0 has no step-failed state (FMI 3.0.2 §4.2),
    // and after fmi3Discard "the FMU is in the same state as before the call [...] the
    // computation can continue" (§2.2.3); the model state in it is the step's start, which the
    // model completed.
    if inst.standard() == Standard::Fmi3 && inst.state == st::STEP_FAILED {
        inst.state = st::STEP_COMPLETE;
        inst.model_terminated = false;
    }
    Ok(Status::Ok)
}

/// # Safety
/// As [`store`].
pub unsafe fn free_fmu_state(slot: *mut *mut c_void) -> Result<Status, SlaveError> {
    if slot.is_null() {
        return Ok(Status::Ok);
    }
    // SAFETY: pointer to the importer's variable holding NULL or a state from this library.
    let slot = unsafe { &mut *slot };
    if !slot.is_null() {
        // SAFETY: created by Box::into_raw in this library; freed once, then NULLed.
        drop(unsafe { Box::from_raw(*slot as *mut Saved) });
        *slot = std::ptr::null_mut();
    }
    Ok(Status::Ok)
}

/// # Safety
/// `state` is NULL or a state from this library; `size` NULL or one writable usize.
pub unsafe fn serialized_size(state: *mut c_void, size: *mut usize) -> Result<Status, SlaveError> {
    if state.is_null() || size.is_null() {
        return Err(SlaveError::error("FMUState or size is NULL"));
    }
    // SAFETY: a state created by this library; size points to one usize.
    unsafe { *size = serialize_saved(&*(state as *const Saved)).len() };
    Ok(Status::Ok)
}

/// # Safety
/// `state` is NULL or a state from this library; `bytes` has `size` writable bytes.
pub unsafe fn serialize(state: *mut c_void, bytes: *mut u8, size: usize) -> Result<Status, SlaveError> {
    if state.is_null() {
        return Err(SlaveError::error("FMUState is NULL"));
    }
    // SAFETY: a state created by this library.
    let data = serialize_saved(unsafe { &*(state as *const Saved) });
    if size != data.len() {
        return Err(SlaveError::error(format!("size must be {} (SerializedFMUStateSize) but was {size}", data.len())));
    }
    // SAFETY: the importer provides `size` writable bytes.
    let out = unsafe { slice_mut(bytes, size, "serializedState") }?;
    out.copy_from_slice(&data);
    Ok(Status::Ok)
}

/// # Safety
/// `bytes` has `size` readable bytes; `slot` as [`store`].
pub unsafe fn deserialize(
    inst: &mut Instance,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> Result<Status, SlaveError> {
    if slot.is_null() {
        return Err(SlaveError::error("FMUState pointer is NULL"));
    }
    // SAFETY: `size` readable bytes.
    let data = unsafe { slice(bytes, size, "serializedState") }?;
    let saved = deserialize_saved(inst.slave.as_ref(), inst.standard(), inst.model_exchange, data)?;
    // SAFETY: the caller's contract.
    unsafe { store(slot, saved) }?;
    Ok(Status::Ok)
}
