"""FMI-LS-REF (issue 24): every FMU (FMI 2.0 dist/*.fmu, FMI 3.0 dist/fmi3/*.fmu) carries a manifest
that validates against the layered standard's schema (xmllint; tests/data/fmi-ls-ref/), names only
files it holds, and experiments that replay from the archive alone in fmpy and OMSimulator (FMI 2.0)
within their stated tolerance; the references are the library's (checked here against the CLI:
`waverider simulate`, `waverider lqr`), and the plant's serialized state restores its trim.

OMSimulator is found as test_omsimulator.py finds it (conftest.omsimulator: OMSIMULATOR=/path/to/bin,
else the cache `make omsimulator` fills); without one the OMSimulator replays skip with one line,
except with WAVERIDER_REQUIRE_OMSIMULATOR set (`make test` where ../shared/tools/omsimulator exists),
where that is a failure.
"""
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy import extract

from conftest import ROOT, omsimulator, read_csv, read_oms_csv
from waverider import ls_ref

DIST = ROOT / "dist"
EXE = ROOT / "target" / "release" / "waverider"
SCHEMA = ROOT / "tests" / "data" / "fmi-ls-ref" / "fmi3LayeredStandardReferenceManifest.xsd"
NAMES = ["HypersonicVehicle", "LqrRigid", "LqrFlexible", "LqiScheduled", "Command", "Actuators"]
# The container FMU (examples/make_container.py) carries its own files too: a smoke test without
# inputs, replayed in fmpy and OMSimulator (its runtime is fmpy's container_fmu, an FMI 2.0 CS binary).
CONTAINER = DIST / "ClosedLoopLqrFlexible.fmu"
FMUS = [DIST / f"{n}.fmu" for n in NAMES] + [DIST / "fmi3" / f"{n}.fmu" for n in NAMES] + [CONTAINER]
PLATFORM = {"2.0": "linux64", "3.0": "x86_64-linux"}


def fmu_id(p):
    return ("fmi3/" if p.parent.name == "fmi3" else "") + p.stem


def version(p):
    return "3.0" if p.parent.name == "fmi3" else "2.0"


CASES = [(f, e.name) for f in FMUS for e in ls_ref.experiments(f)]


def experiment(fmu, name):
    (e,) = [e for e in ls_ref.experiments(fmu) if e.name == name]
    return e


