"""What the commands share between parsing and computing: the case with the command
line's options resolved into it (validated once), its input files, and the budget."""

from __future__ import annotations

from pathlib import Path

from ..analysis.budget import allow, check_run, memory_budget
from .shell import max_memory

__all__ = ["case_inputs", "limit", "load", "check_budget", "budget_of"]


def limit() -> float:
    """The memory budget of this command [bytes] (``--max-memory`` or the default)."""
    return allow(memory_budget(max_memory()))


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
    from ..errors import CaseFileError, ParameterError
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
    check_run(case, settings, names, limit(), runs=runs)


def budget_of(names: dict):
    """The budget check :func:`hoistsim.simulate` makes of its run, against this command's
    budget (``--max-memory``) and naming the options the command line gave."""
    return lambda case, settings: check_budget(case, settings, names)
