"""Reports: the paper reproduced from scratch, and the same study for any hoist.

``paper_report(out)`` computes every figure of the paper (Figs. 2–8) from the paper's
case, writes each as PNG and SVG with its data as CSV and NetCDF, and a self-contained
``report.html`` with a table of the paper's claims beside what hoistsim computed and a
section on where hoistsim departs from the printed equations.  ``case_report(case, out)``
does the engineering version for any case file.
"""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._version import __version__
from ..analysis.case import Case
from ..analysis.frequencies import natural_frequencies
from ..analysis.resonance import frequencies_along
from ..analysis.simulation import simulate
from ..analysis.stability import stability
from ..analysis.summary import peak
from . import plots
from .casefile import load_case
from .outputs import atomic_path, write_csv, write_netcdf, write_table

__all__ = ["Claim", "paper_report", "case_report", "PAPER_CASE"]

PAPER_CASE = Path(__file__).resolve().parent / "data" / "paper.toml"
#: the paper's own basis, 20 modes: run beside the defaults as a comparison (its truncation
#: in the last metres before the anchors is over rtol, which is why the defaults hand the
#: descent to the direct solver)
PAPER_MODES = 20
#: the files :func:`case_report` writes into its folder
REPORT_FILES = ["report.html", "simulate.nc", "stability.nc", "stability.csv"] + [
    f"{n}.{e}" for n in ("frequencies", "response", "envelope", "energy", "stability")
    for e in ("png", "svg")]
#: written besides when the case has a [shaft] table
CLEARANCE_FILES = ["clearance.csv", "clearance.png", "clearance.svg"]


@dataclass(frozen=True)
class Claim:
    """One statement of the paper, what hoistsim computed, and whether it holds."""

    claim: str
    computed: str
    reproduced: bool
    reason: str
    warnings: tuple[str, ...] = ()  # the self-check of the run behind it, if over tolerance
    comparison: bool = False  # a setting shown beside the answer, not a claim of the paper

    @property
    def reliable(self) -> bool:
        return not self.warnings


def _figure(name: str, out: Path, draw) -> list[Path]:
    paths = [out / f"{name}.png", out / f"{name}.svg"]
    draw(paths)
    return paths


def _dataset(columns: dict[str, tuple[np.ndarray, str]]):
    """The columns as a Dataset along the first one (the coordinate)."""
    import xarray as xr

    first = next(iter(columns))
    coord = {first: (first, columns[first][0], {"units": columns[first][1]})}
    data = {k: (first, v, {"units": u}) for k, (v, u) in list(columns.items())[1:]}
    return xr.Dataset(data, coords=coord, attrs={"hoistsim_version": __version__})


def _data(name: str, out: Path, columns: dict[str, tuple[np.ndarray, str]]) -> None:
    """Write a figure's data as ``name.csv`` and ``name.nc`` (first column = coordinate)."""
    write_csv(out / f"{name}.csv", list(columns), [np.asarray(v) for v, _ in columns.values()])
    write_netcdf(_dataset(columns), out / f"{name}.nc")


