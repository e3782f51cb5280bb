"""Tests of the collocation integrator (``hoistsim.solvers.integrators.collocation``) on problems
with known solutions."""

from __future__ import annotations

import numpy as np
import pytest

from hoistsim.errors import SolverError
from hoistsim.solvers.integrators.collocation import IntegrationError, integrate
from hoistsim.solvers.integrators.tableaux import collocation


def constant_system(m, c, k, f=None):
    """``system(t)`` for constant matrices (scalars or (n, n)) and a load ``f(t) -> (k, n)``."""
    m, c, k = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (m, c, k))
    n = m.shape[0]

    def system(t):
        nt = t.size
        F = np.zeros((nt, n)) if f is None else f(t)
        return (np.broadcast_to(m, (nt, n, n)), np.broadcast_to(c, (nt, n, n)),
                np.broadcast_to(k, (nt, n, n)), F)

    return system


def manufactured():
    """A coupled 2-DOF system with M, C, K varying in time and q* = known."""
    def q_exact(t):
        return np.stack([np.sin(2.0 * t) * np.exp(-0.1 * t), np.cos(3.0 * t) + 0.2 * t], 1)

    def qd_exact(t):
        return np.stack([(2.0 * np.cos(2.0 * t) - 0.1 * np.sin(2.0 * t)) * np.exp(-0.1 * t),
                         -3.0 * np.sin(3.0 * t) + 0.2], 1)

    def qdd_exact(t):
        return np.stack([(-4.0 * np.sin(2.0 * t) - 0.4 * np.cos(2.0 * t)
                          + 0.01 * np.sin(2.0 * t)) * np.exp(-0.1 * t),
                         -9.0 * np.cos(3.0 * t)], 1)

    def system(t):
        nt = t.size
        M = np.empty((nt, 2, 2))
        M[:, 0, 0], M[:, 1, 1] = 1.0 + 0.5 * np.sin(t), 2.0 + np.cos(0.5 * t)
        M[:, 0, 1] = M[:, 1, 0] = 0.3 * np.cos(t)
        C = np.empty((nt, 2, 2))
        C[:, 0, 0], C[:, 1, 1] = 0.2, 0.1 * (1.0 + np.sin(2.0 * t))
        C[:, 0, 1], C[:, 1, 0] = 0.5 * np.sin(t), -0.5 * np.sin(t)  # gyroscopic
        K = np.empty((nt, 2, 2))
        K[:, 0, 0], K[:, 1, 1] = 4.0 + t, 9.0 + 2.0 * np.sin(t)
        K[:, 0, 1] = K[:, 1, 0] = -1.0
        F = (np.einsum("tij,tj->ti", M, qdd_exact(t)) + np.einsum("tij,tj->ti", C, qd_exact(t))
             + np.einsum("tij,tj->ti", K, q_exact(t)))
        return M, C, K, F

    return system, q_exact, qd_exact, qdd_exact


METHODS = {"radau4": 7, "lobatto4": 6, "gauss3": 6, "radau3": 5, "lobatto3": 4, "gauss2": 4}


# ----------------------------------------------------------------------------
# closed-form single degree of freedom
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("method", list(METHODS))
def test_undamped_harmonic(method):
    w = 2.0
    t = np.linspace(0.0, 20.0, 401)
    r = integrate(constant_system(1.0, 0.0, w * w), (0.0, 20.0), [1.0], [0.0], rtol=1e-6,
                  atol=1e-12, t_eval=t, method=method)
    assert np.max(np.abs(r.q[:, 0] - np.cos(w * t))) < 1e-5
    assert np.max(np.abs(r.qd[:, 0] + w * np.sin(w * t))) < 1e-4
    assert np.max(np.abs(r.qdd[:, 0] + w * w * np.cos(w * t))) < 1e-3
    assert r.n_system_calls < r.n_steps


