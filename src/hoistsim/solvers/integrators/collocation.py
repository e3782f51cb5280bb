"""Error-controlled collocation integrator for linear time-varying second-order systems.

Solves ``M(t) q'' + C(t) q' + K(t) q = F(t)`` from ``q(t0) = q0``, ``q'(t0) = qd0``.
The module knows nothing of ropes: it asks a vectorised callable for the matrices
at many times at once and returns the trajectory on a given output grid.

Method
------
A collocation Runge–Kutta method (Gauss, Radau IIA or Lobatto IIIA nodes, see
:mod:`.tableaux`) written in Runge–Kutta–Nyström form: the unknowns of a step are the
``s`` stage accelerations ``Acc_i``, with block ``(i, j)`` of the stage matrix
``δ_ij M_i + h A_ij C_i + h² (A²)_ij K_i``.  Because the matrices do not depend on
``q``, every step is an *affine map* of the state; the maps of a block of steps are
built with one call of ``system`` on all their stage times and one batched
``np.linalg.solve`` (:mod:`._collocation_maps`).  The sequential part is then one small
matrix–vector product per step (:mod:`._collocation_steps`).

Error control uses an embedded estimate from the stage derivatives and the
derivative at the step's start (an order ``m − 1`` quadrature on the ``m`` nodes
``{0} ∪ c``), filtered with ``(I − γhJ)⁻¹`` as in RADAU5 so that unresolved, barely
excited stiff components do not dictate the step, and judged together with the
estimates of the neighbouring steps (a single step's estimate can alias to nearly
zero at ``hω ≳ 1``).  The norm is the largest component of ``e_q`` over
``atol + rtol · max_t max_i |q_i|`` (and likewise for ``q'``).  The tolerance is
transformed, as in RADAU5, to make the global error proportional to ``rtol``
(``τ = 5 rtol^(m/p)``: SDOF global error ≈ 0.1–0.3 rtol).  A step whose estimate
fails is subdivided *in place*: the maps of the block's other steps stay valid, so
no evaluation is thrown away.  Dense output is the quintic Hermite interpolant of
``(q, q', q'')`` at the step ends (local error ``O(h⁶)``).

Shapes: time is the first axis; ``n`` degrees of freedom.  Times in seconds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..._hermite import HERMITE5 as _HERMITE
from ...errors import ParameterError, SolverError
from ._collocation_maps import Counter, System, initial_acceleration
from ._collocation_steps import Stepper, plan
from .tableaux import Tableau, collocation, tableau

__all__ = ["IntegrationError", "IntegrationResult", "Tableau", "collocation", "integrate"]


class IntegrationError(SolverError):
    """The integration failed (non-finite state, singular stage matrix, step too small)."""


@dataclass(frozen=True)
class IntegrationResult:
    """Trajectory of :func:`integrate`.

    Attributes
    ----------
    t : (n_out,) ndarray
        Output times [s] (``t_eval``).
    q, qd, qdd : (n_out, n) ndarray
        Displacement, velocity and acceleration at ``t`` from the dense output (the
        quintic Hermite interpolant: local errors ``O(h⁶)``, ``O(h⁵)``, ``O(h⁴)``).
    t_steps : (n_steps + 1,) ndarray
        The accepted step ends [s].
    n_steps, n_rejected : int
        Accepted and rejected steps (a rejected step is subdivided in place).
    n_forced : int
        Steps of length ``h_min`` accepted although their estimate exceeded the
        tolerance.
    n_system_evaluations : int
        Times at which ``system`` was evaluated (the dominant cost).
    n_system_calls : int
        Calls of ``system``.
    error_estimate : float
        A-posteriori estimate of max over ``t`` of ``max_i |Δq_i|`` (units of ``q``):
        with ``richardson=True`` the difference to a run on the bisected steps (reliable,
        doubles the cost); otherwise the sum of the embedded local estimates, an
        upper bound that is pessimistic by orders of magnitude at tight tolerances.
    error_estimate_kind : {"richardson", "local-sum"}
    method : str
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    t_steps: np.ndarray
    n_steps: int
    n_rejected: int
    n_forced: int
    n_system_evaluations: int
    n_system_calls: int
    error_estimate: float
    error_estimate_kind: str
    method: str


_TOL_GAIN = 5.0  # calibrates the transformed tolerance: SDOF global error ≈ 0.25 rtol


