"""Benchmark (on demand): the direct solver under the error-controlled integrator on the
paper's case, its banded stage solve against the dense one, and its cost in elements
(what ``method = "auto"`` spends when it hands a run over, docs/theory.md §11.3).

    python benchmarks/bench_direct.py

Every time is the best of ``REPEAT`` runs on Python's clock (``time.perf_counter``).
"""

import time

import numpy as np

import hoistsim as hs
from hoistsim.solvers.stepping import collocation_trajectory

REPEAT = 2
case = hs.load_case("examples/paper.toml")


def best(fn):
    times = []
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def first_seconds(t_end: float):
    """The direct run of the first ``t_end`` seconds, and the same integration on the
    dense matrices (the path every non-banded system takes)."""
    short = case.replace(solver=case.solver.replace(t_end=t_end))
    wall_banded, r = best(lambda: hs.simulate(short, method="direct", progress=False))
    run = r.model
    u0, ud0 = run.model.initial_state(run.initial)
    bps = run.prescribed.breakpoints(run.kin.time[0], run.kin.time[-1])

    def dense():
        return collocation_trajectory(lambda t: run.model.dense_system(run.prescribed(t)),
                                      run.kin.time, u0, ud0, run.settings, bps, 0.02)

    def banded():
        return collocation_trajectory(lambda t: run.model.banded_system(run.prescribed(t)),
                                      run.kin.time, u0, ud0, run.settings, bps, 0.02)

    wall_dense, d = best(dense)
    wall_b, b = best(banded)
    return wall_dense, wall_b, float(np.abs(d.state - b.state).max())


if __name__ == "__main__":
    modal, _ = best(lambda: hs.simulate(case, progress=False))
    print(f"modal, 20 modes, auto integrator, with its checks : {modal:6.2f} s")
    dense, banded, diff = first_seconds(10.0)
    print(f"direct, first 10 s, integration only: dense {dense:6.2f} s, banded {banded:6.2f} s "
          f"({dense / banded:.1f} x), max difference {diff:.1e} m")
    for e in (16, 24, 36):
        wall, r = best(lambda e=e: hs.simulate(case, method="direct", elements=e,
                                                progress=False))
        print(f"direct, {e} elements, with its estimate from {round(2 * e / 3)}: {wall:6.2f} s "
              f"({wall / modal:.1f} x modal), estimate {r.accuracy.truncation_error:.2g}")
