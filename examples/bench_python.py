"""Times the Python package's native calls (issue 14 targets): one `rhs` call (<= 2 us),
`rhs_batch` over 100 000 states (<= 60 ms on 2 cores), one `trim` (<= 0.3 ms), and for scale the
flexible `linearize` and `lqr`. Each figure is the median over --repeat rounds (default 15), with
the best round beside it; each round of the single calls averages over many calls. The batch
also reports its CPU time per state and its parallelism (CPU time / wall time) in the median
round: on a machine shared with other jobs the wall time alone says little. Its speed-up is the
median wall time of the same batch with the process pinned to one core (the batch then runs on one
thread: it takes one per core of the CPU affinity) over the median with every core.

usage: python examples/bench_python.py [--repeat N] [--json] [--json-out FILE]

--json-out FILE writes the figures, with the command, the time (UTC) and the load average, to
FILE (the README's figures are read from such files).
"""
import argparse
import datetime
import json
import os
import statistics
import sys
import time
from typing import Callable

import numpy as np

import waverider


def rounds(f: Callable[[], object], calls: int, repeat: int) -> "list[float]":
    """The mean time of one call, in seconds, in each of `repeat` rounds of `calls` calls."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            f()
        times.append((time.perf_counter() - t0) / calls)
    return times


def main(argv: "list[str] | None" = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=15, help="rounds per figure (default 15)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--json-out", default=None, metavar="FILE", help="also write the figures as JSON to FILE")
    a = ap.parse_args(argv)
    if a.repeat < 1:
        ap.error(f"--repeat must be >= 1, got {a.repeat}")
    veh = waverider.Vehicle()
    t = veh.trim(8.0, 26000.0)
    x, u = t.x, t.u
    rng = np.random.default_rng(0)
    n = 100_000
    scale = np.array([10, 1e-3, 1e-3, 10, 1e-3, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2])
    X = x + rng.normal(0.0, 1.0, (n, 11)) * scale
    U = u + rng.normal(0.0, 1e-3, (n, 2))
    cpu, wall = [], []
    for _ in range(a.repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        veh.rhs_batch(X, U)
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    k = sorted(range(a.repeat), key=lambda i: wall[i])[a.repeat // 2]
    # The same batch on one thread: the process pinned to one core for these rounds.
    cores = os.sched_getaffinity(0)
    one_core = []
    os.sched_setaffinity(0, {min(cores)})
    try:
        for _ in range(a.repeat):
            w0 = time.perf_counter()
            veh.rhs_batch(X, U)
            one_core.append(time.perf_counter() - w0)
    finally:
        os.sched_setaffinity(0, cores)
    timed = {
        "rhs_us": (1e6, rounds(lambda: veh.rhs(x, u), 20_000, a.repeat)),
        "rhs_batch_100k_ms": (1e3, wall),
        "trim_ms": (1e3, rounds(lambda: veh.trim(8.0, 26000.0), 50, a.repeat)),
        "linearize_us": (1e6, rounds(lambda: veh.linearize(x, u), 500, a.repeat)),
        "lqr_ms": (1e3, rounds(lambda: veh.lqr(8.0, 26000.0), 5, a.repeat)),
    }
    figures: "dict[str, float]" = {}
    for name, (unit, times) in timed.items():
        figures[name] = unit * statistics.median(times)
        figures[name + "_best"] = unit * min(times)
    figures["rhs_batch_cpu_per_state_us"] = 1e6 * cpu[k] / n
    figures["rhs_batch_parallelism"] = cpu[k] / wall[k]
    figures["rhs_batch_100k_one_core_ms"] = 1e3 * statistics.median(one_core)
    figures["rhs_batch_speedup"] = statistics.median(one_core) / statistics.median(wall)
    figures["cores"] = float(len(cores))
    if a.json_out:
        record = {"command": " ".join(["python", *sys.argv]), "utc": datetime.datetime.now(datetime.timezone.utc)
                  .strftime("%Y-%m-%dT%H:%M:%SZ"), "load_average": os.getloadavg()[0],
                  "version": waverider.__version__, "figures": figures}
        with open(a.json_out, "w") as f:
            json.dump(record, f, indent=1)
            f.write("\n")
    if a.json:
        print(json.dumps(figures))
        return
    print(f"waverider {waverider.__version__}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} "
          f"(median of {a.repeat} rounds, best in brackets)")
    rows = [
        ("rhs (one call, flexible)", "rhs_us", "us", "<= 2 us"),
        ("rhs_batch (100 000 states)", "rhs_batch_100k_ms", "ms", "<= 60 ms"),
        ("trim (flexible, Ma 8 / 26 km)", "trim_ms", "ms", "<= 0.3 ms"),
        ("linearize (central diff.)", "linearize_us", "us", ""),
        ("lqr (flexible design)", "lqr_ms", "ms", ""),
    ]
    for label, key, suffix, target in rows:
        line = f"  {label:30} {figures[key]:8.3f} {suffix}  ({figures[key + '_best']:.3f})"
        print(line + (f"   target {target}" if target else ""))
        if key == "rhs_batch_100k_ms":
            print(f"    median round: CPU time per state {figures['rhs_batch_cpu_per_state_us']:.3f} us, "
                  f"parallelism {figures['rhs_batch_parallelism']:.2f} (CPU time / wall time)")
            print(f"    on one core: {figures['rhs_batch_100k_one_core_ms']:.3f} ms (median), speed-up "
                  f"{figures['rhs_batch_speedup']:.2f} on {len(cores)} cores")


if __name__ == "__main__":
    main()
