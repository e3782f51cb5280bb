"""Make docs/figures/clearance_map.png: the least clearance margin of the deep shaft of
examples/deep_shaft_slack.toml (0.22 m between the skips) over the guide ropes' preload x
the winding speed, and the edge of the feasible region (margin = 0).

Run from the repository root (a few minutes on 2 cores)::

    python3 docs/scripts/clearance_map.py

It is the designer's sweep, run with the CLI exactly as a user would run it:

    hoistsim sweep examples/deep_shaft_slack.toml --vary guides.T0=2e4:2e5:5 \
        --vary motion.v_max=6:16:5 --out out/clearance_map/clearance_map.nc \
        --plot out/clearance_map/plots
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "out" / "clearance_map"


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "hoistsim", "sweep",
           str(ROOT / "examples/deep_shaft_slack.toml"),
           "--vary", "guides.T0=2e4:2e5:5", "--vary", "motion.v_max=6:16:5",
           "--out", str(OUT / "clearance_map.nc"), "--plot", str(OUT / "plots"),
           "--workers", "2", "--overwrite"]
    subprocess.run(cmd, check=True)
    shutil.copy(OUT / "plots" / "sweep_min_clearance_margin.png",
                ROOT / "docs" / "figures" / "clearance_map.png")
    import xarray as xr

    with xr.open_dataset(OUT / "clearance_map.nc") as ds:
        print(ds["min_clearance_margin"].to_pandas().to_string(float_format="%.4f"))


if __name__ == "__main__":
    main()
