"""Benchmark (on demand): the clearance check of a balanced pair against one conveyance
(docs/pair.md §7).

    python benchmarks/bench_pair.py

Three checks of `examples/two_skips.toml`'s shaft, each the best of ``REPEAT`` runs on
Python's clock (``time.perf_counter``), in this process:

- the single skip: the case without ``[partner]``, the pass placed by hand as a ``pulse``
  of the same impulse and duration at the passing depth;
- the pair as shipped (the partner in a second thread);
- the pair with both conveyances one after the other (what the threads save).

The issue's goal is the pair in at most 2x the single skip.  Like the CLI, it runs with
one BLAS thread per process (``OPENBLAS_NUM_THREADS=1``), set before numpy is imported.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import copy  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import hoistsim  # noqa: E402
from hoistsim.analysis import simulation  # noqa: E402
from hoistsim.analysis.clearance import clearance  # noqa: E402

REPEAT = 3
CASE = Path(__file__).resolve().parents[1] / "examples" / "two_skips.toml"


def best(fn):
    times = []
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def single_skip(data: dict) -> dict:
    """The pair's first skip alone, the pass as a `pulse` of the same impulse."""
    one = copy.deepcopy(data)
    one.pop("partner")
    for k in ("clearance_between", "between_axis"):
        one["shaft"].pop(k, None)
    k = next(i for i, x in enumerate(one["loads"]) if x["kind"] == "passing")
    passing = one["loads"][k]
    h = 2 * data["system"]["height"]
    v = data["motion"]["v_max"]
    d = passing.get("duration", h / (2 * v))
    sign = -1.0 if passing["direction"] == "apart" else 1.0
    one["loads"][k] = {"kind": "pulse", "peak": sign * np.pi * passing["impulse"] / (2 * d),
                       "duration": d, "axis": data["shaft"].get("between_axis", "x"),
                       "depth": 0.5 * (data["motion"]["l_start"] + data["motion"]["l_end"])}
    return one


def serially(first, second):
    return first(), second()


def main() -> None:
    data = tomllib.loads(CASE.read_text())
    pair = hoistsim.case_from_dict(data, base=CASE.parent)
    one = hoistsim.case_from_dict(single_skip(data), base=CASE.parent)
    clearance(one, progress=False)  # warm: imports, caches
    t_one, c_one = best(lambda: clearance(one, progress=False))
    t_pair, c_pair = best(lambda: clearance(pair, progress=False))
    threaded = simulation.concurrently
    simulation.concurrently = serially
    try:
        t_serial, c_serial = best(lambda: clearance(pair, progress=False))
    finally:
        simulation.concurrently = threaded
    same = np.array_equal(c_pair.margin, c_serial.margin)
    print(f"single skip          {t_one:6.2f} s  least margin {1e3 * c_one.worst.margin:.4g} mm")
    print(f"pair, two threads    {t_pair:6.2f} s  ({t_pair / t_one:.2f}x the single skip)  "
          f"least margin {1e3 * c_pair.worst.margin:.4g} mm ({c_pair.worst.what})")
    print(f"pair, one by one     {t_serial:6.2f} s  ({t_serial / t_one:.2f}x; threads save "
          f"{1 - t_pair / t_serial:.0%}); the same margins: {same}")
    print(f"the pair's first skip against the single skip, least wall margin: "
          f"{1e3 * np.min(c_pair.margin):.6g} vs {1e3 * np.min(c_one.margin):.6g} mm")


if __name__ == "__main__":
    main()
