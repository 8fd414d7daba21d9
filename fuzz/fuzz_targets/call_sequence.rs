//! Fuzz random fmi2 and fmi3 call sequences through the exported C functions, in process: one
//! instance of one of the five FMUs (first byte: FMU, interface, standard), each following byte
//! an operation, arguments from the bytes after it. No call may panic (the FFI layer would report
//! Fatal) and no output may be NaN.
#![no_main]
use fmi_sys::fmi2::*;
use libfuzzer_sys::fuzz_target;
use std::ffi::CString;
use waverider::fmi::fmi2 as f;
use waverider::fmi::generated;

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> Option<u8> {
        let (b, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(*b)
    }
    fn f64(&mut self) -> Option<f64> {
        // Interesting values more often than raw bit patterns.
        Some(match self.u8()? % 8 {
            0 => f64::NAN,
            1 => -1.0,
            2 => 0.0,
            3 => 1e308,
            4 => (self.u8()? as f64) * 0.01,
            5 => 0.005 * (self.u8()? as f64 + 1.0),
            6 => {
                let mut b = [0u8; 8];
                for x in b.iter_mut() {
                    *x = self.u8()?;
                }
                f64::from_le_bytes(b)
            }
            _ => (self.u8()? as f64 - 128.0) * 10.0,
        })
    }
}

/// LqiScheduled: a 2 x 2 design grid (Ma 7.5..8 x 25..26 km; vr mach_min, mach_max, altitude_min,
/// altitude_max), set right after instantiation. Each initialization and each deserialized state
/// designs the schedule (the default 35 points take 0.7 s in this instrumented build, 34 ms in a
/// release build), and a unit with a dozen of them hit the 10 s timeout (a slow unit, not a hang:
/// the first run's finding). The fuzzer may set the grid again (it picks any declared variable).
const SMALL_GRID: ([u32; 4], [f64; 4]) = ([150, 151, 153, 154], [7.5, 8.0, 25000.0, 26000.0]);

