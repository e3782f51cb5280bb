"""The printed formulation, Eqs. (22)–(23), kept for comparison with the paper's figures.

It is a strong-form projection that never enforces the conveyance equation
(docs/theory.md §7); ``formulation = "paper"`` selects it.
"""

from __future__ import annotations

import numpy as np

from ...model.hoist import Hoist
from ...model.jet import Jet
from ...model.kinematics import Kinematics
from ...model.spectrum import implicit_jet, modified_frequencies, sine_residual
from .matrices import rope_integral

__all__ = ["PrintedModeBasis", "printed_matrices"]


class PrintedModeBasis:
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
        omega = modified_frequencies(h, kin.l, self.n, accel=kin.a)
        aj = Jet(a, kin.jerk[:, None], np.zeros_like(a))

        def residual(om, l, acc):
            return sine_residual(h, om * l / cc, l, acc, cc)

        return implicit_jet(residual, omega, kin.length_jet(), aj)

    def matrices(self, kin: Kinematics, omega: Jet, xi: np.ndarray, weights: np.ndarray):
        """M, C, K, F of Eq. (23) on a chunk of times."""
        return printed_matrices(self.hoist, omega, kin, xi, weights)[:4]

    def shape(self, omega: Jet, xi: np.ndarray, kin: Kinematics) -> np.ndarray:
        """``U_i`` at relative positions ``xi (n_c, n_x)``: ``(n_c, n_x, n)``."""
        c = self.hoist.wave_velocity(kin.l, kin.a)
        theta = omega.f * (kin.l / c)[:, None]
        return np.sin(theta[:, None, :] * xi[:, :, None])


def printed_matrices(hoist: Hoist, om: Jet, kin: Kinematics, xi, weights):
    """M, C, K, F of the printed Eq. (23), its typos resolved as in docs/theory.md §7.

    ``M_ij = ρ1∫U_iU_j``; ``C_ij = 2ρ1∫(U_i^w ω̇_i + v U_i^x) U_j``;
    ``K_ij = ρ1∫[U_i^ww ω̇_i² + U_i^w ω̈_i + 2v U_i^wx ω̇_i + v² U_i^xx + (g+a) U_i^x] U_j
    − ∫[m1 + ρ1(l−x)] g U_i^xx U_j``; ``F_j = −ρ1∫[h_tt + 2v h_xt + (g+a) h_x] U_j``.
    """
    l, v, a = kin.l[:, None], kin.v[:, None], kin.a[:, None]
    c = hoist.wave_velocity(l, a)
    x = l * xi[None, :]  # (n_c, n_q)
    X = x[:, :, None]
    om_, wd, wdd = om.f[:, None, :], om.f1[:, None, :], om.f2[:, None, :]
    C_ = c[:, :, None]
    arg = om_ * X / C_
    S, Co = np.sin(arg), np.cos(arg)
    Uw = X / C_ * Co
    Uww = -((X / C_) ** 2) * S
    Uwx = Co / C_ - X * om_ / C_**2 * S
    Ux = om_ / C_ * Co
    Uxx = -((om_ / C_) ** 2) * S
    rho_w = hoist.rho1 * l * weights[None, :]
    g = hoist.g
    vv, aa = v[:, :, None], a[:, :, None]
    T_g = (hoist.m1 + hoist.rho1 * (l - x)) * g * l * weights[None, :]
    M = rope_integral(rho_w, S, S)
    C = 2.0 * rope_integral(rho_w, S, Uw * wd + vv * Ux)
    K = rope_integral(
        rho_w, S,
        Uww * wd**2 + Uw * wdd + 2.0 * vv * Uwx * wd + vv**2 * Uxx + (g + aa) * Ux,
    ) - rope_integral(T_g, S, Uxx)
    e, ed, edd = kin.e[:, None], kin.ed[:, None], kin.edd[:, None]
    h_tt = edd * (1.0 - xi) + 2.0 * ed * xi * v / l + e * xi * (a / l - 2.0 * v**2 / l)
    h_xt = -ed / l + e * v / l**2
    h_x = -e / l
    F = -np.einsum("cq,cqj->cj", rho_w * (h_tt + 2.0 * v * h_xt + (g + a) * h_x), S)
    return M, C, K, F, np.sin(om.f * l / c)
