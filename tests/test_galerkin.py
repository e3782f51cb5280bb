"""The Galerkin model against exact answers: frozen spectra, harmonic response, kinematics."""

import numpy as np
import pytest
import scipy.linalg

from hoistsim import Hoist, natural_frequencies, trapezoidal
from hoistsim.analysis.frequencies import harmonic_response
from hoistsim.model.excitation import sine
from hoistsim.model.kinematics import Kinematics, kinematics
from hoistsim.solvers.integrators.newmark import newmark
from hoistsim.solvers.modal.solver import galerkin_model


def _frozen(l, e=0.0, edd=0.0, n=1):
    one = np.ones(n)
    return Kinematics(np.zeros(n), l * one, 0 * one, 0 * one, 0 * one, e * one, 0 * one,
                      edd * one)


@pytest.mark.parametrize("basis", ["true", "amm"])
@pytest.mark.parametrize("l", [50.0, 250.0, 390.0])
def test_frozen_spectrum_converges_to_exact_from_above(paper_hoist, basis, l):
    """Rayleigh–Ritz: the eigenvalues of (K, M) at v = 0 approach the Bessel roots from above."""
    ex = natural_frequencies(paper_hoist, [l], 6, method="exact")[0]
    errs = []
    for n in (10, 20, 40):
        M, _, K, _ = galerkin_model(paper_hoist, _frozen(l), n, basis=basis).matrices(slice(0, 1))
        om = np.sqrt(np.sort(scipy.linalg.eigvals(K[0], M[0]).real)[:6])
        assert np.all(om >= ex * (1 - 1e-12))
        errs.append(np.abs(om / ex - 1).max())
    assert errs[2] < errs[1] < errs[0]
    assert errs[2] < 2e-6  # measured 1.3e-7 … 1.7e-6


def _steady(hoist, l, Om, n, formulation):
    """Galerkin steady state of a stationary hoist under e = sin(Ωt): (K − Ω² M) q̂ = F̂."""
    m = galerkin_model(hoist, _frozen(l, e=1.0), n, formulation=formulation)
    M, _, K, Fe = m.matrices(slice(0, 1))
    Fdd = galerkin_model(hoist, _frozen(l, edd=1.0), n, formulation=formulation).matrices(
        slice(0, 1))[3]
    qh = np.linalg.solve(K[0] - Om**2 * M[0], Fe[0] - Om**2 * Fdd[0])
    xi = np.array([[1.0, 0.5]])
    return (m.lift(xi) + m.shape(xi)[0] @ qh)[0], M[0], K[0], qh


@pytest.mark.parametrize("l,Om,tol", [
    (50.0, 2.0, 1e-5),  # measured 2.2e-6 at 40 modes
    (200.0, 0.05, 3e-6),  # measured 6.8e-7
    (200.0, np.pi, 2e-4),  # measured 3.3e-5
    (390.0, np.pi, 2e-4),  # measured 1.45e-4 (docs/verification.md §3: < 2e-4)
])
def test_consistent_formulation_converges_to_exact_harmonic_response(paper_hoist, l, Om, tol):
    """The weak form with the conveyance equation and the boundary load −T1 h_x.

    Errors as a fraction of the amplitude; the rate in n is in tests/test_convergence.py.
    """
    exact = harmonic_response(paper_hoist, l, Om, [l, 0.5 * l])
    err = [np.abs(_steady(paper_hoist, l, Om, n, "consistent")[0] - exact).max()
           for n in (10, 20, 40)]
    assert err[2] < err[1] < err[0] and err[2] < tol * np.abs(exact).max()


def test_printed_formulation_does_not_converge(paper_hoist):
    """Eq. (23) as printed drops the conveyance equation: Y is wrong by >100 % at 40 modes."""
    exact = harmonic_response(paper_hoist, 390.0, np.pi, [390.0])[0]
    Y = _steady(paper_hoist, 390.0, np.pi, 40, "paper")[0][0]
    assert abs(Y - exact) > abs(exact)


