//! Issue 11: integral action, command shaping, gain scheduling and the maneuvers of scenarios
//! (a) and (b), all on the flexible plant in the native loop (sim::tracking).

use waverider::analysis::schedule::{Schedule, default_grid, scheduling_mach};
use waverider::analysis::{IntegralWeights, Weights, design_lqi};
use waverider::model::{Params, State, Vehicle};
use waverider::sim::tracking::LawSpec;
use waverider::sim::tracking::{
    HORIZON_A, HORIZON_B, Law, OUTPUT_LIMITS, STEADY_H, STEADY_V, StepKind, TrackingResult, TrackingScenario,
    VerdictReference, simulate_tracking,
};
use waverider::sim::{LqiController, Segment, SimConfig};

fn fly(s: &TrackingScenario, duration: f64) -> TrackingResult {
    let cfg = SimConfig { duration, ..SimConfig::default() };
    s.run(&cfg).unwrap().1
}

/// Over the last `window` seconds: max |v − v_ref| and max |h − h_ref|.
fn settled_errors(r: &TrackingResult, window: f64) -> (f64, f64) {
    let t_end = *r.sim.times.last().unwrap();
    let mut e = (0.0f64, 0.0f64);
    for k in 0..r.sim.times.len() {
        if r.sim.times[k] >= t_end - window {
            e.0 = e.0.max((r.sim.states[k][0] - r.v_ref[k]).abs());
            e.1 = e.1.max((r.sim.states[k][3] - r.h_ref[k]).abs());
        }
    }
    e
}

/// Half a unit of the last digit of `printed` ("19.2" → 0.05, "2.5e-6" → 5e-8, "112" → 0.5).
fn half_unit(printed: &str) -> f64 {
    let (m, e) = printed.split_once('e').map_or((printed, 0), |(m, e)| (m, e.parse::<i32>().unwrap()));
    let decimals = m.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    0.5 * 10f64.powi(e - decimals)
}

/// `got` rounds to the figure the README prints: |got − printed| ≤ half a unit of its last digit.
fn pin(what: &str, got: Option<f64>, printed: &str) {
    if printed == "–" {
        assert!(got.is_none(), "{what}: README prints –, got {got:?}");
        return;
    }
    let want: f64 = printed.parse().unwrap();
    let got = got.unwrap_or_else(|| panic!("{what}: README prints {printed}, got None"));
    assert!(
        (got - want).abs() <= half_unit(printed) * (1.0 + 1e-9),
        "{what}: {got} does not round to the README's {printed}"
    );
}

/// The README itself, so that its figures cannot drift from the code.
const README: &str = include_str!("../docs/envelope.md");

/// The body of the code block of docs/envelope.md marked `<!-- run-by: tests/tracking.rs block=ID -->`
/// (the marker on the last non-blank line before its fence; tests/python/docblocks.py's rule, which
/// tests/python/test_docs.py checks every marker against). Rust cannot call the Python helper, so
/// this is a second reading of the same rule, kept on purpose and kept to what envelope.md's
/// blocks use (a backtick fence at the start of its line); test_docs.py's check that every
/// run-by block=ID exists by docblocks' rule guards it.
fn doc_block(id: &str) -> &'static str {
    let marker = format!("<!-- run-by: tests/tracking.rs block={id} -->");
    let hits: Vec<_> = README.match_indices(&marker).collect();
    assert_eq!(hits.len(), 1, "docs/envelope.md: {} blocks marked block={id}", hits.len());
    let rest = README[hits[0].0 + marker.len()..].trim_start();
    let fence = rest.lines().next().unwrap_or("");
    assert!(fence.starts_with("```"), "docs/envelope.md block={id}: no fence after its marker");
    let body = &rest[fence.len() + 1..];
    let end = body.find("\n```").unwrap_or_else(|| panic!("docs/envelope.md block={id}: unclosed"));
    &body[..end + 1]
}

/// The README's tracking table ("Flying the envelope"): the label that starts each row, in the
/// order of [`TrackingScenario::readme`].
const ROW_LABELS: [&str; 5] =
    ["(a) +30 m/s", "(a) +600 m", "(a) both", "(b) Ma 7.5 / 25 km → Ma 8.5 / 27 km", "(b) the same"];

/// The cells of the one README table row whose first cell starts with `label`.
fn readme_row(label: &str) -> Vec<&'static str> {
    let rows: Vec<&str> = README.lines().filter(|l| l.starts_with(&format!("| {label}"))).collect();
    assert_eq!(rows.len(), 1, "README: one table row labelled {label:?}, found {rows:?}");
    rows[0].trim().trim_matches('|').split(" | ").map(str::trim).collect()
}

/// The figures of README row `row` as printed: final |v − v_ref|, final |h − h_ref|, settling
/// v, settling h, overshoot v, overshoot h, peak |v − v_ref|, peak |h − h_ref| (units dropped),
/// peak |α − α_r|, detachment margin; and its controller and limit-bound cells.
fn readme_figures(row: usize) -> ([&'static str; 10], &'static str, &'static str) {
    let c = readme_row(ROW_LABELS[row]);
    assert_eq!(c.len(), 10, "README row {:?}: {c:?}", ROW_LABELS[row]);
    let pair = |cell: &'static str| -> [&'static str; 2] {
        let v: Vec<&str> = cell.split(" / ").map(|p| p.split_whitespace().next().unwrap_or("")).collect();
        assert_eq!(v.len(), 2, "README row {:?}: cell {cell:?} is not A / B", ROW_LABELS[row]);
        [v[0], v[1]]
    };
    let (s, o, p) = (pair(c[4]), pair(c[5]), pair(c[6]));
    ([c[2], c[3], s[0], s[1], o[0], o[1], p[0], p[1], c[7], c[8]], c[1], c[9])
}

