"""Natural frequencies: analytic limits, independent methods, completeness, derivatives."""

import numpy as np
import pytest

from hoistsim import (
    Hoist,
    ParameterError,
    frequencies_along,
    natural_frequencies,
    s_curve,
    trapezoidal,
)

LENGTHS = np.arange(5.0, 390.0 + 1e-9, 5.0)


@pytest.mark.parametrize("hoist_name", ["paper_hoist", "deep_hoist"])
def test_exact_matches_independent_chebyshev_to_1e8(hoist_name, request):
    h = request.getfixturevalue(hoist_name)
    l = np.linspace(5.0, 0.987 * h.L, 40)
    ex = natural_frequencies(h, l, 6, method="exact")
    nu = natural_frequencies(h, l, 6, method="numerical", n_cheb=72)
    assert np.abs(ex / nu - 1).max() < 3e-11  # measured 4.8e-13 paper, 2.9e-12 deep


@pytest.mark.parametrize("accel", [-0.75, 0.75])
def test_exact_matches_chebyshev_under_acceleration(paper_hoist, accel):
    l = np.array([5.0, 60.0, 200.0, 380.0])
    ex = natural_frequencies(paper_hoist, l, 6, method="exact", accel=accel)
    nu = natural_frequencies(paper_hoist, l, 6, method="numerical", accel=accel)
    assert np.abs(ex / nu - 1).max() < 1e-12  # measured 1.2e-13, 1.1e-13


def test_modified_within_few_percent_constant_visibly_not(paper_hoist):
    ex = natural_frequencies(paper_hoist, LENGTHS, 6, method="exact")
    mod = natural_frequencies(paper_hoist, LENGTHS, 6, method="modified")
    con = natural_frequencies(paper_hoist, LENGTHS, 6, method="constant")
    assert np.abs(mod / ex - 1).max() < 0.02  # measured 1.0 %
    assert np.abs(con / ex - 1).max() > 0.15  # measured 21 %: the paper's "significant"


def test_pinned_light_rope_limit_is_the_taut_string():
    """A light rope under a heavy conveyance, pinned: ω_n = nπ/l·sqrt(T̄/rho1).

    With ε = rho1 l / m1 the tension varies by ε along the rope; the taut string under
    the mean tension T̄ = (m1 + rho1 l/2) g is right to first order in ε, so the
    tolerance is O(ε²) = 1e-10 (and a first-order error, ε/4 = 2.5e-6, would fail).
    """
    h = Hoist(rho1=1e-4, rho2=1.0, m1=1000.0, L=100.0, T0=1e4).as_rail()
    l = np.array([20.0, 50.0, 100.0])
    n = np.arange(1, 5)
    T_mean = (h.m1 + 0.5 * h.rho1 * l[:, None]) * h.g
    taut = n * np.pi / l[:, None] * np.sqrt(T_mean / h.rho1)
    for method, kw in (("modified", {}), ("exact", {}), ("constant", {"constant_tension": "mean"})):
        om = natural_frequencies(h, l, 4, method=method, **kw)
        np.testing.assert_allclose(om, taut, rtol=1e-9)


def test_light_rope_fundamental_is_pendulum_on_springs(paper_hoist):
    """rho1 → 0: ω1² = (2 ke + m1 g / l)/(m1 + me), pendulum plus guide spring."""
    h = Hoist(rho1=1e-7, rho2=1.0, m1=530.0, L=395.0, T0=3e4)
    l = np.array([50.0, 200.0, 350.0])
    expect = np.sqrt((2 * h.ke(l) + h.m1 * h.g / l) / h.end_mass)
    for method in ("exact", "modified"):
        # measured 7.4e-9; rho1 l/m1 ≤ 7e-8 bounds what the rope's mass may change
        np.testing.assert_allclose(natural_frequencies(h, l, 1, method=method)[:, 0], expect,
                                   rtol=7e-8)


