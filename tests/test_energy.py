"""Energy, its rate of change, and the stability study."""

from dataclasses import replace

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.stability import stability
from hoistsim.app.cli import main

from .conftest import PAPER_TOML


@pytest.fixture(scope="module")
def short_cases():
    """The paper's case for 40 s (lowering to 215 m) and its hoisting counterpart."""
    case = hs.load_case(PAPER_TOML)
    low = replace(case, solver=replace(case.solver, t_end=40.0))
    up = replace(low, motion=case.motion.reversed())
    return {"lowering": low, "hoisting": up}


@pytest.mark.parametrize("direction,pointwise,closure", [
    ("lowering", 5e-4, 2e-4),  # measured 6.4e-5, 3.0e-5
    pytest.param("hoisting", 2e-3, 1e-3,  # measured 3.5e-4, 5.6e-4 (docs/verification.md §5)
                 marks=pytest.mark.slow),
])
def test_direct_energy_rate_matches_the_derivative_of_the_energy(short_cases, direction,
                                                                 pointwise, closure):
    """The corrected control-volume rate is dE/dt of the direct solution.

    Integrated, the balance E(t) = E(0) + ∫ dE/dt + corner jumps closes to 1e-3 of max E;
    pointwise, against fourth-order differences, to 1e-3 of max|dE/dt| at Δt = 0.01 s over
    the first 40 s (measured 6.4e-5 lowering, 3.5e-4 hoisting).  (The energy of the
    spectral-element field is its exact quadratic form: a global Gauss rule, inexact for a
    slope with kinks at the element boundaries, made the hoisting check 17 % off.)
    """
    from scipy.integrate import cumulative_trapezoid

    r = hs.simulate(short_cases[direction], method="direct", elements=12, progress=False)
    E = r.energy
    ok = E.smooth
    S = np.abs(E.energy_rate_numeric[ok]).max()
    assert np.abs(E.energy_rate - E.energy_rate_numeric)[ok].max() < pointwise * S
    closed = E.energy[0] + cumulative_trapezoid(E.energy_rate, r.time, initial=0.0)
    closed += np.cumsum(E.corner_jump)
    assert np.abs(E.energy - closed).max() < closure * E.energy.max()
    # the printed Eq. (29) is no derivative of the energy (measured 0.69, 1.05 of max|dE/dt|)
    assert np.abs(E.energy_rate_paper - E.energy_rate_numeric)[ok].max() > 0.2 * S


@pytest.mark.slow
@pytest.mark.parametrize("direction", ["lowering", "hoisting"])
def test_modal_energy_rate_and_energy(short_cases, direction):
    """The modal field: E equals the direct solver's to 2e-3 of max E (measured 3.0e-4
    lowering, 2.7e-4 hoisting), and its rate — with the head-sheave pull from the weak form
    tested with 1 − x/l, not from the slope of a truncated series — is dE/dt to 2e-3 of
    max|dE/dt| (measured 3.4e-4 lowering, 7.0e-4 hoisting)."""
    m = hs.simulate(short_cases[direction], progress=False).energy
    d = hs.simulate(short_cases[direction], method="direct", elements=12,
                           progress=False).energy
    assert np.abs(m.energy - d.energy).max() < 2e-3 * d.energy.max()
    ok = m.smooth
    S = np.abs(m.energy_rate_numeric[ok]).max()
    assert np.abs(m.energy_rate - m.energy_rate_numeric)[ok].max() < 2e-3 * S


def test_energy_jumps_at_the_corners_of_a_trapezoid(short_cases):
    """Where a jumps, T1 ∝ (g − a) jumps and E jumps by −(Δa/2)∫[m1 + ρ1(l − x)] y_x² dx."""
    r = hs.simulate(short_cases["lowering"], method="direct", elements=12, progress=False)
    E = r.energy
    k = np.flatnonzero(E.corner_jump)
    assert list(r.time[k]) == [8.0]  # the end of the acceleration phase
    dt = r.time[1] - r.time[0]
    observed = E.energy[k] - E.energy[k - 1] - 0.5 * (E.energy_rate[k] + E.energy_rate[k - 1]) * dt
    # measured 6.1 % off: the trapezoidal rule for the rate over the step that holds the jump
    np.testing.assert_allclose(observed, E.corner_jump[k], rtol=0.1)


