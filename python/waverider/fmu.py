"""A Gauss-Seidel co-simulation master for waverider's FMUs, written on fmpy's FMU2Slave.

The controller is stepped before the plant, so the control computed from x(t_k) is held on
[t_k, t_k + h): the zero-order hold without delay of MODEL.md (S-10.5) "gauss_seidel", the same
semantics as `waverider simulate --ordering gauss-seidel`. Used by examples/closed_loop.py,
waverider.campaign and the tests in tests/python.

The FMUs are read from ``$WAVERIDER_DIST`` (default: ``dist/`` of the source tree this package
lives in, else ``./dist``).

The per-state scale is the plant FMU's state nominals, and the verdict and the nominal scenario
are the library's (MODEL.md (S-10.5); ``waverider._native``, the same Rust functions as
``waverider verdict`` and ``waverider scenario``): one definition each, not restated here, and no
CLI or checkout needed.
"""
import functools
import os
import pathlib
import shutil
from ctypes import byref
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy.typing as npt

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2LastSuccessfulTime,
                       fmi2Terminated)
from fmpy.fmi1 import FMICallException

from . import _native


def _root() -> pathlib.Path:
    """The source tree: $WAVERIDER_ROOT, the checkout this file lives in, or the working directory."""
    env = os.environ.get("WAVERIDER_ROOT")
    if env:
        return pathlib.Path(env)
    tree = pathlib.Path(__file__).resolve().parents[2]
    return tree if (tree / "Cargo.toml").exists() else pathlib.Path.cwd()


ROOT = _root()
DIST = pathlib.Path(os.environ.get("WAVERIDER_DIST", ROOT / "dist"))
STATES = ["v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"]
INPUTS = ["phi", "delta_e"]
#: The reference inputs of a tracking controller (outputs of the Command FMU).
REFS = ["v_ref", "h_ref"]


@functools.lru_cache(maxsize=None)
def state_nominals() -> npt.NDArray[np.float64]:
    """The per-state scale s of MODEL.md (S-10.5): the plant FMU's state nominals."""
    md = read_model_description(str(DIST / "HypersonicVehicle.fmu"))
    nominal = {v.name: float(v.nominal) for v in md.modelVariables if v.nominal is not None}
    return np.array([nominal[s] for s in STATES])


def __getattr__(name: str) -> Any:
    # waverider.fmu.SCALE, read from the FMU on first use (so importing needs no packaged FMU).
    if name == "SCALE":
        return state_nominals()
    raise AttributeError(name)


class Logged:
    """fmi2 callbacks that keep the FMUs' log lines (instance, status, category, message).

    One shared object: fmpy's C logger proxy keeps a single Python target, so a second proxy
    would redirect the first FMU's messages."""

    def __init__(self) -> None:
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy

        self.lines: list[tuple[str, int, str, str]] = []

        def logger(_env: Any, name: bytes, status: int, category: bytes, message: bytes) -> None:
            self.lines.append((name.decode(), status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self.callbacks))

    def messages(self, instance: str, status: Optional[int] = None) -> list[str]:
        return [m for n, s, c, m in self.lines if n == instance and (status is None or s == status)]


LOG = Logged()


class Fmu:
    """One instance of a packaged FMU (a fresh FMU2Slave per instance: freeInstance unloads)."""

    def __init__(self, name: str, instance_name: Optional[str] = None, start_values: Optional[Mapping[str, Any]] = None,
                 start_time: float = 0.0, stop_time: Optional[float] = None) -> None:
        path = DIST / f"{name}.fmu"
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr: dict[str, int] = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types: dict[str, str] = {v.name: v.type for v in self.md.modelVariables}
        self.name: str = instance_name or name
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=self.name)
        self.slave.instantiate(callbacks=LOG.callbacks)
        self.initialize(start_values, start_time, stop_time)

    def initialize(self, start_values: Optional[Mapping[str, Any]] = None, start_time: float = 0.0,
                   stop_time: Optional[float] = None) -> None:
        self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.slave.enterInitializationMode()
        for k, v in (start_values or {}).items():
            self.set(k, v)
        self.slave.exitInitializationMode()

    def restart(self, start_values: Optional[Mapping[str, Any]] = None) -> None:
        """fmi2Reset back to the start values, then initialize with new ones (no reload)."""
        self.slave.reset()
        self.initialize(start_values)

    def set(self, name: str, value: Any) -> None:
        vr = [self.vr[name]]
        t = self.types[name]
        if t == "Real":
            self.slave.setReal(vr, [float(value)])
        elif t == "Integer":
            self.slave.setInteger(vr, [int(value)])
        else:
            self.slave.setBoolean(vr, [bool(value)])

    def get(self, names: Sequence[str]) -> npt.NDArray[np.float64]:
        return np.array(self.slave.getReal([self.vr[n] for n in names]))

    def close(self) -> None:
        try:
            self.slave.terminate()
        except FMICallException:
            pass
        self.slave.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


