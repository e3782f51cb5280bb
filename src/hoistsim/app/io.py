"""Writing results without ever leaving a half-written file.

Every writer renders to a temporary file in the target's folder and renames it
into place (atomic on POSIX), so an interrupted or failed run leaves either the
old file or none.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

__all__ = ["atomic_path", "write_csv", "write_netcdf", "write_table", "write_zarr", "CREATOR"]

#: the ``Creator`` recorded in plots (set by the output transaction: "hoistsim <command>")
CREATOR = {"value": "hoistsim"}


def _temporary_beside(path: Path) -> Path:
    """Create an empty, new file beside ``path`` with the mode a plain ``open`` would give
    it (0666 less the umask; ``tempfile.mkstemp`` would make it 0600)."""
    for _ in range(100):
        tmp = path.with_name(f".hs-{secrets.token_hex(4)}.tmp")  # short: fits any legal name
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"no free temporary name beside {path}")  # pragma: no cover


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary_beside(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_csv(path: str | Path, header: Sequence[str], columns: Sequence[np.ndarray]) -> None:
    """Write columns (1-D arrays of equal length) as CSV with a one-line header, atomically."""
    data = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    with atomic_path(path) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def write_netcdf(dataset, path: str | Path) -> None:
    """Write an ``xarray.Dataset`` to NetCDF-4 atomically."""
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4")


def write_table(path: str | Path, header: Sequence[str], rows) -> None:
    """Write rows of mixed text and numbers as CSV (numbers with 10 digits), atomically."""
    import csv

    def cell(x):
        return f"{x:.10g}" if isinstance(x, float) else str(x)

    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows([[cell(x) for x in r] for r in rows])


def write_zarr(dataset, path: str | Path) -> None:
    """Write an ``xarray.Dataset`` as a Zarr v2 store (readable by every Zarr library): into a
    temporary sibling directory, then renamed into place."""
    import shutil

    from .outputs import MARKER

    path = Path(path)
    tmp = path.with_name(f".hs-{secrets.token_hex(4)}.tmp")
    old = path.with_name(f".hs-{secrets.token_hex(4)}.tmp")
    try:
        dataset.to_zarr(tmp, zarr_format=2, consolidated=True)
        (tmp / MARKER).write_text('{"zarr": []}\n')
        if os.path.lexists(path):
            if not (path / MARKER).exists():  # never remove what hoistsim did not write
                raise FileExistsError(f"{path} exists and is not a store written by hoistsim")
            os.rename(path, old)
        tmp.rename(path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)
