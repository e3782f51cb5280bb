"""What is already at an output path, found without harm (for :mod:`.plan`).

Paths are normalised (absolute; ``.``, ``..`` and links of the folder resolved, and a last
component ``.`` or ``..``), file types are read with ``lstat`` and nothing but a regular
file is ever opened (a FIFO would block the run), and a previous result of hoistsim is
recognised by its content: the exact header line of a CSV, the ``hoistsim_command``
attribute of a NetCDF file, the ``Creator`` metadata of a plot, the ``.hoistsim`` marker of
a folder.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

from ...errors import ParameterError
from .targets import MARKER, Target, creator_of

__all__ = ["check_place", "file_type", "is_ours", "lmode", "nonempty", "normal", "read_marker"]


def nonempty(option: str, path) -> Path:
    if path is None or str(path).strip() == "":
        raise ParameterError(f"`{option}` is empty; give a file name, e.g. {option} result")
    if "\0" in str(path):
        raise ParameterError(f"`{option}` = {str(path)!r} contains a NUL character; give a "
                             "file name without it")
    return Path(path)


def normal(p: Path) -> Path:
    """``p`` absolute, with the ``.``, ``..`` and symbolic links of its folder resolved.

    The last component is kept as named (a symbolic link there is refused, never followed)
    unless it is ``.`` or ``..`` (``Path("..").name == ".."``: staging ``stage/..`` would be
    the real folder), which is resolved with the rest."""
    if p.name in ("", ".", ".."):
        return Path(os.path.realpath(p))
    return Path(os.path.realpath(p.parent)) / p.name


def lmode(t: Target, p: Path) -> int | None:
    """The ``lstat`` mode of ``p`` (None: nothing there); nothing is opened."""
    try:
        return os.lstat(p).st_mode
    except FileNotFoundError:
        return None
    except OSError as err:
        raise ParameterError(
            f"`{t.option}` = {t.given!r} cannot be checked: {err.strerror or err}; choose "
            "another place") from None


def file_type(mode: int) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISDIR, "a folder"), (stat.S_ISLNK, "a symbolic link")):
        if test(mode):
            return name
    return "not a regular file"


def _head(p: Path, size: int) -> bytes | None:
    """The first ``size`` bytes of the regular file ``p`` (None: not a regular file, or
    unreadable); never blocks on a FIFO or follows a symbolic link."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0) | \
        getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(p, flags)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        chunks, left = [], size
        while left > 0:
            b = os.read(fd, min(left, 1 << 16))
            if not b:
                break
            chunks.append(b)
            left -= len(b)
        return b"".join(chunks)
    except OSError:
        return None
    finally:
        os.close(fd)


def check_place(t: Target) -> None:
    """The nearest existing ancestor is a writable folder and the name fits NAME_MAX (an
    existing folder of files is written inside: it must be writable itself)."""
    existing_folder = t.kind == "folder" and t.path.is_dir() and not t.path.is_symlink()
    q = t.path if existing_folder else t.path.parent
    while not os.path.lexists(q):
        q = q.parent
    if not q.is_dir():
        raise ParameterError(
            f"`{t.option}` = {t.given!r} cannot be written: {str(q)!r} is a file, not a "
            "folder; choose another place")
    if not os.access(q, os.W_OK | os.X_OK):
        raise ParameterError(
            f"`{t.option}` = {t.given!r} cannot be written: folder {str(q)!r} is not "
            "writable; choose a writable folder")
    try:
        limit = os.pathconf(q, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    names = [t.path.name, *t.names]
    long = [n for n in names if len(os.fsencode(n)) > limit]
    if long:
        raise ParameterError(
            f"`{t.option}` = {t.given!r}: the name {long[0][:40]!r}… is longer than "
            f"{limit} bytes; choose a shorter name")


def is_ours(p: Path, t: Target, command: str) -> bool:
    """Whether the regular file ``p`` is a previous result of ``command`` at ``t``."""
    try:
        if t.kind == "csv":
            data = _head(p, 1 << 20)
            if data is None or t.header is None:
                return False
            first = data.split(b"\n", 1)[0].decode("utf-8").rstrip("\r")
            return _header_is_ours(first, t.header)
        if t.kind == "nc":
            if _head(p, 8) is None:  # not a regular file: netCDF would block on it
                return False
            import netCDF4

            with netCDF4.Dataset(p) as ds:
                return getattr(ds, "hoistsim_command", None) == command
        if t.kind == "plot":
            data = _head(p, 1 << 20)
            return data is not None and creator_of(command).encode() in data
    except Exception:  # noqa: BLE001 - unreadable: not a result of ours
        return False
    return False


def _header_is_ours(line: str, header) -> bool:
    """Whether ``line`` is a header line the command writes: ``header`` is that line, or
    for an output whose columns depend on the options a predicate of the line, declared by
    the command beside the code that writes it."""
    return header(line) if callable(header) else line == header


def read_marker(folder: Path) -> dict | None:
    """The ``.hoistsim`` marker of ``folder`` (command -> files; None: none, or not a
    regular file, or unreadable: not a folder of ours)."""
    data = _head(folder / MARKER, 1 << 20)
    if data is None:
        return None
    try:
        marker = json.loads(data.decode("utf-8"))
    except ValueError:
        return None
    return marker if isinstance(marker, dict) else None
