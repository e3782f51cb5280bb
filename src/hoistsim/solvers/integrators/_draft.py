"""Error-controlled collocation integrator for linear time-varying second-order systems.

Solves ``M(t) q'' + C(t) q' + K(t) q = F(t)`` from ``q(t0) = q0``, ``q'(t0) = qd0``.
The module knows nothing of ropes: it asks a vectorised callable for the matrices
at many times at once and returns the trajectory on a uniform output grid.

Method
------
A collocation Runge–Kutta method (Gauss, Radau IIA or Lobatto IIIA nodes) written
in Runge–Kutta–Nyström form: the unknowns of a step are the ``s`` stage
accelerations ``Acc_i``, with block ``(i, j)`` of the stage matrix
``δ_ij M_i + h A_ij C_i + h² (A²)_ij K_i``.  Because the matrices do not depend on
``q``, every step is an *affine map* of the state; the maps of a block of steps are
built with one call of ``system`` on all their stage times and one batched
``np.linalg.solve``.  The sequential part is then one small matrix–vector product
per step.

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

Shapes: time is the first axis; ``n`` degrees of freedom.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from math import factorial

import numpy as np

__all__ = ["IntegrationError", "IntegrationResult", "Tableau", "collocation", "integrate"]

System = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


class IntegrationError(RuntimeError):
    """The integration failed (non-finite state, singular stage matrix, step too small)."""


# ----------------------------------------------------------------------------
# tableaux
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Tableau:
    """A collocation Runge–Kutta method and its embedded error estimator.

    Attributes
    ----------
    name : str
    c : (s,) ndarray
        Nodes in [0, 1].
    A : (s, s) ndarray
        Runge–Kutta matrix (``A²`` gives the Nyström coefficients).
    b : (s,) ndarray
        Weights.
    order : int
        Classical order ``p`` of the step.
    d_start : float
        Error-estimator weight of the derivative at the step's start (0 if the first
        node is 0, where that derivative is a stage).
    d : (s,) ndarray
        Error-estimator weights of the stage derivatives.
    est_order : int
        ``m``: the estimate is ``O(h^m)`` (that of an order ``m − 1`` quadrature).
    """

    name: str
    c: np.ndarray
    A: np.ndarray
    b: np.ndarray
    order: int
    d_start: float
    d: np.ndarray
    est_order: int

    @property
    def stages(self) -> int:
        """Number of stages ``s``."""
        return self.c.size

    @property
    def new_evaluations(self) -> int:
        """Matrix evaluations per step, sharing the step ends between steps."""
        inner = int(np.sum((self.c > 0.0) & (self.c < 1.0)))
        return inner + 1


def _nodes(family: str, s: int) -> tuple[np.ndarray, int]:
    leg = np.polynomial.legendre.Legendre
    if family == "gauss":
        x, p = leg.basis(s).roots(), 2 * s
    elif family == "radau":
        x, p = (leg.basis(s) - leg.basis(s - 1)).roots(), 2 * s - 1  # right Radau: +1
    elif family == "lobatto":
        if s < 2:
            raise ValueError("Lobatto IIIA needs s >= 2")
        x = np.concatenate([[-1.0], leg.basis(s - 1).deriv().roots(), [1.0]])
        p = 2 * s - 2
    else:
        raise ValueError(f"unknown collocation family {family!r}; use gauss, radau or lobatto")
    c = np.sort(0.5 * (np.real(x) + 1.0))
    c[np.abs(c) < 1e-14] = 0.0
    c[np.abs(c - 1.0) < 1e-14] = 1.0
    return c, p


def collocation(family: str = "lobatto", s: int = 4) -> Tableau:
    """The collocation method of ``s`` stages on Gauss, Radau IIA or Lobatto IIIA nodes.

    Parameters
    ----------
    family : {"gauss", "radau", "lobatto"}
        Gauss–Legendre (order 2s, A-stable, symmetric), Radau IIA (order 2s − 1,
        L-stable) or Lobatto IIIA (order 2s − 2, A-stable, symmetric; its end nodes
        are shared by consecutive steps; s = 2 is the trapezoidal rule, i.e. Newmark
        with β = 1/4, γ = 1/2).
    s : int
        Number of stages.

    Returns
    -------
    Tableau
    """
    c, p = _nodes(family, s)
    V = np.vander(c, s, increasing=True)  # V_ik = c_i^k
    L = np.linalg.inv(V)  # ℓ_j(τ) = Σ_k L_kj τ^k
    k = np.arange(s)
    A = (c[:, None] ** (k + 1) / (k + 1)) @ L
    b = (1.0 / (k + 1)) @ L
    # embedded estimator on the nodes z = {0} ∪ c: weights d ⟂ 1, z, ..., z^(m-2)
    has_zero = c[0] == 0.0
    z = c if has_zero else np.concatenate([[0.0], c])
    m = z.size
    W = np.vander(z, m, increasing=True).T  # rows: moments 0..m-1
    rhs = np.zeros(m)
    rhs[-1] = factorial(m - 1) / factorial(m)  # Σ d z^(m-1) = 1/m
    dz = np.linalg.solve(W, rhs)
    d_start, d = (0.0, dz) if has_zero else (float(dz[0]), dz[1:])
    return Tableau(f"{family}{s}", c, A, b, p, d_start, d, m)


# ----------------------------------------------------------------------------
# result
# ----------------------------------------------------------------------------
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
        Accepted and rejected steps (a rejection discards the rest of its block).
    n_forced : int
        Steps of length ``h_min`` accepted although their estimate exceeded the
        tolerance.
    n_system_evaluations : int
        Times at which ``system`` was evaluated (the dominant cost).
    n_system_calls : int
        Calls of ``system``.
    error_estimate : float
        A-posteriori estimate of max over ``t`` of ``max_i |Δq_i|``: with
        ``richardson=True`` the difference to a run on the bisected steps (reliable,
        doubles the cost); otherwise the sum of the embedded local estimates, an
        upper bound that is pessimistic by orders of magnitude at tight tolerances.
    error_estimate_kind : {"richardson", "local-sum"}
    method : str
    status : {"success"}
    message : str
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
    status: str = "success"
    message: str = "The integration reached t_end."


# ----------------------------------------------------------------------------
# one block of steps: affine step maps
# ----------------------------------------------------------------------------
class _Counter:
    def __init__(self, system: System) -> None:
        self.system, self.times, self.calls = system, 0, 0

    def __call__(self, t: np.ndarray):
        self.times += t.size
        self.calls += 1
        return self.system(t)


def _step_maps(sys_: _Counter, tab: Tableau, ts: np.ndarray, te: np.ndarray, n: int,
               left: tuple[float, float], right: tuple[float, float] | None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Affine maps of the steps ``ts[k] → te[k]`` applied to ``[q0; v0; 1]``.

    The steps need not be contiguous; the matrices at shared ends are evaluated once.

    Parameters
    ----------
    left : (t, shift)
        The block's first time; it is evaluated at ``t + shift`` (a right limit).
    right : (t, shift) or None
        A breakpoint ending the block, evaluated at ``t − shift`` (a left limit).

    Returns
    -------
    G : (B, 5n, 2n + 1) ndarray
        Row blocks ``q1, v1, a1`` (the state and acceleration at the step's end) and
        ``e_q, e_v`` (the embedded error estimate without its start-derivative term).
    G0 : (n, 2n + 1) ndarray
        The acceleration at ``left[0]`` (the block's start).
    P : (B, n, 2n) ndarray
        The estimate's filter: ``x_v = P [e_v; e_q]``, ``x_q = e_q + γh x_v``.
    """
    s, B, w = tab.stages, ts.size, 2 * n + 1
    h = te - ts
    interior = (tab.c > 0.0) & (tab.c < 1.0)
    # evaluation times: the distinct step ends and the interior stages, one system call
    ends, inv = np.unique(np.concatenate([[left[0]], ts, te]), return_inverse=True)
    i_left, i_s, i_e = inv[0], inv[1:B + 1], inv[B + 1:]
    ev_ends = ends.copy()
    ev_ends[i_left] += left[1]
    if right is not None:
        ev_ends[ends == right[0]] -= right[1]
    inner = (ts[:, None] + tab.c[None, interior] * h[:, None]).ravel()
    M_, C_, K_, F_ = sys_(np.concatenate([ev_ends, inner]))
    n_end = ends.size
    idx = np.empty((B, s), dtype=int)  # each stage's row in the evaluations
    n_in = int(interior.sum())
    idx[:, interior] = n_end + np.arange(B * n_in).reshape(B, n_in)
    idx[:, tab.c == 0.0] = i_s[:, None]
    idx[:, tab.c == 1.0] = i_e[:, None]
    with np.errstate(all="ignore"):
        G0 = np.linalg.solve(M_[i_left], np.concatenate([-K_[i_left], -C_[i_left],
                                                          F_[i_left][:, None]], axis=1))
        Ms, Cs, Ks, Fs = M_[idx], C_[idx], K_[idx], F_[idx]  # (B, s, n, n), (B, s, n)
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
        eye = np.eye(n)
        h2, h1 = (h**2)[:, None, None], h[:, None, None]
        Q1 = h2 * np.einsum("j,bjnk->bnk", tab.b @ A, X)
        Q1[:, :, :n] += eye
        Q1[:, :, n:2 * n] += h1 * eye
        V1 = h1 * np.einsum("j,bjnk->bnk", tab.b, X)
        V1[:, :, n:2 * n] += eye
        if tab.c[-1] == 1.0 and np.allclose(A[-1], tab.b):  # stiffly accurate
            A1 = X[:, -1]
        else:  # the equation of motion at the step's end
            rhs1 = -C_[i_e] @ V1 - K_[i_e] @ Q1
            rhs1[:, :, -1] += F_[i_e]
            A1 = np.linalg.solve(M_[i_e], rhs1)
        Eq = h2 * np.einsum("j,bjnk->bnk", tab.d @ A, X)
        Ev = h1 * np.einsum("j,bjnk->bnk", tab.d, X)
        # the estimate's filter (I − γhJ)⁻¹ with the step-end matrices (as in RADAU5):
        # it leaves resolved components alone and damps unresolved stiff ones
        Me, Ce, Ke = M_[i_e], C_[i_e], K_[i_e]
        gh = (_FILTER_GAMMA * h)[:, None, None]
        P = np.linalg.solve(Me + gh * Ce + gh**2 * Ke, np.concatenate([Me, -gh * Ke], axis=2))
    G = np.concatenate([Q1, V1, A1, Eq, Ev], axis=1)
    if not (np.all(np.isfinite(G)) and np.all(np.isfinite(G0)) and np.all(np.isfinite(P))):
        raise IntegrationError(
            f"the step maps are not finite on [{ts[0]:.6g}, {te[-1]:.6g}] s: a stage matrix "
            "is singular or `system` returned non-finite matrices"
        )
    return G, G0, P


