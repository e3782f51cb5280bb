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

A pair (``[partner]``, docs/pair.md §4) adds the partner's envelope against the same wall
clearances and, for each pass, the least ``margin_between = clearance_between /
safety_factor − approach``, ``approach = y1·n − y2·n`` over the window in which the two
overlap in depth; :attr:`ClearanceResult.worst` is the least of the three checks.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..model.loads import axis_loads
from .case import Case
from .pair import between_axis, overlap, passes
from .simulation import SimulationResult, simulate

__all__ = ["ClearanceResult", "Worst", "PassCheck", "clearance", "depth_envelope",
           "direction_of", "CSV_HEADER", "PAIR_CSV_HEADER"]

#: the CSV columns of the check, a contract with users' scripts
CSV_HEADER = "depth,sway_x,sway_y,sway,clearance,margin"
#: the CSV columns of a pair's check: a row per metre for conveyance ``1`` and the
#: ``partner``, then one ``between`` row per pass (docs/pair.md §4)
PAIR_CSV_HEADER = ("conveyance,depth,sway_x,sway_y,sway,clearance,margin,time,approach,"
                   "margin_between,time_of_least")


@dataclass(frozen=True)
class Worst:
    """Where the margin is least: ``depth`` [m], ``time`` [s] within the run of
    ``direction``, on ``axis``, with ``margin`` [m]; ``check`` is which check it is, "1"
    (the conveyance against the walls), "partner" or "between" (a pair's gap)."""

    depth: float
    time: float
    direction: str
    axis: str
    margin: float
    check: str = "1"

    @property
    def what(self) -> str:
        """The check in words."""
        return {"1": "conveyance 1 to the wall", "partner": "the partner to the wall",
                "between": "conveyance to conveyance"}[self.check]


