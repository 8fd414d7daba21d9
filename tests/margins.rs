//! `analysis::margins` on loops whose margins are known in closed form, and the `waverider
//! margins` CLI's refusals and its unstable-loop report (issue 26). The comparison with
//! python-control on the model's loops is tests/python/test_margins.py.

use nalgebra::DMatrix;
use std::process::Command;
use waverider::analysis::margins::LoopModel;

/// Two decoupled unstable first-order loops x_i' = a_i x_i + u_i, u_i = −k_i x_i (k_i > a_i > 0):
/// L_i(s) = k_i / (s − a_i). Gain crossover ω_c = √(k² − a²), phase margin atan(ω_c / a), delay
/// margin = that phase margin / ω_c, a phase crossover at ω = 0 with the lower gain margin
/// 20 log10(a / k) and no upper one; the disk margin (the two loops decoupled, μ = the larger
/// |S_i − 1/2|, largest at ω = 0) α = 2 (k − a)/(k + a) of the weaker loop; one delay on both
/// inputs: the smaller of the two delay margins.
fn decoupled(a: [f64; 2], k: [f64; 2]) -> LoopModel {
    let am = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&a));
    let km = -DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&k));
    LoopModel::new(&am, &DMatrix::identity(2, 2), &km, 0).unwrap()
}

fn close(got: Option<f64>, want: f64, rtol: f64, what: &str) {
    let g = got.unwrap_or_else(|| panic!("{what}: None, expected {want}"));
    assert!((g - want).abs() <= rtol * want.abs(), "{what}: {g} vs {want}");
}

#[test]
fn continuous_margins_in_closed_form() {
    let (a, k) = ([0.5, 2.0], [2.0, 3.0]);
    let m = decoupled(a, k).margins();
    assert!(m.stable);
    let loops = m.loops.as_ref().unwrap();
    let mut delays = vec![];
    for i in 0..2 {
        let wc = (k[i] * k[i] - a[i] * a[i]).sqrt();
        let pm = (wc / a[i]).atan();
        let l = &loops[i];
        close(l.gain_crossover_rad_s, wc, 1e-10, "gain crossover");
        close(l.phase_margin_deg, pm.to_degrees(), 1e-10, "phase margin");
        close(l.delay_margin_s, pm / wc, 1e-10, "delay margin");
        close(l.gain_margin_db[0], 20.0 * (a[i] / k[i]).log10(), 1e-12, "lower gain margin");
        assert_eq!((l.gain_margin_db[1], l.phase_crossover_rad_s), (None, Some(0.0)));
        delays.push(pm / wc);
    }
    let alpha = (0..2).map(|i| 2.0 * (k[i] - a[i]) / (k[i] + a[i])).fold(f64::INFINITY, f64::min);
    let disk = m.disk.as_ref().unwrap();
    // The peak is at the grid's lowest frequency (1e-4 rad/s), not at 0: α to O(ω²).
    close(disk.alpha_max, alpha, 1e-7, "alpha_max");
    close(disk.phase_margin_deg, (2.0 * (alpha / 2.0).atan()).to_degrees(), 1e-7, "disk phase margin");
    close(disk.gain_margin_db[1], 20.0 * ((2.0 + alpha) / (2.0 - alpha)).log10(), 1e-7, "disk gain margin");
    close(m.delay_margin_both_s, delays[0].min(delays[1]), 1e-10, "delay margin, both inputs");
}

