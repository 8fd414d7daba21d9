"""The actuators and the input delay (issue 26): the linear model with the 11 + 3 states, its modes,
margins with actuators and delay against python-control on loops assembled here, and the delay
margin confirmed by the nonlinear loop.

The references share no code with waverider's actuated loops: the servo's transfer function is
written from its definition omega^2 / (s^2 + 2 zeta omega s + omega^2); the sampled loop with the
actuators is assembled here from python-control's `c2d(..., "zoh")` of the plant and of the
actuators and scipy's `expm` for the fraction of a step of the delay (the actuators stepped before
the plant, which holds their output at the end of the interval, docs/actuators.md); its margins
are python-control's `stability_margins` (FRD of its own frequency response, grid resolution, as in
test_margins.py) and its stability numpy's eigenvalues.
"""
import subprocess

import numpy as np
import pytest
from scipy.linalg import expm

from conftest import ROOT, read_csv

control = pytest.importorskip("control")
from test_margins import H, close, pade_closed_loop_max_re, reference_loop  # noqa: E402

OMEGA, ZETA, TAU_V = 40.0, 0.6, 0.08
ACT = ["--actuator", f"servo_omega={OMEGA}", "--actuator", f"servo_zeta={ZETA}", "--actuator", f"valve_tau={TAU_V}"]


def actuator_ss():
    a = np.array([[0, 1, 0], [-OMEGA**2, -2 * ZETA * OMEGA, 0], [0, 0, -1 / TAU_V]])
    b = np.array([[0, 0], [0, OMEGA**2], [1 / TAU_V, 0]])
    c = np.array([[0, 0, 1], [1, 0, 0]])  # (phi, delta_e)
    return a, b, c


def test_linear_model_has_the_actuator_states(waverider):
    plain = waverider("linearize")
    lin = waverider("linearize", *ACT)
    a, b = np.array(lin["A"]), np.array(lin["B"])
    assert a.shape == (14, 14) and b.shape == (14, 2)
    assert lin["state_names"][11:] == ["delta_e_act", "delta_e_act_dot", "phi_act"]
    a_p, b_p = np.array(plain["A"]), np.array(plain["B"])
    aa, ba, ca = actuator_ss()
    assert np.array_equal(a[:11, :11], a_p) and np.allclose(a[:11, 11:], b_p @ ca, rtol=1e-15, atol=0)
    assert np.allclose(a[11:, 11:], aa, rtol=1e-15) and np.allclose(b[11:], ba, rtol=1e-15) and not b[:11].any()
    # The servo's transfer function delta_e_cmd -> delta_e_act and the valve's, at a few frequencies.
    sys = control.ss(a, b, np.eye(14), np.zeros((14, 2)))
    for w in [0.3, 7.0, 40.0, 300.0]:
        s = 1j * w
        g = sys(s)
        assert abs(g[11, 1] - OMEGA**2 / (s**2 + 2 * ZETA * OMEGA * s + OMEGA**2)) < 1e-12
        assert abs(g[13, 0] - 1 / (1 + TAU_V * s)) < 1e-12
    # The modes are the composite's eigenvalues, the actuators' named.
    modes = waverider("modes", *ACT)["modes"]
    names = [m["mode"] for m in modes]
    assert names[-2:] == ["servo", "fuel valve"]
    ev = np.linalg.eigvals(a)
    for m in modes:
        assert np.min(np.abs(ev - complex(m["re"], m["im"]))) < 1e-9 * max(1.0, m["frequency"]), m