def test_damped():
    w, z = 3.0, 0.05
    wd = w * np.sqrt(1 - z * z)
    t = np.linspace(0.0, 15.0, 301)
    exact = np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
    r = integrate(constant_system(2.0, 2.0 * 2 * z * w, 2.0 * w * w), (0.0, 15.0), [1.0],
                  [0.0], rtol=1e-7, atol=1e-12, t_eval=t)
    assert np.max(np.abs(r.q[:, 0] - exact)) < 1e-6


def test_forced_from_rest():
    w, W, F0 = 2.0, 1.3, 0.7

    def f(t):
        return F0 * np.cos(W * t)[:, None]

    t = np.linspace(0.0, 30.0, 601)
    exact = F0 / (w * w - W * W) * (np.cos(W * t) - np.cos(w * t))
    r = integrate(constant_system(1.0, 0.0, w * w, f), (0.0, 30.0), [0.0], [0.0], rtol=1e-6,
                  atol=1e-8, t_eval=t)
    assert np.max(np.abs(r.q[:, 0] - exact)) < 1e-5 * np.max(np.abs(exact))


def test_time_varying_manufactured():
    system, qe, qde, qdde = manufactured()
    t = np.linspace(0.0, 10.0, 501)
    r = integrate(system, (0.0, 10.0), qe(np.zeros(1))[0], qde(np.zeros(1))[0], rtol=1e-8,
                  atol=1e-12, t_eval=t)
    assert np.max(np.abs(r.q - qe(t))) < 1e-7
    assert np.max(np.abs(r.qd - qde(t))) < 1e-6
    assert np.max(np.abs(r.qdd - qdde(t))) < 1e-4


# ----------------------------------------------------------------------------
# orders and tolerances
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("method,order", list(METHODS.items()))
def test_convergence_order(method, order):
    """Fixed steps (h_min = h_max = h): fitted order of the step-end values."""
    system, qe, qde, _ = manufactured()
    q0, qd0 = qe(np.zeros(1))[0], qde(np.zeros(1))[0]
    hs = np.array([0.2, 0.1, 0.05]) if order >= 5 else np.array([0.1, 0.05, 0.025])
    errs = []
    for h in hs:
        r = integrate(system, (0.0, 4.0), q0, qd0, rtol=1.0, h_max=h, h_min=h, h0=h,
                      method=method)
        assert np.allclose(np.diff(r.t_steps), h)
        errs.append(np.max(np.abs(r.q[-1] - qe(np.array([4.0]))[0])))
    p = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert abs(p - order) < 0.4, (p, errs)


def test_dense_output_order():
    """The quintic Hermite dense output keeps the order of the method between steps."""
    system, qe, qde, _ = manufactured()
    q0, qd0 = qe(np.zeros(1))[0], qde(np.zeros(1))[0]
    hs = np.array([0.2, 0.1, 0.05])
    t = np.linspace(0.0, 4.0, 1001)
    errs = []
    for h in hs:
        r = integrate(system, (0.0, 4.0), q0, qd0, rtol=1.0, h_max=h, h_min=h, h0=h, t_eval=t)
        errs.append(np.max(np.abs(r.q - qe(t))))
    assert np.polyfit(np.log(hs), np.log(errs), 1)[0] > 5.4


@pytest.mark.parametrize("problem", ["harmonic", "damped", "manufactured"])
def test_tolerance_proportionality(problem):
    if problem == "harmonic":
        w = 2.0
        system, q0, qd0, T = constant_system(1.0, 0.0, w * w), [1.0], [0.0], 20.0

        def exact(t):
            return np.cos(w * t)[:, None]
    elif problem == "damped":
        w, z = 3.0, 0.05
        wd = w * np.sqrt(1 - z * z)
        system, q0, qd0, T = constant_system(1.0, 2 * z * w, w * w), [1.0], [0.0], 15.0

        def exact(t):
            return (np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t)))[:, None]
    else:
        system, exact, qde, _ = manufactured()
        q0, qd0, T = exact(np.zeros(1))[0], qde(np.zeros(1))[0], 10.0
    t = np.linspace(0.0, T, 1001)
    scale = np.max(np.abs(exact(t)))
    rtols = 10.0 ** -np.arange(2.0, 8.0)
    errs = []
    for rtol in rtols:
        r = integrate(system, (0.0, T), q0, qd0, rtol=rtol, atol=rtol * scale * 1e-3, t_eval=t)
        errs.append(np.max(np.abs(r.q - exact(t))) / scale)
    errs = np.array(errs)
    assert np.all(np.diff(errs) < 0), errs
    slope = np.polyfit(np.log(rtols), np.log(errs), 1)[0]
    assert 0.85 < slope < 1.15, slope
    if problem == "manufactured":  # proportional, but 10-40x below rtol (see the study)
        assert np.all(errs < rtols) and np.all(errs > 1e-3 * rtols), errs / rtols
    else:
        assert np.all(errs < 10.0 * rtols) and np.all(errs > 0.1 * rtols), errs / rtols


