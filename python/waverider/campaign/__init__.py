"""Monte Carlo campaign of waverider closed loops on Dask, with results that survive faults.

**What is flown.** A campaign specification (``--spec FILE.toml``; default
``examples/campaigns/default.toml``, today's campaign) gives the distributions of the uncertain
plant parameters, the scenario, the controllers, the horizon, the step and the seed::

    seed = 1
    scenario = "regulate"                  # or "track"
    controllers = ["LqrRigid", "LqrFlexible"]
    duration = 30.0                        # s; default: the scenario's (library)
    step = 0.005                           # s; default: the library's
    [parameters]
    m     = { dist = "normal", mean = 2000.0, sd = 60.0 }
    x_cg  = { dist = "uniform", low = -17.3, high = -16.3 }
    I_yy  = { dist = "truncated_normal", mean = 5e5, sd = 2.5e4, low = 4e5, high = 6e5 }
    dv0   = { dist = "fixed", value = 10.0 }   # or simply: dv0 = 10.0

Any plant parameter of MODEL.md §11 (its names: ``waverider.Vehicle().params``) and the plant
FMU's start values ``mach0``, ``h0`` and ``dv0`` .. ``dtheta0`` can be given; the others keep the
library's nominal values (for ``regulate`` the nominal scenario of ``waverider scenario --json``,
for ``track`` its scenario (a)). ``--seed``, ``--controllers``, ``--scenario`` and
``--duration`` override the spec. A bad spec (an unknown key or parameter, an impossible
distribution, a value outside the parameter's range, which is the library's: the plant FMU's
fmi2SetReal check and, per sample, ``waverider.Vehicle``) is refused before any run with one
message naming the key.

**Sampling.** ``numpy.random.default_rng(seed)`` draws, for each parameter in the order of the
spec, one vector of ``--runs`` values (a fixed value draws nothing; a truncated normal is the
inverse CDF of one uniform draw). Sample id i is element i of every vector: the samples are a
function of (spec, seed, runs) alone, so a resumed campaign, which must have the same three (the
results directory records them), flies exactly the samples of an uninterrupted one.

**Scenarios.** ``regulate``: each controller (designed at the nominal Ma 8 / 26 km model; it does
not know the sample) flies the sampled plant from its own trim plus dv0 / dalpha0 (default +10 m/s,
+0.01 rad), Gauss-Seidel (``waverider.fmu.run``). ``track``: issue 11's scenario (a) from
``waverider scenario --json`` (``track.a``): the plant starts at its trim, the ``Command`` FMU
steps the targets to +30 m/s and +600 m at t = 1 s (absolute targets, shaped by the library's
rate limits), and a tracking controller (``LqiScheduled``) follows ``v_ref``, ``h_ref``; a
regulator ignores them and keeps its design trim. Track runs also record ``v_error`` and
``h_error`` (final |v - v_ref|, |h - h_ref|); the summary gives the fraction within the
steady-state thresholds of (a) (``track.steady_v``, ``steady_h``). Their ``verdict`` is that of
``waverider simulate --command``: the rule with the ``trim`` reference applied to x(t) - x_r(t),
x_r(t) the library's reference path (the plant's trim at v_ref, h_ref of each row,
``Vehicle._reference_path``), so ``converged`` means at the commanded condition at the horizon
and ``e_final`` is the distance from the trim at the final command (a regulator that ignores the
command is therefore not ``converged``); if the sampled plant has no trim along the reference the
run keeps the settle verdict below, with the reason.

**Verdicts.** The library's rule with the ``settle`` reference (one definition in
src/sim/scenario.rs, reached natively through ``waverider.fmu.judge``): ``diverged`` at |alpha - alpha*| > 0.2 rad or |q| > 2 rad/s (alpha* the
plant's initial trim) or at the plant's fmi2Discard; ``converged`` when the loop has settled
(the motion within the last 5 s window is smaller than within the 5 s before, and the motion
still to come, extrapolated geometrically, is at most 0.1 of the per-state scale); otherwise
``bounded``. e_final is the distance of the end state from the plant's trim. A sample whose plant
has no trim is ``no trim``; a run that fails inside the FMU is ``error`` and one that gives no
result within ``--run-timeout`` seconds is ``timeout``, each with its message in ``reason``.

**Results.** ``DIR/results.parquet`` is a Parquet dataset directory (``pandas.read_parquet``
reads it): one file per batch of completed runs, each written to a hidden temporary name,
fsync'ed, renamed into place and the directory fsync'ed; a run counts as done (progress bar,
``--resume``) only once its batch is on disk, so a crash loses at most the runs not yet written
and never leaves a partial row. Columns: ``sample``, ``controller``, the spec's parameters,
``verdict``, ``diverged_at``, ``reason``, ``peak_alpha_error``, ``e_final`` (+ ``v_error``,
``h_error`` for ``track``); the key is (sample, controller). ``DIR/campaign.json`` records the
campaign (spec, seed, runs), ``DIR/monte_carlo.csv`` is the sorted export (campaigns of at most
10 000 runs) and ``DIR/monte_carlo.png`` the plot. ``--resume`` reads what is there and runs
only the missing (sample, controller) pairs; without it an existing campaign is refused.

**Faults.** Each Dask worker runs the flights in one child process of its own (started on the
first run, FMUs loaded once there, fmi2Reset between runs), so a run that crashes the process or
hangs in native code costs only that run: the worker kills and replaces the child and records
``error`` / ``timeout`` (the ``--run-timeout`` clock starts once the child has started and loaded
its FMUs). A lost worker costs its running task, which Dask reschedules. A task that fails as a
whole (Dask's KilledWorker, a lost connection, a child that cannot start) is never saved as a
result: the client submits it again up to twice, then leaves its runs missing and exits with
status 3, so that ``--resume`` flies them. A lost client costs the runs not yet written
(``--resume``). A child process never outlives its worker: it asks Linux for SIGKILL when the
worker's thread that started it ends (``PR_SET_PDEATHSIG``, also when the worker is killed in
the middle of a run), so a killed cluster leaves no flight running. A ``regulate`` run keeps
only the rows its verdict reads (the rule's two windows at the horizon, the last row and the
one of the largest |alpha - alpha*|: ``waverider.fmu.run``'s ``keep_from``), so its memory does
not grow with the horizon; a ``track`` run keeps its rows (its verdict reads x(t) - x_r(t) at
every one).

Test-only hooks (environment of the client; forwarded to the workers with the tasks):
``WAVERIDER_CAMPAIGN_FAULT="KIND:SAMPLE:CONTROLLER[,...]"`` with KIND ``hang`` (the run
sleeps in the child process, as a hung native call would), ``crash`` (a segmentation fault in the
child process), ``error`` (the plant FMU is given an input it rejects, a real fmi2Error),
``delay`` (0.5 s of sleep before the run, which then flies as usual) or ``task`` (the Dask task of
that sample raises in the worker, a failure of the cluster, not of a run); and
``WAVERIDER_CAMPAIGN_TRACE=FILE``: every run started is appended to FILE as one line
``session sample controller``. ``WAVERIDER_CAMPAIGN_BATCH_SECONDS`` (default 2) is the longest a
completed run waits in the client before its batch is written.

Dask: a LocalCluster with one single-threaded worker per core by default (--workers N), or an
existing cluster with --scheduler ADDRESS. A progress bar on stderr (tqdm: runs done of total,
runs/s, ETA; --quiet turns it off); at the end a table of the verdict fractions per controller
with 95 % Wilson intervals, and the throughput. examples/monte_carlo.py is a thin wrapper.

usage: python -m waverider.campaign [--spec FILE] [--runs N] [--workers K | --scheduler ADDR] [--seed S]
       [--controllers A,B] [--scenario regulate|track] [--duration S] [--out DIR] [--resume] [--run-timeout S] [--quiet]
"""
from __future__ import annotations

