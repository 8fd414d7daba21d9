"""The Gauss-Seidel master of fmu_loop.py on fmpy's FMU3Slave: the FMI 3.0 FMUs of dist/fmi3.

`Fmu3` has the interface of `fmu_loop.Fmu` (set, get, close, and a `.slave` with the FMI 2.0-named
calls `fmu_loop.run` makes), so the very same loop runs FMI 2.0, FMI 3.0 and mixed pairs:

    from waverider import fmu as fmu_loop
    import fmu3_loop
    plant = fmu3_loop.Fmu3("HypersonicVehicle", instance_name="plant", start_values=fmu_loop.nominal_start_values())
    ctrl = fmu3_loop.Fmu3("LqrFlexible", instance_name="controller")
    result = fmu_loop.run(plant, ctrl, 0.005, 30.0)

A Discarded fmi3DoStep keeps its out-arguments (lastSuccessfulTime, terminateSimulation), which
`getRealStatus`/`getBooleanStatus` of the adapter answer, so `fmu_loop.run` reports it as for FMI 2.0
(in FMI 3.0 terminateSimulation is false: the instance stays in Step Mode at the same point and
could retry with a smaller step; see docs/fmi.md).
"""
import ctypes
import pathlib
import shutil
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Optional

import numpy as np
import numpy.typing as npt
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64

from waverider import fmu as fmu_loop

DIST3 = pathlib.Path(fmu_loop.DIST) / "fmi3"


class _Slave3:
    """FMU3Slave with the FMI 2.0 method names fmu_loop.run calls."""

    def __init__(self, slave: Any) -> None:
        self.s = slave
        self.last_successful_time: Optional[float] = None
        self.terminated = False

    def setReal(self, vr: Sequence[int], values: Sequence[float]) -> None:
        self.s.setFloat64(vr, values)

    def getReal(self, vr: Sequence[int]) -> list[float]:
        values: list[float] = self.s.getFloat64(vr)  # FMU3Slave.getFloat64 returns a list of floats
        return values

    def doStep(self, t: float, h: float) -> tuple[bool, bool, bool, float]:
        event, terminate, early = fmi3Boolean(), fmi3Boolean(), fmi3Boolean()
        last = fmi3Float64()
        status = self.s.dll.fmi3DoStep(self.s.component, t, h, fmi3Boolean(True), ctypes.byref(event),
                                       ctypes.byref(terminate), ctypes.byref(early), ctypes.byref(last))
        self.last_successful_time, self.terminated = last.value, terminate.value
        self.out: tuple[bool, bool, bool, float] = (event.value, terminate.value, early.value, last.value)
        if status > 1:
            raise FMICallException("fmi3DoStep", status)
        return self.out

    def getRealStatus(self, _kind: int) -> Optional[float]:
        return self.last_successful_time

    def getBooleanStatus(self, _kind: int) -> bool:
        return self.terminated


class Fmu3:
    """One instance of a packaged FMI 3.0 FMU (a fresh FMU3Slave per instance)."""

    def __init__(self, name: str, instance_name: Optional[str] = None, start_values: Optional[Mapping[str, Any]] = None,
                 start_time: float = 0.0, stop_time: Optional[float] = None) -> None:
        path = DIST3 / f"{name}.fmu"
        self.md = read_model_description(str(path))
        assert self.md.fmiVersion == "3.0"
        self.dir = extract(str(path))
        self.vr: dict[str, int] = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types: dict[str, str] = {v.name: v.type for v in self.md.modelVariables}
        self.name = instance_name or name
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.name)
        self.slave = _Slave3(self.fmu)

        def log(_env: Any, status: int, category: bytes, message: bytes) -> None:
            fmu_loop.LOG.lines.append((self.name, status, category.decode(), message.decode()))

        # loggingOn = true: FMI 3.0 calls logMessage only for enabled categories (FMI 3.0.2 §2.3.1),
        # and fmu_loop.run reports a Discard with the FMU's log line.
        self.fmu.instantiate(loggingOn=True, logMessage=log)
        self.initialize(start_values, start_time, stop_time)

    def initialize(self, start_values: Optional[Mapping[str, Any]] = None, start_time: float = 0.0,
                   stop_time: Optional[float] = None) -> None:
        self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        for k, v in (start_values or {}).items():
            self.set(k, v)
        self.fmu.exitInitializationMode()

    def set(self, name: str, value: Any) -> None:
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

    def get(self, names: Sequence[str]) -> npt.NDArray[np.float64]:
        return np.array(self.fmu.getFloat64([self.vr[n] for n in names]))

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def closed_loop(controller: str, plant_modes: int = 3, step: Optional[float] = None, duration: Optional[float] = None,
                plant_standard: int = 3, controller_standard: int = 3, **start: float) -> dict[str, Any]:
    """fmu_loop.closed_loop with each FMU as FMI 3.0 (3) or FMI 2.0 (2)."""
    make: dict[int, Callable[..., Any]] = {2: fmu_loop.Fmu, 3: Fmu3}
    return fmu_loop.closed_loop(controller, plant_modes, step, duration, plant_class=make[plant_standard],
                                controller_class=make[controller_standard], **start)
