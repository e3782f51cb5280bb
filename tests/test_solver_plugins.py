"""Solvers are plug-ins (issue #22): a solver in one module plus one registry line reaches
the case file, the command line, the budget and the generated key tables; the command line
and the case file are resolved into one set of settings that is validated once."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.case import Case
from hoistsim.app.casefile import schema_markdown, solvers_markdown
from hoistsim.app.cli import main
from hoistsim.solvers import SOLVER_METHODS, SOLVERS
from hoistsim.solvers.settings import SolverSettings

from .conftest import ANCHOR_TOML

#: the paper's hoist for the first 2 s of its descent (a short run for the command line)
SHORT = ANCHOR_TOML.replace("l_start = 330.0", "l_start = 5.0") + "[solver]\nt_end = 2.0\n"

#: a toy solver in one module: the modal solver under another name, with one option of its
#: own that sets what it claims to hold per time step
TOY = '''
from dataclasses import dataclass

from hoistsim._schema import INTEGER, key
from hoistsim.solvers import get_solver
from hoistsim.solvers.options import MemoryEstimate, whole

DESCRIPTION = "the modal solver under another name (a test's toy)"


@dataclass(frozen=True, kw_only=True)
class Options:
    toy_bytes: int | None = key(None, kind=INTEGER, help="toy: bytes it holds per step")

    def check(self, settings):
        if self.toy_bytes is not None:
            whole("toy_bytes", self.toy_bytes, 1)


def estimate_bytes(case, settings):
    n = settings.toy_bytes or 8
    return MemoryEstimate({"toy_bytes": (float(n), settings.toy_bytes)})


class _Toy:
    name = "toy"

    def build(self, hoist, kin, settings, initial, prescribed=None, estimate=True):
        return get_solver("modal").build(hoist, kin, settings, initial, prescribed, estimate)


SOLVER = _Toy()
'''


@pytest.fixture
def toy(tmp_path, monkeypatch):
    """The toy solver, registered by one line (and gone after the test)."""
    (tmp_path / "toy_solver.py").write_text(TOY)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(SOLVERS, "toy", "toy_solver")
    return "toy"


def _case(tmp_path, solver: str = "") -> str:
    path = tmp_path / "case.toml"
    path.write_text(SHORT + textwrap.dedent(solver))
    return str(path)


def test_a_toy_solver_runs_from_the_case_file_and_the_command_line(toy, tmp_path):
    assert "toy" in SOLVER_METHODS and "toy_bytes" in SolverSettings.keys()
    path = _case(tmp_path, 'modes = 4\nmethod = "toy"\ntoy_bytes = 64\n')
    from hoistsim.app.casefile import load_case

    res = hs.simulate(load_case(path))
    assert res.settings["method"] == "toy"
    modal = hs.simulate(load_case(path, solver={"method": "modal", "toy_bytes": None}))
    np.testing.assert_array_equal(res.mass_displacement, modal.mass_displacement)
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", _case(tmp_path, "modes = 4\n"), "--out",
                                  str(out), "--method", "toy"])
    assert r.exit_code == 0, r.output
    assert "toy" in r.output and out.exists()


def test_a_toy_solvers_option_is_checked_by_it_and_named(toy, tmp_path):
    path = _case(tmp_path, 'modes = 4\nmethod = "toy"\ntoy_bytes = 0\n')
    r = CliRunner().invoke(main, ["simulate", path, "--out", str(tmp_path / "r.nc")])
    assert r.exit_code == 2 and "`solver.toy_bytes` = 0 must be at least 1" in r.output
    # a key only the toy reads, given to another solver, is refused naming the toy
    path = _case(tmp_path, 'modes = 4\nmethod = "modal"\ntoy_bytes = 8\n')
    r = CliRunner().invoke(main, ["simulate", path, "--out", str(tmp_path / "r.nc")])
    assert r.exit_code == 2, r.output
    assert "`solver.toy_bytes` = 8 is not used by method = \"modal\"" in r.output
    assert "use method = \"toy\"" in r.output


def test_the_budget_asks_the_toy_solver_what_it_holds(toy, tmp_path):
    """The budget sums the solver's own estimate: 1e12 bytes a step is refused naming the
    toy's key, 8 bytes a step is not."""
    path = _case(tmp_path, 'modes = 4\nmethod = "toy"\ntoy_bytes = 1000000000000\n')
    out = str(tmp_path / "r.nc")
    r = CliRunner().invoke(main, ["simulate", path, "--out", out, "--max-memory", "1G"])
    assert r.exit_code == 2, r.output
    assert "`solver.toy_bytes` = 1000000000000 makes this run need about" in r.output
    assert not (tmp_path / "r.nc").exists()


def test_the_toy_solvers_keys_are_in_the_generated_tables(toy):
    text = schema_markdown()
    assert "`toy_bytes`" in text and "toy: bytes it holds per step" in text
    assert '"toy"' in text  # a choice of solver.method
    assert "| `toy` | the modal solver under another name (a test's toy) | `toy_bytes` |" \
        in solvers_markdown()


def test_the_command_line_overrides_the_case_file_before_validation(tmp_path):
    """`--method direct` on a case file whose [solver] sets modes and a mesh: the mesh is
    the direct solver's, so the resolved settings are valid (the case file alone is
    refused: method "auto" with modes given runs the modal solver alone)."""
    path = _case(tmp_path, 'modes = 6\nmesh = "graded"\nelements = 4\n')
    out = str(tmp_path / "r.nc")
    alone = CliRunner().invoke(main, ["simulate", path, "--out", out])
    assert alone.exit_code == 2 and 'is not used by method = "auto" with `solver.modes`' \
        in alone.output
    r = CliRunner().invoke(main, ["simulate", path, "--out", out, "--method", "direct"])
    assert r.exit_code == 0, r.output
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds.attrs["solver_method"] == "direct" and ds.attrs["solver_mesh"] == "graded"
        assert ds.attrs["solver_elements"] == 4 and ds.sizes["mode"] == 6


def test_one_simulate_validates_its_settings_at_most_twice_and_its_case_once(tmp_path,
                                                                            monkeypatch):
    counts = {"settings": 0, "case": 0}

    def counting(cls, what):
        original = cls.__post_init__

        def post_init(self):
            counts[what] += 1
            original(self)

        monkeypatch.setattr(cls, "__post_init__", post_init)

    counting(SolverSettings, "settings")
    counting(Case, "case")
    path = _case(tmp_path, "modes = 4\n")
    r = CliRunner().invoke(main, ["simulate", path, "--out", str(tmp_path / "r.nc"),
                                  "--dt", "0.02", "--rtol", "1e-3"])
    assert r.exit_code == 0, r.output
    assert counts["case"] == 1 and 1 <= counts["settings"] <= 2, counts