/// Continuous states per FMU (the guids' order): plant 11, regulators 0, LqiScheduled 2, Command 0.
const NX: [usize; 5] = [11, 0, 0, 2, 0];

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("fuzz").unwrap();
    let loc = CString::new("file:///tmp").unwrap();
    let guids = [
        generated::hypersonic_vehicle::GUID,
        generated::lqr_rigid::GUID,
        generated::lqr_flexible::GUID,
        generated::lqi_scheduled::GUID,
        generated::command::GUID,
    ];
    let Some(first) = b.u8() else { return };
    let kind = (first % 5) as usize;
    let guid = CString::new(guids[kind]).unwrap();
    let me = (first / 5) % 2;
    if (first / 10) % 2 == 1 {
        return fmi3_sequence(&mut b, kind, me == 1, &guid);
    }
    let c = unsafe { f::fmi2Instantiate(name.as_ptr(), me as fmi2Type, guid.as_ptr(), loc.as_ptr(), &cb, 0, 0) };
    assert!(!c.is_null());
    if kind == 3 {
        unsafe { f::fmi2SetReal(c, SMALL_GRID.0.as_ptr(), 4, SMALL_GRID.1.as_ptr()) };
    }
    let vrs = declared_vrs(kind);
    let mut t = 0.0;
    let mut states: Vec<fmi2FMUstate> = Vec::new();
    let mut steps = 0;
    let trace = std::env::var_os("WR_TRACE").is_some();
    while let Some(op) = b.u8() {
        let started = std::time::Instant::now();
        // A declared variable of this FMU (every one reachable: grid, weights, limits, rates, the
        // Command's segments, ...), or with bit 7 any reference 0-255 (undeclared ones too).
        let pick = b.u8().unwrap_or(0);
        let vr = if op & 0x80 != 0 { pick as u32 } else { vrs[pick as usize % vrs.len()] };
        let status = unsafe {
            match op % 24 {
                0 => f::fmi2SetupExperiment(c, 0, 0.0, 0.0, (op & 1) as i32, b.f64().unwrap_or(1.0)),
                1 => f::fmi2EnterInitializationMode(c),
                2 => f::fmi2ExitInitializationMode(c),
                3 => {
                    steps += 1;
                    if steps > 8 {
                        continue;
                    }
                    let h = b.f64().unwrap_or(0.005).clamp(-1.0, 0.05);
                    let s = f::fmi2DoStep(c, t, h, 1);
                    if s == fmi2Status_fmi2OK {
                        t += h;
                    }
                    s
                }
                4 | 5 => {
                    let v = b.f64().unwrap_or(0.0);
                    f::fmi2SetReal(c, &vr, 1, &v)
                }
                6 | 7 => {
                    let mut v = 0.0;
                    let s = f::fmi2GetReal(c, &vr, 1, &mut v);
                    // The plant's calculated trim (v_trim .. trim_residual) is NaN, with OK, where
                    // (mach0, h0) has no trim (plant.rs; a value that was not computed is NaN,
                    // STYLE.md 6); every other OK value is a number. The diagnostics are a Discard
                    // until they have been computed.
                    if s == fmi2Status_fmi2OK && !(kind == 0 && plant_trim_vr(vr)) {
                        assert!(!v.is_nan(), "GetReal({vr}) gave NaN");
                    }
                    s
                }
                8 => {
                    let v = b.u8().unwrap_or(0) as i32 - 2;
                    f::fmi2SetInteger(c, &if vr >= 1000 { vr } else { 1000 + vr % 3 }, 1, &v)
                }
                9 => {
                    let v = (b.u8().unwrap_or(0) % 2) as i32;
                    f::fmi2SetBoolean(c, &if vr >= 2000 { vr } else { 2000 + vr % 2 }, 1, &v)
                }
                10 => f::fmi2Terminate(c),
                11 => {
                    t = 0.0;
                    f::fmi2Reset(c)
                }
                12 => {
                    let mut s: fmi2FMUstate = std::ptr::null_mut();
                    let r = f::fmi2GetFMUstate(c, &mut s);
                    if !s.is_null() {
                        states.push(s);
                    }
                    r
                }
                13 => match states.last() {
                    Some(&s) => f::fmi2SetFMUstate(c, s),
                    None => continue,
                },
                14 => match states.last().copied() {
                    Some(s) => {
                        let mut n = 0usize;
                        let r = f::fmi2SerializedFMUstateSize(c, s, &mut n);
                        if r != fmi2Status_fmi2OK {
                            r
                        } else {
                            let mut buf = vec![0u8; n];
                            f::fmi2SerializeFMUstate(c, s, buf.as_mut_ptr() as *mut fmi2Byte, n);
                            if let Some(i) = b.u8() {
                                if !buf.is_empty() {
                                    let k = i as usize % buf.len();
                                    buf[k] ^= b.u8().unwrap_or(1);
                                }
                            }
                            let mut d: fmi2FMUstate = std::ptr::null_mut();
                            let r = f::fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const fmi2Byte, n, &mut d);
                            if !d.is_null() {
                                states.push(d);
                            }
                            r
                        }
                    }
                    None => continue,
                },
                15 => match states.pop() {
                    Some(mut s) => f::fmi2FreeFMUstate(c, &mut s),
                    None => continue,
                },
                16 => f::fmi2EnterEventMode(c),
                17 => f::fmi2EnterContinuousTimeMode(c),
                18 => {
                    let mut x = [0.0; 11];
                    let r = f::fmi2GetContinuousStates(c, x.as_mut_ptr(), NX[kind]);
                    if r == fmi2Status_fmi2OK {
                        assert!(x.iter().all(|v| v.is_finite()));
                    }
                    r
                }
                19 => {
                    let mut x = [0.0; 11];
                    x[0] = b.f64().unwrap_or(2400.0);
                    x[3] = 26000.0;
                    if kind == 3 {
                        x[1] = b.f64().unwrap_or(0.0);
                    }
                    f::fmi2SetContinuousStates(c, x.as_ptr(), NX[kind])
                }
                20 => {
                    let mut dx = [0.0; 11];
                    let r = f::fmi2GetDerivatives(c, dx.as_mut_ptr(), NX[kind]);
                    if r == fmi2Status_fmi2OK {
                        assert!(dx.iter().all(|v| v.is_finite()));
                    }
                    r
                }
                21 => {
                    let mut info = fmi2EventInfo::default();
                    f::fmi2NewDiscreteStates(c, &mut info)
                }
                22 => {
                    let (u, k) = (30 + vr % 11, vr % 11);
                    let (seed, mut out) = (b.f64().unwrap_or(1.0), 0.0);
                    f::fmi2GetDirectionalDerivative(c, &u, 1, &k, 1, &seed, &mut out)
                }
                _ => {
                    let mut v = 0.0;
                    f::fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut v)
                }
            }
        };
        if trace {
            eprintln!("op {op} (kind {}) vr {vr} -> {status} in {:?}", op % 24, started.elapsed());
        }
        assert_ne!(status, fmi2Status_fmi2Fatal, "a call panicked (op {op})");
    }
    for mut s in states {
        unsafe { f::fmi2FreeFMUstate(c, &mut s) };
    }
    unsafe { f::fmi2FreeInstance(c) };
});

