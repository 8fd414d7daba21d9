"""The closed loop in real co-simulation engines (issue 5): libcosim (SSP and OSP), fmpy's SSP
runner, and the container FMU. Needs `make fmus` (dist/ssp, dist/osp, dist/ClosedLoopLqrFlexible.fmu).

Conventions, and how each is accounted for:
* libcosim and the container FMU: after initialization each output is handed to the connected
  inputs, so the plant's first step uses the controller's initialization output u* (computed
  before the plant's outputs reached it); from the second step on the scheme is Jacobi (the
  plant on [t_k, t_k + h) uses the control computed from x(t_{k-1})). The native reference is
  `waverider simulate --ordering jacobi --first-input trim`. libcosim's time series drop step 0,
  so its samples start at t = h.
* fmpy's SSP runner: connectors start at 0.0 (not at the FMUs' start values), so the plant's
  first step sees phi = delta_e = 0 and the controller's first step sees x = 0; result rows carry
  the time at the start of the step with the values after it; time is accumulated in floating
  point (30 s / 5 ms gives 6001 steps); and it applies only the parameter_set argument, not the
  SSD's ParameterBindings, so the tests pass the bindings read from the .ssv files.
"""
import re
import subprocess

import numpy as np
from numpy.lib.recfunctions import structured_to_unstructured
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd
from fmpy.validation import validate_fmu

from conftest import ROOT, read_csv, simulate_csv

from waverider import fmu as fmu_loop  # noqa: E402

DIST = ROOT / "dist"
EXE = ROOT / "target" / "release" / "waverider"
H = 0.005
NS = 5_000_000


def native(tmp_path, *args):
    """The run as a plain array: time, then the columns in the CLI's order."""
    return structured_to_unstructured(simulate_csv(tmp_path, *args))


def verdict(t, x, x_trim, duration=30.0):
    """The library's rule (MODEL.md (S-10.5)), through examples/fmu_loop.py."""
    return fmu_loop.judge(t, x, x_trim, duration)["verdict"]


def flex_trim(waverider):
    x = np.array(waverider("trim", "--flexible")["x"])
    return x


# ---- libcosim ---------------------------------------------------------------------------------

