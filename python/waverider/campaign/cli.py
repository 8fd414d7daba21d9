"""The campaign's command line: :func:`main`, the client of ``python -m waverider.campaign`` and
examples/monte_carlo.py. It resolves and checks the campaign, holds the results directory, submits
the samples to Dask, writes what lands and prints the summary; ``--help`` prints the package
docstring (waverider/campaign/__init__.py)."""
from __future__ import annotations

import argparse
import collections
import json
import os
import pathlib
import sys
import time
from typing import Any, Mapping, Optional, Sequence, cast

from waverider import fmu as fmu_loop

from ._types import Campaign, CampaignKey, Row
from .report import _plot_axis, plots, summary
from .sampling import draw_arrays, sample
from .spec import (DEFAULT_SPEC, ENGINES, SCENARIOS, SPEC_KEYS, SpecError, check_ranges, load_spec,
                   parse_controllers, parse_spec, resolve)
from .store import (CSV_LIMIT, MANIFEST, RESULTS, ResultsError, ResultStore, _fsync_dir, columns, export_csv,
                    lock_campaign, write_atomic)
from .worker import run_block

#: How often the client submits a sample's task again after the task itself failed (not a run).
RESUBMITS = 2
#: The seconds of flying a task aims at (its block of samples sized from the measured seconds per
#: sample): long enough that Dask's per-task cost (a few ms) is small, short enough that a lost
#: worker loses little and the last tasks end together.
TASK_SECONDS = 2.0
#: The most samples in one task.
MAX_BLOCK = 256


def block_size(per_sample: Optional[float], queued: int, workers: int, fixed: int = 0) -> int:
    """The samples of the next task: `fixed` where WAVERIDER_CAMPAIGN_BLOCK sets it (> 0); one
    while no task has reported its seconds per sample yet (`per_sample` None); then as many as
    fly in about TASK_SECONDS, at most MAX_BLOCK, and never so many that fewer than 4 tasks per
    worker are left of the `queued` samples (so the last tasks end together and a lost worker
    loses little)."""
    if fixed > 0:
        return fixed
    if per_sample is None:
        return 1
    share = max(1, queued // (4 * max(workers, 1)))
    return max(1, min(MAX_BLOCK, share, int(TASK_SECONDS / max(per_sample, 1e-6))))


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
    # --help: the package's docstring (the package is imported before any of its modules).
    ap = argparse.ArgumentParser(prog=prog, description=sys.modules["waverider.campaign"].__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spec", default=None, help="campaign specification (TOML; default examples/campaigns/default.toml)")
    ap.add_argument("--runs", type=int, default=None, help="number of samples, each flown with every controller (default 100)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (instead of a LocalCluster)")
    ap.add_argument("--seed", type=int, default=None, help="random seed (default: the spec's, else 1)")
    ap.add_argument("--controllers", default=None, help="comma-separated controllers (default: the spec's)")
    ap.add_argument("--scenario", default=None, choices=SCENARIOS, help="regulate or track (default: the spec's)")
    ap.add_argument("--engine", default=None, help=f"how the runs are flown: {' or '.join(ENGINES)} (default: the "
                    "spec's, else native)")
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
            spec = parse_spec({k: stored[k] for k in SPEC_KEYS if k in stored}, str(manifest_path))
        else:
            spec = load_spec(a.spec or DEFAULT_SPEC)
        controllers = parse_controllers(a.controllers) if a.controllers else None
        runs = a.runs if a.runs is not None else (stored["runs"] if a.resume and stored else 100)
        camp = resolve(spec, runs, a.seed, controllers, a.scenario, a.duration, a.engine)
    except SpecError as e:
        ap.error(f"campaign spec {source}: {e}" if not str(e).startswith("--") else str(e))
    # The plant FMU checks the spec's ranges (check_ranges); the fmu engine flies all of them.
    names = ["HypersonicVehicle"] + ((camp["controllers"] + (["Command"] if camp["scenario"] == "track" else []))
                                     if camp["engine"] == "fmu" else [])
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
    cfg = {"duration": camp["duration"], "step": camp["step"], "scenario": camp["scenario"], "engine": camp["engine"],
           "timeout": a.run_timeout,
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
    task = run_block  # pickled by reference: waverider.campaign.worker.run_block
    bar = tqdm(total=total, initial=len(done), unit="run", desc=f"{workers} workers", file=sys.stderr,
               disable=a.quiet, smoothing=0.05)
    t0 = time.perf_counter()
    ran = 0
    # A task is a block of samples (each with its controllers still to run): one sample at first,
    # then as many as fly in about TASK_SECONDS by the seconds per sample measured so far, and
    # never so many that fewer than 4 tasks per worker are left to share out.
    pending: dict[Future[tuple[list[Row], float]], list[tuple[int, list[str]]]] = {}
    tries: dict[int, int] = {}
    lost: dict[int, tuple[list[str], str]] = {}
    queue = collections.deque(todo)  # (sample, controllers) still to submit, in order; failed blocks return as singles
    per_sample: Optional[float] = None  # measured seconds of flight per sample (of the tasks so far)
    window = max(16, 4 * workers)

    fixed_block = int(os.environ.get("WAVERIDER_CAMPAIGN_BLOCK", "0") or 0)

    def submit(block: list[tuple[int, list[str]]]) -> None:
        assert client is not None, "a cluster when there is work (todo)"
        f = client.submit(task, [sample(arrays, i) for i, _ in block], _controllers_of(block), cfg, pure=False)
        pending[f] = block

    try:
        while True:
            while len(pending) < window and queue:
                n_block = block_size(per_sample, len(queue), workers, fixed_block)
                # A block's samples share their controllers (a resumed campaign may miss only some).
                block = [queue.popleft()]
                while len(block) < n_block and queue and queue[0][1] == block[0][1]:
                    block.append(queue.popleft())
                submit(block)
            if not pending:
                break
            try:
                res = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
                finished = res.done
            except TimeoutError:
                finished = ()
            for f in finished:
                block = pending.pop(f)
                try:
                    rows, seconds = f.result()
                except Exception as e:
                    # The task failed, not a run (run_block returns a row for every failed run):
                    # KilledWorker, a lost connection, a child that did not start. Never saved as
                    # a result: each of its samples is submitted again alone, a bounded number of
                    # times, then left for --resume.
                    why = f"{type(e).__name__}: {e}".splitlines()[0][:300]
                    for i, cs in block:
                        tries[i] = tries.get(i, 0) + 1
                        left = [c for c in cs if (i, c) not in done]
                        if tries[i] <= RESUBMITS and left:
                            print(f"sample {i}: the task failed ({why}); submitted again ({tries[i]} of {RESUBMITS})",
                                  file=sys.stderr, flush=True)
                            submit([(i, left)])
                        elif left:
                            lost[i] = (left, why)
                    continue
                s_per = seconds / len(block)
                per_sample = s_per if per_sample is None else 0.7 * per_sample + 0.3 * s_per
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


def _controllers_of(block: Sequence[tuple[int, list[str]]]) -> list[str]:
    return list(block[0][1])


def _report_lost(lost: Mapping[int, tuple[list[str], str]], store: ResultStore) -> None:
    if not lost:
        return
    n_lost = sum(len(cs) for cs, _ in lost.values())
    first = min(lost)
    print(f"error: {n_lost} runs of {len(lost)} samples were not run: their task failed {RESUBMITS + 1} times "
          f"(a failure of the cluster, not a result of the run; e.g. sample {first}: {lost[first][1]}); they are "
          f"missing from {store.dir}: run again with --resume", file=sys.stderr)
