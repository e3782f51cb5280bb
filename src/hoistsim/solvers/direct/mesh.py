"""Spectral elements on ξ ∈ [0, 1]: Lagrange polynomials on Gauss–Lobatto–Legendre nodes.

This module knows nothing of ropes: it returns the constant matrices

    P0 = ∫ N Nᵀ dξ,            P1 = ∫ (1 − ξ) N N'ᵀ dξ,     P2 = ∫ (1 − ξ)² N' N'ᵀ dξ,
    D0 = ∫ N' N'ᵀ dξ,          D1 = ∫ (1 − ξ) N' N'ᵀ dξ,

of which the direct solver builds its time-dependent matrices as scalar combinations
(docs/theory.md §8).  Integrals use Gauss–Legendre quadrature exact for the
polynomial integrands.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import legendre as leg

__all__ = ["SpectralMesh", "gll_nodes", "graded_boundaries", "graded_coordinate"]


def gll_nodes(p: int) -> np.ndarray:
    """The p + 1 Gauss–Lobatto–Legendre nodes on [−1, 1] (ascending)."""
    if p < 1:
        raise ValueError("the element order must be at least 1")
    inner = leg.Legendre.basis(p).deriv().roots() if p > 1 else np.array([])
    return np.concatenate([[-1.0], np.sort(inner.real), [1.0]])


def _lagrange(nodes: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values and derivatives of the Lagrange polynomials on ``nodes`` at ``x``: (n_x, n)."""
    n = nodes.size
    V = np.ones((x.size, n))
    dV = np.zeros((x.size, n))
    for j in range(n):
        others = np.delete(nodes, j)
        denom = np.prod(nodes[j] - others)
        terms = x[:, None] - others[None, :]  # (n_x, n-1)
        V[:, j] = np.prod(terms, axis=1) / denom
        for m in range(n - 1):
            dV[:, j] += np.prod(np.delete(terms, m, axis=1), axis=1) / denom
    return V, dV


def graded_coordinate(xi, ratio: float):
    """The coordinate in which the graded mesh is uniform, 0 at ξ = 0 and 1 at ξ = 1.

    With ``z = 1 + r(1 − ξ)`` (``r = ρ1 l/m1``: the tension is ``g m1 z``), it is the mean
    of the wave travel time ``∫ dξ/sqrt(z)`` and of ``ln z``, each normalised:

        χ(ξ) = ½ (S − sqrt(z))/(S − 1) + ½ ln((1 + r)/z)/ln(1 + r),   S = sqrt(1 + r).

    The first gives elements ∝ the wave speed (short waves where the tension is low), the
    second geometric elements toward ξ = 1 + 1/r, the regular singular point of the rope's
    equation just beyond the conveyance, near which the field varies on the length m1/ρ1.
    """
    z = 1.0 + ratio * (1.0 - np.asarray(xi, dtype=float))
    S = np.sqrt(1.0 + ratio)
    return 0.5 * (S - np.sqrt(z)) / (S - 1.0) + 0.5 * np.log((1.0 + ratio) / z) / np.log1p(ratio)


def graded_boundaries(elements: int, ratio: float) -> np.ndarray:
    """Element ends on [0, 1] equally spaced in :func:`graded_coordinate`, ``(elements + 1,)``
    (uniform for ``ratio`` → 0)."""
    k = np.arange(elements + 1) / elements
    if ratio <= 1e-9:
        return k
    lo, hi = np.zeros_like(k), np.ones_like(k)
    for _ in range(60):  # χ is increasing: bisection to 1e-18
        mid = 0.5 * (lo + hi)
        low = graded_coordinate(mid, ratio) < k
        lo, hi = np.where(low, mid, lo), np.where(low, hi, mid)
    xi = 0.5 * (lo + hi)
    xi[0], xi[-1] = 0.0, 1.0
    return xi


@dataclass(frozen=True, eq=False)  # an array field: compared by identity
class SpectralMesh:
    """Spectral-element mesh of ``elements`` elements of order ``order`` on [0, 1].

    Parameters
    ----------
    elements, order : int
    boundaries : (elements + 1,) array, optional
        Element ends, ascending from 0 to 1 (default uniform;
        :func:`graded_boundaries`: finer toward the conveyance).

    Attributes
    ----------
    nodes : (n_dof,) array
        Global nodes ξ_k, ascending; ``nodes[0] = 0``, ``nodes[-1] = 1``.
    """

    elements: int
    order: int
    boundaries: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.elements < 1 or self.order < 1:
            raise ValueError("`elements` and `order` must be at least 1")
        ref = gll_nodes(self.order)
        b = (np.linspace(0.0, 1.0, self.elements + 1) if self.boundaries is None
             else np.asarray(self.boundaries, dtype=float))
        if b.shape != (self.elements + 1,) or b[0] != 0.0 or b[-1] != 1.0 or np.any(
                np.diff(b) <= 0.0):
            raise ValueError("`boundaries` must rise from 0 to 1, one more than `elements`")
        nodes = np.concatenate(
            [b[e] + 0.5 * (b[e + 1] - b[e]) * (ref[:-1] + 1.0) for e in range(self.elements)]
            + [[1.0]])
        object.__setattr__(self, "boundaries", b)
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "_ref", ref)

    @property
    def n_dof(self) -> int:
        return self.elements * self.order + 1

    def _dofs(self, e: int) -> np.ndarray:
        return np.arange(e * self.order, e * self.order + self.order + 1)

    def matrices(self) -> dict[str, np.ndarray]:
        """P0, P1, P2, D0, D1 as dense ``(n_dof, n_dof)`` arrays (see the module docstring)."""
        p = self.order
        g, wg = leg.leggauss(p + 3)  # exact to degree 2p + 5
        V, dV_ref = _lagrange(self._ref, g)
        out = {k: np.zeros((self.n_dof, self.n_dof)) for k in ("P0", "P1", "P2", "D0", "D1")}
        for e in range(self.elements):
            a, h = self.boundaries[e], self.boundaries[e + 1] - self.boundaries[e]
            dV = dV_ref * (2.0 / h)  # d/dξ
            xi = a + 0.5 * h * (g + 1.0)
            w = 0.5 * h * wg
            one_m = 1.0 - xi
            d = self._dofs(e)
            ix = np.ix_(d, d)
            out["P0"][ix] += (V * w[:, None]).T @ V
            out["P1"][ix] += (V * (w * one_m)[:, None]).T @ dV
            out["P2"][ix] += (dV * (w * one_m**2)[:, None]).T @ dV
            out["D0"][ix] += (dV * w[:, None]).T @ dV
            out["D1"][ix] += (dV * (w * one_m)[:, None]).T @ dV
        return out

    def interpolation(self, xi: np.ndarray, derivative: bool = False) -> np.ndarray:
        """Matrix ``(n_x, n_dof)`` that evaluates the field (or ``d/dξ``) at ``xi`` in [0, 1]."""
        xi = np.clip(np.asarray(xi, dtype=float), 0.0, 1.0)
        b = self.boundaries
        e = np.clip(np.searchsorted(b, xi, side="right") - 1, 0, self.elements - 1)
        h = b[e + 1] - b[e]
        local = 2.0 * (xi - b[e]) / h - 1.0
        V, dV = _lagrange(self._ref, local)  # (n_x, p + 1), all points at once
        if derivative:
            V = dV * (2.0 / h)[:, None]
        out = np.zeros((xi.size, self.n_dof))
        cols = e[:, None] * self.order + np.arange(self.order + 1)[None, :]
        out[np.arange(xi.size)[:, None], cols] = V
        return out
