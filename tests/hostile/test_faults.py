"""Faults: size budgets, unwritable paths, data loss, signals, sweep bookkeeping, bugs.

Expectations are the contract (see test_hostile_inputs.py), not today's behaviour.
"""

from __future__ import annotations

import copy
import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ._support import (
    FREQ_L,
    FREQ_T,
    PROFILE,
    SIMULATE,
    SLOW,
    STABILITY,
    SWEEP,
    TINY,
    case_with,
    clean,
    diff,
    group_reaped,
    invoke,
    no_traceback,
    snapshot,
    temporaries,
    user_error,
    write_case,
)

pytestmark = [pytest.mark.hostile]

# ----------------------------------------------------------------------------
# 3. size budgets: refused up front (< 300 MB, no run), exit 2, naming key and estimate
# ----------------------------------------------------------------------------
#: a generous bound, not a benchmark: a refusal only checks sizes (measured 0.01-0.13 s;
#: 1-2.3 s for the 200 000-point list and the 3e6 s s-curve, 8 at once on 2 cores); a case
#: that a missing budget let through runs for minutes to years or meets the memory cap;
#: 20 s tells the two apart on a loaded machine (the exit code and message are the test)
BUDGET_TIME_S = 20.0
#: the forked child is killed after this (a hang, never a refusal)
BUDGET_TIMEOUT_S = 30.0
BUDGET_MB = 300.0

_SCURVE = {"profile": "s-curve", "l_start": 5.0, "l_end": 20.0, "v_max": 3.0, "a_max": 0.75}
BUDGETS = {
    # id: (overrides, argv, key)
    "solver.dt=1e-7 simulate": ({"solver.dt": 1e-7}, SIMULATE, "solver.dt"),
    "solver.dt=1e-7 profile": ({"solver.dt": 1e-7}, PROFILE, "solver.dt"),
    "solver.dt=1e-7 frequencies": ({"solver.dt": 1e-7}, FREQ_T, "solver.dt"),
    "solver.dt=1e-7 stability": ({"solver.dt": 1e-7}, STABILITY, "solver.dt"),
    "solver.dt=1e-7 report": ({"solver.dt": 1e-7}, ["report", "case.toml", "--out", "rep"],
                              "solver.dt"),
    "solver.t_end=1e308 simulate": ({"solver.t_end": 1e308}, SIMULATE, "solver.t_end"),
    "solver.t_end=1e308 profile": ({"solver.t_end": 1e308}, PROFILE, "solver.t_end"),
    "solver.t_end=1e9": ({"solver.t_end": 1e9}, SIMULATE, "solver.t_end"),
    "solver.modes=1000000": ({"solver.modes": 10**6}, SIMULATE, "solver.modes"),
    "solver.modes=1e18": ({"solver.modes": 10**18}, SIMULATE, "solver.modes"),
    "solver.quadrature=1e9": ({"solver.quadrature": 10**9}, SIMULATE, "solver.quadrature"),
    "solver.elements=1e7 direct": ({"solver.method": "direct", "solver.elements": 10**7},
                                   SIMULATE, "solver.elements"),
    "solver.order=10000 direct": ({"solver.method": "direct", "solver.order": 10**4},
                                  SIMULATE, "solver.order"),
    "output.field_points=1e9": ({"output.field_points": 10**9}, SIMULATE,
                                "output.field_points"),
    "output.above_mass=200k points": ({"output.above_mass": [1.0] * 200_000}, SIMULATE,
                                      "output.above_mass"),
    "motion.v_max=1e-9": ({"motion.v_max": 1e-9}, SIMULATE, "motion.v_max|solver.dt"),
    "motion.a_max=1e-12": ({"motion.a_max": 1e-12}, SIMULATE, "motion.a_max|solver.dt"),
    # 1e-9 gives a 7830 s motion (78 000 steps at dt = 0.1 s): legal and within the budget,
    # so it runs; 1e-18 gives 3e6 s, beyond any budget
    "motion.j_max=1e-18": ({"motion": {**_SCURVE, "j_max": 1e-18}}, SIMULATE,
                          "motion.j_max|solver.dt"),
    "motion.duration=1e12": ({"motion": {"profile": "stationary", "l_start": 5.0,
                                         "duration": 1e12}}, SIMULATE,
                             "motion.duration|solver.dt"),
    "excitation.frequencies=100k sines": (
        {"excitation": {"kind": "sines", "amplitudes": [1e-6] * 100_000,
                        "frequencies": [3.0] * 100_000}}, SIMULATE, "excitation|case file"),
    "--lengths 5:390:1e-9": ({}, ["frequencies", "case.toml", "--lengths", "5:390:1e-9",
                                  "--out", "f.csv"], "--lengths"),
    "--modes 1000000 frequencies": ({}, ["frequencies", "case.toml", "--lengths", "5:390:50",
                                         "--modes", "1000000", "--out", "f.csv"], "--modes"),
    "--modes 100000 numerical": ({}, ["frequencies", "case.toml", "--lengths", "5:390:50",
                                      "--method", "numerical", "--modes", "100000",
                                      "--out", "f.csv"], "--modes"),
    "--dt 1e-7 simulate": ({}, SIMULATE + ["--dt", "1e-7"], "--dt"),
    "--dt 1e-7 stability": ({}, STABILITY + ["--dt", "1e-7"], "--dt"),
    "--modes 1000000 simulate": ({}, SIMULATE + ["--modes", "1000000"], "--modes"),
    "--modes 1000000 stability": ({}, STABILITY + ["--modes", "1000000"], "--modes"),
    "--elements 10000000": ({}, SIMULATE + ["--method", "direct", "--elements", "10000000"],
                            "--elements"),
    "--order 10000": ({}, SIMULATE + ["--method", "direct", "--order", "10000"], "--order"),
    "--vary 1e4 x 1e4": ({}, SWEEP + ["--vary", "system.T0=1e4:2e4:10000",
                                      "--vary", "system.m1=100:200:10000", "--out", "w.nc"],
                         "--vary"),
    "--vary 1e8 values": ({}, SWEEP + ["--vary", "system.T0=1e4:2e4:100000000",
                                       "--out", "w.nc"], "--vary"),
}


