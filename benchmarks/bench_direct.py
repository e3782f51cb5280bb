"""Benchmark (on demand): the direct solver at the resolution that gives 5 digits of max|Y|
on the paper's case (16 elements of order 6, dt = 0.0025 s), beside the modal solver.

    python benchmarks/bench_direct.py
"""

import time

import hoistsim as hs

case = hs.load_case("examples/paper.toml")


def timed(**kw):
    t0 = time.perf_counter()
    hs.simulate(case, progress=False, **kw)
    return time.perf_counter() - t0


if __name__ == "__main__":
    modal = min(timed() for _ in range(3))
    direct5 = timed(method="direct", dt=0.0025)
    direct = timed(method="direct")
    print(f"modal (20 modes, dt 0.01 s)            : {modal:6.2f} s")
    print(f"direct (16 x 6, dt 0.01 s)             : {direct:6.2f} s  ({direct / modal:.1f} x)")
    print(f"direct (16 x 6, dt 0.0025 s, 5 digits) : {direct5:6.2f} s  ({direct5 / modal:.1f} x)")
