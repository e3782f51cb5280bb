"""The modal solver's own ``[solver]`` options, its defaults and its memory estimate.

Read by the registry (:data:`hoistsim.solvers.SOLVERS`), the case-file schema, the CLI's
flags and the budget without importing the solver's numerics.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..._schema import INTEGER, STRING, check_ranges, key
from ...errors import ParameterError
from ..options import MemoryEstimate, choice, whole

__all__ = ["DESCRIPTION", "FORMULATIONS", "BASES", "ModalOptions", "estimate_bytes"]

#: what the solver is (``--method`` help, the docs' table of solvers)
DESCRIPTION = "Galerkin on time-varying true modes"
#: modal formulations and bases: value -> what it means
FORMULATIONS = {"consistent": "the weak form, default", "paper": "Eq. (23) as printed"}
BASES = {"true": "time-varying true modes, default", "amm": "assumed modes"}


@dataclass(frozen=True, kw_only=True)
class ModalOptions:
    """The ``[solver]`` keys only the modal solver reads (None: its default).

    Attributes
    ----------
    formulation : {"consistent", "paper"} or None
        The weak form (default) or the printed Eq. (23) (docs/theory.md §6–§7).
    basis : {"true", "amm"} or None
        Consistent formulation: true modes (default) or assumed modes.
    quadrature : int or None
        Gauss–Legendre points along the rope (default 2·modes + 12).
    """

    formulation: str | None = key(None, kind=STRING, help="modal formulation (default "
                                  "consistent)", choices=tuple(FORMULATIONS))
    basis: str | None = key(None, kind=STRING, help="modal basis (default true)",
                            choices=tuple(BASES))
    quadrature: int | None = key(None, kind=INTEGER, bounds=(1, 1000000),
            why="a Gauss rule of the modal matrices",
                                 help="modal: Gauss points along the rope (default 2 modes + 12)")

    #: the options that ``hoistsim simulate`` also takes as flags
    FLAGS = ("formulation", "basis")

    def __post_init__(self) -> None:
        choice("formulation", self.formulation, FORMULATIONS)
        choice("basis", self.basis, BASES)
        if self.formulation == "paper" and self.basis is not None:
            raise ParameterError(
                f"`solver.basis` = {self.basis!r} cannot be combined with `solver.formulation` "
                "= \"paper\": the printed Eq. (23) uses its own modes sin(omega x/c); drop the "
                "basis or use formulation = \"consistent\""
            )

    def check(self, settings) -> None:
        """What depends on the shared settings: enough Gauss points for the modes."""
        if self.quadrature is None:
            return
        whole("quadrature", self.quadrature, 1)
        check_ranges(self, "solver")
        n = settings.n_modes
        if self.quadrature < n + 2:
            starts = (f' (solver.modes = "auto" starts from {n})' if settings.auto_modes
                      else "")
            raise ParameterError(
                f"`solver.quadrature` = {self.quadrature} is too few points for {n} "
                f"modes{starts}; use at least {n + 2} (default {2 * n + 12})")


def estimate_bytes(case, settings) -> MemoryEstimate:
    """What a modal run holds: per time sample, the state, its rates, estimates and orders
    (error-controlled collocation: measured 15 kB per step for 50 modes), or M, C, K and
    the quadrature arrays that Newmark-β stores on the grid (170 kB); once, the basis on
    the quadrature points of one block of steps (64 steps × 5 evaluation times × U, U_x,
    DU, DDU) and the matrices tabulated in the length.  ``modes = "auto"`` may hold its
    first, second and third runs at once (20 + 30 + <= 50 modes: twice the largest)."""
    n = float(settings.most_modes)
    q = float(settings.quadrature or (2 * n + 12))
    held = 2.0 if settings.auto_modes else 1.0
    if settings.integrator != "newmark":
        from .matrix_table import most_bytes

        key_ = "quadrature" if settings.quadrature is not None else "modes"
        return MemoryEstimate({"modes": (8 * 40 * n, settings.modes)},
                              8 * 4 * 320 * q * n + most_bytes(n, q), key_,
                              getattr(settings, key_), held)
    terms = {"modes": (8 * (3 * n * n + 9 * n), settings.modes)}
    if settings.quadrature is not None:
        terms["quadrature"] = (8 * 2 * q * n, settings.quadrature)
    else:
        terms["modes"] = (terms["modes"][0] + 8 * 2 * q * n, settings.modes)
    return MemoryEstimate(terms, held=held)
