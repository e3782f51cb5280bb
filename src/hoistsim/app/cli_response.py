"""``hoistsim simulate`` and ``hoistsim stability``."""

from __future__ import annotations

import click

from ..errors import ParameterError
from ..solvers.integrators import INTEGRATORS
from .shell import _guarded, _key_help, main, output_options, warn
from .solver_flags import method_option, solver_flags


class _Modes(click.ParamType):
    """A whole number >= 1 or "auto" (``solver.modes``)."""

    name = "N|auto"

    def convert(self, value, param, ctx):
        if isinstance(value, str) and value.strip().lower() == "auto":
            return "auto"
        if isinstance(value, int):
            return value
        try:
            n = int(value)
        except ValueError:
            n = 0
        if n < 1:
            self.fail(f"{value!r} is not a whole number >= 1 or \"auto\"", param, ctx)
        return n


MODES = _Modes()


def _accuracy_options(fn):
    """``--integrator`` and ``--rtol``, the time integration and the requested accuracy."""
    fn = click.option("--rtol", type=float, default=None,
                      help=f"{_key_help('rtol')} (overrides solver.rtol).")(fn)
    return click.option("--integrator", type=click.Choice(list(INTEGRATORS)), default=None,
                        help="; ".join(f"{k}: {d}" for k, d in INTEGRATORS.items())
                        + " (overrides solver.integrator).")(fn)


# ----------------------------------------------------------------------------
@main.command(name="simulate")
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=str,
              help="Output NetCDF file (time [s], mode, above_mass [m]; every variable with "
                   "units).")
@method_option()
@solver_flags
@click.option("--modes", type=MODES, default=None,
              help=f"{_key_help('modes')} (overrides solver.modes).")
@click.option("--dt", type=float, default=None,
              help=f"{_key_help('dt')} (overrides solver.dt).")
@_accuracy_options
@click.option("--plot", "plot_dir", type=str, default=None,
              help="Folder for Fig. 5 (conveyance and rope point), Fig. 6 (q1..q6) and "
                   "Fig. 7 (energy [J] and its rate [W]).")
@click.option("--csv", "csv", is_flag=True,
              help="Also write the scalar series [s, m, m/s, m/s^2] as CSV beside --out.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: only on a terminal).")
@output_options
@_guarded
def simulate_cmd(case, out, method, modes, dt, integrator, rtol, plot_dir, csv, progress,
                 **options) -> None:
    """Lateral response of the hoist in CASE along its motion (NetCDF, optional CSV, plots)."""
    from pathlib import Path

    from ..analysis.simulation import simulate
    from .outputs import Outputs, write_csv, write_netcdf
    from .prepare import budget_of, load

    with Outputs("simulate") as plan:
        plan.file("--out", out, "nc")
        if csv:
            plan.file("--csv", Path(out).with_suffix(".csv"), "csv", header=_simulate_header)
        if plot_dir is not None:
            plan.folder("--plot", plot_dir, ["fig5.png", "fig6.png", "fig7.png"])
        c, names = load(case, plan, method=method, modes=modes, dt=dt, integrator=integrator,
                        rtol=rtol, **options)
        plan.ready()
        res = simulate(c, settings=c.solver, progress=progress, budget=budget_of(names))
        if plot_dir:
            _plots(res, plan["--plot"])
        if csv:
            _csv(res, plan["--csv"], write_csv)
        write_netcdf(res.to_spec(), plan["--out"])
    warn(res.warnings)
    _off_rope(res)
    summary = res.summary()
    choice = res.settings.get("method_choice", "given")
    steps = res.settings.get("steps")
    march = ("" if steps is None or res.settings.get("integrator") != "auto"
             else f" ({steps} integrator steps, halved for the answer)")
    from ..model.motion import grid_spacing

    click.echo(f"wrote {out}: {res.time.size} samples {grid_spacing(res.time)}{march}, "
               f"{res.settings['method']} "
               f"({res.settings['formulation']}, {res.settings['basis']})"
               + ("" if choice == "given" else f"; method {choice}"), err=True)
    click.echo(f"max |Y| = {summary.max_mass_displacement:.6g} m at t = "
               f"{summary.time_of_max:.2f} s, l = {summary.length_at_max:.2f} m")
    if res.mass_displacement_y is not None:
        click.echo(f"max |Y| on axis y = {summary.max_mass_displacement_y:.6g} m at t = "
                   f"{summary.time_of_max_y:.2f} s, l = {summary.length_at_max_y:.2f} m")
    if res.partner is not None:
        two = res.partner.summary()
        click.echo(f"partner: max |Y| = {two.max_mass_displacement:.6g} m at t = "
                   f"{two.time_of_max:.2f} s, l = {two.length_at_max:.2f} m")
        if res.partner.mass_displacement_y is not None:
            click.echo(f"partner: max |Y| on axis y = {two.max_mass_displacement_y:.6g} m at "
                       f"t = {two.time_of_max_y:.2f} s, l = {two.length_at_max_y:.2f} m")


