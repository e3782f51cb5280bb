"""What every solver's options share: checks that name the ``[solver]`` key, and the
memory estimate a solver gives the budget (:mod:`hoistsim.analysis.budget`).

A solver module declares its own frozen, keyword-only options dataclass with
:func:`hoistsim._schema.key` fields (``None``: the solver's own default), validated in its
``__post_init__`` by the helpers here, and ``estimate_bytes(case, settings) ->
MemoryEstimate``.  This module imports nothing of the solvers, so the registry, the CLI
and the case-file schema can read the options without loading any numerics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .. import _validate as val
from ..errors import ParameterError

__all__ = ["MemoryEstimate", "choice", "whole"]


@dataclass(frozen=True)
class MemoryEstimate:
    """What a run of a solver holds, for the memory budget (every number a float).

    Attributes
    ----------
    per_step : dict
        ``key -> (bytes, value)``: the bytes each time sample holds, by the ``[solver]``
        key that makes them (``value`` is the key's value, for the refusal).
    build : float
        Bytes the solver builds once [B].
    build_key : str or None
        The key that makes ``build`` large, and ``build_value`` its value.
    held : float
        How many such runs the solver holds at once (``modes = "auto"``: the run and the
        next larger one, at most twice the largest).
    """

    per_step: dict[str, tuple[float, object]] = field(default_factory=dict)
    build: float = 0.0
    build_key: str | None = None
    build_value: object = None
    held: float = 1.0


def choice(name: str, value, options: dict[str, str]) -> None:
    """Refuse a string option that is not one of ``options`` (value -> what it means)."""
    if value is not None and value not in options:
        listed = " or ".join(f'"{k}" ({v})' for k, v in options.items())
        raise ParameterError(f"`solver.{name}` = {value!r} is not known; use {listed}")


def whole(name: str, value, lowest: int, why: str = "") -> None:
    """Refuse a ``[solver]`` value that is not a whole number >= ``lowest``."""
    val.not_huge(f"solver.{name}", value)
    if isinstance(value, float) and math.isfinite(value) and abs(value) > val.LARGEST_WHOLE:
        raise ParameterError(f"`solver.{name}` = {value:g} is beyond any model (at most "
                             f"{val.LARGEST_WHOLE:.0e}); use a whole number of a model's size")
    if isinstance(value, bool) or not isinstance(value, int | float) or (
            isinstance(value, float) and not (math.isfinite(value) and value.is_integer())):
        raise ParameterError(f"`solver.{name}` = {value!r} must be a whole number >= {lowest}")
    if value < lowest:
        raise ParameterError(f"`solver.{name}` = {value} must be at least {lowest}"
                             + (f": {why}" if why else ""))
