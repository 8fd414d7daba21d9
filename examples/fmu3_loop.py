"""The Gauss-Seidel master of fmu_loop.py on fmpy's FMU3Slave: the FMI 3.0 FMUs of dist/fmi3.

`Fmu3` has the interface of `fmu_loop.Fmu` (set, get, close, and a `.slave` with the FMI 2.0-named
calls `fmu_loop.run` makes), so the very same loop runs FMI 2.0, FMI 3.0 and mixed pairs:

    from waverider import fmu as fmu_loop
    import fmu3_loop
    plant = fmu3_loop.Fmu3("HypersonicVehicle", instance_name="plant", start_values=fmu_loop.nominal_start_values())
    ctrl = fmu3_loop.Fmu3("LqrFlexible", instance_name="controller")
    result = fmu_loop.run(plant, ctrl, 0.005, 30.0)

A Discarded fmi3DoStep keeps its out-arguments (lastSuccessfulTime, terminateSimulation), which
`getRealStatus`/`getBooleanStatus` of the adapter answer, so `fmu_loop.run` reports it as for FMI 2.0.
"""
import ctypes
import pathlib
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64

from waverider import fmu as fmu_loop

DIST3 = pathlib.Path(fmu_loop.DIST) / "fmi3"


class _Slave3:
    """FMU3Slave with the FMI 2.0 method names fmu_loop.run calls."""

    def __init__(self, slave):
        self.s = slave
        self.last_successful_time = None
        self.terminated = False

    def setReal(self, vr, values):
        self.s.setFloat64(vr, values)

    def getReal(self, vr):
        return self.s.getFloat64(vr)

    def doStep(self, t, h):
        event, terminate, early = fmi3Boolean(), fmi3Boolean(), fmi3Boolean()
        last = fmi3Float64()
        status = self.s.dll.fmi3DoStep(self.s.component, t, h, fmi3Boolean(True), ctypes.byref(event),
                                       ctypes.byref(terminate), ctypes.byref(early), ctypes.byref(last))
        self.last_successful_time, self.terminated = last.value, terminate.value
        self.out = (event.value, terminate.value, early.value, last.value)
        if status > 1:
            raise FMICallException("fmi3DoStep", status)
        return self.out

    def getRealStatus(self, _kind):
        return self.last_successful_time

    def getBooleanStatus(self, _kind):
        return self.terminated


class Fmu3:
    """One instance of a packaged FMI 3.0 FMU (a fresh FMU3Slave per instance)."""

    def __init__(self, name, instance_name=None, start_values=None, start_time=0.0, stop_time=None):
        path = DIST3 / f"{name}.fmu"
        self.md = read_model_description(str(path))
        assert self.md.fmiVersion == "3.0"
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.name = instance_name or name
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.name)
        self.slave = _Slave3(self.fmu)

        def log(_env, status, category, message):
            fmu_loop.LOG.lines.append((self.name, status, category.decode(), message.decode()))

        self.fmu.instantiate(logMessage=log)
        self.initialize(start_values, start_time, stop_time)

    def initialize(self, start_values=None, start_time=0.0, stop_time=None):
        self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        for k, v in (start_values or {}).items():
            self.set(k, v)
        self.fmu.exitInitializationMode()

    def set(self, name, value):
        vr = [self.vr[name]]
        t = self.types[name]
        if t == "Float64":
            self.fmu.setFloat64(vr, [float(value)])
        elif t == "Int32":
            self.fmu.setInt32(vr, [int(value)])
        elif t == "Enumeration":
            self.fmu.setInt64(vr, [int(value)])
        else:
            self.fmu.setBoolean(vr, [bool(value)])

    def get(self, names):
        return np.array(self.fmu.getFloat64([self.vr[n] for n in names]))

    def close(self):
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def closed_loop(controller, plant_modes=3, step=None, duration=None, plant_standard=3, controller_standard=3,
                **start):
    """fmu_loop.closed_loop with each FMU as FMI 3.0 (3) or FMI 2.0 (2)."""
    make = {2: fmu_loop.Fmu, 3: Fmu3}
    return fmu_loop.closed_loop(controller, plant_modes, step, duration, plant_class=make[plant_standard],
                                controller_class=make[controller_standard], **start)