def _plan(t: float, tb: float, nb: int, prof, h_max: float, h_min: float,
          omega_cap) -> np.ndarray:
    """Up to ``nb`` step ends from ``t``, landing on ``tb``, following a step profile.

    ``prof = (tp, hp)``: the proposed step size ``hp[k]`` on ``[tp[k], tp[k+1]]``.  Past
    ``tp[-1]`` a falling trend of the last proposals is extrapolated linearly (the steps
    shrink like the time left before a singular end), a rising one is not; the block
    reaches at most one trial span past ``tp[-1]``.  A step takes the smallest proposal
    it overlaps.
    """
    tp, hp = prof
    mid = 0.5 * (tp[:-1] + tp[1:])
    slope = 0.0
    if hp.size >= 3:
        j = slice(max(0, hp.size - 6), hp.size)
        slope = min(float(np.polyfit(mid[j], hp[j], 1)[0]), 0.0)
    t_far = tp[-1] + (tp[-1] - tp[0])

    def proposal(tau: float) -> float:
        if tau >= tp[-1]:
            return max(float(hp[-1]) + slope * (tau - mid[-1]), 0.1 * float(hp[-1]))
        k = min(max(int(np.searchsorted(tp, tau, side="right")) - 1, 0), hp.size - 1)
        return float(hp[k])

    out = [t]
    tau = t
    while len(out) <= nb and tau < t_far:
        h = proposal(tau)
        h = min(h, proposal(tau + h), h_max, omega_cap(tau))
        if tau < tp[-1]:
            k = min(max(int(np.searchsorted(tp, tau, side="right")) - 1, 0), hp.size - 1)
            k2 = min(max(int(np.searchsorted(tp, tau + h, side="left")) - 1, k), hp.size - 1)
            h = min(h, float(np.min(hp[k:k2 + 1])))
        h = max(h, h_min)
        rest = tb - tau
        if rest <= h * (1.0 + 1e-9):
            out.append(tb)
            break
        if rest < 2.0 * h:
            h = 0.5 * rest
        tau = tau + h
        out.append(tau)
    return np.asarray(out)


