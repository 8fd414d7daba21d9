"""One flight and the worker's child process (the package docstring's "Scenarios", "Verdicts" and
"Faults"): :func:`fly` flies one (sample, controller) on cached FMU instances; :func:`serve` is the
child process that flies them (started as ``from waverider.campaign import serve; serve()``),
:class:`_Child` the worker's end of its pipe (length-prefixed pickles, a timeout per run) and
:func:`run_sample` the Dask task, which never raises for a run."""
from __future__ import annotations

import os
import pickle
import select
import struct
import subprocess
import sys
import tempfile
import threading
import time
from typing import IO, Any, Iterable, Iterator, Mapping, Optional, Sequence

import numpy as np
import numpy.typing as npt

from waverider import fmu as fmu_loop

from ._types import Row, RunConfig, Sample
from .spec import model_parameter_names, scenario_defaults

#: A request to a worker's child process (:func:`serve`) and its answer (status, payload).
Reply = tuple[str, Any]


def _faults(cfg: RunConfig, sample_id: int, controller: str) -> Iterator[str]:
    for item in filter(None, (cfg.get("fault") or "").split(",")):
        kind, s, c = item.split(":")
        if int(s) == sample_id and c == controller:
            yield kind


def _fmu(cache: dict[str, fmu_loop.Fmu], name: str, instance: str) -> fmu_loop.Fmu:
    if name not in cache:
        cache[name] = fmu_loop.Fmu(name, instance_name=instance)
    return cache[name]


def _no_trim(params: Mapping[str, Any], start: Mapping[str, Any]) -> bool:
    """Whether the plant's initialization failed for want of a trim, asked of the library by
    kind (``waverider.NoTrimError`` of the same trim the plant FMU starts from), not read from
    the FMU's message."""
    import waverider
    real, discrete = model_parameter_names()
    try:
        waverider.Vehicle(**{k: v for k, v in params.items() if k in real or k in discrete}).trim(start["mach0"],
                                                                                                 start["h0"])
    except waverider.NoTrimError:
        return True
    except ValueError:
        return False
    return False


def _reference_path(params: Mapping[str, Any], start: Mapping[str, Any],
                    rows: npt.NDArray[np.float64]) -> npt.NDArray[np.float64] | str:
    """x_r(t) of a track run (the library's reference path, as `waverider simulate --command`
    judges against: the plant's trim at v_ref, h_ref of each row, columns 14 and 15), or the
    reason why the plant has no trim along it (a str: the run then keeps the settle verdict)."""
    import waverider
    real, discrete = model_parameter_names()
    veh = waverider.Vehicle(**{k: v for k, v in params.items() if k in real or k in discrete})
    try:
        return veh._reference_path(start["mach0"], start["h0"], rows[:, 0], rows[:, 14], rows[:, 15])
    except waverider.NoTrimError as e:
        return f"tracking verdict: {e}; the run keeps the settle verdict about its start trim"


