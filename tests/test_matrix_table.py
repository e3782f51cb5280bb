"""The true modes' matrices tabulated in the length (hoistsim.solvers.modal.matrix_table):
the decomposition into parts of l is exact, the interpolation meets its tolerance, and the
run it feeds is the run without it."""

import dataclasses

import numpy as np
import pytest

import hoistsim as hs
from hoistsim.model.kinematics import Kinematics, Prescribed
from hoistsim.solvers.modal import matrix_table as mt
from hoistsim.solvers.modal.solver import ModalModel

from .conftest import PAPER_TOML


@pytest.fixture(scope="module")
def paper_case():
    """The paper's case file (20 modes)."""
    return hs.load_case(PAPER_TOML)


def _model(case, **solver):
    pres = Prescribed(case.motion, case.excitation, ())
    kin = pres(case.time_grid())
    settings = case.solver.replace(method="modal", **solver)
    return ModalModel(case.hoist, kin, settings, case.initial, pres, False), pres


def _times(t_end, rng):
    """Random times of a run, dense in its last half second (the anchors)."""
    return np.sort(np.concatenate([rng.uniform(0.0, t_end, 300),
                                   t_end - rng.uniform(0.0, 0.5, 100), [0.0, t_end]]))


def _untabulated(model, t):
    saved, model._matrices = model._matrices, None
    try:
        return model.system(t)
    finally:
        model._matrices = saved


class _Exact:
    """The parts evaluated at each length instead of interpolated."""

    def __init__(self, model):
        g = model.galerkin
        self.f = lambda l: mt._parts(g.basis, model._table, g.xi, g.weights, l)

    def __call__(self, l):
        return self.f(l)


def _loaded(kin: Kinematics, rng) -> Kinematics:
    """``kin`` with a rope load and a conveyance force varying in time (any values: the
    decomposition must carry them whatever they are)."""
    return dataclasses.replace(kin, F=rng.uniform(-200.0, 200.0, kin.l.size),
                               f=rng.uniform(-3.0, 3.0, kin.l.size))


@pytest.mark.parametrize("m1", [530.0, 1.0])
def test_decomposition_in_parts_of_l_is_the_weak_form_to_round_off(paper_case, m1):
    """M = M(l), C = v C₁, K = W s sᵀ + (g − a) K_T + v² K_v + (a/2) C₁ and
    F = −χ F_χ + (e/l)(g − a) F_T + f F_f + F φ (theory §6.6) against Eqs. (6.4a–d)
    assembled at each time, with loads, along the paper's descent into the anchors."""
    case = dataclasses.replace(paper_case, hoist=dataclasses.replace(paper_case.hoist, m1=m1))
    model, pres = _model(case)
    assert model._matrices is not None
    rng = np.random.default_rng(3)
    t = _times(float(model.kin.time[-1]), rng)
    kin = _loaded(pres(t), rng)
    table = mt.MatrixTable(model.galerkin.basis, _Exact(model))
    got = table.system(kin)
    g = model.galerkin
    from hoistsim.solvers.modal.model import GalerkinModel

    exact = GalerkinModel(case.hoist, kin, g.basis, None, model._phases(kin)).matrices(slice(None))
    for name, a, b in zip("MCKF", got, exact, strict=True):
        # each time against its own size: K grows without bound at the anchors
        axes = tuple(range(1, b.ndim))
        size = np.maximum(np.abs(b).max(axis=axes), 1e-300)
        err = np.abs(a - b).max(axis=axes) / size
        assert np.all(err[size > 1e-12 * size.max()] < 1e-11), (name, err.max())


def test_interpolated_matrices_meet_the_table_tolerance(paper_case):
    """At random times the table's M, C, K, F are those assembled at each time, to the
    tolerances of their parts (a few times the last coefficients' size)."""
    model, pres = _model(paper_case)
    t = _times(float(model.kin.time[-1]), np.random.default_rng(5))
    got = model.system(t)
    exact = _untabulated(model, t)
    tol = {"M": 50 * mt.TOLERANCES["M"], "C": 50 * mt.TOLERANCES["C1"],
           "K": 50 * mt.TOLERANCES["Kv"], "F": 50 * mt.TOLERANCES["FT"]}
    for name, a, b in zip("MCKF", got, exact, strict=True):
        err = np.abs(a - b).max() / np.abs(b).max()
        assert err < tol[name], (name, err)
        assert err > 0.0  # the table answered, not the exact assembly