@pytest.mark.parametrize("fmu", FMUS, ids=fmu_id)
def test_manifest_validates_against_the_schema(fmu, tmp_path):
    assert shutil.which("xmllint"), "xmllint is missing: `make test` installs libxml2-utils (apt)"
    with zipfile.ZipFile(fmu) as z:
        (tmp_path / "m.xml").write_bytes(z.read(ls_ref.MANIFEST))
    out = subprocess.run(["xmllint", "--noout", "--schema", str(SCHEMA), str(tmp_path / "m.xml")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_the_schema_check_can_fail(tmp_path):
    """A role outside the standard's list and a missing source are refused (the check is real)."""
    with zipfile.ZipFile(FMUS[0]) as z:
        xml = z.read(ls_ref.MANIFEST).decode()
    for bad in [xml.replace('role="result"', 'role="reference"', 1), re.sub(r' source="[^"]*"', "", xml, count=1)]:
        (tmp_path / "m.xml").write_text(bad)
        out = subprocess.run(["xmllint", "--noout", "--schema", str(SCHEMA), str(tmp_path / "m.xml")],
                             capture_output=True, text=True)
        assert out.returncode != 0 and "fails to validate" in out.stderr, out.stderr


@pytest.mark.parametrize("fmu", FMUS, ids=fmu_id)
def test_every_source_is_in_the_archive_and_every_role_is_there(fmu):
    rel = ls_ref.manifest(fmu)
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        index = z.read("documentation/index.html").decode()
        assert z.read("modelDescription.xml").startswith(b"<?xml")
    missing = [r.source for r in rel if r.path not in names]
    assert not missing, missing
    # Every file of the folder is named (nothing unexplained rides along).
    extra = {n for n in names if n.startswith(ls_ref.DIR + "/")} - {r.path for r in rel} - {ls_ref.MANIFEST}
    assert not extra, extra
    roles = {r.role for r in rel}
    inputs = fmu.stem not in ("Command", CONTAINER.stem)  # neither has an input
    assert {"parameter", "experiment/smoke-test", "result", "testcase" if inputs else "result",
            "document"} <= roles, roles
    assert any(r.path == "documentation/fmi-ls-ref.html" and r.role == "document" for r in rel)
    assert 'href="fmi-ls-ref.html"' in index
    assert any(r.source == "default.ssv" for r in rel)
    state = {r.labels[0] for r in rel if r.role == f"serialized-state/{PLATFORM[version(fmu)]}"}
    assert state == ({"interface:CoSimulation", "interface:ModelExchange"} if fmu.stem == "HypersonicVehicle"
                     else set()), state
    assert not [r.role for r in rel if r.role.startswith("serialized-state/") and
                r.role != f"serialized-state/{PLATFORM[version(fmu)]}"]


@pytest.mark.parametrize("fmu", FMUS, ids=fmu_id)
def test_default_parameter_set_is_the_start_values(fmu):
    """default.ssv holds every parameter with a start value, at that value (fmpy's reading)."""
    md = read_model_description(str(fmu))
    with zipfile.ZipFile(fmu) as z:
        ssv = ls_ref.read_ssv(z.read(f"{ls_ref.DIR}/default.ssv"))
    want = {v.name: v for v in md.modelVariables if v.causality == "parameter" and v.start is not None}
    assert set(ssv) == set(want)
    for name, v in want.items():
        got = ssv[name]
        if v.type == "Enumeration":
            items = {i.name: i.value for i in v.declaredType.items}
            got = items[got]
        assert str(got).lower() == str(v.start).lower() or float(got) == float(v.start), (name, got, v.start)


# The plant's tolerance (fmu-build/src/ls_ref.rs, PLANT_TOLERANCE): 20 times the largest replay
# error measured, OMSimulator's 4.9e-9 (its CSV's 12 digits); fmpy's is 2.5e-9 on the smoke test and
# 6.3e-10 on the cross-check.
PLANT_TOLERANCE = 1e-7


def plant_tolerance_is_the_measured_one(e, worst, host):
    """The plant's stated tolerance is 1e-7 and not loose: the replay uses more than 1/100 of it
    (fmpy's cross-check, 6.3e-10, is exempt: fmpy's smoke test and both OMSimulator replays bound it)."""
    assert e.tolerance == PLANT_TOLERANCE, e.tolerance
    if host == "OMSimulator" or e.name == "smoke-test":
        assert worst.ratio > 0.01, (host, e.name, worst)


@pytest.mark.parametrize("fmu,name", CASES, ids=[f"{fmu_id(f)}:{n}" for f, n in CASES])
def test_experiment_replays_in_fmpy_from_the_archive(fmu, name):
    e = experiment(fmu, name)
    assert e.keys["fmiType"] == "CoSimulation" and e.start == 0.0 and e.step == 0.005
    # Every experiment (the container's too: one writer, fmu-build) has every key of the form,
    # relativeTolerance the FMI Cross-Check's RelTol.
    assert set(e.keys) - {"input"} == {"fmiType", "startTime", "stopTime", "stepSize", "relativeTolerance",
                                       "parameterSet", "reference", "tolerance"}, e.keys
    assert float(e.keys["relativeTolerance"]) == 1e-6
    assert len(e.reference) == round(e.stop / e.step) + 1
    worst = ls_ref.mismatch(ls_ref.replay_fmpy(fmu, e), e)
    assert worst.ratio <= 1.0, worst
    if fmu.stem == "HypersonicVehicle":
        plant_tolerance_is_the_measured_one(e, worst, "fmpy")
    # The match is not trivial: some output moves by far more than the tolerance over the run.
    span = max((e.reference[c].max() - e.reference[c].min()) / (e.nominals.get(c, 1.0) * e.tolerance)
               for c in e.outputs)
    assert span > 1e3, span


def test_a_wrong_replay_does_not_match():
    """The comparison fails where it should: the plant without its parameter set, and the other
    regulator's outputs against LqrRigid's reference."""
    e = experiment(DIST / "HypersonicVehicle.fmu", "smoke-test")
    e_default = ls_ref.Experiment(**{**e.__dict__, "parameters": {}})
    assert ls_ref.mismatch(ls_ref.replay_fmpy(DIST / "HypersonicVehicle.fmu", e_default), e).ratio > 1.0
    rigid = experiment(DIST / "LqrRigid.fmu", "smoke-test")
    assert ls_ref.mismatch(ls_ref.replay_fmpy(DIST / "LqrFlexible.fmu", rigid), rigid).ratio > 1.0


def test_plant_references_are_waverider_simulate(tmp_path):
    """The plant's references are `waverider simulate --controller none --inputs` with the
    experiment's perturbation, to the last digit."""
    for name in ["smoke-test", "cross-check"]:
        e = experiment(DIST / "HypersonicVehicle.fmu", name)
        assert e.input is not None
        np.savetxt(tmp_path / "in.csv", np.array([list(r) for r in e.input]), delimiter=",",
                   header="time,phi,delta_e", comments="", fmt="%.17g")
        pert = [f"--{k}={e.parameters.get(k, 0.0)!r}" for k in ["dv0", "dalpha0", "dq0", "dh0", "dtheta0"]]
        subprocess.run([str(EXE), "simulate", "--plant", "flexible", "--controller", "none", "--inputs",
                        str(tmp_path / "in.csv"), "--step", repr(e.step), "--duration", repr(e.stop), *pert,
                        "--csv", str(tmp_path / "out.csv"), "--json"], check=True, capture_output=True)
        cli = read_csv(tmp_path / "out.csv")
        assert len(cli) == len(e.reference)
        for c in ["time", *e.outputs]:
            assert np.array_equal(cli[c], e.reference[c]), (name, c)


def test_container_reference_is_waverider_simulate(tmp_path):
    """The container's reference (fmu-build) is `waverider simulate --controller flexible
    --ordering jacobi --first-input trim` at its parameter set, to the last digit."""
    (e,) = ls_ref.experiments(CONTAINER)
    p = e.parameters
    subprocess.run([str(EXE), "simulate", "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi",
                    "--first-input", "trim", "--mach", repr(p["mach0"]), "--altitude", repr(p["h0"]),
                    "--dv0", repr(p["dv0"]), "--dalpha0", repr(p["dalpha0"]), "--step", repr(e.step),
                    "--duration", repr(e.stop), "--csv", str(tmp_path / "out.csv"), "--json"],
                   check=True, capture_output=True)
    cli = read_csv(tmp_path / "out.csv")
    assert len(cli) == len(e.reference) and set(e.outputs) == set(cli.dtype.names) - {"time"}
    for c in ["time", *e.outputs]:
        assert np.array_equal(cli[c], e.reference[c]), c


@pytest.mark.parametrize("name,design", [("LqrRigid", "rigid"), ("LqrFlexible", "flexible")])
def test_regulator_references_are_the_cli_design(waverider, name, design):
    """u* after initialization, then u* + K (x(t_k) - x*) at t_{k+1}, limited, with K, x*, u* from
    `waverider lqr --design ... --json` (LqrFlexible's delta_e reaches its lower limit -0.5 rad)."""
    d = waverider("lqr", "--design", design)
    k, x_trim, u_trim = np.array(d["K"]), np.array(d["x_trim"]), np.array(d["u_trim"])
    e = experiment(DIST / f"{name}.fmu", "smoke-test")
    assert e.input is not None
    x = np.array([[r[s] for s in e.input.dtype.names[1:1 + len(x_trim)]] for r in e.input])
    u = np.vstack([u_trim, u_trim + (x[:-1] - x_trim) @ k.T])
    p = e.parameters  # the output limits, from the experiment's parameter set (default.ssv)
    u = np.column_stack([np.clip(u[:, 0], p["phi_min"], p["phi_max"]), np.clip(u[:, 1], p["delta_e_min"], p["delta_e_max"])])
    ref = np.column_stack([e.reference["phi"], e.reference["delta_e"]])
    assert np.max(np.abs(ref - u)) <= 1e-12, np.max(np.abs(ref - u))


def test_command_reference_is_the_cli_command(tmp_path):
    """The Command's reference equals the v_ref, h_ref of `waverider simulate --command` over the
    profile of profile.ssv."""
    e = experiment(DIST / "Command.fmu", "smoke-test")
    p = e.parameters
    segs = ",".join(f"{p[f'time_{i}']!r}:{p[f'v_{i}']!r}:{p[f'h_{i}']!r}" for i in range(1, p["segments"] + 1))
    subprocess.run([str(EXE), "simulate", "--controller", "lqi-flexible", "--command", segs, "--duration",
                    repr(e.stop), "--csv", str(tmp_path / "c.csv"), "--json"], check=True, capture_output=True)
    cli = read_csv(tmp_path / "c.csv")
    for c in ["time", "v_ref", "h_ref"]:
        assert np.array_equal(cli[c], e.reference[c]), c


STATES = ["v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"]


@pytest.mark.parametrize("fmu", [DIST / "HypersonicVehicle.fmu", DIST / "fmi3" / "HypersonicVehicle.fmu"], ids=fmu_id)
@pytest.mark.parametrize("iface", ["CoSimulation", "ModelExchange"])
def test_serialized_state_restores_the_trim(fmu, iface, waverider, tmp_path):
    """The archive's state, deserialized into an instance started off trim (dv0 = +10 m/s),
    gives back the trim of `waverider trim` at time 0; it is the state the FMU itself serializes
    after a default initialization, byte for byte; the other interface's state is refused."""
    (r,) = [r for r in ls_ref.manifest(fmu) if r.role.startswith("serialized-state/") and
            r.labels == [f"interface:{iface}"]]
    (other,) = [x for x in ls_ref.manifest(fmu) if x.role == r.role and x.path != r.path]
    with zipfile.ZipFile(fmu) as z:
        state, other_state = z.read(r.path), z.read(other.path)
    trim = np.array(waverider("trim")["x"])
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(fmu), unzipdir=str(tmp_path / "fmu"))
    cls = {("2.0", "CoSimulation"): FMU2Slave, ("2.0", "ModelExchange"): FMU2Model,
           ("3.0", "CoSimulation"): FMU3Slave, ("3.0", "ModelExchange"): FMU3Model}[(version(fmu), iface)]
    ident = (md.coSimulation if iface == "CoSimulation" else md.modelExchange).modelIdentifier
    guid = md.guid if version(fmu) == "2.0" else md.instantiationToken

    def started(dv0):
        f = cls(guid=guid, unzipDirectory=unzipped, modelIdentifier=ident, instanceName="s")
        f.instantiate()
        if version(fmu) == "2.0":
            f.setupExperiment(startTime=0.0)
            f.setReal([vr["dv0"]], [dv0])
            f.enterInitializationMode()
        else:
            f.setFloat64([vr["dv0"]], [dv0])
            f.enterInitializationMode(startTime=0.0)
        f.exitInitializationMode()
        return f

    def states(f):
        refs = [vr[s] for s in STATES]
        return np.array(f.getReal(refs) if version(fmu) == "2.0" else f.getFloat64(refs))

    fresh = started(0.0)
    if version(fmu) == "2.0":
        own = fresh.serializeFMUstate(fresh.getFMUstate())
    else:
        own = fresh.serializeFMUState(fresh.getFMUState())
    assert bytes(own) == state
    fresh.terminate()
    fresh.freeInstance()
    f = started(10.0)
    assert abs(states(f)[0] - trim[0] - 10.0) < 1e-9
    if version(fmu) == "2.0":
        s = f.deSerializeFMUstate(state)
        f.setFMUstate(s)
    else:
        s = f.deserializeFMUState(state)
        f.setFMUState(s)
    assert np.array_equal(states(f), trim), states(f) - trim
    with pytest.raises(Exception):
        if version(fmu) == "2.0":
            f.deSerializeFMUstate(other_state)
        else:
            f.deserializeFMUState(other_state)
    f.freeInstance()


# OMSimulator (FMI 2.0 only: 2.1.3 has no FMI 3.0).

LUA_SET = {float: "oms_setReal", int: "oms_setInteger", bool: "oms_setBoolean"}

OMS_CASES = [(f, n) for f, n in CASES if version(f) == "2.0"]


@pytest.mark.parametrize("fmu,name", OMS_CASES, ids=[f"{fmu_id(f)}:{n}" for f, n in OMS_CASES])
def test_experiment_replays_in_omsimulator(fmu, name, tmp_path):
    """The experiment through OMSimulator's Lua API from the archive's files alone: the FMU in
    Co-Simulation, its input CSV as a table component, the parameter set by oms_set*."""
    exe = omsimulator()
    e = experiment(fmu, name)
    m = "replay"
    lua = ['oms_setCommandLineOption("--suppressPath=true --mode=cs")', f'oms_setTempDirectory("{tmp_path}/tmp")',
           f'oms_newModel("{m}")', f'oms_addSystem("{m}.root", oms_system_wc)',
           f'oms_addSubModel("{m}.root.fmu", "{fmu}")']
    if e.input is not None:
        with zipfile.ZipFile(fmu) as z:
            (tmp_path / "in.csv").write_bytes(z.read(f"{ls_ref.DIR}/{e.keys['input']}"))
        lua.append(f'oms_addSubModel("{m}.root.input", "{tmp_path}/in.csv")')
        for n in e.input.dtype.names[1:]:
            lua.append(f'oms_addConnection("{m}.root.input.{n}", "{m}.root.fmu.{n}")')
    for n, v in ls_ref.start_values(fmu, e).items():
        value = ("true" if v else "false") if isinstance(v, bool) else repr(v)
        lua.append(f'{LUA_SET[type(v)]}("{m}.root.fmu.{n}", {value})')
    lua += [f'oms_setResultFile("{m}", "{tmp_path}/out.csv")', f'oms_setStartTime("{m}", {e.start!r})',
            f'oms_setStopTime("{m}", {e.stop!r})', f'oms_setFixedStepSize("{m}.root", {e.step!r})',
            f'oms_setLoggingInterval("{m}", {e.step!r})', f'oms_instantiate("{m}")', f'oms_initialize("{m}")',
            f'oms_simulate("{m}")', f'oms_terminate("{m}")', f'oms_delete("{m}")']
    (tmp_path / "tmp").mkdir()
    (tmp_path / "replay.lua").write_text("\n".join(lua) + "\n")
    p = subprocess.run([exe, str(tmp_path / "replay.lua")], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    log = p.stdout + p.stderr
    assert p.returncode == 0 and "error:" not in log and "warning:" not in log, log
    res = read_oms_csv(tmp_path / "out.csv")
    # The container declares its independent variable `time` as a variable too: OMSimulator writes it
    # as a signal (replay.root.fmu.time), which is not an output to compare.
    res = res[[n for n in res.dtype.names if n == "time" or (n.startswith(f"{m}.root.fmu.") and n != f"{m}.root.fmu.time")]]
    res.dtype.names = [n.removeprefix(f"{m}.root.fmu.") for n in res.dtype.names]
    worst = ls_ref.mismatch(res, e)
    print(f'OMSimulator {fmu.stem} {name}: {worst}')
    assert worst.ratio <= 1.0, worst
    if fmu.stem == "HypersonicVehicle":
        plant_tolerance_is_the_measured_one(e, worst, "OMSimulator")
