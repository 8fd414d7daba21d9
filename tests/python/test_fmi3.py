"""The FMI 3.0 FMUs (dist/fmi3/*.fmu, `make fmus`) through fmpy, as a user drives them (issue 13).

Each FMI 3.0 FMU is the same library and the same slaves as its FMI 2.0 twin, so what both can
compute must agree bit for bit: fmpy's simulate_fmu in Co-Simulation, the Gauss-Seidel loops of
examples/fmu_loop.py on FMU3Slave (examples/fmu3_loop.py) and a mixed loop (FMI 3.0 plant, FMI 2.0
controller). Model Exchange with CVode agrees with Co-Simulation within the solver tolerance. The
hardening cases of tests/fmu_hardening.rs and tests/fmu_state.rs that FMI 3.0 changes are ported:
state table, bad values, wrong nValues, wrong instantiation token, Discard with lastSuccessfulTime,
the FMU state round trip, corrupted and cross-standard state, 8 threads."""
import ctypes
import sys
import threading

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples"))
import fmu3_loop  # noqa: E402
from waverider import fmu as fmu_loop  # noqa: E402
import waverider  # noqa: E402

FMUS = ["HypersonicVehicle", "LqrRigid", "LqrFlexible", "LqiScheduled", "Command", "Actuators"]
PLANT2 = str(fmu_loop.DIST / "HypersonicVehicle.fmu")
PLANT3 = str(fmu3_loop.DIST3 / "HypersonicVehicle.fmu")
ERROR, DISCARD = 3, 2


@pytest.mark.parametrize("name", FMUS)
def test_validate_fmi3(name):
    path = str(fmu3_loop.DIST3 / f"{name}.fmu")
    assert validate_fmu(path) == []
    md = read_model_description(path)
    md2 = read_model_description(str(fmu_loop.DIST / f"{name}.fmu"))
    assert md.fmiVersion == "3.0" and md.guid == md2.guid
    assert md.coSimulation is not None and md.modelExchange is not None
    # One contract: every FMI 2.0 variable is there with its name (or as an array element), causality,
    # variability, unit, start and description.
    # The same value references in both standards, unique across types (Real < 999, Integer
    # 1000-1999, Boolean 2000-2999; FMI 3.0's time is 999); an array has its first element's.
    v3 = {v.name: v for v in md.modelVariables}
    first = {}
    for v in md2.modelVariables:
        base = v.name.split("[")[0] if v.name[0] in "Kxu" and "[" in v.name else v.name
        w = v3[base]
        first.setdefault(base, v.valueReference)
        assert (w.causality, w.variability) == (v.causality, v.variability), v.name
        assert w.valueReference == first[base], v.name
        lo, hi = {"Real": (0, 998), "Integer": (1000, 1999), "Boolean": (2000, 2999)}[v.type]
        assert lo <= v.valueReference <= hi, v.name
        if base == v.name:
            assert (w.unit, w.start, w.description) == (v.unit, v.start, v.description), v.name
            want = {"Real": {"Float64"}, "Integer": {"Int32", "Enumeration"}, "Boolean": {"Boolean"}}[v.type]
            assert w.type in want, v.name
    assert len({v.valueReference for v in md2.modelVariables}) == len(md2.modelVariables)
    assert len({v.valueReference for v in md.modelVariables}) == len(md.modelVariables)
    assert sum(v.causality == "independent" for v in md.modelVariables) == 1


def test_cs_equals_fmi2_bit_for_bit():
    sv = {"dv0": 1.0, "dalpha0": 0.002}
    kw = dict(stop_time=0.6, output_interval=0.005, start_values=sv, output=fmu_loop.STATES)
    r2 = simulate_fmu(PLANT2, **kw)
    r3 = simulate_fmu(PLANT3, **kw)
    assert len(r3) == len(r2) == 121
    for n in ["time", *fmu_loop.STATES]:
        assert np.array_equal(r3[n], r2[n]), n


def test_me_cvode_equals_cs():
    # As tests/python/test_model_exchange.py for FMI 2.0 (1 s open loop, rtol 1e-10, 1e-5 of the scale).
    sv = {"dv0": 1.0, "dalpha0": 1e-3}
    me = simulate_fmu(PLANT3, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, stop_time=1.0,
                      output_interval=0.01, start_values=sv, output=fmu_loop.STATES)
    cs = simulate_fmu(PLANT3, fmi_type="CoSimulation", stop_time=1.0, output_interval=0.01, start_values=sv,
                      output=fmu_loop.STATES)
    a = np.column_stack([me[n] for n in fmu_loop.STATES])
    b = np.column_stack([cs[n] for n in fmu_loop.STATES])
    err = np.max(np.abs(a - b) / fmu_loop.SCALE)
    print(f"FMI 3.0 ME (CVode) vs CS: max |dx|/s = {err:.2e}")
    assert len(me) == len(cs) == 101 and err <= 1e-5, err
    assert np.max(np.abs(b[-1] - b[0]) / fmu_loop.SCALE) > 1e-2


@pytest.mark.parametrize("case", [("LqrRigid", 0), ("LqrRigid", 3), ("LqrFlexible", 3)])
def test_fmu3_loops_equal_fmi2_loops(case):
    ctrl, modes = case
    r2 = fmu_loop.closed_loop(ctrl, plant_modes=modes)
    r3 = fmu3_loop.closed_loop(ctrl, plant_modes=modes)
    assert r3["rows"].shape == r2["rows"].shape
    assert np.array_equal(r3["rows"], r2["rows"])
    assert (r2["discard"] is None) == (r3["discard"] is None)
    if (ctrl, modes) == ("LqrRigid", 3):
        # The Discard of MODEL.md §13 (t = 0.320 s), reported through fmi3DoStep's lastSuccessfulTime.
        # FMI 2.0 answers fmi2Terminated = true (stepFailed has no way back but fmi2SetFMUstate);
        # FMI 3.0 terminateSimulation = false: the instance stays in Step Mode (issue 22 item 1).
        d = r3["discard"]
        assert r2["discard"]["terminated"] and not d["terminated"]
        assert d["time"] == r2["discard"]["time"] and abs(d["time"] - 0.320) < 1e-9
        assert "elevator windward shock detaches" in d["message"]


