"""One flight and the worker's child process (the package docstring's "Scenarios", "Verdicts" and
"Faults"): :func:`fly` flies one (sample, controller) with the campaign's engine (natively, or on
cached FMU instances) and reduces it to its row as it goes; :func:`serve` is the child process that
flies them (started as ``from waverider.campaign import serve; serve()``), :class:`_Child` the
worker's end of its pipe (length-prefixed pickles, a timeout per run) and :func:`run_block` the
Dask task (a block of samples), which never raises for a run."""
from __future__ import annotations

import os
import pickle
import re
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


#: What a track run's row says when the plant has no trim along the reference (then the run keeps
#: the settle verdict).
_PATH_FAILED = "tracking verdict: {}; the run keeps the settle verdict about its start trim"


def _fmi_message(msg: str) -> str:
    """An FMU's log line without the FMI function that logged it ("fmi2DoStep: ..."), so that a
    row's reason is the library's message whichever engine flew the run."""
    return re.sub(r"^fmi[23][A-Za-z]+: ", "", msg)


def _blank(sample: Sample, controller: str, scenario: str, engine: str) -> Row:
    row: Row = dict(sample, controller=controller, verdict="", diverged_at=None, reason="", peak_alpha_error=None,
                    e_final=None)
    if scenario == "track":
        row.update(v_error=None, h_error=None)
    row["engine"] = engine
    return row


def _judged(row: Row, out: Mapping[str, Any]) -> Row:
    """The verdict columns of a flown run from its reduction (``waverider._native._RunReducer``'s
    or ``_NativeCampaign.fly``'s answer): the one mapping both engines use."""
    row["verdict"] = out["verdict"]
    row["peak_alpha_error"] = out["peak_alpha_error"]
    row["e_final"] = out["e_final"]  # regulate: from the plant's initial trim; track: from x_r(T)
    if out["diverged_at"] is not None:
        row["diverged_at"] = out["diverged_at"]
        row["reason"] = out["reason"]
    if out["path_error"] is not None:
        row["reason"] = (row["reason"] + "; " if row["reason"] else "") + _PATH_FAILED.format(out["path_error"])
    if "v_error" in row:
        row["v_error"], row["h_error"] = out["v_error"], out["h_error"]
    return row


def _model_params(params: Mapping[str, Any]) -> dict[str, Any]:
    real, discrete = model_parameter_names()
    return {k: v for k, v in params.items() if k in real or k in discrete}


def _apply_faults(cfg: RunConfig, sample_id: int, controller: str, error: Any) -> None:
    """The test hooks of WAVERIDER_CAMPAIGN_FAULT (the package docstring); `error()` makes the
    engine's own real error."""
    for kind in _faults(cfg, sample_id, controller):
        if kind == "hang":
            time.sleep(1e6)
        elif kind == "delay":
            time.sleep(0.5)  # then flies as usual (the fault tests' way to keep a campaign running)
        elif kind == "crash":
            import ctypes
            ctypes.string_at(0)  # a segmentation fault in this process
        elif kind == "error":
            error()


def _native_engine(cache: dict[str, Any]) -> Any:
    if "native" not in cache:
        from waverider import _native
        cache["native"] = _native._NativeCampaign()
    return cache["native"]


def fly(cache: dict[str, Any], sample: Sample, controller: str, cfg: RunConfig) -> Row:
    """Fly one (sample, controller) with the campaign's engine (``cfg["engine"]``, default
    native): natively (the controllers designed once per process) or on the cached FMU instances
    (loaded on first use, fmi2Reset between runs); returns the result row, reduced to the verdict
    columns as the rows are produced. Engine errors propagate (the caller records them)."""
    engine = cfg.get("engine", "native")
    row = _blank(sample, controller, cfg["scenario"], engine)
    if engine == "native":
        return _fly_native(cache, sample, controller, cfg, row)
    if engine != "fmu":
        raise ValueError(f"engine {engine!r}: expected native or fmu")
    return _fly_fmu(cache, sample, controller, cfg, row)


def _fly_native(cache: dict[str, Any], sample: Sample, controller: str, cfg: RunConfig, row: Row) -> Row:
    eng = _native_engine(cache)
    params = {k: v for k, v in sample.items() if k != "sample"}
    defaults = scenario_defaults(cfg["scenario"])["start"]
    start = {k: params.get(k, v) for k, v in defaults.items()}
    # The "error" hook: a plant the native engine refuses (m = -1), a real ValueError of its own.
    _apply_faults(cfg, sample["sample"], controller,
                  lambda: eng.fly(controller, {"m": -1.0}, start, cfg["scenario"], cfg["duration"], cfg["step"]))
    out = eng.fly(controller, _model_params(params), start, cfg["scenario"], cfg["duration"], cfg["step"])
    if out["status"] != "ok":
        row.update(verdict=out["status"], reason=out["message"])
        return row
    return _judged(row, out)


