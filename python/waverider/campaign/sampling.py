"""The campaign's samples (the package docstring's "Sampling"): a function of (spec, seed, runs)
alone, one vector of draws per parameter in the spec's order, sample i the element i of each."""
from __future__ import annotations

from typing import Any, Mapping, Optional

import numpy as np
import numpy.typing as npt

from ._types import Arrays, Distribution, Sample
from .spec import DEFAULT_SPEC, load_spec



def draw_arrays(parameters: Mapping[str, Distribution], n: int, seed: int) -> Arrays:
    """The campaign's samples as one array per parameter (see the package docstring)."""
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
