"""The lateral response: a plain driver over the solver plug-ins.

``simulate(case)`` evaluates the prescribed motion on the time grid, lets the case's
solver (:data:`hoistsim.solvers.SOLVERS`) build its model and march, and returns one
frozen :class:`SimulationResult` — with the energy balance computed once, from the
solver's own energy terms — that converts itself to an ``xarray.Dataset``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._version import __version__
from ..model.excitation import NoExcitation
from ..model.initial import InitialState
from ..model.kinematics import Kinematics, Prescribed
from ..model.loads import axis_loads, prepare_loads
from ..model.spectrum import modified_frequencies
from ..solvers import AUTO_METHOD, get_solver
from ..solvers.base import Trajectory
from .accuracy import Accuracy, axis_answer, judged, merge_accuracy
from .auto_method import choose_method, modal_settings
from .auto_modes import choose_modes
from .budget import check_api_run
from .case import Case
from .energy import EnergyHistory, add_energies
from .progress import progress_bar
from .resonance import Crossing, resonance_crossings
from .sanity import (
    check_finite,
    check_load_sizes,
    check_pulses,
    check_resolution,
    idle_pulses,
)
from .variables import ENERGY_VARIABLES, spec

__all__ = ["SimulationResult", "simulate"]


@dataclass(frozen=True)
class SimulationResult:
    """The lateral response of a hoist along its motion (arrays are read-only).

    Shapes: time first. ``n_t`` times, ``n`` modes, ``n_a`` rope points above the
    conveyance, ``n_d`` fixed depths.

    Attributes
    ----------
    case : Case
        The case that was run (with the settings actually used in ``case.solver``).
    time : (n_t,) [s]
    kin : Kinematics
        Rope length [m], velocity [m/s], acceleration [m/s²], jerk, excitation e [m].
    omega : (n_t, n) [rad/s]
        Frozen natural frequencies (modified method with a(t)) — the paper's ω_i(t).
    q, q_dot : (n_t, n) [m], [m/s]
        Generalised coordinates and their rates (for the direct solver: the projection of
        its field on the true modes).
    mode_at_mass : (n_t, n)
        ``U_i(l(t), t)``: the weight of each order in the conveyance's displacement.
    mass_displacement : (n_t,) [m]
        ``Y(t) = y(l(t), t)`` along axis x, the plane of the head sheave (where e(t) acts).
    above_mass : (n_a,) [m]
    displacement_above_mass : (n_t, n_a) [m]
        ``y(l(t) − d, t)``; NaN while the point is not yet paid out (l < d).
    depths : (n_d,) [m]
    displacement_at_depth : (n_t, n_d) [m]
        ``y(x_d, t)`` at fixed depths; NaN where the rope does not reach (x_d > l).
    crossings : tuple of Crossing
        Where ω_i(t) crosses an excitation frequency.
    energy : EnergyHistory or None
        The energy balance (None for the printed formulation, which has none).
    mass_displacement_error : (n_t,) [m] or None
        The integrator's estimate of the error of ``mass_displacement``.
    accuracy : Accuracy
        The run's self-check: its error estimates against ``solver.rtol`` and the warnings.
    settings : dict
        Solver settings actually used (NetCDF attributes ``solver_*``).
    model : Model
        The solver's model, which evaluates the field from ``trajectory``.
    trajectory : Trajectory
        The solver's own state and its rates.
    mass_displacement_y : (n_t,) [m] or None
        The conveyance's displacement along axis y (solved when a load acts on it).
    load_force : (n_t, 2) [N]
        The lateral force on the conveyance along axes x and y (zeros where none).
    axis_y : (Kinematics, Model, Trajectory) or None
        The solution of axis y (its kinematics carry its loads).

    With loads on axis y, ``energy`` is the sum of the two axes' energies (each balances on
    its own, docs/loads.md §4) and ``accuracy`` the worse of their self-checks.
    """

    case: Case
    time: np.ndarray
    kin: Kinematics
    omega: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    mode_at_mass: np.ndarray
    mass_displacement: np.ndarray
    above_mass: np.ndarray
    displacement_above_mass: np.ndarray
    depths: np.ndarray
    displacement_at_depth: np.ndarray
    crossings: tuple[Crossing, ...]
    energy: EnergyHistory | None
    mass_displacement_error: np.ndarray | None
    accuracy: Accuracy
    settings: dict
    model: Any = field(repr=False, compare=False)
    trajectory: Trajectory = field(repr=False, compare=False)
    mass_displacement_y: np.ndarray | None = None
    load_force: np.ndarray | None = None
    axis_y: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.load_force is None:
            object.__setattr__(self, "load_force", np.zeros((self.time.size, 2)))
        for name in ("time", "omega", "q", "q_dot", "mode_at_mass", "mass_displacement",
                     "above_mass", "displacement_above_mass", "depths", "displacement_at_depth",
                     "mass_displacement_y", "load_force"):
            if getattr(self, name) is not None:
                getattr(self, name).flags.writeable = False
        check_finite(self)  # a non-finite response is an error naming its likely cause

    @property
    def status(self) -> str:
        """``"success"``, or ``"unreliable"`` when the self-check is over the tolerance."""
        return "success" if self.accuracy.reliable else "unreliable"

    @property
    def message(self) -> str:
        """What the self-check found, in words."""
        if self.accuracy.reliable:
            return "The run reached t_end within the requested accuracy."
        return " ".join(w[0].upper() + w[1:] + "." for w in self.accuracy.warnings)

    @property
    def warnings(self) -> tuple[str, ...]:
        """The self-check's warnings (empty when the run is within its tolerance)."""
        return self.accuracy.warnings

    @property
    def mode_contribution(self) -> np.ndarray:
        """Each order's part of the conveyance's displacement, ``U_i(l) q_i`` ``(n_t, n)`` [m]."""
        return self.mode_at_mass * self.q

    def displacement(self, xi) -> np.ndarray:
        """The rope's displacement ``y`` [m] at relative positions ``xi = x/l``.

        Parameters
        ----------
        xi : (n_x,) or (n_t, n_x) array
            Positions as a fraction of the current length; NaN is returned outside
            ``0 <= xi <= 1`` (a point not paid out).

        Returns
        -------
        (n_t, n_x) ndarray [m]
        """
        xi = np.asarray(xi, dtype=float)
        if xi.ndim == 1:
            xi = np.broadcast_to(xi, (self.time.size, xi.size))
        return _at(self.model, self.trajectory, xi)

    def field(self, n_points: int = 51) -> tuple[np.ndarray, np.ndarray]:
        """``y(x, t)`` on ``n_points`` equally spaced ``ξ = x/l``: ``(xi, (n_t, n_points))``."""
        xi = np.linspace(0.0, 1.0, n_points)
        return xi, self.displacement(xi)

    def to_xarray(self):
        """The result as an ``xarray.Dataset`` with units and long names (the NetCDF contract)."""
        return self.to_spec().to_xarray()

    def to_spec(self):
        """The variables of :meth:`to_xarray` before they are a dataset (what
        :func:`hoistsim.app.io.write_netcdf` writes without xarray)."""
        k = self.kin
        data = {
            "length": k.l, "velocity": k.v, "acceleration": k.a, "jerk": k.jerk,
            "excitation": k.e, "omega": self.omega, "q": self.q, "q_dot": self.q_dot,
            "mode_contribution": self.mode_contribution,
            "mass_displacement": self.mass_displacement,
            "displacement_above_mass": self.displacement_above_mass,
            "load_force": self.load_force,
        }
        if self.mass_displacement_y is not None:
            data["mass_displacement_y"] = self.mass_displacement_y
        coords = {"time": self.time, "mode": np.arange(1, self.q.shape[1] + 1),
                  "above_mass": self.above_mass, "axis": np.array(["x", "y"])}
        if self.depths.size:
            coords["depth"] = self.depths
            data["displacement_at_depth"] = self.displacement_at_depth
        if self.energy is not None:
            energy = self.energy.variables()
            data.update({name: energy[name] for name in ENERGY_VARIABLES})
        if self.mass_displacement_error is not None:
            data["mass_displacement_error"] = self.mass_displacement_error
        data["accuracy_claimed"] = judged(self.time, k.l, self.case.hoist.L).astype(np.int8)
        n_field = self.case.output.field_points
        if n_field:
            coords["xi"], data["field"] = self.field(n_field)
        attrs = {
            "title": "hoistsim lateral response",
            "hoistsim_version": __version__,
            "case_file": self.case.source_text(),
            "case_path": str(self.case.path or ""),
            "status": self.status,
            "message": self.message,
            "crossings": "; ".join(
                f"mode {c.mode} at t = {c.time:.3f} s, l = {c.length:.2f} m" for c in self.crossings
            ),
        }
        attrs.update({f"solver_{key}": val for key, val in self.settings.items()})
        attrs.update(self.accuracy.attributes())
        return spec(data, coords, attrs)

    def plot(self, kind: str = "response", ax=None, path=None):
        """Draw the result (``kind``: "response" Fig. 5, "coordinates" Fig. 6, "energy"
        Fig. 7, "envelope"); ``ax`` an Axes (or the panels) to draw into, ``path`` to save.
        Returns the figure."""
        from ..app.plots import envelope, fig5_response, fig6_coordinates, fig7_energy

        draw = {"response": fig5_response, "coordinates": fig6_coordinates,
                "energy": lambda r, **kw: fig7_energy(r.energy, **kw), "envelope": envelope}[kind]
        return draw(self, path=path, ax=ax)


