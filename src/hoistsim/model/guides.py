"""Guide-rope layouts: how many ropes hold the conveyance, each one's preload and density.

The ``[guides]`` table (docs/loads.md §6).  The ropes are springs in parallel at the
conveyance, so the layout enters the model only through the summed stiffness
``k_g(l) = Σ_r ke_r(l)`` and the summed equivalent mass ``me = Σ_r ρ2_r L / 3``; the
paper's hoist is two equal ropes, and ``[system] T0`` / ``rho2`` remain its shorthand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _validate as v
from .._schema import INTEGER, NUMBER_OR_LIST, check_ranges, key
from ..errors import ParameterError
from .jet import Jet

__all__ = ["GuideLayout", "MAX_GUIDES", "per_rope", "paper_compliance", "exact_compliance"]

#: more guide ropes than this is not a layout but a typing error
MAX_GUIDES = 64


@dataclass(frozen=True, kw_only=True)
class GuideLayout:
    """The ``[guides]`` table: the number of guide ropes and their preloads and densities.

    Parameters
    ----------
    count : int
        Number of guide ropes (2 by default, as in the paper; 4 is common).
    T0 : float or tuple of float or None
        Preload of each rope at its bottom anchor [N]: one number for all, or one per rope
        (detuned tensions separate the ropes' own frequencies).  None: ``system.T0``.
    rho2 : float or tuple of float or None
        Linear density of each rope [kg/m], likewise.  None: ``system.rho2``.

    Notes
    -----
    The layout declares no rope positions: the two horizontal axes are solved as
    independent problems, which holds when the guides' stiffness centre lies on the
    hoisting rope (for detuned ropes: diagonally opposite ropes equal; docs/theory.md §12).
    """

    count: int = key(2, kind=INTEGER, help="number of guide ropes")
    T0: float | tuple[float, ...] | None = key(
        None, kind=NUMBER_OR_LIST, bounds=(1e-3, 1e9),
            why="any rope tension (a 60 mm rope breaks near 3 MN)", unit="N",
        help="preload of each guide rope at its bottom anchor, one number or one per rope "
             "(default: system.T0)")
    rho2: float | tuple[float, ...] | None = key(
        None, kind=NUMBER_OR_LIST, bounds=(1e-9, 1e4),
            why="any rope, a thread's to the heaviest mine rope's (50 kg/m)",
            unit="kg/m",
        help="linear density of each guide rope, one number or one per rope "
             "(default: system.rho2)")

    def __post_init__(self) -> None:
        c = self.count
        v.not_huge("guides.count", c)
        if isinstance(c, bool) or not isinstance(c, int | float) or not (
                math.isfinite(float(c)) and float(c).is_integer()):
            raise ParameterError(f"`guides.count` = {c!r} must be a whole number of ropes, "
                                 "e.g. 2 or 4")
        if not 1 <= c <= MAX_GUIDES:
            raise ParameterError(f"`guides.count` = {c} must lie in 1 .. {MAX_GUIDES} "
                                 "(a layout has 2 or 4 guide ropes, sometimes 6 or 8)")
        object.__setattr__(self, "count", int(c))
        for name in ("T0", "rho2"):
            value = getattr(self, name)
            if isinstance(value, list):
                object.__setattr__(self, name, tuple(value))
        check_ranges(self, "guides")


def per_rope(name: str, system_value, layout: GuideLayout | None, unit: str,
             why: str = "") -> tuple[float, ...]:
    """The value of ``name`` ("T0" or "rho2") for each rope, from ``[system]`` or
    ``[guides]`` (exactly one of them must give it), validated positive."""
    count = 2 if layout is None else layout.count
    listed = None if layout is None else getattr(layout, name)
    if listed is not None and system_value is not None:
        raise ParameterError(
            f"`system.{name}` and `guides.{name}` are both given; give the guide ropes' "
            f"{name} once: in [system] (every rope) or in [guides] (one number or one per rope)")
    if listed is None and system_value is None:
        raise ParameterError(f"`system.{name}` is missing; add it to [system] (each guide "
                             f"rope) [{unit}] or give `guides.{name}`")
    if listed is None:
        return (v.positive(f"system.{name}", system_value, unit, why=why),) * count
    if not isinstance(listed, tuple):
        return (v.positive(f"guides.{name}", listed, unit, why=why),) * count
    if len(listed) != count:
        raise ParameterError(
            f"`guides.{name}` has {len(listed)} values for `guides.count` = {count} ropes; "
            f"give one number for all, or exactly {count}")
    return tuple(v.positive(f"guides.{name}[{k}]", x, unit, why=why)
                 for k, x in enumerate(listed))


# ----------------------------------------------------------------------------
def paper_compliance(l, L: float, T0: np.ndarray, rho2: np.ndarray, g: float):
    """``w = 1/k_g`` [m/N] of ropes in parallel, each by Eq. (8),
    ``ke_r = (T0_r + ρ2_r g L)/l + T0_r/(L − l)``: with the sums ``A``, ``B`` (docs/loads.md
    (6.2)), ``w = l (L − l) / (A (L − l) + B l)``, finite (zero) at ``l = L``."""
    A = float(np.sum(T0 + rho2 * g * L))
    B = float(np.sum(T0))
    s = L - l
    return l * s / (A * s + B * l)


def exact_compliance(l, L: float, T0: np.ndarray, rho2: np.ndarray, g: float):
    """``w = 1/k_g`` [m/N] of heavy ropes in parallel (docs/theory.md §1):
    ``ke_r = [∫₀ˡ dz/T2_r]⁻¹ + [∫ₗᴸ dz/T2_r]⁻¹``, ``T2_r = T0_r + q_r (L − z)``,
    ``q_r = ρ2_r g``.

    With ``s = L − l``, ``∫ₗᴸ dz/T2_r = ln(1 + u_r)/q_r``, ``u_r = q_r s / T0_r``, so that
    ``ke_r = q_r / I_r + T0_r φ(u_r) / s`` with ``φ(u) = u / ln(1 + u)`` (→ 1 as u → 0) and
    ``w = s / (s Σ q_r/I_r + Σ T0_r φ(u_r))``: no pole at ``l = L``, where ``w = 0``.
    """
    s = L - l
    upper = 0.0
    lower = 0.0
    for (t0, q), k in _alike(T0 * 1.0, rho2 * g):  # equal ropes once, times their count
        top = q * l / (t0 + q * s)
        upper = upper + (k * q) / (top.log1p() if isinstance(top, Jet) else np.log1p(top))
        lower = lower + (k * t0) * _phi(q * s / t0)
    return s / (s * upper + lower)


def _alike(T0: np.ndarray, q: np.ndarray) -> list[tuple[tuple[float, float], int]]:
    """The distinct ropes ``(T0_r, q_r)`` and how many of each, in their order (a layout of
    equal ropes is one term: its compliance costs one rope's)."""
    seen: dict[tuple[float, float], int] = {}
    for pair in zip(T0.tolist(), q.tolist(), strict=True):
        seen[pair] = seen.get(pair, 0) + 1
    return list(seen.items())


def _phi(u):
    """``φ(u) = u / ln(1 + u)`` with its derivatives; a series near u = 0 (error < 1e-15)."""
    x = np.asarray(u.f if isinstance(u, Jet) else u, dtype=float)
    small = np.abs(x) < 1e-3
    y = np.where(small, 0.5, x)
    lg = np.log1p(y)
    n = lg - y / (1.0 + y)
    big = (y / lg, n / lg**2, y / ((1.0 + y) ** 2 * lg**2) - 2.0 * n / ((1.0 + y) * lg**3))
    ser = (1.0 + x / 2.0 - x**2 / 12.0 + x**3 / 24.0 - 19.0 * x**4 / 720.0,
           0.5 - x / 6.0 + x**2 / 8.0 - 19.0 * x**3 / 180.0,
           -1.0 / 6.0 + x / 4.0 - 19.0 * x**2 / 60.0)
    g0, g1, g2 = (np.where(small, a, b) for a, b in zip(ser, big, strict=True))
    return u.chain(g0, g1, g2) if isinstance(u, Jet) else g0
