"""How good an answer is: the self-check every run carries.

A run is judged by three independent measures, all relative:

``time_error``
    the integrator's estimate of the global error of the conveyance's displacement,
    ``max|ΔY| / max(max|Y|, atol/rtol)`` (an error within what counts as zero, ``atol``, is
    within ``rtol`` even where the conveyance hardly moves; Newmark-β: Richardson from the
    same run on every other step; ``auto``: the same run on the bisected steps);
``truncation_error``
    the same for the truncation of the modal basis (the run on 2/3 of the modes);
``energy_error``
    the same two estimates carried to the energy, ``max|ΔE| / max E``: E of the coarser
    run (time) and of the smaller basis (truncation, with its rate), against the answer's;
``energy_balance``
    ``max |E(t) − E(0) − ∫ dE/dt − corner jumps| / max E`` — the energy balance of the
    PDE, which a resolved solution closes and an unresolved or unstable one does not, an
    independent check of the solution (it is no estimate of ``energy_error``: on a short
    rope the output grid's quadrature of dE/dt dominates it).

Both exclude the last :data:`END_WINDOW` seconds of a run that ends with the conveyance
at the guide anchors (l = L), where the guide spring grows without bound and holds the
conveyance to a fraction of a millimetre.  The energy balance, evaluated on the output
grid, is also left out where that grid cannot resolve the conveyance's own oscillation
(``2 ω_c Δt > 1``, ``ω_c = sqrt(2 ke/(m1 + me))``): there the energy exchanges at 2 ω_c
and a quadrature on the samples is no measure of the solution.  Each is compared with
the requested tolerance (``solver.rtol`` for Y, :data:`ENERGY_WARN` times it for the
estimated energy error; the balance warns where what the output grid's quadrature cannot
explain of it exceeds :data:`ENERGY_FACTOR` times it); an answer over it carries a
warning that names the setting to change, and an integration wrong by
more than the answer's own size (a blow-up) is an error; a truncation error of any size is a
warning (it is the model's size, which ``solver.modes`` answers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from ..model.sway import sway_amplitude
from ..solvers.base import Trajectory
from ..solvers.settings import MIN_RTOL
from ..solvers.stepping import zero_level
from .energy import energy_history

__all__ = ["Accuracy", "assess", "axis_answer", "merge_accuracy", "relative_error", "sway_floor",
           "END_WINDOW", "ENERGY_FACTOR", "ENERGY_WARN"]

#: seconds before the end of a descent to the anchors that the self-check leaves out [s]
END_WINDOW = 0.1
#: the energy balance (beyond its quadrature's error) is judged against this multiple of
#: ``solver.rtol``
ENERGY_FACTOR = 10.0
#: the estimated energy error warns beyond this multiple of ``solver.rtol``.  The estimate
#: is conservative: its time part is the coarser run's error, whose dense output between
#: steps is 30-100 times worse in the rate (so in E) than the answer's (study family,
#: docs/verification.md §9: claims 14-110 times the true error where that part leads);
#: at 10 x rtol it raises no alarm where the true error is within rtol while a claim is
#: at most 10 times the truth, and misses none beyond 10 rtol while it is at least the truth
ENERGY_WARN = 10.0
#: an estimated error beyond this (relative) is a blow-up, not an answer
BLOW_UP = 1.0


@dataclass(frozen=True)
class Accuracy:
    """The self-check of one run.

    Attributes
    ----------
    rtol : float
        The requested relative accuracy of Y.
    time_error : float or None
        Estimated ``max|ΔY| / max|Y|`` of the time integration (None: not estimated).
    truncation_error : float or None
        Estimated ``max|ΔY| / max|Y|`` of the truncation in modes (None: not estimated).
    energy_balance : float or None
        ``max |residual| / max E`` of the energy balance (None: no energy).
    warnings : tuple of str
        One sentence per measure over its tolerance, naming the setting to change.
    energy_quadrature : float or None
        The part of ``energy_balance`` the output grid's quadrature of dE/dt can explain
        (:attr:`EnergyHistory.quadrature_error`).
    estimated : bool
        False when the model is too small for the error of its size to be estimated (fewer
        than 3 modes, one element): ``truncation_error`` is then None and the answer is
        not reliable.
    energy_error : float or None
        Estimated ``max|ΔE| / max E`` from the time integration and the truncation (None:
        no energy, or no estimate).
    scale : float or None
        [m] What the sway's errors are relative to: ``max(max|Y|, atol/rtol)`` over the
        judged samples (NetCDF attribute ``error_scale``), so that ``time_error × scale``
        is an error in metres.
    """

    rtol: float
    time_error: float | None
    truncation_error: float | None
    energy_balance: float | None
    warnings: tuple[str, ...] = ()
    energy_quadrature: float | None = None
    estimated: bool = True
    energy_error: float | None = None
    scale: float | None = None

    @property
    def reliable(self) -> bool:
        """True when every measure is within its tolerance."""
        return not self.warnings

    def attributes(self) -> dict:
        """NetCDF attributes (NaN where a measure is not available)."""
        return {"rtol": self.rtol,
                "error_estimate": np.nan if self.time_error is None else self.time_error,
                "truncation_error": (np.nan if self.truncation_error is None
                                     else self.truncation_error),
                "energy_error": np.nan if self.energy_error is None else self.energy_error,
                "error_scale": np.nan if self.scale is None else self.scale,
                "energy_balance_error": (np.nan if self.energy_balance is None
                                         else self.energy_balance),
                "energy_balance_quadrature_error": (np.nan if self.energy_quadrature is None
                                                    else self.energy_quadrature),
                "reliable": int(self.reliable),
                "warnings": " | ".join(self.warnings)}


def judged(time: np.ndarray, length: np.ndarray, L: float) -> np.ndarray:
    """The samples the self-check reads: all but the last :data:`END_WINDOW` seconds of a
    run that ends at the guide anchors."""
    keep = np.ones(time.size, dtype=bool)
    if abs(length[-1] - L) <= 1e-9 * L:
        keep &= time <= time[-1] - END_WINDOW
    keep[0] = True
    return keep


def resolved(time: np.ndarray, length: np.ndarray, hoist) -> np.ndarray:
    """The samples whose spacing resolves the conveyance's own frequency (``2 ω_c Δt <= 1``)."""
    dt = np.gradient(time)
    omega_c = 1.0 / np.sqrt(hoist.pin_compliance(length) * hoist.end_mass)
    return 2.0 * omega_c * dt <= 1.0


