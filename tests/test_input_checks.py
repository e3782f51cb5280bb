"""Inputs refused up front, and verdicts that say what they rest on (the hostile review of
session 7): inputs the output grid cannot sample, sizes below what the tolerances resolve,
Newmark parameters that cannot be stable, a clearance check on a model too small to
estimate itself or on part of the shaft, and the Python API held to the case file's rules."""

import numpy as np
import pytest
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.budget import check_run
from hoistsim.analysis.clearance import clearance
from hoistsim.analysis.sanity import RESOLUTION, check_resolution, interpolation_loss
from hoistsim.app.casefile import case_from_dict
from hoistsim.app.cli import main
from hoistsim.errors import ParameterError
from hoistsim.model.loads import Coriolis, prepare_loads

SYSTEM = dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3.0e4)
MOTION = dict(profile="trapezoidal", l_start=5.0, l_end=60.0, v_max=6.0, a_max=0.75)
SINE = dict(kind="sine", amplitude=0.02, frequency=np.pi)


def _data(**tables):
    d = {"system": dict(SYSTEM), "motion": dict(MOTION), "solver": {"modes": 6}}
    d.update(tables)
    return d


def _case(**tables):
    return case_from_dict(_data(**tables))


def _write(path, t, y, head="t,F"):
    np.savetxt(path, np.c_[t, y], delimiter=",", header=head, comments="")
    return str(path)


# ----------------------------------------------------------------------------
# what the output grid can sample
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("wh", [0.1, 0.3, 0.6])
def test_interpolation_loss_of_a_sine_is_its_closed_form(wh):
    """Linear interpolation of sin(ωt) on a grid of step h loses (ωh)²/12 of it in L1 (the
    interpolation error −f''(t−a)(b−t)/2 averages to h²|f''|/12, and |f''| = ω²|f|)."""
    w = 2.0
    loss = interpolation_loss(lambda t: np.sin(w * t), 0.0, 40 * np.pi, wh / w)
    assert loss == pytest.approx(wh**2 / 12.0, rel=0.03)


def test_a_force_table_shorter_than_the_grid_is_refused_with_a_dt_that_resolves_it(tmp_path):
    """5 ms of force between two samples 10 ms apart would be dropped (exit 0 with the
    clearance 'kept'); refused naming loads[0].file and a dt that samples it."""
    f = _write(tmp_path / "f.csv", [5.0, 5.001, 5.002, 5.003, 5.004, 5.005],
               [0.0, 1e3, 2e3, 1e3, 0.0, 0.0])
    data = _data(loads=[dict(kind="table", axis="x", file=f)])
    case = case_from_dict(data)
    loads = prepare_loads(case.loads, case.hoist, case.motion)
    with pytest.raises(ParameterError, match=r"`loads\[0\]\.file`.*use `solver\.dt` <= ") as e:
        check_resolution(case, loads, case.solver)
    dt = float(str(e.value).rsplit("<= ", 1)[1].split()[0])
    finer = case.replace(solver=case.solver.replace(dt=dt))
    check_resolution(finer, loads, finer.solver)  # the advice holds
    assert interpolation_loss(lambda t: np.interp(t, loads[0].t, loads[0].F, 0, 0), 4.9, 5.1,
                              dt, loads[0].t) <= RESOLUTION


def test_a_smooth_force_table_sampled_finely_is_accepted(tmp_path):
    t = np.linspace(0.0, 17.0, 3401)
    f = _write(tmp_path / "f.csv", t, 200.0 * np.sin(0.5 * t) ** 2)
    case = _case(loads=[dict(kind="table", axis="x", file=f)])
    check_resolution(case, prepare_loads(case.loads, case.hoist, case.motion), case.solver)


def test_an_excitation_the_grid_aliases_is_refused():
    with pytest.raises(ParameterError, match=r"`excitation\.frequency` = 1e\+06 rad/s.*"
                                             r"use dt <= 1\.57e-06 s \(4 samples"):
        hs.simulate(_case(excitation=dict(SINE, frequency=1e6)), progress=False)
    ok = _case(excitation=dict(SINE, frequency=0.99 * np.pi / 2 / 0.01))
    check_resolution(ok, (), ok.solver)


