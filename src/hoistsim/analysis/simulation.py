"""The lateral response: a plain driver over the solver plug-ins.

``simulate(case)`` evaluates the prescribed motion on the time grid, lets the case's
solver (:data:`hoistsim.solvers.SOLVERS`) build its model and march, and returns one
frozen :class:`SimulationResult` — with the energy balance computed once, from the
solver's own energy terms — that converts itself to an ``xarray.Dataset``.
"""

from __future__ import annotations

import contextvars
import dataclasses
import math
import threading
from collections.abc import Callable, Mapping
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
from ..solvers.base import Model, Trajectory
from .accuracy import Accuracy, axis_answer, judged, merge_accuracy
from .auto_method import DirectRuns, choose_method, handover_predicted, modal_settings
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
from .summary import peak
from .variables import ENERGY_VARIABLES, spec

__all__ = ["SimulationResult", "Response", "Diagnostics", "RunInfo", "Summary", "simulate"]


@dataclass(frozen=True, kw_only=True)
class Response:
    """The lateral response along the motion (arrays are read-only; time first: ``n_t``
    times, ``n`` modes, ``n_a`` rope points above the conveyance, ``n_d`` fixed depths).

    Attributes
    ----------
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
    mass_displacement_y : (n_t,) [m] or None
        The conveyance's displacement along axis y (solved when a load acts on it).
    load_force : (n_t, 2) [N]
        The lateral force on the conveyance along axes x and y (zeros where none).
    """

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
    mass_displacement_y: np.ndarray | None = None
    load_force: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.load_force is None:
            object.__setattr__(self, "load_force", np.zeros((self.time.size, 2)))
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                value.flags.writeable = False


@dataclass(frozen=True, kw_only=True)
class Diagnostics:
    """What the run says of its own answer.

    Attributes
    ----------
    energy : EnergyHistory or None
        The energy balance (None for the printed formulation, which has none).  With loads
        on axis y, the sum of the two axes' energies (each balances on its own,
        docs/loads.md §4).
    mass_displacement_error : (n_t,) [m] or None
        The integrator's estimate of the error of ``mass_displacement``.
    accuracy : Accuracy
        The self-check: its error estimates against ``solver.rtol`` and the warnings (with
        loads on axis y, the worse of the two axes').
    """

    energy: EnergyHistory | None
    mass_displacement_error: np.ndarray | None
    accuracy: Accuracy


@dataclass(frozen=True, kw_only=True)
class RunInfo:
    """What was run: the case, the settings actually used, and the solver's own objects.

    Attributes
    ----------
    case : Case
        The case that was run (with the settings actually used in ``case.solver``).
    method : str
        The solver of the answer (``"modal"``, ``"direct"``, ...).
    method_asked : str
        ``solver.method`` as given (``"auto"``, ...).
    method_choice, modes_choice : str
        What ``method = "auto"`` and ``modes = "auto"`` did (``"given"`` otherwise).
    modes : int
        The number of orders q_i.
    dt : float
        The output interval [s].
    t_end : float
        The run's end [s].
    beta, gamma : float
        The parameters of the integrator that produced the answer.
    initial : str
        The kind of the initial state.
    field_points : int
        Points ξ of the stored field (0: none).
    solver : Mapping
        What the solver and its integrator report of the run (formulation, basis, elements,
        steps, ...: ``Model.description`` and ``Trajectory.integrator``).
    model : Model
        The solver's model, which evaluates the field from ``trajectory``.
    trajectory : Trajectory
        The solver's own state and its rates.
    axis_y : (Kinematics, Model, Trajectory) or None
        The solution of axis y (its kinematics carry its loads).
    """

    case: Case
    method: str
    method_asked: str
    method_choice: str
    modes_choice: str
    modes: int
    dt: float
    t_end: float
    beta: float
    gamma: float
    initial: str
    field_points: int
    solver: Mapping[str, Any] = field(default_factory=dict)
    model: Model = field(repr=False, compare=False)
    trajectory: Trajectory = field(repr=False, compare=False)
    axis_y: tuple | None = field(default=None, repr=False, compare=False)

    def attributes(self) -> dict[str, Any]:
        """The settings used, flat (the NetCDF attributes ``solver_*``)."""
        return {"method": self.method, "modes": self.modes, "dt": self.dt,
                "t_end": self.t_end, "beta": self.beta, "gamma": self.gamma,
                "modes_choice": self.modes_choice, "method_choice": self.method_choice,
                "method_asked": self.method_asked, "initial": self.initial,
                "field_points": self.field_points, **self.solver}


