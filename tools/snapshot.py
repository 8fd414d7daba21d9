#!/usr/bin/env python3
"""What a user sees, as a fixed set of fingerprints: the guard of a change that must not change
behaviour (issue 23: modules moved, files split).

The set (each item a SHA-256 of the bytes a user gets):
- the CLI's JSON of `eval`, `trim` (flexible, rigid), `linearize` (central, exact), `modes`, `lqr`
  (flexible, rigid, integral), `simulate` (the nominal loop; the climb with `lqi-scheduled` and a
  command, its CSV too), `scenario`, `verdict` of that CSV, `envelope` on a 3 x 3 grid, and the
  messages and exit status of a few refused calls;
- every FMU's modelDescription.xml (FMI 2.0 `dist/*.fmu` and FMI 3.0 `dist/fmi3/*.fmu`), with the
  generation date attribute blanked (it is the build's time, not behaviour);
- one fmpy Co-Simulation closed loop through the FMUs (plant + LqrFlexible, 2 s) and one Model
  Exchange run of the plant alone (0.5 s), their outputs as float64 bytes;
- the Python package's `simulate()`, `Vehicle.trim`, `Vehicle.linearize(exact=True)` and
  `envelope()` results as float64 bytes.

    tools/snapshot.py record FILE      # write the fingerprints of this tree's build
    tools/snapshot.py check FILE       # compare with FILE; exit 1 naming every item that differs

`tests/python/test_snapshot.py` checks `tests/data/snapshot.json`. Record it anew (and say why in
the commit) only when a change is meant to change what a user sees.
"""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target/release/waverider"
DIST = ROOT / "dist"

CLI_RUNS: dict[str, list[str]] = {
    "eval": ["eval", "--x", "2400,0.02,0.001,26000,0.02,0.1,0,0.05,0,0.01,0", "--u", "0.3,0.1", "--json"],
    "trim": ["trim", "--json"],
    "trim_rigid": ["trim", "--rigid", "--mach", "7.5", "--altitude", "25000", "--json"],
    "linearize": ["linearize", "--json"],
    "linearize_exact": ["linearize", "--exact", "--json"],
    "modes": ["modes", "--json"],
    "lqr": ["lqr", "--json"],
    "lqr_rigid": ["lqr", "--design", "rigid", "--json"],
    "lqr_integral": ["lqr", "--integral", "--json"],
    "simulate": ["simulate", "--json"],
    "simulate_jacobi": ["simulate", "--ordering", "jacobi", "--first-input", "trim", "--duration", "5", "--json"],
    "simulate_jacobi_zero": ["simulate", "--ordering", "jacobi", "--first-input", "zero", "--duration", "5", "--json"],
    "scenario": ["scenario", "--json"],
    "envelope": ["envelope", "--mach", "7:9:1", "--altitude", "24000:28000:2000", "--json"],
    "refused_mach": ["trim", "--mach", "0.5"],
    "refused_altitude": ["trim", "--altitude", "90000"],
    "refused_set": ["trim", "--set", "no_such=1"],
}


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def run_cli(args: list[str], cwd: Path | None = None) -> bytes:
    p = subprocess.run([str(CLI), *args], capture_output=True, cwd=cwd)
    return f"exit {p.returncode}\n".encode() + p.stdout + b"\n--stderr--\n" + p.stderr


def cli_items() -> dict[str, str]:
    out = {name: sha(run_cli(args)) for name, args in CLI_RUNS.items()}
    with tempfile.TemporaryDirectory() as d:
        csv = Path(d) / "climb.csv"
        climb = ["simulate", "--controller", "lqi-scheduled", "--command", "1:2450:26200", "--duration", "20",
                 "--csv", str(csv), "--json"]
        out["simulate_climb"] = sha(run_cli(climb))
        out["simulate_climb_csv"] = sha(csv.read_bytes())
        nominal = Path(d) / "nominal.csv"
        subprocess.run([str(CLI), "simulate", "--csv", str(nominal)], check=True, capture_output=True)
        out["simulate_csv"] = sha(nominal.read_bytes())
        out["verdict"] = sha(run_cli(["verdict", "--csv", str(nominal), "--json"]))
    return out