def test_mass_matrix_symmetric_positive_definite_along_the_paper_motion(paper_hoist):
    prof = trapezoidal(5.0, 395.0, 6.0, 0.75)
    kin = kinematics(prof, sine(0.02, np.pi), np.array([0.0, 4.0, 8.0, 40.0, 72.0, 73.0]))
    for basis in ("true", "amm"):
        m = galerkin_model(paper_hoist, kin, 20, basis=basis)
        M, C, K, F = m.matrices(slice(None))
        np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-12 * np.abs(M).max())
        assert np.all(np.linalg.eigvalsh(M) > 0)
        assert all(np.all(np.isfinite(A)) for A in (M, C, K, F))  # also at l = L (t = 73 s)


def _material_fd(f, t, x0, prof, h=1e-4):
    """First and second derivative of f(x, t) following the material point x0 at time t."""
    def at(s):
        return f(x0 + prof(np.array([s])).length[0] - prof(np.array([t])).length[0], s)
    return (at(t + h) - at(t - h)) / (2 * h), (at(t + h) - 2 * at(t) + at(t - h)) / h**2


@pytest.mark.parametrize("basis", ["true", "amm"])
def test_basis_material_derivatives_match_finite_differences(paper_hoist, basis):
    """DU/Dt and D²U/Dt² of the basis (through ω and c) along a material point of the rope."""
    prof = trapezoidal(5.0, 395.0, 6.0, 0.75)
    t0, x0 = 30.0, 80.0
    n = 6

    def U(x, s):
        kin = kinematics(prof, sine(0.0, 1.0), np.array([s]))
        m = galerkin_model(paper_hoist, kin, n, basis=basis)
        return m.shape(np.array([[x / kin.l[0]]]))[0, 0]

    kin = kinematics(prof, sine(0.0, 1.0), np.array([t0]))
    m = galerkin_model(paper_hoist, kin, n, basis=basis)
    xi = np.array([x0 / kin.l[0]])
    b = m.basis.evaluate(kin, xi, m.phases)
    d1, d2 = _material_fd(U, t0, x0, prof)
    np.testing.assert_allclose(b.DU[0, 0], d1, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(b.DDU[0, 0], d2, rtol=1e-3, atol=1e-7)


def test_lift_acceleration_chi(paper_hoist):
    """D²h/Dt² = (1 − ξ) χ with χ = ë − 2vė/l − ae/l + 2v²e/l², against finite differences."""
    prof = trapezoidal(5.0, 395.0, 6.0, 0.75)
    exc = sine(0.02, np.pi)
    t0, x0 = 30.0, 80.0

    def h(x, s):
        kin = kinematics(prof, exc, np.array([s]))
        return kin.e[0] * (1 - x / kin.l[0])

    _, d2 = _material_fd(h, t0, x0, prof)
    k = kinematics(prof, exc, np.array([t0]))
    l, v, a, e, ed, edd = (float(getattr(k, f)[0]) for f in ("l", "v", "a", "e", "ed", "edd"))
    chi = edd - 2 * v * ed / l - a * e / l + 2 * v * v * e / l**2
    assert (1 - x0 / l) * chi == pytest.approx(d2, rel=1e-5)


def test_time_domain_steady_state_of_a_stationary_hoist():
    """Started on its steady state, Newmark follows q̂ sin(Ωt) to O(Δt²)."""
    h = Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4)
    l, Om, n = 200.0, np.pi, 12
    errs = []
    for nt in (2001, 4001):
        t = np.linspace(0.0, 10.0, nt)
        kin = Kinematics(t, np.full(nt, l), *(np.zeros(nt) for _ in range(3)), np.sin(Om * t),
                         Om * np.cos(Om * t), -(Om**2) * np.sin(Om * t))
        m = galerkin_model(h, kin, n)
        M, C, K, F = m.assemble()
        qh = _steady(h, l, Om, n, "consistent")[3]
        r = newmark(t, M, C, K, F, np.zeros(n), Om * qh)
        errs.append(np.abs(r.q - np.sin(Om * t)[:, None] * qh).max() / np.abs(qh).max())
    # measured 1.41e-4 and a ratio of 3.9996
    assert errs[1] < 5e-4 and errs[0] / errs[1] == pytest.approx(4.0, rel=0.01)