@pytest.mark.parametrize("method,initial,drift", [
    ("modal", 3e-6, 5e-14),  # measured 5.6e-7 (the sine projected on 20 modes), 4.7e-15
    ("direct", 2e-12, 1e-12),  # measured 2.4e-13, 9.2e-14
])
@pytest.mark.parametrize("integrator,loss", [("newmark", None), ("auto", 5e-6)])
def test_stationary_free_energy_is_conserved(method, initial, drift, integrator, loss):
    """No motion, no excitation: E is its initial value for all time.

    Average-acceleration Newmark conserves the discrete energy of a constant (M, K) exactly,
    so E drifts only by round-off; the L-stable Radau IIA of ``auto`` loses a little of the
    unresolved high modes' energy, within its tolerance (measured 7.9e-7 modal, 2.6e-7
    direct at rtol 1e-4).  (Its rate, every term of which carries v, a or a
    derivative of ke, is identically zero here and tests nothing.)  E(0) is the strain
    energy of y = A sin(πx/l): ½ g (Aπ/l)² (m1 l/2 + rho1 l²/4), with Y = 0 (no guide term).
    """
    from hoistsim.app.casefile import case_from_dict

    case = case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="stationary", l_start=150.0, duration=20.0),
        "initial": dict(kind="sine", amplitude=0.01),
        "solver": dict(dt=0.01, integrator=integrator),
    })
    h, l, A = case.hoist, 150.0, 0.01
    E0 = 0.5 * h.g * (A * np.pi / l) ** 2 * (h.m1 * l / 2 + h.rho1 * l**2 / 4)
    E = hs.simulate(case, method=method, progress=False).energy.energy
    assert E[0] == pytest.approx(E0, rel=initial)
    assert np.abs(E / E[0] - 1).max() < (drift if loss is None else loss)


def test_paper_formulation_has_no_energy():
    case = replace(hs.load_case(PAPER_TOML), solver=replace(hs.load_case(PAPER_TOML).solver,
                                                            t_end=5.0))
    r = hs.simulate(case, formulation="paper", progress=False)
    assert r.energy is None
    assert not any(name.startswith("energy") for name in r.to_xarray().data_vars)
    with pytest.raises(hs.ParameterError, match=r"`solver.formulation` = \"paper\": the printed"):
        hs.stability(case.replace(solver=case.solver.replace(formulation="paper")))


@pytest.mark.slow
def test_stability_of_the_paper_case():
    """Hoisting pumps energy in (dE/dt > 0 nearly always); lowering drains it early and is
    pumped by the stiffening guides late in the descent (the paper's verdict fails there)."""
    s = stability(hs.load_case(PAPER_TOML), progress=False, dt=0.02)
    low, up = s.directions
    assert (low.direction, up.direction) == ("lowering", "hoisting")
    assert up.verdict == "unstable" and up.energy_end > 5 * up.energy_start
    # the 5 m rope's energy drains through the sheave (E(60 s) = 0.035 E(0), measured); the
    # stiffening guides pump the conveyance mode late (its energy grows like its frequency)
    E, t = low.history.energy, low.history.time
    assert low.verdict == "mixed" and E[np.searchsorted(t, 60.0)] < 0.1 * low.energy_start
    assert low.work_top_flux < 0 and low.work_guide > 0.5 * abs(low.work_top_flux)
    t = low.history.time
    late = t > 60.0
    assert np.mean(low.history.energy_rate[late] > 0) > 0.5  # the late descent gains energy


@pytest.mark.slow
def test_stability_cli_table(tmp_path):
    case = tmp_path / "short.toml"
    case.write_text(PAPER_TOML.read_text().replace("dt = 0.01", "dt = 0.02\nt_end = 30.0"))
    out = tmp_path / "s.csv"
    r = CliRunner().invoke(main, ["stability", str(case), "--out", str(out), "--plot",
                                  str(tmp_path / "figs")])
    assert r.exit_code == 0, r.output
    lines = out.read_text().splitlines()
    assert lines[0].startswith(
        "direction,fraction_energy_rate_negative,energy_start,energy_end,verdict")
    assert [x.split(",")[0] for x in lines[1:]] == ["lowering", "hoisting"]
    # each direction names the solver behind its verdict and that run's estimated error
    header = lines[0].split(",")
    assert header[-3:] == ["reliable", "method", "error_estimate"]
    for row in lines[1:]:
        cells = dict(zip(header, row.split(","), strict=True))
        assert cells["method"] in ("modal", "direct")
        assert 0.0 <= float(cells["error_estimate"]) < 1.0
    # a table that merely looks like an earlier version of ours is no proof that hoistsim
    # wrote it (docs/reliability.md §1.1): kept, unless --overwrite
    old = ",".join(header[:-2]) + "\nlowering,0.5,1,1,stable,1,0,0,0,0.5,1\n"
    out.write_text(old)
    again = CliRunner().invoke(main, ["stability", str(case), "--out", str(out)])
    assert again.exit_code == 2 and "--overwrite" in again.output, again.output
    assert out.read_text() == old
    again = CliRunner().invoke(main, ["stability", str(case), "--out", str(out),
                                      "--overwrite"])
    assert again.exit_code == 0, again.output
    assert out.read_text().splitlines()[0] == lines[0]
    ds = xr.open_dataset(tmp_path / "s.nc")
    assert ds["energy_rate"].dims == ("direction", "time") and ds["energy"].attrs["units"] == "J"
    ds.close()
    assert (tmp_path / "figs" / "fig8.png").exists()
    assert "lowering" in r.stdout and "hoisting" in r.stdout


