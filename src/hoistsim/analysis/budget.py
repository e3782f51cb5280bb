"""Problem-size budgets: estimate before allocating, refuse what would not fit.

Every estimate is a closed form in float arithmetic (never ``int(inf)``), computed from
the validated case and the CLI overrides before any array exists:

* the time grid: ``n_t = t_end/dt + 1``;
* memory of a run: ``n_t`` times the bytes one time step holds (solver state and, for the
  modal solver with Newmark-β, M, C, K of ``modes``² and the quadrature arrays; the stored
  field and rope points, the excitation's sines) plus what the solver builds once (the
  direct solver's banded matrices; the error-controlled integrator's basis on one block
  of steps), for the largest basis ``modes = "auto"`` may choose;
* ``frequencies``: lengths × modes, and the work of the root search (∝ modes²) or of the
  Chebyshev eigen-solve (∝ degree³).

The budget is the one a caller holds the checks to with :func:`scope` (the command line
enters one for its memory option, :mod:`hoistsim.app.prepare`), else a quarter of what this
process may use — the smallest of the physical memory, the head-room under ``RLIMIT_AS``
and a cgroup ``memory.max``.  Over it, :class:`~hoistsim.errors.ParameterError` names the
key that makes the problem large (as the caller's ``names`` spell it), the estimate and
the fix (exit 2).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
from dataclasses import dataclass

from ..errors import ParameterError
from ..solvers import AUTO_METHOD, solver_module
from ..solvers.settings import AUTO_MODES

__all__ = ["Budget", "scope", "default_budget", "format_bytes", "check_run", "check_api_run",
           "check_api_frequencies", "check_grid", "check_frequencies", "steps", "MAX_WORK",
           "MAX_SINES"]


@dataclass(frozen=True)
class Budget:
    """The memory a caller allows [bytes], and how a refusal tells the user to raise it
    (a command: its option; from Python: a larger machine)."""

    limit: float
    more: str = "or use a machine with more memory"


#: the budget in force (None: the process's own, :func:`default_budget`)
_SCOPE: contextvars.ContextVar[Budget | None] = contextvars.ContextVar("hoistsim_budget",
                                                                      default=None)


@contextlib.contextmanager
def scope(limit: float, more: str = Budget.more):
    """Hold every check inside the ``with`` block to ``limit`` [bytes]; a refusal ends with
    ``more`` (the command line enters one for its memory option)."""
    token = _SCOPE.set(Budget(float(limit), more))
    try:
        yield _SCOPE.get()
    finally:
        _SCOPE.reset(token)


def _more() -> str:
    held = _SCOPE.get()
    return Budget.more if held is None else held.more

#: operations a single command may plan (about an hour at 3e8 useful operations per second)
MAX_WORK = 1e12
#: sines an excitation may sum
MAX_SINES = 10_000


def format_bytes(n: float) -> str:
    """``n`` [bytes] for a message: "1.2 GB"."""
    if not math.isfinite(n):
        return "an unbounded amount"
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def _available() -> float:
    avail = float("inf")
    try:
        avail = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        pass
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm") as fh:
                used = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            avail = min(avail, max(soft - used, 0))
    except (OSError, ValueError, ImportError):  # pragma: no cover
        pass
    try:
        with open("/sys/fs/cgroup/memory.max") as fh:
            text = fh.read().strip()
        if text.isdigit():
            avail = min(avail, float(text))
    except OSError:
        pass
    return float(avail)


def default_budget() -> float:
    """The budget [bytes] of a caller that sets none: 1/4 of what this process may use."""
    return _available() / 4


def _refuse(key: str, value, need: float, limit: float, fix: str, what: str) -> None:
    raise ParameterError(
        f"`{key}` = {value} makes this run need about {format_bytes(need)} of memory "
        f"({what}), over the budget of {format_bytes(limit)}; {fix}, {_more()}")


def steps(case, dt: float, names: dict) -> float:
    """Number of time samples ``t_end/dt + 1`` (float; refuses a non-finite one)."""
    t_end = float(case.t_end)
    n = t_end / dt + 1.0
    if not math.isfinite(n):
        key = names.get("t_end", "solver.t_end") if case.solver.t_end is not None \
            else names.get("dt", "solver.dt")
        raise ParameterError(f"`{key}`: t_end = {t_end:g} s with dt = {dt:g} s gives an "
                             "unbounded number of time steps; use a shorter t_end or a "
                             "larger dt")
    return n


def _shorter(case) -> str:
    """How to shorten the run: ``solver.t_end``, or the keys that set the motion's length."""
    if case.solver.t_end is not None:
        return "a shorter run"
    keys = [f"`motion.{k}`" for k in case.motion.duration_keys]
    by = (", ".join(keys[:-1]) + " and " + keys[-1] if len(keys) > 1 else
          keys[0] if keys else "the [motion] table")
    return f"a shorter motion (it lasts {case.t_end:.3g} s: {by} set its duration)"


def _time_key(case, names: dict) -> tuple[str, str]:
    if case.solver.t_end is not None and "dt" not in names:  # dt not overridden
        return "solver.t_end", f"{case.t_end:g} s"
    return names.get("dt", "solver.dt"), f"{names.get('dt_value', case.solver.dt):g} s"


