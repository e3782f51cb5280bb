"""What the commands share between parsing and computing: the case's input files, the
budget, the settings a run will use, the check of the results."""

from __future__ import annotations

from pathlib import Path

from .budget import check_run, memory_budget
from .shell import max_memory

__all__ = ["case_inputs", "limit", "load", "run_settings", "check_budget"]


def limit() -> float:
    """The memory budget of this command [bytes] (``--max-memory`` or the default)."""
    return memory_budget(max_memory())


def case_inputs(case) -> list[Path]:
    """The case file and every file it names (an output must never replace one): the
    value of each key that takes a CSV table (``motion.file``, ``excitation.file``,
    ``loads.file``, ``shaft.clearance_x``/``_y``, ...), found from the case-file schema."""
    from .casefile import SCHEMA

    paths = [case.path] if case.path else []
    base = case.path.parent if case.path else Path(".")
    for table, keys in SCHEMA.items():
        body = case.source.get(table)
        for item in body if isinstance(body, list) else [body]:
            if not isinstance(item, dict):
                continue
            for name, value in item.items():
                spec = keys.get(name)
                if isinstance(value, str) and value and spec is not None and _names_a_file(
                        name, spec):
                    paths.append(base / value)
    return paths


def _names_a_file(name: str, spec) -> bool:
    """A key whose string value is the path of a file: a number-or-table key, or a string
    key without fixed choices that is a ``file`` or is described as a CSV."""
    from .._schema import STRING, TABLE

    if spec.kind == TABLE:
        return True
    return spec.kind == STRING and not spec.choices and (
        name == "file" or name.endswith("_file") or "csv" in (spec.help or "").lower())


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
