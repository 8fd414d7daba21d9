"""examples/monte_carlo.py: a fixed-seed campaign on a LocalCluster, its settling rule, and its
argument checks."""
import csv
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

from waverider import campaign as monte_carlo  # noqa: E402
from waverider import fmu as fmu_loop  # noqa: E402

SCRIPT = str(ROOT / "examples" / "monte_carlo.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, cwd=ROOT)


def test_fixed_seed_campaign(tmp_path):
    """Seed 1, 4 samples: the verdict of every run. The rigid gain loses each uncertain flexible
    plant to a detached elevator shock in the step from 0.315-0.330 s (MODEL.md §13: 0.320 s for
    the nominal plant); the flexible gain holds every one, and three of the four have settled by
    30 s by the settling rule (sample 3 still moves more than 0.1 of the scale). A change of the
    model, the controllers, the sampling or the rule changes these."""
    out = run("--runs", "4", "--workers", "1", "--seed", "1", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(open(tmp_path / "monte_carlo.csv")))
    got = {(int(r["sample"]), r["controller"]): r for r in rows}
    assert len(rows) == 8 and len(got) == 8
    for i, t in enumerate([0.330, 0.315, 0.325, 0.315]):
        r = got[(i, "LqrRigid")]
        assert r["verdict"] == "diverged" and abs(float(r["diverged_at"]) - t) < 1e-9, r
        assert "elevator windward shock detaches" in r["reason"], r
    assert [got[(i, "LqrFlexible")]["verdict"] for i in range(4)] == ["converged"] * 3 + ["bounded"]
    for i in range(4):
        r = got[(i, "LqrFlexible")]
        # No integral action: each settles away from its own plant's trim (the sampled mach0
        # moves the start speed by up to +-49 m/s, the scale of v is 10 m/s).
        assert float(r["e_final"]) > 1.0 and float(r["peak_alpha_error"]) < 0.2, r
    # The sampled parameters are those drawn from the seed.
    for s in monte_carlo.draw(4, 1):
        r = got[(s["sample"], "LqrFlexible")]
        assert all(float(r[k]) == s[k] for k in ["m", "I_yy", "x_cg", "mach0"]), (r, s)
    assert "LqrFlexible  converged 3, diverged 0, bounded 1" in out.stdout, out.stdout
    assert (tmp_path / "monte_carlo.png").stat().st_size > 10_000
    assert "runs/s" in out.stdout


def test_settling_rule_fails_a_drift():
    """The campaign's rule (`waverider verdict --reference settle`) on a real converged run, and
    on the same run with a slow altitude drift added: 0.1 m/s, 0.05 of the scale per 5 s window.
    Every point of the late window is within 0.1 of the end state and the late peak is below the
    early one, so the campaign's former rule passed it; a run that keeps climbing at 0.1 m/s has
    not settled."""
    s = monte_carlo.draw(4, 1)[0]
    plant = fmu_loop.Fmu("HypersonicVehicle", instance_name="plant-drift",
                         start_values={"m": s["m"], "I_yy": s["I_yy"], "x_cg": s["x_cg"], "mach0": s["mach0"],
                                       "dv0": 10.0, "dalpha0": 0.01})
    ctrl = fmu_loop.Fmu("LqrFlexible", instance_name="controller-drift")
    try:
        r = fmu_loop.run(plant, ctrl, 0.005, 30.0)
    finally:
        ctrl.close()
        plant.close()
    t, x = r["rows"][:, 0], r["rows"][:, 1:12]
    assert fmu_loop.judge(t, x, r["x_trim"], 30.0, "settle")["verdict"] == "converged"
    drifting = x.copy()
    drifting[:, 3] += 0.1 * t
    e = np.max(np.abs(drifting - drifting[-1]) / fmu_loop.SCALE, axis=1)
    late, early = e[t >= 25 - 1e-9].max(), e[(t >= 20 - 1e-9) & (t < 25 - 1e-9)].max()
    assert late <= 0.1 and late < early, (late, early)  # the former rule: "converged"
    assert fmu_loop.judge(t, drifting, r["x_trim"], 30.0, "settle")["verdict"] == "bounded"


@pytest.mark.parametrize("entry", ["script", "module"])
def test_bad_arguments_are_clear(entry):
    """examples/monte_carlo.py and `python -m waverider.campaign` (the same main) reject bad arguments."""
    def run(*args):
        cmd = [SCRIPT] if entry == "script" else ["-m", "waverider.campaign"]
        return subprocess.run([sys.executable, *cmd, *args], capture_output=True, text=True, cwd=ROOT)

    for args, msg in [(["--runs", "0"], "--runs must be >= 1"), (["--workers", "0"], "--workers must be >= 1"),
                      (["--workers", "2", "--scheduler", "tcp://x:1"], "exclude each other"),
                      (["--duration", "5"], "--duration must be >= 10"), (["--runs", "many"], "invalid int value")]:
        out = run(*args)
        assert out.returncode == 2 and msg in out.stderr, (args, out.stderr)
