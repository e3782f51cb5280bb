"""Convergence of the modal solver in modes and time step (docs/verification.md, §1).

    python benchmarks/convergence_modal.py > /tmp/modal.md
"""


import numpy as np

import hoistsim as hs
from hoistsim.app.casefile import case_from_dict

PAPER = hs.load_case("examples/paper.toml")
HOISTING = case_from_dict({
    "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
    "motion": dict(profile="trapezoidal", l_start=395.0, l_end=5.0, v_max=6.0, a_max=0.75),
    "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
})
TIMES = (20.0, 40.0, 60.0, 72.0)


def table(name, case, formulation="consistent", basis="true"):
    print(f"\n**{name}** ({formulation}, basis {basis}): max|Y| [mm] and Y(t) [mm]\n")
    print("| modes | dt [s] | max abs Y | " + " | ".join(f"Y({t:g} s)" for t in TIMES) + " |")
    print("|---|---|---|" + "---|" * len(TIMES))
    for n in (10, 20, 40):
        for dt in (0.02, 0.01, 0.005):
            r = hs.simulate(case, modes=n, dt=dt, formulation=formulation, basis=basis,
                            progress=False)
            Y = 1e3 * r.mass_displacement
            vals = [np.interp(t, r.time, Y) for t in TIMES]
            print(f"| {n} | {dt:g} | {np.abs(Y).max():.4f} | "
                  + " | ".join(f"{v:+.4f}" for v in vals) + " |")


if __name__ == "__main__":
    table("Paper's case (lowering 5 → 395 m)", PAPER)
    table("Hoisting case (395 → 5 m, from the guide anchors)", HOISTING)
    table("Paper's case", PAPER, formulation="paper")
    table("Paper's case", PAPER, basis="amm")
