"""Benchmark (on demand, not a test): the paper's case, 20 modes, 7,300 steps.

    python benchmarks/bench_simulate.py

Prints the best wall time of ``simulate`` and where it goes.
"""

import time

import numpy as np

import hoistsim as hs
from hoistsim.model.kinematics import kinematics
from hoistsim.solvers.integrators.newmark import newmark
from hoistsim.solvers.modal.solver import galerkin_model


def best(fn, repeat=5):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


if __name__ == "__main__":
    case = hs.load_case("examples/paper.toml")
    t = case.time_grid()
    total = best(lambda: hs.simulate(case, progress=False))
    kin = kinematics(case.motion, case.excitation, t)
    t_basis = best(lambda: galerkin_model(case.hoist, kin, 20))
    model = galerkin_model(case.hoist, kin, 20)
    t_assemble = best(model.assemble)
    M, C, K, F = model.assemble()
    t_newmark = best(lambda: newmark(t, M, C, K, F, np.zeros(20), np.zeros(20)))
    print(f"simulate (paper's case, 20 modes, {t.size - 1} steps): {total:.3f} s")
    print(f"  roots and derivatives of the basis : {t_basis:.3f} s")
    print(f"  assembly of M, C, K, F             : {t_assemble:.3f} s")
    print(f"  Newmark-beta                       : {t_newmark:.3f} s")
    rest = total - t_basis - t_assemble - t_newmark
    print(f"  rest (outputs, frequencies, setup) : {rest:.3f} s")
