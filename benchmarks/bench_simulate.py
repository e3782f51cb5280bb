"""Benchmark (on demand, not a test): where ``hoistsim simulate examples/paper.toml`` goes.

    python benchmarks/bench_simulate.py [--repeat N]

Prints best-of-N wall times [s]: the whole command as a process (start-up, imports, solve,
NetCDF), ``hoistsim --help``, and inside one process the parts of the solve: the modal
model (basis, and the phases and matrices tabulated in the length), the error-controlled
integration with its bisected-step check, the run on 2/3 of the modes (the truncation
estimate), the energy, and the result written to NetCDF.  The case file gives 20 modes,
so the modal solver answers.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "paper.toml"


def best(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def command(args: list[str], repeat: int) -> float:
    run = [sys.executable, "-m", "hoistsim", *args]
    subprocess.run(run, check=True, capture_output=True)  # warm the file cache
    return best(lambda: subprocess.run(run, check=True, capture_output=True), repeat)


def parts(repeat: int) -> dict[str, float]:
    import hoistsim as hs
    from hoistsim.analysis.simulation import _result
    from hoistsim.app.outputs import write_netcdf
    from hoistsim.model.kinematics import Prescribed
    from hoistsim.solvers.modal.solver import ModalModel

    case = hs.load_case(CASE)
    s = case.solver.replace(method="modal")
    pres = Prescribed(case.motion, case.excitation, ())
    kin = pres(case.time_grid())

    def model(estimate=True):
        return ModalModel(case.hoist, kin, s, case.initial, pres, estimate)

    m = model()
    traj = m.integrate()
    out = {
        "simulate (one call)": best(lambda: hs.simulate(case, progress=False), repeat),
        "  modal model: basis, phase and matrix tables": best(model, repeat),
        # the model lets go of its matrix table after a march: each repetition builds one
        "  integration with its bisected-step check": best(
            lambda: model()._collocation(), repeat) - best(model, repeat),
        "  run on 2/3 of the modes (truncation)": best(
            lambda: m._truncation(traj), repeat),
        "  energy of the field": best(lambda: m.energy_terms(traj), repeat),
        "  the result (energy, frequencies, outputs)": best(
            lambda: _result(case, s, "modal", kin, m, traj), repeat),
    }
    res = hs.simulate(case, progress=False)
    with tempfile.TemporaryDirectory() as d:
        out["  NetCDF (netCDF4, no xarray)"] = best(
            lambda: write_netcdf(res.to_spec(), Path(d) / "r.nc"), repeat)
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    n = ap.parse_args().repeat
    with tempfile.TemporaryDirectory() as d:
        cli = command(["simulate", str(CASE), "--out", str(Path(d) / "r.nc")], n)
    print(f"hoistsim simulate examples/paper.toml --out r.nc (a process): {cli:.2f} s")
    print(f"hoistsim --help (a process): {command(['--help'], n):.2f} s")
    for name, t in parts(n).items():
        print(f"{name:<48} {t:.3f} s")