def test_an_excitation_table_with_rows_a_picosecond_apart_is_refused(tmp_path):
    t = np.r_[0.0, 1e-12, np.linspace(1.0, 18.0, 200)]
    f = _write(tmp_path / "e.csv", t, 0.01 * np.sin(np.pi * t), "t,e")
    with pytest.raises(ParameterError, match=r"`excitation\.file`.*closest are 1e-12 s apart"):
        hs.simulate(_case(excitation=dict(kind="table", file=f)), progress=False)


def test_a_smoothing_that_flattens_the_table_is_refused(tmp_path):
    t = np.linspace(0.0, 17.0, 300)
    f = _write(tmp_path / "e.csv", t, 0.01 * np.sin(np.pi * t), "t,e")
    with pytest.raises(hs.CaseFileError, match=r"`excitation\.smoothing` = 1e\+300 flattens"):
        _case(excitation=dict(kind="table", file=f, smoothing=1e300))


# ----------------------------------------------------------------------------
# sizes below what the tolerances resolve, and Newmark that cannot be stable
# ----------------------------------------------------------------------------
def test_amplitudes_below_a_nanometre_are_refused():
    with pytest.raises(hs.CaseFileError, match=r"`initial\.amplitude` = 1e-300 m is below"):
        _case(initial=dict(kind="sine", amplitude=1e-300))
    with pytest.raises(ParameterError, match=r"^`amplitude` = 1e-30 m is below"):  # its name
        hs.stability(_case(), amplitude=1e-30, progress=False)
    with pytest.raises(hs.CaseFileError, match=r"`excitation\.amplitude` = 1e-12 m"):
        _case(excitation=dict(SINE, amplitude=1e-12))


def test_a_rope_shorter_than_a_millimetre_is_refused():
    with pytest.raises(hs.CaseFileError, match=r"`motion\.l_start` = 1e-09 m leaves less than"):
        case_from_dict(_data(motion=dict(MOTION, l_start=1e-9)))


def test_newmark_gamma_below_half_is_refused():
    with pytest.raises(hs.CaseFileError, match=r"`solver\.gamma` = 0\.3 must lie in \[0\.5, 1\]"):
        _case(solver=dict(modes=6, integrator="newmark", gamma=0.3))


def test_coriolis_at_the_pole_is_exactly_zero():
    """cos(90°) is 6e-17 in floats: a load of round-off that the self-check judged as real."""
    case = _case()
    load = prepare_loads((Coriolis(latitude=90.0, east="y"),), case.hoist, case.motion)[0]
    st = case.motion(case.time_grid())
    assert np.all(load.force(st) == 0.0) and np.all(load.rope_load(st) == 0.0)


# ----------------------------------------------------------------------------
# verdicts
# ----------------------------------------------------------------------------
def test_a_clearance_on_two_modes_is_unreliable():
    """Two modes have no truncation estimate: the verdict cannot be printed as a fact."""
    data = _data(excitation=SINE, shaft=dict(clearance_x=0.3))
    data["solver"] = {"modes": 2}
    c = clearance(case_from_dict(data), progress=False)
    assert not c.reliable and "UNRELIABLE: the sway's error is not estimated" in c.verdict
    assert c.to_dataset().attrs["reliable"] == 0


def test_a_pulse_the_run_ends_before_is_said():
    data = _data(loads=[dict(kind="pulse", peak=500.0, duration=0.6, depth=30.0, axis="x")])
    data["solver"]["t_end"] = 5.0
    r = hs.simulate(case_from_dict(data), progress=False)
    assert not r.accuracy.reliable
    assert any("`loads[0]`, the pulse at depth 30 m passed at t = " in w and "never acts" in w
               for w in r.warnings)


