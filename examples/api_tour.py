"""hoistsim from Python, end to end: a hoist, its frequencies, its sway, its energy.

    python examples/api_tour.py [OUT_DIR]

Runs in a few seconds; writes a NetCDF file and two figures to OUT_DIR (default: out/tour).
"""

import sys
from pathlib import Path

import numpy as np

import hoistsim as hs
from hoistsim.analysis.summary import peak

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/tour")
out.mkdir(parents=True, exist_ok=True)

# 1. a case file, as an engineer writes it (here the paper's, shortened to 30 s)
case = hs.load_case(Path(__file__).with_name("paper.toml"))
case = case.replace(solver=case.solver.replace(t_end=30.0, modes=12))
print(f"hoist: m1 = {case.hoist.m1} kg, guide preload T0 = {case.hoist.T0:g} N, "
      f"motion {case.motion.kind} over {case.motion.duration:.1f} s")

# 2. natural frequencies against length by two independent methods [rad/s]
lengths = np.array([50.0, 150.0, 300.0])
exact = hs.natural_frequencies(case.hoist, lengths, 4, method="exact")
cheb = hs.natural_frequencies(case.hoist, lengths, 4, method="numerical")
print("omega_1..4 at 150 m [rad/s]:", np.round(exact[1], 4),
      f"(Chebyshev agrees to {np.abs(cheb / exact - 1).max():.1e})")

# 3. resonance crossings along the motion
hist = hs.frequencies_along(case.hoist, case.motion, case.time_grid(), 4,
                            excitation_frequencies=case.excitation.frequencies)
for c in hist.crossings:
    print(f"  mode {c.mode} crosses {c.frequency:.3f} rad/s at t = {c.time:.2f} s, "
          f"l = {c.length:.1f} m")

# 4. the lateral response by the modal solver and, as a check, the direct solver
res = hs.simulate(case, progress=False)
check = hs.simulate(case, method="direct", elements=8, progress=False)
Ymax, t_max = peak(res.time, res.mass_displacement)
diff = np.abs(res.mass_displacement - check.mass_displacement).max() / Ymax
print(f"max|Y| = {1e3 * Ymax:.2f} mm at t = {t_max:.2f} s; modal and direct differ by "
      f"{100 * diff:.2f} % of it")
res.to_xarray().to_netcdf(out / "tour.nc")

# 5. energy and its rate [J], [W]
E = res.energy  # computed once, inside the solve, from the solver's own energy terms
print(f"largest vibration energy {E.energy.max():.3f} J")
res.plot("response", path=out / "response.png")
res.plot("energy", path=out / "energy.png")

# 6. stability of the free vibration in both directions
for d in hs.stability(case, progress=False, dt=0.02).directions:
    print(f"{d.direction}: {d.verdict}, E {d.energy_start:.3g} -> {d.energy_end:.3g} J")
