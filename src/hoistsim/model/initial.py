"""The initial lateral state of a run (the ``[initial]`` table), or, from Python, a field."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from .. import _validate as val
from .._schema import NUMBER, STRING, check_ranges, key
from ..errors import ParameterError

__all__ = ["InitialState", "InitialField", "INITIAL_KINDS"]

#: kind -> what it means
INITIAL_KINDS = {
    "rest": "q = dq/dt = 0, the paper's",
    "sine": "y(x, 0) = amplitude sin(pi x/l(0)) at rest",
}


@dataclass(frozen=True, kw_only=True)
class InitialField:
    """An initial field given in Python (not in a case file): an exact solution's state, or
    the state another run ended in (``Model.end_field``), for both solvers.

    Attributes
    ----------
    displacement : callable
        ``y(x, 0)`` [m] at positions ``x`` [m] (an array, measured from the head sheave).
    velocity : callable
        ``∂y/∂t (x, 0)`` at fixed ``x`` [m/s] (not the material rate: that is
        ``∂y/∂t + v ∂y/∂x``).
    slope : callable
        ``∂y/∂x (x, 0)`` [-].
    amplitude : float
        The field's size [m] (its largest ``|y|``): what counts as zero for the integrators
        is ``rtol/10`` of it.
    """

    displacement: Callable[[np.ndarray], np.ndarray]
    velocity: Callable[[np.ndarray], np.ndarray]
    slope: Callable[[np.ndarray], np.ndarray]
    amplitude: float

    def __post_init__(self) -> None:
        val.positive("initial.field.amplitude", self.amplitude, "m")

    def reversed(self) -> InitialField:
        """The same field with its velocity reversed: the state from which the time-reversed
        motion (``v → −v``) retraces this one (docs/theory.md §13.4)."""
        velocity = self.velocity
        return replace(self, velocity=lambda x: -np.asarray(velocity(x)))

    def material_velocity(self, x: np.ndarray, v: float) -> np.ndarray:
        """``Dy/Dt = ∂y/∂t + v ∂y/∂x`` [m/s] at ``x`` [m] for the rope speed ``v`` [m/s]."""
        return np.asarray(self.velocity(x)) + v * np.asarray(self.slope(x))


@dataclass(frozen=True, kw_only=True)
class InitialState:
    """Initial lateral state.

    Attributes
    ----------
    kind : {"rest", "sine", "field"}
        ``rest``: q = q̇ = 0 (the paper's); ``sine``: y(x,0) = amplitude·sin(πx/l(0)) at rest;
        ``field`` (Python only, set by giving ``field``): the :class:`InitialField`.
    amplitude : float or None
        [m], for ``sine`` (required there, refused with ``rest``); with a ``field``, its size.
    field : InitialField or None
        The initial field (Python only).
    """

    kind: str = key("rest", kind=STRING, help="initial lateral state",
                    choices=tuple(INITIAL_KINDS))
    amplitude: float | None = key(None, kind=NUMBER, bounds=(-10.0, 10.0),
            why="a sway that the small-sway theory describes", unit="m", help="sine: amplitude A")
    field: InitialField | None = key(None, kind="field", case=False)

    def __post_init__(self) -> None:
        check_ranges(self, "initial")
        if self.field is not None or self.kind == "field":
            if not isinstance(self.field, InitialField):
                raise ParameterError("`initial.kind` = \"field\" needs `field`, an InitialField "
                                     "(Python only)")
            if self.kind not in ("rest", "field") or self.amplitude is not None:
                raise ParameterError("`initial.field` is given with `initial.kind` = "
                                     f"{self.kind!r} or an amplitude; give the field alone")
            object.__setattr__(self, "kind", "field")
            object.__setattr__(self, "amplitude", float(self.field.amplitude))
            return
        if self.kind not in INITIAL_KINDS:
            raise ParameterError(
                f"`initial.kind` = {self.kind!r} is not known; use "
                + " or ".join(f'"{k}" ({d})' for k, d in INITIAL_KINDS.items())
            )
        if self.kind == "rest" and self.amplitude not in (None, 0.0):
            raise ParameterError("`initial.amplitude` is given but `initial.kind` = \"rest\"; "
                                 "use kind = \"sine\" or drop the amplitude")
        if self.kind == "sine":
            if self.amplitude is None:
                raise ParameterError("`initial.amplitude` is missing; kind = \"sine\" needs it [m]")
            object.__setattr__(self, "amplitude",
                               val.finite("initial.amplitude", self.amplitude, "m"))

    @property
    def at_rest(self) -> bool:
        """True for the paper's ``q = q̇ = 0``."""
        return self.kind == "rest"