/// Pin run `r` to README row `row`: each figure to half a unit of its last printed digit, the
/// controller to the one `waverider scenario --json` lists, "no" limit bound.
fn pin_row(row: usize, r: &TrackingResult) {
    let (p, controller, limit) = readme_figures(row);
    let name = ROW_LABELS[row];
    let m = &r.tracking;
    let got = [
        Some(m.v_error),
        Some(m.h_error),
        m.settling_time_v,
        m.settling_time_h,
        m.overshoot_v,
        m.overshoot_h,
        Some(m.peak_v_error),
        Some(m.peak_h_error),
        Some(m.peak_alpha_error),
        Some(m.detachment_margin),
    ];
    for (k, what) in [
        "v_error",
        "h_error",
        "settling_v",
        "settling_h",
        "overshoot_v",
        "overshoot_h",
        "peak_v",
        "peak_h",
        "peak_alpha",
        "margin",
    ]
    .iter()
    .enumerate()
    {
        pin(&format!("{name} {what}"), got[k], p[k]);
    }
    let listed = &listed_scenarios()[row];
    assert!(
        controller.starts_with(listed["controller"].as_str().unwrap()),
        "{name}: README {controller:?} vs {listed}"
    );
    assert_eq!((limit, m.limit_bound), ("no", false), "{name}: limit bound");
}

/// `waverider scenario --json`'s `tracking` list (the binary's own output).
fn listed_scenarios() -> Vec<serde_json::Value> {
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_waverider")).args(["scenario", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["tracking"].as_array().unwrap().clone()
}

/// The README's `waverider simulate` lines of the tracking rows are, in order, the command lines
/// `waverider scenario --json` prints for [`TrackingScenario::readme`] (which the binary checks
/// by parsing each back into the same scenario), and each table row is labelled as the comment
/// of its command says.
#[test]
fn readme_commands_are_the_listed_scenarios() {
    let listed = listed_scenarios();
    let names: Vec<&str> = TrackingScenario::readme().unwrap().iter().map(|(n, _, _)| *n).collect();
    assert_eq!(listed.iter().map(|t| t["name"].as_str().unwrap()).collect::<Vec<_>>(), names);
    let readme_cmds: Vec<&str> = doc_block("tracking-commands")
        .lines()
        .filter(|l| l.starts_with("waverider simulate") && l.contains("--rate-v") && l.contains("   # ("))
        .collect();
    assert_eq!(readme_cmds.len(), listed.len(), "{readme_cmds:#?}");
    for (row, (line, t)) in readme_cmds.iter().zip(&listed).enumerate() {
        let (cmd, comment) = line.split_once("   # ").unwrap();
        assert_eq!(cmd.trim_end(), t["simulate"].as_str().unwrap(), "README command of {}", t["name"]);
        assert!(!t["simulate"].as_str().unwrap().is_empty());
        // The table row of this command exists (readme_row asserts exactly one).
        let c = readme_row(ROW_LABELS[row]);
        assert!(c[1].starts_with(t["controller"].as_str().unwrap()), "{comment}: {c:?}");
    }
}

/// Scenario (a) at Ma 8 / 26 km, single-point flexible LQI, shaped commands: +30 m/s, +600 m
/// and both. Zero steady-state error once settled (the last 20 s of 150 s), no limit bound,
/// no divergence, "converged" at the commanded condition; the metrics are the README's.
#[test]
fn scenario_a_zero_steady_state_error() {
    let readme = TrackingScenario::readme().unwrap();
    for (row, kind) in [StepKind::Velocity, StepKind::Altitude, StepKind::Both].into_iter().enumerate() {
        // The README's scenarios (what `waverider scenario --json` prints) are issue 11's (a):
        // from the flexible trim at Ma 8 / 26 km, at t = 1 s +30 m/s, +600 m or both, 150 s.
        let (name, sc, horizon) = &readme[row];
        let (dv, dh) = [(30.0, 0.0), (0.0, 600.0), (30.0, 600.0)][row];
        let v0 = 8.0 * waverider::model::atmosphere::us76(26000.0).unwrap().a;
        assert_eq!((sc.mach, sc.altitude, *horizon, &sc.law), (8.0, 26000.0, 150.0, &LawSpec::Single), "{name}");
        assert_eq!(sc.profile, vec![Segment { time: 1.0, v: v0 + dv, h: 26000.0 + dh }], "{name}");
        assert!(sc.plant == Params::default() && sc.design == Params::default() && sc.perturbation == [0.0; 5]);
        let r = fly(sc, HORIZON_A);
        let m = &r.tracking;
        eprintln!("scenario (a) {kind:?}: {}", serde_json::to_string(m).unwrap());
        assert!(r.sim.diverged_at.is_none(), "{kind:?}: {:?}", r.sim.reason);
        assert_eq!(r.sim.verdict.as_str(), "converged", "{kind:?}");
        assert_eq!(r.sim.times.last().copied(), Some(HORIZON_A));
        let (ev, eh) = settled_errors(&r, 20.0);
        assert!(ev <= STEADY_V && eh <= STEADY_H, "{kind:?}: settled errors {ev} m/s, {eh} m");
        assert!(m.v_error <= STEADY_V && m.h_error <= STEADY_H);
        assert!(r.warnings.is_empty());
        assert_eq!(r.verdict_reference, VerdictReference::Path);
        pin_row(row, &r);
    }
}

