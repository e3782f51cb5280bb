"""The direct solver: spectral elements on ξ = x/l, the independent check of the modal one.

This package's face is light (its options, description and memory estimate, for the
registry and the CLI); the numerics load when :data:`SOLVER` is first asked for.
"""

from __future__ import annotations

import importlib

from .options import DESCRIPTION, DirectOptions, estimate_bytes

#: the ``[solver]`` options this solver reads (:mod:`hoistsim.solvers`)
Options = DirectOptions

__all__ = ["SOLVER", "DirectRun", "DirectSolver", "DESCRIPTION", "Options", "estimate_bytes"]

_LAZY = {"SOLVER": ".solver", "DirectRun": ".solver", "DirectSolver": ".solver"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
