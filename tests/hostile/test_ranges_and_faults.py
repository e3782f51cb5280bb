"""Bounded inputs, faults named as faults, advice that names its key (docs/reliability.md
§2.5–§2.7): every numeric key has a physical range declared beside it; a value outside is
exit 2 naming the key, the value and the range, up front; the machine's refusals are exit 1
naming the path and the fault; no raw numpy warning reaches stderr."""

from __future__ import annotations

import copy
import errno
import os
import time

import pytest

from ._support import (
    PROFILE,
    SIMULATE,
    TINY,
    case_with,
    invoke,
    no_traceback,
    snapshot,
    user_error,
    write_case,
)

ABSURD = {
    "system.rho1 = 1e-300": ({"system": {"rho1": 1e-300}}, "system.rho1"),
    "system.m1 = 1e300": ({"system": {"m1": 1e300}}, "system.m1"),
    "system.T0 = 1e308": ({"system": {"T0": 1e308}}, "system.T0"),
    "system.g = 1e6": ({"system": {"g": 1e6}}, "system.g"),
    "system.L = 1e9": ({"system": {"L": 1e9}}, "system.L"),
    "excitation.phase = 1e300": ({"excitation": {"kind": "sine", "amplitude": 0.02,
                                                 "frequency": 3.14, "phase": 1e300}},
                                 "excitation.phase"),
    "excitation.amplitude = 1e200": ({"excitation": {"kind": "sine", "amplitude": 1e200,
                                                     "frequency": 3.14}},
                                     "excitation.amplitude"),
    "solver.atol = 1e300": ({"solver": {"atol": 1e300}}, "solver.atol"),
    "solver.order = 100": ({"solver": {"method": "direct", "order": 100}}, "solver.order"),
    "solver.elements = 1e12": ({"solver": {"method": "direct", "elements": 10**12}},
                               "solver.elements"),
    "initial.amplitude = 100": ({"initial": {"kind": "sine", "amplitude": 100.0}},
                                "initial.amplitude"),
    "motion.v_max = 1e30": ({"motion": {"v_max": 1e30}}, "motion.v_max"),
    "output.above_mass = 1e30": ({"output": {"above_mass": [1e30]}}, "output.above_mass"),
    "loads.duration = 1e-9": ({"loads": [{"kind": "pulse", "peak": 10.0, "duration": 1e-9,
                                          "depth": 10.0, "axis": "x"}]}, "loads[0].duration"),
    "loads.peak = 1e300": ({"loads": [{"kind": "pulse", "peak": 1e300, "duration": 0.5,
                                       "depth": 10.0, "axis": "x"}]}, "loads[0].peak"),
    "loads.area = 1e30": ({"loads": [{"kind": "air", "coefficient": 0.1, "area": 1e30,
                                      "air_velocity": 1.0, "axis": "x"}]}, "loads[0].area"),
}


@pytest.mark.parametrize("name", list(ABSURD))
def test_a_value_beyond_any_hoist_is_refused_up_front(cli_main, tmp_path, name):
    changes, key = ABSURD[name]
    write_case(tmp_path / "case.toml", case_with(changes))
    before = snapshot(tmp_path)
    t0 = time.perf_counter()
    out = invoke(cli_main, SIMULATE, tmp_path, timeout=30)
    user_error(out, key, before=before, after=snapshot(tmp_path))
    assert time.perf_counter() - t0 < 10.0  # decided up front (a child process: < 2 s of it)
    assert "RuntimeWarning" not in out.text and "this is a bug" not in out.text


def test_every_bounded_key_names_itself_and_its_range():
    """The class, not the examples: every numeric key of the schema that declares a range
    refuses a value a thousand times beyond it, naming the key and the range."""
    import hoistsim
    from hoistsim.app.casefile import SCHEMA
    from hoistsim.errors import ParameterError

    from ._support import TINY as base

    kinds = {"motion": {"profile": "trapezoidal", "l_start": 5.0, "l_end": 30.0,
                        "v_max": 2.0, "a_max": 0.5},
             "excitation": {"kind": "sine", "amplitude": 0.01, "frequency": 3.0}}
    checked = 0
    for table, keys in SCHEMA.items():
        if table in ("loads", "partner", "guides"):
            continue  # kinds of their own (the pulse is checked above, the pair in test_pair)
        for name, spec in keys.items():
            if spec.bounds is None:
                continue
            lo, hi = spec.bounds
            data = copy.deepcopy(base)
            body = data.setdefault(table, {}) if table not in kinds else \
                data.setdefault(table, dict(kinds[table]))
            if table in kinds:
                data[table] = body = dict(kinds[table], **{k: v for k, v in body.items()
                                                           if k in SCHEMA[table]})
            value = hi * 1000.0 if spec.kind not in ("integer", 'integer or "auto"') \
                else int(hi) * 1000
            body[name] = [value] if spec.kind == "list of numbers" else value
            with pytest.raises(ParameterError) as err:
                hoistsim.case_from_dict(data)
            assert f"`{table}.{name}" in str(err.value), (table, name, str(err.value))
            assert "outside" in str(err.value), (table, name, str(err.value))
            checked += 1
    assert checked >= 25