def test_the_clearance_blames_the_loads_it_has():
    """An axis whose loads do not move the conveyance is not said to have none."""
    c = clearance(_case(excitation=SINE, shaft=dict(clearance_x=0.3, clearance_y=0.3),
                        loads=[dict(kind="coriolis", latitude=90.0, east="y")]), progress=False)
    assert any("axis y (its [[loads]] do not move it)" in w for w in c.warnings)


@pytest.mark.parametrize("key, value, words", [
    ("safety_factor", 1e300, "leaves the sway less than 1/100"),
    ("clearance_x", 1e300, "is wider than any shaft"),
])
def test_absurd_shaft_values_are_refused(key, value, words):
    with pytest.raises(hs.CaseFileError, match=words):
        _case(shaft={"clearance_x": 0.3, key: value})


# ----------------------------------------------------------------------------
# tables and rope points
# ----------------------------------------------------------------------------
def test_a_motion_table_whose_spline_overshoots_the_anchors_says_when_and_why(tmp_path):
    t = np.linspace(0.0, 20.0, 201)
    f = _write(tmp_path / "m.csv", t, np.minimum(300.0 + 10.0 * t, 395.0), "t,l")
    with pytest.raises(hs.CaseFileError, match=r"every row lies within the guide ropes, but "
                                               r"its smoothing spline .* at t = 9\.\d+ s"):
        case_from_dict(_data(motion=dict(profile="table", file=f)))


def test_table_errors_name_the_row(tmp_path):
    t = np.array([0.0, 1.0, 2.0, 2.0, 3.0, 4.0])
    f = _write(tmp_path / "f.csv", t, np.zeros(6))
    with pytest.raises(hs.CaseFileError, match=r"data row 4 has t = 2\.0 s after 2\.0 s"):
        _case(loads=[dict(kind="table", axis="x", file=f)])


def test_rope_points_that_share_a_column_name_are_refused():
    with pytest.raises(hs.CaseFileError, match=r"`output\.above_mass\[1\]` = 10\.0 m repeats"):
        _case(output=dict(above_mass=[10.0, 10.0]))
    _case(output=dict(above_mass=[1.0, 1.0000001]))  # distinct to the 12 digits of a name


# ----------------------------------------------------------------------------
# the Python API keeps the case file's rules
# ----------------------------------------------------------------------------
def test_numpy_numbers_are_numbers():
    case = case_from_dict({"system": dict(SYSTEM, m1=np.int64(530), T0=np.float32(3e4)),
                           "motion": MOTION, "solver": {"modes": np.int64(6)},
                           "output": {"above_mass": np.array([10.0])}})
    assert case.hoist.m1 == 530.0 and case.solver.modes == 6
    assert case.output.above_mass == (10.0,)


@pytest.mark.parametrize("kw, words", [
    (dict(dt=1e-9), r"`solver\.dt` = 1e-09 s makes this run need about"),
    (dict(modes=100000), r"`solver\.modes` = 100000 makes this run need about"),
    (dict(dt="0.01"), r"`solver\.dt` = '0\.01' must be a number \[s\], not text"),
])
def test_simulate_from_python_refuses_what_the_cli_refuses(kw, words):
    """No MemoryError, no string taken for a number."""
    with pytest.raises(ParameterError, match=words):
        hs.simulate(_case(), progress=False, **kw)


def test_frequency_functions_refuse_bad_arguments(paper_hoist):
    h = paper_hoist
    for call, words in [
        (lambda: hs.natural_frequencies(h, [[5.0, 6.0]], 6), r"`lengths` has shape \(1, 2\)"),
        (lambda: hs.natural_frequencies(h, [5.0], 6, accel=np.nan), r"`accel` holds a non-finite"),
        (lambda: hs.natural_frequencies(h, [5.0], 6, method="numerical", n_cheb=-1), "n_cheb"),
        (lambda: hs.harmonic_response(h, 50.0, np.nan, [10.0]), r"`Omega` = nan"),
        (lambda: hs.harmonic_response(h, 50.0, 3.0, [100.0]), r"`x` must hold depths"),
    ]:
        with pytest.raises(ParameterError, match=words):
            call()


