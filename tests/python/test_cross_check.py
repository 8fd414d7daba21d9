"""FMI Cross-Check artifacts (`make cross-check`, examples/cross_check.py; issue 13): every FMU, both
standards, both interfaces; fmpy's own validators report no problem for any exporter or importer
directory, and fmpy's result passes (a `passed` file) for every model."""
import pathlib
import subprocess
import sys

import pytest
from fmpy.cross_check.validate_vendor_repo import validate_cross_check_result, validate_test_fmu

from conftest import ROOT


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    out = tmp_path_factory.mktemp("xc") / "cross-check"
    subprocess.run([sys.executable, str(ROOT / "examples" / "cross_check.py"), "--out", str(out)], check=True,
                   cwd=ROOT / "examples", capture_output=True)
    return out


def model_dirs(root, depth):
    return sorted(p for p in root.glob("/".join(["*"] * depth)) if p.is_dir())


def test_exporter_directories(repo):
    dirs = model_dirs(repo / "fmus", 6)
    assert len(dirs) == 2 * 2 * 3  # standards x interfaces x FMUs
    for d in dirs:
        assert validate_test_fmu(str(d)) == [], d
        name = d.name
        for f in [f"{name}.fmu", f"{name}_ref.csv", f"{name}_in.csv", f"{name}_ref.opt", "ReadMe.md"]:
            assert (d / f).is_file(), d / f


def test_importer_directories(repo):
    dirs = model_dirs(repo / "results", 8)
    assert len(dirs) == 12
    for d in dirs:
        assert validate_cross_check_result(str(d)) == [], d
        assert (d / "passed").is_file() and (d / f"{d.name}_out.csv").is_file(), d
