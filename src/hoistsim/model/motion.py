"""Prescribed winding motions l(t): trapezoidal, jerk-limited (s-curve) and tabulated.

Every profile is evaluated vectorised on a time array and returns a
:class:`MotionState` with the rope length ``l`` [m], velocity ``v = dl/dt``
[m/s], acceleration ``a`` [m/s²] and jerk ``da/dt`` [m/s³].  Lowering means
``l`` grows (``l_end > l_start``); hoisting means it shrinks.

The trapezoidal and s-curve profiles are piecewise polynomials of constant
jerk and share one evaluator (:class:`PiecewiseJerkProfile`).  A trapezoid has
zero jerk between its corners; the acceleration jumps there (its jerk is a
Dirac impulse that the state cannot carry — see docs/theory.md §6).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _validate as val
from ..errors import ParameterError

__all__ = [
    "MotionState",
    "PiecewiseJerkProfile",
    "trapezoidal",
    "s_curve",
    "stationary",
    "TableProfile",
    "time_grid",
]

#: a speed within this fraction of the motion's largest is rest (a profile's or a table
#: spline's round-off at its ends: 4e-16 m/s at 2 m/s, 5e-13 m/s for a table's flat rows)
AT_REST = 1e-9


@dataclass(frozen=True)
class MotionState:
    """Kinematics on a time grid; every array has shape ``(n_times,)``.

    Attributes
    ----------
    time : [s]; length : [m]; velocity : [m/s]; acceleration : [m/s²]; jerk : [m/s³]
    """

    time: np.ndarray
    length: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray


@dataclass(frozen=True)
class PiecewiseJerkProfile:
    """A motion of piecewise-constant jerk, at rest before 0 and after ``duration``.

    Parameters
    ----------
    l_start : float
        Rope length at t = 0 [m].
    starts : (n_seg,) array
        Start time of each segment [s], ``starts[0] = 0``.
    durations : (n_seg,) array
        Segment durations [s].
    a0 : (n_seg,) array
        Acceleration at the start of each segment [m/s²].
    jerks : (n_seg,) array
        Jerk in each segment [m/s³].
    kind : str
        Name of the profile (for reports).
    """

    l_start: float
    starts: np.ndarray
    durations: np.ndarray
    a0: np.ndarray
    jerks: np.ndarray
    kind: str = "piecewise-jerk"
    _l0: np.ndarray = field(init=False, repr=False)
    _v0: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        d, a0, j = self.durations, self.a0, self.jerks
        # velocity and length at each segment start by exact integration
        dv = a0 * d + 0.5 * j * d**2
        v0 = np.concatenate([[0.0], np.cumsum(dv)[:-1]])
        dl = v0 * d + 0.5 * a0 * d**2 + j * d**3 / 6.0
        l0 = self.l_start + np.concatenate([[0.0], np.cumsum(dl)[:-1]])
        object.__setattr__(self, "_v0", v0)
        object.__setattr__(self, "_l0", l0)

    @property
    def duration(self) -> float:
        """Total duration of the motion [s]."""
        return float(self.starts[-1] + self.durations[-1])

    @property
    def l_end(self) -> float:
        """Rope length at the end of the motion [m]."""
        return float(self(np.array([self.duration])).length[0])

    @property
    def breakpoints(self) -> np.ndarray:
        """The corners: times [s] where the jerk (or, for a trapezoid, the acceleration)
        jumps, the start and end of the motion included."""
        return np.concatenate([self.starts, [self.duration]])

    def reversed(self) -> PiecewiseJerkProfile:
        """The same motion run backwards, ``l_r(t) = l(T − t)`` (lowering ↔ hoisting)."""
        d = self.durations[::-1]
        a_end = (self.a0 + self.jerks * self.durations)[::-1]  # a at each segment's end
        kind = f"{self.kind} (reversed)" if not self.kind.endswith("(reversed)") else \
            self.kind.removesuffix(" (reversed)")
        return _assemble(self.l_end, d, a_end, -self.jerks[::-1], kind)

    def __call__(self, t) -> MotionState:
        """Evaluate the motion at times ``t`` [s] (array, any shape flattened to 1-D)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        T = self.duration
        tc = np.clip(t, 0.0, T)
        k = np.clip(np.searchsorted(self.starts, tc, side="right") - 1, 0, len(self.starts) - 1)
        tau = tc - self.starts[k]
        j, a0, v0, l0 = self.jerks[k], self.a0[k], self._v0[k], self._l0[k]
        a = a0 + j * tau
        vel = v0 + a0 * tau + 0.5 * j * tau**2
        length = l0 + v0 * tau + 0.5 * a0 * tau**2 + j * tau**3 / 6.0
        outside = (t < 0.0) | (t > T)
        # at rest outside [0, T]
        vel = np.where(outside, 0.0, vel)
        a = np.where(outside, 0.0, a)
        jerk = np.where(outside, 0.0, j)
        return MotionState(t, length, vel, a, jerk)


def _check_ends(l_start: float, l_end: float) -> tuple[float, float]:
    l_start = val.positive("motion.l_start", l_start, "m", why="the rope needs a length")
    l_end = val.positive("motion.l_end", l_end, "m", why="the rope needs a length")
    if l_start == l_end:
        raise ParameterError(
            f"`motion.l_end` = {l_end:g} m equals `motion.l_start`: there is no motion; "
            "choose l_end > l_start to lower or l_end < l_start to hoist"
        )
    return l_start, l_end