/// The same loops sampled with a ZOH at h: Φ = e^{ah}, Γ = (e^{ah} − 1)/a, L(z) = kΓ/(z − Φ).
/// The gain crossover solves |kΓ| = |e^{jωh} − Φ|: cos ωh = (1 + Φ² − k²Γ²)/(2Φ); the phase
/// margin is π − ∠(e^{jωh} − Φ); ω = 0 is a phase crossover with g = (1 − Φ)/(kΓ) and ω = π/h
/// one with g = (1 + Φ)/(kΓ) (L(−1) = −kΓ/(1 + Φ) < 0), the upper gain margin.
#[test]
fn sampled_margins_in_closed_form() {
    let (a, k, h) = ([0.5, 2.0], [2.0, 3.0], 0.05);
    let m = decoupled(a, k).sampled(2, h).unwrap().margins();
    assert!(m.stable);
    let loops = m.loops.as_ref().unwrap();
    for i in 0..2 {
        let phi = (a[i] * h).exp();
        let gam = (phi - 1.0) / a[i];
        let kg = k[i] * gam;
        let wc = ((1.0 + phi * phi - kg * kg) / (2.0 * phi)).acos() / h;
        let z = nalgebra::Complex::from_polar(1.0, wc * h) - phi;
        let pm = std::f64::consts::PI - z.arg();
        let l = &loops[i];
        close(l.gain_crossover_rad_s, wc, 1e-10, "gain crossover");
        close(l.phase_margin_deg, pm.to_degrees(), 1e-10, "phase margin");
        close(l.delay_margin_s, pm / wc, 1e-10, "delay margin");
        close(l.gain_margin_db[0], 20.0 * ((phi - 1.0) / kg).log10(), 1e-10, "lower gain margin");
        close(l.gain_margin_db[1], 20.0 * ((1.0 + phi) / kg).log10(), 1e-10, "upper gain margin");
    }
}

/// An unstable closed loop has no margins, continuous or sampled.
#[test]
fn unstable_loop_has_no_margins() {
    let m = decoupled([0.5, 2.0], [0.4, 3.0]).margins();
    assert!(!m.stable && m.loops.is_none() && m.disk.is_none() && m.delay_margin_both_s.is_none());
    assert!((m.closed_loop_max_re.unwrap() - 0.1).abs() <= 1e-12);
}

fn waverider(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_waverider")).args(args).output().expect("run waverider")
}

