"""``modes = "auto"``: the basis size chosen from ``solver.rtol`` (docs/theory.md §11.2).

A modal run on ``n`` modes carries the difference ``d = max|Y_n − Y_m| / max|Y|`` to the
same run on ``m = 2n/3`` modes.  With ``e_n = C n^-p``, ``d = C (m^-p − n^-p)`` and the
run's truncation error is ``e_n = d / ((n/m)^p − 1)``.  The rate ``p`` depends on the hoist:
measured n^-2 in the last metres before the guide anchors, n^-4 on a hoist to a short rope
(docs/verification.md §7.1).  So the choice goes in steps, each only when the previous one
cannot settle it:

1. the first run, on :data:`AUTO_MODES`; within ``rtol`` at the slow rate ``n^-2``: done;
2. if even the fast rate ``n^-4`` would need more than :data:`MAX_AUTO_MODES`: stop and
   say so (the answer is the first run's, marked unreliable by its estimate);
3. else a second run on ``n1 ≥ 1.5 n`` modes (within the cap); its difference and the
   first one's fit a rate ``p`` over 13 → 20 → 30 modes.  Where convergence slows as n
   grows that fit reads high, so the second run's estimate is stated at ``p − 1`` (at
   least n^-2): an estimate that understates the error would be worse than one that
   overstates it.  Within ``rtol``: done;
4. else the size that rate predicts for ``rtol/2``, if within the cap.

The cap is :data:`MAX_AUTO_MODES`, or what an explicit ``solver.quadrature`` integrates
exactly (``(quadrature − 12)/2`` modes, the default rule read backwards).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

from ..solvers.settings import MAX_AUTO_MODES
from .accuracy import largest_truncation

__all__ = ["choose_modes", "SLOW_RATE", "FAST_RATE", "fitted_rate"]

#: the truncation rates measured: near the guide anchors, and on a hoist to a short rope
SLOW_RATE, FAST_RATE = 2.0, 4.0


def _difference(hoist, axes) -> float | None:
    """``max|Y_n − Y_m| / max|Y|`` of a run's axes, from their truncation estimates (None
    when the solver gives none; the axes share their sizes and rate)."""
    estimate = largest_truncation(hoist, axes)
    if estimate is None:
        return None
    n, m = next(a[2].truncation_sizes for a in axes if a is not None)
    rate = next(a[2].truncation_rate for a in axes if a is not None)
    return None if rate is None else estimate * ((n / m) ** rate - 1.0)


def fitted_rate(m0: int, n0: int, d0: float, m1: int, n1: int, d1: float) -> float:
    """The rate ``p`` of ``e_n = C n^-p`` from two differences ``d = C (m^-p − n^-p)``,
    clipped to [:data:`SLOW_RATE`, :data:`FAST_RATE`] (the range measured)."""
    if not (d0 > 0 and d1 > 0):
        return SLOW_RATE

    def gap(p):
        return math.log((m0**-p - n0**-p) / (m1**-p - n1**-p)) - math.log(d0 / d1)

    lo, hi = SLOW_RATE, FAST_RATE
    if gap(lo) >= 0:
        return lo
    if gap(hi) <= 0:
        return hi
    for _ in range(60):  # bisection: gap is increasing in p for m0 < m1
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def _at_rate(axes, p: float):
    """The axes with their truncation estimates restated at the rate ``p``."""
    out = []
    for a in axes:
        if a is None:
            out.append(None)
            continue
        kin, model, traj = a
        n, m = traj.truncation_sizes
        ratio = n / m
        scale = (ratio**traj.truncation_rate - 1.0) / (ratio**p - 1.0)
        out.append((kin, model, replace(traj, truncation=traj.truncation * scale,
                                        truncation_rate=p)))
    return tuple(out)


def choose_modes(hoist, settings, first, solve: Callable):
    """Run ``modes = "auto"`` to its end.

    Parameters
    ----------
    hoist : Hoist
    settings : SolverSettings
        The first run's settings (``modes`` the whole number it used).
    first : tuple (x, y)
        The first run's axes, each ``(kin, model, trajectory)`` (y None when unloaded).
    solve : callable
        ``solve(settings) -> (x, y)``: the same run on other settings.

    Returns
    -------
    axes : tuple (x, y)
    settings : SolverSettings
        The settings of the run returned.
    note : str
        What ``"auto"`` did (the NetCDF attribute ``solver_modes_choice`` and the warning).
    """
    n0, rtol = settings.n_modes, settings.rtol
    d0 = _difference(hoist, first)
    if d0 is not None and not math.isfinite(d0):
        return first, settings, f'"auto": {n0} (its truncation check did not converge)'
    if d0 is None:
        return first, settings, (f'"auto": {n0} (this solver gives no truncation estimate '
                                 "to choose from)")
    m0 = next(a[2].truncation_sizes[1] for a in first if a is not None)
    if d0 / ((n0 / m0) ** SLOW_RATE - 1.0) <= rtol:
        return first, settings, f'"auto": {n0}'
    cap = MAX_AUTO_MODES if settings.quadrature is None else min(
        MAX_AUTO_MODES, (settings.quadrature - 12) // 2)
    best = d0 / ((n0 / m0) ** FAST_RATE - 1.0)
    fewest = math.ceil(n0 * (best / (0.5 * rtol)) ** (1.0 / FAST_RATE))
    if fewest > cap or cap <= n0:
        slowest = math.ceil(n0 * (d0 / ((n0 / m0) ** SLOW_RATE - 1.0) / (0.5 * rtol))
                            ** (1.0 / SLOW_RATE))
        return first, settings, (
            f'"auto", which stops at {cap}: {fewest} to {slowest} modes would be needed '
            f"(at the rates n^-{FAST_RATE:g} to n^-{SLOW_RATE:g} measured on hoists); "
            f"{n0} are used")
    n1 = min(cap, max(fewest, math.ceil(1.5 * n0)))
    s1 = settings.derive(modes=n1)
    second = solve(s1)
    d1 = _difference(hoist, second)
    if d1 is None or not math.isfinite(d1):
        return second, s1, f'"auto": {n1} (its truncation check did not converge)'
    m1 = second[0][2].truncation_sizes[1]
    fit = fitted_rate(m0, n0, d0, m1, n1, d1)
    p = max(SLOW_RATE, fit - 1.0)  # the conservative side of the fit (module docstring)
    second = _at_rate(second, p)
    e1 = d1 / ((n1 / m1) ** p - 1.0)
    edge = " (the fastest assumed)" if fit >= FAST_RATE else (
        " (the slowest assumed)" if fit <= SLOW_RATE else "")
    story = (f"after {n0} and {n1} fitted the rate n^-{fit:.2g}{edge}, stated at "
             f"n^-{p:.2g}")
    if e1 <= rtol:
        return second, s1, f'"auto": {n1}, {story}'
    n2 = math.ceil(n1 * (e1 / (0.5 * rtol)) ** (1.0 / p))
    if n2 > cap:
        return second, s1, (f'"auto", which stops at {cap}: about {n2} modes would be '
                            f"needed ({story}); {n1} are used")
    s2 = settings.derive(modes=n2)
    return _at_rate(solve(s2), p), s2, f'"auto": {n2}, {story}'
