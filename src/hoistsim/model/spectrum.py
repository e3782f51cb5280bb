"""The frozen hoist's sine-mode frequency equation: the physics both solvers' bases share.

At rope length ``l`` [m] and acceleration ``a`` [m/s²] the modes ``sin(ω x / c)`` of
the paper's modified method (Eq. (16) for ``c``) satisfy the corrected Eq. (15),
written with the guide compliance ``w = 1/(2 ke)`` so that it stays finite at the
anchors (docs/theory.md §3):

    α sin θ + β cos θ = 0,   θ = ω l / c,
    α = 1 − (m1 + me) w ω²,  β = w T1(l) θ / l  (>= 0).

Mode ``i`` is the unique root with ``(i − 1)π < θ <= iπ``; :func:`sine_frequencies`
finds all of them with a vectorised, bracketed Newton iteration, and
:func:`implicit_jet` differentiates a root along a motion (through ``ω`` *and* ``c``).
"""

from __future__ import annotations

import numpy as np

from .. import _validate as val
from ..errors import ParameterError, SolverError
from .hoist import Hoist
from .jet import Jet

__all__ = [
    "constant_wave_velocity",
    "sine_coefficients",
    "sine_residual",
    "sine_frequencies",
    "implicit_jet",
    "check_modes",
]


def constant_wave_velocity(hoist: Hoist, l, a=0.0, tension: str = "bottom"):
    """Constant-tension wave velocity ``sqrt(Tc/rho1)`` [m/s] of the `constant` method.

    Parameters
    ----------
    tension : {"bottom", "top", "mean"}
        Which tension ``Tc`` stands for the whole rope: at the conveyance
        ``m1 (g − a)``, at the head sheave ``(m1 + rho1 l)(g − a)``, or their mean.
    """
    bottom = hoist.tension(l, l, a)
    if tension == "bottom":
        Tc = bottom
    elif tension == "top":
        Tc = hoist.tension(0.0, l, a)
    elif tension == "mean":
        Tc = 0.5 * (bottom + hoist.tension(0.0, l, a))
    else:
        raise ParameterError(
            f"`constant_tension` = {tension!r} is not known; use \"bottom\", \"top\" or \"mean\""
        )
    return (Tc / hoist.rho1).sqrt() if isinstance(Tc, Jet) else np.sqrt(Tc / hoist.rho1)


def sine_coefficients(hoist: Hoist, theta, l, a, c):
    """α, β of the sine-mode frequency equation at phase θ = ω l / c (docs/theory.md Eq. 3.2)."""
    w = hoist.guide_compliance(l)
    omega = theta * c / l
    alpha = 1.0 - hoist.end_mass * w * omega * omega
    beta = w * hoist.tension(l, l, a) * theta / l
    return alpha, beta


def _sine_phase_terms(hoist: Hoist, l, a, c):
    """``r``, ``p`` of Eq. (3.3) at lengths ``l``: ``α = 1 − r θ²``, ``β = p θ`` (they do
    not depend on θ: computed once per length, not in every Newton step)."""
    w = hoist.guide_compliance(l)
    return hoist.end_mass * w * (c / l) ** 2, w * hoist.tension(l, l, a) / l


def _sine_phase_function(theta, i, r, p):
    """G(θ) of Eq. (3.3) and its derivative dG/dθ, with ``r``, ``p`` of
    :func:`_sine_phase_terms`."""
    alpha, beta = 1.0 - r * theta**2, p * theta
    d_atan = (beta * (-2.0 * r * theta) - alpha * p) / (alpha**2 + beta**2)
    return theta - (i - 1) * np.pi - 0.5 * np.pi - np.arctan2(alpha, beta), 1.0 - d_atan


