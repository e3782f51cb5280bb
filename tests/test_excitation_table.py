"""A tabulated head-sheave excitation that ends inside the run (docs/case-file.md).

Outside its table e = 0.  A table that ends off rest makes the head sheave jump or change
its velocity at once: refused, naming the key, the time and the value.  One that comes to
rest is run, its ends are step ends of the integrator, and its answer agrees with the same
excitation given as a table over the whole run.
"""

from __future__ import annotations

import numpy as np
import pytest

import hoistsim as hs
from hoistsim.errors import ParameterError

SYSTEM = {"rho1": 1.8, "rho2": 1.0, "m1": 530.0, "L": 395.0, "T0": 3.0e4}
MOTION = {"profile": "trapezoidal", "l_start": 100.0, "l_end": 130.0, "v_max": 6.0,
          "a_max": 0.75}  # 12.6 s


def _table(path, t, e):
    np.savetxt(path, np.c_[t, e], delimiter=",")
    return {"kind": "table", "file": path.name}


def _case(tmp_path, excitation, modes=8):
    return hs.case_from_dict({"system": SYSTEM, "motion": MOTION, "excitation": excitation,
                              "solver": {"modes": modes}}, base=tmp_path)


def _burst(t):
    """A burst of sway on [2, 6] s that starts and ends at rest (e, de/dt = 0)."""
    s = np.clip((t - 2.0) / 4.0, 0.0, 1.0)
    return 0.01 * np.sin(np.pi * s) ** 4 * np.sin(3.0 * t)


@pytest.mark.parametrize("where, row", [("start", 0), ("end", -1)])
def test_a_table_ending_off_rest_inside_the_run_is_refused(tmp_path, where, row):
    t = np.linspace(2.0, 6.0, 41)
    e = 0.01 * np.sin(2.0 * t) + 0.005  # off rest at both ends
    with pytest.raises(ParameterError) as err:
        _case(tmp_path, _table(tmp_path / "e.csv", t, e))
    msg = str(err.value)
    assert "`excitation.file`" in msg and "t = 2 s" in msg and "e = " in msg
    assert "extend the table over the whole run" in msg


def test_a_table_ending_with_a_velocity_is_refused(tmp_path):
    t = np.linspace(0.0, 6.0, 61)
    e = 0.01 * np.sin(np.pi * t / 6.0)  # e = 0 at t = 6 s, but de/dt = -0.0052 m/s
    with pytest.raises(ParameterError, match=r"t = 6 s with de/dt = -0\.0052"):
        _case(tmp_path, _table(tmp_path / "e.csv", t, e))


def test_refused_from_the_command_line_with_exit_2(tmp_path):
    from click.testing import CliRunner

    from hoistsim.app.cli import main

    t = np.linspace(2.0, 6.0, 41)
    _table(tmp_path / "e.csv", t, 0.01 * np.cos(t))
    (tmp_path / "c.toml").write_text(
        "[system]\n" + "".join(f"{k} = {v}\n" for k, v in SYSTEM.items())
        + "[motion]\n" + "".join(f"{k} = {v!r}\n".replace("'", '"') for k, v in MOTION.items())
        + '[excitation]\nkind = "table"\nfile = "e.csv"\n[solver]\nmodes = 6\n')
    res = CliRunner().invoke(main, ["simulate", str(tmp_path / "c.toml"), "--out",
                                    str(tmp_path / "r.nc")])
    assert res.exit_code == 2, res.output
    assert "excitation.file" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "r.nc").exists()


def test_a_table_at_rest_runs_with_its_ends_as_step_ends(tmp_path):
    """The burst on [2, 6] s tabulated on its own span (zero outside) gives the answer of
    the same burst tabulated over the whole run, and the integrator steps on its ends."""
    t_short = np.linspace(1.5, 6.5, 201)
    t_long = np.linspace(0.0, 12.7, 509)
    short = _case(tmp_path, _table(tmp_path / "short.csv", t_short, _burst(t_short)))
    long = _case(tmp_path, _table(tmp_path / "long.csv", t_long, _burst(t_long)))
    assert set(short.excitation.breakpoints()) == {1.5, 6.5}
    r_short = hs.simulate(short, progress=False, method="modal", rtol=1e-6)
    r_long = hs.simulate(long, progress=False, method="modal", rtol=1e-6)
    steps = r_short.trajectory.steps
    assert np.min(np.abs(steps - 1.5)) < 1e-9 and np.min(np.abs(steps - 6.5)) < 1e-9
    Y_s, Y_l = r_short.mass_displacement, r_long.mass_displacement
    assert np.max(np.abs(Y_s)) > 1e-4  # the burst moves the conveyance
    assert np.max(np.abs(Y_s - Y_l)) < 2e-3 * np.max(np.abs(Y_l))
