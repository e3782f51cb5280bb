"""What is already at an output path, found without harm (for :mod:`.plan`).

Paths are normalised (absolute; ``.``, ``..`` and links of the folder resolved, and a last
component ``.`` or ``..``), file types are read with ``lstat`` and nothing but a regular
file is ever opened (a FIFO would block the run).  Whether a path is a previous result of
hoistsim is never read from its content: the ledger proves it (:mod:`.ledger`).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ...errors import ParameterError
from .targets import Target

__all__ = ["check_place", "file_type", "lmode", "nonempty", "normal"]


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
