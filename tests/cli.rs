//! The CLI: MODEL.md §13 numbers through the real binary, and bad input (non-zero exit, one line).

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_waverider")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn trim_flexible_matches_model_md() {
    let v = json(&["trim", "--mach", "8", "--altitude", "26000", "--flexible", "--json"]);
    let x = v["x"].as_array().unwrap();
    assert_eq!(x.len(), 11);
    assert!((x[1].as_f64().unwrap() - -0.0036287448578589624).abs() < 1e-12);
    assert!((v["u"][0].as_f64().unwrap() - 0.29133893595384974).abs() < 1e-12);
    assert!((v["u"][1].as_f64().unwrap() - 0.57379847275604).abs() < 1e-12);
    assert!(v["residual_max"].as_f64().unwrap() <= 1e-10);
}

#[test]
fn modes_and_lqr_match_model_md() {
    let v = json(&["modes", "--rigid", "--json"]);
    let sp: Vec<f64> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["mode"] == "short period")
        .map(|m| m["re"].as_f64().unwrap())
        .collect();
    assert_eq!(sp.len(), 2);
    assert!((sp[0] - 3.1284).abs() < 1e-4 && (sp[1] + 3.4042).abs() < 1e-4, "{sp:?}");
    let v = json(&["lqr", "--design", "flexible", "--json"]);
    assert!((v["K"][1][1].as_f64().unwrap() - 10.505916376925777).abs() < 1e-6);
    assert!((v["closed_loop_max_re"].as_f64().unwrap() + 0.1786).abs() < 1e-4);
    assert!(v["riccati_residual"].as_f64().unwrap() <= 1e-9);
}

#[test]
fn simulate_verdicts() {
    let v = json(&[
        "simulate",
        "--plant",
        "flexible",
        "--controller",
        "rigid",
        "--step",
        "0.005",
        "--duration",
        "30",
        "--json",
    ]);
    assert_eq!(v["verdict"], "diverged");
    assert!((v["diverged_at"].as_f64().unwrap() - 0.32).abs() < 1e-9);
    assert!(v["reason"].as_str().unwrap().contains("elevator windward shock detaches"));
    let v = json(&["simulate", "--plant", "rigid", "--controller", "rigid", "--ordering", "jacobi", "--json"]);
    assert_eq!(v["verdict"], "converged");
    assert_eq!(v["steps"], 6000);
}

#[test]
fn eval_five_values_is_rigid() {
    let v = json(&["eval", "--x", "2400,0.03,0.01,26100,0.025", "--u", "0.25,0.3", "--json"]);
    assert_eq!(v["model"], "rigid");
    assert!((v["xdot"][0].as_f64().unwrap() - 11.024060056201415).abs() < 1e-8);
    assert_eq!(v["choked"], false);
}

#[test]
fn bad_input_is_one_clear_line() {
    let cases: &[(&[&str], &str)] = &[
        (&["trim", "--set", "nope=1"], "unknown parameter 'nope'"),
        (&["trim", "--set", "m=-5"], "parameter m = -5 is not allowed"),
        (&["trim", "--set", "modes=4"], "modes = 4 is not allowed"),
        (&["trim", "--set", "zeta=-0.1"], "zeta = -0.1 is not allowed"),
        (&["trim", "--set", "elastic_coupling=sideways"], "kinematic (1) or seed_literal (2)"),
        (&["trim", "--set", "x_cg"], "expected NAME=VALUE"),
        (&["trim", "--altitude", "120000"], "--altitude 120000: expected an altitude in [0, 85999] m"),
        (&["trim", "--mach", "0.5"], "Mach number > 1"),
        (&["trim", "--mach", "abc"], "invalid value 'abc'"),
        (&["eval", "--x", "1,2,3", "--u", "0.1,0.1"], "expected 5 (rigid) or 11"),
        (&["eval", "--x", "2400,0.03,0.01,26100,0.025", "--u", "-0.1,0.3"], "phi = -0.1 is not allowed"),
        (&["eval", "--x", "2400,0.03,0.01,26100,0.025", "--u", "0.2,1.3"], "elevator windward shock detaches"),
        (&["eval", "--x", "2400,NaN,0.01,26100,0.025", "--u", "0.2,0.3"], "alpha = NaN is not allowed"),
        (&["simulate", "--step", "-1"], "--step -1"),
        (&["lqr", "--r-phi", "0"], "--r-phi 0: expected a finite number > 0"),
        (&["lqr", "--q-alpha", "1e200"], "relative Riccati residual is NaN"),
        (&["lqr", "--r-phi", "1e-300", "--r-delta-e", "1e-300"], "R is singular"),
        (&["frobnicate"], "unrecognized subcommand"),
        (&["simulate", "--first-input", "trim"], "--first-input trim needs --ordering jacobi"),
        (&["simulate", "--controller", "rigid", "--inputs", "x.csv"], "--inputs needs --controller none"),
        (&["simulate", "--controller", "none", "--inputs", "/nonexistent/x.csv"], "--inputs /nonexistent/x.csv"),
    ];
    for (args, want) in cases {
        let (code, out, err) = run(args);
        assert_ne!(code, 0, "{args:?} should fail");
        assert!(out.is_empty(), "{args:?}: nothing on stdout, got {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line, got {err}");
        assert!(err.contains(want), "{args:?}: '{want}' not in {err}");
    }
}