def test_delay_is_refused_by_linearize_and_modes():
    exe = ROOT / "target" / "release" / "waverider"
    for cmd in ["linearize", "modes"]:
        out = subprocess.run([str(exe), cmd, "--actuator", "input_delay=0.01"], capture_output=True, text=True)
        assert out.returncode != 0 and "--actuator input_delay 0.01: expected 0 for linearize and modes" in out.stderr
    for bad, why in [("servo_omega=0", "natural frequency in (0, 1e4]"), ("nope=1", "'nope' is not an actuator"),
                     ("servo_limit_min=2", "position limit in [-pi/2, pi/2]"), ("input_delay=-1", "delay in [0, 10]")]:
        out = subprocess.run([str(exe), "simulate", "--actuator", bad], capture_output=True, text=True)
        assert out.returncode != 0 and why in out.stderr, (bad, out.stderr)
    out = subprocess.run([str(exe), "lqr", "--actuator", "input_delay=0"], capture_output=True, text=True)
    assert out.returncode != 0
    # A trim the servo cannot hold (delta_e* = 0.574 rad at Ma 8 / 26 km) is refused by every
    # actuated command, naming the limit, the trim and what is allowed.
    why = ("--actuator servo_limit_max 0.5: the trim's elevator deflection delta_e = 0.573798472756015 rad is "
           "outside the servo's position limits [-0.5, 0.5] rad, so the actuators cannot hold the trim; expected "
           "servo_limit_min <= 0.573798472756015 <= servo_limit_max")
    for cmd in ["linearize", "modes", "margins", "simulate"]:
        out = subprocess.run([str(exe), cmd, "--actuator", "servo_limit_max=0.5"], capture_output=True, text=True)
        assert out.returncode != 0 and why in out.stderr, (cmd, out.stderr)
    # The Python faces say the same in their own spelling of the setting (actuators['...']).
    import waverider
    from waverider.robustness import margins
    py_why = "actuators['servo_limit_max'] 0.5: " + why.split(": ", 1)[1]
    for face in (margins, waverider.simulate):
        with pytest.raises(ValueError) as e:
            face(actuators={"servo_limit_max": 0.5})
        assert str(e.value) == py_why, (face.__name__, str(e.value))
    out = subprocess.run([str(exe), "simulate", "--actuator", "servo_limit_min=0.6", "--actuator", "servo_limit_max=0.9"],
                         capture_output=True, text=True)
    assert out.returncode != 0 and "--actuator servo_limit_min 0.6: the trim's elevator deflection" in out.stderr
    # The sampled loop's delay line is states: at most 200 sampling steps (settings::ranges).
    out = subprocess.run([str(exe), "margins", "--step", "0.001", "--actuator", "input_delay=0.2005"],
                         capture_output=True, text=True)
    assert out.returncode != 0 and ("--actuator input_delay 0.2005: expected a delay of at most 200 sampling steps "
                                    "for margins (--step 0.001 s: input_delay <= 0.2 s)") in out.stderr, out.stderr


def loops_with_actuators(waverider, tau):
    """(continuous, sampled) loops (A, B, K, dt) of the flexible LQR on the flexible plant with the
    actuators, assembled here; the sampled one with the delay tau = (m + f) h in its states."""
    lin = waverider("linearize")
    a_p, b_p = np.array(lin["A"]), np.array(lin["B"])
    k = np.array(waverider("lqr", "--design", "flexible")["K"])
    aa, ba, ca = actuator_ss()
    n = 11
    a = np.block([[a_p, b_p @ ca], [np.zeros((3, n)), aa]])
    b = np.vstack([np.zeros((n, 2)), ba])
    kk = np.hstack([k, np.zeros((2, 3))])
    pd = control.c2d(control.ss(a_p, b_p, np.eye(n), np.zeros((n, 2))), H, "zoh")
    ad = control.c2d(control.ss(aa, ba, np.eye(3), np.zeros((3, 2))), H, "zoh")
    m, f = int(np.floor(tau / H + 1e-9)), tau / H - np.floor(tau / H + 1e-9)

    def g(t):  # int_0^t e^{A s} ds B and e^{A t}
        blk = np.zeros((5, 5))
        blk[:3, :3], blk[:3, 3:] = aa * t, ba * t
        e = expm(blk)
        return e[:3, 3:], e[:3, :3]

    g0, e_rest = g((1 - f) * H)
    g1 = e_rest @ g(f * H)[0]
    past = m + (1 if f > 1e-9 else 0)
    size = n + 3 + 2 * past
    big = np.zeros((size, size))  # the closed loop z_{k+1} = big z_k, u_k = K x_k
    cmd = np.zeros((2, size))
    cmd[:, :n] = k
    lag = lambda j: cmd if j == 0 else np.eye(size)[n + 3 + 2 * (j - 1):n + 3 + 2 * j]  # noqa: E731
    act_next = ad.A @ np.eye(size)[n:n + 3] + g0 @ lag(m) + (g1 @ lag(m + 1) if past > m else 0)
    big[n:n + 3] = act_next
    big[:n] = pd.A @ np.eye(size)[:n] + pd.B @ ca @ act_next
    for j in range(past):
        big[n + 3 + 2 * j:n + 5 + 2 * j] = lag(j)
    # The loop broken at the command: the current command c_k = K x_k enters through B_d (the
    # actuators' rows when m = 0, the plant's through them, the newest past command's), A_d is the rest.
    k_full = cmd
    bd = np.zeros((size, 2))
    if m == 0:
        bd[n:n + 3] = g0
        bd[:n] = pd.B @ ca @ g0
    if past > 0:
        bd[n + 3:n + 5] = np.eye(2)
    ad_open = big - bd @ k_full
    cont = (a, b, kk, 0)
    samp = (ad_open, bd, k_full, H)
    return cont, samp, big


