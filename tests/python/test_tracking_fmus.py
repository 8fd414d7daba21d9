"""The tracking FMUs of issue 12, LqiScheduled and Command (dist/*.fmu, dist/fmi3/*.fmu; `make fmus`),
through fmpy: validation, the Co-Simulation loop of scenario (b) against `waverider simulate`,
Model Exchange, FMI 3.0 against FMI 2.0, the FMU state, bad input, and the swap to LqrFlexible.

Reference values are independent of the FMU code paths where they can be: the native loop
(`waverider simulate --controller lqi-scheduled --command ...`), the standard (fmpy's validator),
and the definitions (der(int_v) = v - v_ref)."""
import json
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import ROOT, simulate_csv

sys.path.insert(0, str(ROOT / "examples"))
import fmu3_loop  # noqa: E402
from waverider import fmu as fmu_loop  # noqa: E402

DIST = fmu_loop.DIST
EXE = ROOT / "target" / "release" / "waverider"
NEW = ["LqiScheduled", "Command"]
H = 0.005


def native(tmp_path, *args):
    return simulate_csv(tmp_path, *args)


def native_rows(tmp_path, *extra):
    d = native(tmp_path, "--controller", "lqi-scheduled", *fmu_loop.command_line(), *extra)
    return np.column_stack([d[n] for n in ["time", *fmu_loop.STATES, *fmu_loop.INPUTS, "v_ref", "h_ref"]])


@pytest.mark.parametrize("fmi3", [False, True])
@pytest.mark.parametrize("name", NEW)
def test_validate(name, fmi3):
    path = str((fmu3_loop.DIST3 if fmi3 else DIST) / f"{name}.fmu")
    assert validate_fmu(path) == []
    md = read_model_description(path)
    assert md.coSimulation is not None and md.modelExchange is not None
    if fmi3 and name == "LqiScheduled":
        dm = next(v for v in md.modelVariables if v.name == "design_model")
        assert dm.type == "Enumeration" and dm.declaredType.name == "DesignModel"
        assert [(i.name, int(i.value)) for i in dm.declaredType.items] == [("rigid", 1), ("flexible", 2)]


def test_value_references_unique_across_types():
    for name in NEW:
        md = read_model_description(str(DIST / f"{name}.fmu"))
        vrs = [v.valueReference for v in md.modelVariables]
        assert len(vrs) == len(set(vrs)), name


@pytest.fixture(scope="module")
def climb():
    return fmu_loop.climb_loop("LqiScheduled")


def test_climb_gauss_seidel_equals_native(tmp_path, climb):
    """Scenario (b) through Command -> LqiScheduled <-> HypersonicVehicle (fmpy, Gauss-Seidel)
    equals `waverider simulate` (Gauss-Seidel): same code, same inputs, same arithmetic, so the
    only freedom left is none (asserted to 1e-12 of the state scale; measured 0)."""
    rows = climb["rows"]
    ref = native_rows(tmp_path)
    assert climb["discard"] is None
    assert rows.shape == ref.shape == (40001, 16)
    err = np.max(np.abs(rows[:, 1:12] - ref[:, 1:12]) / fmu_loop.SCALE)
    print(f"climb loop (fmpy GS) vs native: max |dx|/s = {err:.2e}")
    assert err <= 1e-12, err
    # The command's references are the native ones, to the bit (the same stepping code).
    assert np.array_equal(rows[:, 14:16], ref[:, 14:16])
    assert np.max(np.abs(rows[:, 12:14] - ref[:, 12:14])) <= 1e-12
    # And it tracks: the targets of scenario (b) at the end (issue 11's figures: 0.069 m/s, 0.47 m).
    cmd = fmu_loop.climb_scenario()["command"]
    assert abs(rows[-1, 1] - cmd["v_1"]) < 0.5 and abs(rows[-1, 4] - cmd["h_1"]) < 2.0
    # The README's "Swapping" row for LqiScheduled, pinned: end +0.069 m/s, +0.47 m; peak
    # |alpha - alpha0| 0.0088 rad.
    assert rows[-1, 1] - cmd["v_1"] == pytest.approx(0.069, abs=1e-3)
    assert rows[-1, 4] - cmd["h_1"] == pytest.approx(0.47, abs=5e-3)
    assert np.max(np.abs(rows[:, 2] - rows[0, 2])) == pytest.approx(0.0088, abs=5e-5)


