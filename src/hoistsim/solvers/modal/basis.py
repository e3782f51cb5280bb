"""Bases of the Galerkin solver: the time-varying true modes and the assumed modes.

Each basis gives, on a chunk of times, the functions ``U_i`` at the quadrature points,
their slopes and material time derivatives, and their values at the conveyance
(:class:`BasisValues`) — everything the matrices of :mod:`.matrices` need.
"""

from __future__ import annotations

import numpy as np

from ...model.hoist import Hoist
from ...model.jet import Jet
from ...model.kinematics import Kinematics
from ...model.modes import TrueModes
from .matrices import weak_form_matrices
from .values import BasisValues

__all__ = ["TrueModeBasis", "AssumedModeBasis"]


def _sine_values(kappa: Jet, xi: np.ndarray, kin: Kinematics):
    """U, Ux, DU, DDU of sin(κ x) for κ jets ``(n_c, n)`` at ``x = l ξ``, ξ ``(n_q,)``."""
    k, kd, kdd = (c[:, None, :] for c in (kappa.f, kappa.f1, kappa.f2))
    X = (kin.l[:, None] * xi[None, :])[:, :, None]
    v, a = kin.v[:, None, None], kin.a[:, None, None]
    S, Co = _sin_cos(kappa.f * kin.l[:, None], xi)
    Q = X * kd + v * k  # D(κx)/Dt
    P = X * kdd + 2.0 * v * kd + a * k  # D²(κx)/Dt²
    return S, k * Co, Co * Q, Co * P - S * Q * Q


