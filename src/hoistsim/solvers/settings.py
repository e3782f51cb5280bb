"""The ``[solver]`` table: the numerical settings every solver shares, and the options
of the solvers (:data:`hoistsim.solvers.SOLVERS`), validated where they are defined."""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from typing import Any

from .. import _validate as val
from .._schema import INTEGER_OR_AUTO, NUMBER, STRING, check_ranges, key, keys_of
from ..errors import ParameterError
from . import AUTO_METHOD, AUTO_SOLVERS, SOLVER_METHODS, SOLVERS, option_keys, options_of, readers
from .integrators import INTEGRATORS
from .options import whole

__all__ = ["SolverSettings", "AUTO_MODES", "MAX_AUTO_MODES", "MIN_RTOL"]

#: the smallest ``solver.rtol``: below it the round-off of a run's thousands of steps
#: (about 1e-11 of the sway) is larger than the tolerance
MIN_RTOL = 1e-10
#: ``modes = "auto"``: the basis size a run starts from, and the most it grows to
#: (docs/theory.md §11.2)
AUTO_MODES = 20
MAX_AUTO_MODES = 50


@dataclass(frozen=True, init=False)
class SolverSettings:
    """Numerical settings of a run (every field is a ``[solver]`` key).

    The fields are the settings every solver shares; the options that only one solver
    reads (``formulation``, ``basis``, ``quadrature`` of ``modal``; ``elements``,
    ``order``, ``mesh`` of ``direct``; any registered solver's) are declared by that
    solver's ``Options`` class, given here by keyword like the fields, held in
    :attr:`options` and read as attributes (``settings.elements``; None: that solver's
    own default).  Giving one to a method that does not read it is an error.

    Attributes
    ----------
    modes : int or "auto"
        Number of orders q_i(t): the modal solver's basis size, and the number of true
        modes a direct solution is projected on.  ``"auto"`` (default): the modal solver
        starts from :data:`AUTO_MODES` and, when its truncation estimate exceeds ``rtol``,
        measures the convergence rate on a second basis and runs the size it predicts, up
        to :data:`MAX_AUTO_MODES` (:mod:`hoistsim.analysis.auto_modes`, docs/theory.md
        §11.2); :attr:`n_modes` is the size a run starts from.
    dt : float
        The output interval [s] (``integrator = "auto"``), or the step of Newmark-β.
    integrator : {"auto", "newmark"}
        Error-controlled collocation (default) or fixed-step Newmark-β
        (:mod:`hoistsim.solvers.stepping`).
    t_end : float or None
        End time [s]; None means the end of the motion.
    method : str
        ``"auto"`` (default): the modal solver, handed to the direct one when ``modes =
        "auto"`` cannot bring its truncation estimate within ``rtol``
        (:mod:`hoistsim.analysis.auto_method`); or a solver of
        :data:`hoistsim.solvers.SOLVERS` (``"modal"``, ``"direct"``).
    rtol : float
        Requested accuracy of the sway relative to its largest value; every run checks
        itself against it (:mod:`hoistsim.analysis.accuracy`).
    atol : float or None
        [m] what counts as zero for the error control of ``integrator = "auto"``.
    beta, gamma : float
        Newmark parameters (average acceleration: 1/4, 1/2).
    options : tuple of (str, value)
        The solvers' own options that were given, sorted by name.
    """

    modes: int | str = key("auto", kind=INTEGER_OR_AUTO, bounds=(1, 1000000),
                           why="a modal basis (20 to 50 by default)",
                           help="number of modes (orders q_i), or \"auto\": chosen from "
                                f"rtol, {AUTO_MODES} to {MAX_AUTO_MODES}")
    dt: float = key(0.01, kind=NUMBER, bounds=(1e-12, 1e5),
            why="an output interval", unit="s",
                    help="output interval: samples at k·dt and at t_end (the step of "
                         "integrator = \"newmark\")")
    t_end: float | None = key(None, kind=NUMBER, bounds=(1e-6, 1e8),
            why="a run (three years are 1e8 s)", unit="s",
                              help="end time (default: the end of the motion)")
    method: str = key(AUTO_METHOD, kind=STRING, help="solver; \"auto\": modal, or direct where "
                      "the modal truncation cannot meet rtol", choices=tuple(SOLVER_METHODS))
    integrator: str = key("auto", kind=STRING, help="time integration",
                          choices=tuple(INTEGRATORS))
    rtol: float = key(1e-4, kind=NUMBER, help="requested accuracy of the sway, relative to "
                      "its largest value, or to atol/rtol if that is larger (the self-check "
                      "warns beyond it); 1e-10 to below 1")
    atol: float | None = key(None, kind=NUMBER, bounds=(-1.0, 1.0),
            why="an absolute tolerance of the sway in metres (a tolerance of a "
                "metre is none)",
            unit="m",
                             help="what counts as zero in the sway: an error up to it is "
                                  "accepted (default: rtol/10 times the excitation, initial "
                                  "or load amplitude)")
    beta: float = key(0.25, kind=NUMBER, bounds=(-1.0, 1.0),
            why="Newmark's parameter (1/4 by default)", help="Newmark beta")
    gamma: float = key(0.5, kind=NUMBER, bounds=(-1.0, 1.0),
            why="Newmark's parameter (1/2 by default)", help="Newmark gamma")

    options: tuple[tuple[str, Any], ...] = ()

    def __init__(self, *, options: tuple = (), **values) -> None:
        given = dict(options)
        own = option_keys()
        for name, value in values.items():
            if name in _SHARED:
                continue
            if name not in own:
                raise TypeError(f"SolverSettings() got an unexpected keyword argument {name!r}")
            if value is None:
                given.pop(name, None)
            else:
                given[name] = value
        for name, default in _SHARED.items():
            object.__setattr__(self, name, values.get(name, default))
        object.__setattr__(self, "options", tuple(sorted(given.items())))
        self.__post_init__()

    def __getattr__(self, name: str):
        """A solver's own option (None where it was not given)."""
        if name.startswith("_") or name not in option_keys():
            raise AttributeError(f"'SolverSettings' object has no attribute {name!r}")
        return dict(object.__getattribute__(self, "options")).get(name)

    def __post_init__(self) -> None:
        """Validate the settings (once, where they are made: :meth:`derive` trusts them)."""
        for f in dataclasses.fields(self):  # numpy numbers from Python are numbers
            object.__setattr__(self, f.name, _number(getattr(self, f.name)))
        object.__setattr__(self, "options", tuple((k, _number(v)) for k, v in self.options))
        if self.modes != "auto":
            if isinstance(self.modes, str):
                raise ParameterError(f"`solver.modes` = {self.modes!r} must be a whole number "
                                     ">= 1 or \"auto\"")
            whole("modes", self.modes, 1)
            object.__setattr__(self, "modes", int(self.modes))
        object.__setattr__(self, "dt", val.positive("solver.dt", self.dt, "s"))
        if self.t_end is not None:
            t_end = val.positive("solver.t_end", self.t_end, "s")
            object.__setattr__(self, "t_end", t_end)
            if self.dt > t_end:
                raise ParameterError(f"`solver.dt` = {self.dt:g} s is longer than "
                                     f"`solver.t_end` = {t_end:g} s; use dt <= t_end")
        get_solver_name(self.method)
        solvers = [self.solver_options(name) for name in SOLVERS]  # each checks its own
        if self.integrator not in INTEGRATORS:
            raise ParameterError(
                f"`solver.integrator` = {self.integrator!r} is not known; use "
                + " or ".join(f'"{k}" ({d})' for k, d in INTEGRATORS.items()))
        rtol = val.positive("solver.rtol", self.rtol)
        if rtol >= 1.0:
            raise ParameterError(f"`solver.rtol` = {rtol:g} must be below 1 (it is relative to "
                                 "the largest sway); e.g. rtol = 1e-4")
        if rtol < MIN_RTOL:
            raise ParameterError(
                f"`solver.rtol` = {rtol:g} is below what time integration in double precision "
                "can reach over a run of thousands of steps (its round-off is about 1e-11 of "
                f"the sway, and the self-check could only fail); use rtol >= {MIN_RTOL:g}")
        object.__setattr__(self, "rtol", rtol)
        if self.atol is not None:
            object.__setattr__(self, "atol", val.positive("solver.atol", self.atol, "m"))
        check_ranges(self, "solver")  # after the keys' own checks: theirs say more
        self._check_newmark_values()
        for options in solvers:
            if hasattr(options, "check"):
                options.check(self)
        self._check_solver_keys()

    def solver_options(self, name: str):
        """The options object of solver ``name`` (its defaults where none was given)."""
        cls = options_of(name)
        mine = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in self.options if k in mine})

    def _check_newmark_values(self) -> None:
        """``beta`` in [0, 0.5] and ``gamma`` in [0.5, 1], as floats."""
        beta, gamma = val.finite("solver.beta", self.beta), val.finite("solver.gamma", self.gamma)
        if not 0.0 <= beta <= 0.5:
            raise ParameterError(f"`solver.beta` = {beta:g} must lie in [0, 0.5]; 0.25 is standard")
        if not 0.5 <= gamma <= 1.0:
            raise ParameterError(
                f"`solver.gamma` = {gamma:g} must lie in [0.5, 1]: below 0.5 Newmark adds "
                "negative damping and grows without bound on an undamped system; 0.5 is "
                "standard (no numerical damping)")
        object.__setattr__(self, "beta", beta)
        object.__setattr__(self, "gamma", gamma)

    def reads(self) -> tuple[str, ...]:
        """The solver options ``method`` reads.  ``"auto"`` reads the first solver's, and
        the one it may hand over to only when it may (``modes = "auto"`` and the consistent
        formulation)."""
        def keys(name: str) -> tuple[str, ...]:
            return tuple(keys_of(options_of(name)))

        if self.method != AUTO_METHOD:
            return keys(self.method)
        first, then = AUTO_SOLVERS
        hands_over = self.modes == "auto" and self.formulation != "paper"
        return keys(first) + (keys(then) if hands_over else ())

    def _check_solver_keys(self) -> None:
        """Refuse an option the solver(s) of ``method`` never read."""
        why = ""
        if self.method == AUTO_METHOD:
            why = (" with `solver.modes` given (the modal solver alone runs)"
                   if self.modes != "auto" else " with the printed formulation")
        reads = self.reads()
        for name, value in self.options:
            if name not in reads:
                raise ParameterError(
                    f"`solver.{name}` = {value!r} is not used by method = "
                    f"\"{self.method}\"{why}; remove it or use method = \"{readers(name)[0]}\""
                )

    def check_newmark_keys(self) -> None:
        """Refuse ``beta``/``gamma`` other than the defaults when the integrator is not
        Newmark's (nothing would read them).  Checked on the settings a run uses, after
        every override (a case file's beta with ``--integrator newmark`` is a Newmark run)."""
        for name, default in (("beta", 0.25), ("gamma", 0.5)):
            if self.integrator != "newmark" and getattr(self, name) != default:
                raise ParameterError(
                    f"`solver.{name}` = {getattr(self, name)!r} is read by "
                    f"`solver.integrator` = \"newmark\" alone (it is \"{self.integrator}\", "
                    f"which chooses its steps from rtol); remove {name} or set "
                    "`solver.integrator` = \"newmark\"")

    @property
    def auto_modes(self) -> bool:
        """True when the basis size is chosen from ``rtol`` (``modes = "auto"``)."""
        return self.modes == "auto"

    @property
    def n_modes(self) -> int:
        """The basis size a run starts from (:data:`AUTO_MODES` for ``"auto"``)."""
        return AUTO_MODES if self.modes == "auto" else int(self.modes)

    @property
    def most_modes(self) -> int:
        """The largest basis a run may use (for the memory budget)."""
        return MAX_AUTO_MODES if self.modes == "auto" else int(self.modes)

    def replace(self, **changes) -> SolverSettings:
        """A copy with ``changes`` (None values are ignored), validated again."""
        changes = {k: v for k, v in changes.items() if v is not None}
        return dataclasses.replace(self, **changes) if changes else self

    def derive(self, **changes) -> SolverSettings:
        """A copy with ``changes`` that is *not* validated again: for the settings a run
        derives from validated ones (the modal run of ``method = "auto"``, the direct run it
        hands over to, the smaller basis of an estimate).  A value None removes a solver
        option; the caller answers for the rest."""
        new = copy.copy(self)
        options = dict(self.options)
        for name, value in changes.items():
            if name in _SHARED:
                object.__setattr__(new, name, value)
            elif value is None:
                options.pop(name, None)
            else:
                options[name] = value
        object.__setattr__(new, "options", tuple(sorted(options.items())))
        return new

    @classmethod
    def keys(cls):
        """The ``[solver]`` keys with their units, meanings and defaults: the shared ones,
        then each registered solver's own (read from :data:`~hoistsim.solvers.SOLVERS` at
        each call, so a solver registered later is in the schema too)."""
        shared = keys_of(cls)
        shared["method"] = dataclasses.replace(shared["method"], choices=tuple(SOLVER_METHODS))
        return shared | option_keys()


#: the shared fields -> their defaults
_SHARED = {f.name: f.default for f in dataclasses.fields(SolverSettings) if f.name != "options"}


def get_solver_name(name) -> str:
    if name == AUTO_METHOD:
        return name
    if not isinstance(name, str) or name not in SOLVERS:
        options_of(str(name))  # raises (solver_module), listing the solvers
    return name


def _number(v):
    """A numpy scalar as the Python number it holds; anything else as it is."""
    is_scalar = type(v).__module__ == "numpy" and getattr(v, "shape", None) == ()
    return v.item() if is_scalar else v
