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

#: Today's controllers (the default of the default spec).
CONTROLLERS = ["LqrRigid", "LqrFlexible"]
#: The controller FMUs the campaign can fly (whether one follows v_ref, h_ref is its own: the
#: Command FMU's outputs are connected to it by name by waverider.fmu.run).
KNOWN_CONTROLLERS = ("LqrRigid", "LqrFlexible", "LqiScheduled")
#: The controller FMUs as ``waverider simulate --controller`` names them (the run settings).
_RUN_CONTROLLER = {"LqrRigid": "rigid", "LqrFlexible": "flexible", "LqiScheduled": "lqi-scheduled"}
#: A placeholder command that makes a tracking run's settings (its targets are the scenario's).
_TRACK_COMMAND = "1:2400:26000"
SCENARIOS = ("regulate", "track")
#: The plant FMU's start values a spec may sample (besides the model parameters): the library's
#: (mach0, h0 and the perturbation dv0 .. dtheta0 of ``waverider scenario --json``).
START_PARAMS = tuple(fmu_loop.nominal_start_values())
#: Distribution -> its keys.
DISTRIBUTIONS = {"normal": ("mean", "sd"), "truncated_normal": ("mean", "sd", "low", "high"),
                 "uniform": ("low", "high"), "fixed": ("value",)}
VERDICTS = ["converged", "diverged", "bounded", "no trim", "error", "timeout"]
SPEC_KEYS = ("seed", "scenario", "controllers", "duration", "step", "parameters")
#: Today's campaign, shipped with the package (examples/campaigns/default.toml links to it).
DEFAULT_SPEC = pathlib.Path(__file__).resolve().parent / "campaigns" / "default.toml"
RESULTS = "results.parquet"
MANIFEST = "campaign.json"
CSV_LIMIT = 10_000
#: How often the client submits a sample's task again after the task itself failed (not a run).
RESUBMITS = 2
Z95 = 1.959963984540054  # the 97.5 % quantile of the standard normal

#: One parameter's distribution (:func:`parse_distribution`): ``"dist"`` (a key of
#: DISTRIBUTIONS) and that distribution's keys, floats (a discrete parameter's fixed ``value``
#: is an int).
Distribution = dict[str, Any]
#: One sample (:func:`sample`): ``"sample"`` (its id, an int) and each parameter's value.
Sample = dict[str, Any]
#: One run's result row (:func:`fly`, :func:`failed_row`): the sample, ``controller``,
#: ``verdict``, ``diverged_at``, ``reason``, ``peak_alpha_error``, ``e_final`` (+ ``v_error``,
#: ``h_error`` for ``track``); the columns of :func:`columns`.
Row = dict[str, Any]
#: The arrays of the draws, one per parameter (:func:`draw_arrays`).
Arrays = dict[str, npt.NDArray[Any]]
#: The keys of a campaign, in the order of its record DIR/campaign.json.
CampaignKey = Literal["runs", "seed", "scenario", "controllers", "duration", "step", "parameters"]


class Campaign(TypedDict):
    """A resolved campaign (:func:`resolve`): the spec with the overrides and the defaults."""
    runs: int
    seed: int
    scenario: str
    controllers: list[str]
    parameters: dict[str, Distribution]
    duration: float
    step: float


class _RunConfigRequired(TypedDict):
    duration: float
    step: float
    scenario: str


class RunConfig(_RunConfigRequired, total=False):
    """What a worker needs besides the sample and the controller (sent with each task)."""
    timeout: Optional[float]  # --run-timeout, s
    session: str  # the client's ResultStore session (trace lines)
    fault: Optional[str]  # WAVERIDER_CAMPAIGN_FAULT (test hook)
    trace: Optional[str]  # WAVERIDER_CAMPAIGN_TRACE (test hook)


#: A request to a worker's child process (:func:`serve`) and its answer (status, payload).
Reply = tuple[str, Any]


class SpecError(ValueError):
    """A bad campaign specification; ``key`` is the offending key (dotted)."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(f"{key} {message}" if key.startswith("--") else f"{key}: {message}")
        self.key = key


# --------------------------------------------------------------------------------------------
# The specification


def _number(key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SpecError(key, f"expected a finite number, got {v!r}")
    return float(v)


@functools.lru_cache(maxsize=None)
def model_parameter_names() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The model parameters of MODEL.md §11 by name, as the library lists them (real ones, then
    the discrete ``modes`` and ``elastic_coupling``)."""
    import waverider
    p = waverider.Vehicle().params
    return (tuple(k for k, v in p.items() if isinstance(v, float)),
            tuple(k for k, v in p.items() if not isinstance(v, float)))


