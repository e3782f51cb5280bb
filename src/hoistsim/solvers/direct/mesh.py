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

__all__ = ["SpectralMesh", "gll_nodes"]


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


@dataclass(frozen=True)
class SpectralMesh:
    """Uniform spectral-element mesh of ``elements`` elements of order ``order`` on [0, 1].

    Attributes
    ----------
    nodes : (n_dof,) array
        Global nodes ξ_k, ascending; ``nodes[0] = 0``, ``nodes[-1] = 1``.
    """

    elements: int
    order: int

    def __post_init__(self) -> None:
        if self.elements < 1 or self.order < 1:
            raise ValueError("`elements` and `order` must be at least 1")
        ref = gll_nodes(self.order)
        h = 1.0 / self.elements
        nodes = np.concatenate(
            [e * h + 0.5 * h * (ref[:-1] + 1.0) for e in range(self.elements)] + [[1.0]]
        )
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "_ref", ref)

    @property
    def n_dof(self) -> int:
        return self.elements * self.order + 1

    def _dofs(self, e: int) -> np.ndarray:
        return np.arange(e * self.order, e * self.order + self.order + 1)

    def matrices(self) -> dict[str, np.ndarray]:
        """P0, P1, P2, D0, D1 as dense ``(n_dof, n_dof)`` arrays (see the module docstring)."""
        p, h = self.order, 1.0 / self.elements
        g, wg = leg.leggauss(p + 3)  # exact to degree 2p + 5
        V, dV = _lagrange(self._ref, g)
        dV = dV * (2.0 / h)  # d/dξ
        out = {k: np.zeros((self.n_dof, self.n_dof)) for k in ("P0", "P1", "P2", "D0", "D1")}
        for e in range(self.elements):
            xi = e * h + 0.5 * h * (g + 1.0)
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
        e = np.minimum((xi * self.elements).astype(int), self.elements - 1)
        h = 1.0 / self.elements
        local = 2.0 * (xi - e * h) / h - 1.0
        V, dV = _lagrange(self._ref, local)  # (n_x, p + 1), all points at once
        if derivative:
            V = dV * (2.0 / h)
        out = np.zeros((xi.size, self.n_dof))
        cols = e[:, None] * self.order + np.arange(self.order + 1)[None, :]
        out[np.arange(xi.size)[:, None], cols] = V
        return out
