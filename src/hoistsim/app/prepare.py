"""What the commands share between parsing and computing: the case with the command
line's options resolved into it (validated once), its input files, and the budget."""

from __future__ import annotations

import math
import os
from pathlib import Path

from ..analysis import budget
from ..errors import CaseFileError, ParameterError
from .context import current
from .shell import max_memory

__all__ = ["case_inputs", "limit", "parse_size", "load", "check_budget", "budget_of",
           "count_lengths", "check_sweep"]

#: how a refusal of the command line says to raise the budget
_MORE = "or raise --max-memory"
#: bookkeeping bytes per sweep case (futures, summaries, parts)
_CASE_BYTES = 4096.0


def parse_size(text: str) -> float:
    """``--max-memory`` [bytes] from ``8G``, ``500M``, ``1e9``."""
    units = {"": 1, "K": 1e3, "M": 1e6, "G": 1e9, "T": 1e12}
    s = str(text).strip().upper().removesuffix("B")
    unit = s[-1:] if s[-1:] in "KMGT" else ""
    try:
        value = float(s[:-1] if unit else s) * units[unit]
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(f"`--max-memory` = {text!r} must be a size such as 8G, 500M or "
                             "2e9 (bytes)")
    return value


def limit() -> float:
    """The memory budget of this command [bytes] (``--max-memory`` or 1/4 of what the
    process may use).  The first call holds every check of the command to it, until the
    command's context ends (:class:`.context.CommandContext`)."""
    ctx = current()
    if ctx is not None and ctx.memory_limit is not None:
        return ctx.memory_limit
    text = max_memory()
    value = budget.default_budget() if text is None else parse_size(text)
    if ctx is not None:
        ctx.memory_limit = value
        ctx.hold(budget.scope(value, _MORE))
    return value


def count_lengths(start: float, stop: float, step: float, limit: float) -> float:
    """Number of lengths of ``--lengths START:STOP:STEP`` (refused if it would not fit)."""
    n = math.floor((stop - start) / step + 1e-9) + 2.0
    if n * 8 * 64 > limit or not math.isfinite(n):
        raise ParameterError(
            f"`--lengths` = {start:g}:{stop:g}:{step:g} gives {n:.3g} lengths (about "
            f"{budget.format_bytes(n * 8 * 64)}), over the budget of "
            f"{budget.format_bytes(limit)}; use a larger STEP, {_MORE}")
    return n


def check_sweep(counts: dict[str, int], workers: int, limit: float) -> float:
    """Refuse a sweep with too many cases (``--vary``) or workers; returns the number of
    cases."""
    cases = math.prod(float(c) for c in counts.values())
    if cases * _CASE_BYTES > limit:
        raise ParameterError(
            f"`--vary` gives {cases:.3g} cases ({' × '.join(map(str, counts.values()))}), "
            f"about {budget.format_bytes(cases * _CASE_BYTES)} of bookkeeping, over the "
            f"budget of {budget.format_bytes(limit)}; vary fewer values, {_MORE}")
    cap = 4 * (os.cpu_count() or 1)
    if workers > cap:
        raise ParameterError(f"`--workers` = {workers} is more than 4 × the {os.cpu_count()} "
                             f"CPUs of this machine; use at most {cap}")
    return cases


def case_inputs(case) -> list[Path]:
    """The case file and every file it names (an output must never replace one): the
    value of each key that takes a CSV table (:func:`~.casefile.file_keys`:
    ``motion.file``, ``excitation.file``, ``loads.file``, ``shaft.clearance_x``/``_y``)."""
    from .casefile import file_keys

    keys = file_keys()
    paths = [case.path] if case.path else []
    base = case.path.parent if case.path else Path(".")
    for table, body in case.source.items():
        for item in body if isinstance(body, list) else [body]:
            if not isinstance(item, dict):
                continue
            paths += [base / value for name, value in item.items()
                      if (table, name) in keys and isinstance(value, str) and value]
    return paths


def load(path, plan, **options):
    """Read the case with the command line's ``[solver]`` ``options`` in place of the case
    file's (None: not given), validated once; tell the output plan about its input files.

    Returns the case, or ``(case, names)`` when ``options`` are given: ``names`` maps each
    key the command line set to the option that set it (``{"dt": "--dt"}``), for the
    budget's refusals.  A refusal of a value the command line gave names its option
    (``--dt``), one of the case file's its key (``solver.dt``).
    """
    from .casefile import load_case

    given = {k: v for k, v in options.items() if v is not None}
    try:
        case = load_case(path, solver=given)
        case.solver.check_newmark_keys()
        if "dt" in given and case.solver.dt > case.t_end:
            raise ParameterError(f"`--dt` = {case.solver.dt:g} s is longer than the run "
                                 f"({case.t_end:g} s); use a shorter dt")
    except ParameterError as err:
        msg = str(err)
        for k in given:
            msg = msg.replace(f"`solver.{k}`", f"`--{k}`")
        raise (CaseFileError if isinstance(err, CaseFileError) else ParameterError)(msg) \
            from None
    plan.add_inputs(*case_inputs(case))
    if not options:
        return case
    names = {k: f"--{k}" for k in given}
    if "dt" in given:
        names["dt_value"] = given["dt"]
    return case, names


def check_budget(case, settings, names, runs: int = 1) -> None:
    """Refuse a run of ``runs`` simulations over this command's memory budget."""
    budget.check_run(case, settings, names, limit(), runs=runs)


def budget_of(names: dict):
    """The budget check :func:`hoistsim.simulate` makes of its run, against this command's
    budget (``--max-memory``) and naming the options the command line gave."""
    return lambda case, settings: check_budget(case, settings, names)
