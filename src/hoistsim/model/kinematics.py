"""The prescribed motion, excitation and lateral loads evaluated on a time grid (what every
solver reads)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .jet import Jet

__all__ = ["Kinematics", "kinematics", "Prescribed"]


@dataclass(frozen=True)
class Kinematics:
    """The prescribed motion, excitation and loads on a time grid; every array is ``(n_t,)``.

    Attributes
    ----------
    time [s]; l [m]; v [m/s]; a [m/s²]; jerk [m/s³]; e [m]; ed [m/s]; edd [m/s²]
    F [N]: the lateral force on the conveyance (zeros when not given);
    f [N/m]: the lateral load on the rope, uniform along it (zeros when not given)
    """

    time: np.ndarray
    l: np.ndarray
    v: np.ndarray
    a: np.ndarray
    jerk: np.ndarray
    e: np.ndarray
    ed: np.ndarray
    edd: np.ndarray
    F: np.ndarray | None = None
    f: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("F", "f"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.zeros_like(np.asarray(self.time, dtype=float)))

    @property
    def loaded(self) -> bool:
        """True when a lateral load is not zero somewhere."""
        return bool(np.any(self.F != 0.0) or np.any(self.f != 0.0))

    def __getitem__(self, s: slice) -> Kinematics:
        return Kinematics(*(getattr(self, f)[s] for f in self.__dataclass_fields__))

    def length_jet(self) -> Jet:
        """``l(t)`` with ``v`` and ``a`` as a jet of shape ``(n_t, 1)``."""
        return Jet(self.l[:, None], self.v[:, None], self.a[:, None])


def kinematics(motion, excitation, time, loads=()) -> Kinematics:
    """Evaluate a motion profile, an excitation and prepared loads (all on one axis,
    :func:`hoistsim.model.loads.prepare_loads`) on ``time`` [s]."""
    st = motion(np.asarray(time, dtype=float))
    e, ed, edd = excitation.evaluate(st.time)
    F = f = None
    if loads:
        F = sum(load.force(st) for load in loads) + 0.0 * st.time
        f = sum(load.rope_load(st) for load in loads) + 0.0 * st.time
    return Kinematics(st.time, st.length, st.velocity, st.acceleration, st.jerk, e, ed, edd,
                      F, f)


@dataclass(frozen=True)
class Prescribed:
    """The prescribed motion, excitation and loads, to be evaluated at any times.

    A solver with its own time steps (an error-controlled integrator) asks for the
    kinematics at its stage times; ``breakpoints`` are the corners of the motion, of the
    excitation and of the loads [s], which its steps must not straddle.  ``loads`` are
    prepared loads of one axis (:func:`hoistsim.model.loads.prepare_loads`).
    """

    motion: object
    excitation: object
    loads: tuple = ()

    def __call__(self, time) -> Kinematics:
        return kinematics(self.motion, self.excitation, time, self.loads)

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """The corners of the motion, the excitation and the loads strictly inside
        ``(t0, t1)`` [s]."""
        b = list(getattr(self.motion, "breakpoints", tuple)())
        b += list(getattr(self.excitation, "breakpoints", tuple)())
        for load in self.loads:
            b += list(load.breakpoints())
        b = np.unique(np.asarray(b, dtype=float))
        return b[(b > t0) & (b < t1)]
