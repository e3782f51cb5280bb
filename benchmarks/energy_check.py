"""Energy-rate checks (docs/verification.md §6): the corrected flux form against the
numerical derivative of E, for both solvers, lowering and hoisting; modal against direct E.

    python benchmarks/energy_check.py
"""

from dataclasses import replace

import numpy as np

import hoistsim as hs

case = hs.load_case("examples/paper.toml")
runs = {
    "lowering, excited": case,
    "hoisting, excited": replace(case, motion=case.motion.reversed()),
    "lowering, free": replace(case, excitation=hs.NoExcitation(),
                              initial=hs.case.InitialState("sine", 0.01)),
    "hoisting, free": replace(case, motion=case.motion.reversed(), excitation=hs.NoExcitation(),
                              initial=hs.case.InitialState("sine", 0.01)),
}
# the ends where a finite model is out of its depth: the last metres before the guide anchors
# (lowering, t > 69 s: L - l < 6 m) and the short rope at the end of the ascent (t > 60 s)
print("| run | solver | rate vs numeric, t < 72.9 s | away from the ends | printed Eq. (29) vs"
      " numeric | E modal vs direct, t < 72 s |")
print("|---|---|---|---|---|---|")
for name, c in runs.items():
    hist = {}
    for label, kw in (("modal 20, dt 0.01", {}), ("modal 40, dt 0.01", {"modes": 40}),
                      ("modal 20, dt 0.001", {"dt": 0.001}),
                      ("direct, dt 0.01", {"method": "direct"}),
                      ("direct, dt 0.0025", {"method": "direct", "dt": 0.0025}),
                      ("direct, dt 0.001", {"method": "direct", "dt": 0.001})):
        r = hs.simulate(c, progress=False, **kw)
        E = r.energy
        hist[label] = (r.time, E)
        out = []
        for t_max in (72.9, 69.0 if name.startswith("lowering") else 60.0):
            ok = E.smooth & (r.time < t_max)
            S = np.abs(E.energy_rate_numeric[ok]).max()
            out.append(np.abs(E.energy_rate - E.energy_rate_numeric)[ok].max() / S)
        ok = E.smooth & (r.time < 72.0)
        S = np.abs(E.energy_rate_numeric[ok]).max()
        paper = np.abs(E.energy_rate_paper - E.energy_rate_numeric)[ok].max() / S
        agree = ""
        if label.startswith("direct, dt 0.01"):
            tm, Em = hist["modal 20, dt 0.01"]
            k = tm < 72.0
            agree = f"{np.abs(Em.energy - E.energy)[k].max() / E.energy[k].max():.2e}"
        print(f"| {name} | {label} | {out[0]:.2e} | {out[1]:.2e} | {paper:.2e} | {agree} |")
