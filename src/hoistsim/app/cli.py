"""The ``hoistsim`` command line: a thin shell that parses, validates and delegates.

Exit status: 0 on success, 2 on bad input (the message names the key, the value
and the fix; no traceback, no file written), 1 on a solver failure, 130 when
interrupted (no half-written file is left).
"""

from __future__ import annotations

import functools
import sys

import click

from .._version import __version__
from ..errors import HoistsimError, ParameterError, SolverError
from ..solvers import SOLVERS
from ..solvers.settings import BASES, FORMULATIONS, SolverSettings

#: the frequency methods (analysis.frequencies.METHODS), listed here so that --help imports
#: no numerics; a test checks that the two agree
FREQUENCY_METHODS = ("modified", "constant", "exact", "numerical")
_SOLVER_KEYS = SolverSettings.keys()


def _key_help(name: str) -> str:
    """The help of a ``[solver]`` key, from its declaration."""
    return _SOLVER_KEYS[name].describe().replace("; default None", "")


def _fail(message: str, status: int) -> None:
    click.echo(f"hoistsim: error: {message}", err=True)
    sys.exit(status)


def _guarded(fn):
    """Turn hoistsim's own errors into a message and an exit status, never a traceback."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ParameterError as err:
            _fail(str(err), 2)
        except SolverError as err:
            _fail(str(err), 1)
        except HoistsimError as err:
            _fail(str(err), 1)
        except KeyboardInterrupt:
            _fail("interrupted; no output file was written", 130)

    return wrapper


def _parse_lengths(text: str, L: float):
    """``START:STOP:STEP`` [m], STOP included; each value in 0 < l <= L."""
    import numpy as np

    parts = text.split(":")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise ParameterError(
            f"`--lengths` = {text!r} must be START:STOP:STEP in metres, e.g. 5:390:5"
        ) from None
    if not all(np.isfinite([start, stop, step])) or step <= 0 or stop < start:
        raise ParameterError(
            f"`--lengths` = {text!r} needs finite START <= STOP and STEP > 0 [m], e.g. 5:390:5"
        )
    n = int(np.floor((stop - start) / step + 1e-9))
    values = start + step * np.arange(n + 1)
    if stop - values[-1] > 1e-9 * max(1.0, abs(stop)):
        values = np.append(values, stop)
    bad = values[(values <= 0) | (values > L)]
    if bad.size:
        raise ParameterError(
            f"`--lengths` = {text!r} contains l = {bad[0]:g} m, outside the guide ropes: "
            f"every length needs 0 < l <= L = {L:g} m"
        )
    return values


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="hoistsim")
def main() -> None:
    """Lateral (sway) dynamics of cable-guided hoists with time-varying rope length.

    Every quantity is in SI units: lengths [m], times [s], frequencies [rad/s],
    masses [kg], forces [N]. A case file (TOML) describes the hoist; see
    examples/paper.toml. Bad input exits with status 2 and a message naming the key.
    """


# ----------------------------------------------------------------------------
@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--lengths", metavar="START:STOP:STEP",
              help="Rope lengths [m] (STOP included). Without it, follow the case's motion "
                   "on the solver's time grid.")
@click.option("--modes", type=click.IntRange(min=1), default=6, show_default=True,
              help="Number of natural frequencies.")
@click.option("--method", type=click.Choice(FREQUENCY_METHODS), default="exact",
              show_default=True,
              help="modified: sin(ωx/c) with the paper's c(t), Eq. (16); constant: "
                   "c = sqrt(Tc/rho1); exact: Bessel J0/Y0; numerical: Chebyshev eigen-solve.")
@click.option("--accel", type=float, default=0.0, show_default=True,
              help="Frozen rope acceleration a [m/s^2] (with --lengths); must be < g.")
@click.option("--rail", is_flag=True,
              help="Rail-guided limit: the conveyance pinned laterally (ke = inf, no guide mass).")
@click.option("--rail-stiffness", type=float, default=None, metavar="KE",
              help="With --rail: a finite rail stiffness ke [N/m] instead of the pinned limit "
                   "(the paper uses 1e8).")
@click.option("--constant-tension", type=click.Choice(["bottom", "top", "mean"]),
              default="bottom", show_default=True,
              help="Tension Tc [N] of the constant method: at the conveyance, at the head "
                   "sheave, or their mean.")
@click.option("--derivatives", is_flag=True,
              help="When following the motion, add d omega/dt [rad/s^2] and d2 omega/dt2 "
                   "[rad/s^3] columns.")
@click.option("--frozen-acceleration/--no-frozen-acceleration", default=True, show_default=True,
              help="When following the motion: put a(t) into the tension (the paper's c(t); "
                   "omega then jumps where a jumps), or a = 0 (omega depends on l alone and is "
                   "as smooth as l(t)).")
@click.option("--crossings", "crossings_out", type=click.Path(dir_okay=False), default=None,
              help="When following the motion, write the resonance crossings (CSV: "
                   "mode,frequency,time,length,rising).")
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Output CSV: length,omega_1..N [m, rad/s] (or time,length,omega_1..N).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Draw Fig. 3 (modified, constant and exact with the excitation line) or, "
                   "with --rail, Fig. 4 (cable- against rail-guided). Format from the suffix.")
@_guarded
def frequencies(case, lengths, modes, method, accel, rail, rail_stiffness, constant_tension,
                derivatives, frozen_acceleration, crossings_out, out, plot) -> None:
    """Natural frequencies [rad/s] of the hoist in CASE against rope length or time."""
    import numpy as np

    from ..analysis.frequencies import frequencies_along, natural_frequencies
    from .casefile import load_case
    from .io import write_csv

    c = load_case(case)
    hoist = c.hoist
    if rail_stiffness is not None and not rail:
        raise ParameterError("`--rail-stiffness` needs `--rail`")
    rail_hoist = hoist.as_rail(np.inf if rail_stiffness is None else rail_stiffness)
    used = rail_hoist if rail else hoist
    Omega = list(c.excitation.frequencies)
    kw = {"constant_tension": constant_tension}
    if lengths is not None:
        l = _parse_lengths(lengths, hoist.L)
        hoist.check_acceleration("--accel", accel)
        om = natural_frequencies(used, l, modes, method=method, accel=accel, **kw)
        header = ["length"] + [f"omega_{i}" for i in range(1, modes + 1)]
        cols = [l, *om.T]
        if plot:
            from . import plots

            if rail:
                cable = natural_frequencies(hoist, l, modes, method=method, accel=accel, **kw)
                plots.fig4_rail(l, cable, om, plot, excitation=Omega, method=method)
            else:
                data = {m: natural_frequencies(hoist, l, modes, method=m, accel=accel, **kw)
                        for m in ("modified", "constant", "exact")}
                plots.fig3_frequencies(l, data, plot, excitation=Omega)
        write_csv(out, header, cols)
        click.echo(f"wrote {out}: {l.size} lengths x {modes} modes ({method})", err=True)
        return
    t = c.time_grid()
    hist = frequencies_along(used, c.motion, t, modes, method=method, excitation_frequencies=Omega,
                             frozen_acceleration=frozen_acceleration, **kw)
    header = ["time", "length"] + [f"omega_{i}" for i in range(1, modes + 1)]
    cols = [hist.time, hist.length, *hist.omega.T]
    if derivatives:
        header += [f"omega_dot_{i}" for i in range(1, modes + 1)]
        header += [f"omega_ddot_{i}" for i in range(1, modes + 1)]
        cols += [*hist.omega_dot.T, *hist.omega_ddot.T]
    if plot:
        from . import plots

        data = {m: natural_frequencies(used, hist.length, modes, method=m, **kw)
                for m in ("modified", "constant", "exact")}
        order = np.argsort(hist.length, kind="stable")
        plots.fig3_frequencies(hist.length[order], {k: v[order] for k, v in data.items()}, plot,
                               excitation=Omega)
    if crossings_out:
        cr = hist.crossings
        write_csv(crossings_out, ["mode", "frequency", "time", "length", "rising"],
                  [[x.mode for x in cr], [x.frequency for x in cr], [x.time for x in cr],
                   [x.length for x in cr], [float(x.rising) for x in cr]])
    write_csv(out, header, cols)
    click.echo(f"wrote {out}: {t.size} times x {modes} modes ({method})", err=True)
    if hist.crossings:
        click.echo("resonance crossings (omega_i = excitation frequency):")
        click.echo(f"{'mode':>4} {'Omega [rad/s]':>13} {'time [s]':>9} {'length [m]':>10}")
        for x in hist.crossings:
            click.echo(f"{x.mode:>4d} {x.frequency:>13.6g} {x.time:>9.3f} {x.length:>10.3f}")


# ----------------------------------------------------------------------------
@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Output CSV: time,length,velocity,acceleration [s, m, m/s, m/s^2].")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Draw Fig. 2 (l, v and a against time). Format from the suffix.")
@_guarded
def profile(case, out, plot) -> None:
    """The winding motion of CASE on the solver's time grid (Fig. 2)."""
    from .casefile import load_case
    from .io import write_csv

    c = load_case(case)
    st = c.motion(c.time_grid())
    if plot:
        from . import plots

        plots.fig2_profile(st.time, st.length, st.velocity, st.acceleration, plot)
    write_csv(out, ["time", "length", "velocity", "acceleration"],
              [st.time, st.length, st.velocity, st.acceleration])
    click.echo(f"wrote {out}: {st.time.size} times, {st.time[-1]:g} s, "
               f"l = {st.length[0]:g} -> {st.length[-1]:g} m", err=True)


