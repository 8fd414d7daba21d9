"""Shared fixtures and helpers: the repository root, the release `waverider` binary (built if
missing), `waverider paper`'s output (run once per session: test_paper.py and test_margins.py read
it), the CSV readers and OMSimulator."""
import functools
import json
import os
import pathlib
import re
import subprocess
import sys

import numpy as np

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


# ---- the hosts' files, one reader each, and OMSimulator (issue 24) ----------------------------------

def read_csv(path):
    """A CSV with a header row (the CLI's `--csv`, fmpy's and the FMUs' LS-REF tables) as a
    structured array, the column names kept as written (`der(v)`)."""
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


def simulate_csv(tmp_path, *args):
    """`waverider simulate ARGS --csv` (the release binary) read back with read_csv."""
    csv = tmp_path / "native.csv"
    exe = ROOT / "target" / "release" / "waverider"
    out = subprocess.run([str(exe), "simulate", *args, "--csv", str(csv), "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return read_csv(csv)


def read_oms_csv(path):
    """OMSimulator's CSV result as a structured array with its signal names; of the rows of one time
    (one at t = 0, two at each later communication point: after the step and after the connections
    were updated), the last. A name with a comma (`controller.K[1,2]`) is not quoted, so the header
    is split outside brackets."""
    with open(path) as f:
        header = [h.strip() for h in re.split(r",(?![^\[]*\])", f.readline().strip())]
    rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, dtype=np.float64)
    assert rows.shape[1] == len(header), (path, rows.shape, len(header))
    last = np.append(rows[1:, 0] != rows[:-1, 0], True)
    out = np.empty(int(last.sum()), dtype=[(h, np.float64) for h in header])
    for j, h in enumerate(header):
        out[h] = rows[last, j]
    return out


def find_omsimulator():
    """(the OMSimulator executable, None), or (None, one line saying why there is none), as
    `tools/omsimulator.sh --find` answers: OMSIMULATOR=/path/to/bin (a user's own), else the cache
    `make omsimulator` fills."""
    out = subprocess.run([str(ROOT / "tools" / "omsimulator.sh"), "--find"], capture_output=True, text=True)
    if out.returncode != 0:
        return None, out.stdout.strip() or out.stderr.strip()
    return os.path.join(out.stdout.strip(), "OMSimulator"), None


@functools.cache
def _omsimulator():
    return find_omsimulator()


def omsimulator(module_level=False):
    """The OMSimulator executable for a test: without one the test (or the module) is skipped with
    the one-line reason, except under WAVERIDER_REQUIRE_OMSIMULATOR (`make test` where
    ../shared/tools/omsimulator exists), where that is a failure."""
    exe, why = _omsimulator()
    if exe is None:
        if os.environ.get("WAVERIDER_REQUIRE_OMSIMULATOR"):
            pytest.fail(f"make test with ../shared/tools/omsimulator present needs OMSimulator: {why}", pytrace=False)
        pytest.skip(why, allow_module_level=module_level)
    return exe