@pytest.mark.slow
def test_the_run_on_the_table_is_the_run_without_it(paper_case):
    """On the same steps, Y with and without the table agree far below the integrator's
    tolerance (measured 2e-8 of max|Y|; the time-integration error is 8e-6); the model
    lets go of its table after the march."""
    model, _ = _model(paper_case)
    traj = model.integrate()
    assert model._matrices is None
    Y = model.mass_displacement(traj)
    Y0 = model.mass_displacement(model.integrate(steps=traj.steps))
    assert np.abs(Y - Y0).max() / np.abs(Y0).max() < 1e-7


def test_panels_refine_at_the_anchors_and_stay_long_mid_shaft(paper_case):
    model, _ = _model(paper_case)
    e = model._matrices.table.edges
    assert e[0] == pytest.approx(5.0) and e[-1] == pytest.approx(395.0)
    w = np.diff(e)
    assert w[-1] < 1e-2 * w.max()
    assert w.max() > 20.0


def test_other_bases_and_newmark_assemble_at_each_time(paper_case):
    """The printed formulation, the assumed modes and Newmark-β have no table."""
    for solver in ({"formulation": "paper"}, {"basis": "amm"}, {"integrator": "newmark"}):
        model, _ = _model(paper_case, **solver)
        assert model._matrices is None, solver


# --------------------------------------------------------------------------------------
# the panel interpolation on functions with known answers
# --------------------------------------------------------------------------------------
def test_panel_table_of_a_smooth_function_meets_its_tolerance():
    f = lambda x: np.stack([np.sin(3 * x), np.exp(x)], axis=1)  # noqa: E731
    groups = [slice(0, 1), slice(1, 2)]
    table = mt.PanelTable.build(f, 0.0, 2.0, groups, [1e-12, 1e-12])
    x = np.linspace(0.0, 2.0, 1001)
    err = np.abs(table(x) - f(x)).max(axis=0) / np.abs(f(x)).max(axis=0)
    assert np.all(err < 1e-11)
    assert table.valid.all() and table.valid_at(x).all()
    assert table.valid.size == mt.FIRST_PANELS  # degree 24 needs no refinement here


def test_panel_table_refines_towards_a_near_singularity():
    """1/(2.001 − x): the panels shrink towards x = 2 and the values meet the tolerance."""
    f = lambda x: (1.0 / (2.001 - x))[:, None]  # noqa: E731
    table = mt.PanelTable.build(f, 0.0, 2.0, [slice(0, 1)], [1e-12])
    x = np.linspace(0.0, 2.0, 4001)
    assert np.abs(table(x) - f(x)).max() / np.abs(f(x)).max() < 1e-10
    w = np.diff(table.edges)
    assert w[-1] < 1e-2 * w[0]


def test_panel_table_refuses_what_it_cannot_interpolate():
    """A jump cannot be interpolated: its panel ends short and not valid, so that the
    caller assembles there; outside the span nothing is covered; NaN gives no table."""
    f = lambda x: np.where(x < 1.0 / 3.0, 0.0, 1.0)[:, None]  # noqa: E731
    table = mt.PanelTable.build(f, 0.0, 1.0, [slice(0, 1)], [1e-12])
    assert table is not None and not table.valid.all()
    assert not table.valid_at(np.array([1.0 / 3.0])).any()
    assert table.valid_at(np.array([0.9])).all()
    assert not table.valid_at(np.array([1.5])).any()
    assert mt.PanelTable.build(lambda x: np.full((x.size, 1), np.nan), 0.0, 1.0,
                               [slice(0, 1)], [1e-12]) is None
    assert mt.PanelTable.build(f, 1.0, 1.0, [slice(0, 1)], [1e-12]) is None


def test_a_table_over_its_memory_limit_is_not_built():
    f = lambda x: np.tile(np.sin(x)[:, None], (1, 1000))  # noqa: E731
    assert mt.PanelTable.build(f, 0.0, 1.0, [slice(0, 1000)], [1e-12],
                               max_bytes=1000) is None


@pytest.mark.slow
def test_simulate_uses_the_table_and_keeps_its_answer(paper_case):
    """End to end: the tabulated run's Y is the untabulated one's within the integration
    error it states."""
    res = hs.simulate(paper_case, progress=False)
    import hoistsim.solvers.modal.solver as ms

    saved = ms._matrix_table
    ms._matrix_table = lambda *a: None
    try:
        ref = hs.simulate(paper_case, progress=False)
    finally:
        ms._matrix_table = saved
    from hoistsim.analysis.accuracy import judged

    keep = judged(ref.time, ref.kin.l, paper_case.hoist.L)  # where the estimate speaks
    Y, Y0 = res.mass_displacement[keep], ref.mass_displacement[keep]
    ds = res.to_xarray()
    assert np.abs(Y - Y0).max() / np.abs(Y0).max() < 0.1 * ds.attrs["error_estimate"]


