"""A new load kind is one module: its class declares its keys and its checks, and one line
registers it (docs/architecture.md, "How to add a load kind").  The toy kind below is
written to a temporary module, imported, driven from a case file through `hoistsim
simulate` and through its own checks, then removed; no file of the package is edited."""

import importlib
import sys
import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

from hoistsim.app.casefile import SCHEMA, case_from_dict, schema_markdown
from hoistsim.app.cli import main
from hoistsim.errors import CaseFileError
from hoistsim.model.loads import LOADS

TOY = '''
    """A push: a constant force `peak` [N] on the conveyance from t = `start` [s] on."""
    from dataclasses import dataclass

    import numpy as np

    from hoistsim import _validate as val
    from hoistsim._schema import NUMBER, key
    from hoistsim.errors import ParameterError
    from hoistsim.model.loads import LOADS, Load, axis_key


    @LOADS.register
    @dataclass(frozen=True, kw_only=True)
    class Push(Load):
        kind = "push"
        peak: float = key(kind=NUMBER, unit="N", help="the force")
        start: float = key(0.0, kind=NUMBER, unit="s", help="when it starts")
        axis: str = axis_key()

        def __post_init__(self):
            val.positive("loads.peak", self.peak, "N")

        def force(self, st):
            return np.where(np.asarray(st.time) >= self.start, self.peak, 0.0)

        def breakpoints(self):
            return (self.start,)

        size = property(lambda self: ("peak", self.peak))

        def check_sampling(self, grid, name):
            if self.start >= grid.t_end:
                raise ParameterError(f"`{name}.start` = {self.start:g} s comes after the run "
                                     f"(t = {grid.t_end:g} s): the push would never act")
'''

CASE = """\
[system]
rho1 = 1.8
rho2 = 1.0
m1 = 530.0
L = 395.0
T0 = 3e4
[motion]
profile = "stationary"
l_start = 100.0
duration = 3.0
[solver]
modes = 4
[[loads]]
kind = "push"
peak = {peak}
start = {start}
axis = "y"
"""


@pytest.fixture
def push(tmp_path, monkeypatch):
    """The toy kind, imported from a module in ``tmp_path`` (registered by its import)."""
    before = schema_markdown()
    (tmp_path / "toy_push.py").write_text(textwrap.dedent(TOY))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield importlib.import_module("toy_push").Push
    del LOADS["push"]
    sys.modules.pop("toy_push", None)
    assert schema_markdown() == before  # the package's own kinds, as generated in the docs


def test_a_registered_kind_has_its_keys_in_the_schema(push):
    keys = SCHEMA["loads"]
    assert "push" in keys["kind"].choices and LOADS["push"] is push
    assert keys["start"].describe() == "push: when it starts [s]; default 0.0"
    assert keys["axis"].help == "air, pulse, table, push: the axis it acts along"
    assert keys["peak"].unit == "N"  # pulse's and push's: one type and unit


def test_a_registered_kind_runs_from_a_case_file(push, tmp_path):
    (tmp_path / "push.toml").write_text(CASE.format(peak=200.0, start=1.0))
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "push.toml"), "--out", str(out),
                                  "--csv"])
    assert r.exit_code == 0, r.output
    data = np.loadtxt(tmp_path / "r.csv", delimiter=",", skiprows=1)
    t, y = data[:, 0], data[:, -1]
    assert np.all(y[t < 1.0] == 0.0) and np.max(np.abs(y)) > 1e-6  # pushed from t = 1 s on
    assert "max |Y| on axis y = " in r.stdout


def test_a_registered_kind_refuses_with_its_keys(push, tmp_path):
    case = lambda **load: {  # noqa: E731
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="stationary", l_start=100.0, duration=3.0),
        "loads": [dict(kind="push", axis="y", **load)]}
    with pytest.raises(CaseFileError, match=r"^`loads\[0\]\.peak` = -1 N must be positive"):
        case_from_dict(case(peak=-1.0))
    with pytest.raises(CaseFileError, match=r"`loads\[0\]\.peak` is missing; kind = \"push\""):
        case_from_dict(case(start=1.0))
    with pytest.raises(CaseFileError, match=r"`loads\[0\]\.depth` is not used by kind = "
                                            r"\"push\"; remove it \(that kind takes peak, "
                                            r"axis, start\)"):
        case_from_dict(case(peak=1.0, depth=3.0))
    with pytest.raises(CaseFileError, match=r"`loads\[0\]\.start` = 'soon' must be a number"):
        case_from_dict(case(peak=1.0, start="soon"))
    (tmp_path / "late.toml").write_text(CASE.format(peak=200.0, start=5.0))
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "late.toml"), "--out",
                                  str(tmp_path / "r.nc")])
    assert r.exit_code == 2 and r.stderr == ("hoistsim: error: `loads[0].start` = 5 s comes "
                                             "after the run (t = 3 s): the push would never "
                                             "act\n")
    assert not (tmp_path / "r.nc").exists()
