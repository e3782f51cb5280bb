"""What a basis gives the matrices: its functions and their derivatives on a chunk of times."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BasisValues"]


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
