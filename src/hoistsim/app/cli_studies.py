"""``hoistsim paper``, ``hoistsim report`` and ``hoistsim sweep``."""

from __future__ import annotations

import click

from ..errors import ParameterError, SolverError
from .shell import _guarded, main, output_options, warn
from .solver_flags import method_option


# ----------------------------------------------------------------------------
@main.command()
@click.option("--out", required=True, type=str,
              help="Folder for fig2…fig8 (PNG and SVG), their data (CSV, NetCDF) and "
                   "report.html.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bars on stderr (default: only on a terminal).")
@output_options
@_guarded
def paper(out, progress) -> None:
    """Reproduce every figure and claim of the paper from scratch (its Section 4 case)."""
    import time

    from .outputs import Outputs
    from .report import paper_report

    t0 = time.perf_counter()
    with Outputs("paper") as plan:
        plan.folder("--out", out)
        plan.ready()
        _paper_budget()
        claims = paper_report(plan["--out"], progress=progress)
    for c in claims:
        mark = "comparison" if c.comparison else "reproduced" if c.reproduced else "DIFFERS   "
        click.echo(f"{mark}  {c.claim}")
        click.echo(f"            hoistsim: {c.computed}"
                   + ("" if c.reliable else "  (UNRELIABLE: the self-check is over tolerance)"))
    warn(sorted({w for c in claims for w in c.warnings}))
    click.echo(f"wrote {out}/report.html and fig2…fig8 in {time.perf_counter() - t0:.1f} s",
               err=True)


def _paper_budget() -> None:
    """Refuse --max-memory below what ``paper`` needs, before anything is written: its
    case's run, twice (the runs follow one another; the results kept for the figures are
    small beside a run: measured peak 440 MB resident, the estimate 270 MB above the
    interpreter's)."""
    from ..analysis.budget import check_run, format_bytes
    from .casefile import load_case
    from .prepare import limit
    from .report import PAPER_CASE

    case = load_case(PAPER_CASE)
    need, budget = check_run(case, case.solver, {}, float("inf"), runs=2), limit()
    if need > budget:
        raise ParameterError(
            f"`--max-memory` = {format_bytes(budget)}: `hoistsim paper` needs about "
            f"{format_bytes(need)} (its case is fixed: the paper's); raise --max-memory")


@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=str,
              help="Folder for the figures (PNG, SVG), data (NetCDF, CSV) and report.html.")
@method_option("Solver (default: the case's, auto).")
@click.option("--progress/--no-progress", default=None,
              help="Progress bars on stderr (default: only on a terminal).")
@output_options
@_guarded
def report(case, out, method, progress) -> None:
    """An engineering report of the hoist in CASE: frequencies, sway, energy, stability."""
    from ..analysis.budget import check_frequencies, check_grid
    from .outputs import Outputs
    from .prepare import check_budget, limit, load
    from .report import CLEARANCE_FILES, REPORT_FILES, case_report

    with Outputs("report") as plan:
        plan.folder("--out", out, REPORT_FILES + CLEARANCE_FILES)
        c, names = load(case, plan, method=method)
        plan.ready()
        check_budget(c, c.solver, names, runs=4 if c.shaft is not None else 3)
        n_t = check_grid(c, {}, limit())
        check_frequencies(4 * n_t, c.solver.n_modes, "exact", "solver.dt", limit(),
                          key_modes="solver.modes")
        summary = case_report(c, plan["--out"], progress=progress)
    click.echo(f"largest sway of the conveyance: {1e3 * summary['max_mass_displacement']:.2f} "
               f"mm at t = {summary['time_of_max']:.2f} s, "
               f"l = {summary['length_at_max']:.1f} m")
    if summary["axis_y"]:
        Yy, ty = summary["max_mass_displacement_y"], summary["time_of_max_y"]
        click.echo(f"largest sway of the conveyance on axis y: {1e3 * Yy:.2f} mm at "
                   f"t = {ty:.2f} s")
    for d, v, f in summary["stability"]:
        click.echo(f"{d}: {v} (dE/dt < 0 for {100 * f:.0f} % of the run)")
    if "clearance_verdict" in summary:
        click.echo(summary["clearance_verdict"])
    warn(summary["warnings"])
    click.echo(f"wrote {out}/report.html", err=True)


