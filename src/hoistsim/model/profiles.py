"""The winding profiles of a ``[motion]`` table: each a class in :data:`PROFILES` that
declares its keys (:func:`~hoistsim._schema.key`), checks them against the hoist and builds
its motion, evaluated by :mod:`hoistsim.model.motion`.

The trapezoidal and s-curve profiles are piecewise polynomials of constant jerk
(:class:`~hoistsim.model.motion.PiecewiseJerkProfile`).  A trapezoid has zero jerk between
its corners; the acceleration jumps there (its jerk is a Dirac impulse that the state
cannot carry — see docs/theory.md §6).  Adding a profile is its class here, registered.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .. import _validate as val
from .._schema import NUMBER, Kinds, check_ranges, key
from ..errors import ParameterError
from .motion import MotionState, PiecewiseJerkProfile, TableProfile, _assemble

__all__ = ["ConstantSpeed", "MOTION_KEYS", "PROFILES", "Profile", "SCurve", "Stationary",
           "Trapezoidal",
           "s_curve", "stationary", "trapezoidal"]

#: profile -> the class of a ``[motion]`` table; a profile adds itself with ``register``
PROFILES = Kinds("motion", "profile", "winding motion", tagged=False)
#: the keys of the ``[motion]`` table: those of its profiles (in step with PROFILES)
MOTION_KEYS = PROFILES.schema


def _within_guides(hoist, **lengths) -> None:
    for name, value in lengths.items():
        if not 0.0 < value <= hoist.L:
            raise ParameterError(
                f"`motion.{name}` = {value:.10g} m puts the conveyance outside the "
                f"guide ropes: it needs 0 < {name} <= system.L = {hoist.L:.10g} m"
            )
        hoist.check_length(f"motion.{name}", value)


def _not_slack(hoist, a_max: float) -> None:
    if a_max >= hoist.g:
        raise ParameterError(
            f"`motion.a_max` = {a_max:g} m/s^2 would make the rope slack (the tension "
            f"is proportional to g - a): it needs a_max < g = {hoist.g:g} m/s^2"
        )


def _length(name: str, value: float) -> float:
    return val.positive(f"motion.{name}", value, "m", why="the rope needs a length")


def _ends(l_start: float, l_end: float) -> tuple[float, float]:
    l_start, l_end = _length("l_start", l_start), _length("l_end", l_end)
    if l_start == l_end:
        raise ParameterError(
            f"`motion.l_end` = {l_end:g} m equals `motion.l_start`: there is no motion; "
            "choose l_end > l_start to lower or l_end < l_start to hoist"
        )
    return l_start, l_end


class Profile:
    """Base of a profile: its keys are its fields; ``duration_keys`` set how long it lasts."""

    kind: ClassVar[str]
    duration_keys: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def from_case(cls, keys: dict, hoist, base=None) -> PiecewiseJerkProfile:
        """The motion of a ``[motion]`` table's keys, checked against ``hoist``."""
        profile = cls(**keys)
        check_ranges(profile, "motion")
        profile.check(hoist)
        return profile.motion()

    def check(self, hoist) -> None:
        """Refuse keys that put the conveyance off the guides or slacken the rope."""

    def motion(self) -> PiecewiseJerkProfile:
        raise NotImplementedError