def libcosim_run(execution_factory, until_ns=30_000_000_000):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)
    ex = execution_factory()
    plant = ex.slave_index_from_instance_name("plant")
    obs = CosimObserver.create_time_series(buffer_size=10000)
    ex.add_observer(obs)
    for vr in range(11):
        obs.start_time_series(plant, vr, CosimVariableType.REAL)
    ok = ex.simulate_until(until_ns)
    end = ex.status().current_time
    cols, times = [], None
    for vr in range(11):
        t, _steps, v = obs.time_series_real_samples(plant, vr, from_step=1, sample_count=until_ns // NS + 1000)
        cols.append(np.array(v))
        times = np.array(t) * 1e-9
    return ok, end, times, np.column_stack(cols)


@pytest.mark.parametrize("source", ["ssp", "osp"])
def test_libcosim_flexible_loop(tmp_path, waverider, source):
    from libcosimpy.CosimExecution import CosimExecution
    if source == "ssp":
        factory = lambda: CosimExecution.from_ssp_file(str(DIST / "ssp" / "closed-loop-lqr-flexible.ssp"), step_size=NS)
    else:
        factory = lambda: CosimExecution.from_osp_config_file(str(DIST / "osp" / "closed-loop-lqr-flexible"))
    ok, end, t, x = libcosim_run(factory)
    assert ok and end == 30_000_000_000
    assert len(t) == 6000 and abs(t[0] - H) < 1e-12
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi", "--first-input", "trim")
    err = np.max(np.abs(x - ref[1:, 1:12]) / fmu_loop.SCALE)
    print(f"libcosim ({source}) vs native jacobi --first-input trim: max |dx|/s = {err:.2e}")
    # Both are error-controlled solutions within 8.3e-10 of s of the exact one over 30 s (README
    # "Integrator accuracy"); libcosim's communication times are integer nanoseconds, so a step
    # size can differ by an ulp and the integrator's h/2^k step decisions then differ on a few
    # intervals. A wrong connection, ordering or first input would differ by 1e-3 or more.
    assert err <= 1e-8, err
    assert verdict(t, x, flex_trim(waverider)) == "converged"


def test_libcosim_rigid_loop_ends_in_discard():
    from libcosimpy.CosimExecution import CosimExecution
    ok, end, t, x = libcosim_run(lambda: CosimExecution.from_ssp_file(str(DIST / "ssp" / "closed-loop-lqr-rigid.ssp"), step_size=NS))
    # MODEL.md §13: the plant cannot complete the step from t = 0.320 s (detached elevator shock).
    assert not ok
    assert end == 320_000_000
    assert abs(t[-1] - 0.320) < 1e-9


def without_omsimulator_annotations(ssp, out):
    """`ssp` as it was before OMSimulator's needs (issue 24): the SSD and system named as the file
    (with dashes) and no org.openmodelica annotation; every other entry byte for byte."""
    import zipfile
    with zipfile.ZipFile(ssp) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    text = entries["SystemStructure.ssd"].decode()
    ident = ssp.stem.replace("-", "_")
    plain = re.sub(r'\s*<ssd:Annotations>\s*<ssc:Annotation type="org.openmodelica">.*?</ssc:Annotation>\s*</ssd:Annotations>',
                   "", text, flags=re.S)
    plain = plain.replace(f'name="{ident}"', f'name="{ssp.stem}"')
    plain = re.sub(r' xmlns:oms="[^"]*"', "", plain)
    assert "oms:" not in plain and "org.openmodelica" not in plain and plain.count(f'name="{ssp.stem}"') == 2, plain
    entries["SystemStructure.ssd"] = plain.encode()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for n, b in entries.items():
            z.writestr(n, b)
    return out


def test_omsimulator_annotations_change_nothing(tmp_path):
    """The shipped flexible SSP and the same SSP without OMSimulator's names and annotations give
    fmpy and libcosim the same results, bit for bit (2 s of the loop in each: every step runs the
    same code on the same numbers, so a difference would be in the first steps already)."""
    from libcosimpy.CosimExecution import CosimExecution
    ssp = DIST / "ssp" / "closed-loop-lqr-flexible.ssp"
    plain = without_omsimulator_annotations(ssp, tmp_path / "closed-loop-lqr-flexible.ssp")
    runs = []
    for p in (ssp, plain):
        r = simulate_ssp(str(p), stop_time=2.0, step_size=H, parameter_set=bindings(ssp))
        ok, end, t, x = libcosim_run(lambda: CosimExecution.from_ssp_file(str(p), step_size=NS), 2_000_000_000)
        assert ok and end == 2_000_000_000 and len(t) == 400
        runs.append((np.column_stack([r[f"plant.{n}"] for n in fmu_loop.STATES]), x))
    (fmpy_shipped, cosim_shipped), (fmpy_plain, cosim_plain) = runs
    assert fmpy_shipped.shape == (401, 11) and np.array_equal(fmpy_shipped, fmpy_plain)
    assert np.array_equal(cosim_shipped, cosim_plain)
    # The runs move (1.4 m/s in v over the 2 s): equal, not trivially constant.
    assert np.ptp(cosim_shipped[:, 0]) > 1.0 and np.ptp(fmpy_shipped[:, 0]) > 1.0


# ---- fmpy's SSP runner --------------------------------------------------------------------------

def bindings(ssp):
    """The SSD's parameter bindings as fmpy parameter_set entries ("component.name")."""
    ssd = read_ssd(str(ssp))
    params = [Parameter(name=f"{c.name}.{p.name}", type=p.type, value=p.value)
              for c in ssd.system.elements for b in c.parameterBindings for ps in b.parameterValues for p in ps.parameters]
    assert {p.name for p in params} >= {"plant.dv0", "plant.dalpha0", "plant.mach0", "plant.h0", "controller.mach0"}
    return ParameterSet(parameters=params)


def test_fmpy_ssp_flexible_loop(tmp_path, waverider):
    ssp = DIST / "ssp" / "closed-loop-lqr-flexible.ssp"
    r = simulate_ssp(str(ssp), stop_time=30.0, step_size=H, parameter_set=bindings(ssp))
    states = np.column_stack([r[f"plant.{n}"] for n in fmu_loop.STATES])
    # Accumulated floating-point time: one step more than 30 s / 5 ms.
    assert len(r) == 6001
    assert r["time"][0] == 0.0
    # Row 0 is stamped t = 0 but holds the state after the first step, which ran with the
    # connectors' initial 0.0 as inputs: equal to the plant stepped open loop with phi = delta_e = 0.
    table = tmp_path / "zero.csv"
    table.write_text("time,phi,delta_e\n0,0,0\n")
    one = native(tmp_path, "--plant", "flexible", "--controller", "none", "--inputs", str(table), "--duration", "0.005")
    assert np.max(np.abs(states[0] - one[1, 1:12]) / fmu_loop.SCALE) <= 1e-9
    x_trim = flex_trim(waverider)
    t = r["time"] + H  # the state's own time
    # fmpy ran one step past 30 s: the horizon is the last state's time.
    assert abs(t[-1] - (30.0 + H)) < 1e-9, t[-1]
    assert verdict(t, states, x_trim, duration=t[-1]) == "converged"
    # `waverider simulate --ordering jacobi --first-input zero` is this convention natively (the
    # LQR's first sample at x = 0, limited to its output limits): equal to the last bit (measured
    # 0.0), bound 1e-12 of the scale. Row k of fmpy holds the state after step k: native row k + 1.
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi",
                 "--first-input", "zero")
    err = np.max(np.abs(states[:6000] - ref[1:, 1:12]) / fmu_loop.SCALE)
    print(f"fmpy SSP runner vs native jacobi --first-input zero: max |dx|/s = {err:.2e}")
    assert err <= 1e-12, err
    # Without the parameter_set, fmpy ignores the SSD's bindings: no perturbation, the plant
    # stays at its trim for the first step (a difference to the standard, asserted here).
    r0 = simulate_ssp(str(ssp), stop_time=0.01, step_size=H)
    assert abs(r0["plant.v"][0] - x_trim[0]) < 0.5 and abs(states[0][0] - x_trim[0]) > 5


