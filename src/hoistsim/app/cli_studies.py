"""``hoistsim paper``, ``hoistsim report`` and ``hoistsim sweep``."""

from __future__ import annotations

import click

from ..errors import ParameterError
from ..solvers import SOLVERS
from .shell import _guarded, main, warn


# ----------------------------------------------------------------------------
@main.command()
@click.option("--out", required=True, type=click.Path(file_okay=False),
              help="Folder for fig2…fig8 (PNG and SVG), their data (CSV, NetCDF) and "
                   "report.html.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bars on stderr (default: only on a terminal).")
@_guarded
def paper(out, progress) -> None:
    """Reproduce every figure and claim of the paper from scratch (its Section 4 case)."""
    import time

    from .report import paper_report

    t0 = time.perf_counter()
    claims = paper_report(out, progress=progress)
    for c in claims:
        mark = "reproduced" if c.reproduced else "DIFFERS   "
        click.echo(f"{mark}  {c.claim}")
        click.echo(f"            hoistsim: {c.computed}")
    click.echo(f"wrote {out}/report.html and fig2…fig8 in {time.perf_counter() - t0:.1f} s",
               err=True)


@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=click.Path(file_okay=False),
              help="Folder for the figures (PNG, SVG), data (NetCDF, CSV) and report.html.")
@click.option("--method", type=click.Choice(list(SOLVERS)), default=None,
              help="Solver (default: the case's, modal).")
@click.option("--progress/--no-progress", default=None,
              help="Progress bars on stderr (default: only on a terminal).")
@_guarded
def report(case, out, method, progress) -> None:
    """An engineering report of the hoist in CASE: frequencies, sway, energy, stability."""
    from .casefile import load_case
    from .report import case_report

    summary = case_report(load_case(case), out, method=method, progress=progress)
    click.echo(f"largest sway of the conveyance: {1e3 * summary['max_mass_displacement']:.2f} "
               f"mm at t = {summary['time_of_max']:.2f} s, "
               f"l = {summary['length_at_max']:.1f} m")
    for d, v, f in summary["stability"]:
        click.echo(f"{d}: {v} (dE/dt < 0 for {100 * f:.0f} % of the run)")
    warn(summary["warnings"])
    click.echo(f"wrote {out}/report.html", err=True)


# ----------------------------------------------------------------------------
@main.command(name="sweep")
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--vary", "varies", multiple=True, required=True, metavar="KEY=SPEC",
              help="A case-file key and its values: START:STOP:NUM (evenly spaced, both ends "
                   "included) or a comma list, e.g. system.T0=1e4:1e5:10 [units of the key]. "
                   "Repeat for more keys; every combination runs.")
@click.option("--out", required=True, type=click.Path(),
              help="Summary Dataset: NetCDF (.nc) or Zarr (.zarr). Finished cases are kept in "
                   "OUT.parts/ so that a re-run resumes.")
@click.option("--workers", type=click.IntRange(min=1), default=2, show_default=True,
              help="Worker processes of the local dask cluster.")
@click.option("--scheduler", default=None, metavar="tcp://HOST:8786",
              help="Use an existing dask.distributed scheduler instead of a local cluster.")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for max|Y| [m] against the varied keys.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: only on a terminal).")
@_guarded
def sweep_cmd(case, varies, out, workers, scheduler, plot_dir, progress) -> None:
    """Every combination of the varied keys of CASE, run on dask.distributed."""
    from pathlib import Path

    from .casefile import load_case
    from .io import write_netcdf, write_zarr
    from .sweep import parse_vary, sweep

    c = load_case(case)
    grid = dict(parse_vary(v) for v in varies)
    if len(grid) != len(varies):
        raise ParameterError("`--vary` names the same key twice; give each key once")
    out_p = Path(out)
    if out_p.suffix not in (".nc", ".zarr"):
        raise ParameterError(f"`--out` = {out!r} must end in .nc (NetCDF) or .zarr (Zarr)")
    client = None
    if scheduler:
        from dask.distributed import Client

        try:
            client = Client(scheduler, timeout=10)
        except OSError as err:
            raise ParameterError(
                f"`--scheduler` = {scheduler!r} cannot be reached: {err}"
            ) from None
    try:
        ds = sweep(c.source, grid, client=client, workers=workers,
                   store=out_p.with_name(out_p.name + ".parts"),
                   base=c.path.parent if c.path else None, progress=progress)
    finally:
        if client is not None:
            client.close()
    if out_p.suffix == ".zarr":
        write_zarr(ds, out_p)
    else:
        write_netcdf(ds, out_p)
    if plot_dir:
        from . import plots

        plots.sweep_map(ds, Path(plot_dir) / "sweep_max_mass_displacement.png")
    click.echo(f"{ds.attrs['n_cases']} cases, {ds.attrs['n_failed']} failed; wrote {out}",
               err=True)
