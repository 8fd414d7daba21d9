"""The campaign specification (the package docstring's "What is flown"): the TOML file's keys and
distributions, their checks (the structure here, the ranges asked of the library:
:func:`check_ranges`), and :func:`resolve`, the campaign the client flies (the spec with the
command line's overrides and the library's defaults)."""
from __future__ import annotations

import functools
import math
import os
import pathlib
import sys
from typing import Any, Mapping, Optional

import numpy as np

from waverider import fmu as fmu_loop

from ._types import Arrays, Campaign, Distribution

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python < 3.11
    import tomli as tomllib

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
#: How the runs are flown: "native", the library's loop (waverider._native._NativeCampaign, no
#: FMU loaded for the flights), or "fmu", the FMUs in fmpy's Gauss-Seidel loop (waverider.fmu.run).
#: Both give the same rows (tests/python/test_campaign_engines.py); the column ``engine`` says which.
ENGINES = ("native", "fmu")
#: The plant FMU's start values a spec may sample (besides the model parameters): the library's
#: (mach0, h0 and the perturbation dv0 .. dtheta0 of ``waverider scenario --json``).
START_PARAMS = tuple(fmu_loop.nominal_start_values())
#: Distribution -> its keys.
DISTRIBUTIONS = {"normal": ("mean", "sd"), "truncated_normal": ("mean", "sd", "low", "high"),
                 "uniform": ("low", "high"), "fixed": ("value",)}
SPEC_KEYS = ("seed", "scenario", "engine", "controllers", "duration", "step", "parameters")
#: Today's campaign, shipped with the package (python/waverider/campaigns/default.toml;
#: examples/campaigns/default.toml links to it).
DEFAULT_SPEC = pathlib.Path(__file__).resolve().parent.parent / "campaigns" / "default.toml"


class SpecError(ValueError):
    """A bad campaign specification; ``key`` is the offending key (dotted)."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(f"{key} {message}" if key.startswith("--") else f"{key}: {message}")
        self.key = key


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
    if "engine" in raw:
        spec["engine"] = parse_engine(raw["engine"], "engine")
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


def parse_engine(v: Any, key: str = "--engine") -> str:
    """The engine of a spec or of ``--engine``: one of :data:`ENGINES`."""
    if v not in ENGINES:
        raise SpecError(key, f"unknown engine {v!r}; allowed: {', '.join(ENGINES)}")
    return str(v)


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
            scenario: Optional[str] = None, duration: Optional[float] = None, engine: Optional[str] = None) -> Campaign:
    """The campaign: the spec with the command line's overrides and the library's defaults."""
    c: dict[str, Any] = {"runs": int(runs), "seed": spec.get("seed", 1) if seed is None else seed,
                         "scenario": scenario or spec.get("scenario", "regulate"),
                         "controllers": controllers or spec.get("controllers", list(CONTROLLERS)),
                         "parameters": spec["parameters"]}
    d = scenario_defaults(c["scenario"])
    c["duration"] = float(duration if duration is not None else spec.get("duration", d["duration"]))
    c["step"] = float(spec.get("step", d["step"]))
    # Not a range of the run settings (a shorter run is a valid run and `waverider simulate` flies
    # it): a campaign's rows are verdicts, and the verdict rule (the library's, read from it here)
    # compares the last two windows, so a campaign horizon must hold two.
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
                    parameters=c["parameters"], duration=c["duration"], step=c["step"],
                    engine=parse_engine(engine) if engine is not None else spec.get("engine", "native"))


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