def test_fmpy_ssp_rigid_loop_ends_in_discard():
    ssp = DIST / "ssp" / "closed-loop-lqr-rigid.ssp"
    # LOG keeps every test's lines, and an earlier loop's plant (also "plant") may have logged its
    # own Discard: read only this run's.
    fmu_loop.LOG.lines.clear()
    with pytest.raises(FMICallException) as e:
        simulate_ssp(str(ssp), stop_time=30.0, step_size=H, parameter_set=bindings(ssp))
    assert e.value.status == 2  # fmi2Discard
    # fmpy's C logger proxy keeps one Python target; examples/fmu_loop.py installs it (LOG) when
    # imported, so the plant's log lines arrive there.
    log = "\n".join(fmu_loop.LOG.messages("plant", status=2))
    m = re.search(r"the step from t = ([0-9.]+) s .*elevator windward shock detaches", log)
    assert m, log
    # The time in the log line is the currentCommunicationPoint of the step that fails, i.e. the
    # start of its interval (the plant also reports it as fmi2LastSuccessfulTime; fmpy's runner
    # does not ask), as fmpy accumulates it: 0.31000000000000016 = 62 additions of h.
    # MODEL.md §13 (native loop, Gauss-Seidel or Jacobi) and the libcosim test above fail on step
    # 64, [0.320, 0.325) s. Here it is step 62, [0.310, 0.315) s: fmpy's runner is Jacobi with all
    # connectors starting at 0.0, so the controller's first step sees x = 0 and outputs its limits
    # (phi, delta_e) = (2.0, -0.5), which the plant holds on [h, 2h). That step, not the plant's
    # first one with phi = delta_e = 0, moves the detachment two steps earlier (a hand-written
    # Jacobi loop fails on step 62 whenever the controller's first input is 0 and on step 64 when
    # it is x(0), whatever the plant's first input).
    assert abs(float(m.group(1)) - 62 * H) < 1e-9, m.group(1)