def test_a_long_motion_is_blamed_on_its_length_not_the_modes():
    """j_max = 1e-9 m/s³ makes a motion of hours: the grid, not the 6 modes, is too big."""
    case = case_from_dict(_data(motion=dict(MOTION, profile="s-curve", j_max=1e-9)))
    with pytest.raises(ParameterError, match=r"`solver\.dt` = 0\.01 s makes .*j_max"):
        check_run(case, case.solver, {}, 1e9)


# ----------------------------------------------------------------------------
# the command line
# ----------------------------------------------------------------------------
def test_a_usage_error_is_one_line(tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text("[system]\nrho1=1.8\nrho2=1.0\nm1=530.0\nL=395.0\nT0=3e4\n[motion]\n"
                    "profile='trapezoidal'\nl_start=5.0\nl_end=60.0\nv_max=6.0\na_max=0.75\n")
    r = CliRunner().invoke(main, ["clearance", str(toml), "--out", "c.csv", "--modes", "0"],
                           prog_name="hoistsim")
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hoistsim: error: Invalid value for "
                                                   "'--modes'")
    assert "(see `hoistsim clearance --help`)" in lines[0]


def test_a_folder_output_named_like_a_file_is_refused(tmp_path):
    r = CliRunner().invoke(main, ["report", "examples/paper.toml", "--out",
                                  str(tmp_path / "rep.nc")])
    assert r.exit_code == 2 and "names a folder" in r.stderr
    assert not (tmp_path / "rep.nc").exists()