import argparse
import csv
import functools
import json
import math
import os
import pathlib
import pickle
import select
import struct
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from typing import IO, TYPE_CHECKING, Any, Iterable, Iterator, Literal, Mapping, Optional, Sequence, TypedDict, cast

import numpy as np
import numpy.typing as npt

from waverider import fmu as fmu_loop
from waverider import plots as _plots

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python < 3.11
    import tomli as tomllib

if TYPE_CHECKING:
    import pandas
    import pyarrow

from ._types import Arrays, Campaign, CampaignKey, Distribution, Row, RunConfig, Sample
from .spec import (CONTROLLERS, DEFAULT_SPEC, DISTRIBUTIONS, KNOWN_CONTROLLERS, SCENARIOS, SPEC_KEYS, START_PARAMS,
                   SpecError, check_ranges, load_spec, model_parameter_names, parse_controllers, parse_distribution,
                   parse_spec, resolve, scenario_defaults)
from .sampling import draw, draw_arrays, sample
from .worker import (PARENT_ENV, ChildStartError, Reply, failed_row, fly, run_sample, serve, _Child as _Child,
                     _fmu as _fmu, _no_trim as _no_trim, _watch_parent as _watch_parent)
from .store import (CSV_LIMIT, MANIFEST, RESULTS, ResultStore, ResultsError, columns, export_csv, _fsync_dir,
                    lock_campaign, write_atomic)
