"""waverider: the flexible air-breathing hypersonic vehicle model in Python.

The native module (``waverider._native``, Rust through PyO3) holds the model: trim,
linearization, modes, LQR and the closed loop of the Rust library, with numpy arrays in and out.
This package adds the pandas and python-control faces, and the pure-Python tools that drive the
FMUs: ``waverider.fmu`` (the fmpy Gauss-Seidel master), ``waverider.campaign`` (the Dask Monte
Carlo campaign) and ``waverider.plots``.

Names follow the CLI and MODEL.md: states ``v, alpha, q, h, theta, eta1, eta1_dot, ..., eta3_dot``,
inputs ``phi, delta_e``, parameters by their MODEL.md §11 names.

Errors: ``ValueError`` for bad arguments (a parameter out of range, a wrong shape) with the CLI's
message; ``ModelError`` (outside the atmosphere, a detached shock, ...), ``NoTrimError`` and
``LqrError``, all subclasses of ``ValueError``.

The trimmable envelope is :func:`envelope` (``waverider envelope``), the tracking design with
integral action ``Vehicle.lqr(..., integral=True)`` (``waverider lqr --integral``).

Examples
--------
>>> import waverider
>>> veh = waverider.Vehicle()                  # flexible, 3 modes, nominal parameters
>>> t = veh.trim(8.0, 26000.0)
>>> A, B = veh.linearize(t.x, t.u)
>>> veh.modes(8.0, 26000.0)                    # a DataFrame like `waverider modes`
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt

from . import _native
from ._native import Lqr, LqrError, ModelError, NoTrimError, Trim
from .robustness import _GRID_ALTITUDE, _GRID_MACH  # the envelope's default grid (DEFAULTS["grid"])
from .robustness import lpv as lpv, margins as margins  # issue 26: waverider.margins, waverider.lpv

if TYPE_CHECKING:
    import pandas

__all__ = [
    "Vehicle",
    "Trim",
    "Lqr",
    "simulate",
    "validate_run",
    "envelope",
    "margins",
    "lpv",
    "ENVELOPE_COLUMNS",
    "ModelError",
    "NoTrimError",
    "LqrError",
    "STATE_NAMES",
    "INPUT_NAMES",
    "CSV_COLUMNS",
    "DEFAULTS",
]

__version__: str = _native.__version__

DEFAULTS: Mapping[str, Any] = _native.DEFAULTS
"""The library's defaults (design condition, perturbation, weights, integrator tolerance, ...)."""
STATE_NAMES: Tuple[str, ...] = tuple(DEFAULTS["state_names"])
"""The plant's 11 states in order (``v, alpha, q, h, theta, eta1, eta1_dot, ..., eta3_dot``)."""
INPUT_NAMES: Tuple[str, ...] = tuple(DEFAULTS["input_names"])
"""The inputs in order, ``("phi", "delta_e")``."""
CSV_COLUMNS: Tuple[str, ...] = ("time",) + STATE_NAMES + INPUT_NAMES
"""The columns of ``waverider simulate --csv`` and of the DataFrame of :func:`simulate`."""

ENVELOPE_COLUMNS: Tuple[str, ...] = (
    "mach", "altitude", "trim", "cause", "alpha", "phi", "delta_e", "eta1", "eta2", "eta3", "short_period",
    "ae1_frequency", "ae1_damping", "ae2_frequency", "ae2_damping", "ae3_frequency", "ae3_damping",
    "thrust_margin", "thrust_margin_status", "lqr", "method", "note",
)
"""The columns of ``waverider envelope --out DIR``'s envelope.csv and of the DataFrame of :func:`envelope`."""

_MACH: float = DEFAULTS["mach"]
_ALTITUDE: float = DEFAULTS["altitude"]