def test_swap_to_lqr_flexible_does_not_track(climb):
    """Item 4: the regulator in place of LqiScheduled ignores the command and regulates back to
    the trim it was designed at (Ma 7.5 / 25 km), so it ends about the whole climb short."""
    r = fmu_loop.climb_loop("LqrFlexible")
    rows = r["rows"]
    assert r["discard"] is None and len(rows) == 40001
    sc = fmu_loop.climb_scenario()
    v0, h0 = sc["command"]["v0"], sc["command"]["h0"]
    v1, h1 = sc["command"]["v_1"], sc["command"]["h_1"]
    # Still at its trim: the whole run within 1e-6 m/s and 1e-6 m of the start (measured: 0, the
    # inputs moving by 8e-16), about 310 m/s and 2000 m short of the target.
    assert np.max(np.abs(rows[:, 1] - v0)) < 1e-6 and np.max(np.abs(rows[:, 4] - h0)) < 1e-6
    assert np.max(np.abs(rows[:, 12:14] - rows[0, 12:14])) < 1e-12
    assert v1 - rows[-1, 1] > 300 and h1 - rows[-1, 4] > 1990
    # The README's "Swapping" row for LqrFlexible: -309.72 m/s, -2000.00 m, peak 0.0000 rad.
    assert rows[-1, 1] - v1 == pytest.approx(-309.72, abs=5e-3)
    assert rows[-1, 4] - h1 == pytest.approx(-2000.0, abs=5e-3)
    assert np.max(np.abs(rows[:, 2] - rows[0, 2])) < 5e-5
    # While the LQI ends at the targets.
    assert abs(climb["rows"][-1, 1] - v1) < 0.5


def test_fmi3_climb_equals_fmi2(climb):
    r3 = fmu_loop.climb_loop("LqiScheduled", duration=20.0, fmu_class=fmu3_loop.Fmu3)
    n = len(r3["rows"])
    assert n == 4001 and np.array_equal(r3["rows"], climb["rows"][:n])


@pytest.mark.parametrize("fmi3", [False, True])
def test_command_model_exchange_is_the_shaped_reference(fmi3):
    """ME outputs are a function of time: fmpy's ME run (no states) samples them; they equal the CS
    references at the communication points (both are sim::command's rate limiter)."""
    sv = dict(fmu_loop.climb_scenario()["command"])
    kw = dict(stop_time=200.0, output_interval=0.5, start_values=sv, output=["v_ref", "h_ref"])
    path = str((fmu3_loop.DIST3 if fmi3 else DIST) / "Command.fmu")
    cs = simulate_fmu(path, fmi_type="CoSimulation", **kw)
    me = simulate_fmu(path, fmi_type="ModelExchange", solver="Euler", step_size=0.5, **kw)
    assert len(cs) == len(me) == 401
    for n in ("v_ref", "h_ref"):
        assert np.max(np.abs(cs[n] - me[n])) <= 1e-9 * np.max(np.abs(cs[n])), n
    # Shaped: 2 m/s^2 and 20 m/s from t = 1 s; the altitude ramp (2000 m) ends at 101 s.
    assert cs["h_ref"][np.searchsorted(cs["time"], 51.0)] == pytest.approx(sv["h0"] + 1000.0, abs=1e-6)
    assert cs["h_ref"][-1] == sv["h_1"] and cs["v_ref"][-1] == sv["v_1"]


