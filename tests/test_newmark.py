"""Newmark-β on problems with closed-form answers, and its order of accuracy."""

import numpy as np
import pytest

from hoistsim import ParameterError, SolverError
from hoistsim.solvers.integrators.newmark import newmark


def _manufactured(nt, T=4.0, beta=0.25, gamma=0.5):
    """M(t) q̈ + C(t) q̇ + K(t) q = F(t) with the exact solution q = (sin t², cos 2t)."""
    t = np.linspace(0.0, T, nt)
    q = np.stack([np.sin(t**2), np.cos(2 * t)], axis=1)
    qd = np.stack([2 * t * np.cos(t**2), -2 * np.sin(2 * t)], axis=1)
    qdd = np.stack([2 * np.cos(t**2) - 4 * t**2 * np.sin(t**2), -4 * np.cos(2 * t)], axis=1)
    M = np.stack([np.array([[2 + np.sin(s), 0.3], [0.3, 1 + 0.5 * s]]) for s in t])
    C = np.stack([np.array([[0.1 * s, 0.2], [-0.2, 0.05]]) for s in t])
    K = np.stack([np.array([[4 + np.cos(s), 1.0], [0.5, 9 + s]]) for s in t])
    F = (np.einsum("tij,tj->ti", M, qdd) + np.einsum("tij,tj->ti", C, qd)
         + np.einsum("tij,tj->ti", K, q))
    r = newmark(t, M, C, K, F, q[0], qd[0], beta=beta, gamma=gamma)
    return np.abs(r.q - q).max()


def _order(beta, gamma):
    n = np.array([200, 400, 800, 1600])
    err = [_manufactured(k + 1, beta=beta, gamma=gamma) for k in n]
    return np.polyfit(np.log(1.0 / n), np.log(err), 1)[0]


def test_average_acceleration_is_second_order_with_time_varying_matrices():
    assert _order(0.25, 0.5) == pytest.approx(2.0, abs=0.1)


def test_gamma_not_half_is_first_order():
    assert _order(0.3025, 0.6) == pytest.approx(1.0, abs=0.1)


def test_undamped_oscillator_phase_and_energy():
    """q̈ + ω² q = 0: average acceleration keeps the energy exactly, errs in phase by O(dt²)."""
    w, T = 2.0, 20.0
    for nt in (2001, 4001):
        t = np.linspace(0, T, nt)
        one = np.ones((nt, 1, 1))
        r = newmark(t, one, 0 * one, w**2 * one, np.zeros((nt, 1)), np.array([1.0]),
                    np.array([0.0]))
        E = 0.5 * r.q_dot[:, 0] ** 2 + 0.5 * w**2 * r.q[:, 0] ** 2
        assert np.abs(E / E[0] - 1).max() < 1e-12
        dt = t[1] - t[0]
        # the period error of the trapezoidal rule: ω_h = (2/Δt) atan(ωΔt/2)
        wh = 2 / dt * np.arctan(w * dt / 2)
        np.testing.assert_allclose(r.q[:, 0], np.cos(wh * t), atol=1e-9)


def test_gamma_below_half_grows_at_its_negative_damping_rate():
    """Why solver.gamma < 0.5 is refused: on q̈ + ω² q = 0 Newmark's numerical damping ratio
    is ξ ≈ (γ − ½) ωΔt/2, negative below ½, so the energy grows as exp((½ − γ) ω² Δt t)
    whatever the step; γ = ½ keeps it."""
    w, T = 2.0, 20.0
    for nt in (2001, 4001):
        t = np.linspace(0, T, nt)
        one = np.ones((nt, 1, 1))
        r = newmark(t, one, 0 * one, w**2 * one, np.zeros((nt, 1)), np.array([1.0]),
                    np.array([0.0]), beta=0.25, gamma=0.4)
        E = 0.5 * r.q_dot[:, 0] ** 2 + 0.5 * w**2 * r.q[:, 0] ** 2
        dt = t[1] - t[0]
        assert E[-1] / E[0] == pytest.approx(np.exp(0.1 * w**2 * dt * T), rel=2e-3)
        assert E[-1] > E[0]


def test_damped_forced_oscillator_steady_state():
    m, c, k, F0, W = 2.0, 0.8, 50.0, 3.0, 4.0
    t = np.linspace(0, 60, 60001)
    one = np.ones((t.size, 1, 1))
    r = newmark(t, m * one, c * one, k * one, F0 * np.sin(W * t)[:, None], np.zeros(1),
                np.zeros(1))
    X = F0 / (k - m * W**2 + 1j * c * W)  # steady state q = Im(X e^{iWt})
    late = t > 40  # the transient has decayed by e^{-c t / 2m} < 3.4e-4 (measured 2.7e-4)
    np.testing.assert_allclose(r.q[late, 0], np.imag(X * np.exp(1j * W * t[late])),
                               atol=5e-4 * abs(X))


def test_nonfinite_state_is_an_error():
    t = np.linspace(0, 1, 11)
    one = np.ones((11, 1, 1))
    F = np.zeros((11, 1))
    F[5] = np.inf
    with pytest.raises(SolverError, match=r"non-finite at t = 0\.5 s: the step is too long"):
        newmark(t, one, 0 * one, one, F, np.zeros(1), np.zeros(1))


def test_bad_parameters():
    t = np.linspace(0, 1, 3)
    one = np.ones((3, 1, 1))
    with pytest.raises(ParameterError, match=r"`beta` = 0\.7 must lie in \[0, 0\.5\]"):
        newmark(t, one, one, one, np.zeros((3, 1)), np.zeros(1), np.zeros(1), beta=0.7)
    with pytest.raises(ParameterError, match=r"`M`, `C`, `K` must have shape"):
        newmark(t, one[:2], one, one, np.zeros((3, 1)), np.zeros(1), np.zeros(1))