# ----------------------------------------------------------------------------
# breakpoints, stiffness, failures, estimates
# ----------------------------------------------------------------------------
def jump_system(tb=1.3, k1=1.0, k2=6.0):
    def system(t):
        nt = t.size
        K = np.where(t < tb, k1, k2)[:, None, None]
        return np.ones((nt, 1, 1)), np.zeros((nt, 1, 1)), K, np.zeros((nt, 1))

    def exact(t):
        w1, w2 = np.sqrt(k1), np.sqrt(k2)
        qb, vb = np.cos(w1 * tb), -w1 * np.sin(w1 * tb)
        after = qb * np.cos(w2 * (t - tb)) + vb / w2 * np.sin(w2 * (t - tb))
        return np.where(t < tb, np.cos(w1 * t), after)

    return system, exact


def test_breakpoints_honoured():
    tb = 1.3
    system, exact = jump_system(tb)
    t = np.linspace(0.0, 6.0, 601)
    r = integrate(system, (0.0, 6.0), [1.0], [0.0], rtol=1e-8, atol=1e-12, t_eval=t,
                  breakpoints=[tb, 3.0])
    assert np.any(r.t_steps == tb) and np.any(r.t_steps == 3.0)
    assert np.max(np.abs(r.q[:, 0] - exact(t))) < 1e-7
    # the acceleration jumps at tb: the dense output takes the right one-sided value
    right = np.flatnonzero(t >= tb)[:3]
    assert np.allclose(r.qdd[right, 0], -6.0 * r.q[right, 0], atol=1e-6)
    # without the breakpoint the integrator must work much harder or be less accurate
    r2 = integrate(system, (0.0, 6.0), [1.0], [0.0], rtol=1e-8, atol=1e-12, t_eval=t)
    assert r2.n_steps + 50 * r2.n_rejected > r.n_steps


def test_stiff_component_stays_stable():
    """A soft mode (1 rad/s) with a stiff one whose frequency grows like 1/(T − t)."""
    T = 5.0

    def system(t):
        nt = t.size
        w2 = (10.0 / np.maximum(T - t, 1e-6)) ** 2
        K = np.zeros((nt, 2, 2))
        K[:, 0, 0], K[:, 1, 1] = 1.0, w2
        K[:, 0, 1] = K[:, 1, 0] = 0.1
        K[:, 1, 1] += 0.01
        return np.broadcast_to(np.eye(2), (nt, 2, 2)), np.zeros((nt, 2, 2)), K, np.zeros((nt, 2))

    t = np.linspace(0.0, T, 501)
    for method in ("lobatto4", "radau3"):
        r = integrate(system, (0.0, T), [1.0, 0.0], [0.0, 1e-3], rtol=1e-6, atol=1e-10,
                      t_eval=t, h_min=1e-3, method=method)
        assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.qd))
        assert np.max(np.abs(r.q)) < 1.1
        energy = 0.5 * (r.qd[:, 0] ** 2 + r.q[:, 0] ** 2)
        assert np.max(np.abs(energy - 0.5)) < 0.05  # the soft mode keeps its energy
        assert r.n_forced > 0 and r.n_steps < 2000
    # with no step floor the steps shrink with T − t, still finite and bounded
    r = integrate(system, (0.0, T - 1e-3), [1.0, 0.0], [0.0, 1e-3], rtol=1e-6, atol=1e-10)
    assert np.all(np.isfinite(r.q)) and np.max(np.abs(r.q)) < 1.1


