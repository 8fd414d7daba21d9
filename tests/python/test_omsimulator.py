"""OpenModelica's OMSimulator 2.1.3 as an importer (issue 24): the five FMI 2.0 FMUs alone, the
shipped SSPs as they are, the Lua API, each against the native library (`waverider simulate`).

OMSimulator is found by `tools/omsimulator.sh --find` (OMSIMULATOR=/path/to/bin, else the cache
`make omsimulator` fills); without it the module is skipped with that script's one-line reason,
except under `make test` with ../shared/tools/omsimulator present (WAVERIDER_REQUIRE_OMSIMULATOR),
where a missing OMSimulator is a failure.

What OMSimulator does, and how each is accounted for (docs/cosim.md, "OMSimulator"):
* its master (oms-ma, weakly coupled system) is Jacobi, and after initialization each output is
  handed to the connected inputs first, so the plant's first step sees the controller's
  initialization output u*: the native reference is `--ordering jacobi --first-input trim`;
* its CSV result has 12 significant digits (h = 26000 m to 1e-7 m, 1e-8 of its nominal 10 m), one
  row at t = 0 and two rows per later communication point (after the step, and after the
  connections were updated): the last row of each time is used; a name with a comma
  (`controller.K[1,2]`) is not quoted, so the header is split outside brackets;
* `--stopTime=1` equals its default and is taken as not given (the FMU's DefaultExperiment or, for
  an SSP, 1 s applies): the runs of 1 s pass 1.000000001;
* an SSP's DefaultExperiment is not applied by the command line (its stop time is --stopTime's).
"""
import os
import re
import subprocess

import numpy as np
import pytest

import docblocks
from conftest import ROOT, omsimulator, read_oms_csv, simulate_csv

from waverider import fmu as fmu_loop  # noqa: E402

DIST = ROOT / "dist"
FMUS = ["HypersonicVehicle", "LqrRigid", "LqrFlexible", "LqiScheduled", "Command"]
ONE_SECOND = "--stopTime=1.000000001"  # --stopTime=1 is taken as "not given" (module docstring)

OMS = omsimulator(module_level=True)


def oms(tmp_path, *args, result="result.csv"):
    """Runs OMSimulator in tmp_path; returns (exit status, log lines, its result (conftest's
    read_oms_csv) or None, the result's times)."""
    p = subprocess.run([OMS, f"--resultFile={result}", *args], cwd=tmp_path, capture_output=True, text=True,
                       timeout=600)
    log = (p.stdout + p.stderr).splitlines()
    cols = read_oms_csv(tmp_path / result) if (tmp_path / result).exists() else None
    return p.returncode, log, cols, (np.array([]) if cols is None else cols["time"])


def problems(log):
    """The log lines that are warnings or errors (OMSimulator prints `warning:` / `error:`, and our
    FMUs' own log lines come through its `[fmi2logger]`)."""
    return [l for l in log if l.startswith(("warning:", "error:")) or "fmi2logger" in l]


def states(cols, prefix=None):
    """The plant's states; an FMU run alone has its signals without a prefix."""
    return np.column_stack([cols[s if prefix is None else f"{prefix}.{s}"] for s in fmu_loop.STATES])


def native(tmp_path, *args):
    return simulate_csv(tmp_path, *args)


def native_states(d):
    return np.column_stack([d[s] for s in fmu_loop.STATES])


# ---- the FMUs alone -----------------------------------------------------------------------------

@pytest.mark.parametrize("mode", ["me", "cs"])
@pytest.mark.parametrize("name", FMUS)
def test_fmu_alone_one_second(tmp_path, name, mode):
    """Each FMI 2.0 FMU alone for 1 s at its start values: no warning and no error at all."""
    rc, log, cols, t = oms(tmp_path, f"--mode={mode}", ONE_SECOND, str(DIST / f"{name}.fmu"))
    assert rc == 0 and problems(log) == [], log
    assert abs(t[-1] - 1.000000001) < 1e-12 and t[0] == 0.0
    # Every step of the DefaultExperiment's 5 ms (CS: the communication step; ME: the largest
    # step, and CVODE's steps are the points written).
    assert len(t) >= 201, len(t)
    for n in cols.dtype.names:
        assert np.all(np.isfinite(cols[n])), n


