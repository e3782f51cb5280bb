"""The exact moving string, the uniform-tension setting and the time reversal
(docs/theory.md §13; the rows of ``hoistsim verify`` in hoistsim.analysis.verify_moving)."""

import numpy as np
import pytest

import hoistsim as hs
from hoistsim.analysis import verify_moving as vm
from hoistsim.analysis.frequencies import natural_frequencies
from hoistsim.errors import ParameterError
from hoistsim.model.hoist import Hoist
from hoistsim.model.initial import InitialField, InitialState
from hoistsim.model.profiles import ConstantSpeed

RHO, T = 1.0, 400.0  # c = 20 m/s


def _residual(ex: vm.MovingString, x, t, h: float = 1e-3):
    """ρ(y_tt + 2v y_xt + v² y_xx) − T y_xx by fourth-order central differences of the
    formula alone, and the size of its largest term."""
    def y(dx, dt):
        return ex.field(x + dx, t + dt)[0]

    w = {-2: 1 / 12, -1: -2 / 3, 1: 2 / 3, 2: -1 / 12}  # first derivative
    w2 = {-2: -1 / 12, -1: 4 / 3, 0: -5 / 2, 1: 4 / 3, 2: -1 / 12}  # second derivative
    y_tt = sum(c * y(0.0, k * h) for k, c in w2.items()) / h**2
    y_xx = sum(c * y(k * h, 0.0) for k, c in w2.items()) / h**2
    y_xt = sum(a * b * y(i * h, j * h) for i, a in w.items() for j, b in w.items()) / h**2
    terms = (RHO * y_tt, 2 * RHO * ex.v * y_xt, RHO * ex.v**2 * y_xx, T * y_xx)
    return terms[0] + terms[1] + terms[2] - terms[3], max(np.max(np.abs(s)) for s in terms)


@pytest.mark.parametrize("l0,v", [(10.0, 4.0), (16.0, -4.0), (5.0, 12.0)])
def test_exact_field_satisfies_the_pde_and_both_ends(l0, v):
    """Independent of the solvers: the formula, differenced, solves the translating string
    (to the differences' O(h⁴), 1e-9 of its terms), vanishes at the sheave and at the
    conveyance, and its y_t, y_x are the derivatives of its y."""
    ex = vm.MovingString(RHO, T, l0, v, n=2)
    t = np.linspace(0.0, 1.0, 7)[:, None]
    x = ex.length(t) * np.linspace(0.05, 0.95, 9)[None, :]
    r, size = _residual(ex, x, t)
    assert np.max(np.abs(r)) < 1e-7 * size
    ends = np.concatenate([ex.field(0.0 * t, t)[0], ex.field(ex.length(t), t)[0]])
    assert np.max(np.abs(ends)) < 1e-12
    h = 1e-5
    _, y_t, y_x = ex.field(x, t)
    fd_t = (ex.field(x, t + h)[0] - ex.field(x, t - h)[0]) / (2 * h)
    fd_x = (ex.field(x + h, t)[0] - ex.field(x - h, t)[0]) / (2 * h)
    assert np.max(np.abs(fd_t - y_t)) < 1e-7 * np.max(np.abs(y_t))
    assert np.max(np.abs(fd_x - y_x)) < 1e-7 * np.max(np.abs(y_x))


def test_a_wrong_beta_is_no_solution():
    """The check above can fail — at the sheave: any waves F(t − σ/c) + G(t + σ/c) solve the
    PDE in the material coordinate σ (docs/theory.md §13.1), and it is R's β that makes them
    cancel at x = 0 (R(t + l/c) − R(t − l/c) = 2).  With β 5 % off the PDE still holds but
    y(0, t) is 10 % of the amplitude."""
    ex = vm.MovingString(RHO, T, 10.0, 4.0, beta=0.21)
    t = np.linspace(0.0, 1.0, 7)[:, None]
    x = ex.length(t) * np.linspace(0.05, 0.95, 9)[None, :]
    r, size = _residual(ex, x, t)
    assert np.max(np.abs(r)) < 1e-7 * size
    assert np.max(np.abs(ex.field(0.0 * t, t)[0])) > 0.05
    assert np.max(np.abs(ex.field(ex.length(t), t)[0])) < 1e-12


