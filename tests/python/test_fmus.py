"""The packaged FMUs through fmpy, exactly as a user drives them (issue 3).

Needs dist/*.fmu (`make fmus`; `make test` builds them first)."""

import control
import numpy as np
from numpy.lib.recfunctions import structured_to_unstructured
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import ROOT, simulate_csv

from waverider import fmu as fmu_loop  # noqa: E402

FMUS = ["HypersonicVehicle", "LqrRigid", "LqrFlexible"]


def native(tmp_path, *args):
    """The run as a plain array: time, then the columns in the CLI's order."""
    return structured_to_unstructured(simulate_csv(tmp_path, *args))


@pytest.mark.parametrize("name", FMUS)
def test_validate_fmu(name):
    assert validate_fmu(str(fmu_loop.DIST / f"{name}.fmu")) == []


def test_plant_alone_with_input_table_equals_native(tmp_path):
    # The open-loop plant is unstable (short period +5.1 1/s): 0.6 s keeps it well inside its domain.
    table = np.array([(0.0, 0.29, 0.57), (0.2, 0.31, 0.58), (0.4, 0.30, 0.571), (0.6, 0.29, 0.5738)],
                     dtype=[("time", float), ("phi", float), ("delta_e", float)])
    csv_in = tmp_path / "inputs.csv"
    np.savetxt(csv_in, np.array(table.tolist()), delimiter=",", header="time,phi,delta_e", comments="")
    res = simulate_fmu(str(fmu_loop.DIST / "HypersonicVehicle.fmu"), stop_time=0.6, output_interval=0.005,
                       input=table, start_values={"dv0": 1.0, "dalpha0": 0.002},
                       output=fmu_loop.STATES)
    ref = native(tmp_path, "--plant", "flexible", "--controller", "none", "--inputs", str(csv_in),
                 "--step", "0.005", "--duration", "0.6", "--dv0", "1", "--dalpha0", "0.002")
    assert len(res) == len(ref) == 121
    got = np.column_stack([res[n] for n in fmu_loop.STATES])
    # fmpy interpolates the table at its own (accumulated) communication times: ~1e-16 apart, so
    # the integrator's h/2^k step decisions may differ on a few intervals; both solutions are
    # within the integrator's accuracy (3.9e-10 of s per step, docs/model.md "Integrator accuracy").
    err = np.max(np.abs(got - ref[:, 1:12]) / fmu_loop.SCALE)
    print(f"plant alone, fmpy input table vs native: max |dx|/s = {err:.2e}")
    assert err <= 1e-8, err
    assert np.max(np.abs(res["time"] - ref[:, 0])) <= 1e-12


@pytest.mark.parametrize("case", [("LqrRigid", 0, "rigid", "rigid"), ("LqrRigid", 3, "flexible", "rigid"),
                                  ("LqrFlexible", 3, "flexible", "flexible")])
def test_closed_loop_equals_native_and_verdict(tmp_path, case):
    ctrl, modes, plant, design = case
    r = fmu_loop.closed_loop(ctrl, plant_modes=modes, step=0.005, duration=30.0)
    ref = native(tmp_path, "--plant", plant, "--controller", design, "--step", "0.005", "--duration", "30",
                 "--ordering", "gauss-seidel")
    rows = r["rows"]
    assert rows.shape == ref.shape
    err = np.max(np.abs(rows[:, 1:] - ref[:, 1:]) / np.concatenate([fmu_loop.SCALE, [1.0, 1.0]]))
    print(f"{case}: fmpy loop vs native: max |d|/s = {err:.2e}")
    # Identical inputs at identical communication times (k h on both sides): docs/model.md "Integrator
    # accuracy" promises agreement to 1e-15 or better (measured: 5e-20 at most).
    assert err <= 1e-15, err
    v = fmu_loop.verdict(r, n_states=5 if modes == 0 else 11)
    if (ctrl, modes) == ("LqrRigid", 3):
        # MODEL.md §13: diverged in the hold interval from t = 0.320 s (h = 5 ms), detached elevator shock.
        assert v == "diverged"
        d = r["discard"]
        assert d is not None and d["terminated"]
        assert abs(d["time"] - 0.320) < 1e-9
        assert "elevator windward shock detaches" in d["message"]
    else:
        assert v == "converged"
        assert r["discard"] is None


def test_q_alpha_changes_gain_as_python_control(waverider):
    lin = waverider("linearize", "--rigid")
    a, b = np.array(lin["A"]), np.array(lin["B"])
    q = np.diag([100, 1, 100, 1, 10]) * 1e-4
    r = np.diag([1, 1]) * 1e3
    gains = {}
    for q_alpha in (1e-4, 10.0):
        c = fmu_loop.Fmu("LqrRigid", start_values={"q_alpha": q_alpha})
        try:
            gains[q_alpha] = np.array([[c.get([f"K[{i},{j}]"])[0] for j in range(1, 6)] for i in (1, 2)])
        finally:
            c.close()
    for q_alpha, k in gains.items():
        qq = q.copy()
        qq[1, 1] = q_alpha
        k_ref, _, _ = control.lqr(a, b, qq, r)
        assert np.max(np.abs(k + k_ref)) / np.max(np.abs(k_ref)) <= 1e-7
    assert np.max(np.abs(gains[10.0] - gains[1e-4])) > 1e-4 * np.max(np.abs(gains[1e-4]))


def test_run_takes_the_librarys_communication_points_and_threshold(tmp_path):
    """fmu.run's steps are the library's (`_step_count`, `_last_step_length`): on a horizon that
    is not a whole number of steps the communication times are bit for bit those of `waverider
    simulate` (the last step shorter, stamped T), and the states agree as in the 30 s loops above.
    Its stop at the threshold is the library's rule (`_threshold_crossed`): a start beyond |q| = 2
    rad/s stops at the first row with the rule's reason, before any step."""
    r = fmu_loop.closed_loop("LqrFlexible", step=0.005, duration=1.0123)
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--step", "0.005", "--duration",
                 "1.0123", "--ordering", "gauss-seidel")
    rows = r["rows"]
    assert rows.shape == ref.shape == (204, 14)
    assert np.array_equal(rows[:, 0].view(np.uint64), ref[:, 0].view(np.uint64)) and rows[-1, 0] == 1.0123
    err = np.max(np.abs(rows[:, 1:] - ref[:, 1:]) / np.concatenate([fmu_loop.SCALE, [1.0, 1.0]]))
    assert err <= 1e-15, err
    values = dict(fmu_loop.nominal_start_values(), dq0=2.5)
    plant = fmu_loop.Fmu("HypersonicVehicle", instance_name="plant", start_values={"modes": 3, **values})
    ctrl = fmu_loop.Fmu("LqrFlexible", instance_name="controller", start_values={"mach0": values["mach0"],
                                                                                "h0": values["h0"]})
    try:
        r = fmu_loop.run(plant, ctrl, 0.005, 30.0, stop_at_threshold=True)
    finally:
        ctrl.close()
        plant.close()
    assert len(r["rows"]) == 1 and r["discard"] is None
    j = fmu_loop.judge(r["rows"][:, 0], r["rows"][:, 1:12], r["x_trim"], 30.0, "settle")
    assert j["diverged_at"] == 0.0 and j["reason"] == "threshold: |q| = 2.5000 rad/s > 2 rad/s", j