@dataclass(frozen=True, kw_only=True)
class Summary:
    """The engineering summary of one run: what a sweep tabulates, a report prints and the
    CLI echoes (the names and SI units of :data:`~hoistsim.analysis.variables.VARIABLES`).

    Attributes
    ----------
    max_mass_displacement, time_of_max, length_at_max : float [m], [s], [m]
        The largest ``|Y|`` on axis x (refined between samples), when, and the rope length
        then.
    max_mass_displacement_y, time_of_max_y, length_at_max_y : float [m], [s], [m]
        The same on axis y (0, and the run's start, when nothing loads it).
    max_rope_displacement : float [m]
        The largest ``|y|`` of the rope points above the conveyance (NaN: none paid out).
    max_energy, time_of_max_energy : float [J], [s]
        The largest vibration energy and when (NaN: the formulation has no energy).
    n_crossings : int
    first_crossing_time, first_crossing_length : float [s], [m]
        The first resonance crossing (NaN: none).
    """

    max_mass_displacement: float
    time_of_max: float
    length_at_max: float
    max_mass_displacement_y: float
    time_of_max_y: float
    length_at_max_y: float
    max_rope_displacement: float
    max_energy: float
    time_of_max_energy: float
    n_crossings: int
    first_crossing_time: float
    first_crossing_length: float

    def as_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


