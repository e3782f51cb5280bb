"""The hoist model: tensions, guide stiffness and its time derivatives, wave velocity."""

import numpy as np
import pytest
from scipy.integrate import quad

from hoistsim import Hoist, ParameterError, trapezoidal
from hoistsim.model.jet import Jet


def test_tension_ends(paper_hoist):
    h, l, a = paper_hoist, 200.0, 0.75
    assert h.tension(l, l, a) == pytest.approx(h.m1 * (h.g - a))
    assert h.tension(0.0, l, a) == pytest.approx((h.m1 + h.rho1 * l) * (h.g - a))


def test_equivalent_mass(paper_hoist):
    assert paper_hoist.me == pytest.approx(2.0 / 3.0 * 1.0 * 395.0)
    assert paper_hoist.as_rail().me == 0.0


def test_paper_stiffness_is_eq8_and_pinned_at_anchor(paper_hoist):
    h = paper_hoist
    l = np.array([5.0, 100.0, 300.0])
    ke = (h.T0 + h.rho2 * h.g * h.L) / l + h.T0 / (h.L - l)
    np.testing.assert_allclose(h.ke(l), ke, rtol=1e-14)
    assert h.guide_compliance(h.L) == 0.0
    assert np.isinf(h.ke(h.L))


def test_exact_stiffness_against_quadrature():
    h = Hoist(rho1=1.8, rho2=3.0, m1=530.0, L=395.0, T0=3.0e4, guide_stiffness="exact")
    T2 = lambda z: h.T0 + h.rho2 * h.g * (h.L - z)  # noqa: E731
    for l in (7.0, 150.0, 380.0):
        up = quad(lambda z: 1 / T2(z), 0, l)[0]
        lo = quad(lambda z: 1 / T2(z), l, h.L)[0]
        assert h.ke(l) == pytest.approx(1 / up + 1 / lo, rel=1e-12)


def test_exact_stiffness_tends_to_weightless_rope():
    """With a weightless guide rope both forms are T0/l + T0/(L - l)."""
    h = Hoist(rho1=1.8, rho2=1e-9, m1=530.0, L=395.0, T0=3.0e4, guide_stiffness="exact")
    l = np.array([10.0, 200.0, 390.0])
    np.testing.assert_allclose(h.ke(l), h.T0 / l + h.T0 / (h.L - l), rtol=1e-9)


def test_stiffness_time_derivatives_and_printed_eq21(paper_hoist):
    """dke/dt, d²ke/dt² by jets against finite differences, and against the print.

    The printed Eq. (21) gives d(2ke)/dt = -2[v A/l² + v T0/(L-l)²]: the sign of its
    second term is wrong (d/dl T0/(L-l) = +T0/(L-l)²).  Its d²(2ke)/dt² is right.
    """
    h = paper_hoist
    prof = trapezoidal(5.0, 395.0, 6.0, 0.75)
    t = np.array([4.0, 30.0, 70.0])  # inside segments (no corner)
    st = prof(t)
    k = h.ke(Jet(st.length, st.velocity, st.acceleration))
    dt = 1e-4
    kp, km, k0 = (h.ke(prof(t + s).length) for s in (dt, -dt, 0.0))
    np.testing.assert_allclose(k.f1, (kp - km) / (2 * dt), rtol=1e-7)
    np.testing.assert_allclose(k.f2, (kp - 2 * k0 + km) / dt**2, rtol=1e-4)
    A, L, l, v, a = h.T0 + h.rho2 * h.g * h.L, h.L, st.length, st.velocity, st.acceleration
    printed_d1 = -2 * (v * A / l**2 + v * h.T0 / (L - l) ** 2)
    printed_d2 = -2 * (a * A / l**2 - a * h.T0 / (L - l) ** 2 - 2 * v**2 * A / l**3
                       - 2 * v**2 * h.T0 / (L - l) ** 3)
    np.testing.assert_allclose(2 * k.f2, printed_d2, rtol=1e-10)
    assert not np.allclose(2 * k.f1, printed_d1, rtol=1e-3)
    corrected_d1 = -2 * (v * A / l**2 - v * h.T0 / (L - l) ** 2)
    np.testing.assert_allclose(2 * k.f1, corrected_d1, rtol=1e-12)


@pytest.mark.parametrize("a", [0.0, 0.75, -0.75])
def test_wave_velocity_closed_form_is_eq16(paper_hoist, a):
    h = paper_hoist
    for l in (5.0, 200.0, 395.0):
        travel = quad(lambda x, l=l: 1 / np.sqrt(h.tension(x, l, a) / h.rho1), 0, l)[0]
        assert h.wave_velocity(l, a) == pytest.approx(l / travel, rel=1e-12)


def test_model_rejects_impossible_parameters():
    with pytest.raises(ParameterError, match=r"`system.rho1` = -1\.8 kg/m must be positive"):
        Hoist(rho1=-1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4)
    with pytest.raises(ParameterError, match=r"`system.T0` = 0 N must be positive.*slack"):
        Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=0.0)
    with pytest.raises(ParameterError, match=r"`system.guide_stiffness` = .stiff. is not known"):
        Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4, guide_stiffness="stiff")
    h = Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4)
    with pytest.raises(ParameterError, match=r"`l` = 400 m puts the conveyance outside"):
        h.check_length("l", [100.0, 400.0])
    with pytest.raises(ParameterError, match=r"`a` = 9\.81 m/s\^2 would make the hoisting rope"):
        h.check_acceleration("a", 9.81)
