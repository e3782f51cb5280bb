"""The command line's solver options, derived from the registry of solvers
(:data:`hoistsim.solvers.SOLVERS`): ``--method`` takes every registered solver (read at
each use, so a solver registered later is a choice too) and ``hoistsim simulate`` takes
each solver's ``Options.FLAGS`` as options, typed and explained by their declarations."""

from __future__ import annotations

import click

from .._schema import INTEGER, keys_of
from ..solvers import SOLVER_METHODS, SOLVERS, options_of

__all__ = ["METHOD", "method_option", "solver_flags"]


class _Method(click.Choice):
    """``--method``: ``"auto"`` or a registered solver, read from the registry at each use."""

    def __init__(self) -> None:
        super().__init__([])

    @property
    def choices(self):
        return tuple(SOLVER_METHODS)

    @choices.setter
    def choices(self, value) -> None:  # click's constructor sets it; the registry rules
        pass


METHOD = _Method()


def method_option(help: str | None = None):
    """``--method``, overriding ``solver.method``."""
    text = help or ("; ".join(f"{k}: {d}" for k, d in SOLVER_METHODS.items())
                    + " (overrides solver.method).")
    return click.option("--method", type=METHOD, default=None, help=text)


def solver_flags(fn):
    """Each registered solver's ``Options.FLAGS`` as options of the command (in registry
    order), passed to it by keyword."""
    flags = []
    for name in SOLVERS:
        cls = options_of(name)
        specs = keys_of(cls)
        for key in getattr(cls, "FLAGS", ()):
            spec = specs[key]
            if spec.choices:
                kind = click.Choice(list(spec.choices))
            elif spec.kind == INTEGER:
                kind = click.IntRange(min=1)
            else:
                kind = float
            text = spec.describe().replace("; default None", "")
            flags.append(click.option(f"--{key}", type=kind, default=None,
                                      help=f"{text} ({name} solver; overrides solver.{key})."))
    for flag in reversed(flags):
        fn = flag(fn)
    return fn