def test_simulate_netcdf_has_energy_variables(tmp_path):
    case = tmp_path / "short.toml"
    case.write_text(PAPER_TOML.read_text().replace("dt = 0.01", "dt = 0.02\nt_end = 10.0"))
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out), "--modes", "6"])
    assert r.exit_code == 0, r.output
    ds = xr.open_dataset(out)
    for name, unit in (("energy", "J"), ("energy_rate", "W"), ("energy_rate_numeric", "W"),
                       ("energy_rate_paper", "W"), ("energy_rate_top_flux", "W"),
                       ("energy_rate_jerk", "W"), ("energy_rate_guide", "W")):
        assert ds[name].attrs["units"] == unit and ds[name].dims == ("time",)
    ds.close()


def test_the_quadrature_error_estimate_bounds_the_balance_of_an_exact_rate():
    """E = 1 − cos ωt with its exact rate ω sin ωt: the balance's residual is the quadrature
    of dE/dt alone, and `quadrature_error` (the balance on every other sample) bounds it
    within a factor 2 at every step size while both fall like h⁴ (measured ratios
    1.61, 1.37, 1.12; the residual falls 21.6× and 17.8× per halving: fourth order on every
    interval, the ends too)."""
    import dataclasses

    from hoistsim.analysis.energy import EnergyHistory

    def history(h, w=2.0, t_end=20.0):
        t = np.arange(0.0, t_end + h / 2, h)
        zero = np.zeros_like(t)
        parts = {f.name: zero for f in dataclasses.fields(EnergyHistory)}
        parts.update(time=t, energy=1.0 - np.cos(w * t), energy_rate=w * np.sin(w * t))
        return EnergyHistory(**parts)

    residuals = []
    for h in (0.15, 0.075, 0.0375):
        e = history(h)
        res = np.abs(e.balance_residual).max()
        assert res <= e.quadrature_error.max() <= 2.0 * res
        residuals.append(res)
    assert residuals[0] / residuals[1] > 14.0 and residuals[1] / residuals[2] > 14.0


@pytest.mark.parametrize("basis", ["true", "amm"])
def test_contracted_field_equals_the_formed_derivatives(basis):
    """The energy's field (U q̇ + DU q, U_x q, U q̈ + 2 DU q̇ + D²U q) contracted before the
    derivatives are formed equals the sums over the formed D U/Dt, D²U/Dt² of the matrices."""
    from hoistsim.model.kinematics import Prescribed
    from hoistsim.model.modes import gauss_legendre
    from hoistsim.solvers.modal.basis import _WeakForm
    from hoistsim.solvers.modal.solver import make_basis

    case = hs.load_case(PAPER_TOML)
    t = np.linspace(0.0, 73.0, 37)
    kin = Prescribed(case.motion, case.excitation, ())(t)
    b = make_basis(case.hoist, 12, None, basis)
    theta = b.phases(kin)
    xi = np.concatenate([[0.0], gauss_legendre(30)[0], [1.0]])
    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.standard_normal((t.size, 12)) for _ in range(3))
    got = b.field(kin, xi, theta, q, qd, qdd)
    ref = _WeakForm.field(b, kin, xi, theta, q, qd, qdd)
    for g, r in zip(got, ref, strict=True):
        assert np.allclose(g, r, rtol=1e-11, atol=1e-11 * np.abs(r).max())


@pytest.mark.parametrize("n", [6, pytest.param(20, marks=pytest.mark.slow)])
def test_energy_rule_integrates_the_field_to_round_off(n):
    """The modal energy is integrated on 2n + 12 Gauss points: the kinetic and strain
    energies and the head-sheave pull agree with a 128-point rule to round-off."""
    from hoistsim.model.modes import gauss_legendre
    from hoistsim.solvers.modal.solver import _modal_field

    case = hs.load_case(PAPER_TOML)
    case = replace(case, solver=replace(case.solver, t_end=20.0, modes=n))
    r = hs.simulate(case, method="modal", progress=False)
    m, tr, h, kin = r.model, r.trajectory, case.hoist, r.kin
    e = m.energy_terms(tr)
    xi, w = gauss_legendre(128)
    V, yx, F0, _, _, _ = _modal_field(m, tr, xi, w)
    W = kin.l[:, None] * w[None, :]
    T = h.tension(kin.l[:, None] * xi[None, :], kin.l[:, None], kin.a[:, None])
    for got, ref in ((e.kinetic_rope, 0.5 * h.rho1 * np.sum(W * V**2, axis=1)),
                     (e.strain_rope, 0.5 * np.sum(W * T * yx**2, axis=1)), (e.top_pull, F0)):
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()


