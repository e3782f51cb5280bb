"""The direct (spectral-element) solver: exact checks and agreement with the modal solver."""

import numpy as np
import pytest
import scipy.linalg
import xarray as xr
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.summary import peak
from hoistsim.app.casefile import case_from_dict
from hoistsim.app.cli import main
from hoistsim.model.kinematics import Kinematics
from hoistsim.solvers.direct.mesh import SpectralMesh
from hoistsim.solvers.direct.model import DirectModel
from hoistsim.solvers.integrators.banded import Banded, solve
from hoistsim.solvers.integrators.newmark import newmark, newmark_stepwise

from .conftest import PAPER_TOML


def _stationary_kin(l, nt=2, T=1.0):
    t = np.linspace(0.0, T, nt)
    z = np.zeros(nt)
    return Kinematics(t, np.full(nt, l), z, z, z, z, z, z)


def test_mesh_matrices_integrate_exactly():
    m = SpectralMesh(5, 4).matrices()
    one = np.ones(21)
    xi = SpectralMesh(5, 4).nodes
    assert one @ m["P0"] @ one == pytest.approx(1.0, rel=1e-14)  # ∫ 1 dξ
    assert xi @ m["P0"] @ one == pytest.approx(0.5, rel=1e-14)  # ∫ ξ dξ
    assert np.abs(m["D0"] @ one).max() < 1e-12  # constants have no strain
    assert xi @ m["D1"] @ xi == pytest.approx(0.5, rel=1e-14)  # ∫ (1 − ξ) dξ
    assert xi @ m["P2"] @ xi == pytest.approx(1 / 3, rel=1e-14)  # ∫ (1 − ξ)² dξ
    assert one @ m["P1"] @ xi == pytest.approx(0.5, rel=1e-14)  # ∫ (1 − ξ) · 1 · 1 dξ


def test_banded_algebra_matches_dense():
    rng = np.random.default_rng(1)
    A = np.triu(np.tril(rng.random((25, 25)) + 5 * np.eye(25), 3), -3)
    B = Banded.from_dense(A, 3)
    x = rng.random(25)
    np.testing.assert_allclose(B @ x, A @ x, rtol=1e-14)
    np.testing.assert_allclose((2.0 * B + B).todense(), 3 * A, rtol=1e-14)
    np.testing.assert_allclose(solve(B, x), np.linalg.solve(A, x), rtol=1e-12)


@pytest.mark.parametrize("mesh, tol", [("uniform", 1e-11), ("graded", 2e-9)])
@pytest.mark.parametrize("rail", [False, True])
@pytest.mark.parametrize("l", [20.0, 200.0, 390.0])
def test_stationary_standing_waves_are_the_exact_modes(paper_hoist, rail, l, mesh, tol):
    """Fixed length, no motion: the direct system's eigenfrequencies are the Bessel roots
    (cable-guided), and the pinned roots for a rail-guided hoist. The graded mesh, finer
    toward the conveyance and coarser at the head sheave, carries the six lowest modes
    to 8.4e-10 (uniform: 1.3e-12)."""
    h = paper_hoist.as_rail() if rail else paper_hoist
    d = DirectModel(h, _stationary_kin(l), elements=16, order=6, mesh=mesh)
    M, _, K, _ = d.system(0)
    M, K = M.todense(), K.todense()
    if rail:  # pinned: drop the conveyance's node (its 1e15 N/m pin would spoil the QZ
        M, K = M[:-1, :-1], K[:-1, :-1]  # accuracy of the small eigenvalues, ~eps·|K|/λ)
    om = np.sqrt(np.sort(scipy.linalg.eigvals(K, M).real))[:6]
    np.testing.assert_allclose(om, hs.natural_frequencies(h, [l], 6, method="exact")[0],
                               rtol=tol)