@pytest.fixture(scope="module")
def budget_outcomes(cli_main, tmp_path_factory):
    """Run every budget case at once (forked, memory-capped, killed after 30 s)."""
    import multiprocessing as mp
    import threading

    results = {}
    root = tmp_path_factory.mktemp("budgets")

    def one(name, overrides, args):
        d = root / name.replace(" ", "_").replace("/", "_")
        d.mkdir()
        write_case(d / "case.toml", case_with(overrides))
        before = snapshot(d)
        out = invoke(cli_main, args, d, timeout=BUDGET_TIMEOUT_S, mem_mb=BUDGET_MB + 400)
        results[name] = (out, before, snapshot(d))

    assert mp.get_start_method(allow_none=True) in (None, "fork", "spawn", "forkserver")
    items = list(BUDGETS.items())
    for k in range(0, len(items), 8):
        threads = [threading.Thread(target=one, args=(n, o, a)) for n, (o, a, _) in
                   items[k:k + 8]]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    return results


@pytest.mark.parametrize("name", list(BUDGETS))
def test_size_budget(budget_outcomes, name):
    out, before, after = budget_outcomes[name]
    key = BUDGETS[name][2]
    user_error(out, key, before=before, after=after)
    assert out.elapsed < BUDGET_TIME_S, f"refusal took {out.elapsed:.2f} s"
    assert out.peak_mb < BUDGET_MB, f"refusal used {out.peak_mb:.0f} MB"
    import re

    msg = out.stderr.replace(key.split("|")[0], "")
    assert re.search(r"\d", msg), f"no size estimate in the message\n{out.stderr}"


