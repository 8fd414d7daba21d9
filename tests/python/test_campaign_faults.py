"""The campaign under faults, with real processes on 127.0.0.1 (issue 15): a `dask scheduler` and
two `dask worker --nthreads 1` processes started and stopped here, the campaign run as its own
process (`python -m waverider.campaign --scheduler ...`).

(a) a worker killed with SIGKILL after about a third of the runs landed; (b) the client killed
with SIGKILL midway, then `--resume`; (c) runs that hang, crash or fail inside the FMU's process.
In each, every (sample, controller) is present exactly once and the values are bit-identical
to a fault-free campaign with the same seed. Small runs (10 s flights) keep the module short.
(d) the client and the workers killed with SIGKILL during long runs: no run process outlives
its worker; and a long flight's memory does not grow with its horizon.

Each campaign test runs for both engines (`engine` in the spec: native and fmu), with tasks of 3
samples (WAVERIDER_CAMPAIGN_BLOCK), so a killed worker loses a block; and the two engines'
fault-free campaigns are the same rows.
"""
import contextlib
import json
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time
import tracemalloc
import uuid

import pandas as pd
import pyarrow.parquet as pq
import pytest

from conftest import ROOT

SPEC = """seed = 7
scenario = "regulate"
controllers = ["LqrRigid", "LqrFlexible"]
duration = 10.0
[parameters]
m     = { dist = "normal", mean = 2000.0, sd = 60.0 }
x_cg  = { dist = "uniform", low = -17.3, high = -16.3 }
mach0 = { dist = "truncated_normal", mean = 8.0, sd = 0.1, low = 7.8, high = 8.2 }
"""
RUNS = 24  # samples; x 2 controllers = 48 runs
TOTAL = 2 * RUNS
DASK = pathlib.Path(sys.executable).with_name("dask")


class Cluster:
    """A scheduler and workers as separate process groups; close() kills every one of them."""

    def __init__(self, tmp, env=None):
        self.tmp = tmp
        self.procs = []
        self.env = dict(os.environ, **(env or {}))
        # Port 0: the scheduler picks a free port itself and writes its address to the file (no
        # race between choosing a port and binding it).
        info = tmp / "scheduler.json"
        self.scheduler = self._start("scheduler", [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                                   "--scheduler-file", str(info), "--no-dashboard", "--no-show"])
        deadline = time.monotonic() + 60
        while True:
            try:
                self.address = json.loads(info.read_text())["address"]
                host, port = self.address.removeprefix("tcp://").rsplit(":", 1)
                socket.create_connection((host, int(port)), timeout=1).close()
                break
            except (OSError, ValueError, KeyError):
                if time.monotonic() > deadline or self.scheduler.poll() is not None:
                    raise RuntimeError(f"dask scheduler did not start: {(tmp / 'scheduler.log').read_text()}")
                time.sleep(0.2)
        self.workers = []

    def _start(self, name, cmd):
        log = open(self.tmp / f"{name}.log", "ab")
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True, cwd=ROOT, env=self.env)
        self.procs.append(p)
        return p

    def add_worker(self):
        n = len(self.workers)
        w = self._start(f"worker{n}", [str(DASK), "worker", self.address, "--nthreads", "1", "--no-nanny",
                                       "--name", f"w{n}", "--host", "127.0.0.1", "--no-dashboard"])
        self.workers.append(w)
        return w

    def alive(self):
        return [w for w in self.workers if w.poll() is None]

    def ensure_workers(self, n):
        """n live workers, registered with the scheduler."""
        from distributed import Client
        while len(self.alive()) < n:
            self.add_worker()
        with Client(self.address, timeout=30) as c:
            deadline = time.monotonic() + 60
            while len(c.scheduler_info()["workers"]) != n:
                assert time.monotonic() < deadline, f"workers: {c.scheduler_info()['workers'].keys()}"
                time.sleep(0.2)

    def close(self):
        for p in self.procs:
            # The whole group, also when its leader has died already (the worker's run
            # processes are in its group and may outlive it).
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        c.ensure_workers(2)
        yield c
    finally:
        c.close()


@pytest.fixture(scope="module", params=["native", "fmu"])
def engine(request):
    return request.param


@pytest.fixture(scope="module")
def spec(tmp_path_factory, engine):
    p = tmp_path_factory.mktemp("spec") / "faults.toml"
    p.write_text(f'engine = "{engine}"\n' + SPEC)
    return p


