//! Criterion benchmarks of the FMU layer (issue 6): one plant DoStep of 5 ms (flexible) through
//! the exported C functions in process and the same step called directly on the slave (the
//! difference is the FFI and state-machine overhead), a single-value GetReal both ways, and one
//! controller DoStep. `cargo bench --bench fmu`.
//!
//! The steps follow the flexible closed loop from Ma 8 / 26 km + (10 m/s, 0.01 rad): the inputs
//! of a native Gauss-Seidel run are replayed, so each measured step is a representative one;
//! the plant persists across samples and is rewound after the 6000 steps (outside the timing),
//! so the median is that of the whole 30 s trajectory's steps.

use criterion::{Criterion, criterion_group, criterion_main};
use fmi_sys::fmi2::*;
use std::ffi::CString;
use std::hint::black_box;
use std::time::{Duration, Instant};
use waverider::fmi::fmi2 as f;
use waverider::fmi::generated;
use waverider::fmi::slave::Slave;
use waverider::fmi::slaves::{controller::ControllerSlave, plant::PlantSlave};
use waverider::settings::ranges::PERTURBATION_NAMES;
use waverider::sim::start::NOMINAL_PERTURBATION;
use waverider::sim::{Scenario, SimConfig};

const H: f64 = 0.005;

fn reference_inputs() -> Vec<[f64; 2]> {
    let (_, r) = Scenario::nominal(true, Some(true)).run(&SimConfig::default()).unwrap();
    r.inputs.iter().map(|u| [u[0], u[1]]).collect()
}

/// Value references of dv0 .. dtheta0 in the plant's model description.
fn perturbation_vrs() -> Vec<u32> {
    let vars = generated::hypersonic_vehicle::VARIABLES;
    PERTURBATION_NAMES.iter().map(|n| vars.iter().find(|v| v.name == *n).expect("declared").vr).collect()
}

fn new_plant_slave() -> PlantSlave {
    let mut p = PlantSlave::default();
    p.set_real(&perturbation_vrs(), &NOMINAL_PERTURBATION).unwrap();
    p.initialize().unwrap();
    p
}

struct AbiPlant {
    c: fmi2Component,
    _cb: Box<fmi2CallbackFunctions>,
}

impl AbiPlant {
    fn new() -> Self {
        let cb = Box::new(fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let (n, g, l) = (
            CString::new("bench").unwrap(),
            CString::new(generated::hypersonic_vehicle::GUID).unwrap(),
            CString::new("file:///tmp").unwrap(),
        );
        let c =
            unsafe { f::fmi2Instantiate(n.as_ptr(), fmi2Type_fmi2CoSimulation, g.as_ptr(), l.as_ptr(), &*cb, 0, 0) };
        let vr = perturbation_vrs();
        let v = NOMINAL_PERTURBATION;
        unsafe {
            f::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
            f::fmi2EnterInitializationMode(c);
            f::fmi2SetReal(c, vr.as_ptr(), vr.len(), v.as_ptr());
            f::fmi2ExitInitializationMode(c);
        }
        AbiPlant { c, _cb: cb }
    }
}

fn benches(c: &mut Criterion) {
    let inputs = reference_inputs();
    let n = inputs.len() - 1;
    let input_vr = [20u32, 21];

    // The plant persists across criterion's samples and cycles through the trajectory, so every
    // step weighs the same (a fresh plant per sample would over-weight the initial transient,
    // whose steps cost ~5x the average).
    let (mut p, mut k) = (new_plant_slave(), 0);
    c.bench_function("plant_dostep_5ms_direct", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                if k == n {
                    p = new_plant_slave();
                    k = 0;
                }
                let start = Instant::now();
                p.set_real(&input_vr, &inputs[k]).unwrap();
                p.do_step(k as f64 * H, H).unwrap();
                total += start.elapsed();
                k += 1;
            }
            total
        })
    });

    let (mut p, mut k) = (AbiPlant::new(), 0);
    c.bench_function("plant_dostep_5ms_c_abi", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                if k == n {
                    unsafe { f::fmi2FreeInstance(p.c) };
                    p = AbiPlant::new();
                    k = 0;
                }
                let start = Instant::now();
                let s1 = unsafe { f::fmi2SetReal(p.c, input_vr.as_ptr(), 2, inputs[k].as_ptr()) };
                let s2 = unsafe { f::fmi2DoStep(p.c, k as f64 * H, H, 1) };
                total += start.elapsed();
                assert!(s1 == 0 && s2 == 0);
                k += 1;
            }
            total
        })
    });
    unsafe { f::fmi2FreeInstance(p.c) };

    let mut direct = new_plant_slave();
    c.bench_function("getreal_one_value_direct", |b| b.iter(|| direct.get_real(black_box(1)).unwrap()));
    let abi = AbiPlant::new();
    let vr = 1u32;
    c.bench_function("getreal_one_value_c_abi", |b| {
        b.iter(|| {
            let mut v = 0.0;
            unsafe { f::fmi2GetReal(abi.c, &vr, 1, &mut v) };
            black_box(v)
        })
    });
    unsafe { f::fmi2FreeInstance(abi.c) };

    let mut ctrl = ControllerSlave::new(true);
    ctrl.initialize().unwrap();
    let xs: Vec<u32> = (0..11).collect();
    let x = [2402.45, 0.0064, 0.0, 26000.0, -0.0036, -11.06, 0.0, -0.29, 0.0, 0.75, 0.0];
    c.bench_function("controller_dostep_flexible", |b| {
        b.iter(|| {
            ctrl.set_real(&xs, black_box(&x)).unwrap();
            ctrl.do_step(0.0, H).unwrap();
            black_box(ctrl.u_out)
        })
    });
    c.bench_function("controller_design_at_init_flexible", |b| {
        b.iter(|| {
            let mut c = ControllerSlave::new(true);
            c.initialize().unwrap();
            black_box(c.u_out)
        })
    });
}

criterion_group!(fmu, benches);
criterion_main!(fmu);