@functools.lru_cache(maxsize=None)
def scenario() -> dict[str, Any]:
    """The nominal scenario and the verdict rule, from the library (as `waverider scenario --json`):
    mach, altitude, perturbation {dv0 .. dtheta0}, step, duration, rule {trim, settle}."""
    return _native._scenario()


def rule(reference: str = "trim") -> dict[str, Any]:
    """The verdict rule's parameters (thresholds, windows), from the library."""
    r: dict[str, Any] = scenario()["rule"][reference]
    return r


def nominal_start_values() -> dict[str, float]:
    """The plant FMU's start values of the nominal scenario (mach0, h0, dv0 .. dtheta0)."""
    sc = scenario()
    return {"mach0": sc["mach"], "h0": sc["altitude"], **sc["perturbation"]}


def closed_loop(controller: str, plant_modes: int = 3, step: Optional[float] = None, duration: Optional[float] = None,
                plant_class: Optional[Callable[..., Any]] = None, controller_class: Optional[Callable[..., Any]] = None,
                **start: float) -> dict[str, Any]:
    """Run plant + controller ("LqrRigid" or "LqrFlexible") on the nominal scenario, with any
    start value (mach0, h0, dv0 .. dtheta0) overridden by `start`. Returns a dict with the rows
    (time, 11 states, phi, delta_e; the inputs of a row applied from that time on), the
    verdict inputs and, on a plant Discard, the time and the log line. `plant_class` and
    `controller_class` (default Fmu) are what instantiates each FMU, e.g. an FMI 3.0 adapter."""
    sc = scenario()
    values = dict(nominal_start_values(), **start)
    plant = (plant_class or Fmu)("HypersonicVehicle", instance_name="plant",
                                 start_values={"modes": plant_modes, **values})
    ctrl = (controller_class or Fmu)(controller, instance_name="controller",
                                     start_values={"mach0": values["mach0"], "h0": values["h0"]})
    try:
        return run(plant, ctrl, step or sc["step"], duration or sc["duration"])
    finally:
        ctrl.close()
        plant.close()


