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

from .errors import ParameterError, SolverError

__all__ = ["NewmarkResult", "newmark"]


@dataclass(frozen=True)
class NewmarkResult:
    """Trajectory of a Newmark-β integration.

    Attributes
    ----------
    q, qd, qdd : (n_t, n) ndarray
        Displacements, velocities and accelerations at the grid times.
    beta, gamma : float
        The Newmark parameters used.
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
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
        Called as ``progress(n_done)`` every few hundred steps.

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
    dt = np.diff(time)
    if np.any(dt <= 0):
        raise ParameterError("`time` must be strictly increasing")
    q0, qd0 = np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float)
    qdd = np.empty((1, n))
    try:
        qdd[0] = np.linalg.solve(M[0], F[0] - C[0] @ qd0 - K[0] @ q0)
        # the step matrices for every step at once: S = M + γ Δt C + β Δt² K
        g = (gamma * dt)[:, None, None]
        b = (beta * dt**2)[:, None, None]
        S_inv = np.linalg.inv(M[1:] + g * C[1:] + b * K[1:])
        # q̈_{k+1} = S⁻¹F − S⁻¹[C K] (v*, q*): one product per step in the loop below
        G = S_inv @ np.concatenate([C[1:], K[1:]], axis=2)
        f = np.einsum("kij,kj->ki", S_inv, F[1:])
    except np.linalg.LinAlgError as err:
        raise SolverError(
            f"a Newmark step matrix is singular ({err}); the mass matrix must be positive "
            "definite — check the number of modes against the quadrature"
        ) from None
    q = np.empty((nt, n))
    qd = np.empty((nt, n))
    qdd = np.concatenate([qdd, np.empty((nt - 1, n))])
    q[0], qd[0] = q0, qd0
    c1 = (1.0 - gamma) * dt
    c2 = (0.5 - beta) * dt**2
    c3 = beta * dt**2
    c4 = gamma * dt
    pred = np.empty(2 * n)  # (v*, q*)
    vs, qs = pred[:n], pred[n:]
    with np.errstate(invalid="ignore", over="ignore"):  # non-finite states are checked
        for k in range(nt - 1):
            np.multiply(c1[k], qdd[k], out=vs)
            vs += qd[k]
            np.multiply(c2[k], qdd[k], out=qs)
            qs += q[k]
            qs += dt[k] * qd[k]
            acc = f[k] - G[k] @ pred
            qdd[k + 1] = acc
            q[k + 1] = qs + c3[k] * acc
            qd[k + 1] = vs + c4[k] * acc
            if (k & 1023) == 1023:
                if not np.all(np.isfinite(q[k + 1])):
                    _nonfinite(time, q, k + 1)
                if progress is not None:
                    progress(k + 1)
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
        _nonfinite(time, q, nt - 1)
    if progress is not None:
        progress(nt - 1)
    return NewmarkResult(q, qd, qdd, beta, gamma)


def _nonfinite(time, q, upto) -> None:
    bad = np.flatnonzero(~np.all(np.isfinite(q[: upto + 1]), axis=1))  # first bad row
    t_bad = time[bad[0]] if bad.size else time[upto]
    raise SolverError(
        f"the state became non-finite at t = {t_bad:g} s; try a smaller `solver.dt` or "
        "fewer modes, and check the case for an impossible input"
    )


def _check(beta, gamma) -> tuple[float, float]:
    beta, gamma = float(beta), float(gamma)
    if not (0.0 <= beta <= 0.5) or not np.isfinite(beta):
        raise ParameterError(f"`solver.beta` = {beta:g} must lie in [0, 0.5]; 0.25 is standard")
    if not (0.0 < gamma <= 1.0) or not np.isfinite(gamma):
        raise ParameterError(f"`solver.gamma` = {gamma:g} must lie in (0, 1]; 0.5 is standard")
    return beta, gamma