class _Stepper:
    """Runs the affine step maps of a block, subdividing a step whose estimate fails.

    The maps do not depend on the state, so a rejected step is replaced by shorter
    steps (one more call of ``system``) while the maps of the block's later steps stay
    valid: nothing evaluated is thrown away.
    """

    def __init__(self, sys_, tab, n, tau, tau_a, h_min, t0, q0, qd0, a0, shift,
                 replay=False, filter_estimate=True) -> None:
        self.filter = filter_estimate
        self.smooth = True
        self.err_prev = 0.0
        self.sys_, self.tab, self.n = sys_, tab, n
        self.tau, self.tau_a, self.h_min, self.shift = tau, tau_a, h_min, shift
        self.replay = replay
        self.T, self.Q, self.V, self.A1, self.A0 = [t0], [q0], [qd0], [a0], []
        self.err = []
        self.z = np.concatenate([q0, qd0, [1.0]])
        self.a0 = a0
        self.q_bar, self.v_bar = float(np.max(np.abs(q0))), float(np.max(np.abs(qd0)))
        self.n_rejected = self.n_forced = 0
        self.local_sum = 0.0

    def advance(self, tk: np.ndarray, at_bp: bool) -> None:
        """Take the steps ``tk[k] → tk[k+1]`` (``tk[-1]`` a breakpoint if ``at_bp``).

        Each pass runs the recurrence over all pending steps, accepts those before the
        first failure and subdivides *every* failing step (their estimates, from a
        slightly wrong state, still tell how much), with one ``system`` call per pass.
        """
        n, tab = self.n, self.tab
        left = (float(tk[0]), self.shift(tk[0]))
        right = (float(tk[-1]), self.shift(tk[-1])) if at_bp else None
        ts, te = tk[:-1].copy(), tk[1:].copy()
        G, G0, P = _step_maps(self.sys_, tab, ts, te, n, left, right)
        self.a0 = G0 @ self.z
        m = tab.est_order
        for _ in range(40):
            B = ts.size
            out = np.empty((B, 5 * n))
            z = self.z.copy()
            with np.errstate(all="ignore"):
                for k in range(B):
                    out[k] = G[k] @ z
                    z[:2 * n] = out[k, :2 * n]
            if not np.all(np.isfinite(out)):
                bad = int(np.flatnonzero(~np.all(np.isfinite(out), axis=1))[0])
                raise IntegrationError(
                    f"the state became non-finite at t = {te[bad]:.9g} s (step "
                    f"{len(self.T) + bad}); the system is unstable or its matrices are not "
                    "finite"
                )
            qs, vs, a1s = out[:, :n], out[:, n:2 * n], out[:, 2 * n:3 * n]
            eq, ev = out[:, 3 * n:4 * n], out[:, 4 * n:]
            a0s = np.concatenate([self.a0[None, :], a1s[:-1]])
            h = te - ts
            if tab.d_start != 0.0:
                ev = ev + (tab.d_start * h)[:, None] * a0s
            if self.filter:
                ev = np.einsum("bij,bj->bi", P, np.concatenate([ev, eq], axis=1))
                eq = eq + (_FILTER_GAMMA * h)[:, None] * ev
            qb = np.maximum(self.q_bar, np.maximum.accumulate(np.max(np.abs(qs), axis=1)))
            vb = np.maximum(self.v_bar, np.maximum.accumulate(np.max(np.abs(vs), axis=1)))
            e_q = np.max(np.abs(eq), axis=1)
            err = np.maximum(e_q / (self.tau_a + self.tau * qb),
                             np.max(np.abs(ev), axis=1) / (self.tau_a / h + self.tau * vb))
            if self.replay:
                err[:] = 0.0
            # a step is judged with its neighbours' estimates too: at h ω ≳ 1 the embedded
            # estimate of one step can alias to nearly zero while its neighbours' do not
            if B > 1 and self.smooth:
                err = np.maximum(err, np.maximum(np.concatenate([err[1:], [0.0]]),
                                                 np.concatenate([[self.err_prev], err[:-1]])))
            forced = h <= self.h_min * (1.0 + 1e-9)
            fail = (err > 1.0) & ~forced
            j = int(np.argmax(fail)) if fail.any() else B
            self._accept(te[:j], qs[:j], vs[:j], a0s[:j], a1s[:j], err[:j], e_q[:j],
                         qb, vb, forced[:j])
            if j == B:
                return
            # subdivide every failing step of the rest; keep the maps of the others
            self.n_rejected += int(fail[j:].sum())
            k_sub = np.where(fail, np.clip(np.ceil(err ** (1.0 / m) / 0.8), 2, 16), 1)
            if self.h_min > 0:
                k_sub = np.where(fail, np.clip(np.minimum(k_sub, h // self.h_min), 2, 16), 1)
            k_sub = k_sub.astype(int)
            new_s, new_e, src = [], [], []
            for r in range(j, B):
                if k_sub[r] == 1:
                    new_s.append(ts[r:r + 1])
                    new_e.append(te[r:r + 1])
                    src.append(np.array([r]))
                else:
                    sub = np.linspace(ts[r], te[r], k_sub[r] + 1)
                    new_s.append(sub[:-1])
                    new_e.append(sub[1:])
                    src.append(np.full(k_sub[r], -1))
            ts, te, src = np.concatenate(new_s), np.concatenate(new_e), np.concatenate(src)
            fresh = src < 0
            G_new = np.empty((ts.size,) + G.shape[1:])
            P_new = np.empty((ts.size,) + P.shape[1:])
            G_new[~fresh], P_new[~fresh] = G[src[~fresh]], P[src[~fresh]]
            G_new[fresh], _, P_new[fresh] = _step_maps(self.sys_, tab, ts[fresh], te[fresh], n,
                                         (float(ts[0]), self.shift(ts[0])), right)
            G, P = G_new, P_new
        raise IntegrationError(f"the step size control failed near t = {ts[0]:.9g} s")

    def _accept(self, te, qs, vs, a0s, a1s, err, e_q, qb, vb, forced) -> None:
        j = te.size
        if j == 0:
            return
        self.T.extend(te.tolist())
        self.Q.extend(qs)
        self.V.extend(vs)
        self.A0.extend(a0s)
        self.A1.extend(a1s)
        self.err.extend(err.tolist())
        self.err_prev = float(err[-1])
        self.local_sum += float(e_q.sum())
        self.n_forced += int(np.sum(forced & (err > 1.0)))
        self.q_bar, self.v_bar = float(qb[j - 1]), float(vb[j - 1])
        self.z = np.concatenate([qs[-1], vs[-1], [1.0]])
        self.a0 = a1s[-1]


def _initial_acceleration(sys_: _Counter, t0: float, q0, qd0, shift: float) -> np.ndarray:
    M, C, K, F = sys_(np.array([t0 + shift]))
    return np.linalg.solve(M[0], F[0] - C[0] @ qd0 - K[0] @ q0)


# ----------------------------------------------------------------------------
# dense output
# ----------------------------------------------------------------------------
# quintic Hermite basis on θ ∈ [0, 1]: rows H0..H5 (values y0, h y0', h² y0'', y1, h y1',
# h² y1''), columns the coefficients of θ^0..θ^5
_HERMITE = np.array([
    [1, 0, 0, -10, 15, -6],
    [0, 1, 0, -6, 8, -3],
    [0, 0, 0.5, -1.5, 1.5, -0.5],
    [0, 0, 0, 10, -15, 6],
    [0, 0, 0, -4, 7, -3],
    [0, 0, 0, 0.5, -1, 0.5],
], dtype=float)


def _dense(t_eval, T, Q, V, A_start, A_end):
    """Quintic Hermite interpolation of the accepted steps onto ``t_eval``.

    ``A_start[k]``, ``A_end[k]`` are the accelerations at the start and end of step k
    (they differ at a breakpoint).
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


# ----------------------------------------------------------------------------
# the driver
# ----------------------------------------------------------------------------
_FILTER_GAMMA = 0.25  # γ of the estimate's filter
_TOL_GAIN = 5.0  # calibrates the transformed tolerance: SDOF global error ≈ 0.25 rtol


def _transformed(rtol: float, atol: float, tab: Tableau) -> tuple[float, float]:
    """Per-step tolerance giving a global error ∝ rtol.

    The estimate is ``O(h^m)``, the global error ``O(h^p)``: a per-step tolerance
    ``τ ∝ rtol^(m/p)`` makes the global error proportional to ``rtol``.
    """
    tau = _TOL_GAIN * rtol ** (tab.est_order / tab.order)
    return tau, atol * tau / rtol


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
        Initial displacement and velocity.
    rtol : float
        Relative tolerance: the global error in ``q``, relative to ``max_t max_i |q_i|``,
        is aimed at ``rtol`` (calibrated; see the study).
    atol : float
        Absolute tolerance in the units of ``q`` (what counts as zero; set it to
        ``rtol`` times the expected amplitude when starting from rest).
    t_eval : (n_out,) array, optional
        Output times in ``t_span``; default the step ends.
    breakpoints : sequence of float
        Times where the matrices may jump (e.g. corners of a motion profile); they
        become step ends.
    h_max : float, optional
        Largest step [s].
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
        The bound on ``h · omega_max``.
    method : str or Tableau
        ``"radau4"`` (default: order 7, L-stable), ``"lobatto4"`` (order 6), ``"lobatto5"``,
        ``"lobatto3"`` (order 4), ``"gauss2"``,
        ``"gauss3"``, ``"radau2"``, ``"radau3"``, or a :class:`Tableau`.
    block : int
        Steps per block (per call of ``system``).
    richardson : bool
        Also run the bisected step sequence and report the difference as the error
        estimate (the returned trajectory is the coarse one).
    resolve : float or None
        Steps satisfy ``h · ω_state <= resolve`` with the state's own frequency
        ``ω_state = ||q''|| / ||q'||`` at the step ends (dominated by the modes that carry
        the motion, blind to those barely excited).  A safeguard against the embedded
        estimate aliasing to zero when ``h ω ≈ 1`` or more; None turns it off.
    filter_estimate : bool
        Filter the embedded estimate with ``(I − γhJ)⁻¹`` (γ = 1/4, J the Jacobian of the
        first-order form at the step's end), so that components far too stiff to be
        resolved (ωh ≫ 1), and barely excited, do not dictate the step.
    progress : callable, optional
        Called as ``progress(t)`` [s] after each block.

    Returns
    -------
    IntegrationResult

    Raises
    ------
    IntegrationError
        If the state becomes non-finite, a stage matrix is singular or the step size
        underflows.
    ValueError
        For impossible arguments.
    """
    tab = method if isinstance(method, Tableau) else _parse_method(method)
    t0, t_end = float(t_span[0]), float(t_span[1])
    if not (np.isfinite(t0) and np.isfinite(t_end) and t_end > t0):
        raise ValueError(f"`t_span` = {t_span!r} must be finite and increasing")
    if not (rtol > 0 and atol >= 0 and h_min >= 0):
        raise ValueError(f"`rtol` = {rtol!r} must be > 0, `atol` = {atol!r} and `h_min` = "
                         f"{h_min!r} >= 0")
    q0 = np.asarray(q0, dtype=float).ravel()
    qd0 = np.asarray(qd0, dtype=float).ravel()
    n = q0.size
    if qd0.size != n:
        raise ValueError(f"`q0` has {n} entries but `qd0` {qd0.size}")
    span = t_end - t0
    h_max = span if h_max is None else float(h_max)
    bps = np.unique(np.concatenate([[t_end], np.asarray(breakpoints, dtype=float).ravel()]))
    bps = bps[(bps > t0 + 1e-12 * span) & (bps <= t_end)]
    bps[-1] = t_end
    sys_ = _Counter(system)
    tau, tau_a = _transformed(rtol, atol, tab)

    def shift(t: float) -> float:  # inward offset for one-sided limits at breakpoints [s]
        return 1e-10 * max(1.0, abs(t))

    def omega_cap(t: float) -> float:
        if omega_max is None:
            return np.inf
        w = omega_max if np.isscalar(omega_max) else float(np.asarray(omega_max(np.array([t])))[0])
        return omega_h / w if w > 0 else np.inf

    a0 = _initial_acceleration(sys_, t0, q0, qd0, shift(t0))
    st = _Stepper(sys_, tab, n, tau, tau_a, h_min, t0, q0, qd0, a0, shift,
                  replay=_mesh is not None, filter_estimate=filter_estimate)
    t = t0
    h = min(h_max, span / 1000.0) if h0 is None else float(h0)
    prof = (np.array([t0, t_end]), np.array([h]))
    nb = min(8, block)
    ib = 0  # index of the next breakpoint
    mesh_pos = 0
    while t < t_end:
        while bps[ib] <= t:
            ib += 1
        tb = float(bps[ib])
        if _mesh is not None:  # replay a given step sequence (Richardson check)
            stop = min(mesh_pos + block, _mesh.size - 1)
            tk = _mesh[mesh_pos:stop + 1].copy()
            hit = np.flatnonzero(np.isin(tk[1:], bps))
            if hit.size:
                tk = tk[:hit[0] + 2]
        else:
            tk = _plan(t, tb, nb, prof, h_max, h_min, omega_cap)
        tk[0] = t
        if tk[-1] - t < 1e-14 * max(1.0, abs(t)):
            raise IntegrationError(f"the step size underflowed at t = {t:.9g} s")
        at_bp = bool(np.isclose(tk[-1], tb, rtol=0.0, atol=1e-12 * max(1.0, abs(tb))))
        if at_bp:
            tk[-1] = tb
        n0, rej0 = len(st.T), st.n_rejected
        st.advance(tk, at_bp)
        # the proposed step size along the block, from its accepted steps
        tb_k = np.asarray(st.T[n0 - 1:])
        fac = np.clip(0.9 * np.maximum(np.asarray(st.err[n0 - 1:]), 1e-10)
                      ** (-1.0 / tab.est_order), 0.1, 4.0)
        hp = np.diff(tb_k) * fac
        if resolve is not None:  # the state's own frequency ||q''|| / ||q'|| must be resolved
            acc = np.asarray(st.A1[n0:])
            vel = np.asarray(st.V[n0:])
            w_state = np.linalg.norm(acc, axis=1) / np.maximum(np.linalg.norm(vel, axis=1),
                                                               1e-300)
            hp = np.minimum(hp, resolve / np.maximum(w_state, 1e-300))
        prof = (tb_k, hp)
        nb = max(8, nb // 2) if st.n_rejected > rej0 + 2 else min(block, 2 * nb)
        t = float(tb_k[-1])
        mesh_pos += tb_k.size - 1 if _mesh is None else tk.size - 1
        if progress is not None:
            progress(t)
    T, Q, V, Acc, Acc0 = st.T, st.Q, st.V, st.A1, st.A0
    n_rej, n_forced, local_sum = st.n_rejected, st.n_forced, st.local_sum
    T_arr = np.asarray(T)
    Q_arr, V_arr, A_arr = np.asarray(Q), np.asarray(V), np.asarray(Acc)
    A0_arr = np.asarray(Acc0)
    if t_eval is None:
        t_out = T_arr
        qo, vo, ao = Q_arr, V_arr, A_arr
    else:
        t_out = np.asarray(t_eval, dtype=float).ravel()
        if t_out.size and (t_out.min() < t0 - 1e-12 * span or t_out.max() > t_end + 1e-12 * span):
            raise ValueError("`t_eval` must lie in `t_span`")
        qo, vo, ao = _dense(t_out, T_arr, Q_arr, V_arr, A0_arr, A_arr[1:])
    kind, est = "local-sum", local_sum
    status, message = "success", "The integration reached t_end."
    n_eval, n_calls = sys_.times, sys_.calls
    if richardson:
        fine = np.sort(np.concatenate([T_arr, 0.5 * (T_arr[1:] + T_arr[:-1])]))
        r2 = integrate(system, t_span, q0, qd0, rtol=rtol, atol=atol, t_eval=t_out,
                       breakpoints=breakpoints, method=tab, block=2 * block, _mesh=fine,
                       filter_estimate=filter_estimate)
        est = float(np.max(np.abs(r2.q - qo)))
        kind = "richardson"
        n_eval += r2.n_system_evaluations
        n_calls += r2.n_system_calls
    return IntegrationResult(
        t_out, qo, vo, ao, T_arr, T_arr.size - 1, n_rej, n_forced, n_eval, n_calls, est, kind,
        tab.name, status,
        message if n_forced == 0 else
        f"{message} {n_forced} steps of h_min = {h_min:g} s were accepted above the tolerance.",
    )


def _parse_method(name: str) -> Tableau:
    for family in ("gauss", "radau", "lobatto"):
        if name.startswith(family):
            try:
                s = int(name[len(family):])
            except ValueError:
                break
            return collocation(family, s)
    raise ValueError(f"`method` = {name!r} is not known; use e.g. 'lobatto4', 'gauss3', "
                     "'radau3'")