def run(plant: Any, ctrl: Any, step: float, duration: float, stop_at_threshold: bool = False,
        command: Optional[Any] = None, reduce: Optional[Callable[[npt.NDArray[np.float64]], Any]] = None) -> dict[str, Any]:
    """The Gauss-Seidel loop on two initialized instances (see closed_loop), with the
    communication points of `waverider simulate` (the library's: ``_step_count`` steps, the last
    one ``_last_step_length``, shorter where h does not divide T, stamped T). With
    stop_at_threshold the run ends at the first point where the rule's divergence threshold is
    crossed (the library's ``_threshold_crossed``; that row, with its input, is the last).

    With `command` (an initialized ``Command`` instance) the loop is Command -> controller ->
    plant: at each point the command's v_ref, h_ref (its outputs at t) go to the controller's
    inputs of those names, if it has them (a regulator has not: it ignores the command), then
    the command steps; the rows gain the columns v_ref, h_ref after delta_e.

    `reduce` (called with the plant's trim x*, as in the result) makes the object each row goes
    to instead of the rows, as ``push(t, x, v_ref, h_ref)`` (x the 11 states; the references NaN
    without a command): the campaign's ``waverider._native._RunReducer``, which keeps only what
    the verdicts read (``sim::stream``: the rule's two windows, the end, the peak |alpha - alpha*|;
    for track the reference path row by row), so a long horizon costs no memory. The result then
    has no rows and ``reduced``, that object."""
    n = _native._step_count(duration, step)
    rows: list[npt.NDArray[np.float64]] = []
    discard: Optional[dict[str, Any]] = None
    x_vr = [plant.vr[s] for s in STATES]
    tracks = command is not None and all(r in ctrl.vr for r in REFS)
    c_in = [ctrl.vr[s] for s in STATES + (REFS if tracks else [])]
    r_out = [command.vr[s] for s in REFS] if command is not None else []
    c_out = [ctrl.vr[s] for s in INPUTS]
    p_in = [plant.vr[s] for s in INPUTS]
    x = np.array(plant.slave.getReal(x_vr))
    v, a, e1, e2, e3, h0 = plant.get(["v_trim", "alpha_trim", "eta1_trim", "eta2_trim", "eta3_trim", "h0"])
    x_trim = np.array([v, a, 0.0, h0, a, e1, 0.0, e2, 0.0, e3, 0.0])
    reducer = reduce(x_trim) if reduce is not None else None
    nan = float("nan")
    for k in range(n + 1):
        t = duration if k == n else k * step
        h = _native._last_step_length(duration, step, t, k + 1 == n)
        r: list[float] = list(command.slave.getReal(r_out)) if command is not None else []
        ctrl.slave.setReal(c_in, list(x) + (r if tracks else []))
        ctrl.slave.doStep(t, h)  # also at the last point: its output is that row's input
        u = ctrl.slave.getReal(c_out)
        if reducer is not None:
            reducer.push(t, x.tolist(), r[0] if r else nan, r[1] if r else nan)
        else:
            rows.append(np.concatenate([[t], x, u, r]))
        if k == n or (stop_at_threshold and _native._threshold_crossed(x, x_trim) is not None):
            break
        if command is not None:
            command.slave.doStep(t, h)
        plant.slave.setReal(p_in, u)
        try:
            plant.slave.doStep(t, h)
        except FMICallException as e:
            if e.status != 2:
                raise
            last = plant.slave.getRealStatus(fmi2LastSuccessfulTime)
            terminated = plant.slave.getBooleanStatus(fmi2Terminated)
            msg = LOG.messages(plant.name, status=2)
            discard = {"time": last, "terminated": bool(terminated), "message": msg[-1] if msg else ""}
            break
        x = np.array(plant.slave.getReal(x_vr))
    out = {"rows": np.array(rows), "x_trim": x_trim, "discard": discard}
    if reducer is not None:
        out["reduced"] = reducer
    return out


def judge(t: npt.ArrayLike, x: npt.ArrayLike, x_trim: npt.ArrayLike, duration: float = 30.0, reference: str = "trim",
          discard: Optional[Mapping[str, Any]] = None) -> dict[str, Any]:
    """The library's verdict (MODEL.md (S-10.5); natively, as `waverider verdict`) of a trajectory.

    t: (N,) communication times; x: (N, n) states in STATES order (n = 5 rigid or 11);
    x_trim: the plant's trim (its first n values are used); reference: "trim" (e from the
    trim) or "settle" (e from the run's own end state: settled at some equilibrium);
    discard: the plant's fmi2Discard, {"time", "message"}, if the run ended at one.
    Returns `waverider verdict --json`'s dict: verdict, diverged_at, reason, t_final, e_final,
    peak_alpha_error, rows, rule.
    """
    # The shapes are checked natively (x: (N, 5) or (N, len(x_trim)); t: one time per row).
    at = None if discard is None else float(discard["time"])
    why = None if discard is None else (discard.get("message") or "fmi2Discard")
    return _native._judge(t, np.atleast_2d(np.asarray(x, dtype=float)), np.asarray(x_trim, dtype=float),
                          float(duration), reference, at, why)