def _dense(t_eval, T, Q, V, A_start, A_end) -> list[np.ndarray]:
    """Quintic Hermite interpolation of the accepted steps onto ``t_eval (n_out,)`` [s].

    ``T (N + 1,)`` are the step ends, ``Q, V (N + 1, n)`` the state there;
    ``A_start[k]``, ``A_end[k]`` ``(N, n)`` are the accelerations at the start and end of
    step k (they differ at a breakpoint).  Returns ``[q, q', q'']``, each ``(n_out, n)``.
    """
    k = np.clip(np.searchsorted(T, t_eval, side="right") - 1, 0, T.size - 2)
    h = (T[k + 1] - T[k])[:, None]
    th = (t_eval - T[k])[:, None]
    th = th / h
    pw = th ** np.arange(6)[None, :]  # (n_out, 6)
    d1 = np.zeros_like(pw)
    d1[:, 1:] = pw[:, :-1] * np.arange(1, 6)
    d2 = np.zeros_like(pw)
    d2[:, 2:] = pw[:, :-2] * (np.arange(2, 6) * np.arange(1, 5))
    vals = [Q[k], h * V[k], h**2 * A_start[k], Q[k + 1], h * V[k + 1], h**2 * A_end[k]]
    out = []
    for basis, scale in ((pw, 1.0), (d1, 1.0 / h), (d2, 1.0 / h**2)):
        w = basis @ _HERMITE.T  # (n_out, 6)
        out.append(scale * sum(w[:, i:i + 1] * vals[i] for i in range(6)))
    return out


def _transformed(rtol: float, atol: float, tab: Tableau) -> tuple[float, float]:
    """Per-step tolerances ``(τ, τ_a)`` giving a global error ∝ rtol.

    The estimate is ``O(h^m)``, the global error ``O(h^p)``: a per-step tolerance
    ``τ ∝ rtol^(m/p)`` makes the global error proportional to ``rtol``; ``τ_a`` (units
    of ``q``) scales with it.
    """
    tau = _TOL_GAIN * rtol ** (tab.est_order / tab.order)
    return tau, atol * tau / rtol


def _shift(t: float) -> float:
    """Inward offset [s] of the one-sided limits taken at a breakpoint ``t`` [s]."""
    return 1e-10 * max(1.0, abs(t))


def _omega_cap(omega_max, omega_h: float) -> Callable[[float], float]:
    """``cap(t)``: the largest step [s] at ``t`` allowed by ``h · omega_max(t) <= omega_h``."""
    def omega_cap(t: float) -> float:
        if omega_max is None:
            return np.inf
        w = omega_max if np.isscalar(omega_max) else float(np.asarray(omega_max(np.array([t])))[0])
        return omega_h / w if w > 0 else np.inf

    return omega_cap


def _checked(t_span, rtol, atol, h_min, q0, qd0):
    """``t0, t_end`` [s] and ``q0, qd0 (n,)`` as floats; raises ParameterError if impossible."""
    t0, t_end = float(t_span[0]), float(t_span[1])
    if not (np.isfinite(t0) and np.isfinite(t_end) and t_end > t0):
        raise ParameterError(f"`t_span` = {t_span!r} must be finite and increasing")
    if not (rtol > 0 and atol >= 0 and h_min >= 0):
        raise ParameterError(f"`rtol` = {rtol!r} must be > 0, `atol` = {atol!r} and `h_min` = "
                             f"{h_min!r} >= 0")
    q0 = np.asarray(q0, dtype=float).ravel()
    qd0 = np.asarray(qd0, dtype=float).ravel()
    if qd0.size != q0.size:
        raise ParameterError(f"`q0` has {q0.size} entries but `qd0` {qd0.size}")
    return t0, t_end, q0, qd0


def _breakpoint_times(breakpoints, t0: float, t_end: float) -> np.ndarray:
    """The sorted breakpoints [s] in ``(t0, t_end]``, ending with ``t_end``."""
    span = t_end - t0
    bps = np.unique(np.concatenate([[t_end], np.asarray(breakpoints, dtype=float).ravel()]))
    bps = bps[(bps > t0 + 1e-12 * span) & (bps <= t_end)]
    bps[-1] = t_end
    return bps


def _replayed(mesh: np.ndarray, pos: int, block: int, bps: np.ndarray) -> np.ndarray:
    """The next (≤ ``block``) steps [s] of a given step sequence, stopping at a breakpoint."""
    stop = min(pos + block, mesh.size - 1)
    tk = mesh[pos:stop + 1].copy()
    hit = np.flatnonzero(np.isin(tk[1:], bps))
    if hit.size:
        tk = tk[:hit[0] + 2]
    return tk


