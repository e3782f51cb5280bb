"""Sweep bookkeeping: resume after a referenced table changes, keys of [[loads]], no empty
parts folder after a failure, a quiet Ctrl-C."""

import copy
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from hoistsim import ParameterError
from hoistsim.app.cli import main
from hoistsim.app.sweep import _apply, parse_vary, run_case, sweep

from .conftest import local_client
from .hostile._support import group_reaped

TINY = {
    "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
    "motion": dict(profile="trapezoidal", l_start=5.0, l_end=25.0, v_max=6.0, a_max=0.75),
    "excitation": dict(kind="sine", amplitude=0.02, frequency=3.141592653589793),
    "solver": dict(modes=3, dt=0.05, integrator="newmark"),
    "output": dict(above_mass=[10.0]),
}
PULSE = dict(kind="pulse", axis="x", peak=1000.0, duration=0.5, depth=15.0)


def _toml(data: dict) -> str:
    def value(v):
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    lines = []
    for table, body in data.items():
        for item in body if isinstance(body, list) else [body]:
            lines.append(f"[[{table}]]" if isinstance(body, list) else f"[{table}]")
            lines += [f"{k} = {value(v)}" for k, v in item.items()]
    return "\n".join(lines) + "\n"


def _write(folder: Path, data: dict, name: str = "case.toml") -> Path:
    path = folder / name
    path.write_text(_toml(data))
    return path


def _excitation_table(path: Path, scale: float = 1.0) -> None:
    t = np.linspace(0.0, 8.0, 80)
    e = scale * 0.01 * np.sin(np.pi * t / 8) ** 2 * np.sin(np.pi * t)
    path.write_text("".join(f"{a:.17g},{b:.17g}\n" for a, b in zip(t, e, strict=True)))


@pytest.fixture(scope="module")
def client():
    with local_client(1) as c:
        yield c


# ----------------------------------------------------------------------------
# 1. the key of a finished case covers the files the case references
# ----------------------------------------------------------------------------
@pytest.mark.slow
def test_resume_recomputes_when_a_referenced_table_changes(client, tmp_path):
    data = copy.deepcopy(TINY)
    data["excitation"] = {"kind": "table", "file": "ex.csv"}
    _excitation_table(tmp_path / "ex.csv")
    grid = {"system.m1": [500.0, 600.0]}
    store = tmp_path / "parts"
    first = sweep(data, grid, client=client, store=store, base=tmp_path, progress=False)
    assert first.attrs["n_failed"] == 0
    parts = sorted(store.glob("*.json"))
    mtimes = {p: p.stat().st_mtime_ns for p in parts}
    again = sweep(data, grid, client=client, store=store, base=tmp_path, progress=False)
    xr.testing.assert_identical(first, again)  # the same table: resumed, not recomputed
    assert {p: p.stat().st_mtime_ns for p in parts} == mtimes
    _excitation_table(tmp_path / "ex.csv", scale=5.0)
    changed = sweep(data, grid, client=client, store=store, base=tmp_path, progress=False)
    np.testing.assert_allclose(changed["max_mass_displacement"].values,
                               5 * first["max_mass_displacement"].values, rtol=1e-6)
    for k, m1 in enumerate(grid["system.m1"]):
        alone = run_case(_apply(data, {"system.m1": m1}), base=str(tmp_path))
        assert changed["max_mass_displacement"].values[k] == alone["max_mass_displacement"]


