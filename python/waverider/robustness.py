"""Robustness analysis (issue 26): stability margins at the plant input and the LPV model of the
envelope, the Python faces of ``waverider margins`` and ``waverider lpv``.

Examples
--------
>>> import waverider
>>> m = waverider.margins(design="flexible")           # the dict of `waverider margins --json`
>>> m["sampled"]["disk"]["alpha_max"]
>>> ds = waverider.lpv(mach=(7, 9, 0.5), altitude=(24000, 30000, 1000))   # an xarray.Dataset
>>> ds.to_netcdf("lpv.nc"); waverider.robustness.to_mat(ds, "lpv.mat")
"""
from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any, Mapping, Optional, Tuple

import numpy as np

from . import _native

if TYPE_CHECKING:  # pragma: no cover
    import xarray

__all__ = ["margins", "lpv", "to_mat"]

_MODELS = ("rigid", "flexible")


def _grid(r: Any) -> Tuple[float, float, float]:
    return (float(r[0]), float(r[1]), float(r[2]))


# The library's defaults (waverider.DEFAULTS): the design condition, the margins' sampling step
# (analysis::margins::DEFAULT_STEP) and the envelope's grid (analysis::envelope::ENVELOPE_GRID),
# which waverider.envelope uses too.
_D = _native.DEFAULTS
_STEP: float = _D["margins_step"]
_GRID_MACH: Tuple[float, float, float] = _grid(_D["grid"]["mach"])
_GRID_ALTITUDE: Tuple[float, float, float] = _grid(_D["grid"]["altitude"])


def margins(
    mach: float = _D["mach"],
    altitude: float = _D["altitude"],
    design: str = "flexible",
    plant: Optional[str] = None,
    integral: bool = False,
    controller: Optional[str] = None,
    step: float = _STEP,
    params: Optional[Mapping[str, Any]] = None,
    actuators: Optional[Mapping[str, float]] = None,
) -> dict[str, Any]:
    """Stability margins at the plant input, as ``waverider margins --json`` (DESIGN.md "Margins").

    The controller (the LQR of MODEL.md (S-10.4), with ``integral=True`` the LQI, with
    ``controller="lqi-scheduled"`` the LQI gain schedule of the default grid interpolated at the
    condition) is designed on ``design`` and acts on ``plant`` (default: the design model),
    linearized about the plant's own trim; a rigid design on the flexible plant sees only the rigid
    states. Margins of the continuous loop and of the sampled-data loop (zero-order hold at
    ``step``, the plant discretized exactly, the controller applied at the samples), see
    ``src/analysis/margins.rs`` for the definitions.

    Parameters
    ----------
    mach, altitude : float
        The flight condition (``--mach``, ``--altitude``).
    design, plant : {"rigid", "flexible"}
        ``--design`` and ``--plant``.
    integral : bool
        ``--integral``: the LQI designed at the condition.
    controller : {None, "lqi-scheduled"}
        ``--controller lqi-scheduled`` (not with ``integral``).
    step : float
        ``--step``, the sampled loop's hold [s], in (0, 1].
    params : mapping, optional
        Model parameters, as ``--set name=value``.
    actuators : mapping, optional
        The actuators and input delay between controller and plant (``--actuator NAME=VALUE``;
        names ``servo_omega``, ``servo_zeta``, ``servo_rate_limit``, ``servo_limit_min``,
        ``servo_limit_max``, ``valve_tau``, ``input_delay``; the rest at their defaults). The
        loops are then broken at the controller's output; the delay enters exactly (the book's
        actuators chapter, docs/actuators.md, "Where they apply").

    Returns
    -------
    dict
        ``{"design", "plant", "controller", "mach", "altitude", "step", "note", "continuous": M,
        "sampled": M}`` with M = ``{"stable", "closed_loop_max_re" (continuous) or
        "closed_loop_spectral_radius" (sampled), "loops": [{"input", "gain_margin_db": [lower,
        upper], "phase_margin_deg", "delay_margin_s", "gain_crossover_rad_s",
        "phase_crossover_rad_s"}, ...], "disk": {"alpha_max", "gain_margin_db", "phase_margin_deg"},
        "delay_margin_both_s"}``. A margin that does not exist is None; an unstable closed loop has
        ``stable`` False and ``loops``, ``disk``, ``delay_margin_both_s`` None.

    Raises
    ------
    ValueError
        A bad argument, a condition without trim, a failed design.
    """
    for name, v in (("design", design), ("plant", plant if plant is not None else design)):
        if v not in _MODELS:
            raise ValueError(f"{name}: expected 'rigid' or 'flexible', got {v!r}")
    if controller is not None and controller != "lqi-scheduled":
        raise ValueError(f"controller: expected None or 'lqi-scheduled', got {controller!r}")
    if controller is not None and integral:
        raise ValueError("integral and controller='lqi-scheduled' exclude each other (the schedule is an LQI)")
    law = controller if controller is not None else ("lqi" if integral else "lqr")
    text = _native._margins(float(mach), float(altitude), design, plant if plant is not None else design, law,
                            float(step), dict(params) if params is not None else None,
                            dict(actuators) if actuators is not None else None)
    out: dict[str, Any] = json.loads(text)
    return out


