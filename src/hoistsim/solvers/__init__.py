"""Solvers as plug-ins: one module per discretisation, found through :data:`SOLVERS`.

A solver is an object with ``name`` and ``build(hoist, kin, settings, initial) -> Model`` (see
:mod:`hoistsim.solvers.base` for the protocol).  The registry maps the name a case
file or the CLI uses to the module that defines ``SOLVER``; modules are imported only
when a solver is used, so that reading the registry (CLI choices, validation) is cheap.

Adding a solver is one new module that defines ``SOLVER`` plus one line here.
"""

from __future__ import annotations

import importlib

from ..errors import ParameterError

__all__ = ["SOLVERS", "SOLVER_METHODS", "AUTO_METHOD", "get_solver"]

#: name -> (module defining ``SOLVER``, what it is, the ``[solver]`` keys only it reads)
SOLVERS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "modal": ("hoistsim.solvers.modal", "Galerkin on time-varying true modes, default",
              ("formulation", "basis", "quadrature")),
    "direct": ("hoistsim.solvers.direct", "spectral elements on x/l, the independent check",
               ("elements", "order", "mesh")),
}

#: ``solver.method = "auto"`` (default): the modal solver, handed to the direct one where
#: ``modes = "auto"`` cannot bring its truncation within ``rtol``
#: (:mod:`hoistsim.analysis.auto_method`)
AUTO_METHOD = "auto"
#: every value of ``solver.method`` -> what it is
SOLVER_METHODS: dict[str, str] = {
    AUTO_METHOD: "modal, or direct where the modal truncation cannot meet rtol; default",
    "modal": "Galerkin on time-varying true modes",
    "direct": SOLVERS["direct"][1],
}


def get_solver(name: str):
    """The solver registered as ``name``."""
    if name not in SOLVERS:
        raise ParameterError(
            f"`solver.method` = {name!r} is not known; use "
            + " or ".join(f'"{k}" ({d})' for k, d in SOLVER_METHODS.items())
        )
    return importlib.import_module(SOLVERS[name][0]).SOLVER
