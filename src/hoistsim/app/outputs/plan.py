"""The output transaction: a command's outputs appear together, complete, or not at all.

A command declares every path it will write (option, path, kind) *before* it computes::

    with Outputs("simulate", inputs=case_paths) as plan:
        plan.file("--out", out, "nc")
        plan.folder("--plot", plot_dir, ["fig5.png", "fig6.png"])
        plan.ready()                      # every check; staging folders created
        ...compute...
        write_netcdf(ds, plan["--out"])   # into the staging folder
    # leaving the block commits by renames (signals held off); an exception removes it all

Every path is normalised first (absolute; ``.``, ``..`` and symbolic links resolved), so
that a staging folder is never the target nor inside it.  ``ready`` refuses (exit 2,
naming the option and the fix) what docs/reliability.md §1 lists: a wrong suffix, an
unwritable or too long path, two outputs on one path, an output on an input, a non-regular
file, a store over a folder hoistsim did not create (even with ``--overwrite``), and an
existing target that is not a previous result of the same command (unless ``--overwrite``;
:mod:`.existing` recognises them).  A folder output replaces only the files it writes.
Staging folders are ``.hs-<pid>-<hex>.tmp`` beside the targets; a later run removes the
stale ones of dead processes (only if they carry the staging marker).
The ``--overwrite`` policy, the pending interrupt and the committed flag are those of the
running command (:class:`~hoistsim.app.context.CommandContext`); used from Python without
a command, a transaction makes a context of its own that installs no signal handler.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import shutil
import signal
import stat
from pathlib import Path

from ...errors import EnvironmentFault, HoistsimError, ParameterError, fault_text
from ..context import HELD, CommandContext, current
from . import ledger
from .existing import check_place, file_type, lmode, nonempty, normal
from .targets import MARKER, SUFFIXES, Target, creator_of

__all__ = ["Outputs"]

#: the names staging folders are given (a candidate for the clean-up only: a stale one is
#: removed only when the ledger recorded it, :func:`_remove_stale`)
_STAGING_RE = re.compile(r"^\.hs-(\d+)-[0-9a-f]{4}\.tmp$")


class Outputs:
    """The outputs of one command run (see the module docstring)."""

    def __init__(self, command: str, inputs=()) -> None:
        self.command = command
        self.inputs = [Path(p) for p in inputs if p]
        self.targets: dict[str, Target] = {}
        self._staging: dict[Path, Path] = {}
        self._made_parents: list[Path] = []
        self._state: CommandContext | None = None  # the running command's (from __enter__)
        self._own: CommandContext | None = None  # a context of its own (no command runs)

    # -------------------------------------------------------------- declaring
    def file(self, option: str, path, kind: str, header=None) -> None:
        """A file output; ``header`` (csv): the first line of the file the command writes,
        or, where its columns depend on the options, a predicate of the line."""
        p = normal(nonempty(option, path))
        allowed = SUFFIXES[kind]
        if p.suffix.lower() not in allowed:
            raise ParameterError(
                f"`{option}` = {str(path)!r} must end in {' or '.join(allowed)} "
                f"(the format follows the extension); got {p.suffix or 'no suffix'!r}")
        self.targets[option] = Target(option, p, kind, header=header, given=str(path))

    def folder(self, option: str, path, names=(), kind: str = "folder") -> None:
        p = normal(nonempty(option, path))
        if kind == "zarr" and p.suffix != ".zarr":
            raise ParameterError(f"`{option}` = {str(path)!r} must end in .zarr")
        files = {x for k, xs in SUFFIXES.items() if k != "zarr" for x in xs} | {".html", ".json"}
        if kind == "folder" and p.suffix.lower() in files:
            raise ParameterError(
                f"`{option}` = {str(path)!r} names a folder (the command writes "
                f"{', '.join(names) if 0 < len(names) <= 3 else 'its files'} into it), but its "
                f"{p.suffix!r} ending is that of a file (the format follows the name); give a "
                "folder name without it")
        self.targets[option] = Target(option, p, kind, names=list(names), given=str(path))

    def add_inputs(self, *paths) -> None:
        self.inputs += [Path(p) for p in paths if p]

    # -------------------------------------------------------------- checking
    def ready(self) -> None:
        """Every check, then the staging folders (so that an unwritable place fails now)."""
        self._check_collisions()
        for t in self.targets.values():
            check_place(t)
            self._check_existing(t)
        for t in self.targets.values():
            self._stage_dir(t)

    def _check_collisions(self) -> None:
        seen: dict[str, str] = {}
        for t in self.targets.values():
            files = [(t.path, t.shown())]
            if t.kind in ("folder", "zarr"):
                files += [(t.path / n, t.shown(n)) for n in t.names]
            for f, shown in files:
                k = os.path.realpath(f)
                if k in seen and seen[k] != t.option:
                    raise ParameterError(
                        f"`{t.option}` and `{seen[k]}` both write {shown!r}; give each output "
                        "its own name")
                seen[k] = t.option
        for inp in self.inputs:
            k = os.path.realpath(inp)
            if k in seen:
                raise ParameterError(
                    f"`{seen[k]}` = {str(inp)!r} is an input of this run; writing it would "
                    "destroy it: choose a new name")
        for t in self.targets.values():  # a store is replaced whole: no input may be in it
            if t.kind != "zarr":
                continue
            inside = os.path.realpath(t.path) + os.sep
            for inp in self.inputs:
                if os.path.realpath(inp).startswith(inside):
                    raise ParameterError(
                        f"`{t.option}` = {t.given!r} holds {str(inp)!r}, an input of this "
                        "run; replacing the store would destroy it: choose a new name")

    def _check_existing(self, t: Target) -> None:
        """An existing target is checked by ``lstat`` before anything opens it."""
        p = t.path
        mode = lmode(t, p)
        if mode is None:
            return
        folderish = t.kind in ("folder", "zarr")
        if stat.S_ISLNK(mode) or folderish != stat.S_ISDIR(mode):
            what = ("a symbolic link" if stat.S_ISLNK(mode) else
                    "a folder" if stat.S_ISDIR(mode) else "not a folder")
            raise ParameterError(
                f"`{t.option}` = {t.given!r} exists and is {what}; choose a new name")
        if folderish:
            self._check_existing_folder(t)
            return
        if not stat.S_ISREG(mode):
            raise ParameterError(
                f"`{t.option}` = {t.given!r} exists and is not a regular file "
                f"({file_type(mode)}); hoistsim writes only regular files: choose a new name")
        if not (self._overwrite() or ledger.proves(p, self.command)):
            raise ParameterError(_not_ours(t, self.command))

    def _check_existing_folder(self, t: Target) -> None:
        """An existing folder: a store (replaced whole) only if the ledger recorded it at
        this path (or it is empty); a folder of files keeps everything but the files it
        names, each replaced only if the ledger proves this command wrote it unchanged (or
        with --overwrite) and a regular file."""
        p = t.path
        try:
            entries = sorted(os.listdir(p))
        except OSError as err:
            raise ParameterError(
                f"`{t.option}` = {t.given!r} cannot be read: {err.strerror or err}; choose "
                "a new name") from None
        if t.kind == "zarr":
            made = ledger.recorded(p)
            fp = ledger.fingerprint(p, content=False)
            ours = made is not None and fp is not None and (made.get("ino"), made.get(
                "dev")) == (fp["ino"], fp["dev"])
            if entries and not ours:  # replacing it would delete what is in it
                shown = ", ".join(entries[:3]) + (", …" if len(entries) > 3 else "")
                new = os.path.join(os.path.dirname(t.given), "new-" + p.name)
                raise ParameterError(
                    f"`{t.option}` = {t.given!r} is the existing folder {str(p)!r} (holding "
                    f"{shown}), which hoistsim did not create; it is not replaced, even "
                    f"with --overwrite: give a new name, e.g. {t.option} {new}")
            if entries and not ledger.proves(p, self.command) and not self._overwrite():
                raise ParameterError(
                    f"`{t.option}` = {t.given!r} already holds a store that `hoistsim "
                    f"{self.command}` cannot prove it wrote unchanged; use --overwrite to "
                    "replace it, or a new name")
            t.replace_ok = True
            return
        names = t.names or [n for n in entries if n != MARKER]
        for n in names:
            mode = lmode(t, p / n)
            if mode is not None and not stat.S_ISREG(mode):
                raise ParameterError(
                    f"`{t.option}` = {t.given!r}: {n} exists and is not a regular file "
                    f"({file_type(mode)}); hoistsim replaces only regular files: choose a new "
                    "name")
        clash = [n for n in names if os.path.lexists(p / n)
                 and not ledger.proves(p / n, self.command)]
        if clash and not self._overwrite():
            raise ParameterError(
                f"`{t.option}` = {t.given!r} already holds {', '.join(clash[:4])}, which "
                f"`hoistsim {self.command}` cannot prove it wrote (and left unchanged); use "
                "--overwrite to replace them, or a new name")
        t.replace_ok = True

    def _stage_dir(self, t: Target) -> Path:
        """The staging folder of ``t``: beside it, or for an existing folder of files inside
        it (its files are replaced one by one: the same device, and the parent of `.` need
        not be writable)."""
        parent = t.path if t.kind == "folder" and t.path.is_dir() else t.path.parent
        key = Path(os.path.realpath(parent))
        t.home = key
        if key in self._staging:
            return self._staging[key]
        _remove_stale(parent)
        missing = []
        q = parent
        while not q.exists():
            missing.append(q)
            q = q.parent
        # a signal between a mkdir and its record would leave the folder behind: held off
        old = signal.pthread_sigmask(signal.SIG_BLOCK, HELD)
        try:
            for m in reversed(missing):
                m.mkdir()
                self._made_parents.append(m)
            tmp = parent / f".hs-{os.getpid()}-{secrets.token_hex(2)}.tmp"
            tmp.mkdir()
            self._staging[key] = tmp
            ledger.record_staging(tmp)  # what lets a later run remove it if we die
        except OSError as err:
            raise ParameterError(
                f"`{t.option}` = {t.given!r} cannot be written: {err.strerror or err}; "
                "choose a writable folder") from None
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        return tmp

    # -------------------------------------------------------------- writing
    def __getitem__(self, option: str) -> Path:
        """Where the command writes ``option`` (inside the staging folder)."""
        t = self.targets[option]
        staged = self._staging[t.home] / t.path.name
        if t.kind in ("folder",) and not staged.exists():
            staged.mkdir()
        return staged

    def __contains__(self, option: str) -> bool:
        return option in self.targets

    def _overwrite(self) -> bool:
        """Whether the command runs with ``--overwrite``."""
        state = self._state or current()
        return state is not None and state.overwrite

    def __enter__(self) -> Outputs:
        state = current()
        if state is None:  # used from Python: a context of its own, which installs nothing
            self._own = state = CommandContext(signals=False).__enter__()
        self._state = state
        state.committed = False
        state.creator = creator_of(self.command)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        ok = exc_type is None
        try:
            if ok and self._staging:
                self._commit()
            elif isinstance(exc, OSError) and not isinstance(exc, HoistsimError):
                raise EnvironmentFault(self._fault(exc)) from exc  # the machine's, named
        except OSError as err:
            ok = False
            if isinstance(err, HoistsimError):
                raise
            raise EnvironmentFault(self._fault(err)) from err
        except BaseException:  # the commit failed, or raised an interrupt that was pending
            ok = False
            raise
        finally:
            try:
                self._cleanup(ok=ok)
            finally:
                own, self._own, self._state = self._own, None, None
                if own is not None:
                    own.__exit__(exc_type, exc, tb)

    def _fault(self, err: OSError) -> str:
        """The machine's refusal while writing, naming the output it hit (the staging
        path of ``err`` is shown as the target the user gave) and what is left."""
        name = str(err.filename) if err.filename else ""
        where = None
        for t in self.targets.values():
            stage = self._staging.get(t.home)
            staged = str((stage or Path("/nonexistent")) / t.path.name)
            if name and (name == staged or name.startswith(staged + os.sep)
                         or name == str(t.path) or name.startswith(str(t.path) + os.sep)):
                where = t.given
        if where is None and name:  # a writer's temporary in a staging folder: its target
            homes = [t for t in self.targets.values() if self._staging.get(t.home) is not None
                     and os.path.dirname(name) == str(self._staging[t.home])]
            if homes:
                where = ", ".join(t.given for t in homes)
        if where is None:
            where = name or ", ".join(t.given for t in self.targets.values())
        state = self._state or current()
        done = ("the outputs were complete and are kept" if state is not None and
                state.committed else "nothing was written")
        return fault_text(err, f"writing {where}") + f"; {done}"

    def _commit(self) -> None:
        for t in self.targets.values():
            staged = self[t.option] if t.kind != "zarr" else \
                self._staging[t.home] / t.path.name
            if not os.path.lexists(staged):
                raise FileNotFoundError(f"{t.option}: {staged} was not written")  # a bug
            _mark(staged, t, self.command)
        old = signal.pthread_sigmask(signal.SIG_BLOCK, HELD)
        try:
            self._state.raise_pending()  # an interrupt that Python swallowed
            with ledger.locked():  # no other command replaces these paths meanwhile
                for t in self.targets.values():
                    self._check_again(t)
                for t in self.targets.values():
                    self._commit_one(t)
                self._state.committed = True
                for t in self.targets.values():
                    self._record(t)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def _check_again(self, t: Target) -> None:
        """Under the ledger's lock, just before the renames: what appeared or changed at a
        target since :meth:`ready` (another program, another command) is not replaced
        unless the ledger proves it ours or ``--overwrite`` was given."""
        if self._overwrite():
            return
        if t.kind == "folder":
            staged = self._staging[t.home] / t.path.name
            files = ([t.path / n for n in os.listdir(staged) if n != MARKER]
                     if t.path.is_dir() else [])
        else:
            files = [t.path]
        for f in files:
            if t.kind == "zarr" and f.is_dir() and not f.is_symlink() and not os.listdir(f):
                continue  # an empty folder: nothing in it to lose
            if os.path.lexists(f) and not ledger.proves(f, self.command):
                raise ParameterError(
                    f"`{t.option}` = {t.given!r}: {str(f)!r} was created or changed by "
                    "another program while this command ran; it is kept, and nothing was "
                    "written: run again, with --overwrite to replace it, or give a new name")

    def _record(self, t: Target) -> None:
        """The ledger's record of what this commit wrote at ``t``."""
        if t.kind == "folder":  # each file it wrote (into a new folder: all of them)
            names = t.written if t.written is not None else [
                n for n in os.listdir(t.path) if n != MARKER]
            for n in names:
                ledger.record(t.path / n, self.command)
            return
        ledger.record(t.path, self.command)

    def _commit_one(self, t: Target) -> None:
        stage = self._staging[t.home]
        staged = stage / t.path.name
        if t.kind == "folder" and t.path.is_dir():
            t.written = [n for n in os.listdir(staged) if n != MARKER]
            for name in t.written:
                os.replace(staged / name, t.path / name)
            return
        if t.kind in ("folder", "zarr") and t.path.is_dir():
            os.rename(t.path, stage / ".old")
        os.replace(staged, t.path)

    def _cleanup(self, ok: bool) -> None:
        for tmp in self._staging.values():
            shutil.rmtree(tmp, ignore_errors=True)
            ledger.forget(tmp, "staging")
        self._staging.clear()
        if not ok:
            for m in reversed(self._made_parents):
                with contextlib.suppress(OSError):
                    m.rmdir()


