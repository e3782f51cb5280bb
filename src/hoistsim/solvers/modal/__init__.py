"""The modal solver: Galerkin on the time-varying true modes.

This package's face is light (its options, description and memory estimate, for the
registry and the CLI); the numerics load when :data:`SOLVER` is first asked for.
"""

from __future__ import annotations

import importlib

from .options import DESCRIPTION, ModalOptions, estimate_bytes

#: the ``[solver]`` options this solver reads (:mod:`hoistsim.solvers`)
Options = ModalOptions

__all__ = ["SOLVER", "ModalModel", "ModalSolver", "DESCRIPTION", "Options", "estimate_bytes"]

_LAZY = {"SOLVER": ".solver", "ModalModel": ".solver", "ModalSolver": ".solver",
         "matrix_table": ".matrix_table"}


def __getattr__(name: str):
    if name in _LAZY:
        module = importlib.import_module(_LAZY[name], __name__)
        return module if name == "matrix_table" else getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
