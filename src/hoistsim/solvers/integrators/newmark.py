"""Newmark-β integration of M(t) q̈ + C(t) q̇ + K(t) q = F(t) with time-varying matrices.

This module knows nothing of ropes: it takes the matrices on a time grid and
returns the trajectory.  With γ = 1/2 the method is second-order accurate; with
γ = 1/2, β = 1/4 (average acceleration, the default) it is unconditionally
stable for constant symmetric positive systems.  Any γ, β may be chosen
(γ ≠ 1/2 is first order).

Shapes follow one convention: time is the first axis; ``M, C, K`` are
``(n_t, n, n)``, ``F`` and the results ``(n_t, n)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError, SolverError

__all__ = ["NewmarkResult", "newmark", "newmark_stepwise", "richardson_error"]


@dataclass(frozen=True)
class NewmarkResult:
    """Trajectory of a Newmark-β integration.

    Attributes
    ----------
    q, q_dot, q_ddot : (n_t, n) ndarray
        Displacements, velocities and accelerations at the grid times.
    beta, gamma : float
        The Newmark parameters used.
    """

    q: np.ndarray
    q_dot: np.ndarray
    q_ddot: np.ndarray
    beta: float
    gamma: float


def newmark(
    time: np.ndarray,
    M: np.ndarray,
    C: np.ndarray,
    K: np.ndarray,
    F: np.ndarray,
    q0: np.ndarray,
    qd0: np.ndarray,
    *,
    beta: float = 0.25,
    gamma: float = 0.5,
    progress=None,
) -> NewmarkResult:
    """Integrate ``M q̈ + C q̇ + K q = F`` from ``(q0, qd0)`` over ``time``.

    All step matrices are factorised at once (batched), so the loop does one
    matrix–vector product per step.  For systems too large to hold on the whole
    grid use :func:`newmark_stepwise`.

    Parameters
    ----------
    time : (n_t,) array
        Strictly increasing times [s] (need not be uniform).
    M, C, K : (n_t, n, n) arrays
        Mass, damping and stiffness matrices at each time.
    F : (n_t, n) array
        Load vector at each time.
    q0, qd0 : (n,) arrays
        Initial displacement and velocity.
    beta, gamma : float
        Newmark parameters, ``0 <= beta <= 1/2``, ``0 < gamma <= 1``.
    progress : callable or None
        Called as ``progress(n_done)`` every 1,024 steps and at the end.

    Returns
    -------
    NewmarkResult

    Raises
    ------
    SolverError
        If the state becomes non-finite or a step matrix is singular.
    """
    beta, gamma = _check(beta, gamma)
    time = np.asarray(time, dtype=float)
    nt, n = F.shape
    if M.shape != (nt, n, n) or C.shape != M.shape or K.shape != M.shape:
        raise ParameterError(
            f"`M`, `C`, `K` must have shape {(nt, n, n)} to match `F` {F.shape}; got "
            f"{M.shape}, {C.shape}, {K.shape}"
        )
    dt = _steps(time)
    with _singular_is_error():
        qdd0 = np.linalg.solve(M[0], F[0] - C[0] @ qd0 - K[0] @ q0)
        # the step matrices for every step at once: S = M + γ Δt C + β Δt² K, and
        # q̈_{k+1} = S⁻¹F − S⁻¹[C K] (v*, q*): one product per step
        S_inv = np.linalg.inv(M[1:] + (gamma * dt)[:, None, None] * C[1:]
                              + (beta * dt**2)[:, None, None] * K[1:])
        G = S_inv @ np.concatenate([C[1:], K[1:]], axis=2)
        f = np.einsum("kij,kj->ki", S_inv, F[1:])

    def step(k, pred):
        return f[k] - G[k] @ pred

    return _integrate(time, step, q0, qd0, qdd0, beta, gamma, progress)


def newmark_stepwise(
    time: np.ndarray,
    system,
    q0: np.ndarray,
    qd0: np.ndarray,
    *,
    beta: float = 0.25,
    gamma: float = 0.5,
    progress=None,
    solve=np.linalg.solve,
) -> NewmarkResult:
    """Newmark-β for a system given step by step: ``system(k) -> (M, C, K, F)`` at ``time[k]``.

    Each step solves one linear system; memory is O(n²), not O(n_t n²).  ``M, C, K``
    may be any matrices with ``+``, scalar ``*`` and ``@`` (dense arrays, or
    :class:`hoistsim.banded.Banded` with ``solve=hoistsim.banded.solve``).
    Parameters and result as in :func:`newmark`.
    """
    beta, gamma = _check(beta, gamma)
    time = np.asarray(time, dtype=float)
    dt = _steps(time)
    M0, C0, K0, F0 = system(0)
    with _singular_is_error():
        qdd0 = solve(M0, F0 - C0 @ qd0 - K0 @ q0)
    n = q0.size

    def step(k, pred):
        M, C, K, F = system(k + 1)
        S = M + (gamma * dt[k]) * C + (beta * dt[k] ** 2) * K
        with _singular_is_error():
            return solve(S, F - C @ pred[:n] - K @ pred[n:])

    return _integrate(time, step, q0, qd0, qdd0, beta, gamma, progress)


def _integrate(time, step, q0, qd0, qdd0, beta, gamma, progress) -> NewmarkResult:
    """The Newmark recurrence: predict (v*, q*), solve for q̈_{k+1}, correct."""
    nt, n = time.size, np.size(q0)
    dt = np.diff(time)
    q, qd, qdd = np.empty((nt, n)), np.empty((nt, n)), np.empty((nt, n))
    q[0], qd[0], qdd[0] = q0, qd0, qdd0
    c1, c2 = (1.0 - gamma) * dt, (0.5 - beta) * dt**2
    c3, c4 = beta * dt**2, gamma * dt
    pred = np.empty(2 * n)  # (v*, q*)
    vs, qs = pred[:n], pred[n:]
    with np.errstate(invalid="ignore", over="ignore"):  # non-finite states are checked
        for k in range(nt - 1):
            np.multiply(c1[k], qdd[k], out=vs)
            vs += qd[k]
            np.multiply(c2[k], qdd[k], out=qs)
            qs += q[k]
            qs += dt[k] * qd[k]
            acc = step(k, pred)
            qdd[k + 1] = acc
            q[k + 1] = qs + c3[k] * acc
            qd[k + 1] = vs + c4[k] * acc
            if (k & 1023) == 1023:
                if not np.all(np.isfinite(q[k + 1])):
                    _nonfinite(time, q, k + 1, beta, gamma)
                if progress is not None:
                    progress(k + 1)
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        _nonfinite(time, q, nt - 1, beta, gamma)
    if progress is not None:
        progress(nt - 1)
    return NewmarkResult(q, qd, qdd, beta, gamma)


def richardson_error(time: np.ndarray, fine: NewmarkResult, coarse: NewmarkResult,
                     of: str = "q") -> np.ndarray:
    """Estimated global error ``(n_t, n)`` of ``fine`` from ``coarse``, the same problem on
    every other step of ``time`` (``time[::2]``); ``of``: the field, ``"q"`` or ``"q_dot"``.

    Newmark-β is of order ``p = 2`` for γ = 1/2 (else 1): the error of the coarse run is
    ``2^p`` times the fine one's, so ``(q_fine − q_coarse)/(2^p − 1)`` estimates the fine
    run's error at the shared times; between them it is interpolated linearly.
    """
    p = 2 if abs(fine.gamma - 0.5) < 1e-12 else 1
    t2 = time[::2]
    d = (getattr(fine, of)[::2] - getattr(coarse, of)) / (2.0**p - 1.0)
    if d.shape[0] == time.size:
        return d
    return np.stack([np.interp(time, t2, d[:, j]) for j in range(d.shape[1])], axis=1)


def _steps(time: np.ndarray) -> np.ndarray:
    dt = np.diff(time)
    if dt.size == 0 or np.any(dt <= 0):
        raise ParameterError("`time` must have at least two strictly increasing values")
    return dt


class _singular_is_error:
    """Turn a singular step matrix into a SolverError that says what to check."""

    def __enter__(self):
        return self

    def __exit__(self, kind, err, tb):
        if kind is not None and issubclass(kind, np.linalg.LinAlgError):
            raise SolverError(
                f"a Newmark step matrix is singular ({err}); the mass matrix must be positive "
                "definite (check the number of unknowns against the quadrature)"
            ) from None
        return False


def _nonfinite(time, q, upto, beta, gamma) -> None:
    bad = np.flatnonzero(~np.all(np.isfinite(q[: upto + 1]), axis=1))  # first bad row
    t_bad = time[bad[0]] if bad.size else time[upto]
    stable = 0.25 * (gamma + 0.5) ** 2  # unconditional stability from this beta on
    why = ("" if beta >= stable - 1e-12 else
           f"; with beta = {beta:g} below (gamma + 1/2)^2/4 it is only conditionally stable: "
           f"raise `beta` (now {beta:g}) to at least {stable:g}, or shorten the step")
    raise SolverError(
        f"the Newmark state became non-finite at t = {t_bad:g} s: the step is too long for "
        f"the system (or its input is not finite){why}"
    )


def _check(beta, gamma) -> tuple[float, float]:
    beta, gamma = float(beta), float(gamma)
    if not (0.0 <= beta <= 0.5) or not np.isfinite(beta):
        raise ParameterError(f"`beta` = {beta:g} must lie in [0, 0.5]; 0.25 is standard")
    if not (0.0 < gamma <= 1.0) or not np.isfinite(gamma):
        raise ParameterError(f"`gamma` = {gamma:g} must lie in (0, 1]; 0.5 is standard")
    return beta, gamma
