"""The clearance check (docs/loads.md §14): the depth envelope, the margins, the exit status,
the outputs, and the sweep and report that carry it."""

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.clearance import CSV_HEADER, clearance, depth_envelope
from hoistsim.app.casefile import case_from_dict
from hoistsim.app.cli import main
from hoistsim.app.sweep import run_case

SYSTEM = dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4)
MOTION = dict(profile="trapezoidal", l_start=20.0, l_end=120.0, v_max=6.0, a_max=0.75)
LOADS = [dict(kind="air", coefficient=0.05, area=6.0, air_velocity=-8.0, axis="x"),
         dict(kind="coriolis", latitude=-26.2, east="y"),
         dict(kind="pulse", peak=400.0, duration=0.6, depth=70.0, axis="x")]


def _data(shaft=None, loads=LOADS, **motion):
    d = {"system": dict(SYSTEM), "motion": dict(MOTION, **motion), "loads": list(loads)}
    if shaft is not None:
        d["shaft"] = shaft
    return d


@pytest.fixture(scope="module")
def check():
    return clearance(case_from_dict(_data(dict(clearance_x=0.05, clearance_y=0.04,
                                               safety_factor=1.25))), progress=False)


def test_the_envelope_counts_every_metre_a_step_crosses():
    """Steps of 2.5 m: every metre a step sweeps ([d − ½, d + ½) touched) gets the larger
    end of that step, none is left empty; a stay at one depth collects all of it."""
    depth = np.arange(0.0, 11.0)
    l = np.array([0.0, 2.5, 5.0, 7.5, 10.0, 10.0, 10.0])
    v = np.array([1.0, 3.0, 2.0, 0.5, 0.1, 4.0, 0.2])
    env, sample = depth_envelope(depth, l, v)
    np.testing.assert_array_equal(env, [3, 3, 3, 3, 3, 3, 2, 2, 2, 0.5, 4.0])
    assert sample[0] == 1 and sample[-1] == 5


