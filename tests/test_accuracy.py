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


@pytest.mark.slow
def test_the_time_error_estimate_bounds_the_true_error(runs):
    """The estimate (the run on bisected steps) is of the coarse run; the answer is the
    fine one, so the true error lies below the estimate (measured 2.5e-7 against 7.7e-6)."""
    a, truth = runs["auto"], runs["tight"]
    true = _judged_error(a, truth)
    assert a.accuracy.time_error < a.accuracy.rtol
    assert true <= a.accuracy.time_error


@pytest.mark.slow
def test_the_truncation_estimate_is_calibrated(runs):
    """Against 40 modes the 20-mode answer is off by what its estimate says, within a
    factor 2 (measured: estimate 6.8e-3, 20 vs 40 modes 6.3e-3)."""
    a, ref = runs["auto"], runs["more_modes"]
    true = _judged_error(a, ref)
    assert 0.5 < a.accuracy.truncation_error / true < 2.0
    assert not a.accuracy.reliable and a.status == "unreliable"
    assert any("raise `solver.modes` (now 20)" in w for w in a.warnings)


@pytest.mark.slow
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


@pytest.mark.slow
def test_the_energy_balance_closes_for_a_resolved_run(runs):
    a = runs["auto"]
    assert a.accuracy.energy_balance < 1e-3  # 10 x rtol; measured 1.75e-4


@pytest.mark.parametrize("method", ["auto", "modal", "direct"])
def test_a_conveyance_held_at_the_anchors_is_not_a_blow_up(method, tmp_path):
    """Standing at l = L the guides pin the conveyance: Y is round-off (1e-11 m).  Its errors
    are judged against what counts as zero (atol), not against max|Y| ~ 0: no warning of the
    sway, no 'blow-up', and method = auto keeps the modal answer.  The rope, excited at the
    sheave, still carries energy, whose error is its own (20 modes: claimed 1.8e-3 against
    a true 6.7e-4 from 64 elements at rtol 1e-8, which the energy's warning states)."""
    case = tmp_path / "held.toml"
    case.write_text(
        "[system]\nrho1 = 1.8\nrho2 = 1.0\nm1 = 530.0\nL = 395.0\nT0 = 3.0e4\n"
        "[motion]\nprofile = \"stationary\"\nl_start = 395.0\nduration = 3.0\n"
        "[excitation]\nkind = \"sine\"\namplitude = 0.02\nfrequency = 3.141592653589793\n")
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(tmp_path / "h.nc"),
                                  "--method", method])
    assert r.exit_code == 0, r.output
    assert "conveyance's sway" not in r.output and "blow-up" not in r.output
    res = hs.simulate(hs.load_case(case), method=method, progress=False)
    assert res.accuracy.time_error <= res.accuracy.rtol
    assert res.accuracy.truncation_error <= res.accuracy.rtol
    assert all("energy" in w for w in res.warnings)
    assert np.abs(res.mass_displacement).max() < 1e-8
    if method == "auto":
        assert res.settings["method"] == "modal"


def test_errors_are_relative_to_the_larger_of_the_sway_and_what_counts_as_zero():
    from hoistsim.analysis.accuracy import relative_error, sway_floor

    hoist = hs.Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4)
    t, l = np.linspace(0.0, 1.0, 11), np.full(11, 200.0)
    Y, err = np.full(11, 1e-3), np.full(11, 1e-6)
    assert relative_error(t, l, hoist, Y, err) == pytest.approx(1e-3)
    assert relative_error(t, l, hoist, Y, err, floor=1e-2) == pytest.approx(1e-4)
    assert relative_error(t, l, hoist, Y, err, floor=1e-4) == pytest.approx(1e-3)
    case = _case()
    kin = case.time_grid()
    from hoistsim.model.initial import InitialState
    from hoistsim.model.kinematics import Prescribed

    k = Prescribed(case.motion, case.excitation, ())(kin)
    s = case.solver
    # default: rtol/10 of the 20 mm excitation, divided by rtol: 2 mm
    assert sway_floor(s, case.hoist, k, InitialState()) == pytest.approx(2e-3)
    assert sway_floor(s.replace(atol=1e-6), case.hoist, k, InitialState()) == pytest.approx(
        1e-6 / s.rtol)


@pytest.mark.slow
def test_the_smaller_basis_takes_the_steps_of_the_full_one():
    """The run on 2/3 of the modes (the truncation estimate) replays the full run's steps
    instead of choosing its own: the same steps, and the same Y as when it chooses them, to
    within the time tolerance."""
    from hoistsim.model.kinematics import Prescribed
    from hoistsim.solvers.modal.solver import ModalModel

    case = _case()
    pres = Prescribed(case.motion, case.excitation, ())
    kin = pres(case.time_grid())
    full = ModalModel(case.hoist, kin, case.solver, case.initial, pres, estimate=True)
    traj = full.integrate()
    assert traj.steps is not None and traj.steps.size > 50
    small = ModalModel(case.hoist, kin, case.solver.replace(modes=13), case.initial, pres,
                       estimate=False)
    replayed, own = small.integrate(steps=traj.steps), small.integrate()
    np.testing.assert_array_equal(replayed.steps, traj.steps)
    assert replayed.integrator["steps"] == traj.steps.size - 1
    assert own.steps.size != traj.steps.size  # it would have chosen others
    Y1, Y2 = small.mass_displacement(replayed), small.mass_displacement(own)
    assert np.abs(Y1 - Y2)[kin.time < kin.time[-1] - 0.1].max() < 1e-4 * np.abs(Y2).max()