/// Scenario (b): Ma 7.5 / 25 km → Ma 8.5 / 27 km within 200 s. The scheduled LQI (default grid,
/// flexible design model) flies it without Discard, without a limit bound and without a clamp of
/// the schedule, and is "converged" at the commanded condition. The single-point LQI designed
/// at the start flies it too (the integrators absorb the trim change), but it still lags the climb
/// ramp by 40–43 m from t = 50 s to the ramp's end and has not settled at 200 s: it ends 1.15 m from the altitude
/// target ("bounded": e(T) = 0.115 > 0.1), where the scheduled one catches up by t = 50 s. No
/// elevator kick at the ramp ends (no ḣ_ref feedforward): δe moves by less than 1e-4 rad per
/// 5 ms step. The metrics are the README's.
#[test]
fn scenario_b_climb_and_accelerate() {
    let readme = TrackingScenario::readme().unwrap();
    // Issue 11's (b): Ma 7.5 / 25 km to Ma 8.5 / 27 km commanded at t = 1 s, 200 s, scheduled on
    // the default grid (Ma 7-9 step 0.5 x 24-30 km step 1 km) and single point.
    let v1 = 8.5 * waverider::model::atmosphere::us76(27000.0).unwrap().a;
    let grid = LawSpec::Scheduled {
        machs: vec![7.0, 7.5, 8.0, 8.5, 9.0],
        altitudes: (24..=30).map(|k| 1000.0 * k as f64).collect(),
    };
    for (row, name, law) in [(3, "b_scheduled", grid), (4, "b_single_point", LawSpec::Single)] {
        let (n, sc, horizon) = &readme[row];
        assert_eq!((*n, sc.mach, sc.altitude, *horizon, &sc.law), (name, 7.5, 25000.0, 200.0, &law));
        assert_eq!(sc.profile, vec![Segment { time: 1.0, v: v1, h: 27000.0 }], "{name}");
        assert!(sc.plant == Params::default() && sc.design == Params::default() && sc.perturbation == [0.0; 5]);
    }
    let s = fly(&readme[3].1, HORIZON_B);
    let single = fly(&readme[4].1, HORIZON_B);
    eprintln!("scenario (b) scheduled: {} {}", s.sim.verdict.as_str(), serde_json::to_string(&s.tracking).unwrap());
    eprintln!(
        "scenario (b) single point: {} {}",
        single.sim.verdict.as_str(),
        serde_json::to_string(&single.tracking).unwrap()
    );
    let mut kicks = vec![];
    for r in [&s, &single] {
        assert!(r.sim.diverged_at.is_none() && r.sim.domain_error.is_none(), "{:?}", r.sim.reason);
        assert_eq!(r.sim.times.last().copied(), Some(HORIZON_B));
        assert!(!r.tracking.limit_bound);
        let kick = r.sim.inputs.windows(2).map(|w| (w[1][1] - w[0][1]).abs()).fold(0.0, f64::max);
        eprintln!("largest delta_e change per step {kick}");
        kicks.push(kick);
    }
    // The README's largest change of delta_e per 5 ms step, over both runs.
    pin("largest delta_e step", Some(kicks[0].max(kicks[1])), readme_figure("between two 5 ms steps in (b) is "));
    // The single point's e(T) from the trim at the final command, as the README prints it.
    pin("single point e(T)", single.sim.errors.last().copied(), readme_figure("(\"bounded\": e(T) = "));
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert_eq!(s.sim.verdict.as_str(), "converged");
    assert_eq!(single.sim.verdict.as_str(), "bounded");
    assert!(single.tracking.h_error > s.tracking.h_error);
    pin_row(3, &s);
    pin_row(4, &single);
    // The altitude lag on the ramp (t = 1..101 s), as the README describes it.
    let lag = |r: &TrackingResult, a: f64, b: f64| {
        let e: Vec<f64> = (0..r.sim.times.len())
            .filter(|&k| (a..=b).contains(&r.sim.times[k]))
            .map(|k| r.sim.states[k][3] - r.h_ref[k])
            .collect();
        (e.iter().copied().fold(f64::INFINITY, f64::min), e.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let (lo, hi) = lag(&single, 50.0, 101.0);
    assert!(lo >= -43.0 && hi <= -40.0, "single point lags {lo}..{hi} m from t = 50 s to the ramp's end");
    let (lo, hi) = lag(&s, 50.0, 101.0);
    assert!(lo >= -3.0 && hi <= 3.0, "scheduled {lo}..{hi} m from t = 50 s to the ramp's end");
    // Both lag about 100 m in the ramp's first 15 s.
    assert!((lag(&s, 1.0, 15.0).0 + 95.8).abs() <= 0.05 && (lag(&single, 1.0, 15.0).0 + 101.0).abs() <= 0.5);
}

/// The tracking verdict is measured from the reference path x_r(t), the plant's trim at the
/// reference: e_final compares the end state with the plant's trim at the final command (here
/// solved directly, independently of the path's continuation), not with the start trim, from
/// which the +30 m/s, +600 m run ends 3 and 60 scale units away. Along the ramp x_r(t) is the
/// plant's trim at (v_ref(t), h_ref(t)) to the interpolation's accuracy.
#[test]
fn tracking_verdict_is_measured_from_the_reference() {
    use waverider::sim::verdict::scaled_error;
    let sc = TrackingScenario::step_a(StepKind::Both).unwrap();
    let (st, r) = sc.run(&SimConfig { duration: HORIZON_A, ..SimConfig::default() }).unwrap();
    let (vf, hf) = st.command.final_target();
    let a = waverider::model::atmosphere::us76(hf).unwrap().a;
    let final_trim = waverider::analysis::trim(&st.plant, vf / a, hf).unwrap();
    let end = r.sim.states.last().unwrap();
    let e_final = *r.sim.errors.last().unwrap();
    let want = scaled_error(end, &final_trim.x, 11);
    assert!((e_final - want).abs() <= 1e-6, "e_final {e_final} vs {want} from the trim at the final command");
    assert!(e_final < 0.01 && r.sim.verdict.as_str() == "converged");
    assert!(scaled_error(end, &st.trim.x, 11) > 59.0, "from the start trim the run is 60 units off");
    // Mid-ramp (t = 20 s: v_ref, h_ref both ramping), x_r against a direct trim at the reference.
    let k = r.sim.times.iter().position(|t| (*t - 20.0).abs() < 1e-9).unwrap();
    let (v, h) = (r.v_ref[k], r.h_ref[k]);
    let direct = waverider::analysis::trim(&st.plant, v / waverider::model::atmosphere::us76(h).unwrap().a, h).unwrap();
    let xr = r.x_ref[k];
    assert!((xr[0] - v).abs() < 1e-9 && (xr[3] - h).abs() < 1e-9);
    assert!(scaled_error(&xr, &direct.x, 11) < 1e-3, "{:?} vs {:?}", xr, direct.x);
    assert!(r.x_ref.len() == r.sim.times.len());
    // The peak |α − α_r| is |α − α*| at some row, α* of a direct trim at that row's reference
    // (to the path's interpolation accuracy), and no row of a direct-trim sample exceeds it.
    let peak = r.tracking.peak_alpha_error;
    let direct_alpha = |k: usize| {
        let (v, h) = (r.v_ref[k], r.h_ref[k]);
        let a = waverider::model::atmosphere::us76(h).unwrap().a;
        waverider::analysis::trim(&st.plant, v / a, h).unwrap().x[1]
    };
    let k_peak = (0..r.sim.times.len()).find(|&k| (r.sim.states[k][1] - r.x_ref[k][1]).abs() == peak).unwrap();
    let at_peak = (r.sim.states[k_peak][1] - direct_alpha(k_peak)).abs();
    assert!(
        (at_peak - peak).abs() < 1e-5,
        "peak {peak} at t = {} vs {at_peak} from a direct trim",
        r.sim.times[k_peak]
    );
    for t in [5.0, 10.0, 30.0, 60.0] {
        let k = r.sim.times.iter().position(|s| (*s - t).abs() < 1e-9).unwrap();
        assert!((r.sim.states[k][1] - direct_alpha(k)).abs() <= peak + 1e-5, "t = {t}");
    }
}

/// No bump: with a constant reference the scheduled law (K, x*, u*) is constant, so u is affine
/// in the state, also as the state's Mach number crosses the cell boundary Ma 8 (from 7.95 to
/// 8.05 at 26.5 km): consecutive outputs differ by no more than the gain times the state step.
/// And as the reference itself crosses a boundary, K, x* and u* change continuously: their
/// jump over ±ε shrinks in proportion to ε.
#[test]
fn schedule_has_no_bump() {
    let design = Vehicle::new(Params::default()).unwrap();
    let (m, h) = default_grid();
    let sched =
        Schedule::design(&design, &m, &h, &Weights::default(), &IntegralWeights::default(), &OUTPUT_LIMITS).unwrap();
    // Ma 9 / 24 km has no flexible trim (the elevator's shock detaches along the branch); the
    // other 34 points have a trim and a stabilizing design.
    assert_eq!(sched.flyable_count(), 34);
    let bad = sched.points[4 * h.len()].as_ref().unwrap_err();
    assert!(bad.contains("no trim at Mach 9, h = 24000") && bad.contains("elevator windward"), "{bad}");
    assert!(sched.max_closed_loop_re() < 0.0);
    let h_ref = 26500.0;
    let a = waverider::model::atmosphere::us76(h_ref).unwrap().a;
    let p = sched.interpolate(8.0, h_ref).unwrap();
    let mut ctrl = LqiController::new(Law::Scheduled(Box::new(sched.clone())), OUTPUT_LIMITS).unwrap();
    let v_ref = 8.0 * a;
    // Scheduled on the reference: with the reference fixed, u is affine in the state across the
    // cell boundary at Ma 8 (the state's Mach goes 7.95 .. 8.05): u(x) − u(x0) = K (x − x0)
    // exactly, with K the gain interpolated at the reference. By construction no state can make
    // it jump; a scheduling on the measured Mach would fail this.
    let mut x0: State = p.x_trim;
    x0[0] = 7.95 * a;
    let u0 = ctrl.try_step(&x0, v_ref, h_ref, 0.0).unwrap();
    for i in 1..=200 {
        let mut x: State = p.x_trim;
        x[0] = (7.95 + 0.1 * i as f64 / 200.0) * a;
        x[1] += 1e-4 * i as f64;
        x[3] += 0.5 * i as f64;
        let u = ctrl.try_step(&x, v_ref, h_ref, 0.0).unwrap();
        for r in 0..2 {
            let want: f64 = (0..p.k.ncols().min(11)).map(|j| p.k[(r, j)] * (x[j] - x0[j])).sum();
            let got = u[r] - u0[r];
            assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()), "i = {i}, row {r}: {got} vs {want}");
        }
    }
    // The reference across Ma 8 and across 26 km: continuity of the interpolation.
    for (m0, h0) in [(8.0, 26500.0), (7.7, 26000.0)] {
        let mut jumps = vec![];
        for eps in [1e-3, 1e-5] {
            let hs = if m0 == 8.0 { (0.0, 0.0) } else { (-eps * 1000.0, eps * 1000.0) };
            let ms = if m0 == 8.0 { (-eps, eps) } else { (0.0, 0.0) };
            let lo = sched.interpolate(m0 + ms.0, h0 + hs.0).unwrap();
            let hi = sched.interpolate(m0 + ms.1, h0 + hs.1).unwrap();
            let dk = (&hi.k - &lo.k).abs().max() / lo.k.abs().max();
            let du = (hi.u_trim - lo.u_trim).abs().max();
            let dx = (hi.x_trim - lo.x_trim).abs().max();
            jumps.push((dk, du, dx));
        }
        // 100x smaller ε, about 100x smaller jump (linear interpolation, no step).
        assert!(jumps[1].0 <= jumps[0].0 / 50.0 + 1e-15, "{jumps:?}");
        assert!(jumps[1].1 <= jumps[0].1 / 50.0 + 1e-15, "{jumps:?}");
        assert!(jumps[1].2 <= jumps[0].2 / 50.0 + 1e-12, "{jumps:?}");
    }
    assert!(ctrl.warnings().is_empty());
}

