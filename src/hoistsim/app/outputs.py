"""Output transactions: a command's outputs appear together, complete, or not at all.

A command declares every path it will write (option, path, kind) *before* it computes::

    with Outputs("simulate", inputs=case_paths) as plan:
        plan.file("--out", out, "nc")
        plan.folder("--plot", plot_dir, ["fig5.png", "fig6.png"])
        plan.ready()                      # every check; staging folders created
        ...compute...
        write_netcdf(ds, plan["--out"])   # into the staging folder
    # leaving the block commits by renames (signals held off); an exception removes it all

``ready`` refuses (exit 2, naming the option and the fix) a suffix that is not the
option's format, an unwritable or too long path, two outputs on one path, an output on
an input, and an existing target that is not a previous result of the same command
(unless ``--overwrite``).  Previous results are recognised by their content: a NetCDF
attribute ``hoistsim_command``, the exact header of a CSV, the ``Creator`` metadata of a
plot, a ``.hoistsim`` marker file in a folder (listing the files hoistsim wrote there).
Staging folders are ``.hs-<pid>-<hex>.tmp`` beside the targets; a later run removes the
stale ones of dead processes (only if they carry the staging marker).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import shutil
import signal
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ParameterError

__all__ = ["Outputs", "PLOT_SUFFIXES", "SUFFIXES", "MARKER", "overwrite_allowed"]

#: plot formats (matplotlib writes them and records ``Creator`` metadata in each); a static
#: tuple so that the CLI checks suffixes without importing matplotlib
PLOT_SUFFIXES = (".png", ".svg", ".pdf", ".eps", ".ps")
#: kind -> the suffixes it may have
SUFFIXES = {"csv": (".csv",), "nc": (".nc",), "zarr": (".zarr",), "plot": PLOT_SUFFIXES}
MARKER = ".hoistsim"
_STAGING_MARK = ".hoistsim-staging"
_STAGING_RE = re.compile(r"^\.hs-(\d+)-[0-9a-f]{4}\.tmp$")
_HELD = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

#: the state of the last transaction ("committed"), for the interrupt message, and an
#: interrupt that Python swallowed ("pending", raised again at the commit)
STATE = {"committed": False, "pending": None}
#: set by the ``--overwrite`` option of a command
_OVERWRITE = {"on": False}


def overwrite_allowed(on: bool) -> None:
    _OVERWRITE["on"] = bool(on)


@dataclass
class _Target:
    option: str
    path: Path
    kind: str  # csv | nc | plot | zarr | folder
    header: str | None = None  # csv: the header line that marks our own result
    names: list[str] = field(default_factory=list)  # folder: the files written into it
    replace_ok: bool = False


def _creator(command: str) -> str:
    return f"hoistsim {command}"


class Outputs:
    """The outputs of one command run (see the module docstring)."""

    def __init__(self, command: str, inputs=()) -> None:
        self.command = command
        self.inputs = [Path(p) for p in inputs if p]
        self.targets: dict[str, _Target] = {}
        self._staging: dict[Path, Path] = {}
        self._made_parents: list[Path] = []

    # -------------------------------------------------------------- declaring
    def file(self, option: str, path, kind: str, header: str | None = None) -> None:
        p = _nonempty(option, path)
        allowed = SUFFIXES[kind]
        if p.suffix.lower() not in allowed:
            raise ParameterError(
                f"`{option}` = {str(path)!r} must end in {' or '.join(allowed)} "
                f"(the format follows the extension); got {p.suffix or 'no suffix'!r}")
        self.targets[option] = _Target(option, p, kind, header=header)

    def folder(self, option: str, path, names=(), kind: str = "folder") -> None:
        p = _nonempty(option, path)
        if kind == "zarr" and p.suffix != ".zarr":
            raise ParameterError(f"`{option}` = {str(path)!r} must end in .zarr")
        self.targets[option] = _Target(option, p, kind, names=list(names))

    def add_inputs(self, *paths) -> None:
        self.inputs += [Path(p) for p in paths if p]

    # -------------------------------------------------------------- checking
    def ready(self) -> None:
        """Every check, then the staging folders (so that an unwritable place fails now)."""
        self._check_collisions()
        for t in self.targets.values():
            _check_place(t)
            self._check_existing(t)
        for t in self.targets.values():
            self._stage_dir(t)

    def _check_collisions(self) -> None:
        seen: dict[str, str] = {}
        for t in self.targets.values():
            files = [t.path] if t.kind not in ("folder", "zarr") else \
                [t.path] + [t.path / n for n in t.names]
            for f in files:
                k = os.path.realpath(f)
                if k in seen and seen[k] != t.option:
                    raise ParameterError(
                        f"`{t.option}` and `{seen[k]}` both write {str(f)!r}; give each output "
                        "its own name")
                seen[k] = t.option
        for inp in self.inputs:
            k = os.path.realpath(inp)
            if k in seen:
                raise ParameterError(
                    f"`{seen[k]}` = {str(inp)!r} is an input of this run; writing it would "
                    "destroy it: choose a new name")

    def _check_existing(self, t: _Target) -> None:
        p = t.path
        if not os.path.lexists(p):
            return
        folderish = t.kind in ("folder", "zarr")
        if folderish != p.is_dir() or p.is_symlink():
            what = "a folder" if p.is_dir() else "not a folder"
            raise ParameterError(
                f"`{t.option}` = {str(p)!r} exists and is {what}; choose a new name")
        if folderish:
            ours = _marker_files(p, self.command)
            if t.kind == "zarr":
                t.replace_ok = ours is not None
                clash = [] if ours is not None else [p.name]
            else:
                names = t.names or [n for n in os.listdir(p) if n != MARKER]
                clash = [n for n in names if os.path.lexists(p / n)
                         and (ours is None or n not in ours)]
            if clash and not _OVERWRITE["on"]:
                raise ParameterError(
                    f"`{t.option}` = {str(p)!r} already holds {', '.join(clash[:4])}, not "
                    f"written by `hoistsim {self.command}`; use --overwrite to replace "
                    "them, or a new name")
            t.replace_ok = True
            return
        if not (_OVERWRITE["on"] or _is_ours(p, t, self.command)):
            raise ParameterError(
                f"`{t.option}` = {str(p)!r} exists and is not a result of `hoistsim "
                f"{self.command}`; use --overwrite to replace it, or a new name")

    def _stage_dir(self, t: _Target) -> Path:
        parent = t.path.parent
        key = Path(os.path.realpath(parent))
        if key in self._staging:
            return self._staging[key]
        _remove_stale(parent)
        missing = []
        q = parent
        while not q.exists():
            missing.append(q)
            q = q.parent
        try:
            for m in reversed(missing):
                m.mkdir()
                self._made_parents.append(m)
            tmp = parent / f".hs-{os.getpid()}-{secrets.token_hex(2)}.tmp"
            tmp.mkdir()
        except OSError as err:
            raise ParameterError(
                f"`{t.option}` = {str(t.path)!r} cannot be written: {err.strerror or err}; "
                "choose a writable folder") from None
        (tmp / _STAGING_MARK).write_text(f"{os.getpid()}\n")
        self._staging[key] = tmp
        return tmp

    # -------------------------------------------------------------- writing
    def __getitem__(self, option: str) -> Path:
        """Where the command writes ``option`` (inside the staging folder)."""
        t = self.targets[option]
        staged = self._staging[Path(os.path.realpath(t.path.parent))] / t.path.name
        if t.kind in ("folder",) and not staged.exists():
            staged.mkdir()
        return staged

    def __contains__(self, option: str) -> bool:
        return option in self.targets

    def __enter__(self) -> Outputs:
        STATE["committed"] = False
        from . import io

        io.CREATOR["value"] = _creator(self.command)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        ok = exc_type is None
        try:
            if ok and self._staging:
                self._commit()
        except BaseException:  # the commit failed, or raised an interrupt that was pending
            ok = False
            raise
        finally:
            self._cleanup(ok=ok)

    def _commit(self) -> None:
        for t in self.targets.values():
            staged = self[t.option] if t.kind != "zarr" else \
                self._staging[Path(os.path.realpath(t.path.parent))] / t.path.name
            if not os.path.lexists(staged):
                raise FileNotFoundError(f"{t.option}: {staged} was not written")  # a bug
            _mark(staged, t, self.command)
        old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
        try:
            if STATE["pending"] is not None:  # an interrupt that Python swallowed
                raise STATE["pending"]
            for t in self.targets.values():
                self._commit_one(t)
            STATE["committed"] = True
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def _commit_one(self, t: _Target) -> None:
        stage = self._staging[Path(os.path.realpath(t.path.parent))]
        staged = stage / t.path.name
        if t.kind == "folder" and t.path.is_dir():
            for name in os.listdir(staged):
                if name != MARKER:
                    os.replace(staged / name, t.path / name)
            _merge_marker(t.path, staged)
            return
        if t.kind in ("folder", "zarr") and t.path.is_dir():
            os.rename(t.path, stage / ".old")
        os.replace(staged, t.path)

    def _cleanup(self, ok: bool) -> None:
        for tmp in self._staging.values():
            shutil.rmtree(tmp, ignore_errors=True)
        self._staging.clear()
        if not ok:
            for m in reversed(self._made_parents):
                with contextlib.suppress(OSError):
                    m.rmdir()


# ----------------------------------------------------------------------------
def _nonempty(option: str, path) -> Path:
    if path is None or str(path).strip() == "":
        raise ParameterError(f"`{option}` is empty; give a file name, e.g. {option} result")
    return Path(path)


def _check_place(t: _Target) -> None:
    """The nearest existing ancestor is a writable folder and the name fits NAME_MAX."""
    q = t.path.parent
    while not os.path.lexists(q):
        q = q.parent
    if not q.is_dir():
        raise ParameterError(
            f"`{t.option}` = {str(t.path)!r} cannot be written: {str(q)!r} is a file, not a "
            "folder; choose another place")
    if not os.access(q, os.W_OK | os.X_OK):
        raise ParameterError(
            f"`{t.option}` = {str(t.path)!r} cannot be written: folder {str(q)!r} is not "
            "writable; choose a writable folder")
    try:
        limit = os.pathconf(q, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    names = [t.path.name, *t.names]
    long = [n for n in names if len(os.fsencode(n)) > limit]
    if long:
        raise ParameterError(
            f"`{t.option}` = {str(t.path)!r}: the name {long[0][:40]!r}… is longer than "
            f"{limit} bytes; choose a shorter name")


def _is_ours(p: Path, t: _Target, command: str) -> bool:
    try:
        if t.kind == "csv":
            with open(p, encoding="utf-8", errors="replace") as fh:
                first = fh.readline().rstrip("\r\n")
            return t.header is not None and first.startswith(t.header)
        if t.kind == "nc":
            import netCDF4

            with netCDF4.Dataset(p) as ds:
                return getattr(ds, "hoistsim_command", None) == command
        if t.kind == "plot":
            with open(p, "rb") as fh:
                return _creator(command).encode() in fh.read(1 << 20)
    except Exception:  # noqa: BLE001 - unreadable: not a result of ours
        return False
    return False


def _marker_files(folder: Path, command: str) -> list[str] | None:
    """The files hoistsim ``command`` wrote in ``folder`` (None: not one of ours)."""
    try:
        data = json.loads((folder / MARKER).read_text())
    except (OSError, ValueError):
        return None
    files = data.get(command) if isinstance(data, dict) else None
    return list(files) if isinstance(files, list) else None


def _mark(staged: Path, t: _Target, command: str) -> None:
    if t.kind == "nc":
        import netCDF4

        with netCDF4.Dataset(staged, "a") as ds:
            ds.setncattr("hoistsim_command", command)
    elif t.kind in ("folder", "zarr"):
        names = sorted(n for n in os.listdir(staged) if n != MARKER)
        (staged / MARKER).write_text(json.dumps({command: names}) + "\n")


def _merge_marker(folder: Path, staged: Path) -> None:
    try:
        old = json.loads((folder / MARKER).read_text()) if (folder / MARKER).exists() else {}
    except (OSError, ValueError):
        old = {}
    new = json.loads((staged / MARKER).read_text()) if (staged / MARKER).exists() else {}
    for k, v in new.items():
        old[k] = sorted(set(old.get(k, [])) | set(v)) if isinstance(old, dict) else v
    (folder / MARKER).write_text(json.dumps(old) + "\n")


def _remove_stale(parent: Path) -> None:
    """Remove staging folders of processes that no longer run (SIGKILL, power cut)."""
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return
    for e in entries:
        m = _STAGING_RE.match(e.name)
        if not m or not e.is_dir(follow_symlinks=False):
            continue
        pid = int(m.group(1))
        if pid == os.getpid() or _alive(pid):
            continue
        if os.path.exists(os.path.join(e.path, _STAGING_MARK)):
            shutil.rmtree(e.path, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