# ----------------------------------------------------------------------------
@main.command(name="simulate")
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Output NetCDF file (time [s], mode, above_mass [m]; every variable with "
                   "units).")
@click.option("--method", type=click.Choice(list(SOLVERS)), default=None,
              help="; ".join(f"{k}: {d}" for k, (_, d, _) in SOLVERS.items())
                   + " (overrides solver.method).")
@click.option("--elements", type=click.IntRange(min=1), default=None,
              help=f"Direct solver: {_key_help('elements')}.")
@click.option("--order", type=click.IntRange(min=1), default=None,
              help=f"Direct solver: {_key_help('order')}.")
@click.option("--formulation", type=click.Choice(list(FORMULATIONS)), default=None,
              help="; ".join(f"{k}: {d}" for k, d in FORMULATIONS.items())
                   + " (modal; overrides solver.formulation).")
@click.option("--basis", type=click.Choice(list(BASES)), default=None,
              help="; ".join(f"{k}: {d}" for k, d in BASES.items())
                   + " (modal, consistent formulation; overrides solver.basis).")
@click.option("--modes", type=click.IntRange(min=1), default=None,
              help=f"{_key_help('modes')} (overrides solver.modes).")
@click.option("--dt", type=float, default=None,
              help=f"{_key_help('dt')} (overrides solver.dt).")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for Fig. 5 (conveyance and rope point), Fig. 6 (q1..q6) and "
                   "Fig. 7 (energy [J] and its rate [W]).")