def test_mixed_loop_fmi3_plant_fmi2_controller():
    r2 = fmu_loop.closed_loop("LqrFlexible", duration=5.0)
    mixed = fmu3_loop.closed_loop("LqrFlexible", duration=5.0, plant_standard=3, controller_standard=2)
    assert np.array_equal(mixed["rows"], r2["rows"]) and mixed["discard"] is None


# ---- raw FMU3Slave helpers ---------------------------------------------------------------------

_UNZIPPED = {}


def unzipped(path):
    """One extraction per FMU: instances share one loaded library (dlopen counts references)."""
    if path not in _UNZIPPED:
        _UNZIPPED[path] = extract(path)
    return _UNZIPPED[path]


class Plant3:
    """An FMU3Slave (or FMU3Model) of the plant, with its log lines."""

    def __init__(self, name="p3", model_exchange=False, token=None, path=PLANT3, logging_on=True):
        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.lines = []
        cls = FMU3Model if model_exchange else FMU3Slave
        self.fmu = cls(guid=token or self.md.guid, unzipDirectory=unzipped(path),
                       modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)

        self.categories = []

        def log(_env, status, category, message):
            self.lines.append((status, message.decode()))
            self.categories.append(category.decode())

        self.log = log
        self.fmu.instantiate(loggingOn=logging_on, logMessage=log)

    def init(self, **start):
        self.fmu.enterInitializationMode(startTime=0.0)
        for k, v in start.items():
            self.fmu.setFloat64([self.vr[k]], [v])
        self.fmu.exitInitializationMode()
        return self

    def raw(self, func, *args):
        return getattr(self.fmu.dll, func)(self.fmu.component, *args)

    def x(self):
        return np.array(self.fmu.getFloat64([self.vr[s] for s in fmu_loop.STATES]))


def test_state_table_and_illegal_calls():
    p = Plant3("table")
    b = fmi3_bool()
    f = ctypes.c_double()
    # DoStep before initialization: Illegal call sequence.
    assert p.raw("fmi3DoStep", ctypes.c_double(0.0), ctypes.c_double(0.005), True, *[ctypes.byref(b)] * 3,
                 ctypes.byref(f)) == ERROR
    assert any("fmi3DoStep: Illegal call sequence." in m for _, m in p.lines)
    # Reset brings it back to Instantiated with the start values; then a normal run.
    p.fmu.reset()
    p.init(dv0=1.0)
    p.fmu.doStep(0.0, 0.005)
    # ME-only calls on a CS instance; Configuration Mode; clocks: one log line, fmi3Error.
    for func in ["fmi3EnterContinuousTimeMode", "fmi3EnterConfigurationMode"]:
        p.fmu.reset()
        p.init()
        assert p.raw(func) == ERROR, func
    assert any("fmi3EnterConfigurationMode (no structural parameters) is not supported" in m for _, m in p.lines)
    p.fmu.freeInstance()


def fmi3_bool():
    from fmpy.fmi3 import fmi3Boolean
    return fmi3Boolean()


def test_bad_values_and_wrong_n_values():
    p = Plant3("bad").init()
    vr_phi = p.vr["phi"]
    with pytest.raises(FMICallException):
        p.fmu.setFloat64([vr_phi], [float("nan")])
    assert any("phi = NaN is not allowed" in m for _, m in p.lines)
    p.fmu.reset()
    p.init()
    # nValues must equal the values the value references hold (two inputs: 2, not 3).
    vals = (ctypes.c_double * 3)(0.3, 0.5, 0.0)
    vrs = (ctypes.c_uint32 * 2)(p.vr["phi"], p.vr["delta_e"])
    assert p.raw("fmi3SetFloat64", vrs, ctypes.c_size_t(2), vals, ctypes.c_size_t(3)) == ERROR
    assert any("nValues = 3 but the 2 value references hold 2 values" in m for _, m in p.lines)
    p.fmu.reset()
    p.init()
    # Int32 through Float64: the type is checked.
    assert p.raw("fmi3GetFloat64", (ctypes.c_uint32 * 1)(p.vr["modes"]), ctypes.c_size_t(1), vals,
                 ctypes.c_size_t(1)) == ERROR
    p.fmu.freeInstance()


def test_wrong_token_is_refused():
    with pytest.raises(Exception):
        Plant3("token", token="{00000000-0000-0000-0000-000000000000}")


def test_arrays_equal_fmi2_scalars():
    path = str(fmu3_loop.DIST3 / "LqrFlexible.fmu")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    c3 = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="LqrFlexible", instanceName="k3")
    c3.instantiate()
    c3.enterInitializationMode()
    c3.exitInitializationMode()
    k3 = np.array(c3.getFloat64([vr["K"]], nValues=22)).reshape(2, 11)
    x3 = np.array(c3.getFloat64([vr["x_trim"], vr["u_trim"]], nValues=13))
    coupling = c3.getInt64([vr["elastic_coupling"]])
    modes = c3.getInt32([vr["modes"]])
    with pytest.raises(FMICallException):
        c3.getFloat64([vr["K"]], nValues=21)
    c3.freeInstance()
    c2 = fmu_loop.Fmu("LqrFlexible", instance_name="k2")
    k2 = np.array([[c2.get([f"K[{i},{j}]"])[0] for j in range(1, 12)] for i in (1, 2)])
    x2 = c2.get([f"x_trim[{j}]" for j in range(1, 12)] + ["u_trim[1]", "u_trim[2]"])
    c2.close()
    assert np.array_equal(k3, k2) and np.array_equal(x3, x2)
    assert list(coupling) == [1] and list(modes) == [3]