def _per_step(case, settings, n_sines: float,
              solver_terms: dict) -> dict[str, tuple[float, object]]:
    """Bytes one time step holds, by the key that makes them (float): the solver's own
    (:func:`estimate_bytes` of its module), then the outputs' and the excitation's."""
    out = case.output
    terms: dict[str, tuple[float, object]] = dict(solver_terms)
    n = float(settings.most_modes)
    pts = (float(len(out.above_mass)), float(len(out.depths)))
    terms["output.above_mass"] = (8 * 2 * pts[0] * (n + 3), f"{len(out.above_mass)} points")
    terms["output.depths"] = (8 * 2 * pts[1] * (n + 3), f"{len(out.depths)} points")
    terms["output.field_points"] = (8 * 2 * float(out.field_points) * (n + 1),
                                    out.field_points)
    terms["excitation.frequencies"] = (8 * 4 * n_sines, f"{int(n_sines)} sines")
    terms["(time step)"] = (8 * 40.0, None)
    return terms


def check_run(case, settings, names: dict, limit: float, runs: int = 1) -> float:
    """Refuse a ``simulate``/``stability`` run over the budget; returns the estimate.

    ``method = "auto"`` holds its modal run while it may hand over, and then two direct
    runs at once (the one before and the next, up to the most elements it may grow to):
    the modal run plus twice the largest direct one."""
    if settings.method == AUTO_METHOD:
        from .auto_method import MAX_AUTO_ELEMENTS, direct_settings, modal_settings

        need = check_run(case, modal_settings(settings), names, limit, runs)
        if settings.auto_modes and settings.formulation != "paper":
            direct = direct_settings(settings, settings.elements or MAX_AUTO_ELEMENTS, settings)
            need += 2.0 * check_run(case, direct, names, limit, runs)
            if need > limit:
                _refuse("solver.method", '"auto"', need, limit, 'use method = "modal" or '
                        '"direct", or a shorter run', "the modal run and two direct runs")
        return need
    n_t = steps(case, settings.dt, names)
    own = solver_module(settings.method).estimate_bytes(case, settings)
    case.excitation.check_terms(MAX_SINES)
    terms = _per_step(case, settings, float(case.excitation.n_terms), own.per_step)
    per = sum(b for b, _ in terms.values())
    need = runs * own.held * (n_t * per + own.build)
    if need <= limit:
        return need
    # the grid is to blame when even a model of the default size would not fit on it
    # (a motion of 10^6 samples), the model's size otherwise
    if n_t * (8 * 40 * AUTO_MODES + 8 * 40) * runs * own.held > limit:
        key, value = _time_key(case, names)
        _refuse(key, value, need, limit, "use a larger time step or " + _shorter(case),
                f"{n_t:.3g} time steps × {format_bytes(per)}")
    name, (b, value) = max(((k, v) for k, v in terms.items() if v[1] is not None),
                           key=lambda kv: kv[1][0])
    if own.build > n_t * b:
        name, value = own.build_key, own.build_value
    key = names.get(name, name if "." in name else f"solver.{name}")
    _refuse(key, value, need, limit, f"reduce `{key}`",
            f"{n_t:.3g} time steps × {format_bytes(per)}, {format_bytes(own.build)} to build")
    return need  # pragma: no cover


def check_grid(case, names: dict, limit: float, per_step: float = 8 * 60.0,
               sized: tuple[str, object, float] | None = None) -> float:
    """Refuse a time grid (``profile``, ``frequencies`` along the motion) over the budget.

    ``sized = (key, value, bytes)``: the part of ``per_step`` a key sets (a number of modes),
    blamed when the grid alone would fit."""
    n_t = steps(case, case.solver.dt, names)
    need = n_t * per_step
    if need > limit and sized is not None and n_t * (per_step - sized[2]) <= 0.5 * limit:
        _refuse(sized[0], sized[1], need, limit, f"ask for a smaller `{sized[0]}`",
                f"{n_t:.3g} time steps × {format_bytes(per_step)}")
    if need > limit:
        key, value = _time_key(case, names)
        _refuse(key, value, need, limit, "use a larger time step or a shorter run",
                f"{n_t:.3g} time steps × {format_bytes(per_step)}")
    return n_t


def check_frequencies(n_points: float, modes: int, method: str, key_points: str,
                      limit: float, *, key_modes: str) -> None:
    """Refuse ``frequencies`` whose arrays or root search would not fit."""
    m = float(modes)
    need = n_points * m * 8 * 12
    work = n_points * (8 * (2 * m + 20) ** 3 if method == "numerical" else 200 * m * m)
    if need <= limit and work <= MAX_WORK:
        return
    key = key_modes if m * m > n_points else key_points
    raise ParameterError(
        f"`{key}`: {n_points:.3g} points × {modes} modes ({method}) need about "
        f"{format_bytes(need)} of memory and {work:.2g} operations (budget "
        f"{format_bytes(limit)}, {MAX_WORK:.0e} operations); ask for fewer modes or points, "
        f"{_more()}")


def check_api_run(case, settings) -> None:
    """Refuse, from Python, a run over the budget of :func:`_from_python` (the command's,
    when one holds a scope; else the memory this process may use at all):
    ``hs.simulate(case, dt=1e-9)`` is a ParameterError naming ``solver.dt``, not a
    MemoryError."""
    with _from_python() as limit:
        check_run(case, settings, {}, limit, runs=1)


def check_api_frequencies(n_points: float, modes: int, method: str) -> None:
    """:func:`check_frequencies` from Python, against the memory this process may use."""
    with _from_python() as limit:
        check_frequencies(float(n_points), modes, method, "lengths", limit,
                          key_modes="n_modes")


@contextlib.contextmanager
def _from_python():
    """The budget of a run from Python: the one a command holds (its memory option: every
    run of the command, a design query's trials too, is held to it), else the memory this
    process may use, with refusals that point at a larger machine."""
    held = _SCOPE.get()
    if held is not None:
        yield held.limit
        return
    with scope(_available()) as budget:
        yield budget.limit