def test_part_key_covers_every_file_valued_key(tmp_path):
    from hoistsim.app.sweep import _key

    for name in ("ex.csv", "motion.csv", "load.csv", "clear.csv"):
        (tmp_path / name).write_text("0,1\n1,2\n")
    data = copy.deepcopy(TINY)
    data["excitation"] = {"kind": "table", "file": "ex.csv"}
    data["motion"] = {"profile": "table", "file": "motion.csv"}
    data["loads"] = [dict(PULSE), {"kind": "table", "axis": "y", "file": "load.csv"}]
    data["shaft"] = {"clearance_x": "clear.csv", "clearance_y": 0.3}
    key = _key(data, {}, tmp_path)
    assert key == _key(data, {}, tmp_path)
    for name in ("ex.csv", "motion.csv", "load.csv", "clear.csv"):
        old = (tmp_path / name).read_text()
        (tmp_path / name).write_text("0,1\n1,3\n")
        assert _key(data, {}, tmp_path) != key, name
        (tmp_path / name).write_text(old)
    assert _key(data, {}, tmp_path) == key
    (tmp_path / "ex.csv").unlink()  # a missing file: a key of its own (then the case fails)
    assert _key(data, {}, tmp_path) != key
    # a case that references no file keeps the key of earlier versions (their parts resume)
    assert _key(TINY, {}, tmp_path) == _key(TINY, {})


# ----------------------------------------------------------------------------
# 2. keys of an array of tables ([[loads]]) and keys that are not one value
# ----------------------------------------------------------------------------
def test_parse_vary_refuses_what_is_not_one_value():
    with pytest.raises(ParameterError, match=r"'loads\.peak'.*\[\[loads\]\].*loads\[0\]\.peak"):
        parse_vary("loads.peak=1000,2000")
    with pytest.raises(ParameterError, match=r"'system\[0\]\.T0'.*system\.T0"):
        parse_vary("system[0].T0=1,2")
    with pytest.raises(ParameterError, match=r"'output\.above_mass'.*list"):
        parse_vary("output.above_mass=1,2")
    with pytest.raises(ParameterError, match=r"'loads\[0\]\.nope' is not a case-file key"):
        parse_vary("loads[0].nope=1,2")
    assert parse_vary("loads[0].peak=1000,2000") == ("loads[0].peak", [1000.0, 2000.0])
    assert parse_vary("loads[1].kind=pulse")[1] == ["pulse"]


@pytest.mark.parametrize("key, named", [("loads.peak", "loads[0].peak"),
                                         ("loads[1].peak", "loads[0]")],
                         ids=["without index", "an index the case does not have"])
def test_cli_refuses_a_loads_key_it_cannot_apply(tmp_path, key, named):
    data = copy.deepcopy(TINY)
    data["loads"] = [dict(PULSE)]
    case = _write(tmp_path, data)
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", f"{key}=1000,2000",
                                  "--out", str(tmp_path / "o" / "s.nc"), "--workers", "1"])
    assert r.exit_code == 2, r.output
    assert f"'{key}'" in r.stderr and named in r.stderr
    assert "internal error" not in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_vary_a_key_of_one_load(client, tmp_path):
    data = copy.deepcopy(TINY)
    data["loads"] = [dict(PULSE), dict(PULSE, depth=20.0)]
    grid = dict([parse_vary("loads[1].peak=1000,4000")])
    ds = sweep(data, grid, client=client, progress=False)
    assert ds.attrs["n_failed"] == 0, ds["error"].values
    assert ds["peak"].attrs == {"long_name": "loads[1].peak", "units": "N"}
    for k, peak in enumerate(grid["loads[1].peak"]):
        over = _apply(data, {"loads[1].peak": peak})
        assert over["loads"][0]["peak"] == 1000.0 and over["loads"][1]["peak"] == peak
        alone = run_case(over)
        assert ds["max_mass_displacement"].values[k] == alone["max_mass_displacement"]
    y = ds["max_mass_displacement"].values
    assert y[0] != y[1]


@pytest.mark.slow
def test_cli_sweep_of_an_indexed_key(tmp_path):
    data = copy.deepcopy(TINY)
    data["loads"] = [dict(PULSE)]
    case = _write(tmp_path, data)
    out = tmp_path / "s.nc"
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "loads[0].peak=1000,2000",
                                  "--out", str(out), "--workers", "1", "--no-progress"])
    assert r.exit_code == 0, r.output
    with xr.open_dataset(out) as ds:
        assert ds.sizes["peak"] == 2 and ds.attrs["n_failed"] == 0
        assert ds.attrs["varied_keys"] == "loads[0].peak"