# ----------------------------------------------------------------------------
def paper_report(out: str | Path, progress: bool | None = None) -> list[Claim]:
    """Reproduce the paper's figures and claims in folder ``out``; returns the claims."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    case = load_case(PAPER_CASE)
    h = case.hoist
    Omega = list(case.excitation.frequencies)
    t = case.time_grid()

    st = case.motion(t)
    _figure("fig2", out, lambda p: plots.fig2_profile(st.time, st.length, st.velocity,
                                                      st.acceleration, p))
    _data("fig2", out, {"time": (st.time, "s"), "length": (st.length, "m"),
                        "velocity": (st.velocity, "m/s"), "acceleration": (st.acceleration,
                                                                           "m/s^2")})

    lengths = np.arange(5.0, 390.0 + 1e-9, 1.0)
    om = {m: natural_frequencies(h, lengths, 6, method=m) for m in ("modified", "constant",
                                                                       "exact")}
    _figure("fig3", out, lambda p: plots.fig3_frequencies(lengths, om, p, excitation=Omega))
    _data("fig3", out, {"length": (lengths, "m"), **{
        f"omega_{m}_{i + 1}": (om[m][:, i], "rad/s") for m in om for i in range(6)}})

    l4 = np.arange(5.0, 395.0 + 1e-9, 1.0)
    cable = natural_frequencies(h, l4, 6, method="exact")
    rail = natural_frequencies(h.as_rail(), l4, 6, method="exact")
    _figure("fig4", out, lambda p: plots.fig4_rail(l4, cable, rail, p, excitation=Omega))
    _data("fig4", out, {"length": (l4, "m"),
                        **{f"omega_cable_{i + 1}": (cable[:, i], "rad/s") for i in range(6)},
                        **{f"omega_rail_{i + 1}": (rail[:, i], "rad/s") for i in range(6)}})

    res = simulate(case, progress=progress)  # the defaults: accurate to solver.rtol
    printed = simulate(case, formulation="paper", modes=PAPER_MODES, progress=progress)
    given = simulate(case, method="modal", modes=PAPER_MODES, progress=progress)
    write_netcdf(res.to_xarray(), out / "simulate.nc")
    write_netcdf(printed.to_xarray(), out / "simulate_printed.nc")
    write_netcdf(given.to_xarray(), out / f"simulate_{PAPER_MODES}_modes.nc")
    _response_figures(out, res)
    stab = stability(case, progress=progress)
    _figure("fig8", out, lambda p: plots.fig8_stability(stab, p))
    write_netcdf(stab.to_xarray(), out / "fig8.nc")
    _stability_csv(stab, out / "fig8.csv")
    _figure("printed_vs_corrected", out,
            lambda p: plots.compare_response(res, printed, p, given=given,
                                             given_label=f"{PAPER_MODES} modes (the paper's)"))

    claims = _paper_claims(case, res, stab, lengths, om, cable, rail)
    claims.append(_at_the_papers_setting(res, given))
    _write_html(out / "report.html", "hoistsim reproduces: Lateral response and energetics of "
                "cable-guided hoisting system with time-varying length",
                _paper_sections(out, claims, res, printed, case))
    return claims


def _response_figures(out: Path, res) -> None:
    """Figs. 5–7 of the run ``res`` with their data."""
    E = res.energy
    _figure("fig5", out, lambda p: plots.fig5_response(res, p))
    _data("fig5", out, {"time": (res.time, "s"), "mass_displacement": (res.mass_displacement,
                                                                         "m"),
                        "displacement_above_mass_30": (res.displacement_above_mass[:, 0], "m")})
    _figure("fig6", out, lambda p: plots.fig6_coordinates(res, p))
    _data("fig6", out, {"time": (res.time, "s"),
                        **{f"q_{i + 1}": (res.q[:, i], "m") for i in range(6)}})
    _figure("fig7", out, lambda p: plots.fig7_energy(E, p))
    _data("fig7", out, {"time": (res.time, "s"), "energy": (E.energy, "J"),
                        "energy_rate": (E.energy_rate, "W"),
                        "energy_rate_numeric": (E.energy_rate_numeric, "W"),
                        "energy_rate_paper": (E.energy_rate_paper, "W")})


def _at_the_papers_setting(res, given) -> Claim:
    """The paper's 20 modes beside the defaults: a comparison, said to be one (its
    self-check is over rtol by design; it marks no claim unreliable)."""
    Y, Y20 = (peak(r.time, r.mass_displacement)[0] for r in (res, given))
    t20 = given.accuracy.truncation_error
    dev = float(np.max(np.abs(given.mass_displacement - res.mass_displacement))) / Y
    return Claim(f"For comparison, the paper's own setting: {PAPER_MODES} modes (Fig. 5).",
                 f"max|Y| = {Y20 * 1e3:.2f} mm ({res.settings['method']} at the defaults: "
                 f"{Y * 1e3:.2f} mm); differs from the default answer by {dev:.2g} of max|Y|; "
                 f"its own truncation estimate {t20:.2g}",
                 True, f"{PAPER_MODES} modes do not resolve the last metres before the anchors "
                 f"to rtol = {res.accuracy.rtol:g} (docs/verification.md §7.2): the defaults "
                 "hand the descent to the direct solver.", comparison=True)


def _stability_csv(stab, path: Path) -> None:
    write_table(path, *stab.table())


def _paper_claims(case, res, stab, lengths, om, cable, rail) -> list[Claim]:
    d = float(res.above_mass[0])
    t_paid = float(res.time[np.argmax(np.isfinite(res.displacement_above_mass[:, 0]))])
    fine = case.motion(np.linspace(0.0, case.motion.duration, 200_001))
    t_reach = float(np.interp(d, fine.length, fine.time))  # l(t) rises monotonically
    rel = np.abs(om["modified"] / om["exact"] - 1).max(axis=0)
    con = np.abs(om["constant"] / om["exact"] - 1).max()
    u_modes = [i + 1 for i in range(6) if 0 < np.argmin(cable[:, i]) < cable.shape[0] - 1]
    rail_falls = bool(np.all(np.diff(rail, axis=0) < 0))
    six = [c for c in res.crossings if c.mode == 6]
    peaks = np.abs(res.q[:, :6]).max(axis=0)
    low, up = stab.directions
    Ymax, tmax = peak(res.time, res.mass_displacement)
    return [
        Claim("The rope point 30 m above the conveyance is paid out at 8.17 s (Fig. 5b).",
              f"first defined at t = {t_paid:.2f} s (l = {d:g} m at {t_reach:.3f} s)",
              abs(t_reach - 8.17) < 0.005 and t_paid - t_reach < res.time[1] - res.time[0],
              "l(t) of the trapezoidal profile reaches 30 m then."),
        Claim("Cable-guided frequencies first decrease, then increase with length; rail-guided "
              "ones decrease (Fig. 4).",
              f"modes {', '.join(map(str, u_modes))} U-shaped; mode 1 falls monotonically; "
              f"rail-guided falling: {rail_falls}",
              rail_falls and u_modes == [2, 3, 4, 5, 6],
              "Mode 1 tends to the pinned fundamental (0.54 rad/s) at l = L, below its "
              "mid-shaft value: it never rises. Modes 2–6 veer with the next mode near L."),
        Claim("The modified c(t) agrees excellently with the exact solution (Fig. 3).",
              "max deviation per mode 1–6: " + ", ".join(f"{100 * r:.2f} %" for r in rel),
              bool(rel.max() < 0.02), "c of Eq. (16) is the WKB travel-time velocity (§2)."),
        Claim("The constant c differs significantly (Fig. 3).",
              f"constant c (tension at the conveyance): {100 * con:.1f} % off",
              bool(con > 0.1), "The rope's weight changes the tension by a factor 2.3."),
        Claim("There are two neighbouring resonance zones in the sixth order (Fig. 3).",
              "mode 6 crosses π rad/s at " + ", ".join(
                  f"t = {c.time:.2f} s (l = {c.length:.1f} m)" for c in six),
              len(six) == 2, "ω6(l) has its minimum (2.81 rad/s at 382 m) below π."),
        Claim("The amplitudes of q1…q6 are of the same order of magnitude (Fig. 6).",
              "max|q_i| = " + ", ".join(f"{p * 1e3:.0f}" for p in peaks) + " mm",
              bool(peaks.max() / peaks.min() < 10), "Each order is excited at its crossing.",
              res.warnings),
        Claim("The conveyance's displacement first increases, then decreases (Fig. 5a).",
              f"max|Y| = {Ymax * 1e3:.2f} mm at t = {tmax:.2f} s; Y = 0 at the anchors",
              bool(10.0 < tmax < 70.0), "The guide stiffness is lowest mid-shaft.",
              res.warnings),
        Claim("dE/dt is always negative during downward movement: stable (Fig. 8a).",
              f"dE/dt < 0 for {100 * low.fraction_energy_rate_negative:.0f} % of the descent; "
              f"E {low.energy_start:.3g} → {low.energy_end:.3g} J",
              low.verdict == "stable",
              "The printed Eq. (29) has no power of the time-varying guide stiffness: from "
              f"t ≈ 40 s the stiffening guides pump {low.work_guide:.3f} J into the conveyance.",
              low.warnings),
        Claim("dE/dt is always positive during upward movement: unstable (Fig. 8b).",
              f"dE/dt > 0 for {100 * (1 - up.fraction_energy_rate_negative):.0f} % of the "
              f"ascent; E {up.energy_start:.3g} → {up.energy_end:.3g} J",
              up.verdict == "unstable", "Head-sheave flux and guide stiffness both feed it.",
              up.warnings),
    ]


def _paper_sections(out, claims, res, printed, case) -> list[tuple[str, str]]:
    rows = "".join(
        f"<tr><td>{html.escape(c.claim)}</td><td>{html.escape(c.computed)}</td>"
        f"<td class='{'ok' if c.reproduced else 'no'}'>"
        f"{'comparison' if c.comparison else 'reproduced' if c.reproduced else 'differs'}"
        f"{'' if c.reliable else ' (unreliable: ' + html.escape('; '.join(c.warnings)) + ')'}"
        f"</td><td>{html.escape(c.reason)}</td></tr>"
        for c in claims)
    table = ("<table><tr><th>the paper says</th><th>hoistsim computed</th><th></th>"
             f"<th>why</th></tr>{rows}</table>")
    figs = [("fig2", "Fig. 2 — downward movement profile: l [m], v [m/s], a [m/s²] against t [s]"),
            ("fig3", "Fig. 3 — the first six natural frequencies [rad/s] against length [m] by "
                     "the modified, constant and exact methods, and the excitation frequency"),
            ("fig4", "Fig. 4 — cable-guided against rail-guided (pinned) frequencies [rad/s]"),
            ("fig5", "Fig. 5 — lateral displacement [m] of (a) the conveyance and (b) the rope "
                     "point 30 m above it"),
            ("fig6", "Fig. 6 — generalised coordinates q1…q6 [m], resonance crossings in red"),
            ("fig7", "Fig. 7 — (a) energy [J] and (b) its rate [W]: corrected, numerical and "
                     "printed"),
            ("fig8", "Fig. 8 — dE/dt [W] of the free vibration (a) lowering, (b) hoisting")]
    body = [("The paper's claims", table)]
    body += [(cap, _img(out / f"{name}.png")) for name, cap in figs]
    Yc, Yp = peak(res.time, res.mass_displacement)[0], peak(printed.time,
                                                              printed.mass_displacement)[0]
    dep = f"""
