"""The affine step maps of :func:`~hoistsim.solvers.integrators.collocation.integrate`.

Because ``M, C, K`` do not depend on ``q``, a collocation step of
``M(t) q'' + C(t) q' + K(t) q = F(t)``, written in Runge–Kutta–Nyström form with the
stage accelerations as unknowns, is an *affine map* of the state ``z = [q; q'; 1]``.
:func:`step_maps` builds the maps of a block of steps with one call of ``system`` (at
the distinct step ends and the interior stages) and one batched solve.

Shapes: ``n`` degrees of freedom, ``B`` steps in a block, ``s`` stages, ``w = 2n + 1``
columns of a map.  Times [s]; ``q`` in its own units, ``q'`` per second, ``q''`` per s².

A system may return its matrices as :class:`~.banded.BandedStack` (half-bandwidth ``p``):
the stage system of a fully implicit, stiffly accurate method (Radau IIA) is then one
banded matrix of half-bandwidth ``(p + 1) s − 1`` with the unknowns interleaved (degree
of freedom major, stage minor), factored once per step, and the maps stay factored
(:class:`BandedStepMaps`): ``O(n p² s³)`` per step instead of ``O(n³ s³)``; any other
tableau works on the dense matrices.
"""

from __future__ import annotations

import numpy as np

from ._banded_maps import BandedFilter, BandedStepMaps
from .banded import BandedStack
from .system import Counter, IntegrationError
from .tableaux import Tableau

FILTER_GAMMA = 0.25  # γ of the estimate's filter (I − γhJ)⁻¹


# ----------------------------------------------------------------------------
# the affine step maps of a block
# ----------------------------------------------------------------------------
def _evaluate(sys_: Counter, tab: Tableau, ts, te, left, right):
    """One ``system`` call at the distinct step ends and the interior stages of a block.

    Returns ``(M, C, K, F)`` at all evaluation times, ``idx (B, s)`` (each stage's row),
    and the rows of the block's start ``i_left`` and of the step ends ``i_e (B,)``.
    """
    s, B = tab.stages, ts.size
    h = te - ts
    interior = (tab.c > 0.0) & (tab.c < 1.0)
    ends, inv = np.unique(np.concatenate([[left[0]], ts, te]), return_inverse=True)
    i_left, i_s, i_e = inv[0], inv[1:B + 1], inv[B + 1:]
    ev_ends = ends.copy()
    ev_ends[i_left] += left[1]
    if right is not None:
        ev_ends[ends == right[0]] -= right[1]
    inner = (ts[:, None] + tab.c[None, interior] * h[:, None]).ravel()
    mats = sys_(np.concatenate([ev_ends, inner]))
    n_end = ends.size
    idx = np.empty((B, s), dtype=int)
    n_in = int(interior.sum())
    idx[:, interior] = n_end + np.arange(B * n_in).reshape(B, n_in)
    idx[:, tab.c == 0.0] = i_s[:, None]
    idx[:, tab.c == 1.0] = i_e[:, None]
    return mats, idx, i_left, i_e


def _stage_accelerations(tab: Tableau, h, Ms, Cs, Ks, Fs) -> np.ndarray:
    """The stage accelerations as affine maps of ``[q0; v0; 1]``: ``X (B, s, n, w)``.

    Solves the stage system with blocks ``δ_ij M_i + h A_ij C_i + h² (A²)_ij K_i``
    (``Ms, Cs, Ks (B, s, n, n)``, ``Fs (B, s, n)``); an explicit first stage (Lobatto)
    is solved on its own first.
    """
    B, s, n = Ms.shape[0], tab.stages, Ms.shape[2]
    w = 2 * n + 1
    A, A2 = tab.A, tab.A @ tab.A
    ch = (tab.c[None, :] * h[:, None])[:, :, None, None]
    R = np.concatenate([-Ks, -(Cs + ch * Ks), Fs[..., None]], axis=3)  # (B, s, n, w)
    X = np.empty((B, s, n, w))
    first = 1 if (tab.c[0] == 0.0 and not np.any(A[0])) else 0
    if first:  # an explicit first stage: the acceleration at the step's start
        X[:, 0] = np.linalg.solve(Ms[:, 0], R[:, 0])
        hA = h[:, None, None, None] * A[None, 1:, 0, None, None]
        hA2 = (h**2)[:, None, None, None] * A2[None, 1:, 0, None, None]
        R[:, 1:] -= (hA * Cs[:, 1:] + hA2 * Ks[:, 1:]) @ X[:, 0][:, None]
    si = s - first
    Ai, A2i = A[first:, first:], A2[first:, first:]
    hh = h[:, None, None, None, None]
    S = (np.eye(si)[None, :, None, :, None] * Ms[:, first:, :, None, :]
         + hh * Ai[None, :, None, :, None] * Cs[:, first:, :, None, :]
         + hh**2 * A2i[None, :, None, :, None] * Ks[:, first:, :, None, :])
    X[:, first:] = np.linalg.solve(
        S.reshape(B, si * n, si * n), R[:, first:].reshape(B, si * n, w)
    ).reshape(B, si, n, w)
    return X


