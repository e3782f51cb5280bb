"""A tabulated function of the rope length with its first two derivatives.

The phases ``θ_i = κ_i l`` of the true modes are roots of a transcendental equation in
``l`` alone (:mod:`hoistsim.model.modes`).  An error-controlled integrator asks for them
at thousands of stage times, each a bracketed Newton solve and two implicit
differentiations.  :class:`LengthTable` solves them once, on nodes of ``l`` placed by
subdivision until a quintic Hermite interpolant of ``(Θ, dΘ/dl, d²Θ/dl²)`` reproduces the
solve at a point of every interval to :data:`TOLERANCES` (relative to each derivative's
largest value, or to the rounding of the data where that is larger), and then answers any
length inside by interpolation (docs/theory.md
§6.6).  Along a motion ``θ̇ = Θ' v`` and ``θ̈ = Θ'' v² + Θ' a``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._hermite import HERMITE5 as _HERMITE
from .jet import Jet

__all__ = ["LengthTable", "TOLERANCES", "MAX_NODES"]

#: the accepted error of Θ, dΘ/dl and d²Θ/dl² at the checked points, relative to each
#: one's largest value on the table (far below any integrator tolerance: the matrices of
#: the paper's case change by 2.5e-8 of their largest entry, its sway by 3e-9)
TOLERANCES = (1e-12, 1e-10, 1e-9)
#: no table beyond this many nodes: the root solve is then used as it is
MAX_NODES = 20_000
#: the most nodes to start from (one vectorised solve; intervals short enough for a
#: single check point), fewer on a span shorter than what the rounding allows
_START_NODES = 257
#: the narrowest interval that may still be split, relative to the table's span
_MIN_WIDTH = 1e-9
#: where in an interval the interpolant is checked (and split): off-centre, so that the
#: errors odd about the midpoint are seen as well as the even ones
_CHECK = 1.0 / 3.0
#: the largest weights of the quintic Hermite basis and its derivatives, with a margin
_ROUNDING = 64.0


def _rounding(scale: np.ndarray, h: np.ndarray) -> np.ndarray:
    """How far the interpolant of rounded data can miss, ``(3, m)`` for intervals ``h (m,)``:
    the data ``(Θ, hΘ', h²Θ'')`` carry rounding of ``ε`` times their size, and the d-th
    derivative of the interpolant divides it by ``h^d`` (times the basis' largest weights,
    :data:`_ROUNDING`).  On a short span, where the tolerance relative to a small ``Θ''``
    is finer than that, refining further only makes the miss larger."""
    s0, s1, s2 = scale
    e = _ROUNDING * np.finfo(float).eps
    return e * np.stack([s0 + h * (s1 + h * s2), s0 / h + s1 + h * s2,
                         s0 / h**2 + s1 / h + s2])


def _powers(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``s^k`` and its first two derivatives for k = 0..5, each ``(m, 6)``."""
    one, zero = np.ones_like(s), np.zeros_like(s)
    p = np.stack([one, s, s**2, s**3, s**4, s**5], axis=1)
    d1 = np.stack([zero, one, 2 * s, 3 * s**2, 4 * s**3, 5 * s**4], axis=1)
    d2 = np.stack([zero, zero, 2 * one, 6 * s, 12 * s**2, 20 * s**3], axis=1)
    return p, d1, d2


def _interpolate(nodes: np.ndarray, values: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``(Θ, Θ', Θ'')`` at ``x (m,)`` from ``values (3, N, n)`` on ``nodes (N,)``: ``(3, m, n)``."""
    k = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, nodes.size - 2)
    h = nodes[k + 1] - nodes[k]
    s = (x - nodes[k]) / h
    hc = h[:, None]
    data = np.stack([values[0, k], hc * values[1, k], hc**2 * values[2, k],
                     values[0, k + 1], hc * values[1, k + 1], hc**2 * values[2, k + 1]])
    out = np.empty((3, x.size, values.shape[2]))
    for d, (basis, scale) in enumerate(zip(_powers(s), (1.0, hc, hc**2), strict=True)):
        out[d] = np.einsum("mr,rmn->mn", basis @ _HERMITE.T, data) / scale
    return out


class LengthTable:
    """``Θ(l)`` ``(n,)`` and its first two derivatives, tabulated on ``[lo, hi]`` [m].

    Build with :meth:`build`; ``None`` comes back when the refinement does not meet
    :data:`TOLERANCES` within :data:`MAX_NODES` (then the exact solve is the answer).

    Attributes
    ----------
    nodes : (N,) ndarray
        The lengths [m] of the table.
    values : (3, N, n) ndarray
        ``Θ``, ``dΘ/dl`` [1/m] and ``d²Θ/dl²`` [1/m²] at the nodes.
    """

    def __init__(self, nodes: np.ndarray, values: np.ndarray) -> None:
        self.nodes, self.values = nodes, values

    @classmethod
    def build(cls, solve: Callable[[np.ndarray], np.ndarray], lo: float, hi: float,
              tolerances=TOLERANCES, max_nodes: int = MAX_NODES) -> LengthTable | None:
        """Tabulate ``solve(l (m,)) -> (3, m, n)`` on ``[lo, hi]`` by subdivision.

        Every interval is checked at ``s = 1/3`` (not at its midpoint, where the leading
        error of ``Θ'`` vanishes and a part of the others does); one the interpolant
        misses there by more than the tolerance — or by more than the rounding of its data
        allows, whichever is larger (:func:`_rounding`) — is split at that point (the solve
        there becomes a node) and both parts are checked again; the others are final.
        """
        if not hi > lo:
            return None
        tolerances = np.asarray(tolerances, dtype=float)
        nodes = np.linspace(lo, hi, 9)
        values = solve(nodes)
        if not np.all(np.isfinite(values)):
            return None
        # start no finer than the spacing below which the rounding of Θ, over h², is larger
        # than the tolerance of Θ'' (a short span, where Θ'' is small)
        s0, _, s2 = np.max(np.abs(values), axis=(1, 2))
        h_round = np.sqrt(_ROUNDING * np.finfo(float).eps * s0 / max(tolerances[2] * s2, 1e-300))
        n0 = int(np.clip(np.ceil((hi - lo) / h_round), 8, _START_NODES - 1)) + 1
        if n0 != nodes.size:
            nodes = np.linspace(lo, hi, n0)
            values = solve(nodes)
            if not np.all(np.isfinite(values)):
                return None
        scale = np.max(np.abs(values), axis=(1, 2))
        tol = tolerances * np.where(scale > 0, scale, 1.0)
        open_ = np.ones(nodes.size - 1, dtype=bool)
        while open_.any():
            k = np.flatnonzero(open_)
            h = nodes[k + 1] - nodes[k]
            mid = nodes[k] + _CHECK * h
            exact = solve(mid)
            if not np.all(np.isfinite(exact)):
                return None
            miss = np.abs(exact - _interpolate(nodes, values, mid)).max(axis=2)  # (3, m)
            split = ~np.all(miss <= np.maximum(tol[:, None], _rounding(scale, h)), axis=0)
            narrow = h[split] < _MIN_WIDTH * (hi - lo)
            if nodes.size + split.sum() > max_nodes or narrow.any():
                return None  # a kink, or a function no node spacing resolves
            nodes = np.concatenate([nodes, mid[split]])
            values = np.concatenate([values, exact[:, split]], axis=1)
            order = np.argsort(nodes, kind="stable")
            nodes, values = nodes[order], values[:, order]
            new = order >= order.size - split.sum()  # the midpoints just inserted
            open_ = new[:-1] | new[1:]
        return cls(nodes, values)

    def covers(self, l: np.ndarray) -> bool:
        """True when every length of ``l`` is inside the table."""
        return bool(l.size) and self.nodes[0] <= np.min(l) and np.max(l) <= self.nodes[-1]

    def jet(self, length: Jet) -> Jet:
        """``θ(t) = Θ(l(t))`` with ``θ̇ = Θ' v``, ``θ̈ = Θ'' v² + Θ' a``: ``(n_t, n)`` for
        the length jet ``(n_t, 1)`` of a motion."""
        l, v, a = (np.broadcast_to(c, np.shape(length.f)) for c in
                   (length.f, length.f1, length.f2))
        f, d1, d2 = _interpolate(self.nodes, self.values, l[:, 0])
        return Jet(f, d1 * v, d2 * v * v + d1 * a)
