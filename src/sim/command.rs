//! Command shaping: the reference generator of the tracking loop (issue 11) and of the
//! `Command` FMU (issue 12), one stepping definition for both.
//!
//! A command is a step-and-hold profile of targets: from time `time` on, the targets are
//! v = `v` m/s and h = `h` m (absolute values); before the first segment the targets are the
//! start values (the trim). The shaping is a **rate limiter** on each channel: the reference
//! moves toward its target at most at `rate_v` [m/s²] and `rate_h` [m/s]. Rate limits were chosen
//! over a second-order prefilter because they bound exactly what the vehicle has to deliver, the
//! commanded acceleration (thrust margin) and climb rate (flight-path angle), and they make the
//! duration of a maneuver plain, Δ/rate: Ma 7.5 / 25 km → Ma 8.5 / 27 km (Δv = 309.7 m/s,
//! Δh = 2000 m) is shaped in 155 s at the defaults. Defaults: `rate_v` = 2 m/s² (0.2 g;
//! ∂v̇/∂φ ≈ 134 m/s² at Ma 8 / 26 km, so Δφ ≈ 0.015 beyond the drag change), `rate_h` = 20 m/s
//! (γ ≈ 0.008 rad at 2400 m/s).
//!
//! [`Command`] is a pure stepping struct with state (the two references and the time): the
//! loop, or an FMU's `DoStep(t, h)`, reads [`Command::output`] at t and calls
//! [`Command::step`]`(h)`. Over a step the target is the one in force at its start t, and the
//! reference moves by at most rate·h, so the result does not depend on how a horizon is cut
//! into steps as long as the steps end at the segment times. No I/O.

use crate::analysis::schedule::scheduling_mach;

/// One segment of a step-and-hold profile: from `time` \[s\] on, the targets `v` [m/s], `h` \[m\].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    /// From this time on \[s\] ...
    pub time: f64,
    /// ... the speed target [m/s] ...
    pub v: f64,
    /// ... and the altitude target \[m\].
    pub h: f64,
}

/// The rate limits of the shaping.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Shaping {
    /// Largest |dv_ref/dt| [m/s²].
    pub rate_v: f64,
    /// Largest |dh_ref/dt| [m/s].
    pub rate_h: f64,
}

impl Default for Shaping {
    fn default() -> Self {
        Shaping { rate_v: 2.0, rate_h: 20.0 }
    }
}

/// Are `a` and `b` one time for the command: within 1e-9 relative (1e-9 s below 1 s)? The one
/// tolerance of the segment-time cuts ([`Command::target`], [`Command::advance`]) and of the
/// `Command` FMU's check that a step starts where the command is, the same as the FMUs'
/// communication-point check (`fmi2DoStep`, `fmi3DoStep`).
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// The most segments a profile may have (the `Command` FMU's fixed parameter set, issue 12).
pub const MAX_SEGMENTS: usize = 8;

/// The shaped reference generator.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    profile: Vec<Segment>,
    shaping: Shaping,
    start: (f64, f64),
    t: f64,
    v_ref: f64,
    h_ref: f64,
}

impl Command {
    /// A command starting at t = 0 with the references (and the targets before the first
    /// segment) at `v0`, `h0` (a reference [`check_reference`] accepts: v0 > 0, h0
    /// inside the atmosphere). The profile must be sorted by time with such (v, h) and finite times, at most [`MAX_SEGMENTS`] segments, and the rates finite and
    /// > 0: every reference a command outputs is one [`super::tracking::LqiController`] accepts.
    pub fn new(profile: Vec<Segment>, shaping: Shaping, v0: f64, h0: f64) -> Result<Self, String> {
        use crate::settings::checks::check_rate;
        use crate::settings::ranges::{Arg, Spelling};
        for (arg, r) in [(Arg::RateV, shaping.rate_v), (Arg::RateH, shaping.rate_h)] {
            check_rate(arg, r).map_err(|e| format!("command shaping {}", e.message(Spelling::Fmu)))?;
        }
        check_reference(v0, h0).map_err(|e| format!("command start (v0 = {v0} m/s, h0 = {h0} m): {e}"))?;
        check_profile(&profile).map_err(|e| format!("command {e}"))?;
        Ok(Command { profile, shaping, start: (v0, h0), t: 0.0, v_ref: v0, h_ref: h0 })
    }

