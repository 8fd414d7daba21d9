//! MODEL.md §13 sampled-data closed-loop verdicts at Ma 8 / 26 km, both orderings.

use waverider::analysis::{Weights, design, trim};
use waverider::model::{Params, Vehicle};
use waverider::sim::{Controller, Ordering, SimConfig, Verdict, simulate};

fn run(flex_plant: bool, flex_ctrl: bool, h: f64, ordering: Ordering) -> waverider::sim::SimResult {
    let plant = Vehicle::new(if flex_plant { Params::default() } else { Params::rigid() }).unwrap();
    let design_veh = Vehicle::new(if flex_ctrl { Params::default() } else { Params::rigid() }).unwrap();
    let lqr = design(&design_veh, 8.0, 26000.0, &Weights::default()).unwrap();
    let t = trim(&plant, 8.0, 26000.0).unwrap();
    let mut x0 = t.x;
    x0[0] += 10.0;
    x0[1] += 0.01;
    let cfg = SimConfig { step: h, ordering, ..SimConfig::default() };
    simulate(&plant, &t.x, &t.u, &x0, &Controller::Lqr(Box::new(lqr)), &cfg)
}

#[test]
fn verdicts_match_model_md() {
    for ordering in [Ordering::GaussSeidel, Ordering::Jacobi] {
        let r = run(false, false, 0.005, ordering);
        assert_eq!(r.verdict, Verdict::Converged, "{:?}", r.reason);
        let e = *r.errors.last().unwrap();
        assert!((e - 0.00438).abs() < 2e-5, "rigid e(30) = {e}");
        let r = run(true, true, 0.005, ordering);
        assert_eq!(r.verdict, Verdict::Converged, "{:?}", r.reason);
        let e = *r.errors.last().unwrap();
        let want = if ordering == Ordering::GaussSeidel { 0.048 } else { 0.0483 };
        assert!((e - want).abs() < 1e-4, "flex e(30) = {e}");
        let r = run(true, false, 0.005, ordering);
        assert_eq!(r.verdict, Verdict::Diverged);
        assert!((r.diverged_at.unwrap() - 0.320).abs() < 1e-9, "{:?}", r.diverged_at);
        let why = r.reason.unwrap();
        assert!(why.contains("elevator windward shock detaches"), "{why}");
    }
}
