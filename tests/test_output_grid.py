"""The output grid is the one it names: samples at exact multiples of solver.dt, and t_end."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from hoistsim.analysis.energy import EnergyHistory, _derivative
from hoistsim.app.cli import main
from hoistsim.model.motion import grid_spacing, time_grid

from .conftest import PAPER_TOML

#: the paper's case on 4 modes, its end at ``t_end`` [s] (the 20-mode example, edited)
CASE = PAPER_TOML.read_text().replace("modes = 20      # the paper's",
                                      "modes = 4\nt_end = {t_end}")


@pytest.mark.parametrize("t_end, dt, n_uniform", [(85.8335, 0.01, 8583), (73.0, 0.01, 7300),
                                                   (1.0, 0.3, 3), (0.1, 0.1, 1)])
def test_samples_fall_on_exact_multiples_of_the_interval_and_at_the_end(t_end, dt, n_uniform):
    t = time_grid(t_end, dt)
    assert t[0] == 0.0 and t[-1] == t_end
    k = np.arange(n_uniform + 1)
    assert np.array_equal(t[: n_uniform + 1], k * dt) or np.allclose(
        t[: n_uniform + 1], k * dt, rtol=0.0, atol=1e-12 * t_end)
    assert t.size == n_uniform + 1 + (t_end - n_uniform * dt > 1e-9 * dt)
    assert np.all(np.diff(t) > 0.0)


def test_a_run_of_85_83_s_has_a_sample_at_exactly_10_s():
    t = time_grid(85.8335, 0.01)
    assert np.any(t == 10.0)  # 1000 * 0.01 is 10.0 in floating point
    assert grid_spacing(t) == "every 0.01 s, the last 0.0035 s"
    assert grid_spacing(time_grid(73.0, 0.01)) == "every 0.01 s"


def test_simulate_writes_the_grid_it_states(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text(CASE.format(t_end=20.0035))
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out), "--csv"])
    assert r.exit_code == 0, r.output
    assert "2002 samples every 0.01 s, the last 0.0035 s" in r.output
    with xr.open_dataset(out) as ds:
        t = ds.time.values
    assert t[-1] == 20.0035 and np.any(t == 10.0) and np.any(t == 20.0)
    csv = np.loadtxt(out.with_suffix(".csv"), delimiter=",", skiprows=1, usecols=0)
    np.testing.assert_allclose(csv, t, rtol=1e-10, atol=0.0)  # the same samples (10 digits)


def _exact(t, w=2.0):
    zero = np.zeros_like(t)
    parts = {f.name: zero for f in dataclasses.fields(EnergyHistory)}
    parts.update(time=t, energy=1.0 - np.cos(w * t), energy_rate=w * np.sin(w * t))
    return EnergyHistory(**parts)


def test_a_shorter_last_interval_keeps_the_energy_check_fourth_order():
    """E = 1 − cos 2t and its exact rate: the balance closes as well on a grid with a
    0.0035 s last interval as on the uniform one (the rule is fourth order on every
    interval, not second where the spacing changes), and dE/dt by differences too."""
    uniform, short = time_grid(20.0, 0.05), time_grid(20.0035, 0.05)
    r_u = np.abs(_exact(uniform).balance_residual).max()
    r_s = np.abs(_exact(short).balance_residual).max()
    assert r_s < 1.5 * r_u and r_u < 1e-6
    for t in (uniform, short):
        err = np.abs(_derivative(np.sin(3 * t), t) - 3 * np.cos(3 * t)).max()
        assert err < 4e-4  # one-sided at the ends: h⁴ |y⁽⁵⁾| / 5 = 3.0e-4, fourth order
    # and it halves like h^4
    coarse, fine = time_grid(20.0035, 0.04), time_grid(20.0035, 0.02)
    e_c = np.abs(_derivative(np.sin(3 * coarse), coarse) - 3 * np.cos(3 * coarse)).max()
    e_f = np.abs(_derivative(np.sin(3 * fine), fine) - 3 * np.cos(3 * fine)).max()
    assert e_c / e_f > 12.0
