"""The time-varying true modes of the hoist, ``U_i(x, t) = sin(κ_i(t) x)``.

``κ_i = θ_i / l`` where ``θ_i`` is the i-th root of the modified method's frequency
equation at ``a = 0`` (so the modes depend on ``l`` alone and are as smooth as
``l(t)``); its time derivatives come from implicit differentiation *through both*
``ω_i`` and ``c`` (the print keeps only ``∂U/∂ω · dω/dt``).

Near the guide anchors the conveyance's own mode (ω ≈ sqrt(2 ke/(m1+me)) → ∞)
climbs through the whole spectrum; a finite basis would lose it and pin the
conveyance.  The modes are therefore those of the hoist with a compliance
``w_s = 1/((m1+me) (0.75 ω_n(L))²)`` in series with the guides: identical to the true
modes wherever ``w ≫ w_s`` (mid-shaft), and keeping the conveyance mode inside the
basis to the end (docs/theory.md §6.4).

These modes are physics of the hoist, not of a solver: the Galerkin solver expands
its field in them, and the orders ``q_i`` of any other solver's field are its
projection on them (:meth:`TrueModes.project`).
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from .hoist import Hoist
from .jet import Jet
from .kinematics import Kinematics
from .length_table import LengthTable
from .spectrum import implicit_jet, modified_frequencies, sine_residual

__all__ = ["TrueModes", "gauss_legendre"]


@functools.lru_cache(maxsize=64)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` Gauss–Legendre nodes ξ and weights on [0, 1] (computed once per ``n``, read-only:
    every matrix evaluation of an integration asks for the same rule)."""
    xi, weights = np.polynomial.legendre.leggauss(n)
    xi, weights = 0.5 * (xi + 1.0), 0.5 * weights
    xi.flags.writeable = weights.flags.writeable = False
    return xi, weights


@functools.lru_cache(maxsize=8)
def _length_table(modal_hoist: Hoist, n: int, lo: float, hi: float) -> LengthTable | None:
    """:meth:`TrueModes.table` of the modes of ``modal_hoist`` (already softened), read-only."""
    modes = TrueModes(modal_hoist, n, soften=False)

    def solve(l):
        one = np.ones((l.size, 1))
        j = modes._phases(l, Jet(l[:, None], one, np.zeros_like(one)))
        return np.stack([j.f, j.f1, j.f2])

    table = LengthTable.build(solve, lo, hi)
    if table is not None:
        table.nodes.flags.writeable = table.values.flags.writeable = False
    return table


class TrueModes:
    """The first ``n_modes`` true modes of ``hoist`` along a motion.

    Parameters
    ----------
    hoist : Hoist
    n_modes : int
    soften : bool
        Use the series compliance (default True); False gives the unmodified modes.

    Attributes
    ----------
    modal_hoist : Hoist
        The hoist whose modes are used (``hoist`` with the series compliance).
    """

    def __init__(self, hoist: Hoist, n_modes: int, soften: bool = True) -> None:
        self.hoist = hoist
        self.n = n_modes
        self.modal_hoist = hoist
        if soften and not (hoist.rail and np.isinf(hoist.rail_stiffness)):
            top = modified_frequencies(hoist.as_rail(), [hoist.L], n_modes)
            w_s = 1.0 / (hoist.end_mass * (0.75 * top[0, -1]) ** 2)
            self.modal_hoist = replace(hoist, series_compliance=w_s)

    def phases(self, kin: Kinematics) -> Jet:
        """θ_i(t) = κ_i l with its first two time derivatives, ``(n_t, n)``."""
        return self._phases(kin.l, kin.length_jet())

    def _phases(self, l: np.ndarray, length: Jet) -> Jet:
        """The root solve at lengths ``l (n_t,)``, differentiated along ``length (n_t, 1)``."""
        h = self.modal_hoist
        omega = modified_frequencies(h, l, self.n)
        zero = Jet.constant(np.zeros_like(l)[:, None])
        theta0 = omega * l[:, None] / h.wave_velocity(l[:, None])

        def residual(th, l, a):
            return sine_residual(h, th, l, a, h.wave_velocity(l, a))

        return implicit_jet(residual, theta0, length, zero)

    def table(self, lo: float, hi: float) -> LengthTable | None:
        """The phases tabulated on ``[lo, hi]`` [m] (:mod:`hoistsim.model.length_table`):
        ``Θ_i(l)``, ``dΘ_i/dl`` and ``d²Θ_i/dl²`` from the root solve at ``v = 1, a = 0``.

        Built once per basis and span in a process (:func:`_length_table`): the two axes of
        a loaded run, and the two directions of a clearance check, share it."""
        return _length_table(self.modal_hoist, self.n, float(lo), float(hi))

    @staticmethod
    def shape(theta: Jet, xi: np.ndarray) -> np.ndarray:
        """``U_i`` at relative positions ``xi (n_c, n_x)``: ``(n_c, n_x, n)``."""
        return np.sin(theta.f[:, None, :] * xi[:, :, None])

    def project(self, kin: Kinematics, displacement, quadrature: int | None = None):
        """The orders of a field: its projection on the true modes.

        ``q(t) = M(t)⁻¹ b(t)``, ``b_j = ρ1 ∫ U_j (y − h) dx + (m1 + me) U_j(l) Y`` with the
        lift ``h = e(1 − x/l)`` — the coordinates of the true-mode expansion closest to
        ``y`` in the kinetic-energy norm.

        Parameters
        ----------
        kin : Kinematics
        displacement : callable
            ``displacement(xi (n_t, n_x)) -> y (n_t, n_x)`` [m], the field to project.
        quadrature : int, optional
            Gauss–Legendre points (default ``2 n + 12``, as the Galerkin solver's).

        Returns
        -------
        q : (n_t, n) ndarray [m]; phi : (n_t, n) ndarray of ``U_i(l)``.
        """
        h, nt = self.hoist, kin.l.size
        xi, weights = gauss_legendre(quadrature or 2 * self.n + 12)
        # the phases on every output time: tabulated once when the lengths span a table
        table = self.table(float(kin.l.min()), float(kin.l.max())) if nt > 256 else None
        theta = (table.jet(kin.length_jet()) if table is not None and table.covers(kin.l)
                 else self.phases(kin))
        XI = np.broadcast_to(xi, (nt, xi.size))
        y = displacement(XI)
        phi = self.shape(theta, np.ones((nt, 1)))[:, 0, :]
        W = h.rho1 * kin.l[:, None] * weights[None, :]
        r = W * (y - kin.e[:, None] * (1.0 - XI))
        b = h.end_mass * phi * displacement(np.ones((nt, 1)))
        M = h.end_mass * phi[:, :, None] * phi[:, None, :]
        for s in range(0, nt, 512):  # the modes on the nodes in chunks: (512, n_q, n) at most
            sl = slice(s, min(s + 512, nt))
            U = self.shape(Jet.constant(theta.f[sl]), XI[sl])
            b[sl] += np.einsum("tq,tqj->tj", r[sl], U)
            M[sl] += np.swapaxes(U * W[sl, :, None], 1, 2) @ U
        return np.linalg.solve(M, b[..., None])[..., 0], phi