from .report import VERDICTS, Z95, _plot_axis, plots, summary, wilson

__all__ = ["CONTROLLERS", "KNOWN_CONTROLLERS", "SCENARIOS", "START_PARAMS", "DISTRIBUTIONS", "VERDICTS", "SPEC_KEYS",
           "DEFAULT_SPEC", "RESULTS", "MANIFEST", "CSV_LIMIT", "RESUBMITS", "Z95", "Distribution", "Sample", "Row",
           "Arrays", "CampaignKey", "Campaign", "RunConfig", "Reply", "SpecError", "model_parameter_names",
           "parse_distribution", "parse_spec", "parse_controllers", "load_spec", "scenario_defaults", "resolve",
           "check_ranges", "draw_arrays", "sample", "draw", "fly", "PARENT_ENV", "serve", "ChildStartError",
           "run_sample", "failed_row", "columns", "ResultsError", "lock_campaign", "ResultStore", "write_atomic",
           "export_csv", "wilson", "summary", "plots", "main"]

#: How often the client submits a sample's task again after the task itself failed (not a run).
RESUBMITS = 2

# --------------------------------------------------------------------------------------------
# The client


#: The keys of DIR/campaign.json, in its order.
_MANIFEST_KEYS: tuple[CampaignKey, ...] = ("runs", "seed", "scenario", "controllers", "duration", "step", "parameters")


def _manifest_view(c: Campaign) -> dict[str, Any]:
    return {k: c[k] for k in _MANIFEST_KEYS}


def _ordered(v: Any) -> Any:
    """v with every table as its list of (key, value) pairs: the order of [parameters] is the
    order of the draws, so two specs that differ only in it are different campaigns."""
    if isinstance(v, dict):
        return [(k, _ordered(x)) for k, x in v.items()]
    if isinstance(v, list):
        return [_ordered(x) for x in v]
    return v


def _compare(stored: Mapping[str, Any], now: Mapping[str, Any]) -> list[str]:
    return [k for k in stored if _ordered(stored[k]) != _ordered(now.get(k))]