#[test]
fn cli_reports_an_unstable_loop_instead_of_margins() {
    let out = waverider(&["margins", "--design", "rigid", "--plant", "flexible"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("continuous loop: UNSTABLE (closed-loop max Re = 0.7"), "{text}");
    assert!(text.contains("sampled loop (ZOH, h = 0.005 s): UNSTABLE"), "{text}");
    assert!(!text.contains("PM [deg]"), "{text}");
    let out = waverider(&["margins", "--design", "rigid", "--plant", "flexible", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for kind in ["continuous", "sampled"] {
        assert_eq!(v[kind]["stable"], false);
        assert!(v[kind]["loops"].is_null() && v[kind]["disk"].is_null() && v[kind]["delay_margin_both_s"].is_null());
    }
}

#[test]
fn cli_json_has_the_design_fields() {
    let out = waverider(&["margins", "--design", "rigid", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["design", "plant", "mach", "altitude", "step", "continuous", "sampled"] {
        assert!(v.get(key).is_some(), "{key}");
    }
    let m = &v["sampled"];
    assert_eq!(m["loops"][0]["input"], "phi");
    assert_eq!(m["loops"][1]["input"], "delta_e");
    for key in ["gain_margin_db", "phase_margin_deg", "delay_margin_s", "gain_crossover_rad_s", "phase_crossover_rad_s"]
    {
        assert!(m["loops"][1].get(key).is_some(), "{key}");
    }
    assert!(m["disk"]["alpha_max"].as_f64().unwrap() > 0.5 && m["delay_margin_both_s"].as_f64().unwrap() > 0.0);
    // No phase crossover bounds the phi loop's gain from below: null, not a sentinel.
    assert!(m["loops"][0]["gain_margin_db"][0].is_null());
}

#[test]
fn cli_refuses_bad_input_with_status_2() {
    for (args, msg) in [
        (vec!["margins", "--step", "0"], "--step 0: expected a sampling step in (0, 1] s"),
        (vec!["margins", "--step", "nan"], "--step NaN: expected a sampling step"),
        (vec!["margins", "--integral", "--controller", "lqi-scheduled"], "cannot be used with"),
        (vec!["margins", "--design", "flexible", "--plant", "rigid"], "cannot act on the rigid plant"),
        (vec!["margins", "--rigid"], "takes --design and --plant"),
        (vec!["margins", "--design", "stiff"], "invalid value 'stiff'"),
        (vec!["margins", "--mach", "x"], "expected a number"),
        (vec!["lpv", "--mach", "8:7:0.5"], "the end is below the start"),
        (vec!["lpv", "--mach", "0.5:1:0.5"], "expected a finite Mach number > 1"),
        (vec!["margins", "--mach", "0.5"], "expected a finite Mach number > 1"),
        (vec!["margins", "--altitude", "-5"], "--altitude -5"),
    ] {
        let out = waverider(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(msg), "{args:?}: {err}");
    }
}

/// `envelope --margins`: the three columns after the others, empty where not flyable, and at
/// Ma 8 / 26 km the sampled loop's numbers of `margins --controller lqi-scheduled` there.
#[test]
fn envelope_margins_columns_equal_the_margins_command() {
    let dir = std::env::temp_dir().join(format!("waverider-envelope-margins-{}", std::process::id()));
    let out = waverider(&[
        "envelope",
        "--mach",
        "8:10:1",
        "--altitude",
        "24000:26000:1000",
        "--margins",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("envelope.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[header.len() - 4..],
        ["disk_alpha_max", "delay_margin_phi_s", "delay_margin_delta_e_s", "delay_margin_both_s"]
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    let m = waverider(&["margins", "--controller", "lqi-scheduled", "--mach", "8", "--altitude", "26000", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    let s = &v["sampled"];
    let mut seen = 0;
    for r in &rows {
        let (mach, alt, trim) = (&r[0], &r[1], &r[col("trim")]);
        let n = r.len();
        if trim == "false" {
            assert!(r[n - 4..].iter().all(|c| c.is_empty()), "{r:?}");
            continue;
        }
        let cell = |i: usize| r[n - 4 + i].parse::<f64>().unwrap();
        if mach == "8" && alt == "26000" {
            seen += 1;
            let want = [
                &s["disk"]["alpha_max"],
                &s["loops"][0]["delay_margin_s"],
                &s["loops"][1]["delay_margin_s"],
                &s["delay_margin_both_s"],
            ];
            for (i, w) in want.iter().enumerate() {
                let w = w.as_f64().unwrap();
                assert!((cell(i) - w).abs() <= 1e-7 * w, "{i}: {} vs {w}", cell(i));
            }
        }
    }
    assert_eq!(seen, 1);
    assert!(rows.iter().any(|r| r[col("trim")] == "false"), "the grid has a no-trim point (Ma 10, 24 km)");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("envelope.json")).unwrap()).unwrap();
    assert!(json["points"][0].get("disk_alpha_max").is_some());
    assert!(
        dir.join("envelope_disk_alpha_max.png").exists() && dir.join("envelope_delay_margin_delta_e_s.png").exists()
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// With LQI integrators the loop broken at one input keeps a pole at ω = 0 (the other input closes
/// at most one of the two integrators): no phase crossover there, so no lower gain margin from
/// ω = 0 (before this was structural, rounding left a finite L(0) and a "-321 dB" margin).
#[test]
fn lqi_loops_have_no_crossover_at_zero_frequency() {
    for (m, h) in [("6", "20500"), ("8", "26000")] {
        let out = waverider(&["margins", "--controller", "lqi-scheduled", "--mach", m, "--altitude", h, "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for kind in ["continuous", "sampled"] {
            for l in v[kind]["loops"].as_array().unwrap() {
                assert_ne!(l["phase_crossover_rad_s"].as_f64(), Some(0.0), "{m} {h} {kind} {l}");
                let lower = l["gain_margin_db"][0].as_f64();
                assert!(lower.is_none_or(|g| g > -40.0), "{m} {h} {kind} {l}");
            }
        }
    }
}