@click.option("--csv", "csv", is_flag=True,
              help="Also write the scalar series [s, m, m/s, m/s^2] as CSV beside --out.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: only on a terminal).")
@_guarded
def simulate_cmd(case, out, method, elements, order, formulation, basis, modes, dt, plot_dir,
                 csv, progress) -> None:
    """Lateral response of the hoist in CASE along its motion (NetCDF, optional CSV, plots)."""
    from pathlib import Path

    import numpy as np

    from ..analysis.response import simulate
    from ..analysis.summary import peak
    from .casefile import load_case
    from .io import write_csv, write_netcdf

    c = load_case(case)
    res = simulate(c, method=method, formulation=formulation, basis=basis, modes=modes, dt=dt,
                   elements=elements, order=order, progress=progress)
    if plot_dir:
        from . import plots

        folder = Path(plot_dir)
        plots.fig5_response(res, folder / "fig5.png")
        plots.fig6_coordinates(res, folder / "fig6.png")
        if res.energy is not None:
            plots.fig7_energy(res.energy, folder / "fig7.png")
    if csv:
        k = res.kin
        cols = [res.time, k.l, k.v, k.a, k.e, res.mass_displacement]
        header = ["time", "length", "velocity", "acceleration", "excitation",
                  "mass_displacement"]
        for j, d in enumerate(res.above_mass):
            header.append(f"displacement_above_mass_{d:g}")
            cols.append(res.displacement_above_mass[:, j])
        write_csv(Path(out).with_suffix(".csv"), header, cols)
    write_netcdf(res.to_xarray(), out)
    Ymax, t_max = peak(res.time, res.mass_displacement)
    click.echo(f"wrote {out}: {res.time.size} steps, {res.settings['method']} "
               f"({res.settings['formulation']}, {res.settings['basis']})", err=True)
    click.echo(f"max |Y| = {Ymax:.6g} m at t = {t_max:.2f} s, "
               f"l = {np.interp(t_max, res.time, res.kin.l):.2f} m")