def test_nonfinite_state_raises():
    def system(t):
        nt = t.size
        K = np.where(t > 1.0, np.nan, 1.0)[:, None, None]
        return np.ones((nt, 1, 1)), np.zeros((nt, 1, 1)), K, np.zeros((nt, 1))

    with pytest.raises(IntegrationError, match="not finite") as err:
        integrate(system, (0.0, 3.0), [1.0], [0.0], rtol=1e-6)
    assert isinstance(err.value, SolverError)  # the CLI reports it with exit status 1


def test_bad_arguments():
    s = constant_system(1.0, 0.0, 1.0)
    with pytest.raises(ValueError):
        integrate(s, (1.0, 0.0), [1.0], [0.0])
    with pytest.raises(ValueError):
        integrate(s, (0.0, 1.0), [1.0], [0.0], rtol=0.0)
    with pytest.raises(ValueError):
        integrate(s, (0.0, 1.0), [1.0], [0.0], method="euler")


def test_richardson_estimate_is_reliable():
    system, qe, qde, _ = manufactured()
    t = np.linspace(0.0, 10.0, 501)
    for rtol in (1e-3, 1e-5):
        r = integrate(system, (0.0, 10.0), qe(np.zeros(1))[0], qde(np.zeros(1))[0],
                      rtol=rtol, atol=1e-12, t_eval=t, richardson=True)
        true = np.max(np.abs(r.q - qe(t)))
        assert r.error_estimate_kind == "richardson"
        assert 0.3 * true < r.error_estimate < 3.0 * true


def test_tableaux():
    for fam, s, p in [("gauss", 3, 6), ("radau", 3, 5), ("lobatto", 4, 6)]:
        tab = collocation(fam, s)
        assert tab.order == p and np.isclose(tab.b.sum(), 1.0)
        k = np.arange(p)
        # the order conditions of the quadrature: Σ b c^k = 1/(k+1) for k < p
        assert np.allclose((tab.b[:, None] * tab.c[:, None] ** k).sum(0), 1.0 / (k + 1))


def _banded_chain(n=14, p=2):
    """A time-varying chain of ``n`` masses coupled to ``p`` neighbours each side, as dense and
    as banded (:class:`BandedStack`) systems; a load drives the first mass."""
    from hoistsim.solvers.integrators.banded import BandedStack

    rng = np.random.default_rng(3)
    base = {key: rng.uniform(0.2, 1.0, (2 * p + 1, n)) for key in ("M", "C", "K")}
    for key, lead in (("M", 4.0), ("C", 0.0), ("K", 30.0)):
        base[key][p] += lead  # diagonally dominant: M and the stage matrices invertible

    def banded(t):
        s = (1.0 + 0.3 * np.sin(t))[:, None, None]
        mats = [BandedStack(base["M"][None] * (1.0 + 0.1 * np.cos(t))[:, None, None], p),
                BandedStack(0.05 * base["C"][None] * s, p), BandedStack(base["K"][None] * s, p)]
        F = np.zeros((t.size, n))
        F[:, 0] = np.sin(3.0 * t)
        return (*mats, F)

    def dense(t):
        M, C, K, F = banded(t)
        return M.todense(), C.todense(), K.todense(), F

    return banded, dense


@pytest.mark.parametrize("method", ["radau4", "lobatto4"])
def test_banded_system_gives_the_dense_answer(method):
    """A system that returns banded stacks is integrated as its dense twin: the interleaved
    banded stage solve (Radau IIA) and the dense fallback (Lobatto, explicit first stage)
    take the same steps to the same state."""
    banded, dense = _banded_chain()
    n, t = 14, np.linspace(0.0, 4.0, 81)
    q0, qd0 = np.linspace(0.0, 1e-2, n), np.zeros(n)
    kw = dict(rtol=1e-7, atol=1e-10, t_eval=t, method=method)
    rb = integrate(banded, (0.0, 4.0), q0, qd0, **kw)
    rd = integrate(dense, (0.0, 4.0), q0, qd0, **kw)
    assert rb.n_steps == rd.n_steps and rb.n_steps > 10
    assert rb.n_rejected == rd.n_rejected
    scale = np.abs(rd.q).max()
    assert np.abs(rb.q - rd.q).max() <= 1e-11 * scale
    assert np.abs(rb.qd - rd.qd).max() <= 1e-10 * np.abs(rd.qd).max()


