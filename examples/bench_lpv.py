"""Times the LPV model of the default grid (issue 26 target: <= 2 s on 2 cores): `waverider lpv`
(the CLI, whole process, writing lpv.npz and lpv.json) and `waverider.lpv()` (the Python call,
an xarray Dataset), flexible and rigid, each the median and best of --repeat rounds (default 7).
The default grid is the envelope's (waverider.DEFAULTS["grid"]: Ma 6:10:0.25 x 20000:34000:500 m,
493 points); the results file's "grid" is read from the lpv.json the CLI wrote.

usage: python examples/bench_lpv.py [--repeat N] [--json-out FILE]

--json-out FILE writes the figures, with the command, the time (UTC), the core count and the load
average, to FILE (the README's figure is read from such a file).
"""
import argparse
import datetime
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Callable

import waverider

ROOT = pathlib.Path(__file__).resolve().parents[1]


def rounds(f: Callable[[], object], repeat: int) -> "list[float]":
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return times


def main(argv: "list[str] | None" = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json-out", type=pathlib.Path)
    a = ap.parse_args(argv)
    exe = ROOT / "target" / "release" / "waverider"
    out: "dict[str, object]" = {
        "command": " ".join([pathlib.Path(sys.argv[0]).name, *(argv if argv is not None else sys.argv[1:])]),
        "time_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "cores": os.cpu_count(),
        "load_average": list(os.getloadavg()),
    }
    with tempfile.TemporaryDirectory() as tmp:
        for model in ["flexible", "rigid"]:
            cli = rounds(lambda: subprocess.run([str(exe), "lpv", f"--{model}", "--out", tmp], check=True,
                                                capture_output=True), a.repeat)
            py = rounds(lambda: waverider.lpv(model=model), a.repeat)
            for name, t in [(f"cli_{model}_s", cli), (f"python_{model}_s", py)]:
                out[name] = {"median": statistics.median(t), "best": min(t)}
                print(f"{name:<20} median {statistics.median(t):.3f} s, best {min(t):.3f} s")
        # The grid that was run, as the CLI wrote it (the Python call flew the same: asserted).
        grid = json.loads((pathlib.Path(tmp) / "lpv.json").read_text())
        ds = waverider.lpv(model="rigid")
        assert list(ds["mach"].values) == grid["mach"] and list(ds["altitude"].values) == grid["altitude"]

        def text(v: "list[float]") -> str:
            return f"{v[0]:g}:{v[-1]:g}:{v[1] - v[0]:g}" if len(v) > 1 else f"{v[0]:g}:{v[0]:g}:1"

        m, h = grid["mach"], grid["altitude"]
        out["grid"] = f"mach {text(m)} x altitude {text(h)} ({len(m) * len(h)} points)"
    if a.json_out is not None:
        a.json_out.parent.mkdir(parents=True, exist_ok=True)
        a.json_out.write_text(json.dumps(out, indent=1) + "\n")
        print(f"wrote {a.json_out}")


if __name__ == "__main__":
    main()
