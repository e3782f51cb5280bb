"""
A clearance map
===============

The least clearance margin of the small shaft over a grid of guide-rope preloads and
winding speeds, each point one clearance check (what ``hoistsim sweep`` tabulates on a
cluster), with the zero contour: below it, a clearance is violated.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import hoistsim as hs

root = Path(hs.__file__).resolve().parents[2]
case = hs.load_case(root / "examples" / "small_shaft.toml")
T0 = np.linspace(3e4, 9e4, 4)
speed = np.array([3.0, 5.0])
margin = np.empty((speed.size, T0.size))
for i, v in enumerate(speed):
    for j, t in enumerate(T0):
        c = case.case_key("guides.T0").make(t)
        c = c.case_key("motion.v_max").make(v)
        margin[i, j] = hs.clearance(c, progress=False).worst.margin
fig, ax = plt.subplots(figsize=(7, 4))
m = ax.pcolormesh(T0 / 1e3, speed, 1e3 * margin, shading="gouraud", cmap="RdYlGn")
ax.contour(T0 / 1e3, speed, margin, levels=[0.0], colors="k")
fig.colorbar(m, label="least margin [mm]")
ax.set_xlabel("guide-rope preload T0 [kN]")
ax.set_ylabel("winding speed v_max [m/s]")
