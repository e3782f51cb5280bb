"""``hoistsim frequencies`` and ``hoistsim profile``."""

from __future__ import annotations

import click

from .._validate import not_huge
from ..errors import ParameterError
from .shell import FREQUENCY_METHODS, _guarded, main, output_options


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
    from .prepare import count_lengths, limit

    count_lengths(start, stop, step, limit())
    n = int(np.floor((stop - start) / step + 1e-9))
    values = start + step * np.arange(n + 1)
    if stop - values[-1] > 1e-9 * max(1.0, abs(stop)):
        values = np.append(values, stop)
    bad = values[(values <= 0) | (values > L)]
    if bad.size:
        worst = bad[np.argmax(np.abs(bad - L / 2))]
        raise ParameterError(
            f"`--lengths` = {text!r} contains l = {worst:g} m, outside the guide ropes: "
            f"every length needs 0 < l <= L = {L:g} m"
        )
    return values


# ----------------------------------------------------------------------------
CROSSINGS_HEADER = ("mode", "frequency", "time", "length", "rising")


def _frequency_header(lead: list[str]):
    """Whether a header line is one ``frequencies --out`` writes, for any number of modes:
    ``lead``, then ``omega_1..omega_n`` (along the motion with --derivatives, then
    ``omega_dot_1..n`` and ``omega_ddot_1..n``)."""
    def omegas(stem: str, n: int) -> list[str]:
        return [f"{stem}_{i}" for i in range(1, n + 1)]

    def ours(line: str) -> bool:
        cols = line.split(",")
        rest, n = cols[len(lead):], (len(cols) - len(lead)) // 3
        return cols[:len(lead)] == lead and bool(rest) and (
            rest == omegas("omega", len(rest)) or lead[0] == "time" and 3 * n == len(rest)
            and rest == omegas("omega", n) + omegas("omega_dot", n) + omegas("omega_ddot", n))

    return ours


@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--lengths", metavar="START:STOP:STEP",
              help="Rope lengths [m] (STOP included). Without it, follow the case's motion "
                   "on the solver's time grid.")
@click.option("--modes", type=click.IntRange(min=1), default=None,
              help="Number of natural frequencies (default: the case's solver.modes, else 6).")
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
@click.option("--crossings", "crossings_out", type=str, default=None,
              help="When following the motion, write the resonance crossings (CSV: "
                   "mode,frequency,time,length,rising).")
@click.option("--out", required=True, type=str,
              help="Output CSV: length,omega_1..N [m, rad/s] (or time,length,omega_1..N).")
@click.option("--plot", type=str, default=None,
              help="Draw Fig. 3 (modified, constant and exact with the excitation line) or, "
                   "with --rail, Fig. 4 (cable- against rail-guided). Format from the suffix.")
@output_options
@_guarded
def frequencies(case, lengths, modes, method, accel, rail, rail_stiffness, constant_tension,
                derivatives, frozen_acceleration, crossings_out, out, plot) -> None:
    """Natural frequencies [rad/s] of the hoist in CASE against rope length or time."""
    from .outputs import Outputs
    from .prepare import load

    _refuse_unused(lengths, method, accel, rail, rail_stiffness)
    with Outputs("frequencies") as plan:
        plan.file("--out", out, "csv", header=_frequency_header(
            ["length"] if lengths else ["time", "length"]))
        if crossings_out is not None:
            plan.file("--crossings", crossings_out, "csv", header=",".join(CROSSINGS_HEADER))
        if plot is not None:
            plan.file("--plot", plot, "plot")
        c = load(case, plan)
        plan.ready()
        if modes is None:
            modes = c.solver.n_modes if "modes" in c.source.get("solver", {}) else 6
        not_huge("--modes", modes)
        if lengths is not None:
            _at_lengths(c, lengths, modes, method, accel, rail, rail_stiffness,
                        constant_tension, plot, out, plan)
            return
        used = _used_hoist(c.hoist, rail, rail_stiffness)
        _along_motion(c, used, modes, method, list(c.excitation.frequencies),
                      {"constant_tension": constant_tension}, frozen_acceleration,
                      derivatives, plot, crossings_out, out, plan)


def _refuse_unused(lengths, method, accel, rail, rail_stiffness) -> None:
    """An option that has no effect in this mode is refused, never silently ignored."""
    ctx = click.get_current_context()

    def given(name):
        src = ctx.get_parameter_source(name)
        return src is not None and src.name == "COMMANDLINE"

    if rail_stiffness is not None and not rail:
        raise ParameterError("`--rail-stiffness` needs `--rail`")
    unused = []
    if lengths is not None:
        unused += [o for o, n in (("--crossings", "crossings_out"),
                                  ("--derivatives", "derivatives"),
                                  ("--frozen-acceleration/--no-frozen-acceleration",
                                   "frozen_acceleration")) if given(n)]
    elif given("accel"):
        unused.append("--accel")
    if given("constant_tension") and method != "constant":
        unused.append("--constant-tension")
    if unused:
        raise ParameterError(
            f"`{unused[0]}` has no effect here (" + ("with --lengths" if lengths is not None
                                                     and unused[0] != "--constant-tension"
                                                     else "in this mode") +
            "): --crossings, --derivatives and --frozen-acceleration apply when following "
            "the motion, --accel only with --lengths, --constant-tension only with "
            "--method constant; remove it")