# --------------------------------------------------------------------------------------
# what review found: a table tried and refused must cost little; the budget counts it
# as it is; a block that touches a panel the table could not converge on
# --------------------------------------------------------------------------------------
def _counting(monkeypatch):
    count = [0]
    parts = mt._parts

    def counted(*args):
        count[0] += args[-1].size
        return parts(*args)

    monkeypatch.setattr(mt, "_parts", counted)
    return count


def test_rigid_rails_are_tabulated_with_the_conveyance_judged_against_one(paper_case,
                                                                          monkeypatch):
    """With rigid rails U_i(l) is round-off (1e-13): judged against its own size it never
    converged, and the table was refused after 3 s of refinement; against |U| = 1 it is a
    table like any other."""
    count = _counting(monkeypatch)
    hoist = dataclasses.replace(paper_case.hoist, rail_stiffness=float("inf"))
    model, _ = _model(dataclasses.replace(paper_case, hoist=hoist))
    assert model._matrices is not None and model._matrices.table.valid.all()
    assert count[0] <= 3000
    t = _times(float(model.kin.time[-1]), np.random.default_rng(2))
    for a, b in zip(model.system(t), _untabulated(model, t), strict=True):
        assert np.abs(a - b).max() <= 1e-8 * np.abs(b).max()


def test_a_run_over_less_than_a_metre_of_rope_is_not_tabulated(paper_case, monkeypatch):
    """0.05 s of the paper's descent (0.9 mm of rope): the phases' derivatives are at their
    rounding floor there, and the table was refused after 2.8 s; now it is not tried."""
    count = _counting(monkeypatch)
    case = paper_case.replace(solver=paper_case.solver.replace(t_end=0.05, dt=0.01))
    model, _ = _model(case)
    assert model._matrices is None and count[0] == 0


def test_a_table_that_cannot_converge_is_refused_within_its_evaluation_limit():
    """Noise never converges: refused after at most MAX_EVALUATIONS evaluations."""
    count = [0]
    rng = np.random.default_rng(0)

    def noise(x):
        count[0] += x.size
        return rng.normal(size=(x.size, 1))

    assert mt.PanelTable.build(noise, 0.0, 1.0, [slice(0, 1)], [1e-12]) is None
    assert count[0] <= mt.MAX_EVALUATIONS


def test_the_budget_counts_the_table_it_may_build():
    """3 modes: a few MB, not the 128 MiB of a cap (which refused `--modes 3` at 120 MB);
    never more than MAX_BYTES and one chunk."""
    assert mt.most_bytes(3, 18) < 6e6
    assert mt.most_bytes(50, 112) <= mt.MAX_BYTES + 8 * 12 * mt.CHUNK * 112 * 50


def test_a_block_reaching_an_unconverged_panel_assembles_those_times_only(paper_case):
    """m1 = 10 t: the last panels before the anchors do not converge; a block of times
    across them takes the table where it is valid and the assembly elsewhere."""
    hoist = dataclasses.replace(paper_case.hoist, m1=1.0e4)
    model, pres = _model(dataclasses.replace(paper_case, hoist=hoist))
    table = model._matrices
    assert table is not None and not table.table.valid.all()
    t = _times(float(model.kin.time[-1]), np.random.default_rng(4))
    valid = table.valid_at(pres(t).l)
    assert valid.any() and not valid.all()
    for a, b in zip(model.system(t), _untabulated(model, t), strict=True):
        axes = tuple(range(1, b.ndim))
        err = np.abs(a - b).max(axis=axes) / np.maximum(np.abs(b).max(axis=axes), 1e-300)
        assert np.all(err[~valid] == 0.0)  # assembled exactly there
        assert err.max() < 1e-6


def test_a_table_is_built_once_per_basis_and_span(paper_case, monkeypatch):
    """The two axes of a loaded run and the two directions of a clearance check ask for
    the same tables: the second ask evaluates nothing and gets the same (read-only) phase
    table and matrix table; another span is another table."""
    model, pres = _model(paper_case)
    count = _counting(monkeypatch)
    again, _ = _model(paper_case)
    assert count[0] == 0
    assert again._matrices is model._matrices and again._table is model._table
    assert not again._table.values.flags.writeable
    g = model.galerkin
    other = mt.MatrixTable.build(g.basis, model._table, g.xi, g.weights, 5.0, 300.0)
    assert other is not model._matrices and count[0] > 0
