"""Type stubs of the native module waverider._native (waverider-py/src/lib.rs)."""

from typing import Any, Mapping, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str
DEFAULTS: dict[str, Any]

FloatArray = npt.NDArray[np.float64]

class ModelError(ValueError):
    """A model-domain error: outside the US76 atmosphere, a detached shock, an expansion to vacuum, a non-finite state... (the Rust ModelError)."""
class NoTrimError(ValueError):
    """No trim at the flight condition; the message gives the cause (MODEL.md (S-10.1))."""
class LqrError(ValueError):
    """The LQR design failed (CARE not solved, gain not stabilizing)."""

class Trim:
    """A trim point (``waverider trim --json``)."""
    @property
    def mach(self) -> float:
        """Flight Mach number."""
    @property
    def altitude(self) -> float:
        """Geometric altitude [m]."""
    @property
    def x(self) -> FloatArray:
        """Trim state, shape (n_states,)."""
    @property
    def u(self) -> FloatArray:
        """Trim input ``[phi, delta_e]``, shape (2,)."""
    @property
    def residual(self) -> FloatArray:
        """Scaled residual r_s of (S-10.1): ``[v_dot/g0, alpha_dot, q_dot, eta_i_ddot/omega_i^2...]``."""
    @property
    def residual_max(self) -> float:
        """max |r_s|."""
    @property
    def iterations(self) -> int:
        """Newton iterations."""

class Lqr:
    """An LQR design (``waverider lqr --json``), or with ``integral`` the LQI design
    (``waverider lqr --integral --json``) on the augmented model.
    """
    @property
    def K(self) -> FloatArray:
        """Gain, shape (2, n) (LQI: (2, n + 2)), paper sign: u = u* + K (x − x*) (LQI: K [x − x*; int_v; int_h])."""
    @property
    def A(self) -> FloatArray:
        """Design model A, shape (n, n) (LQI: the augmented A, (n + 2, n + 2))."""
    @property
    def B(self) -> FloatArray:
        """Design model B, shape (n, 2) (LQI: the augmented B, (n + 2, 2))."""
    @property
    def Q(self) -> FloatArray:
        """State weight Q (diagonal), shape (n, n) (LQI: (n + 2, n + 2))."""
    @property
    def R(self) -> FloatArray:
        """Input weight R (diagonal), shape (2, 2)."""
    @property
    def E(self) -> npt.NDArray[np.complex128]:
        """Closed-loop eigenvalues of A + B K (complex), shape (n,) (LQI: (n + 2,))."""
    @property
    def S(self) -> FloatArray:
        """The solution S of the continuous algebraic Riccati equation
        Aᵀ S + S A − S B R⁻¹ Bᵀ S + Q = 0, shape (n, n) (LQI: (n + 2, n + 2)); K = −R⁻¹ Bᵀ S.
        For the LQR design S is the design's own (the matrix K was computed from). The library's
        LQI design keeps only K, so its S is solved on first use by the same deterministic CARE
        solver (`waverider::analysis::lqr::care`) from this design's A, B, Q and R. The lock is
        `get_or_init_py_attached`: a thread waiting for another's solve detaches from the
        interpreter, so the solving thread (detached while it solves) can reattach.
        """
    @property
    def x_trim(self) -> FloatArray:
        """The design model's trim state, shape (n,)."""
    @property
    def u_trim(self) -> FloatArray:
        """The design model's trim input, shape (2,)."""
    @property
    def states(self) -> list[str]:
        """Names of the design's states in order (the plant's, then ``int_v, int_h`` with integral action)."""
    @property
    def integral(self) -> bool:
        """Integral action on v and h (the LQI design, K of shape (2, n + 2))."""
    @property
    def riccati_residual(self) -> float:
        """Relative residual of the Riccati equation."""