def main(argv: Optional[Sequence[str]] = None, prog: Optional[str] = None) -> None:
    """The command line (``prog``: the program name in the usage and error lines; default
    argparse's, the script's file name)."""
    ap = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spec", default=None, help="campaign specification (TOML; default examples/campaigns/default.toml)")
    ap.add_argument("--runs", type=int, default=None, help="number of samples, each flown with every controller (default 100)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (instead of a LocalCluster)")
    ap.add_argument("--seed", type=int, default=None, help="random seed (default: the spec's, else 1)")
    ap.add_argument("--controllers", default=None, help="comma-separated controllers (default: the spec's)")
    ap.add_argument("--scenario", default=None, choices=SCENARIOS, help="regulate or track (default: the spec's)")
    ap.add_argument("--duration", type=float, default=None, help="horizon in s (default: the spec's, else the scenario's)")
    ap.add_argument("--out", default="out", help="output directory (default out)")
    ap.add_argument("--resume", action="store_true", help="continue the campaign in --out: run only the missing runs")
    ap.add_argument("--run-timeout", type=float, default=None,
                    help="seconds after which a run is killed and recorded as timeout (counted once the run's process "
                         "has started; default none: a hung run stalls its worker)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    if a.runs is not None and a.runs < 1:
        ap.error(f"--runs must be >= 1, got {a.runs}")
    if a.workers is not None and a.workers < 1:
        ap.error(f"--workers must be >= 1, got {a.workers}")
    if a.workers is not None and a.scheduler:
        ap.error("--workers and --scheduler exclude each other")
    if a.seed is not None and a.seed < 0:
        ap.error(f"--seed must be >= 0, got {a.seed}")
    if a.run_timeout is not None and not a.run_timeout > 0:
        ap.error(f"--run-timeout must be > 0 s, got {a.run_timeout}")
    manifest_path = pathlib.Path(a.out) / MANIFEST
    stored = None
    if manifest_path.exists():
        try:
            stored = json.loads(manifest_path.read_text())
            if not isinstance(stored, dict) or set(stored) != set(_MANIFEST_KEYS):
                raise ValueError(f"expected the keys {', '.join(_MANIFEST_KEYS)}")
        except ValueError as e:
            ap.error(f"{manifest_path} is not a campaign record ({e}): remove {a.out} or choose another --out")
    elif (pathlib.Path(a.out) / RESULTS).exists() and any((pathlib.Path(a.out) / RESULTS).glob("*.parquet")):
        ap.error(f"{pathlib.Path(a.out) / RESULTS} has results but no {MANIFEST}: not a campaign directory")
    from_record = a.resume and stored is not None and a.spec is None
    source = manifest_path if from_record else (a.spec or DEFAULT_SPEC)
    try:
        if from_record:  # checked like a spec file
            assert stored is not None
            spec = parse_spec({k: stored[k] for k in SPEC_KEYS}, str(manifest_path))
        else:
            spec = load_spec(a.spec or DEFAULT_SPEC)
        controllers = parse_controllers(a.controllers) if a.controllers else None
        runs = a.runs if a.runs is not None else (stored["runs"] if a.resume and stored else 100)
        camp = resolve(spec, runs, a.seed, controllers, a.scenario, a.duration)
    except SpecError as e:
        ap.error(f"campaign spec {source}: {e}" if not str(e).startswith("--") else str(e))
    names = ["HypersonicVehicle"] + camp["controllers"] + (["Command"] if camp["scenario"] == "track" else [])
    for name in names:
        if not (fmu_loop.DIST / f"{name}.fmu").exists():
            ap.error(f"{fmu_loop.DIST / (name + '.fmu')} is missing: run `make fmus` first")
    if stored is not None:
        if not a.resume:
            ap.error(f"{a.out} already holds a campaign ({manifest_path}): pass --resume to continue it, or choose "
                     "another --out (or remove it)")
        view = _manifest_view(camp)
        diff = _compare(stored, view)
        if diff:
            ap.error(f"--resume: {a.out} holds a different campaign ({', '.join(f'{k}: {stored[k]!r} there, {view[k]!r} now' for k in diff)})")
    arrays = draw_arrays(camp["parameters"], camp["runs"], camp["seed"])
    try:
        check_ranges(camp["parameters"], arrays)
    except SpecError as e:
        ap.error(f"campaign spec {source}: {e}")

    if not os.path.isdir(a.out):
        os.makedirs(a.out)
        _fsync_dir(os.path.dirname(os.path.abspath(a.out)))
    try:
        lock = lock_campaign(a.out)  # noqa: F841 (held until the process ends)
    except ResultsError as e:
        ap.error(str(e))
    if stored is None and manifest_path.exists():  # another client created it meanwhile
        ap.error(f"{a.out} already holds a campaign ({manifest_path}): pass --resume to continue it")
    if stored is None:
        write_atomic(manifest_path, json.dumps(_manifest_view(camp), indent=1) + "\n")
    store = ResultStore(a.out, camp, batch_seconds=float(os.environ.get("WAVERIDER_CAMPAIGN_BATCH_SECONDS", 2.0)))
    try:
        landed = store.read()
    except ResultsError as e:
        ap.error(f"--resume: {e}")
    done = set()
    if landed is not None:
        for rec in landed[["sample", "controller", *camp["parameters"]]].itertuples(index=False):
            i = rec[0]
            drawn = tuple(arrays[k][i].item() for k in camp["parameters"])
            if tuple(rec[2:]) != drawn:
                ap.error(f"--resume: the landed row of sample {i} has parameters {tuple(rec[2:])}, the draw gives {drawn}")
            done.add((int(i), rec[1]))
    todo = [(i, [c for c in camp["controllers"] if (i, c) not in done]) for i in range(camp["runs"])]
    todo = [(i, cs) for i, cs in todo if cs]
    total = camp["runs"] * len(camp["controllers"])
    session = store.session
    cfg = {"duration": camp["duration"], "step": camp["step"], "scenario": camp["scenario"], "timeout": a.run_timeout,
           "session": session, "fault": os.environ.get("WAVERIDER_CAMPAIGN_FAULT"),
           "trace": os.environ.get("WAVERIDER_CAMPAIGN_TRACE")}
    if a.resume and landed is not None:
        print(f"--resume: {len(done)} of {total} runs already landed, {total - len(done)} to run", flush=True)

    from distributed import Client, Future, LocalCluster, wait
    from tqdm import tqdm
    cluster: Optional[LocalCluster] = None
    client: Optional[Client] = None
    if not todo:  # nothing to run: no cluster
        pass
    elif a.scheduler:
        client = Client(a.scheduler)
    else:
        n = a.workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0")
        client = Client(cluster)
    workers = len(client.scheduler_info()["workers"]) if client is not None else 0
    # By reference (waverider.campaign.run_sample), also when this module runs as __main__.
    from waverider.campaign import run_sample as task
    bar = tqdm(total=total, initial=len(done), unit="run", desc=f"{workers} workers", file=sys.stderr,
               disable=a.quiet, smoothing=0.05)
    t0 = time.perf_counter()
    ran = 0
    pending: dict[Future[list[Row]], tuple[int, list[str]]] = {}
    tries: dict[int, int] = {}
    lost: dict[int, tuple[list[str], str]] = {}
    it = iter(todo)
    window = max(16, 4 * workers)
    try:
        while True:
            while len(pending) < window:
                nxt = next(it, None)
                if nxt is None:
                    break
                i, cs = nxt
                assert client is not None, "a cluster when there is work (todo)"
                f = client.submit(task, sample(arrays, i), cs, cfg, pure=False)
                pending[f] = (i, cs)
            if not pending:
                break
            try:
                res = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
                finished = res.done
            except TimeoutError:
                finished = ()
            for f in finished:
                i, cs = pending.pop(f)
                try:
                    rows = f.result()
                except Exception as e:
                    # The task failed, not a run (run_sample returns a row for every failed run):
                    # KilledWorker, a lost connection, a child that did not start. Never saved as
                    # a result: resubmitted a bounded number of times, then left for --resume.
                    why = f"{type(e).__name__}: {e}".splitlines()[0][:300]
                    tries[i] = tries.get(i, 0) + 1
                    left = [c for c in cs if (i, c) not in done]
                    if tries[i] <= RESUBMITS and left:
                        print(f"sample {i}: the task failed ({why}); submitted again ({tries[i]} of {RESUBMITS})",
                              file=sys.stderr, flush=True)
                        assert client is not None
                        g = client.submit(task, sample(arrays, i), left, cfg, pure=False)
                        pending[g] = (i, left)
                    elif left:
                        lost[i] = (left, why)
                    continue
                fresh = [r for r in rows if (r["sample"], r["controller"]) not in done]  # exactly once, whatever Dask does
                done.update((r["sample"], r["controller"]) for r in fresh)
                store.add(fresh)
                ran += len(fresh)
            if store.due():
                bar.update(store.flush())
        bar.update(store.flush())
    finally:
        bar.update(store.flush())  # whatever completed is made durable, also on Ctrl-C
        bar.close()
        wall = time.perf_counter() - t0
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    df = store.read()
    if df is None:
        _report_lost(lost, store)
        sys.exit("error: no run landed")
    cols = columns(camp)
    csv_path = os.path.join(a.out, "monte_carlo.csv")
    if total <= CSV_LIMIT:
        export_csv(df, csv_path, cols)
    param, bins = _plot_axis(camp, df)
    # cast: pandas-stubs types the records' keys Hashable; these columns are str (columns()).
    png = (plots(cast(list[dict[str, Any]], df.to_dict("records")), a.out, camp["controllers"], param, bins)
           if param else None)
    print(f"{camp['runs']} samples x {len(camp['controllers'])} controllers = {total} runs ({camp['scenario']}); "
          f"this session ran {ran} on {workers} workers in {wall:.1f} s: {ran / wall if wall > 0 else 0:.2f} runs/s "
          "(includes the first FMU load per worker)")
    print(summary(df, camp))
    print(f"  results: {store.dir} ({len(df)} runs)")
    if total <= CSV_LIMIT:
        print(f"  csv:     {csv_path}")
    if png:
        print(f"  plot:    {png}")
    if lost:
        _report_lost(lost, store)
        raise SystemExit(3)


def _report_lost(lost: Mapping[int, tuple[list[str], str]], store: ResultStore) -> None:
    if not lost:
        return
    n_lost = sum(len(cs) for cs, _ in lost.values())
    first = min(lost)
    print(f"error: {n_lost} runs of {len(lost)} samples were not run: their task failed {RESUBMITS + 1} times "
          f"(a failure of the cluster, not a result of the run; e.g. sample {first}: {lost[first][1]}); they are "
          f"missing from {store.dir}: run again with --resume", file=sys.stderr)