    /// The unshaped targets in force at time t: the last segment with time ≤ t (to
    /// [`same_time`]), or the start values.
    pub fn target(&self, t: f64) -> (f64, f64) {
        self.profile.iter().rev().find(|s| s.time <= t || same_time(s.time, t)).map_or(self.start, |s| (s.v, s.h))
    }

    /// The final targets (of the last segment, or the start values).
    pub fn final_target(&self) -> (f64, f64) {
        self.profile.last().map_or(self.start, |s| (s.v, s.h))
    }

    /// The shaped references (v_ref, h_ref) at the current time.
    pub fn output(&self) -> (f64, f64) {
        (self.v_ref, self.h_ref)
    }

    /// The current time \[s\].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The target profile.
    pub fn profile(&self) -> &[Segment] {
        &self.profile
    }

    /// The shaping of the references.
    pub fn shaping(&self) -> Shaping {
        self.shaping
    }

    /// Advance by `h` > 0 s: each reference moves toward the target in force at the step's start
    /// by at most rate·h.
    pub fn step(&mut self, h: f64) {
        let (tv, th) = self.target(self.t);
        self.v_ref += (tv - self.v_ref).clamp(-self.shaping.rate_v * h, self.shaping.rate_v * h);
        self.h_ref += (th - self.h_ref).clamp(-self.shaping.rate_h * h, self.shaping.rate_h * h);
        self.t += h;
    }

    /// Advance by `h` > 0 s with cuts at the segment times inside the step: the exact
    /// rate-limited reference at now + h whatever the caller's steps are (issue 22 item 6). A
    /// segment time counts as inside only if it is neither now nor now + h to [`same_time`], the
    /// one tolerance of [`Command::target`] too, so a step that ends within it before a segment
    /// time leaves the next step starting on that segment's target. With no segment time
    /// inside, this is exactly [`Command::step`]`(h)` (bit for bit the stepping of
    /// `waverider simulate --command`). The `Command` FMU's DoStep and its Model Exchange outputs
    /// ([`Command::advance_to`]) are this one method.
    pub fn advance(&mut self, h: f64) {
        let end = self.t + h;
        let mut cut = false;
        while let Some(st) = self
            .profile
            .iter()
            .map(|s| s.time)
            .find(|&st| st > self.t && st < end && !same_time(st, self.t) && !same_time(st, end))
        {
            self.step(st - self.t);
            cut = true;
        }
        self.step(if cut { end - self.t } else { h });
    }

    /// Advance to time `t` (no-op if `t` is not later than now, or not finite): [`Command::advance`]
    /// by t − now. The `Command` FMU's Model Exchange outputs (a function of time) and its
    /// first Co-Simulation step from a start time other than 0.
    pub fn advance_to(&mut self, t: f64) {
        if t.is_finite() && t > self.t {
            self.advance(t - self.t);
        }
    }

    /// The run-time state (time, v_ref, h_ref), for an FMU state.
    pub fn state(&self) -> (f64, f64, f64) {
        (self.t, self.v_ref, self.h_ref)
    }

    /// Restore a state of [`Command::state`]; all three must be finite.
    pub fn set_state(&mut self, (t, v_ref, h_ref): (f64, f64, f64)) -> Result<(), String> {
        if !(t.is_finite() && v_ref.is_finite() && h_ref.is_finite()) {
            return Err(format!("command state (t {t}, v_ref {v_ref}, h_ref {h_ref}) is not finite"));
        }
        (self.t, self.v_ref, self.h_ref) = (t, v_ref, h_ref);
        Ok(())
    }