DELAYED_RTOL = 1e-6


@pytest.mark.parametrize("tau_steps", [0.0, 2.4])
def test_margins_with_actuators_equal_python_control(waverider, tau_steps):
    tau = tau_steps * H
    got = waverider("margins", *ACT, "--actuator", f"input_delay={tau}")
    cont, samp, big = loops_with_actuators(waverider, tau)
    assert got["actuators"]["input_delay"] == tau and got["sampled"]["stable"]
    close(got["sampled"]["closed_loop_spectral_radius"], np.max(np.abs(np.linalg.eigvals(big))), 1e-10, "rho")
    # The continuous loop with the delay: python-control's FRD of the loop's frequency response
    # with e^{-jw tau} on both inputs (grid resolution: DELAYED_RTOL).
    for kind, model, rtol in [("sampled", samp, 1e-6), ("continuous", cont, 1e-6 if tau == 0 else DELAYED_RTOL)]:
        for i, name in enumerate(["phi", "delta_e"]):
            g = got[kind]["loops"][i]
            ref = reference_loop(model, i, delay=tau if kind == "continuous" else 0.0)
            for key in ["phase_margin_deg", "gain_crossover_rad_s", "delay_margin_s", "phase_crossover_rad_s"]:
                close(g[key], ref[key], rtol, f"{kind} {name} {key}")
            for s in range(2):
                close(g["gain_margin_db"][s], ref["gain_margin_db"][s], rtol, f"{kind} {name} gain margin {s}")
    # The continuous loop's common delay margin: stable/unstable with a 10th-order Pade delay of
    # the given delay plus 0.99 / 1.01 of the margin; and the margin is the delay-free one minus tau.
    free = waverider("margins", *ACT)
    dm = got["continuous"]["delay_margin_both_s"]
    close(dm, free["continuous"]["delay_margin_both_s"] - tau, 1e-9, "continuous margin minus tau")
    assert pade_closed_loop_max_re(cont, tau + 0.99 * dm, (0, 1)) < 0
    assert pade_closed_loop_max_re(cont, tau + 1.01 * dm, (0, 1)) > 0
    # The sampled margin: the loop with tau + margin (whole steps below / above) by eigenvalues.
    ds = got["sampled"]["delay_margin_both_s"]
    below, above = np.floor((tau + ds) / H) * H, (np.floor((tau + ds) / H) + 1) * H
    assert np.max(np.abs(np.linalg.eigvals(loops_with_actuators(waverider, below)[2]))) < 1
    assert np.max(np.abs(np.linalg.eigvals(loops_with_actuators(waverider, above)[2]))) > 1


