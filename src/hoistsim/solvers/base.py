"""What a solver is: the protocol every discretisation implements.

The driver (:func:`hoistsim.simulate`) knows solvers only through this protocol:

``Solver.build(hoist, kin, settings, initial) -> Model``
    discretise the hoist on the prescribed kinematics, with the solver's own initial state;
``Model.integrate(progress) -> Trajectory``
    march in time;
``Model.displacement(traj, xi) -> y``
    the rope's field ``y`` [m] at relative positions ``xi = x/l``;
``Model.orders(traj) -> (q, q_dot, phi)``
    the generalised coordinates on the true modes and ``U_i(l)``;
``Model.energy_terms(traj) -> EnergyTerms | None``
    what the energy balance needs of the solution (None: the formulation has no
    consistent energy);
``Model.description -> dict``
    the settings the model actually used (NetCDF attributes).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

__all__ = ["Trajectory", "EnergyTerms", "Model", "Solver"]


@dataclass(frozen=True)
class Trajectory:
    """The solver's state along the run; every array is ``(n_t, n_state)``.

    Attributes
    ----------
    state, state_dot, state_ddot : ndarray
        The solver's unknowns and their first two time derivatives.
    beta, gamma : float
        Parameters of the integrator that produced it.
    error : ndarray or None
        Estimated global error of ``state`` from the time integration, ``(n_t, n_state)``
        (None where the integrator gives none).
    integrator : dict
        What the integrator did (name, steps, ...), for the NetCDF attributes.
    truncation : ndarray or None
        Estimated error of the conveyance's displacement [m] from the truncation of the
        discretisation, ``(n_t,)`` (None where the solver gives none).
    truncation_rate : float or None
        The algebraic rate ``p`` at which that error falls with the basis size, ``n^-p``
        (what ``modes = "auto"`` predicts the size it needs from).
    truncation_sizes : tuple of int or None
        ``(n, m)``: the basis of the run and of the run its truncation is estimated from.
    steps : ndarray or None
        ``(n_steps + 1,)`` [s]: the step ends the error-controlled integrator chose (None
        for a fixed-step run); the run on a smaller basis, for the truncation estimate,
        takes the same steps instead of choosing its own.
    error_dot : ndarray or None
        The same estimate as ``error`` for ``state_dot``, ``(n_t, n_state)``: with it the
        error of the energy (quadratic in the state and its rate) is estimated.
    truncation_terms : EnergyTerms or None
        The energy terms of the smaller run that ``truncation`` compares with (None: no
        such run): the truncation estimate of the energy.
    truncation_safety : float
        The factor the truncation estimates carry (1; more where the sizes compared are not
        yet in the range where the rate they assume holds): the energy's estimate takes it too.
    truncation_of_coarse : bool
        True when the smaller run replayed the coarse steps of the time estimate and is
        compared with that coarser run (the state less ``error``), not with the answer:
        the difference is then the basis' alone, at half the cost of the answer's steps.
    """

    @property
    def coarse_state(self) -> np.ndarray:
        """The state of the coarser run of an error-controlled integration (``state −
        error``), which the truncation estimate compares with; else the state."""
        if self.truncation_of_coarse and self.error is not None:
            return self.state - self.error
        return self.state


    state: np.ndarray
    state_dot: np.ndarray
    state_ddot: np.ndarray
    beta: float
    gamma: float
    error: np.ndarray | None = None
    integrator: dict = field(default_factory=dict)
    truncation: np.ndarray | None = None
    truncation_rate: float | None = None
    truncation_sizes: tuple[int, int] | None = None
    steps: np.ndarray | None = None
    error_dot: np.ndarray | None = None
    truncation_terms: EnergyTerms | None = None
    truncation_of_coarse: bool = False
    truncation_safety: float = 1.0


@dataclass(frozen=True)
class EnergyTerms:
    """What the energy balance needs of a solution; every array is ``(n_t,)``.

    Attributes
    ----------
    kinetic_rope : [J]
        ``½ ∫ ρ1 (Dy/Dt)² dx``.
    strain_rope : [J]
        ``½ ∫ T1 y_x² dx``.
    Y, Y_dot : [m], [m/s]
        The conveyance's displacement and its rate.
    top_pull : [N]
        ``T1(0) y_x(0)``, the rope's pull on the head sheave (variationally consistent).
    slope_at_mass : [-]
        ``y_x(l)``, for the printed Eq. (29).
    load_power : [W] or None
        ``∫ f Dy/Dt dx + F Ẏ``, the power of the lateral loads (docs/loads.md §4; None: no
        loads).
    """

    kinetic_rope: np.ndarray
    strain_rope: np.ndarray
    Y: np.ndarray
    Y_dot: np.ndarray
    top_pull: np.ndarray
    slope_at_mass: np.ndarray
    load_power: np.ndarray | None = None


class Model(Protocol):
    """A discretised hoist on a time grid."""

    description: dict[str, Any]

    def integrate(self, progress=None) -> Trajectory: ...

    def displacement(self, traj: Trajectory, xi: np.ndarray) -> np.ndarray: ...

    def mass_displacement(self, traj: Trajectory) -> np.ndarray: ...

    def orders(self, traj: Trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def energy_terms(self, traj: Trajectory) -> EnergyTerms | None: ...


class Solver(Protocol):
    """A discretisation, registered in :data:`hoistsim.solvers.SOLVERS`."""

    name: str

    def build(self, hoist, kin, settings, initial, prescribed=None,
              estimate: bool = True) -> Model: ...
