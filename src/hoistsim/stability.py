"""Stability of the free lateral vibration in both directions of travel (Section 3, Fig. 8).

Following the paper, the hoist is set swinging freely — ``e = 0`` and
``y(x,0) = A sin(πx/l(0))`` at rest — along the case's motion and along its reverse,
and the sign of dE/dt is read as a Lyapunov criterion: dE/dt < 0 throughout means
stable, dE/dt > 0 throughout unstable.  hoistsim uses the corrected energy rate
(:mod:`hoistsim.energy`) and reports how much work each of its terms does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .case import Case, InitialState
from .energy import EnergyHistory, energy
from .excitation import NoExcitation
from .response import SimulationResult, simulate

__all__ = ["DirectionResult", "StabilityResult", "stability"]


@dataclass(frozen=True)
class DirectionResult:
    """One direction of travel.

    Attributes
    ----------
    direction : {"lowering", "hoisting"}
    fraction_energy_rate_negative : float
        Fraction of the time steps with dE/dt < 0 (corrected rate).
    fraction_energy_rate_paper_negative : float
        The same with the printed Eq. (29).
    energy_start, energy_end, energy_max : float [J]
    work_top_flux, work_jerk, work_guide : float [J]
        Time integrals of the three terms of dE/dt (the jerk's includes the jumps of E
        at the corners of the profile, where the jerk is an impulse).
    verdict : {"stable", "unstable", "mixed"}
        stable: dE/dt < 0 for at least 95 % of the run; unstable: dE/dt > 0 for at
        least 95 %; otherwise mixed (the energy is pumped in over part of the run and
        drained over another).
    result : SimulationResult
    history : EnergyHistory
    """

    direction: str
    fraction_energy_rate_negative: float
    fraction_energy_rate_paper_negative: float
    energy_start: float
    energy_end: float
    energy_max: float
    work_top_flux: float
    work_jerk: float
    work_guide: float
    verdict: str
    result: SimulationResult
    history: EnergyHistory

    @property
    def driver(self) -> str:
        """The term of dE/dt that does the most work, and its sign."""
        works = {"head-sheave flux": self.work_top_flux, "jerk": self.work_jerk,
                 "guide stiffness": self.work_guide}
        name = max(works, key=lambda k: abs(works[k]))
        return f"{name} ({'+' if works[name] > 0 else '-'}{abs(works[name]):.3g} J)"


@dataclass(frozen=True)
class StabilityResult:
    """Both directions of travel."""

    directions: tuple[DirectionResult, ...]
    amplitude: float

    def to_xarray(self):
        """Energy series of both directions on a common ``time`` coordinate."""
        import xarray as xr

        first = self.directions[0].history
        data = {}
        for name, (_, units, long_name) in first.variables().items():
            stacked = np.stack([d.history.variables()[name][0] for d in self.directions])
            data[name] = (("direction", "time"), stacked,
                          {"units": units, "long_name": long_name})
        data["length"] = (("direction", "time"),
                          np.stack([d.result.kin.l for d in self.directions]),
                          {"units": "m", "long_name": "hoisting rope length"})
        return xr.Dataset(
            data,
            coords={"direction": [d.direction for d in self.directions],
                    "time": ("time", first.time, {"units": "s", "long_name": "time"})},
            attrs={"initial_amplitude_m": self.amplitude,
                   "criterion": "Lyapunov: sign of dE/dt (corrected control-volume form)"},
        )


def _direction(case: Case) -> str:
    st = case.motion(np.array([0.0, case.motion.duration]))
    return "lowering" if st.length[-1] > st.length[0] else "hoisting"


def stability(case: Case, *, amplitude: float = 0.01, method: str | None = None,
              progress: bool | None = None, **solver) -> StabilityResult:
    """Free vibration along the case's motion and its reverse, with the energy verdict.

    Parameters
    ----------
    case : Case
    amplitude : float
        Initial amplitude A of ``y(x,0) = A sin(πx/l(0))`` [m] (the paper: 0.01 m).
    method : {"modal", "direct"}, optional
    **solver
        Passed to :func:`hoistsim.simulate` (``modes``, ``dt``, ...).
    """
    out = []
    for motion in (case.motion, case.motion.reversed()):
        c = replace(case, motion=motion, excitation=NoExcitation(),
                    initial=InitialState("sine", amplitude))
        r = simulate(c, method=method, progress=progress, **solver)
        E = energy(r)
        t = r.time
        neg = float(np.mean(E.energy_rate < 0))
        neg_paper = float(np.mean(E.energy_rate_paper < 0))
        verdict = "stable" if neg >= 0.95 else "unstable" if neg <= 0.05 else "mixed"
        out.append(DirectionResult(
            _direction(c), neg, neg_paper, float(E.energy[0]), float(E.energy[-1]),
            float(E.energy.max()), float(np.trapezoid(E.top_flux, t)),
            float(np.trapezoid(E.jerk_term, t) + E.corner_jump.sum()),
            float(np.trapezoid(E.guide_term, t)),
            verdict, r, E,
        ))
    return StabilityResult(tuple(out), amplitude)
