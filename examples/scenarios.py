"""Issue 11's tracking scenarios on the flexible plant, flown by `waverider simulate` (the native
loop), with PNG plots in the style of the paper's Figs. 5-9 and a Markdown report.

(a) At Ma 8 / 26 km, single-point flexible LQI: +30 m/s, +600 m and both, commanded at t = 1 s,
    shaped by the rate limits (2 m/s^2, 20 m/s), 150 s.
(b) Ma 7.5 / 25 km -> Ma 8.5 / 27 km, commanded at t = 1 s, 200 s: the gain-scheduled LQI
    (default grid) and the single-point LQI designed at the start.

The scenarios are not restated here: their flight condition, controller, command, shaping and
horizon come from `waverider scenario --json` (its `tracking` list), which prints
`sim::tracking::TrackingScenario::readme`, the definitions tests/tracking.rs flies. Usage:

    python examples/scenarios.py [--out DIR] [--only b] [--waverider PATH]

Writes DIR/scenario_*.csv, DIR/scenario_*.png and DIR/report.md.
"""
import argparse
import csv
import json
import os
import pathlib
import subprocess
import sys
import types
from collections.abc import Mapping
from typing import Any, Optional

import importlib.util

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _plots() -> types.ModuleType:
    """python/waverider/plots.py of this checkout (standard library, numpy and matplotlib only),
    loaded by path so that the script needs no installed package: its `tracking_panel` is the one
    tracking figure, also drawn by `waverider paper`."""
    spec = importlib.util.spec_from_file_location("waverider_plots", ROOT / "python" / "waverider" / "plots.py")
    assert spec is not None and spec.loader is not None  # a .py path always has a source loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def tracking_scenarios(exe: str) -> dict[str, dict[str, Any]]:
    """The README's tracking scenarios, as the library defines them (`waverider scenario --json`)."""
    out = subprocess.run([exe, "scenario", "--json"], capture_output=True, text=True, check=True)
    return {t["name"]: t for t in json.loads(out.stdout)["tracking"]}


def simulate(exe: str, out: pathlib.Path, sc: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, list[float]]]:
    """Fly one scenario of `tracking_scenarios` with `waverider simulate`."""
    name = sc["name"]
    csv_path = out / f"scenario_{name}.csv"
    # The arguments `waverider scenario --json` prints (the binary parses them back into the scenario).
    args = [exe] + sc["args"] + ["--csv", str(csv_path), "--json"]
    res = subprocess.run(args, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"{' '.join(args)} failed: {res.stderr.strip()}")
    summary = json.loads(res.stdout)
    summary["command_line"] = " ".join(["waverider"] + args[1:])
    return summary, load(csv_path)


def load(path: str | os.PathLike[str]) -> dict[str, list[float]]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def fmt(v: Optional[float | bool], digits: int = 3) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{v:.{digits}g}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/scenarios")
    ap.add_argument("--only", choices=["a", "b"], help="fly only scenario (a) or (b)")
    ap.add_argument("--waverider", default=str(ROOT / "target" / "release" / "waverider"))
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    exe = args.waverider
    results: list[tuple[str, str, dict[str, Any]]] = []
    plots = _plots()
    scenarios = tracking_scenarios(exe)
    # The figures and their runs are plots.TRACKING_FIGURES (the ones `waverider paper` draws):
    # scenario_a.png and scenario_b.png here.
    for _, title, names in plots.TRACKING_FIGURES:
        which = names[0][0][0]
        if args.only not in (None, which):
            continue
        runs: list[tuple[str, dict[str, list[float]]]] = []
        for name, label in names:
            s, d = simulate(exe, out, scenarios[name])
            results.append((name, scenarios[name]["controller"], s))
            runs.append((label, d))
        plots.tracking_panel(out / f"scenario_{which}.png", title, runs)
    lines = ["# Tracking scenarios (issue 11), flexible plant, native loop (h = 5 ms, Gauss-Seidel)", "",
             "| run | controller | verdict | v_error [m/s] | h_error [m] | settling v [s] | settling h [s] | "
             "overshoot v [%] | overshoot h [%] | peak v err [m/s] | peak h err [m] | peak alpha err [rad] | "
             "detachment margin [rad] | limit bound |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, ctrl, s in results:
        t = s["tracking"]
        lines.append(f"| {name} | {ctrl} | {s['verdict']} | {fmt(t['v_error'])} | {fmt(t['h_error'])} | "
                     f"{fmt(t['settling_time_v'])} | {fmt(t['settling_time_h'])} | {fmt(t['overshoot_v'])} | "
                     f"{fmt(t['overshoot_h'])} | {fmt(t['peak_v_error'])} | {fmt(t['peak_h_error'])} | "
                     f"{fmt(t['peak_alpha_error'])} | {fmt(t['detachment_margin'])} ({t['detachment_surface']}) | "
                     f"{fmt(t['limit_bound'])} |")
    lines += ["", "Commands:", ""] + [f"    {s['command_line']}" for _, _, s in results] + [""]
    lines += [f"![{p.stem}]({p.name})" for p in sorted(out.glob("scenario_*.png"))]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    (out / "scenarios.json").write_text(json.dumps({name: s for name, _, s in results}, indent=1))
    print("\n".join(lines[:len(results) + 4]))


if __name__ == "__main__":
    main()