def test_complete_ordered_and_finite_up_to_the_anchor(paper_hoist):
    """No mode missed or duplicated from a few metres to l = L, where ke = inf."""
    h = paper_hoist
    l = np.concatenate([np.linspace(1.0, 390.0, 300), h.L - np.logspace(-9, 0, 10), [h.L]])
    pinned = natural_frequencies(h.as_rail(), [h.L], 8, method="exact")[0]
    for method in ("modified", "constant", "exact"):
        om = natural_frequencies(h, l, 8, method=method)
        assert np.all(np.isfinite(om)) and np.all(np.diff(om, axis=1) > 0)
        if method == "exact":
            np.testing.assert_allclose(om[-1], pinned, rtol=1e-12)
            np.testing.assert_allclose(om[-11], pinned, rtol=1e-6)  # l = L - 1e-9 m: continuous
    # the full Chebyshev spectrum (sorted eigenvalues, nothing bracketed) agrees mode by mode
    sub = l[::25]
    np.testing.assert_allclose(natural_frequencies(h, sub, 8, method="exact"),
                               natural_frequencies(h, sub, 8, method="numerical", n_cheb=80),
                               rtol=1e-8)


def test_cable_guided_u_shape_rail_guided_monotone(paper_hoist):
    h = paper_hoist
    l = np.linspace(5.0, 395.0, 391)
    cable = natural_frequencies(h, l, 6, method="exact")
    rail = natural_frequencies(h.as_rail(), l, 6, method="exact")
    assert np.all(np.diff(rail, axis=0) < 0)  # rail-guided: falling
    for i in range(1, 6):  # modes 2..6: fall to an interior minimum, then rise clearly
        k = np.argmin(cable[:, i])
        assert 0 < k < l.size - 1
        assert np.all(np.diff(cable[: k + 1, i]) < 0)
        assert cable[k:, i].max() > 1.08 * cable[k, i]
        # the rise ends in a veering with the next mode close to the anchor (l > 340 m)
        peak = k + np.argmax(cable[k:, i])
        assert np.all(np.diff(cable[k : peak + 1, i]) > 0) and l[peak] > 340.0
    # mode 1 falls all the way to the pinned fundamental (documented in docs/theory.md §3.5)
    assert np.all(np.diff(cable[:, 0]) < 0)
    assert np.all(cable <= rail * (1 + 1e-12))  # a softer guide lowers every frequency
    np.testing.assert_allclose(cable[-1], rail[-1], rtol=1e-12)


def test_mode6_crosses_pi_twice_during_descent(paper_hoist):
    prof = trapezoidal(5.0, 395.0, 6.0, 0.75)
    t = np.linspace(0.0, prof.duration, 7301)
    hist = frequencies_along(paper_hoist, prof, t, 6, method="exact",
                             excitation_frequencies=[np.pi])
    six = [c for c in hist.crossings if c.mode == 6]
    assert len(six) == 2
    assert [c.rising for c in six] == [False, True]
    assert six[0].length == pytest.approx(331.1, abs=0.5)
    assert six[1].length == pytest.approx(387.2, abs=0.5)
    for m in range(1, 6):
        assert len([c for c in hist.crossings if c.mode == m]) == 1


@pytest.mark.parametrize("method", ["modified", "constant", "exact"])
@pytest.mark.parametrize("frozen", [True, False])
def test_frequency_time_derivatives_match_finite_differences(paper_hoist, method, frozen):
    """dω/dt and d²ω/dt² (through c(t) as well as ke(t)) against central differences."""
    prof = s_curve(5.0, 395.0, 6.0, 0.75, 0.4)  # smooth a: ω is C¹ even when frozen
    t = np.array([3.0, 12.0, 40.0, 66.0, prof.duration - 3.0])
    h = 1e-3

    def om(tt):
        return frequencies_along(paper_hoist, prof, tt, 6, method=method,
                                 frozen_acceleration=frozen).omega

    hist = frequencies_along(paper_hoist, prof, t, 6, method=method, frozen_acceleration=frozen)
    fd1 = (om(t + h) - om(t - h)) / (2 * h)
    fd2 = (om(t + h) - 2 * om(t) + om(t - h)) / h**2
    scale1 = np.abs(hist.omega_dot).max(axis=0) + 1e-12
    scale2 = np.abs(hist.omega_ddot).max(axis=0) + 1e-12
    assert np.all(np.abs(hist.omega_dot - fd1) / scale1 < 1e-5)
    assert np.all(np.abs(hist.omega_ddot - fd2) / scale2 < 1e-3)


def test_derivatives_at_the_anchor_are_finite(paper_hoist):
    prof = trapezoidal(5.0, 395.0, 6.0, 0.75)
    hist = frequencies_along(paper_hoist, prof, np.array([72.99, 73.0]), 6, method="modified")
    assert np.all(np.isfinite(hist.omega_dot)) and np.all(np.isfinite(hist.omega_ddot))


