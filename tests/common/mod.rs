//! Test host for the packaged FMUs (dist/*.fmu, `make fmus`) through the real C ABI: the binary
//! is extracted from the archive and loaded with libloading (fmi-sys' `Fmi2Binding`); the host
//! logger is fmi-sys' C shim, forwarding to a `log` sink that the tests read.
#![allow(dead_code)]

use fmi_sys::fmi2::*;
use std::ffi::{CString, c_void};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};
use waverider::fmi::generated::{
    actuators as ac, command as cm, hypersonic_vehicle as hv, lqi_scheduled as lq, lqr_flexible as lf, lqr_rigid as lr,
};

// ---- host logger: every FMU log line, tagged with the instance name -------------------------

struct Sink;
static LINES: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

impl log::Log for Sink {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LINES.lock().unwrap().push((r.target().to_string(), r.args().to_string()));
    }
    fn flush(&self) {}
}

pub fn init_logger() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        log::set_logger(&Sink).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

pub fn lines_of(instance: &str) -> Vec<String> {
    LINES.lock().unwrap().iter().filter(|(n, _)| n == instance).map(|(_, m)| m.clone()).collect()
}

// ---- loading ---------------------------------------------------------------------------------

pub fn binding(id: &str) -> &'static Fmi2Binding {
    static LIBS: OnceLock<Mutex<Vec<(String, &'static Fmi2Binding)>>> = OnceLock::new();
    let libs = LIBS.get_or_init(|| Mutex::new(Vec::new()));
    let mut libs = libs.lock().unwrap();
    if let Some((_, b)) = libs.iter().find(|(n, _)| n == id) {
        return b;
    }
    let fmu = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("dist").join(format!("{id}.fmu"));
    let file = std::fs::File::open(&fmu).unwrap_or_else(|e| panic!("{}: {e}; run `make fmus` first", fmu.display()));
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut so = zip.by_name(&format!("binaries/linux64/{id}.so")).expect("binaries/linux64/<id>.so in the FMU");
    let dir = std::env::temp_dir().join(format!("waverider-abi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{id}.so"));
    std::io::copy(&mut so, &mut std::fs::File::create(&path).unwrap()).unwrap();
    // SAFETY: loading our own FMU binary; it has no initializers with preconditions.
    let b: &'static Fmi2Binding = Box::leak(Box::new(unsafe { Fmi2Binding::new(&path) }.unwrap()));
    libs.push((id.to_string(), b));
    b
}

pub struct Inst {
    pub b: &'static Fmi2Binding,
    pub c: fmi2Component,
    pub name: String,
    pub _cb: Box<fmi2CallbackFunctions>,
}

pub fn callbacks() -> Box<fmi2CallbackFunctions> {
    Box::new(fmi2CallbackFunctions {
        logger: Some(logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut::<c_void>(),
    })
}

pub fn try_instantiate(id: &str, guid: &str, name: &str) -> Option<Inst> {
    try_instantiate_as(id, guid, name, fmi2Type_fmi2CoSimulation, false)
}

/// Instantiate as Co-Simulation or Model Exchange, with debug logging on or off.
pub fn try_instantiate_as(id: &str, guid: &str, name: &str, ty: fmi2Type, logging_on: bool) -> Option<Inst> {
    init_logger();
    let b = binding(id);
    let cb = callbacks();
    let n = CString::new(name).unwrap();
    let g = CString::new(guid).unwrap();
    let loc = CString::new("file:///tmp").unwrap();
    // SAFETY: valid C strings and callback struct, kept alive in Inst.
    let c = unsafe { b.fmi2Instantiate(n.as_ptr(), ty, g.as_ptr(), loc.as_ptr(), &*cb, 0, logging_on as i32) };
    (!c.is_null()).then(|| Inst { b, c, name: name.into(), _cb: cb })
}

impl Inst {
    pub fn new(id: &str, guid: &str, name: &str) -> Inst {
        try_instantiate(id, guid, name).expect("instantiate")
    }
    pub fn vr(&self, id: &str, name: &str) -> u32 {
        let vars = match id {
            "HypersonicVehicle" => hv::VARIABLES.iter().map(|v| (v.name, v.vr)).collect::<Vec<_>>(),
            "LqrRigid" => lr::VARIABLES.iter().map(|v| (v.name, v.vr)).collect(),
            "LqiScheduled" => lq::VARIABLES.iter().map(|v| (v.name, v.vr)).collect(),
            "Command" => cm::VARIABLES.iter().map(|v| (v.name, v.vr)).collect(),
            "Actuators" => ac::VARIABLES.iter().map(|v| (v.name, v.vr)).collect(),
            _ => lf::VARIABLES.iter().map(|v| (v.name, v.vr)).collect(),
        };
        vars.iter().find(|(n, _)| *n == name).unwrap_or_else(|| panic!("{name}")).1
    }
    pub fn setup(&self, stop: Option<f64>) -> fmi2Status {
        unsafe { self.b.fmi2SetupExperiment(self.c, 0, 0.0, 0.0, stop.is_some() as i32, stop.unwrap_or(0.0)) }
    }
    pub fn enter(&self) -> fmi2Status {
        unsafe { self.b.fmi2EnterInitializationMode(self.c) }
    }
    pub fn exit(&self) -> fmi2Status {
        unsafe { self.b.fmi2ExitInitializationMode(self.c) }
    }
    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> fmi2Status {
        unsafe { self.b.fmi2SetReal(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> fmi2Status {
        unsafe { self.b.fmi2SetInteger(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn get_real(&self, vr: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vr.len()];
        let s = unsafe { self.b.fmi2GetReal(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { self.b.fmi2DoStep(self.c, t, h, 1) }
    }
    pub fn log(&self) -> Vec<String> {
        lines_of(&self.name)
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { self.b.fmi2FreeInstance(self.c) };
    }
}

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
pub const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;

pub fn plant(name: &str, modes: i32, dv0: f64, dalpha0: f64) -> Inst {
    plant_perturbed(name, modes, &[dv0, dalpha0, 0.0, 0.0, 0.0])
}

/// A plant instance initialized with `modes` and all five perturbations (dv0 .. dtheta0).
pub fn plant_perturbed(name: &str, modes: i32, perturbation: &[f64; 5]) -> Inst {
    let p = Inst::new("HypersonicVehicle", hv::GUID, name);
    assert_eq!(p.setup(None), OK);
    assert_eq!(p.enter(), OK);
    let id = "HypersonicVehicle";
    assert_eq!(p.set_integer(&[p.vr(id, "modes")], &[modes]), OK);
    let vrs: Vec<u32> = waverider::settings::ranges::PERTURBATION_NAMES.iter().map(|n| p.vr(id, n)).collect();
    assert_eq!(p.set_real(&vrs, perturbation), OK);
    assert_eq!(p.exit(), OK);
    p
}

pub fn state_vrs(i: &Inst, id: &str) -> Vec<u32> {
    waverider::model::STATE_NAMES.iter().map(|n| i.vr(id, n)).collect()
}
