"""A Gauss-Seidel co-simulation master for waverider's FMUs, written on fmpy's FMU2Slave.

The controller is stepped before the plant, so the control computed from x(t_k) is held on
[t_k, t_k + h): the zero-order hold without delay of MODEL.md (S-10.5) "gauss_seidel", the same
semantics as `waverider simulate --ordering gauss-seidel`. Used by examples/closed_loop.py and
the tests in tests/python.
"""
import pathlib
import shutil
from ctypes import byref

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2LastSuccessfulTime,
                       fmi2Terminated)
from fmpy.fmi1 import FMICallException

ROOT = pathlib.Path(__file__).resolve().parents[1]
DIST = ROOT / "dist"
STATES = ["v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"]
INPUTS = ["phi", "delta_e"]
SCALE = np.array([10, 0.01, 0.01, 10, 0.01, 0.1, 1, 0.1, 1, 0.1, 1.0])


class Logged:
    """fmi2 callbacks that keep the FMUs' log lines (instance, status, category, message).

    One shared object: fmpy's C logger proxy keeps a single Python target, so a second proxy
    would redirect the first FMU's messages."""

    def __init__(self):
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy

        self.lines = []

        def logger(_env, name, status, category, message):
            self.lines.append((name.decode(), status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self.callbacks))

    def messages(self, instance, status=None):
        return [m for n, s, c, m in self.lines if n == instance and (status is None or s == status)]


LOG = Logged()


class Fmu:
    """One instance of a packaged FMU (a fresh FMU2Slave per instance: freeInstance unloads)."""

    def __init__(self, name, instance_name=None, start_values=None, start_time=0.0, stop_time=None):
        path = DIST / f"{name}.fmu"
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.name = instance_name or name
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=self.name)
        self.slave.instantiate(callbacks=LOG.callbacks)
        self.initialize(start_values, start_time, stop_time)

    def initialize(self, start_values=None, start_time=0.0, stop_time=None):
        self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.slave.enterInitializationMode()
        for k, v in (start_values or {}).items():
            self.set(k, v)
        self.slave.exitInitializationMode()

    def restart(self, start_values=None):
        """fmi2Reset back to the start values, then initialize with new ones (no reload)."""
        self.slave.reset()
        self.initialize(start_values)

    def set(self, name, value):
        vr = [self.vr[name]]
        t = self.types[name]
        if t == "Real":
            self.slave.setReal(vr, [float(value)])
        elif t == "Integer":
            self.slave.setInteger(vr, [int(value)])
        else:
            self.slave.setBoolean(vr, [bool(value)])

    def get(self, names):
        return np.array(self.slave.getReal([self.vr[n] for n in names]))

    def close(self):
        try:
            self.slave.terminate()
        except FMICallException:
            pass
        self.slave.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def closed_loop(controller, plant_modes=3, step=0.005, duration=30.0, dv0=10.0, dalpha0=0.01,
                mach0=8.0, h0=26000.0):
    """Run plant + controller ("LqrRigid" or "LqrFlexible"). Returns a dict with the rows
    (time, 11 states, phi, delta_e; the inputs of a row applied from that time on), the
    verdict inputs and, on a plant Discard, the time and the log line."""
    plant = Fmu("HypersonicVehicle", instance_name="plant", start_values={"modes": plant_modes, "dv0": dv0, "dalpha0": dalpha0,
                                                  "mach0": mach0, "h0": h0})
    ctrl = Fmu(controller, instance_name="controller", start_values={"mach0": mach0, "h0": h0})
    try:
        return run(plant, ctrl, step, duration, h0)
    finally:
        ctrl.close()
        plant.close()


def run(plant, ctrl, step, duration, h0, stop_at_threshold=False):
    """The Gauss-Seidel loop on two initialized instances (see closed_loop). With
    stop_at_threshold the run ends at the first |alpha - alpha*| > 0.2 or |q| > 2."""
    n = int(round(duration / step))
    rows, discard = [], None
    x_vr = [plant.vr[s] for s in STATES]
    c_in = [ctrl.vr[s] for s in STATES]
    c_out = [ctrl.vr[s] for s in INPUTS]
    p_in = [plant.vr[s] for s in INPUTS]
    x = np.array(plant.slave.getReal(x_vr))
    v, a, e1, e2, e3 = plant.get(["v_trim", "alpha_trim", "eta1_trim", "eta2_trim", "eta3_trim"])
    x_trim = np.array([v, a, 0.0, h0, a, e1, 0.0, e2, 0.0, e3, 0.0])
    for k in range(n + 1):
        t = k * step
        ctrl.slave.setReal(c_in, list(x))
        ctrl.slave.doStep(t, step)  # also at the last point: its output is that row's input
        u = ctrl.slave.getReal(c_out)
        rows.append(np.concatenate([[t], x, u]))
        if k == n:
            break
        plant.slave.setReal(p_in, u)
        try:
            plant.slave.doStep(t, step)
        except FMICallException as e:
            if e.status != 2:
                raise
            last = plant.slave.getRealStatus(fmi2LastSuccessfulTime)
            terminated = plant.slave.getBooleanStatus(fmi2Terminated)
            msg = LOG.messages(plant.name, status=2)
            discard = {"time": last, "terminated": bool(terminated), "message": msg[-1] if msg else ""}
            break
        x = np.array(plant.slave.getReal(x_vr))
        if stop_at_threshold and (abs(x[1] - x_trim[1]) > 0.2 or abs(x[2]) > 2.0):
            rows.append(np.concatenate([[t + step], x, u]))
            break
    return {"rows": np.array(rows), "x_trim": x_trim, "discard": discard}


def verdict(result, duration=30.0, n_states=11):
    """MODEL.md (S-10.5) verdict of a closed_loop() result."""
    rows, x_trim = result["rows"], result["x_trim"]
    t, x = rows[:, 0], rows[:, 1:12]
    if result["discard"] is not None:
        return "diverged"
    if np.any(np.abs(x[:, 1] - x_trim[1]) > 0.2) or np.any(np.abs(x[:, 2]) > 2.0):
        return "diverged"
    e = np.max(np.abs(x[:, :n_states] - x_trim[:n_states]) / SCALE[:n_states], axis=1)
    late = e[t >= duration - 5 - 1e-9].max()
    early = e[(t >= duration - 10 - 1e-9) & (t < duration - 5 - 1e-9)].max()
    return "converged" if e[-1] <= 0.1 and late < early else "bounded"