def fly(cache: dict[str, fmu_loop.Fmu], sample: Sample, controller: str, cfg: RunConfig) -> Row:
    """Fly one (sample, controller) on the cached FMU instances (loaded on first use, fmi2Reset
    between runs); returns the result row. FMU errors propagate (the caller records them)."""
    from fmpy.fmi1 import FMICallException
    duration, step, scenario = cfg["duration"], cfg["step"], cfg["scenario"]
    params = {k: v for k, v in sample.items() if k != "sample"}
    row: Row = dict(sample, controller=controller, verdict="", diverged_at=None, reason="", peak_alpha_error=None,
                    e_final=None)
    if scenario == "track":
        row.update(v_error=None, h_error=None)
    plant = _fmu(cache, "HypersonicVehicle", "plant")
    start = dict(scenario_defaults(scenario)["start"], **params)
    try:
        plant.restart(start)
    except FMICallException:
        msgs = fmu_loop.LOG.messages("plant", status=3)
        why = msgs[-1] if msgs else "plant initialization failed"
        row.update(verdict="no trim" if _no_trim(params, start) else "error", reason=why)
        return row
    ctrl = _fmu(cache, controller, "controller")
    ctrl.restart({})
    command: Optional[fmu_loop.Fmu] = None
    if scenario == "track":
        a = fmu_loop.scenario()["track"]["a"]
        command = _fmu(cache, "Command", "command")
        v_trim, h_start = plant.get(["v_trim", "h0"])
        seg = {"segments": len(a["profile"]), "v0": float(v_trim), "h0": float(h_start), **a["shaping"]}
        for k, s in enumerate(a["profile"], 1):
            seg.update({f"time_{k}": s["time"], f"v_{k}": s["v"], f"h_{k}": s["h"]})
        command.restart(seg)
    for kind in _faults(cfg, sample["sample"], controller):
        if kind == "hang":
            time.sleep(1e6)
        elif kind == "delay":
            time.sleep(0.5)  # then flies as usual (the fault tests' way to keep a campaign running)
        elif kind == "crash":
            import ctypes
            ctypes.string_at(0)  # a segmentation fault in this process
        elif kind == "error":
            plant.set("phi", -1.0)  # the plant FMU refuses it: fmi2Error with its message
    # A regulate run keeps only what its verdict reads (fmu.run's keep_from: the rule's two
    # windows, the end, the peak |alpha - alpha*|), so a long horizon costs no memory; a track
    # run's verdict reads x(t) - x_r(t) at every row (the reference path is computed at the end).
    keep = fmu_loop.judged_rows_from(duration) if command is None else None
    r = fmu_loop.run(plant, ctrl, step, duration, stop_at_threshold=True, command=command, keep_from=keep)
    rows = r["rows"]
    x_r = _reference_path(params, start, rows) if command is not None else None
    if x_r is not None and not isinstance(x_r, str):
        # As `waverider simulate --command`: the trim rule on x(t) - x_r(t), e_final against the
        # trim at the final command.
        n = x_r.shape[1]
        j = fmu_loop.judge(rows[:, 0], rows[:, 1:1 + n] - x_r, np.zeros(n), duration, "trim", r["discard"])
    else:
        j = fmu_loop.judge(rows[:, 0], rows[:, 1:12], r["x_trim"], duration, "settle", r["discard"])
    row["verdict"] = j["verdict"]
    row["peak_alpha_error"] = j["peak_alpha_error"]
    row["e_final"] = j["e_final"]  # from the plant's initial trim
    if j["diverged_at"] is not None:
        row["diverged_at"] = j["diverged_at"]
        row["reason"] = j["reason"].split(": ", 1)[-1] if r["discard"] is not None else j["reason"]
    if isinstance(x_r, str):
        row["reason"] = (row["reason"] + "; " if row["reason"] else "") + x_r
    if command is not None:
        row["v_error"] = float(abs(rows[-1, 1] - rows[-1, 14]))
        row["h_error"] = float(abs(rows[-1, 4] - rows[-1, 15]))
    return row


def _write_frame(f: IO[bytes], obj: Any) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    f.write(struct.pack("<Q", len(data)) + data)
    f.flush()


def _read_frame(f: IO[bytes]) -> Any:
    head = f.read(8)
    if len(head) < 8:
        return None
    (n,) = struct.unpack("<Q", head)
    return pickle.loads(f.read(n))


#: The environment variable by which a worker tells its child process its own pid.
PARENT_ENV = "WAVERIDER_CAMPAIGN_PARENT"
_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _die_with_parent() -> None:
    """Make this process end when the worker that started it ends, also by SIGKILL, and also in
    the middle of a run. On Linux: PR_SET_PDEATHSIG (SIGKILL when the thread that started it
    exits). Elsewhere (no such call): a daemon thread that checks every 0.2 s whether the
    parent is still the worker (:func:`_watch_parent`; it runs while the run's native calls
    release the GIL, as fmpy's do). The parent may have died before the call: then the parent
    is no longer the pid the worker passed in PARENT_ENV, and the process ends at once."""
    expected = os.environ.get(PARENT_ENV)
    if expected is None:
        raise RuntimeError(f"{PARENT_ENV} is not set: serve() is started by a campaign worker (_Child)")
    if sys.platform.startswith("linux"):
        import ctypes
        import signal
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) != 0:
            e = ctypes.get_errno()
            raise OSError(e, f"prctl(PR_SET_PDEATHSIG): {os.strerror(e)}")
    else:
        threading.Thread(target=_watch_parent, args=(int(expected),), name="parent-watch", daemon=True).start()
    if os.getppid() != int(expected):
        os._exit(1)  # the worker is gone already


