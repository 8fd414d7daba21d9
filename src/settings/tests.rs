//! Tests of the run settings (`settings/mod.rs`): ranges, spellings, defaults, refusals.

use super::*;
use crate::model::atmosphere::ALTITUDE_MAX;

#[test]
fn ranges_and_spellings() {
    assert!(check_tolerance(1e-300).is_err() && check_tolerance(1e-14).is_ok() && check_tolerance(1e-3).is_ok());
    assert_eq!(
        check_tolerance(1e-2).unwrap_err().message(Spelling::Cli),
        "--tolerance 0.01: expected a number in [1e-14, 1e-3]"
    );
    assert_eq!(
        check_altitude(90000.0).unwrap_err().message(Spelling::Fmu),
        "h0 = 90000 is not allowed: expected an altitude in [0, 85999] m (the US 1976 atmosphere)"
    );
    assert!(check_altitude(ALTITUDE_MAX).is_ok() && check_altitude(-1.0).is_err());
    assert_eq!(STEP_MAX, 0.5);
}

/// The table's defaults are the library's.
#[test]
fn listed_defaults_are_the_defaults() {
    let cfg = SimConfig::default();
    let (shaping, iw) = (Shaping::default(), IntegralWeights::default());
    let want = [
        (Arg::Mach, DESIGN_MACH),
        (Arg::Altitude, DESIGN_ALTITUDE),
        (Arg::Step, cfg.step),
        (Arg::Duration, cfg.duration),
        (Arg::Tolerance, cfg.integrator.tolerance),
        (Arg::RateV, shaping.rate_v),
        (Arg::RateH, shaping.rate_h),
        (Arg::QIntV, iw.q_int_v),
        (Arg::QIntH, iw.q_int_h),
        (Arg::Perturbation(2), 0.0),
    ];
    for (arg, v) in want {
        let s = SIMULATE_SETTINGS.iter().find(|s| s.arg == arg).unwrap();
        assert_eq!(s.default.parse::<f64>().unwrap(), v, "{arg:?}");
    }
    let dv0 = SIMULATE_SETTINGS.iter().find(|s| s.arg == Arg::Perturbation(0)).unwrap();
    assert!(dv0.default.starts_with(&format!("{} ", NOMINAL_PERTURBATION[0])));
    let (dm, dh) = default_grid();
    let grid = |a: Arg| parse_range(SIMULATE_SETTINGS.iter().find(|s| s.arg == a).unwrap().default).unwrap();
    assert_eq!((grid(Arg::GridMach), grid(Arg::GridAltitude)), (dm, dh));
    assert_eq!(ALTITUDE_MAX, 85999.0, "the table's and messages' 85999");
    assert_eq!(crate::analysis::margins::DEFAULT_STEP, cfg.step, "the margins' default step is the run's");
}

#[test]
fn refusals() {
    let s = RunSettings { rate_v: Some(-5.0), ..Default::default() };
    let e = s.validate(Purpose::Simulate).unwrap_err();
    assert_eq!(
        e.message(Spelling::Cli),
        "--rate-v -5: applies to a tracking run only (--controller lqi-rigid, lqi-flexible or lqi-scheduled)"
    );
    let s = RunSettings { q_int_v: Some(f64::NAN), ..Default::default() };
    assert_eq!(
        s.validate(Purpose::Lqr).unwrap_err().message(Spelling::Python),
        "q_int_v NaN: applies with integral action only (integral=True, or an lqi-* controller)"
    );
    let s = RunSettings { model: Some(Model::Rigid), plant: Some(Model::Flexible), ..Default::default() };
    assert_eq!(
        s.validate(Purpose::Simulate).unwrap_err().message(Spelling::Cli),
        "--rigid together with --plant is ambiguous: --rigid means --plant rigid and a controller on the rigid model; give --plant and --controller instead"
    );
    match (RunSettings { model: Some(Model::Rigid), ..Default::default() }).validate(Purpose::Simulate).unwrap() {
        Validated::Regulate { scenario, .. } => {
            assert_eq!(scenario.plant.modes, 0);
            assert!(matches!(scenario.drive, Drive::Lqr { ref design, .. } if design.modes == 0));
        }
        v => panic!("{v:?}"),
    }
    // The defaults are the nominal scenario, bit for bit.
    match RunSettings::default().validate(Purpose::Simulate).unwrap() {
        Validated::Regulate { scenario, config } => {
            assert_eq!(scenario, Scenario::nominal(true, Some(true)));
            assert_eq!(config, SimConfig::default());
        }
        v => panic!("{v:?}"),
    }
}

/// The inputs, the output limits and the integrator's step budget have one range each, the one
/// the plant and controller FMUs, the `--inputs` table and the native tracking controller use.
#[test]
fn inputs_limits_and_step_budget() {
    assert!(input_range(0, 0.0).is_ok() && input_range(0, 1.5).is_ok());
    assert_eq!(input_range(0, -1e-9), Err("a finite fuel equivalence ratio >= 0"));
    assert!(input_range(0, f64::NAN).is_err() && input_range(1, f64::INFINITY).is_err());
    assert!(input_range(1, -0.4).is_ok());
    assert_eq!(
        check_input(0, -1.0).unwrap_err().message(Spelling::Fmu),
        "phi = -1 is not allowed: expected a finite fuel equivalence ratio >= 0"
    );

    assert!(check_limits(&crate::sim::tracking::OUTPUT_LIMITS).is_ok());
    assert_eq!(
        check_limits(&[-0.1, 2.0, -0.5, 1.2]).unwrap_err().message(Spelling::Fmu),
        "phi_min = -0.1 is not allowed: expected a finite number >= 0 (phi >= 0)"
    );
    assert_eq!(
        check_limits(&[0.0, 2.0, 0.5, 0.2]).unwrap_err().message(Spelling::Fmu),
        "delta_e_max = 0.2 is not allowed: expected a number >= delta_e_min = 0.5"
    );
    assert!(check_limits(&[0.0, f64::NAN, -0.5, 1.2]).is_err());
    // The native controller takes the same rule: a negative phi_min was accepted there before.
    let veh = crate::model::Vehicle::new(crate::model::Params::rigid()).unwrap();
    let lqi = crate::analysis::design_lqi(&veh, 8.0, 26000.0, &Default::default(), &Default::default()).unwrap();
    let law = crate::sim::tracking::Law::Single(Box::new(lqi));
    let e = crate::sim::tracking::LqiController::new(law, [-0.1, 2.0, -0.5, 1.2]).err().unwrap();
    assert!(e.contains("phi_min = -0.1 is not allowed"), "{e}");

    assert_eq!(check_integrator_steps(1).unwrap(), 1);
    assert_eq!(
        check_integrator_steps(0).unwrap_err().message(Spelling::Fmu),
        "max_steps = 0 is not allowed: expected an integer >= 1"
    );
}
