"""Motion profiles: durations, kinematic consistency, limits."""

import numpy as np
import pytest
from scipy.optimize import brentq

from hoistsim import ParameterError, TableProfile, s_curve, time_grid, trapezoidal


def test_paper_profile_lasts_73s_and_pays_out_30m_at_8_167s():
    p = trapezoidal(5.0, 395.0, 6.0, 0.75)
    assert p.duration == pytest.approx(73.0, abs=1e-12)
    assert p.l_end == pytest.approx(395.0, abs=1e-9)
    t30 = brentq(lambda t: p(t).length[0] - 30.0, 0.0, 20.0)
    assert t30 == pytest.approx(8.0 + 1.0 / 6.0, abs=1e-9)  # 8.167 s; Fig. 5b: 8.17 s
    assert time_grid(p.duration, 0.01).size == 7301


def _check_kinematics(p, t):
    """v, a are the derivatives of l, a of v (central differences)."""
    h = 1e-5
    st = p(t)
    np.testing.assert_allclose(st.velocity, (p(t + h).length - p(t - h).length) / (2 * h),
                               atol=1e-6)
    np.testing.assert_allclose(st.acceleration,
                               (p(t + h).velocity - p(t - h).velocity) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(st.jerk,
                               (p(t + h).acceleration - p(t - h).acceleration) / (2 * h),
                               atol=1e-5)


def test_trapezoid_kinematics_and_hoisting_mirror():
    low = trapezoidal(5.0, 395.0, 6.0, 0.75)
    up = trapezoidal(395.0, 5.0, 6.0, 0.75)
    t = np.array([1.0, 20.0, 60.0, 72.5])
    _check_kinematics(low, t)
    _check_kinematics(up, t)
    np.testing.assert_allclose(up(t).length, 400.0 - low(t).length, atol=1e-12)
    np.testing.assert_allclose(up(t).acceleration, -low(t).acceleration)


def test_triangular_when_vmax_not_reached():
    p = trapezoidal(10.0, 30.0, 6.0, 0.75)  # 20 m < v²/a = 48 m
    assert p.duration == pytest.approx(2 * np.sqrt(20.0 / 0.75))
    v = p(np.linspace(0, p.duration, 2001)).velocity
    assert v.max() == pytest.approx(np.sqrt(20.0 * 0.75), rel=1e-5)
    assert p.l_end == pytest.approx(30.0)


@pytest.mark.parametrize("D,V", [(1000.0, 10.0), (30.0, 10.0), (2.0, 10.0)])
def test_s_curve_respects_limits(D, V):
    A, J = 1.0, 0.5
    p = s_curve(100.0, 100.0 + D, V, A, J)
    t = np.linspace(0, p.duration, 20001)
    st = p(t)
    assert p.l_end == pytest.approx(100.0 + D, abs=1e-9)
    assert st.velocity.max() <= V * (1 + 1e-12)
    assert np.abs(st.acceleration).max() <= A * (1 + 1e-12)
    assert np.abs(st.jerk).max() <= J * (1 + 1e-12)
    assert np.abs(np.diff(st.acceleration)).max() < 2 * J * (t[1] - t[0])  # a continuous
    _check_kinematics(p, np.linspace(0.01, p.duration - 0.01, 37) + 1e-3)


def test_table_profile_recovers_a_smooth_motion():
    p = s_curve(5.0, 395.0, 6.0, 0.75, 0.5)
    t = np.linspace(0.0, p.duration, 400)
    tab = TableProfile(t, p(t).length, smoothing=0.0)
    tt = np.linspace(5.0, p.duration - 5.0, 50)
    np.testing.assert_allclose(tab(tt).length, p(tt).length, atol=1e-4)
    np.testing.assert_allclose(tab(tt).velocity, p(tt).velocity, atol=2e-3)
    np.testing.assert_allclose(tab(tt).acceleration, p(tt).acceleration, atol=5e-2)


def test_profile_errors_name_the_key():
    with pytest.raises(ParameterError, match=r"`motion.v_max` = -6 m/s must be positive"):
        trapezoidal(5.0, 395.0, -6.0, 0.75)
    with pytest.raises(ParameterError, match=r"`motion.l_end` = 5 m equals `motion.l_start`"):
        trapezoidal(5.0, 5.0, 6.0, 0.75)
    with pytest.raises(ParameterError, match=r"`motion.j_max` = 0 m/s\^3 must be positive"):
        s_curve(5.0, 395.0, 6.0, 0.75, 0.0)
    with pytest.raises(ParameterError, match=r"strictly increasing"):
        TableProfile(np.array([0.0, 1, 1, 2, 3]), np.ones(5))


@pytest.mark.parametrize("make", [
    lambda: trapezoidal(5.0, 395.0, 6.0, 0.75),
    lambda: s_curve(20.0, 1000.0, 12.0, 1.0, 0.5),
    lambda: TableProfile(np.linspace(0, 30, 61), 5.0 + 0.2 * np.linspace(0, 30, 61) ** 2),
], ids=["trapezoidal", "s-curve", "table"])
def test_reversed_motion_runs_the_same_path_backwards(make):
    """The stability study's reverse: l_r(t) = l(T − t), v_r = −v, a_r = a, j_r = −j."""
    p = make()
    r = p.reversed()
    T = p.duration
    assert r.duration == pytest.approx(T)
    t = np.linspace(0.3, T - 0.3, 41) + 1e-3  # clear of the corners
    fwd, back = p(T - t), r(t)
    np.testing.assert_allclose(back.length, fwd.length, atol=1e-9)
    np.testing.assert_allclose(back.velocity, -fwd.velocity, atol=1e-9)
    np.testing.assert_allclose(back.acceleration, fwd.acceleration, atol=1e-6)
    np.testing.assert_allclose(back.jerk, -fwd.jerk, atol=1e-3)