# ---- the container FMU --------------------------------------------------------------------------

def test_container_fmu(tmp_path, waverider):
    fmu = str(DIST / "ClosedLoopLqrFlexible.fmu")
    assert validate_fmu(fmu) == []
    r = simulate_fmu(fmu, stop_time=30.0, output_interval=H)
    x = np.column_stack([r[n] for n in fmu_loop.STATES])
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi", "--first-input", "trim")
    assert x.shape == ref[:, 1:12].shape
    err = np.max(np.abs(x - ref[:, 1:12]) / fmu_loop.SCALE)
    print(f"container FMU vs native jacobi --first-input trim: max |dx|/s = {err:.2e}")
    # Identical inputs: docs/model.md "Integrator accuracy" promises agreement to 1e-15 or better
    # (measured: 5.4e-20).
    assert err <= 1e-15, err
    assert verdict(r["time"], x, flex_trim(waverider)) == "converged"
    assert r["phi"][0] == pytest.approx(0.29133893595384974, abs=1e-12)  # u* before the first step


# ---- the climb of scenario (b): Command -> LqiScheduled <-> HypersonicVehicle (issue 12) ---------

CLIMB_SSP = DIST / "ssp" / "climb-lqi-scheduled.ssp"
CLIMB_STEPS = 40000  # 200 s / 5 ms


def climb_native(tmp_path, *extra):
    d = read_csv(_climb_csv(tmp_path, *extra))
    return np.column_stack([d[n] for n in ["time", *fmu_loop.STATES, "v_ref", "h_ref"]])


def _climb_csv(tmp_path, *extra):
    csv = tmp_path / "climb.csv"
    args = [str(EXE), "simulate", "--controller", "lqi-scheduled", *fmu_loop.command_line(), *extra, "--csv", str(csv), "--json"]
    out = subprocess.run(args, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return csv


def libcosim_climb(factory):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)
    ex = factory()
    plant = ex.slave_index_from_instance_name("plant")
    cmd = ex.slave_index_from_instance_name("command")
    obs = CosimObserver.create_time_series(buffer_size=CLIMB_STEPS + 10)
    ex.add_observer(obs)
    for vr in range(11):
        obs.start_time_series(plant, vr, CosimVariableType.REAL)
    for vr in range(2):
        obs.start_time_series(cmd, vr, CosimVariableType.REAL)
    ok = ex.simulate_until(200_000_000_000)
    end = ex.status().current_time
    cols = []
    for idx, vr in [(plant, v) for v in range(11)] + [(cmd, 0), (cmd, 1)]:
        t, _steps, v = obs.time_series_real_samples(idx, vr, from_step=1, sample_count=CLIMB_STEPS + 5)
        cols.append(np.array(v))
        times = np.array(t) * 1e-9
    return ok, end, times, np.column_stack(cols)


@pytest.mark.parametrize("source", ["ssp", "osp"])
def test_libcosim_climb(tmp_path, source):
    """libcosim runs the climb (SSP and OSP) to the end; its result equals `waverider simulate
    --controller lqi-scheduled --command ... --ordering jacobi --first-input trim` (libcosim's
    convention, see the module docstring; the controller's reference inputs are bound to the
    command's start, so its initialization output is u* of the start trim)."""
    from libcosimpy.CosimExecution import CosimExecution
    if source == "ssp":
        factory = lambda: CosimExecution.from_ssp_file(str(CLIMB_SSP), step_size=NS)
    else:
        factory = lambda: CosimExecution.from_osp_config_file(str(DIST / "osp" / "climb-lqi-scheduled"))
    ok, end, t, x = libcosim_climb(factory)
    assert ok and end == 200_000_000_000
    assert len(t) == CLIMB_STEPS and abs(t[0] - H) < 1e-12
    ref = climb_native(tmp_path, "--ordering", "jacobi", "--first-input", "trim")
    assert ref.shape == (CLIMB_STEPS + 1, 14)
    err = np.max(np.abs(x[:, :11] - ref[1:, 1:12]) / fmu_loop.SCALE)
    print(f"libcosim climb ({source}) vs native jacobi --first-input trim: max |dx|/s = {err:.2e}")
    # As for the regulator loop above (same bound): both are error-controlled solutions of the same
    # sampled-data loop, within 8.3e-10 of s of the exact one (docs/model.md "Integrator accuracy"), and
    # libcosim's integer-nanosecond times can move the integrator's step decisions by an ulp
    # (measured over the 200 s climb: 1.5e-9). A wrong connection, ordering, first input or
    # reference differs by 1e-3 of the scale or more (a first input computed at the wrong
    # reference: 0.6).
    assert err <= 1e-8, err
    # The command's outputs are the native references (the same stepping code, libcosim's times).
    assert np.max(np.abs(x[:, 11:13] - ref[1:, 12:14])) <= 1e-6
    sc = fmu_loop.climb_scenario()["command"]
    assert abs(x[-1, 0] - sc["v_1"]) < 0.5 and abs(x[-1, 3] - sc["h_1"]) < 2.0