@dataclass(frozen=True)
class PassCheck:
    """The gap between a pair's conveyances over one pass (docs/pair.md §4).

    Attributes
    ----------
    time, depth : float
        The pass, ``l1 = l2 = depth`` [m] at ``time`` [s].
    direction : str
        What conveyance 1 does then ("lowering", "hoisting").
    start, end : float
        The overlap window ``|l1 − l2| < (h1 + h2)/2`` [s].
    approach : float
        The largest ``y1·n − y2·n`` over the window [m] (> 0: closer than at rest).
    time_of_least : float
        When [s].
    margin : float
        ``clearance_between / safety_factor − approach`` [m].
    """

    time: float
    depth: float
    direction: str
    start: float
    end: float
    approach: float
    time_of_least: float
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
    partner : ClearanceResult or None
        Of a pair: the partner's envelope against the same wall clearances.
    between : tuple of PassCheck
        Of a pair: the gap at each pass (docs/pair.md §4).
    clearance_between : float or None
        ``shaft.clearance_between`` [m].
    time_of_worst : (n_d,) ndarray or None
        [s] when the worse axis's largest sway at each depth happens.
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
    partner: ClearanceResult | None = None
    between: tuple[PassCheck, ...] = ()
    clearance_between: float | None = None
    time_of_worst: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("depth", "sway_x", "sway_y", "sway", "clearance", "margin",
                     "clearance_x", "clearance_y"):
            getattr(self, name).setflags(write=False)

    @property
    def passed(self) -> bool:
        """True when every margin is >= 0 (of a pair: both walls and every pass)."""
        return (bool(np.all(self.margin >= 0.0))
                and (self.partner is None or self.partner.passed)
                and all(b.margin >= 0.0 for b in self.between))

    @property
    def worst_axis_between(self) -> str | None:
        """The axis of the line joining a pair's conveyances (None: one conveyance)."""
        if self.partner is None:
            return None
        return between_axis(self.results[0].case)

    @property
    def max_sway(self) -> float:
        """The largest resultant sway [m] (of either conveyance of a pair)."""
        own = float(np.max(self.sway)) if self.sway.size else 0.0
        return own if self.partner is None else max(own, self.partner.max_sway)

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
            if r.partner is not None and not r.partner.accuracy.estimated:
                return ("the partner's sway error is not estimated on so small a model, see "
                        "the warnings")
            if r.partner is not None and any(
                    e is not None and e > r.partner.accuracy.rtol
                    for e in (r.partner.accuracy.time_error,
                              r.partner.accuracy.truncation_error)):
                return ("the partner's estimated sway error exceeds solver.rtol, see the "
                        "warnings")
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
        which = "" if self.partner is None else f", {w.what}"
        text = (f"{head}: least margin {1e3 * w.margin:.4g} mm{which} on axis {w.axis} at "
                f"depth {w.depth:g} m, t = {w.time:.2f} s while {w.direction}")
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
        """The CSV columns ``depth,sway_x,sway_y,sway,clearance,margin`` [m] (of a pair:
        conveyance 1's)."""
        return {n: getattr(self, n) for n in CSV_HEADER.split(",")}

    def table(self) -> tuple[list[str], list[list]]:
        """``(header, rows)`` of the CSV: :data:`CSV_HEADER` of one conveyance, or
        :data:`PAIR_CSV_HEADER` of a pair (a ``conveyance`` column ``1``, ``partner``,
        ``between``; empty cells where a column does not apply), all in m and s."""
        if self.partner is None and not self.between:
            cols = self.columns()
            return list(cols), [[float(c[k]) for c in cols.values()]
                                for k in range(self.depth.size)]
        rows = []
        for name, part in (("1", self), ("partner", self.partner)):
            if part is None or not np.isfinite(part.margin).any():
                continue  # a shaft without wall clearances: no wall rows
            for k in range(part.depth.size):
                rows.append([name, *(float(getattr(part, n)[k]) for n in
                                     ("depth", "sway_x", "sway_y", "sway", "clearance",
                                      "margin")), float(part.time_of_worst[k]), "", "", ""])
        for b in self.between:
            rows.append(["between", b.depth, "", "", "", self.clearance_between, b.margin,
                         b.time, b.approach, b.margin, b.time_of_least])
        return PAIR_CSV_HEADER.split(","), rows

    def to_dataset(self):
        """An ``xarray.Dataset`` on the ``depth`` coordinate, every variable in metres; of a
        pair, the wall variables on ``(conveyance, depth)`` (NaN at a depth a conveyance
        does not reach) and the gap of each pass on a ``pass`` dimension."""
        import xarray as xr

        long = {"sway_x": "largest sway of the conveyance on axis x at this depth",
                "sway_y": "largest sway of the conveyance on axis y at this depth",
                "sway": "largest resultant sway sqrt(x^2 + y^2) at this depth",
                "clearance": "clearance on the worse axis",
                "margin": "clearance/safety_factor - sway on the worse axis",
                "clearance_x": "clearance on axis x", "clearance_y": "clearance on axis y"}
        w = self.worst
        attrs = {"safety_factor": self.safety_factor, "passed": int(self.passed),
                 "reliable": int(self.reliable), "sway_error": self.sway_error,
                 "sway_error_units": "m", "directions": ", ".join(self.directions),
                 "worst_depth": w.depth, "worst_time": w.time, "worst_direction": w.direction,
                 "worst_axis": w.axis, "worst_margin": w.margin, "verdict": self.verdict,
                 "warnings": " | ".join(self.warnings),
                 "checked_depths": self.covered or "every depth of the motion"}
        depth_attrs = {"units": "m", "long_name": "depth of the conveyance below the head "
                       "sheave, l"}
        if self.partner is None:
            data = {n: ("depth", np.asarray(getattr(self, n)), {"units": "m", "long_name": t})
                    for n, t in long.items()}
            coords = {"depth": ("depth", np.asarray(self.depth), depth_attrs)}
            return xr.Dataset(data, coords=coords, attrs=attrs)
        depth = np.union1d(self.depth, self.partner.depth)
        data = {}
        for n, t in long.items():
            rows = np.full((2, depth.size), np.nan)
            for k, part in enumerate((self, self.partner)):
                rows[k, np.searchsorted(depth, part.depth)] = getattr(part, n)
            data[n] = (("conveyance", "depth"), rows, {"units": "m", "long_name": t})
        between = {"pass_time": ("s", "time of the pass, l1 = l2"),
                   "pass_depth": ("m", "depth of the pass"),
                   "approach": ("m", "largest y1.n - y2.n over the overlap window"),
                   "time_of_least": ("s", "time of the largest approach"),
                   "margin_between": ("m", "clearance_between/safety_factor - approach")}
        values = {"pass_time": "time", "pass_depth": "depth", "approach": "approach",
                  "time_of_least": "time_of_least", "margin_between": "margin"}
        for n, (unit, text) in between.items():
            data[n] = ("pass", np.array([getattr(b, values[n]) for b in self.between],
                                        dtype=float), {"units": unit, "long_name": text})
        attrs.update({"worst_check": w.check, "clearance_between": (
            np.nan if self.clearance_between is None else self.clearance_between)})
        coords = {"depth": ("depth", depth, depth_attrs),
                  "conveyance": ("conveyance", np.array(["1", "partner"]),
                                 {"long_name": "conveyance: 1 the case's, partner the second"})}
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
    """Check the conveyance's clearances along the case's motion (docs/loads.md §14); of a
    pair, both conveyances' and the gap between them at each pass (docs/pair.md §4).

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
    if case.partner is not None:
        travel = np.concatenate([travel, case.partner.travel_sum - travel])
    for axis in shaft.axes:  # a table that misses part of the travel: refused before running
        shaft.clearance(axis, np.array([travel.min(), travel.max()]))
    cases = [case] + [case.replace(motion=m) for m in motions[1:]]
    runs = [first if first is not None else simulate(case, progress=progress)]
    if len(motions) > 1 and direction_of(runs[0]) != "stationary":
        runs.append(simulate(cases[1], progress=progress))
    result = _walls(case, runs, [r.kin.l for r in runs])
    if case.partner is None:
        return result
    partner = _walls(case, [r.partner for r in runs], [r.partner.kin.l for r in runs],
                     " (partner)")
    between = tuple(b for c, r in zip(cases, runs, strict=False) for b in _between(c, r))
    notes = result.warnings + tuple(w for w in partner.warnings if w not in result.warnings)
    if shaft.clearance_between is None:
        notes += ("the gap between the conveyances is not checked: [shaft] gives no "
                  "`shaft.clearance_between` [m]",)
    elif not between:
        notes += ("the conveyances never pass within the runs, so their gap is not checked",)
    candidates = [result.worst, dataclasses.replace(partner.worst, check="partner")]
    if not np.isfinite(result.worst.margin):  # no wall clearances: the gap alone
        candidates = []
    axis = between_axis(case)
    candidates += [Worst(b.depth, b.time_of_least, b.direction, axis, b.margin, "between")
                   for b in between]
    worst = min(candidates, key=lambda w: w.margin) if candidates else result.worst
    return dataclasses.replace(
        result, worst=worst, partner=partner, between=between,
        clearance_between=shaft.clearance_between, warnings=notes,
        sway_error=max(result.sway_error, partner.sway_error))


def _walls(case: Case, runs, lengths, who: str = "") -> ClearanceResult:
    """The envelope of ``runs`` (one conveyance's, at rope lengths ``lengths``) per metre
    against the shaft's wall clearances."""
    shaft = case.shaft
    lo = min(float(np.min(l)) for l in lengths)
    hi = max(float(np.max(l)) for l in lengths)
    depth = np.arange(np.floor(lo + 0.5), np.floor(hi + 0.5) + 1.0)
    per_axis = {a: np.zeros((len(runs), depth.size)) for a in ("x", "y", "r")}
    samples = {a: np.zeros((len(runs), depth.size), dtype=int) for a in ("x", "y")}
    for k, (r, l) in enumerate(zip(runs, lengths, strict=True)):
        yx = np.abs(r.mass_displacement)
        yy = (np.zeros_like(yx) if r.mass_displacement_y is None
              else np.abs(r.mass_displacement_y))
        per_axis["x"][k], samples["x"][k] = depth_envelope(depth, l, yx)
        per_axis["y"][k], samples["y"][k] = depth_envelope(depth, l, yy)
        per_axis["r"][k], _ = depth_envelope(depth, l, np.hypot(yx, yy))
    reached = np.any(samples["x"] >= 0, axis=0)  # a metre no run passes is not reported
    depth = depth[reached]
    per_axis = {a: v[:, reached] for a, v in per_axis.items()}
    samples = {a: v[:, reached] for a, v in samples.items()}
    sway = {a: v.max(axis=0) for a, v in per_axis.items()}
    sf = shaft.safety_factor
    top, bottom = np.maximum(depth - 0.5, lo), np.minimum(depth + 0.5, hi)
    cl = {a: (shaft.least_clearance(a, top, bottom) if a in shaft.axes
              else np.full(depth.size, np.nan)) for a in ("x", "y")}
    axes = shaft.axes or ("x",)
    if shaft.axes:
        stack = np.stack([cl[a] / sf - sway[a] for a in axes])
    else:  # only the gap between a pair is checked: no wall margin
        stack = np.full((1, depth.size), np.inf)
    worse = np.argmin(stack, axis=0)
    margin = stack[worse, np.arange(depth.size)]
    clear = np.stack([cl[a] for a in axes])[worse, np.arange(depth.size)]
    row = int(np.argmin(margin))
    axis = axes[worse[row]]
    run = int(np.argmax(per_axis[axis][:, row]))
    at = max(samples[axis][run, row], 0)
    worst = Worst(float(depth[row]), float(runs[run].time[at]), _moving(runs[run].kin.v[at]),
                  axis, float(margin[row]))
    worse_axes = [axes[w] for w in worse]
    best_run = np.array([int(np.argmax(per_axis[a][:, j])) for j, a in enumerate(worse_axes)],
                        dtype=int)
    at_all = np.array([max(samples[a][best_run[j], j], 0) for j, a in enumerate(worse_axes)],
                      dtype=int)
    when = np.array([float(runs[best_run[j]].time[at_all[j]]) for j in range(depth.size)])
    notes = tuple(f"{direction_of(r)}{who}: {w}" for r in runs for w in r.accuracy.warnings)
    covered = _covered(case, depth)
    if covered is not None:
        notes += (f"`solver.t_end` = {case.t_end:g} s ends each run before its motion "
                  f"({case.motion.duration:.6g} s): only depths {covered} are checked; "
                  "remove `solver.t_end` to check every depth the conveyance travels",)
    if not who:
        notes += _unloaded(case, sway)
    return ClearanceResult(
        depth, sway["x"], sway["y"], sway["r"], clear, margin, cl["x"], cl["y"], sf, worst,
        tuple(runs), tuple(direction_of(r) for r in runs), _sway_error(runs), notes, covered,
        time_of_worst=when)


def _between(case: Case, run: SimulationResult) -> list[PassCheck]:
    """The gap of each pass of ``run`` (a pair's), over the window the two overlap."""
    cb = case.shaft.clearance_between
    if cb is None:
        return []
    axis = between_axis(case)
    time = run.time

    def along(r):
        if axis == "x":
            return np.asarray(r.mass_displacement)
        return (np.zeros(time.size) if r.mass_displacement_y is None
                else np.asarray(r.mass_displacement_y))

    approach = along(run) - along(run.partner)  # y1·n − y2·n, n from 1 towards the partner
    inside = overlap(case, run.kin.l)
    out = []
    for ps in passes(case):
        if ps.time > time[-1]:
            continue
        k = int(np.argmin(np.abs(time - ps.time)))
        a = b = k
        while a > 0 and inside[a - 1]:
            a -= 1
        while b < time.size - 1 and inside[b + 1]:
            b += 1
        j = a + int(np.argmax(approach[a:b + 1]))
        out.append(PassCheck(time=ps.time, depth=ps.depth, direction=_moving(ps.velocity),
                             start=float(time[a]), end=float(time[b]),
                             approach=float(approach[j]), time_of_least=float(time[j]),
                             margin=float(cb / case.shaft.safety_factor - approach[j])))
    return out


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
        if r.partner is not None:
            worst = max(worst, _sway_error([r.partner]))
        a = r.accuracy
        rel = (a.time_error or 0.0) + (a.truncation_error or 0.0)
        scale = float(np.max(np.abs(r.mass_displacement)))
        if r.mass_displacement_y is not None:
            scale = max(scale, float(np.max(np.abs(r.mass_displacement_y))))
        worst = max(worst, rel * scale)
    return worst
