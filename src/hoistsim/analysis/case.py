"""A case: everything one hoist case file describes, validated as a whole."""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate as val
from .._schema import INTEGER, NUMBERS, check_ranges, key
from ..errors import ParameterError
from ..model.excitation import Excitation, NoExcitation
from ..model.hoist import Hoist
from ..model.initial import InitialState
from ..model.loads import Load
from ..model.motion import time_grid
from ..model.pair import Partner, check_rope_holds
from ..model.shaft import Shaft
from ..solvers.settings import SolverSettings

__all__ = ["Case", "CaseKey", "OutputSettings"]


#: the largest slope A π/l(0) of an initial sine: the model is the small-sway theory
#: (|y_x| ≪ 1; at 0.1 the neglected geometric terms are 0.5 % of the tension's)
MAX_SLOPE = 0.1
#: significant digits of a rope point's distance in its CSV column's name
NAME_DIGITS = 12


def point_name(d: float) -> str:
    """A rope point's distance [m] as its column names show it (``30``, ``12.5``)."""
    return f"{float(d):.{NAME_DIGITS}g}"


@dataclass(frozen=True, kw_only=True)
class OutputSettings:
    """What to report (the ``[output]`` table).

    Attributes
    ----------
    above_mass : tuple of float
        Distances above the conveyance of the rope points to follow [m].
    depths : tuple of float
        Fixed depths below the head sheave at which to follow the rope [m].
    field_points : int
        If > 0, store the field y(x, t) on this many points ξ = x/l.
    """

    above_mass: tuple[float, ...] = key((30.0,), kind=NUMBERS, bounds=(-2e4, 2e4),
            why="a point on any rope", unit="m",
                                        help="rope points this far above the conveyance")
    depths: tuple[float, ...] = key((), kind=NUMBERS, bounds=(-2e4, 2e4),
            why="a depth in any shaft", unit="m", help="fixed depths to follow")
    field_points: int = key(0, kind=INTEGER, bounds=(0, 100000),
            why="the points of a stored field",
                            help="number of points xi = x/l of the stored field y(x, t)")

    def __post_init__(self) -> None:
        check_ranges(self, "output")
        above = tuple(val.finite(f"output.above_mass[{k}]", d, "m")
                      for k, d in enumerate(self.above_mass))
        for k, d in enumerate(above):
            if d < 0:
                raise ParameterError(
                    f"`output.above_mass[{k}]` = {d:g} m is negative: it is a distance *above* "
                    "the conveyance; use a value >= 0"
                )
        depths = tuple(val.finite(f"output.depths[{k}]", d, "m")
                       for k, d in enumerate(self.depths))
        for table, values in (("above_mass", above), ("depths", depths)):
            names = [point_name(d) for d in values]
            for k, name in enumerate(names):
                if name in names[:k]:
                    j = names.index(name)
                    raise ParameterError(
                        f"`output.{table}[{k}]` = {values[k]!r} m repeats `output.{table}[{j}]` = "
                        f"{values[j]!r} m (to the {NAME_DIGITS} digits its column is named "
                        "by); give each point once")
        object.__setattr__(self, "above_mass", above)
        object.__setattr__(self, "depths", depths)
        n = self.field_points
        if isinstance(n, bool):
            raise ParameterError(
                f"`output.field_points` = {str(n).lower()} must be 0 (no field) or a whole "
                "number >= 2")
        val.not_huge("output.field_points", n)
        if isinstance(n, bool) or not isinstance(n, int) or n < 0 or n == 1:
            raise ParameterError(
                f"`output.field_points` = {n!r} must be 0 (no field) or a whole number >= 2"
            )

    def check(self, hoist: Hoist) -> None:
        """Raise unless every fixed depth lies within the guide ropes of ``hoist``."""
        for k, d in enumerate(self.depths):
            if not 0.0 <= d <= hoist.L:
                raise ParameterError(
                    f"`output.depths[{k}]` = {d:g} m must lie between the head sheave (0) and "
                    f"the guide anchors (L = {hoist.L:g} m)"
                )