@pytest.mark.parametrize("mode", ["me", "cs"])
def test_plant_alone_at_trim_equals_native(tmp_path, mode):
    """The plant alone over its DefaultExperiment (1 s, from its trim at the start values' Ma 8 /
    26 km, inputs at their start values, the trim inputs) equals `waverider simulate --controller
    none` from the same trim (no perturbation) over the same second."""
    rc, log, cols, t = oms(tmp_path, f"--mode={mode}", str(DIST / "HypersonicVehicle.fmu"))
    assert rc == 0 and problems(log) == [], log
    assert t[-1] == 1.0  # the DefaultExperiment: OMSimulator's own default stop time is 1 s too
    ref = native(tmp_path, "--controller", "none", "--dv0", "0", "--dalpha0", "0", "--duration", "1")
    x = states(cols)
    if mode == "cs":
        assert np.array_equal(t, ref["time"]) or np.max(np.abs(t - ref["time"])) < 1e-12
        rx = native_states(ref)
    else:  # CVODE's own points: the native trajectory interpolated there (it stays at the trim)
        rx = np.column_stack([np.interp(t, ref["time"], ref[s]) for s in fmu_loop.STATES])
    err = np.max(np.abs(x - rx) / fmu_loop.SCALE)
    drift = np.max(np.abs(rx - rx[0]) / fmu_loop.SCALE)
    print(f"plant alone ({mode}) vs native open loop: max |dx|/s = {err:.2e} (native drift from trim {drift:.2e})")
    # Both hold the trim: the open loop is unstable (short period about +5 /s), so round-off of
    # 1e-16 relative grows about 160-fold over the second, and the input start values differ from
    # the native trim inputs in the 15th digit: 3e-11 of the scale. What is measured, 4.2e-10 in
    # both modes, is the CSV's 12 digits (v = 2392.45062714 m/s: 5e-9 m/s, 5e-10 of its nominal).
    assert err <= 1e-8, err


def test_stop_time_one_is_not_given(tmp_path):
    """OMSimulator's quirk: --stopTime=1 equals its default and is taken as not given, so the FMU's
    DefaultExperiment stop time applies (LqrRigid: 30 s)."""
    rc, log, _, t = oms(tmp_path, "--mode=cs", "--stopTime=1", str(DIST / "LqrRigid.fmu"))
    assert rc == 0 and problems(log) == [], log
    assert t[-1] == 30.0


# ---- the shipped SSPs -----------------------------------------------------------------------------

def test_ssps_load_as_shipped(tmp_path):
    """Every shipped SSP's SSD and system names are identifiers, each system carries OMSimulator's
    fixed-step master at the loop's step, the SSD still validates against the SSP 1.0 schema (fmpy's
    reader), and OMSimulator loads and initializes it without a warning and without an algebraic
    loop."""
    from fmpy.ssp.ssd import read_ssd
    ssps = sorted((DIST / "ssp").glob("*.ssp"))
    assert [p.name for p in ssps] == ["climb-lqi-scheduled.ssp", "closed-loop-lqr-flexible-actuated.ssp",
                                      "closed-loop-lqr-flexible.ssp", "closed-loop-lqr-rigid.ssp"]
    ident = re.compile(r"^[a-zA-Z][a-zA-Z0-9_]*$")
    for p in ssps:
        ssd = read_ssd(str(p))  # validates with the SSP 1.0 schema
        assert ident.match(ssd.name) and ident.match(ssd.system.name), (ssd.name, ssd.system.name)
        import zipfile
        text = zipfile.ZipFile(p).read("SystemStructure.ssd").decode()
        assert re.search(r'<ssc:Annotation type="org.openmodelica">\s*<oms:Annotations>\s*<oms:SimulationInformation>\s*'
                         r'<oms:FixedStepMaster description="oms-ma" stepSize="0.005"', text), p
        # Loading alone (a stop time of 0: nothing is stepped).
        rc, log, _, _ = oms(tmp_path, "--stopTime=0", str(p), result=f"{p.stem}.csv")
        assert rc == 0, log
        # Not one line mentions an error or a warning, in any case (OMSimulator's `error:`,
        # `warning:`, "internal error", a name that is not a valid ident, a deprecated element),
        # and none of our FMUs logs anything while the system is instantiated and initialized.
        assert not [l for l in log if re.search(r"error|warn", l, re.I) or "fmi2logger" in l], log
        # No algebraic loop (issue 24): the plant's outputs at initialization depend on its
        # parameters, not on its inputs (the InitialUnknowns' dependencies, test_dependencies.py).
        # Without them OMSimulator reported "Alg. loop (size 13/57)" in every loop.
        assert not [l for l in log if "Alg. loop" in l], log


# ---- the same numbers: the SSPs against the native library -------------------------------------------

