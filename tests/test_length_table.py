"""The tabulated true-mode phases (hoistsim.model.length_table): against the root solve they
replace, at lengths the table never saw, and through the modal matrices they feed."""

import numpy as np
import pytest

from hoistsim import Hoist
from hoistsim.model.jet import Jet
from hoistsim.model.length_table import TOLERANCES, LengthTable
from hoistsim.model.modes import TrueModes


def _exact(modes: TrueModes, l, v, a) -> Jet:
    """The root solve along a motion, ``(n_t, n)``."""
    lj = Jet(l[:, None], v[:, None], a[:, None])
    return modes._phases(l, lj)


@pytest.mark.parametrize("hoist", [
    Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4),
    Hoist(rho1=1.8, rho2=1.0, m1=1.0, L=395.0, T0=3.0e4),  # a light conveyance: sharp veering
    Hoist(rho1=8.5, rho2=4.0, m1=12000.0, L=1200.0, T0=2.0e5, guide_stiffness="exact"),
])
def test_table_reproduces_the_root_solve_between_its_nodes(hoist):
    modes = TrueModes(hoist, 20)
    lo, hi = 5.0, hoist.L
    table = modes.table(lo, hi)
    assert table is not None
    rng = np.random.default_rng(7)
    # random lengths, and a dense run into the anchors where the conveyance mode climbs
    l = np.sort(np.concatenate([rng.uniform(lo, hi, 3000), np.linspace(hi - 2.0, hi, 2000)]))
    v, a = rng.uniform(-8.0, 8.0, l.size), rng.uniform(-1.0, 1.0, l.size)
    exact = _exact(modes, l, v, a)
    got = table.jet(Jet(l[:, None], v[:, None], a[:, None]))
    # Θ, Θ' and Θ'' to their tolerances at the checked points; between them the error
    # reaches 2.5x (Θ), 1x (Θ') and 10x (Θ'': m1 = 1 kg, at the anchors), theory.md §6.6
    scale = np.abs(table.values).max(axis=(1, 2))
    assert np.max(np.abs(got.f - exact.f)) <= 5 * TOLERANCES[0] * scale[0]
    assert np.max(np.abs(got.f1 - exact.f1) / np.abs(v)[:, None]) <= 5 * TOLERANCES[1] * scale[1]
    d2 = np.abs(got.f2 - exact.f2)  # Θ''v² + Θ'a
    assert np.max(d2) <= 20 * (TOLERANCES[2] * scale[2] * 64 + TOLERANCES[1] * scale[1])


def test_table_refines_where_the_phases_bend():
    """Nodes cluster where Θ'' is large (the last metres before the anchors), not uniformly."""
    hoist = Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4)
    table = TrueModes(hoist, 20).table(5.0, 395.0)
    h = np.diff(table.nodes)
    assert h[-1] < 1e-2 * h.max()
    assert table.nodes[0] == 5.0 and table.nodes[-1] == 395.0


@pytest.mark.parametrize("lo, hi", [(100.0, 101.0), (390.0, 390.05), (5.0, 5.1)])
def test_table_of_a_short_span_stops_at_the_rounding_of_its_data(lo, hi):
    """On a span of a metre or less Θ'' is tiny, and the interpolant's Θ'' is set by the
    rounding of Θ over h²: the table accepts that floor instead of refining to its node
    limit (which made such runs slower than the root solve), and it is still close to the
    root solve in absolute terms (θ̈ to 1e-6 rad/s² at v = 6 m/s)."""
    modes = TrueModes(Hoist(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4), 20)
    table = modes.table(lo, hi)
    assert table is not None and table.nodes.size <= 600
    l = np.linspace(lo, hi, 1001)
    v, a = np.full(l.size, 6.0), np.full(l.size, 0.75)
    exact, got = _exact(modes, l, v, a), table.jet(Jet(l[:, None], v[:, None], a[:, None]))
    assert np.max(np.abs(got.f - exact.f)) < 1e-11
    assert np.max(np.abs(got.f1 - exact.f1)) < 1e-8
    assert np.max(np.abs(got.f2 - exact.f2)) < 1e-6


def test_table_refuses_a_solve_that_is_not_finite():
    def poisoned(l):
        f = np.where((l > 2.0) & (l < 2.05), np.nan, np.sin(l))[:, None]
        return np.stack([f, np.cos(l)[:, None], -np.sin(l)[:, None]])

    assert LengthTable.build(poisoned, 0.0, 3.0) is None


def test_table_gives_up_rather_than_guess():
    """A function with a kink can't be met: no table (the caller keeps the root solve)."""

    def kink(l):
        f = np.abs(l - 0.3)[:, None]
        return np.stack([f, np.sign(l - 0.3)[:, None], np.zeros_like(f)])

    assert LengthTable.build(kink, 0.0, 1.0, max_nodes=500) is None
    smooth = LengthTable.build(
        lambda l: np.stack([np.sin(l)[:, None], np.cos(l)[:, None], -np.sin(l)[:, None]]),
        0.0, 3.0)
    x = np.linspace(0.0, 3.0, 101)
    got = smooth.jet(Jet(x[:, None], np.ones((101, 1)), np.zeros((101, 1))))
    assert np.allclose(got.f[:, 0], np.sin(x), atol=1e-12)
    assert np.allclose(got.f2[:, 0], -np.sin(x), atol=1e-8)
    assert not smooth.covers(np.array([3.5])) and smooth.covers(np.array([0.0, 3.0]))


def test_modal_matrices_with_the_table_match_the_root_solve():
    """M, C, K and F at stage times from the table agree with the root solve to 1e-7 of
    each one's largest entry at that time (the Θ'' terms of D²U/Dt², near the anchors)."""
    from hoistsim.app.casefile import load_case
    from hoistsim.model.initial import InitialState
    from hoistsim.model.kinematics import Prescribed
    from hoistsim.solvers.modal.solver import ModalModel
    from tests.conftest import PAPER_TOML

    case = load_case(PAPER_TOML)
    settings = case.solver.replace(method="modal", modes=20)
    pres = Prescribed(case.motion, case.excitation, ())
    kin = pres(case.time_grid())
    model = ModalModel(case.hoist, kin, settings, InitialState(), pres, estimate=False)
    t = np.sort(np.random.default_rng(3).uniform(0.0, float(kin.time[-1]), 400))
    with_table = model.system(t)
    assert model._table is not None
    model._table = None  # the root solve
    without = model.system(t)
    for a, b in zip(with_table, without, strict=True):
        scale = np.abs(b).max(axis=tuple(range(1, b.ndim)), keepdims=True)
        assert np.max(np.abs(a - b) / scale) < 1e-7