# ----------------------------------------------------------------------------
@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Output CSV, one row per direction: direction,fraction_energy_rate_negative,"
                   "energy_start,energy_end,verdict,... [J]; the energy series go to the "
                   "NetCDF file of the same name.")
@click.option("--amplitude", type=float, default=0.01, show_default=True,
              help="Initial amplitude A [m] of y(x,0) = A sin(pi x/l(0)), at rest, e = 0.")
@click.option("--method", type=click.Choice(list(SOLVERS)), default=None,
              help="Solver (default: the case's, modal).")
@click.option("--modes", type=click.IntRange(min=1), default=None,
              help=f"{_key_help('modes')}.")
@click.option("--dt", type=float, default=None, help=f"{_key_help('dt')}.")
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for Fig. 8 (dE/dt when lowering and hoisting, by term).")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: only on a terminal).")
@_guarded
def stability(case, out, amplitude, method, modes, dt, plot_dir, progress) -> None:
    """Free vibration along CASE's motion and its reverse: the sign of dE/dt [W]."""
    import math
    from pathlib import Path

    from ..analysis.stability import stability as run
    from .casefile import load_case
    from .io import write_netcdf, write_table

    c = load_case(case)
    if not (math.isfinite(amplitude) and amplitude != 0):
        raise ParameterError(f"`--amplitude` = {amplitude:g} m must be a non-zero number")
    kw = {k: v for k, v in (("modes", modes), ("dt", dt)) if v is not None}
    res = run(c, amplitude=amplitude, method=method, progress=progress, **kw)
    cols = ["direction", "fraction_energy_rate_negative", "energy_start", "energy_end",
            "verdict", "energy_max", "work_top_flux", "work_jerk", "work_guide",
            "fraction_energy_rate_paper_negative"]
    rows = [[getattr(d, k) for k in cols] for d in res.directions]
    if plot_dir:
        from . import plots

        plots.fig8_stability(res, Path(plot_dir) / "fig8.png")
    write_netcdf(res.to_xarray(), Path(out).with_suffix(".nc"))
    write_table(out, cols, rows)
    click.echo(f"{'direction':<9} {'dE/dt<0':>8} {'E start [J]':>12} {'E end [J]':>12} "
               f"{'verdict':<8} main driver (work of the term)")
    for d in res.directions:
        click.echo(f"{d.direction:<9} {100 * d.fraction_energy_rate_negative:>7.1f}% "
                   f"{d.energy_start:>12.5g} {d.energy_end:>12.5g} {d.verdict:<8} {d.driver}")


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


if __name__ == "__main__":  # pragma: no cover
    main()


__all__ = ["main"]