# ----------------------------------------------------------------------------
@main.command(name="sweep")
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--vary", "varies", multiple=True, required=True, metavar="KEY=SPEC",
              help="A case-file key and its values: START:STOP:NUM (evenly spaced, both ends "
                   "included) or a comma list, e.g. system.T0=1e4:1e5:10 [units of the key]; "
                   "a key of [[loads]] names the table by its index, e.g. "
                   "loads[0].peak=1000,2000. Repeat for more keys; every combination runs.")
@click.option("--out", required=True, type=str,
              help="Summary Dataset: NetCDF (.nc) or Zarr (.zarr). Finished cases are kept in "
                   "OUT.parts/ so that a re-run resumes.")
@click.option("--workers", type=click.IntRange(min=1), default=2, show_default=True,
              help="Worker processes of the local dask cluster (at most 4 x the CPUs).")
@click.option("--scheduler", default=None, metavar="tcp://HOST:8786",
              help="Use an existing dask.distributed scheduler instead of a local cluster.")
@click.option("--plot", "plot_dir", type=str, default=None,
              help="Folder for max|Y| [m] against the varied keys (and, for a case with "
                   "[shaft], min_clearance_margin [m] with its zero line).")
@click.option("--summaries", default=None, metavar="NAME[,NAME...]",
              help="The summary variables to compute, comma-separated (default: all). A "
                   "case makes only the runs they need: e.g. min_clearance_margin runs the "
                   "clearance check alone, without the stability study.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: only on a terminal).")
@output_options
@_guarded
def sweep_cmd(case, varies, out, workers, scheduler, plot_dir, summaries, progress) -> None:
    """Every combination of the varied keys of CASE, run on dask.distributed.

    Exit status: 0 when every case ran; 3 when some cases failed (the summary is written,
    the failed cases carry their message in `error`); 2 when every case was invalid; 1
    when every case failed in the solver.
    """
    from pathlib import Path

    from .sweep import locked

    lock = locked(Path(str(out) + ".parts"))
    try:
        n, failed = _sweep(case, varies, out, workers, scheduler, plot_dir, progress, lock,
                           summaries)
    finally:
        lock.release()
    click.echo(f"{n} case{'s' * (n != 1)}, {failed} failed; wrote {out}", err=True)
    if failed:
        click.echo(f"hoistsim: {failed} of {n} cases failed (see the `error` variable); "
                   "exit status 3", err=True)
        raise SystemExit(3)


def _plan_sweep(plan, out, plot_dir, summaries):
    """Declare the sweep's outputs: ``--out`` by its suffix, and the maps of ``--plot`` that
    ``--summaries`` computes.  Returns the summaries and the maps."""
    from pathlib import Path

    from .sweep import wanted_summaries

    suffix = Path(out).suffix
    if suffix == ".zarr":
        plan.folder("--out", out, kind="zarr")
    elif suffix == ".nc" or not out:
        plan.file("--out", out, "nc")
    else:
        raise ParameterError(f"`--out` = {out!r} must end in .nc (NetCDF) or .zarr (Zarr)")
    wanted = wanted_summaries(None if summaries is None else summaries.split(","),
                              "--summaries")
    maps = [k for k in ("max_mass_displacement", "min_clearance_margin") if k in wanted]
    if plot_dir is not None:
        if not maps:
            raise ParameterError(
                f"`--plot` = {plot_dir!r} draws max_mass_displacement and "
                "min_clearance_margin, and `--summaries` asks for neither; add one of "
                "them or leave --plot out")
        plan.folder("--plot", plot_dir, [f"sweep_{k}.png" for k in maps])
    return wanted, maps


