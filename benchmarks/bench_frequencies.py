"""Benchmark (run on demand, not a test): 6 modes at 1,000 lengths by the exact method.

    python benchmarks/bench_frequencies.py
"""

import time

import numpy as np

from hoistsim import Hoist, natural_frequencies


def best_of(fn, repeat=7):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


if __name__ == "__main__":
    h = Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4)
    l = np.linspace(5.0, 390.0, 1000)
    for method in ("exact", "modified", "constant"):
        t = best_of(lambda m=method: natural_frequencies(h, l, 6, method=m))
        print(f"{method:>9}: 6 modes x 1,000 lengths in {1e3 * t:7.1f} ms")
    t = best_of(lambda: natural_frequencies(h, l[:100], 6, method="numerical"), repeat=3)
    print(f"numerical: 6 modes x   100 lengths in {1e3 * t:7.1f} ms (Chebyshev, degree 48)")
