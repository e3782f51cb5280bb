"""The inverse design query (docs/design.md): the answer against a scan of clearance runs,
the integer search, --largest, a margin not monotone in the key, the outputs, the refusals."""

import math

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis import design as design_module
from hoistsim.analysis.clearance import clearance
from hoistsim.app.casefile import case_from_dict
from hoistsim.app.cli import main

# one clearance run of this case takes about 0.2 s: 40 m of travel, one direction, 3 modes
SMALL = {
    "system": dict(rho1=1.8, m1=530.0, L=395.0),
    "guides": dict(count=2, T0=3.0e4, rho2=1.0),
    "motion": dict(profile="trapezoidal", l_start=20.0, l_end=60.0, v_max=4.0, a_max=0.75),
    "loads": [dict(kind="air", coefficient=0.05, area=6.0, air_velocity=-8.0, axis="x"),
              dict(kind="pulse", peak=400.0, duration=0.6, depth=40.0, axis="x")],
    "shaft": dict(clearance_x=0.15, both_directions=False),
    "solver": dict(modes=3, rtol=1e-2),
}
HOLDS = "min_clearance_margin >= 0"


def _case(**tables):
    data = {k: (list(v) if isinstance(v, list) else dict(v)) for k, v in SMALL.items()}
    for table, body in tables.items():
        data[table] = data[table] | body
    return case_from_dict(data)


def _margin(case, key, value) -> float:
    return clearance(case.case_key(key).make(value), progress=False).worst.margin


def _toml(path, data=SMALL):
    def val(v):
        return f'"{v}"' if isinstance(v, str) else repr(v).lower() if isinstance(v, bool) \
            else repr(v)

    text = ""
    for table, body in data.items():
        for item in body if isinstance(body, list) else [body]:
            text += (f"[[{table}]]\n" if isinstance(body, list) else f"[{table}]\n")
            text += "".join(f"{k} = {val(v)}\n" for k, v in item.items())
    path.write_text(text)
    return str(path)


@pytest.mark.slow
def test_the_answer_agrees_with_a_scan_of_clearance_runs():
    """The least guides.T0 keeping the margin: within tol + one scan step of the scan's first
    holding value; the answer holds, the answer − tol does not."""
    case, tol, step = _case(), 200.0, 1000.0
    r = hs.design(case, "guides.T0", HOLDS, (1.0e4, 6.0e4), tol=tol, progress=False)
    scan = np.arange(1.0e4, 6.0e4 + 1.0, step)
    margins = np.array([_margin(case, "guides.T0", v) for v in scan])
    assert np.all(np.diff(margins) > 0)  # monotone on this case
    first = scan[np.argmax(margins >= 0)]
    assert r.value is not None and abs(r.value - first) <= tol + step
    assert r.bracket[1] - r.bracket[0] <= tol and r.bracket[1] == r.value
    assert _margin(case, "guides.T0", r.value) >= 0 > _margin(case, "guides.T0", r.value - tol)
    assert r.monotone and not r.holds_everywhere
    # bracketing, not a grid: about 5 + log2((range/4)/tol) runs at most, Brent fewer
    assert len(r.trials) <= 5 + math.ceil(math.log2(12500.0 / tol)) + 1
    printed = float(r.message.split(" = ")[1].split()[0])  # rounded into the holding side
    assert r.value <= printed <= r.value + tol / 10 and f"N keeping {HOLDS} (bracket" in r.message


def test_the_integer_search_answers_a_whole_number_of_guide_ropes():
    r = hs.design(_case(), "guides.count", HOLDS, progress=False)
    assert r.integer and r.tol == 1.0 and r.bounds == (1.0, 8.0)
    assert r.value == 2.0 and r.bracket == (1.0, 2.0)
    assert all(float(t.value).is_integer() for t in r.trials)
    by_value = {t.value: t for t in r.trials}
    assert by_value[2.0].holds and not by_value[1.0].holds
    assert "least guides.count = 2 keeping" in r.message and " 1 " not in r.message


