"""The physical model of a cable-guided hoist (the paper's Section 2, Eqs. (3) and (8)).

Coordinates: ``x`` [m] runs down the hoisting rope from the head sheave
(``x = 0``) to the conveyance (``x = l(t)``); the guide ropes run from their top
anchor (``z = 0``) to their bottom anchor (``z = L``).  The rope translates with
``v = dl/dt`` [m/s] and ``a = d²l/dt²`` [m/s²]; ``a > 0`` when the descent speeds
up or the ascent slows down.

The two guide ropes hold the conveyance laterally like a spring of stiffness
``2 ke(l)`` [N/m] with an equivalent mass ``me`` [kg]; a ``[guides]`` layout
(:class:`~hoistsim.model.guides.GuideLayout`) of any number of ropes is the sum of its
ropes' springs and masses (docs/loads.md §6).  Where ``ke`` is infinite
(the conveyance at the guide anchors, ``l = L``) the model works with the
*compliance* ``w = 1/(2 ke)`` [m/N], which is finite (zero) there; every solver
uses ``w`` so that the pinned limit is reached without overflow.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from .. import _validate as v
from .._schema import NUMBER, STRING, check_ranges, key, keys_of
from ..errors import ParameterError
from .guides import GuideLayout, exact_compliance, paper_compliance, per_rope
from .jet import Jet, as_jet

__all__ = ["Hoist", "GuideStiffness", "GUIDE_STIFFNESS", "PIN_COMPLIANCE", "TENSION_LAWS"]

#: Where the guides pin the conveyance (w = 0 at l = L) the spring 2ke = 1/w is infinite; the
#: solvers that need it as a number cap it at 1/PIN_COMPLIANCE = 1e15 N/m (both ropes), which
#: holds the conveyance to ~1e-11 m.
PIN_COMPLIANCE = 1e-15

GuideStiffness = Literal["paper", "exact"]
TensionLaw = Literal["gravity", "uniform"]
#: the tension laws of the hoisting rope a case file may name, with what each means
TENSION_LAWS = {"gravity": "Eq. (3), the rope's and the conveyance's weight; default",
                "uniform": "a uniform tension system.T1, a verification setting"}
#: the guide-stiffness laws a case file may name, with what each means
GUIDE_STIFFNESS = {"paper": "Eq. (8), default", "exact": "heavy guide rope"}


#: [m] the shortest hoisting rope a motion may have (a millimetre)
MIN_LENGTH = 1e-3
#: [m] taller than any conveyance (a multi-deck cage is 15 to 25 m)
MAX_HEIGHT = 100.0

@dataclass(frozen=True, kw_only=True)
class Hoist:
    """A cable-guided hoist (SI units).

    Parameters
    ----------
    rho1 : float
        Linear density of the hoisting rope [kg/m].
    rho2 : float or None
        Linear density of each guide rope [kg/m] (None when ``guides`` gives it).
    m1 : float
        Mass of the conveyance (hoisting mass) [kg].
    L : float
        Length of the guide ropes, i.e. depth of their bottom anchor [m].
    T0 : float or None
        Preload of each guide rope at its bottom anchor [N] (None when ``guides`` gives it).
    g : float, optional
        Gravitational acceleration [m/s²], default 9.81.
    guide_stiffness : {"paper", "exact"}, optional
        ``"paper"``: Eq. (8), ``ke = (T0 + rho2 g L)/l + T0/(L - l)``.
        ``"exact"``: the static stiffness of a heavy guide rope under a point load,
        ``ke = [∫_0^l dz/T2]⁻¹ + [∫_l^L dz/T2]⁻¹`` with ``T2(z) = T0 + rho2 g (L - z)``.
    rail_stiffness : float or None, optional
        If given, a rail-guided hoist: the guides are a constant spring ``2 ke``
        with ``ke = rail_stiffness`` [N/m] (the paper uses 1e8) and no guide mass.
        ``numpy.inf`` gives the pinned limit ``y(l) = 0``.
    series_compliance : float, optional
        A compliance [m/N] in series with the guides, 0 for the physical hoist.  The
        Galerkin basis uses the modes of such a softened hoist so that its conveyance
        mode never leaves the basis as ke → ∞ (docs/theory.md §6.4).
    guides : GuideLayout or None, optional
        The ``[guides]`` layout; None: two ropes of ``T0`` and ``rho2`` (the paper's).
    tension_law : {"gravity", "uniform"}, optional
        ``"gravity"`` (default): Eq. (3), ``T1 = [m1 + rho1 (l − x)] (g − a)``.
        ``"uniform"``: ``T1`` is the same everywhere and at every time, whatever ``x`` and
        ``a`` — not a hoist, a *verification setting*: the translating string with the exact
        solution of docs/theory.md §13.
    T1 : float or None, optional
        The uniform tension [N] (``tension_law = "uniform"`` needs it, ``"gravity"`` refuses it).
    height : float, optional
        The conveyance's height [m], default 5: with a ``[partner]``, the overlap window
        and the duration of the passing pulse (docs/pair.md §3).

    Attributes
    ----------
    T0s, rho2s : tuple of float
        Preload [N] and density [kg/m] of each guide rope.
    """

    rho1: float = key(kind=NUMBER, bounds=(1e-9, 1e4),
            why="any rope, a thread's to the heaviest mine rope's (50 kg/m)",
            unit="kg/m", help="hoisting rope linear density")
    rho2: float | None = key(None, kind=NUMBER, bounds=(1e-9, 1e4),
            why="any rope, a thread's to the heaviest mine rope's (50 kg/m)",
            unit="kg/m",
                             help="guide rope linear density, each of two (or give guides.rho2)")
    m1: float = key(kind=NUMBER, bounds=(1e-6, 1e7),
            why="any conveyance (an elevator car of 500 kg to a 50 t skip)",
            unit="kg", help="conveyance mass")
    L: float = key(kind=NUMBER, bounds=(1e-2, 2e4),
            why="any shaft (the deepest is 4 km)",
            unit="m", help="guide rope length = depth of the bottom anchor")
    T0: float | None = key(None, kind=NUMBER, bounds=(1e-3, 1e9),
            why="any rope tension (a 60 mm rope breaks near 3 MN)", unit="N",
                           help="preload of each of two guide ropes (or give guides.T0)")
    g: float = key(9.81, kind=NUMBER, bounds=(0.1, 100.0),
            why="a gravity (9.81 on Earth)", unit="m/s^2", help="gravity")
    guide_stiffness: GuideStiffness = key(
        "paper", kind=STRING, help="lateral stiffness law of the guide ropes",
        choices=("paper", "exact"))
    rail_stiffness: float | None = key(None, kind=NUMBER, unit="N/m", case=False)
    series_compliance: float = key(0.0, kind=NUMBER, unit="m/N", case=False)
    guides: GuideLayout | None = key(None, kind="table", case=False)
    tension_law: TensionLaw = key(
        "gravity", kind=STRING, help="tension law of the hoisting rope: its weight (Eq. (3)) "
        "or, a verification setting, uniform", choices=tuple(TENSION_LAWS))
    T1: float | None = key(None, kind=NUMBER, bounds=(1e-3, 1e10),
            why="any rope tension", unit="N",
                           help="uniform tension of the hoisting rope, with tension_law = "
                           "\"uniform\" (a verification setting)")
    height: float = key(5.0, kind=NUMBER, unit="m",
                        help="conveyance height: the overlap window and the passing pulse "
                        "of a [partner]")

    def __post_init__(self) -> None:
        check_ranges(self, "system")
        for name, spec in keys_of(Hoist).items():
            if spec.kind == NUMBER and name not in ("T0", "rho2", "T1"):
                value = v.positive(f"system.{name}", getattr(self, name), spec.unit)
                object.__setattr__(self, name, value)
        if self.guides is not None and not isinstance(self.guides, GuideLayout):
            raise ParameterError("`guides` must be a GuideLayout (the [guides] table)")
        t0s = per_rope("T0", self.T0, self.guides, "N",
                       why="a guide rope without preload is slack")
        rho2s = per_rope("rho2", self.rho2, self.guides, "kg/m")
        object.__setattr__(self, "T0s", t0s)
        object.__setattr__(self, "rho2s", rho2s)
        for name, values in (("T0", t0s), ("rho2", rho2s)):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, values[0])
        if self.guide_stiffness not in GUIDE_STIFFNESS:
            raise ParameterError(
                f"`system.guide_stiffness` = {self.guide_stiffness!r} is not known; use "
                + " or ".join(f'"{k}" ({d})' for k, d in GUIDE_STIFFNESS.items())
            )
        if self.height > MAX_HEIGHT:
            raise ParameterError(f"`system.height` = {self.height:g} m is taller than any "
                                 f"conveyance (at most {MAX_HEIGHT:g} m); give its height in "
                                 "metres")
        self._check_tension_law()
        if self.rail_stiffness is not None:
            k = float(self.rail_stiffness)
            if not k > 0:
                raise ParameterError(
                    f"`rail_stiffness` = {self.rail_stiffness!r} N/m must be positive "
                    "(use inf for the pinned limit)"
                )
            object.__setattr__(self, "rail_stiffness", k)

    def _check_tension_law(self) -> None:
        if self.tension_law not in TENSION_LAWS:
            raise ParameterError(
                f"`system.tension_law` = {self.tension_law!r} is not known; use "
                + " or ".join(f'"{k}" ({d})' for k, d in TENSION_LAWS.items()))
        if self.tension_law == "gravity" and self.T1 is not None:
            raise ParameterError(
                f"`system.T1` = {self.T1!r} N is given but `system.tension_law` = \"gravity\" "
                "(the tension of Eq. (3)); use tension_law = \"uniform\" or drop T1")
        if self.tension_law == "uniform":
            if self.T1 is None:
                raise ParameterError("`system.T1` is missing; `system.tension_law` = "
                                     "\"uniform\" needs the uniform tension [N]")
            object.__setattr__(self, "T1", v.positive("system.T1", self.T1, "N",
                                                      why="a slack rope has no lateral "
                                                      "stiffness"))

    # ------------------------------------------------------------------
    @property
    def uniform_tension(self) -> bool:
        """True for the verification setting ``tension_law = "uniform"``."""
        return self.tension_law == "uniform"

    @property
    def guide_count(self) -> int:
        """The number of guide ropes."""
        return len(self.T0s)

    @property
    def me(self) -> float:
        """Equivalent mass of the guide ropes, Eq. (8) per rope: ``Σ_r rho2_r L / 3`` [kg]
        (the paper's ``(2/3) rho2 L`` for two; 0 if rail; docs/loads.md (6.1))."""
        return 0.0 if self.rail else sum(self.rho2s) * self.L / 3.0

    @property
    def rail(self) -> bool:
        """True for a rail-guided hoist (constant guide stiffness)."""
        return self.rail_stiffness is not None

    @property
    def end_mass(self) -> float:
        """``m1 + me`` [kg], the mass that moves with the rope's lower end."""
        return self.m1 + self.me

    def as_rail(self, stiffness: float = np.inf) -> Hoist:
        """The rail-guided hoist with the same rope and conveyance (Section 4.1)."""
        return replace(self, rail_stiffness=stiffness)

    # ------------------------------------------------------------------
    def tension(self, x, l, a=0.0):
        """Hoisting-rope tension [N]: Eq. (3), ``T1 = [m1 + rho1 (l - x)] (g - a)``, or the
        uniform ``T1`` of ``tension_law = "uniform"``; always
        ``tension_factor(a) · tension_profile(x, l)``.

        Parameters
        ----------
        x, l : array_like or Jet
            Position along the rope and rope length [m] (broadcastable).
        a : array_like or Jet
            Rope acceleration [m/s²].
        """
        return self.tension_profile(x, l) * self.tension_factor(a)

    def tension_parts(self) -> tuple[float, float]:
        """``(T_end, dT)`` of :meth:`tension_profile` ``= T_end + dT (l − x)``: ``(m1, rho1)``
        [kg, kg/m] for the gravity law, ``(T1, 0)`` [N, N/m] for the uniform tension."""
        return (self.T1, 0.0) if self.uniform_tension else (self.m1, self.rho1)

    def tension_profile(self, x, l):
        """The tension per unit :meth:`tension_factor`: ``m1 + rho1 (l − x)`` [kg] (gravity
        law), or ``T1`` [N] (uniform), at positions ``x`` and lengths ``l`` [m]."""
        end, slope = self.tension_parts()
        return end + slope * (l - x)

    def tension_factor(self, a):
        """What the tension profile is multiplied by at acceleration ``a`` [m/s²]: ``g − a``
        [m/s²] (gravity law), or 1 (uniform tension, independent of ``a``)."""
        return 1.0 + 0.0 * a if self.uniform_tension else self.g - a

    def tension_sensitivity(self, a):
        """``(∂T1/∂a) / T1`` [s²/m] at acceleration ``a``: ``−1/(g − a)`` (gravity law), 0
        (uniform).  The jerk's power ``(ȧ/2) ∫ ∂T1/∂a y_x² dx`` is this times ``ȧ`` times the
        strain energy (docs/theory.md §9)."""
        return 0.0 * a if self.uniform_tension else -1.0 / (self.g - a)

    def ke(self, l):
        """Stiffness of *one* guide rope at the conveyance, ``ke(l)`` [N/m] (Eq. (8)).

        Infinite at ``l = L``.  Accepts a :class:`~hoistsim.jet.Jet` and then returns
        ``dke/dt`` and ``d²ke/dt²`` along the motion as well (cf. the printed Eq. (21)).
        """
        if self.rail:
            return as_jet(self.rail_stiffness) if isinstance(l, Jet) else self.rail_stiffness
        if isinstance(l, Jet):
            return 0.5 * self.guide_compliance(l).reciprocal()
        with np.errstate(divide="ignore"):
            return 0.5 / np.asarray(self.guide_compliance(l), dtype=float)

    def guide_compliance(self, l):
        """Lateral compliance of both guide ropes together, ``w = 1/(2 ke)`` [m/N].

        Finite everywhere in ``0 < l <= L`` and zero at ``l = L`` (pinned limit), plus
        ``series_compliance``.

        Parameters
        ----------
        l : array_like or Jet
            Rope length (conveyance depth) [m].
        """
        w = self._guide_compliance(l)
        return w + self.series_compliance if self.series_compliance else w

    def _guide_compliance(self, l):
        if self.rail:
            w = 0.5 / self.rail_stiffness
            if isinstance(l, Jet):
                zero = np.zeros_like(np.asarray(l.f, float))
                return Jet(zero + w, zero, zero)
            return np.zeros_like(np.asarray(l, float)) + w
        law = paper_compliance if self.guide_stiffness == "paper" else exact_compliance
        return law(l, self.L, np.asarray(self.T0s), np.asarray(self.rho2s), self.g)

    def pin_compliance(self, l):
        """``max(w, PIN_COMPLIANCE)`` [m/N]: the compliance where ``2 ke`` must be a number."""
        return np.maximum(self.guide_compliance(l), PIN_COMPLIANCE)

    # ------------------------------------------------------------------
    def wave_velocity(self, l, a=0.0):
        """Modified wave velocity, Eq. (16), in closed form [m/s].

        ``c = l / ∫_0^l sqrt(rho1/T1) dx = ½ sqrt((g - a)/rho1) (sqrt(m1 + rho1 l) + sqrt(m1))``:
        the mean of the wave speeds at the two ends of the rope (docs/theory.md §2);
        ``sqrt(T1/rho1)`` for the uniform tension (with which the sine modes are exact).
        """
        if self.uniform_tension:
            c = np.sqrt(self.T1 / self.rho1)
            if isinstance(l, Jet) or isinstance(a, Jet):
                return as_jet(l) * 0.0 + as_jet(a) * 0.0 + c
            return c + 0.0 * np.asarray(l, float) + 0.0 * np.asarray(a, float)
        ga = self.g - a
        if isinstance(l, Jet) or isinstance(a, Jet):
            ga = as_jet(ga)
            top = (self.m1 + self.rho1 * as_jet(l)).sqrt()
            return 0.5 * (ga / self.rho1).sqrt() * (top + np.sqrt(self.m1))
        return 0.5 * np.sqrt(ga / self.rho1) * (np.sqrt(self.m1 + self.rho1 * l) + np.sqrt(self.m1))

    def off_guides(self, l) -> np.ndarray:
        """Where ``l`` [m] is no length a hoist can have: not finite, outside the guide
        ropes (``0 < l <= L``) or shorter than :data:`MIN_LENGTH` (boolean, shaped like l)."""
        arr = np.asarray(l, dtype=float)
        with np.errstate(invalid="ignore"):
            return ~np.isfinite(arr) | (arr < MIN_LENGTH) | (arr > self.L * (1 + 1e-12))

    def check_length(self, name: str, l) -> None:
        """Raise unless every ``l`` lies in ``MIN_LENGTH <= l <= L`` (the conveyance within the
        guides, a millimetre of rope at least)."""
        arr = np.asarray(l, dtype=float)
        bad = ~np.isfinite(arr) | (arr <= 0.0) | (arr > self.L * (1 + 1e-12))
        short = self.off_guides(arr) & ~bad
        if np.any(short) and not np.any(bad):
            x = float(np.min(arr))
            raise ParameterError(
                f"`{name}` = {x:g} m leaves less than {1e3 * MIN_LENGTH:g} mm of hoisting rope "
                "below the head sheave: the rope's modes there are beyond any time step (a "
                f"run blows up); use l >= {MIN_LENGTH:g} m")
        if np.any(bad):
            wrong = arr[bad]
            x = (wrong[np.isnan(wrong)].flat[0] if np.isnan(wrong).any()
                 else wrong.flat[np.argmax(np.abs(wrong - self.L / 2))])
            raise ParameterError(
                f"`{name}` = {x:.10g} m puts the conveyance outside the guide ropes (l = "
                f"{x:.10g} m): it needs 0 < l <= L = {self.L:.10g} m"
            )

    def check_acceleration(self, name: str, a) -> None:
        """Raise if ``a >= g`` anywhere (the hoisting rope would go slack)."""
        arr = np.asarray(a, dtype=float)
        if np.any(~np.isfinite(arr)) or np.any(arr >= self.g):
            x = float("nan") if np.isnan(arr).any() else float(np.max(arr))
            raise ParameterError(
                f"`{name}` = {x:g} m/s^2 would make the hoisting rope slack "
                f"(needs a < g = {self.g:g} m/s^2)"
            )