@pytest.mark.parametrize("h", [0.3, 0.37, 0.25])
@pytest.mark.parametrize("fmi3", [False, True])
def test_command_cs_equals_me_whatever_the_grid(fmi3, h):
    """Issue 22 item 6: DoStep(t, h) gives the references at t + h of the continuous profile, also when
    a segment time lies inside the step. time_1 = 1 s, v_1 = 2400 m/s, h_1 = 26100 m: with h = 0.3 s
    the step (0.9, 1.2) straddles time_1, and at t = 1.2 s the ramp (2 m/s^2, 20 m/s) has run 0.2 s:
    (v0 + 0.4, h0 + 4), as Model Exchange (a function of time) gives; before the fix CS started the
    ramp at the next communication point, 0.2 s late for the whole ramp. CS = ME to 1e-9 on grids that
    straddle time_1 (0.3, 0.37) and one that hits it (0.25)."""
    path = str((fmu3_loop.DIST3 if fmi3 else DIST) / "Command.fmu")
    start = {v.name: float(v.start) for v in read_model_description(path).modelVariables
             if v.start is not None and v.name in ("v0", "h0")}
    sv = {"segments": 1, "time_1": 1.0, "v_1": 2400.0, "h_1": 26100.0}
    kw = dict(stop_time=round(32 * h, 10), output_interval=h, start_values=sv, output=["v_ref", "h_ref"])
    cs = simulate_fmu(path, fmi_type="CoSimulation", **kw)
    me = simulate_fmu(path, fmi_type="ModelExchange", solver="Euler", step_size=h, **kw)
    assert len(cs) == len(me) and np.array_equal(cs["time"], me["time"])
    for n in ("v_ref", "h_ref"):
        assert np.max(np.abs(cs[n] - me[n])) <= 1e-9 * np.max(np.abs(me[n])), (n, np.max(np.abs(cs[n] - me[n])))
    if h == 0.3:
        k = int(np.argmin(np.abs(cs["time"] - 1.2)))
        assert cs["v_ref"][k] == pytest.approx(start["v0"] + 0.4, abs=1e-9)
        assert cs["h_ref"][k] == pytest.approx(start["h0"] + 4.0, abs=1e-9)
    # The shaped end: h reaches h_1 at 1 + 100/20 = 6 s, v reaches v_1 at 1 + (2400 - v0)/2.
    assert cs["h_ref"][-1] == pytest.approx(26100.0, abs=1e-9) and cs["v_ref"][-1] == pytest.approx(2400.0, abs=1e-9)


@pytest.mark.parametrize("fmi3", [False, True])
@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_command_starts_at_the_start_time(fmi3, fmi_type):
    """The profile's times are absolute: with startTime = 10 s the first outputs are the references
    at 10 s, 9 s into the shaped ramps that start at time_1 = 1 s (2 m/s^2 and 20 m/s, neither
    target reached): v0 + 18 m/s and h0 + 180 m, not (v0, h0)."""
    sv = dict(fmu_loop.climb_scenario()["command"])
    path = str((fmu3_loop.DIST3 if fmi3 else DIST) / "Command.fmu")
    start = {v.name: v.start for v in read_model_description(path).modelVariables}
    rates = {n: float(sv.get(n, start[n])) for n in ("rate_v", "rate_h")}
    assert sv["time_1"] == 1.0 and rates == {"rate_v": 2.0, "rate_h": 20.0}
    kw = dict(start_time=10.0, stop_time=20.0, output_interval=0.5, start_values=sv, output=["v_ref", "h_ref"])
    if fmi_type == "ModelExchange":
        kw.update(solver="Euler", step_size=0.5)
    r = simulate_fmu(path, fmi_type=fmi_type, **kw)
    assert r["time"][0] == 10.0
    assert r["v_ref"][0] == pytest.approx(sv["v0"] + 18.0, abs=1e-9)
    assert r["h_ref"][0] == pytest.approx(sv["h0"] + 180.0, abs=1e-9)
    assert r["h_ref"][-1] == pytest.approx(sv["h0"] + 380.0, abs=1e-9)