class Vehicle:
    """The vehicle model: validated parameters plus what is precomputed from them.

    Parameters
    ----------
    modes : int, default 3
        Bending modes kept, 0 (the rigid 5-state model) to 3 (11 states).
    elastic_coupling : {"kinematic", "seed_literal"}, default "kinematic"
        MODEL.md (S-8.5) or (S-8.5a).
    **params : float
        Any model parameter of MODEL.md §11 by name (``m``, ``I_yy``, ``x_cg``, ``zeta``, ...).

    Raises
    ------
    ValueError
        An unknown parameter or a value out of its range, with the CLI's message.
    """
    def __init__(self, modes: int = 3, elastic_coupling: str = "kinematic", **params: float) -> None: ...
    @property
    def n_states(self) -> int:
        """Number of states, 5 + 2·modes."""
    @property
    def state_names(self) -> list[str]:
        """State names in order (the first ``n_states`` of the 11)."""
    @property
    def input_names(self) -> list[str]:
        """Input names, ``["phi", "delta_e"]``."""
    @property
    def params(self) -> dict[str, Any]:
        """Every parameter by its MODEL.md §11 name (a new dict)."""
    def rhs(self, x: npt.ArrayLike, u: npt.ArrayLike) -> FloatArray:
        """Right-hand side ẋ = f(x, u), MODEL.md (S-9.1)-(S-9.8).

        Parameters
        ----------
        x : array_like, shape (11,) or (n_states,)
            State ``[v, alpha, q, h, theta, eta1, eta1_dot, ...]`` (SI, rad). A rigid vehicle
            also takes the 5 rigid states alone.
        u : array_like, shape (2,)
            Input ``[phi, delta_e]``.

        Returns
        -------
        numpy.ndarray
            ẋ, the same length as `x`.

        Raises
        ------
        ModelError
            Outside the model's domain (atmosphere, detached shock, ...).
        ValueError
            A wrong shape, or an input outside its range (v <= 0, phi < 0, not finite).
        """
    def rhs_batch(self, X: npt.ArrayLike, U: npt.ArrayLike) -> FloatArray:
        """Right-hand side of many states at once, in parallel with the GIL released.

        Parameters
        ----------
        X : array_like, shape (N, 11) or (N, n_states)
        U : array_like, shape (N, 2)

        Returns
        -------
        numpy.ndarray, shape of `X`

        Raises
        ------
        ModelError, ValueError
            As `rhs`, for the first failing row (named in the message).
        """
    def outputs(self, x: npt.ArrayLike, u: npt.ArrayLike) -> dict[str, Any]:
        """ẋ and the plant's diagnostic outputs (the plant FMU's output names).

        Returns
        -------
        dict
            ``mach``, ``gamma``, ``thrust``, ``lift``, ``drag``, ``pitching_moment`` (float) and
            ``choked`` (bool).
        """
    def intermediates(self, x: npt.ArrayLike, u: npt.ArrayLike) -> dict[str, Any]:
        """The intermediate quantities of one evaluation, under the names of ``waverider eval
        --json`` and ``model-vectors.json`` (``M_inf``, ``Ps``, ``M1``, ``Pe``, ``Thrust``, ``L``,
        ``D``, ``M_aero``, ``Q``, ``choked``, ...), plus ``xdot``.

        Returns
        -------
        dict
        """
    def trim(self, mach: float = ..., altitude: float = ...) -> Trim:
        """Trim at a flight condition, MODEL.md (S-10.1) (GIL released).

        Parameters
        ----------
        mach : float
        altitude : float
            Geometric altitude [m].

        Returns
        -------
        Trim
            ``x`` (n_states,), ``u`` (2,), ``residual`` (the scaled residual), ``residual_max``.

        Raises
        ------
        NoTrimError
            No trim; the message gives the cause.
        ModelError
            The altitude is outside the atmosphere model.
        ValueError
            Mach not a finite number > 1.
        """
    def _trim_batch(self, machs: Sequence[float], altitudes: Sequence[float]) -> dict[str, Any]:
        """Trims of many flight conditions, in parallel with the GIL released. Row i is
        ``trim(machs[i], altitudes[i])``: where `trim` raises ``NoTrimError`` (a valid condition
        without a trim) the row has ``ok`` False and the cause; where it raises anything else (bad
        input: its own check of the condition) the batch raises that, naming the first such row.

        Parameters
        ----------
        machs, altitudes : array_like, shape (N,)

        Returns
        -------
        dict
            ``x`` (N, n_states) and ``u`` (N, 2) (NaN where there is no trim), ``residual_max``
            (N,), ``ok`` (N,) bool, ``cause`` (list of N ``str`` or ``None``: the no-trim message).

        Raises
        ------
        ValueError, ModelError
            As `trim` for the first row it refuses, the message prefixed with ``row i: ``.
        """
    def _reference_path(self, mach: float, altitude: float, t: Sequence[float] | FloatArray,
                        v_ref: Sequence[float] | FloatArray, h_ref: Sequence[float] | FloatArray) -> FloatArray:
        """The reference path x_r(t) of a tracking run, the one `waverider simulate --command` judges
        its run against (``sim::tracking::reference_path``): the plant's trim at the reference
        (v_ref[k], h_ref[k]) of each row, by continuation from the trim at (mach, altitude), v and
        h exactly the reference (GIL released).

        Returns
        -------
        numpy.ndarray, shape (rows, n_states)

        Raises
        ------
        NoTrimError
            No trim at (mach, altitude) or at a reference along the path (named).
        ValueError
            t, v_ref, h_ref of different lengths.
        """
    def linearize(
        self, x: npt.ArrayLike, u: npt.ArrayLike, exact: bool = False, actuators: Optional[Mapping[str, float]] = None
    ) -> Tuple[FloatArray, FloatArray]:
        """Linearization A = ∂f/∂x, B = ∂f/∂u at (x, u) over the active states.

        Parameters
        ----------
        x : array_like, shape (11,) or (n_states,)
        u : array_like, shape (2,)
        exact : bool, default False
            False: the central differences of MODEL.md (S-10.2) (``waverider linearize``);
            True: exact forward-mode derivatives (``waverider linearize --exact``, the plant FMU's
            directional derivatives).

        Returns
        -------
        actuators : dict, optional
            The actuators in series before the plant (``--actuator NAME=VALUE``: ``servo_omega``,
            ``servo_zeta``, ``servo_rate_limit``, ``servo_limit_min``, ``servo_limit_max``,
            ``valve_tau``; ``input_delay`` must be 0): the model then has the states
            ``delta_e_act, delta_e_act_dot, phi_act`` after the plant's (linearized inside the
            limits, the plant at ``x``, ``u`` with the actuators at rest at ``u``).

        Returns
        -------
        (A, B) : tuple of numpy.ndarray, shapes (n_states, n_states) and (n_states, 2)
        """
    def _modes(
        self, mach: float = ..., altitude: float = ..., actuators: Optional[Mapping[str, float]] = None
    ) -> list[dict[str, Any]]:
        """The modes of the linearization about the trim (``waverider modes --json``), as a list of
        dicts ``re, im, damping, frequency, mode``; ``Vehicle.modes`` makes it a DataFrame.
        """
    def lqr(
        self, mach: float = ..., altitude: float = ..., weights: Optional[Mapping[str, float]] = None, integral: bool = False
    ) -> Lqr:
        """LQR design about the trim of this vehicle's model, MODEL.md (S-10.4) (``waverider lqr``);
        with ``integral=True`` the LQI tracking design of DESIGN.md "Tracking"
        (``waverider lqr --integral``).

        Parameters
        ----------
        mach, altitude : float
        weights : dict, optional
            Any of ``q_v, q_alpha, q_q, q_h, q_theta, q_eta, r_phi, r_delta_e`` (diagonals of Q and
            R), and with ``integral=True`` also ``q_int_v, q_int_h`` (the integrator weights,
            ``--q-int-v``, ``--q-int-h``); the rest keep the defaults of MODEL.md (S-10.4) and of
            the LQI design (1e-4, 1e-6).
        integral : bool, default False
            Integral action on v and h: the design model augmented with the states
            ``int_v`` = ∫(v − v_ref) dt and ``int_h`` = ∫(h − h_ref) dt after the plant states,
            A_aug = [[A, 0], [C, 0]], B_aug = [B; 0] (C selects v and h).

        Returns
        -------
        Lqr
            ``K`` in the paper's sign (u = u* + K (x − x*); with ``integral=True``
            u = u* + K [x − x*; int_v; int_h], K of shape (2, n + 2); python-control's gain is −K),
            ``E`` closed-loop eigenvalues, ``x_trim``, ``u_trim`` (plant states), ``A``, ``B``
            (augmented with ``integral=True``), ``Q``, ``R``, ``states`` (names, ending in
            ``int_v, int_h`` with ``integral=True``), ``integral``, ``riccati_residual``.

        Raises
        ------
        NoTrimError, ModelError, LqrError, ValueError
        """

