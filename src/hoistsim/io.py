"""Writing results without ever leaving a half-written file.

Every writer renders to a temporary file in the target's folder and renames it
into place (atomic on POSIX), so an interrupted or failed run leaves either the
old file or none.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

__all__ = ["atomic_path", "write_csv", "write_netcdf", "write_table"]


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it to ``path`` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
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