def test_lqi_model_exchange():
    """ME: the integrators are the two continuous states; their derivatives are v - v_ref and
    h - h_ref (no limit binds), and the outputs follow the inputs and states at once."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Model
    path = str(DIST / "LqiScheduled.fmu")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    assert md.numberOfContinuousStates == 2
    m = FMU2Model(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="LqiScheduled", instanceName="me")
    m.instantiate(callbacks=fmu_loop.LOG.callbacks)
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    m.enterContinuousTimeMode()
    import ctypes
    buf = (ctypes.c_double * 2)()

    def derivatives():
        m.getDerivatives(buf, 2)
        return list(buf)

    u0 = m.getReal([vr["phi"], vr["delta_e"]])
    m.setReal([vr["v"], vr["h"]], [2392.4506271395016 + 3.0, 26000.0 - 40.0])
    assert derivatives() == pytest.approx([3.0, -40.0], abs=1e-9)
    u1 = m.getReal([vr["phi"], vr["delta_e"]])
    assert u1 != u0
    m.setContinuousStates((ctypes.c_double * 2)(100.0, -2000.0), 2)
    u2 = m.getReal([vr["phi"], vr["delta_e"]])
    m.getContinuousStates(buf, 2)
    assert u2 != u1 and list(buf) == [100.0, -2000.0]
    assert m.getReal([vr["int_v"], vr["int_h"]]) == [100.0, -2000.0]
    # Explicit Euler on the ME FMU with the inputs held over each step is the CS law, bit for bit:
    # the CS DoStep is the output at the sample, then int += h * rate.
    m.setContinuousStates((ctypes.c_double * 2)(0.0, 0.0), 2)
    cs = fmu_loop.Fmu("LqiScheduled", instance_name="me-vs-cs")
    try:
        state = [0.0, 0.0]
        for k in range(200):
            x_in = [2392.4506271395016 + 2.0 * np.sin(0.05 * k), 26000.0 - 0.3 * k]
            m.setReal([vr["v"], vr["h"]], x_in)
            cs.slave.setReal([vr["v"], vr["h"]], x_in)
            u_me = m.getReal([vr["phi"], vr["delta_e"]])
            rate = derivatives()
            state = [state[0] + H * rate[0], state[1] + H * rate[1]]
            m.setContinuousStates((ctypes.c_double * 2)(*state), 2)
            cs.slave.doStep(k * H, H)
            assert cs.get(["phi", "delta_e"]).tolist() == u_me, k
            assert cs.get(["int_v", "int_h"]).tolist() == state, k
    finally:
        cs.close()
    m.terminate()
    m.freeInstance()


def test_fmu_state_round_trip_is_bit_exact():
    """Serialize mid-run, step on, restore: the integrators, outputs and the command's references
    repeat bit for bit."""
    # About the default design trim (the inputs' start), commanded +10 m/s and +100 m at 0.5 s.
    ctrl = fmu_loop.Fmu("LqiScheduled", instance_name="c")
    cmd = fmu_loop.Fmu("Command", instance_name="k")
    v0 = cmd.get(["v0"])[0]
    cmd.restart({"segments": 1, "time_1": 0.5, "v_1": v0 + 10.0, "h_1": 26100.0})
    names = ["phi", "delta_e", "int_v", "int_h"]
    try:
        x = np.array([ctrl.get([s])[0] for s in fmu_loop.STATES])
        x[0] += 5.0
        x[3] -= 30.0

        def run(t0, n):
            out = []
            for k in range(n):
                t = t0 + k * H
                ctrl.slave.setReal([ctrl.vr[s] for s in fmu_loop.STATES + ["v_ref", "h_ref"]],
                                   list(x) + list(cmd.get(["v_ref", "h_ref"])))
                ctrl.slave.doStep(t, H)
                cmd.slave.doStep(t, H)
                out.append(np.concatenate([ctrl.get(names), cmd.get(["v_ref", "h_ref"])]))
            return np.array(out)

        run(0.0, 300)
        sc_bytes = ctrl.slave.serializeFMUstate(ctrl.slave.getFMUstate())
        sk_bytes = cmd.slave.serializeFMUstate(cmd.slave.getFMUstate())
        a = run(1.5, 200)
        ctrl.slave.setFMUstate(ctrl.slave.deSerializeFMUstate(sc_bytes))
        cmd.slave.setFMUstate(cmd.slave.deSerializeFMUstate(sk_bytes))
        b = run(1.5, 200)
        assert np.array_equal(a, b)
        assert abs(a[-1, 2]) > 0 and abs(a[-1, 3]) > 0  # the integrators did move
    finally:
        ctrl.close()
        cmd.close()


def test_bad_input_is_refused_with_a_log_line():
    c = fmu_loop.Fmu("LqiScheduled", instance_name="bad-lqi")
    try:
        with pytest.raises(FMICallException):
            c.slave.setReal([c.vr["h_ref"]], [float("nan")])
        assert any("h_ref = NaN is not allowed" in m for m in fmu_loop.LOG.messages("bad-lqi"))
    finally:
        c.close()
    # v_ref <= 0 (a host's connectors before the first exchange): refused with a warning, the step
    # holds outputs and integrators.
    c = fmu_loop.Fmu("LqiScheduled", instance_name="zero-ref")
    try:
        u0 = c.get(["phi", "delta_e"])
        c.slave.setReal([c.vr["v_ref"], c.vr["h_ref"], c.vr["v"]], [0.0, 0.0, 2400.0])
        c.slave.doStep(0.0, H)
        assert np.array_equal(c.get(["phi", "delta_e", "int_v", "int_h"]), np.concatenate([u0, [0.0, 0.0]]))
        warn = fmu_loop.LOG.messages("zero-ref", status=1)
        assert any("v_ref = 0 m/s is not allowed" in m and "holds" in m for m in warn), warn
        # Held again: no second warning. Then a usable reference is tracked, after which v_ref = 0
        # is an Error (the hold is only for the connections before the first usable reference).
        c.slave.doStep(H, H)
        assert len(fmu_loop.LOG.messages("zero-ref", status=1)) == len(warn)
        c.slave.setReal([c.vr["v_ref"], c.vr["h_ref"]], [2400.0, 26000.0])
        c.slave.doStep(2 * H, H)
        c.slave.setReal([c.vr["v_ref"]], [0.0])
        with pytest.raises(FMICallException):
            c.slave.doStep(3 * H, H)
        err = fmu_loop.LOG.messages("zero-ref", status=3)
        assert any("v_ref = 0 m/s is not allowed" in m and "has tracked a usable reference" in m for m in err), err
    finally:
        c.close()
    for name, vr_name, value, text in [
        ("Command", "rate_v", 0.0, "rate_v = 0 is not allowed"),
        ("Command", "v_3", -1.0, "v_3 = -1 is not allowed"),
        ("LqiScheduled", "q_int_h", 0.0, "q_int_h = 0 is not allowed"),
        ("LqiScheduled", "r_phi", 0.0, "r_phi = 0 is not allowed: a finite number > 0"),
        ("LqiScheduled", "q_v", -1.0, "q_v = -1 is not allowed: a finite number >= 0"),
        ("LqiScheduled", "mach_min", 0.5, "mach_min = 0.5 is not allowed: expected a finite Mach number > 1"),
        ("LqiScheduled", "altitude_max", 90000.0, "altitude_max = 90000 is not allowed: expected an altitude in [0, 85999] m"),
        ("LqiScheduled", "phi_min", -0.1, "phi_min = -0.1 is not allowed"),
    ]:
        with pytest.raises(FMICallException):
            fmu_loop.Fmu(name, instance_name=f"bad-{vr_name}", start_values={vr_name: value})
        assert any(text in m for m in fmu_loop.LOG.messages(f"bad-{vr_name}")), fmu_loop.LOG.messages(f"bad-{vr_name}")
    # A state weight 0 is allowed (modelDescription min = 0, Weights::validate: q >= 0).
    small = {"mach_min": 7.5, "mach_max": 8.0, "altitude_min": 25000.0, "altitude_max": 26000.0}
    c = fmu_loop.Fmu("LqiScheduled", instance_name="q-zero", start_values={**small, "q_theta": 0.0})
    try:
        assert c.get(["q_theta"])[0] == 0.0 and c.get(["closed_loop_max_re"])[0] < 0
    finally:
        c.close()
    # Times that decrease: refused at ExitInitializationMode.
    with pytest.raises(FMICallException):
        fmu_loop.Fmu("Command", instance_name="bad-order", start_values={"segments": 2, "time_1": 5.0, "time_2": 1.0})
    assert any("before the previous one" in m for m in fmu_loop.LOG.messages("bad-order"))


def lqi_designs(machs, altitudes):
    """`waverider lqr --integral --json` at each grid point that has a trim (the others fail)."""
    out = []
    for m in machs:
        for h in altitudes:
            r = subprocess.run([str(EXE), "lqr", "--integral", "--json", "--mach", repr(float(m)), "--altitude", repr(float(h))],
                               capture_output=True, text=True)
            if r.returncode == 0:
                out.append(json.loads(r.stdout))
    return out


def envelope_trimmed(waverider, *args):
    return sum(p["trim"] for p in waverider("envelope", *args)["points"])


def test_calculated_parameters(waverider):
    """flyable_points against `waverider envelope` on the same grid (its own trim by continuation,
    independent of the schedule's direct trims): at the defaults Ma 9 / 24 km has no flexible trim,
    34 of 35 points (every trimmed point's trim input is within the limits there). The closed loops
    are stable at every point (largest real part over the grid: -0.063 1/s)."""
    c = fmu_loop.Fmu("LqiScheduled", instance_name="calc")
    try:
        n = c.slave.getInteger([c.vr["flyable_points"]])[0]
        re = c.get(["closed_loop_max_re"])[0]
        assert n == envelope_trimmed(waverider, "--mach", "7:9:0.5", "--altitude", "24000:30000:1000") == 34
        # closed_loop_max_re is the largest real part of `waverider lqr --integral` over the
        # flyable points (each point designed by the CLI on its own).
        designs = lqi_designs(np.arange(7.0, 9.01, 0.5), np.arange(24000.0, 30001.0, 1000.0))
        assert len(designs) == n
        assert re == pytest.approx(max(d["closed_loop_max_re"] for d in designs), rel=1e-6, abs=1e-9)
        assert -0.2 < re < 0
    finally:
        c.close()
    # The limits' part of flyability: with phi_max between the trims' phi values, exactly the
    # points whose trim phi is within [phi_min, phi_max] stay flyable.
    phis = sorted(d["u_trim"][0] for d in designs)
    phi_max = 0.5 * (phis[len(phis) // 2] + phis[len(phis) // 2 + 1])
    t = fmu_loop.Fmu("LqiScheduled", instance_name="calc-phi", start_values={"phi_max": phi_max})
    try:
        n_phi = t.slave.getInteger([t.vr["flyable_points"]])[0]
        inside = [d for d in designs if d["u_trim"][0] <= phi_max]
        assert 0 < n_phi == len(inside) < n
        assert t.get(["closed_loop_max_re"])[0] == pytest.approx(
            max(d["closed_loop_max_re"] for d in inside), rel=1e-6, abs=1e-9)
    finally:
        t.close()
    r = fmu_loop.Fmu("LqiScheduled", instance_name="calc-rigid", start_values={"design_model": 1, "mach_max": 8.0})
    try:
        n = r.slave.getInteger([r.vr["flyable_points"]])[0]
        assert n == envelope_trimmed(waverider, "--rigid", "--mach", "7:8:0.5", "--altitude", "24000:30000:1000") == 21
    finally:
        r.close()


def test_lqi_model_exchange_against_co_simulation_figure():
    """The figure docs/fmi.md and LqiScheduled's FMU documentation state (issue 22, "Also"): flown fully
    continuous (plant + LqiScheduled + Command in Model Exchange, RK45 at rtol 1e-9) the climb differs
    from the 5 ms Co-Simulation loop by a few thousandths of a state's nominal over 20 s
    (`examples/lqi_me_vs_cs.py 20`): more than the tolerance by far, as expected from held against
    continuous inputs, and bounded. The figure is read where it is stated, the generated FMU's
    `documentation/index.html` (dist/LqiScheduled.fmu, written by fmu-build) and the script's output
    quoted in docs/fmi.md, and each must agree with the script's measured value within its printed
    precision (issue 22 follow-up, item 7)."""
    import re
    import zipfile
    import lqi_me_vs_cs
    err, state, t = lqi_me_vs_cs.main(20.0)
    assert 1e-3 < err < 5e-3 and state.startswith("eta"), (err, state, t)

    def agrees(printed):
        """|err - printed| within half a unit of the printed figure's last digit."""
        mantissa, exp = printed.lower().split("e")
        digits = len(mantissa.split(".")[1]) if "." in mantissa else 0
        return abs(err - float(printed)) <= 0.5 * 10.0 ** (int(exp) - digits) * (1 + 1e-9)

    with zipfile.ZipFile(DIST / "LqiScheduled.fmu") as z:
        doc = z.read("documentation/index.html").decode()
    fmu_fig = re.findall(r"by up to ([0-9.]+e[-+]?\d+) of a state's nominal", doc)
    assert len(fmu_fig) == 1, fmu_fig
    from docblocks import block
    docs = block("docs/fmi.md", "lqi-me-vs-cs")
    docs_fig = re.findall(r"max \|dx\|/nominal = ([0-9.]+e[-+]?\d+)", docs)
    assert len(docs_fig) == 1, docs_fig
    for where, fig in [("LqiScheduled documentation/index.html", fmu_fig[0]), ("docs/fmi.md", docs_fig[0])]:
        assert agrees(fig), f"{where} states {fig}, examples/lqi_me_vs_cs.py measures {err:.3e}"


@pytest.mark.parametrize("fmi3", [False, True])
def test_command_cs_equals_me_just_before_a_segment_time(fmi3):
    """Issue 22 follow-up (item 3): one tolerance for the segment-time cuts. A step that ends
    5e-9 s before time_1 = 10 s (more than the 1e-9 s absolute of `Command::target` before the fix,
    less than the 1e-9 relative = 1e-8 s of the cut in DoStep) must leave the next step, 0.3 s,
    ramping toward segment 1 from its start, as Model Exchange (a function of time) gives: CS = ME
    to 1e-9. Before the fix DoStep saw no segment time inside the next step (it is within 1e-8 s of
    its start) and Command::target saw none in force at its start (5e-9 > 1e-9): the ramp started
    one step late, v_ref 0.6 m/s behind."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Model, FMU2Slave
    from fmpy.fmi3 import FMU3Model, FMU3Slave
    path = str((fmu3_loop.DIST3 if fmi3 else DIST) / "Command.fmu")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(path)
    t1, delta, h = 10.0, 5e-9, 0.3
    reals = {"time_1": t1, "v_1": 2400.0, "h_1": 26100.0}

    def run(cls, ident):
        fmu = cls(guid=md.guid, unzipDirectory=unzip, modelIdentifier=ident, instanceName="cut")
        fmu.instantiate()
        if fmi3:
            fmu.enterInitializationMode(startTime=0.0)
            fmu.setInt32([vr["segments"]], [1])
            fmu.setFloat64([vr[k] for k in reals], list(reals.values()))
            fmu.exitInitializationMode()
            get = fmu.getFloat64
        else:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.setInteger([vr["segments"]], [1])
            fmu.setReal([vr[k] for k in reals], list(reals.values()))
            fmu.exitInitializationMode()
            get = fmu.getReal
        return fmu, get

    cs, get_cs = run(FMU3Slave if fmi3 else FMU2Slave, md.coSimulation.modelIdentifier)
    cs.doStep(0.0, t1 - delta)
    cs.doStep(t1 - delta, h)
    y_cs = np.array(get_cs([vr["v_ref"], vr["h_ref"]]))
    me, get_me = run(FMU3Model if fmi3 else FMU2Model, md.modelExchange.modelIdentifier)
    if fmi3:
        me.updateDiscreteStates()
    else:
        me.newDiscreteStates()
    me.enterContinuousTimeMode()
    me.setTime(t1 - delta + h)
    y_me = np.array(get_me([vr["v_ref"], vr["h_ref"]]))
    assert np.all(np.abs(y_cs - y_me) <= 1e-9 * np.abs(y_me)), (y_cs, y_me, y_cs - y_me)
    v0 = float(next(v.start for v in md.modelVariables if v.name == "v0"))
    assert y_cs[0] == pytest.approx(v0 + 2.0 * h, abs=1e-6)
    for f in (cs, me):
        f.terminate()
        f.freeInstance()
