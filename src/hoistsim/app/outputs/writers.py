"""Writing results without ever leaving a half-written file.

Every writer renders to a temporary file in the target's folder and renames it
into place (atomic on POSIX), so an interrupted or failed run leaves either the
old file or none.  A command writes into the staging folder of its transaction
(:mod:`.plan`); the writers know nothing of it.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from .targets import MARKER

__all__ = ["atomic_path", "write_csv", "write_netcdf", "write_table", "write_zarr"]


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
    """Write an ``xarray.Dataset`` (or a :class:`~hoistsim.analysis.variables.DatasetSpec`)
    to NetCDF-4 atomically.

    A spec of plain numbers and text is written with netCDF4 directly, as xarray would
    write its dataset (the same variables, dimensions, fill values and attributes:
    tests/test_cli.py), so that a CLI command that only writes its result imports neither
    xarray nor the dask that xarray imports with it (0.7 s of a 2 s command)."""
    with atomic_path(path) as tmp:
        try:
            if hasattr(dataset, "to_netcdf"):
                dataset.to_netcdf(tmp, engine="netcdf4")
            elif _plain(dataset):
                _write_plain(dataset, tmp)
            else:
                dataset.to_xarray().to_netcdf(tmp, engine="netcdf4")
        except RuntimeError as err:  # the NetCDF library's words for the machine's refusal
            raise _netcdf_fault(err, Path(path), dataset) from None


def _netcdf_fault(err: RuntimeError, path: Path, dataset) -> OSError:
    """The OSError a NetCDF library error stands for: a full disk (what HDF5 says as "HDF
    error") when the folder has less room than the data, an I/O error otherwise."""
    import errno

    try:
        st = os.statvfs(path.parent)
        room = st.f_bavail * st.f_frsize
    except OSError:
        room = None
    variables = getattr(dataset, "data_vars", None) or getattr(dataset, "data", {})
    need = 0
    for v in variables.values():
        array = v[1] if isinstance(v, tuple) else v
        need += int(getattr(array, "nbytes", 0))
    if room is not None and room < need + (1 << 20):
        return OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
    return OSError(errno.EIO, f"the NetCDF library could not write it ({err})", str(path))


def _plain(spec) -> bool:
    """Whether every variable of ``spec`` is floats, integers or text, and every attribute
    a string, a number or a list of strings (what xarray writes without encoding)."""
    def ok_attr(v) -> bool:
        if isinstance(v, bool | np.bool_):
            return False  # xarray refuses it: let it say so
        if isinstance(v, str | int | float | np.integer | np.floating):
            return True
        return isinstance(v, list | tuple) and all(isinstance(x, str) for x in v)

    variables = {**spec.data, **spec.coords}
    return (all(a.dtype.kind in "fiU" for _, a, _ in variables.values())
            and all(ok_attr(v) for _, _, at in variables.values() for v in at.values())
            and all(ok_attr(v) for v in spec.attrs.values()))


def _set_attribute(obj, key: str, value) -> None:
    """As xarray's netCDF4 backend: a list of strings as NC_STRING, anything else as is."""
    if isinstance(value, list | tuple):
        obj.setncattr_string(key, list(value))
    else:
        obj.setncattr(key, value)


def _write_plain(spec, path: Path) -> None:
    """``spec`` to NetCDF-4 as ``xarray.Dataset.to_netcdf`` lays it out: data variables then
    coordinates, dimensions in their order of first use, floats with ``_FillValue`` NaN."""
    import netCDF4

    variables = {**spec.data, **spec.coords}
    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        for dims, array, _ in variables.values():
            for d, size in zip(dims, array.shape, strict=True):
                if d not in nc.dimensions:
                    nc.createDimension(d, size)
        for name, (dims, array, attrs) in variables.items():
            kind = array.dtype.kind
            dtype = str if kind == "U" else array.dtype
            fill = np.nan if kind == "f" else None
            var = nc.createVariable(name, dtype, tuple(dims), fill_value=fill)
            for key, value in attrs.items():
                _set_attribute(var, key, value)
            if array.size:
                var[...] = array.astype(object) if kind == "U" else array
        for key, value in spec.attrs.items():
            _set_attribute(nc, key, value)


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

    path = Path(path)
    tmp = path.with_name(f".hs-{secrets.token_hex(4)}.tmp")
    old = path.with_name(f".hs-{secrets.token_hex(4)}.tmp")
    try:
        dataset.to_zarr(tmp, zarr_format=2, consolidated=True)
        (tmp / MARKER).write_text('{"zarr": []}\n')
        if os.path.lexists(path):
            from .ledger import recorded

            if recorded(Path(os.path.realpath(path))) is None:  # never remove what
                raise FileExistsError(f"{path} exists and is not a store written by "
                                      "hoistsim")  # hoistsim has no record of writing
            os.rename(path, old)
        tmp.rename(path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)