def test_adjoint_is_transpose_of_forward():
    p = Plant3("adj").init(dalpha0=0.01, dq0=0.01)
    p.fmu.doStep(0.0, 0.005)
    der = [p.vr[f"der({s})"] for s in fmu_loop.STATES]
    known = [p.vr[s] for s in fmu_loop.STATES] + [p.vr["phi"], p.vr["delta_e"]]
    n, m = len(der), len(known)
    fwd = np.column_stack([p.fmu.getDirectionalDerivative(der, known, list(np.eye(m)[j])) for j in range(m)])
    adj = np.vstack([p.fmu.getAdjointDerivative(der, known, list(np.eye(n)[i]), nSensitivity=m) for i in range(n)])
    rel = np.max(np.abs(adj - fwd)) / np.max(np.abs(fwd))
    print(f"adjoint vs forward: max relative difference {rel:.1e}")
    assert rel <= 1e-12
    # and a general seed: v^T J
    v = np.linspace(-1.0, 1.0, n)
    vt_j = np.array(p.fmu.getAdjointDerivative(der, known, list(v), nSensitivity=m))
    assert np.max(np.abs(vt_j - v @ fwd)) <= 1e-12 * np.max(np.abs(v @ fwd))
    p.fmu.freeInstance()


def test_state_round_trip_and_cross_standard_refused():
    p = Plant3("state").init(dv0=1.0)
    for k in range(10):
        p.fmu.doStep(k * 0.005, 0.005)
    s = p.fmu.getFMUState()
    data = p.fmu.serializeFMUState(s)
    assert data[:4] == b"WRFS" and data[7] == 0x11
    ref = []
    for k in range(10, 20):
        p.fmu.doStep(k * 0.005, 0.005)
        ref.append(p.x())
    q = Plant3("state-restored").init()
    s2 = q.fmu.deserializeFMUState(data)
    q.fmu.setFMUState(s2)
    for k in range(10, 20):
        q.fmu.doStep(k * 0.005, 0.005)
        assert np.array_equal(q.x(), ref[k - 10])
    # Corrupted and truncated bytes.
    bad = bytearray(data)
    bad[20] ^= 1
    for junk in [bytes(bad), data[:-3]]:
        with pytest.raises(FMICallException):
            q.fmu.deserializeFMUState(junk)
    # FMI 2.0 bytes into the FMI 3.0 instance, and FMI 3.0 bytes into an FMI 2.0 instance.
    md2 = read_model_description(PLANT2)
    p2 = FMU2Slave(guid=md2.guid, unzipDirectory=extract(PLANT2), modelIdentifier="HypersonicVehicle",
                   instanceName="state2")
    p2.instantiate()
    p2.setupExperiment(startTime=0.0)
    p2.enterInitializationMode()
    p2.exitInitializationMode()
    data2 = p2.serializeFMUstate(p2.getFMUstate())
    assert data2[7] == 1
    q.lines.clear()
    with pytest.raises(FMICallException):
        q.fmu.deserializeFMUState(data2)
    assert any("it is an FMI 2.0 Co-Simulation state" in m for _, m in q.lines)
    with pytest.raises(FMICallException):
        p2.deSerializeFMUstate(data)
    p2.freeInstance()
    q.fmu.freeInstance()
    p.fmu.freeInstance()


def _with_payload(data, **fields):
    """Serialized FMU-state bytes with JSON payload fields replaced (frame and CRC-32 rebuilt)."""
    import json
    import struct
    import zlib
    n = struct.unpack("<I", data[8:12])[0]
    payload = json.loads(data[12:12 + n])
    payload.update(fields)
    body = json.dumps(payload).encode()
    out = bytes(data[:8]) + struct.pack("<I", len(body)) + body
    return out + struct.pack("<I", zlib.crc32(out))


def test_fmi3_state_saved_in_step_failed_restores_as_step_mode():
    """Issue 22 follow-up (item 5): FMI 3.0 has no step-failed state (FMI 3.0.2 §4.2), and after
    fmi3Discard "the FMU is in the same state as before the call [...] the computation can
    continue" (§2.2.3). An FMU state an earlier build saved in stepFailed (state 8) with the FMI
    2.0 flag model_terminated set is restored as Step Mode at the same point: the next fmi3DoStep
    is answered OK with terminateSimulation = false (before: fmi3Error, Illegal call sequence)."""
    p = Plant3("old-failed").init()
    assert _do_step(p, 0.0, 0.005)[0] == 0
    data = p.fmu.serializeFMUState(p.fmu.getFMUState())
    old = _with_payload(data, state=8, model_terminated=True)
    q = Plant3("old-failed-restored").init()
    q.fmu.setFMUState(q.fmu.deserializeFMUState(old))
    status, terminate, last = _do_step(q, 0.005, 0.005)
    assert (status, terminate, last) == (0, False, 0.01), q.lines
    q.fmu.freeInstance()
    p.fmu.freeInstance()