/// Grid points without trim, or whose trim input is outside the controller limits, are not
/// flyable (their cause is kept); near them, and outside the grid, the controller clamps and logs
/// one warning.
#[test]
fn schedule_clamps_near_unflyable_points() {
    let design = Vehicle::new(Params::default()).unwrap();
    let (machs, alts) = default_grid();
    let (w, iw) = (Weights::default(), IntegralWeights::default());
    let sched = Schedule::design(&design, &machs, &alts, &w, &iw, &OUTPUT_LIMITS).unwrap();
    // The cell Ma 8.5..9 × 24..25 km has the unflyable corner Ma 9 / 24 km.
    let p = sched.interpolate(8.9, 24200.0).unwrap();
    assert!(p.clamped.as_deref().unwrap().contains("non-flyable"), "{:?}", p.clamped);
    // Clamped into the nearest flyable cell: the one above (24..25 km is not, 25..26 km is).
    let edge = sched.interpolate(8.9, 25000.0).unwrap();
    assert!(edge.clamped.is_none());
    assert!((p.u_trim - edge.u_trim).abs().max() < 1e-12, "clamped onto h = 25 km");
    let out = sched.interpolate(9.4, 26000.0).unwrap();
    assert!(out.clamped.as_deref().unwrap().contains("outside the design grid"));
    let inside = sched.interpolate(7.2, 25000.0).unwrap();
    assert!(inside.clamped.is_none());
    let mut ctrl = LqiController::new(Law::Scheduled(Box::new(sched)), OUTPUT_LIMITS).unwrap();
    let x = inside.x_trim;
    for (mach, h) in [(8.9, 24200.0), (8.95, 24100.0), (9.5, 26000.0), (7.2, 25000.0)] {
        ctrl.try_step(&x, mach * waverider::model::atmosphere::us76(h).unwrap().a, h, 0.005).unwrap();
    }
    assert_eq!(ctrl.warnings().len(), 1, "{:?}", ctrl.warnings());
    assert!((scheduling_mach(2392.4513, 26000.0).unwrap() - 8.0).abs() < 1e-5);
    // A trim input outside the limits makes a point unflyable too: φ* rises with Mach
    // (0.27 at Ma 7.5 / 25 km, 0.37 at Ma 9 / 28 km).
    let tight = [0.0, 0.32, -0.5, 1.2];
    let s2 = Schedule::design(&design, &[7.5, 9.0], &[25000.0, 28000.0], &w, &iw, &tight).unwrap();
    assert!(s2.points[0].is_ok());
    assert!(s2.points[3].as_ref().unwrap_err().contains("outside the controller limits"));
}

