"""The modal solver: Galerkin on the time-varying true modes, integrated by Newmark-β."""

from .solver import SOLVER, ModalModel, ModalSolver

__all__ = ["SOLVER", "ModalModel", "ModalSolver"]