def _sweep(case, varies, out, workers, scheduler, plot_dir, progress, lock, summaries=None):
    from pathlib import Path

    from .outputs import Outputs, write_netcdf, write_zarr
    from .prepare import check_sweep, limit, load
    from .sweep import check_keys, parse_vary, sweep

    with Outputs("sweep") as plan:
        wanted, maps = _plan_sweep(plan, out, plot_dir, summaries)
        c = load(case, plan)
        grid = dict(parse_vary(v) for v in varies)
        last = [k.split(".")[-1] for k in grid]
        if len(grid) != len(varies) or len(set(last)) != len(last):
            raise ParameterError(f"`--vary` names the same key (or last name) twice: {list(grid)}"
                                 "; vary each once")
        check_keys(c.source, grid)
        if (summaries is not None and "min_clearance_margin" in wanted and c.shaft is None
                and not any(k.startswith("shaft.") for k in grid)):
            raise ParameterError(
                "`--summaries` asks for min_clearance_margin, and the case has no [shaft] "
                "table to check clearances against; add one (`shaft.clearance_x` and/or "
                "`shaft.clearance_y` [m]) or leave the name out")
        check_sweep({k: len(v) for k, v in grid.items()}, workers, limit())
        _check_scheduler(scheduler)
        plan.ready()
        out_p = Path(out)
        try:
            store = lock.acquire()
            with _client(scheduler) as client:
                ds = sweep(c.source, grid, client=client, workers=workers, store=store,
                           base=c.path.parent if c.path else None, progress=progress,
                           summaries=wanted)
            n, failed = ds.attrs["n_cases"], ds.attrs["n_failed"]
            if failed == n:
                lock.discard()
                _all_failed(ds)
            if out_p.suffix == ".zarr":
                write_zarr(ds, plan["--out"])
            else:
                write_netcdf(ds, plan["--out"])
            if plot_dir:
                from . import plots

                if "max_mass_displacement" in maps:
                    plots.sweep_map(ds, plan["--plot"] / "sweep_max_mass_displacement.png")
                if c.shaft is not None and "min_clearance_margin" in maps:  # margin >= 0
                    plots.sweep_map(ds, plan["--plot"] / "sweep_min_clearance_margin.png",
                                    "min_clearance_margin", contour=0.0)
        except BaseException:
            # failed, refused or interrupted before its first part: no empty OUT.parts/ left
            # (removed before the plan removes the folders it made); parts stay for a resume
            lock.discard_if_empty()
            raise
    return n, failed


def _all_failed(ds) -> None:
    errors = [str(e) for e in ds["error"].values.ravel()]
    invalid = all(e.startswith(("ParameterError", "CaseFileError")) for e in errors)
    which = "the only case" if len(errors) == 1 else f"every one of the {len(errors)} cases"
    msg = f"{which} failed, e.g. {errors[0][:300]}; nothing was written"
    if invalid:
        raise ParameterError(f"`--vary`: {msg}")
    raise SolverError(msg)


def _check_scheduler(scheduler) -> None:
    if scheduler is None:
        return
    from urllib.parse import urlsplit

    try:
        u = urlsplit(scheduler)
        ok = u.scheme in ("tcp", "tls", "ws", "wss", "inproc") and bool(u.hostname) and \
            (u.port is None or 0 < u.port < 65536)
    except ValueError:
        ok = False
    if not ok:
        raise ParameterError(f"`--scheduler` = {scheduler!r} is not a scheduler address; "
                             "use tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786")


class _client:
    """A dask client for ``--scheduler`` (None: sweep starts its own local cluster)."""

    def __init__(self, scheduler) -> None:
        self.scheduler, self.client = scheduler, None

    def __enter__(self):
        if self.scheduler:
            from dask.distributed import Client

            try:
                self.client = Client(self.scheduler, timeout=10)
            except (OSError, ValueError, TypeError, TimeoutError) as err:
                raise ParameterError(
                    f"`--scheduler` = {self.scheduler!r} cannot be reached: {err}") from None
        return self.client

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close()
