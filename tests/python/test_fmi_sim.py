"""rust-fmi's `fmi-sim` (crates.io, `make fmi-sim` installs 0.7.0 into target/tools, cached) as a
second FMI 3.0 importer (issue 13): it should simulate every FMI 3.0 FMU in Co-Simulation and Model
Exchange, and the plant's Co-Simulation result should equal fmpy's.

Today it cannot read the descriptions: fmi-sim 0.7.0 (the latest release) parses them with
fmi-schema 0.8.0 (the latest), which is stricter than the FMI 3.0 schema: it refuses
`<BaseUnit K="-1"/>` (it spells the exponents `k` and `a`, fmi3Unit.xsd `K` and `A`), and with
that renamed, the `unit`/`displayUnit` and then the `nominal` attribute of a Float64 variable
(fmi3AttributeGroups.xsd declares them for Float64). All are valid FMI 3.0 (fmpy's schema
validation passes, test_fmi3.py); see the README (FMI 3.0) for the error texts. So the tests are expected
to fail (strict: they report when a newer fmi-sim reads the FMUs) and are skipped without fmi-sim."""
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT, read_csv

sys.path.insert(0, str(ROOT / "examples"))
import fmu3_loop  # noqa: E402
from waverider import fmu as fmu_loop  # noqa: E402

FMI_SIM = pathlib.Path(os.environ.get("WAVERIDER_FMI_SIM", ROOT / "target" / "tools" / "bin" / "fmi-sim"))
pytestmark = [
    pytest.mark.skipif(not FMI_SIM.exists(), reason=f"{FMI_SIM} missing: run `make fmi-sim`"),
    pytest.mark.xfail(strict=True, raises=AssertionError,
                      reason='fmi-sim 0.7.0 / fmi-schema 0.8.0 refuse BaseUnit K and Float64 unit, nominal (valid FMI 3.0)'),
]


def fmi_sim(tmp_path, name, interface, step, stop, *init):
    out = tmp_path / f"{name}-{interface}.csv"
    args = [str(FMI_SIM), "--model", str(fmu3_loop.DIST3 / f"{name}.fmu"), "-o", str(out), interface,
            "--step", repr(step), "-n", "0", "-f", repr(stop)]
    for i in init:
        args += ["--init-values", i]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    data = read_csv(out)
    return data


@pytest.mark.parametrize("name", ["HypersonicVehicle", "LqrRigid", "LqrFlexible"])
@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
def test_fmi_sim_runs(tmp_path, name, interface):
    step = 0.005 if interface == "co-simulation" else 1e-4
    data = fmi_sim(tmp_path, name, interface, step, 0.05)
    assert len(data) >= 10
    for col in data.dtype.names:
        assert np.all(np.isfinite(data[col].astype(float))), col


def test_fmi_sim_plant_cs_equals_fmpy(tmp_path):
    data = fmi_sim(tmp_path, "HypersonicVehicle", "co-simulation", 0.005, 0.5, "dv0=1.0", "dalpha0=0.002")
    ref = simulate_fmu(str(fmu3_loop.DIST3 / "HypersonicVehicle.fmu"), stop_time=0.5, output_interval=0.005,
                       start_values={"dv0": 1.0, "dalpha0": 0.002}, output=fmu_loop.STATES)
    t = data["time"]
    idx = [int(np.argmin(np.abs(ref["time"] - x))) for x in t]
    assert np.max(np.abs(ref["time"][idx] - t)) < 1e-9
    err = max(np.max(np.abs(data[s] - ref[s][idx])) / fmu_loop.SCALE[k] for k, s in enumerate(fmu_loop.STATES))
    print(f"fmi-sim CS vs fmpy CS: max |dx|/s = {err:.1e} over {len(t)} rows")
    assert err == 0.0