/// Conditional integration in both directions of both outputs: a tracking error drives the
/// unlimited output of φ or δe up or down past a limit set 0.001 from its trim value. While it
/// binds, each integrator whose increment would push the bound output further out holds, the
/// others integrate, and the unlimited controller integrates all; once the error is gone the
/// limited output is back at the trim (no windup to unwind).
#[test]
fn anti_windup_holds_the_integrator_in_both_directions() {
    let design = Vehicle::new(Params::default()).unwrap();
    let l = design_lqi(&design, 8.0, 26000.0, &Weights::default(), &IntegralWeights::default()).unwrap();
    let n = l.n;
    let wide = [0.0, 10.0, -10.0, 10.0]; // phi >= 0: the run settings' output limits (settings::check_limits)
    let x = l.x_trim;
    let mut seen = vec![];
    for out in 0..2 {
        for dir in [1.0, -1.0] {
            // The reference offset that moves this output furthest in this direction.
            let offsets = [(30.0, 0.0), (-30.0, 0.0), (0.0, 600.0), (0.0, -600.0)];
            let raw = |off: (f64, f64)| {
                let mut c = LqiController::new(Law::Single(Box::new(l.clone())), wide).unwrap();
                c.try_step(&x, l.x_trim[0] + off.0, l.x_trim[3] + off.1, 0.0).unwrap()[out] - l.u_trim[out]
            };
            let off = offsets.into_iter().max_by(|a, b| (dir * raw(*a)).total_cmp(&(dir * raw(*b)))).unwrap();
            assert!(dir * raw(off) > 0.01, "output {out} dir {dir}: {}", raw(off));
            let mut limits = wide;
            limits[2 * out + usize::from(dir > 0.0)] = l.u_trim[out] + dir * 0.001;
            let mut limited = LqiController::new(Law::Single(Box::new(l.clone())), limits).unwrap();
            let mut free = LqiController::new(Law::Single(Box::new(l.clone())), wide).unwrap();
            let (v_ref, h_ref) = (l.x_trim[0] + off.0, l.x_trim[3] + off.1);
            for _ in 0..100 {
                let u = limited.try_step(&x, v_ref, h_ref, 0.01).unwrap();
                free.try_step(&x, v_ref, h_ref, 0.01).unwrap();
                assert_eq!(u[out], l.u_trim[out] + dir * 0.001, "output {out} dir {dir}: held at its limit");
            }
            assert!(limited.limit_bound() && !free.limit_bound());
            // The increment of integrator j over the run: −offset · 1 s.
            let inc = [-off.0, -off.1];
            for (j, &inc_j) in inc.iter().enumerate() {
                let pushes_out = inc_j != 0.0 && (l.k[(out, n + j)] * inc_j).signum() == dir;
                let want = if pushes_out { 0.0 } else { inc_j };
                assert!(
                    (limited.integrators()[j] - want).abs() < 1e-9,
                    "output {out} dir {dir} int {j}: {:?}",
                    limited.integrators()
                );
                assert!((free.integrators()[j] - inc_j).abs() < 1e-9);
                if pushes_out {
                    seen.push((out, dir));
                }
            }
            let u = limited.try_step(&x, l.x_trim[0], l.x_trim[3], 0.01).unwrap();
            assert!((u - l.u_trim).abs().max() < 1e-12, "back at the trim once the error is gone");
        }
    }
    assert_eq!(seen.len(), 4, "every output and direction held an integrator: {seen:?}");
    // Both references off at once ((±10 m/s, ±200 m)): while the output is bound, the
    // integrator whose increment pushes it further out holds and the other integrates, step by
    // step (the integrating one may bring the output back inside, after which both integrate).
    let mut split = [0usize; 2];
    for out in 0..2 {
        for dir in [1.0, -1.0] {
            for (sv, sh) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                // Offsets small enough that the other bound (φ >= 0) never binds (asserted below).
                let (v_ref, h_ref) = (l.x_trim[0] + 10.0 * sv, l.x_trim[3] + 200.0 * sh);
                let mut limits = wide;
                let limit = l.u_trim[out] + dir * 0.001;
                limits[2 * out + usize::from(dir > 0.0)] = limit;
                let mut c = LqiController::new(Law::Single(Box::new(l.clone())), limits).unwrap();
                let inc = [0.01 * (x[0] - v_ref), 0.01 * (x[3] - h_ref)];
                for _ in 0..100 {
                    let before = c.integrators();
                    let u = c.try_step(&x, v_ref, h_ref, 0.01).unwrap();
                    let bound = u[out] == limit;
                    assert!(u[0] > wide[0], "out {out} dir {dir} refs ({sv}, {sh}): phi at its lower bound 0");
                    let held: Vec<bool> =
                        (0..2).map(|j| bound && (l.k[(out, n + j)] * inc[j]).signum() == dir).collect();
                    for j in 0..2 {
                        let want = before[j] + if held[j] { 0.0 } else { inc[j] };
                        assert!(
                            (c.integrators()[j] - want).abs() < 1e-12,
                            "out {out} dir {dir} refs ({sv}, {sh}) int {j}: held {held:?}"
                        );
                    }
                    if held[0] != held[1] {
                        split[out] += 1;
                    }
                }
            }
        }
    }
    assert!(split.iter().all(|&k| k > 0), "one integrator held while the other integrated, per output: {split:?}");
    // Bound, but the increment pulls the output back inside: the integrator unwinds. A wound-up
    // int_v holds φ above its limit while the speed is 5 m/s above the reference.
    let mut c = LqiController::new(Law::Single(Box::new(l.clone())), [0.0, l.u_trim[0] + 0.001, -10.0, 10.0]).unwrap();
    let wound = 0.5 / l.k[(0, n)];
    c.set_integrators([wound, 0.0]).unwrap();
    let mut xv = x;
    xv[0] += 5.0;
    let u = c.try_step(&xv, l.x_trim[0], l.x_trim[3], 0.01).unwrap();
    assert_eq!(u[0], l.u_trim[0] + 0.001);
    assert!((c.integrators()[0] - (wound + 0.05)).abs() < 1e-12, "{:?}", c.integrators());
}