def simulate(
    case: Case,
    *,
    method: str | None = None,
    formulation: str | None = None,
    basis: str | None = None,
    modes: int | None = None,
    dt: float | None = None,
    elements: int | None = None,
    order: int | None = None,
    integrator: str | None = None,
    rtol: float | None = None,
    progress: bool | None = None,
) -> SimulationResult:
    """Lateral response of the hoist in ``case`` along its motion.

    Parameters
    ----------
    case : Case
    method : str, optional
        ``"auto"`` (default: modal, handed to direct where the modal truncation cannot meet
        ``rtol``, docs/theory.md §11.3), ``"modal"`` (Galerkin on time-varying modes) or
        ``"direct"`` (spectral elements on ξ = x/l, docs/theory.md §8).  Overrides
        ``solver.method``.
    formulation, basis : str, optional
        Modal only; override ``solver.formulation`` / ``solver.basis``.
    modes : int, optional
        Overrides ``solver.modes``: the number of orders q_i (the modal basis size; the
        true modes a direct field is projected on).
    dt : float, optional
        Overrides ``solver.dt`` [s].
    elements, order : int, optional
        Direct only: spectral elements and their polynomial order.
    integrator : {"auto", "newmark"}, optional
        Overrides ``solver.integrator`` (:mod:`hoistsim.solvers.stepping`).
    rtol : float, optional
        Overrides ``solver.rtol``, the requested accuracy relative to max|Y|.
    progress : bool or None
        Show a progress bar on stderr; None: only on a terminal.
    """
    settings = case.solver.replace(method=method, formulation=formulation, basis=basis,
                                   modes=modes, dt=dt, elements=elements, order=order,
                                   integrator=integrator, rtol=rtol)
    settings.check_newmark_keys()
    check_api_run(case.replace(solver=settings), settings)  # no MemoryError from Python
    auto, asked = settings.auto_modes, settings
    method_auto = settings.method == AUTO_METHOD
    if method_auto:  # the modal run first; the direct options wait for a hand-over
        settings = modal_settings(settings)
    settings = settings.replace(modes=settings.n_modes)  # a whole number from here on
    case = case.replace(solver=settings)
    solver = get_solver(settings.method)
    time = case.time_grid()
    loads = prepare_loads(case.loads, case.hoist, case.motion)
    check_pulses(loads, settings)
    check_resolution(case, loads, settings)
    check_load_sizes(case.hoist, case.motion(time), loads)

    def run_with(name, s, estimate=True):
        return _solve(case.replace(solver=s), s, get_solver(name), time, loads, progress,
                      estimate)

    x, y = _solve(case, settings, solver, time, loads, progress)
    note = ""
    if auto and solver.name == "modal":  # docs/theory.md §11.2
        (x, y), settings, note = choose_modes(case.hoist, settings, (x, y),
                                              lambda s: run_with("modal", s))
        case = case.replace(solver=settings)
    elif auto:
        note = _projected(settings.modes, solver.name)
    name, method_note, tried = solver.name, "", ()
    if method_auto:  # docs/theory.md §11.3
        (x, y), name, settings, method_note, tried = choose_method(
            case.hoist, settings, (x, y), auto, run_with, asked)
        case = case.replace(solver=settings)
        if name == "direct" and auto:  # the modal run's story is not this answer's
            note = _projected(settings.modes, name)

    res = _result(case, settings, name, *x, y, modes_note=note, method_note=method_note,
                  asked=asked.method, tried=tried)
    idle = idle_pulses(loads, float(time[-1]))
    if idle:  # a load the run leaves out: the answer is not the case's
        res = dataclasses.replace(res, accuracy=dataclasses.replace(
            res.accuracy, warnings=res.accuracy.warnings + idle))
    return res


