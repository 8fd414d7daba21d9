"""The demo: waverider's FMUs in three closed loops driven by fmpy (Gauss-Seidel master,
controller stepped first, h = 5 ms, 30 s, Ma 8 / 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad):

  1. rigid plant (modes = 0)  + LqrRigid    -> converges
  2. flexible plant           + LqrRigid    -> the plant returns fmi2Discard at ~0.32 s
                                               (the elevator's windward shock detaches)
  3. flexible plant           + LqrFlexible -> converges

Then scenario (b) of issue 11 through the FMUs (issue 12, item 4): Command -> LqiScheduled <->
HypersonicVehicle, Ma 7.5 / 25 km -> Ma 8.5 / 27 km from t = 1 s, 200 s, Gauss-Seidel
(`waverider.fmu.climb_loop`, the parameters of dist/ssp/climb-lqi-scheduled.ssp), and the same loop
with LqrFlexible (designed at the start condition) swapped in for LqiScheduled: the regulator has no
reference inputs, so it holds the Ma 7.5 / 25 km trim it was designed at and the command is not
flown.

Writes out/loop_*.csv, PNG plots like the paper's Figs. 5-9, out/climb_*.csv, out/climb.png and
out/summary.txt, and prints the summary. Run after `make fmus` (or `make demo`).
"""
import argparse
import os
import time
from collections.abc import Sequence
from typing import Optional

import numpy as np

from waverider import fmu as fmu_loop
from waverider import plots as plot_figures

CASES = [
    ("rigid_rigid", "rigid plant + LqrRigid", "LqrRigid", 0),
    ("flexible_rigid", "flexible plant + LqrRigid", "LqrRigid", 3),
    ("flexible_flexible", "flexible plant + LqrFlexible", "LqrFlexible", 3),
]


def main(argv: Optional[Sequence[str]] = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out", help="output directory (default out)")
    ap.add_argument("--step", type=float, default=0.005, help="communication step in s (default 0.005)")
    ap.add_argument("--duration", type=float, default=30.0, help="horizon in s (default 30)")
    ap.add_argument("--no-climb", action="store_true", help="skip scenario (b) through the FMUs")
    a = ap.parse_args(argv)
    if not (a.step > 0 and a.duration > 0 and a.duration / a.step <= 1e7):
        ap.error(f"--step {a.step} and --duration {a.duration} must be > 0 with at most 1e7 steps")
    for name in ("HypersonicVehicle", "LqrRigid", "LqrFlexible", "LqiScheduled", "Command"):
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
    if not a.no_climb:
        lines += [""] + climb(a.out, a.step)
    lines.append("")
    lines.append("plots: " + ", ".join(os.path.join(a.out, f) for f in sorted(os.listdir(a.out)) if f.endswith(".png")))
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(a.out, "summary.txt"), "w") as f:
        f.write(text + "\n")


def climb(out: str, step: float) -> list[str]:
    """Scenario (b) with LqiScheduled and with LqrFlexible in its place; CSVs, a plot, summary lines."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sc = fmu_loop.climb_scenario()
    target = (sc["command"]["v_1"], sc["command"]["h_1"])
    lines = [f"scenario (b) through the FMUs (fmpy, Gauss-Seidel, h = {step} s, {sc['duration']:g} s): "
             f"Ma 7.5 / 25 km -> v = {target[0]:.2f} m/s, h = {target[1]:.0f} m from t = 1 s"]
    header = "time," + ",".join(fmu_loop.STATES + fmu_loop.INPUTS + fmu_loop.REFS)
    fig, axes = plt.subplots(4, 1, figsize=(7, 7), sharex=True)
    for ctrl in ("LqiScheduled", "LqrFlexible"):
        t0 = time.perf_counter()
        r = fmu_loop.climb_loop(ctrl, step=step)
        wall = time.perf_counter() - t0
        rows = r["rows"]
        csv = os.path.join(out, f"climb_{ctrl}.csv")
        np.savetxt(csv, rows, delimiter=",", header=header, comments="", fmt="%.17g")
        end = rows[-1]
        ev, eh = end[1] - target[0], end[4] - target[1]
        peak_a = np.max(np.abs(rows[:, 2] - r["x_trim"][1]))
        what = "discard at t = %.3f s" % r["discard"]["time"] if r["discard"] else "no discard"
        lines.append(f"  {ctrl:13s} end: v - v_target = {ev:+.3f} m/s, h - h_target = {eh:+.2f} m; "
                     f"peak |alpha - alpha0| = {peak_a:.4f} rad; {what}  [{wall:.1f} s wall, {csv}]")
        for ax, k, label in zip(axes, [1, 4, 12, 13], ["v [m/s]", "h [m]", "phi [-]", "delta_e [rad]"]):
            ax.plot(rows[:, 0], rows[:, k], lw=1, label=ctrl)
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3)
    axes[0].plot(rows[:, 0], rows[:, 14], "k--", lw=0.8, label="reference (Command)")
    axes[1].plot(rows[:, 0], rows[:, 15], "k--", lw=0.8)
    axes[0].legend(fontsize=7)
    axes[0].set_title("scenario (b) through the FMUs: LqiScheduled vs LqrFlexible swapped in", fontsize=9)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "climb.png"), dpi=100)
    plt.close(fig)
    lines.append("  LqrFlexible has no v_ref/h_ref inputs: it regulates to the trim it was designed at "
                 "(Ma 7.5 / 25 km) and the command is not flown.")
    return lines


if __name__ == "__main__":
    main()