def _newton_bracketed(f, lo, hi, args, what: str, max_iter: int = 100) -> np.ndarray:
    """Vectorised Newton iteration kept inside a shrinking bracket (bisection fallback).

    ``f(x, *args) -> (value, derivative)`` elementwise, with ``f(lo) < 0 < f(hi)``.
    Only the elements that have not converged are evaluated again (an active set), so
    the few roots near a steep veering cost iterations without slowing the rest.
    """
    lo, hi = np.broadcast_arrays(np.asarray(lo, float), np.asarray(hi, float), *args)[:2]
    shape = lo.shape
    args = [np.broadcast_to(a, shape).ravel() for a in args]
    lo, hi = lo.ravel().copy(), hi.ravel().copy()
    x = 0.5 * (lo + hi)
    prev = hi - lo  # the step before last (rtsafe's dxold)
    active = np.arange(x.size)
    eps4 = 4 * np.finfo(float).eps
    for _ in range(max_iter):
        xa, la, ha, pa = x[active], lo[active], hi[active], prev[active]
        g, dg = f(xa, *(a[active] for a in args))
        la = np.where(g < 0, xa, la)
        ha = np.where(g > 0, xa, ha)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = g / dg
        xn = xa - step
        # bisect when Newton leaves the bracket or does not at least halve the step (a
        # 2-cycle across a steep veering would otherwise never end: Numerical Recipes' rtsafe)
        bad = ~np.isfinite(xn) | (xn < la) | (xn > ha) | (np.abs(step) > 0.5 * np.abs(pa))
        # G is a sum of terms of the size of the bracket, so its rounding is absolute
        done = (np.abs(g) <= eps4 * (np.abs(la) + np.abs(ha) + 1.0)) | (
            ~bad & (np.abs(step) <= eps4 * np.abs(xa))
        ) | (ha - la <= eps4 * np.abs(xa))
        xn = np.where(bad, 0.5 * (la + ha), xn)
        prev[active] = np.where(bad, 0.5 * (ha - la), np.abs(step))
        x[active] = xn
        lo[active], hi[active] = la, ha
        active = active[~done]
        if active.size == 0:
            return x.reshape(shape)
    raise SolverError(
        f"the {what} frequency equation did not converge in {max_iter} Newton steps; "
        "this is a bug: please report the case file"
    )


def sine_residual(hoist, theta, l, a, c):
    """α sin θ + β cos θ: smooth in θ, l, a; its roots are the sine-method frequencies."""
    alpha, beta = sine_coefficients(hoist, theta, l, a, c)
    return alpha * theta.sin() + beta * theta.cos()


def implicit_jet(residual, x0: np.ndarray, *jets: Jet) -> Jet:
    """Time derivatives of the root x(t) of residual(x, *jets) = 0 (implicit differentiation)."""
    frozen = [Jet.constant(j.f) for j in jets]
    dx = residual(Jet(x0, np.ones_like(x0), np.zeros_like(x0)), *frozen).f1
    r1 = residual(Jet.constant(x0), *jets).f1
    x1 = -r1 / dx
    r2 = residual(Jet(x0, x1, np.zeros_like(x0)), *jets).f2
    return Jet(x0, x1, -r2 / dx)


def check_modes(n_modes) -> int:
    val.not_huge("modes", n_modes)
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or int(n_modes) < 1:
        raise ParameterError(f"`modes` = {n_modes!r} must be a whole number >= 1")
    return int(n_modes)




def sine_frequencies(hoist: Hoist, l: np.ndarray, a: np.ndarray, n_modes: int, c,
                     what: str = "modified") -> np.ndarray:
    """ω_1..ω_N [rad/s] of the sine modes ``sin(ω x/c)`` at lengths ``l (n_l, 1)``,
    accelerations ``a (n_l, 1)`` and wave velocity ``c (n_l, 1)`` [m/s]: ``(n_l, N)``."""
    i = np.arange(1, n_modes + 1)[None, :]
    # G < 0 for θ <= (i-1)π and G > 0 for θ > iπ; G has no root outside that
    # branch, so the bracket may overhang it: the pinned root θ = iπ is then
    # inside, not on the edge where round-off could flip the sign
    lo = np.maximum(i - 1.25, 0.0) * np.pi + np.zeros_like(l)
    hi = (i + 0.25) * np.pi + np.zeros_like(l)
    r, p = _sine_phase_terms(hoist, l, a, c)
    theta = _newton_bracketed(_sine_phase_function, lo, hi, (i, r, p), what)
    return theta * c / l


def modified_frequencies(hoist: Hoist, lengths, n_modes: int, accel=0.0) -> np.ndarray:
    """ω_1..ω_N [rad/s] of the paper's modified method at ``lengths (n_l,)`` [m]:
    ``(n_l, N)``."""
    l = np.atleast_1d(np.asarray(lengths, dtype=float))[:, None]
    a = np.broadcast_to(np.asarray(accel, dtype=float), l.shape[:1])[:, None]
    return sine_frequencies(hoist, l, a, check_modes(n_modes), hoist.wave_velocity(l, a))


__all__ += ["modified_frequencies"]
