"""Bode magnitude, Bode phase and Nyquist plot of the loop-at-a-time loop transfers of
`waverider margins --plot FILE.png` (the data on stdin, from the CLI), continuous and sampled.

Usage (as the CLI runs it): python plot_margins.py FILE.png < data.json
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(path: str) -> None:
    data = json.load(sys.stdin)
    rep = data["report"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    names = ["continuous", f"sampled (h = {rep['step']} s)"]
    for k, (loop, style) in enumerate(zip(data["loops"], ["-", "--"])):
        w = np.asarray(loop["w"])
        for i, (inp, color) in enumerate(zip(["phi", "delta_e"], ["C0", "C3"])):
            L = np.asarray(loop["L"][i]["re"]) + 1j * np.asarray(loop["L"][i]["im"])
            label = f"L_{inp}, {names[k]}"
            ax[0].semilogx(w, 20 * np.log10(np.abs(L)), style, color=color, label=label)
            ax[1].semilogx(w, np.degrees(np.unwrap(np.angle(L))), style, color=color, label=label)
            ax[2].plot(L.real, L.imag, style, color=color, label=label)
    ax[0].axhline(0.0, color="k", lw=0.6)
    ax[0].set(xlabel="omega [rad/s]", ylabel="|L| [dB]", title="Bode magnitude (input broken, other closed)")
    ax[1].set(xlabel="omega [rad/s]", ylabel="arg L [deg]", title="Bode phase")
    th = np.linspace(0, 2 * np.pi, 200)
    ax[2].plot(np.cos(th), np.sin(th), "k:", lw=0.6)
    ax[2].plot([-1], [0], "k+", ms=12)
    ax[2].set(xlim=(-3, 1.5), ylim=(-2.5, 2.5), xlabel="Re L", ylabel="Im L", title="Nyquist (near -1)")
    ax[2].set_aspect("equal")
    ax[0].legend(fontsize=7)
    lines = []
    for name, m in [("continuous", rep["continuous"]), ("sampled", rep["sampled"])]:
        if not m["stable"]:
            lines.append(f"{name}: closed loop UNSTABLE, no margins")
            continue
        d = m["disk"]["alpha_max"]
        dm = m["delay_margin_both_s"]
        lines.append(
            f"{name}: disk alpha_max {d:.3f}, delay margin (both inputs) "
            + (f"{dm:.4f} s" if dm is not None else "none")
        )
    fig.suptitle(
        f"{rep['design']} {rep['controller']} on the {rep['plant']} plant, Ma {rep['mach']} / {rep['altitude']} m: "
        + "; ".join(lines),
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
