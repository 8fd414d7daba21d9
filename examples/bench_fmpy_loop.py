"""Times the fmpy-driven Gauss-Seidel closed loop (flexible plant + LqrFlexible, h = 5 ms, 30 s)
and the share of its wall time spent inside the FMUs' functions (issue 6).

Each FMU call is wrapped with a perf_counter pair; the share is the summed time inside the
wrapped calls over the loop's wall time (the wrappers add about 0.2 us a call, included in the
"inside" share). Medians of --repeat runs (default 5).

usage: python examples/bench_fmpy_loop.py [--repeat N] [--json-out FILE]

--json-out FILE writes the figures, with the command, the time (UTC) and the load average, to
FILE, as examples/bench_python.py does (`make bench` writes benches/results/bench_fmpy_loop-<UTC>.json,
which tools/bench_report.py collects into the performance chapter).
"""
import argparse
import datetime
import json
import os
import pathlib
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from waverider import fmu as fmu_loop


def timed(obj: Any, names: Sequence[str], acc: list[float]) -> None:
    """Replaces each method `names` of `obj` by a wrapper adding its time to acc[0]."""
    for n in names:
        f = getattr(obj, n)

        def wrap(*a: Any, _f: Callable[..., Any] = f, **k: Any) -> Any:
            t = time.perf_counter()
            try:
                return _f(*a, **k)
            finally:
                acc[0] += time.perf_counter() - t
        setattr(obj, n, wrap)


def once() -> tuple[float, float, float]:
    plant = fmu_loop.Fmu("HypersonicVehicle", instance_name="plant", start_values=fmu_loop.nominal_start_values())
    ctrl = fmu_loop.Fmu("LqrFlexible", instance_name="controller")
    acc = [0.0]
    for s in (plant.slave, ctrl.slave):
        timed(s, ["setReal", "getReal", "doStep"], acc)
    t = time.perf_counter()
    r = fmu_loop.run(plant, ctrl, fmu_loop.scenario()["step"], fmu_loop.scenario()["duration"])
    wall = time.perf_counter() - t
    plant.close()
    ctrl.close()
    assert r["discard"] is None and len(r["rows"]) == 6001
    t = time.perf_counter()
    fmu_loop.verdict(r)  # the library's rule, native (waverider._native._judge)
    judge = time.perf_counter() - t
    return wall, acc[0], judge


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json-out", type=pathlib.Path, default=None, metavar="FILE",
                    help="also write the figures as JSON to FILE")
    a = ap.parse_args()
    if a.repeat < 1:
        ap.error("--repeat must be >= 1")
    runs = [once() for _ in range(a.repeat)]
    wall = statistics.median(r[0] for r in runs)
    inside = statistics.median(r[1] for r in runs)
    judge = statistics.median(r[2] for r in runs)
    print(f"fmpy Gauss-Seidel loop, flexible plant + LqrFlexible, 6000 steps of 5 ms: median {wall * 1e3:.0f} ms wall, "
          f"{inside * 1e3:.0f} ms ({100 * inside / wall:.0f} %) inside the FMUs' functions ({a.repeat} runs); "
          f"its verdict (native): {judge * 1e3:.2f} ms")
    if a.json_out is not None:
        figures = {"loop_wall_ms": wall * 1e3, "inside_fmus_ms": inside * 1e3, "inside_fmus_share": inside / wall,
                   "verdict_ms": judge * 1e3, "runs": float(a.repeat), "steps": 6000.0}
        record = {"command": " ".join(["python", *sys.argv]),
                  "utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
                  "load_average": os.getloadavg()[0], "figures": figures}
        a.json_out.parent.mkdir(parents=True, exist_ok=True)
        a.json_out.write_text(json.dumps(record, indent=1) + "\n")
        print(f"wrote {a.json_out}")


if __name__ == "__main__":
    main()