def _not_ours(t: Target, command: str) -> str:
    return (f"`{t.option}` = {t.given!r} exists, and `hoistsim {command}` cannot prove it "
            "wrote it (hoistsim keeps a record of each output it writes: this one has none, "
            "or it changed since); use --overwrite to replace it, or a new name")


def _mark(staged: Path, t: Target, command: str) -> None:
    """What the output says of itself (a NetCDF file's ``hoistsim_command``): for the
    reader, never trusted as proof of authorship (the ledger is)."""
    if t.kind == "nc":
        import netCDF4

        with netCDF4.Dataset(staged, "a") as ds:
            ds.setncattr("hoistsim_command", command)


def _remove_stale(parent: Path) -> None:
    """Remove staging folders of processes that no longer run (SIGKILL, power cut): only
    those the ledger recorded when they were made, still the same folder; a folder that is
    merely named like one is never touched."""
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return
    for e in entries:
        m = _STAGING_RE.match(e.name)
        if not m or not e.is_dir(follow_symlinks=False):
            continue
        path = Path(os.path.realpath(parent)) / e.name
        pid = ledger.staging_recorded(path)
        if pid is None or pid == os.getpid() or _alive(pid):
            continue
        shutil.rmtree(path, ignore_errors=True)
        ledger.forget(path, "staging")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
