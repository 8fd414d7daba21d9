"""The manylinux wheel of `make wheel` (issue 14): glibc <= 2.17 like the FMU binary, installs into
a fresh venv (numpy and pandas from the package index or pip's cache) and imports there, far from
the source tree.

`make test` builds the wheel first and sets WAVERIDER_REQUIRE_WHEEL=1, so a missing wheel fails
there; elsewhere it is skipped. About a minute with a warm pip cache."""
import os
import re
import subprocess
import sys
import zipfile

import pytest

from conftest import ROOT

pytestmark = pytest.mark.wheel


def newest_wheel():
    wheels = sorted((ROOT / "dist").glob("waverider-*.whl"), key=lambda p: p.stat().st_mtime)
    if not wheels:
        if os.environ.get("WAVERIDER_REQUIRE_WHEEL"):
            pytest.fail("no dist/waverider-*.whl: run `make wheel`")
        pytest.skip("no dist/waverider-*.whl (`make wheel`)")
    return wheels[-1]


def test_wheel_is_manylinux_2_17(tmp_path):
    whl = newest_wheel()
    assert re.search(r"manylinux_2_17_x86_64|manylinux2014_x86_64", whl.name), whl.name
    with zipfile.ZipFile(whl) as z:
        names = z.namelist()
        so = next(n for n in names if re.match(r"waverider/_native\..*\.so$", n))
        campaign = [f"waverider/campaign/{m}.py" for m in ("__init__", "__main__", "_types", "spec", "sampling",
                                                             "worker", "store", "report", "cli")]
        assert {"waverider/__init__.py", "waverider/fmu.py", *campaign, "waverider/plots.py",
                "waverider/_native.pyi", "waverider/py.typed", "waverider/campaigns/default.toml"} <= set(names), names
        path = tmp_path / "native.so"
        path.write_bytes(z.read(so))
    syms = subprocess.run(["objdump", "-T", str(path)], capture_output=True, text=True, check=True).stdout
    versions = {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)\b", syms)}
    assert versions and max(versions) <= (2, 17), sorted(versions)[-3:]
    # The module exports its init function and nothing else: not the FMU binary's 44 fmi2* and
    # 75 fmi3* functions of the library it links (waverider-py uses it without `fmi-exports`).
    exports = subprocess.run(["nm", "-D", "--defined-only", str(path)], capture_output=True, text=True,
                             check=True).stdout.split()[2::3]
    assert exports == ["PyInit__native"], exports
    needed = subprocess.run(["readelf", "-d", str(path)], capture_output=True, text=True, check=True).stdout
    assert "libpython" not in needed, "the extension module must not link libpython"


def test_wheel_installs_and_imports_in_a_fresh_venv(tmp_path):
    whl = newest_wheel()
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    out = subprocess.run([str(py), "-m", "pip", "install", "-q", str(whl)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    code = ("import waverider, json; v = waverider.Vehicle(); t = v.trim(8.0, 26000.0); "
            "print(json.dumps({'file': waverider.__file__, 'x': t.x.tolist(), 'res': t.residual_max}))")
    out = subprocess.run([str(py), "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    import json

    import waverider

    got = json.loads(out.stdout)
    assert str(venv) in got["file"], got["file"]  # the installed copy, not the source tree
    ref = waverider.Vehicle().trim(8.0, 26000.0).x.tolist()
    # The wheel's binary is linked by zig against glibc 2.17's symbol versions (libm's older
    # exp/pow/log entry points), the editable one natively: equal to rounding, as the FMU binary.
    print("wheel trim bit-identical to the editable build:", got["x"] == ref)
    assert all(abs(a - b) <= 1e-14 * max(abs(b), 1.0) for a, b in zip(got["x"], ref)), (got["x"], ref)
    assert got["res"] <= 1e-10
