"""All figures of hoistsim (the only module that imports matplotlib).

Each function draws one of the paper's figures from computed data and labels every
axis with its unit.  It draws into the axes given as ``ax=`` (one Axes, or an array of
them for a figure of several panels) or into a new figure, saves that figure atomically
to ``path`` when one is given (format from the file suffix) and returns it.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .context import current_creator  # noqa: E402
from .outputs import atomic_path  # noqa: E402

_OURS = "_hoistsim_owned"

__all__ = [
    "fig2_profile", "fig3_frequencies", "fig4_rail", "fig5_response", "fig6_coordinates",
    "fig7_energy", "fig8_stability", "compare_response", "envelope", "frequency_diagram",
    "sweep_map", "clearance_drawing", "design_drawing",
]

_METHOD_STYLE = {
    "modified": dict(color="C0", ls="-", label="modified c(t)"),
    "constant": dict(color="C1", ls="--", label="constant c"),
    "exact": dict(color="k", ls=":", lw=2.0, label="exact (Bessel)"),
    "numerical": dict(color="C2", ls="-.", label="numerical (Chebyshev)"),
}


def _axes(ax, *args, **kwargs):
    """``(figure, axes)``: the given axes and their figure, or a new figure of our own."""
    if ax is None:
        fig, ax = plt.subplots(*args, **kwargs)
        setattr(fig, _OURS, True)
        return fig, ax
    first = np.ravel(ax)[0] if isinstance(ax, np.ndarray | list | tuple) else ax
    return first.figure, (np.asarray(ax) if isinstance(ax, list | tuple) else ax)


@contextlib.contextmanager
def _quiet_postscript():
    """PostScript has no transparency: matplotlib renders the translucent bands opaque and
    logs so on stderr, where a command promises only its own lines."""
    log = logging.getLogger("matplotlib.backends.backend_ps")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


def _save(fig, path):
    """Save to one path or to each of several (e.g. PNG and SVG), atomically; close a figure
    of our own once saved.  Returns the figure."""
    if path is None:
        return fig
    # the layout is fitted once, here; bbox_inches="tight" would draw every figure once more
    # per file to trim its margins (the paper's nine figures: 1.4 s of 5 s)
    fig.tight_layout()
    for p in (path if isinstance(path, list | tuple) else [path]):
        with atomic_path(p) as tmp, _quiet_postscript():
            fmt = Path(p).suffix.lstrip(".") or "png"
            fig.savefig(tmp, dpi=150, format=fmt,
                        metadata={"Creator": current_creator()})
    if getattr(fig, _OURS, False):
        plt.close(fig)
    return fig


def fig2_profile(time, length, velocity, acceleration, path=None, *, title="Movement profile",
                 ax=None):
    """Fig. 2: l(t) [m], v(t) [m/s] and a(t) [m/s²] in three panels."""
    fig, ax = _axes(ax, 3, 1, sharex=True, figsize=(6, 6.5))
    for axis, y, lab in zip(
        ax, (length, velocity, acceleration),
        ("length l [m]", "velocity v [m/s]", "acceleration a [m/s²]"), strict=True,
    ):
        axis.plot(time, y, "k-")
        axis.set_ylabel(lab)
        axis.grid(alpha=0.3)
    ax[-1].set_xlabel("time t [s]")
    ax[0].set_title(title)
    return _save(fig, path)


def fig3_frequencies(
    lengths, omegas: Mapping[str, np.ndarray], path=None, *, excitation: Sequence[float] = (),
    title="First natural frequencies against rope length", ax=None,
):
    """Fig. 3: ω_i(l) [rad/s] by each method, with the excitation frequency lines."""
    fig, ax = _axes(ax, figsize=(7, 5))
    for method, om in omegas.items():
        style = dict(_METHOD_STYLE.get(method, {"label": method}))
        for i in range(om.shape[1]):
            ax.plot(lengths, om[:, i], **(style if i == 0 else {**style, "label": None}))
    _excitation_lines(ax, excitation)
    _frequency_axes(ax, lengths, omegas, excitation, title)
    return _save(fig, path)


def fig4_rail(lengths, cable, rail, path=None, *, excitation: Sequence[float] = (),
              method="exact", ax=None):
    """Fig. 4: cable-guided against rail-guided natural frequencies [rad/s]."""
    fig, ax = _axes(ax, figsize=(7, 5))
    for i in range(cable.shape[1]):
        ax.plot(lengths, cable[:, i], "C0-", label="cable-guided" if i == 0 else None)
        ax.plot(lengths, rail[:, i], "C3--", label="rail-guided" if i == 0 else None)
    _excitation_lines(ax, excitation)
    _frequency_axes(
        ax, lengths, {"c": cable, "r": rail}, excitation,
        f"Cable-guided against rail-guided frequencies ({method})",
    )
    return _save(fig, path)


def _excitation_lines(ax, excitation) -> None:
    for k, W in enumerate(excitation):
        ax.axhline(W, color="r", lw=1.0, label="excitation frequency" if k == 0 else None)


def _frequency_axes(ax, lengths, omegas, excitation, title) -> None:
    # the short-rope frequencies are huge: show the band where resonances happen
    top = max([np.nanmax(om[:, -1][lengths >= 0.25 * lengths.max()]) for om in omegas.values()]
              + [1.2 * max(excitation, default=0.0)])
    ax.set_ylim(0.0, 1.15 * top)
    ax.set_xlim(lengths.min(), lengths.max())
    ax.set_xlabel("rope length l [m]")
    ax.set_ylabel("natural frequency ω [rad/s]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")


def fig5_response(result, path=None, *, above_index: int = 0, ax=None):
    """Fig. 5: (a) the conveyance's displacement Y(t) [m]; (b) the rope point d above it."""
    fig, ax = _axes(ax, 2, 1, sharex=True, figsize=(7, 5.5))
    t = result.time
    ax[0].plot(t, result.mass_displacement, "k-", lw=0.8)
    ax[0].set_ylabel("Y(t) [m]")
    ax[0].set_title("a) lateral displacement of the conveyance")
    if result.above_mass.size:
        d = result.above_mass[above_index]
        ax[1].plot(t, np.nan_to_num(result.displacement_above_mass[:, above_index]), "k-", lw=0.8)
        ax[1].set_title(f"b) rope point {d:g} m above the conveyance (x = l(t) − {d:g} m)")
        ax[1].set_ylabel("y [m]")
    for a in ax:
        a.grid(alpha=0.3)
    ax[1].set_xlabel("time t [s]")
    return _save(fig, path)


