"""The matrices of the consistent (weak) Galerkin formulation, docs/theory.md §6.

Each is a small function of the basis values on a chunk of times, named after the
equation it implements.  Shapes: ``(n_c, n, n)`` matrices, ``(n_c, n)`` loads, row j
(test function), column i (trial function).
"""

from __future__ import annotations

import numpy as np

from ...model.hoist import Hoist
from ...model.kinematics import Kinematics
from .values import BasisValues

__all__ = [
    "weak_form_matrices", "rope_integral", "mass_matrix", "damping_matrix", "stiffness_matrix",
    "inertia_stiffness", "tension_stiffness", "load_vector", "lateral_load_vector",
    "inertia_load", "boundary_load", "rope_load", "lift_acceleration",
]


def rope_integral(weight: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """∫ w A_j B_i dx by quadrature: ``(n_c, n, n)`` with row j, column i."""
    return np.matmul(np.swapaxes(A * weight[:, :, None], 1, 2), B)


def mass_matrix(b: BasisValues, rho_w: np.ndarray, end_mass: float) -> np.ndarray:
    """Eq. (6.4a): ``M_ji = ρ1 ∫ U_j U_i dx + (m1 + me) U_j(l) U_i(l)`` [kg]."""
    return rope_integral(rho_w, b.U, b.U) + end_mass * b.phi[:, :, None] * b.phi[:, None, :]


def damping_matrix(b: BasisValues, rho_w: np.ndarray, end_mass: float) -> np.ndarray:
    """Eq. (6.4b): ``C_ji = 2 ρ1 ∫ U_j DU_i/Dt dx + 2 (m1 + me) U_j(l) dU_i(l)/dt`` [kg/s]."""
    return 2.0 * (rope_integral(rho_w, b.U, b.DU)
                  + end_mass * b.phi[:, :, None] * b.dphi[:, None, :])


def inertia_stiffness(b: BasisValues, rho_w: np.ndarray, end_mass: float) -> np.ndarray:
    """The inertia part of Eq. (6.4c) [N/m]:
    ``ρ1 ∫ U_j D²U_i/Dt² dx + (m1+me) U_j(l) d²U_i(l)/dt²``."""
    return rope_integral(rho_w, b.U, b.DDU) + end_mass * b.phi[:, :, None] * b.ddphi[:, None, :]


def tension_stiffness(b: BasisValues, tension_w: np.ndarray) -> np.ndarray:
    """The tension part of Eq. (6.4c) [N/m]: ``∫ T1 U_j,x U_i,x dx``."""
    return rope_integral(tension_w, b.Ux, b.Ux)


def stiffness_matrix(
    b: BasisValues, rho_w: np.ndarray, tension_w: np.ndarray, end_mass: float
) -> np.ndarray:
    """Eq. (6.4c) [N/m]:

    ``K_ji = ρ1 ∫ U_j D²U_i/Dt² dx + ∫ T1 U_j,x U_i,x dx + (m1+me) U_j(l) d²U_i(l)/dt²
    + 2 ke U_j(l) U_i(l)``.
    """
    return inertia_stiffness(b, rho_w, end_mass) + tension_stiffness(b, tension_w) + b.spring


def inertia_load(b: BasisValues, xi: np.ndarray, rho_w: np.ndarray) -> np.ndarray:
    """``ρ1 ∫ (1 − x/l) U_j dx`` [kg]: Eq. (6.4d)'s load per unit ``χ`` (the lift's
    acceleration ``D²h/Dt² = (1 − x/l) χ``)."""
    return np.einsum("cq,cqj->cj", rho_w * (1.0 - xi)[None, :], b.U)


def boundary_load(b: BasisValues, tension_w: np.ndarray) -> np.ndarray:
    """``∫ T1 U_j,x dx`` [N]: Eq. (6.4d)'s boundary load per unit ``e/l``."""
    return np.einsum("cq,cqj->cj", tension_w, b.Ux)


def rope_load(b: BasisValues, length_w: np.ndarray) -> np.ndarray:
    """``∫ U_j dx`` [m]: docs/loads.md (2.2) per unit uniform rope load."""
    return np.einsum("cq,cqj->cj", length_w, b.U)


def load_vector(
    b: BasisValues, kin: Kinematics, xi: np.ndarray, rho_w: np.ndarray, tension_w: np.ndarray
) -> np.ndarray:
    """Eq. (6.4d) [N]: ``F_j = −ρ1 ∫ U_j D²h/Dt² dx + (e/l) ∫ T1 U_j,x dx``.

    ``D²h/Dt² = (1 − x/l) χ(t)`` with ``χ = ë − 2vė/l − a e/l + 2v² e/l²`` (§6.1); the
    second term is the boundary load ``−T1 h_x`` that the printed Eq. (13) drops.
    """
    chi = lift_acceleration(kin)
    return (-chi[:, None] * inertia_load(b, xi, rho_w)
            + (kin.e / kin.l)[:, None] * boundary_load(b, tension_w))


def lift_acceleration(kin: Kinematics) -> np.ndarray:
    """``χ = ë − 2vė/l − a e/l + 2v² e/l²`` [m/s²] of Eq. (6.2): ``D²h/Dt² = (1 − x/l) χ``."""
    l, v, a, e = kin.l, kin.v, kin.a, kin.e
    return kin.edd - 2.0 * v * kin.ed / l - a * e / l + 2.0 * v * v * e / l**2


def lateral_load_vector(b: BasisValues, kin: Kinematics, length_w: np.ndarray) -> np.ndarray:
    """docs/loads.md (2.2) [N]: ``∫₀ˡ f U_j dx + F U_j(l)`` for the uniform rope load ``f``
    and the conveyance force ``F`` of ``kin`` (``length_w = l × Gauss weights``)."""
    return kin.f[:, None] * rope_load(b, length_w) + kin.F[:, None] * b.phi


def weak_form_matrices(h: Hoist, b: BasisValues, kin: Kinematics, xi: np.ndarray,
                       weights: np.ndarray):
    """M, C, K (Eqs. 6.4a–c) and F (6.4d) on a chunk of times from the basis values ``b``."""
    l = kin.l[:, None]
    rho_w = h.rho1 * l * weights[None, :]
    tension_w = h.tension(l * xi[None, :], l, kin.a[:, None]) * l * weights[None, :]
    F = load_vector(b, kin, xi, rho_w, tension_w)
    if kin.loaded:
        F = F + lateral_load_vector(b, kin, l * weights[None, :])
    return (
        mass_matrix(b, rho_w, h.end_mass),
        damping_matrix(b, rho_w, h.end_mass),
        stiffness_matrix(b, rho_w, tension_w, h.end_mass),
        F,
    )
