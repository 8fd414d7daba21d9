"""The campaign's shared types, at the bottom of waverider.campaign (it imports none of the
package's modules): a parameter's distribution, a sample, a result row, the draws, a resolved
campaign and what a worker needs for a run."""
from __future__ import annotations

from typing import Any, Literal, Optional, TypedDict

import numpy.typing as npt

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
#: How a campaign's runs are flown (:data:`ENGINES`): the library's loop or the FMUs in fmpy.
Engine = Literal["native", "fmu"]


class Campaign(TypedDict):
    """A resolved campaign (:func:`resolve`): the spec with the overrides and the defaults."""
    runs: int
    seed: int
    scenario: str
    controllers: list[str]
    parameters: dict[str, Distribution]
    duration: float
    step: float
    engine: str  # "native" or "fmu" (not part of the campaign's identity: both give the same rows)


class _RunConfigRequired(TypedDict):
    duration: float
    step: float
    scenario: str


class RunConfig(_RunConfigRequired, total=False):
    """What a worker needs besides the sample and the controller (sent with each task)."""
    engine: str  # "native" (default) or "fmu"
    timeout: Optional[float]  # --run-timeout, s
    session: str  # the client's ResultStore session (trace lines)
    fault: Optional[str]  # WAVERIDER_CAMPAIGN_FAULT (test hook)
    trace: Optional[str]  # WAVERIDER_CAMPAIGN_TRACE (test hook)
