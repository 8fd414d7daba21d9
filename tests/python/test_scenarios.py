"""examples/scenarios.py, scenario (b) as `make demo` runs it: the report, the CSVs and the plot
are written, and the scheduled LQI flies the climb without Discard or limit (issue 11)."""
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_scenario_b_report(waverider, tmp_path):
    waverider("trim")  # builds the binary if missing
    subprocess.run([sys.executable, str(ROOT / "examples" / "scenarios.py"), "--only", "b", "--out", str(tmp_path)],
                   check=True, cwd=ROOT, capture_output=True)
    for f in ["report.md", "scenario_b.png", "scenario_b_scheduled.csv", "scenario_b_single_point.csv"]:
        assert (tmp_path / f).stat().st_size > 0, f
    res = json.loads((tmp_path / "scenarios.json").read_text())
    s = res["b_scheduled"]
    assert s["diverged_at"] is None and not s["tracking"]["limit_bound"] and s["warnings"] == []
    assert s["t_final"] == 200.0
    header = (tmp_path / "scenario_b_scheduled.csv").read_text().splitlines()[0]
    assert header.endswith("phi,delta_e,v_ref,h_ref")
    assert "| b_scheduled | lqi-scheduled |" in (tmp_path / "report.md").read_text()
