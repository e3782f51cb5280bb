"""The prescribed motion and excitation evaluated on a time grid (what every solver reads)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .jet import Jet

__all__ = ["Kinematics", "kinematics", "Prescribed"]


@dataclass(frozen=True)
class Kinematics:
    """The prescribed motion and excitation on a time grid; every array is ``(n_t,)``.

    Attributes
    ----------
    time [s]; l [m]; v [m/s]; a [m/s²]; jerk [m/s³]; e [m]; ed [m/s]; edd [m/s²]
    """

    time: np.ndarray
    l: np.ndarray
    v: np.ndarray
    a: np.ndarray
    jerk: np.ndarray
    e: np.ndarray
    ed: np.ndarray
    edd: np.ndarray

    def __getitem__(self, s: slice) -> Kinematics:
        return Kinematics(*(getattr(self, f)[s] for f in self.__dataclass_fields__))

    def length_jet(self) -> Jet:
        """``l(t)`` with ``v`` and ``a`` as a jet of shape ``(n_t, 1)``."""
        return Jet(self.l[:, None], self.v[:, None], self.a[:, None])


def kinematics(motion, excitation, time) -> Kinematics:
    """Evaluate a motion profile and an excitation on ``time`` [s]."""
    st = motion(np.asarray(time, dtype=float))
    e, ed, edd = excitation.evaluate(st.time)
    return Kinematics(st.time, st.length, st.velocity, st.acceleration, st.jerk, e, ed, edd)


@dataclass(frozen=True)
class Prescribed:
    """The prescribed motion and excitation, to be evaluated at any times.

    A solver with its own time steps (an error-controlled integrator) asks for the
    kinematics at its stage times; ``breakpoints`` are the corners of the motion [s],
    which its steps must not straddle.
    """

    motion: object
    excitation: object

    def __call__(self, time) -> Kinematics:
        return kinematics(self.motion, self.excitation, time)

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """The motion's corners strictly inside ``(t0, t1)`` [s]."""
        b = np.asarray(getattr(self.motion, "breakpoints", ()), dtype=float)
        return b[(b > t0) & (b < t1)]
