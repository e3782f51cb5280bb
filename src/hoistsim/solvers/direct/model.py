"""The direct (high-fidelity) solver: the PDE on the fixed domain ξ = x/l(t) ∈ [0, 1].

The lateral displacement ``y(x,t) = u(ξ,t)`` is discretised by spectral elements in ξ;
the head-sheave node is driven by e(t) and the last node *is* the conveyance.  The
semi-discrete equations are the Euler–Lagrange equations of the discretised
Lagrangian (docs/theory.md §8)

    L = ½ ∫₀¹ ρ1 l (u_t + (v/l)(1 − ξ) u_ξ)² dξ + ½ (m1 + me) u_t(1)²
        − ½ ∫₀¹ T1 u_ξ² / l dξ − ½ (2 ke) u(1)²,

which share no modal assumption with the Galerkin solver and inherit the energy
balance of the PDE (no spurious growth when hoisting):

    Mass ü + C u̇ + K u = 0,
    Mass = ρ1 l P0 + (m1 + me) e_N e_Nᵀ,
    C    = ρ1 v (P0 + P1 − P1ᵀ),
    K    = ρ1 a P1 − (ρ1 v²/l) P2 + ((g − a)/l)(m1 D0 + ρ1 l D1) + 2 ke e_N e_Nᵀ,

the tension part ``(T1/l)``-weighted as ``(τ(a)/l)(T_end D0 + dT l D1)`` for the tension
``T1 = τ(a) [T_end + dT (l − x)]`` of :meth:`Hoist.tension_parts` (``τ = g − a``,
``(m1, ρ1)``; the uniform tension of verification: ``τ = 1``, ``(T1, 0)``).
"""

from __future__ import annotations

import numpy as np

from ...model.hoist import Hoist
from ...model.kinematics import Kinematics
from ..integrators.banded import Banded, BandedStack
from .mesh import SpectralMesh, graded_boundaries

__all__ = ["DirectModel", "grading_ratio", "GRADING_FLOOR", "BLOCK"]

#: grid times assembled together for :meth:`DirectModel.system`
BLOCK = 256

#: the least grading ratio of ``mesh = "graded"``, whatever the hoist: the short waves the
#: conveyance radiates as its guide spring stiffens near the anchors (docs/theory.md §8.1)
GRADING_FLOOR = 40.0


def grading_ratio(hoist: Hoist, kin: Kinematics) -> float:
    """``r`` of :func:`~.mesh.graded_boundaries` for a run: the rope's weight over the
    conveyance's on the longest rope, ``ρ1 max(l)/m1`` (the wave speed falls like
    ``sqrt(1 + r(1 − ξ))`` toward the conveyance), at least :data:`GRADING_FLOOR` (the short
    waves the conveyance radiates as its guide spring stiffens near the anchors; a uniform
    tension has no other reason to grade)."""
    end, slope = hoist.tension_parts()
    return max(GRADING_FLOOR, slope * float(np.max(kin.l)) / end)