@pytest.mark.slow
def test_largest_peak_of_a_load(tmp_path):
    """The pulse's peak: the condition holds below a limit, --largest finds it; the CSV and
    the plot are written."""
    out, png = tmp_path / "d.csv", tmp_path / "d.png"
    res = CliRunner().invoke(main, [
        "design", _toml(tmp_path / "c.toml"), "--find", "loads[1].peak", "--keep",
        "min_clearance_margin>=0.01", "--largest", "--range", "0:5000", "--tol", "5",
        "--out", str(out), "--plot", str(png), "--no-progress"])
    assert res.exit_code == 0, res.output
    assert res.stdout.startswith("greatest loads[1].peak = ")
    lines = out.read_text().splitlines()
    assert lines[0].startswith("loads[1].peak,min_clearance_margin,depth,axis")
    rows = [dict(zip(lines[0].split(","), line.split(","), strict=True)) for line in lines[1:]]
    assert [float(r["loads[1].peak"]) for r in rows[:2]] == [0.0, 5000.0]
    held = [float(r["loads[1].peak"]) for r in rows if r["holds"] == "1"]
    failed = [float(r["loads[1].peak"]) for r in rows if r["holds"] == "0"]
    answer = max(held)
    assert answer < min(failed) <= answer + 5.0
    printed = float(res.stdout.split(" = ")[1].split()[0])  # rounded into the holding side
    assert answer - 0.5 <= printed <= answer
    assert png.stat().st_size > 0


@pytest.mark.slow
def test_nothing_holds_is_exit_1_naming_the_closest_end(tmp_path):
    out = tmp_path / "d.nc"
    res = CliRunner().invoke(main, [
        "design", _toml(tmp_path / "c.toml"), "--find", "loads[0].air_velocity", "--keep",
        "max_sway <= 0.05", "--range=-32:-2", "--out", str(out)])
    assert res.exit_code == 1, res.output
    assert "no loads[0].air_velocity in -32…-2 m/s keeps max_sway <= 0.05" in res.stdout
    assert "closest at the upper end, loads[0].air_velocity = -2 m/s, short by" in res.stdout
    with xr.open_dataset(out) as ds:  # the outputs are still written
        assert ds.sizes["trial"] == 5 and int(ds["holds"].sum()) == 0
        assert ds["value"].attrs["units"] == "m/s" and math.isnan(ds.attrs["value"])


@pytest.mark.parametrize("args, message", [
    (["--find", "guides.T1"], "`--find` 'guides.T1' is not a case-file key"),
    (["--find", "motion.profile"], "`--find` 'motion.profile' = 'trapezoidal' is not one "
     "number"),
    (["--find", "loads[5].peak"], "`--find` 'loads[5].peak': the case has 2 [[loads]]"),
    (["--find", "system.T0"], "`--find` 'system.T0': the case's [system] does not set `T0`"),
    (["--keep", "min_clearance_margin > 0"], "`--keep` = 'min_clearance_margin > 0' is not a "
     'condition hoistsim checks; write "min_clearance_margin >= X" or "max_sway <= X"'),
    (["--keep", "max_sway >= 0.1"], "`--keep` = 'max_sway >= 0.1' is not a condition"),
    (["--range", "5e4:1e4"], "`--range` = (50000, 10000) must be finite with lo < hi [N]"),
    (["--range", "1e4"], "`--range` = '1e4' must be LO:HI"),
    (["--range", "0:1e5"], "`--range` = (0, 100000): guides.T0 = 0 N is refused "
     "(`guides.T0` = 0 N must be positive"),
    (["--tol", "0"], "`--tol` = 0.0 must be a positive, finite width [N]"),
    (["--tol", "nan"], "`--tol` = nan must be a positive, finite width [N]"),
    (["--find", "guides.count", "--tol", "0.5"], "`--tol` = 0.5: guides.count takes whole "
     "numbers"),
])
def test_bad_input_is_exit_2_naming_the_option_and_nothing_is_written(tmp_path, args, message):
    argv = {"--find": "guides.T0", "--keep": HOLDS}
    rest = []
    for k in range(0, len(args), 2):
        if args[k] in argv:
            argv[args[k]] = args[k + 1]
        else:
            rest += args[k:k + 2]
    out, png = tmp_path / "d.csv", tmp_path / "d.png"
    res = CliRunner().invoke(main, ["design", _toml(tmp_path / "c.toml"),
                                    *[x for kv in argv.items() for x in kv], *rest,
                                    "--out", str(out), "--plot", str(png)])
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hoistsim: error: ")
    assert message in lines[0]
    assert not out.exists() and not png.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_a_case_without_a_shaft_or_a_bad_out_is_refused(tmp_path):
    data = {k: v for k, v in SMALL.items() if k != "shaft"}
    res = CliRunner().invoke(main, ["design", _toml(tmp_path / "c.toml", data), "--find",
                                    "guides.T0", "--keep", HOLDS])
    assert res.exit_code == 2 and "has no [shaft] table" in res.stderr
    res = CliRunner().invoke(main, ["design", _toml(tmp_path / "c.toml"), "--find",
                                    "guides.T0", "--keep", HOLDS, "--out", "d.txt"])
    assert res.exit_code == 2 and "`--out` = 'd.txt' must end in .csv or .nc" in res.stderr


