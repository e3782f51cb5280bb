"""Reading the small CSV tables a case file may name (t [s], value)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _validate as val
from .errors import EnvironmentFault, ParameterError, fault_text

__all__ = ["read_two_columns"]

_MAX_TABLE = 50 << 20  # 50 MiB: a million rows


def read_two_columns(base: Path | None, name: str, file: str,
                     columns: str = "t [s], value") -> tuple[np.ndarray, np.ndarray]:
    """The two numeric columns of the CSV ``file`` (relative to ``base``); an optional
    text header line and ``#`` comments are skipped.  ``name`` is the case-file key,
    ``columns`` what the two columns are (for the messages)."""
    import stat

    if "\0" in file:
        raise ParameterError(f"`{name}` = {file!r} contains a NUL character; give the path "
                             "of a CSV file")
    try:
        p = ((base or Path(".")) / file).resolve()
    except RuntimeError:  # Python 3.11's resolve() on a loop of symbolic links
        import errno

        raise EnvironmentFault(fault_text(OSError(errno.ELOOP, "A loop of symbolic links"),
                                          f"reading `{name}` = {file!r}")
                               + "; nothing was run: fix the link") from None
    try:
        st = p.stat()
        if not stat.S_ISREG(st.st_mode):
            raise ParameterError(f"`{name}` = {file!r} is not a regular file; give the path of "
                                 "a CSV file")
        if st.st_size > _MAX_TABLE:
            raise ParameterError(f"`{name}` = {file!r} is {st.st_size} bytes; a table may "
                                 f"have at most {_MAX_TABLE} bytes")
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ParameterError(f"`{name}` = {file!r}: no such file ({p})") from None
    except UnicodeDecodeError as err:
        raise ParameterError(f"`{name}` = {file!r} cannot be read: {err}") from None
    except OSError as err:  # the machine's: a permission, a loop of links, an I/O error
        raise EnvironmentFault(fault_text(err, f"reading `{name}` = {file!r}")
                               + "; nothing was run") from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if lines and not _numeric(lines[0]):
        lines = lines[1:]  # a header
    if not lines:
        raise ParameterError(f"`{name}` = {file!r} holds no rows; it needs two columns "
                             f"{columns}")
    rows = []
    for k, ln in enumerate(lines):
        cells = [c.strip() for c in ln.split(",")]
        if len(cells) != 2:
            raise ParameterError(
                f"`{name}` = {file!r} must have exactly two columns ({columns}); row {k + 1} has "
                f"{len(cells)}: {ln[:60]!r}"
            )
        if not _numeric(ln):
            raise ParameterError(f"`{name}` = {file!r}: row {k + 1} is not two numbers: "
                                 f"{ln[:60]!r}")
        rows.append([float(c) for c in cells])
    arr = np.asarray(rows, dtype=float)
    return arr[:, 0], arr[:, 1]


def _numeric(line: str) -> bool:
    try:
        [float(x) for x in line.split(",")]
    except ValueError:
        return False
    return True


#: the most rows whose smoothing is chosen by generalised cross-validation: its search
#: takes about 0.45 ms per row (10 000 rows: 4 s; 100 000: 47 s, with no progress to show)
MAX_GCV_ROWS = 20_000


def smoothing_spline(table: str, t, y, lam):
    """``scipy.interpolate.make_smoothing_spline``; its failures name ``table.smoothing``."""
    from scipy.interpolate import make_smoothing_spline

    if lam is not None:
        val.non_negative(f"{table}.smoothing", lam)
    if lam is None and np.size(t) > MAX_GCV_ROWS:
        raise ParameterError(
            f"`{table}.file` has {np.size(t)} rows: choosing its smoothing by cross-validation "
            f"(no `{table}.smoothing` given) would take about {4.5e-4 * np.size(t):.0f} s; give "
            f"`{table}.smoothing` a number (0 interpolates) or thin the table to at most "
            f"{MAX_GCV_ROWS} rows")
    try:
        spline = make_smoothing_spline(t, y, lam=lam)
        ok = np.all(np.isfinite(spline(t)))
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
        raise ParameterError(f"`{table}.smoothing` = {lam!r}: the smoothing spline of "
                             f"`{table}.file` cannot be built ({err}); use a smaller smoothing "
                             "or 0") from None
    if not ok:
        raise ParameterError(f"`{table}.smoothing` = {lam!r} gives a non-finite spline of "
                             f"`{table}.file`; use a smaller smoothing or 0")
    span = float(np.ptp(y))
    off = float(np.max(np.abs(spline(t) - y)))
    if lam is not None and lam > 0 and off > FLATTENED * span:
        raise ParameterError(
            f"`{table}.smoothing` = {lam:g} flattens `{table}.file`: the spline departs from "
            f"its rows by up to {off:.3g} ({100 * off / span:.3g} % of the table's range, "
            f"{span:.3g}); use a smaller smoothing (0 interpolates)")
    return spline


#: a given smoothing may move the spline off the rows by at most this fraction of their range
FLATTENED = 0.25
