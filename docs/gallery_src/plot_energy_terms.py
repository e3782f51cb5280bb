"""
The energy and its rate
=======================

The vibration energy E(t) of the paper's hoist and the terms of dE/dt: the flux at the
head sheave, the jerk, the time-varying guide stiffness and the loads (Fig. 7).
"""

import hoistsim as hs
from hoistsim.app.report import PAPER_CASE

case = hs.load_case(PAPER_CASE)
result = hs.simulate(case, progress=False)
print(f"energy balance closes to {result.accuracy.energy_balance:.2g} of max E")
result.plot("energy")