# ---------------------------------------------------------------- the search, on a model
def _fake(margin_of):
    """A measure() whose least margin [m] is ``margin_of(case)``."""
    return lambda case: (float(margin_of(case)), 50.0, "x", 0.1, ())


def test_a_margin_not_monotone_reports_every_sign_change(monkeypatch, capsys):
    """g(m1) ∝ (m1 − 300)(m1 − 600)(m1 − 900): the five first trials (100, 325, 550, 775,
    1000 kg) see three changes; the least answer is refined near 300 kg, the greatest is the
    upper end, and both say the margin is not monotone."""
    def g(case):
        m = case.hoist.m1
        return 1e-9 * (m - 300.0) * (m - 600.0) * (m - 900.0)

    monkeypatch.setattr(design_module, "measure", _fake(g))
    r = hs.design(_case(), "system.m1", HOLDS, (100.0, 1000.0), tol=1.0, progress=True)
    assert [t.value for t in r.trials[:5]] == [100.0, 1000.0, 325.0, 550.0, 775.0]
    assert len(r.sign_changes) == 3 and not r.monotone
    (a, b), (c, d), (e, f) = r.sign_changes
    assert a < 300.0 <= b and b - a <= 1.0 and (c, d) == (550.0, 775.0) and (e, f) == (775.0,
                                                                                        1000.0)
    assert r.value == b and g(_case(system={"m1": r.value})) >= 0
    note = r.warnings[0]
    assert "not monotone in system.m1" in note and "changes 3 times" in note
    assert "550…775" in note and "775…1000" in note
    err = capsys.readouterr().err
    assert "trial 1: system.m1 = 100 kg → margin -80 mm (fails)" in err
    top = hs.design(_case(), "system.m1", HOLDS, (100.0, 1000.0), tol=1.0, largest=True,
                    progress=False)
    assert top.value == 1000.0 and len(top.trials) == 5 and not top.monotone


def test_the_whole_range_holding_answers_its_end(monkeypatch):
    monkeypatch.setattr(design_module, "measure", _fake(lambda case: 0.01))
    r = hs.design(_case(), "motion.v_max", "min_clearance_margin >= 0.005", (1.0, 16.0),
                  progress=False)
    assert r.bounds == (1.0, 16.0) and r.value == 1.0 and r.holds_everywhere
    assert "the whole range 1…16 m/s holds, 5 runs" in r.message
    r = hs.design(_case(), "motion.v_max", "min_clearance_margin >= 0.005", (1.0, 16.0),
                  largest=True, progress=False)
    assert r.value == 16.0 and r.message.startswith("greatest motion.v_max = 16 m/s")


def test_a_default_range_is_widened_toward_the_answer(monkeypatch):
    """No range given, and the condition holds over all of (v/4, 4 v): the range is widened
    4 times lower at a time until it fails, and the answer is refined there; where it never
    fails the widening stops after N_WIDEN and says the whole range holds."""
    monkeypatch.setattr(design_module, "measure",
                        _fake(lambda case: 0.01 * (case.hoist.T0s[0] - 1000.0) / 1000.0))
    r = hs.design(_case(), "guides.T0", HOLDS, tol=10.0, progress=False)  # v = 30 kN
    assert r.bounds[0] < 1000.0 <= r.value <= 1010.0 and r.bracket[1] - r.bracket[0] <= 10.0
    assert [t.value for t in r.trials[5:7]] == [7500.0 / 4, 7500.0 / 16]
    monkeypatch.setattr(design_module, "measure", _fake(lambda case: 0.01))
    r = hs.design(_case(), "guides.T0", HOLDS, progress=False)
    assert r.holds_everywhere and r.bounds == (7500.0 / 4**4, 120000.0)
    assert len(r.trials) == 5 + design_module.N_WIDEN