def empty_maps(G, size: int):
    """Step maps (or filters) of ``size`` steps shaped like ``G`` (dense, or the factored
    :class:`BandedStepMaps` / :class:`BandedFilter`)."""
    if isinstance(G, BandedStepMaps | BandedFilter):
        return G.empty(size)
    return np.empty((size,) + G.shape[1:])


def apply_map(G, k: int, z: np.ndarray) -> np.ndarray:
    """``G[k] @ z`` for dense maps or :class:`BandedStepMaps`."""
    return G.apply(k, z) if isinstance(G, BandedStepMaps) else G[k] @ z


def apply_filter(P, x: np.ndarray) -> np.ndarray:
    """``P[k] @ x[k]`` for every step: the filtered velocity estimate ``(B, n)`` from
    ``x = [e_v; e_q] (B, 2n)``, for dense filters or a :class:`BandedFilter`."""
    return P.apply(x) if isinstance(P, BandedFilter) else np.einsum("bij,bj->bi", P, x)


def _end_maps(tab: Tableau, h, X, Me, Ce, Ke, Fe) -> np.ndarray:
    """Row blocks ``q1, v1, a1, e_q, e_v`` of the step maps, ``(B, 5n, w)``.

    ``Me, Ce, Ke (B, n, n)``, ``Fe (B, n)`` are the matrices at the step ends; the
    acceleration there is the last stage if the method is stiffly accurate, otherwise
    it solves the equation of motion.
    """
    n = X.shape[2]
    eye = np.eye(n)
    h2, h1 = (h**2)[:, None, None], h[:, None, None]
    Q1 = h2 * np.einsum("j,bjnk->bnk", tab.b @ tab.A, X)
    Q1[:, :, :n] += eye
    Q1[:, :, n:2 * n] += h1 * eye
    V1 = h1 * np.einsum("j,bjnk->bnk", tab.b, X)
    V1[:, :, n:2 * n] += eye
    if tab.c[-1] == 1.0 and np.allclose(tab.A[-1], tab.b):  # stiffly accurate
        A1 = X[:, -1]
    else:  # the equation of motion at the step's end
        rhs1 = -Ce @ V1 - Ke @ Q1
        rhs1[:, :, -1] += Fe
        A1 = np.linalg.solve(Me, rhs1)
    Eq = h2 * np.einsum("j,bjnk->bnk", tab.d @ tab.A, X)
    Ev = h1 * np.einsum("j,bjnk->bnk", tab.d, X)
    return np.concatenate([Q1, V1, A1, Eq, Ev], axis=1)


def _filter_maps(h, Me, Ce, Ke) -> np.ndarray:
    """The estimate's filter ``(I − γhJ)⁻¹`` with the step-end matrices, ``(B, n, 2n)``.

    As in RADAU5 it leaves resolved components alone and damps unresolved stiff ones:
    ``x_v = P [e_v; e_q]``, ``x_q = e_q + γh x_v``.
    """
    gh = (FILTER_GAMMA * h)[:, None, None]
    return np.linalg.solve(Me + gh * Ce + gh**2 * Ke, np.concatenate([Me, -gh * Ke], axis=2))