def parse_distribution(key: str, d: Any) -> Distribution:
    """One parameter's distribution from the spec (a table with ``dist``, or a number = fixed)."""
    if isinstance(d, (int, float)) and not isinstance(d, bool):
        return {"dist": "fixed", "value": _number(key, d)}
    if not isinstance(d, dict):
        raise SpecError(key, f"expected a number or a table {{dist = ..., ...}}, got {d!r}")
    kind = d.get("dist")
    if kind not in DISTRIBUTIONS:
        raise SpecError(f"{key}.dist", f"unknown distribution {kind!r}; allowed: {', '.join(DISTRIBUTIONS)}")
    need = DISTRIBUTIONS[kind]
    for k in d:
        if k != "dist" and k not in need:
            raise SpecError(f"{key}.{k}", f"not a key of a {kind} distribution (its keys: {', '.join(need)})")
    out: Distribution = {"dist": kind}
    for k in need:
        if k not in d:
            raise SpecError(f"{key}.{k}", f"missing: a {kind} distribution needs {', '.join(need)}")
        out[k] = _number(f"{key}.{k}", d[k])
    if "sd" in out and not out["sd"] > 0:
        raise SpecError(f"{key}.sd", f"must be > 0, got {out['sd']!r} (a parameter that does not vary is dist = \"fixed\")")
    if "low" in out and not out["low"] < out["high"]:
        raise SpecError(f"{key}.high", f"must be > low ({out['low']!r}), got {out['high']!r}")
    if kind == "truncated_normal":
        from scipy.stats import norm
        a, b = (out["low"] - out["mean"]) / out["sd"], (out["high"] - out["mean"]) / out["sd"]
        if not norm.cdf(b) - norm.cdf(a) > 1e-12 and not norm.sf(a) - norm.sf(b) > 1e-12:
            raise SpecError(key, f"[low, high] = [{out['low']!r}, {out['high']!r}] holds no probability of "
                                 f"N({out['mean']!r}, {out['sd']!r}^2)")
    return out


def parse_spec(raw: Any, source: str = "spec") -> dict[str, Any]:
    """Check a spec (the dict of a TOML file) for structure and distributions; returns the
    normalized spec. Ranges are checked by :func:`check_ranges`."""
    if not isinstance(raw, dict):
        raise SpecError(source, "expected a table")
    for k in raw:
        if k not in SPEC_KEYS:
            raise SpecError(k, f"unknown key; allowed: {', '.join(SPEC_KEYS)}")
    spec: dict[str, Any] = {}
    if "seed" in raw:
        s = raw["seed"]
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise SpecError("seed", f"expected an integer >= 0, got {s!r}")
        spec["seed"] = s
    if "scenario" in raw:
        if raw["scenario"] not in SCENARIOS:
            raise SpecError("scenario", f"unknown scenario {raw['scenario']!r}; allowed: {', '.join(SCENARIOS)}")
        spec["scenario"] = raw["scenario"]
    if "controllers" in raw:
        spec["controllers"] = parse_controllers(raw["controllers"], "controllers")
    for k in ("duration", "step"):
        if k in raw:
            spec[k] = _number(k, raw[k])
    params = raw.get("parameters", {})
    if not isinstance(params, dict):
        raise SpecError("parameters", "expected a table of parameter = distribution")
    real, discrete = model_parameter_names()
    known = list(real) + list(START_PARAMS)
    spec["parameters"] = {}
    for name, d in params.items():
        key = f"parameters.{name}"
        if name in discrete:
            def is_int(v: Any) -> bool:
                return isinstance(v, int) and not isinstance(v, bool)
            if not is_int(d) and not (isinstance(d, dict) and set(d) == {"dist", "value"} and d["dist"] == "fixed"
                                      and is_int(d["value"])):
                raise SpecError(key, f"{name} is discrete: only a fixed integer (the plant FMU's value: {name} = N or "
                                     f"{{dist = \"fixed\", value = N}}) is allowed, got {d!r}")
            spec["parameters"][name] = {"dist": "fixed", "value": int(d if isinstance(d, int) else d["value"])}
            continue
        if name not in known:
            raise SpecError(key, f"unknown parameter; allowed: {', '.join(known + list(discrete))}")
        spec["parameters"][name] = parse_distribution(key, d)
    return spec


