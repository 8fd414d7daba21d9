"""Model Exchange through fmpy with CVode equals Co-Simulation (issue 4).

Open loop, 1 s, a small perturbation (dv0 = 1 m/s, dalpha0 = 1e-3 rad), inputs held at the
trim of the plant's own model. CVode runs at rtol 1e-10 (atol = rtol x nominal, the per-state
scale); the CS plant integrates to 1e-10 of the same scale per step. The open-loop plant is
unstable (+3.1 / +5.1 1/s), so local errors grow ~20x over the second: the comparison is at
1e-5 of the per-state scale (observed, printed with `pytest -s`: 7.0e-7)."""
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples"))
import fmu_loop  # noqa: E402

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