class Vehicle(_native.Vehicle):
    __doc__ = _native.Vehicle.__doc__

    def trim_batch(self, machs: npt.ArrayLike, altitudes: npt.ArrayLike) -> "pandas.DataFrame":
        """Trims of many flight conditions, in parallel with the GIL released.

        Row i is ``trim(machs[i], altitudes[i])``, with "no trim" (a valid condition without a
        trim: where `trim` raises NoTrimError) as a row with ``ok`` False and its cause.

        Parameters
        ----------
        machs, altitudes : array_like
            Broadcast against each other to one dimension (a scalar with a vector is fine).

        Returns
        -------
        pandas.DataFrame
            One row per condition: ``mach``, ``altitude``, ``ok``, ``cause`` (the NoTrimError
            message where there is no trim, else None), ``residual_max``, the trim state by name
            and ``phi``, ``delta_e`` (NaN where there is no trim).

        Raises
        ------
        ValueError
            Arguments that do not broadcast to one dimension; bad input (a Mach number that is
            not a finite number > 1, an altitude outside the atmosphere model: ModelError, a
            ValueError): the error `trim` raises for the first such row, its message prefixed
            with ``row i: ``.
        """
        import pandas as pd

        m = np.asarray(machs, dtype=np.float64)
        h = np.asarray(altitudes, dtype=np.float64)
        try:
            m, h = np.broadcast_arrays(m, h)
        except ValueError:
            raise ValueError(
                f"altitudes: expected an array of shape {m.shape} or one that broadcasts with machs, got {h.shape}"
            ) from None
        if m.ndim > 1:
            raise ValueError(f"machs: expected an array of shape (N,) (after broadcasting), got {m.shape}")
        m, h = np.atleast_1d(m), np.atleast_1d(h)
        r = self._trim_batch(m.tolist(), h.tolist())
        df = pd.DataFrame({"mach": m, "altitude": h, "ok": r["ok"],
                           "cause": pd.Series(r["cause"], dtype=object), "residual_max": r["residual_max"]})
        for j, name in enumerate(self.state_names):
            df[name] = r["x"][:, j]
        df["phi"] = r["u"][:, 0]
        df["delta_e"] = r["u"][:, 1]
        return df

    def modes(self, mach: float = _MACH, altitude: float = _ALTITUDE,
              actuators: Optional[Mapping[str, float]] = None) -> "pandas.DataFrame":
        """Open-loop modes about the trim (``waverider modes --json``), like the paper's Tables 3-5.

        With ``actuators`` (``--actuator NAME=VALUE``, ``input_delay`` 0) the plant's modes are
        followed by the actuators' (``servo``, ``fuel valve``).

        Returns
        -------
        pandas.DataFrame
            Columns ``mode`` (phugoid, short period, altitude, 1st..3rd aeroelastic), ``re``,
            ``im`` (one eigenvalue per conjugate pair, Im >= 0), ``damping``, ``frequency``
            (natural frequency, rad/s), in the CLI's order.

        Raises
        ------
        NoTrimError, ModelError, ValueError
        """
        import pandas as pd

        rows = self._modes(mach, altitude, actuators)
        return pd.DataFrame(rows, columns=["mode", "re", "im", "damping", "frequency"])

    def statespace(self, mach: float = _MACH, altitude: float = _ALTITUDE, exact: bool = False,
                   actuators: Optional[Mapping[str, float]] = None) -> Any:
        """The linearization about the trim as a python-control ``StateSpace``.

        ``C`` is the identity (the outputs are the states) and ``D`` zero; states, inputs and
        outputs carry the model's names. Needs python-control (``pip install control``).

        Parameters
        ----------
        mach, altitude : float
        exact : bool, default False
            See :meth:`linearize`.
        actuators : mapping, optional
            See :meth:`linearize`: the states ``delta_e_act, delta_e_act_dot, phi_act`` follow.

        Returns
        -------
        control.StateSpace

        Raises
        ------
        ImportError
            python-control is not installed.
        NoTrimError, ModelError, ValueError
        """
        try:
            import control
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Vehicle.statespace needs python-control: pip install control") from e
        t = self.trim(mach, altitude)
        a, b = self.linearize(t.x, t.u, exact=exact, actuators=actuators)
        n = a.shape[0]
        names = list(self.state_names) + (["delta_e_act", "delta_e_act_dot", "phi_act"] if actuators is not None else [])
        return control.ss(a, b, np.eye(n), np.zeros((n, 2)), states=names, inputs=list(INPUT_NAMES),
                          outputs=names, name=f"waverider Ma {mach:g} / {altitude:g} m")


