"""Stability of the free lateral vibration in both directions of travel (Section 3, Fig. 8).

Following the paper, the hoist is set swinging freely — ``e = 0`` and
``y(x,0) = A sin(πx/l(0))`` at rest — along the case's motion and along its reverse,
and the sign of dE/dt is read as a Lyapunov criterion: dE/dt < 0 throughout means
stable, dE/dt > 0 throughout unstable.  hoistsim uses the corrected energy rate
(:mod:`hoistsim.analysis.energy`) and reports how much work each of its terms does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..model.excitation import NoExcitation
from ..model.initial import InitialState
from ..model.motion import AT_REST
from ..solvers import option_keys
from .accuracy import ENERGY_FACTOR, judged
from .case import Case
from .energy import EnergyHistory
from .pair import alone
from .simulation import SimulationResult, simulate
from .variables import ENERGY_VARIABLES, dataset

__all__ = ["DirectionResult", "StabilityResult", "stability"]


@dataclass(frozen=True)
class DirectionResult:
    """One direction of travel.

    Attributes
    ----------
    direction : {"lowering", "hoisting", "stationary", "forward", "reversed"}
        By the net change of the length; "stationary" for a hoist that does not move (one
        run: its reverse is itself); "forward" and "reversed" for a motion that comes back
        to its starting length.
    fraction_energy_rate_negative : float
        Fraction of the time steps with dE/dt < 0 (corrected rate), over the moving part
        of the run (a run longer than its motion stands still after it).
    fraction_energy_rate_paper_negative : float
        The same with the printed Eq. (29).
    energy_start, energy_end, energy_max : float [J]
        ``energy_end`` and every other figure here are read up to ``accuracy.END_WINDOW`` s
        before the end of a descent to the guide anchors, as the self-check reads the run
        (the conveyance mode's energy grows like its frequency, without bound, there).
    work_top_flux, work_jerk, work_guide : float [J]
        Time integrals of the three terms of dE/dt (the jerk's includes the jumps of E
        at the corners of the profile, where the jerk is an impulse).
    verdict : {"stable", "unstable", "mixed", "neutral"}
        Read over the moving part of the run.  neutral: a hoist that does not move, or one
        whose energy is conserved within the energy balance's tolerance (``10 rtol max E``;
        |dE/dt| within it spread over the motion for 95 % of the samples); otherwise
        stable: dE/dt < 0 for at least 95 % of the motion; unstable: dE/dt ≥ 0 for at
        least 95 %; otherwise mixed (the energy is pumped in over part of the motion and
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
    def reliable(self) -> bool:
        """False when the run behind the verdict failed its self-check (see ``warnings``)."""
        return self.result.accuracy.reliable

    @property
    def warnings(self) -> tuple[str, ...]:
        return self.result.warnings

    @property
    def method(self) -> str:
        """The solver behind this direction's numbers (``method = "auto"`` may choose the
        modal solver for one direction and the direct one for the other)."""
        return self.result.settings["method"]

    @property
    def error_estimate(self) -> float:
        """The run's estimated relative error of Y, time integration and truncation (or
        discretisation) together (NaN: not estimated)."""
        a = self.result.accuracy
        parts = [e for e in (a.time_error, a.truncation_error) if e is not None]
        return float(sum(parts)) if parts else float("nan")

    @property
    def stated_verdict(self) -> str:
        """The verdict as it may be printed: marked when the numbers behind it are not
        within the requested accuracy."""
        return self.verdict if self.reliable else f"{self.verdict} (UNRELIABLE)"

    @property
    def driver(self) -> str:
        """The term of dE/dt that does the most work, and its sign."""
        works = {"head-sheave flux": self.work_top_flux, "jerk": self.work_jerk,
                 "guide stiffness": self.work_guide}
        name = max(works, key=lambda k: abs(works[k]))
        if abs(works[name]) <= 1e-9 * self.energy_max:
            return "none (no term does work)"
        return f"{name} ({'+' if works[name] > 0 else '-'}{abs(works[name]):.3g} J)"


@dataclass(frozen=True)
class StabilityResult:
    """Both directions of travel."""

    directions: tuple[DirectionResult, ...]
    amplitude: float

    #: the columns of the stability table (CSV), one row per direction
    COLUMNS = ("direction", "fraction_energy_rate_negative", "energy_start", "energy_end",
               "verdict", "energy_max", "work_top_flux", "work_jerk", "work_guide",
               "fraction_energy_rate_paper_negative", "reliable", "method", "error_estimate")
    #: what every stability table hoistsim has written begins with (columns are only ever
    #: appended): how an earlier result is recognised as one of ours, to be replaced
    FIRST_COLUMNS = COLUMNS[:11]

    def table(self) -> tuple[list[str], list[list]]:
        """``(header, rows)`` of the stability table; ``reliable`` is 1 or 0."""
        rows = [[getattr(d, c) if c != "reliable" else int(d.reliable) for c in self.COLUMNS]
                for d in self.directions]
        return list(self.COLUMNS), rows

    def to_xarray(self):
        """Energy series of both directions on a common ``time`` coordinate."""
        first = self.directions[0].history
        data = {name: np.stack([d.history.variables()[name] for d in self.directions])
                for name in ENERGY_VARIABLES}
        data["length"] = np.stack([d.result.kin.l for d in self.directions])
        data["accuracy_claimed"] = np.stack([
            judged(d.result.time, d.result.kin.l, d.result.case.hoist.L).astype(np.int8)
            for d in self.directions])
        two = {name: ("direction", "time") for name in data}
        ds = dataset(data, {"time": first.time},
                     {"initial_amplitude_m": self.amplitude,
                      "criterion": "Lyapunov: sign of dE/dt (corrected control-volume form)"},
                     dims=two)
        ds.coords["direction"] = [d.direction for d in self.directions]
        ds["length"].attrs["long_name"] = "hoisting rope length"
        return ds


def _sampled(motion):
    """``motion`` on 2001 times over its duration (a :class:`MotionState`)."""
    return motion(np.linspace(0.0, float(motion.duration), 2001))


def _direction(motion, reverse: bool) -> str:
    """By the net change of the length (beyond round-off of the travel)."""
    ls = _sampled(motion).length
    if abs(ls[-1] - ls[0]) > 1e-9 * max(1.0, float(np.ptp(ls))):
        return "lowering" if ls[-1] > ls[0] else "hoisting"
    return "reversed" if reverse else "forward" if np.ptp(ls) > 0.0 else "stationary"


def _judge(r, E, k: np.ndarray) -> tuple[str, np.ndarray]:
    """The verdict of one direction and the samples it reads: the moving part of the judged
    samples ``k`` (a run longer than its motion stands still after it, with dE/dt = 0).

    neutral: the hoist does not move, or over its motion |dE/dt| stays within the energy
    balance's tolerance ``10 rtol max E`` spread over the motion for 95 % of the samples
    and E changes by less than that tolerance; else by the sign of dE/dt (stable, unstable,
    mixed)."""
    v = np.abs(r.kin.v)
    sel = k & (v > AT_REST * v.max()) if v.max() > 0.0 else np.zeros_like(k)
    if not sel.any():
        return "neutral", k
    t, rate, energy = r.time[sel], E.energy_rate[sel], E.energy[sel]
    tol = ENERGY_FACTOR * r.case.solver.rtol * float(E.energy[k].max())
    span = max(float(t[-1] - t[0]), float(np.finfo(float).tiny))
    if (np.mean(np.abs(rate) <= tol / span) >= 0.95
            and abs(float(energy[-1] - energy[0])) <= tol):
        return "neutral", sel
    neg = float(np.mean(rate < 0))
    return ("stable" if neg >= 0.95 else "unstable" if neg <= 0.05 else "mixed"), sel


#: the shared settings :func:`stability` passes to :func:`hoistsim.simulate` (and every
#: solver's own options, :func:`hoistsim.solvers.option_keys`)
_SIMULATE_KEYS = frozenset({"modes", "dt", "integrator", "rtol"})


def stability(case: Case, *, amplitude: float = 0.01, method: str | None = None,
              progress: bool | None = None, **solver) -> StabilityResult:
    """Free vibration along the case's motion and its reverse (a stationary hoist: once),
    with the energy verdict.

    Parameters
    ----------
    case : Case
    amplitude : float
        Initial amplitude A of ``y(x,0) = A sin(πx/l(0))`` [m] (the paper: 0.01 m).
    method : {"auto", "modal", "direct"}, optional
        Overrides ``solver.method`` (default "auto": each direction chooses its solver).
    **solver
        Passed to :func:`hoistsim.simulate` (``modes``, ``dt``, ...).
    """
    takes = _SIMULATE_KEYS | set(option_keys())
    unknown = sorted(set(solver) - takes)
    if unknown:
        raise TypeError(f"stability() got an unexpected keyword argument {unknown[0]!r}; it "
                        "takes amplitude, method, progress and " + ", ".join(sorted(takes)))
    st = _sampled(case.motion)
    ends, v_max = st.velocity[[0, -1]], float(np.max(np.abs(st.velocity)))
    if np.any(np.abs(ends) > AT_REST * v_max):
        key = case.motion.shape_key  # the table's file, or the profile's keys
        raise ParameterError(
            f"`{key}`: stability starts the free vibration y = A sin(πx/l) from rest in both "
            f"directions, so the motion must start and end at rest; it starts at v = "
            f"{ends[0]:g} m/s and ends at v = {ends[1]:g} m/s; use a profile that does "
            "(\"trapezoidal\", \"s-curve\" or \"stationary\": a table's spline rarely has "
            "v = 0 at its ends)")
    out = []
    motions = [(case.motion, False)]
    if np.ptp(st.length) > 0.0:  # a stationary hoist's reverse is itself: one run
        motions.append((case.motion.reversed(), True))
    for motion, reverse in motions:
        # free vibration: no excitation and no lateral loads (their work is not the hoist's);
        # of a pair, the first conveyance (the partner's is its own run in the reverse)
        try:
            c = alone(case).replace(motion=motion, excitation=NoExcitation(), loads=(),
                                    initial=InitialState(kind="sine", amplitude=amplitude))
        except ParameterError as err:  # the argument of this function, by its name
            raise ParameterError(str(err).replace("`initial.amplitude`", "`amplitude`")
                                 ) from None
        r = simulate(c, method=method, progress=progress, **solver)
        E = r.energy
        if E is None:
            raise ParameterError(
                "`solver.formulation` = \"paper\": the printed Eq. (23) has no conveyance "
                "equation, so its field carries no consistent energy and no stability verdict; "
                "use the consistent formulation or the direct solver"
            )
        # judged like the run's self-check: a descent ends at the anchors, where the guide
        # spring (and with it the conveyance mode's energy, E ∝ ω) grows without bound
        k = judged(r.time, r.kin.l, c.hoist.L)
        t, verdict, sel = r.time[k], *_judge(r, E, k)
        neg = float(np.mean(E.energy_rate[sel] < 0))
        neg_paper = float(np.mean(E.energy_rate_paper[sel] < 0))
        out.append(DirectionResult(
            _direction(motion, reverse), neg, neg_paper, float(E.energy[0]), float(E.energy[k][-1]),
            float(E.energy[k].max()), float(np.trapezoid(E.top_flux[k], t)),
            float(np.trapezoid(E.jerk_term[k], t) + E.corner_jump[k].sum()),
            float(np.trapezoid(E.guide_term[k], t)),
            verdict, r, E,
        ))
    return StabilityResult(tuple(out), amplitude)