def test_free_energy_of_a_stationary_hoist_is_conserved(paper_hoist):
    """Unforced, fixed length: E = ½ u̇ᵀ M u̇ + ½ uᵀ K u is constant (to round-off)."""
    nt = 2001
    d = DirectModel(paper_hoist, _stationary_kin(150.0, nt, 20.0), elements=8, order=6)
    xi = d.mesh.nodes[1:]
    r = newmark_stepwise(d.kin.time, d.system, 0.01 * np.sin(np.pi * xi), 0 * xi,
                         solve=solve)
    M, _, K, _ = d.system(0)
    E = np.array([0.5 * v @ (M @ v) + 0.5 * u @ (K @ u) for u, v in zip(r.q, r.q_dot, strict=True)])
    assert np.abs(E / E[0] - 1).max() < 3e-13  # measured 2.8e-14


def test_stepwise_and_batched_newmark_agree():
    rng = np.random.default_rng(0)
    nt, n = 301, 3
    t = np.linspace(0, 3, nt)
    M = np.eye(n)[None] * (2 + np.sin(t))[:, None, None]
    C = 0.1 * rng.random((n, n))[None].repeat(nt, 0)
    K = (np.diag([4.0, 9.0, 16.0]) + rng.random((n, n)))[None] * (1 + 0.1 * t)[:, None, None]
    F = np.sin(np.outer(t, [1.0, 2.0, 3.0]))
    a = newmark(t, M, C, K, F, np.ones(n), np.zeros(n))
    b = newmark_stepwise(t, lambda k: (M[k], C[k], K[k], F[k]), np.ones(n), np.zeros(n))
    np.testing.assert_allclose(a.q, b.q, rtol=1e-10, atol=1e-12)


def _short(case, t_end):
    from dataclasses import replace

    return replace(case, solver=replace(case.solver, t_end=t_end))


@pytest.mark.slow
def test_direct_agrees_with_modal_on_the_paper_case():
    """First 40 s of the paper's case: two independent discretisations, same dt.

    Measured: max|ΔY| 1.06e-4 of max|Y| (docs/verification.md §2: 1.1e-4 … 1.6e-4 in the
    bulk), the rope 30 m above 1.7e-4, the orders q1…q6 1.6e-4.
    """
    case = _short(hs.load_case(PAPER_TOML), 40.0)
    m = hs.simulate(case, modes=20, progress=False)
    d = hs.simulate(case, method="direct", elements=12, order=6, progress=False)
    S = np.abs(d.mass_displacement).max()
    assert np.abs(m.mass_displacement - d.mass_displacement).max() < 5e-4 * S
    a_m, a_d = (np.nan_to_num(r.displacement_above_mass[:, 0]) for r in (m, d))
    assert np.abs(a_m - a_d).max() < 1e-3 * np.abs(a_d).max()
    # the direct field projected on the true modes gives the same orders
    assert np.abs(m.q[:, :6] - d.q[:, :6]).max() < 1e-3 * np.abs(m.q[:, :6]).max()


@pytest.mark.slow
def test_direct_hoisting_from_the_anchor_is_stable_and_agrees():
    case = case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=395.0, l_end=5.0, v_max=6.0, a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
        "solver": dict(t_end=40.0),
    })
    m = hs.simulate(case, modes=20, progress=False)
    d = hs.simulate(case, method="direct", elements=12, order=6, progress=False)
    assert d.mass_displacement[0] == 0.0 and np.all(np.isfinite(d.trajectory.state))
    S = np.abs(d.mass_displacement).max()
    # no spurious growth: the peak at 39.87 s is 35.91153 mm by the error-controlled direct
    # solver (12 × 6 elements), 35.91143 mm by the modal solver with 40 modes (the Newmark
    # value 35.9296 mm of the previous docs carried its first-order error at the corners)
    Y, _ = peak(d.time, d.mass_displacement)
    assert Y == pytest.approx(35.91148e-3, rel=2e-5)  # measured 1.5e-6 either way
    assert np.abs(m.mass_displacement - d.mass_displacement).max() < 1e-3 * S  # meas. 1.9e-4


def test_cli_simulate_direct_keeps_the_netcdf_contract(tmp_path):
    case = tmp_path / "short.toml"
    case.write_text(PAPER_TOML.read_text().replace("dt = 0.01", "dt = 0.02\nt_end = 10.0"))
    out = tmp_path / "d.nc"
    r = CliRunner().invoke(main, ["simulate", str(case), "--method", "direct", "--out",
                                  str(out), "--modes", "6"])
    assert r.exit_code == 0, r.output
    ds = xr.open_dataset(out)
    for name in ("length", "omega", "q", "mass_displacement", "displacement_above_mass"):
        assert name in ds and ds[name].attrs["units"]
    assert ds.attrs["solver_method"] == "direct" and ds.sizes["mode"] == 6
    ds.close()


