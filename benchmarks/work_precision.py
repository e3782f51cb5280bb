"""Work–precision study (on demand, not a test): error of the conveyance's sway against wall
time, Newmark-β against the error-controlled Radau IIA collocation, both solvers.

    python benchmarks/work_precision.py [--quick | --ratio]

Writes docs/figures/work_precision.png and prints the table of docs/verification.md §7;
``--ratio [case words]`` times Newmark-β at the step that reaches the issue's accuracy
instead (about ten minutes and 6 GB: a grid of 0.2 ms steps holds M, C, K at every step).
The error is max|ΔY| / max|Y| on the 0.01 s output grid against a truth, leaving out the
last 0.1 s of a run that ends at the guide anchors.  To separate the time error from the
spatial one, every run is measured against the same discretisation at tight tolerance:
the modal runs (20 modes) against the modal solver at rtol = 1e-9, the direct runs (16
graded elements) against the direct solver at rtol = 1e-8; the two truths are compared
with each other (the difference is the modal truncation, the first row of each case).
Every wall time includes the run's own self-check
(the Richardson or bisected-step run for the time error, the run on 2/3 of the modes for
the truncation).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import hoistsim as hs
from hoistsim.analysis.accuracy import judged

ROOT = Path(__file__).resolve().parents[1]


def cases():
    paper = hs.load_case(ROOT / "examples" / "paper.toml")
    hoisting = hs.case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=395.0, l_end=5.0, v_max=6.0, a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
    })
    free = paper.replace(excitation=hs.NoExcitation(),
                         initial=hs.InitialState(kind="sine", amplitude=0.01))
    deep = hs.case_from_dict({
        "system": dict(rho1=6.0, rho2=4.0, m1=9000.0, L=1000.0, T0=1.2e5,
                       guide_stiffness="exact"),
        "motion": dict(profile="trapezoidal", l_start=980.0, l_end=20.0, v_max=12.0,
                       a_max=1.0),
        "excitation": dict(kind="sines", amplitudes=[0.01, 0.005], frequencies=[2.0, 5.0]),
    })
    return {"paper's case (lowering 5 → 395 m)": paper,
            "paper's hoist hoisting 395 → 5 m": hoisting,
            "free descent from 5 m": free,
            "deep hoist hoisting 980 → 20 m": deep}


def run(case, **settings):
    t0 = time.perf_counter()
    r = hs.simulate(case, progress=False, **settings)
    return r, time.perf_counter() - t0


def error(r, truth) -> float:
    keep = judged(truth.time, truth.kin.l, truth.case.hoist.L)
    Y0 = truth.mass_displacement[keep]
    Y = np.interp(truth.time, r.time, r.mass_displacement)[keep]  # finer grids hold these times
    return float(np.max(np.abs(Y - Y0)) / np.max(np.abs(Y0)))


def with_solver(case, **solver):
    return case.replace(solver=case.solver.replace(**solver))


def study(quick: bool):
    rows, curves = [], {}
    dts = (0.01, 0.005, 0.0025) if quick else (0.01, 0.005, 0.0025, 0.00125)
    rtols = (1e-2, 1e-3, 1e-4, 1e-5) if quick else (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7)
    for name, case in cases().items():
        case = with_solver(case, modes=20, dt=0.01)
        truths = {"modal": run(with_solver(case, rtol=1e-9), method="modal")[0],
                  "direct": run(with_solver(case, rtol=1e-8), method="direct")[0]}
        cross = error(truths["modal"], truths["direct"])
        rows.append((name, "modal truth", "against the direct truth", cross, 0.0))
        print(*rows[-1], flush=True)
        for method in ("modal", "direct"):
            truth = truths[method]
            nm, au = [], []
            for dt in (dts if method == "modal" else dts[:2]):
                r, w = run(with_solver(case, integrator="newmark", dt=dt), method=method)
                nm.append((w, error(r, truth)))
                rows.append((name, method, f"newmark dt = {dt:g} s", nm[-1][1], w))
                print(*rows[-1], flush=True)
            for rtol in (rtols if method == "modal" else rtols[1:4]):
                r, w = run(with_solver(case, rtol=rtol), method=method)
                au.append((w, error(r, truth), r.accuracy.time_error))
                rows.append((name, method, f"auto rtol = {rtol:g}", au[-1][1], w,
                             au[-1][2]))
                print(*rows[-1], flush=True)
            curves[(name, method)] = (nm, au)

    return rows, curves


def figure(curves, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = sorted({k[0] for k in curves}, key=list(cases()).index)
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    for ax, name in zip(axes.ravel(), names, strict=True):
        for method, colour in (("modal", "C0"), ("direct", "C3")):
            nm, au = curves[(name, method)]
            ax.loglog([w for w, _ in nm], [e for _, e in nm], "s--", color=colour,
                      label=f"{method}, Newmark-β (dt halved)")
            ax.loglog([w for w, *_ in au], [e for _, e, *_ in au], "o-", color=colour,
                      label=f"{method}, auto (Radau IIA, rtol)")
        ax.axhline(1e-4, color="0.5", lw=0.8, ls=":")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("max|ΔY| / max|Y|")
        ax.grid(alpha=0.3, which="both")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Work–precision: error of the conveyance's sway against wall time "
                 "(modal: 20 modes; direct: 16 graded elements; 2 cores)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def ratios():
    """Timed, not extrapolated: Newmark-β at the step that reaches the issue's accuracy
    (10⁻⁴ on the paper's case, 5·10⁻⁴ hoisting), against the error-controlled run at
    ``rtol`` = 1e-4 — both modal on 20 modes, against the modal truth at rtol = 1e-9.
    Words after ``--ratio`` pick cases by a part of their names (e.g. ``deep``)."""
    out = []
    only = [a for a in sys.argv[2:] if not a.startswith("-")]
    for name, dt, target in (("paper's case (lowering 5 → 395 m)", 5e-4, 1e-4),
                             ("paper's hoist hoisting 395 → 5 m", 2e-4, 5e-4),
                             ("deep hoist hoisting 980 → 20 m", 6.25e-4, 5e-4)):
        if only and not any(o in name for o in only):
            continue
        case = with_solver(cases()[name], modes=20, dt=0.01)
        truth = run(with_solver(case, rtol=1e-9), method="modal")[0]
        nm, w_nm = run(with_solver(case, integrator="newmark", dt=dt), method="modal")
        au, w_au = run(with_solver(case, rtol=1e-4), method="modal")
        e_nm, e_au = error(nm, truth), error(au, truth)
        out.append((name, target, dt, e_nm, w_nm, e_au, w_au))
        print(f"{name}: Newmark dt = {dt:g} s: {e_nm:.2g} in {w_nm:.1f} s; auto rtol = 1e-4: "
              f"{e_au:.2g} in {w_au:.2f} s; ratio {w_nm / w_au:.0f}x "
              f"(target {target:g})", flush=True)
    return out


if __name__ == "__main__":
    if "--ratio" in sys.argv:
        ratios()
        sys.exit(0)
    rows, curves = study("--quick" in sys.argv)
    print("| case | solver | integrator | error | wall [s] | self-estimate |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        est = f"{row[5]:.2g}" if len(row) > 5 and row[5] is not None else ""
        print(f"| {row[0]} | {row[1]} | {row[2]} | {row[3]:.2g} | {row[4]:.2f} | {est} |")
    figure(curves, ROOT / "docs" / "figures" / "work_precision.png")
    print("wrote docs/figures/work_precision.png")
