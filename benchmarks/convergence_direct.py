"""Convergence of the direct solver, and the modal solvers against it (docs/verification.md).

    python benchmarks/convergence_direct.py > /tmp/direct.md

Three hoists: the paper's (lowering), the same hoisting from the guide anchors, and a
heavier, deeper one with an s-curve profile and exact guide stiffness.
"""

import time

import numpy as np

import hoistsim as hs
from hoistsim.analysis.summary import peak
from hoistsim.app.casefile import case_from_dict

TIMES = (20.0, 40.0, 60.0)
CASES = {
    "paper (lowering 5 → 395 m)": hs.load_case("examples/paper.toml"),
    "hoisting 395 → 5 m from the anchors": case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=395.0, l_end=5.0, v_max=6.0, a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
    }),
    "deep skip, s-curve 20 → 1000 m": case_from_dict({
        "system": dict(rho1=6.0, rho2=4.0, m1=9000.0, L=1050.0, T0=1.2e5,
                       guide_stiffness="exact"),
        "motion": dict(profile="s-curve", l_start=20.0, l_end=1000.0, v_max=12.0, a_max=1.0,
                       j_max=0.5),
        "excitation": dict(kind="sines", amplitudes=[0.01, 0.005],
                           frequencies=[2.0, 5.0]),
    }),
}


def row(name, r, t):
    Y = 1e3 * r.mass_displacement
    vals = " | ".join(f"{np.interp(s, r.time, Y):+.5f}" for s in TIMES)
    print(f"| {name} | {peak(r.time, Y)[0]:.6f} | {vals} | {t:.1f} |")


def main():
    for label, case in CASES.items():
        print(f"\n**{label}** — direct solver: max|Y| and Y(t) [mm], wall time [s]\n")
        print("| elements × order, dt [s] | max abs Y | "
              + " | ".join(f"Y({s:g} s)" for s in TIMES) + " | time |")
        print("|---|---|" + "---|" * len(TIMES) + "---|")
        ref = None
        for el, dt in ((8, 0.01), (16, 0.01), (16, 0.005), (32, 0.005), (16, 0.0025),
                       (16, 0.00125)):
            t0 = time.perf_counter()
            r = hs.simulate(case, method="direct", elements=el, order=6, dt=dt, progress=False)
            row(f"{el} × 6, {dt:g}", r, time.perf_counter() - t0)
            ref = r
        Yr = ref.mass_displacement
        ar = ref.displacement_above_mass[:, 0]  # NaN until the point is paid out
        print(f"\nmodal solvers against the finest direct run ({label}):\n")
        print("| solver | max abs dY / max abs Y | same, t < t_end − 1 s | 30 m above |"
              " same, t < t_end − 1 s | error of max abs Y |")
        print("|---|---|---|---|---|---|")
        for name, kw in (("consistent, 20 modes, dt 0.01", {}),
                         ("consistent, 20 modes, dt 0.0025", {"dt": 0.0025}),
                         ("consistent, 40 modes, dt 0.0025", {"modes": 40, "dt": 0.0025}),
                         ("paper (Eq. 23), 20 modes, dt 0.01", {"formulation": "paper"}),
                         ("paper (Eq. 23), 40 modes, dt 0.0025",
                          {"formulation": "paper", "modes": 40, "dt": 0.0025}),
                         ("amm, 20 modes, dt 0.01", {"basis": "amm"}),
                         ("amm, 40 modes, dt 0.0025", {"basis": "amm", "modes": 40,
                                                       "dt": 0.0025})):
            m = hs.simulate(case, progress=False, **kw)
            Y = np.interp(ref.time, m.time, m.mass_displacement)
            a = np.interp(ref.time, m.time, m.displacement_above_mass[:, 0])
            S, Sa = peak(ref.time, Yr)[0], np.nanmax(np.abs(ar))
            early = ref.time < ref.time[-1] - 1.0
            d = np.abs(Y - Yr)
            # compare the rope point only where both runs have it paid out
            da = np.where(np.isfinite(a) & np.isfinite(ar), np.abs(a - ar), 0.0)
            err_peak = abs(peak(m.time, m.mass_displacement)[0] - S) / S
            print(f"| {name} | {d.max() / S:.2e} | {d[early].max() / S:.2e} | {da.max() / Sa:.2e}"
                  f" | {da[early].max() / Sa:.2e} | {err_peak:.2e} |")


if __name__ == "__main__":
    main()
