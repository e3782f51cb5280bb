"""Solvers as plug-ins: one module per discretisation, found through :data:`SOLVERS`.

A solver is a module (or package) that declares, at its light face:

``DESCRIPTION``
    what it is, one line (``--method`` help, the docs' table of solvers);
``Options``
    a frozen, keyword-only dataclass of the ``[solver]`` keys only it reads, declared with
    :func:`hoistsim._schema.key` (None: its default), that validates itself in
    ``__post_init__``; optionally ``check(settings)`` for what depends on the shared
    settings, and ``FLAGS``, the keys ``hoistsim simulate`` also takes as options;
``estimate_bytes(case, settings) -> MemoryEstimate``
    what a run holds (:mod:`hoistsim.solvers.options`), for the budget;
``SOLVER``
    an object with ``name`` and ``build(hoist, kin, settings, initial) -> Model`` (see
    :mod:`hoistsim.solvers.base`), which may load its numerics on first use.

The registry maps the name a case file or the CLI uses to that module; the case-file
schema, the CLI's ``--method`` choices and flags, the check of which keys a method reads,
the budget and the docs' table of options all read it.  Adding a solver is one new module
plus one line here (or, from a plug-in or a test, one item set in :data:`SOLVERS`).
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping

from .._schema import Live, keys_of
from ..errors import ParameterError

__all__ = ["SOLVERS", "SOLVER_METHODS", "AUTO_METHOD", "get_solver", "solver_module",
           "option_keys", "options_of", "readers"]

#: name -> the module that declares the solver (``DESCRIPTION``, ``Options``,
#: ``estimate_bytes``, ``SOLVER``)
SOLVERS: dict[str, str] = {
    "modal": "hoistsim.solvers.modal",
    "direct": "hoistsim.solvers.direct",
}

#: ``solver.method = "auto"`` (default): the modal solver, handed to the direct one where
#: ``modes = "auto"`` cannot bring its truncation within ``rtol``
#: (:mod:`hoistsim.analysis.auto_method`)
AUTO_METHOD = "auto"
#: the solvers ``"auto"`` runs: the first, and the one it may hand over to
AUTO_SOLVERS = ("modal", "direct")


def solver_module(name: str):
    """The module that declares solver ``name`` (its light face)."""
    if name not in SOLVERS:
        raise ParameterError(
            f"`solver.method` = {name!r} is not known; use "
            + " or ".join(f'"{k}" ({d})' for k, d in SOLVER_METHODS.items())
        )
    return importlib.import_module(SOLVERS[name])


def get_solver(name: str):
    """The solver registered as ``name``."""
    return solver_module(name).SOLVER


def _description(name: str) -> str:
    if name == AUTO_METHOD:
        return "modal, or direct where the modal truncation cannot meet rtol; default"
    return solver_module(name).DESCRIPTION


#: every value of ``solver.method`` -> what it is (``"auto"`` and the registered solvers),
#: read from :data:`SOLVERS` at each use (a solver registered later is listed too)
SOLVER_METHODS: Mapping[str, str] = Live(lambda: [AUTO_METHOD, *SOLVERS], _description)


def options_of(name: str):
    """The options class of solver ``name``."""
    return solver_module(name).Options


def option_keys() -> dict:
    """Every solver's own ``[solver]`` keys, ``name -> KeySpec``, in registry order."""
    out: dict = {}
    for name in SOLVERS:
        for k, spec in keys_of(options_of(name)).items():
            out.setdefault(k, spec)
    return out


def readers(key: str) -> list[str]:
    """The solvers whose options include ``key``."""
    return [name for name in SOLVERS if key in keys_of(options_of(name))]