def test_sways_and_margins_follow_their_definitions(check):
    """Independently of the envelope's bookkeeping: sway_x at a depth is at least every
    sample's |Y| within ½ m of it; sway lies between the larger axis sway and their
    root-sum-square; margin = min over axes of clearance/safety_factor − sway."""
    assert check.directions == ("lowering", "hoisting")
    for r in check.results:
        yx, yy, l = np.abs(r.mass_displacement), np.abs(r.mass_displacement_y), r.kin.l
        row = np.clip(np.floor(l - check.depth[0] + 0.5).astype(int), 0, check.depth.size - 1)
        assert np.all(check.sway_x[row] >= yx - 1e-15)
        assert np.all(check.sway_y[row] >= yy - 1e-15)
    both = np.maximum(check.sway_x, check.sway_y)
    assert np.all(check.sway >= both - 1e-15)
    assert np.all(check.sway <= np.hypot(check.sway_x, check.sway_y) + 1e-15)
    mx, my = 0.05 / 1.25 - check.sway_x, 0.04 / 1.25 - check.sway_y
    np.testing.assert_allclose(check.margin, np.minimum(mx, my), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(check.clearance, np.where(mx <= my, 0.05, 0.04))
    np.testing.assert_array_equal(check.depth, np.arange(20.0, 121.0))
    w = check.worst
    assert w.margin == check.margin.min() and w.depth == check.depth[np.argmin(check.margin)]
    r = check.results[check.directions.index(w.direction)]
    Y = r.mass_displacement if w.axis == "x" else r.mass_displacement_y
    k = np.searchsorted(r.time, w.time)
    assert abs(Y[k]) == pytest.approx(getattr(check, f"sway_{w.axis}")[int(w.depth - 20)])


def test_the_sway_is_linear_in_the_loads(check):
    doubled = [dict(d) for d in LOADS]
    doubled[0]["coefficient"] *= 2
    doubled[2]["peak"] *= 2
    twice = clearance(case_from_dict(_data(dict(clearance_x=0.05, clearance_y=0.04,
                                                safety_factor=1.25),
                                           loads=doubled + [LOADS[1]])), progress=False)
    np.testing.assert_allclose(twice.sway_x, 2 * check.sway_x, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(twice.sway_y, 2 * check.sway_y, rtol=1e-9, atol=1e-12)


def test_one_direction_and_a_clearance_that_changes_with_depth(tmp_path):
    table = tmp_path / "cx.csv"
    table.write_text("depth,clearance\n0,0.02\n200,0.06\n")
    c = case_from_dict(_data(dict(clearance_x="cx.csv", both_directions=False)), base=tmp_path)
    one = clearance(c, progress=False)
    assert one.directions == ("lowering",)
    # the least clearance over each metre (within the travel): its upper end here
    top = np.maximum(one.depth - 0.5, 20.0)
    np.testing.assert_allclose(one.clearance_x, np.interp(top, [0, 200], [0.02, 0.06]))
    assert np.all(np.isnan(one.clearance_y))
    np.testing.assert_allclose(one.margin, one.clearance_x - one.sway_x)


@pytest.mark.parametrize("shaft, message", [
    (dict(safety_factor=1.5), "[shaft] gives no clearance"),
    (dict(clearance_x=-0.1), "`shaft.clearance_x` = -0.1 m must be positive"),
    (dict(clearance_x=0.1, safety_factor=0.5), "`shaft.safety_factor` = 0.5 is below 1"),
    (dict(clearance_x=0.1, both_directions="yes"), "`shaft.both_directions` = 'yes' must be "
     "true or false"),
    (dict(clearance_y="missing.csv"), "`shaft.clearance_y` = 'missing.csv': no such file"),
])
def test_bad_shafts_name_the_key(shaft, message, tmp_path):
    with pytest.raises(hs.CaseFileError) as err:
        case_from_dict(_data(shaft), base=tmp_path)
    assert message in str(err.value)


def test_a_table_short_of_the_travel_is_refused(tmp_path):
    (tmp_path / "cx.csv").write_text("0,0.1\n100,0.1\n")
    c = case_from_dict(_data(dict(clearance_x="cx.csv")), base=tmp_path)
    with pytest.raises(hs.ParameterError, match=r"covers depths 0 \.\. 100 m, but the "
                       r"conveyance travels 20 \.\. 120 m"):
        clearance(c, progress=False)


def _toml(tmp_path, clearance_x):
    text = "[system]\n" + "".join(f"{k} = {v!r}\n" for k, v in SYSTEM.items())
    text += "[motion]\n" + "".join(f"{k} = {v!r}\n" for k, v in MOTION.items()).replace("'", '"')
    for load in LOADS:
        text += "[[loads]]\n" + "".join(f"{k} = {v!r}\n" for k, v in load.items()).replace(
            "'", '"')
    text += f"[shaft]\nclearance_x = {clearance_x}\nclearance_y = 1.0\n"
    path = tmp_path / f"c{clearance_x}.toml"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_cli_exit_status_says_kept_or_violated(tmp_path, check):
    roomy = 2.0 * float(check.sway_x.max())
    ok = CliRunner().invoke(main, ["clearance", str(_toml(tmp_path, roomy)), "--out",
                                   str(tmp_path / "ok.csv"), "--plot", str(tmp_path / "ok.png")])
    assert ok.exit_code == 0, ok.output
    assert "clearances kept: least margin" in ok.stdout
    assert (tmp_path / "ok.csv").read_text().splitlines()[0] == CSV_HEADER
    assert (tmp_path / "ok.png").stat().st_size > 0
    tight = 0.5 * float(check.sway_x.max())
    bad = CliRunner().invoke(main, ["clearance", str(_toml(tmp_path, tight)), "--out",
                                    str(tmp_path / "bad.nc")])
    assert bad.exit_code == 1, bad.output
    assert "CLEARANCE VIOLATED" in bad.stdout and "while" in bad.stdout
    with xr.open_dataset(tmp_path / "bad.nc") as ds:  # the outputs are still written
        assert ds.attrs["passed"] == 0 and ds["margin"].attrs["units"] == "m"
        assert float(ds["margin"].min()) < 0
    r = CliRunner().invoke(main, ["clearance", "--help"])
    assert "1 when a clearance is violated" in r.output


def test_cli_without_a_shaft_is_bad_input(tmp_path):
    r = CliRunner().invoke(main, ["clearance", "examples/paper.toml", "--out",
                                  str(tmp_path / "c.csv")])
    assert r.exit_code == 2 and "has no [shaft] table" in r.output
    assert not (tmp_path / "c.csv").exists()


@pytest.mark.slow
def test_the_sweep_variable_is_the_least_margin(check):
    out = run_case(_data(dict(clearance_x=0.05, clearance_y=0.04, safety_factor=1.25)))
    assert out["error"] == ""
    assert out["min_clearance_margin"] == pytest.approx(check.worst.margin, rel=1e-12)
    assert np.isnan(run_case(_data(None))["min_clearance_margin"])


@pytest.mark.slow
def test_the_report_has_a_clearance_section(tmp_path, check):
    roomy = 2.0 * float(check.sway_x.max())
    out = tmp_path / "rep"
    r = CliRunner().invoke(main, ["report", str(_toml(tmp_path, roomy)), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "clearances kept: least margin" in r.stdout
    html = (out / "report.html").read_text()
    assert "Clearances: sway envelopes against depth [m]" in html
    assert (out / "clearance.png").stat().st_size > 0 and "least margin" in html
    assert (out / "clearance.csv").read_text().splitlines()[0] == CSV_HEADER
    no_shaft = tmp_path / "rep2"
    bare = tmp_path / "bare.toml"  # the same hoist without its [shaft]
    bare.write_text(_toml(tmp_path, roomy).read_text().split("[shaft]")[0])
    r = CliRunner().invoke(main, ["report", str(bare), "--out", str(no_shaft)])
    assert r.exit_code == 0 and not (no_shaft / "clearance.csv").exists()


@pytest.mark.slow
def test_a_narrowing_between_whole_metres_is_seen(tmp_path, check):
    """A bunton at 70.4–70.6 m (0.02 m) inside the row of 71 m: that row's clearance is the
    narrowing, not the table's value at 71 m."""
    (tmp_path / "b.csv").write_text("depth,clearance\n0,1.0\n70.3,1.0\n70.4,0.02\n70.6,0.02\n"
                                    "70.7,1.0\n400,1.0\n")
    c = case_from_dict(_data(dict(clearance_x="b.csv")), base=tmp_path)
    r = clearance(c, first=check.results[0], progress=False)
    k = int(np.flatnonzero(r.depth == 71.0)[0])
    assert r.clearance_x[k] == 0.02 and r.clearance_x[k - 2] == 1.0
    assert not r.passed and r.worst.depth in (70.0, 71.0)


@pytest.mark.slow
def test_a_table_that_covers_just_the_travel_is_enough(tmp_path):
    (tmp_path / "t.csv").write_text("20.3,0.5\n119.7,0.5\n")
    c = case_from_dict(_data(dict(clearance_x="t.csv", both_directions=False), l_start=20.3,
                             l_end=119.7), base=tmp_path)
    r = clearance(c, progress=False)
    assert r.depth[0] == 20.0 and r.depth[-1] == 120.0 and np.all(r.clearance_x == 0.5)


@pytest.mark.slow
def test_metres_no_run_passes_are_not_reported():
    """t_end = 5 s: the descent reaches 29 m, the ascent leaves 120 m for 111 m; the metres
    between are in neither run and not in the result."""
    data = _data(dict(clearance_x=0.5))
    data["solver"] = {"t_end": 5.0}
    r = clearance(case_from_dict(data), progress=False)
    assert r.depth.max() == 120.0 and r.depth.min() == 20.0
    assert not np.any((r.depth > 35.0) & (r.depth < 105.0))
    assert np.all(r.sway_x > 0)
    # ... and the verdict says the check is partial, naming the depths it covers
    lo, hi = np.split(r.depth, np.flatnonzero(np.diff(r.depth) > 1) + 1)
    span = f"{lo[0]:g}-{lo[-1]:g} m and {hi[0]:g}-{hi[-1]:g} m"
    assert f"PARTIAL: only depths {span} checked" in r.verdict
    assert any("`solver.t_end` = 5 s ends each run" in w for w in r.warnings)
    assert r.to_dataset().attrs["checked_depths"] == span


@pytest.mark.slow
def test_an_axis_nothing_moves_is_said(tmp_path):
    r = clearance(case_from_dict(_data(dict(clearance_y=0.5), loads=[LOADS[0]])),
                  progress=False)
    assert any("nothing moves the conveyance on axis y" in w for w in r.warnings)
    assert any("which [shaft] does not check; add `shaft.clearance_x`" in w for w in r.warnings)


def test_sweep_varies_a_boolean():
    from hoistsim.app.sweep import parse_vary

    assert parse_vary("shaft.both_directions=true,false") == ("shaft.both_directions",
                                                              [True, False])
    with pytest.raises(hs.ParameterError, match="takes true or false"):
        parse_vary("shaft.both_directions=yes")


@pytest.mark.slow
def test_a_round_trip_runs_both_ways_and_says_what_the_conveyance_was_doing(tmp_path):
    t = np.linspace(0.0, 40.0, 401)
    l = 70.0 - 50.0 * np.cos(2 * np.pi * t / 40.0)
    rows = "".join(f"{a},{b}\n" for a, b in zip(t, l, strict=True))
    (tmp_path / "m.csv").write_text("t,l\n" + rows)
    data = _data(dict(clearance_x=0.5), loads=[LOADS[0]])
    data["motion"] = dict(profile="table", file="m.csv")
    r = clearance(case_from_dict(data, base=tmp_path), progress=False)
    assert r.directions == ("round trip", "round trip")
    run = r.results[0]
    k = np.searchsorted(run.time, r.worst.time)
    assert r.worst.direction == ("lowering" if run.kin.v[k] > 0 else "hoisting")


def test_a_sweep_of_the_margin_alone_runs_no_stability_study(check, monkeypatch):
    """``summaries = ("min_clearance_margin",)``: the clearance check and nothing else
    (the stability study is not run; the margin is the full sweep's)."""
    import hoistsim.analysis.stability as stab

    def refused(*a, **k):
        raise AssertionError("the stability study ran for a margin-only sweep")

    monkeypatch.setattr(stab, "stability", refused)
    data = _data(dict(clearance_x=0.05, clearance_y=0.04, safety_factor=1.25))
    out = run_case(data, summaries=["min_clearance_margin"])
    assert out == {"min_clearance_margin": pytest.approx(check.worst.margin, rel=1e-12),
                   "error": ""}
    peak = run_case(data, summaries=["max_mass_displacement", "time_of_max"])
    assert set(peak) == {"max_mass_displacement", "time_of_max", "error"}
    assert peak["error"] == "" and peak["max_mass_displacement"] > 0


def test_sweep_summaries_are_checked_up_front(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text("[system]\nrho1 = 1.8\nrho2 = 1.0\nm1 = 530.0\nL = 395.0\nT0 = 3.0e4\n"
                    "[motion]\nprofile = \"trapezoidal\"\nl_start = 20.0\nl_end = 120.0\n"
                    "v_max = 6.0\na_max = 0.75\n")
    out = tmp_path / "w.nc"
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "system.T0=2e4,3e4", "--out",
                                  str(out), "--summaries", "max_mass_displacement,max_sway"])
    assert r.exit_code == 2
    assert "`--summaries`" in r.stderr and "'max_sway' is not a summary variable" in r.stderr
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "system.T0=2e4,3e4", "--out",
                                  str(out), "--summaries", "n_crossings", "--plot",
                                  str(tmp_path / "p")])
    assert r.exit_code == 2 and "`--plot`" in r.stderr and "--summaries" in r.stderr
    assert not out.exists() and not (tmp_path / "p").exists()
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "system.T0=2e4,3e4", "--out",
                                  str(out), "--summaries", "min_clearance_margin", "--plot",
                                  str(tmp_path / "p")])
    assert r.exit_code == 2 and "the case has no [shaft] table" in r.stderr
    assert not out.exists() and not (tmp_path / "p").exists()
    assert not (tmp_path / "w.nc.parts").exists()
