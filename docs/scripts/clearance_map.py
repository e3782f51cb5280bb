"""Make docs/figures/clearance_map.png: the least clearance margin of the deep shaft of
examples/deep_shaft_slack.toml (0.22 m between the skips) over the guide ropes' preload x
the winding speed, and the edge of the feasible region (margin = 0).

Run from the repository root (about a minute on 2 cores; it prints its wall time)::

    python3 docs/scripts/clearance_map.py

It is the designer's sweep, run with the CLI exactly as a user would run it:

    hoistsim sweep examples/deep_shaft_slack.toml --vary guides.T0=2e4:2e5:5 \
        --vary motion.v_max=6:16:5 --summaries min_clearance_margin \
        --out out/clearance_map/clearance_map.nc --plot out/clearance_map/plots

``--summaries min_clearance_margin``: each case runs the clearance check alone (both
directions), not the stability study the map does not show.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "out" / "clearance_map"


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "hoistsim", "sweep",
           str(ROOT / "examples/deep_shaft_slack.toml"),
           "--vary", "guides.T0=2e4:2e5:5", "--vary", "motion.v_max=6:16:5",
           "--summaries", "min_clearance_margin",
           "--out", str(OUT / "clearance_map.nc"), "--plot", str(OUT / "plots"),
           "--workers", "2", "--overwrite"]
    shutil.rmtree(OUT / "clearance_map.nc.parts", ignore_errors=True)  # no resume: time it all
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    print(f"25 cases on 2 workers: {time.perf_counter() - t0:.1f} s wall")
    shutil.copy(OUT / "plots" / "sweep_min_clearance_margin.png",
                ROOT / "docs" / "figures" / "clearance_map.png")
    import xarray as xr

    with xr.open_dataset(OUT / "clearance_map.nc") as ds:
        print(ds["min_clearance_margin"].to_pandas().to_string(float_format="%.4f"))


if __name__ == "__main__":
    main()