def parse_controllers(v: Any, key: str = "--controllers") -> list[str]:
    names = [s.strip() for s in v.split(",")] if isinstance(v, str) else v
    if not isinstance(names, list) or not names or not all(isinstance(s, str) and s for s in names):
        raise SpecError(key, f"expected a non-empty list of controller names, got {v!r}")
    for s in names:
        if s not in KNOWN_CONTROLLERS:
            raise SpecError(key, f"unknown controller {s!r}; allowed: {', '.join(KNOWN_CONTROLLERS)}")
    if len(set(names)) != len(names):
        raise SpecError(key, f"a controller is listed twice: {names}")
    return names


def load_spec(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and check a TOML spec file (structure and distributions)."""
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except OSError as e:
        raise SpecError(str(path), f"cannot read: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise SpecError(str(path), f"not valid TOML: {e}") from None
    return parse_spec(raw, str(path))


def scenario_defaults(scenario: str) -> dict[str, Any]:
    """The library's start values, horizon and step of a scenario (``waverider scenario --json``)."""
    sc = fmu_loop.scenario()
    if scenario == "track":
        a = sc["track"]["a"]
        return {"start": {"mach0": a["mach"], "h0": a["altitude"], **a["perturbation"]}, "duration": a["horizon"],
                "step": sc["step"]}
    return {"start": fmu_loop.nominal_start_values(), "duration": sc["duration"], "step": sc["step"]}


def resolve(spec: Mapping[str, Any], runs: int, seed: Optional[int] = None, controllers: Optional[list[str]] = None,
            scenario: Optional[str] = None, duration: Optional[float] = None) -> Campaign:
    """The campaign: the spec with the command line's overrides and the library's defaults."""
    c: dict[str, Any] = {"runs": int(runs), "seed": spec.get("seed", 1) if seed is None else seed,
                         "scenario": scenario or spec.get("scenario", "regulate"),
                         "controllers": controllers or spec.get("controllers", list(CONTROLLERS)),
                         "parameters": spec["parameters"]}
    d = scenario_defaults(c["scenario"])
    c["duration"] = float(duration if duration is not None else spec.get("duration", d["duration"]))
    c["step"] = float(spec.get("step", d["step"]))
    window = fmu_loop.rule("settle")["window"]
    if not c["duration"] >= 2 * window:
        raise SpecError("--duration" if duration is not None else "duration", f"must be >= {2 * window:g} s (the verdict compares the last two {window:g} s "
                                    f"windows), got {c['duration']!r}")
    # The run settings of every flight, checked by the library's one validate() before any run
    # (its ranges: the step, a horizon of at most 1e8 steps, the controller's settings).
    import waverider
    for name in c["controllers"]:
        try:
            waverider.validate_run(controller=_RUN_CONTROLLER.get(name), duration=c["duration"], step=c["step"],
                                   command=_TRACK_COMMAND if c["scenario"] == "track" and name == "LqiScheduled" else None)
        except ValueError as e:
            key = str(e).split(" ", 1)[0]
            cli_key = "--duration" if key == "duration" and duration is not None else key
            raise SpecError(cli_key, str(e).split(" ", 1)[1] if " " in str(e) else str(e)) from None
    return Campaign(runs=c["runs"], seed=c["seed"], scenario=c["scenario"], controllers=c["controllers"],
                    parameters=c["parameters"], duration=c["duration"], step=c["step"])


class _RangeCheck:
    """Whether a value is allowed for a parameter, asked of the library: the plant FMU's own
    fmi2SetReal/fmi2SetInteger check (the model parameters' ranges and the start values'),
    on a scratch instance reset after each question."""

    def __init__(self) -> None:
        self.fmu = fmu_loop.Fmu("HypersonicVehicle", instance_name="spec-check")
        self.fmu.slave.reset()

    def __call__(self, name: str, value: Any) -> Optional[str]:
        from fmpy.fmi1 import FMICallException
        try:
            self.fmu.set(name, value)
            return None
        except FMICallException:
            msgs = fmu_loop.LOG.messages("spec-check", status=3)
            return msgs[-1] if msgs else f"{name} = {value!r} is refused by the plant FMU"
        finally:
            self.fmu.slave.reset()

    def close(self) -> None:
        self.fmu.close()


def check_ranges(parameters: Mapping[str, Distribution], arrays: Arrays) -> None:
    """Refuse values outside a parameter's range (the library's): the bounds of a uniform or
    truncated normal, a fixed value, the mean of a normal and, for every distribution, the
    smallest and largest value drawn (the ranges are intervals); then, per sample, the model
    parameters together (``waverider.Vehicle``: the cross-parameter conditions, e.g.
    L_v - L_f - L_a > 0)."""
    import waverider
    check = _RangeCheck()
    try:
        for name, d in parameters.items():
            key = f"parameters.{name}"
            for k in ("low", "high", "value", "mean"):
                if k in d:
                    why = check(name, d[k])
                    if why:
                        raise SpecError(f"{key}.{k}", f"{d[k]!r} is outside the parameter's range: {why}")
            a = arrays[name]
            for what, i in (("smallest", int(np.argmin(a))), ("largest", int(np.argmax(a)))):
                why = check(name, a[i].item())
                if why:
                    raise SpecError(key, f"the {what} value drawn (sample {i}: {a[i].item()!r}) is outside the parameter's "
                                         f"range: {why}; narrow the distribution (e.g. a truncated_normal)")
    finally:
        check.close()
    real, _ = model_parameter_names()
    model = [k for k in parameters if k in real and parameters[k]["dist"] != "fixed"]
    fixed = {k: parameters[k]["value"] for k in parameters if k in real and parameters[k]["dist"] == "fixed"}
    if model or fixed:
        n = len(next(iter(arrays.values())))
        for i in range(n if model else 1):
            try:
                # Real parameters only (the stub's int modes / str elastic_coupling are not among them).
                drawn: dict[str, Any] = {k: float(arrays[k][i]) for k in model}
                waverider.Vehicle(**fixed, **drawn)
            except ValueError as e:
                what = ", ".join(f"{k} = {v!r}" for k, v in drawn.items())
                raise SpecError("parameters", f"sample {i} ({what}) is not a valid plant: {e}") from None


# --------------------------------------------------------------------------------------------
# Sampling


def draw_arrays(parameters: Mapping[str, Distribution], n: int, seed: int) -> Arrays:
    """The campaign's samples as one array per parameter (see the module docstring)."""
    rng = np.random.default_rng(seed)
    out: Arrays = {}
    for name, d in parameters.items():
        kind = d["dist"]
        if kind == "normal":
            out[name] = rng.normal(d["mean"], d["sd"], n)
        elif kind == "uniform":
            out[name] = rng.uniform(d["low"], d["high"], n)
        elif kind == "truncated_normal":
            from scipy.stats import truncnorm
            u = rng.uniform(0.0, 1.0, n)
            a, b = (d["low"] - d["mean"]) / d["sd"], (d["high"] - d["mean"]) / d["sd"]
            out[name] = np.clip(truncnorm.ppf(u, a, b, loc=d["mean"], scale=d["sd"]), d["low"], d["high"])
        else:
            v = d["value"]
            out[name] = np.full(n, v, dtype=np.int64 if isinstance(v, int) else np.float64)
    return out


def sample(arrays: Mapping[str, npt.NDArray[Any]], i: int) -> Sample:
    """Sample i as a dict {"sample": i, parameter: value, ...}."""
    return {"sample": int(i), **{k: a[i].item() for k, a in arrays.items()}}


def draw(n: int, seed: int, parameters: Optional[Mapping[str, Distribution]] = None) -> list[Sample]:
    """The samples of a campaign as a list of dicts (default: the default spec's parameters)."""
    if parameters is None:
        parameters = load_spec(DEFAULT_SPEC)["parameters"]
    arrays = draw_arrays(parameters, n, seed)
    return [sample(arrays, i) for i in range(n)]


# --------------------------------------------------------------------------------------------
# One flight (in a worker's child process)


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


# --------------------------------------------------------------------------------------------
# Results


def columns(campaign: Campaign) -> list[str]:
    cols = ["sample", "controller", *campaign["parameters"], "verdict", "diverged_at", "reason", "peak_alpha_error",
            "e_final"]
    return cols + (["v_error", "h_error"] if campaign["scenario"] == "track" else [])


def _schema(campaign: Campaign) -> pyarrow.Schema:
    import pyarrow as pa
    types = {"sample": pa.int64(), "controller": pa.string(), "verdict": pa.string(), "reason": pa.string()}
    for k, d in campaign["parameters"].items():
        types[k] = pa.int64() if isinstance(d.get("value"), int) else pa.float64()
    return pa.schema([(c, types.get(c, pa.float64())) for c in columns(campaign)])


def _fsync_dir(path: str | os.PathLike[str]) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class ResultsError(RuntimeError):
    """A results directory that is not one campaign's (e.g. repeated keys)."""


def lock_campaign(out: str | os.PathLike[str]) -> IO[str]:
    """Hold an exclusive lock on DIR/.campaign.lock (fcntl.flock, non-blocking) for the rest of
    the client's life (returns the open file; the lock goes with the process). Raises
    :class:`ResultsError` when another client holds it: two clients on one --out would fly and
    write the same runs."""
    import fcntl
    f = open(pathlib.Path(out) / ".campaign.lock", "a")
    try:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.close()
        raise ResultsError(f"{out} is in use by another campaign client (it holds {out}/.campaign.lock); "
                           "wait for it to end, or choose another --out") from None
    return f


class ResultStore:
    """DIR/results.parquet: an append-only Parquet dataset, one file per batch (see the module
    docstring). :meth:`add` buffers rows; :meth:`flush` makes them durable and returns how many
    it wrote (only these count as done)."""

    def __init__(self, out: str | os.PathLike[str], campaign: Campaign, batch_rows: int = 256,
                 batch_seconds: float = 2.0) -> None:
        self.dir = pathlib.Path(out) / RESULTS
        self.schema = _schema(campaign)
        self.session = uuid.uuid4().hex[:12]
        self.seq = 0
        self.buf: list[Row] = []
        self.first: Optional[float] = None
        self.batch_rows, self.batch_seconds = batch_rows, batch_seconds
        if not self.dir.is_dir():
            self.dir.mkdir(parents=True)
            _fsync_dir(self.dir.parent)  # the new directory's entry is durable too
        # A batch a killed client did not finish: never counted. No live client's (the caller
        # holds the campaign's lock, :func:`lock_campaign`).
        for p in self.dir.glob(".*.tmp"):
            p.unlink()

    def read(self) -> Optional[pandas.DataFrame]:
        """The landed rows as a pandas DataFrame (sorted by sample, controller), or None."""
        import pyarrow.parquet as pq
        if not any(self.dir.glob("*.parquet")):
            return None
        t = pq.read_table(self.dir, schema=self.schema)
        df: pandas.DataFrame = t.to_pandas().sort_values(["sample", "controller"], kind="stable").reset_index(drop=True)
        dup = df[df.duplicated(["sample", "controller"], keep=False)]
        if len(dup):
            s, c = dup.iloc[0]["sample"], dup.iloc[0]["controller"]
            raise ResultsError(f"{self.dir} holds {len(dup)} rows of repeated (sample, controller) keys, e.g. "
                               f"({s}, {c}): not written by one client at a time; remove the repeated batch files")
        return df

    def add(self, rows: Sequence[Row]) -> None:
        if rows and self.first is None:
            self.first = time.monotonic()
        self.buf.extend(rows)

    def due(self) -> bool:
        if not self.buf:
            return False
        assert self.first is not None, "set by add with the first buffered row"
        return len(self.buf) >= self.batch_rows or time.monotonic() - self.first >= self.batch_seconds

    def flush(self) -> int:
        if not self.buf:
            return 0
        import pyarrow as pa
        import pyarrow.parquet as pq
        table = pa.Table.from_pylist(self.buf, schema=self.schema)
        name = f"part-{self.session}-{self.seq:06d}.parquet"
        tmp = self.dir / f".{name}.tmp"
        with open(tmp, "wb") as f:
            pq.write_table(table, f)
            f.flush()
            os.fsync(f.fileno())
        os.rename(tmp, self.dir / name)
        _fsync_dir(self.dir)
        self.seq += 1
        n = len(self.buf)
        self.buf, self.first = [], None
        return n


def write_atomic(path: str | os.PathLike[str], text: str) -> None:
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(os.path.dirname(os.path.abspath(path)))


def export_csv(df: pandas.DataFrame, path: str | os.PathLike[str], cols: list[str]) -> None:
    """monte_carlo.csv: one row per run, sorted; missing numbers are empty (as before)."""
    import io
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(cols)
    for rec in df[cols].itertuples(index=False):
        w.writerow(["" if v is None or (isinstance(v, float) and math.isnan(v)) else v for v in rec])
    write_atomic(path, buf.getvalue())


# --------------------------------------------------------------------------------------------
# Summary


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


def main(argv: Optional[Sequence[str]] = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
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


if __name__ == "__main__":
    main()
