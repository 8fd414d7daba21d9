"""`waverider paper --out DIR` writes the report with Tables 1-5 and the Figs. 5-9 PNGs (issue 2)."""
import os
import subprocess
import sys

from conftest import ROOT


def test_paper_report(tmp_path):
    env = dict(os.environ, WAVERIDER_PYTHON=sys.executable)
    out = subprocess.run([str(ROOT / "target" / "release" / "waverider"), "paper", "--out", str(tmp_path)],
                         capture_output=True, text=True, env=env, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    report = (tmp_path / "report.md").read_text()
    for heading in ["Table 1", "Table 2", "Table 3", "Table 4", "Table 5", "LQR gains", "Sampled-data closed loop",
                    "Where and why the model differs"]:
        assert heading in report, heading
    assert "does not state the size of its CG shift" in report
    # MODEL.md §13 numbers appear in the report
    assert "0.0217 / 0.02" in report and "-0.0036 / 0.028" in report
    assert "diverged in the hold interval from t = 0.320 s" in report
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(pngs) >= 3 and all((tmp_path / p).stat().st_size > 20_000 for p in pngs), pngs
