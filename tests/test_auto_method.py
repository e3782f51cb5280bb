"""``method = "auto"``: the modal solver, handed to the direct one where the modal basis
cannot meet ``rtol`` (docs/theory.md §11.3)."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.accuracy import judged
from hoistsim.analysis.auto_method import MAX_AUTO_ELEMENTS
from hoistsim.app.cli import main

from .conftest import ANCHOR_TOML, PAPER_TOML


def _anchor(tmp_path, solver=""):
    path = tmp_path / "anchor.toml"
    path.write_text(ANCHOR_TOML + solver)
    return hs.load_case(path)


@pytest.mark.slow
def test_auto_is_the_modal_solver_where_its_modes_are_enough():
    """The first 20 s of the paper's descent: the modal estimate is within rtol, so no
    direct run is spent."""
    case = hs.load_case(PAPER_TOML)
    case = case.replace(solver=hs.SolverSettings(t_end=20.0))
    r = hs.simulate(case, progress=False)
    assert r.settings["method"] == "modal" and r.settings["method_choice"] == '"auto": modal'
    assert r.accuracy.reliable


@pytest.mark.slow
def test_auto_keeps_the_modal_solver_when_the_modes_are_given(tmp_path):
    """``modes`` given: the user chose the basis; the estimate warns, no hand-over."""
    r = hs.simulate(_anchor(tmp_path, "[solver]\nmodes = 20\n"), progress=False)
    assert r.settings["method"] == "modal"
    assert r.settings["method_choice"] == '"auto": modal (solver.modes given)'
    assert not r.accuracy.reliable and "raise `solver.modes`" in r.warnings[0]


@pytest.mark.slow
def test_auto_hands_the_anchors_to_the_direct_solver_and_is_right(tmp_path):
    """The last 65 m of a descent to the anchors, default settings: the modal truncation
    converges like n^-2 and stays ~7e-3; "auto" hands it to the direct solver (on the graded
    mesh 16 elements are enough) and its answer is within rtol of a finer direct run
    (48 elements, rtol 1e-6) up to 0.1 s before the end, its own estimate above that
    error."""
    case = _anchor(tmp_path)
    r = hs.simulate(case, progress=False)
    assert r.settings["method"] == "direct"
    story = r.settings["method_choice"]
    # the motion ends at the anchor (w = 0): the modal attempt is left out, and rightly
    # (the modal run below is 30 times over rtol)
    assert story.startswith('"auto": direct (modal not run: predicted not to meet rtol, the '
                            'conveyance reaching a guide anchor') and "16 elements" in story
    assert r.settings["elements"] <= MAX_AUTO_ELEMENTS and r.settings["mesh"] == "graded"
    # the modes note speaks of this answer (the projection), not of the modal run replaced
    projected = '"auto": 20 (the true modes a direct field is projected on)'
    assert r.settings["modes_choice"] == projected
    assert r.settings["method_asked"] == "auto"
    fine = hs.simulate(case, method="direct", elements=48, rtol=1e-6, progress=False)
    keep = judged(r.time, r.kin.l, case.hoist.L)
    scale = np.abs(fine.mass_displacement).max()
    error = np.abs(r.mass_displacement - fine.mass_displacement)[keep].max() / scale
    modal = hs.simulate(case, method="modal", progress=False)
    modal_error = np.abs(modal.mass_displacement - fine.mass_displacement)[keep].max() / scale
    assert error <= 1e-4 < modal_error / 30
    assert r.accuracy.truncation_error >= error  # the estimate does not understate


@pytest.mark.slow
def test_direct_solver_states_its_discretisation_error(tmp_path):
    """Every direct run carries the estimate from 2/3 of its elements, at E^-2; where it is
    over rtol the warning names `solver.elements`."""
    r = hs.simulate(_anchor(tmp_path), method="direct", elements=12, progress=False)
    est = r.accuracy.truncation_error
    assert est is not None and est > 1e-4
    assert any("discretisation error" in w and "raise `solver.elements` (now 12)" in w
               for w in r.warnings)
    fine = hs.simulate(_anchor(tmp_path), method="direct", elements=36, progress=False)
    keep = judged(r.time, r.kin.l, 395.0)
    actual = (np.abs(r.mass_displacement - fine.mass_displacement)[keep].max()
              / np.abs(fine.mass_displacement).max())
    assert actual <= est <= 10 * actual


def test_cli_method_auto_is_recorded(tmp_path):
    case, out = tmp_path / "c.toml", tmp_path / "r.nc"
    case.write_text(PAPER_TOML.read_text().replace("dt = 0.01", "dt = 0.01\nt_end = 10.0"))
    res = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out),
                                    "--method", "auto"])
    assert res.exit_code == 0, res.output
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds.attrs["solver_method"] == "modal"
        assert ds.attrs["solver_method_choice"] == '"auto": modal (solver.modes given)'
    bad = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out),
                                    "--method", "best"])
    assert bad.exit_code == 2 and "'auto'" in bad.output


def test_settings_method_auto_accepts_the_options_of_both_solvers():
    s = hs.SolverSettings(elements=24, basis="true")
    assert s.method == "auto"
    with pytest.raises(hs.ParameterError, match="not used by method = \"modal\""):
        hs.SolverSettings(method="modal", elements=24)


@pytest.mark.slow
def test_auto_keeps_the_modal_answer_when_the_direct_one_is_no_better(tmp_path):
    """Two elements given: the direct run's own estimate (36 % from one element) is worse
    than the modal truncation, so "auto" keeps the modal answer, says why, and its warning
    stands; with one element the direct run has no estimate and is not trusted either."""
    import hoistsim.analysis.simulation as sim

    runs = []
    solve = sim._solve

    def counted(case, settings, solver, *a, **k):
        runs.append((solver.name, settings.elements))
        return solve(case, settings, solver, *a, **k)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sim, "_solve", counted)
        r = hs.simulate(_anchor(tmp_path), elements=2, progress=False)
    # the motion ends at the anchor: direct first (predicted), then the modal run decides,
    # and the direct run is not made again
    assert runs.count(("direct", 2)) == 1 and runs[0] == ("direct", 2)
    assert r.settings["method"] == "modal" and not r.accuracy.reliable
    assert "direct on 2 elements: 0.3" in r.settings["method_choice"]
    assert any("the direct solver on 2 elements did no better" in w for w in r.warnings)
    r1 = hs.simulate(_anchor(tmp_path), elements=1, progress=False)
    assert r1.settings["method"] == "modal"
    assert "direct on 1 elements: not estimated" in r1.settings["method_choice"]


@pytest.mark.slow
def test_report_of_a_handed_over_run_keeps_the_users_modal_options(tmp_path):
    """`report` runs the reverse direction of the clearance check with the method as asked:
    a hand-over of the first run must not turn the user's modal options (basis = "amm")
    into errors of the direct solver, and the reverse run may choose its own solver."""
    case = tmp_path / "c.toml"
    case.write_text(ANCHOR_TOML.replace("l_start = 330.0", "l_start = 375.0")
                    + '[solver]\nbasis = "amm"\n[shaft]\nclearance_x = 0.30\n')
    res = CliRunner().invoke(main, ["report", str(case), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "rep" / "clearance.csv").exists()


def test_budget_of_auto_counts_the_modal_run_and_two_direct_runs(tmp_path):
    """While "auto" hands over it holds its modal run and two direct ones (the run before and
    the next, up to MAX_AUTO_ELEMENTS): over the budget, the refusal names `solver.method`."""
    import dataclasses

    from hoistsim.analysis.budget import check_run

    case = _anchor(tmp_path)
    s = case.solver
    modal = check_run(case, dataclasses.replace(s, method="modal"), {}, 1e15)
    direct = check_run(case, dataclasses.replace(s, method="direct",
                                                 elements=MAX_AUTO_ELEMENTS), {}, 1e15)
    need = check_run(case, s, {}, 1e15)
    assert need == pytest.approx(modal + 2 * direct)
    with pytest.raises(hs.ParameterError, match=r"`solver.method` = \"auto\" makes this run"):
        check_run(case, s, {}, 0.99 * need)
    given = case.replace(solver=s.replace(modes=20))  # no hand-over possible: modal alone
    assert check_run(given, given.solver, {}, 1e15) == pytest.approx(
        check_run(given, dataclasses.replace(given.solver, method="modal"), {}, 1e15))


def test_the_hand_over_is_predicted_only_where_the_guides_pin_the_conveyance(tmp_path):
    """A motion to the anchor (l = L, w = 0) at rtol <= 1e-3 goes to the direct solver
    without a modal run; short of the anchor, standing at it, with a looser rtol, on rails
    or with a series compliance (w > 0 everywhere) the modal run decides."""
    from hoistsim.analysis.auto_method import PINNED_RTOL, handover_predicted

    h = _anchor(tmp_path).hoist
    to_anchor = np.linspace(330.0, h.L, 50)
    assert handover_predicted(h, to_anchor, 1e-4)
    assert handover_predicted(h, to_anchor, PINNED_RTOL)
    assert not handover_predicted(h, to_anchor, 2 * PINNED_RTOL)
    assert not handover_predicted(h, to_anchor[:-1], 1e-4)  # 1.3 m short of it
    assert not handover_predicted(h, np.full(9, h.L), 1e-4)  # standing pinned: no waves
    # an end one rounding short of L (w = 1e-19 m/N) is the anchor still
    assert handover_predicted(h, np.append(to_anchor[:-1], h.L * (1 - 2e-16)), 1e-4)
    assert not handover_predicted(h.as_rail(1e5), to_anchor, 1e-4)
    import dataclasses

    soft = dataclasses.replace(h, series_compliance=1e-6)
    assert not handover_predicted(soft, to_anchor, 1e-4)


@pytest.mark.slow
def test_estimates_that_rise_with_the_elements_are_stated_three_times(tmp_path):
    """A 4.4 kg conveyance lowered at 14 m/s to the anchors of a 2,150 m shaft, excited at
    11 rad/s (25 wavelengths on the rope): 16 → 24 → 36 elements estimate 8.4e-4, 2.4e-3,
    1.1e-3 — not the fall their rate assumes — against true errors of 2.2e-3, 1.6e-3,
    1.7e-3 (48/64 graded elements at rtol 1e-8).  The sequence is stated x 3 (Roache's
    factor for two meshes), so that the answer's claim (2.5e-3) bounds its error."""
    from hoistsim.analysis.auto_method import SAFETY

    case = tmp_path / "light.toml"
    case.write_text(
        "[system]\nrho1 = 0.138\nm1 = 4.364\nL = 2150.0\nguide_stiffness = \"exact\"\n"
        "[guides]\ncount = 4\nT0 = 2338.0\nrho2 = 0.1727\n"
        "[motion]\nprofile = \"trapezoidal\"\nl_start = 1733.02\nl_end = 2150.0\n"
        "v_max = 14.1\na_max = 0.46\n"
        "[excitation]\nkind = \"sine\"\namplitude = 0.0278\nfrequency = 10.96\n")
    c = hs.load_case(case)
    auto = hs.simulate(c, progress=False)
    assert "the estimates do not fall with the elements: each stated x 3" in \
        auto.settings["method_choice"]
    # 16 elements alone estimate 8.4e-4 (tests of the direct solver's estimate); here x 3
    assert auto.settings["elements"] == 16 and auto.accuracy.truncation_error == \
        pytest.approx(SAFETY * 8.40e-4, rel=2e-3)
    assert auto.accuracy.truncation_error > 2.2e-3 / 1.5 and not auto.accuracy.reliable