def _sin_cos(theta: np.ndarray, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sin and cos of θ_i ξ_q, ``(n_c, n_q, n)``, for θ ``(n_c, n)`` and nodes ξ ``(n_q,)``.

    Gauss–Legendre nodes are symmetric, ξ = ½(1 ± u): with A = θ/2 and B = θu/2,
    sin(A ± B) and cos(A ± B) need the trigonometric functions of B on the nodes
    u > 0 only — half the cost of the assembly's dominant operation.  Nodes that are
    not symmetric about ½ are evaluated directly.
    """
    u = 2.0 * xi - 1.0
    nq, half = u.size, u.size // 2
    symmetric = nq > 1 and np.allclose(u, -u[::-1], rtol=0.0, atol=1e-14) and np.all(
        np.diff(u) > 0
    )
    if not symmetric:
        arg = theta[:, None, :] * xi[None, :, None]
        return np.sin(arg), np.cos(arg)
    A = 0.5 * theta[:, None, :]
    B = A * u[nq - half :][None, :, None]  # the nodes with u > 0, ascending
    sA, cA, sB, cB = np.sin(A), np.cos(A), np.sin(B), np.cos(B)
    p, m = sA * cB, cA * sB
    cc, ss = cA * cB, sA * sB
    S = np.empty((theta.shape[0], nq, theta.shape[1]))
    Co = np.empty_like(S)
    S[:, nq - half :], S[:, :half] = p + m, (p - m)[:, ::-1]
    Co[:, nq - half :], Co[:, :half] = cc - ss, (cc + ss)[:, ::-1]
    if nq % 2:  # the middle node, ξ = ½
        S[:, half], Co[:, half] = sA[:, 0], cA[:, 0]
    return S, Co


def _sine_field(kappa: Jet, xi: np.ndarray, kin: Kinematics, q, qd, qdd):
    """``U q̇ + DU q``, ``U_x q`` and ``U q̈ + 2 DU q̇ + D²U q`` of ``U = sin(κx)`` at
    ``x = lξ``, each ``(n_c, n_x)``, for coordinates ``(n_c, n)``.

    The material derivatives are contracted with the coordinates before they are formed:
    with ``Q = lξ κ̇ + vκ`` and ``P = lξ κ̈ + 2vκ̇ + aκ`` (docs/theory.md §6.2) every term
    is ``sin`` or ``cos`` times a power of ``lξ`` times a per-mode coefficient, so two
    batched products replace the eleven full-size arrays of :func:`_sine_values`.
    """
    S, Co = _sin_cos(kappa.f * kin.l[:, None], xi)
    return _sine_field_from(S, Co, kappa, xi, kin, q, qd, qdd)


def _sine_field_from(S, Co, kappa: Jet, xi: np.ndarray, kin: Kinematics, q, qd, qdd):
    """:func:`_sine_field` on the sines and cosines ``S, Co`` of ``κ l ξ`` already formed
    (several coordinate sets on one chunk of times share them: the energy of an answer and
    of its coarser estimate, :meth:`TrueModeBasis.fields`)."""
    k, kd, kdd = kappa.f, kappa.f1, kappa.f2
    v, a, l = kin.v[:, None], kin.a[:, None], kin.l[:, None]
    on_sin = np.stack([qd, qdd - (v * k) ** 2 * q, v * kd * k * q, kd * kd * q], axis=2)
    on_cos = np.stack([v * k * q, kd * q, k * q, 2 * v * k * qd + (2 * v * kd + a * k) * q,
                       2 * kd * qd + kdd * q], axis=2)
    s, c = S @ on_sin, Co @ on_cos  # (n_c, n_x, 4), (n_c, n_x, 5)
    X = l * xi[None, :]
    rate = s[..., 0] + c[..., 0] + X * c[..., 1]
    acc = s[..., 1] - X * (2.0 * s[..., 2] + X * s[..., 3]) + c[..., 3] + X * c[..., 4]
    return rate, c[..., 2], acc


class _WeakForm:
    """A basis of the consistent formulation: its matrices are those of :mod:`.matrices`."""

    hoist: Hoist

    def matrices(self, kin: Kinematics, theta: Jet, xi: np.ndarray, weights: np.ndarray):
        """M, C, K, F of the weak form (docs/theory.md §6) on a chunk of times."""
        return weak_form_matrices(self.hoist, self.evaluate(kin, xi, theta), kin, xi, weights)

    def field(self, kin: Kinematics, xi: np.ndarray, theta: Jet, q, qd, qdd):
        """The modal part of the rope's field at relative positions ``xi (n_x,)``:
        ``Σ U_i q̇_i + DU_i q_i``, ``Σ U_i,x q_i`` and ``Σ U_i q̈_i + 2 DU_i q̇_i + D²U_i q_i``
        ``(n_c, n_x)`` [m/s, 1, m/s²], with ``U_i(l)`` and ``dU_i(l)/dt`` ``(n_c, n)``."""
        b = self.evaluate(kin, xi, theta)

        def dot(A, x):
            return np.einsum("tqn,tn->tq", A, x)

        return (dot(b.U, qd) + dot(b.DU, q), dot(b.Ux, q),
                dot(b.U, qdd) + 2.0 * dot(b.DU, qd) + dot(b.DDU, q), b.phi, b.dphi)


class TrueModeBasis(_WeakForm):
    """The time-varying true modes ``U_i = sin(κ_i(t) x)`` (:class:`hoistsim.model.modes.TrueModes`)
    with their material time derivatives.

    The modes are those of the hoist with a small compliance in series with the guides
    (docs/theory.md §6.4); the physical stiffness enters K exactly, whatever the basis.

    Parameters
    ----------
    hoist : Hoist
    n_modes : int
    soften : bool
        Use the series compliance (default True); False gives the unmodified modes.
    """

    name = "true"

    def __init__(self, hoist: Hoist, n_modes: int, soften: bool = True) -> None:
        self.hoist = hoist
        self.n = n_modes
        self.modes = TrueModes(hoist, n_modes, soften)
        self.modal_hoist = self.modes.modal_hoist

    def phases(self, kin: Kinematics) -> Jet:
        """θ_i(t) = κ_i l with its time derivatives, ``(n_t, n)``."""
        return self.modes.phases(kin)

    def phase_table(self, lo: float, hi: float):
        """The phases tabulated on ``[lo, hi]`` [m] (:meth:`TrueModes.table`), or None."""
        return self.modes.table(lo, hi)

    def shape(self, theta: Jet, xi: np.ndarray, kin: Kinematics | None = None) -> np.ndarray:
        """``U_i`` at relative positions ``xi (n_c, n_x)``: ``(n_c, n_x, n)``."""
        return self.modes.shape(theta, xi)

    def field(self, kin: Kinematics, xi: np.ndarray, theta: Jet, q, qd, qdd):
        """As :meth:`_WeakForm.field`, contracted before the derivatives are formed."""
        phi = theta.sin()
        return (*_sine_field(theta / kin.length_jet(), xi, kin, q, qd, qdd), phi.f, phi.f1)

    def fields(self, kin: Kinematics, xi: np.ndarray, theta: Jet, coordinates):
        """:meth:`field` of several coordinate sets ``[(q, qd, qdd), ...]`` on one chunk of
        times, the sines and cosines of the modes formed once for all of them."""
        phi = theta.sin()
        kappa = theta / kin.length_jet()
        S, Co = _sin_cos(kappa.f * kin.l[:, None], xi)
        return [(*_sine_field_from(S, Co, kappa, xi, kin, q, qd, qdd), phi.f, phi.f1)
                for q, qd, qdd in coordinates]

    def evaluate(self, kin: Kinematics, xi: np.ndarray, theta: Jet) -> BasisValues:
        kappa = theta / kin.length_jet()
        U, Ux, DU, DDU = _sine_values(kappa, xi, kin)
        phi = theta.sin()
        W, s = self.spring_factors(kin.l, theta.f, phi.f)
        spring = W[:, :, None] * s[:, :, None] * s[:, None, :]
        return BasisValues(U, Ux, DU, DDU, phi.f, phi.f1, phi.f2, spring)

    def spring_factors(self, l: np.ndarray, theta: np.ndarray, phi: np.ndarray):
        """The guide springs' term ``2 ke U_i(l) U_j(l) = W s_i s_j`` (docs/theory.md §6.3–6.4),
        finite as ke → ∞: ``W (n_c, 1)`` [m/N] and ``s (n_c, n)`` [N/m] at lengths ``l (n_c,)``
        [m] for the phases ``theta`` and ``phi = sin(theta)`` ``(n_c, n)``.

        ``s`` depends on the basis alone (smooth in ``l`` for the softened modes); ``W``
        carries the physical stiffness, which grows without bound at the anchors."""
        h = self.modal_hoist
        w = h.guide_compliance(l)[:, None]
        # s_i = U_i(l)/w_b, finite at w_b = 0: from α sinθ + β cosθ = 0 (docs/theory.md §6.3)
        c = h.wave_velocity(l)[:, None]
        alpha = 1.0 - h.end_mass * w * (theta * c / l[:, None]) ** 2
        good = np.abs(alpha) >= 0.5
        end = h.tension(l, l, 0.0)[:, None]  # T1(l) at a = 0: m1 g, or a uniform T1
        via_root = -(end * theta / l[:, None]) * np.cos(theta) / np.where(good, alpha, 1.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            direct = phi / w
        return self.spring_weight(l), np.where(good, via_root, direct)

    def spring_weight(self, l: np.ndarray) -> np.ndarray:
        """``W (n_c, 1)`` [m/N] of :meth:`spring_factors` at lengths ``l (n_c,)`` [m]:
        ``2 ke U_i(l) U_j(l) = (w_b²/w) s_i s_j`` with the basis's compliance ``w_b`` and the
        physical ``w`` (capped where the softened modes do not vanish at the pinned
        conveyance); ``w_b`` itself for the unsoftened modes."""
        w = self.modal_hoist.guide_compliance(l)[:, None]
        if self.modal_hoist is not self.hoist:
            w = w**2 / self.hoist.pin_compliance(l)[:, None]
        return w


class AssumedModeBasis(_WeakForm):
    """Assumed modes: ``x/l`` (the conveyance's shape) and ``sin(iπx/l)``, i = 1..n−1.

    ``sin(iπx/l)`` alone vanishes at the conveyance and would pin it; the linear
    shape makes the conveyance a degree of freedom, so that the basis is
    complete for the cable-guided hoist (docs/theory.md §6.5).
    """

    name = "amm"

    def __init__(self, hoist: Hoist, n_modes: int) -> None:
        self.hoist = hoist
        self.n = n_modes

    def phases(self, kin: Kinematics) -> Jet:
        """θ = iπ of the sines (constant), ``(n_t, n − 1)``."""
        return Jet.constant(np.broadcast_to(np.arange(1, self.n) * np.pi, (kin.l.size, self.n - 1)))

    def shape(self, theta: Jet, xi: np.ndarray, kin: Kinematics | None = None) -> np.ndarray:
        """``U_i`` at relative positions ``xi (n_c, n_x)``: ``(n_c, n_x, n)``."""
        return np.concatenate([xi[:, :, None], np.sin(theta.f[:, None, :] * xi[:, :, None])], 2)

    def field(self, kin: Kinematics, xi: np.ndarray, theta: Jet, q, qd, qdd):
        """As :meth:`_WeakForm.field`: the sines contracted before their derivatives are
        formed, plus the linear shape ``ξ`` (its material rates as in :meth:`evaluate`)."""
        rate, slope, acc = _sine_field(theta / kin.length_jet(), xi, kin, q[:, 1:], qd[:, 1:],
                                       qdd[:, 1:])
        l, v, a = kin.l[:, None], kin.v[:, None], kin.a[:, None]
        x, one_m = xi[None, :], 1.0 - xi[None, :]
        d1, d2 = v / l * one_m, one_m * (a / l - 2.0 * v * v / l**2)
        c0, cd, cdd = q[:, :1], qd[:, :1], qdd[:, :1]
        phi = np.zeros_like(q)
        phi[:, 0] = 1.0
        return (rate + x * cd + d1 * c0, slope + c0 / l,
                acc + x * cdd + 2.0 * d1 * cd + d2 * c0, phi, np.zeros_like(q))

    def evaluate(self, kin: Kinematics, xi: np.ndarray, theta: Jet) -> BasisValues:
        h = self.hoist
        nc, nq = kin.l.size, xi.size
        kappa = theta / kin.length_jet()  # (n_c, n-1)
        S, Sx, DS, DDS = _sine_values(kappa, xi, kin)
        l, v, a = kin.l[:, None], kin.v[:, None], kin.a[:, None]
        # ξ = x/l at a material point: Dξ/Dt = (v/l)(1 − ξ), D²ξ/Dt² = (1 − ξ)(a/l − 2v²/l²)
        one_m = 1.0 - xi[None, :]
        parts = (
            np.broadcast_to(xi[None, :], (nc, nq)),
            np.broadcast_to(1.0 / l, (nc, nq)),
            v / l * one_m,
            one_m * (a / l - 2.0 * v * v / l**2),
        )
        U, Ux, DU, DDU = (
            np.concatenate([p[..., None], q], axis=2) for p, q in zip(parts, (S, Sx, DS, DDS),
                                                                      strict=True)
        )
        phi = np.zeros((nc, self.n))
        phi[:, 0] = 1.0
        zero = np.zeros((nc, self.n))
        # 2 ke for the linear shape only, capped at the anchor
        w = h.pin_compliance(kin.l)
        spring = np.zeros((nc, self.n, self.n))
        spring[:, 0, 0] = 1.0 / w
        return BasisValues(U, Ux, DU, DDU, phi, zero, zero, spring)
