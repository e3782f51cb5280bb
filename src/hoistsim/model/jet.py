"""Second-order Taylor jets: a value with its first two time derivatives.

A :class:`Jet` ``(f, f1, f2)`` stands for f(t), df/dt and d²f/dt² at the same
instants.  Arithmetic on jets applies the product and chain rules exactly, so an
expression written once (the guide stiffness, the wave velocity, a frequency
equation) yields its time derivatives along a prescribed motion without
hand-differentiated formulas.  This is how ``dke/dt``, ``d²ke/dt²`` (the
printed Eq. (21)), ``dω/dt`` and ``d²ω/dt²`` (the printed Eqs. (19)–(20)) are
obtained: see ``docs/theory.md`` §4.

All three components are numpy arrays that broadcast together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Jet", "as_jet"]


@dataclass(frozen=True, slots=True)
class Jet:
    """A function of time with its first two derivatives.

    Parameters
    ----------
    f, f1, f2 : array_like
        Value, first and second time derivative (any unit ``u``: ``u``, ``u/s``,
        ``u/s²``); broadcastable shapes.
    """

    f: np.ndarray
    f1: np.ndarray
    f2: np.ndarray

    # make ``ndarray * Jet`` defer to Jet.__rmul__ instead of building object arrays
    __array_ufunc__ = None

    # --- construction -------------------------------------------------
    @staticmethod
    def constant(value) -> Jet:
        """A jet with zero derivatives."""
        value = np.asarray(value, dtype=float)
        zero = np.zeros_like(value)
        return Jet(value, zero, zero)

    # --- arithmetic ---------------------------------------------------
    def __add__(self, other) -> Jet:
        o = as_jet(other)
        return Jet(self.f + o.f, self.f1 + o.f1, self.f2 + o.f2)

    __radd__ = __add__

    def __neg__(self) -> Jet:
        return Jet(-self.f, -self.f1, -self.f2)

    def __sub__(self, other) -> Jet:
        return self + (-as_jet(other))

    def __rsub__(self, other) -> Jet:
        return as_jet(other) + (-self)

    def __mul__(self, other) -> Jet:
        o = as_jet(other)
        return Jet(
            self.f * o.f,
            self.f1 * o.f + self.f * o.f1,
            self.f2 * o.f + 2.0 * self.f1 * o.f1 + self.f * o.f2,
        )

    __rmul__ = __mul__

    def reciprocal(self) -> Jet:
        """``1/f`` with its derivatives."""
        inv = 1.0 / self.f
        return self.chain(inv, -(inv**2), 2.0 * inv**3)

    def __truediv__(self, other) -> Jet:
        return self * as_jet(other).reciprocal()

    def __rtruediv__(self, other) -> Jet:
        return as_jet(other) * self.reciprocal()

    def __pow__(self, n: float) -> Jet:
        p = self.f ** (n - 2.0)
        return self.chain(p * self.f**2, n * p * self.f, n * (n - 1.0) * p)

    def chain(self, g0, g1, g2) -> Jet:
        """Compose with a scalar function g whose derivatives at f are g0, g1, g2."""
        return Jet(g0, g1 * self.f1, g2 * self.f1**2 + g1 * self.f2)

    # --- elementary functions -----------------------------------------
    def sin(self) -> Jet:
        s, c = np.sin(self.f), np.cos(self.f)
        return self.chain(s, c, -s)

    def cos(self) -> Jet:
        s, c = np.sin(self.f), np.cos(self.f)
        return self.chain(c, -s, -c)

    def sqrt(self) -> Jet:
        r = np.sqrt(self.f)
        return self.chain(r, 0.5 / r, -0.25 / (r * self.f))

    def log1p(self) -> Jet:
        d = 1.0 / (1.0 + self.f)
        return self.chain(np.log1p(self.f), d, -(d**2))


def as_jet(x) -> Jet:
    """Return ``x`` unchanged if it is a :class:`Jet`, else a constant jet."""
    return x if isinstance(x, Jet) else Jet.constant(x)
