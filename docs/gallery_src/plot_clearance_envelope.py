"""
A clearance envelope
====================

The small shaft of the tutorial, lowered and hoisted with its draught and passing pulse:
the sway envelope per metre of depth on each axis against the clearances.
"""

from pathlib import Path

import hoistsim as hs
from hoistsim.app.plots import clearance_drawing

root = Path(hs.__file__).resolve().parents[2]
case = hs.load_case(root / "examples" / "small_shaft.toml")
check = hs.clearance(case, progress=False)
print(check.verdict)
clearance_drawing(check)