def fig6_coordinates(result, path=None, *, n_show: int = 6, ax=None):
    """Fig. 6: q_1..q_n(t) [m] with the resonance crossings ω_i(t) = Ω marked."""
    n = min(n_show, result.q.shape[1])
    fig, ax = _axes(ax, n, 1, sharex=True, figsize=(7, 1.6 * n + 1))
    ax = np.atleast_1d(ax)
    for i in range(n):
        ax[i].plot(result.time, result.q[:, i], "k-", lw=0.7)
        for c in result.crossings:
            if c.mode == i + 1:
                ax[i].axvline(c.time, color="r", ls="--", lw=1.0)
        ax[i].set_ylabel(f"q{i + 1} [m]")
        ax[i].grid(alpha=0.3)
    ax[0].set_title("Generalised coordinates (red: ω_i(t) = excitation frequency)")
    ax[-1].set_xlabel("time t [s]")
    return _save(fig, path)


def fig7_energy(history, path=None, *,
                title="Vibration energy under the head-sheave excitation", ax=None):
    """Fig. 7: (a) E(t) [J]; (b) dE/dt [W] — corrected, numerical and as printed."""
    fig, ax = _axes(ax, 2, 1, sharex=True, figsize=(7, 5.5))
    t = history.time
    ax[0].plot(t, history.energy, "k-", lw=0.8)
    ax[0].set_ylabel("E [J]")
    ax[0].set_title("a) " + title)
    ax[1].plot(t, history.energy_rate_paper, color="C1", lw=0.7, label="Eq. (29) as printed")
    ax[1].plot(t, history.energy_rate_numeric, color="0.6", lw=2.0, label="numerical dE/dt")
    ax[1].plot(t, history.energy_rate, "k-", lw=0.7, label="corrected control volume")
    ax[1].set_ylabel("dE/dt [W]")
    ax[1].set_title("b) rate of change of the energy")
    ax[1].legend(loc="upper left", fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    ax[1].set_xlabel("time t [s]")
    return _save(fig, path)


def fig8_stability(stability_result, path=None, *, ax=None):
    """Fig. 8: dE/dt [W] of the free vibration, (a) lowering and (b) hoisting, by term."""
    dirs = stability_result.directions
    fig, ax = _axes(ax, len(dirs), 1, figsize=(7, 2.8 * len(dirs)))
    ax = np.atleast_1d(ax)
    for a, d in zip(ax, dirs, strict=True):
        h, t = d.history, d.history.time
        a.plot(t, h.energy_rate, "k-", lw=0.9, label="dE/dt (corrected)")
        a.plot(t, h.top_flux, color="C0", lw=0.7, label="head-sheave flux")
        a.plot(t, h.guide_term, color="C3", lw=0.7, label="guide stiffness")
        a.plot(t, h.jerk_term, color="C2", lw=0.7, label="jerk")
        a.plot(t, h.energy_rate_paper, color="C1", ls="--", lw=0.7, label="Eq. (29) as printed")
        a.axhline(0.0, color="0.5", lw=0.5)
        a.set_ylabel("dE/dt [W]")
        a.set_title(f"{d.direction}: dE/dt < 0 for {100 * d.fraction_energy_rate_negative:.0f} % "
                    f"of the time, E {d.energy_start:.3g} → {d.energy_end:.3g} J "
                    f"({d.stated_verdict})",
                    fontsize=9)
        a.grid(alpha=0.3)
        lim = np.nanpercentile(np.abs(h.energy_rate), 99.5)
        if lim > 0.0:  # a stationary hoist: dE/dt = 0, matplotlib's own limits
            a.set_ylim(-1.3 * lim, 1.3 * lim)
    ax[0].legend(loc="upper left", fontsize=7, ncol=2)
    ax[-1].set_xlabel("time t [s]")
    return _save(fig, path)


def compare_response(corrected, printed, path=None, *, ax=None, given=None,
                     given_label: str = ""):
    """Y(t) [m] of the consistent formulation beside the printed Eq. (23), same axes; with
    ``given``, another run of the consistent one (a coarser setting) dashed over it."""
    fig, ax = _axes(ax, 2, 1, sharex=True, sharey=True, figsize=(7, 5))
    if given is not None:
        ax[0].plot(given.time, given.mass_displacement, "C1--", lw=0.8, label=given_label)
    for a, r, name in zip(ax, (corrected, printed),
                          ("consistent weak form (hoistsim)", "Eq. (23) as printed"), strict=True):
        a.plot(r.time, r.mass_displacement, "k-", lw=0.8,
               label="defaults" if given is not None and a is ax[0] else None)
        a.set_title(f"conveyance displacement — {name}", fontsize=10)
        a.set_ylabel("Y(t) [m]")
        a.grid(alpha=0.3)
    if given is not None:
        ax[0].legend(loc="upper left", fontsize=7)
    ax[-1].set_xlabel("time t [s]")
    return _save(fig, path)


def envelope(result, path=None, *, bins: int = 60, ax=None):
    """The envelope max|Y| [m] of the conveyance's sway against its depth l [m]."""
    l, Y = result.kin.l, np.abs(result.mass_displacement)
    edges = np.linspace(l.min(), l.max(), bins + 1)
    k = np.clip(np.digitize(l, edges) - 1, 0, bins - 1)
    env = np.zeros(bins)
    np.maximum.at(env, k, Y)
    fig, ax = _axes(ax, figsize=(7, 3.8))
    ax.step(0.5 * (edges[1:] + edges[:-1]), env, where="mid", color="k")
    for c in result.crossings:
        ax.axvline(c.length, color="r", ls=":", lw=0.8)
    ax.set_xlabel("conveyance depth l [m]")
    ax.set_ylabel("max |Y| [m]")
    ax.set_title("Envelope of the conveyance's sway against depth (red: resonance crossings)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def frequency_diagram(history, excitation, path=None, *, ax=None):
    """ω_i(t) [rad/s] along the motion with the excitation lines and the crossings marked."""
    fig, ax = _axes(ax, figsize=(7, 4.5))
    for i in range(history.omega.shape[1]):
        ax.plot(history.time, history.omega[:, i], lw=1.0, label=f"ω{i + 1}")
    _excitation_lines(ax, excitation)
    for c in history.crossings:
        ax.plot(c.time, c.frequency, "ro", ms=4)
    top = max(1.5 * max(excitation, default=1.0), np.nanpercentile(history.omega[:, 0], 95))
    ax.set_ylim(0, top)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("natural frequency ω [rad/s]")
    ax.set_title("Natural frequencies along the motion and resonance crossings", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3, loc="upper right")
    return _save(fig, path)


def _coordinate_label(coord, name: str) -> str:
    """``long name [unit]`` of a sweep coordinate."""
    units = coord.attrs.get("units", "")
    return f"{coord.attrs.get('long_name', name)}" + (f" [{units}]" if units else "")


def sweep_map(ds, path=None, variable: str = "max_mass_displacement", *, ax=None,
              contour: float | None = None):
    """A summary variable (default max|Y| [m]) against the varied parameters: lines for one,
    a heat map for two or more (further keys at their first value); ``contour`` draws that
    level (e.g. 0 for ``min_clearance_margin``: the edge of the feasible region)."""
    da = ds[variable]
    dims = list(da.dims)
    fig, ax = _axes(ax, figsize=(7, 4.5))
    if len(dims) == 1:
        ax.plot(da[dims[0]].values, da.values, "ko-")
        ax.set_xlabel(_coordinate_label(ds[dims[0]], dims[0]))
        ax.set_ylabel(f"{variable} [{da.attrs.get('units', '')}]")
        ax.grid(alpha=0.3)
        if contour is not None:
            ax.axhline(contour, color="r", lw=1.0)
    else:
        sub = da.isel({d: 0 for d in dims[2:]}) if len(dims) > 2 else da
        x, y = sub[dims[1]].values, sub[dims[0]].values
        mesh = ax.pcolormesh(x, y, sub.values, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=f"{variable} [{da.attrs.get('units', '')}]")
        z = np.asarray(sub.values, dtype=float)
        if contour is not None and min(z.shape) > 1 and np.nanmin(z) < contour < np.nanmax(z):
            line = ax.contour(x, y, z, levels=[contour], colors="r", linewidths=1.5)
            ax.clabel(line, fmt=f"{variable} = {contour:g}", fontsize=7)
        ax.set_xlabel(_coordinate_label(ds[dims[1]], dims[1]))
        ax.set_ylabel(_coordinate_label(ds[dims[0]], dims[0]))
    ax.set_title(f"{da.attrs.get('long_name', variable)}", fontsize=10)
    return _save(fig, path)


def clearance_drawing(check, path=None, *, ax=None):
    """The designer's drawing of a clearance check: the sway envelope of each axis [m] against
    depth [m] (downwards), with the clearance and the usable clearance/safety_factor."""
    fig, axes = _axes(ax, 1, 2, figsize=(8, 6), sharey=True)
    d = check.depth
    if d.size == 1:  # a hoist standing at one depth: its metre as a band
        d = np.array([d[0] - 0.5, d[0] + 0.5])
        check_rows = {n: np.repeat(getattr(check, n), 2) for n in
                      ("sway_x", "sway_y", "clearance_x", "clearance_y")}
    else:
        check_rows = {n: getattr(check, n) for n in
                      ("sway_x", "sway_y", "clearance_x", "clearance_y")}
    for a, axis in zip(np.ravel(axes), ("x", "y"), strict=True):
        sway, clear = check_rows[f"sway_{axis}"], check_rows[f"clearance_{axis}"]
        a.fill_betweenx(d, -sway, sway, color="C0", alpha=0.35, lw=0,
                        label="sway envelope" if check.partner is None else
                        "conveyance 1's sway envelope")
        a.plot(sway, d, color="C0", lw=0.8)
        a.plot(-sway, d, color="C0", lw=0.8)
        if np.isfinite(clear).any():
            for sign in (1.0, -1.0):
                a.plot(sign * clear, d, color="k", lw=1.4,
                       label="clearance" if sign > 0 else None)
                if check.safety_factor != 1.0:
                    a.plot(sign * clear / check.safety_factor, d, color="k", ls="--", lw=0.9,
                           label=f"clearance / {check.safety_factor:g}" if sign > 0 else None)
        with np.errstate(invalid="ignore"):
            bad = np.isfinite(clear) & (sway > clear / check.safety_factor)
        if bad.any():
            a.plot(sway[bad], d[bad], "r.", ms=3, label="violated")
        partner = check.partner
        if partner is not None and partner.depth.size > 1:  # a pair: the partner's envelope
            ps = getattr(partner, f"sway_{axis}")
            a.plot(ps, partner.depth, color="C1", lw=0.8, label="partner's sway envelope")
            a.plot(-ps, partner.depth, color="C1", lw=0.8)
        if check.between and axis == check.worst_axis_between:
            cb = check.clearance_between / check.safety_factor
            for k, b in enumerate(check.between):
                a.plot([b.approach], [b.depth], "D", color="C3" if b.margin < 0 else "C2",
                       ms=5, label=f"approach at a pass (gap/{check.safety_factor:g} = "
                       f"{cb:.3g} m)" if k == 0 else None)
            a.axvline(cb, color="C2", ls="-.", lw=0.9)
        w = check.worst
        if w.axis == axis:
            a.axhline(w.depth, color="r", ls=":", lw=0.8)
        a.set_xlabel(f"lateral displacement on axis {axis} [m]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="lower left")
    first = np.ravel(axes)[0]
    first.set_ylabel("depth of the conveyance l [m]")
    first.set_ylim(d.max(), d.min())
    fig.suptitle(check.verdict, fontsize=8)
    return _save(fig, path)


def design_drawing(result, path=None, *, ax=None):
    """A design query (:class:`~hoistsim.analysis.design.DesignResult`): the condition's
    quantity [m] (``min_clearance_margin`` or ``max_sway``) against the key for every trial
    (holding ones filled, failed runs as crosses on the threshold), the threshold line, the
    final bracket shaded and the answer marked."""
    fig, ax = _axes(ax, figsize=(7, 4.5))
    cond = result.condition
    trials = sorted(result.trials, key=lambda t: t.value)
    x = np.array([t.value for t in trials])
    y = np.array([cond.value(t) for t in trials])
    ok = np.array([t.holds for t in trials], dtype=bool)
    failed = np.array([bool(t.error) for t in trials], dtype=bool)
    ax.plot(x[~failed], y[~failed], color="0.6", lw=0.8, zorder=1)
    ax.plot(x[ok], y[ok], "o", color="C2", label="holds")
    ax.plot(x[~ok & ~failed], y[~ok & ~failed], "o", mfc="none", color="C3", label="fails")
    if failed.any():
        ax.plot(x[failed], np.full(failed.sum(), cond.threshold), "x", color="k",
                label="run failed")
    ax.axhline(cond.threshold, color="k", lw=1.0, ls="--", label=str(cond))
    lo, hi = result.bracket
    if hi > lo:
        ax.axvspan(lo, hi, color="C0", alpha=0.2, lw=0, label="final bracket")
    if result.value is not None:
        ax.axvline(result.value, color="C0", lw=1.2,
                   label=f"answer {result.key} = "
                   f"{result.shown(result.value, -1 if result.largest else 1)}")
    unit = "" if result.unit == "1" else f" [{result.unit}]"
    ax.set_xlabel(f"{result.key}{unit}")
    ax.set_ylabel(f"{cond.quantity} [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(result.message, fontsize=8)
    return _save(fig, path)
