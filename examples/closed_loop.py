"""The demo: waverider's FMUs in three closed loops driven by fmpy (Gauss-Seidel master,
controller stepped first, h = 5 ms, 30 s, Ma 8 / 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad):

  1. rigid plant (modes = 0)  + LqrRigid    -> converges
  2. flexible plant           + LqrRigid    -> the plant returns fmi2Discard at ~0.32 s
                                               (the elevator's windward shock detaches)
  3. flexible plant           + LqrFlexible -> converges

Writes out/loop_*.csv, PNG plots like the paper's Figs. 5-9 and out/summary.txt, and prints
the summary. Run after `make fmus` (or `make demo`).
"""
import argparse
import os
import time

import numpy as np

from waverider import fmu as fmu_loop
from waverider import plots as plot_figures

CASES = [
    ("rigid_rigid", "rigid plant + LqrRigid", "LqrRigid", 0),
    ("flexible_rigid", "flexible plant + LqrRigid", "LqrRigid", 3),
    ("flexible_flexible", "flexible plant + LqrFlexible", "LqrFlexible", 3),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out", help="output directory (default out)")
    ap.add_argument("--step", type=float, default=0.005, help="communication step in s (default 0.005)")
    ap.add_argument("--duration", type=float, default=30.0, help="horizon in s (default 30)")
    a = ap.parse_args(argv)
    if not (a.step > 0 and a.duration > 0 and a.duration / a.step <= 1e7):
        ap.error(f"--step {a.step} and --duration {a.duration} must be > 0 with at most 1e7 steps")
    for name in ("HypersonicVehicle", "LqrRigid", "LqrFlexible"):
        if not (fmu_loop.DIST / f"{name}.fmu").exists():
            ap.error(f"{fmu_loop.DIST / (name + '.fmu')} is missing: run `make fmus` first")
    os.makedirs(a.out, exist_ok=True)
    lines = [f"waverider closed loops through the FMUs (fmpy, Gauss-Seidel, h = {a.step} s, {a.duration} s, "
             "Ma 8 / 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad)", ""]
    header = "time," + ",".join(fmu_loop.STATES + fmu_loop.INPUTS)
    for tag, label, ctrl, modes in CASES:
        t0 = time.perf_counter()
        r = fmu_loop.closed_loop(ctrl, plant_modes=modes, step=a.step, duration=a.duration)
        wall = time.perf_counter() - t0
        csv = os.path.join(a.out, f"loop_{tag}.csv")
        np.savetxt(csv, r["rows"], delimiter=",", header=header, comments="", fmt="%.17g")
        with open(os.path.join(a.out, f"loop_{tag}_trim.csv"), "w") as f:
            f.write(",".join(fmu_loop.STATES) + "\n" + ",".join(repr(float(v)) for v in r["x_trim"]) + "\n")
        n = 5 if modes == 0 else 11
        j = fmu_loop.judge(r["rows"][:, 0], r["rows"][:, 1:1 + n], r["x_trim"], a.duration, discard=r["discard"])
        v = j["verdict"]
        if r["discard"]:
            detail = f"plant fmi2Discard in the step from t = {r['discard']['time']:.3f} s: {r['discard']['message']}"
        else:
            detail = f"e({a.duration:g} s) = {j['e_final']:.4f}"
        lines.append(f"{label:32s} {v:10s} {detail}  [{len(r['rows'])} rows, {wall:.2f} s wall, {csv}]")
    plot_figures.main(a.out)
    lines.append("")
    lines.append("plots: " + ", ".join(os.path.join(a.out, f) for f in sorted(os.listdir(a.out)) if f.endswith(".png")))
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(a.out, "summary.txt"), "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
