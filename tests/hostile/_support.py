"""Helpers of the hostile corpus: case files, a forked CLI runner, the contract checks.

Nothing here imports hoistsim: the package is reached only through the fixtures of
conftest.py (``cli_main`` is passed in by the tests).
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import math
import multiprocessing as mp
import os
import re
import resource
import signal
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

# ----------------------------------------------------------------------------
# case files
# ----------------------------------------------------------------------------
DELETE = object()

TINY = {
    "system": {"rho1": 1.8, "rho2": 1.0, "m1": 530.0, "L": 395.0, "T0": 3.0e4, "g": 9.81},
    "motion": {"profile": "trapezoidal", "l_start": 5.0, "l_end": 20.0, "v_max": 3.0,
               "a_max": 0.75},
    "excitation": {"kind": "sine", "amplitude": 0.02, "frequency": 3.14},
    "solver": {"modes": 2, "dt": 0.1},
    "output": {"above_mass": [2.0]},
}

# the commands the hostile tests run on ``case.toml`` in their working folder
PROFILE = ["profile", "case.toml", "--out", "p.csv"]
SIMULATE = ["simulate", "case.toml", "--out", "r.nc"]
STABILITY = ["stability", "case.toml", "--out", "s.csv"]
FREQ_L = ["frequencies", "case.toml", "--lengths", "5:390:50", "--modes", "2", "--out", "f.csv"]
FREQ_T = ["frequencies", "case.toml", "--modes", "2", "--out", "f.csv"]
SWEEP = ["sweep", "case.toml", "--workers", "1", "--no-progress"]

@contextlib.contextmanager
def group_reaped(proc):
    """``proc`` (started with ``start_new_session=True``) with its whole process group
    killed on the way out, whatever the test did to it (no stray workers)."""
    try:
        yield proc
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)


# a run of a few seconds, for the signal tests
SLOW = copy.deepcopy(TINY)
SLOW["motion"].update(l_end=300.0, v_max=6.0)
SLOW["solver"].update(modes=6, dt=0.005)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def to_toml(data: dict) -> str:
    lines = []
    for table, body in data.items():
        if not isinstance(body, dict):
            lines.append(f"{table} = {_toml_value(body)}")
    for table, body in data.items():
        if isinstance(body, dict):
            lines.append(f"[{table}]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in body.items()]
            lines.append("")
    return "\n".join(lines) + "\n"


def case_with(overrides: dict | None = None, base: dict = TINY) -> dict:
    """A copy of ``base`` with ``{"table.key": value}`` applied (``DELETE`` removes;
    ``"table": value`` replaces a whole table)."""
    data = copy.deepcopy(base)
    for key, value in (overrides or {}).items():
        table, _, name = key.partition(".")
        if not name:
            if value is DELETE:
                data.pop(table, None)
            else:
                data[table] = value
            continue
        body = data.setdefault(table, {})
        if value is DELETE:
            body.pop(name, None)
        else:
            body[name] = value
    return data


def write_case(path, data: dict | str | bytes) -> str:
    path = Path(path)
    if isinstance(data, bytes):
        path.write_bytes(data)
    elif isinstance(data, str):
        path.write_text(data, encoding="utf-8")
    else:
        path.write_text(to_toml(data), encoding="utf-8")
    return str(path)


# ----------------------------------------------------------------------------
# the forked in-process runner
# ----------------------------------------------------------------------------
@dataclass
class Outcome:
    args: list
    exit_code: int | None
    stdout: str
    stderr: str
    tb: str  # traceback of an exception that escaped the CLI ("" if none)
    elapsed: float
    peak_mb: float  # resident memory grown by the child [MB]
    timed_out: bool
    died: str = ""  # the child died without reporting (signal, OOM)

    @property
    def text(self) -> str:
        return self.stdout + self.stderr

    def describe(self) -> str:
        tail = self.tb[-1500:] if self.tb else ""
        return (f"argv={self.args!r}\nexit={self.exit_code} timed_out={self.timed_out} "
                f"died={self.died!r} elapsed={self.elapsed:.2f}s peak={self.peak_mb:.0f}MB\n"
                f"stdout={self.stdout[-800:]!r}\nstderr={self.stderr[-1500:]!r}\n{tail}")


def _rss_kb() -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def _vmsize() -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


def _child(cli_main, args, cwd, mem_mb, patch, conn) -> None:
    try:
        os.chdir(cwd)
        rss0 = _rss_kb()
        if mem_mb:
            limit = _vmsize() + int(mem_mb) * 2**20
            resource.setrlimit(resource.RLIMIT_AS, (limit, resource.RLIM_INFINITY))
        if patch is not None:
            patch()
        from click.testing import CliRunner

        t0 = time.monotonic()
        res = CliRunner().invoke(cli_main, [str(a) for a in args], catch_exceptions=True,
                                 prog_name="hoistsim")
        elapsed = time.monotonic() - t0
        tb = ""
        if res.exception is not None and not isinstance(res.exception, SystemExit):
            tb = "".join(traceback.format_exception(*res.exc_info))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        conn.send({"exit_code": res.exit_code, "stdout": res.stdout, "stderr": res.stderr,
                   "tb": tb, "elapsed": elapsed, "peak_mb": max(0, peak - rss0) / 1024})
    except BaseException as err:  # noqa: BLE001 - report whatever happened
        try:
            conn.send({"exit_code": None, "stdout": "", "stderr": "", "elapsed": 0.0,
                       "peak_mb": 0.0, "tb": "runner: " + "".join(
                           traceback.format_exception(err))})
        except Exception:  # noqa: BLE001, S110 - the parent reports a silent child
            pass
    finally:
        conn.close()
        os._exit(0)


def invoke(cli_main, args, cwd, *, timeout: float = 30.0, mem_mb: float | None = 2048,
           patch=None) -> Outcome:
    """Run the click group in a forked child (isolated, killable, memory-capped)."""
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(cli_main, list(args), str(cwd), mem_mb, patch, send))
    t0 = time.monotonic()
    proc.start()
    send.close()
    data = None
    timed_out = False
    if recv.poll(timeout):
        try:
            data = recv.recv()
        except EOFError:
            data = None
    else:
        timed_out = True
    elapsed = time.monotonic() - t0
    if proc.is_alive():
        proc.kill()
    proc.join(5)
    if data is None:
        return Outcome(list(args), None, "", "", "", elapsed, 0.0, timed_out,
                       died="" if timed_out else f"exitcode {proc.exitcode}")
    return Outcome(list(args), data["exit_code"], data["stdout"] or "", data["stderr"] or "",
                   data["tb"], data["elapsed"], data["peak_mb"], False)


# ----------------------------------------------------------------------------
# snapshots: nothing created, nothing changed, nothing removed
# ----------------------------------------------------------------------------
def snapshot(root) -> dict:
    root = Path(root)
    snap = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            try:
                st = p.lstat()
            except FileNotFoundError:
                continue
            if p.is_file() and not p.is_symlink():
                try:  # a run being watched may remove its own temporaries meanwhile
                    h = hashlib.sha256(p.read_bytes()).hexdigest() if st.st_size < 2**22 else ""
                except FileNotFoundError:
                    continue
                snap[rel] = ("file", st.st_size, st.st_mode, h)
            else:
                snap[rel] = ("dir" if p.is_dir() else "other", 0, st.st_mode, "")
    return snap


def diff(before: dict, after: dict) -> str:
    created = sorted(set(after) - set(before))
    removed = sorted(set(before) - set(after))
    changed = sorted(k for k in set(before) & set(after) if before[k] != after[k])
    parts = []
    if created:
        parts.append(f"created {created[:8]}")
    if removed:
        parts.append(f"removed {removed[:8]}")
    if changed:
        parts.append(f"changed {changed[:8]}")
    return "; ".join(parts)


TEMP_RE = re.compile(r"(^|/)\.[^/]*\.[A-Za-z0-9_]{6,}[^/]*$|\.tmp($|/)|(^|/)tmp[a-z0-9_]{6,}")


def temporaries(root) -> list[str]:
    return [k for k in snapshot(root) if TEMP_RE.search(k)]


# ----------------------------------------------------------------------------
# the contract
# ----------------------------------------------------------------------------
def no_traceback(out: Outcome) -> None:
    assert not out.timed_out, "hung: killed after the timeout\n" + out.describe()
    assert not out.died, "the process died\n" + out.describe()
    assert not out.tb, "an exception escaped (traceback)\n" + out.describe()
    assert "Traceback (most recent call last)" not in out.text, "traceback printed\n" + \
        out.describe()


def user_error(out: Outcome, *names: str, before: dict | None = None,
               after: dict | None = None) -> None:
    """Exit 2, one message naming ``names`` (any one of each ``a|b`` group), no traceback,
    nothing created/changed/removed."""
    no_traceback(out)
    assert out.exit_code == 2, f"expected exit 2 (user error)\n{out.describe()}"
    low = out.text.lower()
    for group in names:
        alts = group.lower().split("|")
        assert any(a in low for a in alts), f"message does not name {group!r}\n{out.describe()}"
    n_msgs = len(re.findall(r"error:", low))
    assert n_msgs == 1, f"expected exactly one error message, got {n_msgs}\n{out.describe()}"
    if before is not None:
        d = diff(before, after)
        assert not d, f"the failed command touched the folder: {d}\n{out.describe()}"


def clean(out: Outcome, allowed=(0, 2)) -> None:
    no_traceback(out)
    assert out.exit_code in allowed, f"exit {out.exit_code} not in {allowed}\n{out.describe()}"


MAGIC = {
    ".nc": (b"\x89HDF", b"CDF\x01", b"CDF\x02"),
    ".png": (b"\x89PNG",),
    ".pdf": (b"%PDF",),
    ".svg": (b"<?xml", b"<svg"),
    ".eps": (b"%!PS",),
    ".ps": (b"%!PS",),
}


def looks_like(path, suffix: str) -> bool:
    data = Path(path).read_bytes()[:4096]
    if suffix == ".csv":
        if data.startswith((b"\x89HDF", b"\x89PNG", b"CDF", b"%PDF")):
            return False
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            return False
        return "," in text.splitlines()[0] if text else False
    return data.startswith(MAGIC.get(suffix, (b"\x00\x00never",)))
