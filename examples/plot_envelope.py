"""PNG maps of `waverider envelope --out DIR`: the trimmable region coloured by cause, and
contours of phi*, delta_e* and the short-period root over Mach x altitude.

Usage: python plot_envelope.py DIR   (reads DIR/envelope.json, writes DIR/envelope_*.png)
"""
import json
import os
import sys
from collections.abc import Callable, Mapping
from typing import Any, Optional

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402


def grid(env: Mapping[str, Any], value: Callable[[Mapping[str, Any]], Optional[float]]
         ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    m, h = env["mach"], env["altitude"]
    z = np.full((len(h), len(m)), np.nan)
    for k, p in enumerate(env["points"]):
        i, j = divmod(k, len(h))
        v = value(p)
        z[j, i] = np.nan if v is None else v
    return np.array(m), np.array(h) / 1000.0, z


def main(out: str) -> None:
    with open(os.path.join(out, "envelope.json")) as f:
        env = json.load(f)
    causes = ["trim"] + sorted({p["cause"] for p in env["points"] if p["cause"]})
    m, h, c = grid(env, lambda p: causes.index(p["cause"] or "trim"))
    colors = ["#4caf50", "#e53935", "#1e88e5", "#fb8c00", "#8e24aa", "#6d4c41", "#00acc1", "#9e9e9e"]
    fig, ax = plt.subplots(figsize=(7.5, 5))
    dm = (m[1] - m[0]) / 2 if len(m) > 1 else 0.1
    dh = (h[1] - h[0]) / 2 if len(h) > 1 else 0.1
    ax.imshow(c, origin="lower", aspect="auto", extent=(m[0] - dm, m[-1] + dm, h[0] - dh, h[-1] + dh),
              cmap=ListedColormap(colors[:len(causes)]), vmin=-0.5, vmax=len(causes) - 0.5, interpolation="nearest")
    for k, name in enumerate(causes):
        ax.plot([], [], "s", color=colors[k], label=name)
    for p in env["points"]:
        if p.get("note"):
            ax.plot(p["mach"], p["altitude"] / 1000.0, "kx")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel("Mach")
    ax.set_ylabel("altitude [km]")
    ax.set_title(f"Trimmable envelope ({env['model']} model) and the cause where trim fails", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "envelope_cause.png"), dpi=110)
    plt.close(fig)
    maps: "list[tuple[str, str, Callable[[Mapping[str, Any]], Optional[float]]]]" = [
        ("phi", "phi* [-]", lambda p: p["u"][0] if p["trim"] else None),
        ("delta_e", "delta_e* [rad]", lambda p: p["u"][1] if p["trim"] else None),
        ("short_period", "short-period root [1/s]", lambda p: p["short_period"] if p["trim"] else None),
        ("thrust_margin", "thrust margin (phi at choking onset - phi*) [-]",
         lambda p: p["thrust_margin"] if p["trim"] else None),
    ]
    if any("disk_alpha_max" in p for p in env["points"]):  # `waverider envelope --margins`
        maps += [
            ("disk_alpha_max", "disk margin alpha_max (scheduled LQI, 5 ms)",
             lambda p: p.get("disk_alpha_max")),
            ("delay_margin_delta_e_s", "delta_e delay margin [s] (scheduled LQI, 5 ms)",
             lambda p: p.get("delay_margin_delta_e_s")),
        ]
    for name, label, value in maps:
        m, h, z = grid(env, value)
        fig, ax = plt.subplots(figsize=(7.5, 5))
        if np.isfinite(z).sum() >= 4 and len(m) > 1 and len(h) > 1:
            cs = ax.contourf(m, h, z, levels=14)
            ax.contour(m, h, z, levels=14, colors="k", linewidths=0.4)
            fig.colorbar(cs, ax=ax, label=label)
        ax.set_xlabel("Mach")
        ax.set_ylabel("altitude [km]")
        ax.set_title(f"{label}, {env['model']} model (blank: no trim within the limits)", fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"envelope_{name}.png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