@PROFILES.register
@dataclass(frozen=True)
class Trapezoidal(Profile):
    """Trapezoidal velocity profile (triangular when ``v_max`` is not reached): rope
    lengths ``l_start``, ``l_end`` [m] (``l_end > l_start`` lowers, else hoists), largest
    winding speed ``v_max`` [m/s], acceleration and deceleration ``a_max`` [m/s²]."""

    kind: ClassVar[str] = "trapezoidal"
    duration_keys: ClassVar[tuple[str, ...]] = ("v_max", "a_max")
    l_start: float = key(kind=NUMBER, bounds=(1e-12, 2e4),
            why="any rope length", unit="m", help="rope length at the start")
    l_end: float = key(kind=NUMBER, bounds=(1e-12, 2e4),
            why="any rope length", unit="m",
                       help="rope length at the end; l_end < l_start hoists")
    v_max: float = key(kind=NUMBER, bounds=(1e-12, 100.0),
            why="any winding speed (the fastest hoists and elevators run at 20 m/s)",
            unit="m/s", help="largest winding speed")
    a_max: float = key(kind=NUMBER, bounds=(1e-12, 100.0),
            why="any winding acceleration (at most about 1.5 m/s^2)",
            unit="m/s^2", help="largest acceleration")

    def check(self, hoist) -> None:
        _within_guides(hoist, l_start=self.l_start, l_end=self.l_end)
        _not_slack(hoist, self.a_max)

    def _stroke(self) -> tuple[float, float, float, float, float]:
        """``(l_start, direction, distance, v_max, a_max)``, checked."""
        l_start, l_end = _ends(self.l_start, self.l_end)
        v_max = val.positive("motion.v_max", self.v_max, "m/s")
        a_max = val.positive("motion.a_max", self.a_max, "m/s^2")
        return l_start, np.sign(l_end - l_start), abs(l_end - l_start), v_max, a_max

    def motion(self) -> PiecewiseJerkProfile:
        l_start, s, D, v_max, a_max = self._stroke()
        if D >= v_max**2 / a_max:
            ta, tv = v_max / a_max, (D - v_max**2 / a_max) / v_max
        else:  # triangular
            ta, tv = np.sqrt(D / a_max), 0.0
        durations = np.array([ta, tv, ta])
        a0 = s * np.array([a_max, 0.0, -a_max])
        keep = durations > 0
        return _assemble(l_start, durations[keep], a0[keep], np.zeros(int(keep.sum())),
                         self.kind, self.duration_keys)


@PROFILES.register
@dataclass(frozen=True)
class SCurve(Trapezoidal):
    """Jerk-limited (seven-segment) profile: a trapezoid whose acceleration changes at
    most at ``j_max`` [m/s³]."""

    kind: ClassVar[str] = "s-curve"
    duration_keys: ClassVar[tuple[str, ...]] = ("v_max", "a_max", "j_max")
    j_max: float = key(kind=NUMBER, bounds=(1e-12, 1e4),
            why="any winder's jerk", unit="m/s^3", help="largest jerk (s-curve)")

    def motion(self) -> PiecewiseJerkProfile:
        l_start, s, D, V, A = self._stroke()
        J = val.positive("motion.j_max", self.j_max, "m/s^3")

        def phases(vp: float) -> tuple[float, float]:
            """(jerk time, constant-acceleration time) to reach speed vp from rest."""
            if vp * J >= A * A:
                return A / J, vp / A - A / J
            return np.sqrt(vp / J), 0.0

        def distance(vp: float) -> float:
            tj, tc = phases(vp)
            return vp * (2 * tj + tc)  # accelerate and decelerate: 2 * vp * Ta / 2

        from scipy.optimize import brentq

        vp = V if distance(V) <= D else brentq(lambda u: distance(u) - D, 0.0, V, xtol=1e-14)
        tj, tc = phases(vp)
        tv = max(D - distance(vp), 0.0) / vp
        ap = J * tj
        durations = np.array([tj, tc, tj, tv, tj, tc, tj])
        jerks = s * np.array([J, 0, -J, 0, -J, 0, J], dtype=float)
        a0 = s * np.array([0.0, ap, ap, 0.0, 0.0, -ap, -ap])
        keep = durations > 1e-14
        return _assemble(l_start, durations[keep], a0[keep], jerks[keep], self.kind,
                         self.duration_keys)


PROFILES.register(TableProfile)  # the ``table`` profile: its keys and checks are its own