class DirectModel:
    """Spectral-element model of the hoist on ξ ∈ [0, 1].

    Parameters
    ----------
    hoist : Hoist
    kin : Kinematics
        Prescribed motion and excitation on the time grid.
    elements : int
        Number of spectral elements.
    order : int
        Polynomial order of each element.
    mesh : {"graded", "uniform"}
        Element ends graded toward the conveyance (:func:`grading_ratio`), or uniform.
    """

    def __init__(self, hoist: Hoist, kin: Kinematics, elements: int = 16, order: int = 6,
                 mesh: str = "graded"):
        self.hoist, self.kin = hoist, kin
        ends = None
        if mesh == "graded":
            ends = graded_boundaries(int(elements), grading_ratio(hoist, kin))
        self.mesh, self.mesh_kind = SpectralMesh(int(elements), int(order), ends), mesh
        m = self.mesh.matrices()
        m["skew"] = m["P0"] + m["P1"] - m["P1"].T
        self.constant = m  # the constant matrices P0, P1, P2, D0, D1 and skew
        self._p0_one = m["P0"].sum(axis=1)  # P0 𝟙 = ∫ N_k dξ: a uniform rope load's shares
        self.n_dof = self.mesh.n_dof
        p = self.mesh.order
        f = slice(1, None)  # free nodes; node 0 is driven by e(t)
        self._free = {k: Banded.from_dense(v[f, f], p) for k, v in m.items()}
        self._block = (-1, None)  # the grid times whose matrices system(k) holds

    # ------------------------------------------------------------------
    def banded_system(self, kin: Kinematics):
        """M, C, K (:class:`~hoistsim.solvers.integrators.banded.BandedStack`, ``k`` banded
        matrices) and F ``(k, n)`` on the free nodes at the times of ``kin`` (any times: for
        an integrator with its own steps)."""
        h, fr = self.hoist, self._free
        c = _coefficients(h, kin.l[:, None, None], kin.v[:, None, None], kin.a[:, None, None])
        p, last = self.mesh.order, self.n_dof - 2
        M = c["mass_P0"] * fr["P0"].ab[None]
        M[:, p, last] += h.end_mass
        C = c["damp"] * fr["skew"].ab[None]
        K = (c["K_P1"] * fr["P1"].ab[None] + c["K_P2"] * fr["P2"].ab[None]
             + c["K_D0"] * fr["D0"].ab[None] + c["K_D1"] * fr["D1"].ab[None])
        K[:, p, last] += 1.0 / h.pin_compliance(kin.l)
        return BandedStack(M, p), BandedStack(C, p), BandedStack(K, p), self._load(kin, c)

    def dense_system(self, kin: Kinematics):
        """:meth:`banded_system` with dense ``M, C, K (k, n, n)``."""
        M, C, K, F = self.banded_system(kin)
        return M.todense(), C.todense(), K.todense(), F

    def _load(self, kin: Kinematics, c: dict) -> np.ndarray:
        """F ``(k, n)`` on the free nodes: the driven head-sheave node's share of the
        motion, and the lateral loads (docs/loads.md (3.2))."""
        m, f = self.constant, slice(1, None)
        last = self.n_dof - 2
        c = {k: v[:, :, 0] for k, v in c.items()}  # (k, 1) against the top column
        top = {k: v[f, 0][None, :] for k, v in m.items()}
        k_top = (c["K_P1"] * top["P1"] + c["K_P2"] * top["P2"] + c["K_D0"] * top["D0"]
                 + c["K_D1"] * top["D1"])
        F = -(c["mass_P0"] * top["P0"] * kin.edd[:, None] + c["damp"] * top["skew"]
              * kin.ed[:, None] + k_top * kin.e[:, None])
        if kin.loaded:
            F = F + (kin.l * kin.f)[:, None] * self._p0_one[None, f]
            F[:, last] += kin.F
        return F

    def system(self, k: int):
        """Mass, damping, stiffness (:class:`Banded`) and load on the free nodes at time
        index ``k`` of the run's grid: one row of :meth:`banded_system`, assembled for a
        block of :data:`BLOCK` grid times at once (a step-by-step integrator asks in order)."""
        start = k - k % BLOCK
        if self._block[0] != start:
            self._block = (start, self.banded_system(self.kin[start:start + BLOCK]))
        M, C, K, F = self._block[1]
        i, p = k - start, self.mesh.order
        return Banded(M.ab[i], p), Banded(C.ab[i], p), Banded(K.ab[i], p), F[i]

    def top_force(self, u: np.ndarray, ud: np.ndarray, udd: np.ndarray) -> np.ndarray:
        """``T1(0) y_x(0)`` [N], the rope's pull on the head sheave, from the residual of the
        driven node (the variationally consistent flux, more accurate than the slope of the
        field).  Arguments are nodal ``(n_t, n_dof)``.

        The residual ``r0 = (𝓜ü + C u̇ + K u)_0`` is the reaction at the sheave, which carries
        the lateral momentum flux of the rope crossing it: ``−r0 = T1(0) y_x(0) − ρ1 v V0``
        with ``V0 = ė + v y_x(0)``, hence ``T1(0) y_x(0) = T0 (−r0 + ρ1 v ė)/(T0 − ρ1 v²)``.
        A rope load enters the residual as ``r0 − g0``, ``g0 = l f (P0 𝟙)_0`` (docs/loads.md §3).
        """
        h, kin = self.hoist, self.kin
        m = self.constant
        l, v, a = kin.l[:, None], kin.v[:, None], kin.a[:, None]
        row = {k: m[k][0] for k in m}
        ga, (end, slope) = h.tension_factor(a), h.tension_parts()
        r = (h.rho1 * l * (udd @ row["P0"][:, None]) + h.rho1 * v * (ud @ row["skew"][:, None])
             + h.rho1 * a * (u @ row["P1"][:, None]) - h.rho1 * v * v / l * (u @ row["P2"][:, None])
             + ga * end / l * (u @ row["D0"][:, None]) + ga * slope * (u @ row["D1"][:, None]))
        r = r[:, 0] - kin.l * kin.f * self._p0_one[0]
        T0 = h.tension(0.0, kin.l, kin.a)
        return T0 * (-r + h.rho1 * kin.v * kin.ed) / (T0 - h.rho1 * kin.v**2)

    def load_power(self, u: np.ndarray, ud: np.ndarray) -> np.ndarray:
        """``∫ f Dy/Dt dx + F Ẏ = l f 𝟙ᵀP0 u̇ + v f 𝟙ᵀP1 u + F u̇_N`` [W] (docs/loads.md §4),
        exact for the uniform ``f``; nodal arguments ``(n_t, n_dof)``."""
        kin, m = self.kin, self.constant
        return (kin.l * kin.f * (ud @ self._p0_one) + kin.v * kin.f * (u @ m["P1"].sum(axis=0))
                + kin.F * ud[:, -1])

    def full_state(self, u_free: np.ndarray) -> np.ndarray:
        """Nodal values ``(n_t, n_dof)`` with the driven head-sheave node prepended."""
        return np.concatenate([self.kin.e[:, None], u_free], axis=1)

    def displacement(self, xi: np.ndarray, u: np.ndarray) -> np.ndarray:
        """y [m] at relative positions ``xi (n_t, n_x)`` from nodal values ``u (n_t, n_dof)``.

        Positions the same at every time (quadrature points, a broadcast ξ) take one
        interpolation matrix for all times; others one per column of ``xi``."""
        if xi.shape[0] > 1 and np.all(xi == xi[:1]):
            return u @ self.mesh.interpolation(xi[0]).T
        out = np.empty(xi.shape)
        for j in range(xi.shape[1]):
            B = self.mesh.interpolation(xi[:, j])
            out[:, j] = np.einsum("tk,tk->t", B, u)
        return out

    def initial_state(self, initial) -> tuple[np.ndarray, np.ndarray]:
        """Free-node ``u(0)``, ``u̇(0)`` for the case's ``[initial]`` table (nodal interpolation).

        ``rest`` is the paper's ``ȳ = ȳ_t = 0``: ``y = e(0)(1 − ξ)``, ``y_t = ė(0)(1 − ξ)``.
        ``sine``: ``y = A sin(πξ)`` with ``y_t = 0`` (the motion starts from rest).
        ``field``: the :class:`~hoistsim.model.initial.InitialField` at the nodes.
        """
        xi = self.mesh.nodes[1:]
        e0, ed0 = float(self.kin.e[0]), float(self.kin.ed[0])
        v, l = float(self.kin.v[0]), float(self.kin.l[0])
        if initial.field is not None:
            f, x = initial.field, l * xi
            y, y_t, y_x = (np.asarray(c(x), float) + 0.0 * x
                           for c in (f.displacement, f.velocity, f.slope))
        elif not initial.at_rest:
            A = initial.amplitude
            y, y_t, y_x = A * np.sin(np.pi * xi), 0.0 * xi, A * np.pi / l * np.cos(np.pi * xi)
        else:
            y, y_t, y_x = e0 * (1.0 - xi), ed0 * (1.0 - xi), -e0 / l + 0.0 * xi
        # the state is u(ξ, t) = y(l ξ, t): at fixed ξ, u_t = y_t + ξ v y_x
        return y, y_t + xi * v * y_x


    def end_field(self, u: np.ndarray, ud: np.ndarray):
        """The field of the nodal values ``u``, ``u̇`` ``(n_dof,)`` at the last time of the run
        (an :class:`~hoistsim.model.initial.InitialField`, to start another run from)."""
        from ...model.initial import InitialField

        l, v, mesh = float(self.kin.l[-1]), float(self.kin.v[-1]), self.mesh

        def slope(x):
            xi = np.clip(np.atleast_1d(np.asarray(x, float)) / l, 0.0, 1.0)
            return mesh.interpolation(xi, derivative=True) @ u / l

        def displacement(x):
            xi = np.clip(np.atleast_1d(np.asarray(x, float)) / l, 0.0, 1.0)
            return mesh.interpolation(xi) @ u

        def velocity(x):  # at fixed ξ, u_t = y_t + ξ v y_x
            xi = np.clip(np.atleast_1d(np.asarray(x, float)) / l, 0.0, 1.0)
            return mesh.interpolation(xi) @ ud - xi * v * slope(x)

        return InitialField(displacement=displacement, velocity=velocity, slope=slope,
                            amplitude=max(float(np.max(np.abs(u))), 1e-300))


def _coefficients(h: Hoist, l, v, a) -> dict:
    """The scalar coefficients of the constant matrices (docs/theory.md §8) for the length
    ``l`` [m], velocity ``v`` [m/s] and acceleration ``a`` [m/s²] (arrays broadcast)."""
    ga, (end, slope) = h.tension_factor(a), h.tension_parts()
    return {
        "mass_P0": h.rho1 * l,
        "damp": h.rho1 * v,
        "K_P1": h.rho1 * a,
        "K_P2": -h.rho1 * v * v / l,
        "K_D0": ga * end / l,
        "K_D1": ga * slope,
    }