# ----------------------------------------------------------------------------
# 3. a failed or refused sweep leaves no parts folder it created
# ----------------------------------------------------------------------------
def _boom(*args, **kwargs):
    raise RuntimeError("boom")


def test_failed_sweep_removes_the_parts_folder_it_created(tmp_path, monkeypatch):
    import hoistsim.app.sweep as sweep_module

    case = _write(tmp_path, TINY)
    monkeypatch.setattr(sweep_module, "sweep", _boom)
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "system.m1=500,600",
                                  "--out", str(tmp_path / "o" / "s.nc"), "--workers", "1"])
    assert r.exit_code == 1 and "boom" in r.stderr, r.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_failed_sweep_keeps_the_parts_of_an_earlier_run(tmp_path, monkeypatch):
    import hoistsim.app.sweep as sweep_module

    case = _write(tmp_path, TINY)
    (tmp_path / "s.nc.parts").mkdir()
    (tmp_path / "s.nc.parts" / "0123.json").write_text('{"error": ""}')
    (tmp_path / "empty.nc.parts").mkdir()  # empty, but not created by this run
    monkeypatch.setattr(sweep_module, "sweep", _boom)
    for out in ("s.nc", "empty.nc"):
        r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "system.m1=500,600",
                                      "--out", str(tmp_path / out), "--workers", "1"])
        assert r.exit_code == 1, r.output
    assert (tmp_path / "s.nc.parts" / "0123.json").read_text() == '{"error": ""}'
    assert (tmp_path / "empty.nc.parts").is_dir()


def test_python_sweep_creates_its_store_only_for_a_part(client, tmp_path):
    store = tmp_path / "parts"
    ds = sweep(TINY, {"system.T0": [-1.0]}, client=client, store=store, progress=False)
    assert ds.attrs["n_failed"] == 1 and len(list(store.glob("*.json"))) == 1
    with pytest.raises(ParameterError):
        sweep(TINY, {"loads[0].peak": [1.0]}, client=client, store=tmp_path / "p2",
              progress=False)
    assert not (tmp_path / "p2").exists()


# ----------------------------------------------------------------------------
# 4. Ctrl-C: the worker processes stay quiet, one message of hoistsim
# ----------------------------------------------------------------------------
def _workers_of(pid: int) -> list[int]:
    """The spawned (multiprocessing) children of ``pid``."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            kids = (task / "children").read_text().split()
        except OSError:
            continue
        for kid in kids:
            try:
                cmd = Path(f"/proc/{kid}/cmdline").read_bytes()
            except OSError:
                continue
            if b"spawn_main" in cmd:
                found.append(int(kid))
    return found


@pytest.mark.signals
@pytest.mark.skipif(sys.platform != "linux", reason="uses /proc")
def test_ctrl_c_prints_no_worker_traceback(tmp_path):
    slow = copy.deepcopy(TINY)
    slow["motion"].update(l_start=100.0, l_end=300.0, v_max=6.0)
    slow["solver"] = dict(modes=6, dt=0.005)
    case = _write(tmp_path, slow)
    proc = subprocess.Popen(
        [sys.executable, "-m", "hoistsim", "sweep", str(case), "--vary",
         "system.m1=500,600,700", "--out", "s.nc", "--workers", "1", "--no-progress"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True)
    with group_reaped(proc):
        t0 = time.monotonic()
        while proc.poll() is None and not _workers_of(proc.pid) and time.monotonic() - t0 < 30:
            time.sleep(0.05)
        time.sleep(1.5)  # the worker is up and computing
        assert proc.poll() is None, proc.communicate()
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines and all(ln.startswith("hoistsim: ") for ln in lines), err
    assert not (tmp_path / "s.nc").exists()
    parts = tmp_path / "s.nc.parts"
    assert not parts.exists() or any(parts.iterdir())  # no empty parts folder