# The default actuators (50 rad/s servo, 50 ms valve, 1 rad/s rate limit), any one named.
DEFAULT_ACT = ["--actuator", "input_delay=0"]
# The horizon per design: the flexible loop with the default servo at 0.9 x its margin has its
# slowest root at a spectral radius 0.99970 per 5 ms step (waverider margins --actuator
# input_delay=0.0514: closed_loop_spectral_radius), a time constant h / (1 - rho) = 17 s, so 60 s
# leave e_final 1.46 ("bounded") and 180 s 0.0014; the rigid loop's decays within 60 s.
HORIZON = {"flexible": "180", "rigid": "60"}


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_delay_margin_confirmed_by_the_nonlinear_loop(waverider, model, tmp_path):
    """The sampled loop's delay_margin_both_s with the default actuators: with input_delay 10 %
    below it the regulator's verdict is converged, 10 % above it is not, and its error grows
    (flexible: bounded, e_final 31.7 at 60 s and 38.7 at 180 s; rigid: diverged), so a slowly
    converging loop cannot pass as unstable. The flexible horizon is 180 s (HORIZON: the slowest
    root at 0.9 x has a 17 s time constant; docs/actuators.md)."""
    from waverider import fmu as fmu_loop

    sampled = waverider("margins", "--design", model, "--plant", model, *DEFAULT_ACT)["sampled"]
    m = sampled["delay_margin_both_s"]
    verdicts = {}
    csv = tmp_path / "above.csv"
    for f in [0.9, 1.1]:
        r = waverider("simulate", "--plant", model, "--controller", model, "--duration", HORIZON[model],
                      "--actuator", f"input_delay={f * m}", *(["--csv", str(csv)] if f > 1 else []))
        verdicts[f] = r["verdict"]
    assert verdicts[0.9] == "converged" and verdicts[1.1] != "converged", (m, verdicts)
    if model == "rigid":
        assert verdicts[1.1] == "diverged", verdicts
    else:
        # The library's error e(t) of the run above the margin, at 60 s and at its end: it grows.
        rows = read_csv(csv)
        t = rows["time"]
        x = np.column_stack([rows[n] for n in fmu_loop.STATES])
        x_trim = np.array(waverider("trim", "--flexible")["x"])
        k = int(np.searchsorted(t, 60.0, side="right"))
        e60 = fmu_loop.judge(t[:k], x[:k], x_trim, 60.0)["e_final"]
        e_end = fmu_loop.judge(t, x, x_trim, float(HORIZON[model]))["e_final"]
        assert 1.0 < e60 < e_end, (e60, e_end)
    if model == "flexible":
        slow = waverider("margins", "--actuator", f"input_delay={0.9 * m}")["sampled"]["closed_loop_spectral_radius"]
        assert 0.9995 < slow < 0.9999, slow  # the reason for the 180 s horizon


def test_rigid_design_on_flexible_plant_with_actuators_is_unstable(waverider):
    m = waverider("margins", "--design", "rigid", "--plant", "flexible", *ACT)
    for kind in ["continuous", "sampled"]:
        assert m[kind]["stable"] is False and m[kind]["loops"] is None and m[kind]["delay_margin_both_s"] is None


def test_python_faces_equal_the_cli(waverider):
    import waverider as wr

    act = {"servo_omega": OMEGA, "servo_zeta": ZETA, "valve_tau": TAU_V, "input_delay": 0.012}
    assert wr.margins(actuators=act) == waverider("margins", *ACT, "--actuator", "input_delay=0.012")
    traj, summary = wr.simulate(duration=2.0, actuators=act)
    cli = waverider("simulate", "--duration", "2", *ACT, "--actuator", "input_delay=0.012")
    assert summary == cli and summary["actuators"]["input_delay"] == 0.012
    v = wr.Vehicle()
    t = v.trim(8.0, 26000.0)
    a, b = v.linearize(t.x, t.u, actuators={"servo_omega": OMEGA, "servo_zeta": ZETA, "valve_tau": TAU_V})
    assert np.array_equal(a, np.array(waverider("linearize", *ACT)["A"]))
    assert list(v.modes(actuators={"servo_omega": OMEGA})["mode"])[-2:] == ["servo", "fuel valve"]
    with pytest.raises(ValueError, match=r"actuators\['input_delay'\] 0.01: expected 0 for linearize"):
        v.linearize(t.x, t.u, actuators={"input_delay": 0.01})
    with pytest.raises(ValueError, match="'servo' is not an actuator parameter"):
        wr.simulate(actuators={"servo": 1.0})
    with pytest.raises(ValueError, match=r"actuators\['servo_zeta'\] -1: expected a damping ratio"):
        wr.margins(actuators={"servo_zeta": -1})
    with pytest.raises(ValueError, match=r"actuators\['input_delay'\] 1.5: expected a delay of at most 200 sampling"):
        wr.margins(actuators={"input_delay": 1.5})
    for call in [lambda: v.linearize(t.x, t.u, actuators={"servo_limit_max": 0.5}),
                 lambda: v.modes(actuators={"servo_limit_max": 0.5}), lambda: wr.simulate(actuators={"servo_limit_max": 0.5})]:
        with pytest.raises(ValueError, match=r"actuators\['servo_limit_max'\] 0.5: the trim's elevator deflection"):
            call()