def test_frequency_and_the_hoisting_solution_is_the_lowering_one_reversed():
    """ω_n = (nπc/l) 2β/ln((1+β)/(1−β)) = 0.98652 nπc/l at β = 0.2; and the hoisting solution
    from l(D) is the lowering one run backwards, y_up(x, s) = y_down(x, D − s)."""
    down = vm.MovingString(RHO, T, 10.0, 4.0)
    assert down.frequency(0.0) / (np.pi * 20.0 / 10.0) == pytest.approx(0.98652, abs=5e-6)
    D = 1.5
    up = vm.MovingString(RHO, T, float(down.length(D)), -4.0)
    s = np.linspace(0.0, D, 11)[:, None]
    x = up.length(s) * np.linspace(0.0, 1.0, 13)[None, :]
    assert np.max(np.abs(up.field(x, s)[0] - down.field(x, D - s)[0])) < 1e-12
    assert np.allclose(up.energy(s[:, 0]), down.energy(D - s[:, 0]), rtol=1e-12)


@pytest.mark.parametrize("l0,v,n", [(10.0, 4.0, 1), (16.0, -4.0, 1), (5.0, 12.0, 3),
                                    (30.0, -0.5, 2)])
def test_exact_energy_closed_form_against_quadrature(l0, v, n):
    """E(t) in closed form (docs/theory.md (13.6)) is the quadrature of the exact field
    (measured to 3e-14), and a wrong β in the closed form is not."""
    ex = vm.MovingString(RHO, T, l0, v, n=n, amplitude=0.01)
    t = np.linspace(0.0, 1.0, 5)
    assert np.allclose(ex.energy(t), ex.energy_quadrature(t, 400), rtol=1e-12, atol=0.0)
    assert np.allclose(ex.energy(t), ex.energy_quadrature(t, 800), rtol=1e-12, atol=0.0)
    wrong = vm.MovingString(RHO, T, l0, v, n=n, amplitude=0.01, beta=1.05 * v / 20.0)
    assert not np.allclose(wrong.energy(t), ex.energy(t), rtol=1e-3)


# ---------------------------------------------------------------------------------------
# the uniform-tension setting
def test_uniform_tension_is_independent_of_x_and_a():
    h = Hoist(rho1=2.0, m1=50.0, L=100.0, T0=1e4, rho2=1.0, tension_law="uniform", T1=900.0)
    assert np.all(h.tension(np.array([0.0, 10.0, 30.0]), 30.0, 3.0) == 900.0)
    assert h.wave_velocity(30.0, 3.0) == pytest.approx(np.sqrt(900.0 / 2.0))
    assert h.tension_sensitivity(3.0) == 0.0
    g = Hoist(rho1=2.0, m1=50.0, L=100.0, T0=1e4, rho2=1.0)
    assert g.tension(10.0, 30.0, 1.0) == pytest.approx((50.0 + 2.0 * 20.0) * (9.81 - 1.0))
    assert g.tension_sensitivity(1.0) == pytest.approx(-1.0 / 8.81)


@pytest.mark.parametrize("keys,match", [
    ({"tension_law": "uniform"}, r"`system\.T1` is missing"),
    ({"T1": 400.0}, r"`system\.T1` = 400.0 N is given but `system\.tension_law`"),
    ({"tension_law": "uniform", "T1": -1.0}, r"`system\.T1`"),
    ({"tension_law": "constant", "T1": 400.0}, r"`system\.tension_law` = 'constant'"),
])
def test_uniform_tension_refusals_name_the_key(keys, match):
    with pytest.raises(ParameterError, match=match):
        Hoist(rho1=1.0, m1=50.0, L=100.0, T0=1e4, rho2=1.0, **keys)


def test_the_printed_formulation_refuses_a_uniform_tension():
    ex = vm.MovingString(RHO, T, 10.0, 4.0)
    with pytest.raises(ParameterError, match=r"`system\.tension_law` = \"uniform\" needs the "
                       "consistent formulation"):
        vm.string_run(ex, 0.2, method="modal", modes=4, formulation="paper")


def test_a_case_file_takes_the_uniform_tension():
    data = {"system": {"rho1": 1.0, "m1": 50.0, "L": 100.0, "T0": 1e4, "rho2": 1.0,
                       "tension_law": "uniform", "T1": 400.0},
            "motion": {"profile": "trapezoidal", "l_start": 10.0, "l_end": 20.0,
                       "v_max": 2.0, "a_max": 0.5}}
    case = hs.case_from_dict(data)
    assert case.hoist.uniform_tension and case.hoist.T1 == 400.0
    data["system"]["tension_law"] = "gravity"
    with pytest.raises(ParameterError, match=r"`system\.T1`"):
        hs.case_from_dict(data)


