"""The direct solver as a plug-in: spectral elements on ξ = x/l, Newmark-β on banded
matrices, its initial state, its field, and the exact energy of that field."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...model.hoist import Hoist
from ...model.initial import InitialState
from ...model.kinematics import Kinematics
from ...model.modes import TrueModes
from ...model.sway import sway_amplitude
from ..base import EnergyTerms, Trajectory
from ..integrators import banded
from ..integrators.newmark import newmark_stepwise, richardson_error
from ..stepping import collocation_trajectory
from .model import DirectModel
from .options import ELEMENTS, MESH, ORDER  # the defaults, declared with the options

__all__ = ["DirectSolver", "DirectRun", "SOLVER", "ELEMENT_RATE", "discretisation_estimate"]

#: the algebraic rate E^-p assumed for the discretisation error of Y in the number of
#: elements: the slowest measured (a uniform mesh in the last 0.3 s before the guide
#: anchors, 16/24/32 elements; m1 = 1 kg): docs/verification.md §7.2.  The graded mesh
#: converges faster, so the estimate is conservative there.
ELEMENT_RATE = 2.0


class DirectRun:
    """One run of the direct solver: the spectral-element model and its trajectory.

    The state is the nodal values at fixed ξ, the driven head-sheave node included.
    """

    def __init__(self, hoist: Hoist, kin: Kinematics, settings, initial: InitialState,
                 prescribed=None, estimate: bool = True) -> None:
        self.hoist, self.kin, self.settings, self.initial = hoist, kin, settings, initial
        self.prescribed, self.estimate = prescribed, estimate
        self.model = DirectModel(hoist, kin, settings.elements or ELEMENTS,
                                 settings.order or ORDER, settings.mesh or MESH)
        self.n_work = kin.time.size
        self.description = {
            "formulation": "pde", "basis": "spectral-elements",
            "elements": self.model.mesh.elements, "order": self.model.mesh.order,
            "mesh": self.model.mesh_kind,
            "degrees_of_freedom": self.model.n_dof,
        }

    def integrate(self, progress=None, steps: np.ndarray | None = None) -> Trajectory:
        """March with the integrator the settings name (:mod:`hoistsim.solvers.stepping`),
        and estimate the discretisation error from the same run on 2/3 of the elements
        (which takes this run's steps); ``steps`` [s]: the error-controlled integrator takes
        these step ends instead of choosing its own."""
        traj = (self._collocation(progress, steps) if self.settings.integrator == "auto"
                else self._newmark(progress))
        e = self.model.mesh.elements
        if not self.estimate or e < 2:
            return traj
        m = max(1, round(2 * e / 3))
        coarse = DirectRun(self.hoist, self.kin, self.settings.derive(elements=m),
                           self.initial, self.prescribed, estimate=False)
        # on the coarse steps of the time estimate, against the coarser run on them (the
        # answer less its estimated error), so that the difference is the elements' alone,
        # at half the cost of the answer's bisected steps (Newmark: the same fixed steps)
        traj = replace(traj, truncation_of_coarse=traj.steps is not None)
        small = coarse.integrate(steps=traj.steps)
        reference = Trajectory(traj.coarse_state, traj.state_dot, traj.state_ddot,
                               traj.beta, traj.gamma)
        return replace(discretisation_estimate(traj, self.mass_displacement(reference),
                                               coarse.mass_displacement(small), e, m),
                       truncation_terms=coarse.energy_terms(small))

    def _collocation(self, progress=None, steps=None) -> Trajectory:
        """Radau IIA with error control (or on the step ends ``steps``) on the banded
        free-node system."""
        kin = self.kin
        u0, ud0 = self.model.initial_state(self.initial)
        amplitude = sway_amplitude(self.hoist, kin, self.initial)
        # a replay of another run's steps for that run's estimate has no check of its own
        own_check = steps is None or self.estimate
        tr = collocation_trajectory(lambda t: self.model.banded_system(self.prescribed(t)),
                                    kin.time, u0, ud0, self.settings,
                                    self.prescribed.breakpoints(kin.time[0], kin.time[-1]),
                                    amplitude, progress, estimate=own_check, steps=steps)
        error = error_dot = None
        if tr.error is not None:
            zero = 0.0 * kin.e[:, None]  # the sheave's node is prescribed: no error
            error = np.concatenate([zero, tr.error], 1)
            error_dot = np.concatenate([zero, tr.error_dot], 1)
        return Trajectory(self.model.full_state(tr.state),
                          np.concatenate([kin.ed[:, None], tr.state_dot], axis=1),
                          np.concatenate([kin.edd[:, None], tr.state_ddot], axis=1),
                          tr.beta, tr.gamma, error, tr.integrator, steps=tr.steps,
                          error_dot=error_dot)

    def _newmark(self, progress=None) -> Trajectory:
        """Newmark-β on the banded system of the free nodes."""
        kin, s = self.kin, self.settings
        u0, ud0 = self.model.initial_state(self.initial)
        res = newmark_stepwise(kin.time, self.model.system, u0, ud0, beta=s.beta, gamma=s.gamma,
                               progress=progress, solve=banded.solve)
        # the same on every other step: the Richardson estimate of the time error
        coarse = newmark_stepwise(kin.time[::2], lambda k: self.model.system(2 * k), u0, ud0,
                                  beta=s.beta, gamma=s.gamma, solve=banded.solve)
        error = richardson_error(kin.time, res, coarse)
        error_dot = richardson_error(kin.time, res, coarse, of="q_dot")
        zero = 0.0 * kin.e[:, None]
        return Trajectory(self.model.full_state(res.q),
                          np.concatenate([kin.ed[:, None], res.q_dot], axis=1),
                          np.concatenate([kin.edd[:, None], res.q_ddot], axis=1),
                          res.beta, res.gamma, np.concatenate([zero, error], 1),
                          {"integrator": "newmark", "steps": kin.time.size - 1},
                          error_dot=np.concatenate([zero, error_dot], 1))

    def displacement(self, traj: Trajectory, xi: np.ndarray) -> np.ndarray:
        """y [m] at relative positions ``xi (n_t, n_x)``."""
        return self.model.displacement(xi, traj.state)

    def end_field(self, traj: Trajectory):
        """The field at the run's last time, an :class:`~hoistsim.model.initial.InitialField`
        (to start another run from the state this one ended in)."""
        return self.model.end_field(traj.state[-1], traj.state_dot[-1])

    def mass_displacement(self, traj: Trajectory) -> np.ndarray:
        """The last node is the conveyance: ``Y(t)`` [m]."""
        return traj.state[:, -1]

    def orders(self, traj: Trajectory):
        """The projection of the field on the first ``modes`` true modes."""
        modes = TrueModes(self.hoist, self.settings.n_modes)
        q, phi = modes.project(self.kin, lambda xi: self.displacement(traj, xi))
        return q, np.gradient(q, self.kin.time, axis=0), phi

    def energy_terms(self, traj: Trajectory) -> EnergyTerms:
        """The rope's energies as exact quadratic forms of the nodal values, and the pull at
        the head sheave from the residual of its node."""
        kinetic, strain = self._energies(traj)
        model, kin, u, ud = self.model, self.kin, traj.state, traj.state_dot
        nodes = np.array([1.0])
        dB = model.mesh.interpolation(nodes, derivative=True)
        slope_at_mass = (u @ dB.T)[:, 0] / kin.l
        pull = model.top_force(u, ud, traj.state_ddot)
        return EnergyTerms(kinetic, strain, u[:, -1], ud[:, -1], pull, slope_at_mass,
                           model.load_power(u, ud))

    def _energies(self, traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
        """Kinetic and strain energy of the rope [J] as quadratic forms of the nodal values.

        ``½∫ρ1 l (u_t + (v/l)(1−ξ)u_ξ)² dξ = ½ρ1 l u̇ᵀP0u̇ + ρ1 v u̇ᵀP1u + ½(ρ1v²/l) uᵀP2u`` and
        ``½∫(T1/l) u_ξ² dξ = ½((g−a)/l) uᵀ(m1 D0 + ρ1 l D1) u`` (a uniform tension: ``½(T1/l)
        uᵀD0u``): exact for the field, whose
        slope is discontinuous at the element boundaries (a global Gauss rule is not).
        """
        m, h, kin = self.model.constant, self.hoist, self.kin
        u, ud = traj.state, traj.state_dot
        l, v, a = kin.l, kin.v, kin.a

        def form(x, A, y):  # xᵀ A y at every time (one matrix product, not a triple loop)
            return np.sum((x @ A) * y, axis=1)

        kinetic = (0.5 * h.rho1 * l * form(ud, m["P0"], ud) + h.rho1 * v * form(ud, m["P1"], u)
                   + 0.5 * h.rho1 * v * v / l * form(u, m["P2"], u))
        end, slope = h.tension_parts()  # T1 = τ(a) [T_end + dT l (1 − ξ)]
        strain = 0.5 * h.tension_factor(a) / l * (end * form(u, m["D0"], u)
                                                  + slope * l * form(u, m["D1"], u))
        return kinetic, strain


def discretisation_estimate(traj: Trajectory, Y: np.ndarray, Y_coarse: np.ndarray, e: int,
                            m: int) -> Trajectory:
    """``traj`` on ``e`` elements with the error estimate of its ``Y`` [m] from the run on
    ``m < e`` elements: ``|Y_e − Y_m| / ((e/m)^p − 1)``, ``p`` = :data:`ELEMENT_RATE` (the
    ``truncation`` fields of :class:`~hoistsim.solvers.base.Trajectory`)."""
    error = np.abs(Y - Y_coarse) / ((e / m) ** ELEMENT_RATE - 1.0)
    return replace(traj, truncation=error, truncation_rate=ELEMENT_RATE,
                   truncation_sizes=(e, m))


class DirectSolver:
    """Spectral elements on ξ = x/l from the discrete Lagrangian (docs/theory.md §8)."""

    name = "direct"

    def build(self, hoist: Hoist, kin: Kinematics, settings, initial: InitialState,
              prescribed=None, estimate: bool = True) -> DirectRun:
        """The run; ``estimate=False`` leaves out the run on 2/3 of the elements."""
        return DirectRun(hoist, kin, settings, initial, prescribed, estimate)


SOLVER = DirectSolver()
