"""Model Exchange through fmpy with CVode equals Co-Simulation (issue 4).

Open loop, 1 s, a small perturbation (dv0 = 1 m/s, dalpha0 = 1e-3 rad), inputs held at the
trim of the plant's own model. CVode runs at rtol 1e-10 (atol = rtol x nominal, the per-state
scale); the CS plant's default tolerance is 1e-8 of the same scale per step (3.9e-10 measured,
docs/model.md "Integrator accuracy"). The open-loop plant is unstable (+3.1 / +5.1 1/s), so local
errors grow ~20x over the second: the comparison is at 1e-5 of the per-state scale (observed,
printed with `pytest -s`: 7.2e-7, dominated by CVode)."""

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT

from waverider import fmu as fmu_loop  # noqa: E402

FMU = str(fmu_loop.DIST / "HypersonicVehicle.fmu")


@pytest.mark.parametrize("modes", [0, 3])
def test_me_cvode_equals_cs(waverider, modes):
    trim = waverider("trim", "--rigid" if modes == 0 else "--flexible")
    sv = {"modes": modes, "dv0": 1.0, "dalpha0": 1e-3, "phi": trim["u"][0], "delta_e": trim["u"][1]}
    me = simulate_fmu(FMU, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                      stop_time=1.0, output_interval=0.01, start_values=sv)
    cs = simulate_fmu(FMU, fmi_type="CoSimulation", stop_time=1.0, output_interval=0.01, start_values=sv)
    assert len(me) == len(cs) == 101
    a = np.column_stack([me[n] for n in fmu_loop.STATES])
    b = np.column_stack([cs[n] for n in fmu_loop.STATES])
    err = np.max(np.abs(a - b) / fmu_loop.SCALE)
    print(f"modes={modes}: ME (CVode) vs CS: max |dx|/s = {err:.2e}")
    assert err <= 1e-5, err
    # and the motion is real: the perturbation grows well beyond that tolerance
    assert np.max(np.abs(b[-1] - b[0]) / fmu_loop.SCALE) > 1e-2


def test_directional_derivatives_equal_fmpy_differences():
    """fmi2GetDirectionalDerivative (exact, dual numbers) through fmpy's ME interface against
    central differences that fmpy itself takes with fmi2SetContinuousStates/fmi2GetDerivatives,
    Richardson-extrapolated (d = 1e-3 and 5e-4 of max(1, |x_j|): truncation O(d^4), round-off
    ~1e-13/d), at a point off the trim. Agreement to 1e-8 of each row's scale (observed, printed
    with `pytest -s`)."""
    from fmpy import read_model_description, extract
    from fmpy.fmi2 import FMU2Model

    md = read_model_description(FMU)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(FMU), modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName="dd")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vr["dalpha0"], vr["dq0"]], [0.01, 0.01])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    from ctypes import POINTER, c_double

    n = len(fmu_loop.STATES)
    ptr = POINTER(c_double)

    def get_x():
        x = np.zeros(n)
        fmu.getContinuousStates(x.ctypes.data_as(ptr), n)
        return x

    def set_x(x):
        x = np.ascontiguousarray(x, dtype=float)
        fmu.setContinuousStates(x.ctypes.data_as(ptr), n)

    def f(x):
        set_x(x)
        dx = np.zeros(n)
        fmu.getDerivatives(dx.ctypes.data_as(ptr), n)
        return dx

    x0 = get_x()
    ders = [vr[f"der({s})"] for s in fmu_loop.STATES]

    worst = 0.0
    jac = np.array([fmu.getDirectionalDerivative(ders, [vr[s]], [1.0]) for s in fmu_loop.STATES]).T
    set_x(x0)
    rich = np.zeros((n, n))
    for j in range(n):
        d = 1e-3 * max(1.0, abs(x0[j]))
        e = np.zeros(n)
        e[j] = 1.0

        def cd(h):
            return (f(x0 + h * e) - f(x0 - h * e)) / (2 * h)

        rich[:, j] = (4 * cd(d / 2) - cd(d)) / 3
    set_x(x0)
    row = np.maximum(np.max(np.abs(jac), axis=1), 1e-300)
    worst = np.max(np.abs(jac - rich) / row[:, None])
    print(f"directional derivatives vs fmpy Richardson differences: {worst:.2e} of the row scale")
    assert worst <= 1e-8, worst
    # a combined seed is the same combination of columns
    comb = fmu.getDirectionalDerivative(ders, [vr["alpha"], vr["phi"]], [0.5, -2.0])
    col_phi = fmu.getDirectionalDerivative(ders, [vr["phi"]], [1.0])
    want = 0.5 * jac[:, 1] - 2.0 * np.array(col_phi)
    assert np.allclose(comb, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))
    fmu.terminate()
    fmu.freeInstance()
