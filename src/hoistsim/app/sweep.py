"""Parameter studies on dask.distributed: every combination of varied case-file keys.

Each case is rebuilt from the case file's dictionary with the varied keys replaced,
validated like any case file, and run through the frequencies, ``simulate``, the
energy and the stability study.  A case that fails — an invalid combination or a solver
error — becomes a row of NaN with its message in ``error``, never a crash.

Finished cases are persisted one by one, atomically, in ``<out>.parts/`` (a small JSON
file each, named by a hash of the case and of the bytes of every file it references), as
they complete: re-running the same command recomputes nothing that finished (and
everything whose table changed), and a killed worker or an interrupted sweep loses no
finished case.  A key of an array of tables names the table by its index:
``loads[0].peak``.  The summary is one ``xarray.Dataset`` whose dimensions are the varied
keys' last names.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..analysis.variables import SUMMARY_VARIABLES, attrs
from ..errors import ParameterError
from ._sweep_keys import (  # noqa: F401 - parse_vary, check_keys, _apply: the sweep's API
    MAX_VALUES,
    _apply,
    _combinations,
    _key,
    _unit,
    check_keys,
    parse_vary,
)
from .casefile import case_from_dict

__all__ = ["parse_vary", "check_keys", "sweep", "run_case", "wanted_summaries", "locked",
           "SUMMARY_VARIABLES"]

#: errors that say nothing about the case: never cached, retried by the next run
TRANSIENT = ("KilledWorker", "CancelledError", "MemoryError", "OSError", "TimeoutError",
             "CommClosedError", "FutureCancelledError")


# ----------------------------------------------------------------------------
def wanted_summaries(names: Sequence[str] | None, key: str = "summaries") -> tuple[str, ...]:
    """The summary variables a sweep computes, in :data:`SUMMARY_VARIABLES` order (None:
    all); an unknown name is refused, naming ``key``."""
    if names is None:
        return SUMMARY_VARIABLES
    names = [str(n).strip() for n in names]
    unknown = [n for n in names if n not in SUMMARY_VARIABLES]
    if unknown or not names:
        raise ParameterError(f"`{key}` = {','.join(names)!r}: "
                             + (f"{unknown[0]!r} is not a summary variable; " if unknown
                                else "no summary variable named; ")
                             + f"use some of {', '.join(SUMMARY_VARIABLES)}")
    return tuple(n for n in SUMMARY_VARIABLES if n in names)


def run_case(data: dict, base: str | None = None, settings: dict | None = None,
             summaries: Sequence[str] | None = None) -> dict:
    """Run one case (a case-file dictionary) and return its summary; never raises.

    Only the runs that ``summaries`` (default: all of :data:`SUMMARY_VARIABLES`) need are
    made: the stability study (lowering and hoisting) for ``stability_fraction_*``, the
    clearance check (on the run of ``simulate``, and the reverse motion) for
    ``min_clearance_margin``, ``simulate`` for the others.

    Returns a dict with the keys of ``summaries`` (NaN where a case failed, or
    ``min_clearance_margin`` of a case without ``[shaft]``) and ``error`` (empty when the
    case ran).
    """
    from ..analysis.simulation import simulate
    from ..analysis.stability import stability
    names = wanted_summaries(summaries)
    out = dict.fromkeys(names, math.nan)
    stable = [k for k in names if k.startswith("stability_fraction_")]
    settings = settings or {}
    try:
        case = case_from_dict(data, base=Path(base) if base else None)
        clear = "min_clearance_margin" in names and case.shaft is not None
        res = None
        if clear or set(names) - set(stable) - {"min_clearance_margin"}:
            res = simulate(case, progress=False, **settings)
            summary = res.summary()
            out.update({k: float(getattr(summary, k)) for k in names if hasattr(summary, k)})
        if stable:
            for d in stability(case, progress=False, **settings).directions:
                out[f"stability_fraction_{d.direction}"] = d.fraction_energy_rate_negative
        if clear:
            from ..analysis.clearance import clearance

            used = case.replace(solver=case.solver.replace(**settings))
            out["min_clearance_margin"] = clearance(used, progress=False, first=res).worst.margin
        out = {k: out[k] for k in names}
        out["error"] = ""
    except Exception as err:  # the boundary of a sweep: every failure becomes a row
        out = dict.fromkeys(names, math.nan)
        out["error"] = f"{type(err).__name__}: {err}"
    return out


# ----------------------------------------------------------------------------
def sweep(
    case_data: dict,
    grid: Mapping[str, Sequence],
    *,
    client=None,
    workers: int = 2,
    store: str | Path | None = None,
    base: str | Path | None = None,
    settings: dict | None = None,
    progress: bool | None = None,
    summaries: Sequence[str] | None = None,
):
    """Run every combination of ``grid`` on dask.distributed and summarise it.

    Parameters
    ----------
    case_data : dict
        The case file as a dictionary (``Case.source``).
    grid : mapping ``"table.key" -> values``
        The varied keys; every combination is run.
    client : dask.distributed.Client, optional
        An existing client; by default a LocalCluster of ``workers`` processes is started
        (and closed afterwards).
    store : path, optional
        Folder where finished cases are persisted (resume); None keeps them in memory.
    base : path, optional
        Folder against which relative file names of the case resolve.
    settings : dict, optional
        Keyword arguments for :func:`hoistsim.simulate` (``modes``, ``dt``, ``method``…).
    progress : bool or None
        Progress bar on stderr (None: on a terminal).
    summaries : sequence of str, optional
        The summary variables to compute (default: all of :data:`SUMMARY_VARIABLES`); a
        case makes only the runs they need (:func:`run_case`).

    Returns
    -------
    xarray.Dataset
        Dimensions: the varied keys' last names; the variables of ``summaries`` and
        ``error``.
    """
    import sys

    names = [k.split(".")[-1] for k in grid]
    if len(set(names)) != len(names):
        raise ParameterError(f"the varied keys {list(grid)} share a last name; vary each once")
    check_keys(case_data, grid)
    settings = dict(settings or {})
    wanted = wanted_summaries(summaries)
    store = Path(store) if store else None  # created by the first part written
    # a part names what it holds: one of fewer summaries is not the answer of more
    keyed = settings if wanted == SUMMARY_VARIABLES else settings | {"summaries": wanted}
    jobs, done = _plan(case_data, grid, keyed, base, store)
    if jobs:
        from dask.distributed import as_completed

        own = client is None
        if own:
            client, cluster = _start_cluster(workers)
        try:
            base_s = str(base) if base else None
            futures = {client.submit(run_case, data, base_s, settings, wanted, pure=False): idx
                       for idx, (data, _, _) in jobs.items()}
            bar = None
            if progress or (progress is None and sys.stderr.isatty()):
                from tqdm import tqdm

                bar = tqdm(total=len(futures), desc="hoistsim sweep", unit="case",
                           file=sys.stderr)
            for fut in as_completed(futures):
                idx = futures[fut]
                try:
                    summary = fut.result()
                except Exception as err:  # a killed worker, a lost future: keep going
                    summary = dict.fromkeys(wanted, math.nan)
                    summary["error"] = f"{type(err).__name__}: {err}"
                done[idx] = summary
                part = jobs[idx][2]
                if part is not None and not summary["error"].startswith(TRANSIENT):
                    _write_part(part, summary)
                if bar is not None:
                    bar.update()
            if bar is not None:
                bar.close()
        except KeyboardInterrupt:  # the sweep says so, once: not dask's shutdown warnings
            _quiet()
            raise
        finally:
            if own:
                client.close()
                cluster.close()
                # release the nanny's queues now: their semaphores would otherwise outlive an
                # interrupted run (ended by os._exit) and the resource tracker warn of them
                del client, cluster
                import gc

                gc.collect()
    return _dataset(grid, names, done, wanted)


def _plan(case_data, grid, settings, base, store):
    """``(jobs, done)``: each combination's ``(data, key, part)`` to run, or its summary
    read from a finished part of an earlier run."""
    jobs, done, digests = {}, {}, {}
    for idx, over in _combinations(grid):
        data = _apply(case_data, over)
        key = _key(data, settings, base, digests)
        part = store / f"{key}.json" if store else None
        cached = _read_part(part)
        if cached is not None:
            done[idx] = cached
        else:
            jobs[idx] = (data, key, part)
    return jobs, done


def _read_part(part: Path | None) -> dict | None:
    """A finished case, or None when it is missing or unreadable (then it is recomputed)."""
    if part is None or not part.exists():
        return None
    try:
        data = json.loads(part.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or "error" not in data:
        return None
    return data


class locked:
    """Hold an exclusive lock on the sweep's parts folder (created if missing): a second
    sweep on the same ``--out`` waits, then reuses the finished parts."""

    def __init__(self, store: Path) -> None:
        self.store, self.fd = Path(store), None

    def acquire(self) -> Path:
        return self.__enter__()

    def release(self) -> None:
        if self.fd is not None:
            self.__exit__()

    def discard(self) -> None:
        """Remove the parts folder if this run created it (a sweep that wrote nothing)."""
        import shutil

        if getattr(self, "created", False):
            shutil.rmtree(self.store, ignore_errors=True)

    def discard_if_empty(self) -> None:
        """Remove the parts folder if this run created it and it holds nothing (a sweep that
        failed or was interrupted before its first part); finished parts stay for a resume."""
        import os

        if getattr(self, "created", False):
            try:
                os.rmdir(self.store)
            except OSError:  # not empty (parts to resume), or already gone
                return
            self.created = False

    def __enter__(self) -> Path:
        import fcntl
        import os
        import sys

        waited = False
        while True:
            self.created = False
            try:
                self.store.mkdir()
                self.created = True
            except FileExistsError:
                if not self.store.is_dir() or self.store.is_symlink():
                    raise ParameterError(
                        f"`--out`: {str(self.store)!r} (where a sweep keeps its finished "
                        "cases) exists and is not a folder; move it away or choose another "
                        "--out") from None
            self.fd = os.open(self.store, os.O_RDONLY | os.O_DIRECTORY)
            try:
                fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                if not waited:
                    print(f"hoistsim: waiting for another sweep writing {self.store}",
                          file=sys.stderr)
                    waited = True
                fcntl.flock(self.fd, fcntl.LOCK_EX)
            # the sweep that held the lock may have removed the (empty) folder meanwhile
            try:
                here, held = os.stat(self.store), os.fstat(self.fd)
                if (here.st_dev, here.st_ino) == (held.st_dev, held.st_ino):
                    return self.store
            except FileNotFoundError:
                pass
            self.__exit__()

    def __exit__(self, *exc) -> None:
        import os

        if self.fd is not None:
            os.close(self.fd)
        self.fd = None


def _write_part(path: Path, summary: dict) -> None:
    from .outputs import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(summary))


def _dataset(grid, names, done, wanted=SUMMARY_VARIABLES):
    import xarray as xr

    shape = tuple(len(v) for v in grid.values())
    data = {k: np.full(shape, np.nan) for k in wanted}
    errors = np.full(shape, "", dtype=object)
    for idx, summary in done.items():
        for k in wanted:
            data[k][idx] = summary.get(k, math.nan)
        errors[idx] = summary.get("error", "")
    dims = tuple(names)
    ds = xr.Dataset(
        {k: (dims, v, attrs(k)) for k, v in data.items()},
        coords={n: (n, np.asarray(vals), {"long_name": key, "units": _unit(key)})
                for n, (key, vals) in zip(names, grid.items(), strict=True)},
    )
    ds["error"] = (dims, errors.astype(str), {"long_name": "error message (empty: the case ran)"})
    ds.attrs["varied_keys"] = ", ".join(grid)
    ds.attrs["n_cases"] = int(np.prod(shape))
    ds.attrs["n_failed"] = int(sum(1 for e in errors.ravel() if e))
    return ds


def _worker_environ() -> dict:
    """The environment a local worker starts with: dask's, without its
    ``MALLOC_TRIM_THRESHOLD_``.  Setting that variable at all turns off glibc's dynamic
    mmap threshold, so that every large array of a run is mapped and unmapped afresh: a
    sweep case then cost 2.4 times its CPU time in one process (system time 1.8 → 17 s,
    docs/performance.md).  One BLAS thread per worker stays."""
    import dask

    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}) or {})
    env.pop("MALLOC_TRIM_THRESHOLD_", None)
    return env


def _start_cluster(workers: int):
    """A local dask cluster of ``workers`` processes and its client.

    A Ctrl-C at a terminal signals the whole process group: it must reach only this
    process, which shuts the cluster down, and not the workers (their tracebacks).  So
    SIGINT is blocked while the cluster starts: the threads it starts (the event loop, the
    nanny's process watchers) inherit the blocked signal, and so do the worker processes
    they spawn, from their first instruction on; each worker also ignores SIGINT once it is
    up (:func:`dask_setup`, its preload).  A Ctrl-C held while the cluster starts is raised
    when it has started.
    """
    import os
    import signal
    import threading
    from multiprocessing import resource_tracker

    # the workers inherit it: an interrupted sweep must not print their tracebacks of a
    # scheduler that went away (the sweep says what happened, once)
    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "critical")
    import dask
    from dask.distributed import Client, LocalCluster

    main = threading.current_thread() is threading.main_thread()
    client = None
    try:
        # started here, not by the first spawn: starting it unblocks SIGINT in its thread
        resource_tracker.ensure_running()
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if main else None
        try:
            with dask.config.set({"distributed.nanny.pre-spawn-environ": _worker_environ()}):
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                       processes=True, dashboard_address=":0",
                                       preload=[__name__])
            client = Client(cluster)
        finally:
            if old is not None:  # a Ctrl-C held meanwhile is raised here
                signal.pthread_sigmask(signal.SIG_SETMASK, old)
        return client, cluster
    except BaseException:  # interrupted while starting: close what was started, quietly
        _quiet()
        if client is not None:
            try:
                client.close()
            except BaseException:  # noqa: BLE001, S110 - best effort while interrupted
                pass
        _close_started_clusters()
        raise


def dask_setup(worker) -> None:
    """The preload of a sweep's worker process: ignore SIGINT (a terminal's Ctrl-C reaches
    the whole process group; the sweep's own process stops the workers)."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _quiet() -> None:
    """Silence dask's logging of a shutdown that an interrupt started."""
    import logging

    for name in ("asyncio", "distributed", "tornado"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def _close_started_clusters() -> None:
    """Close every local cluster this process started (one interrupted half-way through its
    start is not bound to a name yet); otherwise dask closes it at exit and prints the
    traceback of the interruption."""
    from distributed.deploy.spec import SpecCluster

    for cluster in list(getattr(SpecCluster, "_instances", ())):
        try:
            cluster.close(timeout=5)
        except BaseException:  # noqa: BLE001 - best effort while interrupted
            pass
