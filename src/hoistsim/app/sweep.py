"""Parameter studies on dask.distributed: every combination of varied case-file keys.

Each case is rebuilt from the case file's dictionary with the varied keys replaced,
validated like any case file, and run through the frequencies, ``simulate``, the
energy and the stability study.  A case that fails — an invalid combination or a solver
error — becomes a row of NaN with its message in ``error``, never a crash.

Finished cases are persisted one by one, atomically, in ``<out>.parts/`` (a small JSON
file each, named by a hash of the case), as they complete: re-running the same command
recomputes nothing that finished, and a killed worker or an interrupted sweep loses no
finished case.  The summary is one ``xarray.Dataset`` whose dimensions are the varied
keys' last names.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .._schema import BOOLEAN, INTEGER_OR_AUTO
from ..analysis.variables import SUMMARY_VARIABLES, attrs
from ..errors import ParameterError
from .casefile import SCHEMA, case_from_dict

__all__ = ["parse_vary", "sweep", "run_case", "locked", "SUMMARY_VARIABLES"]

#: values one ``--vary`` may list (the product is checked by app.budget.check_sweep)
MAX_VALUES = 1_000_000
#: errors that say nothing about the case: never cached, retried by the next run
TRANSIENT = ("KilledWorker", "CancelledError", "MemoryError", "OSError", "TimeoutError",
             "CommClosedError", "FutureCancelledError")



# ----------------------------------------------------------------------------
def parse_vary(spec: str) -> tuple[str, list]:
    """``table.key=START:STOP:NUM`` (evenly spaced, both ends) or ``table.key=a,b,c``."""
    if "=" not in spec:
        raise ParameterError(
            f"`--vary` = {spec!r} must be KEY=START:STOP:NUM or KEY=a,b,c, "
            "e.g. system.T0=1e4:1e5:10"
        )
    key, text = (s.strip() for s in spec.split("=", 1))
    table, _, name = key.partition(".")
    if table not in SCHEMA or name not in SCHEMA[table]:
        known = ", ".join(f"{t}.{k}" for t, keys in SCHEMA.items() for k in keys)
        raise ParameterError(f"`--vary` key {key!r} is not a case-file key; known keys: {known}")
    kind = SCHEMA[table][name].kind
    if ":" in text:
        parts = text.split(":")
        try:
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
        except (ValueError, IndexError):
            raise ParameterError(
                f"`--vary {key}` = {text!r} must be START:STOP:NUM with a whole NUM >= 1"
            ) from None
        if len(parts) != 3 or num < 1 or not (math.isfinite(start) and math.isfinite(stop)):
            raise ParameterError(f"`--vary {key}` = {text!r} must be START:STOP:NUM, NUM >= 1")
        if num > MAX_VALUES:
            raise ParameterError(f"`--vary {key}` asks for {num} values; a sweep takes at most "
                                 f"{MAX_VALUES} values of one key: use a smaller NUM")
        values = list(np.linspace(start, stop, num))
    else:
        values = [_literal(v.strip()) for v in text.split(",") if v.strip()]
        if not values:
            raise ParameterError(f"`--vary {key}` has no values")
    values = _typed(key, kind, values)
    return key, values


def _typed(key: str, kind: str, values: list) -> list:
    def num(v):
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise ParameterError(f"`--vary {key}` takes numbers, got {v!r}") from None
        if not math.isfinite(x):
            raise ParameterError(f"`--vary {key}` takes finite numbers, got {v!r}")
        return x

    if kind == BOOLEAN:
        flags = {"true": True, "false": False, True: True, False: False}
        if any(v not in flags for v in values if isinstance(v, str | bool)) or any(
                not isinstance(v, str | bool) for v in values):
            raise ParameterError(f"`--vary {key}` takes true or false, got {values}")
        return [flags[v] for v in values]
    if kind == INTEGER_OR_AUTO and all(v == "auto" for v in values):
        return values
    if kind in ("integer", INTEGER_OR_AUTO):
        if any(v == "auto" for v in values):
            raise ParameterError(f"`--vary {key}` takes whole numbers or \"auto\" alone, "
                                 f"got {values}")
        values = [num(v) for v in values]
        if any(float(v) != int(float(v)) for v in values):
            raise ParameterError(f"`--vary {key}` takes whole numbers, got {values}")
        values = [int(float(v)) for v in values]
    elif kind == "number":
        if any(isinstance(v, str) for v in values):
            raise ParameterError(f"`--vary {key}` takes numbers, got {values}")
        values = [float(v) for v in values]
    return values


def _unit(key: str) -> str:
    """The SI unit of a case-file key ``table.name`` ("1" when dimensionless or text)."""
    table, _, name = key.partition(".")
    spec = SCHEMA.get(table, {}).get(name)
    return (spec.unit if spec is not None else "") or "1"


def _literal(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def _combinations(grid: Mapping[str, Sequence]):
    keys = list(grid)
    for idx in itertools.product(*(range(len(grid[k])) for k in keys)):
        yield idx, {k: grid[k][i] for k, i in zip(keys, idx, strict=True)}


def _apply(source: dict, overrides: Mapping[str, object]) -> dict:
    data = copy.deepcopy(source)
    for key, value in overrides.items():
        table, _, name = key.partition(".")
        data.setdefault(table, {})[name] = value
    return data


def _key(data: dict, settings: dict) -> str:
    blob = json.dumps({"case": data, "settings": settings}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


# ----------------------------------------------------------------------------
def run_case(data: dict, base: str | None = None, settings: dict | None = None) -> dict:
    """Run one case (a case-file dictionary) and return its summary; never raises.

    Returns a dict with the keys of :data:`SUMMARY_VARIABLES` (NaN where a case failed)
    and ``error`` (empty when the case ran).
    """
    from ..analysis.response import simulate
    from ..analysis.stability import stability
    from ..analysis.summary import peak

    out = {k: math.nan for k in SUMMARY_VARIABLES}
    settings = settings or {}
    try:
        case = case_from_dict(data, base=Path(base) if base else None)
        res = simulate(case, progress=False, **settings)
        Y, tY = peak(res.time, res.mass_displacement)
        above = res.displacement_above_mass
        E = res.energy
        out.update(
            max_mass_displacement=Y, time_of_max=tY,
            length_at_max=float(np.interp(tY, res.time, res.kin.l)),
            max_rope_displacement=float(np.nanmax(np.abs(above))) if np.isfinite(above).any()
            else math.nan,
            max_energy=float(E.energy.max()), n_crossings=float(len(res.crossings)),
        )
        if res.crossings:
            out.update(first_crossing_time=res.crossings[0].time,
                       first_crossing_length=res.crossings[0].length)
        for d in stability(case, progress=False, **settings).directions:
            out[f"stability_fraction_{d.direction}"] = d.fraction_energy_rate_negative
        if case.shaft is not None:
            from ..analysis.clearance import clearance

            used = case.replace(solver=case.solver.replace(**settings))
            out["min_clearance_margin"] = clearance(used, progress=False, first=res).worst.margin
        out["error"] = ""
    except Exception as err:  # the boundary of a sweep: every failure becomes a row
        out = {k: math.nan for k in SUMMARY_VARIABLES}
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

    Returns
    -------
    xarray.Dataset
        Dimensions: the varied keys' last names; variables of :data:`SUMMARY_VARIABLES`
        and ``error``.
    """
    import sys

    names = [k.split(".")[-1] for k in grid]
    if len(set(names)) != len(names):
        raise ParameterError(f"the varied keys {list(grid)} share a last name; vary each once")
    settings = dict(settings or {})
    store = Path(store) if store else None
    if store:
        store.mkdir(parents=True, exist_ok=True)
    jobs, done = {}, {}
    for idx, over in _combinations(grid):
        data = _apply(case_data, over)
        key = _key(data, settings)
        part = store / f"{key}.json" if store else None
        cached = _read_part(part)
        if cached is not None:
            done[idx] = cached
        else:
            jobs[idx] = (data, key, part)
    if jobs:
        from dask.distributed import as_completed

        own = client is None
        if own:
            client, cluster = _start_cluster(workers)
        try:
            base_s = str(base) if base else None
            futures = {client.submit(run_case, data, base_s, settings, pure=False): idx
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
                    summary = {k: math.nan for k in SUMMARY_VARIABLES}
                    summary["error"] = f"{type(err).__name__}: {err}"
                done[idx] = summary
                part = jobs[idx][2]
                if part is not None and not summary["error"].startswith(TRANSIENT):
                    _write_part(part, summary)
                if bar is not None:
                    bar.update()
            if bar is not None:
                bar.close()
        finally:
            if own:
                client.close()
                cluster.close()
    return _dataset(grid, names, done)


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

    def __enter__(self) -> Path:
        import fcntl
        import os
        import sys

        self.created = not self.store.exists()
        self.store.mkdir(exist_ok=True)
        self.fd = os.open(self.store, os.O_RDONLY)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            print(f"hoistsim: waiting for another sweep writing {self.store}", file=sys.stderr)
            fcntl.flock(self.fd, fcntl.LOCK_EX)
        return self.store

    def __exit__(self, *exc) -> None:
        import os

        os.close(self.fd)
        self.fd = None


def _write_part(path: Path, summary: dict) -> None:
    from .io import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(summary))


def _dataset(grid, names, done):
    import xarray as xr

    shape = tuple(len(v) for v in grid.values())
    data = {k: np.full(shape, np.nan) for k in SUMMARY_VARIABLES}
    errors = np.full(shape, "", dtype=object)
    for idx, summary in done.items():
        for k in SUMMARY_VARIABLES:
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


def _start_cluster(workers: int):
    """A local dask cluster of ``workers`` processes and its client."""
    import os

    # the workers inherit it: an interrupted sweep must not print their tracebacks of a
    # scheduler that went away (the sweep says what happened, once)
    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "critical")
    from dask.distributed import Client, LocalCluster

    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        return Client(cluster), cluster
    except BaseException:  # interrupted while starting: close what was started, quietly
        import logging

        for name in ("asyncio", "distributed", "tornado"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        _close_started_clusters()
        raise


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