def test_flexible_ssp_equals_native_jacobi(tmp_path):
    """The flexible regulator SSP as shipped, 30 s (--stopTime: the command line does not apply an
    SSP's DefaultExperiment), equals `waverider simulate --ordering jacobi --first-input trim` (its
    bindings: Ma 8 / 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad)."""
    rc, log, cols, t = oms(tmp_path, "--stopTime=30", str(DIST / "ssp" / "closed-loop-lqr-flexible.ssp"))
    assert rc == 0 and problems(log) == [], log
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi", "--first-input", "trim")
    assert len(t) == len(ref) == 6001 and np.max(np.abs(t - ref["time"])) < 1e-9
    x = states(cols, "closed_loop_lqr_flexible.closed_loop_lqr_flexible.plant")
    err = np.max(np.abs(x - native_states(ref)) / fmu_loop.SCALE)
    print(f"OMSimulator flexible SSP vs native jacobi --first-input trim: max |dx|/s = {err:.2e}")
    # Measured 5.0e-9: the CSV's 12 digits (h: 1e-7 m of 26000 m, 1e-8 of its nominal 10 m, rounded
    # half); the integrations are the same code at the same points. A Gauss-Seidel ordering differs
    # by 4e-3, a first input u* + K (x(0) - x*) by 1e-1 (a wrong convention, not round-off).
    assert err <= 1e-7, err
    gs = native(tmp_path, "--plant", "flexible", "--controller", "flexible")
    assert np.max(np.abs(x - native_states(gs)) / fmu_loop.SCALE) > 1e-4


def test_rigid_controller_ssp_stops_at_the_discard(tmp_path):
    """The rigid-controller SSP: the plant cannot complete the step from t = 0.320 s (its elevator
    shock detaches, MODEL.md §13); OMSimulator logs our Discard and stops there. Then (issue 21,
    "Also") it calls fmi2SetReal, refused in stepFailed, and fmi2Terminate, refused too: the refused
    call put the instance in the error state, as FMI 2.0.5 §2.1.3 says of every fmi2Error
    (docs/fmi.md, "State after a refused call"). Nothing else goes wrong: no other line of ours."""
    rc, log, cols, t = oms(tmp_path, "--stopTime=30", str(DIST / "ssp" / "closed-loop-lqr-rigid.ssp"))
    assert abs(t[-1] - 0.320) < 1e-9, t[-1]
    ours = [l.split("):", 1)[1].strip() for l in log if "fmi2logger" in l]
    step = [l for l in ours if l.startswith("fmi2DoStep:")]
    assert len(step) == 1 and "the step from t = 0.32" in step[0] and "elevator windward shock detaches" in step[0], ours
    assert any("fmi2_doStep discarded" in l for l in log), log
    assert ours.count("fmi2SetReal: Illegal call sequence.") == 1, ours
    assert ours.count("fmi2Terminate: Illegal call sequence.") >= 1, ours
    # What else we said: der(v) .. cannot be evaluated at the inputs of the failed step (OMSimulator
    # reads every variable for its result file), which is the same detached shock.
    other = [l for l in ours if not l.startswith(("fmi2DoStep:", "fmi2SetReal: Illegal", "fmi2Terminate: Illegal"))]
    assert other and all(l.startswith("fmi2GetReal:") and "elevator windward shock detaches" in l for l in other), other
    # Up to the Discard the loop is the native one (Jacobi, first input u*).
    ref = native(tmp_path, "--plant", "flexible", "--controller", "rigid", "--ordering", "jacobi", "--first-input", "trim")
    rx = native_states(ref)
    n = len(t)
    assert np.max(np.abs(t - ref["time"][:n])) < 1e-9
    x = states(cols, "closed_loop_lqr_rigid.closed_loop_lqr_rigid.plant")
    assert np.max(np.abs(x - rx[:n]) / fmu_loop.SCALE) <= 1e-7


