"""The block stepping of :func:`~hoistsim.solvers.integrators.collocation.integrate`.

:func:`plan` proposes the step ends of the next block from the step sizes the last
block's error estimates asked for; :class:`Stepper` runs the block's affine step maps
(one matrix–vector product per step), judges each step's embedded error estimate and
subdivides failing steps in place, keeping the maps of the others.

Shapes: ``n`` degrees of freedom, ``B`` steps in a block.  Times [s].
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._collocation_maps import FILTER_GAMMA, apply_filter, apply_map, empty_maps, step_maps
from .system import IntegrationError


# ----------------------------------------------------------------------------
# the step planner
# ----------------------------------------------------------------------------
def _trend(prof) -> float:
    """The slope of the last (≤ 6) proposals of a profile if it falls, else 0."""
    tp, hp = prof
    if hp.size < 3:
        return 0.0
    mid = 0.5 * (tp[:-1] + tp[1:])
    j = slice(max(0, hp.size - 6), hp.size)
    return min(float(np.polyfit(mid[j], hp[j], 1)[0]), 0.0)


def plan(t: float, tb: float, nb: int, prof, h_max: float, h_min: float,
         omega_cap: Callable[[float], float]) -> np.ndarray:
    """Up to ``nb`` step ends [s] from ``t``, landing on ``tb``, following a step profile.

    ``prof = (tp, hp)``: the proposed step size ``hp[k]`` on ``[tp[k], tp[k+1]]``.  Past
    ``tp[-1]`` a falling trend of the last proposals is extrapolated linearly (the steps
    shrink like the time left before a singular end), a rising one is not; the block
    reaches at most one trial span past ``tp[-1]``.  A step takes the smallest proposal
    it overlaps, and at most ``h_max`` and ``omega_cap(t)``, at least ``h_min``.
    """
    tp, hp = prof
    mid = 0.5 * (tp[:-1] + tp[1:])
    slope = _trend(prof)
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


# ----------------------------------------------------------------------------
# the stepper
# ----------------------------------------------------------------------------
class Stepper:
    """Runs the affine step maps of a block, subdividing a step whose estimate fails.

    The maps do not depend on the state, so a rejected step is replaced by shorter
    steps (one more call of ``system``) while the maps of the block's later steps stay
    valid: nothing evaluated is thrown away.

    Parameters
    ----------
    sys_ : Counter
    tab : Tableau
    n : int
        Degrees of freedom.
    tau, tau_a : float
        Transformed relative and absolute (units of ``q``) per-step tolerances.
    h_min : float
        Steps this short [s] are accepted whatever their estimate.
    t0 : float
        Start time [s].
    q0, qd0, a0 : (n,) ndarray
        State and acceleration at ``t0``.
    shift : callable
        ``shift(t)`` [s]: the inward offset of one-sided limits at a breakpoint.
    replay : bool
        Accept every step (a given step sequence is replayed).
    filter_estimate : bool
        Filter the embedded estimate with ``(I − γhJ)⁻¹``.

    Attributes
    ----------
    T : list of float
        Accepted step ends [s], from ``t0``.
    Q, V, A1 : list of (n,) ndarray
        ``q, q'`` and the left-limit acceleration at ``T``.
    A0 : list of (n,) ndarray
        The acceleration at the start of each accepted step (a right limit).
    err : list of float
        The scaled error of each accepted step (≤ 1 unless forced).
    n_rejected, n_forced : int
    local_sum : float
        Sum of the accepted steps' ``max_i |e_q,i|``.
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
        """Take the steps ``tk[k] → tk[k+1]`` [s] (``tk[-1]`` a breakpoint if ``at_bp``).

        Each pass runs the recurrence over all pending steps, accepts those before the
        first failure and subdivides *every* failing step (their estimates, from a
        slightly wrong state, still tell how much), with one ``system`` call per pass.
        """
        left = (float(tk[0]), self.shift(tk[0]))
        right = (float(tk[-1]), self.shift(tk[-1])) if at_bp else None
        ts, te = tk[:-1].copy(), tk[1:].copy()
        G, self.a0, P = step_maps(self.sys_, self.tab, ts, te, left, right,
                                  estimate=not self.replay, z0=self.z)
        for _ in range(40):
            B = ts.size
            out = self._run(G, te)
            h = te - ts
            qs, vs, a0s, a1s, e_q, err, qb, vb = self._judge(out, h, P)
            forced = h <= self.h_min * (1.0 + 1e-9)
            fail = (err > 1.0) & ~forced
            j = int(np.argmax(fail)) if fail.any() else B
            self._accept(te[:j], qs[:j], vs[:j], a0s[:j], a1s[:j], err[:j], e_q[:j],
                         qb, vb, forced[:j])
            if j == B:
                return
            self.n_rejected += int(fail[j:].sum())
            ts, te, G, P = self._subdivide(ts, te, G, P, fail, err, j, right)
        raise IntegrationError(f"the step size control failed near t = {ts[0]:.9g} s")

    def _run(self, G: np.ndarray, te: np.ndarray) -> np.ndarray:
        """The recurrence ``z ← G[k] z`` from the current state: rows ``(B, 5n)``."""
        n, B = self.n, te.size
        out = np.empty((B, 5 * n))
        z = self.z.copy()
        with np.errstate(all="ignore"):
            for k in range(B):
                out[k] = apply_map(G, k, z)
                z[:2 * n] = out[k, :2 * n]
        if not np.all(np.isfinite(out)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(out), axis=1))[0])
            raise IntegrationError(
                f"the state became non-finite at t = {te[bad]:.9g} s (step "
                f"{len(self.T) + bad}); the system is unstable or its matrices are not "
                "finite"
            )
        return out

    def _judge(self, out: np.ndarray, h: np.ndarray, P: np.ndarray):
        """Split the recurrence's rows and scale the (filtered) estimates by the tolerance.

        Returns ``qs, vs, a0s, a1s (B, n)``, ``e_q (B,)`` (``max_i |e_q,i|``), ``err (B,)``
        (≤ 1 passes; each step judged with its neighbours) and the running maxima
        ``qb, vb (B,)`` of ``|q|``, ``|q'|``.
        """
        n, tab = self.n, self.tab
        qs, vs, a1s = out[:, :n], out[:, n:2 * n], out[:, 2 * n:3 * n]
        eq, ev = out[:, 3 * n:4 * n], out[:, 4 * n:]
        a0s = np.concatenate([self.a0[None, :], a1s[:-1]])
        if tab.d_start != 0.0:
            ev = ev + (tab.d_start * h)[:, None] * a0s
        if self.filter and P is not None:  # a replayed sequence is not judged: no filter
            ev = apply_filter(P, np.concatenate([ev, eq], axis=1))
            eq = eq + (FILTER_GAMMA * h)[:, None] * ev
        qb = np.maximum(self.q_bar, np.maximum.accumulate(np.max(np.abs(qs), axis=1)))
        vb = np.maximum(self.v_bar, np.maximum.accumulate(np.max(np.abs(vs), axis=1)))
        e_q = np.max(np.abs(eq), axis=1)
        err = np.maximum(e_q / (self.tau_a + self.tau * qb),
                         np.max(np.abs(ev), axis=1) / (self.tau_a / h + self.tau * vb))
        if self.replay:
            err[:] = 0.0
        # a step is judged with its neighbours' estimates too: at h ω ≳ 1 the embedded
        # estimate of one step can alias to nearly zero while its neighbours' do not
        if err.size > 1 and self.smooth:
            err = np.maximum(err, np.maximum(np.concatenate([err[1:], [0.0]]),
                                             np.concatenate([[self.err_prev], err[:-1]])))
        return qs, vs, a0s, a1s, e_q, err, qb, vb

    def _subdivide(self, ts, te, G, P, fail, err, j, right):
        """Split every failing step from ``j`` on; keep the maps of the others.

        A failing step is cut into ``ceil(err^(1/m) / 0.8)`` equal parts (2 to 16, no
        shorter than ``h_min``); the new steps' maps take one ``system`` call.  Returns
        the pending ``ts, te, G, P``.
        """
        h = te - ts
        k_sub = np.where(fail, np.clip(np.ceil(err ** (1.0 / self.tab.est_order) / 0.8), 2, 16),
                         1)
        if self.h_min > 0:
            k_sub = np.where(fail, np.clip(np.minimum(k_sub, h // self.h_min), 2, 16), 1)
        k_sub = k_sub.astype(int)
        new_s, new_e, src = [], [], []
        for r in range(j, ts.size):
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
        G_new = empty_maps(G, ts.size)
        P_new = empty_maps(P, ts.size)
        G_new[~fresh], P_new[~fresh] = G[src[~fresh]], P[src[~fresh]]
        G_new[fresh], _, P_new[fresh] = step_maps(self.sys_, self.tab, ts[fresh], te[fresh],
                                                  (float(ts[0]), self.shift(ts[0])), right)
        return ts, te, G_new, P_new

    def _accept(self, te, qs, vs, a0s, a1s, err, e_q, qb, vb, forced) -> None:
        """Record the first ``te.size`` steps of a pass and move the state to their end."""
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
