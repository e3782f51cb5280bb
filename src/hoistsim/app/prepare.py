"""What the commands share between parsing and computing: the case's input files, the
budget, the settings a run will use, the check of the results."""

from __future__ import annotations

from pathlib import Path

from ..analysis.budget import allow, check_run, memory_budget
from .shell import max_memory

__all__ = ["case_inputs", "limit", "load", "run_settings", "check_budget"]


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


def load(path, plan):
    """Read the case and tell the output plan about its input files."""
    from .casefile import load_case

    case = load_case(path)
    plan.add_inputs(*case_inputs(case))
    return case


def run_settings(case, **overrides):
    """The solver settings a run with the CLI's ``overrides`` uses, and the names to blame
    (an option the user gave, else the case-file key)."""
    from ..errors import ParameterError

    given = {k: v for k, v in overrides.items() if v is not None}
    try:
        settings = case.solver.replace(**given)
        settings.check_newmark_keys()
    except ParameterError as err:
        msg = str(err)
        for k in given:
            msg = msg.replace(f"`solver.{k}`", f"`--{k}`")
        raise ParameterError(msg) from None
    if "dt" in given and settings.dt > case.t_end:
        raise ParameterError(f"`--dt` = {settings.dt:g} s is longer than the run "
                             f"({case.t_end:g} s); use a shorter dt")
    names = {k: f"--{k}" for k in given}
    if "dt" in given:
        names["dt_value"] = given["dt"]
    return settings, names


def check_budget(case, settings, names, runs: int = 1) -> None:
    check_run(case, settings, names, limit(), runs=runs)