/// A closed-loop run where a limit really binds: scenario (a)'s +30 m/s step with φ_max = 0.305
/// (the flexible trim needs φ* = 0.2913 and the 2 m/s² ramp about 0.015 more). φ saturates on the
/// ramp; with conditional integration the loop recovers without windup (no overshoot, settled
/// in 51 s, zero steady-state error), while the same run with the integrators always
/// integrating winds up ∫(v − v_ref) and overshoots by 20 % of the step, settling in 117 s.
#[test]
fn anti_windup_recovers_where_phi_binds_in_the_loop() {
    let fly_with = |hold: bool| {
        let mut s = TrackingScenario::step_a(StepKind::Velocity).unwrap();
        s.limits = [0.0, 0.305, -0.5, 1.2];
        let mut st = s.setup().unwrap();
        st.controller.set_conditional_integration(hold);
        let cfg = SimConfig { duration: HORIZON_A, ..SimConfig::default() };
        simulate_tracking(&st.plant, &st.trim, &st.x0, &mut st.controller, &mut st.command, &cfg)
    };
    let (held, wound) = (fly_with(true), fly_with(false));
    for r in [&held, &wound] {
        assert!(r.tracking.limit_bound && r.sim.diverged_at.is_none());
        assert!(r.sim.inputs.iter().filter(|u| u[0] == 0.305).count() > 1000, "phi binds for more than 5 s");
    }
    let (mh, mw) = (&held.tracking, &wound.tracking);
    eprintln!("held: {}\nwound up: {}", serde_json::to_string(mh).unwrap(), serde_json::to_string(mw).unwrap());
    assert!(mh.overshoot_v.unwrap() < 0.5 && mw.overshoot_v.unwrap() > 15.0, "{mh:?} {mw:?}");
    assert!(mh.settling_time_v.unwrap() < 60.0 && mw.settling_time_v.unwrap() > 100.0);
    assert!(mh.v_error <= STEADY_V && mh.h_error <= STEADY_H && held.sim.verdict.as_str() == "converged");
    assert!(mw.v_error > STEADY_V, "the wound-up run has not settled to the step's tolerance at 150 s");
}

