"""The direct solver's own ``[solver]`` options, its defaults and its memory estimate.

Read by the registry (:data:`hoistsim.solvers.SOLVERS`), the case-file schema, the CLI's
flags and the budget without importing the solver's numerics.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..._schema import INTEGER, STRING, check_ranges, key
from ..options import MemoryEstimate, choice, whole

__all__ = ["DESCRIPTION", "MESHES", "ELEMENTS", "ORDER", "MESH", "DirectOptions",
           "estimate_bytes"]

#: what the solver is (``--method`` help, the docs' table of solvers)
DESCRIPTION = "spectral elements on x/l, the independent check"
#: the defaults of the direct solver's options
ELEMENTS, ORDER, MESH = 16, 6, "graded"
#: direct meshes: value -> what it means (hoistsim.solvers.direct.model)
MESHES = {"graded": "finer toward the conveyance (travel time and geometric), default",
          "uniform": "equal elements in x/l"}


@dataclass(frozen=True, kw_only=True)
class DirectOptions:
    """The ``[solver]`` keys only the direct solver reads (None: its default).

    Attributes
    ----------
    elements, order : int or None
        Number of spectral elements (16) and their polynomial order (6).
    mesh : {"graded", "uniform"} or None
        Element ends graded toward the conveyance, half by the wave travel time and half
        geometrically (default; docs/theory.md §8.1), or uniform in ξ = x/l.
    """

    elements: int | None = key(None, kind=INTEGER, bounds=(1, 1000000),
            why="a spectral-element mesh (16 by default, 36 at most for method = \"auto\")",
                               help=f"direct: spectral elements (default {ELEMENTS})")
    order: int | None = key(None, kind=INTEGER, bounds=(1, 24),
            why="the polynomial orders of spectral elements (6 by default; above 24 "
                "the Gauss-Lobatto matrices lose their digits)",
                            help=f"direct: polynomial order of the elements (default {ORDER})")
    mesh: str | None = key(None, kind=STRING, help="direct: element sizes, \"graded\" toward "
                           "the conveyance (default) or \"uniform\"", choices=tuple(MESHES))

    #: the options that ``hoistsim simulate`` also takes as flags
    FLAGS = ("elements", "order")

    def __post_init__(self) -> None:
        choice("mesh", self.mesh, MESHES)

    def check(self, settings) -> None:
        """Whole numbers of elements and of the order."""
        for name in ("elements", "order"):
            if getattr(self, name) is not None:
                whole(name, getattr(self, name), 1)
        check_ranges(self, "solver")


def estimate_bytes(case, settings) -> MemoryEstimate:
    """What a direct run holds: per time sample the nodal state and its rates (and the
    projection on ``modes`` true modes); once, the banded matrices of the mesh."""
    e = float(settings.elements or ELEMENTS)
    p = float(settings.order or ORDER)
    big = "elements" if e / ELEMENTS >= p / ORDER else "order"
    n = float(settings.most_modes)
    value = getattr(settings, big)
    terms = {big: (8 * 4 * (e * p + 1), int(e if big == "elements" else p)),
             "modes": (8 * 4 * n, settings.modes)}
    return MemoryEstimate(terms, 8 * 3 * (e * p + 1) * (2 * p + 1) * 2, big, value)