<ul>
<li><b>Eq. (13)</b> drops the boundary load −T1 h_x(l) = m1(g−a)e/l; <b>Eq. (23)</b> is a
strong-form projection that never enforces the conveyance equation (no m1 + me in M, no 2ke
in K) and mixes g, g+a and g−a. hoistsim's weak form converges to the exact Bessel harmonic
response; the printed one does not. On this case max|Y| is {Yc * 1e3:.1f} mm (corrected)
against {Yp * 1e3:.1f} mm (printed):</li></ul>{_img(out / "printed_vs_corrected.png")}
<ul>
<li><b>Eq. (15)</b>: the argument γz is ωl/c, the cosine's coefficient is m1(g−a)ω/c.</li>
<li><b>Eq. (18)–(20)</b>: the mode derivatives ignore dc/dt (c grows by 40 %); Eq. (20) is
not dimensionally consistent. hoistsim differentiates through ω and c.</li>
<li><b>Eq. (21)</b>: the sign of the second term of dk/dt is wrong.</li>
<li><b>Eq. (27)</b>: a missing ½ and mixed g, g−a.</li>
<li><b>Eqs. (29)/(31)</b>: a spurious v T(l) y_x(l)² (x = l is a material point), a jerk term
that is not a power, and no power of the time-varying guide stiffness. Fig. 7b and Fig. 8
show the printed rate (orange) beside the corrected one and the numerical derivative of
E.</li></ul>
<p>Derivations: docs/theory.md; measurements: docs/verification.md.</p>"""
    body.append(("Where hoistsim departs from the printed equations", dep))
    return body


# ----------------------------------------------------------------------------
def _summary_rows(summary: dict, rtol: float) -> list[tuple[str, str]]:
    """The report's summary table, ``(what, value)`` rows with their units."""
    Ymax, tY = summary["max_mass_displacement"], summary["time_of_max"]
    return [("largest sway of the conveyance", f"{Ymax * 1e3:.2f} mm at t = {tY:.2f} s, "
             f"l = {summary['length_at_max']:.1f} m"),
            *([] if not summary["axis_y"] else [
                ("largest sway of the conveyance on axis y",
                 f"{summary['max_mass_displacement_y'] * 1e3:.2f} mm at t = "
                 f"{summary['time_of_max_y']:.2f} s")]),
            ("largest sway of the rope points above it",
             "none paid out" if math.isnan(summary["max_rope_displacement"]) else
             f"{summary['max_rope_displacement'] * 1e3:.2f} mm"),
            ("largest vibration energy", f"{summary['max_energy']:.4g} J at t = "
             f"{summary['time_of_max_energy']:.2f} s"),
            ("resonance crossings (ω_i = Ω)", "; ".join(
                f"mode {m} at t = {t:.2f} s, l = {x:.1f} m" for m, t, x in
                summary["crossings"]) or "none"),
            ("stability of the free vibration", "; ".join(
                f"{d}: {v} (dE/dt < 0 for {100 * f:.0f} %)" for d, v, f in
                summary["stability"])),
            ("accuracy (self-check)", "; ".join(summary["warnings"]) or
             f"within the requested accuracy (solver.rtol = {rtol:g})")]