@dataclass(frozen=True, kw_only=True)
class CaseKey:
    """One numeric case-file key of a case, and the case at other values of it.

    Attributes
    ----------
    key : str
        ``table.name`` or ``table[index].name``, e.g. ``guides.T0``, ``loads[0].peak``.
    unit : str
        Its SI unit ("1" when dimensionless).
    integer : bool
        Whether it takes whole numbers only (``guides.count``).
    value : float
        The case's own value [unit].
    make : callable ``value -> Case``
        The case with the key at ``value``, validated as the case file would be (a refused
        value raises the case file's :class:`~hoistsim.errors.ParameterError`).
    """

    key: str
    unit: str
    integer: bool
    value: float
    make: Callable[[float], Case]


@dataclass(frozen=True, kw_only=True)
class Case:
    """Everything one hoist case file describes.

    Attributes
    ----------
    hoist : Hoist
    motion : callable ``t -> MotionState``
    excitation : Excitation
    solver : SolverSettings
    output : OutputSettings
    initial : InitialState
    loads : tuple of Load
        The lateral loads (:mod:`hoistsim.model.loads`), each along axis "x" or "y".
    shaft : Shaft or None
        The clearances the conveyance must keep (:mod:`hoistsim.model.shaft`).
    partner : Partner or None
        The second conveyance of a balanced winder (``[partner]``, docs/pair.md); None: one
        conveyance.  Each load acts on both unless its ``on`` names one.
    source : dict
        The parsed case file, as read (for provenance in output files).
    path : Path or None
    keys : callable ``(key, who) -> CaseKey`` or None
        How the case's reader rebuilds it with one of its keys changed (given by
        :func:`hoistsim.case_from_dict`; None for a case built in Python): see
        :meth:`case_key`.
    """

    hoist: Hoist
    motion: Any
    excitation: Excitation = dataclasses.field(default_factory=NoExcitation)
    solver: SolverSettings = dataclasses.field(default_factory=SolverSettings)
    output: OutputSettings = dataclasses.field(default_factory=OutputSettings)
    initial: InitialState = dataclasses.field(default_factory=InitialState)
    loads: tuple = ()
    shaft: Shaft | None = None
    partner: Partner | None = None
    source: dict = dataclasses.field(default_factory=dict, compare=False)
    path: Path | None = None
    keys: Callable[..., CaseKey] | None = dataclasses.field(default=None, compare=False,
                                                            repr=False)

    def __post_init__(self) -> None:
        from .sanity import check_case

        self.output.check(self.hoist)
        object.__setattr__(self, "loads", tuple(self.loads))
        for k, load in enumerate(self.loads):
            if not isinstance(load, Load):
                raise ParameterError(f"`loads[{k}]` = {load!r} is not a load of "
                                     "hoistsim.model.loads")
            if dataclasses.is_dataclass(load):
                check_ranges(load, f"loads[{k}]")
        if dataclasses.is_dataclass(self.excitation):
            check_ranges(self.excitation, "excitation")
        check_case(self)
        self._check_initial()
        self._check_pair()
        if self.solver.t_end is None and self.solver.dt > self.motion.duration:
            raise ParameterError(
                f"`solver.dt` = {self.solver.dt:g} s is longer than the motion "
                f"({self.motion.duration:g} s); use a shorter dt"
            )

    def _check_initial(self) -> None:
        """Refuse an initial sine beyond the small-sway theory (a slope A π/l(0) over
        :data:`MAX_SLOPE`) or wider than the shaft's clearance on axis x at l(0)."""
        a = self.initial.amplitude if self.initial.kind == "sine" else None
        if not a:
            return
        l0 = float(self.motion(np.array([0.0])).length[0])
        slope = abs(a) * np.pi / l0
        if slope > MAX_SLOPE:
            raise ParameterError(
                f"`initial.amplitude` = {a:g} m on the rope of l(0) = {l0:g} m is a slope of "
                f"{slope:.3g} (A pi/l): beyond the small-sway theory the model rests on "
                f"(slopes up to {MAX_SLOPE:g}); give an amplitude of at most "
                f"{MAX_SLOPE * l0 / np.pi:.3g} m")
        if self.shaft is not None and "x" in self.shaft.axes:
            c = float(self.shaft.clearance("x", np.array([l0]))[0])
            if abs(a) > c:
                raise ParameterError(
                    f"`initial.amplitude` = {a:g} m is wider than the shaft's clearance on "
                    f"axis x at l(0) = {l0:g} m ({c:g} m): the rope would start in the wall; "
                    f"give an amplitude below {c:g} m")

    def _check_pair(self) -> None:
        """Refuse what needs a [partner] in a case without one, and a pair that cannot run
        (docs/pair.md §6)."""
        from ..model.loads import Passing

        if self.partner is None:
            for k, load in enumerate(self.loads):
                if isinstance(load, Passing):
                    raise ParameterError(
                        f"`loads[{k}].kind` = \"passing\" is the pulse of two conveyances "
                        "passing each other, and the case has one conveyance; add a [partner] "
                        "table (the second conveyance of a balanced winder) or use a `pulse` "
                        "load at the passing depth")
                if load.on == "partner":
                    raise ParameterError(
                        f"`loads[{k}].on` = \"partner\" but the case has no [partner]; add a "
                        "[partner] table or drop `on`")
            if self.shaft is not None and self.shaft.clearance_between is not None:
                raise ParameterError(
                    f"`shaft.clearance_between` = {self.shaft.clearance_between:g} m is the "
                    "gap between two conveyances, and the case has one; add a [partner] table "
                    "(the second conveyance) or drop `shaft.clearance_between`")
            return
        if not isinstance(self.partner, Partner):
            raise ParameterError("`partner` must be a hoistsim.model.pair.Partner")
        self.partner.check(self.hoist, self.motion)
        t = np.linspace(0.0, float(self.motion.duration), 2001)
        check_rope_holds(self.hoist, float(np.max(self.motion(t).length)))
        from .pair import split

        split(self)  # every load bound to its conveyance, each pass resolved: or refused

    @property
    def pair(self) -> bool:
        """True for two conveyances (a ``[partner]``)."""
        return self.partner is not None

    @property
    def t_end(self) -> float:
        """End time of the run [s]: ``solver.t_end`` or the end of the motion."""
        return self.solver.t_end if self.solver.t_end is not None else self.motion.duration

    def time_grid(self, dt: float | None = None) -> np.ndarray:
        """The solver's time grid, ``(n_steps + 1,)`` [s] (step ``dt``, default the case's)."""
        return time_grid(self.t_end, self.solver.dt if dt is None else dt)

    def replace(self, **changes) -> Case:
        """A copy with ``changes``, validated again."""
        return dataclasses.replace(self, **changes)

    def derive(self, **changes) -> Case:
        """A copy with ``changes`` that is *not* validated again: for what a run derives
        from a validated case (the settings it actually uses); the caller answers for it."""
        new = copy.copy(self)
        for name, value in changes.items():
            object.__setattr__(new, name, value)
        return new

    def case_key(self, key: str, who: str = "`key`") -> CaseKey:
        """The numeric case-file ``key`` of this case (``guides.T0``, ``loads[0].peak``), to
        build the case at other values of it; ``who`` names the key in a refusal.

        Raises
        ------
        ParameterError
            For a key that is not a case-file key, that the case does not set, that is not
            one number, or a case not read from a case file.
        """
        if self.keys is None:
            raise ParameterError(f"{who} {key!r}: the case was built in Python, not read from "
                                 "a case file; read it with hoistsim.load_case or "
                                 "hoistsim.case_from_dict to vary its keys")
        return self.keys(key, who)

    def source_text(self) -> str:
        """The case file as TOML-like text (for NetCDF attributes)."""
        lines = []
        for table, body in self.source.items():
            for item in body if isinstance(body, list) else [body]:
                lines.append(f"[[{table}]]" if isinstance(body, list) else f"[{table}]")
                lines += [f"{k} = {v!r}" for k, v in item.items()]
        return "\n".join(lines)