def test_workers_budget(hoistsim_cmd, tmp_path):
    """`--workers 1000000` must be refused, not start a million processes.  The refusal
    takes ~0.8 s (a fresh interpreter); 30 s is generous on a loaded machine, and a sweep
    that tried to start a million workers is not done in it."""
    write_case(tmp_path / "case.toml", TINY)
    proc = subprocess.Popen(hoistsim_cmd + SWEEP[:2] + ["--vary", "system.T0=1e4,2e4",
                                                        "--workers", "1000000", "--out", "w.nc"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("`--workers 1000000` was not refused within 30 s")
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    assert proc.returncode == 2 and "--workers" in err and "Traceback" not in err, err


# ----------------------------------------------------------------------------
# 4. unwritable paths, for every command and every output option: exit 2, nothing created
# ----------------------------------------------------------------------------
UNWRITABLE = {
    "profile --out": PROFILE[:2] + ["--out", "{d}/p.csv"],
    "profile --plot": PROFILE + ["--plot", "{d}/p.png"],
    "frequencies --out": FREQ_L[:-1] + ["{d}/f.csv"],
    "frequencies --plot": FREQ_L + ["--plot", "{d}/f.png"],
    "frequencies --crossings": FREQ_T + ["--crossings", "{d}/c.csv"],
    "simulate --out": SIMULATE[:2] + ["--out", "{d}/r.nc"],
    "simulate --out --csv": SIMULATE[:2] + ["--csv", "--out", "{d}/r.nc"],
    "simulate --plot": SIMULATE + ["--plot", "{d}/plots"],
    "stability --out": STABILITY[:2] + ["--out", "{d}/s.csv"],
    "stability --plot": STABILITY + ["--plot", "{d}/plots"],
    "report --out": ["report", "case.toml", "--out", "{d}/rep"],
    "paper --out": ["paper", "--out", "{d}/paper"],
    "sweep --out": SWEEP + ["--vary", "system.T0=1e4,2e4", "--out", "{d}/w.nc"],
    "sweep --out zarr": SWEEP + ["--vary", "system.T0=1e4,2e4", "--out", "{d}/w.zarr"],
}
WHERE = {"under-a-file": "blocker", "in-proc": "/proc/hoistsim-nowhere"}


@pytest.mark.parametrize("where", list(WHERE), ids=list(WHERE))
@pytest.mark.parametrize("name", list(UNWRITABLE))
def test_unwritable_output(cli_main, tmp_path, name, where):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "blocker").write_text("a regular file, not a folder\n")
    args = [a.replace("{d}", WHERE[where]) for a in UNWRITABLE[name]]
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path, timeout=40)
    opt = name.split()[1]
    user_error(out, f"{opt}|{WHERE[where]}", before=before, after=snapshot(tmp_path))


LONG = {
    "profile --out": (PROFILE[:2] + ["--out", "{n}.csv"], ".csv"),
    "profile --plot": (PROFILE + ["--plot", "{n}.png"], ".png"),
    "frequencies --out": (FREQ_L[:-1] + ["{n}.csv"], ".csv"),
    "frequencies --crossings": (FREQ_T + ["--crossings", "{n}.csv"], ".csv"),
    "simulate --out": (SIMULATE[:2] + ["--out", "{n}.nc"], ".nc"),
    "simulate --out --csv": (SIMULATE[:2] + ["--csv", "--out", "{n}.nc"], ".nc"),
    "stability --out": (STABILITY[:2] + ["--out", "{n}.csv"], ".csv"),
}


@pytest.mark.parametrize("name", list(LONG))
def test_long_legal_file_name(cli_main, tmp_path, name):
    """A 250-character name is legal (NAME_MAX = 255): the temporary must not push it over."""
    args, suffix = LONG[name]
    stem = "x" * (250 - len(suffix))
    args = [a.replace("{n}", stem) for a in args]
    write_case(tmp_path / "case.toml", TINY)
    out = invoke(cli_main, args, tmp_path)
    no_traceback(out)
    assert out.exit_code == 0, out.describe()
    assert (tmp_path / (stem + suffix)).is_file()
    assert not temporaries(tmp_path), temporaries(tmp_path)