    /// The time at which the shaped references reach the final targets (exact for the rate
    /// limiter with steps ending at the segment times), to size horizons and settling windows.
    pub fn shaped_end(&self) -> f64 {
        let (r_v, r_h) = (self.shaping.rate_v, self.shaping.rate_h);
        let (mut t, (mut v, mut h)) = (0.0, self.start);
        let (mut tv, mut th) = self.start;
        for s in &self.profile {
            let dt = (s.time - t).max(0.0);
            v += (tv - v).clamp(-r_v * dt, r_v * dt);
            h += (th - h).clamp(-r_h * dt, r_h * dt);
            t = t.max(s.time);
            (tv, th) = (s.v, s.h);
        }
        t + ((tv - v).abs() / r_v).max((th - h).abs() / r_h)
    }
}

/// Parse `T:V:H[,T:V:H...]` (DESIGN.md "Tracking").
pub fn parse_segments(s: &str) -> Result<Vec<Segment>, String> {
    s.split(',')
        .map(|part| {
            let f: Vec<&str> = part.trim().split(':').collect();
            if f.len() != 3 {
                return Err(format!("'{part}': expected T:V:H (time s, speed m/s, altitude m)"));
            }
            let num = |i: usize, what: &str| {
                f[i].trim().parse::<f64>().map_err(|_| format!("'{part}': {what} '{}' is not a number", f[i]))
            };
            Ok(Segment { time: num(0, "time")?, v: num(1, "speed")?, h: num(2, "altitude")? })
        })
        .collect()
}

/// The targets of a CSV text `time,v,h` (a header line starting with `time`, then one row per
/// segment): what `simulate --command-file` and the Python `command_file` read. Errors name the
/// line (from 1), the column and the value: `line 2: v = -1 is not allowed: expected a speed > 0`.
/// The segments' own rules (times that do not decrease, h in the atmosphere) are [`Command::new`]'s.
pub fn read_segments(text: &str) -> Result<Vec<Segment>, String> {
    let mut out = vec![];
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || (i == 0 && line.starts_with("time")) {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != 3 {
            return Err(format!("line {}: expected 3 values (time,v,h), got {}", i + 1, cells.len()));
        }
        let mut row = [0.0; 3];
        for (j, (cell, name)) in cells.iter().zip(["time", "v", "h"]).enumerate() {
            let v: f64 = cell.parse().map_err(|_| format!("line {}: {name} = '{cell}' is not a number", i + 1))?;
            let range = match j {
                0 => time_range(v),
                1 => speed_range(v),
                _ => altitude_range(v),
            };
            if let Err(allowed) = range {
                return Err(format!("line {}: {name} = {cell} is not allowed: expected {allowed}", i + 1));
            }
            row[j] = v;
        }
        out.push(Segment { time: row[0], v: row[1], h: row[2] });
    }
    if out.is_empty() {
        return Err("no rows".into());
    }
    Ok(out)
}

/// The range of a command's time (a segment's start): finite and >= 0 s. `Err`: what is allowed.
/// [`check_profile`] and the Command FMU's parameters use these three.
pub fn time_range(t: f64) -> Result<(), &'static str> {
    if t.is_finite() && t >= 0.0 { Ok(()) } else { Err("a finite time >= 0 s") }
}

/// The range of a commanded speed (v0, a segment's v): finite and > 0 m/s.
pub fn speed_range(v: f64) -> Result<(), &'static str> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err("a finite speed > 0 m/s") }
}

/// The range of a commanded altitude (h0, a segment's h) as a number: finite, in m (inside the
/// atmosphere: [`check_reference`]).
pub fn altitude_range(h: f64) -> Result<(), &'static str> {
    if h.is_finite() { Ok(()) } else { Err("a finite altitude in m") }
}

