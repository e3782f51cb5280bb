"""A balanced pair of conveyances as two hoists (docs/pair.md §2): where and when they pass,
the passing pulse on each, and the two single-conveyance cases a run of the pair is.

Laterally the two conveyances are independent systems, coupled only through the loads
(docs/pair.md §2), so a pair is run as two single-conveyance cases on the same time grid:
conveyance 1 on the case's motion with the loads that act on it, the partner on the
mirrored motion ``l2 = S − l1`` with its own hoist and loads (each load evaluated with
that conveyance's own velocity: Coriolis reverses with the direction of travel).  A
``passing`` load becomes one half-sine :class:`~hoistsim.model.loads.Pulse` per pass on
each conveyance, of opposite signs along ``shaft.between_axis``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..model.excitation import NoExcitation
from ..model.initial import InitialState
from ..model.load_protocol import named
from ..model.loads import Passing, Pulse
from ..model.passages import passages

#: a :class:`~hoistsim.analysis.case.Case` (not imported: the case calls :func:`split` to
#: check itself, and the layers keep no import circle)
Case = Any

__all__ = ["Pass", "passes", "split", "between_axis", "overlap", "alone", "pair_spec",
           "CONVEYANCES"]

#: a pass needs ``solver.dt <= duration / PULSE_SAMPLES`` (that of every pulse, docs/loads.md §8)
PULSE_SAMPLES = 10


@dataclass(frozen=True)
class Pass:
    """One pass of a pair: ``l1 = l2 = depth`` at ``time``.

    Attributes
    ----------
    time : float
        [s].
    depth : float
        [m], ``S/2``.
    velocity : float
        The first conveyance's velocity then [m/s] (the partner's is its negative).
    """

    time: float
    depth: float
    velocity: float

    @property
    def relative_speed(self) -> float:
        """``|v1 − v2| = 2 |v1|`` [m/s]."""
        return 2.0 * abs(self.velocity)


def between_axis(case: Case) -> str:
    """The axis of the line from conveyance 1 towards the partner (``shaft.between_axis``,
    "x" without a [shaft])."""
    return case.shaft.between_axis if case.shaft is not None else "x"


def passes(case: Case) -> tuple[Pass, ...]:
    """Every instant the pair passes, ``l1(t) = S − l1(t)`` (docs/pair.md §1): where the
    first conveyance crosses ``S/2``, found on the motion and refined by bisection."""
    S = case.partner.travel_sum
    times = passages(case.motion, 0.5 * S, 0.2)
    st = case.motion(np.asarray(times, dtype=float))
    return tuple(Pass(float(t), 0.5 * S, float(v)) for t, v in
                 zip(times, np.asarray(st.velocity), strict=True))


def overlap(case: Case, l1: np.ndarray) -> np.ndarray:
    """Where the two conveyances overlap in depth, ``|l1 − l2| < (h1 + h2)/2`` (boolean,
    shaped like ``l1`` [m])."""
    p = case.partner
    return np.abs(2.0 * np.asarray(l1) - p.travel_sum) < 0.5 * (case.hoist.height + p.height)


def split(case: Case) -> tuple[Case, Case]:
    """The two single-conveyance cases of a pair: ``(first, partner)``, their loads bound
    to their own hoist and motion, each ``passing`` load a :class:`Pulse` per pass.

    Raises
    ------
    ParameterError
        Naming the load by its place (``loads[2].duration``): a passing load of a pair that
        never passes, or of a pass shorter than ``PULSE_SAMPLES`` output intervals.
    """
    p = case.partner
    motion2 = p.motion(case.motion)
    axis = between_axis(case)
    heights = case.hoist.height + p.height
    found = None
    ones, twos = [], []
    for k, load in enumerate(case.loads):
        if isinstance(load, Passing):
            found = passes(case) if found is None else found
            if not found:
                raise ParameterError(_never(case, k))
            for ps in found:
                peak, d = named(k, load.peak_and_duration, ps.relative_speed, heights)
                _resolved(case, k, load, d, ps)
                sign = -1.0 if load.direction == "apart" else 1.0  # on 1, along +n
                ones.append(Pulse(peak=sign * peak, duration=d, times=(ps.time,), axis=axis))
                twos.append(Pulse(peak=-sign * peak, duration=d, times=(ps.time,), axis=axis))
            continue
        if load.on in ("both", "1"):
            ones.append(named(k, load.prepare, case.hoist, case.motion))
        if load.on in ("both", "partner"):
            twos.append(named(k, load.prepare, p.hoist, motion2))
    first = case.derive(partner=None, loads=tuple(ones))
    second = case.derive(partner=None, hoist=p.hoist, motion=motion2,
                         loads=tuple(twos),
                         excitation=case.excitation if p.excited else NoExcitation(),
                         initial=InitialState())
    return first, second


def alone(case: Case) -> Case:
    """The first conveyance of a pair as a case of its own (the case itself when it has no
    partner): no partner, no ``passing`` load, no ``shaft.clearance_between``."""
    import dataclasses

    if case.partner is None:
        return case
    shaft = case.shaft
    if shaft is not None and shaft.clearance_between is not None:
        shaft = (None if not shaft.axes else
                 dataclasses.replace(shaft, clearance_between=None))
    loads = tuple(x for x in case.loads if not isinstance(x, Passing) and x.on != "partner")
    return case.replace(partner=None, shaft=shaft, loads=loads)


def _resolved(case: Case, k: int, load: Passing, d: float, ps: Pass) -> None:
    """Refuse a pass the output grid cannot carry: ``solver.dt > d / PULSE_SAMPLES``."""
    dt = float(case.solver.dt)
    how = (f"`loads[{k}].duration`" if load.duration is not None else
           f"(h1 + h2)/|v1 - v2| = {case.hoist.height + case.partner.height:g} m / "
           f"{ps.relative_speed:.4g} m/s")
    if dt > d / PULSE_SAMPLES:
        raise ParameterError(
            f"`solver.dt` = {dt:g} s cannot resolve the pass of `loads[{k}]` at t = "
            f"{ps.time:.4g} s (l = {ps.depth:g} m): its pulse lasts {d:.4g} s ({how}); use "
            f"dt <= {d / PULSE_SAMPLES:.4g} s (duration/{PULSE_SAMPLES}) or give a longer "
            f"`loads[{k}].duration`")
    T = float(case.motion.duration)
    if d > T:
        what = (f"`loads[{k}].duration` = {d:.4g} s" if load.duration is not None else
                f"the pass of `loads[{k}]`, {d:.4g} s long ({how}),")
        raise ParameterError(
            f"{what} is longer than the whole motion "
            f"({T:.4g} s): a pass lasts while the conveyances overlap, (h1 + h2)/|v1 - v2| "
            f"= {(case.hoist.height + case.partner.height) / ps.relative_speed:.4g} s here; "
            "give a duration of that order, or leave it out")


def _never(case: Case, k: int) -> str:
    t = np.linspace(0.0, float(case.motion.duration), 2001)
    l1 = np.asarray(case.motion(t).length)
    S = case.partner.travel_sum
    return (f"`loads[{k}]`, the passing pulse, never acts: the conveyances pass where l1 = "
            f"l2 = S/2 = {0.5 * S:g} m (`partner.travel_sum` = {S:g} m), and conveyance 1 "
            f"travels {float(l1.min()):g} to {float(l1.max()):g} m without crossing it; give "
            "a travel sum the motion passes (default motion.l_start + motion.l_end), or "
            "remove the load")


#: the ``conveyance`` coordinate of a pair's dataset and the ``conveyance`` column of its
#: clearance CSV (with ``between``)
CONVEYANCES = ("1", "partner")


def pair_spec(one, two, result):
    """The dataset of a pair (docs/pair.md §5): every variable of the two single-conveyance
    specs ``one`` and ``two`` on a leading ``conveyance`` dimension; a variable only one
    of them has is NaN for the other (``mass_displacement_y``: 0, the sway of an axis no
    load moves), a ``mode`` dimension is padded with NaN to the longer of the two."""
    from .variables import DatasetSpec

    coords = dict(one.coords)
    n_modes = max(one.coords["mode"][1].size, two.coords["mode"][1].size)
    coords["mode"] = (("mode",), np.arange(1, n_modes + 1), one.coords["mode"][2])
    coords["conveyance"] = (("conveyance",), np.array(CONVEYANCES),
                            {"units": "1", "long_name": "conveyance: 1 the case's, partner the "
                             "second of the balanced pair"})
    data = {}
    for name in [*one.data, *(n for n in two.data if n not in one.data)]:
        dims, a, attrs = one.data[name] if name in one.data else two.data[name]
        parts = []
        for spec in (one, two):
            if name in spec.data:
                parts.append(_padded(np.asarray(spec.data[name][1]), dims, n_modes))
            else:
                fill = 0.0 if name == "mass_displacement_y" else np.nan
                shape = tuple(n_modes if d == "mode" else coords[d][1].size for d in dims)
                parts.append(np.full(shape, fill))
        kind = np.result_type(*parts)
        data[name] = (("conveyance", *dims), np.stack([p.astype(kind) for p in parts]), attrs)
    attrs = dict(one.attrs)
    attrs.update({"status": result.status, "message": result.message})
    attrs.update({f"partner_{k}": v for k, v in two.attrs.items()
                  if k not in ("title", "hoistsim_version", "case_file", "case_path")})
    case = result.case
    p = case.partner
    attrs.update({"height": case.hoist.height, "partner_kind": p.kind,
                  "partner_m1": p.hoist.m1, "partner_rho1": p.hoist.rho1,
                  "partner_height": p.height, "partner_travel_sum": p.travel_sum,
                  "partner_excited": int(p.excited),
                  "passes": "; ".join(f"t = {q.time:.4f} s at l = {q.depth:g} m, v1 = "
                                      f"{q.velocity:.4g} m/s" for q in passes(case))})
    return DatasetSpec(data, coords, attrs)


def _padded(a: np.ndarray, dims, n_modes: int) -> np.ndarray:
    if "mode" not in dims:
        return a
    k = dims.index("mode")
    if a.shape[k] == n_modes:
        return a
    width = [(0, 0)] * a.ndim
    width[k] = (0, n_modes - a.shape[k])
    return np.pad(a.astype(float), width, constant_values=np.nan)