def _projected(n: int, name: str) -> str:
    """``solver_modes_choice`` of a field that is projected on the true modes."""
    return f'"auto": {n} (the true modes a {name} field is projected on)'


def _solve(case, settings, solver, time, loads, progress, estimate=True):
    """Both horizontal axes: ``(x, y)`` with y None when nothing loads it."""
    x = _solve_axis(case, settings, solver, time,
                    Prescribed(case.motion, case.excitation, axis_loads(loads, "x")),
                    case.initial, progress, estimate=estimate)
    y = None
    if axis_loads(loads, "y"):  # the same problem, no excitation, at rest (docs/loads.md §7)
        y = _solve_axis(case, settings, solver, time,
                        Prescribed(case.motion, NoExcitation(), axis_loads(loads, "y")),
                        InitialState(), progress, " (axis y)", estimate)
    return x, y


def _solve_axis(case, settings, solver, time, prescribed, initial, progress, what="",
                estimate=True):
    """Build and integrate one horizontal axis: ``(kin, model, trajectory)``."""
    kin = prescribed(time)
    case.hoist.check_length("motion length", kin.l)
    case.hoist.check_acceleration("motion acceleration", kin.a)
    model = solver.build(case.hoist, kin, settings, initial, prescribed, estimate)
    update, close = progress_bar(model.n_work, progress, f"hoistsim {solver.name}{what}")
    try:
        traj = model.integrate(progress=update)
    finally:
        close()
    return kin, model, traj