def step_maps(sys_: Counter, tab: Tableau, ts: np.ndarray, te: np.ndarray,
              left: tuple[float, float], right: tuple[float, float] | None,
              estimate: bool = True, z0: np.ndarray | None = None,
              ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Affine maps of the steps ``ts[k] → te[k]`` [s] applied to ``[q0; v0; 1]``.

    The steps need not be contiguous; the matrices at shared ends are evaluated once.

    Parameters
    ----------
    sys_ : Counter
        The counted ``system(t) -> (M, C, K, F)``.
    tab : Tableau
    ts, te : (B,) ndarray
        Start and end times of the steps [s].
    left : (t, shift)
        The block's first time; it is evaluated at ``t + shift`` (a right limit) [s].
    right : (t, shift) or None
        A breakpoint ending the block, evaluated at ``t − shift`` (a left limit) [s].
    estimate : bool
        Build the estimate's filter ``P`` (False: a replayed step sequence, whose steps
        are not judged; ``P`` is None).
    z0 : (2n + 1,) ndarray, optional
        The state ``[q0; v0; 1]`` at ``left[0]``, whose acceleration is returned (None:
        not wanted, a block that continues from a known one).

    Returns
    -------
    G : (B, 5n, 2n + 1) ndarray
        Row blocks ``q1, v1, a1`` (the state and acceleration at the step's end) and
        ``e_q, e_v`` (the embedded error estimate without its start-derivative term).
    a0 : (n,) ndarray or None
        The acceleration at ``left[0]`` (the block's start) of the state ``z0``: one
        solve with ``M``, not the map of ``2n + 1`` columns (None without ``z0``).
    P : (B, n, 2n) ndarray or None
        The estimate's filter: ``x_v = P [e_v; e_q]``, ``x_q = e_q + γh x_v``.

    Raises
    ------
    IntegrationError
        If a map is not finite (a singular stage matrix or non-finite matrices).
    """
    h = te - ts
    (M_, C_, K_, F_), idx, i_left, i_e = _evaluate(sys_, tab, ts, te, left, right)
    banded = isinstance(M_, BandedStack)
    if banded and not _banded_ok(tab):  # an explicit stage, or not stiffly accurate
        M_, C_, K_, banded = M_.todense(), C_.todense(), K_.todense(), False
    with np.errstate(all="ignore"):
        a0 = None if z0 is None else _start_acceleration(M_, C_, K_, F_, i_left, z0)
        if banded:
            G = BandedStepMaps.build(tab, h, M_[idx], C_[idx], K_[idx], F_[idx])
            P = (BandedFilter.build(FILTER_GAMMA * h, M_[i_e], C_[i_e], K_[i_e]) if estimate
                 else None)
        else:
            X = _stage_accelerations(tab, h, M_[idx], C_[idx], K_[idx], F_[idx])
            Me, Ce, Ke = M_[i_e], C_[i_e], K_[i_e]
            G = _end_maps(tab, h, X, Me, Ce, Ke, F_[i_e])
            P = _filter_maps(h, Me, Ce, Ke) if estimate else None
    if not (_finite(G) and (a0 is None or _finite(a0)) and (P is None or _finite(P))):
        raise IntegrationError(
            f"the step maps are not finite on [{ts[0]:.6g}, {te[-1]:.6g}] s: a stage matrix "
            "is singular or `system` returned non-finite matrices"
        )
    return G, a0, P


def _start_acceleration(M_, C_, K_, F_, i: int, z0: np.ndarray) -> np.ndarray:
    """``M⁻¹ (F − K q0 − C v0)`` at row ``i`` of the block's matrices (dense or banded)."""
    n = F_.shape[-1]
    q0, v0 = z0[:n], z0[n:2 * n]
    if isinstance(M_, BandedStack):
        one = slice(i, i + 1)
        M, C, K = M_[one].todense()[0], C_[one].todense()[0], K_[one].todense()[0]
    else:
        M, C, K = M_[i], C_[i], K_[i]
    return np.linalg.solve(M, F_[i] - K @ q0 - C @ v0)


def _finite(x) -> bool:
    """Whether maps (dense or factored) hold finite numbers only."""
    if isinstance(x, BandedStepMaps | BandedFilter):
        return x.finite
    return bool(np.all(np.isfinite(x)))


def _banded_ok(tab: Tableau) -> bool:
    """Whether the banded stage solve applies: every stage implicit, stiffly accurate."""
    explicit_first = tab.c[0] == 0.0 and not np.any(tab.A[0])
    stiffly_accurate = tab.c[-1] == 1.0 and np.allclose(tab.A[-1], tab.b)
    return not explicit_first and stiffly_accurate


def initial_acceleration(sys_: Counter, t0: float, q0, qd0, shift: float) -> np.ndarray:
    """``q''(t0) (n,)`` from the equation of motion at ``t0 + shift`` [s] (a right limit)."""
    M, C, K, F = sys_(np.array([t0 + shift]))
    if isinstance(M, BandedStack):
        M, C, K = M.todense(), C.todense(), K.todense()
    return np.linalg.solve(M[0], F[0] - C[0] @ qd0 - K[0] @ q0)
