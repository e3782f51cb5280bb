"""Galerkin discretisation of the lateral rope equation (the paper's Section 2.3).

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

Bases: ``true`` — the time-varying true modes ``sin(κ_i(t) x)`` with κ_i from the
modified method at ``a = 0`` (so they depend on ``l`` alone and are as smooth as
``l(t)``); ``amm`` — the assumed modes ``sin(iπx/l)`` plus the shape ``x/l`` that
carries the conveyance.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from .errors import ParameterError
from .frequencies import _implicit_jet, _sine_residual, natural_frequencies
from .jet import Jet
from .model import Hoist

__all__ = [
    "Kinematics",
    "kinematics",
    "BasisValues",
    "TrueModeBasis",
    "AssumedModeBasis",
    "PaperModeBasis",
    "GalerkinModel",
    "mass_matrix",
    "damping_matrix",
    "stiffness_matrix",
    "load_vector",
]

Formulation = Literal["consistent", "paper"]
BasisKind = Literal["true", "amm"]


@dataclass(frozen=True)
class Kinematics:
    """The prescribed motion and excitation on a time grid; every array is ``(n_t,)``.

    Attributes
    ----------
    time [s]; l [m]; v [m/s]; a [m/s²]; jerk [m/s³]; e [m]; ed [m/s]; edd [m/s²]
    """

    time: np.ndarray
    l: np.ndarray
    v: np.ndarray
    a: np.ndarray
    jerk: np.ndarray
    e: np.ndarray
    ed: np.ndarray
    edd: np.ndarray

    def __getitem__(self, s: slice) -> Kinematics:
        return Kinematics(*(getattr(self, f)[s] for f in self.__dataclass_fields__))

    def length_jet(self) -> Jet:
        """``l(t)`` with ``v`` and ``a`` as a jet of shape ``(n_t, 1)``."""
        return Jet(self.l[:, None], self.v[:, None], self.a[:, None])


def kinematics(motion, excitation, time) -> Kinematics:
    """Evaluate a motion profile and an excitation on ``time`` [s]."""
    st = motion(np.asarray(time, dtype=float))
    e, ed, edd = excitation.evaluate(st.time)
    return Kinematics(st.time, st.length, st.velocity, st.acceleration, st.jerk, e, ed, edd)


# ----------------------------------------------------------------------------
# basis functions
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class BasisValues:
    """Basis functions and their material time derivatives on a chunk of times.

    With ``Q = D(κx)/Dt`` and ``P = D²(κx)/Dt²`` a sine ``U = sin(κx)`` has
    ``DU/Dt = cos(κx) Q`` and ``D²U/Dt² = cos(κx) P − sin(κx) Q²`` (docs/theory.md §6.2).

    Attributes
    ----------
    U, Ux, DU, DDU : (n_c, n_q, n) arrays
        ``U_i``, ``∂U_i/∂x`` [1/m], ``DU_i/Dt`` [1/s], ``D²U_i/Dt²`` [1/s²] at the
        quadrature points.
    phi, dphi, ddphi : (n_c, n) arrays
        ``U_i(l(t), t)`` and its first two time derivatives (the conveyance).
    spring : (n_c, n, n) array
        ``2 ke U_i(l) U_j(l)`` [N/m], written so that it stays finite as ke → ∞.
    """

    U: np.ndarray
    Ux: np.ndarray
    DU: np.ndarray
    DDU: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    spring: np.ndarray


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


def _jet_rows(j: Jet, s: slice) -> Jet:
    return Jet(j.f[s], j.f1[s], j.f2[s])


class TrueModeBasis:
    """The time-varying true modes ``U_i = sin(κ_i(t) x)`` of the modified method.

    ``κ_i = θ_i / l`` where ``θ_i`` is the i-th root of the frequency equation (3.2) at
    ``a = 0``; its time derivatives come from implicit differentiation *through both*
    ``ω_i`` and ``c`` (the print keeps only ``∂U/∂ω · dω/dt``).

    Near the guide anchors the conveyance's own mode (ω ≈ sqrt(2 ke/(m1+me)) → ∞)
    climbs through the whole spectrum; a finite basis would lose it and pin the
    conveyance, and the top modes would veer ever faster.  The modes are therefore
    those of the hoist with a compliance ``w_s = 1/((m1+me) (0.75 ω_n(L))²)`` in series
    with the guides: identical to the true modes wherever ``w ≫ w_s`` (mid-shaft), and
    keeping the conveyance mode inside the basis to the end (docs/theory.md §6.4).
    The physical stiffness enters K exactly, whatever the basis.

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
        self.modal_hoist = hoist
        if soften and not (hoist.rail and np.isinf(hoist.rail_stiffness)):
            top = natural_frequencies(hoist.as_rail(), [hoist.L], n_modes, method="modified")
            w_s = 1.0 / (hoist.end_mass * (0.75 * top[0, -1]) ** 2)
            self.modal_hoist = replace(hoist, series_compliance=w_s)

    def phases(self, kin: Kinematics) -> Jet:
        """θ_i(t) = κ_i l with its time derivatives, ``(n_t, n)``."""
        h = self.modal_hoist
        omega = natural_frequencies(h, kin.l, self.n, method="modified", accel=0.0)
        zero = Jet.constant(np.zeros_like(kin.l)[:, None])
        theta0 = omega * kin.l[:, None] / h.wave_velocity(kin.l[:, None])

        def residual(th, l, a):
            return _sine_residual(h, th, l, a, h.wave_velocity(l, a))

        return _implicit_jet(residual, theta0, kin.length_jet(), zero)

    def shape(self, theta: Jet, xi: np.ndarray) -> np.ndarray:
        """``U_i`` at relative positions ``xi (n_c, n_x)``: ``(n_c, n_x, n)``."""
        return np.sin(theta.f[:, None, :] * xi[:, :, None])

    def evaluate(self, kin: Kinematics, xi: np.ndarray, theta: Jet) -> BasisValues:
        h = self.modal_hoist
        kappa = theta / kin.length_jet()
        U, Ux, DU, DDU = _sine_values(kappa, xi, kin)
        phi = theta.sin()
        w = h.guide_compliance(kin.l)[:, None]
        # s_i = U_i(l)/w_b, finite at w_b = 0: from α sinθ + β cosθ = 0 (docs/theory.md §6.3)
        th, c = theta.f, h.wave_velocity(kin.l)[:, None]
        alpha = 1.0 - h.end_mass * w * (th * c / kin.l[:, None]) ** 2
        good = np.abs(alpha) >= 0.5
        via_root = -(h.m1 * h.g * th / kin.l[:, None]) * np.cos(th) / np.where(good, alpha, 1.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            direct = phi.f / w
        s = np.where(good, via_root, direct)
        # 2 ke U_i(l) U_j(l) = (w_b²/w) s_i s_j with the physical w, capped where the softened
        # modes do not vanish at the pinned conveyance
        if h is not self.hoist:
            w = w**2 / self.hoist.pin_compliance(kin.l)[:, None]
        spring = w[:, :, None] * s[:, :, None] * s[:, None, :]
        return BasisValues(U, Ux, DU, DDU, phi.f, phi.f1, phi.f2, spring)


class AssumedModeBasis:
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

    def shape(self, theta: Jet, xi: np.ndarray) -> np.ndarray:
        return np.concatenate([xi[:, :, None], np.sin(theta.f[:, None, :] * xi[:, :, None])], 2)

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


# ----------------------------------------------------------------------------
# the matrices of the consistent (weak) formulation, docs/theory.md §6
# ----------------------------------------------------------------------------
def _rope(weight: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """∫ w A_j B_i dx by quadrature: ``(n_c, n, n)`` with row j, column i."""
    return np.matmul(np.swapaxes(A * weight[:, :, None], 1, 2), B)


def mass_matrix(b: BasisValues, rho_w: np.ndarray, end_mass: float) -> np.ndarray:
    """Eq. (6.4a): ``M_ji = ρ1 ∫ U_j U_i dx + (m1 + me) U_j(l) U_i(l)`` [kg]."""
    return _rope(rho_w, b.U, b.U) + end_mass * b.phi[:, :, None] * b.phi[:, None, :]


def damping_matrix(b: BasisValues, rho_w: np.ndarray, end_mass: float) -> np.ndarray:
    """Eq. (6.4b): ``C_ji = 2 ρ1 ∫ U_j DU_i/Dt dx + 2 (m1 + me) U_j(l) dU_i(l)/dt`` [kg/s]."""
    return 2.0 * (_rope(rho_w, b.U, b.DU) + end_mass * b.phi[:, :, None] * b.dphi[:, None, :])


def stiffness_matrix(
    b: BasisValues, rho_w: np.ndarray, tension_w: np.ndarray, end_mass: float
) -> np.ndarray:
    """Eq. (6.4c) [N/m]:

    ``K_ji = ρ1 ∫ U_j D²U_i/Dt² dx + ∫ T1 U_j,x U_i,x dx + (m1+me) U_j(l) d²U_i(l)/dt²
    + 2 ke U_j(l) U_i(l)``.
    """
    return (
        _rope(rho_w, b.U, b.DDU)
        + _rope(tension_w, b.Ux, b.Ux)
        + end_mass * b.phi[:, :, None] * b.ddphi[:, None, :]
        + b.spring
    )


def load_vector(
    b: BasisValues, kin: Kinematics, xi: np.ndarray, rho_w: np.ndarray, tension_w: np.ndarray
) -> np.ndarray:
    """Eq. (6.4d) [N]: ``F_j = −ρ1 ∫ U_j D²h/Dt² dx + (e/l) ∫ T1 U_j,x dx``.

    ``D²h/Dt² = (1 − x/l) χ(t)`` with ``χ = ë − 2vė/l − a e/l + 2v² e/l²`` (§6.1); the
    second term is the boundary load ``−T1 h_x`` that the printed Eq. (13) drops.
    """
    l, v, a, e, ed, edd = kin.l, kin.v, kin.a, kin.e, kin.ed, kin.edd
    chi = edd - 2.0 * v * ed / l - a * e / l + 2.0 * v * v * e / l**2
    inertia = np.einsum("cq,cqj->cj", rho_w * (1.0 - xi)[None, :], b.U)
    boundary = np.einsum("cq,cqj->cj", tension_w, b.Ux)
    return -chi[:, None] * inertia + (e / l)[:, None] * boundary


# ----------------------------------------------------------------------------
# the printed formulation, Eqs. (22)-(23)
# ----------------------------------------------------------------------------
class PaperModeBasis:
    """The paper's modes ``sin(ω_i x / c(t))`` with ω_i and c at the frozen a(t).

    As printed, their time derivatives go through ω only (``U^w dω/dt``), with
    ``dω/dt``, ``d²ω/dt²`` of the frequency equation at constant c — what Eq. (19)
    gives (docs/theory.md §4, §7).  Its phases are ``θ_i = ω_i l / c``.
    """

    name = "paper"

    def __init__(self, hoist: Hoist, n_modes: int) -> None:
        self.hoist = hoist
        self.n = n_modes

    def phases(self, kin: Kinematics) -> Jet:
        """ω_i(t) with ``dω/dt``, ``d²ω/dt²`` at constant c, ``(n_t, n)`` [rad/s]."""
        h = self.hoist
        a = kin.a[:, None]
        cc = Jet.constant(h.wave_velocity(kin.l[:, None], a))
        omega = natural_frequencies(h, kin.l, self.n, method="modified", accel=kin.a)
        aj = Jet(a, kin.jerk[:, None], np.zeros_like(a))

        def residual(om, l, acc):
            return _sine_residual(h, om * l / cc, l, acc, cc)

        return _implicit_jet(residual, omega, kin.length_jet(), aj)

    def shape(self, omega: Jet, xi: np.ndarray, kin: Kinematics) -> np.ndarray:
        c = self.hoist.wave_velocity(kin.l, kin.a)
        theta = omega.f * (kin.l / c)[:, None]
        return np.sin(theta[:, None, :] * xi[:, :, None])


def paper_matrices(hoist: Hoist, om: Jet, kin: Kinematics, xi, wq):
    """M, C, K, F of the printed Eq. (23), its typos resolved as in docs/theory.md §7.

    ``M_ij = ρ1∫U_iU_j``; ``C_ij = 2ρ1∫(U_i^w ω̇_i + v U_i^x) U_j``;
    ``K_ij = ρ1∫[U_i^ww ω̇_i² + U_i^w ω̈_i + 2v U_i^wx ω̇_i + v² U_i^xx + (g+a) U_i^x] U_j
    − ∫[m1 + ρ1(l−x)] g U_i^xx U_j``; ``F_j = −ρ1∫[h_tt + 2v h_xt + (g+a) h_x] U_j``.
    """
    l, v, a = kin.l[:, None], kin.v[:, None], kin.a[:, None]
    c = hoist.wave_velocity(l, a)
    x = l * xi[None, :]  # (n_c, n_q)
    X = x[:, :, None]
    w_, wd, wdd = om.f[:, None, :], om.f1[:, None, :], om.f2[:, None, :]
    C_ = c[:, :, None]
    arg = w_ * X / C_
    S, Co = np.sin(arg), np.cos(arg)
    Uw = X / C_ * Co
    Uww = -((X / C_) ** 2) * S
    Uwx = Co / C_ - X * w_ / C_**2 * S
    Ux = w_ / C_ * Co
    Uxx = -((w_ / C_) ** 2) * S
    rho_w = hoist.rho1 * l * wq[None, :]
    g = hoist.g
    vv, aa = v[:, :, None], a[:, :, None]
    T_g = (hoist.m1 + hoist.rho1 * (l - x)) * g * l * wq[None, :]
    M = _rope(rho_w, S, S)
    C = 2.0 * _rope(rho_w, S, Uw * wd + vv * Ux)
    K = _rope(
        rho_w, S,
        Uww * wd**2 + Uw * wdd + 2.0 * vv * Uwx * wd + vv**2 * Uxx + (g + aa) * Ux,
    ) - _rope(T_g, S, Uxx)
    e, ed, edd = kin.e[:, None], kin.ed[:, None], kin.edd[:, None]
    h_tt = edd * (1.0 - xi) + 2.0 * ed * xi * v / l + e * xi * (a / l - 2.0 * v**2 / l)
    h_xt = -ed / l + e * v / l**2
    h_x = -e / l
    F = -np.einsum("cq,cqj->cj", rho_w * (h_tt + 2.0 * v * h_xt + (g + a) * h_x), S)
    return M, C, K, F, np.sin(om.f * l / c)


# ----------------------------------------------------------------------------
# the model: matrices on a time grid
# ----------------------------------------------------------------------------
class GalerkinModel:
    """The discretised hoist: ``M(t), C(t), K(t), F(t)`` on a time grid.

    Parameters
    ----------
    hoist : Hoist
    kin : Kinematics
        The prescribed motion and excitation on the time grid.
    n_modes : int
    formulation : {"consistent", "paper"}
    basis : {"true", "amm"}
        (``paper`` always uses the paper's own modes.)
    n_quad : int or None
        Gauss–Legendre points along the rope; default ``2 n + 12``, which integrates
        the products of two of the first n modes to round-off (20 modes: 4e-13 relative
        change of max|Y| against 96 points).
    """

    def __init__(
        self,
        hoist: Hoist,
        kin: Kinematics,
        n_modes: int,
        *,
        formulation: Formulation = "consistent",
        basis: BasisKind = "true",
        n_quad: int | None = None,
    ) -> None:
        if formulation not in ("consistent", "paper"):
            raise ParameterError(
                f"`solver.formulation` = {formulation!r} is not known; use \"consistent\" or "
                "\"paper\""
            )
        if basis not in ("true", "amm"):
            raise ParameterError(
                f"`solver.basis` = {basis!r} is not known; use \"true\" or \"amm\""
            )
        if isinstance(n_modes, bool) or int(n_modes) != n_modes or n_modes < 1:
            raise ParameterError(f"`solver.modes` = {n_modes!r} must be a whole number >= 1")
        self.hoist, self.kin, self.n = hoist, kin, int(n_modes)
        self.formulation, self.basis_kind = formulation, basis
        nq = n_quad if n_quad is not None else 2 * self.n + 12
        if nq < self.n + 2:
            raise ParameterError(f"`solver.quadrature` = {nq} must be at least modes + 2")
        xi, wq = np.polynomial.legendre.leggauss(nq)
        self.xi, self.wq = 0.5 * (xi + 1.0), 0.5 * wq
        if formulation == "paper":
            self.basis = PaperModeBasis(hoist, self.n)
        elif basis == "true":
            self.basis = TrueModeBasis(hoist, self.n)
        else:
            self.basis = AssumedModeBasis(hoist, self.n)
        self.phases = self.basis.phases(kin)  # the root solves, once for the whole grid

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
        h, xi, wq = self.hoist, self.xi, self.wq
        kin, theta = self.kin[sl], _jet_rows(self.phases, sl)
        if self.formulation == "paper":
            return paper_matrices(h, theta, kin, xi, wq)[:4]
        b = self.basis.evaluate(kin, xi, theta)
        l = kin.l[:, None]
        rho_w = h.rho1 * l * wq[None, :]
        tension_w = h.tension(l * xi[None, :], l, kin.a[:, None]) * l * wq[None, :]
        return (
            mass_matrix(b, rho_w, h.end_mass),
            damping_matrix(b, rho_w, h.end_mass),
            stiffness_matrix(b, rho_w, tension_w, h.end_mass),
            load_vector(b, kin, xi, rho_w, tension_w),
        )

    def shape(self, xi: np.ndarray) -> np.ndarray:
        """The basis at relative positions ``xi = x/l``, ``(n_t, n_x)``: ``(n_t, n_x, n)``."""
        xi = np.asarray(xi, dtype=float)
        if xi.ndim == 1:
            xi = np.broadcast_to(xi, (self.kin.l.size, xi.size))
        if self.formulation == "paper":
            return self.basis.shape(self.phases, xi, self.kin)
        return self.basis.shape(self.phases, xi)

    def displacement(self, xi: np.ndarray, q: np.ndarray) -> np.ndarray:
        """y [m] at relative positions ``xi (n_t, n_x)`` from coordinates ``q (n_t, n)``."""
        return self.lift(xi) + np.einsum("txn,tn->tx", self.shape(xi), q)

    def lift(self, xi: np.ndarray) -> np.ndarray:
        """The head-sheave lift ``h = e (1 − ξ)`` [m] at ``xi (n_t, n_x)``."""
        return self.kin.e[:, None] * (1.0 - np.asarray(xi, dtype=float))