def test_fmpy_ssp_climb(tmp_path):
    """fmpy's SSP runner runs the climb to the end. Its convention (module docstring): connectors
    start at 0.0, so on its first step the controller sees v_ref = 0, which it refuses with a
    warning and holds (outputs u* of its bound start reference, integrators 0), and the plant's
    first step sees phi = delta_e = 0; from then on it is Jacobi, rows stamped at the step's start
    with the values after it, time accumulated in floating point. `waverider simulate --ordering
    jacobi --first-input zero` is that convention natively (the plant's first interval at zero
    input; the native law's first output is u* at the trim start, as the FMU's hold), and the two
    runs agree over the whole 200 s."""
    sc = fmu_loop.climb_scenario()
    params = [Parameter(name=f"{c}.{k}", type="Integer" if isinstance(v, int) else "Real", value=v)
              for c in ("command", "controller", "plant") for k, v in sc[c].items()]
    r = simulate_ssp(str(CLIMB_SSP), stop_time=200.0, step_size=H, parameter_set=ParameterSet(parameters=params))
    states = np.column_stack([r[f"plant.{n}"] for n in fmu_loop.STATES])
    assert len(r) in (CLIMB_STEPS, CLIMB_STEPS + 1)  # floating-point time: maybe one step more
    assert np.all(np.isfinite(states))
    warn = [m for m in fmu_loop.LOG.messages("controller", status=1) if "v_ref = 0 m/s is not allowed" in m]
    assert len(warn) >= 1
    ref = climb_native(tmp_path, "--ordering", "jacobi", "--first-input", "zero")
    # Row k holds the state at (k + 1) h.
    n = min(len(r), CLIMB_STEPS)
    diff = np.abs(states[:n] - ref[1:n + 1, 1:12]) / fmu_loop.SCALE
    late = np.max(diff[int(100.0 / H):])
    print(f"fmpy SSP climb vs native jacobi (first input zero): max |dx|/s over the run {np.max(diff):.2e}, after 100 s {late:.2e}")
    # Measured: 3.6e-12 of the scale over the whole run (the bending modes kicked by the zero
    # first input included); bound 1e-9.
    assert np.max(diff) <= 1e-9, np.max(diff)
    # The zero first input matters: against --first-input trim the first seconds differ by
    # several scale units (the kick of the bending modes).
    ref_trim = climb_native(tmp_path, "--ordering", "jacobi", "--first-input", "trim")
    assert np.max(np.abs(states[:n] - ref_trim[1:n + 1, 1:12]) / fmu_loop.SCALE) > 1e-2
    bad = subprocess.run([str(EXE), "simulate", "--first-input", "zero"], capture_output=True, text=True)
    assert bad.returncode != 0 and "--first-input zero needs --ordering jacobi" in bad.stderr, bad.stderr
    assert abs(states[n - 1, 0] - sc["command"]["v_1"]) < 0.5 and abs(states[n - 1, 3] - sc["command"]["h_1"]) < 2.0
