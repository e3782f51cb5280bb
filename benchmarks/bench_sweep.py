"""Benchmark (on demand): sweep throughput with 1 and 2 dask workers.

    python benchmarks/bench_sweep.py

40 variants of the paper's hoist on a 30 s descent (12 modes, dt = 0.02 s), each run
through simulate, energy and the two stability runs.  Cluster start-up is timed apart.
"""

import time

import numpy as np
from dask.distributed import Client, LocalCluster

import hoistsim as hs
from hoistsim.app.sweep import sweep

case = hs.load_case("examples/paper.toml")
data = {**case.source, "solver": {"modes": 12, "dt": 0.02, "t_end": 30.0}}
grid = {"system.T0": list(np.linspace(1e4, 1e5, 8)), "motion.v_max": [2.0, 4.0, 6.0, 8.0, 10.0]}

if __name__ == "__main__":
    rates = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)
        t1 = time.perf_counter()
        ds = sweep(data, grid, client=client, progress=False)
        t2 = time.perf_counter()
        client.close()
        cluster.close()
        n = ds.attrs["n_cases"]
        rates[workers] = n / (t2 - t1)
        print(f"{workers} worker(s): {n} cases in {t2 - t1:.1f} s = {rates[workers]:.2f} cases/s "
              f"(cluster start {t1 - t0:.1f} s, {ds.attrs['n_failed']} failed)")
    print(f"speed-up with 2 workers: {rates[2] / rates[1]:.2f}")
