"""Prescribed winding motions l(t): the evaluators of the profiles (piecewise-constant
jerk, :mod:`hoistsim.model.profiles`) and of a tabulated motion.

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
from typing import ClassVar

import numpy as np

from .. import _validate as val
from .._schema import NUMBER, STRING, key
from .._tables import read_two_columns, smoothing_spline
from ..errors import ParameterError

__all__ = ["MotionState", "PiecewiseJerkProfile", "TableProfile", "grid_spacing", "time_grid"]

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
    duration_keys : tuple of str
        The ``[motion]`` keys that set its duration (none: hand-assembled).
    """

    l_start: float
    starts: np.ndarray
    durations: np.ndarray
    a0: np.ndarray
    jerks: np.ndarray
    kind: str = "piecewise-jerk"
    duration_keys: tuple[str, ...] = ()
    #: the key a refusal of its whole course names (its speed at the ends)
    shape_key: ClassVar[str] = "motion"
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
        return _assemble(self.l_end, d, a_end, -self.jerks[::-1], kind, self.duration_keys)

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


def _assemble(l_start, durations, a0, jerks, kind, duration_keys=()) -> PiecewiseJerkProfile:
    starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    return PiecewiseJerkProfile(float(l_start), starts, durations, a0, jerks, kind,
                                tuple(duration_keys))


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
    file : str or None
        The CSV they were read from (the ``table`` profile's ``motion.file``).
    """

    t: np.ndarray
    l: np.ndarray
    smoothing: float | None = key(None, kind=NUMBER, help="table: smoothing-spline lam "
                                  "(default: by GCV, for up to 20 000 rows)")
    kind: str = "table"
    file: str | None = key(None, kind=STRING, help="table: CSV of t [s], l [m]", need=True)
    duration_keys: ClassVar[tuple[str, ...]] = ("file",)
    shape_key: ClassVar[str] = "motion.file"

    def __post_init__(self) -> None:
        t, l = val.time_table("motion.file", self.t, self.l, "l [m]")
        if abs(t[0]) > 1e-12:
            raise ParameterError(f"`motion.file`: the first time is {t[0]:g} s; it must be 0")
        if np.any(l <= 0):
            raise ParameterError("`motion.file`: every rope length l must be positive [m]")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "l", l)
        object.__setattr__(self, "_spline", smoothing_spline("motion", t, l, self.smoothing))

    @classmethod
    def from_case(cls, keys: dict, hoist, base=None) -> TableProfile:
        """The ``table`` profile of a ``[motion]`` table: its rows and the spline through
        them within the guide ropes, without a slack rope."""
        t, l = read_two_columns(base, "motion.file", keys["file"])
        hoist.check_length("motion.file", l)  # the rows themselves
        motion = cls(t, l, keys.get("smoothing"), file=keys["file"])
        times = np.linspace(0.0, motion.duration, 20 * t.size)
        st = motion(times)
        how = ("its smoothing spline (`motion.smoothing` = "
               f"{keys['smoothing']!r})" if keys.get("smoothing") is not None else
               "its smoothing spline (the smoothing chosen by cross-validation)")
        off = hoist.off_guides(st.length)
        if np.any(off):
            k = int(np.argmax(off))  # the first time the spline leaves the guide ropes
            raise ParameterError(
                f"`motion.file`: every row lies within the guide ropes, but {how} reaches "
                f"l = {st.length[k]:.6g} m at t = {times[k]:.4g} s, outside 0 < l <= L = "
                f"{hoist.L:g} m: a cubic spline rounds a corner of the table (a stop at "
                "once, with the speed jumping to zero) by overshooting it; let the table "
                "decelerate to rest over a few rows, or end it short of the anchors")
        a = st.acceleration
        if np.any(~np.isfinite(a)) or np.any(a >= hoist.g):
            k = int(np.argmax(np.where(np.isfinite(a), a, np.inf)))
            raise ParameterError(
                f"`motion.file`: {how} accelerates the conveyance at {a[k]:.4g} m/s^2 at t "
                f"= {times[k]:.4g} s, which would make the hoisting rope slack (it needs a < "
                f"g = {hoist.g:g} m/s^2); smooth the table (a larger `motion.smoothing`) or "
                "space its rows further apart, so that it describes a motion a winder can "
                "make")
        return motion

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def reversed(self) -> TableProfile:
        """The same motion run backwards, ``l_r(t) = l(T − t)``."""
        return TableProfile(self.t[-1] - self.t[::-1], self.l[::-1], self.smoothing)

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
    """The output grid from 0 to ``t_end`` [s]: the exact multiples ``t_k = k·dt`` that
    fall before ``t_end``, and ``t_end`` itself.

    Returns ``(n + 1,)`` times, uniform but for a shorter last interval when ``t_end`` is
    not a multiple of ``dt`` (an 85.83 s run at 0.01 s: 8,583 steps of 0.01 s, then
    0.003 s, so that t = 10.00 s is a sample).  A remainder within 1e-9 of ``dt`` is
    round-off: 73 s at 0.01 s gives exactly 7,300 steps.
    """
    t_end = val.positive("solver.t_end", t_end, "s")
    dt = val.positive("solver.dt", dt, "s")
    ratio = t_end / dt
    n = int(np.floor(ratio + 1e-9))
    if n < 1:
        return np.array([0.0, t_end])
    t = np.arange(n + 1) * dt
    if ratio - n > 1e-9:
        return np.append(t, t_end)
    t[-1] = t_end
    return t


def grid_spacing(time: np.ndarray) -> str:
    """How ``time`` [s] is spaced, in words: ``"every 0.01 s"``, or ``"every 0.01 s, the
    last 0.003 s"`` when the run's end is not a multiple of the interval."""
    h = np.diff(time)
    if h.size == 0:
        return "a single sample"
    first = float(h[0])
    if h.size == 1 or np.allclose(h, first, rtol=1e-9, atol=0.0):
        return f"every {first:g} s"
    return f"every {first:g} s, the last {float(h[-1]):.6g} s"