def _used_hoist(hoist, rail, rail_stiffness):
    import numpy as np

    if rail_stiffness is not None and not (np.isfinite(rail_stiffness) and rail_stiffness > 0):
        raise ParameterError(f"`--rail-stiffness` = {rail_stiffness:g} N/m must be a positive "
                             "finite stiffness (omit it for the pinned limit)")
    return hoist.as_rail(np.inf if rail_stiffness is None else rail_stiffness) if rail \
        else hoist


def _at_lengths(c, lengths, modes, method, accel, rail, rail_stiffness, constant_tension,
                plot, out, plan) -> None:
    from ..analysis.budget import check_frequencies
    from ..analysis.frequencies import natural_frequencies
    from .outputs import write_csv
    from .prepare import limit

    hoist = c.hoist
    used = _used_hoist(hoist, rail, rail_stiffness)
    Omega = list(c.excitation.frequencies)
    kw = {"constant_tension": constant_tension}
    l = _parse_lengths(lengths, hoist.L)
    check_frequencies(float(l.size) * (4 if plot else 1), modes, method, "--lengths", limit(),
                      key_modes="--modes")
    _check_accel(hoist, accel)
    om = natural_frequencies(used, l, modes, method=method, accel=accel, **kw)
    header = ["length"] + [f"omega_{i}" for i in range(1, modes + 1)]
    if plot:
        from . import plots

        if rail:
            cable = natural_frequencies(hoist, l, modes, method=method, accel=accel, **kw)
            plots.fig4_rail(l, cable, om, plan["--plot"], excitation=Omega, method=method)
        else:
            data = {m: natural_frequencies(hoist, l, modes, method=m, accel=accel, **kw)
                    for m in ("modified", "constant", "exact")}
            plots.fig3_frequencies(l, data, plan["--plot"], excitation=Omega)
    write_csv(plan["--out"], header, [l, *om.T])
    click.echo(f"wrote {out}: {l.size} lengths x {modes} modes ({method})", err=True)


def _check_accel(hoist, accel) -> None:
    import math

    if math.isnan(accel):
        raise ParameterError("`--accel` = nan m/s^2 is not a number; give an acceleration "
                             f"below g = {hoist.g:g} m/s^2, e.g. 0")
    if abs(accel) > 10 * hoist.g:
        raise ParameterError(f"`--accel` = {accel:g} m/s^2 is beyond any hoist (|a| <= "
                             f"{10 * hoist.g:g} m/s^2) and must be below g = {hoist.g:g}")
    hoist.check_acceleration("--accel", accel)


def _along_motion(c, used, modes, method, Omega, kw, frozen_acceleration, derivatives, plot,
                  crossings_out, out, plan) -> None:
    """``frequencies`` without ``--lengths``: ω_i(t) along the case's motion."""
    import numpy as np

    from ..analysis.budget import check_frequencies, check_grid
    from ..analysis.frequencies import natural_frequencies
    from ..analysis.resonance import frequencies_along
    from .outputs import write_csv
    from .prepare import limit

    n_t = check_grid(c, {}, limit(), per_step=8 * 60.0 + 8 * 12 * modes,
                     sized=("--modes", modes, 8 * 12 * modes))
    check_frequencies(n_t * (4 if plot else 1), modes, method, "solver.dt", limit(),
                      key_modes="--modes")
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
        plots.fig3_frequencies(hist.length[order], {k: v[order] for k, v in data.items()},
                               plan["--plot"], excitation=Omega)
    if crossings_out:
        cr = hist.crossings
        write_csv(plan["--crossings"], list(CROSSINGS_HEADER),
                  [[x.mode for x in cr], [x.frequency for x in cr], [x.time for x in cr],
                   [x.length for x in cr], [float(x.rising) for x in cr]])
    write_csv(plan["--out"], header, cols)
    click.echo(f"wrote {out}: {t.size} times x {modes} modes ({method})", err=True)
    if hist.crossings:
        click.echo("resonance crossings (omega_i = excitation frequency):")
        click.echo(f"{'mode':>4} {'Omega [rad/s]':>13} {'time [s]':>9} {'length [m]':>10}")
        for x in hist.crossings:
            click.echo(f"{x.mode:>4d} {x.frequency:>13.6g} {x.time:>9.3f} {x.length:>10.3f}")


# ----------------------------------------------------------------------------
@main.command()
@click.argument("case", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=str,
              help="Output CSV: time,length,velocity,acceleration [s, m, m/s, m/s^2].")
@click.option("--plot", type=str, default=None,
              help="Draw Fig. 2 (l, v and a against time). Format from the suffix.")
@output_options
@_guarded
def profile(case, out, plot) -> None:
    """The winding motion of CASE on the solver's time grid (Fig. 2)."""
    from ..analysis.budget import check_grid
    from .outputs import Outputs, write_csv
    from .prepare import limit, load

    with Outputs("profile") as plan:
        plan.file("--out", out, "csv", header="time,length,velocity,acceleration")
        if plot is not None:
            plan.file("--plot", plot, "plot")
        c = load(case, plan)
        plan.ready()
        check_grid(c, {}, limit())
        st = c.motion(c.time_grid())
        if plot:
            from . import plots

            plots.fig2_profile(st.time, st.length, st.velocity, st.acceleration, plan["--plot"])
        write_csv(plan["--out"], ["time", "length", "velocity", "acceleration"],
                  [st.time, st.length, st.velocity, st.acceleration])
    click.echo(f"wrote {out}: {st.time.size} times, {st.time[-1]:g} s, "
               f"l = {st.length[0]:g} -> {st.length[-1]:g} m", err=True)