def test_a_failed_interior_run_is_recorded_and_ends_the_search(monkeypatch):
    def g(case):
        if abs(case.hoist.m1 - 550.0) < 1.0:
            raise hs.SolverError("the run diverged")
        return 1e-4 * (case.hoist.m1 - 700.0)

    monkeypatch.setattr(design_module, "measure", _fake(g))
    r = hs.design(_case(), "system.m1", HOLDS, (100.0, 1000.0), tol=0.5, progress=False)
    failed = [t for t in r.trials if t.error]
    assert len(failed) == 1 and "SolverError: the run diverged" in failed[0].error
    assert not failed[0].holds and math.isnan(failed[0].min_clearance_margin)
    assert r.value is None and "system.m1 = 550 kg failed" in r.message
    ok = hs.design(_case(), "system.m1", HOLDS, (100.0, 500.0), tol=0.5, progress=False)
    assert ok.value is None and ok.failed == ""  # nothing holds below 700 kg: no failure
    monkeypatch.setattr(design_module, "measure",
                        _fake(lambda case: 1e-4 * (case.hoist.m1 - 700.0)))
    r = hs.design(_case(), "system.m1", HOLDS, (100.0, 1000.0), tol=0.5, progress=False)
    assert 699.5 <= r.value <= 700.5 and r.bracket[1] - r.bracket[0] <= 0.5
    ds = r.to_xarray()
    assert ds.sizes["trial"] == len(r.trials) and ds.attrs["key"] == "system.m1"
    assert ds["value"].attrs["units"] == "kg" and ds.attrs["value"] == r.value
    assert list(r.columns())[:4] == ["system.m1", "min_clearance_margin", "depth", "axis"]


def test_the_python_api_names_its_arguments():
    c = _case()
    with pytest.raises(hs.ParameterError, match=r"^`key` 'guides\.nope' is not a case-file"):
        hs.design(c, "guides.nope", HOLDS)
    with pytest.raises(hs.ParameterError, match=r"^`condition` = 'sway < 1'"):
        hs.design(c, "guides.T0", "sway < 1")
    with pytest.raises(hs.ParameterError, match=r"^`bounds` = \(2, 1\) must be finite"):
        hs.design(c, "guides.T0", HOLDS, (2.0, 1.0))
    with pytest.raises(hs.ParameterError, match=r"^`tol` = -1 must be a positive"):
        hs.design(c, "guides.T0", HOLDS, tol=-1)
    built = c.replace()
    object.__setattr__(built, "keys", None)  # a case built in Python has no reader to ask
    with pytest.raises(hs.ParameterError, match="built in Python, not read from a case file"):
        hs.design(built, "guides.T0", HOLDS)


def test_the_runs_warnings_are_said_once_per_kind(monkeypatch):
    """Trials that warn alike (the same words, other numbers) give one warning that says
    how many more trials said the like."""
    def measure(case):
        m1 = case.hoist.m1
        return 0.001 * (m1 - 300.0), 50.0, "x", 0.1, (
            f"hoisting: the energy balance closes only to {m1 * 1e-6:.3g} of the largest",
            "nothing moves the conveyance on axis y")

    monkeypatch.setattr(design_module, "measure", measure)
    r = hs.design(_case(), "system.m1", HOLDS, (100.0, 1000.0), tol=50.0, progress=False)
    energy = [w for w in r.warnings if "energy balance" in w]
    n = len(r.trials)
    assert energy == [f"hoisting: the energy balance closes only to 0.0001 of the largest "
                      f"(and {n - 1} more trials like it)"]
    assert f"nothing moves the conveyance on axis y (and {n - 1} more trials like it)" \
        in r.warnings