/// `try_step` refuses what the LqiScheduled FMU must not fly (v_ref ≤ 0, NaN or infinite
/// references, a non-finite state or hold interval) with a message naming the value, and leaves
/// the controller as it was; `set_integrators` refuses a non-finite integrator state.
#[test]
fn lqi_refuses_bad_references() {
    let design = Vehicle::new(Params::default()).unwrap();
    let l = design_lqi(&design, 8.0, 26000.0, &Weights::default(), &IntegralWeights::default()).unwrap();
    let mut c = LqiController::new(Law::Single(Box::new(l.clone())), OUTPUT_LIMITS).unwrap();
    let x = l.x_trim;
    let (v, h) = (l.x_trim[0] + 10.0, l.x_trim[3]);
    c.try_step(&x, v, h, 0.01).unwrap();
    let before = c.clone();
    let mut nan_x = x;
    nan_x[7] = f64::NAN;
    for (x, v, h, dt, says) in [
        (x, 0.0, h, 0.01, "v_ref = 0 m/s"),
        (x, -5.0, h, 0.01, "v_ref = -5 m/s"),
        (x, f64::NAN, h, 0.01, "v_ref = NaN"),
        (x, f64::INFINITY, h, 0.01, "v_ref = inf"),
        (x, v, f64::NAN, 0.01, "h_ref = NaN"),
        (x, v, f64::NEG_INFINITY, 0.01, "h_ref = -inf"),
        (x, v, -50.0, 0.01, "h_ref = -50 m is not allowed: expected an altitude inside the US 1976 atmosphere"),
        (x, v, h, -0.01, "dt = -0.01"),
        (x, v, h, f64::NAN, "dt = NaN"),
        (nan_x, v, h, 0.01, "state eta2 = NaN"),
    ] {
        let e = c.try_step(&x, v, h, dt).unwrap_err();
        assert!(e.contains(says) && (e.contains("expected") || e.contains("not finite")), "{e}");
        assert_eq!(c, before, "{says}: the controller is unchanged");
    }
    // An integrator restore (the FMU's state) refuses a non-finite value and keeps the state.
    for (int, says) in [([f64::NAN, 0.0], "int_v = NaN"), ([0.0, f64::INFINITY], "int_h = inf")] {
        let e = c.set_integrators(int).unwrap_err();
        assert!(e.contains(says) && e.contains("expected a finite value"), "{e}");
        assert_eq!(c, before);
    }
    c.set_integrators([1.0, -2.0]).unwrap();
    assert_eq!(c.integrators(), [1.0, -2.0]);
}

/// The envelope (issue 11) follows the flexible branch down in altitude as MODEL.md (S-10.1)
/// does for its no-trim example: at Ma 8.2147, x_cg = −16.109 m, m = 2011 kg/m,
/// I_yy = 486 297 kg·m²/m the branch passes 22 800 m and ends before 22 775 m, where the
/// elevator's windward shock detaches; every point below shares that cause.
#[test]
fn envelope_follows_the_branch_to_its_end() {
    use waverider::analysis::envelope::{Options, envelope};
    let mut p = Params::default();
    p.set("x_cg", "-16.109").unwrap();
    p.set("m", "2011.0").unwrap();
    p.set("I_yy", "486297").unwrap();
    let alts: Vec<f64> = (0..=8).map(|k| 22600.0 + 25.0 * k as f64).chain([22984.0, 24000.0]).collect();
    let opt = Options { limits: OUTPUT_LIMITS, lqr: true, weights: Weights::default() };
    let env = envelope(&p, &[8.2147], &alts, &opt).unwrap();
    let at = |h: f64| env.points.iter().find(|q| q.altitude == h).unwrap();
    let p22984 = at(22984.0);
    assert!(p22984.trim && p22984.lqr);
    let u = p22984.u.unwrap();
    let x = p22984.x.as_ref().unwrap();
    // The continued branch is the trim of the direct solve there (tests/analysis.rs: α −0.051528,
    // φ 0.650930, δe 0.964575, η1 −28.1311 at 22 984.000 m; MODEL.md prints the branch at 22 984 m
    // to 5 digits, within the rounding of its h).
    let direct = waverider::analysis::trim(&Vehicle::new(p.clone()).unwrap(), 8.2147, 22984.0).unwrap();
    assert!((u[0] - direct.u[0]).abs() < 1e-9 && (u[1] - direct.u[1]).abs() < 1e-9);
    assert!((0..11).all(|i| (x[i] - direct.x[i]).abs() <= 1e-9 * direct.x[i].abs().max(1.0)));
    assert!((x[1] + 0.051528).abs() < 1e-6 && (u[0] - 0.650930).abs() < 1e-6 && (x[5] + 28.1311).abs() < 1e-4);
    assert!(at(22800.0).trim);
    for h in [22775.0, 22700.0, 22600.0] {
        let q = at(h);
        assert!(!q.trim && q.x.is_none());
        assert_eq!(q.cause.as_deref(), Some("elevator windward shock detaches"), "{h}: {:?}", q.detail);
    }
    // A trimmed point has its modes and thrust margin.
    let q = at(24000.0);
    assert!(q.short_period.unwrap() > 0.0 && q.aeroelastic.len() == 3);
    assert!(q.aeroelastic.iter().all(|m| m.frequency > 10.0 && m.damping > 0.0));
    assert!(q.thrust_margin.unwrap() > 0.0);
}

