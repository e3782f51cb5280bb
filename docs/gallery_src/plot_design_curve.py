"""
The least guide preload
=======================

``hoistsim.design`` searches the least preload that keeps every clearance: each trial is a
clearance check, and the answer is the holding side of the final bracket.
"""

from pathlib import Path

import hoistsim as hs

root = Path(hs.__file__).resolve().parents[2]
case = hs.load_case(root / "examples" / "small_shaft.toml")
answer = hs.design(case, "guides.T0", "min_clearance_margin >= 0", (2e4, 1e5), tol=5000,
                   progress=False)
print(answer.message)
answer.plot()
