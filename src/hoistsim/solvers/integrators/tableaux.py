"""Collocation Runge–Kutta tableaux (Gauss, Radau IIA, Lobatto IIIA) with embedded estimators.

A tableau is built from its nodes alone: ``A`` and ``b`` integrate the Lagrange
polynomials on the nodes ``c``; the embedded error estimator is the order ``m − 1``
quadrature on the ``m`` nodes ``{0} ∪ c`` whose weights annihilate the polynomials of
degree below ``m − 1``.  The methods are named ``<family><stages>``: ``"radau4"``,
``"lobatto4"``, ``"gauss3"``, ...

Shapes: ``s`` stages; nodes, weights ``(s,)``, the Runge–Kutta matrix ``(s, s)``.
All quantities are dimensionless (fractions of a step).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np

from ...errors import ParameterError

__all__ = ["FAMILIES", "METHODS", "Tableau", "collocation", "tableau"]

FAMILIES = ("gauss", "radau", "lobatto")
#: The methods of the study and their classical orders (any ``<family><s>`` is accepted).
METHODS = {"radau4": 7, "lobatto4": 6, "lobatto5": 8, "lobatto3": 4, "gauss2": 4, "gauss3": 6,
           "radau2": 3, "radau3": 5}


@dataclass(frozen=True)
class Tableau:
    """A collocation Runge–Kutta method and its embedded error estimator.

    Attributes
    ----------
    name : str
        ``<family><s>``, e.g. ``"radau4"``.
    c : (s,) ndarray
        Nodes in [0, 1] (fractions of the step).
    A : (s, s) ndarray
        Runge–Kutta matrix (``A²`` gives the Nyström coefficients).
    b : (s,) ndarray
        Weights.
    order : int
        Classical order ``p`` of the step.
    d_start : float
        Error-estimator weight of the derivative at the step's start (0 if the first
        node is 0, where that derivative is a stage).
    d : (s,) ndarray
        Error-estimator weights of the stage derivatives.
    est_order : int
        ``m``: the estimate is ``O(h^m)`` (that of an order ``m − 1`` quadrature).
    """

    name: str
    c: np.ndarray
    A: np.ndarray
    b: np.ndarray
    order: int
    d_start: float
    d: np.ndarray
    est_order: int

    @property
    def stages(self) -> int:
        """Number of stages ``s``."""
        return self.c.size

    @property
    def new_evaluations(self) -> int:
        """Matrix evaluations per step, sharing the step ends between steps."""
        inner = int(np.sum((self.c > 0.0) & (self.c < 1.0)))
        return inner + 1


def nodes(family: str, s: int) -> tuple[np.ndarray, int]:
    """The ``s`` collocation nodes of a family on [0, 1] and the order of the method.

    Parameters
    ----------
    family : {"gauss", "radau", "lobatto"}
        Gauss–Legendre, right Radau (last node 1) or Lobatto (both end nodes).
    s : int
        Number of nodes (``s >= 2`` for Lobatto).

    Returns
    -------
    c : (s,) ndarray
        Sorted nodes; the end nodes are exactly 0 and 1.
    p : int
        Classical order of the collocation method: 2s, 2s − 1 or 2s − 2.
    """
    leg = np.polynomial.legendre.Legendre
    if family == "gauss":
        x, p = leg.basis(s).roots(), 2 * s
    elif family == "radau":
        x, p = (leg.basis(s) - leg.basis(s - 1)).roots(), 2 * s - 1  # right Radau: +1
    elif family == "lobatto":
        if s < 2:
            raise ParameterError("Lobatto IIIA needs s >= 2")
        x = np.concatenate([[-1.0], leg.basis(s - 1).deriv().roots(), [1.0]])
        p = 2 * s - 2
    else:
        raise ParameterError(
            f"unknown collocation family {family!r}; use gauss, radau or lobatto")
    c = np.sort(0.5 * (np.real(x) + 1.0))
    c[np.abs(c) < 1e-14] = 0.0
    c[np.abs(c - 1.0) < 1e-14] = 1.0
    return c, p


def _estimator(c: np.ndarray) -> tuple[float, np.ndarray, int]:
    """Weights ``(d_start, d, m)`` of the embedded estimate on the nodes ``z = {0} ∪ c``.

    The weights are orthogonal to ``1, z, ..., z^(m-2)`` and give ``Σ d z^(m-1) = 1/m``,
    so the estimate is ``O(h^m)``.
    """
    has_zero = c[0] == 0.0
    z = c if has_zero else np.concatenate([[0.0], c])
    m = z.size
    W = np.vander(z, m, increasing=True).T  # rows: moments 0..m-1
    rhs = np.zeros(m)
    rhs[-1] = factorial(m - 1) / factorial(m)  # Σ d z^(m-1) = 1/m
    dz = np.linalg.solve(W, rhs)
    d_start, d = (0.0, dz) if has_zero else (float(dz[0]), dz[1:])
    return d_start, d, m


def collocation(family: str = "lobatto", s: int = 4) -> Tableau:
    """The collocation method of ``s`` stages on Gauss, Radau IIA or Lobatto IIIA nodes.

    Parameters
    ----------
    family : {"gauss", "radau", "lobatto"}
        Gauss–Legendre (order 2s, A-stable, symmetric), Radau IIA (order 2s − 1,
        L-stable) or Lobatto IIIA (order 2s − 2, A-stable, symmetric; its end nodes
        are shared by consecutive steps; s = 2 is the trapezoidal rule, i.e. Newmark
        with β = 1/4, γ = 1/2).
    s : int
        Number of stages.

    Returns
    -------
    Tableau

    Raises
    ------
    ParameterError
        For an unknown family or a Lobatto method of fewer than 2 stages.
    """
    c, p = nodes(family, s)
    V = np.vander(c, s, increasing=True)  # V_ik = c_i^k
    L = np.linalg.inv(V)  # ℓ_j(τ) = Σ_k L_kj τ^k
    k = np.arange(s)
    A = (c[:, None] ** (k + 1) / (k + 1)) @ L
    b = (1.0 / (k + 1)) @ L
    d_start, d, m = _estimator(c)
    return Tableau(f"{family}{s}", c, A, b, p, d_start, d, m)


def tableau(method: str | Tableau) -> Tableau:
    """The tableau named ``<family><stages>`` (e.g. ``"radau4"``), or ``method`` itself.

    Parameters
    ----------
    method : str or Tableau
        A name such as ``"radau4"``, ``"lobatto4"``, ``"gauss3"`` (see :data:`METHODS`),
        or a tableau, returned as it is.

    Returns
    -------
    Tableau

    Raises
    ------
    ParameterError
        If the name is not ``<family><integer>``.
    """
    if isinstance(method, Tableau):
        return method
    for family in FAMILIES:
        if method.startswith(family):
            try:
                s = int(method[len(family):])
            except ValueError:
                break
            return collocation(family, s)
    raise ParameterError(f"`method` = {method!r} is not known; use e.g. 'lobatto4', 'gauss3', "
                         "'radau3'")