@pytest.mark.slow
def test_deep_skip_s_curve_with_exact_guides_modal_equals_direct():
    """A heavier, deeper hoist (9 t, 1,050 m, exact heavy-rope guide stiffness, jerk-limited
    motion, two harmonics): the two solvers agree to 3e-4 of max|Y| (measured 6.3e-5)."""
    case = case_from_dict({
        "system": dict(rho1=6.0, rho2=4.0, m1=9000.0, L=1050.0, T0=1.2e5,
                       guide_stiffness="exact"),
        "motion": dict(profile="s-curve", l_start=20.0, l_end=1000.0, v_max=12.0, a_max=1.0,
                       j_max=0.5),
        "excitation": dict(kind="sines", amplitudes=[0.01, 0.005], frequencies=[2.0, 5.0]),
        "solver": dict(t_end=30.0, dt=0.01, modes=20),
    })
    m = hs.simulate(case, progress=False)
    d = hs.simulate(case, method="direct", elements=10, progress=False)
    S = np.abs(d.mass_displacement).max()
    assert np.abs(m.mass_displacement - d.mass_displacement).max() < 3e-4 * S


def test_paper_rail_stiffness_is_the_pinned_limit(paper_hoist):
    """ke = 1e8 N/m (the paper's rail) differs from the pinned limit by ~T/(l·2ke) < 1e-6."""
    l = [50.0, 200.0, 390.0]
    rail = hs.natural_frequencies(paper_hoist.as_rail(1e8), l, 6)
    pinned = hs.natural_frequencies(paper_hoist.as_rail(), l, 6)
    assert np.all(rail <= pinned) and np.abs(rail / pinned - 1).max() < 1e-6  # measured 5.4e-7


def test_graded_mesh_is_uniform_in_its_coordinate():
    """``graded_boundaries``: the element ends are equally spaced in the mean of the wave
    travel time ∫ dξ/c (c ∝ sqrt(1 + r(1 − ξ)), the tension g(m1 + ρ1 l(1 − ξ)), r = ρ1 l/m1)
    and of ln(1 + r(1 − ξ)), both normalised; for r → 0 they are uniform. Far from the
    end the elements go like the mean of c and of the distance to ξ = 1 + 1/r."""
    from scipy.integrate import quad

    from hoistsim.solvers.direct.mesh import SpectralMesh, graded_boundaries

    r, E = 40.0, 8
    b = graded_boundaries(E, r)

    def density(x):  # dχ/dξ, from its two halves
        z = 1.0 + r * (1.0 - x)
        return 0.5 * r / (2.0 * np.sqrt(z) * (np.sqrt(1.0 + r) - 1.0)) + 0.5 * r / (
            z * np.log1p(r))

    chi = [quad(density, b[k], b[k + 1])[0] for k in range(E)]
    np.testing.assert_allclose(chi, 1.0 / E, rtol=1e-9)
    np.testing.assert_allclose(graded_boundaries(E, 0.0), np.linspace(0, 1, E + 1))
    np.testing.assert_allclose(graded_boundaries(E, 1e-6), np.linspace(0, 1, E + 1),
                               atol=1e-6)
    h = np.diff(b)
    assert np.all(np.diff(h) < 0)  # finer toward the conveyance
    mesh = SpectralMesh(E, 4, b)  # its matrices: P0 sums to the length, D0 kills constants
    m = mesh.matrices()
    assert m["P0"].sum() == pytest.approx(1.0, rel=1e-13)
    assert np.abs(m["D0"] @ np.ones(mesh.n_dof)).max() < 1e-10
    x = mesh.nodes
    np.testing.assert_allclose(mesh.interpolation(np.array([0.3, 0.95])) @ x**3,
                               [0.3**3, 0.95**3], rtol=1e-12)