@dataclass(frozen=True, kw_only=True)
class SimulationResult:
    """The lateral response of a hoist along its motion, what the run says of it, and what
    was run: ``SimulationResult(response=..., diagnostics=..., run=...)``.

    The response's arrays (``time``, ``q``, ``mass_displacement``, ...), the diagnostics
    (``energy``, ``accuracy``, ``mass_displacement_error``) and the run's record
    (``case``, ``model``, ``trajectory``, ``axis_y``) are also read as attributes of the
    result; ``settings`` is the run's record as a flat dict (the NetCDF attributes).
    """

    response: Response
    diagnostics: Diagnostics
    run: RunInfo
    #: the second conveyance of a ``[partner]`` pair, on the same time grid (None: one)
    partner: SimulationResult | None = None

    def __post_init__(self) -> None:
        check_finite(self)  # a non-finite response is an error naming its likely cause

    def __getattr__(self, name: str):
        for part in ("response", "diagnostics", "run"):
            try:
                obj = object.__getattribute__(self, part)
            except AttributeError:
                break
            if name in _FIELDS[part]:
                return getattr(obj, name)
        raise AttributeError(f"'SimulationResult' object has no attribute {name!r}")

    @property
    def settings(self) -> dict[str, Any]:
        """The settings actually used, flat (NetCDF attributes ``solver_*``)."""
        return self.run.attributes()

    def summary(self) -> Summary:
        """The engineering summary (peaks refined between samples, :func:`peak`)."""
        t, k = self.time, self.kin
        Y, tY = peak(t, self.mass_displacement)
        if self.mass_displacement_y is None:
            Yy, tYy = 0.0, float(t[0])
        else:
            Yy, tYy = peak(t, self.mass_displacement_y)
        above = self.displacement_above_mass
        E = self.energy
        first = self.crossings[0] if self.crossings else None
        return Summary(
            max_mass_displacement=Y, time_of_max=tY,
            length_at_max=float(np.interp(tY, t, k.l)),
            max_mass_displacement_y=Yy, time_of_max_y=tYy,
            length_at_max_y=float(np.interp(tYy, t, k.l)),
            max_rope_displacement=(float(np.nanmax(np.abs(above))) if np.isfinite(above).any()
                                   else math.nan),
            max_energy=math.nan if E is None else float(E.energy.max()),
            time_of_max_energy=math.nan if E is None else float(t[np.argmax(E.energy)]),
            n_crossings=len(self.crossings),
            first_crossing_time=math.nan if first is None else first.time,
            first_crossing_length=math.nan if first is None else first.length,
        )

    @property
    def reliable(self) -> bool:
        """True when the self-check is within the tolerance (of both conveyances of a pair)."""
        return self.accuracy.reliable and (self.partner is None or self.partner.reliable)

    @property
    def status(self) -> str:
        """``"success"``, or ``"unreliable"`` when the self-check is over the tolerance (of
        either conveyance of a pair)."""
        return "success" if self.reliable else "unreliable"

    @property
    def message(self) -> str:
        """What the self-check found, in words."""
        if self.reliable:
            return "The run reached t_end within the requested accuracy."
        return " ".join(w[0].upper() + w[1:] + "." for w in self.warnings)

    @property
    def warnings(self) -> tuple[str, ...]:
        """The self-check's warnings (empty when the run is within its tolerance); a
        partner's begin "partner: "."""
        own = self.accuracy.warnings
        return own if self.partner is None else own + tuple(
            f"partner: {w}" for w in self.partner.warnings)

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
        :func:`hoistsim.app.io.write_netcdf` writes without xarray); for a pair, every
        variable on a leading ``conveyance`` dimension (``"1"``, ``"partner"``)."""
        if self.partner is None:
            return self._own_spec()
        from .pair import pair_spec

        return pair_spec(self._own_spec(), self.partner._own_spec(), self)

    def _own_spec(self):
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


_FIELDS = {part: {f.name for f in dataclasses.fields(cls)}
           for part, cls in (("response", Response), ("diagnostics", Diagnostics),
                             ("run", RunInfo))}


def simulate(
    case: Case,
    *,
    settings=None,
    method: str | None = None,
    modes: int | str | None = None,
    dt: float | None = None,
    integrator: str | None = None,
    rtol: float | None = None,
    progress: bool | None = None,
    budget: Callable | None = None,
    **options,
) -> SimulationResult:
    """Lateral response of the hoist in ``case`` along its motion.

    Parameters
    ----------
    case : Case
    settings : SolverSettings, optional
        The settings to run, already validated (what the command line resolves from the
        case file and its options); default ``case.solver`` with the overrides below.
    method : str, optional
        ``"auto"`` (default: modal, handed to direct where the modal truncation cannot meet
        ``rtol``, docs/theory.md §11.3), ``"modal"`` (Galerkin on time-varying modes),
        ``"direct"`` (spectral elements on ξ = x/l, docs/theory.md §8) or any solver of
        :data:`hoistsim.solvers.SOLVERS`.  Overrides ``solver.method``.
    modes : int or "auto", optional
        Overrides ``solver.modes``: the number of orders q_i (the modal basis size; the
        true modes a direct field is projected on).
    dt : float, optional
        Overrides ``solver.dt`` [s].
    integrator : {"auto", "newmark"}, optional
        Overrides ``solver.integrator`` (:mod:`hoistsim.solvers.stepping`).
    rtol : float, optional
        Overrides ``solver.rtol``, the requested accuracy relative to max|Y|.
    progress : bool or None
        Show a progress bar on stderr; None: only on a terminal.
    budget : callable, optional
        ``budget(case, settings)`` refuses a run over the memory budget (the command line
        passes its own memory option); default: the memory this process may use, so
        that ``simulate(case, dt=1e-9)`` is a ParameterError naming ``solver.dt``, not a
        MemoryError.
    **options
        A solver's own options, overriding the case file's: ``formulation``, ``basis``,
        ``quadrature`` (modal), ``elements``, ``order``, ``mesh`` (direct).
    """
    overrides = dict(method=method, modes=modes, dt=dt, integrator=integrator, rtol=rtol,
                     **options)
    if settings is None:
        settings = case.solver.replace(**overrides)
        settings.check_newmark_keys()
    elif any(v is not None for v in overrides.values()):
        raise TypeError("simulate() takes `settings` or overrides of them, not both")
    case = case.derive(solver=settings)
    (budget or check_api_run)(case, settings)
    if case.partner is not None:  # two independent hoists on one grid (docs/pair.md §2)
        from .pair import split

        first, second = split(case)
        one, two = concurrently(
            lambda: simulate(first, settings=settings, progress=progress, budget=budget),
            lambda: simulate(second, settings=settings, progress=False, budget=budget))
        return dataclasses.replace(one, run=dataclasses.replace(one.run, case=case),
                                   partner=two)
    auto, asked = settings.auto_modes, settings
    method_auto = settings.method == AUTO_METHOD
    if method_auto:  # the modal run first; the direct options wait for a hand-over
        settings = modal_settings(settings)
    settings = settings.derive(modes=settings.n_modes)  # a whole number from here on
    case = case.derive(solver=settings)
    solver = get_solver(settings.method)
    time = case.time_grid()
    loads = prepare_loads(case.loads, case.hoist, case.motion)
    check_pulses(loads, settings)
    check_resolution(case, loads, settings)
    check_load_sizes(case.hoist, case.motion(time), loads)

    def run_with(name, s, estimate=True):
        return _solve(case.derive(solver=s), s, get_solver(name), time, loads, progress,
                      estimate)

    chosen = direct = None
    if method_auto and auto and settings.formulation != "paper" and handover_predicted(
            case.hoist, case.motion(time).length, settings.rtol):  # docs/theory.md §11.3
        chosen = choose_method(case.hoist, settings, None, auto, run_with, asked)
        if isinstance(chosen, DirectRuns):  # the prediction did not hold
            chosen, direct = None, chosen
    if chosen is None:
        (x, y), settings, note = _first_run(case, settings, solver, auto, run_with)
        case = case.derive(solver=settings)
        name, method_note, tried = solver.name, "", ()
        if method_auto:  # docs/theory.md §11.3
            chosen = choose_method(case.hoist, settings, (x, y), auto, run_with, asked,
                                   direct)
    if chosen is not None:
        (x, y), name, settings, method_note, tried = chosen
        case = case.derive(solver=settings)
        if name == "direct" and auto:  # the modal run's story is not this answer's
            note = _projected(settings.modes, name)

    idle = idle_pulses(loads, float(time[-1]))  # a load the run leaves out: not the case's
    return _result(case, settings, name, *x, y, modes_note=note, method_note=method_note,
                   asked=asked.method, tried=tried, extra_warnings=idle)


#: set in the second thread of :func:`concurrently`: its run stops at the next step
_CANCEL: contextvars.ContextVar[threading.Event | None] = contextvars.ContextVar(
    "hoistsim_cancel", default=None)


class Cancelled(Exception):
    """The run of a second thread stopped because the first failed or was interrupted."""


def concurrently(first: Callable[[], Any], second: Callable[[], Any]) -> tuple[Any, Any]:
    """``(first(), second())`` with ``second`` in a daemon thread (the two hoists of a pair
    are independent: numpy's kernels release the GIL, so two cores do both in ~0.7 of the
    time of one after the other, benchmarks/bench_pair.py).  If ``first`` fails or is
    interrupted (Ctrl-C, SIGTERM), ``second`` is cancelled at its next step and the failure
    raised; a failure of ``second`` is raised as it was."""
    cancel = threading.Event()
    box: dict[str, Any] = {}
    context = contextvars.copy_context()

    def run() -> None:
        _CANCEL.set(cancel)
        try:
            box["value"] = second()
        except BaseException as err:  # carried to the calling thread
            box["error"] = err

    worker = threading.Thread(target=context.run, args=(run,), daemon=True,
                              name="hoistsim-partner")
    worker.start()
    try:
        one = first()
        while worker.is_alive():
            worker.join(0.05)  # short waits: a signal reaches this thread between them
    except BaseException:
        cancel.set()
        raise
    if "error" in box:
        raise box["error"]
    return one, box["value"]


def _first_run(case, settings, solver, auto: bool, run_with):
    """The run of ``settings`` (for ``modes = "auto"`` the basis it chooses, docs/theory.md
    §11.2): ``((x, y), settings, modes note)``."""
    axes = run_with(solver.name, settings)
    if auto and solver.name == "modal":
        return choose_modes(case.hoist, settings, axes, lambda s: run_with("modal", s))
    return axes, settings, _projected(settings.modes, solver.name) if auto else ""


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
    cancel = _CANCEL.get()
    if cancel is not None:  # the second thread of a pair: stop when the first has failed
        shown = update

        def update(n_done: int) -> None:
            if cancel.is_set():
                raise Cancelled("the run of the pair's other conveyance failed")
            if shown is not None:
                shown(n_done)
    try:
        traj = model.integrate(progress=update)
    finally:
        close()
    return kin, model, traj


def _result(case: Case, settings, name: str, kin: Kinematics, model, traj,
            y=None, modes_note: str = "", method_note: str = "",
            asked: str | None = None, tried=(), extra_warnings=()) -> SimulationResult:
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
    if extra_warnings:
        accuracy = dataclasses.replace(accuracy, warnings=accuracy.warnings + extra_warnings)
    omega = modified_frequencies(case.hoist, kin.l, settings.modes, accel=kin.a)
    response = Response(
        time=time, kin=kin, omega=omega, q=q, q_dot=q_dot, mode_at_mass=phi,
        mass_displacement=Y, above_mass=above,
        displacement_above_mass=_at(model, traj, 1.0 - above[None, :] / kin.l[:, None]),
        depths=depths, displacement_at_depth=_at(model, traj, depths[None, :] / kin.l[:, None]),
        crossings=resonance_crossings(time, kin.l, omega, case.excitation.frequencies),
        mass_displacement_y=Y_y, load_force=forces)
    run = RunInfo(case=case, method=name, method_asked=asked or name,
                  method_choice=method_note or "given", modes_choice=modes_note or "given",
                  modes=settings.modes, dt=settings.dt, t_end=float(time[-1]),
                  beta=traj.beta, gamma=traj.gamma, initial=case.initial.kind,
                  field_points=case.output.field_points,
                  solver={**model.description, **traj.integrator}, model=model,
                  trajectory=traj, axis_y=y)
    return SimulationResult(
        response=response,
        diagnostics=Diagnostics(energy=energy, mass_displacement_error=Y_error,
                                accuracy=accuracy),
        run=run)


def _at(model, traj: Trajectory, xi: np.ndarray) -> np.ndarray:
    """y at relative positions ``xi (n_t, n_x)``; NaN outside the rope (ξ < 0 or ξ > 1)."""
    nt = traj.state.shape[0]
    xi = np.broadcast_to(np.asarray(xi, dtype=float), (nt, np.shape(xi)[-1]))
    inside = (xi >= -1e-12) & (xi <= 1.0 + 1e-12)
    y = model.displacement(traj, np.clip(xi, 0.0, 1.0))
    return np.where(inside, y, np.nan)
