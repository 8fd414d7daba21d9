"""Runs the SSP closed loop (dist/ssp/closed-loop-lqr-flexible.ssp, or --ssp FILE) in libcosim
(Open Simulation Platform) with 5 ms steps for 30 s, writes out/libcosim_<name>.csv and a plot,
and prints the outcome. libcosim's first plant step uses the controller's initialization
output u*; from then on the scheme is Jacobi (see tests/python/test_cosim.py).

usage: python examples/cosim_ssp.py [--ssp FILE] [--duration S] [--out DIR]
"""
import argparse
import os
import sys
from collections.abc import Sequence
from typing import Optional

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
STATES = ["v", "alpha", "q", "h", "theta", "eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"]


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ssp", default=os.path.join(HERE, "..", "dist", "ssp", "closed-loop-lqr-flexible.ssp"))
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--out", default="out")
    a = ap.parse_args(argv)
    if not os.path.exists(a.ssp):
        ap.error(f"{a.ssp} is missing: run `make fmus` first")
    if not (a.duration > 0.005):
        ap.error(f"--duration must be > 0.005 s, got {a.duration}")
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.WARNING)
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    ex = CosimExecution.from_ssp_file(os.path.abspath(a.ssp), step_size=5_000_000)
    plant = ex.slave_index_from_instance_name("plant")
    ctrl = ex.slave_index_from_instance_name("controller")
    obs = CosimObserver.create_time_series(buffer_size=int(a.duration / 0.005) + 10)
    ex.add_observer(obs)
    for vr in range(11):
        obs.start_time_series(plant, vr, CosimVariableType.REAL)
    for vr in (20, 21):
        obs.start_time_series(ctrl, vr, CosimVariableType.REAL)
    ok = ex.simulate_until(int(round(a.duration * 1e9)))
    end = ex.status().current_time * 1e-9
    n = int(round(end / 0.005))
    cols = []
    t = None
    for idx, vr in [(plant, v) for v in range(11)] + [(ctrl, 20), (ctrl, 21)]:
        times, _steps, values = obs.time_series_real_samples(idx, vr, from_step=1, sample_count=n)
        cols.append(values)
        t = np.array(times) * 1e-9
    data = np.column_stack([t] + [np.array(c) for c in cols])
    os.makedirs(a.out, exist_ok=True)
    name = os.path.splitext(os.path.basename(a.ssp))[0]
    csv = os.path.join(a.out, f"libcosim_{name}.csv")
    np.savetxt(csv, data, delimiter=",", header="time," + ",".join(STATES + ["phi", "delta_e"]), comments="", fmt="%.17g")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
    for ax, (k, label) in zip(axes, [(2, "alpha [rad]"), (6, "eta1 [-]"), (13, "delta_e [rad]")]):
        ax.plot(data[:, 0], data[:, k], lw=1)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"libcosim: {name}")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    png = os.path.join(a.out, f"libcosim_{name}.png")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    outcome = "completed" if ok else f"stopped at t = {end:.3f} s (a slave failed its step: the plant's fmi2Discard)"
    print(f"libcosim {name}: {outcome}; alpha(end) = {data[-1, 2]:.6f} rad\n  csv:  {csv}\n  plot: {png}")
    # A run that stopped early fails the caller (make demo), after writing what it has.
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
