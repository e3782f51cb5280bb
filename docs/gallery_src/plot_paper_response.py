"""
The paper's response (Fig. 5)
=============================

The cable-guided hoist of the source paper (Section 4), lowered from 5 to 395 m at 6 m/s
under a head-sheave excitation of 2 cm at π rad/s: the conveyance's sway Y(t) and a rope
point 30 m above it.
"""

import hoistsim as hs
from hoistsim.app.report import PAPER_CASE

case = hs.load_case(PAPER_CASE)
result = hs.simulate(case, progress=False)
print(f"max |Y| = {result.summary().max_mass_displacement:.4g} m")
result.plot("response")