def _hoist_at(motion):
    return hs.case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": motion, "excitation": {"kind": "none"},
        "solver": {"modes": 6, "rtol": 0.01}})


def test_stability_of_a_stationary_hoist_is_one_neutral_run():
    """A hoist that does not move conserves the energy of its free vibration: one run (its
    reverse is itself), called "stationary", verdict "neutral" (before: two runs both
    called "hoisting", and dE/dt = 0 read as "unstable", reliable)."""
    res = stability(_hoist_at(dict(profile="stationary", l_start=100.0, duration=3.0)),
                    progress=False)
    (d,) = res.directions
    assert d.direction == "stationary" and d.verdict == "neutral"
    assert abs(d.energy_end - d.energy_start) < 1e-4 * d.energy_start
    assert d.driver.startswith("none")
    cols, rows = res.table()
    assert [r[cols.index("direction")] for r in rows] == ["stationary"]
    assert list(res.to_xarray().direction.values) == ["stationary"]


def test_a_motion_back_to_its_start_is_run_forward_and_reversed():
    from hoistsim.model.motion import TableProfile, _assemble

    # 100 -> 104 -> 100 m: accelerate down, brake, accelerate up, brake (1 m/s², 4 x 2 s),
    # at rest at both ends
    down_up = _assemble(100.0, np.full(4, 2.0), np.array([1.0, -1.0, -1.0, 1.0]),
                        np.zeros(4), "down and up")
    case = _hoist_at(dict(profile="stationary", l_start=100.0, duration=8.0))
    res = stability(case.replace(motion=down_up), progress=False)
    assert [d.direction for d in res.directions] == ["forward", "reversed"]
    assert all(d.verdict in ("stable", "unstable", "mixed") for d in res.directions)
    t = np.linspace(0.0, 20.0, 81)  # a table's spline ends off rest: refused, naming it
    table = TableProfile(t, 100.0 + 20.0 * np.sin(np.pi * t / 20.0) ** 2)
    with pytest.raises(hs.ParameterError, match=r"`motion.file`: stability starts .* rest"):
        stability(case.replace(motion=table), progress=False)


def test_a_run_longer_than_its_motion_is_judged_on_the_motion():
    """With solver.t_end far past the motion the hoist stands still (dE/dt = 0) for most of
    the run: the verdict and the fraction read the moving part (before: "neutral" while E
    changed by 3 %, 30 times the tolerance)."""
    motion = dict(profile="trapezoidal", l_start=100.0, l_end=110.0, v_max=2.0, a_max=0.75)
    short = stability(_hoist_at(motion), progress=False)
    case = _hoist_at(motion)
    long = stability(case.replace(solver=case.solver.replace(t_end=60.0)), progress=False)
    for a, b in zip(short.directions, long.directions, strict=True):
        assert a.direction == b.direction and a.verdict == b.verdict != "neutral"
        assert abs(a.fraction_energy_rate_negative - b.fraction_energy_rate_negative) < 0.02


def test_stability_on_a_table_at_rest_to_round_off():
    """A motion table with flat rows at its ends has v(0) of round-off (~1e-11 m/s): at rest
    for stability's check and for the modal solver's initial sine alike (the solver demanded
    v(0) == 0 exactly and blamed `initial.kind`, a key the user never wrote).

    The round-off is put in on purpose (1e-12 m on the first and last rows, the last digits
    of a table written with 14 significant figures): whether the spline of exactly flat rows
    ends at exactly 0 m/s depends on the numpy/scipy release (scipy 1.17 gives 0.0)."""
    from hoistsim.model.motion import TableProfile

    t = np.linspace(0.0, 16.0, 161)
    ramp = 0.5 - 0.5 * np.cos(np.pi * np.clip((t - 4.0) / 8.0, 0.0, 1.0))
    l = 100.0 + 10.0 * ramp
    l[0] += 1e-12
    l[-1] -= 1e-12
    motion = TableProfile(t, l, smoothing=0.0)
    v_ends = np.abs(motion(np.array([0.0, 16.0])).velocity)
    assert np.all((0.0 < v_ends) & (v_ends < 1e-9)), v_ends  # at rest to round-off, not 0
    case = _hoist_at(dict(profile="stationary", l_start=100.0, duration=16.0))
    res = stability(case.replace(motion=motion), progress=False, method="modal")
    assert [d.direction for d in res.directions] == ["lowering", "hoisting"]
