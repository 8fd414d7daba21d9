"""Figs. 5-9 of the seed paper from the closed-loop CSVs that `waverider paper` (or
examples/closed_loop.py) writes: loop_<plant>_<controller>.csv with the header
time,v,alpha,q,h,theta,eta1,eta1_dot,eta2,eta2_dot,eta3,eta3_dot,phi,delta_e.

Usage: python plot_figures.py DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RIGID = ["v", "alpha", "q", "h", "theta"]
MODAL = ["eta1", "eta1_dot", "eta2", "eta2_dot", "eta3", "eta3_dot"]
UNITS = {"v": "m/s", "alpha": "rad", "q": "rad/s", "h": "m", "theta": "rad", "phi": "-", "delta_e": "rad",
         "eta1": "-", "eta2": "-", "eta3": "-", "eta1_dot": "1/s", "eta2_dot": "1/s", "eta3_dot": "1/s"}


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def load_trim(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
        vals = [float(v) for v in f.readline().strip().split(",")]
    return dict(zip(names, vals))


def panel(fig_path, title, names, runs):
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 1.7 * len(names) + 0.6), sharex=True)
    if len(names) == 1:
        axes = [axes]
    for ax, name in zip(axes, names):
        for label, data, trim in runs:
            ref = trim.get(name, 0.0) if name in trim else 0.0
            ax.plot(data["time"], [v - ref for v in data[name]], label=label, lw=1.0)
        delta = "" if name in ("phi", "delta_e") else "Δ"
        ax.set_ylabel(f"{delta}{name} [{UNITS[name]}]")
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(fig_path, dpi=110)
    plt.close(fig)


def main(out):
    def run(tag, label):
        return (label, load(os.path.join(out, f"loop_{tag}.csv")), load_trim(os.path.join(out, f"loop_{tag}_trim.csv")))

    rr = run("rigid_rigid", "rigid plant + rigid LQR")
    fr = run("flexible_rigid", "flexible plant + rigid LQR")
    ff = run("flexible_flexible", "flexible plant + flexible LQR")
    panel(os.path.join(out, "fig5_rigid_states.png"), "Fig. 5: rigid model, rigid LQR (deviation from trim)", RIGID, [rr])
    panel(os.path.join(out, "fig6_rigid_inputs.png"), "Fig. 6: rigid model, rigid LQR: inputs", ["phi", "delta_e"], [rr])
    panel(os.path.join(out, "fig7_flexible_rigid_states.png"), "Fig. 7: flexible model, rigid-body states", RIGID, [fr, ff])
    panel(os.path.join(out, "fig8_flexible_modal_states.png"), "Fig. 8: flexible model, modal states", MODAL, [fr, ff])
    panel(os.path.join(out, "fig9_flexible_inputs.png"), "Fig. 9: flexible model, inputs", ["phi", "delta_e"], [fr, ff])
    print("figures written to", out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_figures.py DIR")
    main(sys.argv[1])