def _simulate(**settings: Any) -> Tuple[FloatArray, dict[str, Any]]:
    """The native closed loop of ``waverider simulate`` (MODEL.md (S-10.5)) with every option of
    the CLI ([`run_settings`]); the package's ``waverider.simulate`` wraps it in a DataFrame.
    Returns (rows of the CLI's CSV: shape (N, 14), (N, 16) with v_ref, h_ref for a tracking run;
    the CLI's JSON summary as a dict, with ``tracking`` for a tracking run).
    """
def validate_run(**settings: Any) -> dict[str, Any]:
    """Check run settings (keyword arguments named as `waverider simulate`'s flags in snake_case)
    with the library's one ``validate()``, and return the run they make with the defaults filled
    in: ``mach, altitude, plant, controller, step, duration, tolerance, ordering, steps``. What a
    campaign spec checks before it flies anything.
    """
def _step_count(duration: float, step: float) -> int:
    """Communication steps of a horizon (as `waverider simulate`: ⌈T/h⌉ with a 1e-9 h tolerance)."""
def _last_step_length(duration: float, step: float, t: float, last: bool) -> float:
    """The step from communication point `t` (``sim::closed_loop::last_step_length``): `step`, but
    the `last` one ends exactly at `duration` (unless the horizon is a whole number of steps).
    """
