"""LqiScheduled in Model Exchange against its Co-Simulation run (issue 22, "Also"): scenario (b) of the
climb SSP (plant + LqiScheduled + Command, the FMI 2.0 FMUs of dist/) flown as one fully continuous
system, the three Model Exchange instances integrated together by scipy's RK45 at rtol 1e-9 (atol
1e-9 of each state's nominal), against the Co-Simulation Gauss-Seidel loop at 5 ms
(`waverider.fmu.climb_loop`). Prints the largest difference over the CS communication points as a
fraction of the state's nominal, where and when it occurs.

    .venv/bin/python examples/lqi_me_vs_cs.py [duration=20]

The two are different systems: in Model Exchange the controller sees the plant's states and the
references continuously, in Co-Simulation it holds them over each 5 ms step, so a difference of the
order of (step x rate of change) is expected, not an error."""
import ctypes
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model
from scipy.integrate import solve_ivp

from waverider import fmu as fmu_loop


def ptr(a):
    """A float64 numpy array as the double* an FMI call takes (no copy)."""
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def me_instance(name, start_values):
    path = str(fmu_loop.DIST / f"{name}.fmu")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for k, v in start_values.items():
        if types[k] == "Integer":
            fmu.setInteger([vr[k]], [int(v)])
        elif types[k] == "Boolean":
            fmu.setBoolean([vr[k]], [bool(v)])
        else:
            fmu.setReal([vr[k]], [float(v)])
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    return fmu, vr, len(md.derivatives)


def main(duration=20.0):
    sc = fmu_loop.climb_scenario()
    cs = fmu_loop.climb_loop("LqiScheduled", duration=duration)
    if cs["discard"] is not None:
        raise SystemExit(f"the CS run was discarded: {cs['discard']}")
    rows = cs["rows"]
    plant, pvr, npx = me_instance("HypersonicVehicle", sc["plant"])
    ctrl, cvr, ncx = me_instance("LqiScheduled", sc["controller"])
    cmd, mvr, _ = me_instance("Command", sc["command"])
    x_vrs = [pvr[s] for s in fmu_loop.STATES]
    c_in = [cvr[s] for s in fmu_loop.STATES] + [cvr["v_ref"], cvr["h_ref"]]
    c_out = [cvr["phi"], cvr["delta_e"]]
    p_in = [pvr["phi"], pvr["delta_e"]]
    refs = [mvr["v_ref"], mvr["h_ref"]]

    def rhs(t, y):
        for f in (plant, ctrl, cmd):
            f.setTime(t)
        plant.setContinuousStates(ptr(np.ascontiguousarray(y[:npx])), npx)
        ctrl.setContinuousStates(ptr(np.ascontiguousarray(y[npx:])), ncx)
        ctrl.setReal(c_in, list(plant.getReal(x_vrs)) + list(cmd.getReal(refs)))
        plant.setReal(p_in, ctrl.getReal(c_out))
        dp = np.zeros(npx)
        dc = np.zeros(ncx)
        plant.getDerivatives(ptr(dp), npx)
        ctrl.getDerivatives(ptr(dc), ncx)
        return np.concatenate([dp, dc])

    xp, xc = np.zeros(npx), np.zeros(ncx)
    plant.getContinuousStates(ptr(xp), npx)
    ctrl.getContinuousStates(ptr(xc), ncx)
    y0 = np.concatenate([xp, xc])
    assert np.array_equal(y0[:npx], rows[0, 1:12]), (y0[:npx], rows[0, 1:12])
    scale = fmu_loop.SCALE
    atol = np.concatenate([1e-9 * scale, 1e-9 * np.maximum(np.abs(y0[npx:]), 1.0)])
    t_eval = rows[:, 0]
    sol = solve_ivp(rhs, (0.0, duration), y0, method="RK45", rtol=1e-9, atol=atol, t_eval=t_eval)
    assert sol.success, sol.message
    err = np.abs(sol.y[:npx].T - rows[:, 1:12]) / scale
    k, j = np.unravel_index(np.argmax(err), err.shape)
    print(f"ME (RK45, rtol 1e-9) vs CS (5 ms): max |dx|/nominal = {err[k, j]:.2e} "
          f"({fmu_loop.STATES[j]} at t = {t_eval[k]:.2f} s) over {duration:g} s; {sol.nfev} rhs evaluations")
    for f in (plant, ctrl, cmd):
        f.terminate()
        f.freeInstance()
    return err[k, j], fmu_loop.STATES[j], t_eval[k]


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 20.0)
