"""Campaign throughput per engine (issue 27), and the campaign's per-run cost piece by piece
(issue 15).

Default: runs/s of whole campaigns (``python -m waverider.campaign`` as a user starts it, its own
figure "this session ran N on W workers in T s", which starts once the cluster is up and includes
each worker's run-process start), for each engine (native, fmu), each scenario (regulate: the
default spec with LqrFlexible alone, the issue's target; track: examples/campaigns/track.toml with
LqiScheduled alone, its 150 s horizon) and 1 and 2 workers. Each configuration flies a campaign of
n and one of 3n runs: besides each one's runs/s, the rate once running (2n runs over the
difference of their times) and the fixed cost of a campaign (run-process starts, the first and
last tasks), so that a campaign's time is about fixed_s + N / marginal_runs_per_s. Each campaign starts and ends with the
load average (``os.getloadavg``), written with the figures: on a machine shared with other jobs
the figures say more about the machine than about the campaign.

``--large N``: one campaign of N samples of the default spec (LqrRigid and LqrFlexible: 2N runs),
native engine, 2 workers, the resident memory of every process of the campaign (the client, the
Dask workers and their run processes) sampled every second (psutil), the peak per process
reported with the rate. The issue's 10^5-run measurement is ``--large 50000`` (10^5 runs; most of
an hour); ``make bench-campaign-large`` runs it.

``--pieces``: the per-run cost beyond the flight of the FMU engine (FMU load, reset, flight,
verdict, child round trip, result write), medians of --repeat.

Every mode writes its figures, with the command, the time (UTC), the git commit, the machine and
the load averages, to ``--json-out`` (default benches/results/bench_campaign-<UTC>.json;
with ``--large``, bench_campaign_large-<UTC>.json).

usage: python examples/bench_campaign.py [--runs-native N] [--runs-fmu N] [--only ENGINE:SCENARIO:WORKERS,...]
       [--large N] [--pieces [--repeat N]] [--json-out FILE]
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any

ROOT = pathlib.Path(__file__).resolve().parents[1]
TRACK_SPEC = ROOT / "examples" / "campaigns" / "track.toml"


def machine() -> dict[str, Any]:
    cpu = ""
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"cores": os.cpu_count(), "cpu": cpu, "platform": platform.platform(), "python": platform.python_version()}


def commit() -> str:
    r = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=ROOT)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True,
                           cwd=ROOT).stdout.strip()
    return r.stdout.strip() + ("+uncommitted changes" if dirty else "")


def campaign_cmd(engine: str, scenario: str, workers: int, runs: int, out: str) -> list[str]:
    cmd = [sys.executable, "-m", "waverider.campaign", "--engine", engine, "--workers", str(workers), "--runs",
           str(runs), "--out", out, "--quiet"]
    if scenario == "track":
        return cmd + ["--spec", str(TRACK_SPEC), "--controllers", "LqiScheduled"]
    return cmd + ["--controllers", "LqrFlexible"]


class RssSampler:
    """The resident memory of a process and its descendants, sampled every `period` s: the peak
    per process (pid -> (name, peak bytes))."""

    def __init__(self, pid: int, period: float = 1.0) -> None:
        import psutil  # type: ignore[import-untyped]
        self.root = psutil.Process(pid)
        self.period = period
        self.peak: dict[int, tuple[str, int]] = {}
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self) -> None:
        import psutil
        while not self.stop.is_set():
            try:
                procs = [self.root] + self.root.children(recursive=True)
            except psutil.NoSuchProcess:
                return
            for p in procs:
                try:
                    rss = p.memory_info().rss
                    cmd = " ".join(p.cmdline())
                except psutil.Error:
                    continue
                role = ("run process" if "waverider.campaign import serve" in cmd else
                        "client" if p.pid == self.root.pid else
                        "dask worker" if "spawn_main" in cmd or "multiprocessing" in cmd else p.name())
                if rss > self.peak.get(p.pid, ("", 0))[1]:
                    self.peak[p.pid] = (role, rss)
            self.stop.wait(self.period)

    def close(self) -> dict[str, Any]:
        self.stop.set()
        self.thread.join()
        return {str(pid): {"role": role, "peak_rss_mb": round(rss / 2**20, 1)} for pid, (role, rss) in self.peak.items()}


def fly_campaign(cmd: list[str], sample_rss: bool = False) -> dict[str, Any]:
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    sampler = RssSampler(p.pid) if sample_rss else None
    out, err = p.communicate()
    wall = time.perf_counter() - t0
    rss = sampler.close() if sampler else None
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{out}\n{err}")
    m = re.search(r"this session ran (\d+) on (\d+) workers in ([\d.]+) s: ([\d.]+) runs/s", out)
    assert m, out
    rec = {"runs": int(m.group(1)), "workers": int(m.group(2)), "seconds": float(m.group(3)),
           "runs_per_s": float(m.group(4)), "process_wall_s": round(wall, 2),
           "load_average_before": [round(x, 2) for x in load0],
           "load_average_after": [round(x, 2) for x in os.getloadavg()]}
    if rss is not None:
        rec["peak_rss"] = rss
    return rec


def throughput(a: argparse.Namespace) -> dict[str, Any]:
    """Per configuration two campaigns, of n and of 3n runs: the whole-campaign runs/s of each,
    and from their difference the rate a campaign settles at once it runs (2n runs over the
    difference of their times: `marginal_runs_per_s`) and what a campaign costs besides
    (`fixed_s`: each worker's run-process start, the first one-sample tasks, the last tasks
    ending apart, the last write). A campaign of N runs then takes about fixed_s + N /
    marginal_runs_per_s."""
    runs = {"native": a.runs_native, "fmu": a.runs_fmu}
    # Track flights are 150 s (regulate 30 s): a fifth as many runs.
    configs = [(e, s, w) for e in ("native", "fmu") for s in ("regulate", "track") for w in (1, 2)]
    if a.only:
        want = {tuple(x.split(":")) for x in a.only.split(",")}
        configs = [c for c in configs if (c[0], c[1], str(c[2])) in want]
    figures = {}
    for engine, scenario, workers in configs:
        n = max(2, runs[engine] // (5 if scenario == "track" else 1)) * workers
        recs = []
        for size in (n, 3 * n):
            with tempfile.TemporaryDirectory() as d:
                recs.append(fly_campaign(campaign_cmd(engine, scenario, workers, size, d)))
        # The n-run campaign's figures keep the keys of the files before (runs, seconds, runs_per_s:
        # comparable with them); the 3n-run one is `long`.
        rec, long = recs
        key = f"{engine}/{scenario}/{workers}"
        extra = long["seconds"] - rec["seconds"]
        if not extra > 0:
            raise SystemExit(f"{key}: the campaign of {long['runs']} runs took {long['seconds']} s, not longer than "
                             f"the one of {rec['runs']} ({rec['seconds']} s): rerun on a quiet machine")
        marginal = (long["runs"] - rec["runs"]) / extra
        fixed = rec["seconds"] - rec["runs"] / marginal
        if fixed < 0:
            # The two campaigns' runs did not cost alike per run (the later samples of the 3n-run
            # one dearer: a track flight's cost varies with its sample), so the split into a
            # fixed cost and a rate does not hold for this configuration: said in the file, and
            # the whole-campaign rates are the figures to read.
            rec["marginal_note"] = (f"negative fixed cost ({fixed:.2f} s): the runs of the two campaigns did not cost "
                                    "alike per run; read the whole-campaign runs_per_s")
            print(f"{key}: {rec['marginal_note']}", flush=True)
        rec["long"] = {k: long[k] for k in ("runs", "seconds", "runs_per_s", "process_wall_s", "load_average_before",
                                             "load_average_after")}
        rec["marginal_runs_per_s"] = round(marginal, 2)
        rec["fixed_s"] = round(fixed, 2)
        figures[key] = rec
        print(f"{key:22s} {rec['runs']:5d} runs in {rec['seconds']:7.1f} s ({rec['runs_per_s']:.2f} runs/s), "
              f"{long['runs']:5d} in {long['seconds']:7.1f} s ({long['runs_per_s']:.2f} runs/s): "
              f"{marginal:7.2f} runs/s once running, {fixed:5.1f} s fixed (load "
              f"{rec['load_average_before'][0]:.1f} -> {long['load_average_after'][0]:.1f})", flush=True)
    return figures


def large(a: argparse.Namespace) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as d:
        cmd = [sys.executable, "-m", "waverider.campaign", "--engine", "native", "--workers", "2", "--runs",
               str(a.large), "--out", d, "--quiet"]
        rec = fly_campaign(cmd, sample_rss=True)
        rec["results_parquet_files"] = len(list(pathlib.Path(d, "results.parquet").glob("*.parquet")))
    by_role: dict[str, float] = {}
    for v in rec["peak_rss"].values():
        by_role[v["role"]] = max(by_role.get(v["role"], 0.0), v["peak_rss_mb"])
    rec["peak_rss_mb_by_role"] = by_role
    print(f"{rec['runs']} runs in {rec['seconds']:.1f} s: {rec['runs_per_s']:.2f} runs/s; peak resident memory (MB) "
          f"by role: {by_role}", flush=True)
    return {"large": rec}


def pieces(repeat: int) -> dict[str, Any]:
    from waverider import campaign
    from waverider import fmu as fmu_loop
    camp = campaign.resolve(campaign.load_spec(campaign.DEFAULT_SPEC), repeat)
    samples = campaign.draw(repeat, camp["seed"], camp["parameters"])
    cfg: campaign.RunConfig = {"duration": camp["duration"], "step": camp["step"], "scenario": camp["scenario"],
                               "engine": "fmu"}
    med: dict[str, list[float]] = {}

    def rec(name: str, dt: float) -> None:
        med.setdefault(name, []).append(dt)

    for _ in range(repeat):
        t = time.perf_counter()
        fmus = [fmu_loop.Fmu(n, instance_name=f"bench-{n}") for n in ["HypersonicVehicle", *camp["controllers"]]]
        rec("FMU load (plant + 2 controllers)", time.perf_counter() - t)
        for f in fmus:
            f.close()
    cache: dict[str, Any] = {}
    campaign.fly(cache, samples[0], "LqrFlexible", cfg)  # load once
    plant = cache["HypersonicVehicle"]
    start = campaign.scenario_defaults("regulate")["start"]
    for s in samples:
        params = {k: v for k, v in s.items() if k != "sample"}
        t = time.perf_counter()
        plant.restart(dict(start, **params))
        rec("reset + initialization (trim)", time.perf_counter() - t)
        for name in camp["controllers"]:
            t = time.perf_counter()
            campaign.fly(cache, s, name, cfg)
            rec(f"fmu engine run {name} (flight + reduction)", time.perf_counter() - t)
            t = time.perf_counter()
            native: campaign.RunConfig = {"duration": cfg["duration"], "step": cfg["step"],
                                          "scenario": cfg["scenario"], "engine": "native"}
            campaign.fly(cache, s, name, native)
            rec(f"native engine run {name}", time.perf_counter() - t)
    child = campaign._Child()
    child.call("ping", None)
    for _ in range(50 * repeat):
        t = time.perf_counter()
        child.call("ping", None)
        rec("child round trip", time.perf_counter() - t)
    child.kill()
    row = campaign.fly(cache, samples[0], "LqrRigid", cfg)
    with tempfile.TemporaryDirectory() as d:
        st = campaign.ResultStore(d, camp)
        for n in (1, 256):
            for _ in range(repeat):
                st.add([dict(row, sample=i) for i in range(n)])
                t = time.perf_counter()
                st.flush()
                rec(f"result write, batch of {n}", time.perf_counter() - t)
    out = {}
    for k, v in med.items():
        out[k] = statistics.median(v) * 1e3
        print(f"{k:44s} {out[k]:9.3f} ms  (median of {len(v)})")
    for f in cache.values():
        if hasattr(f, "close"):
            f.close()
    return {"pieces_ms": out}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs-native", type=int, default=200, help="regulate runs per worker, native (track: a fifth)")
    ap.add_argument("--runs-fmu", type=int, default=30, help="regulate runs per worker, fmu (track: a fifth)")
    ap.add_argument("--only", default=None, help="ENGINE:SCENARIO:WORKERS,... (default: all eight)")
    ap.add_argument("--large", type=int, default=None, metavar="N", help="one native campaign of N samples, 2 workers")
    ap.add_argument("--pieces", action="store_true", help="the per-run cost piece by piece")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json-out", default=None, metavar="FILE")
    a = ap.parse_args()
    now = datetime.datetime.now(datetime.timezone.utc)
    # --large's file has a name of its own: `bench_report.py collect` must not take it for the
    # regular throughput benchmark's (it reports it in a table of its own).
    name = "bench_campaign_large" if a.large else "bench_campaign"
    path = pathlib.Path(a.json_out or ROOT / "benches" / "results" / f"{name}-{now:%Y%m%dT%H%M%SZ}.json")
    load0 = os.getloadavg()
    figures = large(a) if a.large else pieces(a.repeat) if a.pieces else throughput(a)
    record = {"command": " ".join(["python", "examples/bench_campaign.py", *sys.argv[1:]]),
              "utc": now.strftime("%Y-%m-%dT%H:%M:%SZ"), "commit": commit(), "machine": machine(),
              "load_average_start": [round(x, 2) for x in load0],
              "load_average_end": [round(x, 2) for x in os.getloadavg()], "figures": figures}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=1) + "\n")
    print(f"written: {path}")


if __name__ == "__main__":
    main()
