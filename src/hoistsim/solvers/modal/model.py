"""The Galerkin model: ``M(t), C(t), K(t), F(t)`` of the hoist on a time grid.

The field is ``y(x,t) = h(x,t) + Σ_i U_i(x,t) q_i(t)`` with the head-sheave lift
``h = e(t)(1 − x/l(t))`` (Eq. (11)) and basis functions vanishing at ``x = 0``.
This module answers one question: *what are M, C, K and F on a time grid?*
It knows nothing of the integrator.  The matrices depend on the prescribed
motion only, never on ``q``, so they are assembled for all times at once
(vectorised over times, quadrature points and modes; chunked in time to bound memory).

Formulations (docs/theory.md §6–§7):

``consistent`` (default)
    The weak form of Eq. (6) with the conveyance equation (7) as its natural
    boundary condition; the conveyance mass and the guide springs enter through
    ``U_i(l) U_j(l)``, the excitation's boundary load through F.
``paper``
    Eqs. (22)–(23) as printed (a strong-form projection with no conveyance
    equation), for comparison.

Bases: ``true`` — the time-varying true modes ``sin(κ_i(t) x)``;  ``amm`` — the
assumed modes ``sin(iπx/l)`` plus the shape ``x/l`` that carries the conveyance.
"""

from __future__ import annotations

import numpy as np

from ...model.hoist import Hoist
from ...model.jet import Jet
from ...model.kinematics import Kinematics
from ...model.modes import gauss_legendre

__all__ = ["GalerkinModel"]


class GalerkinModel:
    """The discretised hoist: ``M(t), C(t), K(t), F(t)`` on a time grid.

    Parameters
    ----------
    hoist : Hoist
    kin : Kinematics
        The prescribed motion and excitation on the time grid.
    basis : TrueModeBasis, AssumedModeBasis or PrintedModeBasis
        The basis; it also decides the formulation (the printed basis carries Eq. (23)).
    quadrature : int or None
        Gauss–Legendre points along the rope; default ``2 n + 12``, which integrates
        the products of two of the first n modes to round-off (20 modes: 4e-13 relative
        change of max|Y| against 96 points).
    phases : Jet, optional
        The basis's phases on the grid when they are known already (a tabulated root
        solve, :mod:`hoistsim.model.length_table`); default: ``basis.phases(kin)``.
    """

    def __init__(self, hoist: Hoist, kin: Kinematics, basis, quadrature: int | None = None,
                 phases: Jet | None = None):
        self.hoist, self.kin, self.basis, self.n = hoist, kin, basis, basis.n
        self.xi, self.weights = gauss_legendre(quadrature or 2 * self.n + 12)
        # the root solves, once for the whole grid
        self.phases = basis.phases(kin) if phases is None else phases

    def assemble(self, chunk: int = 128, progress=None):
        """M, C, K ``(n_t, n, n)`` and F ``(n_t, n)`` on the whole grid."""
        nt, n = self.kin.time.size, self.n
        M, C, K = (np.empty((nt, n, n)) for _ in range(3))
        F = np.empty((nt, n))
        for s in range(0, nt, chunk):
            sl = slice(s, min(s + chunk, nt))
            M[sl], C[sl], K[sl], F[sl] = self.matrices(sl)
            if progress is not None:
                progress(sl.stop)
        return M, C, K, F

    def matrices(self, sl: slice):
        """M, C, K and F on the times ``sl`` of the grid (one chunk)."""
        p = self.phases
        return self.basis.matrices(self.kin[sl], Jet(p.f[sl], p.f1[sl], p.f2[sl]), self.xi,
                                   self.weights)

    def shape(self, xi: np.ndarray) -> np.ndarray:
        """The basis at relative positions ``xi = x/l``, ``(n_t, n_x)``: ``(n_t, n_x, n)``."""
        xi = np.asarray(xi, dtype=float)
        if xi.ndim == 1:
            xi = np.broadcast_to(xi, (self.kin.l.size, xi.size))
        return self.basis.shape(self.phases, xi, self.kin)

    def displacement(self, xi: np.ndarray, q: np.ndarray) -> np.ndarray:
        """y [m] at relative positions ``xi (n_t, n_x)`` from coordinates ``q (n_t, n)``."""
        return self.lift(xi) + np.einsum("txn,tn->tx", self.shape(xi), q)

    def lift(self, xi: np.ndarray) -> np.ndarray:
        """The head-sheave lift ``h = e (1 − ξ)`` [m] at ``xi (n_t, n_x)``."""
        return self.kin.e[:, None] * (1.0 - np.asarray(xi, dtype=float))