def verdict(result: Mapping[str, Any], duration: float = 30.0, n_states: int = 11, reference: str = "trim") -> str:
    """The verdict string of a closed_loop()/run() result (see judge)."""
    rows = result["rows"]
    v: str = judge(rows[:, 0], rows[:, 1:1 + n_states], result["x_trim"], duration, reference,
                   result["discard"])["verdict"]
    return v


# ---- scenario (b) through the FMUs: Command -> controller <-> plant (issue 12) ------------------

@functools.lru_cache(maxsize=None)
def climb_scenario() -> dict[str, Any]:
    """Scenario (b) of issue 11 as the climb SSP binds it (dist/ssp/climb-lqi-scheduled.ssp, written
    by fmu-build from `TrackingScenario::climb_b`, the one definition): a dict of the bindings
    per component, {"command": {...}, "controller": {...}, "plant": {...}}, with the duration."""
    from fmpy.ssp.ssd import read_ssd
    ssd = read_ssd(str(DIST / "ssp" / "climb-lqi-scheduled.ssp"))
    out: dict[str, Any] = {c.name: {p.name: (int(p.value) if p.type == "Integer" else float(p.value))
                    for b in c.parameterBindings for ps in b.parameterValues for p in ps.parameters}
           for c in ssd.system.elements}
    # fmpy's reader does not keep the SSD's DefaultExperiment: read its stopTime from the file.
    import re
    import zipfile
    with zipfile.ZipFile(DIST / "ssp" / "climb-lqi-scheduled.ssp") as z:
        text = z.read("SystemStructure.ssd").decode()
    stop = re.search(r'<ssd:DefaultExperiment[^>]*stopTime="([^"]+)"', text)
    if stop is None:
        raise ValueError(f"{DIST / 'ssp' / 'climb-lqi-scheduled.ssp'}: no DefaultExperiment stopTime")
    out["duration"] = float(stop.group(1))
    return out


def command_line(sc: Optional[Mapping[str, Any]] = None) -> list[str]:
    """`waverider simulate` arguments of the same scenario (plant, start, --command T:V:H,...)."""
    sc = sc or climb_scenario()
    cmd = sc["command"]
    segs = ",".join(f"{cmd[f'time_{i}']!r}:{cmd[f'v_{i}']!r}:{cmd[f'h_{i}']!r}" for i in range(1, cmd["segments"] + 1))
    return ["--plant", "flexible", "--mach", repr(sc["plant"]["mach0"]), "--altitude", repr(sc["plant"]["h0"]),
            "--command", segs, "--duration", repr(sc["duration"])]


def climb_loop(controller: str = "LqiScheduled", step: float = 0.005, duration: Optional[float] = None,
               fmu_class: Optional[Any] = None) -> dict[str, Any]:
    """Scenario (b) in the Gauss-Seidel loop of `run` with a Command FMU: at each communication
    point t_k the command's outputs (the references at t_k) and the plant's states go to the
    controller, which is stepped first; its output goes to the plant, then the plant and the
    command step. The semantics of `waverider simulate --controller lqi-scheduled --command ...`
    (MODEL.md (S-10.5) Gauss-Seidel). `controller` is "LqiScheduled" or a regulator
    ("LqrFlexible", "LqrRigid"), which has no reference inputs: it gets the states only, designed
    at the start condition (mach0, h0), as a drop-in swap. Returns the rows (time, 11 states, phi,
    delta_e, v_ref, h_ref), the discard (or None) and the plant's start trim."""
    sc = climb_scenario()
    duration = duration or sc["duration"]
    cls = fmu_class or Fmu
    cmd = cls("Command", instance_name="command", start_values=sc["command"])
    plant = cls("HypersonicVehicle", instance_name="plant", start_values=sc["plant"])
    start = sc["controller"] if controller == "LqiScheduled" else {"mach0": sc["plant"]["mach0"], "h0": sc["plant"]["h0"]}
    ctrl = cls(controller, instance_name="controller", start_values=start)
    try:
        r = run(plant, ctrl, step, duration, command=cmd)  # the one Gauss-Seidel loop, with the command
        return {"rows": r["rows"], "discard": r["discard"], "x_trim": r["x_trim"]}
    finally:
        for f in (ctrl, plant, cmd):
            f.close()