def simulate(
    plant: Optional[str] = None,
    controller: Optional[str] = None,
    *,
    mach: Optional[float] = None,
    altitude: Optional[float] = None,
    step: Optional[float] = None,
    duration: Optional[float] = None,
    tolerance: Optional[float] = None,
    ordering: Optional[str] = None,
    first_input: Optional[str] = None,
    dv0: Optional[float] = None,
    dalpha0: Optional[float] = None,
    dq0: Optional[float] = None,
    dh0: Optional[float] = None,
    dtheta0: Optional[float] = None,
    inputs: Optional[npt.ArrayLike] = None,
    q_v: Optional[float] = None,
    q_alpha: Optional[float] = None,
    q_q: Optional[float] = None,
    q_h: Optional[float] = None,
    q_theta: Optional[float] = None,
    q_eta: Optional[float] = None,
    r_phi: Optional[float] = None,
    r_delta_e: Optional[float] = None,
    q_int_v: Optional[float] = None,
    q_int_h: Optional[float] = None,
    command: Optional[Any] = None,
    command_file: Optional[Any] = None,
    rate_v: Optional[float] = None,
    rate_h: Optional[float] = None,
    grid_mach: Optional[Any] = None,
    grid_altitude: Optional[Any] = None,
    design_model: Optional[str] = None,
    model: Optional[str] = None,
    weights: Optional[Mapping[str, float]] = None,
    params: Optional[Mapping[str, Any]] = None,
    actuators: Optional[Mapping[str, float]] = None,
) -> Tuple["pandas.DataFrame", dict[str, Any]]:
    """The native sampled-data closed loop, as ``waverider simulate`` (MODEL.md (S-10.5)).

    Every option of ``waverider simulate``, under the flag's name in snake_case (``--rate-v`` is
    ``rate_v``), checked by the library's one ``RunSettings.validate()``: the same ranges, the
    same refusals (a setting that does not apply to the run, e.g. ``rate_v`` with an LQR
    controller, is a ValueError, not ignored) and the same messages without the ``--``. An
    argument left at None takes the CLI's default; the table "Run settings" of docs/cli.md lists
    them all with their ranges. The GIL is released while it runs.

    Parameters
    ----------
    plant : {"flexible", "rigid"}, default "flexible"
    controller : {"flexible", "rigid", "lqi-rigid", "lqi-flexible", "lqi-scheduled", "none"}
        LQR designed on the flexible or rigid model at (mach, altitude), single-point LQI on the
        rigid or flexible model, the gain-scheduled LQI (design model ``design_model``), or open
        loop (the trim input, or the table `inputs`). Default "flexible".
    mach, altitude : float
        Flight condition (the plant's trim and the controller's design point); Mach > 1, the
        altitude inside the US 1976 atmosphere. Defaults 8 and 26000 m.
    step, duration : float
        Communication step h in (0, 0.5] s and horizon T [s] (at most 1e8 steps); a last short
        step ends exactly at T. Defaults 0.005 and 30.
    tolerance : float
        Integrator tolerance relative to the per-state scale, in [1e-14, 1e-3] (default 1e-8).
    ordering : {"gauss-seidel", "jacobi"}
    first_input : {"state", "trim", "zero"}
        Jacobi only: the first interval's input (``--first-input``).
    dv0, dalpha0, dq0, dh0, dtheta0 : float
        Initial perturbation from the plant's trim (default 10 m/s and 0.01 rad, 0 with a command).
    inputs : array_like, shape (N, 3), optional
        Open-loop table ``time, phi, delta_e`` (with ``controller="none"``); a DataFrame with
        those columns works too.
    q_v, q_alpha, q_q, q_h, q_theta, q_eta, r_phi, r_delta_e : float
        LQR weights (with a controller), as ``--q-v`` etc.; ``weights={...}`` is the same as a mapping.
    q_int_v, q_int_h : float
        LQI integrator weights (lqi-* only).
    command : str or sequence of (time, v, h), optional
        Targets ``"T:V:H,..."`` as ``--command`` (lqi-* only): from time T on, v = V m/s, h = H m.
    command_file : path, optional
        The targets as a CSV ``time,v,h`` (``--command-file``).
    rate_v, rate_h : float
        Command shaping: largest |dv_ref/dt| [m/s^2] and |dh_ref/dt| [m/s] (lqi-* only).
    grid_mach, grid_altitude : str or (start, stop, step), optional
        Design grid of lqi-scheduled (``--grid-mach 7:9:0.5``).
    design_model : {"flexible", "rigid"}, optional
        Design model of lqi-scheduled (``--set design_model=...``).
    model : {"rigid", "flexible"}, optional
        The CLI's ``--rigid`` / ``--flexible``: the model of the plant and of the controller's
        design at once; refused together with an explicit ``plant`` or ``controller``
        (ambiguous), as the CLI refuses ``--rigid --plant rigid``.
    params : mapping, optional
        Model parameters for plant and controller, as ``--set name=value``.
    actuators : mapping, optional
        The actuators and input delay between controller and plant, as ``--actuator NAME=VALUE``
        (``servo_omega``, ``servo_zeta``, ``servo_rate_limit``, ``servo_limit_min``,
        ``servo_limit_max``, ``valve_tau``, ``input_delay``; the others at their defaults). The
        trajectory's ``phi, delta_e`` are then the actuators' outputs (the plant's inputs).

    Returns
    -------
    trajectory : pandas.DataFrame
        The CLI's CSV: columns ``time, v, alpha, ..., eta3_dot, phi, delta_e`` (and ``v_ref,
        h_ref`` for a tracking run), one row per communication point (the inputs of a row are
        applied from that time on).
    summary : dict
        The CLI's JSON: ``verdict`` (converged, diverged, bounded), ``diverged_at``, ``reason``,
        ``steps``, ``e_final``, ``last_step``, ...; a tracking run adds ``verdict_reference``,
        ``tracking`` (``v_error``, ``h_error``, ``settling_time_v``, ..., ``limit_bound``) and
        ``warnings``.

    Raises
    ------
    ValueError, NoTrimError, ModelError
    """
    import pandas as pd

    given = dict(locals())
    for k in ("pd", "weights"):
        given.pop(k)
    if weights is not None:
        for k, v in dict(weights).items():
            if given.get(k) is not None:
                raise ValueError(f"{k}: given both as a keyword and in weights")
            given[k] = v
    if isinstance(inputs, pd.DataFrame):
        given["inputs"] = inputs[["time", "phi", "delta_e"]].to_numpy(dtype=np.float64)
    elif inputs is not None:
        given["inputs"] = np.asarray(inputs, dtype=np.float64)
    if params is not None:
        given["params"] = dict(params)
    if actuators is not None:
        given["actuators"] = dict(actuators)
    if command_file is not None:
        given["command_file"] = str(command_file)
    rows, summary = _native._simulate(**{k: v for k, v in given.items() if v is not None})
    columns = list(CSV_COLUMNS) + (["v_ref", "h_ref"] if rows.shape[1] > len(CSV_COLUMNS) else [])
    return pd.DataFrame(rows, columns=columns), summary