/// Thermal choking as a cause: at Ma 5 / 35 km the trim solve does not converge, and with φ at
/// the combustor's choking onset (the most thrust it gives) and α, δe balancing lift and moment
/// the vehicle still decelerates. At Ma 6 the same altitude trims, with a thrust margin that
/// shrinks as the altitude rises.
#[test]
fn envelope_reports_thermal_choking() {
    use waverider::analysis::envelope::{Options, envelope};
    let opt = Options { limits: OUTPUT_LIMITS, lqr: false, weights: Weights::default() };
    let env = envelope(&Params::default(), &[5.0, 6.0], &[34000.0, 35000.0, 36000.0], &opt).unwrap();
    let p = &env.points[1];
    assert_eq!((p.mach, p.altitude), (5.0, 35000.0));
    assert_eq!(p.cause.as_deref(), Some("thermal choking"), "{:?}", p.detail);
    assert!(p.detail.as_deref().unwrap().contains("cannot balance the drag"));
    let m: Vec<f64> = env.points[3..].iter().map(|q| q.thrust_margin.unwrap()).collect();
    assert!(env.points[3..].iter().all(|q| q.trim) && m[0] > m[1] && m[1] > m[2] && m[2] > 0.0, "{m:?}");
    assert!(env.points[3..].iter().all(|q| q.thrust_margin_status.as_deref() == Some("margin")));
    // Higher up the diagnosis (the trim's damped Newton in α, δe) resolves too: Ma 5 / 37 and
    // 38 km are thermal choking.
    let env = envelope(&Params::default(), &[5.0], &[37000.0, 38000.0], &opt).unwrap();
    for p in &env.points {
        assert_eq!(p.cause.as_deref(), Some("thermal choking"), "{}: {:?}", p.altitude, p.detail);
        assert!(p.thrust_margin.is_none() && p.thrust_margin_status.is_none());
    }
}

/// MODEL.md (S-7.5): at the Ma 8 / 26 km rigid trim state thermal choking sets in at φ = 0.8606,
/// so the envelope's thrust margin there is 0.8606 − φ* (to half a unit of the printed digit).
#[test]
fn thrust_margin_matches_model_md_choking_onset() {
    use waverider::analysis::envelope::{Options, envelope};
    let opt = Options { limits: OUTPUT_LIMITS, lqr: false, weights: Weights::default() };
    let env = envelope(&Params::rigid(), &[8.0], &[26000.0], &opt).unwrap();
    let p = &env.points[0];
    assert!(p.trim, "{:?}", p.detail);
    let phi = waverider::analysis::trim(&Vehicle::new(Params::rigid()).unwrap(), 8.0, 26000.0).unwrap().u[0];
    let margin = p.thrust_margin.expect("a margin");
    assert!((margin + phi - 0.8606).abs() <= 5e-5, "onset {} (margin {margin}, phi* {phi})", margin + phi);
}

/// The figure printed in the README right after `marker` (which must occur exactly once): the
/// next whitespace-separated token, without trailing punctuation.
fn readme_figure(marker: &str) -> &'static str {
    let hits: Vec<_> = README.match_indices(marker).collect();
    assert_eq!(hits.len(), 1, "README: {marker:?} occurs {} times", hits.len());
    let rest = &README[hits[0].0 + marker.len()..];
    rest.split_whitespace().next().unwrap().trim_end_matches([',', ';', ')', '.'])
}

/// Fly a README command line (`waverider ARGS   # comment`) with the binary: its JSON.
fn fly_readme_line(contains: &str) -> (serde_json::Value, &'static str) {
    let lines: Vec<&str> = doc_block("other-loops")
        .lines()
        .filter(|l| l.starts_with("waverider simulate") && l.contains(contains))
        .collect();
    assert_eq!(lines.len(), 1, "README: one command line with {contains:?}: {lines:?}");
    let (cmd, comment) = lines[0].split_once("   # ").unwrap();
    let args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_waverider")).args(&args).output().unwrap();
    assert!(out.status.success(), "{cmd}: {}", String::from_utf8_lossy(&out.stderr));
    (serde_json::from_slice(&out.stdout).unwrap(), comment)
}

/// The README's "Other loops" lines, run as printed, give the figures of their comments: the
/// rigid plant with `lqi-rigid` (settling and overshoot), the Jacobi ordering (the (a) "both"
/// row of the table, figure for figure), and a rigid design on the flexible plant (Discard at
/// the time printed, the elevator's windward shock).
#[test]
fn other_loops_match_the_readme() {
    let after = |comment: &'static str, marker: &str| -> [&'static str; 2] {
        let rest =
            &comment[comment.find(marker).unwrap_or_else(|| panic!("{comment}: no {marker:?}")) + marker.len()..];
        let t: Vec<&str> = rest.split_whitespace().collect();
        assert_eq!(t[1], "/", "{comment}");
        [t[0], t[2].trim_end_matches(',')]
    };
    let (rigid, comment) = fly_readme_line("--plant rigid --controller lqi-rigid");
    let m = &rigid["tracking"];
    assert_eq!(rigid["verdict"], "converged");
    let [sv, sh] = after(comment, "settling v / h = ");
    let [ov, oh] = after(comment, "overshoot v / h = ");
    pin("rigid settling v", m["settling_time_v"].as_f64(), sv);
    pin("rigid settling h", m["settling_time_h"].as_f64(), sh);
    pin("rigid overshoot v", m["overshoot_v"].as_f64(), ov);
    pin("rigid overshoot h", m["overshoot_h"].as_f64(), oh);

    let (jacobi, comment) = fly_readme_line("--ordering jacobi");
    assert!(comment.contains("(a) both row"), "{comment}");
    assert_eq!(jacobi["ordering"], "jacobi");
    let (p, _, _) = readme_figures(2);
    let m = &jacobi["tracking"];
    for (k, key) in [
        "v_error",
        "h_error",
        "settling_time_v",
        "settling_time_h",
        "overshoot_v",
        "overshoot_h",
        "peak_v_error",
        "peak_h_error",
        "peak_alpha_error",
        "detachment_margin",
    ]
    .iter()
    .enumerate()
    {
        pin(&format!("jacobi {key}"), m[key].as_f64(), p[k]);
    }

    let (rigid_design, comment) = fly_readme_line("--set design_model=rigid");
    assert_eq!(rigid_design["verdict"], "diverged");
    let t = readme_figure("Discard at t = ");
    assert!(comment.ends_with(&format!("Discard at t = {t} s")), "{comment}");
    pin("rigid design: Discard at", rigid_design["diverged_at"].as_f64(), t);
    assert!(rigid_design["reason"].as_str().unwrap().contains("elevator windward shock detaches"));
}
