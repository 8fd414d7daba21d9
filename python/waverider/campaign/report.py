"""The campaign's summary: the table of verdict fractions per controller with 95 % Wilson
intervals (:func:`summary`) and the plot (:func:`plots`, waverider.plots.campaign)."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence

import numpy as np
import numpy.typing as npt

from waverider import fmu as fmu_loop
from waverider import plots as _plots

from ._types import Campaign
from .spec import CONTROLLERS

if TYPE_CHECKING:
    import pandas

VERDICTS = ["converged", "diverged", "bounded", "no trim", "error", "timeout"]
Z95 = 1.959963984540054  # the 97.5 % quantile of the standard normal


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (lo, hi) of a binomial proportion k/n."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z / den * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, mid - half), min(1.0, mid + half))


def summary(df: pandas.DataFrame, campaign: Campaign) -> str:
    """The table of verdict fractions per controller with 95 % Wilson intervals (a string)."""
    present = [v for v in VERDICTS if (df["verdict"] == v).any()]
    cols = present + (["tracked"] if campaign["scenario"] == "track" else [])
    head = f"{'controller':14s} {'runs':>6s}  " + "  ".join(f"{c:>22s}" for c in cols)
    lines = [head]
    sc = fmu_loop.scenario().get("track", {})
    for name in campaign["controllers"]:
        d = df[df["controller"] == name]
        n = len(d)
        cells = []
        for c in cols:
            if c == "tracked":
                k = int(((d["v_error"] <= sc["steady_v"]) & (d["h_error"] <= sc["steady_h"])).sum())
            else:
                k = int((d["verdict"] == c).sum())
            lo, hi = wilson(k, n)
            cells.append(f"{k / n if n else float('nan'):5.3f} [{lo:5.3f}, {hi:5.3f}]".rjust(22))
        lines.append(f"{name:14s} {n:6d}  " + "  ".join(cells))
    note = ("fraction of runs per verdict, [95 % Wilson interval]"
            + ("; tracked: |v - v_ref| <= %g m/s and |h - h_ref| <= %g m at the end (scenario (a)'s steady state)"
               % (sc["steady_v"], sc["steady_h"]) if campaign["scenario"] == "track" else ""))
    return "\n".join(lines + [note])


def plots(rows: Sequence[Mapping[str, Any]], out: str, controllers: Optional[Sequence[str]] = None, param: str = "x_cg",
          bins: Optional[Any] = None) -> str:
    """The campaign's PNG (waverider.plots.campaign): fraction converged and peak |alpha - alpha*|
    against a sampled parameter (x_cg by default), per controller. Returns the path."""
    return _plots.campaign(rows, out, controllers or CONTROLLERS, param=param, bins=bins)


def _plot_axis(campaign: Campaign, df: pandas.DataFrame) -> tuple[Optional[str], Optional[npt.NDArray[np.float64]]]:
    """The parameter the plot is drawn against: x_cg if sampled, else the first varying one."""
    varying = [k for k, d in campaign["parameters"].items() if d["dist"] != "fixed"]
    if not varying:
        return None, None
    p = "x_cg" if "x_cg" in varying else varying[0]
    d = campaign["parameters"][p]
    lo, hi = (d["low"], d["high"]) if "low" in d else (float(df[p].min()), float(df[p].max()))
    return p, np.linspace(lo, hi, 6)