def lpv(
    mach: Tuple[float, float, float] = _GRID_MACH,
    altitude: Tuple[float, float, float] = _GRID_ALTITUDE,
    model: str = "flexible",
    exact: bool = False,
    params: Optional[Mapping[str, Any]] = None,
) -> "xarray.Dataset":
    """The LPV model of the envelope, as ``waverider lpv`` (DESIGN.md "LPV").

    At every grid point the trim (the envelope's, by continuation down each Mach column) and the
    linearization about it, ``x' = A (x - x*) + B (u - u*)``, output ``y = C x + D u`` with
    ``C = I``, ``D = 0`` (the states). Points without a trim have ``trimmed`` False and NaN arrays.

    Parameters
    ----------
    mach, altitude : (start, stop, step)
        The grids ``--mach A:B:STEP``, ``--altitude A:B:STEP`` (defaults: the envelope's).
    model : {"flexible", "rigid"}
        ``--flexible`` (11 states) or ``--rigid`` (5).
    exact : bool
        ``--exact``: the forward-mode (dual number) Jacobian instead of MODEL.md (S-10.2) central
        differences.
    params : mapping, optional
        Model parameters, as ``--set name=value``.

    Returns
    -------
    xarray.Dataset
        Dims ``mach``, ``altitude``, ``state``, ``state_in``, ``input`` (coordinates: the grid
        values and the state/input names); variables ``A`` (mach, altitude, state, state_in),
        ``B`` (mach, altitude, state, input), ``C`` = I (state, state_in) and ``D`` = 0 (state,
        input), the same at every point, ``x_trim`` (mach, altitude, state), ``u_trim``
        (mach, altitude, input), ``trimmed`` and ``flyable`` (mach, altitude; bool: a trim exists /
        and its input lies within the controller limits), ``cause`` (mach, altitude; "" where
        trimmed). ``attrs``: ``model``, ``method``. ``ds.to_netcdf(path)`` writes NetCDF (needs
        ``h5netcdf`` or ``netCDF4``); :func:`to_mat` writes a MATLAB ``.mat``.
    """
    import xarray as xr

    d = _native._lpv(tuple(map(float, mach)), tuple(map(float, altitude)), model, bool(exact),
                     dict(params) if params is not None else None)
    states = list(d["states"])
    inputs = list(d["inputs"])
    nm, nh = len(d["mach"]), len(d["altitude"])
    cause = np.array(["" if c is None else c for c in d["cause"]], dtype=object).reshape(nm, nh).astype(str)
    grid = ("mach", "altitude")
    return xr.Dataset(
        {
            "A": (grid + ("state", "state_in"), d["A"]),
            "B": (grid + ("state", "input"), d["B"]),
            "C": (("state", "state_in"), d["C"]),
            "D": (("state", "input"), d["D"]),
            "x_trim": (grid + ("state",), d["x_trim"]),
            "u_trim": (grid + ("input",), d["u_trim"]),
            "trimmed": (grid, d["trimmed"]),
            "flyable": (grid, d["flyable"]),
            "cause": (grid, cause),
        },
        coords={"mach": d["mach"], "altitude": d["altitude"], "state": states, "state_in": states,
                "input": inputs},
        attrs={"model": d["model"], "method": d["method"],
               "description": "x' = A (x - x_trim) + B (u - u_trim), y = C x + D u with C = I, D = 0"},
    )


def to_mat(ds: "xarray.Dataset", path: str) -> None:
    """Write an :func:`lpv` Dataset to a MATLAB ``.mat`` (scipy.io.savemat) in the layout of
    MATLAB's ``ss`` model arrays.

    MATLAB puts the array dimensions after the I/O dimensions: ``A`` is written as
    n x n x Nm x Nh, ``B`` as n x 2 x Nm x Nh, ``C`` = eye(n) and ``D`` = zeros(n, 2) repeated the
    same way, ``x_trim`` as n x Nm x Nh, ``u_trim`` as 2 x Nm x Nh, ``trimmed``/``flyable`` as
    Nm x Nh (logical), and ``mach``, ``altitude`` (row vectors), ``states``, ``inputs`` (cell arrays
    of char). In MATLAB ``sys = ss(A, B, C, D)`` is then an Nm x Nh array of models with
    ``sys(:, :, i, j)`` the model at ``mach(i)``, ``altitude(j)`` (NaN where not trimmed), and
    ``sys.StateName = states``, ``sys.InputName = inputs`` name them.
    """
    import scipy.io

    a = np.transpose(ds["A"].values, (2, 3, 0, 1))
    b = np.transpose(ds["B"].values, (2, 3, 0, 1))
    n, nm, nh = a.shape[0], a.shape[2], a.shape[3]
    c = np.broadcast_to(ds["C"].values[:, :, None, None], (n, n, nm, nh)).copy()
    d = np.broadcast_to(ds["D"].values[:, :, None, None], (n, b.shape[1], nm, nh)).copy()
    scipy.io.savemat(path, {
        "A": a, "B": b, "C": c, "D": d,
        "x_trim": np.transpose(ds["x_trim"].values, (2, 0, 1)),
        "u_trim": np.transpose(ds["u_trim"].values, (2, 0, 1)),
        "trimmed": ds["trimmed"].values, "flyable": ds["flyable"].values,
        "mach": ds["mach"].values[None, :], "altitude": ds["altitude"].values[None, :],
        "states": np.array(list(ds["state"].values), dtype=object),
        "inputs": np.array(list(ds["input"].values), dtype=object),
        "model": ds.attrs["model"], "method": ds.attrs["method"],
    }, oned_as="row")