def validate_run(**settings: Any) -> dict[str, Any]:
    """Check run settings (the keywords of :func:`simulate`) with the library's one validate()
    and return the run with the defaults filled in (``mach, altitude, plant, controller, step,
    duration, tolerance, ordering, steps``); ValueError as :func:`simulate` raises it."""
    return _native.validate_run(**settings)  # None: not given (a misspelt name is refused even then)


def envelope(
    mach: Tuple[float, float, float] = _GRID_MACH,
    altitude: Tuple[float, float, float] = _GRID_ALTITUDE,
    model: str = "flexible",
    params: Optional[Mapping[str, Any]] = None,
    lqr: bool = True,
) -> "pandas.DataFrame":
    """The trimmable envelope over Mach x altitude, as ``waverider envelope`` (DESIGN.md "Envelope").

    At each grid point the trim (or the cause of no trim), the trim input and attitude, the
    short-period root, the aeroelastic modes, the thrust margin to thermal choking and whether the
    LQR design exists (``src/analysis/envelope.rs``). Each Mach column is followed by continuation
    from its highest altitude down; columns run in parallel, with the GIL released.

    Parameters
    ----------
    mach, altitude : (start, stop, step)
        The grids ``--mach A:B:STEP`` and ``--altitude A:B:STEP``: both ends are included when
        (stop - start) / step is an integer; ``(a, a, step)`` is one point. Defaults are the CLI's
        ``6:10:0.25`` and ``20000:34000:500``.
    model : {"flexible", "rigid"}
        ``--flexible`` (11 states, the default) or ``--rigid`` (5 states).
    params : mapping, optional
        Model parameters, as ``--set name=value``.
    lqr : bool, default True
        Design the LQR (MODEL.md (S-10.4) weights) at each trimmed point; False is ``--no-lqr``
        (the column ``lqr`` is then False).

    Returns
    -------
    pandas.DataFrame
        One row per grid point (Mach-major, altitudes ascending within a Mach), with the columns
        of the CLI's ``envelope.csv`` (:data:`ENVELOPE_COLUMNS`): ``mach, altitude, trim, cause,
        alpha, phi, delta_e, eta1..eta3, short_period, ae1_frequency, ae1_damping, ...,
        thrust_margin, thrust_margin_status, lqr, method, note``. Numbers the CSV leaves empty are NaN, texts None;
        ``trim`` and ``lqr`` are bool. ``df.attrs["model"]`` is the model name and
        ``df.attrs["detail"]`` the solver's message per row (None with a trim), which the CSV
        does not carry.

    Raises
    ------
    ValueError
        A bad range or Mach number, an unknown model or parameter, with the CLI's message (without
        its ``--``: ``mach range 8.5:7.5:0.5: the end is below the start``).
    """
    import pandas as pd

    def triple(name: str, r: Any) -> Tuple[float, float, float]:
        try:
            a, b, step = (float(v) for v in r)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected (start, stop, step), got {r!r}") from None
        return a, b, step

    cols, model_name = _native._envelope(triple("mach", mach), triple("altitude", altitude), model,
                                         None if params is None else dict(params), lqr)
    detail = cols.pop("detail")
    df = pd.DataFrame({name: (pd.Series(cols[name], dtype=object) if name in ("cause", "thrust_margin_status", "method", "note")
                              else cols[name]) for name in ENVELOPE_COLUMNS})
    df.attrs["model"] = model_name
    df.attrs["detail"] = detail
    return df
