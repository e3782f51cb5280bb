"""The ``[solver]`` table: numerical settings, validated where they are defined."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .. import _validate as val
from .._schema import INTEGER, INTEGER_OR_AUTO, NUMBER, STRING, key, keys_of
from ..errors import ParameterError
from . import AUTO_METHOD, SOLVER_METHODS, SOLVERS, get_solver
from .integrators import INTEGRATORS

__all__ = ["SolverSettings", "FORMULATIONS", "BASES", "MESHES", "AUTO_MODES", "MAX_AUTO_MODES"]

#: ``modes = "auto"``: the basis size a run starts from, and the most it grows to
#: (docs/theory.md §11.2)
#: the smallest ``solver.rtol``: below it the round-off of a run's thousands of steps
#: (about 1e-11 of the sway) is larger than the tolerance
MIN_RTOL = 1e-10
AUTO_MODES = 20
MAX_AUTO_MODES = 50

#: modal formulations and bases: value -> what it means
FORMULATIONS = {"consistent": "the weak form, default", "paper": "Eq. (23) as printed"}
BASES = {"true": "time-varying true modes, default", "amm": "assumed modes"}
#: direct meshes: value -> what it means (hoistsim.solvers.direct.model)
MESHES = {"graded": "finer toward the conveyance (travel time and geometric), default",
          "uniform": "equal elements in x/l"}


@dataclass(frozen=True, kw_only=True)
class SolverSettings:
    """Numerical settings of a run (every field is a ``[solver]`` key).

    Options that only one solver reads (``formulation``, ``basis``, ``quadrature`` for
    ``modal``; ``elements``, ``order`` for ``direct``) default to None, meaning that
    solver's own default; giving one to a solver that does not read it is an error.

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
    formulation : {"consistent", "paper"} or None
        Modal: the weak form (default) or the printed Eq. (23) (docs/theory.md §6–§7).
    basis : {"true", "amm"} or None
        Modal, consistent formulation: true modes (default) or assumed modes.
    rtol : float
        Requested accuracy of the sway relative to its largest value; every run checks
        itself against it (:mod:`hoistsim.analysis.accuracy`).
    atol : float or None
        [m] what counts as zero for the error control of ``integrator = "auto"``.
    beta, gamma : float
        Newmark parameters (average acceleration: 1/4, 1/2).
    quadrature : int or None
        Modal: Gauss–Legendre points along the rope (default 2·modes + 12).
    elements, order : int or None
        Direct: number of spectral elements (16) and their polynomial order (6).
    mesh : {"graded", "uniform"} or None
        Direct: element ends graded toward the conveyance, half by the wave travel time and
        half geometrically (default; docs/theory.md §8.1), or uniform in ξ = x/l.
    """

    modes: int | str = key("auto", kind=INTEGER_OR_AUTO,
                           help="number of modes (orders q_i), or \"auto\": chosen from "
                                f"rtol, {AUTO_MODES} to {MAX_AUTO_MODES}")
    dt: float = key(0.01, kind=NUMBER, unit="s",
                    help="output interval (the step of integrator = \"newmark\")")
    t_end: float | None = key(None, kind=NUMBER, unit="s",
                              help="end time (default: the end of the motion)")
    method: str = key(AUTO_METHOD, kind=STRING, help="solver; \"auto\": modal, or direct where "
                      "the modal truncation cannot meet rtol", choices=tuple(SOLVER_METHODS))
    formulation: str | None = key(None, kind=STRING, help="modal formulation (default "
                                  "consistent)", choices=tuple(FORMULATIONS))
    basis: str | None = key(None, kind=STRING, help="modal basis (default true)",
                            choices=tuple(BASES))
    integrator: str = key("auto", kind=STRING, help="time integration",
                          choices=tuple(INTEGRATORS))
    rtol: float = key(1e-4, kind=NUMBER, help="requested accuracy of the sway, relative to "
                      "its largest value, or to atol/rtol if that is larger (the self-check "
                      "warns beyond it); 1e-10 to below 1")
    atol: float | None = key(None, kind=NUMBER, unit="m",
                             help="what counts as zero in the sway: an error up to it is "
                                  "accepted (default: rtol/10 times the excitation, initial "
                                  "or load amplitude)")
    beta: float = key(0.25, kind=NUMBER, help="Newmark beta")
    gamma: float = key(0.5, kind=NUMBER, help="Newmark gamma")
    quadrature: int | None = key(None, kind=INTEGER,
                                 help="modal: Gauss points along the rope (default 2 modes + 12)")
    elements: int | None = key(None, kind=INTEGER, help="direct: spectral elements (default 16)")
    order: int | None = key(None, kind=INTEGER,
                            help="direct: polynomial order of the elements (default 6)")
    mesh: str | None = key(None, kind=STRING, help="direct: element sizes, \"graded\" toward "
                           "the conveyance (default) or \"uniform\"", choices=tuple(MESHES))

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # numpy numbers from Python are numbers
            v = getattr(self, f.name)
            if type(v).__module__ == "numpy" and getattr(v, "shape", None) == ():
                object.__setattr__(self, f.name, v.item())
        if self.modes != "auto":
            if isinstance(self.modes, str):
                raise ParameterError(f"`solver.modes` = {self.modes!r} must be a whole number "
                                     ">= 1 or \"auto\"")
            _whole("modes", self.modes, 1)
            object.__setattr__(self, "modes", int(self.modes))
        object.__setattr__(self, "dt", val.positive("solver.dt", self.dt, "s"))
        if self.t_end is not None:
            t_end = val.positive("solver.t_end", self.t_end, "s")
            object.__setattr__(self, "t_end", t_end)
            if self.dt > t_end:
                raise ParameterError(f"`solver.dt` = {self.dt:g} s is longer than "
                                     f"`solver.t_end` = {t_end:g} s; use dt <= t_end")
        get_solver_name(self.method)
        _choice("formulation", self.formulation, FORMULATIONS)
        _choice("basis", self.basis, BASES)
        _choice("mesh", self.mesh, MESHES)
        if self.formulation == "paper" and self.basis is not None:
            raise ParameterError(
                f"`solver.basis` = {self.basis!r} cannot be combined with `solver.formulation` "
                "= \"paper\": the printed Eq. (23) uses its own modes sin(omega x/c); drop the "
                "basis or use formulation = \"consistent\""
            )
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
        self._check_newmark_values()
        if self.quadrature is not None:
            _whole("quadrature", self.quadrature, 1)
            n = self.n_modes
            if self.quadrature < n + 2:
                starts = (f' (solver.modes = "auto" starts from {n})' if self.auto_modes
                          else "")
                raise ParameterError(
                    f"`solver.quadrature` = {self.quadrature} is too few points for {n} "
                    f"modes{starts}; use at least {n + 2} (default {2 * n + 12})")
        for name in ("elements", "order"):
            if getattr(self, name) is not None:
                _whole(name, getattr(self, name), 1)
        self._check_solver_keys()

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

    def _check_solver_keys(self) -> None:
        """Refuse an option the solver(s) of ``method`` never read.  ``"auto"`` reads the
        modal options, and the direct ones only when it may hand over (``modes = "auto"``
        and the consistent formulation)."""
        if self.method == AUTO_METHOD:
            reads = SOLVERS["modal"][2]
            if self.modes == "auto" and self.formulation != "paper":
                reads = reads + SOLVERS["direct"][2]
            why = (" with `solver.modes` given (the modal solver alone runs)"
                   if self.modes != "auto" else " with the printed formulation")
        else:
            reads, why = SOLVERS[self.method][2], ""
        for name in ("formulation", "basis", "quadrature", "elements", "order", "mesh"):
            if getattr(self, name) is not None and name not in reads:
                users = [m for m, (_, _, opts) in SOLVERS.items() if name in opts]
                raise ParameterError(
                    f"`solver.{name}` = {getattr(self, name)!r} is not used by method = "
                    f"\"{self.method}\"{why}; remove it or use method = \"{users[0]}\""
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

    @classmethod
    def keys(cls):
        """The ``[solver]`` keys with their units, meanings and defaults."""
        return keys_of(cls)


def get_solver_name(name) -> str:
    if name == AUTO_METHOD:
        return name
    if not isinstance(name, str) or name not in SOLVERS:
        get_solver(str(name))  # raises, listing the solvers
    return name


def _choice(name: str, value, options: dict[str, str]) -> None:
    if value is not None and value not in options:
        listed = " or ".join(f'"{k}" ({v})' for k, v in options.items())
        raise ParameterError(f"`solver.{name}` = {value!r} is not known; use {listed}")


def _whole(name: str, value, lowest: int, why: str = "") -> None:
    val.not_huge(f"solver.{name}", value)
    if isinstance(value, float) and math.isfinite(value) and abs(value) > val.LARGEST_WHOLE:
        raise ParameterError(f"`solver.{name}` = {value:g} is beyond any model (at most "
                             f"{val.LARGEST_WHOLE:.0e}); use a whole number of a model's size")
    if isinstance(value, bool) or not isinstance(value, int | float) or (
            isinstance(value, float) and not (math.isfinite(value) and value.is_integer())):
        raise ParameterError(f"`solver.{name}` = {value!r} must be a whole number >= {lowest}")
    if value < lowest:
        raise ParameterError(f"`solver.{name}` = {value} must be at least {lowest}"
                             + (f": {why}" if why else ""))