def relative_error(time, length, hoist, Y, error, floor: float = 0.0) -> float:
    """``max|error| / max(max|Y|, floor)`` over the judged samples (:func:`judged`).

    ``floor`` [m] is :func:`sway_floor`: an error within what counts as zero is within
    ``rtol`` even where the conveyance hardly moves (held at the guide anchors)."""
    keep = judged(time, length, hoist.L)
    scale = max(float(np.max(np.abs(Y[keep]))), floor) or 1.0
    return float(np.max(np.abs(error[keep]))) / scale


def sway_floor(settings, hoist, kin, initial) -> float:
    """The least scale [m] errors of Y are judged against: what counts as zero in the sway
    (``solver.atol``, by default rtol/10 of the excitation, initial or load amplitude)
    divided by ``rtol``, so that an error of ``atol`` is an error of ``rtol``."""
    return zero_level(settings, sway_amplitude(hoist, kin, initial)) / settings.rtol


def largest_truncation(hoist, axes) -> float | None:
    """The largest :func:`relative_error` of the truncation (or discretisation) estimates of
    a run's axes, each ``(kin, model, trajectory)`` or None; inf where one is not finite,
    None when a trajectory carries no estimate."""
    worst = None
    for kin, model, traj in (a for a in axes if a is not None):
        if traj.truncation is None:
            return None
        floor = sway_floor(model.settings, hoist, kin, model.initial)
        e = relative_error(kin.time, kin.l, hoist, model.mass_displacement(traj),
                           traj.truncation, floor)
        e = e if np.isfinite(e) else np.inf  # no number to trust
        worst = e if worst is None else max(worst, e)
    return worst