def _profile(st: Stepper, n0: int, est_order: int, resolve: float | None):
    """``(tp, hp)``: the step ends [s] of the last block and the step sizes [s] they ask for.

    Each accepted step proposes ``h · clip(0.9 err^(-1/m), 0.1, 4)``, and with ``resolve``
    at most ``resolve / ω_state``, ``ω_state = ||q''|| / ||q'||`` at its end.
    """
    tb_k = np.asarray(st.T[n0 - 1:])
    fac = np.clip(0.9 * np.maximum(np.asarray(st.err[n0 - 1:]), 1e-10)
                  ** (-1.0 / est_order), 0.1, 4.0)
    hp = np.diff(tb_k) * fac
    if resolve is not None:  # the state's own frequency ||q''|| / ||q'|| must be resolved
        acc = np.asarray(st.A1[n0:])
        vel = np.asarray(st.V[n0:])
        w_state = np.linalg.norm(acc, axis=1) / np.maximum(np.linalg.norm(vel, axis=1),
                                                           1e-300)
        hp = np.minimum(hp, resolve / np.maximum(w_state, 1e-300))
    return tb_k, hp


def _march(st: Stepper, t0: float, t_end: float, bps: np.ndarray, h: float, *, h_max, h_min,
           omega_cap, block, resolve, progress, mesh) -> None:
    """Advance ``st`` from ``t0`` to ``t_end`` [s] block by block, first step ``h`` [s].

    The block length doubles (up to ``block``) while few steps are rejected and halves
    otherwise; each block ends at the next breakpoint at the latest.  With ``mesh`` the
    given step ends are replayed instead of planned.
    """
    t = t0
    prof = (np.array([t0, t_end]), np.array([h]))
    nb = min(8, block)
    ib = 0  # index of the next breakpoint
    mesh_pos = 0
    while t < t_end:
        while bps[ib] <= t:
            ib += 1
        tb = float(bps[ib])
        if mesh is not None:  # replay a given step sequence (Richardson check)
            tk = _replayed(mesh, mesh_pos, block, bps)
        else:
            tk = plan(t, tb, nb, prof, h_max, h_min, omega_cap)
        tk[0] = t
        if tk[-1] - t < 1e-14 * max(1.0, abs(t)):
            raise IntegrationError(f"the step size underflowed at t = {t:.9g} s")
        at_bp = bool(np.isclose(tk[-1], tb, rtol=0.0, atol=1e-12 * max(1.0, abs(tb))))
        if at_bp:
            tk[-1] = tb
        n0, rej0 = len(st.T), st.n_rejected
        st.advance(tk, at_bp)
        prof = _profile(st, n0, st.tab.est_order, resolve)
        nb = max(8, nb // 2) if st.n_rejected > rej0 + 2 else min(block, 2 * nb)
        t = float(prof[0][-1])
        mesh_pos += prof[0].size - 1 if mesh is None else tk.size - 1
        if progress is not None:
            progress(t)


def _outputs(st: Stepper, t_eval, t0: float, t_end: float):
    """``t_steps`` and ``(t, q, qd, qdd)`` on ``t_eval`` (default: the step ends)."""
    T_arr = np.asarray(st.T)
    Q_arr, V_arr, A_arr = np.asarray(st.Q), np.asarray(st.V), np.asarray(st.A1)
    if t_eval is None:
        return T_arr, (T_arr, Q_arr, V_arr, A_arr)
    span = t_end - t0
    t_out = np.asarray(t_eval, dtype=float).ravel()
    if t_out.size and (t_out.min() < t0 - 1e-12 * span or t_out.max() > t_end + 1e-12 * span):
        raise ParameterError("`t_eval` must lie in `t_span`")
    qo, vo, ao = _dense(t_out, T_arr, Q_arr, V_arr, np.asarray(st.A0), A_arr[1:])
    return T_arr, (t_out, qo, vo, ao)


def integrate(
    system: System,
    t_span: tuple[float, float],
    q0: np.ndarray,
    qd0: np.ndarray,
    *,
    rtol: float = 1e-4,
    atol: float = 1e-10,
    t_eval: np.ndarray | None = None,
    breakpoints=(),
    h_max: float | None = None,
    h_min: float = 0.0,
    h0: float | None = None,
    omega_max: float | Callable[[np.ndarray], np.ndarray] | None = None,
    omega_h: float = 1.0,
    method: str | Tableau = "radau4",
    block: int = 64,
    richardson: bool = False,
    filter_estimate: bool = True,
    resolve: float | None = None,
    progress: Callable[[float], None] | None = None,
    _mesh: np.ndarray | None = None,
) -> IntegrationResult:
    """Integrate ``M(t) q'' + C(t) q' + K(t) q = F(t)`` with error control.

    Parameters
    ----------
    system : callable
        ``system(t) -> (M, C, K, F)`` for times ``t (k,)`` [s]: ``M, C, K (k, n, n)``,
        ``F (k, n)``.  Called on many times at once (a block of steps); ``M`` must be
        invertible.  At a breakpoint it is called slightly inside each side
        (``1e-10 · max(1, |t|)``), to take one-sided limits.
    t_span : (float, float)
        Start and end time [s], ``t_end > t0``.
    q0, qd0 : (n,) array
        Initial displacement and velocity [units of ``q``, per s].
    rtol : float
        Relative tolerance: the global error in ``q``, relative to ``max_t max_i |q_i|``,
        is aimed at ``rtol`` (calibrated on closed-form and hoist problems).
    atol : float
        Absolute tolerance in the units of ``q`` (what counts as zero; set it to
        ``rtol`` times the expected amplitude when starting from rest).
    t_eval : (n_out,) array, optional
        Output times [s] in ``t_span``; default the step ends.
    breakpoints : sequence of float
        Times [s] where the matrices may jump (e.g. corners of a motion profile); they
        become step ends.
    h_max : float, optional
        Largest step [s]; default the whole span.
    h_min : float
        Smallest step [s]: a step this short is accepted whatever its error estimate
        (counted in ``n_forced``).  Use it where the error need not be controlled, e.g.
        where a component's frequency grows without bound (default 0: never).
    h0 : float, optional
        First step [s]; default ``min(h_max, span/1000)``.
    omega_max : float or callable, optional
        Largest frequency [rad/s] that must be resolved, ``omega_max(t (k,)) -> (k,)``;
        steps then satisfy ``h · omega_max(t) <= omega_h`` (at the step's start).
        Not needed for stability (the methods are A-stable).
    omega_h : float
        The bound on ``h · omega_max`` (dimensionless).
    method : str or Tableau
        ``"radau4"`` (default: order 7, L-stable), ``"lobatto4"`` (order 6), ``"lobatto5"``,
        ``"lobatto3"`` (order 4), ``"gauss2"``, ``"gauss3"``, ``"radau2"``, ``"radau3"``
        (any ``<family><stages>``, see :func:`.tableaux.tableau`), or a :class:`Tableau`.
    block : int
        Steps per block (per call of ``system``).
    richardson : bool
        Also run the bisected step sequence and report the difference as the error
        estimate (the returned trajectory is the coarse one).
    filter_estimate : bool
        Filter the embedded estimate with ``(I − γhJ)⁻¹`` (γ = 1/4, J the Jacobian of the
        first-order form at the step's end), so that components far too stiff to be
        resolved (ωh ≫ 1), and barely excited, do not dictate the step.
    resolve : float or None
        Steps satisfy ``h · ω_state <= resolve`` with the state's own frequency
        ``ω_state = ||q''|| / ||q'||`` [rad/s] at the step ends (dominated by the modes
        that carry the motion, blind to those barely excited).  A safeguard against the
        embedded estimate aliasing to zero when ``h ω ≈ 1`` or more; None turns it off.
    progress : callable, optional
        Called as ``progress(t)`` [s] after each block.

    Returns
    -------
    IntegrationResult

    Raises
    ------
    IntegrationError
        If the state becomes non-finite, a stage matrix is singular or the step size
        underflows (a :class:`~hoistsim.errors.SolverError`).
    ParameterError
        For impossible arguments (a ``ValueError``).
    """
    tab = tableau(method)
    t0, t_end, q0, qd0 = _checked(t_span, rtol, atol, h_min, q0, qd0)
    span = t_end - t0
    h_max = span if h_max is None else float(h_max)
    bps = _breakpoint_times(breakpoints, t0, t_end)
    sys_ = Counter(system)
    tau, tau_a = _transformed(rtol, atol, tab)
    a0 = initial_acceleration(sys_, t0, q0, qd0, _shift(t0))
    st = Stepper(sys_, tab, q0.size, tau, tau_a, h_min, t0, q0, qd0, a0, _shift,
                 replay=_mesh is not None, filter_estimate=filter_estimate)
    h = min(h_max, span / 1000.0) if h0 is None else float(h0)
    _march(st, t0, t_end, bps, h, h_max=h_max,
           h_min=h_min, omega_cap=_omega_cap(omega_max, omega_h), block=block,
           resolve=resolve, progress=progress, mesh=_mesh)
    T_arr, (t_out, qo, vo, ao) = _outputs(st, t_eval, t0, t_end)
    kind, est, n_eval, n_calls = "local-sum", st.local_sum, sys_.times, sys_.calls
    if richardson:
        fine = np.sort(np.concatenate([T_arr, 0.5 * (T_arr[1:] + T_arr[:-1])]))
        r2 = integrate(system, t_span, q0, qd0, rtol=rtol, atol=atol, t_eval=t_out,
                       breakpoints=breakpoints, method=tab, block=2 * block, _mesh=fine,
                       filter_estimate=filter_estimate)
        est, kind = float(np.max(np.abs(r2.q - qo))), "richardson"
        n_eval += r2.n_system_evaluations
        n_calls += r2.n_system_calls
    return IntegrationResult(
        t_out, qo, vo, ao, T_arr, T_arr.size - 1, st.n_rejected, st.n_forced, n_eval, n_calls,
        est, kind, tab.name,
    )