def _result(case: Case, settings, name: str, kin: Kinematics, model, traj,
            y=None, modes_note: str = "", method_note: str = "",
            asked: str | None = None, tried=()) -> SimulationResult:
    """The frozen result of a finished integration, with its energy and self-check."""
    time = kin.time
    q, q_dot, phi = model.orders(traj)
    above = np.asarray(case.output.above_mass, dtype=float)
    depths = np.asarray(case.output.depths, dtype=float)
    Y, Y_error, energy, accuracy = axis_answer(case, settings, kin, model, traj, modes_note,
                                                name, tried)
    Y_y, forces = None, np.stack([kin.F, np.zeros_like(kin.F)], axis=1)
    if y is not None:
        Y_y, _, energy_y, accuracy_y = axis_answer(case, settings, *y, modes_note, name,
                                                    tried)
        forces[:, 1] = y[0].F
        energy = add_energies(energy, energy_y)
        accuracy = merge_accuracy(accuracy, accuracy_y)
    omega = modified_frequencies(case.hoist, kin.l, settings.modes, accel=kin.a)
    description = {"method": name, "modes": settings.modes, "dt": settings.dt,
                   "t_end": float(time[-1]), "beta": traj.beta, "gamma": traj.gamma,
                   "modes_choice": modes_note or "given",
                   "method_choice": method_note or "given", "method_asked": asked or name,
                   "initial": case.initial.kind,
                   "field_points": case.output.field_points,
                   **model.description, **traj.integrator}
    return SimulationResult(
        case, time, kin, omega, q, q_dot, phi, Y, above,
        _at(model, traj, 1.0 - above[None, :] / kin.l[:, None]), depths,
        _at(model, traj, depths[None, :] / kin.l[:, None]),
        resonance_crossings(time, kin.l, omega, case.excitation.frequencies),
        energy, Y_error, accuracy, description, model, traj, Y_y, forces, y,
    )


def _at(model, traj: Trajectory, xi: np.ndarray) -> np.ndarray:
    """y at relative positions ``xi (n_t, n_x)``; NaN outside the rope (ξ < 0 or ξ > 1)."""
    nt = traj.state.shape[0]
    xi = np.broadcast_to(np.asarray(xi, dtype=float), (nt, np.shape(xi)[-1]))
    inside = (xi >= -1e-12) & (xi <= 1.0 + 1e-12)
    y = model.displacement(traj, np.clip(xi, 0.0, 1.0))
    return np.where(inside, y, np.nan)