def test_a_warning_says_what_the_error_is_relative_to():
    """Relative to max|Y| normally; to atol/rtol when that is larger, and the warning says so
    (not "of its largest value", which would then be false)."""
    from hoistsim.analysis.accuracy import assess

    hoist = hs.Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4)
    s = _case().solver
    t, l = np.linspace(0.0, 1.0, 11), np.full(11, 200.0)
    big = assess(t, l, hoist, np.full(11, 1.0), np.full(11, 1e-3), None, None, s, floor=1e-3)
    assert "1e-03 of its largest value" in big.warnings[0].replace("0.001", "1e-03")
    small = assess(t, l, hoist, np.full(11, 1e-4), np.full(11, 1e-6), None, None, s,
                   floor=2e-3)
    assert small.time_error == pytest.approx(5e-4)
    assert "atol/rtol = 0.002 m" in small.warnings[0] and "largest value, 0.0001 m" in \
        small.warnings[0]


@pytest.mark.slow
def test_the_samples_no_accuracy_is_claimed_for_are_marked_in_the_netcdf():
    """The last 0.1 s before the guide anchors (l = L: the guide spring unbounded, where
    solvers and versions disagree by a factor of 4 in E at the final instant) carry
    accuracy_claimed = 0; every other sample 1, and a run that stops short of the anchors
    is claimed throughout."""
    case = _case()
    ds = hs.simulate(case, progress=False).to_xarray()
    claimed, t = ds["accuracy_claimed"].values, ds["time"].values
    assert ds["accuracy_claimed"].attrs["units"] == "1"
    assert np.array_equal(claimed == 0, t > t[-1] - 0.1 + 1e-9)
    short = hs.case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=330.0, l_end=390.0, v_max=6.0,
                       a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
        "solver": dict(modes=20)})
    assert hs.simulate(short, progress=False).to_xarray()["accuracy_claimed"].values.all()


def _mid_shaft(**solver):
    """10 m of travel mid-shaft (l = 100 -> 110 m), 7.7 s."""
    return hs.case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=100.0, l_end=110.0, v_max=2.0,
                       a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
        "solver": solver,
    })


@pytest.mark.parametrize("modes", [1, 2])
def test_too_few_modes_to_estimate_their_truncation_say_so(modes):
    """On 1 or 2 modes there is no smaller run to compare with: the answer (1 mode: 38 %
    below the direct solver's max|Y| on this hoist) carries no truncation estimate, so it
    is not reliable and the warning names solver.modes (before: silent, and the only
    warning, on the energy, advised a lower rtol, which changed nothing)."""
    r = hs.simulate(_mid_shaft(modes=modes), method="modal", progress=False)
    ref = hs.simulate(_mid_shaft(elements=16), method="direct", progress=False)
    assert r.accuracy.truncation_error is None and not r.accuracy.reliable
    assert any("raise `solver.modes` (now " + str(modes) in w for w in r.warnings)
    if modes == 1:
        off = 1 - np.abs(r.mass_displacement).max() / np.abs(ref.mass_displacement).max()
        assert off > 0.2  # the warning is needed: far off
    enough = hs.simulate(_mid_shaft(modes=3), method="modal", progress=False)
    assert enough.accuracy.truncation_error is not None


def test_a_single_element_says_its_discretisation_is_not_estimated():
    r = hs.simulate(_mid_shaft(modes=2, method="direct", elements=1), progress=False)
    assert not r.accuracy.reliable
    assert any("raise `solver.elements` (now 1) to 2 or more" in w for w in r.warnings)


def test_advice_at_the_floor_of_rtol_does_not_ask_for_a_lower_rtol():
    """At rtol = 1e-10, the smallest allowed, a warning cannot advise a lower rtol (which
    would be refused): it says this is the floor."""
    r = hs.simulate(_mid_shaft(modes=6, rtol=1e-10), method="modal", progress=False)
    assert r.warnings and not any("lower `solver.rtol`" in w for w in r.warnings)
    assert any("near the floor of round-off" in w for w in r.warnings)


@pytest.mark.slow
def test_the_claimed_energy_error_bounds_the_true_one(tmp_path):
    """The energy's own estimate (the coarser run's and the smaller basis' energies against
    the answer's) against a reference (64 elements, rtol 1e-8) on the rope excited at the
    sheave above a conveyance held at the anchors: measured claims 2.7x, 2.4x, 3.1x the
    true 6.7e-4, 8.9e-5, 8.0e-5 — within [true/1.5, 10 true], as issue 24 asks."""
    case = tmp_path / "held.toml"
    case.write_text(
        "[system]\nrho1 = 1.8\nrho2 = 1.0\nm1 = 530.0\nL = 395.0\nT0 = 3.0e4\n"
        "[motion]\nprofile = \"stationary\"\nl_start = 395.0\nduration = 3.0\n"
        "[excitation]\nkind = \"sine\"\namplitude = 0.02\nfrequency = 3.141592653589793\n")
    c = hs.load_case(case)
    ref = hs.simulate(c, method="direct", elements=64, rtol=1e-8, progress=False).energy.energy
    for kw in (dict(method="modal"), dict(method="modal", modes=40), dict(method="direct")):
        r = hs.simulate(c, progress=False, **kw)
        true = np.abs(r.energy.energy - ref).max() / ref.max()
        assert true / 1.5 <= r.accuracy.energy_error <= 10.0 * true, kw
        assert r.to_xarray().attrs["energy_error"] == r.accuracy.energy_error