def _fly_fmu(cache: dict[str, Any], sample: Sample, controller: str, cfg: RunConfig, row: Row) -> Row:
    from fmpy.fmi1 import FMICallException
    from waverider import _native
    duration, step, scenario = cfg["duration"], cfg["step"], cfg["scenario"]
    params = {k: v for k, v in sample.items() if k != "sample"}
    plant = _fmu(cache, "HypersonicVehicle", "plant")
    start = dict(scenario_defaults(scenario)["start"], **params)
    try:
        plant.restart(start)
    except FMICallException:
        msgs = fmu_loop.LOG.messages("plant", status=3)
        why = _fmi_message(msgs[-1]) if msgs else "plant initialization failed"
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
    _apply_faults(cfg, sample["sample"], controller, lambda: plant.set("phi", -1.0))  # fmi2Error, its message

    # The rows go to the library's reducer as they are produced (the verdicts' rows only; for
    # track the reference path x_r(t) row by row), so a long horizon costs no memory.
    def reducer(x_trim: npt.NDArray[np.float64]) -> Any:
        if command is None:
            return _native._RunReducer(list(x_trim), duration)
        return _native._RunReducer(list(x_trim), duration, _model_params(params), start["mach0"], start["h0"])

    r = fmu_loop.run(plant, ctrl, step, duration, stop_at_threshold=True, command=command, reduce=reducer)
    d = r["discard"]
    out = r["reduced"].finish(None if d is None else float(d["time"]),
                              None if d is None else _fmi_message(d.get("message") or "fmi2Discard"))
    return _judged(row, out)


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
    cache: dict[str, Any] = {}
    while True:
        req = _read_frame(inp)
        if req is None:
            return
        if req == "ping":  # the protocol's own cost (examples/bench_campaign.py)
            _write_frame(out, ("ok", None))
            continue
        if isinstance(req, dict) and "warm" in req:  # the child's startup: load the FMUs or design
            try:                                        # the native engine's controllers, then answer
                for name, instance in req["warm"]:
                    if name == "native":
                        _native_engine(cache).design(instance)
                    else:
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
            for k, f in cache.items():
                try:
                    if k != "native":
                        f.close()
                except Exception:
                    pass
            cache = {k: f for k, f in cache.items() if k == "native"}  # its designs are not a run's state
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


def _warm_list(controllers: Sequence[str], scenario: str, engine: str = "native") -> list[tuple[str, str]]:
    """What a child prepares at its start (as :func:`fly` names them): the (FMU, instance name)
    pairs it loads, or ("native", controller) for each controller the native engine designs."""
    if engine == "native":
        return [("native", c) for c in controllers]
    return ([("HypersonicVehicle", "plant")] + [(c, "controller") for c in controllers]
            + ([("Command", "command")] if scenario == "track" else []))


def run_block(samples: Sequence[Sample], controllers: Sequence[str], cfg: RunConfig) -> tuple[list[Row], float]:
    """The Dask task: fly a block of samples, each with every one of `controllers`, in this
    worker's child process, one run per request (so a run that hangs or crashes costs that run
    only); returns the rows and the seconds the block took (the client sizes its next blocks
    from it). Never raises for a run: a failed run is a row with verdict "error" or "timeout".
    Raises :class:`ChildStartError` when the child process cannot be started (a worker's
    failure), and for the test hook ``task``: then the whole block is lost, never a result."""
    t0 = time.perf_counter()
    child = _child()
    warm = _warm_list(controllers, cfg["scenario"], cfg.get("engine", "native"))
    for sample in samples:
        if any(k == "task" for c in controllers for k in _faults(cfg, sample["sample"], c)):
            raise RuntimeError(f"test fault: the task of sample {sample['sample']} fails")  # not a run's failure
    out: list[Row] = []
    for sample in samples:
        for name in controllers:
            trace = cfg.get("trace")
            if trace:
                fd = os.open(trace, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
                try:
                    os.write(fd, f"{cfg.get('session', '-')} {sample['sample']} {name}\n".encode())
                finally:
                    os.close(fd)
            status, payload = child.call({"sample": sample, "controller": name, "cfg": cfg}, cfg.get("timeout"), warm)
            out.append(payload if status == "ok" else failed_row(sample, name, cfg["scenario"], status, payload,
                                                                 cfg.get("engine", "native")))
    return out, time.perf_counter() - t0


def run_sample(sample: Sample, controllers: Sequence[str], cfg: RunConfig) -> list[Row]:
    """One sample's block (:func:`run_block`), its rows only."""
    return run_block([sample], controllers, cfg)[0]


def failed_row(sample: Sample, controller: str, scenario: str, verdict: str, message: str,
               engine: str = "native") -> Row:
    row = _blank(sample, controller, scenario, engine)
    row.update(verdict=verdict, reason=message)
    return row
