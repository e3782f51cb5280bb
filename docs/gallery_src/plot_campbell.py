"""
A Campbell diagram
==================

The frozen hoist's natural frequencies ω_i against rope length, and the excitation's
frequency: a mode is excited where its curve crosses the line.
"""

import matplotlib.pyplot as plt
import numpy as np

import hoistsim as hs
from hoistsim.app.report import PAPER_CASE

case = hs.load_case(PAPER_CASE)
lengths = np.linspace(5.0, 390.0, 120)
omega = hs.natural_frequencies(case.hoist, lengths, 8, method="modified")
fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(lengths, omega, color="C0", lw=1)
ax.axhline(np.pi, color="C3", ls="--", label="excitation, π rad/s")
ax.set_xlabel("rope length l [m]")
ax.set_ylabel("natural frequency ω [rad/s]")
ax.set_ylim(0, 20)
ax.legend()