def test_banded_filter_is_the_dense_filter():
    """The factored filter of banded steps applies (M + γhC + γ²h²K)⁻¹ [M, −γhK] exactly as
    the dense filter matrix does, also after indexing, emptying and assignment (what the
    step subdivision does with it)."""
    from hoistsim.solvers.integrators._banded_maps import BandedFilter
    from hoistsim.solvers.integrators._collocation_maps import (
        FILTER_GAMMA,
        _filter_maps,
        apply_filter,
        empty_maps,
    )

    banded, _ = _banded_chain(n=14, p=2)
    t = np.array([0.0, 0.7, 1.9, 3.1])
    M, C, K, _ = banded(t)
    h = np.array([0.05, 0.2, 0.01, 1.3])
    dense = _filter_maps(h, M.todense(), C.todense(), K.todense())
    fac = BandedFilter.build(FILTER_GAMMA * h, M, C, K)
    x = np.random.default_rng(2).standard_normal((4, 28))
    want = np.einsum("bij,bj->bi", dense, x)
    np.testing.assert_allclose(apply_filter(fac, x), want, rtol=1e-12, atol=1e-12)
    mixed = empty_maps(fac, 4)
    mixed[[0, 1]] = fac[[2, 3]]
    mixed[[2, 3]] = fac[[0, 1]]
    np.testing.assert_allclose(apply_filter(mixed, x[[2, 3, 0, 1]]), want[[2, 3, 0, 1]],
                               rtol=1e-12, atol=1e-12)


def test_banded_stack_algebra():
    """BandedStack: dense form, indexing, combination and solve agree with numpy."""
    banded, _ = _banded_chain()
    M, C, K, _ = banded(np.array([0.0, 0.7, 1.9]))
    A = M + 0.3 * C + np.array([1.0, 2.0, 3.0])[:, None, None] * K
    dense = (M.todense() + 0.3 * C.todense()
             + np.array([1.0, 2.0, 3.0])[:, None, None] * K.todense())
    np.testing.assert_allclose(A.todense(), dense, rtol=1e-14)
    np.testing.assert_allclose(A[1:].todense(), dense[1:], rtol=1e-14)
    b = np.arange(3.0 * 14).reshape(3, 14)
    np.testing.assert_allclose(A.solve(b), np.linalg.solve(dense, b[..., None])[..., 0],
                               rtol=1e-12)
    assert A.shape == (3, 14, 14)


@pytest.mark.parametrize("n", [4, 12, 13, 40])
def test_the_stage_matvecs_equal_the_dense_products(n):
    """``BandedStepMaps._matvec`` (BLAS dgbmv, or the gather below 2p + 1 rows) is the
    dense ``A_i x`` of each stage to round-off."""
    from hoistsim.solvers.integrators._banded_maps import BandedStepMaps
    from hoistsim.solvers.integrators.banded import BandedStack

    p, s = 6, 4
    rng = np.random.default_rng(n)
    ab = rng.standard_normal((s, 2 * p + 1, n))
    for d in range(-p, p + 1):  # the corners of the storage hold no entry: zero them
        j = np.arange(n)
        ab[:, p + d, (j + d < 0) | (j + d >= n)] = 0.0
    x = rng.standard_normal(n)
    maps = BandedStepMaps.__new__(BandedStepMaps)
    maps.n, maps.p = n, p
    dense = BandedStack(ab, p).todense()
    np.testing.assert_allclose(maps._matvec(ab, x), dense @ x, rtol=0, atol=1e-12)
