"""Shared fixtures: the repository root, the release `waverider` binary (built if missing) and
`waverider paper`'s output (run once per session: test_paper.py and test_margins.py read it)."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def waverider():
    exe = ROOT / "target" / "release" / "waverider"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "waverider"], cwd=ROOT, check=True)

    def run(*args):
        out = subprocess.run([str(exe), *args, "--json"], cwd=ROOT, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)

    return run


@pytest.fixture(scope="session")
def paper(tmp_path_factory, waverider):
    """`waverider paper --out DIR --json`, run once: (DIR, report.md's text, the JSON summary)."""
    out_dir = tmp_path_factory.mktemp("paper")
    env = dict(os.environ, WAVERIDER_PYTHON=sys.executable)
    out = subprocess.run([str(ROOT / "target" / "release" / "waverider"), "paper", "--out", str(out_dir), "--json"],
                         capture_output=True, text=True, env=env, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    # --json prints one JSON object and nothing else on stdout (the plot script's own line is
    # not passed through).
    summary = json.loads(out.stdout)
    return out_dir, (out_dir / "report.md").read_text(), summary
