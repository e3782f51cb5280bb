"""The clearance check: does the conveyance keep its clearances at every depth?

The case's motion is run with all its lateral loads (and its reverse, when
``[shaft] both_directions``); the conveyance's sway on each axis is enveloped per metre of
depth and compared with the shaft's clearances (docs/loads.md §14):

``sway_x``, ``sway_y``
    the largest ``|Y|`` on that axis while the conveyance is within ½ m of the depth, in
    either direction of travel (each time step's sweep of depth counts for every metre it
    crosses, with the larger of its two ends);
``sway``
    the largest ``√(Y_x² + Y_y²)`` likewise;
``margin``
    ``clearance/safety_factor − sway`` on the worse axis, and ``clearance`` that axis's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..model.loads import axis_loads
from .case import Case
from .simulation import SimulationResult, simulate

__all__ = ["ClearanceResult", "Worst", "clearance", "depth_envelope", "direction_of",
           "CSV_HEADER"]

#: the CSV columns of the check, a contract with users' scripts
CSV_HEADER = "depth,sway_x,sway_y,sway,clearance,margin"


@dataclass(frozen=True)
class Worst:
    """Where the margin is least: ``depth`` [m], ``time`` [s] within the run of
    ``direction``, on ``axis``, with ``margin`` [m]."""

    depth: float
    time: float
    direction: str
    axis: str
    margin: float


@dataclass(frozen=True)
class ClearanceResult:
    """The clearance check of one case; arrays ``(n_d,)`` per metre of depth [m].

    Attributes
    ----------
    depth, sway_x, sway_y, sway, clearance, margin : ndarray [m]
        The CSV columns, for each whole metre the conveyance passes (``clearance`` is the
        least over that metre, and with ``margin`` that of the worse axis).
    clearance_x, clearance_y : ndarray [m]
        Each axis's clearance (NaN where the shaft gives none).
    safety_factor : float
    worst : Worst
        Its ``direction`` is what the conveyance was doing then: "lowering", "hoisting" or
        "standing".
    results : tuple of SimulationResult
        The runs, one per direction of travel.
    directions : tuple of str
        "lowering", "hoisting", "round trip" or "stationary" for each run.
    sway_error : float
        [m] the estimated error of the sways (time integration and truncation, from the
        runs' self-checks).
    warnings : tuple of str
        The runs' accuracy warnings, and a note for an axis that nothing moves or that
        ``[shaft]`` does not check, or for depths the runs leave out.
    covered : str or None
        The depths checked when ``solver.t_end`` ends the runs before their motion (the
        check is then partial, and its verdict says so); None when every depth is.
    """

    depth: np.ndarray
    sway_x: np.ndarray
    sway_y: np.ndarray
    sway: np.ndarray
    clearance: np.ndarray
    margin: np.ndarray
    clearance_x: np.ndarray
    clearance_y: np.ndarray
    safety_factor: float
    worst: Worst
    results: tuple
    directions: tuple[str, ...]
    sway_error: float
    warnings: tuple[str, ...]
    covered: str | None = None

    def __post_init__(self) -> None:
        for name in ("depth", "sway_x", "sway_y", "sway", "clearance", "margin",
                     "clearance_x", "clearance_y"):
            getattr(self, name).setflags(write=False)

    @property
    def passed(self) -> bool:
        """True when every margin is >= 0."""
        return bool(np.all(self.margin >= 0.0))

    @property
    def reliable(self) -> bool:
        """True when the sway the verdict rests on is within its tolerance in every run: the
        estimated time-integration and truncation errors of Y at most ``solver.rtol``, and
        estimated at all (not on fewer than 3 modes or one element).  (An energy balance
        over its tolerance is a warning, not the verdict's number.)"""
        return self._doubt() is None

    def _doubt(self) -> str | None:
        """Why the sway is not to be trusted, or None."""
        for r in self.results:
            a = r.accuracy
            if not a.estimated:
                return ("the sway's error is not estimated on so small a model, see the "
                        "warnings")
            if any(e is not None and e > a.rtol for e in (a.time_error, a.truncation_error)):
                return "the sway's estimated error exceeds solver.rtol, see the warnings"
        return None

    @property
    def verdict(self) -> str:
        """One line: kept or violated, where, and whether the numbers can be trusted."""
        w = self.worst
        head = "clearances kept" if self.passed else "CLEARANCE VIOLATED"
        text = (f"{head}: least margin {1e3 * w.margin:.4g} mm on axis {w.axis} at depth "
                f"{w.depth:g} m, t = {w.time:.2f} s while {w.direction}")
        notes = []
        doubt = self._doubt()
        if doubt is not None:
            notes.append(f"UNRELIABLE: {doubt}")
        if self.covered is not None:
            notes.append(f"PARTIAL: only depths {self.covered} checked, `solver.t_end` ends "
                         "the runs early")
        if abs(w.margin) <= self.sway_error:
            notes.append(f"within the sway's estimated error, {1e3 * self.sway_error:.2g} mm, "
                         "of zero")
        return text + (f" ({'; '.join(notes)})" if notes else "")

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns ``depth,sway_x,sway_y,sway,clearance,margin`` [m]."""
        return {n: getattr(self, n) for n in CSV_HEADER.split(",")}

    def to_dataset(self):
        """An ``xarray.Dataset`` on the ``depth`` coordinate, every variable in metres."""
        import xarray as xr

        long = {"sway_x": "largest sway of the conveyance on axis x at this depth",
                "sway_y": "largest sway of the conveyance on axis y at this depth",
                "sway": "largest resultant sway sqrt(x^2 + y^2) at this depth",
                "clearance": "clearance on the worse axis",
                "margin": "clearance/safety_factor - sway on the worse axis",
                "clearance_x": "clearance on axis x", "clearance_y": "clearance on axis y"}
        data = {n: ("depth", np.asarray(getattr(self, n)), {"units": "m", "long_name": t})
                for n, t in long.items()}
        w = self.worst
        attrs = {"safety_factor": self.safety_factor, "passed": int(self.passed),
                 "reliable": int(self.reliable), "sway_error": self.sway_error,
                 "sway_error_units": "m", "directions": ", ".join(self.directions),
                 "worst_depth": w.depth, "worst_time": w.time, "worst_direction": w.direction,
                 "worst_axis": w.axis, "worst_margin": w.margin, "verdict": self.verdict,
                 "warnings": " | ".join(self.warnings),
                 "checked_depths": self.covered or "every depth of the motion"}
        coords = {"depth": ("depth", np.asarray(self.depth),
                            {"units": "m", "long_name": "depth of the conveyance below the "
                             "head sheave, l"})}
        return xr.Dataset(data, coords=coords, attrs=attrs)


def direction_of(result: SimulationResult) -> str:
    """"lowering", "hoisting", "round trip" (out and back) or "stationary": a run's travel."""
    l = result.kin.l
    span = float(np.ptp(l))
    if span == 0.0:
        return "stationary"
    net = float(l[-1] - l[0])
    if abs(net) <= 1e-3 * span:  # back where it started (to a thousandth of the travel)
        return "round trip"
    return "lowering" if net > 0 else "hoisting"


def _moving(v: float) -> str:
    """What the conveyance does at an instant of velocity ``v`` [m/s]."""
    return "lowering" if v > 0 else "hoisting" if v < 0 else "standing"


def depth_envelope(depth_axis: np.ndarray, l: np.ndarray, values: np.ndarray):
    """The largest of ``values`` per metre of depth, with the sample that gives it.

    Parameters
    ----------
    depth_axis : (n_d,) [m]
        Whole-metre depths; row ``k`` covers ``[d_k − ½, d_k + ½)``.
    l : (n_t,) [m]
        The conveyance's depth at each sample.
    values : (n_t,)
        Non-negative values at the samples.

    Returns
    -------
    envelope : (n_d,)
        The largest value of a time step that crosses or touches the row (the larger of
        its two ends); 0 where no step does.
    sample : (n_d,) int
        The sample of that value (−1 where none).
    """
    d0 = float(depth_axis[0])
    lo_l, hi_l = np.minimum(l[:-1], l[1:]), np.maximum(l[:-1], l[1:])
    first = values[:-1] >= values[1:]
    seg_val = np.where(first, values[:-1], values[1:])
    seg_idx = np.arange(l.size - 1) + np.where(first, 0, 1)
    lo = np.clip(np.floor(lo_l - d0 + 0.5).astype(int), 0, depth_axis.size - 1)
    hi = np.clip(np.floor(hi_l - d0 + 0.5).astype(int), 0, depth_axis.size - 1)
    counts = hi - lo + 1
    rep = np.repeat(np.arange(lo.size), counts)
    offset = np.arange(rep.size) - np.repeat(np.cumsum(counts) - counts, counts)
    rows = lo[rep] + offset
    vals, idx = seg_val[rep], seg_idx[rep]
    order = np.lexsort((vals, rows))  # by row, then value: the last of each row is its max
    rows, vals, idx = rows[order], vals[order], idx[order]
    last = np.r_[rows[1:] != rows[:-1], True]
    envelope = np.zeros(depth_axis.size)
    sample = np.full(depth_axis.size, -1)
    envelope[rows[last]], sample[rows[last]] = vals[last], idx[last]
    return envelope, sample


def clearance(case: Case, progress: bool | None = None,
              first: SimulationResult | None = None) -> ClearanceResult:
    """Check the conveyance's clearances along the case's motion (docs/loads.md §14).

    Parameters
    ----------
    case : Case
        A case with a ``[shaft]`` table (and usually ``[[loads]]``).
    progress : bool or None
        Progress bars on stderr (None: only on a terminal).
    first : SimulationResult, optional
        ``simulate(case)`` if it has been run already (it is reused).
    """
    shaft = case.shaft
    if shaft is None:
        raise ParameterError("the case has no [shaft] table; add one with `shaft.clearance_x` "
                             "and/or `shaft.clearance_y` [m] to check clearances")
    motions = [case.motion] + ([case.motion.reversed()] if shaft.both_directions else [])
    t = np.linspace(0.0, case.t_end, 4001)
    travel = np.concatenate([m(t).length for m in motions])
    for axis in shaft.axes:  # a table that misses part of the travel: refused before running
        shaft.clearance(axis, np.array([travel.min(), travel.max()]))
    runs = [first if first is not None else simulate(case, progress=progress)]
    if len(motions) > 1 and direction_of(runs[0]) != "stationary":
        runs.append(simulate(case.replace(motion=motions[1]), progress=progress))
    lo = min(float(np.min(r.kin.l)) for r in runs)
    hi = max(float(np.max(r.kin.l)) for r in runs)
    depth = np.arange(np.floor(lo + 0.5), np.floor(hi + 0.5) + 1.0)
    per_axis = {a: np.zeros((len(runs), depth.size)) for a in ("x", "y", "r")}
    samples = {a: np.zeros((len(runs), depth.size), dtype=int) for a in ("x", "y")}
    for k, r in enumerate(runs):
        yx = np.abs(r.mass_displacement)
        yy = (np.zeros_like(yx) if r.mass_displacement_y is None
              else np.abs(r.mass_displacement_y))
        per_axis["x"][k], samples["x"][k] = depth_envelope(depth, r.kin.l, yx)
        per_axis["y"][k], samples["y"][k] = depth_envelope(depth, r.kin.l, yy)
        per_axis["r"][k], _ = depth_envelope(depth, r.kin.l, np.hypot(yx, yy))
    reached = np.any(samples["x"] >= 0, axis=0)  # a metre no run passes is not reported
    depth = depth[reached]
    per_axis = {a: v[:, reached] for a, v in per_axis.items()}
    samples = {a: v[:, reached] for a, v in samples.items()}
    sway = {a: v.max(axis=0) for a, v in per_axis.items()}
    sf = shaft.safety_factor
    top, bottom = np.maximum(depth - 0.5, lo), np.minimum(depth + 0.5, hi)
    cl = {a: (shaft.least_clearance(a, top, bottom) if a in shaft.axes
              else np.full(depth.size, np.nan)) for a in ("x", "y")}
    stack = np.stack([cl[a] / sf - sway[a] for a in shaft.axes])
    worse = np.argmin(stack, axis=0)
    margin = stack[worse, np.arange(depth.size)]
    clear = np.stack([cl[a] for a in shaft.axes])[worse, np.arange(depth.size)]
    row = int(np.argmin(margin))
    axis = shaft.axes[worse[row]]
    run = int(np.argmax(per_axis[axis][:, row]))
    at = max(samples[axis][run, row], 0)
    worst = Worst(float(depth[row]), float(runs[run].time[at]), _moving(runs[run].kin.v[at]),
                  axis, float(margin[row]))
    notes = tuple(f"{direction_of(r)}: {w}" for r in runs for w in r.warnings)
    covered = _covered(case, depth)
    if covered is not None:
        notes += (f"`solver.t_end` = {case.t_end:g} s ends each run before its motion "
                  f"({case.motion.duration:.6g} s): only depths {covered} are checked; "
                  "remove `solver.t_end` to check every depth the conveyance travels",)
    return ClearanceResult(
        depth, sway["x"], sway["y"], sway["r"], clear, margin, cl["x"], cl["y"], sf, worst,
        tuple(runs), tuple(direction_of(r) for r in runs), _sway_error(runs),
        notes + _unloaded(case, sway), covered)


def _covered(case: Case, depth: np.ndarray) -> str | None:
    """The checked depths as ranges ("20–29 m and 111–120 m") when ``solver.t_end`` cuts the
    runs short of their motion, else None."""
    if case.solver.t_end is None or case.t_end >= case.motion.duration * (1.0 - 1e-12):
        return None
    cut = np.flatnonzero(np.diff(depth) > 1.0) + 1
    spans = [(float(p[0]), float(p[-1])) for p in np.split(depth, cut) if p.size]
    return " and ".join(f"{a:g}-{b:g} m" for a, b in spans)


def _unloaded(case: Case, sway: dict) -> tuple[str, ...]:
    """Notes for an axis whose check means nothing (it never sways) or that is not checked."""
    out = []
    for a in ("x", "y"):
        checked = a in case.shaft.axes
        if checked and not np.any(sway[a] > 0):
            causes = ("its [[loads]] do not move it" if axis_loads(case.loads, a)
                      else "no [[loads]] on it")
            if a == "x" and case.excitation.absent:
                causes += " and no excitation"
            out.append(f"nothing moves the conveyance on axis {a} ({causes}): its check is "
                       "kept trivially")
        elif not checked and np.any(sway[a] > 0):
            out.append(f"the conveyance sways up to {1e3 * float(sway[a].max()):.3g} mm on "
                       f"axis {a}, which [shaft] does not check; add `shaft.clearance_{a}`")
    return tuple(out)


def _sway_error(runs) -> float:
    """[m] the runs' estimated errors of the sway: (time + truncation) × the sway's scale."""
    worst = 0.0
    for r in runs:
        a = r.accuracy
        rel = (a.time_error or 0.0) + (a.truncation_error or 0.0)
        scale = float(np.max(np.abs(r.mass_displacement)))
        if r.mass_displacement_y is not None:
            scale = max(scale, float(np.max(np.abs(r.mass_displacement_y))))
        worst = max(worst, rel * scale)
    return worst
