"""Answers that say how good they are: the self-check of every run against independent
answers, the m1 = 10 t blow-up, and the warnings a user sees."""

import numpy as np
import pytest
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.app.cli import main

from .conftest import ANCHOR_TOML


def _case(**solver):
    """The last 65 m of a descent to the anchors (where the truncation and the stiff
    conveyance mode concentrate), 10.3 s."""
    return hs.case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=330.0, l_end=395.0, v_max=6.0,
                       a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
        "solver": dict(modes=20, **solver),
    })


def _judged_error(r, ref):
    from hoistsim.analysis.accuracy import judged

    k = judged(ref.time, ref.kin.l, ref.case.hoist.L)
    return np.abs(r.mass_displacement - ref.mass_displacement)[k].max() / np.abs(
        ref.mass_displacement[k]).max()


@pytest.fixture(scope="module")
def runs():
    return {"auto": hs.simulate(_case(), progress=False),
            "tight": hs.simulate(_case(rtol=1e-8), progress=False),
            "more_modes": hs.simulate(_case(), modes=40, progress=False)}


def test_the_time_error_estimate_bounds_the_true_error(runs):
    """The estimate (the run on bisected steps) is of the coarse run; the answer is the
    fine one, so the true error lies below the estimate (measured 2.5e-7 against 7.7e-6)."""
    a, truth = runs["auto"], runs["tight"]
    true = _judged_error(a, truth)
    assert a.accuracy.time_error < a.accuracy.rtol
    assert true <= a.accuracy.time_error


def test_the_truncation_estimate_is_calibrated(runs):
    """Against 40 modes the 20-mode answer is off by what its estimate says, within a
    factor 2 (measured: estimate 6.8e-3, 20 vs 40 modes 6.3e-3)."""
    a, ref = runs["auto"], runs["more_modes"]
    true = _judged_error(a, ref)
    assert 0.5 < a.accuracy.truncation_error / true < 2.0
    assert not a.accuracy.reliable and a.status == "unreliable"
    assert any("raise `solver.modes` (now 20)" in w for w in a.warnings)


def test_heavy_conveyance_reaches_the_anchors(runs):
    """m1 = 10 t: fixed-step Newmark at dt = 0.01 s blows up as the conveyance reaches
    l = L, which the self-check reports as an error; the error-controlled modal solver
    agrees with the direct solver (measured 1.4e-7 in max|Y|)."""
    heavy = _case().replace(hoist=hs.Hoist(rho1=1.8, rho2=1.0, m1=10000.0, L=395.0, T0=3e4))
    with pytest.raises(hs.SolverError, match=r"did not converge \(a blow-up\).*no result"):
        hs.simulate(heavy.replace(solver=heavy.solver.replace(integrator="newmark")),
                    progress=False)
    m = hs.simulate(heavy, progress=False)
    d = hs.simulate(heavy, method="direct", elements=8, progress=False)
    assert np.all(np.isfinite(m.mass_displacement))
    assert _judged_error(m, d) < 1e-4


def test_a_too_coarse_step_is_reported_not_printed_as_a_fact(tmp_path):
    """Newmark at dt = 0.02 s on this case: the self-check is over the tolerance; the CLI
    says so on stderr, naming the setting, and the file records it."""
    case = tmp_path / "c.toml"
    case.write_text(ANCHOR_TOML + """[solver]
modes = 8
dt = 0.02
integrator = "newmark"
""")
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "hoistsim: warning: the estimated time-integration error" in r.stderr
    assert "reduce `solver.dt` (now 0.02 s)" in r.stderr
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds.attrs["reliable"] == 0 and ds.attrs["status"] == "unreliable"
        assert ds.attrs["error_estimate"] > ds.attrs["rtol"]
        assert ds["mass_displacement_error"].attrs["units"] == "m"
        assert "energy_balance_residual" in ds


def test_the_energy_balance_closes_for_a_resolved_run(runs):
    a = runs["auto"]
    assert a.accuracy.energy_balance < 1e-3  # 10 x rtol; measured 1.75e-4