def test_eight_threads():
    def run(results, i):
        p = Plant3(f"thread{i}").init(dv0=1.0 + i % 2)
        for k in range(100):
            p.fmu.doStep(k * 0.005, 0.005)
        results[i] = p.x()
        p.fmu.freeInstance()

    single = {}
    run(single, 0)
    run(single, 1)
    results = {}
    threads = [threading.Thread(target=run, args=(results, i)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i in range(8):
        assert np.array_equal(results[i], single[i % 2])


# The FMI 3.0 Co-Simulation state table (mask3 in src/fmi/states.rs; FMI 3.0.2 §4.2): in each state,
# which calls are legal. An illegal one returns fmi3Error and logs "fmi3X: Illegal call sequence.".
CS_TABLE = {
    #                   EnterInit Exit  Term   DoStep Get    Set    EnterEvent EnterStep
    "instantiated":    (True, False, False, False, True, True, False, False),  # Get: start values
    "initialization":  (False, True, False, False, True, True, False, False),
    "step":            (False, False, True, True, True, True, False, False),
    "terminated":      (False, False, False, False, True, False, False, False),
}


def _probe(p, k):
    b = fmi3_bool()
    f = ctypes.c_double()
    vr = (ctypes.c_uint32 * 1)(p.vr["phi"])
    val = (ctypes.c_double * 1)(0.29)
    calls = [
        lambda: p.raw("fmi3EnterInitializationMode", False, ctypes.c_double(0.0), ctypes.c_double(0.0), False,
                      ctypes.c_double(0.0)),
        lambda: p.raw("fmi3ExitInitializationMode"),
        lambda: p.raw("fmi3Terminate"),
        lambda: p.raw("fmi3DoStep", ctypes.c_double(0.0), ctypes.c_double(0.005), True, *[ctypes.byref(b)] * 3,
                      ctypes.byref(f)),
        lambda: p.raw("fmi3GetFloat64", vr, ctypes.c_size_t(1), val, ctypes.c_size_t(1)),
        lambda: p.raw("fmi3SetFloat64", vr, ctypes.c_size_t(1), val, ctypes.c_size_t(1)),
        lambda: p.raw("fmi3EnterEventMode"),
        lambda: p.raw("fmi3EnterStepMode"),
    ]
    return calls[k]()


@pytest.mark.parametrize("state", list(CS_TABLE))
def test_cs_state_table(state):
    names = ["fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate", "fmi3DoStep",
             "fmi3GetFloat64", "fmi3SetFloat64", "fmi3EnterEventMode", "fmi3EnterStepMode"]
    for k, legal in enumerate(CS_TABLE[state]):
        p = Plant3(f"table-{state}-{k}")
        if state != "instantiated":
            p.fmu.enterInitializationMode(startTime=0.0)
        if state in ("step", "terminated"):
            p.fmu.exitInitializationMode()
        if state == "terminated":
            p.fmu.terminate()
        status = _probe(p, k)
        illegal = any(m == f"{names[k]}: Illegal call sequence." for _, m in p.lines)
        assert illegal == (not legal), (state, names[k], status, p.lines)
        if not legal:
            assert status == ERROR
        p.fmu.freeInstance()


# The FMI 3.0 Model Exchange state table, function by function (FMI 3.0.2 §2.3 and §3.2: the
# "Allowed Function Calls" of Instantiated, Initialization Mode, Event Mode, Continuous-Time Mode and
# Terminated; where the text is terse, the masks of the Modelica Association's Reference FMUs,
# fmi3Functions.c). Written from the standard, not from mask3: a call outside its states must return
# fmi3Error and log "fmi3X: Illegal call sequence.", a call inside them must not.
ME_STATES = ["instantiated", "initialization", "event", "continuous_time", "terminated"]
I, N, E, C, T = ME_STATES
ME_TABLE = {
    "fmi3EnterInitializationMode": {I},
    "fmi3ExitInitializationMode": {N},
    "fmi3EnterEventMode": {C},
    "fmi3UpdateDiscreteStates": {E},
    "fmi3EnterContinuousTimeMode": {E},
    "fmi3CompletedIntegratorStep": {C},
    "fmi3SetTime": {C},  # FMI 3.0.2 §3.2.1; Event Mode (§2.3.6) does not list it (issue 22 item 7)
    "fmi3SetContinuousStates": {C},
    "fmi3GetContinuousStateDerivatives": {N, E, C, T},
    "fmi3GetEventIndicators": {N, E, C, T},
    "fmi3GetContinuousStates": {N, E, C, T},
    "fmi3GetNominalsOfContinuousStates": {N, E, C, T},
    "fmi3GetNumberOfContinuousStates": {I, N, E, C, T},
    "fmi3GetNumberOfEventIndicators": {I, N, E, C, T},
    "fmi3GetFloat64": {I, N, E, C, T},  # Instantiated: start values (issue 22 item 2)
    "fmi3SetFloat64": {I, N, E, C},
    "fmi3Terminate": {E, C},
    "fmi3DoStep": set(),  # Co-Simulation only
    "fmi3EnterStepMode": set(),  # Co-Simulation only
}


def _me_probe(p, func):
    b = [fmi3_bool() for _ in range(5)]
    f = ctypes.c_double()
    n = ctypes.c_size_t()
    nx = len(fmu_loop.STATES)
    buf = (ctypes.c_double * nx)()
    # A state the plant accepts: the trim at the FMU's default flight condition.
    x = (ctypes.c_double * nx)(*waverider.Vehicle().trim(8.0, 26000.0).x)
    vr = (ctypes.c_uint32 * 1)(p.vr["phi"])
    val = (ctypes.c_double * 1)(0.29)
    r = ctypes.byref
    calls = {
        "fmi3EnterInitializationMode": lambda: p.raw(func, False, ctypes.c_double(0.0), ctypes.c_double(0.0), False,
                                                     ctypes.c_double(0.0)),
        "fmi3ExitInitializationMode": lambda: p.raw(func),
        "fmi3EnterEventMode": lambda: p.raw(func),
        "fmi3UpdateDiscreteStates": lambda: p.raw(func, *[r(v) for v in b], r(f)),
        "fmi3EnterContinuousTimeMode": lambda: p.raw(func),
        "fmi3CompletedIntegratorStep": lambda: p.raw(func, True, r(b[0]), r(b[1])),
        "fmi3SetTime": lambda: p.raw(func, ctypes.c_double(0.0)),
        "fmi3SetContinuousStates": lambda: p.raw(func, x, ctypes.c_size_t(nx)),
        "fmi3GetContinuousStateDerivatives": lambda: p.raw(func, buf, ctypes.c_size_t(nx)),
        "fmi3GetEventIndicators": lambda: p.raw(func, buf, ctypes.c_size_t(0)),
        "fmi3GetContinuousStates": lambda: p.raw(func, buf, ctypes.c_size_t(nx)),
        "fmi3GetNominalsOfContinuousStates": lambda: p.raw(func, buf, ctypes.c_size_t(nx)),
        "fmi3GetNumberOfContinuousStates": lambda: p.raw(func, r(n)),
        "fmi3GetNumberOfEventIndicators": lambda: p.raw(func, r(n)),
        "fmi3GetFloat64": lambda: p.raw(func, vr, ctypes.c_size_t(1), val, ctypes.c_size_t(1)),
        "fmi3SetFloat64": lambda: p.raw(func, vr, ctypes.c_size_t(1), val, ctypes.c_size_t(1)),
        "fmi3Terminate": lambda: p.raw(func),
        "fmi3DoStep": lambda: p.raw(func, ctypes.c_double(0.0), ctypes.c_double(0.005), True, r(b[0]), r(b[1]),
                                    r(b[2]), r(f)),
        "fmi3EnterStepMode": lambda: p.raw(func),
    }
    return calls[func](), n.value


def _me_in_state(state, name):
    p = Plant3(name, model_exchange=True)
    if state != I:
        p.fmu.enterInitializationMode(startTime=0.0)
    if state in (E, C, T):
        p.fmu.exitInitializationMode()  # ME: into Event Mode
    if state in (C, T):
        p.fmu.enterContinuousTimeMode()
    if state == T:
        p.fmu.terminate()
    assert not any("Illegal call sequence" in m for _, m in p.lines), (state, p.lines)
    return p


@pytest.mark.parametrize("state", ME_STATES)
def test_me_state_table(state):
    for func, legal_in in ME_TABLE.items():
        p = _me_in_state(state, f"me-{state}-{func}")
        status, n = _me_probe(p, func)
        legal = state in legal_in
        illegal_lines = [m for _, m in p.lines if "Illegal call sequence" in m]
        if legal:
            assert illegal_lines == [] and status in (0, 1), (state, func, status, p.lines)
        else:
            # Exactly one line, naming the function, and fmi3Error.
            assert illegal_lines == [f"{func}: Illegal call sequence."], (state, func, p.lines)
            assert status == ERROR, (state, func, status)
        if legal and func == "fmi3GetNumberOfContinuousStates":
            assert n == len(fmu_loop.STATES)
        p.fmu.freeInstance()


@pytest.mark.parametrize("func", ["fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies"])
def test_variable_dependencies_unsupported(func):
    # Not supported (the ModelStructure declares the dependencies): one log line and fmi3Error,
    # in every state, as the README's capability table says.
    for state in ME_STATES:
        p = _me_in_state(state, f"deps-{state}")
        n = ctypes.c_size_t()
        vr = ctypes.c_uint32(p.vr["der(v)"])
        if func == "fmi3GetNumberOfVariableDependencies":
            status = p.raw(func, vr, ctypes.byref(n))
        else:
            arr = (ctypes.c_size_t * 4)()
            vrs = (ctypes.c_uint32 * 4)()
            kinds = (ctypes.c_int * 4)()
            status = p.raw(func, vr, arr, vrs, arr, kinds, ctypes.c_size_t(4))
        assert status == ERROR, (func, state)
        lines = [m for s, m in p.lines if s == ERROR]
        assert len(lines) == 1 and lines[0].startswith(func) and "not supported" in lines[0], (func, state, p.lines)
        p.fmu.freeInstance()


# ---- issue 22: FMI conformance defects, FMI 3.0 side ------------------------------------------

def _do_step(p, t, h):
    """fmi3DoStep through the C ABI: (status, terminateSimulation, lastSuccessfulTime)."""
    b = [fmi3_bool() for _ in range(3)]
    last = ctypes.c_double(-1.0)
    status = p.raw("fmi3DoStep", ctypes.c_double(t), ctypes.c_double(h), True, *[ctypes.byref(v) for v in b],
                   ctypes.byref(last))
    return status, bool(b[1].value), last.value


def test_discarded_step_stays_in_step_mode_and_a_smaller_step_succeeds():
    """FMI 3.0.2 §2.2.3: "fmi3Discard: The call was not successful and the FMU is in the same state as
    before the call. The output argument values are not defined, but the computation can continue.
    [...] Advanced simulation algorithms can try alternative approaches to drive the simulation by
    calling the function with different arguments or calling another function." FMI 3.0 has no
    step-failed state (§4.2): after a Discarded fmi3DoStep the instance is in Step Mode at the same
    communication point with the state unchanged, terminateSimulation is false, and every call of
    Step Mode is answered as there: the issue's reproduction (phi = 0.3, delta_e = 1.0, doStep(0,
    0.05) Discarded, then doStep(0, 0.001), which was "Illegal call sequence" and Error) is now a
    normal answer (here a Discard again: the shock detaches at once), and with new inputs the step
    succeeds, bit for bit as from a saved FMU state."""
    p = Plant3("discard-retry").init()
    saved = p.fmu.getFMUState()
    x0 = p.x()
    p.fmu.setFloat64([p.vr["phi"], p.vr["delta_e"]], [0.3, 1.0])
    status, terminate, last = _do_step(p, 0.0, 0.05)
    assert (status, terminate, last) == (DISCARD, False, 0.0), (status, terminate, last, p.lines)
    assert np.array_equal(p.x(), x0), "state left at the start of the step"
    status, terminate, last = _do_step(p, 0.0, 0.001)
    assert (status, terminate, last) == (DISCARD, False, 0.0), (status, p.lines)
    assert not any("Illegal call sequence" in m for _, m in p.lines), p.lines
    p.fmu.setFloat64([p.vr["delta_e"]], [0.0])
    assert _do_step(p, 0.0, 0.005) == (0, False, 0.005), p.lines
    q = Plant3("discard-reference").init()
    q.fmu.setFMUState(saved)
    q.fmu.setFloat64([q.vr["phi"], q.vr["delta_e"]], [0.3, 0.0])
    assert _do_step(q, 0.0, 0.005)[0] == 0
    assert np.array_equal(q.x(), p.x())
    q.fmu.freeInstance()
    p.fmu.freeInstance()


def test_discard_mid_run_retry_with_a_smaller_step():
    """The issue's case: with delta_e = 0.8 from trim the step at t = 0.85 s is discarded at h = 0.05 s,
    and h = 0.01 s from the same point succeeds with no FMU state restored, bit for bit as the same
    step from an FMU state saved at 0.85 s (the Discard left the integrator's memory as it was)."""
    p = Plant3("discard-mid").init()
    p.fmu.setFloat64([p.vr["delta_e"]], [0.8])
    t, h = 0.0, 0.05
    while True:
        saved = p.fmu.getFMUState()
        status, terminate, last = _do_step(p, t, h)
        if status == DISCARD:
            break
        assert status == 0 and t < 2.0, (t, status, p.lines)
        t = round(t + h, 12)
    assert t == pytest.approx(0.85, abs=1e-9) and not terminate and last == pytest.approx(t, abs=1e-12)
    assert _do_step(p, t, 0.01) == (0, False, pytest.approx(t + 0.01, abs=1e-12)), p.lines
    q = Plant3("discard-mid-ref").init()
    q.fmu.setFMUState(saved)
    assert _do_step(q, t, 0.01)[0] == 0
    assert np.array_equal(q.x(), p.x())
    q.fmu.freeInstance()
    p.fmu.freeInstance()


def _start_value(v):
    if v.type == "Boolean":
        return [s in ("true", "1") for s in v.start.split()]
    if v.type in ("Int32", "Enumeration"):
        return [int(s) for s in v.start.split()]
    return [float(s) for s in v.start.split()]


def _get(fmu, v, n):
    return {"Float64": fmu.getFloat64, "Int32": fmu.getInt32, "Enumeration": fmu.getInt64,
            "Boolean": fmu.getBoolean}[v.type]([v.valueReference], nValues=n)


@pytest.mark.parametrize("name", FMUS)
def test_get_start_values_in_instantiated(name):
    """FMI 3.0.2 §2.3.2, state Instantiated, "Get variable start values as defined in
    modelDescription.xml" with fmi3Get{VariableType} (fmi-standard issue #1278; the Reference FMUs'
    masks allow it). Every variable with a start value, of every type, answers it in Instantiated, and
    the instance goes on to Initialization Mode; a calculated one (no start) is refused by name."""
    path = str(fmu3_loop.DIST3 / f"{name}.fmu")
    p = Plant3(f"start-{name}", path=path)
    with_start = [v for v in p.md.modelVariables if v.start is not None]
    assert {v.type for v in with_start} >= {"Float64"}
    for v in with_start:
        want = _start_value(v)
        got = list(_get(p.fmu, v, len(want)))
        if v.type == "Float64":
            assert np.array_equal(np.array(got), np.array(want)), (name, v.name, got, want)
        else:
            assert [type(w)(g) for g, w in zip(got, want)] == want, (name, v.name, got, want)
    assert not any(s >= ERROR for s, _ in p.lines), p.lines
    p.fmu.enterInitializationMode(startTime=0.0)
    p.fmu.exitInitializationMode()
    calculated = [v for v in p.md.modelVariables if v.start is None and v.causality != "independent"]
    assert calculated
    # Every one of them (each refusal leaves the instance Terminated: Reset before the next).
    for v in calculated:
        p.fmu.reset()
        p.lines.clear()
        n = int(np.prod([int(d.start) for d in v.dimensions])) if v.dimensions else 1
        with pytest.raises(FMICallException):
            _get(p.fmu, v, n)
        assert any(f"variable {v.name}" in m and "no start value" in m for _, m in p.lines), (v.name, p.lines)
    p.fmu.freeInstance()


def test_messages_name_the_fmi3_state():
    """Issue 22 follow-up (item 9): a message naming the state uses FMI 3.0's name for an FMI 3.0
    instance (FMI 3.0.2 §4.2: Step Mode, where FMI 2.0.5 §4.2.4 says stepComplete): setting the
    fixed parameter v0 of the Command in Step Mode is refused "in state stepMode"."""
    p = Plant3("state-name", path=str(fmu3_loop.DIST3 / "Command.fmu")).init()
    with pytest.raises(FMICallException):
        p.fmu.setFloat64([p.vr["v0"]], [2400.0])
    assert any("variable v0 " in m and "cannot be set in state stepMode" in m for _, m in p.lines), p.lines
    p.fmu.freeInstance()


@pytest.mark.parametrize("case", [("HypersonicVehicle", "v"), ("HypersonicVehicle", "theta"),
                                  ("LqiScheduled", "int_v")])
def test_states_are_not_set_with_set_float64(case):
    """Pinned (issue 22 item 3, no change): FMI 3.0.2 §2.4 "In super state Initialized,
    fmi3Set{VariableType} must not be called on any of the local variables"; a state is set with
    fmi3SetContinuousStates. In Continuous-Time Mode fmi3SetFloat64 of a state (the plant's state
    outputs, LqiScheduled's integrator int_v) is fmi3Error with a line naming it."""
    name, var = case
    p = Plant3(f"set-state-{var}", model_exchange=True, path=str(fmu3_loop.DIST3 / f"{name}.fmu"))
    p.fmu.enterInitializationMode(startTime=0.0)
    p.fmu.exitInitializationMode()
    p.fmu.enterContinuousTimeMode()
    with pytest.raises(FMICallException):
        p.fmu.setFloat64([p.vr[var]], [1.0])
    assert any(f"variable {var} " in m and "cannot be set in state continuousTimeMode" in m for _, m in p.lines), \
        p.lines
    p.fmu.freeInstance()


def _logged(p):
    return [m for _, m in p.lines]


def test_logging_off_at_instantiate_calls_no_logger():
    """FMI 3.0.2 §2.3.1: "If loggingOn == fmi3False, then any logging is disabled and the logMessage
    callback function is not called by the FMU." An illegal call is still fmi3Error, silently; with
    loggingOn == fmi3True the same call logs its line (category logStatusError)."""
    quiet = Plant3("quiet", logging_on=False)
    status, _, _ = _do_step(quiet, 0.0, 0.005)
    assert status == ERROR and quiet.lines == []
    loud = Plant3("loud", logging_on=True)
    assert _do_step(loud, 0.0, 0.005)[0] == ERROR
    assert _logged(loud)[-1] == "fmi3DoStep: Illegal call sequence.", loud.lines
    quiet.fmu.freeInstance()
    loud.fmu.freeInstance()


def test_logging_on_at_instantiate_enables_the_default_set_without_fmi_calls():
    """FMI 3.0.2 §2.3.1: with loggingOn = fmi3True "the FMU enables a vendor defined set of
    <LogCategories>. This set should typically contain categories for messages that explain
    execution errors, like fmi3Discard, fmi3Error and fmi3Fatal." The set is the status categories
    and logEvents; logFmiCalls (a line per call, six per step of a loop) only after
    fmi3SetDebugLogging(true, ["logFmiCalls"]). Before the fix loggingOn enabled every category."""
    p = Plant3("default-set", logging_on=True).init()
    for k in range(3):
        assert _do_step(p, k * 0.005, 0.005)[0] == 0
    assert "logFmiCalls" not in p.categories, p.lines
    assert "fmi3ExitInitializationMode: initialized" in _logged(p)
    p.fmu.setDebugLogging(True, ["logFmiCalls"])
    assert _do_step(p, 3 * 0.005, 0.005)[0] == 0
    assert p.categories.count("logFmiCalls") >= 1 and "fmi3DoStep" in _logged(p), p.lines
    p.fmu.freeInstance()


def test_set_debug_logging_switches_only_the_named_categories():
    """FMI 3.0.2 §2.3.1, fmi3SetDebugLogging: "If loggingOn == fmi3True, debug logging is enabled for
    the log categories specified in categories, otherwise it is disabled. [...] If nCategories == 0,
    loggingOn applies to all log categories." So (false, [logFmiCalls]) leaves logEvents on (the
    "initialized" line), and (true, [A]) then (true, [B]) leaves A and B on."""
    p = Plant3("cats3")
    p.fmu.setDebugLogging(False, ["logFmiCalls"])
    p.init()
    assert "fmi3ExitInitializationMode: initialized" in _logged(p)
    assert "fmi3ExitInitializationMode" not in _logged(p)
    p.fmu.reset()
    p.fmu.setDebugLogging(False, [])  # all off
    p.fmu.setDebugLogging(True, ["logEvents"])
    p.fmu.setDebugLogging(True, ["logFmiCalls"])
    p.lines.clear()
    p.init()
    assert "fmi3ExitInitializationMode: initialized" in _logged(p) and "fmi3ExitInitializationMode" in _logged(p)
    # All off: not even an error line.
    p.fmu.setDebugLogging(False, [])
    p.lines.clear()
    assert p.raw("fmi3EnterInitializationMode", False, ctypes.c_double(0.0), ctypes.c_double(0.0), False,
                 ctypes.c_double(0.0)) == ERROR
    assert p.lines == []
    p.fmu.freeInstance()


def test_get_time_with_other_float64s():
    """Issue 21 item 4: one fmi3GetFloat64 may mix `time` (999) with any other Float64 variables, in any
    order (FMI 3.0.2 §2.2.6.2 has no rule against it); in Step Mode [999, v] returns both, and the
    instance stays usable."""
    p = Plant3("time-mix").init()
    p.fmu.doStep(0.0, 0.005)
    v = p.fmu.getFloat64([p.vr["v"]])[0]
    assert list(p.fmu.getFloat64([999, p.vr["v"]])) == [0.005, v]
    both = p.fmu.getFloat64([p.vr["v"], 999, p.vr["alpha"], 999])
    assert list(both) == [v, 0.005, p.fmu.getFloat64([p.vr["alpha"]])[0], 0.005]
    with pytest.raises(FMICallException):
        p.fmu.setFloat64([999, p.vr["phi"]], [1.0, 0.3])
    p.fmu.reset()
    p.init()
    p.fmu.doStep(0.0, 0.005)
    assert not any("Illegal" in m for m in _logged(p))
    p.fmu.freeInstance()


def test_an_error_leaves_the_instance_terminated():
    """FMI 3.0.2 §2.3.1: "If any function called in super state FMU State Setable returns fmi3Error, the
    FMU enters state Terminated", and §2.2.3 fmi3Error: "When detecting illegal arguments or a function
    call not allowed in the current state according to the respective state machine, the FMU must
    return fmi3Error." So an illegal call changes the state: after it, only what Terminated allows
    (getters, Reset, FMU state functions, FreeInstance); fmi3Terminate is then itself illegal, and
    fmi3Reset or fmi3SetFMUState bring the instance back."""
    p = Plant3("error-terminated").init()
    saved = p.fmu.getFMUState()
    assert p.raw("fmi3ExitInitializationMode") == ERROR
    assert p.fmu.getFloat64([p.vr["v"]])[0] > 0.0
    assert p.raw("fmi3Terminate") == ERROR
    assert _logged(p)[-1] == "fmi3Terminate: Illegal call sequence."
    p.fmu.setFMUState(saved)
    p.fmu.doStep(0.0, 0.005)
    p.fmu.terminate()
    p.fmu.reset()
    p.init()
    p.fmu.doStep(0.0, 0.005)
    p.fmu.freeInstance()


def test_evaluate_discrete_states_in_event_mode_is_ignored():
    """Issue 22 item 7: FMI 3.0.2 §2.3.6, Event Mode: "If providesEvaluateDiscreteStates is true, then
    execute state transition function of the model partitions [...] else function is ignored". These
    FMUs do not provide it (no discrete states, no clocks): in Event Mode fmi3OK without effect; outside
    Event Mode it stays unsupported (fmi3Error)."""
    p = Plant3("eval-ds", model_exchange=True)
    p.fmu.enterInitializationMode(startTime=0.0)
    p.fmu.exitInitializationMode()
    x = p.x()
    assert p.raw("fmi3EvaluateDiscreteStates") == 0
    assert np.array_equal(p.x(), x)
    p.fmu.enterContinuousTimeMode()
    assert p.raw("fmi3EvaluateDiscreteStates") == ERROR
    p.fmu.freeInstance()


# ---- declared output dependencies against the FMUs (issue 22 item 5) --------------------------

# A point where each FMU's outputs move with every known they depend on: the Command 0.5 s into a
# ramp (both references change with time), the others at their start values.
DEP_SETUP = {"Command": ({"time_1": 0.5, "v_1": 2400.0, "h_1": 26100.0}, {"segments": 1}, 1.0)}


def _me_instance(name, standard):
    from fmpy.fmi2 import FMU2Model
    path = str((fmu3_loop.DIST3 if standard == 3 else fmu_loop.DIST) / f"{name}.fmu")
    md = read_model_description(path)
    cls = FMU3Model if standard == 3 else FMU2Model
    fmu = cls(guid=md.guid, unzipDirectory=unzipped(path), modelIdentifier=md.modelExchange.modelIdentifier,
              instanceName=f"deps{standard}-{name}")
    fmu.instantiate()
    reals, ints, t = DEP_SETUP.get(name, ({}, {}, 0.0))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if standard == 3:
        fmu.enterInitializationMode(startTime=0.0)
        fmu.setInt32([vr[k] for k in ints], list(ints.values()))
        fmu.setFloat64([vr[k] for k in reals], list(reals.values()))
        fmu.exitInitializationMode()
        fmu.updateDiscreteStates()
        fmu.enterContinuousTimeMode()
        get, set_ = fmu.getFloat64, fmu.setFloat64
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setInteger([vr[k] for k in ints], list(ints.values()))
        fmu.setReal([vr[k] for k in reals], list(reals.values()))
        fmu.exitInitializationMode()
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        get, set_ = fmu.getReal, fmu.setReal
    fmu.setTime(t)
    return md, fmu, get, set_, t


@pytest.mark.parametrize("standard", [2, 3])
@pytest.mark.parametrize("name", FMUS)
def test_declared_output_dependencies(name, standard):
    """Every output's declared `dependencies` (ModelStructure) against the FMU, in Model Exchange
    (Continuous-Time Mode): a known the output is not declared to depend on must not move it. The
    knowns are the inputs, the continuous states and the independent variable (FMI 3.0.2 §2.4.8;
    FMI 2.0.5 §2.2.8). Sensitivities: the directional derivatives where the FMU provides them (the
    plant), central finite differences otherwise, and for time a finite difference in time
    (fmi2SetTime, fmi3SetTime), in both standards: FMI 2.0 descriptions declare no independent
    variable (FMI 2.0.5 §2.2.7: "If no variable is defined as independent, it is implicitly present
    with name = time"), so there an output depends on time only if its `dependencies` are left out
    (FMI 2.0.5 §2.2.8: "If not present, it must be assumed that the Unknown depends on all Knowns.
    If present as empty list, the Unknown depends on none of the Knowns"). The Command's v_ref and
    h_ref list time (999) in FMI 3.0 (issue 22 item 5) and leave `dependencies` out in FMI 2.0
    (they declared dependencies="" before, which this test refuses). An output that is itself a
    state is its own known, not a dependency."""
    md, fmu, get, set_, t0 = _me_instance(name, standard)
    states = [d.variable.derivative for d in md.derivatives]
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type in ("Real", "Float64")]
    nx = len(states)
    x0 = (ctypes.c_double * max(nx, 1))()
    if nx:
        fmu.getContinuousStates(x0, nx)
    provides_dd = bool(md.modelExchange.providesDirectionalDerivative)
    if provides_dd and (inputs or states):
        # Provided for these unknowns? (An fmiError ends an instance's run: ask a throwaway one.)
        _, probe, *_ = _me_instance(name, standard)
        try:
            probe.getDirectionalDerivative([u.variable.valueReference for u in md.outputs
                                            if u.variable.type in ("Real", "Float64")],
                                           [(inputs or states)[0].valueReference], [1.0])
        except FMICallException:
            provides_dd = False
        probe.freeInstance()
    # Real outputs (the plant's Boolean `choked` has no derivative to compare).
    outputs = [u for u in md.outputs if u.variable.type in ("Real", "Float64")]
    out_vrs = [u.variable.valueReference for u in outputs]
    y0 = np.array(get(out_vrs))
    scale = np.maximum(np.abs(y0), 1.0)

    def moved_by(kind, k):
        """|dy/dk| * (a unit-relative change of k) for every output."""
        if kind == "time":
            d = 1e-4
            fmu.setTime(t0 + d)
            y = np.array(get(out_vrs))
            fmu.setTime(t0)
            return np.abs(y - y0) / d
        var = inputs[k] if kind == "input" else states[k]
        if provides_dd:
            return np.abs(np.array(fmu.getDirectionalDerivative(out_vrs, [var.valueReference], [1.0])))
        if kind == "input":
            u = get([var.valueReference])[0]
            d = 1e-6 * max(abs(u), 1.0)
            set_([var.valueReference], [u + d])
            y = np.array(get(out_vrs))
            set_([var.valueReference], [u])
        else:
            x = (ctypes.c_double * nx)(*x0)
            d = 1e-6 * max(abs(x0[k]), 1.0)
            x[k] += d
            fmu.setContinuousStates(x, nx)
            y = np.array(get(out_vrs))
            fmu.setContinuousStates(x0, nx)
        return np.abs(y - y0) / d

    knowns = [("input", k, v) for k, v in enumerate(inputs)] + [("state", k, v) for k, v in enumerate(states)]
    # FMI 2.0: the implicit time, which no index can name (listed only by leaving dependencies out).
    t_var = next((v for v in md.modelVariables if v.causality == "independent"), None)
    assert (t_var is None) == (standard == 2), "FMI 3.0 declares time; these FMI 2.0 FMUs do not"
    knowns.append(("time", 0, t_var if t_var is not None else type("ImplicitTime", (), {"name": "time"})()))
    for kind, k, var in knowns:
        sens = moved_by(kind, k)
        for i, u in enumerate(outputs):
            if u.variable is var:
                continue
            declared = u.dependencies is None or any(d is var for d in u.dependencies)
            if not declared:
                assert sens[i] <= 1e-9 * scale[i], (
                    f"{name} FMI {standard}.0: output {u.variable.name} moves with {kind} {var.name} "
                    f"(|d/d{var.name}| = {sens[i]:.3e}) but its dependencies do not list it")
    if name == "Command":
        if standard == 3:
            assert all(any(d is t_var for d in u.dependencies) for u in outputs)
        else:
            assert all(u.dependencies is None for u in outputs)
        assert np.all(moved_by("time", 0) > 1.0), "v_ref and h_ref ramp at 2 m/s^2 and 20 m/s"
    fmu.freeInstance()
