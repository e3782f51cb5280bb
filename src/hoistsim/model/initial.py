"""The initial lateral state of a run (the ``[initial]`` table)."""

from __future__ import annotations

from dataclasses import dataclass

from .. import _validate as val
from .._schema import NUMBER, STRING, key
from ..errors import ParameterError

__all__ = ["InitialState", "INITIAL_KINDS"]

#: kind -> what it means
INITIAL_KINDS = {
    "rest": "q = dq/dt = 0, the paper's",
    "sine": "y(x, 0) = amplitude sin(pi x/l(0)) at rest",
}


@dataclass(frozen=True, kw_only=True)
class InitialState:
    """Initial lateral state.

    Attributes
    ----------
    kind : {"rest", "sine"}
        ``rest``: q = q̇ = 0 (the paper's); ``sine``: y(x,0) = amplitude·sin(πx/l(0)) at rest.
    amplitude : float or None
        [m], for ``sine`` (required there, refused with ``rest``).
    """

    kind: str = key("rest", kind=STRING, help="initial lateral state",
                    choices=tuple(INITIAL_KINDS))
    amplitude: float | None = key(None, kind=NUMBER, unit="m", help="sine: amplitude A")

    def __post_init__(self) -> None:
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
