"""What a kind of lateral load is: a frozen dataclass deriving from :class:`Load` (the
methods a run calls), its ``[[loads]]`` keys declared as fields with
:func:`~hoistsim._schema.key`, added to :data:`LOADS` by ``@LOADS.register`` (the kinds of
hoistsim are in :mod:`hoistsim.model.loads`).  Its messages name its keys ``loads.<key>``; a
case file's refusal names them by the load's place (``loads[2].peak``)."""

from __future__ import annotations

import numpy as np

from .._schema import STRING, Kinds, key
from ..errors import ParameterError

__all__ = ["AXES", "LOADS", "LOAD_KEYS", "Load", "axis_key", "check_axis", "on_key", "check_on",
           "TARGETS", "CONVEYANCE", "named"]

#: the horizontal axes: "x" the plane of the head sheave (the excitation's), "y" normal to it
AXES = ("x", "y")
#: kind -> the class of a ``[[loads]]`` table; a kind adds itself with ``@LOADS.register``
LOADS = Kinds("loads", "kind", "a lateral load (one [[loads]] table each)")
#: the keys of a ``[[loads]]`` table: those of its kinds (in step with :data:`LOADS`)
LOAD_KEYS = LOADS.schema


#: what ``loads.on`` may name: both conveyances of a pair (default), the first, the partner
TARGETS = ("both", "1", "partner")
#: the case-file type of ``loads.on``: the whole number 1 or the text "partner" (or "both")
CONVEYANCE = 'conveyance: 1, "partner" or "both"'


def on_key():
    """The ``on`` key of a load: which conveyance of a ``[partner]`` pair it acts on."""
    return key("both", kind=CONVEYANCE, help="with a [partner]: the conveyance it acts on, 1 "
               "or \"partner\" (default both, each with its own velocity)")


def check_on(name: str, on) -> str:
    """``on`` as one of :data:`TARGETS` (the whole number 1 is "1"), or a refusal."""
    if on == 1 and not isinstance(on, bool) or on == "1":
        return "1"
    if on in ("both", "partner"):
        return on
    raise ParameterError(f"`{name}` = {on!r} must be 1 (the first conveyance), \"partner\" or "
                         "\"both\" (the default)")


def named(k: int, fn, *args):
    """``fn(*args)``, a refusal of a load's own keys (``loads.peak``) naming the load by its
    place in the case file (``loads[2].peak``)."""
    try:
        return fn(*args)
    except ParameterError as err:
        raise ParameterError(str(err).replace("`loads.", f"`loads[{k}].")) from None


def check_axis(name: str, axis) -> None:
    """Refuse an axis other than "x" and "y"."""
    if axis not in AXES:
        raise ParameterError(f"`{name}` = {axis!r} must be \"x\" (the plane of the head sheave) "
                             "or \"y\"")


def axis_key():
    """The ``axis`` key of a kind that acts along one axis (default "x" from Python)."""
    return key("x", kind=STRING, help="the axis it acts along", choices=AXES, need=True)


class Load:
    """Base class: a lateral load along ``axis``; a kind overrides what it has to check."""

    kind = "load"
    axis: str = "x"
    #: the conveyance of a pair it acts on (a kind without an ``on`` key: both)
    on: str = "both"

    @classmethod
    def from_case(cls, keys: dict, base=None) -> Load:
        """The load of a ``[[loads]]`` table's keys (type-checked; files under ``base``)."""
        return cls(**keys)

    def prepare(self, hoist, motion) -> Load:
        """The load bound to the hoist and the whole motion (default: itself)."""
        return self

    def force(self, st) -> np.ndarray:
        """F [N] on the conveyance at the times of ``st``."""
        return np.zeros_like(np.asarray(st.time, dtype=float))

    def rope_load(self, st) -> np.ndarray:
        """f [N/m], uniform along the rope, at the times of ``st``."""
        return np.zeros_like(np.asarray(st.time, dtype=float))

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where the load has a corner (an adaptive integrator stops there)."""
        return ()

    #: (the key that sets its size, its value), named if it sways beyond the shaft
    size: tuple[str | None, float | None] = (None, None)

    def check_step(self, dt: float) -> None:
        """Refuse an output interval ``dt`` [s] (Newmark's step) that cannot carry it."""

    def check_sampling(self, grid, name: str) -> None:
        """Refuse a :class:`~hoistsim.model.sampling.Grid` that misses it (``name``: loads[2])."""

    def idle_message(self, t_end: float, name: str) -> str | None:
        """A warning when it never acts in a run that ends at ``t_end`` [s], else None."""