def _off_rope(res) -> None:
    """A note on stderr for each requested rope point that is off the rope for part of the
    run (its values are NaN there, by design: no rope, no displacement)."""
    import numpy as np

    for key, points, values, where in (
            ("output.above_mass", res.above_mass, res.displacement_above_mass,
             "above the head sheave (the rope is shorter)"),
            ("output.depths", res.depths, res.displacement_at_depth,
             "below the conveyance (the rope does not reach it)")):
        for k, d in enumerate(points):
            off = float(np.mean(np.isnan(values[:, k])))
            if off > 0.0:
                click.echo(f"hoistsim: note: `{key}[{k}]` = {d:g} m lies {where} for "
                           f"{100 * off:.0f} % of the run; its values are NaN there", err=True)


CSV_HEADER = "time,length,velocity,acceleration,excitation,mass_displacement"


def _simulate_header(line: str) -> bool:
    """``simulate --csv``'s header: :data:`CSV_HEADER`, then one
    ``displacement_above_mass_<d>`` per rope point above the conveyance (and of a pair,
    the partner's columns, each name ending ``_partner``)."""
    import re

    cols, lead = line.split(","), CSV_HEADER.split(",")
    own = [c for c in cols if not c.endswith("_partner")]
    theirs = [c.removesuffix("_partner") for c in cols[len(own):]]
    if cols[:len(own)] != own or (theirs and theirs != own[1:]):
        return False
    rest = own[len(lead):]
    if rest and rest[-1] == "mass_displacement_y":
        rest = rest[:-1]
    return own[:len(lead)] == lead and all(
        re.fullmatch(r"displacement_(above_mass|at_depth)_[0-9.e+-]+", c) for c in rest)


def _stability_header(line: str) -> bool:
    """``stability --out``'s header, or that of an earlier version of it, with fewer of the
    columns appended since (a table of ours all the same)."""
    from ..analysis.stability import StabilityResult

    cols, every = line.split(","), list(StabilityResult.COLUMNS)
    return len(StabilityResult.FIRST_COLUMNS) <= len(cols) and cols == every[:len(cols)]


def _plots(res, folder) -> None:
    from . import plots

    plots.fig5_response(res, folder / "fig5.png")
    plots.fig6_coordinates(res, folder / "fig6.png")
    if res.energy is not None:
        plots.fig7_energy(res.energy, folder / "fig7.png")


def _csv(res, path, write_csv) -> None:
    """``simulate --csv``: :data:`CSV_HEADER`, the rope points above the conveyance, then (when
    the run has them) the fixed depths and the sway on axis y [m]; of a pair, the partner's
    columns after them, each name with the suffix ``_partner`` (docs/pair.md §5)."""
    y = res.mass_displacement_y is not None or (
        res.partner is not None and res.partner.mass_displacement_y is not None)
    header, cols = _csv_columns(res, y)
    if res.partner is not None:
        h2, c2 = _csv_columns(res.partner, y)
        header += [f"{h}_partner" for h in h2[1:]]
        cols += c2[1:]
    write_csv(path, header, cols)


def _csv_columns(res, y: bool) -> tuple[list[str], list]:
    """The CSV columns of one conveyance (``y``: with ``mass_displacement_y``, 0 if none)."""
    import numpy as np

    from ..analysis.case import point_name

    k = res.kin
    cols = [res.time, k.l, k.v, k.a, k.e, res.mass_displacement]
    header = CSV_HEADER.split(",")
    for j, d in enumerate(res.above_mass):
        header.append(f"displacement_above_mass_{point_name(d)}")
        cols.append(res.displacement_above_mass[:, j])
    for j, d in enumerate(res.depths):
        header.append(f"displacement_at_depth_{point_name(d)}")
        cols.append(res.displacement_at_depth[:, j])
    if y:
        header.append("mass_displacement_y")
        cols.append(np.zeros_like(res.time) if res.mass_displacement_y is None
                    else res.mass_displacement_y)
    return header, cols