/// The rules of a command profile, the one definition that [`Command::new`], the run settings'
/// `validate()` (before any run) and so the Command FMU's initialization apply: at most
/// [`MAX_SEGMENTS`] segments, each with a finite time >= 0 and a reference [`check_reference`]
/// accepts, times that do not decrease. The message names the segment (from 1).
pub fn check_profile(profile: &[Segment]) -> Result<(), String> {
    if profile.len() > MAX_SEGMENTS {
        return Err(format!("profile: at most {MAX_SEGMENTS} segments, got {}", profile.len()));
    }
    for (i, s) in profile.iter().enumerate() {
        if time_range(s.time).and(speed_range(s.v)).and(altitude_range(s.h)).is_err() {
            return Err(format!(
                "segment {} ({}:{}:{}) is not allowed: expected a time >= 0, v > 0 and h finite",
                i + 1,
                s.time,
                s.v,
                s.h
            ));
        }
        check_reference(s.v, s.h).map_err(|e| format!("segment {} ({}:{}:{}): {e}", i + 1, s.time, s.v, s.h))?;
        if i > 0 && s.time < profile[i - 1].time {
            return Err(format!(
                "segment {} starts at {} s, before the previous one ({} s); times must not decrease",
                i + 1,
                s.time,
                profile[i - 1].time
            ));
        }
    }
    Ok(())
}