def test_uniform_tension_frequencies_exact_against_the_chebyshev_solve():
    """With a uniform tension the sine modes are exact: the "exact" frequencies (then the sine
    equation) equal the independent Chebyshev eigen-solve, and pinned, nπc/l."""
    h = Hoist(rho1=1.0, m1=50.0, L=100.0, T0=1e4, rho2=1.0, tension_law="uniform", T1=T)
    for hoist in (h, h.as_rail()):
        exact = natural_frequencies(hoist, [30.0, 70.0], 4, method="exact")
        numerical = natural_frequencies(hoist, [30.0, 70.0], 4, method="numerical")
        assert np.allclose(exact, numerical, rtol=1e-10)
    pinned = natural_frequencies(h.as_rail(), [30.0], 4, method="exact")[0]
    assert np.allclose(pinned, np.arange(1, 5) * np.pi * 20.0 / 30.0, rtol=1e-12)


def test_uniform_tension_energy_balance_closes_through_corners():
    """A cable-guided hoist of uniform tension on a trapezoidal motion: the tension does not
    follow a, so the jerk does no work and E does not jump at the corners, and the balance
    closes (measured 8.6e-6 modal, 2.3e-6 direct, at rtol = 1e-6; with the gravity law's
    jump −Δa/(g − a) of the strain energy at the corners it would be 10 % of it)."""
    h = Hoist(rho1=1.0, m1=50.0, L=40.0, T0=2e3, rho2=0.5, tension_law="uniform", T1=T)
    case = hs.Case(hoist=h, motion=hs.trapezoidal(10.0, 14.0, 2.0, 1.0),
                   initial=InitialState(kind="sine", amplitude=0.01),
                   solver=hs.SolverSettings(dt=0.01))
    for size in ({"method": "modal", "modes": 12}, {"method": "direct", "elements": 8}):
        r = hs.simulate(case, rtol=1e-6, progress=False, **size)
        assert np.all(r.energy.jerk_term == 0.0) and np.all(r.energy.corner_jump == 0.0)
        assert r.diagnostics.accuracy.energy_balance < 3e-5


# ---------------------------------------------------------------------------------------
# the solvers against the exact field, and the rows
def test_initial_field_refusals():
    f = vm.MovingString(RHO, T, 10.0, 4.0).initial()
    with pytest.raises(ParameterError, match="give the field alone"):
        InitialState(kind="sine", field=f)
    with pytest.raises(ParameterError, match=r"needs `field`"):
        InitialState(kind="field")
    with pytest.raises(ParameterError, match=r"`initial\.field\.amplitude`"):
        InitialField(displacement=f.displacement, velocity=f.velocity, slope=f.slope,
                     amplitude=0.0)
    with pytest.raises(ParameterError, match=r"`motion\.v`"):
        ConstantSpeed(10.0, 0.0, 1.0)


def test_quick_rows_pass_and_hold_the_direct_solver_to_1e9():
    rows = vm.moving_string_checks(quick=True)
    assert len(rows) == 3 and all(r.passed for r in rows)
    for r in rows:  # the tolerance is within 100 times the error measured: it can fail
        assert r.error < r.tolerance < 100 * r.error
        assert r.error < 1e-6


def test_rows_fail_with_a_wrong_exact_solution():
    """A β 5 % off in the "exact" formula fails every row."""
    rows = vm.moving_string_checks(quick=True, beta=0.21)
    assert rows and not any(r.passed for r in rows)


@pytest.mark.slow
def test_full_rows_pass_within_100_times_their_errors():
    rows = vm.moving_string_checks(quick=False) + vm.time_reversal_checks(quick=False)
    assert len(rows) == 14
    for r in rows:
        assert r.passed, r
        assert r.tolerance < 100 * r.error, r


def test_modal_solver_from_the_exact_field_starts_on_it():
    """The modal initial state is the field's projection: at t = 0 the 20-mode field is within
    the sine series' truncation of the exact one (measured 1.2e-3 of max|y| at σ = 0.05 l)."""
    ex = vm.MovingString(RHO, T, 10.0, 4.0, amplitude=0.01)
    r = vm.string_run(ex, 0.1, method="modal", modes=20, rtol=1e-6)
    xi = np.linspace(0.0, 1.0, 41)
    y0 = r.displacement(xi)[0]
    assert np.max(np.abs(y0 - ex.field(10.0 * xi, 0.0)[0])) < 5e-3 * 0.02


@pytest.mark.slow
def test_time_reversal_row_passes_and_fails_without_the_reversal():
    """The quick row's measure (modal) passes; the hoisting run from the final state *not*
    reversed (the velocity kept) is no time reverse, and the measure sees it (2e-2)."""
    tol = vm.TOLERANCES[("reversal", "E")]
    down, up, motion = vm.reversal_pair("modal")
    error = vm.reversal_error(down, up, motion)[2]
    assert error < tol < 100 * error
    kept = vm.hoisting_from(down, "modal", reverse=False)
    assert vm.reversal_error(down, kept, motion)[2] > 1e3 * tol
