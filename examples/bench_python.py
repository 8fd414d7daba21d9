"""Times the Python package's native calls (issue 14 targets): one `rhs` call (<= 2 us),
`rhs_batch` over 100 000 states (<= 60 ms on 2 cores), one `trim` (<= 0.3 ms), and for scale the
flexible `linearize` and `lqr`. Best of --repeat rounds of each (default 7); each round of the
single calls averages over many calls.

usage: python examples/bench_python.py [--repeat N] [--json]
"""
import argparse
import json
import os
import time
from typing import Callable

import numpy as np

import waverider


def best(f: Callable[[], object], calls: int, repeat: int) -> float:
    """Best over `repeat` rounds of the mean time of one call, in seconds."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            f()
        times.append((time.perf_counter() - t0) / calls)
    return min(times)


def main(argv: "list[str] | None" = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=7, help="rounds per figure (default 7)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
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
    # The batch's CPU time (all threads) per state and its parallelism (CPU time / wall time):
    # on a machine shared with other jobs the wall time alone says little.
    cpu, wall = [], []
    for _ in range(a.repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        veh.rhs_batch(X, U)
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    k = min(range(a.repeat), key=lambda i: wall[i])
    figures = {
        "rhs_batch_cpu_per_state_us": 1e6 * cpu[k] / n,
        "rhs_batch_parallelism": cpu[k] / wall[k],
        "rhs_us": 1e6 * best(lambda: veh.rhs(x, u), 20_000, a.repeat),
        "rhs_batch_100k_ms": 1e3 * best(lambda: veh.rhs_batch(X, U), 1, a.repeat),
        "trim_ms": 1e3 * best(lambda: veh.trim(8.0, 26000.0), 50, a.repeat),
        "linearize_us": 1e6 * best(lambda: veh.linearize(x, u), 500, a.repeat),
        "lqr_ms": 1e3 * best(lambda: veh.lqr(8.0, 26000.0), 5, a.repeat),
        "cores": float(os.cpu_count() or 1),
    }
    if a.json:
        print(json.dumps(figures))
        return
    print(f"waverider {waverider.__version__}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} "
          f"(best of {a.repeat} rounds)")
    print(f"  rhs (one call, flexible)       {figures['rhs_us']:8.3f} us   (target <= 2 us)")
    print(f"  rhs_batch (100 000 states)     {figures['rhs_batch_100k_ms']:8.2f} ms   (target <= 60 ms)")
    print(f"    its CPU time per state {figures['rhs_batch_cpu_per_state_us']:.3f} us, "
          f"parallelism {figures['rhs_batch_parallelism']:.2f} (CPU time / wall time of the fastest round)")
    print(f"  trim (flexible, Ma 8 / 26 km)  {figures['trim_ms']:8.3f} ms   (target <= 0.3 ms)")
    print(f"  linearize (central diff.)      {figures['linearize_us']:8.1f} us")
    print(f"  lqr (flexible design)          {figures['lqr_ms']:8.2f} ms")


if __name__ == "__main__":
    main()