def test_simulate_reports_and_writes_the_sway_on_axis_y(tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text("[system]\nrho1=1.8\nrho2=1.0\nm1=530.0\nL=395.0\nT0=3e4\n[motion]\n"
                    "profile='trapezoidal'\nl_start=5.0\nl_end=60.0\nv_max=6.0\na_max=0.75\n"
                    "[solver]\nmodes=6\n[output]\nabove_mass=[2.0]\n"
                    "[[loads]]\nkind='coriolis'\nlatitude=0.0\neast='y'\n")
    out = tmp_path / "s.nc"
    r = CliRunner().invoke(main, ["simulate", str(toml), "--out", str(out), "--csv"])
    assert r.exit_code == 0, r.output
    head = (tmp_path / "s.csv").read_text().splitlines()[0].split(",")
    assert head[-1] == "mass_displacement_y" and head[-2] == "displacement_above_mass_2"
    y = np.loadtxt(tmp_path / "s.csv", delimiter=",", skiprows=1)[:, -1]
    assert np.max(np.abs(y)) > 1e-5
    line = [s for s in r.stdout.splitlines() if s.startswith("max |Y| on axis y = ")]
    assert line and float(line[0].split("= ")[1].split()[0]) == pytest.approx(
        np.max(np.abs(y)), rel=1e-5)


# ----------------------------------------------------------------------------
# the review of these checks: what they must not refuse, and their wiring
# ----------------------------------------------------------------------------
def test_simulate_refuses_a_force_table_the_grid_drops(tmp_path):
    f = _write(tmp_path / "f.csv", [5.0, 5.001, 5.002, 5.003, 5.004, 5.005],
               [0.0, 1e3, 2e3, 1e3, 0.0, 0.0])
    with pytest.raises(ParameterError, match=r"`loads\[0\]\.file`: the force table changes"):
        hs.simulate(_case(loads=[dict(kind="table", axis="x", file=f)]), progress=False)


def test_a_noisy_measured_force_table_is_accepted(tmp_path):
    """A record at 1 kHz with 5 % noise: the hoist filters the noise out, the grid keeps the
    force (a 1 % change of the answer between dt = 0.01 s and 0.00125 s)."""
    t = np.arange(0.0, 17.0, 1e-3)
    F = 200.0 * np.sin(0.5 * t) ** 2
    F = F + 0.05 * 200.0 * np.random.default_rng(1).standard_normal(t.size)
    case = _case(loads=[dict(kind="table", axis="x", file=_write(tmp_path / "f.csv", t, F))])
    check_resolution(case, prepare_loads(case.loads, case.hoist, case.motion), case.solver)


def test_the_sine_limit_is_that_of_the_integrator():
    """Newmark steps on the grid (8 samples per period); the error-controlled integrator only
    samples its answer on it (4 per period)."""
    w = 0.75 * np.pi / 2 / 0.01  # 3π/8 per sample
    auto = _case(excitation=dict(SINE, frequency=w))
    check_resolution(auto, (), auto.solver)
    newmark = _case(excitation=dict(SINE, frequency=w),
                    solver=dict(modes=6, integrator="newmark"))
    with pytest.raises(ParameterError, match="8 samples per period"):
        check_resolution(newmark, (), newmark.solver)


def test_the_amplitude_floor_is_the_sways_not_each_components():
    _case(excitation=dict(kind="sines", amplitudes=[0.02, 1e-12], frequencies=[3.0, 5.0]))
    _case(excitation=SINE, initial=dict(kind="sine", amplitude=1e-12))
    # a load sets the sway: a negligible excitation beside it is not refused
    _case(excitation=dict(SINE, amplitude=1e-12),
          loads=[dict(kind="coriolis", latitude=0.0, east="x")])


def test_numpy_whole_numbers_as_settings():
    r = hs.simulate(_case(), modes=np.int64(4), progress=False)
    assert r.settings["modes"] == 4 and type(r.settings["modes"]) is int


def test_frequencies_from_python_have_a_budget(paper_hoist):
    with pytest.raises(ParameterError, match=r"`n_modes`: 1 points × 100000 modes"):
        hs.natural_frequencies(paper_hoist, [5.0], 100000, method="numerical")


def test_frequencies_along_the_motion_blame_the_modes(tmp_path):
    r = CliRunner().invoke(main, ["frequencies", "examples/paper.toml", "--out",
                                  str(tmp_path / "f.csv"), "--modes", "100000"])
    assert r.exit_code == 2 and "`--modes` = 100000 makes this run need" in r.stderr


def test_a_draught_beyond_any_shaft_is_blamed_for_its_force():
    load = dict(kind="air", coefficient=0.05, area=6.0, air_velocity=1e9, axis="x")
    with pytest.raises(ParameterError, match=r"`loads\[0\]\.air_velocity` = 1e\+09"):
        hs.simulate(_case(loads=[load]), progress=False)


def test_a_newmark_blow_up_below_the_stable_beta_names_beta():
    """beta = 0 is the explicit central difference: unstable at dt = 0.01 s on the rope's
    high modes; the error names solver.beta and the value where Newmark is stable."""
    case = _case(excitation=SINE, solver=dict(modes=30, integrator="newmark", beta=0.0))
    with pytest.raises(hs.SolverError, match=r"raise `beta` \(now 0\) to at least 0\.25"):
        hs.simulate(case, progress=False)


@pytest.mark.slow
def test_the_report_states_the_sway_on_axis_y(tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text("[system]\nrho1=1.8\nrho2=1.0\nm1=530.0\nL=395.0\nT0=3e4\n[motion]\n"
                    "profile='trapezoidal'\nl_start=5.0\nl_end=60.0\nv_max=6.0\na_max=0.75\n"
                    "[solver]\nmodes=6\n[[loads]]\nkind='coriolis'\nlatitude=0.0\neast='y'\n")
    r = CliRunner().invoke(main, ["report", str(toml), "--out", str(tmp_path / "rep")])
    assert r.exit_code == 0, r.output
    line = [s for s in r.stdout.splitlines() if "on axis y:" in s]
    assert line and float(line[0].split(": ")[1].split()[0]) > 0.01  # mm
    assert "largest sway of the conveyance on axis y" in (tmp_path / "rep" / "report.html"
                                                          ).read_text()


def test_stability_names_itself_for_an_unknown_keyword():
    with pytest.raises(TypeError, match=r"stability\(\) got an unexpected keyword argument "
                                        r"'bogus'"):
        hs.stability(_case(), bogus=3, progress=False)