/// A reference (v_ref, h_ref) the controller accepts: v_ref finite and > 0 and h_ref inside the
/// US 1976 atmosphere (the scheduling Mach v_ref / a(h_ref) and the law's errors need both).
/// The one rule of [`super::tracking::LqiController::try_step`] and [`Command::new`] (every reference a command
/// outputs is one the controller accepts). Err names the value and what is allowed.
pub fn check_reference(v_ref: f64, h_ref: f64) -> Result<(), String> {
    if speed_range(v_ref).is_err() {
        return Err(format!("reference v_ref = {v_ref} m/s is not allowed: expected a finite speed > 0"));
    }
    if altitude_range(h_ref).is_err() {
        return Err(format!("reference h_ref = {h_ref} m is not allowed: expected a finite altitude"));
    }
    scheduling_mach(v_ref, h_ref).map_err(|e| {
        format!("reference h_ref = {h_ref} m is not allowed: expected an altitude inside the US 1976 atmosphere ({e})")
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_limited_step_and_hold() {
        let prof = vec![Segment { time: 1.0, v: 2030.0, h: 26600.0 }, Segment { time: 50.0, v: 2000.0, h: 26600.0 }];
        let mut c = Command::new(prof, Shaping::default(), 2000.0, 26000.0).unwrap();
        let h = 0.5;
        let mut rows = vec![];
        for _ in 0..200 {
            rows.push((c.time(), c.output()));
            c.step(h);
        }
        // Before the first segment: the start values.
        assert_eq!(rows[2].1, (2000.0, 26000.0));
        // The ramps: 2 m/s² for 15 s, 20 m/s for 30 s.
        let at = |t: f64| rows.iter().find(|r| (r.0 - t).abs() < 1e-9).unwrap().1;
        assert!((at(8.5).0 - 2015.0).abs() < 1e-9);
        assert!((at(16.0).0 - 2030.0).abs() < 1e-9 && (at(16.0).1 - 26300.0).abs() < 1e-9);
        assert!((at(31.0).1 - 26600.0).abs() < 1e-9);
        // And back down from t = 50 s.
        assert!((at(57.5).0 - 2015.0).abs() < 1e-9 && (at(99.0).0 - 2000.0).abs() < 1e-9);
        assert!((c.shaped_end() - 65.0).abs() < 1e-9, "{}", c.shaped_end());
    }

    /// advance_to gives the stepped reference exactly when the steps end at the segment times,
    /// and the same reference from any cut of the horizon.
    #[test]
    fn advance_to_is_the_stepped_reference() {
        let prof = vec![Segment { time: 1.0, v: 2030.0, h: 26600.0 }, Segment { time: 50.0, v: 2000.0, h: 26600.0 }];
        let fresh = Command::new(prof, Shaping::default(), 2000.0, 26000.0).unwrap();
        let mut stepped = fresh.clone();
        for _ in 0..140 {
            stepped.step(0.5);
        }
        let mut jumped = fresh.clone();
        jumped.advance_to(70.0);
        assert!((jumped.time() - 70.0).abs() < 1e-12);
        assert_eq!(jumped.output(), stepped.output());
        let mut odd = fresh.clone();
        odd.advance_to(8.5);
        assert!((odd.output().0 - 2015.0).abs() < 1e-9 && (odd.output().1 - 26150.0).abs() < 1e-9);
        let s = odd.state();
        let mut back = fresh;
        back.set_state(s).unwrap();
        assert_eq!(back, odd);
        assert!(back.set_state((f64::NAN, 1.0, 1.0)).is_err());
    }

    /// One tolerance (issue 22 follow-up, item 3): after a step that ends 5e-9 s before a segment
    /// time at 10 s (within `same_time`, beyond the former 1e-9 s of `target`), the next step
    /// ramps toward that segment from its start, as `advance_to` from t = 0 gives.
    #[test]
    fn a_step_ending_just_before_a_segment_time() {
        let prof = vec![Segment { time: 10.0, v: 2400.0, h: 26100.0 }];
        let fresh = Command::new(prof, Shaping::default(), 2392.0, 26000.0).unwrap();
        let mut cs = fresh.clone();
        cs.advance(10.0 - 5e-9);
        cs.advance(0.3);
        let mut me = fresh;
        me.advance_to(10.3 - 5e-9);
        let (a, b) = (cs.output(), me.output());
        assert!((a.0 - b.0).abs() <= 1e-9 * b.0 && (a.1 - b.1).abs() <= 1e-9 * b.1, "{a:?} {b:?}");
        assert!((a.0 - 2392.6).abs() < 1e-6 && (a.1 - 26006.0).abs() < 1e-6, "{a:?}");
        assert!(same_time(10.0, 10.0 - 5e-9) && !same_time(10.0, 10.0 - 2e-8) && same_time(0.0, 1e-9));
    }

    #[test]
    fn bad_profiles_are_refused() {
        let seg = |t, v, h| Segment { time: t, v, h };
        let s = Shaping::default();
        assert!(Command::new(vec![seg(2.0, 1.0, 1.0), seg(1.0, 1.0, 1.0)], s, 1.0, 1.0).is_err());
        assert!(Command::new(vec![seg(0.0, f64::NAN, 1.0)], s, 1.0, 1.0).is_err());
        assert!(Command::new(vec![seg(0.0, 1.0, 1.0); 9], s, 1.0, 1.0).is_err());
        assert!(Command::new(vec![], Shaping { rate_v: 0.0, rate_h: 1.0 }, 1.0, 1.0).is_err());
        for (v0, h0, says) in [
            (0.0, 1.0, "v_ref = 0 m/s is not allowed: expected a finite speed > 0"),
            (-1.0, 1.0, "v_ref = -1 m/s is not allowed: expected a finite speed > 0"),
            (f64::NAN, 1.0, "v_ref = NaN m/s is not allowed"),
            (1.0, f64::INFINITY, "h_ref = inf m is not allowed: expected a finite altitude"),
            (2400.0, -50.0, "h_ref = -50 m is not allowed: expected an altitude inside the US 1976 atmosphere"),
            (2400.0, 1e6, "h_ref = 1000000 m is not allowed: expected an altitude inside the US 1976 atmosphere"),
        ] {
            let e = Command::new(vec![], s, v0, h0).unwrap_err();
            assert!(e.starts_with("command start") && e.contains(says), "{e}");
        }
        // A segment below the atmosphere (`--command 1:2400:-50`): every reference a command
        // outputs is one the LQI controller accepts.
        let e = Command::new(vec![seg(1.0, 2400.0, -50.0)], s, 2400.0, 26000.0).unwrap_err();
        assert!(e.starts_with("command segment 1 (1:2400:-50)") && e.contains("inside the US 1976 atmosphere"), "{e}");
        assert!(Command::new(vec![seg(0.0, 0.0, 1.0)], s, 1.0, 1.0).unwrap_err().contains("v > 0"));
        assert_eq!(parse_segments("0:2400:26000, 10:2430:26600").unwrap().len(), 2);
        assert!(parse_segments("0:2400").is_err());
        assert!(parse_segments("0:x:1").is_err());
    }
}