def assess(time, length, hoist, Y, Y_error, Y_truncation, energy, settings,
           modes_note: str = "", refine: str | None = None,
           kind: str = "truncation", floor: float = 0.0,
           unestimated: str | None = None,
           energy_parts: tuple[float, float] | None = None) -> Accuracy:
    """The self-check of a run (arrays ``(n_t,)``); raises SolverError on a blow-up.

    Parameters
    ----------
    time, length : [s], [m]; hoist : Hoist
    Y, Y_error, Y_truncation : [m] the conveyance's displacement and the estimated errors
        of it from the time integration and the truncation (or None)
    energy : EnergyHistory or None
    settings : SolverSettings
    modes_note : str
        What ``modes = "auto"`` did, for the truncation warning (empty: an explicit size).
    refine : str, optional
        What to change when the truncation estimate is over ``rtol`` (default: the modes,
        or the direct solver).
    kind : str
        What that estimate is: "truncation" (in modes) or "discretisation" (in elements).
    floor : float
        [m] The least scale of Y the errors are relative to (:func:`sway_floor`).
    unestimated : str, optional
        Why the model's size has no estimate (too few modes or elements to compare with a
        smaller run): a warning naming the setting, and the answer is not reliable.
    energy_parts : (float, float), optional
        The estimated relative error of the energy from the time integration and from the
        truncation (:func:`energy_error`); their sum is ``energy_error``.
    """
    time_error, truncation = (None if e is None else
                              relative_error(time, length, hoist, Y, e, floor)
                              for e in (Y_error, Y_truncation))
    keep = judged(time, length, hoist.L) & resolved(time, length, hoist)
    balance = quad = None
    if energy is not None and keep.any():  # none resolved: a conveyance pinned all along
        res = np.abs(energy.balance_residual[keep])
        q = energy.quadrature_error[keep]
        balance, quad = float(np.max(res)), float(np.max(q))
    rtol = settings.rtol
    ymax = float(np.max(np.abs(Y[judged(time, length, hoist.L)])))
    of = ("its largest value" if ymax >= floor else
          f"atol/rtol = {floor:.3g} m (what counts as zero, over rtol: more than its largest "
          f"value, {ymax:.3g} m)")
    stable_beta = 0.25 * (settings.gamma + 0.5) ** 2  # unconditional stability from here
    step = (f"reduce `solver.dt` (now {settings.dt:g} s) or use integrator = \"auto\""
            + ("" if settings.beta >= stable_beta - 1e-12 else
               f", or raise `solver.beta` (now {settings.beta:g}) to at least "
               f"{stable_beta:g}, where Newmark is unconditionally stable")
            if settings.integrator == "newmark" else
            f"lower `solver.rtol` (now {rtol:g})" if rtol >= 10.0 * MIN_RTOL else
            f"`solver.rtol` = {rtol:g} is near the floor of round-off (it may not go below "
            f"{MIN_RTOL:g}), so this is the accuracy the run can reach: raise `solver.rtol`")
    refine = refine or (f"raise `solver.modes` (now {modes_note or settings.modes}) or "
                        "use method = \"direct\"")
    what = []
    if time_error is not None and time_error > rtol:
        what.append(f"the estimated time-integration error of the conveyance's sway is "
                    f"{time_error:.3g} of {of}, over `solver.rtol` = {rtol:g}"
                    f"{_span(time, length, hoist, Y, Y_error, floor, rtol)}; {step}")
    if unestimated is not None:
        what.append(unestimated)
    if truncation is not None and truncation > rtol:
        what.append(f"the estimated {kind} error of the conveyance's sway is "
                    f"{truncation:.3g} of {of}, over `solver.rtol` = {rtol:g}"
                    f"{_span(time, length, hoist, Y, Y_truncation, floor, rtol)}; {refine}")
    what += _energy_warnings(energy_parts, balance, quad, rtol, kind, step, refine)
    if settings.atol is not None and ymax > 0.0 and settings.atol > rtol * ymax:
        what.append(f"`solver.atol` = {settings.atol:g} m is more than rtol times the largest "
                    f"sway ({rtol:g} x {ymax:.3g} m = {rtol * ymax:.3g} m): the integrator "
                    "accepted errors up to atol, so the sway is known only to "
                    f"{settings.atol / ymax:.3g} of itself; give atol <= {rtol * ymax:.3g} m, "
                    "or leave it out (default: rtol/10 of the amplitude)")
    # a blow-up is the integration's (or a non-finite answer): a truncation error, however
    # large, is a question of the model's size, which the warning answers
    worst = max([e for e in (time_error, balance) if e is not None], default=0.0)
    if not np.isfinite(worst) or worst > BLOW_UP or not np.isfinite(truncation or 0.0):
        raise SolverError("the run did not converge (a blow-up): "
                          + "; ".join(what or ["its result is not finite"])
                          + "; no result is given")
    return Accuracy(rtol, time_error, truncation, balance, tuple(what), quad,
                    unestimated is None, None if energy_parts is None else sum(energy_parts),
                    max(ymax, floor))