def test_an_initial_sway_beyond_the_small_sway_theory_or_the_clearance(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", case_with({"initial": {"kind": "sine",
                                                              "amplitude": 1.0}}))
    out = invoke(cli_main, SIMULATE, tmp_path)
    user_error(out, "initial.amplitude", "small-sway")
    write_case(tmp_path / "case.toml", case_with({"initial": {"kind": "sine",
                                                              "amplitude": 0.1},
                                                  "shaft": {"clearance_x": 0.05}}))
    out = invoke(cli_main, SIMULATE, tmp_path)
    user_error(out, "initial.amplitude", "clearance")


def test_an_atol_larger_than_the_sway_is_said(tmp_path):
    import hoistsim

    case = hoistsim.case_from_dict(case_with({"solver": {"atol": 0.5}}))
    res = hoistsim.simulate(case, progress=False)
    assert res.status == "unreliable"
    assert any("`solver.atol` = 0.5 m is more than rtol times the largest sway" in w
               for w in res.warnings)


def test_the_order_flag_is_refused_at_once(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    t0 = time.perf_counter()
    out = invoke(cli_main, SIMULATE + ["--method", "direct", "--order", "100"], tmp_path)
    user_error(out, "--order|solver.order")
    assert time.perf_counter() - t0 < 10.0


# ----------------------------------------------------------------------------
# the machine's faults: exit 1, the path and the fault named, nothing left behind
def _netcdf_full_disk():
    import hoistsim.app.outputs.writers as w

    def broken(spec, tmp):
        tmp.write_bytes(b"partial")
        raise RuntimeError("NetCDF: HDF error")

    w._write_plain = broken

    class Full:
        f_bavail, f_frsize = 0, 4096

    w.os.statvfs = lambda p: Full()


def _netcdf_library_error():
    import hoistsim.app.outputs.writers as w

    def broken(spec, tmp):
        raise RuntimeError("NetCDF: HDF error")

    w._write_plain = broken


def _csv_disk_full():
    import numpy as np

    def savetxt(fname, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    np.savetxt = savetxt


def _vanishing_folder():
    """The staging folder disappears under the writer (another program removed it)."""
    import shutil

    import numpy as np

    real = np.savetxt

    def savetxt(fname, *a, **k):
        shutil.rmtree(os.path.dirname(fname), ignore_errors=True)
        return real(fname, *a, **k)

    np.savetxt = savetxt


FAULTS = {
    "netcdf on a full disk": (SIMULATE, _netcdf_full_disk, "No space left on device while "
                              "writing r.nc; nothing was written"),
    "netcdf library error": (SIMULATE, _netcdf_library_error, "the NetCDF library could not "
                             "write it"),
    "csv on a full disk": (PROFILE, _csv_disk_full, "No space left on device while writing "
                           "p.csv; nothing was written"),
    "a folder vanishing mid-run": (PROFILE, _vanishing_folder, "No such file or directory "
                                   "while writing p.csv"),
}


@pytest.mark.parametrize("name", list(FAULTS))
def test_a_fault_of_the_machine_is_named_as_such(cli_main, tmp_path, name):
    args, patch, words = FAULTS[name]
    write_case(tmp_path / "case.toml", TINY)
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path, timeout=40, patch=patch)
    no_traceback(out)
    assert out.exit_code == 1, out.describe()
    assert words in out.text, out.describe()
    assert "this is a bug" not in out.text
    after = snapshot(tmp_path)
    assert after == before, (before, after)


def test_a_table_that_is_a_loop_of_links_is_a_fault(cli_main, tmp_path):
    (tmp_path / "loop.csv").symlink_to("loop.csv")
    write_case(tmp_path / "case.toml", case_with({"loads": [{"kind": "table",
                                                             "file": "loop.csv",
                                                             "axis": "x"}]}))
    out = invoke(cli_main, SIMULATE, tmp_path)
    no_traceback(out)
    assert out.exit_code == 1, out.describe()
    assert "loads[0].file" in out.text and "symbolic links" in out.text, out.describe()
    assert "this is a bug" not in out.text


def test_a_pulse_too_short_names_its_duration_quickly(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", case_with({"loads": [
        {"kind": "pulse", "peak": 10.0, "duration": 0.005, "depth": 10.0, "axis": "x"}]}))
    t0 = time.perf_counter()
    out = invoke(cli_main, SIMULATE, tmp_path)
    user_error(out, "loads[0].duration", "solver.dt")
    assert time.perf_counter() - t0 < 10.0


@pytest.mark.parametrize("amplitude, words", [("2", "slope"), ("100", "outside -10 to 10")])
def test_the_stability_amplitude_is_bounded_by_its_option(cli_main, tmp_path, amplitude,
                                                          words):
    write_case(tmp_path / "case.toml", TINY)
    before = snapshot(tmp_path)
    out = invoke(cli_main, ["stability", "case.toml", "--out", "s.csv", "--amplitude",
                            amplitude], tmp_path)
    user_error(out, "--amplitude", words, before=before, after=snapshot(tmp_path))
