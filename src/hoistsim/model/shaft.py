"""The shaft around the conveyance: its clearances on each lateral axis (``[shaft]``).

A clearance is the distance [m] from the conveyance's rest position to the nearest
obstacle on that axis (the shaft wall, a bunton, the other conveyance), a number or a
CSV of depth [m], clearance [m] for a shaft whose clearances change with depth; depth is
the conveyance's distance below the head sheave, ``l``.  The check itself is
:func:`hoistsim.analysis.clearance.clearance` (docs/loads.md §14).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import _validate as v
from .._schema import BOOLEAN, NUMBER, STRING, TABLE, check_ranges, key
from .._tables import read_two_columns
from ..errors import ParameterError

__all__ = ["Shaft", "build_shaft", "AXES"]

#: the lateral axes: x, the plane of the head sheave; y, across it
AXES = ("x", "y")


#: [m] the widest clearance a shaft can have (a shaft is metres across)
MAX_CLEARANCE = 50.0
#: the largest safety factor on the clearance
MAX_SAFETY_FACTOR = 100.0

@dataclass(frozen=True, kw_only=True)
class Shaft:
    """The ``[shaft]`` table.

    Parameters
    ----------
    clearance_x, clearance_y : float or str or None
        Clearance on axis x / y [m]: a number, or the name of a CSV of depth [m],
        clearance [m] (relative to the case file).  None: that axis is not checked.
    safety_factor : float
        The sway may use ``clearance / safety_factor`` (default 1.0) [-].
    both_directions : bool
        Check the case's motion and its reverse (default True).
    clearance_between : float or None
        With a ``[partner]``: the gap [m] between the two conveyances at rest, along
        ``between_axis`` (docs/pair.md §4).
    between_axis : {"x", "y"}
        The axis of the line from conveyance 1 towards the partner (its positive sense).
    base : Path or None
        The folder CSV names are relative to.
    """

    clearance_x: float | str | None = key(
        None, kind=TABLE, unit="m", help="clearance on axis x from the rest position to the "
        "nearest obstacle: a number, or a CSV of depth, clearance (both in m)")
    clearance_y: float | str | None = key(
        None, kind=TABLE, unit="m", help="clearance on axis y, likewise")
    safety_factor: float = key(1.0, kind=NUMBER,
                               help="the sway may use clearance / safety_factor")
    both_directions: bool = key(True, kind=BOOLEAN, help="check the motion and its reverse "
                                "(lowering and hoisting)")
    clearance_between: float | None = key(
        None, kind=NUMBER, unit="m", help="with a [partner]: the gap from conveyance to "
        "conveyance at rest, along between_axis")
    between_axis: str = key("x", kind=STRING, help="with a [partner]: the axis of the line "
                            "joining them, from conveyance 1 towards the partner",
                            choices=AXES)
    base: Path | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        check_ranges(self, "shaft")
        if (self.clearance_x is None and self.clearance_y is None
                and self.clearance_between is None):
            raise ParameterError("[shaft] gives no clearance; add `shaft.clearance_x` and/or "
                                 "`shaft.clearance_y` [m] (a number or a CSV of depth, "
                                 "clearance)")
        if self.between_axis not in AXES:
            raise ParameterError(f"`shaft.between_axis` = {self.between_axis!r} must be \"x\" "
                                 "or \"y\" (the axis of the line joining the conveyances)")
        if self.clearance_between is not None:
            c = v.positive("shaft.clearance_between", self.clearance_between, "m")
            if c > MAX_CLEARANCE:
                raise ParameterError(
                    f"`shaft.clearance_between` = {c:g} m is wider than any shaft (at most "
                    f"{MAX_CLEARANCE:g} m); give the gap in metres (e.g. 0.3)")
            object.__setattr__(self, "clearance_between", c)
        sf = v.positive("shaft.safety_factor", self.safety_factor)
        if sf < 1.0:
            raise ParameterError(f"`shaft.safety_factor` = {sf:g} is below 1, which would let "
                                 "the sway use more than the clearance; use a value >= 1")
        if sf > MAX_SAFETY_FACTOR:
            raise ParameterError(f"`shaft.safety_factor` = {sf:g} leaves the sway less than "
                                 f"1/{MAX_SAFETY_FACTOR:g} of the clearance, beyond any design "
                                 "rule; use a factor between 1 and "
                                 f"{MAX_SAFETY_FACTOR:g} (typically 1.5 to 3)")
        object.__setattr__(self, "safety_factor", sf)
        if not isinstance(self.both_directions, bool):
            raise ParameterError(f"`shaft.both_directions` = {self.both_directions!r} must be "
                                 "true or false")
        tables = {}
        for axis in AXES:
            name, value = f"shaft.clearance_{axis}", getattr(self, f"clearance_{axis}")
            if value is None:
                continue
            if isinstance(value, str):
                tables[axis] = _depth_table(name, self.base, value)
            else:
                c = v.positive(name, value, "m")
                if c > MAX_CLEARANCE:
                    raise ParameterError(
                        f"`{name}` = {c:g} m is wider than any shaft (at most "
                        f"{MAX_CLEARANCE:g} m); give the clearance in metres (e.g. 0.3)")
                object.__setattr__(self, f"clearance_{axis}", c)
        object.__setattr__(self, "_tables", tables)

    @property
    def axes(self) -> tuple[str, ...]:
        """The axes with a clearance."""
        return tuple(a for a in AXES if getattr(self, f"clearance_{a}") is not None)

    def clearance(self, axis: str, depth: np.ndarray) -> np.ndarray:
        """The clearance [m] on ``axis`` at depths ``depth`` [m] (linear in a table)."""
        depth = np.asarray(depth, dtype=float)
        if axis in self._tables:
            d, c = self._tables[axis]
            name = f"shaft.clearance_{axis}"
            lo, hi = float(np.min(depth)), float(np.max(depth))
            if lo < d[0] - 1e-9 or hi > d[-1] + 1e-9:
                raise ParameterError(
                    f"`{name}` = {getattr(self, f'clearance_{axis}')!r} covers depths "
                    f"{d[0]:g} .. {d[-1]:g} m, but the conveyance travels {lo:g} .. {hi:g} m; "
                    "extend the table to the whole travel")
            return np.interp(depth, d, c)
        return np.full(depth.shape, float(getattr(self, f"clearance_{axis}")))


    def least_clearance(self, axis: str, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """The least clearance [m] on ``axis`` over each depth interval ``[lo_k, hi_k]`` [m]
        (sorted, contiguous intervals): a table's value at both ends and at every row of
        the table inside, so that a narrowing between whole metres is not missed."""
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        out = np.minimum(self.clearance(axis, lo), self.clearance(axis, hi))
        if axis in self._tables:
            d, c = self._tables[axis]
            k = np.searchsorted(hi, d)  # the interval whose upper end is the first >= d_j
            inside = (k < hi.size) & (d >= lo[np.minimum(k, hi.size - 1)])
            np.minimum.at(out, k[inside], c[inside])
        return out


def _depth_table(name: str, base: Path | None, file: str) -> tuple[np.ndarray, np.ndarray]:
    d, c = read_two_columns(base, name, file, columns="depth [m], clearance [m]")
    if d.size < 2 or np.any(np.diff(d) <= 0):
        raise ParameterError(f"`{name}` = {file!r}: the depths must increase from row to row "
                             "(at least two rows)")
    bad = ~np.isfinite(c) | (c <= 0) | ~np.isfinite(d) | (c > MAX_CLEARANCE)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`{name}` = {file!r}: row {k + 1} has clearance {c[k]:g} m at "
                             f"depth {d[k]:g} m; clearances must be positive finite numbers "
                             f"of at most {MAX_CLEARANCE:g} m (metres)")
    return d, c


def build_shaft(body: dict | None, base: Path | None = None) -> Shaft | None:
    """The ``[shaft]`` table as a :class:`Shaft` (None when the case has none)."""
    if body is None:
        return None
    return Shaft(**body, base=base)
