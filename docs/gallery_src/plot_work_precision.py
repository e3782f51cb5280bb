"""
A work–precision curve
======================

The true error of the sway Y(t) of the paper's hoist over its first 40 s against the CPU
time: the error-controlled integrator at several requested accuracies ``rtol``, and
Newmark's average acceleration at several steps. A solver is judged by this curve, not by
its time at one setting. The reference is the error-controlled run at rtol = 1e-8.
"""

import time

import matplotlib.pyplot as plt
import numpy as np

import hoistsim as hs
from hoistsim.app.report import PAPER_CASE

case = hs.load_case(PAPER_CASE)
case = case.replace(solver=case.solver.replace(t_end=40.0, modes=12, method="modal"))
ref = hs.simulate(case, rtol=1e-8, progress=False)


def error(res) -> float:
    y = np.interp(ref.time, res.time, res.mass_displacement)
    scale = np.max(np.abs(ref.mass_displacement))
    return float(np.max(np.abs(y - ref.mass_displacement)) / scale)


fig, ax = plt.subplots(figsize=(6.5, 4))
SETTINGS = (("error-controlled (rtol)", [dict(rtol=r) for r in (1e-3, 1e-4, 1e-5, 1e-6)]),
            ("Newmark (dt)", [dict(integrator="newmark", dt=d) for d in (0.02, 0.01, 0.005)]))
for label, runs in SETTINGS:
    cost, err = [], []
    for kw in runs:
        t0 = time.process_time()
        res = hs.simulate(case, progress=False, **kw)
        cost.append(time.process_time() - t0)
        err.append(error(res))
    ax.loglog(cost, err, "o-", label=label)
ax.set_xlabel("CPU time [s]")
ax.set_ylabel("max |Y − Y_ref| / max |Y_ref|")
ax.legend()
