"""``hoistsim clearance``: does the conveyance keep its clearances at every depth?"""

from __future__ import annotations

import sys

import click

from ..errors import ParameterError
from .cli_response import MODES, _accuracy_options
from .shell import _guarded, _key_help, main, output_options, warn
from .solver_flags import method_option


def pair_lines(check) -> list[str]:
    """A pair's least margin of each check, a line each [mm, m, s]."""
    import numpy as np

    lines = []
    for name, part in (("conveyance 1 to the wall", check), ("partner to the wall",
                                                            check.partner)):
        w = part.worst
        if part.margin.size and np.isfinite(w.margin):
            lines.append(f"least margin, {name}: {1e3 * w.margin:.4g} mm on axis {w.axis} at "
                         f"depth {w.depth:g} m, t = {w.time:.2f} s while {w.direction}")
    if check.between:
        b = min(check.between, key=lambda b: b.margin)
        lines.append(f"least margin, conveyance to conveyance: {1e3 * b.margin:.4g} mm at the "
                     f"pass at depth {b.depth:g} m (t = {b.time:.2f} s), approach "
                     f"{1e3 * b.approach:.4g} mm at t = {b.time_of_least:.2f} s, conveyance 1 "
                     f"{b.direction}")
    return lines


def run_options(fn):
    """The options of a command whose every run is a clearance check (``clearance``,
    ``design``): the solver, ``--modes``, ``--dt``, the accuracy options."""
    fn = _accuracy_options(fn)
    fn = click.option("--dt", type=float, default=None, help=f"{_key_help('dt')}.")(fn)
    fn = click.option("--modes", type=MODES, default=None, help=f"{_key_help('modes')}.")(fn)
    return method_option("Solver (default: the case's, auto).")(fn)


def table_kind(out: str) -> str:
    """``"csv"`` or ``"nc"`` by the suffix of ``--out`` (anything else refused)."""
    from pathlib import Path

    kind = {".nc": "nc", ".csv": "csv"}.get(Path(out).suffix.lower())
    if kind is None:
        raise ParameterError(f"`--out` = {out!r} must end in .csv or .nc (the format follows "
                             f"the extension); got {Path(out).suffix or 'no suffix'!r}")
    return kind


def load_checked(case, plan, **options):
    """The case with the command line's ``options`` (:func:`.prepare.load`), refused
    without a ``[shaft]`` table; then the budget of its runs, both directions.  Returns
    ``(case, names)``."""
    from .prepare import check_budget, load

    c, names = load(case, plan, **options)
    if c.shaft is None:
        raise ParameterError(f"case {case!r} has no [shaft] table; add one with "
                             "`shaft.clearance_x` and/or `shaft.clearance_y` [m]")
    plan.ready()
    check_budget(c, c.solver, names, runs=2 * (2 if c.shaft.both_directions else 1))
    return c, names


@main.command(name="clearance")
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=str,
              help="Output per metre of depth: depth,sway_x,sway_y,sway,clearance,margin [m] "
                   "(.csv), or the same variables on a depth coordinate (.nc).")
@click.option("--plot", type=str, default=None,
              help="The drawing: sway envelopes against depth with the clearance lines "
                   "(.png, .pdf or .svg).")
@run_options
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: only on a terminal).")
@output_options
@_guarded
def clearance_cmd(case, out, plot, method, modes, dt, integrator, rtol, progress) -> None:
    """Check CASE's [shaft] clearances against the conveyance's sway under all its loads.

    Runs the case's motion (and its reverse when [shaft] both_directions = true, the
    default) with every [[loads]] and the excitation, and writes per metre of depth the
    largest sway on each axis, the resultant sway, the clearance of the worse axis and the
    margin clearance/safety_factor - sway [m].

    Exit status: 0 when every margin is >= 0; 1 when a clearance is violated (the outputs
    are still written) or a solver fails; 2 on bad input.
    """
    from ..analysis.clearance import CSV_HEADER, PAIR_CSV_HEADER, clearance
    from .outputs import Outputs, write_netcdf, write_table

    kind = table_kind(out)
    with Outputs("clearance") as plan:
        plan.file("--out", out, kind, header=(lambda line: line in (
            CSV_HEADER, PAIR_CSV_HEADER)) if kind == "csv" else None)
        if plot is not None:
            plan.file("--plot", plot, "plot")
        c, _ = load_checked(case, plan, method=method, modes=modes, dt=dt,
                            integrator=integrator, rtol=rtol)
        check = clearance(c, progress=progress)
        if plot is not None:
            from . import plots

            plots.clearance_drawing(check, plan["--plot"])
        if kind == "nc":
            write_netcdf(check.to_dataset(), plan["--out"])
        else:
            write_table(plan["--out"], *check.table())
    warn(check.warnings)
    passes = "" if not check.between else f", {len(check.between)} passes"
    who = "" if check.partner is None else " of each conveyance"
    click.echo(f"wrote {out}: {check.depth.size} depths{who}{passes}, "
               f"{', '.join(check.directions)}", err=True)
    if check.partner is not None:
        for line in pair_lines(check):
            click.echo(line)
    click.echo(check.verdict)
    if not check.passed:
        sys.exit(1)