def _watch_parent(parent: int, period: float = 0.2) -> None:
    """End this process (os._exit(1)) once its parent is no longer `parent` (it died: the
    process was re-parented). Checked every `period` s."""
    while os.getppid() == parent:
        time.sleep(period)
    os._exit(1)


def serve() -> None:
    """The child process of a worker: read (sample, controller, cfg) requests on stdin, fly
    them, answer ("ok", row) or ("error", message) on stdout; exit at the end of stdin. It
    does not outlive its worker (:func:`_die_with_parent`)."""
    _die_with_parent()
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # anything else printed goes to stderr, not into the protocol
    inp = sys.stdin.buffer
    cache: dict[str, fmu_loop.Fmu] = {}
    while True:
        req = _read_frame(inp)
        if req is None:
            return
        if req == "ping":  # the protocol's own cost (examples/bench_campaign.py)
            _write_frame(out, ("ok", None))
            continue
        if isinstance(req, dict) and "warm" in req:  # the child's startup: load the FMUs, then answer
            try:
                for name, instance in req["warm"]:
                    _fmu(cache, name, instance)
                reply: Reply = ("ok", None)
            except Exception as e:
                reply = ("error", f"{type(e).__name__}: {e}")
            _write_frame(out, reply)
            continue
        try:
            reply = ("ok", fly(cache, req["sample"], req["controller"], req["cfg"]))
        except Exception as e:  # this run's failure, recorded by the worker; fresh FMUs for the next
            msgs = [m for n in ("plant", "controller", "command") for m in fmu_loop.LOG.messages(n, status=3)]
            reply = ("error", f"{type(e).__name__}: {e}" + (f" ({msgs[-1]})" if msgs else ""))
            for f in cache.values():
                try:
                    f.close()
                except Exception:
                    pass
            cache = {}
        fmu_loop.LOG.lines.clear()
        _write_frame(out, reply)


class ChildStartError(RuntimeError):
    """The worker's child process could not be started (it died or failed to load the FMUs before
    answering): a failure of the worker, not of a run, so the task fails and the client retries
    it elsewhere or leaves it for --resume; never a result row."""