def _span(time, length, hoist, Y, error, floor: float, rtol: float) -> str:
    """Where an estimate is over rtol, in words: ``" from t = 61.3 to 73 s (l = 331 to
    395 m)"`` — the first and last judged samples whose error exceeds it."""
    keep = judged(time, length, hoist.L)
    scale = max(float(np.max(np.abs(Y[keep]))), floor) or 1.0
    over = np.flatnonzero(keep & ~(np.abs(error) <= rtol * scale))
    if over.size == 0:
        return ""
    a, b = over[0], over[-1]
    return (f" from t = {time[a]:.4g} to {time[b]:.4g} s (l = {length[a]:.4g} to "
            f"{length[b]:.4g} m)")


def _energy_warnings(parts, balance, quad, rtol, kind, step, refine) -> list[str]:
    """The warnings that guard the energy: its estimated error ``sum(parts)`` (time
    integration, ``kind``) over :data:`ENERGY_WARN` x rtol, naming the setting of the larger
    part; the balance beyond what the output grid's quadrature of dE/dt explains of it (a
    short rope's high modes, a pulse: no measure of the solution) over
    :data:`ENERGY_FACTOR` x rtol."""
    what = []
    if parts is not None and sum(parts) > ENERGY_WARN * rtol:
        what.append(f"the estimated error of the energy is {sum(parts):.3g} of its largest "
                    f"value ({parts[0]:.2g} from the time integration, {parts[1]:.2g} from "
                    f"the {kind}), over {ENERGY_WARN:g} x `solver.rtol` = "
                    f"{ENERGY_WARN * rtol:g}; " + (step if parts[0] >= parts[1] else refine))
    if balance is not None and balance - 3.0 * quad > ENERGY_FACTOR * rtol:
        what.append(f"the energy balance closes only to {balance:.3g} of the largest "
                    f"energy, over {ENERGY_FACTOR:g} x `solver.rtol` beyond what the output "
                    f"grid's quadrature of dE/dt explains (estimated {quad:.2g}); {step}")
    return what


def _unestimated(model, traj, name: str) -> str | None:
    """The warning of a model too small to estimate its own size's error: fewer than 3
    modes (the estimate compares with a run on 2/3 of them) or a single element; None when
    there is an estimate, or none is meant (the printed formulation)."""
    if traj.truncation is not None or model.description.get("formulation") == "paper":
        return None
    if name == "direct":
        e = model.description["elements"]
        return None if e >= 2 else (
            f"the discretisation error is not estimated on {e} element (the estimate needs "
            "a run on fewer); the answer may be far off; raise `solver.elements` (now "
            f"{e}) to 2 or more")
    n = model.settings.modes
    return None if n >= 3 else (
        f"the truncation error is not estimated on {n} mode{'s' if n > 1 else ''} (the "
        "estimate needs a run on 2/3 of them); the answer may be far off; raise "
        f"`solver.modes` (now {n}) to 3 or more")


def merge_accuracy(x: Accuracy, y: Accuracy) -> Accuracy:
    """The self-check of a run on two axes: the worse of each measure, every warning (those
    of axis y named so)."""
    def worse(a, b):
        known = [v for v in (a, b) if v is not None]
        return max(known) if known else None

    return Accuracy(x.rtol, worse(x.time_error, y.time_error),
                    worse(x.truncation_error, y.truncation_error),
                    worse(x.energy_balance, y.energy_balance),
                    x.warnings + tuple(f"on axis y, {w}" for w in y.warnings),
                    worse(x.energy_quadrature, y.energy_quadrature),
                    x.estimated and y.estimated, worse(x.energy_error, y.energy_error),
                    worse(x.scale, y.scale))