def case_report(case: Case, out: str | Path, *, method: str | None = None,
                progress: bool | None = None) -> dict:
    """The engineering report of any hoist in folder ``out``; returns the summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    res = simulate(case, method=method, progress=progress)
    Omega = list(case.excitation.frequencies)
    hist = frequencies_along(case.hoist, case.motion, res.time, min(6, res.q.shape[1]),
                             method="modified", excitation_frequencies=Omega)
    E = res.energy
    stab = stability(case, method=method, progress=progress)
    write_netcdf(res.to_xarray(), out / "simulate.nc")
    write_netcdf(stab.to_xarray(), out / "stability.nc")
    _stability_csv(stab, out / "stability.csv")
    _figure("frequencies", out, lambda p: plots.frequency_diagram(hist, Omega, p))
    _figure("response", out, lambda p: plots.fig5_response(res, p))
    _figure("envelope", out, lambda p: plots.envelope(res, p))
    _figure("energy", out, lambda p: plots.fig7_energy(E, p))
    _figure("stability", out, lambda p: plots.fig8_stability(stab, p))
    summary = {  # the names (and SI units) of hoistsim.analysis.variables
        **res.summary().as_dict(), "axis_y": res.mass_displacement_y is not None,
        "crossings": [(c.mode, c.time, c.length) for c in res.crossings],
        "stability": [(d.direction, d.stated_verdict, d.fraction_energy_rate_negative)
                      for d in stab.directions],
        "warnings": [*res.warnings, *(f"{d.direction}: {w}" for d in stab.directions
                                      for w in d.warnings)],
    }
    rows = _summary_rows(summary, res.accuracy.rtol)
    table = "<table>" + "".join(f"<tr><th>{html.escape(a)}</th><td>{html.escape(b)}</td></tr>"
                                for a, b in rows) + "</table>"
    sections = [("Summary", table),
                ("Natural frequencies along the motion [rad/s]", _img(out / "frequencies.png")),
                ("Sway of the conveyance and of the rope [m]", _img(out / "response.png")),
                ("Envelope of the conveyance's sway against depth [m]",
                 _img(out / "envelope.png")),
                ("Vibration energy [J] and its rate [W]", _img(out / "energy.png")),
                ("Stability: dE/dt [W] of the free vibration", _img(out / "stability.png"))]
    if case.shaft is not None:
        sections.append(_clearance_section(case, res, out, progress, summary, rows))
        sections[0] = ("Summary", _table(rows))
    name = case.path.name if case.path else "case"
    _write_html(out / "report.html", f"hoistsim report — {name}", sections)
    return summary


def _table(rows) -> str:
    return "<table>" + "".join(f"<tr><th>{html.escape(a)}</th><td>{html.escape(b)}</td></tr>"
                               for a, b in rows) + "</table>"


def _clearance_section(case, res, out: Path, progress, summary: dict, rows: list):
    """The clearance check (docs/loads.md §14): its drawing, its CSV and its verdict."""
    from ..analysis.clearance import clearance

    # the first run's method as asked: "auto" lets the reverse direction choose its own
    # solver (a hand-over), exactly as `hoistsim clearance` does
    asked = res.settings.get("method_asked") or res.case.solver.method
    used = case.replace(solver=case.solver.replace(method=asked))
    check = clearance(used, progress=progress, first=res)
    header, rows = check.table()
    write_table(out / "clearance.csv", header, rows)
    _figure("clearance", out, lambda p: plots.clearance_drawing(check, p))
    summary["min_clearance_margin"] = check.worst.margin
    summary["clearance_passed"] = check.passed
    summary["clearance_verdict"] = check.verdict
    summary["warnings"] += [f"clearance check, {w}" for w in check.warnings
                            if f"clearance check, {w}" not in summary["warnings"]]
    rows.insert(1, ("clearances (safety factor "
                    f"{case.shaft.safety_factor:g})", check.verdict))
    text = (f"<p>{html.escape(check.verdict)}.</p><p>Per metre of depth in clearance.csv "
            f"({html.escape(','.join(header))}, all in m and s); directions: "
            f"{html.escape(', '.join(check.directions))}.</p>")
    return ("Clearances: sway envelopes against depth [m]", text + _img(out / "clearance.png"))


# ----------------------------------------------------------------------------
def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


def _write_html(path: Path, title: str, sections: list[tuple[str, str]]) -> None:
    style = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}"
             "img{max-width:100%}table{border-collapse:collapse}td,th{border:1px solid #ccc;"
             "padding:4px 8px;vertical-align:top;text-align:left}.ok{color:#060}"
             ".no{color:#a00;font-weight:bold}")
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
             f"</title><style>{style}</style></head><body><h1>{html.escape(title)}</h1>",
             f"<p>hoistsim {__version__}. SI units: m, s, kg, N, rad/s, J, W.</p>"]
    parts += [f"<h2>{html.escape(h)}</h2>{b}" for h, b in sections]
    parts.append("</body></html>")
    with atomic_path(path) as tmp:
        tmp.write_text("".join(parts), encoding="utf-8")

