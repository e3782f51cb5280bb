"""Asserted orders of convergence of the two spatial discretisations.

The modal (Galerkin) solver converges algebraically in the number of modes n; the direct
(spectral-element) solver converges at 2p in the element size h = 1/E for order p, and
exponentially in p at a fixed mesh.  Each rate is fitted on log–log (or log–lin) axes the
way Newmark's order is fitted in tests/test_newmark.py; the references are the exact
Bessel roots and the exact (Bessel) harmonic response of a frozen, stationary hoist.
"""

import numpy as np
import pytest
import scipy.linalg

from hoistsim import natural_frequencies
from hoistsim.analysis.frequencies import harmonic_response
from hoistsim.solvers.direct.model import DirectModel
from hoistsim.solvers.modal.solver import galerkin_model

from .test_direct import _stationary_kin
from .test_galerkin import _frozen, _steady

N_LOW = 3  # eigenvalues compared: the first three, resolved by every discretisation below


def _rate(x, err):
    """Slope of log(err) against log(x)."""
    return np.polyfit(np.log(x), np.log(err), 1)[0]


def _exact_eigenvalues(hoist, l):
    return natural_frequencies(hoist, [l], N_LOW, method="exact")[0] ** 2


def _modal_eigenvalue_error(hoist, l, n, basis):
    """max_i |λ_i/λ_i,exact − 1| of the frozen Galerkin spectrum with n modes."""
    M, _, K, _ = galerkin_model(hoist, _frozen(l), n, basis=basis).matrices(slice(0, 1))
    lam = np.sort(scipy.linalg.eigvals(K[0], M[0]).real)[:N_LOW]
    return np.abs(lam / _exact_eigenvalues(hoist, l) - 1).max()


def _direct_eigenvalue_error(hoist, l, elements, order):
    """The same for the spectral-element system (free nodes) at one instant."""
    # the uniform mesh: the classical rates (the graded one is tested in test_direct.py)
    d = DirectModel(hoist, _stationary_kin(l), elements=elements, order=order,
                    mesh="uniform")
    M, _, K, _ = d.system(0)
    lam = scipy.linalg.eigh(K.todense(), M.todense(), eigvals_only=True)[:N_LOW]
    return np.abs(lam / _exact_eigenvalues(hoist, l) - 1).max()


# ---------------------------------------------------------------------------- modal solver
MODES = np.array([10, 20, 40, 80])


@pytest.mark.parametrize("basis", ["true", "amm"])
@pytest.mark.parametrize("l", [50.0, 250.0, 390.0])
def test_modal_frozen_spectrum_converges_at_third_order_in_modes(paper_hoist, basis, l):
    """|λ_n − λ_exact|/λ_exact of the first three eigenvalues falls like n^−3.

    Measured rate (n = 10, 20, 40, 80), true / amm basis: 3.14 / 3.08 at l = 50 m,
    3.18 / 3.08 at 250 m, 3.61 / 3.42 at 390 m (the rope near the anchors is still
    pre-asymptotic at 10 modes, 1.5e-4); errors at 80 modes 1.3e-9 … 8.9e-8.
    """
    err = [_modal_eigenvalue_error(paper_hoist, l, n, basis) for n in MODES]
    assert np.all(np.diff(err) < 0)
    assert 2.8 < -_rate(MODES, err) < 3.9


@pytest.mark.parametrize("l,Om", [(50.0, 2.0), (200.0, 0.05), (200.0, np.pi), (390.0, np.pi)])
def test_modal_harmonic_response_converges_at_third_order_in_modes(paper_hoist, l, Om):
    """The steady response Y, y(l/2) to e = sin(Ωt) against the Bessel solution: error ~ n^−3.

    Measured rate (n = 10 … 80): 3.00 (50 m, Ω = 2), 2.96 (200 m, Ω = 0.05), 3.17 (200 m,
    Ω = π), 3.63 (390 m, Ω = π, pre-asymptotic: 3.6e-2 of the amplitude at 10 modes).
    """
    exact = harmonic_response(paper_hoist, l, Om, [l, 0.5 * l])
    err = [np.abs(_steady(paper_hoist, l, Om, n, "consistent")[0] - exact).max()
           / np.abs(exact).max() for n in MODES]
    assert np.all(np.diff(err) < 0)
    assert 2.7 < -_rate(MODES, err) < 3.9


# --------------------------------------------------------------------------- direct solver
ELEMENTS = np.array([6, 12, 24, 48])


@pytest.mark.parametrize("order", [1, 2, 3])
@pytest.mark.parametrize("l", [50.0, 250.0, 390.0])
def test_direct_spectrum_converges_at_order_2p_in_element_size(paper_hoist, l, order):
    """Eigenvalues of a conforming order-p element discretisation err by O(h^2p).

    Measured rate (E = 6, 12, 24, 48; l = 50, 250, 390 m): p = 1: 2.01 … 2.02;
    p = 2: 3.90 … 3.97; p = 3: 5.98 … 6.00 (the finest error, p = 3 at 48 elements, is
    5e-11 … 9e-10, clear of round-off).  From E = 4 the 390 m rope is pre-asymptotic at
    p = 2 (3.66).
    """
    err = [_direct_eigenvalue_error(paper_hoist, l, E, order) for E in ELEMENTS]
    assert _rate(1.0 / ELEMENTS, err) == pytest.approx(2 * order, abs=0.3)


ORDERS = np.arange(2, 7)


@pytest.mark.parametrize("l", [50.0, 250.0, 390.0])
def test_direct_spectrum_converges_exponentially_in_element_order(paper_hoist, l):
    """At 4 elements, log(error) falls linearly in p (p = 2 … 6) — exponential convergence.

    Measured slope d ln(err)/dp: −4.79 (50 m), −4.65 (250 m), −3.62 (390 m), a factor of
    37 … 120 per order; from p = 2 to 6 the error falls from 8e-3 … 2e-2 to 4e-11 … 2e-8
    (p = 7 reaches round-off, 1e-13, at 50 m).  On these axes an algebraic rate would
    flatten: err ~ p^−k gives ln(err_4/err_6) / ln(err_2/err_4) = ln 1.5 / ln 2 = 0.58 for any
    k; measured 1.22, 1.15, 1.08 — the last two orders gain at least as much as the first two.
    """
    err = np.array([_direct_eigenvalue_error(paper_hoist, l, 4, p) for p in ORDERS])
    slope = np.polyfit(ORDERS, np.log(err), 1)[0]
    assert slope < -3.0
    assert np.all(np.diff(np.log(err)) < -1.5)  # every order gains e^1.5 (measured ≥ e^2.08)
    # not algebraic: p = 4 → 6 gains (in log) at least 0.8 of what p = 2 → 4 gained
    assert np.log(err[2] / err[4]) > 0.8 * np.log(err[0] / err[2])
