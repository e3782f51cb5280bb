"""The record of what hoistsim wrote: authorship that content cannot forge.

A command replaces or removes an existing path without ``--overwrite`` only when this
ledger proves that hoistsim wrote that exact path with the same command and that it is
unchanged since (docs/reliability.md §1.1).  The ledger lives in the user's state folder
(``$HOISTSIM_STATE_DIR``, else ``$XDG_STATE_HOME/hoistsim``, else
``~/.local/state/hoistsim``): one small JSON record per output, named by a hash of its
absolute path, holding its kind, the command, and its fingerprint:

* a file: its size, modification time [ns], inode, device and SHA-256;
* a store (a folder replaced whole): its inode and device and, for every file in it, its
  size and modification time;
* a staging folder: its inode, device and the process that made it (recorded when it is
  created; a stale one is removed only if its record says so, never because of its name).

Nothing in the content of a file (a header, a ``Creator``, a marker) counts.  A state
folder that cannot be written leaves no records: nothing is then proven, and replacing an
output needs ``--overwrite`` (a warning says so once).  Checks, replacements and records
of one commit are made under an exclusive lock of the ledger, so that two commands writing
the same output at once do not both trust what the other is replacing.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
from collections.abc import Iterator
from pathlib import Path

__all__ = ["STATE_ENV", "state_dir", "locked", "record", "proves", "recorded", "forget",
           "record_staging", "staging_recorded", "fingerprint"]

#: the environment variable that names the state folder (tests and CI set their own)
STATE_ENV = "HOISTSIM_STATE_DIR"
#: a record file is small: anything larger is not one of ours
_MAX_RECORD = 1 << 20


def state_dir(create: bool = True) -> Path | None:
    """The ledger's folder (made if ``create``), or None when there is none to be had."""
    given = os.environ.get(STATE_ENV)
    if given:
        base = Path(given)
    else:
        xdg = os.environ.get("XDG_STATE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".local" / "state") / "hoistsim"
    try:
        if create:
            (base / "outputs").mkdir(parents=True, exist_ok=True)
        return base if (base / "outputs").is_dir() else None
    except (OSError, RuntimeError):
        return None


def _record_path(path: Path, kind: str = "outputs") -> Path | None:
    base = state_dir()
    if base is None:
        return None
    key = hashlib.sha256(os.fsencode(str(path))).hexdigest()[:40]
    return base / kind / f"{key}.json"


@contextlib.contextmanager
def locked() -> Iterator[None]:
    """Hold the ledger's exclusive lock (no-op without a state folder or ``fcntl``)."""
    base = state_dir()
    if base is None:
        yield
        return
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    try:
        fd = os.open(base / "lock", os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o600)
    except OSError:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        with contextlib.suppress(OSError):
            fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def _sha256(path: Path) -> str | None:
    """The SHA-256 of the regular file ``path`` (None: not one, or unreadable); never
    follows a symbolic link nor blocks on a FIFO."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0) | \
        getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        h = hashlib.sha256()
        while True:
            b = os.read(fd, 1 << 20)
            if not b:
                return h.hexdigest()
            h.update(b)
    except OSError:
        return None
    finally:
        os.close(fd)


def fingerprint(path: Path, content: bool = True) -> dict | None:
    """What identifies ``path`` as it is now (None: nothing there, or not a regular file
    or folder).  A file: size, mtime, inode, device and (``content``) its SHA-256; a
    folder: inode, device and each file's relative path, size and mtime."""
    try:
        st = os.lstat(path)
    except OSError:
        return None
    head = {"ino": st.st_ino, "dev": st.st_dev}
    if stat.S_ISREG(st.st_mode):
        out = {"type": "file", "size": st.st_size, "mtime_ns": st.st_mtime_ns, **head}
        if content:
            out["sha256"] = _sha256(path)
        return out
    if stat.S_ISDIR(st.st_mode):
        files = {}
        for root, dirs, names in os.walk(path, followlinks=False):
            for n in names + [d for d in dirs if os.path.islink(os.path.join(root, d))]:
                p = os.path.join(root, n)
                try:
                    s = os.lstat(p)
                except OSError:
                    continue
                files[os.path.relpath(p, path)] = [stat.S_IFMT(s.st_mode), s.st_size,
                                                    s.st_mtime_ns]
        return {"type": "dir", **head, "files": files}
    return None


def _write(rec_path: Path, data: dict) -> None:
    tmp = rec_path.with_name(f".{rec_path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(data), encoding="utf-8")
        os.replace(tmp, rec_path)
    except OSError:
        with contextlib.suppress(OSError):
            tmp.unlink()


def _read(rec_path: Path | None) -> dict | None:
    if rec_path is None:
        return None
    try:
        if os.lstat(rec_path).st_size > _MAX_RECORD:
            return None
        data = json.loads(rec_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def record(path: Path, command: str) -> None:
    """Record that ``command`` has just written ``path`` (a file, or a store folder)."""
    rec = _record_path(path)
    fp = fingerprint(path)
    if rec is None or fp is None:
        return
    _write(rec, {"path": str(path), "command": command, **fp})


def recorded(path: Path) -> dict | None:
    """The record of ``path`` whatever its state now (None: hoistsim has none)."""
    data = _read(_record_path(path))
    return data if data is not None and data.get("path") == str(path) else None


def proves(path: Path, command: str) -> bool:
    """Whether the ledger proves that ``command`` wrote ``path`` and that it is unchanged."""
    data = recorded(path)
    if data is None or data.get("command") != command:
        return False
    now = fingerprint(path, content=False)
    if now is None or now.get("type") != data.get("type"):
        return False
    if now["type"] == "file":
        same = all(now[k] == data.get(k) for k in ("size", "mtime_ns", "ino", "dev"))
        return same and data.get("sha256") is not None and _sha256(path) == data["sha256"]
    return (now["ino"], now["dev"]) == (data.get("ino"), data.get("dev")) and \
        now["files"] == data.get("files")


def forget(path: Path, kind: str = "outputs") -> None:
    """Drop the record of ``path`` (it was removed, or it is no longer ours)."""
    rec = _record_path(path, kind)
    if rec is not None:
        with contextlib.suppress(OSError):
            rec.unlink()


def record_staging(path: Path) -> None:
    """Record the staging folder ``path`` just made by this process."""
    base = state_dir()
    if base is None:
        return
    with contextlib.suppress(OSError):
        (base / "staging").mkdir(exist_ok=True)
    rec = _record_path(path, "staging")
    fp = fingerprint(path, content=False)
    if rec is not None and fp is not None and rec.parent.is_dir():
        _write(rec, {"path": str(path), "pid": os.getpid(), "ino": fp["ino"],
                     "dev": fp["dev"]})


def staging_recorded(path: Path) -> int | None:
    """The process that made the staging folder ``path``, if the ledger recorded it then
    and it is still that folder (its inode and device); else None."""
    data = _read(_record_path(path, "staging"))
    if data is None or data.get("path") != str(path):
        return None
    fp = fingerprint(path, content=False)
    if fp is None or fp["type"] != "dir" or (fp["ino"], fp["dev"]) != (data.get("ino"),
                                                                      data.get("dev")):
        return None
    pid = data.get("pid")
    return pid if isinstance(pid, int) else None