def description_items() -> dict[str, str]:
    out: dict[str, str] = {}
    for fmu in sorted(DIST.glob("*.fmu")) + sorted((DIST / "fmi3").glob("*.fmu")):
        with zipfile.ZipFile(fmu) as z:
            xml = z.read("modelDescription.xml").decode()
        xml = re.sub(r'generationDateAndTime="[^"]*"', 'generationDateAndTime=""', xml)
        out[f"description:{fmu.relative_to(DIST)}"] = sha(xml.encode())
    return out


def array_bytes(*arrays: Any) -> bytes:
    import numpy as np

    return b"".join(np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes() for a in arrays)


def python_items() -> dict[str, str]:
    import numpy as np

    sys.path.insert(0, str(ROOT / "python"))
    import waverider

    out: dict[str, Callable[[], bytes]] = {}
    veh = waverider.Vehicle()
    t = veh.trim(8.0, 26000.0)
    out["py:trim"] = lambda: array_bytes(t.x, t.u, t.residual)
    out["py:trim_rigid"] = lambda: (lambda r: array_bytes(r.x, r.u))(waverider.Vehicle(modes=0).trim(7.5, 25000.0))
    out["py:linearize_exact"] = lambda: array_bytes(*veh.linearize(t.x, t.u, exact=True))
    out["py:simulate"] = lambda: (lambda r: array_bytes(r[0].to_numpy()) + json.dumps(r[1], sort_keys=True).encode())(
        waverider.simulate())
    out["py:envelope"] = lambda: waverider.envelope(mach=(7.0, 9.0, 1.0), altitude=(24000.0, 28000.0, 2000.0)) \
        .to_csv(index=False).encode()
    out["py:rhs_batch"] = lambda: array_bytes(veh.rhs_batch(np.tile(t.x, (4, 1)) * np.linspace(0.99, 1.01, 4)[:, None],
                                                            np.tile(t.u, (4, 1))))
    return {k: sha(f()) for k, f in out.items()}


def fmu_items() -> dict[str, str]:
    import numpy as np
    from fmpy import simulate_fmu

    out: dict[str, str] = {}
    plant = DIST / "HypersonicVehicle.fmu"
    r = simulate_fmu(str(plant), fmi_type="ModelExchange", stop_time=0.5, output_interval=0.05,
                     start_values={"dv0": 1.0}, input=None)
    out["fmpy:plant_me"] = sha(array_bytes(*[r[n] for n in r.dtype.names]))
    sys.path.insert(0, str(ROOT / "python"))
    from waverider import fmu

    res = fmu.closed_loop("LqrFlexible", duration=2.0)
    out["fmpy:closed_loop"] = sha(array_bytes(res["rows"], res["x_trim"]) + repr(res["discard"]).encode())
    out["fmpy:closed_loop_rigid"] = sha(array_bytes(fmu.closed_loop("LqrRigid", duration=1.0)["rows"]))
    del np
    return out


def fingerprints() -> dict[str, str]:
    if not CLI.exists():
        raise SystemExit(f"{CLI} is missing: run `cargo build --release` first")
    if not (DIST / "HypersonicVehicle.fmu").exists():
        raise SystemExit(f"{DIST}/HypersonicVehicle.fmu is missing: run `make fmus` first")
    items = cli_items()
    items.update(description_items())
    items.update(python_items())
    items.update(fmu_items())
    return dict(sorted(items.items()))


def main() -> int:
    if len(sys.argv) != 3 or sys.argv[1] not in ("record", "check"):
        print(__doc__.split("\n\n")[-2], file=sys.stderr)
        return 2
    path = Path(sys.argv[2])
    now = fingerprints()
    if sys.argv[1] == "record":
        path.write_text(json.dumps(now, indent=1) + "\n")
        print(f"{len(now)} fingerprints written to {path}")
        return 0
    then = json.loads(path.read_text())
    differ = sorted(k for k in then.keys() | now.keys() if then.get(k) != now.get(k))
    for k in differ:
        print(f"differs: {k} (recorded {then.get(k, 'absent')[:12]}, now {now.get(k, 'absent')[:12]})")
    print(f"{len(now) - len(differ)} of {len(then.keys() | now.keys())} fingerprints equal")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