class _Child:
    """A worker's child process running :func:`serve`, with a timeout per request. The timeout
    clock of a run starts only once the child has answered its startup request (Python started,
    the package imported, the run's FMUs loaded), so a slow start on a loaded machine is never a
    run's ``timeout``."""

    def __init__(self) -> None:
        self.proc: Optional[subprocess.Popen[bytes]] = None
        self.err: Optional[IO[bytes]] = None

    def _start(self, warm: list[tuple[str, str]]) -> None:
        self.err = tempfile.TemporaryFile()
        self.proc = subprocess.Popen([sys.executable, "-c", "from waverider.campaign import serve; serve()"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.err,
                                     env=dict(os.environ, **{PARENT_ENV: str(os.getpid())}))
        status, payload = self._exchange({"warm": warm}, None)
        if status != "ok":
            self.kill()
            raise ChildStartError(f"the worker's run process did not start: {payload}")

    def kill(self) -> None:
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None

    def _stderr_tail(self) -> str:
        assert self.err is not None, "called after _start"
        try:
            self.err.seek(0)
            lines = [s for s in self.err.read().decode(errors="replace").splitlines() if s.strip()]
            return lines[-1][-300:] if lines else ""
        except (OSError, ValueError):
            return ""

    def call(self, req: Any, timeout: Optional[float], warm: Iterable[tuple[str, str]] = ()) -> Reply:
        """("ok", row) | ("error", message) | ("timeout", message). Starts the child first if
        there is none (``warm``: the (FMU, instance) pairs it loads before answering); raises
        :class:`ChildStartError` if that fails."""
        if self.proc is None or self.proc.poll() is not None:
            self._start(list(warm))
        return self._exchange(req, timeout)

    def _exchange(self, req: Any, timeout: Optional[float]) -> Reply:
        assert self.proc is not None and self.proc.stdin is not None and self.proc.stdout is not None, "started"
        t0 = time.monotonic()
        try:
            _write_frame(self.proc.stdin, req)
        except BrokenPipeError:
            return self._died()
        fd = self.proc.stdout.fileno()
        buf = b""
        need = 8
        while len(buf) < need:
            left = None if timeout is None else timeout - (time.monotonic() - t0)
            if left is not None and left <= 0:
                self.kill()
                return ("timeout", f"no result within --run-timeout {timeout:g} s; the run's process was killed")
            r, _, _ = select.select([fd], [], [], left)
            if not r:
                continue
            chunk = os.read(fd, max(65536, need - len(buf)))
            if not chunk:
                return self._died()
            buf += chunk
            if need == 8 and len(buf) >= 8:
                need = 8 + struct.unpack("<Q", buf[:8])[0]
        reply: Reply = pickle.loads(buf[8:need])
        return reply

    def _died(self) -> Reply:
        assert self.proc is not None, "called while the child runs"
        code = self.proc.wait()
        tail = self._stderr_tail()
        self.proc = None
        how = f"signal {_signame(-code)}" if code < 0 else f"exit status {code}"
        return ("error", f"the run's process died ({how}) inside the FMU run" + (f": {tail}" if tail else ""))


def _signame(n: int) -> str:
    import signal
    try:
        return signal.Signals(n).name
    except ValueError:
        return str(n)


_CHILDREN: dict[int, _Child] = {}
_LOCK = threading.Lock()


def _child() -> _Child:
    with _LOCK:
        return _CHILDREN.setdefault(threading.get_ident(), _Child())


def _warm_list(controllers: Sequence[str], scenario: str) -> list[tuple[str, str]]:
    """The (FMU, instance name) pairs a child loads at its start (as :func:`fly` names them)."""
    return ([("HypersonicVehicle", "plant")] + [(c, "controller") for c in controllers]
            + ([("Command", "command")] if scenario == "track" else []))


def run_sample(sample: Sample, controllers: Sequence[str], cfg: RunConfig) -> list[Row]:
    """The Dask task: fly one sample with each of `controllers` in this worker's child process.
    Never raises for a run: a failed run is a row with verdict "error" or "timeout". Raises
    :class:`ChildStartError` when the child process cannot be started (a worker's failure)."""
    child = _child()
    warm = _warm_list(controllers, cfg["scenario"])
    if any(k == "task" for c in controllers for k in _faults(cfg, sample["sample"], c)):
        raise RuntimeError(f"test fault: the task of sample {sample['sample']} fails")  # not a run's failure
    out: list[Row] = []
    for name in controllers:
        trace = cfg.get("trace")
        if trace:
            fd = os.open(trace, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            try:
                os.write(fd, f"{cfg.get('session', '-')} {sample['sample']} {name}\n".encode())
            finally:
                os.close(fd)
        status, payload = child.call({"sample": sample, "controller": name, "cfg": cfg}, cfg.get("timeout"), warm)
        out.append(payload if status == "ok" else failed_row(sample, name, cfg["scenario"], status, payload))
    return out


def failed_row(sample: Sample, controller: str, scenario: str, verdict: str, message: str) -> Row:
    row: Row = dict(sample, controller=controller, verdict=verdict, diverged_at=None, reason=message,
                    peak_alpha_error=None, e_final=None)
    if scenario == "track":
        row.update(v_error=None, h_error=None)
    return row