def axis_answer(case, settings, kin, model, traj, modes_note="", name="modal",
                 tried=()):
    """Y [m], its time-error estimate [m], the energy and the self-check of one axis
    ``(kin, model, traj)`` of a finished run (``tried``: the element counts of the direct
    runs ``method = "auto"`` tried before keeping the modal answer)."""
    coarse = _coarse(traj)
    many = getattr(model, "energy_terms_many", None)
    if coarse is not None and many is not None:  # the modes once for both (a third of a run)
        both = many([traj, coarse])
        terms, coarse_terms = both if both is not None else (None, None)
    else:
        terms, coarse_terms = model.energy_terms(traj), None
    breaks = _motion_breaks(case.motion)
    energy = energy_history(case.hoist, kin, terms, breaks) if terms is not None else None
    Y = model.mass_displacement(traj)
    Y_error = None
    if traj.error is not None:
        e = traj.error
        Y_error = np.abs(model.mass_displacement(Trajectory(e, e, e, traj.beta, traj.gamma)))
    refine = (f"raise `solver.elements` (now {model.description['elements']})"
              if name == "direct" else None)
    if name == "modal" and tried:  # the direct solver did no better
        refine = (f"raise `solver.modes` (now {modes_note or settings.modes}); the direct "
                  f"solver on {', '.join(map(str, tried))} elements did no better (see "
                  "solver_method_choice)")
    accuracy = assess(kin.time, kin.l, case.hoist, Y, Y_error, traj.truncation, energy,
                      settings, modes_note, refine,
                      "discretisation" if name == "direct" else "truncation",
                      sway_floor(settings, case.hoist, kin, model.initial),
                      _unestimated(model, traj, name),
                      energy_error(case.hoist, kin, model, traj, energy, coarse_terms))
    return Y, Y_error, energy, accuracy


def _coarse(traj: Trajectory) -> Trajectory | None:
    """The coarser run of the time estimate: the state less its estimated error (None
    without the estimate)."""
    if traj.error is None or traj.error_dot is None:
        return None
    return Trajectory(traj.state - traj.error, traj.state_dot - traj.error_dot,
                      traj.state_ddot, traj.beta, traj.gamma)


def _motion_breaks(motion) -> np.ndarray:
    """The corners of a motion [s] (where its acceleration or jerk jumps); none for a
    motion that declares none."""
    get = getattr(motion, "breakpoints", None)
    return np.asarray(get() if get is not None else (), dtype=float)


def energy_error(hoist, kin, model, traj, energy,
                 coarse_terms=None) -> tuple[float, float] | None:
    """The estimated ``max|ΔE| / max E`` of a run's energy [-] over the judged samples
    (:func:`judged`), ``(from the time integration, from the truncation)``: the energy of
    the coarser run of the time estimate (the state less its estimated error,
    ``Trajectory.error`` and ``error_dot``) and of the smaller basis of the truncation
    estimate (``Trajectory.truncation_terms``, divided by ``(n/m)^p − 1`` as the sway's
    is), each against the answer's; None without an energy or an estimate.
    ``coarse_terms``: the coarser run's energy terms if the caller has them already."""
    if energy is None or (traj.error_dot is None and traj.truncation_terms is None):
        return None
    E = energy.energy
    keep = judged(kin.time, kin.l, hoist.L)
    scale = float(np.max(np.abs(E[keep]))) or 1.0

    def part(delta) -> float:
        e = float(np.max(np.abs(delta[keep]))) / scale
        return e if np.isfinite(e) else np.inf

    in_time = in_size = 0.0
    E_coarse = None
    coarse = _coarse(traj)
    if coarse is not None:
        terms = coarse_terms if coarse_terms is not None else model.energy_terms(coarse)
        E_coarse = energy_history(hoist, kin, terms, energy.breaks).energy
        in_time = part(E - E_coarse)
    if traj.truncation_terms is not None and traj.truncation_sizes is not None:
        n, m = traj.truncation_sizes
        smaller = energy_history(hoist, kin, traj.truncation_terms, energy.breaks).energy
        ref = E_coarse if traj.truncation_of_coarse and E_coarse is not None else E
        in_size = part(traj.truncation_safety * (ref - smaller)
                       / ((n / m) ** traj.truncation_rate - 1.0))
    return in_time, in_size