/// `linearize --exact` (dual numbers) against MODEL.md's A and B (model-vectors.json, computed with
/// the S-10.2 stencil): equal to the stencil's truncation error, 1e-6 of each entry plus 1e-9 of
/// the matrix scale; and the default output is the stencil itself.
#[test]
fn linearize_exact_matches_model_md() {
    let vectors: serde_json::Value = serde_json::from_str(include_str!("data/model-vectors.json")).unwrap();
    let r = &vectors["Ma8_26km"]["flex"];
    let exact = json(&["linearize", "--flexible", "--exact", "--json"]);
    let fd = json(&["linearize", "--flexible", "--json"]);
    assert_eq!(exact["method"], "exact");
    assert_eq!(fd["method"], "central-difference");
    for key in ["A", "B"] {
        let want = r[key].as_array().unwrap();
        let scale =
            want.iter().flat_map(|row| row.as_array().unwrap()).fold(0.0f64, |m, v| m.max(v.as_f64().unwrap().abs()));
        for (i, row) in want.iter().enumerate() {
            for (j, w) in row.as_array().unwrap().iter().enumerate() {
                let (w, e) = (w.as_f64().unwrap(), exact[key][i][j].as_f64().unwrap());
                assert!((e - w).abs() <= 1e-6 * w.abs() + 1e-9 * scale, "{key}[{i}][{j}]: exact {e} vs MODEL.md {w}");
            }
        }
    }
    let (code, _, err) = run(&["linearize", "--exact", "--bogus"]);
    assert_ne!(code, 0);
    assert!(err.contains("--bogus"), "{err}");
}

/// A step that does not divide the horizon: the last step is shorter and ends exactly at T, so
/// the verdict sees T whatever the stamping (it used to stamp 30.002 s and say "bounded" for a
/// 30 s horizon, "converged" for 30.002 s). The short step is reported.
#[test]
fn step_that_does_not_divide_the_duration() {
    for (duration, last_step) in [("30", 0.005), ("30.002", 0.007)] {
        let v = json(&[
            "simulate",
            "--plant",
            "rigid",
            "--controller",
            "rigid",
            "--step",
            "0.007",
            "--duration",
            duration,
            "--json",
        ]);
        assert_eq!(v["t_final"].as_f64().unwrap(), duration.parse::<f64>().unwrap(), "{v}");
        assert_eq!(v["verdict"], "converged", "{v}");
        assert_eq!(v["steps"], 4286, "{v}");
        assert!((v["last_step"].as_f64().unwrap() - last_step).abs() < 1e-9, "{v}");
        // MODEL.md §13: rigid plant + rigid K, e(30) = 0.00438 at every step size.
        assert!((v["e_final"].as_f64().unwrap() - 0.00438).abs() < 1e-5, "{v}");
    }
}

