"""
Two conveyances passing
=======================

Two equal cages on a balanced winder pass at mid-shaft; the passing pulse pushes them
apart. Their sways start equal and opposite, and part as one rope lengthens and the other
shortens (docs/pair.md).
"""

import matplotlib.pyplot as plt

import hoistsim as hs

data = {
    "system": {"rho1": 2.0, "m1": 2000.0, "L": 400.0, "T0": 4e4, "rho2": 2.0, "height": 4.0},
    "motion": {"profile": "trapezoidal", "l_start": 10.0, "l_end": 390.0, "v_max": 5.0,
               "a_max": 0.75},
    "partner": {},
    "loads": [{"kind": "passing", "direction": "apart", "impulse": 300.0}],
    "solver": {"dt": 0.02},
}
pair = hs.case_from_dict(data)
res = hs.simulate(pair, progress=False)
fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(res.time, 1e3 * res.mass_displacement, label="conveyance 1 (lowered)")
ax.plot(res.time, 1e3 * res.partner.mass_displacement, label="partner (hoisted)")
ax.set_xlabel("time t [s]")
ax.set_ylabel("sway Y on the line joining them [mm]")
ax.legend()
