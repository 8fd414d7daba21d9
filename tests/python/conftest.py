"""Shared fixtures: the repository root and the release `waverider` binary (built if missing)."""
import json
import pathlib
import subprocess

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