@PROFILES.register
@dataclass(frozen=True)
class Stationary(Profile):
    """A hoist at rest at rope length ``l_start`` [m] for ``duration`` [s] (no winding)."""

    kind: ClassVar[str] = "stationary"
    duration_keys: ClassVar[tuple[str, ...]] = ("duration",)
    l_start: float = key(kind=NUMBER, unit="m", help="rope length at the start")
    duration: float = key(kind=NUMBER, bounds=(1e-3, 1e7),
            why="any hoist at rest (a 100-day stand is 8.6e6 s)",
            unit="s", help="how long the hoist stands (stationary)")

    def check(self, hoist) -> None:
        _within_guides(hoist, l_start=self.l_start)

    def motion(self) -> PiecewiseJerkProfile:
        l_start = _length("l_start", self.l_start)
        duration = val.positive("motion.duration", self.duration, "s")
        return _assemble(l_start, np.array([duration]), np.zeros(1), np.zeros(1), self.kind,
                         self.duration_keys)


def trapezoidal(l_start: float, l_end: float, v_max: float, a_max: float) -> PiecewiseJerkProfile:
    """The :class:`Trapezoidal` motion ([m], [m], [m/s], [m/s²])."""
    return Trapezoidal(l_start, l_end, v_max, a_max).motion()


def s_curve(l_start: float, l_end: float, v_max: float, a_max: float,
            j_max: float) -> PiecewiseJerkProfile:
    """The :class:`SCurve` motion ([m], [m], [m/s], [m/s²], [m/s³])."""
    return SCurve(l_start, l_end, v_max, a_max, j_max).motion()


def stationary(l_start: float, duration: float) -> PiecewiseJerkProfile:
    """The :class:`Stationary` motion: at rest at ``l_start`` [m] for ``duration`` [s]."""
    return Stationary(l_start, duration).motion()


@dataclass(frozen=True)
class ConstantSpeed:
    """A motion at constant speed from its first instant, ``l(t) = l_start + v t`` on
    ``0 <= t <= duration`` (Python only, not a ``[motion]`` profile: a winder starts from
    rest).  It is the motion of the exact moving-string solution that ``hoistsim verify``
    compares the solvers with (docs/theory.md §13); ``v > 0`` lowers, ``v < 0`` hoists.
    Outside ``[0, duration]`` the length is held at its end values, at rest.

    Parameters
    ----------
    l_start : float
        Rope length at t = 0 [m].
    v : float
        The constant speed ``dl/dt`` [m/s], not zero.
    duration : float
        How long it lasts [s].
    """

    l_start: float
    v: float
    duration: float
    kind: ClassVar[str] = "constant-speed"
    duration_keys: ClassVar[tuple[str, ...]] = ()
    shape_key: ClassVar[str] = "motion"

    def __post_init__(self) -> None:
        _length("l_start", self.l_start)
        val.positive("motion.duration", self.duration, "s")
        if not (np.isfinite(self.v) and self.v != 0.0):
            raise ParameterError(f"`motion.v` = {self.v!r} m/s must be a finite speed, not 0")
        _length("l_end", self.l_end)

    @property
    def l_end(self) -> float:
        """Rope length at the end [m]."""
        return float(self.l_start + self.v * self.duration)

    def breakpoints(self) -> np.ndarray:
        """The start and the end [s] (where the speed jumps to and from zero)."""
        return np.array([0.0, float(self.duration)])

    def reversed(self) -> ConstantSpeed:
        """The same motion run backwards, ``l_r(t) = l(T − t)``."""
        return ConstantSpeed(self.l_end, -self.v, self.duration)

    def __call__(self, t) -> MotionState:
        """The motion at times ``t`` [s] (any shape, flattened to 1-D)."""
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        tc = np.clip(t, 0.0, self.duration)
        inside = (t >= 0.0) & (t <= self.duration)
        zero = np.zeros_like(t)
        return MotionState(t, self.l_start + self.v * tc, np.where(inside, self.v, 0.0),
                           zero, zero)
