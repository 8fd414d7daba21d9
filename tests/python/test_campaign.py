"""examples/monte_carlo.py: a small campaign on a LocalCluster, and its argument checks."""
import csv
import subprocess
import sys

from conftest import ROOT

SCRIPT = str(ROOT / "examples" / "monte_carlo.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, cwd=ROOT)


def test_small_campaign(tmp_path):
    out = run("--runs", "3", "--workers", "1", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(open(tmp_path / "monte_carlo.csv")))
    assert len(rows) == 6 and {r["controller"] for r in rows} == {"LqrRigid", "LqrFlexible"}
    # The rigid gain loses the uncertain flexible plant within a second; the flexible one holds it.
    rigid = [r for r in rows if r["controller"] == "LqrRigid"]
    assert all(r["verdict"] == "diverged" and 0.2 < float(r["diverged_at"]) < 1.0 for r in rigid), rigid
    assert all(r["verdict"] in ("converged", "bounded") for r in rows if r["controller"] == "LqrFlexible")
    assert (tmp_path / "monte_carlo.png").stat().st_size > 10_000
    assert "runs/s" in out.stdout


def test_bad_arguments_are_clear():
    for args, msg in [(["--runs", "0"], "--runs must be >= 1"), (["--workers", "0"], "--workers must be >= 1"),
                      (["--workers", "2", "--scheduler", "tcp://x:1"], "exclude each other"),
                      (["--duration", "5"], "--duration must be >= 10"), (["--runs", "many"], "invalid int value")]:
        out = run(*args)
        assert out.returncode == 2 and msg in out.stderr, (args, out.stderr)