def _threshold_crossed(x: Sequence[float] | FloatArray, x_trim: Sequence[float] | FloatArray) -> Optional[str]:
    """The verdict rule's divergence threshold crossed at the plant state `x` (11 values; α* =
    ``x_trim[1]``), as the reason text, or None (``VerdictRule::threshold_crossed``: the same
    thresholds for both references; a non-finite state has crossed it).
    """
def _envelope(
    mach: Tuple[float, float, float],
    altitude: Tuple[float, float, float],
    model: str,
    params: Optional[dict[str, Any]],
    lqr: bool,
) -> Tuple[dict[str, Any], str]:
    """The native envelope of ``waverider envelope`` (DESIGN.md "Envelope"); the package's
    ``waverider.envelope`` makes the DataFrame. Returns the columns of the CLI's envelope.csv
    (floats with NaN where the CSV is empty, strings or None) and the model name.
    """
def _judge(
    t: npt.ArrayLike,
    x: npt.ArrayLike,
    x_trim: Sequence[float] | npt.NDArray[np.float64],
    duration: float,
    reference: str = "trim",
    discard_at: Optional[float] = None,
    discard_reason: Optional[str] = None,
) -> dict[str, Any]:
    """The library's verdict of a trajectory flown elsewhere (``waverider verdict --json``, MODEL.md
    (S-10.5)); the package's ``waverider.fmu.judge`` wraps it. ``t`` (N,), ``x`` (N, k),
    ``x_trim`` (n = 5 or 11) of which the first k values are used (k = n, or fewer if those
    first k are a valid trim too: a rigid trajectory against a flexible plant's trim),
    ``reference`` "trim" or "settle", ``discard_at``/``discard_reason`` the plant's Discard.
    Returns the CLI's JSON as a dict.
    """
def _scenario() -> dict[str, Any]:
    """The nominal scenario and the verdict rule (``waverider scenario --json``) as a dict."""

class _RunReducer:
    """A campaign run's rows reduced to its verdicts as they come (the FMU engine's):
    ``_RunReducer(x_trim, duration, params=None, mach0=None, h0=None)``; with ``params`` (the
    plant's) a ``track`` run, whose reference path starts at the plant's trim at (mach0, h0).
    ``push(t, x, v_ref, h_ref)`` per row (x: the 11 states), then ``finish(discard_at,
    discard_reason)`` returns the verdict columns as a dict (``status`` "ok").
    """
    def __init__(self, x_trim: Sequence[float], duration: float, params: Optional[dict[str, Any]] = None,
                 mach0: Optional[float] = None, h0: Optional[float] = None) -> None: ...
    def push(self, t: float, x: Sequence[float], v_ref: float, h_ref: float) -> None: ...
    def finish(self, discard_at: Optional[float] = None, discard_reason: Optional[str] = None) -> dict[str, Any]: ...

class _NativeCampaign:
    """The native engine: ``_NativeCampaign().fly(controller, params, start, scenario, duration,
    step)`` flies one run (``params``: the plant's parameters of the sample; ``start``: mach0, h0,
    dv0 .. dtheta0) and returns the verdict columns as a dict: ``status`` "ok", "no trim" or
    "error" (with ``message``). The controllers are designed on first use and kept.
    """
    def __init__(self) -> None: ...
    def design(self, controller: str) -> None:
        """Design `controller` (one of LqrRigid, LqrFlexible, LqiScheduled) now, if not yet: a
        worker's run process does it at its start, before its first run's timeout starts.
        """
    def fly(self, controller: str, params: dict[str, Any], start: dict[str, float], scenario: str, duration: float,
            step: float) -> dict[str, Any]: ...
def _margins(mach: float, altitude: float, design: str, plant: str, controller: str, step: float,
             params: Optional[dict[str, Any]], actuators: Optional[dict[str, float]] = None) -> str:
    """The margins of ``waverider margins``: ``design``/``plant`` "rigid" or "flexible",
    ``controller`` "lqr", "lqi" or "lqi-scheduled". Returns the CLI's JSON text.
    """
def _lpv(mach: Tuple[float, ...], altitude: Tuple[float, ...], model: str, exact: bool,
         params: Optional[dict[str, Any]]) -> dict[str, Any]:
    """The LPV model of ``waverider lpv`` over ``mach`` × ``altitude`` (``(start, stop, step)``
    each): a dict of the NPZ's arrays (``A`` (Nm, Nh, n, n), ``B``, ``x_trim``, ``u_trim``,
    ``trimmed``, ``flyable``; ``mach``, ``altitude``, ``states``, ``inputs``, ``cause``, ``model``,
    ``method``).
    """
