"""``hoistsim design``: the least (or greatest) value of a case-file key that keeps a
clearance condition (docs/design.md)."""

from __future__ import annotations

import math
import sys

import click

from ..errors import ParameterError
from .cli_clearance import load_checked, run_options, table_kind
from .shell import _guarded, main, output_options, warn

#: the Python arguments of :func:`hoistsim.design` and the options that give them
_OPTIONS = {"`key`": "`--find`", "`condition`": "`--keep`", "`bounds`": "`--range`",
            "`tol`": "`--tol`"}


@main.command(name="design")
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--find", "key", required=True, metavar="KEY",
              help="The case-file key to search, as a sweep names it: guides.T0 [N], "
                   "guides.count (whole: an integer search), motion.v_max [m/s], system.m1 "
                   "[kg], loads[0].peak [N], loads[0].air_velocity [m/s], shaft.clearance_x "
                   "[m], ...")
@click.option("--keep", "condition", required=True, metavar="COND",
              help='The condition to keep: "min_clearance_margin >= X" or "max_sway <= X", '
                   "X in metres.")
@click.option("--range", "span", default=None, metavar="LO:HI",
              help="The range searched [the key's unit], LO < HI (default: the case's value "
                   "v from v/4 to 4 v, widened 4x at a time, up to 4 times, toward the answer "
                   "while the condition holds or fails throughout; 1 to 4 v for a "
                   "whole-number key).")
@click.option("--tol", type=float, default=None,
              help="The tolerance [the key's unit]: the final bracket is at most this wide "
                   "(default: 1e-3 of the range, or of the bracket a widened range found; 1 "
                   "for a whole-number key, where it is >= 1).")
@click.option("--largest", is_flag=True,
              help="The greatest value that keeps the condition (default: the least).")
@click.option("--out", default=None, type=str,
              help="Every trial, in the order run: KEY [its unit], min_clearance_margin [m], "
                   "depth [m] and axis of the least margin, max_sway [m], margin [m] (of the "
                   "condition, >= 0: holds), holds (1/0), error (.csv), or the same on a "
                   "trial dimension (.nc).")
@click.option("--plot", type=str, default=None,
              help="The drawing: the condition's quantity [m] against KEY for every trial, "
                   "the threshold, the answer and the final bracket (.png, .pdf or .svg).")
@run_options
@click.option("--progress/--no-progress", default=None,
              help="One line per trial on stderr (default: only on a terminal).")
@output_options
@_guarded
def design_cmd(case, key, condition, span, tol, largest, out, plot, method, modes, dt,
               integrator, rtol, progress) -> None:
    """The least (--largest: greatest) value of KEY in CASE that keeps the condition COND.

    Each trial is one clearance check of CASE (as `hoistsim clearance`) with KEY at a value;
    the ends of the range and three points between are run, then the change of the
    condition is refined by Brent's method (bisection for a whole-number key) until the
    bracket is at most --tol.  The answer printed lies on the holding side of the bracket;
    a margin that is not monotone in KEY is said on stderr, with every change.

    Exit status: 0 with an answer; 1 when no value in the range keeps the condition (the
    outputs are still written) or a solver fails; 2 on bad input.
    """
    from ..analysis.design import CSV_COLUMNS
    from .outputs import Outputs

    kind = None if out is None else table_kind(out)
    bounds = None if span is None else _parse_range(span)
    with Outputs("design") as plan:
        if out is not None:
            header = ",".join((key, *CSV_COLUMNS)) if kind == "csv" else None
            plan.file("--out", out, kind, header=header)
        if plot is not None:
            plan.file("--plot", plot, "plot")
        c, _ = load_checked(case, plan, method=method, modes=modes, dt=dt,
                            integrator=integrator, rtol=rtol)
        result = _search(c, key, condition, bounds, tol, largest, progress)
        _write(result, plan, kind, plot)
    warn(result.warnings)
    if out is not None:
        click.echo(f"wrote {out}: {len(result.trials)} trials", err=True)
    if result.failed:  # the outputs hold the trials; the answer is an error
        from ..errors import SolverError

        refused = result.failed.startswith(("ParameterError", "CaseFileError"))
        raise (ParameterError if refused else SolverError)(_as_options(result.message))
    click.echo(_as_options(result.message))
    if result.value is None:
        sys.exit(1)


def _parse_range(span: str) -> tuple[float, float]:
    """``LO:HI`` as two finite numbers (their order and values are checked by design)."""
    parts = span.split(":")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        lo = hi = math.nan
    if len(parts) != 2 or not (math.isfinite(lo) and math.isfinite(hi)):
        raise ParameterError(f"`--range` = {span!r} must be LO:HI, two finite numbers in the "
                             "key's unit, e.g. 1e4:2e5")
    return lo, hi


def _search(case, key, condition, bounds, tol, largest, progress):
    """:func:`hoistsim.design`, its refusals naming the options that gave its arguments."""
    from ..analysis.design import design

    try:
        return design(case, key, condition, bounds, tol=tol, largest=largest,
                      progress=progress)
    except ParameterError as err:
        raise ParameterError(_as_options(str(err))) from None


def _as_options(text: str) -> str:
    """A message of :func:`hoistsim.design` with its arguments named as the options."""
    for arg, option in _OPTIONS.items():
        text = text.replace(arg, option)
    return text


def _write(result, plan, kind, plot) -> None:
    """The trials (CSV or NetCDF) and the drawing, into the staging folder."""
    from .outputs import write_netcdf, write_table

    if plot is not None:
        from . import plots

        plots.design_drawing(result, plan["--plot"])
    if kind == "nc":
        write_netcdf(result.to_xarray(), plan["--out"])
    elif kind == "csv":
        cols = result.columns()
        cols["holds"] = [int(h) for h in cols["holds"]]
        write_table(plan["--out"], list(cols), list(zip(*cols.values(), strict=True)))