def test_climb_ssp_equals_native_tracking(tmp_path):
    """The climb SSP (Command -> LqiScheduled <-> plant) for its 200 s equals the native tracking
    run with OMSimulator's ordering and first input (`--ordering jacobi --first-input trim`; the
    controller's reference inputs are bound to the command's start). 200 s take about 12 s here
    (most of it the schedule's design at initialization and the CSV), within the CI budget."""
    sc = fmu_loop.climb_scenario()
    rc, log, cols, t = oms(tmp_path, f"--stopTime={sc['duration']!r}", str(DIST / "ssp" / "climb-lqi-scheduled.ssp"))
    assert rc == 0 and problems(log) == [], log
    ref = native(tmp_path, "--controller", "lqi-scheduled", *fmu_loop.command_line(), "--ordering", "jacobi", "--first-input", "trim")
    assert len(t) == len(ref) == 40001 and np.max(np.abs(t - ref["time"])) < 1e-9
    pre = "climb_lqi_scheduled.climb_lqi_scheduled"
    err = np.max(np.abs(states(cols, f"{pre}.plant") - native_states(ref)) / fmu_loop.SCALE)
    print(f"OMSimulator climb SSP vs native jacobi --first-input trim: max |dx|/s = {err:.2e}")
    # As the regulator loop: the CSV's digits (h up to 27000 m), measured 5e-9.
    assert err <= 1e-6, err
    # The bound tells the conventions apart: over the first 5 s the native run with the other
    # ordering (Gauss-Seidel: 6.2e-3 of the scale) or with the first input zero (fmpy's: 9.7)
    # misses OMSimulator's by more than 1000 bounds. (The first input x(0) instead of u* is the same
    # run here to 2e-12: the climb starts at its trim, where u* + K (x(0) - x*) = u*.)
    short = fmu_loop.command_line()
    short[short.index("--duration") + 1] = "5"
    x = states(cols, f"{pre}.plant")
    for wrong in (["--ordering", "gauss-seidel"], ["--ordering", "jacobi", "--first-input", "zero"]):
        w = native_states(native(tmp_path, "--controller", "lqi-scheduled", *short, *wrong))
        assert len(w) == 1001
        miss = np.max(np.abs(x[:len(w)] - w) / fmu_loop.SCALE)
        assert miss > 1e3 * 1e-6, (wrong, miss)
    assert np.max(np.abs(cols[f"{pre}.command.v_ref"] - ref["v_ref"])) <= 1e-8 * 2500
    assert np.max(np.abs(cols[f"{pre}.command.h_ref"] - ref["h_ref"])) <= 1e-8 * 27000
    end = sc["command"]
    assert abs(cols[f"{pre}.plant.v"][-1] - end["v_1"]) < 0.5 and abs(cols[f"{pre}.plant.h"][-1] - end["h_1"]) < 2.0


# ---- scripting ----------------------------------------------------------------------------------------

LUA = ROOT / "examples" / "omsimulator_loop.lua"


def test_readme_shows_the_lua_example_as_it_is():
    """README.md's Lua block (marked run-by this file, block=lua-loop) is lines of examples/omsimulator_loop.lua,
    each as written there (test_lua_example runs the file)."""
    block = docblocks.block("README.md", "lua-loop")
    lines = {l.strip() for l in LUA.read_text().splitlines()}
    shown = [l.strip() for l in block.splitlines() if l.strip()]
    assert len(shown) >= 6 and [l for l in shown if l not in lines] == []


@pytest.mark.parametrize("controller", ["LqrFlexible", "LqrRigid"])
def test_lua_example(tmp_path, controller):
    """examples/omsimulator_loop.lua builds the loop with the Lua API; swapping the controller is its
    one line `local controller = "..."`. LqrFlexible: the native Jacobi loop for 30 s; LqrRigid: the
    Discard at t = 0.320 s."""
    text = LUA.read_text()
    line = re.compile(r'^local controller = "(LqrRigid|LqrFlexible)"', re.M)
    assert len(line.findall(text)) == 1
    script = tmp_path / "loop.lua"
    script.write_text(line.sub(f'local controller = "{controller}"', text))
    assert sum(a != b for a, b in zip(text.splitlines(), script.read_text().splitlines())) == (controller != "LqrFlexible")
    env = dict(os.environ, WAVERIDER_DIST=str(DIST))
    p = subprocess.run([OMS, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=600, env=env)
    log = (p.stdout + p.stderr).splitlines()
    cols = read_oms_csv(tmp_path / "omsimulator_loop.csv")
    t = cols["time"]
    assert sorted(cols.dtype.names) == sorted(["time", *(f"loop.root.plant.{s}" for s in fmu_loop.STATES)])
    x = states(cols, "loop.root.plant")
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible" if controller == "LqrFlexible" else "rigid",
                 "--ordering", "jacobi", "--first-input", "trim")
    n = len(t)
    if controller == "LqrFlexible":
        assert p.returncode == 0 and problems(log) == [], log
        assert n == 6001
    else:
        assert any("fmi2DoStep: the step from t = 0.32" in l and "cannot be completed" in l for l in log), log
        # The Discarded step leaves the state at 0.320 s; OMSimulator still writes a row stamped with
        # the step's end, 0.325 s, holding that state (with the SSP's signals it stops at 0.320: its
        # read of der(v) fails first, test_rigid_controller_ssp_stops_at_the_discard).
        assert abs(t[-1] - 0.325) < 1e-9 and np.array_equal(x[-1], x[-2]) and abs(t[-2] - 0.320) < 1e-9
        x, t, n = x[:-1], t[:-1], n - 1
    assert np.max(np.abs(t - ref["time"][:n])) < 1e-9
    err = np.max(np.abs(x - native_states(ref)[:n]) / fmu_loop.SCALE)
    print(f"Lua loop ({controller}) vs native jacobi --first-input trim: max |dx|/s = {err:.2e}")
    assert err <= 1e-7, err