# ----------------------------------------------------------------------------
# case files that hang or never end: FIFO, /dev/zero, /dev/urandom
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "/dev/urandom"])
def test_case_file_special(cli_main, tmp_path, kind):
    if kind == "fifo":
        os.mkfifo(tmp_path / "case.toml")
        path = "case.toml"
    else:
        path = kind
    before = snapshot(tmp_path)
    out = invoke(cli_main, ["profile", path, "--out", "p.csv"], tmp_path,
                 timeout=BUDGET_TIMEOUT_S, mem_mb=BUDGET_MB + 400)
    user_error(out, path.split("/")[-1] + "|case", before=before, after=snapshot(tmp_path))
    assert out.elapsed < BUDGET_TIME_S


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero"])
@pytest.mark.parametrize("table", ["motion", "excitation"])
def test_table_file_special(cli_main, tmp_path, table, kind):
    if kind == "fifo":
        os.mkfifo(tmp_path / "t.csv")
        target = "t.csv"
    else:
        target = kind
    body = ({"profile": "table", "file": target} if table == "motion"
            else {"kind": "table", "file": target})
    write_case(tmp_path / "case.toml", case_with({table: body}))
    before = snapshot(tmp_path)
    out = invoke(cli_main, PROFILE, tmp_path, timeout=BUDGET_TIMEOUT_S,
                 mem_mb=BUDGET_MB + 400)
    user_error(out, f"{table}.file", before=before, after=snapshot(tmp_path))


def test_top_level_has_no_traceback_in_a_real_process(hoistsim_cmd, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "blocker").write_text("x")
    p = subprocess.run(hoistsim_cmd + PROFILE[:2] + ["--out", "blocker/p.csv"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60, check=False)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr


# ----------------------------------------------------------------------------
# 1. data loss: never delete or replace what we did not create
# ----------------------------------------------------------------------------
def _user_dir(p: Path) -> None:
    p.mkdir()
    (p / "thesis.txt").write_text("three years of work\n")


def test_sweep_over_existing_user_zarr_dir(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    _user_dir(tmp_path / "results.zarr")
    before = snapshot(tmp_path)
    out = invoke(cli_main, SWEEP + ["--vary", "system.T0=1e4,2e4", "--out", "results.zarr"],
                 tmp_path, timeout=60)
    user_error(out, "--overwrite|new name", before=before, after=snapshot(tmp_path))


def test_sweep_over_existing_regular_file_named_zarr(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "results.zarr").write_text("not a store\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, SWEEP + ["--vary", "system.T0=1e4,2e4", "--out", "results.zarr"],
                 tmp_path, timeout=60)
    user_error(out, "results.zarr|--out", before=before, after=snapshot(tmp_path))


def test_sweep_nc_over_existing_user_dir(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    _user_dir(tmp_path / "results.nc")
    before = snapshot(tmp_path)
    out = invoke(cli_main, SWEEP + ["--vary", "system.T0=1e4,2e4", "--out", "results.nc"],
                 tmp_path, timeout=60)
    user_error(out, "results.nc|--out", before=before, after=snapshot(tmp_path))


def test_sweep_keeps_user_dir_named_like_its_temporary(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    _user_dir(tmp_path / ".results.zarr.tmp")
    out = invoke(cli_main, SWEEP + ["--vary", "system.T0=1e4,2e4", "--out", "results.zarr"],
                 tmp_path, timeout=60)
    clean(out)
    assert (tmp_path / ".results.zarr.tmp" / "thesis.txt").is_file(), \
        "sweep deleted a folder it did not create"


@pytest.mark.parametrize("args, victim", [
    (PROFILE[:2] + ["--out", "case.toml"], "case.toml"),
    (SIMULATE[:2] + ["--out", "case.toml"], "case.toml"),
    (STABILITY[:2] + ["--out", "case.toml"], "case.toml"),
    (FREQ_L[:-1] + ["m.csv"], "m.csv"),
    (PROFILE + ["--plot", "case.toml"], "case.toml"),
    (FREQ_T + ["--crossings", "case.toml"], "case.toml"),
], ids=["profile --out=case", "simulate --out=case", "stability --out=case",
        "frequencies --out=excitation-table", "profile --plot=case",
        "frequencies --crossings=case"])
def test_output_never_replaces_an_input(cli_main, tmp_path, args, victim):
    (tmp_path / "m.csv").write_text("".join(f"{t},{0.01 * (t % 3)}\n" for t in range(21)))
    write_case(tmp_path / "case.toml", case_with({"excitation": {"kind": "table",
                                                                 "file": "m.csv"}}))
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path)
    user_error(out, victim + "|--out|--plot|--crossings", before=before, after=snapshot(tmp_path))


@pytest.mark.parametrize("args, a, b", [
    (FREQ_T[:-1] + ["x.csv", "--crossings", "x.csv"], "--out", "--crossings"),
    (PROFILE[:2] + ["--out", "x.png", "--plot", "x.png"], "--out", "--plot"),
    (SIMULATE[:2] + ["--out", "x.csv", "--csv"], "--out", "--csv"),
], ids=["frequencies --out=--crossings", "profile --out=--plot", "simulate --out=r.csv+--csv"])
def test_two_outputs_on_one_path(cli_main, tmp_path, args, a, b):
    write_case(tmp_path / "case.toml", TINY)
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path)
    user_error(out, f"{a}|{b}", before=before, after=snapshot(tmp_path))


@pytest.mark.parametrize("args, sibling", [
    (STABILITY, "s.nc"),
    (SIMULATE + ["--csv"], "r.csv"),
], ids=["stability --out s.csv over user s.nc", "simulate --csv over user r.csv"])
def test_implicit_sibling_does_not_replace_user_file(cli_main, tmp_path, args, sibling):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / sibling).write_text("the user's own file\n")
    out = invoke(cli_main, args, tmp_path)
    clean(out)
    assert (tmp_path / sibling).read_text() == "the user's own file\n", \
        f"{sibling}, which the command was not told to write, was replaced"


@pytest.mark.parametrize("args, user_file", [
    (["report", "case.toml", "--out", "rep"], "rep/stability.csv"),
    (SIMULATE + ["--plot", "rep"], "rep/fig5.png"),
    (STABILITY + ["--plot", "rep"], "rep/fig8.png"),
], ids=["report into user folder", "simulate --plot into user folder",
        "stability --plot into user folder"])
def test_folder_output_does_not_replace_user_files(cli_main, tmp_path, args, user_file):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "rep").mkdir()
    (tmp_path / user_file).write_text("the user's own file\n")
    out = invoke(cli_main, args, tmp_path, timeout=40)
    clean(out)
    if out.exit_code == 2:
        assert "--overwrite" in out.text or "new name" in out.text, out.text
    assert (tmp_path / user_file).read_text() == "the user's own file\n", \
        f"{user_file} was replaced without --overwrite"