def trapezoidal(l_start: float, l_end: float, v_max: float, a_max: float) -> PiecewiseJerkProfile:
    """Trapezoidal velocity profile (triangular when ``v_max`` is not reached).

    Parameters
    ----------
    l_start, l_end : float
        Rope length at start and end [m]; ``l_end > l_start`` lowers, else hoists.
    v_max : float
        Largest winding speed [m/s].
    a_max : float
        Acceleration and deceleration magnitude [m/s²].
    """
    l_start, l_end = _check_ends(l_start, l_end)
    v_max = val.positive("motion.v_max", v_max, "m/s")
    a_max = val.positive("motion.a_max", a_max, "m/s^2")
    s = np.sign(l_end - l_start)
    D = abs(l_end - l_start)
    if D >= v_max**2 / a_max:
        ta, tv = v_max / a_max, (D - v_max**2 / a_max) / v_max
    else:  # triangular
        ta, tv = np.sqrt(D / a_max), 0.0
    durations = np.array([ta, tv, ta])
    a0 = s * np.array([a_max, 0.0, -a_max])
    keep = durations > 0
    return _assemble(l_start, durations[keep], a0[keep], np.zeros(int(keep.sum())), "trapezoidal")


def s_curve(
    l_start: float, l_end: float, v_max: float, a_max: float, j_max: float
) -> PiecewiseJerkProfile:
    """Jerk-limited (seven-segment) profile.

    Parameters
    ----------
    l_start, l_end : float
        Rope length at start and end [m].
    v_max : float
        Largest winding speed [m/s].
    a_max : float
        Largest acceleration magnitude [m/s²].
    j_max : float
        Largest jerk magnitude [m/s³].
    """
    l_start, l_end = _check_ends(l_start, l_end)
    V = val.positive("motion.v_max", v_max, "m/s")
    A = val.positive("motion.a_max", a_max, "m/s^2")
    J = val.positive("motion.j_max", j_max, "m/s^3")
    s = np.sign(l_end - l_start)
    D = abs(l_end - l_start)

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
    return _assemble(l_start, durations[keep], a0[keep], jerks[keep], "s-curve")


def stationary(l_start: float, duration: float) -> PiecewiseJerkProfile:
    """A hoist at rest at rope length ``l_start`` [m] for ``duration`` [s] (no winding)."""
    l_start = val.positive("motion.l_start", l_start, "m", why="the rope needs a length")
    duration = val.positive("motion.duration", duration, "s")
    return _assemble(l_start, np.array([duration]), np.zeros(1), np.zeros(1), "stationary")


def _assemble(l_start, durations, a0, jerks, kind) -> PiecewiseJerkProfile:
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    return PiecewiseJerkProfile(float(l_start), starts, durations, a0, jerks, kind)


@dataclass(frozen=True)
class TableProfile:
    """A tabulated motion ``l(t)``, smoothed and differentiated by a cubic smoothing spline.

    Parameters
    ----------
    t : (n,) array
        Strictly increasing times [s], starting at 0.
    l : (n,) array
        Rope lengths [m].
    smoothing : float or None
        Smoothing parameter ``lam`` of :func:`scipy.interpolate.make_smoothing_spline`;
        None chooses it by generalised cross-validation.
    """

    t: np.ndarray
    l: np.ndarray
    smoothing: float | None = None
    kind: str = "table"

    def __post_init__(self) -> None:
        t, l = val.time_table("motion.file", self.t, self.l, "l [m]")
        if abs(t[0]) > 1e-12:
            raise ParameterError(f"`motion.file`: the first time is {t[0]:g} s; it must be 0")
        if np.any(l <= 0):
            raise ParameterError("`motion.file`: every rope length l must be positive [m]")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "l", l)
        from .._tables import smoothing_spline

        if self.smoothing is not None:
            val.non_negative("motion.smoothing", self.smoothing)
        object.__setattr__(self, "_spline", smoothing_spline("motion", t, l, self.smoothing))

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def reversed(self) -> TableProfile:
        """The same motion run backwards, ``l_r(t) = l(T − t)``."""
        return TableProfile(self.t[-1] - self.t[::-1], self.l[::-1], self.smoothing)

    @property
    def breakpoints(self) -> np.ndarray:
        """A cubic spline is C² inside the table: only its ends are corners [s]."""
        return np.array([0.0, self.duration])

    @property
    def l_start(self) -> float:
        return float(self._spline(0.0))

    @property
    def l_end(self) -> float:
        return float(self._spline(self.duration))

    def __call__(self, t) -> MotionState:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tc = np.clip(t, 0.0, self.duration)
        sp = self._spline
        inside = (t >= 0) & (t <= self.duration)
        return MotionState(
            t,
            sp(tc),
            np.where(inside, sp(tc, 1), 0.0),
            np.where(inside, sp(tc, 2), 0.0),
            np.where(inside, sp(tc, 3), 0.0),
        )


def time_grid(t_end: float, dt: float) -> np.ndarray:
    """Uniform time grid from 0 to ``t_end`` [s] with a step as close to ``dt`` as fits.

    Returns ``(n_steps + 1,)`` times; ``n_steps = ceil(t_end/dt)`` (rounded so that
    73 s at 0.01 s gives exactly 7,300 steps).
    """
    t_end = val.positive("solver.t_end", t_end, "s")
    dt = val.positive("solver.dt", dt, "s")
    n = max(int(np.ceil(t_end / dt - 1e-9)), 1)
    return np.linspace(0.0, t_end, n + 1)