/// `--inputs` rows: every value finite, φ ≥ 0, times non-decreasing; otherwise exit 2 and one
/// line naming the file, line and value (a NaN time used to pass, a NaN in row 2 dropped row 1,
/// φ < 0 ran and said "diverged").
#[test]
fn inputs_table_is_validated() {
    let dir = std::env::temp_dir().join(format!("waverider-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text, want) in [
        ("nan-time", "time,phi,delta_e\nnan,0.2,0.5\n", "line 2: time = nan is not allowed: expected a finite number"),
        ("nan-row2", "time,phi,delta_e\n0,0.2,0.5\nNaN,0.3,0.5\n", "line 3: time = NaN is not allowed"),
        (
            "neg-phi",
            "time,phi,delta_e\n0,-1,0.5\n",
            "line 2: phi = -1 is not allowed: expected a finite fuel equivalence ratio >= 0",
        ),
        ("inf", "time,phi,delta_e\n0,0.2,inf\n", "line 2: delta_e = inf is not allowed"),
        ("decreasing", "time,phi,delta_e\n1,0.2,0.5\n0.5,0.2,0.5\n", "line 3: time 0.5 is before the previous row's 1"),
        ("short", "time,phi,delta_e\n0,0.2\n", "line 2: expected 3 values (time,phi,delta_e), got 2"),
        ("word", "time,phi,delta_e\n0,x,0.5\n", "line 2: phi = 'x' is not a number"),
    ] {
        let path = dir.join(format!("{name}.csv"));
        std::fs::write(&path, text).unwrap();
        let (code, out, err) = run(&["simulate", "--controller", "none", "--inputs", path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 2, "{name}: {out}");
        assert!(out.is_empty(), "{name}: {out}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(err.contains(want) && err.contains(&format!("{name}.csv")), "{name}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `waverider verdict` (the rule the Python side reads): the native loop's own CSV gets the
/// native loop's verdict; a trajectory cut short is "bounded"; a discard is "diverged" there.
#[test]
fn verdict_of_a_trajectory_equals_the_native_loop() {
    let dir = std::env::temp_dir().join(format!("waverider-verdict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("loop.csv");
    let sim =
        json(&["simulate", "--plant", "rigid", "--controller", "rigid", "--csv", csv.to_str().unwrap(), "--json"]);
    let trim = json(&["trim", "--rigid", "--json"]);
    let x_trim: Vec<String> = trim["x"].as_array().unwrap().iter().map(|v| v.to_string()).collect();
    let x_trim = x_trim.join(",");
    let v = json(&["verdict", "--csv", csv.to_str().unwrap(), "--x-trim", &x_trim, "--json"]);
    assert_eq!(v["verdict"], sim["verdict"]);
    assert_eq!(v["e_final"], sim["e_final"]);
    assert_eq!(v["rule"]["alpha_limit"], 0.2);
    // The same trajectory as little-endian f64 rows (time and the 5 states): the same judgement.
    let text = std::fs::read_to_string(&csv).unwrap();
    let bin = dir.join("loop.f64");
    let bytes: Vec<u8> = text
        .lines()
        .skip(1)
        .flat_map(|l| l.split(',').take(6).map(|c| c.parse::<f64>().unwrap()).collect::<Vec<_>>())
        .flat_map(f64::to_le_bytes)
        .collect();
    std::fs::write(&bin, &bytes).unwrap();
    let w = json(&["verdict", "--csv", bin.to_str().unwrap(), "--format", "f64", "--x-trim", &x_trim, "--json"]);
    assert_eq!(w, v);
    std::fs::write(&bin, &bytes[..bytes.len() - 8]).unwrap();
    let (code, _, err) = run(&["verdict", "--csv", bin.to_str().unwrap(), "--format", "f64", "--x-trim", &x_trim]);
    assert!(code == 2 && err.contains("is not a whole number of rows of 6 f64"), "{err}");
    let v = json(&["verdict", "--csv", csv.to_str().unwrap(), "--x-trim", &x_trim, "--duration", "40", "--json"]);
    assert_eq!(v["verdict"], "bounded", "ends before the horizon");
    let v = json(&[
        "verdict",
        "--csv",
        csv.to_str().unwrap(),
        "--x-trim",
        &x_trim,
        "--discard-at",
        "0.32",
        "--discard-reason",
        "detached",
        "--json",
    ]);
    assert_eq!(
        (v["verdict"].as_str(), v["diverged_at"].as_f64(), v["reason"].as_str()),
        (Some("diverged"), Some(0.32), Some("detached"))
    );
    let (code, _, err) = run(&["verdict", "--csv", csv.to_str().unwrap(), "--x-trim", "1,2,3"]);
    assert!(code == 2 && err.contains("--x-trim: expected 5 (rigid) or 11 values, got 3"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `lqr --integral` (issue 11, DESIGN.md "Tracking"): K is 2 × (n + 2) with the integrator
/// states int_v, int_h after the plant states; Q and R are the diagonals used.
#[test]
fn lqr_integral_prints_the_augmented_gain() {
    for (design, n) in [("rigid", 5), ("flexible", 11)] {
        let v = json(&["lqr", "--design", design, "--integral", "--json"]);
        let k = v["K"].as_array().unwrap();
        assert_eq!(k.len(), 2);
        assert!(k.iter().all(|row| row.as_array().unwrap().len() == n + 2));
        let states: Vec<&str> = v["states"].as_array().unwrap().iter().map(|s| s.as_str().unwrap()).collect();
        assert_eq!(states.len(), n + 2);
        assert_eq!(&states[n..], &["int_v", "int_h"]);
        assert_eq!(v["Q"].as_array().unwrap().len(), n + 2);
        assert_eq!(v["R"].as_array().unwrap().len(), 2);
        assert_eq!(v["closed_loop"].as_array().unwrap().len(), n + 2);
        assert!(v["closed_loop_max_re"].as_f64().unwrap() < 0.0);
    }
    let (code, _, err) = run(&["lqr", "--integral", "--q-int-v", "0", "--json"]);
    assert_eq!(code, 2);
    assert!(err.contains("--q-int-v 0: expected a finite number > 0") && err.lines().count() == 1, "{err}");
}

/// `simulate --controller lqi-* --command`: the CSV gains v_ref,h_ref after delta_e, the JSON a
/// `tracking` object; --command-file gives the same run; a command needs an LQI controller.
#[test]
fn simulate_with_a_command() {
    let dir = std::env::temp_dir().join(format!("waverider-command-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let file = dir.join("command.csv");
    std::fs::write(&file, "time,v,h\n1,2422.45,26000\n").unwrap();
    let base = ["simulate", "--controller", "lqi-flexible", "--duration", "20", "--json"];
    let mut a = base.to_vec();
    a.extend(["--command", "1:2422.45:26000", "--csv", csv.to_str().unwrap()]);
    let v = json(&a);
    let t = &v["tracking"];
    for f in [
        "v_error",
        "h_error",
        "settling_time_v",
        "settling_time_h",
        "overshoot_v",
        "overshoot_h",
        "peak_alpha_error",
        "detachment_margin",
        "limit_bound",
    ] {
        assert!(t.get(f).is_some(), "tracking.{f} missing: {t}");
    }
    assert_eq!(t["limit_bound"], false);
    assert!(t["detachment_margin"].as_f64().unwrap() > 0.0);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().ends_with(",phi,delta_e,v_ref,h_ref"));
    // The reference at t = 0 is the trim, then ramps at 2 m/s² from t = 1 s.
    let row = |t: f64| -> Vec<f64> {
        text.lines()
            .skip(1)
            .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect::<Vec<f64>>())
            .find(|r| (r[0] - t).abs() < 1e-9)
            .unwrap()
    };
    assert!((row(0.0)[14] - 2392.451).abs() < 1e-3 && row(0.0)[15] == 26000.0);
    assert!((row(6.0)[14] - row(0.0)[14] - 10.0).abs() < 1e-9);
    let mut b = base.to_vec();
    b.extend(["--command-file", file.to_str().unwrap()]);
    assert_eq!(json(&b)["tracking"], v["tracking"]);
    let (code, _, err) = run(&["simulate", "--controller", "flexible", "--command", "1:2422:26000"]);
    assert_eq!(code, 2);
    assert!(err.contains("lqi"), "{err}");
    let (code, _, err) = run(&["lqr", "--set", "design_model=rigid"]);
    assert_eq!(code, 2);
    assert!(err.contains("design_model"), "{err}");
    let (code, _, err) = run(&["simulate", "--controller", "lqi-flexible", "--command", "1:2422"]);
    assert_eq!(code, 2);
    assert!(err.contains("T:V:H"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `waverider envelope` (DESIGN.md "Envelope"): the JSON fields, the grid ranges, the files.
#[test]
fn envelope_json_and_files() {
    let dir = std::env::temp_dir().join(format!("waverider-envelope-{}", std::process::id()));
    let v = json(&[
        "envelope",
        "--mach",
        "8:9:0.5",
        "--altitude",
        "24000:26000:1000",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(v["mach"], serde_json::json!([8.0, 8.5, 9.0]));
    assert_eq!(v["altitude"], serde_json::json!([24000.0, 25000.0, 26000.0]));
    assert_eq!(v["model"], "flexible");
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 9);
    for f in ["mach", "altitude", "trim", "cause", "x", "u", "short_period", "aeroelastic", "thrust_margin", "lqr"] {
        assert!(pts.iter().all(|p| p.get(f).is_some()), "field {f}");
    }
    // Ma 9 / 24 km: no flexible trim (the elevator's windward shock detaches).
    let p = &pts[6];
    assert_eq!((p["mach"].as_f64(), p["altitude"].as_f64()), (Some(9.0), Some(24000.0)));
    assert_eq!(p["trim"], false);
    assert_eq!(p["cause"], "elevator windward shock detaches");
    let q = &pts[4];
    assert_eq!(q["trim"], true);
    assert_eq!(q["lqr"], true);
    assert_eq!(q["aeroelastic"].as_array().unwrap().len(), 3);
    let csv = std::fs::read_to_string(dir.join("envelope.csv")).unwrap();
    assert_eq!(csv.lines().count(), 10);
    assert!(csv.starts_with("mach,altitude,trim,cause,alpha,phi,delta_e"));
    // The margin's status is a column of its own: "margin" at the trimmed Ma 8.5 / 25 km point,
    // empty where there is no trim (Ma 9 / 24 km).
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let status = header.iter().position(|h| *h == "thrust_margin_status").expect("thrust_margin_status column");
    assert_eq!(header[status - 1], "thrust_margin");
    let cell = |row: usize| csv.lines().nth(row + 1).unwrap().split(',').nth(status).unwrap().to_string();
    assert_eq!(q["thrust_margin_status"], "margin");
    assert_eq!(cell(4), "\"margin\"");
    assert_eq!(cell(6), "");
    assert!(dir.join("envelope.json").exists());
    for map in ["cause", "phi", "delta_e", "short_period"] {
        assert!(dir.join(format!("envelope_{map}.png")).exists(), "envelope_{map}.png");
    }
    let (code, _, err) = run(&["envelope", "--mach", "9:8:0.5"]);
    assert_eq!(code, 2);
    assert!(err.contains("--mach") && err.lines().count() == 1, "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue 21, item 1: --rigid means the rigid model for every model choice of the command
/// (simulate: --plant rigid --controller rigid; lqr: --design rigid), and is refused together
/// with an explicit choice (ambiguous). Before, simulate and lqr ignored it.
#[test]
fn rigid_is_the_rigid_model_everywhere() {
    let lqr = json(&["lqr", "--rigid", "--json"]);
    assert_eq!((lqr["design"].as_str(), lqr["K"][0].as_array().unwrap().len()), (Some("rigid"), 5));
    assert_eq!(lqr, json(&["lqr", "--design", "rigid", "--json"]));
    let short = ["--duration", "2", "--json"];
    let rigid = json(&[&["simulate", "--rigid"][..], &short].concat());
    let explicit = json(&[&["simulate", "--plant", "rigid", "--controller", "rigid"][..], &short].concat());
    assert_eq!(rigid, explicit);
    assert_ne!(rigid, json(&[&["simulate"][..], &short].concat()), "not the flexible default");
    assert_eq!(json(&[&["simulate", "--flexible"][..], &short].concat()), json(&[&["simulate"][..], &short].concat()));
    for (args, with) in [
        (&["simulate", "--rigid", "--plant", "flexible"][..], "--plant"),
        (&["simulate", "--rigid", "--controller", "none"][..], "--controller"),
        (&["simulate", "--flexible", "--plant", "rigid"][..], "--plant"),
        (&["lqr", "--rigid", "--design", "flexible"][..], "--design"),
    ] {
        let (code, out, err) = run(args);
        assert!(code == 2 && out.is_empty(), "{args:?}: {code} {out}");
        assert!(err.contains(&format!("together with {with} is ambiguous")), "{args:?}: {err}");
    }
    assert_eq!(json(&["modes", "--rigid", "--json"])["model"], "rigid");
}

/// Issue 21, items 2, 3 and 5: one tolerance range, the US76 altitude range for the envelope, and
/// settings that do not apply to the run refused (each flag on its own), with the setting, the
/// value and what is allowed.
#[test]
fn run_settings_are_validated_once() {
    let cases: &[(&[&str], &str)] = &[
        (&["simulate", "--tolerance", "1e-300"], "--tolerance 1e-300: expected a number in [1e-14, 1e-3]"),
        (&["simulate", "--tolerance", "0.005"], "--tolerance 0.005: expected a number in [1e-14, 1e-3]"),
        (&["simulate", "--step", "29"], "--step 29: expected a communication step in (0, 0.5] s"),
        (&["simulate", "--duration", "1e9"], "--duration 1000000000: expected a horizon > 0 s of at most 1e8 steps"),
        (&["simulate", "--altitude", "90000"], "--altitude 90000: expected an altitude in [0, 85999] m"),
        (&["envelope", "--mach", "8:8:1", "--altitude", "90000:90000:1"], "--altitude 90000: expected an altitude"),
        (&["envelope", "--mach", "0.5:8:0.5", "--altitude", "26000:26000:1"], "--mach 0.5: expected a finite Mach"),
        (
            &["simulate", "--duration", "1", "--grid-mach", "garbage", "--rate-v", "-5", "--q-int-v", "-1", "--json"],
            "applies",
        ),
        (&["simulate", "--grid-mach", "garbage"], "--grid-mach garbage: applies to --controller lqi-scheduled only"),
        (
            &["simulate", "--grid-altitude", "1:2:1"],
            "--grid-altitude 1:2:1: applies to --controller lqi-scheduled only",
        ),
        (
            &["simulate", "--controller", "lqi-flexible", "--grid-mach", "7:9:1"],
            "applies to --controller lqi-scheduled only",
        ),
        (&["simulate", "--rate-v", "-5"], "--rate-v -5: applies to a tracking run only"),
        (&["simulate", "--rate-h", "10"], "--rate-h 10: applies to a tracking run only"),
        (&["simulate", "--q-int-v", "-1"], "--q-int-v -1: applies with integral action only"),
        (&["simulate", "--q-int-h", "1"], "--q-int-h 1: applies with integral action only"),
        (&["simulate", "--command", "1:2400:26000"], "--command 1:2400:26000: applies to a tracking run only"),
        (
            &["simulate", "--command-file", "/nonexistent.csv"],
            "--command-file /nonexistent.csv: applies to a tracking run only",
        ),
        (&["simulate", "--controller", "none", "--q-v", "2"], "--q-v 2: applies with a controller only"),
        (
            &["simulate", "--set", "design_model=rigid"],
            "--set design_model rigid: applies to --controller lqi-scheduled only",
        ),
        (
            &["simulate", "--controller", "lqi-scheduled", "--grid-mach", "0.5:2:0.5"],
            "--grid-mach '0.5:2:0.5': 0.5 is not allowed",
        ),
        (&["simulate", "--controller", "lqi-flexible", "--rate-v", "-5"], "--rate-v -5: expected a finite rate > 0"),
        (&["lqr", "--q-int-v", "nan"], "--q-int-v NaN: applies with integral action only"),
        (&["lqr", "--integral", "--q-int-v", "nan"], "--q-int-v NaN: expected a finite number > 0"),
        (&["scenario", "--mach", "5"], "--mach does not apply to scenario"),
        (&["eval", "--x", "2400,0.03,0.01,26100,0.025", "--u", "0.2,0.3", "--mach", "5"], "do not apply to eval"),
        (
            &["envelope", "--mach", "8:8:1", "--altitude", "26000:26000:1", "--set", "design_model=rigid"],
            "design_model",
        ),
    ];
    for (args, want) in cases {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?} should be refused: {out} {err}");
        assert!(out.is_empty(), "{args:?}: nothing on stdout, got {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line, got {err}");
        assert!(err.contains(want), "{args:?}: '{want}' not in {err}");
    }
    // The ends of the ranges are allowed.
    json(&["simulate", "--tolerance", "1e-3", "--duration", "0.5", "--json"]);
    json(&["simulate", "--step", "0.5", "--duration", "1", "--json"]);
}

/// Issue 21, item 6: --discard-at outside [t0, t_final] of the trajectory is refused.
#[test]
fn discard_at_lies_in_the_trajectory() {
    let dir = std::env::temp_dir().join(format!("waverider-discard-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("loop.csv");
    json(&[
        "simulate",
        "--plant",
        "rigid",
        "--controller",
        "rigid",
        "--duration",
        "2",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
    ]);
    let trim = json(&["trim", "--rigid", "--json"]);
    let x_trim: Vec<String> = trim["x"].as_array().unwrap().iter().map(|v| v.to_string()).collect();
    let x_trim = x_trim.join(",");
    let base = ["verdict", "--csv", csv.to_str().unwrap(), "--x-trim", &x_trim, "--duration", "2"];
    for t in ["100", "-1", "2.001"] {
        let (code, _, err) = run(&[&base[..], &["--discard-at", t]].concat());
        assert_eq!(code, 2, "--discard-at {t}: {err}");
        assert!(err.contains(&format!("--discard-at {t}: expected a time in [0, 2] s")), "{err}");
    }
    for t in ["0", "2", "1.5"] {
        let v = json(&[&base[..], &["--discard-at", t, "--json"]].concat());
        assert_eq!(v["diverged_at"].as_f64(), Some(t.parse().unwrap()));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 21: a reader that closes the pipe ends the command quietly (status 0, no panic, no
/// backtrace), for every command's output (all go through one writer).
#[test]
fn closed_pipe_ends_quietly() {
    use std::process::Stdio;
    for args in [&["scenario", "--json"][..], &["scenario"], &["trim"], &["modes", "--json"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_waverider"))
            .args(args)
            .env("RUST_BACKTRACE", "1")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader is gone before anything is written
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

/// Issue 25: `waverider --help` and every subcommand's help (and `-h`) fit a screen, at most 40
/// lines of at most 100 columns, end by pointing to the book, and say in the command's own help
/// what --mach and --altitude are there (a number, or a grid for envelope and lpv).
#[test]
fn help_fits_a_screen_and_points_to_the_book() {
    // The subcommands as clap lists them in `waverider --help` (the binary's parser is not a
    // library this test can link; src/bin/waverider/cli.rs's unit test walks
    // clap::Command::get_subcommands and checks each one's --mach/--altitude help line).
    let (_, top, _) = run(&["--help"]);
    let listed: Vec<String> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|n| n != "help")
        .collect();
    assert_eq!(listed.len(), 12, "the subcommands of waverider --help: {listed:?}");
    let commands: Vec<&str> = std::iter::once("").chain(listed.iter().map(String::as_str)).collect();
    for cmd in commands.iter().copied() {
        for flag in ["--help", "-h"] {
            let args: Vec<&str> = if cmd.is_empty() { vec![flag] } else { vec![cmd, flag] };
            let (code, out, err) = run(&args);
            assert_eq!(code, 0, "waverider {cmd} {flag}: {err}");
            let lines: Vec<&str> = out.lines().collect();
            assert!(lines.len() <= 40, "waverider {cmd} {flag}: {} lines", lines.len());
            for l in &lines {
                assert!(
                    l.chars().count() <= 100,
                    "waverider {cmd} {flag}: a line of {} columns: {l}",
                    l.chars().count()
                );
            }
            assert!(
                lines.last().unwrap().contains("target/book/index.html"),
                "waverider {cmd} {flag}: no pointer to the book"
            );
            let condition = out.lines().find(|l| l.contains("--mach") && !l.trim_start().starts_with("--mach"));
            let condition = condition.unwrap_or_else(|| panic!("waverider {cmd} {flag}: --mach not explained"));
            match cmd {
                "envelope" | "lpv" => {
                    assert!(condition.contains("--mach A:B:STEP"), "{cmd}: {condition}");
                    let own = out.lines().find(|l| l.trim_start().starts_with("--mach")).unwrap();
                    assert!(own.contains("Mach grid A:B:STEP (default 6:10:0.25)"), "{cmd}: {own}");
                }
                "" => assert!(condition.contains("grids A:B:STEP"), "{condition}"),
                "eval" | "scenario" | "verdict" | "paper" => {
                    assert!(condition.contains("do not apply") || condition.contains("refused"), "{cmd}: {condition}")
                }
                _ => {
                    assert!(condition.contains("--mach M (default 8)"), "{cmd}: {condition}");
                    let own = out.lines().find(|l| l.trim_start().starts_with("--mach")).unwrap();
                    assert!(own.contains("Mach number (default 8)") && !own.contains("grid"), "{cmd}: {own}");
                }
            }
        }
    }
}