# ---------------------------------------------------------------- the review's defects
def test_a_failed_run_ends_the_search_with_no_answer(monkeypatch, tmp_path):
    """A run that fails (a blow-up) says nothing of the condition: it neither closes a
    bracket nor counts as failing it. The search ends with no answer and the command exits
    1 with an error naming the value, the trials still written."""
    from hoistsim.errors import SolverError

    def measure(case):
        if case.hoist.m1 > 700.0:
            raise SolverError("the integration blew up")
        return 0.001 * (case.hoist.m1 - 300.0), 50.0, "x", 0.1, ()

    monkeypatch.setattr(design_module, "measure", measure)
    r = hs.design(_case(), "system.m1", HOLDS, (100.0, 1000.0), tol=1.0, progress=False)
    assert r.value is None and r.failed.startswith("SolverError: the integration blew up")
    assert "failed (SolverError: the integration blew up): no answer" in r.message
    out = tmp_path / "d.csv"
    res = CliRunner().invoke(main, ["design", _toml(tmp_path / "c.toml"), "--find",
                                    "system.m1", "--keep", HOLDS, "--range", "100:1000",
                                    "--tol", "1", "--out", str(out)])
    assert res.exit_code == 1 and "hoistsim: error: the clearance check at system.m1 = 1000" \
        in res.stderr
    assert out.exists() and "SolverError" in out.read_text()


def test_a_default_range_stops_widening_where_runs_fail(monkeypatch):
    from hoistsim.errors import SolverError

    def measure(case):
        if case.hoist.T0s[0] < 1000.0:
            raise SolverError("blew up")
        return 0.01, 50.0, "x", 0.1, ()

    monkeypatch.setattr(design_module, "measure", measure)
    r = hs.design(_case(), "guides.T0", HOLDS, progress=False)  # holds throughout
    assert r.failed == "" and r.holds_everywhere and r.bounds[0] == 7500.0 / 4
    assert sum(bool(t.error) for t in r.trials) == 1  # the one at 7500/16, then it stopped


@pytest.mark.parametrize("tol, message", [
    (1e300, "is not below the width of the range"),
    (1e-300, "is below what floating point resolves"),
])
def test_a_tolerance_that_answers_nothing_is_refused(tol, message):
    with pytest.raises(hs.ParameterError, match=message):
        hs.design(_case(), "guides.T0", HOLDS, (2e4, 3e4), tol=tol, progress=False)


@pytest.mark.parametrize("key", ["solver.dt", "solver.modes", "output.field_points"])
def test_a_setting_of_the_computation_is_not_a_design_key(key):
    with pytest.raises(hs.ParameterError, match=r"`key` = .* is a setting of the "
                                                r"computation, not of the hoist"):
        hs.design(_case(), key, HOLDS, progress=False)


def test_a_widened_range_gets_a_tolerance_of_its_own_sign_change(monkeypatch):
    """Widened from (7.5, 120) kN down to where the answer lies (230 N), the default
    tolerance is 1e-3 of that sign change's bracket, not of the first range."""
    monkeypatch.setattr(design_module, "measure",
                        _fake(lambda case: 1e-5 * (case.hoist.T0s[0] - 230.0)))
    r = hs.design(_case(), "guides.T0", HOLDS, progress=False)
    assert 230.0 <= r.value and r.bracket[1] - r.bracket[0] <= 1.0 and r.tol < 1.0
    assert r.message.startswith("least guides.T0 = 230")


def test_a_huge_range_does_not_round_the_answer_away(monkeypatch):
    monkeypatch.setattr(design_module, "measure",
                        _fake(lambda case: 1e-6 * (case.hoist.T0s[0] - 24937.0)))
    r = hs.design(_case(), "guides.T0", HOLDS, (1e4, 1e9), progress=False)
    assert r.value is not None and r.value >= 24937.0
    assert "least guides.T0 = 0 N" not in r.message and r.bracket[0] >= 1e4


def test_the_python_api_refuses_an_unknown_option_and_a_non_boolean_largest():
    with pytest.raises(hs.ParameterError, match="`foo` is not a \\[solver\\] key"):
        hs.design(_case(), "guides.T0", HOLDS, (2e4, 3e4), progress=False, foo=1)
    with pytest.raises(hs.ParameterError, match="`largest` = 'no' must be True or False"):
        hs.design(_case(), "guides.T0", HOLDS, (2e4, 3e4), largest="no", progress=False)
