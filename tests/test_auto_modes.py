"""``[solver] modes = "auto"``: the basis size chosen from ``rtol`` (docs/theory.md §11.2).

The first run on 20 modes estimates its truncation error from the run on 2/3 of them; when
that exceeds ``rtol`` the size the n^-2 rate predicts for ``rtol/2`` is run instead, up to
``MAX_AUTO_MODES``; beyond that the first run is kept and the warning says how many modes
the tolerance would need.
"""

import dataclasses

import numpy as np
import pytest
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.app.cli import main
from hoistsim.solvers.settings import AUTO_MODES, MAX_AUTO_MODES

from .conftest import ANCHOR_TOML


def _paper(**solver):
    c = hs.load_case("examples/paper_20_modes.toml")
    return c.replace(solver=dataclasses.replace(c.solver, **solver))


def test_auto_is_the_default_and_starts_from_twenty():
    s = hs.SolverSettings()
    assert s.modes == "auto" and s.auto_modes and s.n_modes == AUTO_MODES
    assert hs.SolverSettings(modes=7).n_modes == 7 and not hs.SolverSettings(modes=7).auto_modes


@pytest.mark.parametrize("bad", ["many", "Auto", 0, 2.5, True])
def test_a_bad_modes_value_names_the_key_and_the_choices(bad):
    with pytest.raises(hs.ParameterError, match=r"`solver.modes`"):
        hs.SolverSettings(modes=bad)


@pytest.mark.slow
def test_auto_grows_the_basis_until_the_truncation_meets_rtol():
    """The first 30 s of the paper's descent at rtol = 5e-6: 20 modes are off by 7.4e-6
    against 64 modes (estimate 1.5e-5 at the slow rate, over rtol); "auto" runs a second
    basis, measures the rate from the two, and meets rtol against the reference."""
    c = _paper(modes="auto", t_end=30.0, rtol=5e-6)
    auto = hs.simulate(c, progress=False)
    twenty = hs.simulate(c, modes=20, progress=False)
    ref = hs.simulate(c, modes=64, rtol=1e-7, progress=False)
    scale = np.abs(ref.mass_displacement).max()

    def err(r):
        return np.abs(r.mass_displacement - ref.mass_displacement).max() / scale

    assert twenty.accuracy.truncation_error > c.solver.rtol and err(twenty) > c.solver.rtol
    assert AUTO_MODES < auto.settings["modes"] <= MAX_AUTO_MODES
    assert auto.settings["modes_choice"].startswith('"auto": ')
    assert auto.accuracy.reliable and auto.accuracy.truncation_error <= c.solver.rtol
    assert err(auto) <= c.solver.rtol
    assert auto.q.shape[1] == auto.settings["modes"]


def test_auto_keeps_twenty_modes_when_they_are_enough():
    """The first 20 s of the paper's descent: estimate 4e-6 against rtol = 1e-4."""
    r = hs.simulate(_paper(modes="auto", t_end=20.0), progress=False)
    assert r.settings["modes"] == AUTO_MODES and r.accuracy.reliable
    assert r.settings["modes_choice"] == f'"auto": {AUTO_MODES}'


def test_auto_says_what_the_tolerance_would_need_beyond_its_cap(tmp_path):
    """The last 65 m of a descent to the anchors: the truncation concentrates there and
    falls as n^-2, so 1e-4 would need far more than MAX_AUTO_MODES modes; the run stays on
    20 and the warning, on stderr and in the file, says so and names the key."""
    case = tmp_path / "anchor.toml"
    case.write_text(ANCHOR_TOML)
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out), "--method", "modal"])
    assert r.exit_code == 0, r.output
    assert f'now "auto", which stops at {MAX_AUTO_MODES}: ' in r.stderr
    assert "use method = \"direct\"" in r.stderr
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds.sizes["mode"] == AUTO_MODES
        assert ds.attrs["reliable"] == 0
        assert "stops at" in ds.attrs["solver_modes_choice"]
        words = ds.attrs["solver_modes_choice"].split(": ")[1].split()
        fewest, slowest = int(words[0]), int(words[2])
        # the range follows the fast and the slow rate from the run's own difference to
        # 13 modes: even n^-4 would need more than the cap, so no second run is spent
        est = ds.attrs["truncation_error"]  # at the slow rate n^-2
        d = est * ((20 / 13) ** 2 - 1)
        assert slowest == pytest.approx(AUTO_MODES * np.sqrt(est / 0.5e-4), rel=0.05)
        fast = d / ((20 / 13) ** 4 - 1)
        assert fewest == pytest.approx(AUTO_MODES * (fast / 0.5e-4) ** 0.25, rel=0.05)
        assert MAX_AUTO_MODES < fewest < slowest


def test_cli_modes_takes_a_number_or_auto(tmp_path):
    bad = CliRunner().invoke(main, ["simulate", "examples/paper_20_modes.toml", "--out",
                                    str(tmp_path / "r.nc"), "--modes", "lots"])
    assert bad.exit_code == 2 and "is not a whole number >= 1 or \"auto\"" in bad.output
    assert not (tmp_path / "r.nc").exists()


def test_case_file_modes_must_be_a_number_or_auto(tmp_path):
    text = open("examples/paper_20_modes.toml").read().replace("modes = 20", 'modes = "lots"')
    case = tmp_path / "c.toml"
    case.write_text(text)
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(tmp_path / "r.nc")])
    assert r.exit_code == 2
    assert "`solver.modes` = 'lots' must be a whole number or \"auto\"" in r.output


@pytest.mark.parametrize("p", [2.0, 2.7, 3.5, 4.0])
def test_the_rate_fit_recovers_an_algebraic_rate(p):
    from hoistsim.analysis.auto_modes import fitted_rate

    def d(m, n):
        return m**-p - n**-p

    assert fitted_rate(13, 20, d(13, 20), 20, 30, d(20, 30)) == pytest.approx(p, abs=1e-9)


def test_the_rate_fit_is_clipped_to_the_measured_range():
    from hoistsim.analysis.auto_modes import FAST_RATE, SLOW_RATE, fitted_rate

    def d(p, m, n):
        return m**-p - n**-p

    assert fitted_rate(13, 20, d(1.0, 13, 20), 20, 30, d(1.0, 20, 30)) == SLOW_RATE
    assert fitted_rate(13, 20, d(6.0, 13, 20), 20, 30, d(6.0, 20, 30)) == FAST_RATE
    assert fitted_rate(13, 20, 1e-3, 20, 30, 0.0) == SLOW_RATE  # no second difference


def test_an_explicit_quadrature_caps_auto():
    """30 Gauss points integrate (30 − 12)/2 = 9 modes exactly: below the first run's 20, so
    "auto" keeps its first run rather than a larger basis on too few points."""
    c = _paper(modes="auto", t_end=30.0, rtol=5e-6, quadrature=30, method="modal")
    r = hs.simulate(c, progress=False)  # modal: "auto" would hand the run over
    assert r.settings["modes"] == AUTO_MODES
    assert "which stops at 9" in r.settings["modes_choice"]