# ----------------------------------------------------------------------------
@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=str,
              help="Output CSV, one row per direction: direction,fraction_energy_rate_negative,"
                   "energy_start,energy_end,verdict,... [J], ending reliable,method,"
                   "error_estimate (the solver and the estimated relative error behind the "
                   "verdict); the energy series go to the NetCDF file of the same name.")
@click.option("--amplitude", type=float, default=0.01, show_default=True,
              help="Initial amplitude A [m] of y(x,0) = A sin(pi x/l(0)), at rest, e = 0.")
@method_option("Solver (default: the case's, auto).")
@click.option("--modes", type=MODES, default=None,
              help=f"{_key_help('modes')}.")
@click.option("--dt", type=float, default=None, help=f"{_key_help('dt')}.")
@_accuracy_options
@click.option("--plot", "plot_dir", type=str, default=None,
              help="Folder for Fig. 8 (dE/dt when lowering and hoisting, by term).")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: only on a terminal).")
@output_options
@_guarded
def stability(case, out, amplitude, method, modes, dt, integrator, rtol, plot_dir,
              progress) -> None:
    """Free vibration along CASE's motion and its reverse: the sign of dE/dt [W]."""
    import math
    from pathlib import Path

    from ..analysis.stability import stability as run
    from .outputs import Outputs, write_netcdf, write_table
    from .prepare import check_budget, load

    with Outputs("stability") as plan:
        # a table of an earlier version (fewer columns) is ours too
        plan.file("--out", out, "csv", header=_stability_header)
        plan.file("--out (its NetCDF sibling)", Path(out).with_suffix(".nc"), "nc")
        if plot_dir is not None:
            plan.folder("--plot", plot_dir, ["fig8.png"])
        c, names = load(case, plan, method=method, modes=modes, dt=dt, integrator=integrator,
                        rtol=rtol)
        if not (math.isfinite(amplitude) and amplitude != 0):
            raise ParameterError(f"`--amplitude` = {amplitude:g} m must be a non-zero number")
        from ..analysis.sanity import MIN_AMPLITUDE

        if abs(amplitude) < MIN_AMPLITUDE:
            raise ParameterError(f"`--amplitude` = {amplitude:g} m is below {MIN_AMPLITUDE:g} "
                                 "m, under what the error control resolves; the model is "
                                 "linear: use e.g. 0.01 and scale the answer")
        if abs(amplitude) > c.hoist.L:
            raise ParameterError(f"`--amplitude` = {amplitude:g} m is larger than the shaft "
                                 f"(L = {c.hoist.L:g} m); use a small amplitude, e.g. 0.01")
        from ..model.initial import InitialState

        try:  # the initial sine's own checks: its range, the small-sway theory, the shaft
            c.replace(initial=InitialState(kind="sine", amplitude=amplitude))
        except ParameterError as err:
            raise ParameterError(str(err).replace("`initial.amplitude`", "`--amplitude`")
                                 ) from None
        plan.ready()
        check_budget(c, c.solver, names, runs=2)
        res = run(c, amplitude=amplitude, progress=progress)
        cols, rows = res.table()
        if plot_dir:
            from . import plots

            plots.fig8_stability(res, plan["--plot"] / "fig8.png")
        write_netcdf(res.to_xarray(), plan["--out (its NetCDF sibling)"])
        write_table(plan["--out"], cols, rows)
    click.echo(f"{'direction':<9} {'dE/dt<0':>8} {'E start [J]':>12} {'E end [J]':>12} "
               f"{'verdict':<8} main driver (work of the term)")
    for d in res.directions:
        click.echo(f"{d.direction:<9} {100 * d.fraction_energy_rate_negative:>7.1f}% "
                   f"{d.energy_start:>12.5g} {d.energy_end:>12.5g} {d.stated_verdict:<8} "
                   f"{d.driver}")
        warn(d.warnings, f"{d.direction}: ")
