"""The direct solver: spectral elements on ξ = x/l, the independent check of the modal one."""

from .solver import SOLVER, DirectRun, DirectSolver

__all__ = ["SOLVER", "DirectRun", "DirectSolver"]