# Half a second more for each of the last samples' LqrFlexible runs (results unchanged): the
# campaign cannot end before the test has seen a third or a half of it land, however fast the machine.
DELAYS = {"WAVERIDER_CAMPAIGN_FAULT": ",".join(f"delay:{i}:LqrFlexible" for i in range(RUNS // 2, RUNS))}


def campaign(cluster, spec, out, *extra, env=None):
    cmd = [sys.executable, "-m", "waverider.campaign", "--spec", str(spec), "--runs", str(RUNS), "--scheduler",
           cluster.address, "--out", str(out), "--quiet", *extra]
    # Batches every 0.2 s, so that "a third landed" is seen while the rest is still running;
    # blocks of 3 samples per task.
    return cmd, dict(os.environ, WAVERIDER_CAMPAIGN_BATCH_SECONDS="0.2", WAVERIDER_CAMPAIGN_BLOCK="3", **(env or {}))


def run(cluster, spec, out, *extra, env=None):
    cmd, e = campaign(cluster, spec, out, *extra, env=env)
    r = subprocess.run(cmd, capture_output=True, text=True, env=e, cwd=ROOT, timeout=150)
    assert r.returncode == 0, r.stdout + r.stderr
    return r


@contextlib.contextmanager
def start(cluster, spec, out, *extra, env=None):
    """The campaign client as its own process group, killed with its group whatever the test does."""
    cmd, e = campaign(cluster, spec, out, *extra, env=env)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=e, cwd=ROOT,
                            start_new_session=True)
    try:
        yield proc
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        if proc.stdout.closed:  # communicate() read it already
            proc.wait()
        else:
            proc.communicate()


def landed(out):
    """Runs on disk: the rows of the batch files (the hidden temporaries do not count)."""
    d = out / "results.parquet"
    return sum(pq.read_metadata(p).num_rows for p in d.glob("part-*.parquet")) if d.exists() else 0


def wait_landed(out, n, proc, timeout=90):
    deadline = time.monotonic() + timeout
    while landed(out) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"only {landed(out)} runs landed"
        time.sleep(0.05)
    return landed(out)


def results(out):
    df = pd.read_parquet(out / "results.parquet")
    return df.sort_values(["sample", "controller"]).reset_index(drop=True)


def exactly_once(df):
    pairs = list(zip(df["sample"], df["controller"]))
    assert len(pairs) == len(set(pairs)) == TOTAL
    assert set(pairs) == {(i, c) for i in range(RUNS) for c in ("LqrRigid", "LqrFlexible")}


REFERENCES = {}


@pytest.fixture(scope="module")
def reference(cluster, spec, engine, tmp_path_factory):
    """The fault-free campaign."""
    out = tmp_path_factory.mktemp("reference")
    run(cluster, spec, out)
    df = results(out)
    exactly_once(df)
    # A campaign worth comparing: the rigid gain loses the plants in 10 s, the flexible one keeps
    # them (bounded: 10 s is too short to have settled), no failed run.
    assert set(df["verdict"]) == {"diverged", "bounded"}, df["verdict"].value_counts()
    assert set(df["engine"]) == {engine}
    # The other engine's fault-free campaign, if flown already, is the same rows.
    for other, d in REFERENCES.items():
        pd.testing.assert_frame_equal(df.drop(columns="engine"), d.drop(columns="engine"), check_exact=True)
    REFERENCES[engine] = df
    return df


def test_worker_killed(cluster, spec, reference, tmp_path):
    """SIGKILL of one of the two workers after about a third of the runs landed: Dask reruns its
    lost task on the other worker; the campaign completes with every run once, bit-identical."""
    cluster.ensure_workers(2)
    trace = tmp_path / "trace.txt"
    out_dir = tmp_path / "out"
    with start(cluster, spec, out_dir, env={"WAVERIDER_CAMPAIGN_TRACE": str(trace), **DELAYS}) as proc:
        n = wait_landed(out_dir, TOTAL // 3, proc)
        victim = cluster.alive()[0]
        victim.send_signal(signal.SIGKILL)
        victim.wait()
        assert n < TOTAL and proc.poll() is None, "the campaign ended before the worker was killed"
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, out.decode() + err.decode()
    # The kill cost a running task: some run was started twice (on the victim, then again).
    started = [tuple(line.split()[1:]) for line in trace.read_text().splitlines()]
    again = {k for k in started if started.count(k) > 1}
    assert again, "no run was started twice: the killed worker lost no task"
    df = results(out_dir)
    exactly_once(df)
    pd.testing.assert_frame_equal(df, reference, check_exact=True)


def test_client_killed_then_resume(cluster, spec, reference, tmp_path):
    """SIGKILL of the client midway, then --resume: the landed runs are not flown again (the
    trace of started runs shows the resumed session flew exactly the missing ones, each once),
    and the result equals the fault-free campaign row for row."""
    cluster.ensure_workers(2)
    trace = tmp_path / "trace.txt"
    out = tmp_path / "out"
    env = {"WAVERIDER_CAMPAIGN_TRACE": str(trace), **DELAYS}
    with start(cluster, spec, out, env=env) as proc:
        wait_landed(out, TOTAL // 2, proc)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    before = results(out)
    first = {(int(s), c) for s, c in zip(before["sample"], before["controller"])}
    assert TOTAL // 2 <= len(first) < TOTAL
    sessions = {p.name.split("-")[1] for p in (out / "results.parquet").glob("part-*.parquet")}
    assert len(sessions) == 1
    r = run(cluster, spec, out, "--resume", env=env)
    assert f"--resume: {len(first)} of {TOTAL} runs already landed, {TOTAL - len(first)} to run" in r.stdout, r.stdout
    assert f"this session ran {TOTAL - len(first)} on" in r.stdout, r.stdout
    started = [line.split() for line in trace.read_text().splitlines()]
    resumed = [(int(s), c) for sess, s, c in started if sess not in sessions]
    assert len(resumed) == len(set(resumed)) == TOTAL - len(first)  # each missing run flown once
    assert not set(resumed) & first  # no landed run flown again
    df = results(out)
    exactly_once(df)
    pd.testing.assert_frame_equal(df, reference, check_exact=True)
    # A third start finds nothing to do.
    r = run(cluster, spec, out, "--resume", env=env)
    assert f"{TOTAL} of {TOTAL} runs already landed, 0 to run" in r.stdout and "this session ran 0 on" in r.stdout


def test_hang_crash_and_fmu_error_are_recorded(cluster, spec, engine, reference, tmp_path):
    """A run that hangs (killed after --run-timeout), one whose process dies of a segmentation
    fault and one the engine fails (the plant FMU's fmi2Error; natively a plant the library
    refuses) are rows with verdict timeout / error and their message; every other run equals the
    fault-free campaign."""
    cluster.ensure_workers(2)
    faults = {(2, "LqrFlexible"): "hang", (5, "LqrFlexible"): "crash", (7, "LqrRigid"): "error"}
    env = {"WAVERIDER_CAMPAIGN_FAULT": ",".join(f"{k}:{s}:{c}" for (s, c), k in faults.items())}
    t0 = time.monotonic()
    r = run(cluster, spec, tmp_path, "--run-timeout", "4", env=env)
    assert time.monotonic() - t0 < 60
    df = results(tmp_path)
    exactly_once(df)
    got = df.set_index(["sample", "controller"])
    hang, crash, err = (got.loc[k] for k in faults)
    assert hang["verdict"] == "timeout" and "no result within --run-timeout 4 s" in hang["reason"], hang
    assert crash["verdict"] == "error" and "died (signal SIGSEGV)" in crash["reason"], crash
    why = "phi = -1 is not allowed" if engine == "fmu" else "ValueError: parameter m = -1 is not allowed"
    assert err["verdict"] == "error" and why in err["reason"], err
    for row in (hang, crash, err):
        assert pd.isna(row["peak_alpha_error"]) and pd.isna(row["e_final"]) and pd.isna(row["diverged_at"])
    ref = reference.set_index(["sample", "controller"])
    # The sampled parameters are there for the failed runs too.
    pd.testing.assert_frame_equal(got[["m", "x_cg", "mach0"]], ref[["m", "x_cg", "mach0"]], check_exact=True)
    rest = ~got.index.isin(list(faults))
    pd.testing.assert_frame_equal(got[rest], ref[rest], check_exact=True)
    # The summary counts them.
    assert "timeout" in r.stdout and "error" in r.stdout


def flight_processes(marker):
    """The live run processes (`serve()`) whose environment holds `marker` (a zombie has none)."""
    found = []
    for d in pathlib.Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            env = (d / "environ").read_bytes().split(b"\0")
            cmd = (d / "cmdline").read_bytes()
        except OSError:  # ended meanwhile, or not ours to read
            continue
        if marker.encode() in env and b"waverider.campaign import serve" in cmd:
            found.append(int(d.name))
    return found


def test_killed_campaign_leaves_no_flight_running(spec, engine, tmp_path):
    """SIGKILL of the client and then of both workers while their run processes are busy, one
    in a run that does not end (the hang fault: as a hung native call, or a horizon too long to
    wait for) and one flying a 400 s horizon (4000 s natively, some 5 s of flight): a few seconds
    later no run process of the campaign is left (they are found by a marker in the workers'
    environment, which they inherit)."""
    marker = f"WAVERIDER_TEST_MARKER={uuid.uuid4().hex}"
    name, value = marker.split("=")
    (tmp_path / "cluster").mkdir()
    c = Cluster(tmp_path / "cluster", env={name: value})
    try:
        c.ensure_workers(2)
        long_spec = tmp_path / "long.toml"
        horizon = "4000.0" if engine == "native" else "400.0"
        long_spec.write_text(spec.read_text().replace("duration = 10.0", f"duration = {horizon}")
                             .replace('controllers = ["LqrRigid", "LqrFlexible"]', 'controllers = ["LqrFlexible"]'))
        trace = tmp_path / "trace.txt"
        cmd = [sys.executable, "-m", "waverider.campaign", "--spec", str(long_spec), "--runs", "2", "--scheduler",
               c.address, "--out", str(tmp_path / "out"), "--quiet"]
        env = dict(os.environ, WAVERIDER_CAMPAIGN_FAULT="hang:0:LqrFlexible", WAVERIDER_CAMPAIGN_TRACE=str(trace))
        client = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, cwd=ROOT,
                                  start_new_session=True)
        try:
            deadline = time.monotonic() + 90
            while len(flight_processes(marker)) < 2 or not trace.exists() or len(trace.read_text().splitlines()) < 2:
                assert client.poll() is None, client.communicate()[0].decode()
                assert time.monotonic() < deadline, f"run processes: {flight_processes(marker)}"
                time.sleep(0.1)
            time.sleep(1.0)  # into the runs
            assert client.poll() is None, "the campaign ended: a run did not hang"
            children = flight_processes(marker)
            assert len(children) == 2, children
            client.kill()
            client.wait()
            for w in c.workers:
                w.kill()
                w.wait()
            deadline = time.monotonic() + 5
            while flight_processes(marker) and time.monotonic() < deadline:
                time.sleep(0.1)
            assert flight_processes(marker) == [], f"run processes left after their workers died: {children}"
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(client.pid, signal.SIGKILL)
            client.communicate()
    finally:
        c.close()


def test_a_long_flight_keeps_only_what_its_verdict_needs():
    """A 120 s regulate flight (24 000 steps) of the FMU engine in the run process's own code
    (campaign.fly) keeps its memory: the most Python allocates during the flight (tracemalloc,
    numpy included) stays below 3 MB, where the rows of every step take 3.1 MB as one array alone
    (16 float64 each; about 9 MB at the peak when every row is kept), as the rows go to the
    library's reducer as they come (its verdict equals that of every row:
    test_campaign_engines.py::test_the_reduction_equals_the_judgement_of_every_row)."""
    from waverider import campaign

    cache = {}
    cfg = {"duration": 120.0, "step": 0.005, "scenario": "regulate", "engine": "fmu"}
    s = {"sample": 0, "m": 2010.0}
    campaign.fly(cache, s, "LqrFlexible", dict(cfg, duration=10.0))  # loads the FMUs
    try:
        tracemalloc.start()
        reduced = campaign.fly(cache, s, "LqrFlexible", cfg)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        assert peak < 3e6, f"{peak / 1e6:.1f} MB allocated at most during a 120 s flight"
        # Flown to the horizon (the rows reduced), its peak |alpha - alpha*| near the start (the
        # 0.01 rad perturbation), far before the windows of the verdict.
        assert reduced["verdict"] in ("converged", "bounded") and reduced["peak_alpha_error"] > 0.009, reduced
    finally:
        for f in cache.values():
            f.close()


def test_parent_watch_ends_an_orphaned_run_process(tmp_path):
    """The liveness check that replaces PR_SET_PDEATHSIG off Linux (campaign._watch_parent, here
    run on Linux): a process that watches its parent ends within a few seconds of the parent's
    SIGKILL, while its main thread sleeps as a long run would."""
    marker = f"WAVERIDER_TEST_MARKER={uuid.uuid4().hex}"
    name, value = marker.split("=")
    # Its parent's pid first (before the slow import), "ready" on the shared stdout once watching.
    child = ("import os; parent = os.getppid(); import threading, time; from waverider import campaign; "
             "threading.Thread(target=campaign._watch_parent, args=(parent,), daemon=True).start(); "
             "print('ready', flush=True); time.sleep(1e6)  # waverider.campaign import serve")
    parent = subprocess.Popen([sys.executable, "-c", "import subprocess, sys, time; "
                               f"p = subprocess.Popen([sys.executable, '-c', {child!r}]); print(p.pid, flush=True); "
                               "time.sleep(1e6)"], stdout=subprocess.PIPE, env=dict(os.environ, **{name: value}),
                              start_new_session=True)
    try:
        pid = int(parent.stdout.readline())
        assert parent.stdout.readline() == b"ready\n"
        time.sleep(0.5)
        assert pid in flight_processes(marker)  # alive while its parent is (whose command line holds its code)
        parent.kill()
        parent.wait()
        deadline = time.monotonic() + 5
        while flight_processes(marker) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert flight_processes(marker) == [], "the orphaned process still runs"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(parent.pid, signal.SIGKILL)
        parent.communicate()