/// The FMI 3.0 face: the same operations, with arrays, `nValues` (sometimes wrong), the adjoint
/// derivative, Event/Continuous-Time Mode and the functions that are not supported.
fn fmi3_sequence(b: &mut Bytes, kind: usize, me: bool, token: &CString) {
    use fmi_sys::fmi3::*;
    use waverider::fmi::fmi3 as g;
    let vars = [
        generated::hypersonic_vehicle::FMI3_VARIABLES,
        generated::lqr_rigid::FMI3_VARIABLES,
        generated::lqr_flexible::FMI3_VARIABLES,
        generated::lqi_scheduled::FMI3_VARIABLES,
        generated::command::FMI3_VARIABLES,
    ][kind];
    let name = CString::new("fuzz3").unwrap();
    let c = unsafe {
        if me {
            g::fmi3InstantiateModelExchange(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                std::ptr::null_mut(),
                None,
            )
        } else {
            g::fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                None,
            )
        }
    };
    assert!(!c.is_null());
    if kind == 3 {
        unsafe { g::fmi3SetFloat64(c, SMALL_GRID.0.as_ptr(), 4, SMALL_GRID.1.as_ptr(), 4) };
    }
    let mut t = 0.0;
    let mut states: Vec<fmi3FMUState> = Vec::new();
    let mut steps = 0;
    while let Some(op) = b.u8() {
        let var = &vars[b.u8().unwrap_or(0) as usize % vars.len()];
        let vr = var.vr;
        // The right element count mostly, a wrong one sometimes.
        let n = if op & 0x40 != 0 { (b.u8().unwrap_or(0) % 4) as usize } else { var.elements.len().max(1) };
        let status = unsafe {
            match op % 26 {
                0 => g::fmi3EnterInitializationMode(c, op & 1 != 0, 1e-6, 0.0, op & 2 != 0, b.f64().unwrap_or(1.0)),
                1 => g::fmi3ExitInitializationMode(c),
                2 => {
                    steps += 1;
                    if steps > 8 {
                        continue;
                    }
                    let h = b.f64().unwrap_or(0.005).clamp(-1.0, 0.05);
                    let (mut e, mut term, mut early, mut last) = (false, false, false, f64::NAN);
                    let s = g::fmi3DoStep(c, t, h, true, &mut e, &mut term, &mut early, &mut last);
                    if s == fmi3Status_fmi3OK {
                        t += h;
                    }
                    if s <= fmi3Status_fmi3Discard {
                        assert!(last.is_finite() && !e && !early, "DoStep out-arguments");
                    }
                    s
                }
                3 | 4 => {
                    let v: Vec<f64> = (0..n).map(|_| b.f64().unwrap_or(0.0)).collect();
                    g::fmi3SetFloat64(c, &vr, 1, v.as_ptr(), n)
                }
                5 | 6 => {
                    let mut v = vec![0.0; n];
                    let s = g::fmi3GetFloat64(c, &vr, 1, v.as_mut_ptr(), n);
                    if s == fmi3Status_fmi3OK
                        && vars.iter().any(|x| x.vr == vr && x.ty3 == "Float64" && !x.name.contains("trim"))
                    {
                        assert!(v.iter().all(|x| !x.is_nan()), "GetFloat64({vr}) gave NaN");
                    }
                    s
                }
                7 => {
                    let v = vec![b.u8().unwrap_or(0) as i32 - 2; n];
                    g::fmi3SetInt32(c, &vr, 1, v.as_ptr(), n)
                }
                8 => {
                    let v = vec![b.u8().unwrap_or(0) as i64 - 2; n];
                    g::fmi3SetInt64(c, &vr, 1, v.as_ptr(), n)
                }
                9 => {
                    let v = vec![b.u8().unwrap_or(0) % 2 == 1; n];
                    g::fmi3SetBoolean(c, &vr, 1, v.as_ptr(), n)
                }
                10 => {
                    let mut v = vec![false; n];
                    g::fmi3GetBoolean(c, &vr, 1, v.as_mut_ptr(), n)
                }
                11 => g::fmi3Terminate(c),
                12 => {
                    t = 0.0;
                    g::fmi3Reset(c)
                }
                13 => {
                    let mut s: fmi3FMUState = std::ptr::null_mut();
                    let r = g::fmi3GetFMUState(c, &mut s);
                    if !s.is_null() {
                        states.push(s);
                    }
                    r
                }
                14 => match states.last() {
                    Some(&s) => g::fmi3SetFMUState(c, s),
                    None => continue,
                },
                15 => match states.last().copied() {
                    Some(s) => {
                        let mut size = 0usize;
                        let r = g::fmi3SerializedFMUStateSize(c, s, &mut size);
                        if r != fmi3Status_fmi3OK {
                            r
                        } else {
                            let mut buf = vec![0u8; size];
                            g::fmi3SerializeFMUState(c, s, buf.as_mut_ptr(), size);
                            if let Some(i) = b.u8()
                                && !buf.is_empty()
                            {
                                let k = i as usize % buf.len();
                                buf[k] ^= b.u8().unwrap_or(1);
                            }
                            let mut d: fmi3FMUState = std::ptr::null_mut();
                            let r = g::fmi3DeserializeFMUState(c, buf.as_ptr(), size, &mut d);
                            if !d.is_null() {
                                states.push(d);
                            }
                            r
                        }
                    }
                    None => continue,
                },
                16 => match states.pop() {
                    Some(mut s) => g::fmi3FreeFMUState(c, &mut s),
                    None => continue,
                },
                17 => g::fmi3EnterEventMode(c),
                18 => g::fmi3EnterContinuousTimeMode(c),
                19 => {
                    let (mut a, mut bb, mut cc, mut d, mut e, mut f) = (true, true, true, true, true, f64::NAN);
                    g::fmi3UpdateDiscreteStates(c, &mut a, &mut bb, &mut cc, &mut d, &mut e, &mut f)
                }
                20 => {
                    let mut x = [0.0; 11];
                    x[0] = b.f64().unwrap_or(2400.0);
                    x[3] = 26000.0;
                    g::fmi3SetContinuousStates(c, x.as_ptr(), NX[kind])
                }
                21 => {
                    let mut dx = [0.0; 11];
                    let r = g::fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), NX[kind]);
                    if r == fmi3Status_fmi3OK {
                        assert!(dx.iter().all(|v| v.is_finite()));
                    }
                    r
                }
                22 | 23 => {
                    let unknown = 30 + (vr % 11);
                    let known = vr;
                    let seed = vec![b.f64().unwrap_or(1.0); n];
                    let mut out = vec![0.0; n];
                    if op % 26 == 22 {
                        g::fmi3GetDirectionalDerivative(
                            c,
                            &unknown,
                            1,
                            &known,
                            1,
                            seed.as_ptr(),
                            n,
                            out.as_mut_ptr(),
                            1.min(n),
                        )
                    } else {
                        g::fmi3GetAdjointDerivative(
                            c,
                            &unknown,
                            1,
                            &known,
                            1,
                            seed.as_ptr(),
                            1.min(n),
                            out.as_mut_ptr(),
                            n,
                        )
                    }
                }
                24 => {
                    let (mut ev, mut term) = (true, true);
                    g::fmi3CompletedIntegratorStep(c, true, &mut ev, &mut term)
                }
                _ => match b.u8().unwrap_or(0) % 4 {
                    0 => g::fmi3EnterConfigurationMode(c),
                    1 => g::fmi3EvaluateDiscreteStates(c),
                    2 => g::fmi3EnterStepMode(c),
                    _ => {
                        let mut k = 0usize;
                        g::fmi3GetNumberOfContinuousStates(c, &mut k)
                    }
                },
            }
        };
        assert_ne!(status, fmi3Status_fmi3Fatal, "a call panicked (op {op})");
    }
    for mut s in states {
        unsafe { g::fmi3FreeFMUState(c, &mut s) };
    }
    unsafe { g::fmi3FreeInstance(c) };
}

/// The plant's calculated trim parameters (NaN where there is no trim).
/// The FMI 2.0 value references declared by FMU `kind` (the guids' order).
fn declared_vrs(kind: usize) -> Vec<u32> {
    use generated::*;
    match kind {
        0 => hypersonic_vehicle::VARIABLES.iter().map(|v| v.vr).collect(),
        1 => lqr_rigid::VARIABLES.iter().map(|v| v.vr).collect(),
        2 => lqr_flexible::VARIABLES.iter().map(|v| v.vr).collect(),
        3 => lqi_scheduled::VARIABLES.iter().map(|v| v.vr).collect(),
        _ => command::VARIABLES.iter().map(|v| v.vr).collect(),
    }
}

fn plant_trim_vr(vr: u32) -> bool {
    generated::hypersonic_vehicle::VARIABLES
        .iter()
        .any(|v| v.vr == vr && waverider::fmi::slaves::plant::TRIM_NAMES.contains(&v.name))
}
