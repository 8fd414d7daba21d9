//! Fuzz random fmi2 call sequences through the exported C functions, in process: a plant and a
//! controller instance, each byte an operation, arguments from the following bytes. No call may
//! panic (the FFI layer would report fmi2Fatal) and no output may be NaN.
#![no_main]
use fmi_sys::fmi2::*;
use libfuzzer_sys::fuzz_target;
use std::ffi::CString;
use waverider::fmi2::{self as f, generated};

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

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let cb = fmi2CallbackFunctions { logger: None, allocateMemory: None, freeMemory: None, stepFinished: None, componentEnvironment: std::ptr::null_mut() };
    let name = CString::new("fuzz").unwrap();
    let loc = CString::new("file:///tmp").unwrap();
    let guids = [generated::hypersonic_vehicle::GUID, generated::lqr_rigid::GUID, generated::lqr_flexible::GUID];
    let Some(first) = b.u8() else { return };
    let guid = CString::new(guids[(first % 3) as usize]).unwrap();
    let me = (first / 3) % 2;
    let c = unsafe { f::fmi2Instantiate(name.as_ptr(), me as fmi2Type, guid.as_ptr(), loc.as_ptr(), &cb, 0, 0) };
    assert!(!c.is_null());
    let mut t = 0.0;
    let mut states: Vec<fmi2FMUstate> = Vec::new();
    let mut steps = 0;
    let trace = std::env::var_os("WR_TRACE").is_some();
    while let Some(op) = b.u8() {
        let started = std::time::Instant::now();
        let vr = b.u8().unwrap_or(0) as u32 % 32 + if op & 0x80 != 0 { 100 } else { 0 };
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
                    if s == fmi2Status_fmi2OK {
                        assert!(!v.is_nan(), "GetReal({vr}) gave NaN");
                    }
                    s
                }
                8 => {
                    let v = b.u8().unwrap_or(0) as i32 - 2;
                    f::fmi2SetInteger(c, &(vr % 3), 1, &v)
                }
                9 => {
                    let v = (b.u8().unwrap_or(0) % 2) as i32;
                    f::fmi2SetBoolean(c, &(vr % 2), 1, &v)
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
                    let r = f::fmi2GetContinuousStates(c, x.as_mut_ptr(), 11);
                    if r == fmi2Status_fmi2OK {
                        assert!(x.iter().all(|v| v.is_finite()));
                    }
                    r
                }
                19 => {
                    let mut x = [0.0; 11];
                    x[0] = b.f64().unwrap_or(2400.0);
                    x[3] = 26000.0;
                    f::fmi2SetContinuousStates(c, x.as_ptr(), 11)
                }
                20 => {
                    let mut dx = [0.0; 11];
                    let r = f::fmi2GetDerivatives(c, dx.as_mut_ptr(), 11);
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