def test_failed_run_keeps_previous_output(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", case_with({"system.rho1": -1.0}))
    (tmp_path / "p.csv").write_text("previous,result\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, PROFILE, tmp_path)
    user_error(out, "system.rho1", before=before, after=snapshot(tmp_path))


@pytest.mark.parametrize("args, path", [
    (PROFILE, "p.csv"), (SIMULATE, "r.nc"), (STABILITY, "s.csv"),
    (PROFILE + ["--plot", "p.png"], "p.png")], ids=["profile", "simulate", "stability", "plot"])
def test_new_output_respects_umask(cli_main, tmp_path, args, path):
    """Outputs are created like any file (0666 & ~umask), not 0600 from a temporary."""
    write_case(tmp_path / "case.toml", TINY)
    old = os.umask(0o022)
    try:
        out = invoke(cli_main, args, tmp_path)
    finally:
        os.umask(old)
    clean(out, (0,))
    mode = (tmp_path / path).stat().st_mode & 0o777
    assert mode == 0o644, f"{path} has mode {oct(mode)}"


# ----------------------------------------------------------------------------
# bugs of ours (fault injection): exit 1, a short message, the traceback only under --debug
# ----------------------------------------------------------------------------
def _boom():
    import numpy as np

    def savetxt(*a, **k):
        raise RuntimeError("injected internal fault")

    np.savetxt = savetxt


def _disk_full():
    import numpy as np

    def savetxt(fname, *a, **k):
        Path(fname).write_text("partial")
        raise OSError(errno.ENOSPC, "No space left on device")

    np.savetxt = savetxt


def test_internal_bug_is_exit_1_without_traceback(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    before = snapshot(tmp_path)
    out = invoke(cli_main, PROFILE, tmp_path, patch=_boom)
    no_traceback(out)
    assert out.exit_code == 1, out.describe()
    assert len(out.stderr.strip().splitlines()) <= 3, "message is not short"
    assert not diff(before, snapshot(tmp_path))


def test_debug_shows_the_traceback_of_a_bug(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    out = invoke(cli_main, ["--debug"] + PROFILE, tmp_path, patch=_boom)
    assert out.exit_code == 1, out.describe()
    assert "Traceback" in out.text or "injected internal fault" in out.tb, out.describe()


def test_debug_option_exists(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    out = invoke(cli_main, ["--debug"] + PROFILE, tmp_path)
    clean(out, (0,))


def test_disk_full_leaves_nothing(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    before = snapshot(tmp_path)
    out = invoke(cli_main, PROFILE, tmp_path, patch=_disk_full)
    no_traceback(out)
    assert out.exit_code in (1, 2), out.describe()
    assert "space" in out.text.lower(), out.describe()
    assert not diff(before, snapshot(tmp_path)), diff(before, snapshot(tmp_path))


# ----------------------------------------------------------------------------
# 6. sweep bookkeeping
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("vary", ["system.T0=-1,-2", "motion.profile=1,2",
                                  "system.rho1=nan:1:1"],
                         ids=["system.T0=-1,-2", "motion.profile=1,2", "system.rho1=nan"])
def test_sweep_all_failed_is_nonzero(cli_main, tmp_path, vary):
    write_case(tmp_path / "case.toml", TINY)
    out = invoke(cli_main, SWEEP + ["--vary", vary, "--out", "w.nc"], tmp_path, timeout=60)
    no_traceback(out)
    assert out.exit_code not in (0, None), f"every case failed but exit 0\n{out.describe()}"


def test_sweep_corrupt_part_is_recomputed_or_refused(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    args = SWEEP + ["--vary", "system.T0=1e4,2e4", "--out", "w.nc"]
    first = invoke(cli_main, args, tmp_path, timeout=60)
    clean(first, (0,))
    parts = sorted((tmp_path / "w.nc.parts").glob("*.json"))
    assert parts
    parts[0].write_text('{"max_mass_displacement": 0.0')  # a truncated part (power cut)
    out = invoke(cli_main, args, tmp_path, timeout=60)
    clean(out)


def _store(path: Path):
    import xarray as xr

    if path.suffix == ".zarr":
        return xr.open_zarr(path).load()
    return xr.open_dataset(path).load()


@pytest.mark.parametrize("suffix", [".zarr", ".nc"])
def test_concurrent_sweeps_to_one_out(hoistsim_cmd, tmp_path, suffix):
    write_case(tmp_path / "case.toml", TINY)
    vary = ["--vary", "system.T0=1e4,2e4,3e4"]
    cmd = hoistsim_cmd + SWEEP + vary
    procs = [subprocess.Popen(cmd + ["--out", f"shared{suffix}"], cwd=tmp_path,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    clean_run = subprocess.run(cmd + ["--out", f"alone/clean{suffix}"], cwd=tmp_path,
                               capture_output=True, text=True, timeout=120, check=False)
    results = [p.communicate(timeout=120) for p in procs]
    for p, (_, err) in zip(procs, results, strict=True):
        assert p.returncode == 0 and "Traceback" not in err, err[-2000:]
    assert clean_run.returncode == 0, clean_run.stderr[-2000:]
    a, b = _store(tmp_path / f"shared{suffix}"), _store(tmp_path / f"alone/clean{suffix}")
    a.attrs.pop("history", None)
    b.attrs.pop("history", None)
    assert a.identical(b), f"{a}\n!=\n{b}"
    assert not temporaries(tmp_path), temporaries(tmp_path)


# ----------------------------------------------------------------------------
# 5. signals: all outputs or none, no temporaries
# ----------------------------------------------------------------------------
MEDIUM = copy.deepcopy(SLOW)
MEDIUM["solver"]["dt"] = 0.01

SIGNAL_RUNS = {
    "simulate": (["simulate", "case.toml", "--out", "o/r.nc", "--csv", "--plot", "o/plots",
                  "--no-progress"],
                 ["o/r.nc", "o/r.csv", "o/plots/fig5.png", "o/plots/fig6.png",
                  "o/plots/fig7.png"]),
    "report": (["report", "case.toml", "--out", "o/rep", "--no-progress"],
               ["o/rep/report.html", "o/rep/simulate.nc", "o/rep/stability.nc",
                "o/rep/stability.csv"]),
    "sweep": (["sweep", "case.toml", "--vary", "system.T0=2e4,3e4", "--workers", "1",
               "--out", "o/w.zarr", "--plot", "o/plots", "--no-progress"],
              ["o/w.zarr", "o/plots/sweep_max_mass_displacement.png"]),
    "clearance": (["clearance", "case.toml", "--out", "o/c.csv", "--plot", "o/c.png",
                   "--no-progress"], ["o/c.csv", "o/c.png"]),
    "design": (["design", "case.toml", "--find", "system.m1", "--keep",
                "min_clearance_margin >= 0", "--out", "o/d.csv", "--plot", "o/d.png",
                "--no-progress"], ["o/d.csv", "o/d.png"]),
}
#: the case each command runs under a signal
SIGNAL_CASE_OF = {"sweep": TINY, "clearance": {**MEDIUM, "shaft": {"clearance_x": 1.0}},
                  "design": {**MEDIUM, "shaft": {"clearance_x": 1.0}}}


def _wait_for(tmp_path: Path, trigger: str, t0: float, proc) -> None:
    while proc.poll() is None and time.monotonic() - t0 < 60:
        names = list(snapshot(tmp_path / "o")) if (tmp_path / "o").exists() else []
        if trigger == "first-output" and any(not n.startswith(".") and "/." not in n
                                             and Path(n).suffix for n in names):
            return
        if trigger == "temporary" and temporaries(tmp_path / "o"):
            return
        if trigger.startswith("after-") and time.monotonic() - t0 > float(trigger[6:-1]):
            return
        time.sleep(0.002)


SIGNAL_CASES = [
    ("simulate", signal.SIGINT, "first-output"),
    ("simulate", signal.SIGTERM, "first-output"),
    ("simulate", signal.SIGTERM, "temporary"),
    ("report", signal.SIGINT, "first-output"),
    ("sweep", signal.SIGINT, "after-3.0s"),
    ("sweep", signal.SIGTERM, "first-output"),
    ("clearance", signal.SIGINT, "after-1.0s"),
    ("clearance", signal.SIGTERM, "first-output"),
    ("design", signal.SIGINT, "after-1.5s"),
    ("design", signal.SIGTERM, "after-3.0s"),
]


@pytest.mark.signals
@pytest.mark.parametrize("cmd, sig, trigger", SIGNAL_CASES,
                         ids=[f"{c} {s.name} at {t}" for c, s, t in SIGNAL_CASES])
def test_signal_leaves_all_or_nothing(hoistsim_cmd, tmp_path, cmd, sig, trigger):
    write_case(tmp_path / "case.toml", SIGNAL_CASE_OF.get(cmd, MEDIUM))
    (tmp_path / "o").mkdir()
    args, outputs = SIGNAL_RUNS[cmd]
    proc = subprocess.Popen(hoistsim_cmd + args, cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    t0 = time.monotonic()
    with group_reaped(proc):
        _wait_for(tmp_path, trigger, t0, proc)
        if proc.poll() is None:
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    time.sleep(0.2)
    present = [o for o in outputs if (tmp_path / o).exists()]
    assert present in ([], outputs), \
        f"partial output after {sig.name}: {present} of {outputs} (exit {proc.returncode})"
    assert not temporaries(tmp_path / "o"), f"temporaries left: {temporaries(tmp_path / 'o')}"
    assert "Traceback" not in err, err[-2000:]
    if present == [] and proc.returncode != 0:
        expected = 130 if sig == signal.SIGINT else (143, -15)
        assert proc.returncode in (expected if isinstance(expected, tuple) else (expected,)), \
            f"exit {proc.returncode} after {sig.name}"


if sys.platform != "linux":  # pragma: no cover
    pytestmark.append(pytest.mark.skip("the corpus uses /proc and fork"))