def test_frequency_errors_name_the_argument(paper_hoist):
    with pytest.raises(ParameterError, match=r"`lengths` = 400 m puts the conveyance outside"):
        natural_frequencies(paper_hoist, [400.0], 3)
    with pytest.raises(ParameterError, match=r"`accel` = 10 m/s\^2 would make"):
        natural_frequencies(paper_hoist, [100.0], 3, accel=10.0)
    with pytest.raises(ParameterError, match=r"`method` = 'fem' is not known"):
        natural_frequencies(paper_hoist, [100.0], 3, method="fem")
    with pytest.raises(ParameterError, match=r"`modes` = 0 must be a whole number"):
        natural_frequencies(paper_hoist, [100.0], 0)


@pytest.mark.parametrize("w_s", [0.0, 1e-6, 1e-4, 8.5e-4, 1e-2])
def test_sine_roots_solve_their_equation_in_their_branch(paper_hoist, w_s):
    """Across steep veerings (a soft guide in series: the 2-cycle that once defeated Newton)
    every root satisfies α sin θ + β cos θ = 0 and lies in its own branch ((i−1)π, iπ]."""
    from dataclasses import replace

    h = replace(paper_hoist, series_compliance=w_s)
    l = np.concatenate([np.linspace(1.0, 395.0, 400), [5.0]])
    om = natural_frequencies(h, l, 5, method="modified")
    c = h.wave_velocity(l)[:, None]
    theta = om * l[:, None] / c
    w = h.guide_compliance(l)[:, None]
    alpha = 1 - h.end_mass * w * om**2
    beta = w * h.tension(l, l)[:, None] * theta / l[:, None]
    scale = np.abs(alpha) + np.abs(beta)
    assert np.abs(alpha * np.sin(theta) + beta * np.cos(theta)).max() < 1e-12 * scale.max()
    i = np.arange(1, 6)[None, :]
    assert np.all(theta > (i - 1) * np.pi) and np.all(theta <= i * np.pi * (1 + 1e-14))


def test_frequencies_along_a_trapezoid_are_continuous_but_at_its_corners(paper_hoist):
    """With a = 0 in the tension ω_i(t) is as smooth as l(t); with the frozen a(t) it jumps
    only where a jumps, from the frozen frequencies at a⁻ to those at a⁺ (≈ the factor
    sqrt((g − a⁺)/(g − a⁻)) = 1.04 of the wave speed; the guide stiffness does not scale)."""
    prof = trapezoidal(5.0, 395.0, 6.0, 0.75)
    t = np.linspace(0.0, 73.0, 7301)
    dt = t[1] - t[0]
    for frozen in (False, True):
        h = frequencies_along(paper_hoist, prof, t, 6, method="modified",
                              frozen_acceleration=frozen)
        jump = np.abs(np.diff(h.omega, axis=0))
        expected = 2.0 * dt * np.maximum(np.abs(h.omega_dot[1:]), np.abs(h.omega_dot[:-1]))
        big = np.flatnonzero(np.any(jump > expected + 1e-9, axis=1))
        if not frozen:
            assert big.size == 0
        else:
            assert list(t[big + 1]) == [8.0, 65.0]
            k = big[0] + 1  # t = 8 s: a drops from 0.75 to 0 m/s²
            l_m, l_p = h.length[k - 1 : k + 1]  # 7.99 s and 8.00 s
            before = natural_frequencies(paper_hoist, [l_m], 6, method="modified", accel=0.75)
            after = natural_frequencies(paper_hoist, [l_p], 6, method="modified", accel=0.0)
            np.testing.assert_allclose(h.omega[k - 1 : k + 1], [before[0], after[0]], rtol=1e-12)
            frozen_at_8 = natural_frequencies(paper_hoist, [l_p], 6, method="modified",
                                              accel=0.75)
            ratio = (after / frozen_at_8)[0]
            # rope modes scale with the wave speed; mode 1, the conveyance on its guide
            # springs (whose stiffness does not depend on g − a), hardly changes
            assert np.all(np.abs(ratio[1:] - np.sqrt(9.81 / 9.06)) < 1e-3)
            assert 1.0 < ratio[0] < 1.01
