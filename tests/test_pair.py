"""Two conveyances in one shaft (docs/pair.md): the pair is two independent hoists on the
mirrored motion, the passing pulse is an impulse problem, and the clearance check adds the
partner and the gap between them."""

import copy
import threading

import numpy as np
import pytest
from click.testing import CliRunner

import hoistsim
from hoistsim.analysis.clearance import PAIR_CSV_HEADER, clearance
from hoistsim.analysis.pair import passes, split
from hoistsim.analysis.simulation import Cancelled, concurrently
from hoistsim.app.cli import main
from hoistsim.errors import CaseFileError
from hoistsim.model.impulse import (
    frozen_modes,
    half_sine_response,
    half_sine_shock,
    half_sine_unit,
    impulse_response,
)

#: a small balanced pair (400 m of guides, 200 m of travel at 5 m/s): Coriolis on y, a
#: draught on x, the pass on x at 200 m
PAIR = {
    "system": {"rho1": 2.0, "m1": 1000.0, "L": 400.0, "T0": 3.0e4, "rho2": 1.0,
               "height": 4.0},
    "motion": {"profile": "trapezoidal", "l_start": 100.0, "l_end": 300.0, "v_max": 5.0,
               "a_max": 0.75},
    "partner": {"height": 4.0},
    "loads": [{"kind": "coriolis", "latitude": -26.2, "east": "y"},
              {"kind": "air", "coefficient": 0.05, "area": 3.0, "air_velocity": -6.0,
               "axis": "x"},
              {"kind": "passing", "direction": "apart", "impulse": 50.0}],
    "solver": {"dt": 0.02},
}


def _pair(**changes):
    data = copy.deepcopy(PAIR)
    for table, body in changes.items():
        if body is None:
            data.pop(table, None)
        elif isinstance(body, dict) and isinstance(data.get(table), dict):
            data[table].update(body)
        else:
            data[table] = body
    return hoistsim.case_from_dict(data)


@pytest.fixture(scope="module")
def fixed_pair():
    case = _pair(solver={"integrator": "newmark", "dt": 0.02, "modes": 8})
    return case, hoistsim.simulate(case, progress=False)


def _by_hand(partner: bool, solver: dict):
    """The single-conveyance case of one side of PAIR, the pass placed by hand: the
    partner on the mirrored (here: reversed) profile, the pulse a `pulse` at S/2."""
    data = copy.deepcopy(PAIR)
    del data["partner"]
    data["solver"] = solver
    S = data["motion"]["l_start"] + data["motion"]["l_end"]
    d = (4.0 + 4.0) / (2 * 5.0)  # (h1 + h2)/|v1 - v2| at full speed
    peak = np.pi * 50.0 / (2 * d)  # impulse 50 N s
    if partner:
        m = data["motion"]
        m["l_start"], m["l_end"] = m["l_end"], m["l_start"]
    data["loads"][2] = {"kind": "pulse", "peak": peak if partner else -peak, "duration": d,
                        "depth": S / 2, "axis": "x"}
    return hoistsim.simulate(hoistsim.case_from_dict(data), progress=False)


def test_a_pair_is_two_single_runs_on_the_mirrored_motion(fixed_pair):
    """With a fixed step the pair equals, to round-off, the first conveyance run alone and
    the partner run alone on the reversed profile (= S − l1) with its pulse by hand."""
    _, res = fixed_pair
    solver = {"integrator": "newmark", "dt": 0.02, "modes": 8}
    for mine, theirs in ((res, _by_hand(False, solver)),
                         (res.partner, _by_hand(True, solver))):
        np.testing.assert_allclose(mine.kin.l, theirs.kin.l, rtol=1e-12, atol=1e-9)
        for name in ("mass_displacement", "mass_displacement_y"):
            a, b = getattr(mine, name), getattr(theirs, name)
            assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b))
    # the partner moves the other way: Coriolis reverses with it
    assert np.corrcoef(res.mass_displacement_y, res.partner.mass_displacement_y)[0, 1] < 0


@pytest.mark.slow
def test_a_pair_with_error_control_agrees_within_its_estimates():
    res = hoistsim.simulate(_pair(solver={"dt": 0.02}), progress=False)
    for mine, theirs in ((res, _by_hand(False, {"dt": 0.02})),
                         (res.partner, _by_hand(True, {"dt": 0.02}))):
        a, b = mine.mass_displacement, theirs.mass_displacement
        scale = np.max(np.abs(b))
        claimed = (mine.accuracy.time_error + mine.accuracy.truncation_error
                   + theirs.accuracy.time_error + theirs.accuracy.truncation_error)
        assert np.max(np.abs(a - b)) / scale <= claimed


def test_equal_conveyances_pass_at_mid_travel_equal_and_opposite():
    case = _pair(loads=[{"kind": "passing", "direction": "together", "impulse": 50.0}],
                 shaft={"clearance_x": 0.3, "clearance_between": 0.3, "both_directions": False},
                 solver={"integrator": "newmark", "dt": 0.01, "modes": 8})
    (ps,) = passes(case)
    motion = case.motion
    assert ps.time == pytest.approx(motion.duration / 2, rel=1e-9)
    assert ps.depth == 200.0
    l1 = float(motion(np.array([ps.time])).length[0])
    assert l1 == pytest.approx(200.0, abs=1e-9)
    check = clearance(case, progress=False)
    res = check.results[0]
    y1, y2 = res.mass_displacement, res.partner.mass_displacement
    (b,) = check.between
    inside = (res.time >= b.start) & (res.time <= b.end)
    # equal and opposite through the pass: the same hoist at the same depth, opposite push
    assert np.max(np.abs(y1 + y2)[inside]) <= 1e-3 * np.max(np.abs(y1[inside]))
    assert b.approach == pytest.approx(2 * np.max(y1[inside]), rel=1e-3)
    assert b.approach > 0  # "together": y1 moves towards the partner (+x), y2 away
    assert b.margin == pytest.approx(0.3 - b.approach, abs=1e-12)
    # ... and they part afterwards: one rope lengthens, the other shortens
    later = res.time > ps.time + 10.0
    assert np.max(np.abs(y1 + y2)[later]) > 0.2 * np.max(np.abs(y1[later]))


#: the slow pair of the impulse tests: deep skips 20 m either side of their pass at 1000 m
SLOW = {
    "system": {"rho1": 8.0, "m1": 30000.0, "L": 2000.0, "height": 15.0},
    "guides": {"count": 4, "T0": 2.0e5, "rho2": 6.0},
    "motion": {"profile": "trapezoidal", "l_start": 990.0, "l_end": 1010.0, "v_max": 0.2,
               "a_max": 0.1},
    "partner": {},
}


def _slow_pass(ratio: float, impulse: float = 500.0):
    hoist = hoistsim.case_from_dict(SLOW).hoist
    omega, phi = frozen_modes(hoist, 1000.0, 20)
    T = 2 * np.pi / omega[0]
    d = ratio * T
    data = copy.deepcopy(SLOW)
    data["loads"] = [{"kind": "passing", "direction": "together", "impulse": impulse,
                      "duration": d}]
    data["solver"] = {"dt": min(0.02, d / 20)}
    case = hoistsim.case_from_dict(data)
    res = hoistsim.simulate(case, progress=False)
    return case, res, passes(case)[0].time, T, d, omega, phi


def test_the_slow_pair_is_frozen():
    """The premise: over one sway period the rope length changes by < 1 %."""
    case, *_ = _slow_pass(0.05)
    omega, _ = frozen_modes(case.hoist, 1000.0, 1)
    assert case.motion(np.array([50.0])).velocity[0] * 2 * np.pi / omega[0] < 0.01 * 1000


def test_a_short_pass_is_the_modal_impulse_response():
    """d = T/20: after the pulse the sway is within 2 % of I Σ φ_i² sin(ω_i t)/ω_i over the
    first period (both conveyances, opposite)."""
    case, res, tp, T, d, *_ = _slow_pass(0.05)
    t = res.time
    w = (t >= tp + d / 2) & (t <= tp + T)
    ref = impulse_response(case.hoist, 1000.0, 500.0, t[w] - tp)
    for y, sign in ((res.mass_displacement, 1.0), (res.partner.mass_displacement, -1.0)):
        assert np.max(np.abs(y[w] - sign * ref)) <= 0.02 * np.max(np.abs(ref))


@pytest.mark.parametrize("ratio", [0.25, 0.5, 1.0])
def test_the_dynamic_factor_is_the_half_sine_shock_spectrum(ratio):
    """The largest sway over the pulse and a period after it, against the static sway of
    the peak force: the frozen hoist's modal half-sine response to 1 %, and, the hoist
    being its first mode to 99.5 % of its compliance, the oscillator's shock spectrum
    (of the first mode's static sway) to 1 %."""
    case, res, tp, T, d, omega, phi = _slow_pass(ratio)
    t, y = res.time, res.mass_displacement
    start = tp - d / 2
    w = (t >= start) & (t <= start + d + T)
    peak = np.pi * 500.0 / (2 * d)
    ref = half_sine_response(case.hoist, 1000.0, peak, d, t[w] - start)
    assert np.max(np.abs(y[w])) == pytest.approx(np.max(np.abs(ref)), rel=0.01)
    static_1 = peak * phi[0] ** 2 / omega[0] ** 2
    assert phi[0] ** 2 / omega[0] ** 2 > 0.99 * np.sum(phi**2 / omega**2)
    assert np.max(np.abs(y[w])) / static_1 == pytest.approx(half_sine_shock(ratio), rel=0.01)


def test_the_shock_spectrum_and_the_half_sine_response():
    assert half_sine_shock(0.5) == pytest.approx(np.pi / 2, rel=1e-12)
    assert half_sine_shock(1.0) == pytest.approx(np.sqrt(3.0), rel=1e-12)
    assert half_sine_shock(0.25) == pytest.approx(np.cos(np.pi / 4) / 0.75, rel=1e-12)
    for r in (0.05, 0.3, 0.8, 2.0, 4.5):  # against the brute-force maximum of the response
        w, d = 2 * np.pi, r
        t = np.linspace(0.0, d + 3.0, 300_001)
        brute = np.max(np.abs(half_sine_unit(w, d, t))) * w * w
        assert half_sine_shock(r) == pytest.approx(brute, rel=1e-6)
    # the unit response solves h'' + ω² h = sin(πt/d): a residual by differences
    w, d = 1.3, 0.7
    t = np.linspace(0.01, 2.0, 20001)
    h = half_sine_unit(w, d, t)
    dt = t[1] - t[0]
    hdd = (h[2:] - 2 * h[1:-1] + h[:-2]) / dt**2
    force = np.where(t[1:-1] <= d, np.sin(np.pi * t[1:-1] / d), 0.0)
    assert np.max(np.abs(hdd + w * w * h[1:-1] - force)[np.abs(t[1:-1] - d) > 2 * dt]) < 1e-4
    # the impulse limit of the half-sine (d → 0 at fixed impulse)
    t = np.linspace(0.5, 5.0, 50)
    d = 1e-4
    assert np.allclose(np.pi / (2 * d) * half_sine_unit(w, d, t + d / 2),
                       np.sin(w * t) / w, rtol=0, atol=1e-7)


def test_frozen_modes_meet_the_exact_frequencies(paper_hoist):
    """The finite-element modes of the frozen hoist against the frequency equation."""
    from hoistsim.analysis.frequencies import natural_frequencies

    omega, phi = frozen_modes(paper_hoist, 200.0, 5)
    exact = natural_frequencies(paper_hoist, [200.0], 5, method="exact").ravel()
    np.testing.assert_allclose(omega, exact, rtol=1e-5)
    # the static compliance at the conveyance: Σ φ²/ω² → 1/(2ke + T1(l)/l ...) within the
    # truncation of 5 modes, which a rope stiffened by its guides leaves small
    omega, phi = frozen_modes(paper_hoist, 200.0, 60)
    w = float(paper_hoist.guide_compliance(np.array([200.0]))[0])
    T0 = float(paper_hoist.tension(0.0, 200.0))
    T_end = float(paper_hoist.tension(200.0, 200.0))
    rope = (np.log(T0 / T_end) / (paper_hoist.rho1 * paper_hoist.g))  # ∫ dx/T1 [m/N]
    static = 1.0 / (1.0 / w + 1.0 / rope)
    assert np.sum(phi**2 / omega**2) == pytest.approx(static, rel=2e-3)


def test_the_energy_balance_closes_on_both_conveyances():
    """With error control, the balance closes within its quadrature estimate and the
    tolerance on each conveyance, the passing pulse's work included (no warning)."""
    res = hoistsim.simulate(_pair(solver={"dt": 0.02}, loads=[PAIR["loads"][2]]),
                            progress=False)
    for r in (res, res.partner):
        a = r.accuracy
        assert np.max(np.abs(r.kin.F)) == pytest.approx(np.pi * 50.0 / (2 * 0.8), rel=1e-3)
        assert np.ptp(r.energy.energy) > 0
        assert a.energy_balance <= 3 * a.energy_quadrature + 10 * a.rtol
        assert not any("balance" in w for w in a.warnings)
    assert res.status == "success"


def test_the_results_have_a_conveyance_dimension(tmp_path, fixed_pair):
    import xarray as xr

    case, res = fixed_pair
    ds = res.to_xarray()
    assert list(ds["conveyance"].values) == ["1", "partner"]
    np.testing.assert_array_equal(ds["mass_displacement"].sel(conveyance="partner"),
                                  res.partner.mass_displacement)
    np.testing.assert_allclose(ds["length"].sum("conveyance"), 400.0, rtol=1e-12)
    assert ds.attrs["partner_travel_sum"] == 400.0
    assert "t = " in ds.attrs["passes"]
    path = tmp_path / "p.nc"
    ds.to_netcdf(path)
    with xr.open_dataset(path) as back:
        assert back["energy"].dims == ("conveyance", "time")


def test_simulate_cli_writes_both_conveyances(tmp_path):
    import xarray as xr

    from hoistsim._schema import toml_value

    text = _toml(PAIR, solver={"integrator": "newmark", "dt": 0.02, "modes": 6})
    case = tmp_path / "pair.toml"
    case.write_text(text)
    out = tmp_path / "r.nc"
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out), "--csv"])
    assert r.exit_code == 0, r.output
    assert "partner: max |Y|" in r.output
    header = (tmp_path / "r.csv").read_text().splitlines()[0].split(",")
    assert "mass_displacement_partner" in header and "length_partner" in header
    assert "mass_displacement_y_partner" in header
    rows = np.loadtxt(tmp_path / "r.csv", delimiter=",", skiprows=1)
    with xr.open_dataset(out) as ds:
        np.testing.assert_allclose(rows[:, header.index("mass_displacement_partner")],
                                   ds["mass_displacement"].sel(conveyance="partner"),
                                   rtol=1e-9, atol=1e-15)
    # a second run recognises both files as its own
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out), "--csv",
                                  "--overwrite"])
    assert r.exit_code == 0, r.output
    assert toml_value(1) == "1"


def _toml(data, **changes) -> str:
    from hoistsim._schema import toml_value

    data = copy.deepcopy(data)
    for k, v in changes.items():
        data[k] = v
    lines = []
    for table, body in data.items():
        for item in body if isinstance(body, list) else [body]:
            lines.append(f"[[{table}]]" if isinstance(body, list) else f"[{table}]")
            for k, v in item.items():
                if isinstance(v, dict):
                    continue
                lines.append(f"{k} = {toml_value(v)}")
            for k, v in item.items():
                if isinstance(v, dict):
                    lines.append(f"[{table}.{k}]")
                    lines += [f"{kk} = {toml_value(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"


SHAFT = {"clearance_x": 0.15, "clearance_y": 0.15, "clearance_between": 0.2,
         "between_axis": "x", "safety_factor": 1.5}


def test_clearance_cli_checks_three_things(tmp_path):
    case = tmp_path / "pair.toml"
    case.write_text(_toml(PAIR, shaft=SHAFT, solver={"integrator": "newmark", "dt": 0.02,
                                                     "modes": 6}))
    out = tmp_path / "c.csv"
    r = CliRunner().invoke(main, ["clearance", str(case), "--out", str(out)])
    assert r.exit_code in (0, 1), r.output
    lines = out.read_text().splitlines()
    assert lines[0] == PAIR_CSV_HEADER
    kinds = {line.split(",")[0] for line in lines[1:]}
    assert kinds == {"1", "partner", "between"}
    between = [line.split(",") for line in lines[1:] if line.startswith("between")]
    assert len(between) == 2  # one pass lowering, one in the reverse run
    head = PAIR_CSV_HEADER.split(",")
    for row in between:
        approach = float(row[head.index("approach")])
        assert float(row[head.index("margin_between")]) == pytest.approx(0.2 / 1.5 - approach)
        assert float(row[head.index("depth")]) == 200.0
    margins = [float(line.split(",")[6]) for line in lines[1:]]
    assert "least margin, conveyance to conveyance" in r.output
    verdict = r.output.strip().splitlines()[-1]
    assert f"least margin {1e3 * min(margins):.4g} mm" in verdict


def test_the_least_margin_can_be_the_gap(tmp_path):
    shaft = dict(SHAFT, clearance_between=0.0005, both_directions=False)
    check = clearance(_pair(shaft=shaft, solver={"integrator": "newmark", "dt": 0.02,
                                                 "modes": 6},
                            loads=[{"kind": "passing", "direction": "together",
                                    "impulse": 50.0}]), progress=False)
    assert not check.passed
    assert check.worst.check == "between"
    assert "conveyance to conveyance" in check.verdict
    b = check.between[0]
    assert check.worst.margin == b.margin and check.worst.depth == 200.0
    assert check.worst.time == b.time_of_least


def test_both_directions_swaps_the_roles():
    """Unequal conveyances: the reverse run puts the heavy one where the light one was."""
    case = _pair(partner={"m1": 3000.0, "height": 4.0}, shaft=SHAFT,
                 solver={"integrator": "newmark", "dt": 0.02, "modes": 6})
    check = clearance(case, progress=False)
    forward, backward = check.results
    np.testing.assert_allclose(forward.partner.kin.l, case.partner.travel_sum - forward.kin.l)
    T = case.motion.duration
    np.testing.assert_allclose(backward.kin.l, case.motion(T - backward.time).length,
                               atol=1e-9)
    # the heavy partner hoists while conveyance 1 lowers, and lowers in the reverse run
    assert forward.partner.kin.v[forward.time.size // 2] < 0 < backward.partner.kin.v[
        backward.time.size // 2]
    assert check.directions == ("lowering", "hoisting")
    assert len(check.between) == 2


def test_the_partner_defaults_and_its_own_guides():
    case = _pair(partner={"kind": "counterweight", "m1": 1500.0,
                          "guides": {"count": 2, "T0": 2.0e4}})
    p = case.partner
    assert p.kind == "counterweight" and p.hoist.m1 == 1500.0
    assert p.hoist.T0s == (2.0e4, 2.0e4) and p.hoist.rho2s == (1.0, 1.0)
    assert p.hoist.rho1 == 2.0 and p.travel_sum == 400.0 and p.height == 4.0
    first, second = split(case)
    assert second.hoist is p.hoist and second.excitation.absent
    assert all(load.axis == "x" and load.times for load in first.loads[2:])


def test_a_load_on_one_conveyance():
    case = _pair(loads=[{"kind": "air", "coefficient": 0.05, "area": 3.0,
                         "air_velocity": -6.0, "axis": "x", "on": 1},
                        {"kind": "coriolis", "latitude": 30.0, "east": "y",
                         "on": "partner"}])
    first, second = split(case)
    assert [x.kind for x in first.loads] == ["air"]
    assert [x.kind for x in second.loads] == ["coriolis"]


@pytest.mark.parametrize("changes, key", [
    ({"partner": {"m1": 2.0e5}}, "`partner.m1` = 200000 kg is heavier than its hoisting rope"),
    ({"partner": {"travel_sum": 300.0}}, "`partner.travel_sum` = 300 m leaves the partner"),
    ({"partner": {"travel_sum": 900.0}}, "`partner.travel_sum` = 900 m leaves the partner"),
    ({"partner": None}, "`loads[2].kind` = \"passing\""),
    ({"partner": None, "loads": [], "shaft": {"clearance_x": 0.2,
                                              "clearance_between": 0.3}},
     "`shaft.clearance_between` = 0.3 m is the gap between two conveyances"),
    ({"solver": {"dt": 0.5}}, "`solver.dt` = 0.5 s cannot resolve the pass of `loads[2]`"),
    ({"partner": None, "loads": [{"kind": "coriolis", "latitude": 0.0, "east": "y",
                                  "on": "partner"}]}, "`loads[0].on` = \"partner\""),
    ({"loads": [{"kind": "coriolis", "latitude": 0.0, "east": "y", "on": 2}]},
     "`loads[0].on` = 2 must be 1"),
    ({"loads": [{"kind": "passing", "impulse": 5.0}]}, "`loads[0].direction` is missing"),
    ({"loads": [{"kind": "passing", "direction": "apart", "impulse": 5.0,
                 "coefficient": 0.1}]}, "`loads[0].impulse` and `loads[0].coefficient`"),
    ({"loads": [{"kind": "passing", "direction": "sideways", "impulse": 5.0}]},
     "`loads[0].direction` = 'sideways'"),
    ({"loads": [{"kind": "passing", "direction": "apart"}]}, "`loads[0].coefficient` is "
                                                             "missing"),
    ({"loads": [{"kind": "passing", "direction": "apart", "impulse": -5.0}]},
     "`loads[0].impulse` = -5 N s must be positive"),
    ({"partner": {"height": 500.0}}, "`partner.height` = 500 m is outside 0.01 to 100 m"),
    ({"partner": {"guides": {"count": 2, "T0": -1.0}}}, "`partner.guides.T0` = -1 N"),
    ({"partner": {"guides": {"preload": 1.0}}}, "unknown key `partner.guides.preload`"),
    ({"partner": {"mass": 1.0}}, "unknown key `partner.mass`"),
    ({"partner": {"kind": "skip"}}, "`partner.kind` = 'skip'"),
    ({"motion": {"l_start": 100.0, "l_end": 190.0}, "partner": {"travel_sum": 400.0}},
     "`loads[2]`, the passing pulse, never acts"),
])
def test_bad_pairs_name_the_key(changes, key):
    with pytest.raises(CaseFileError) as err:
        c = _pair(**changes)
        hoistsim.simulate(c, progress=False)
    assert key in str(err.value)


def test_a_failing_conveyance_cancels_the_other():
    started, cancelled = threading.Event(), threading.Event()

    def second():
        from hoistsim.analysis import simulation

        started.set()
        for _ in range(400):  # a run that would go on for 20 s, checking its cancel flag
            if simulation._CANCEL.get().is_set():
                cancelled.set()
                raise Cancelled("stopped")
            threading.Event().wait(0.05)
        return "finished"

    def first():
        started.wait(5)
        raise ValueError("the first run failed")

    with pytest.raises(ValueError, match="the first run failed"):
        concurrently(first, second)
    assert cancelled.wait(2)
    # a failure of the second is raised as it was
    with pytest.raises(KeyError):
        concurrently(lambda: 1, lambda: {}["missing"])
    assert concurrently(lambda: 1, lambda: 2) == (1, 2)


@pytest.mark.slow
def test_design_finds_the_largest_passing_impulse(tmp_path):
    """The gap binds (wide walls): it closes in proportion to the impulse, so the largest
    impulse is the linear prediction from one run, to the search's tolerance."""
    import re

    data = copy.deepcopy(PAIR)
    data["motion"].update(l_start=150.0, l_end=250.0)  # 100 m of travel, the pass at 200 m
    data["loads"] = [{"kind": "passing", "direction": "together", "impulse": 50.0}]
    data["shaft"] = dict(SHAFT, clearance_x=1.0, clearance_y=1.0, both_directions=False)
    data["solver"] = {"integrator": "newmark", "dt": 0.02, "modes": 6}
    case = tmp_path / "pair.toml"
    case.write_text(_toml(data))
    out = tmp_path / "d.csv"
    r = CliRunner().invoke(main, ["design", str(case), "--find", "loads[0].impulse",
                                  "--largest", "--keep", "min_clearance_margin >= 0",
                                  "--range", "1:2000", "--tol", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    first = clearance(hoistsim.case_from_dict(data), progress=False)
    assert first.worst.check == "between"
    predicted = 50.0 * (0.2 / 1.5) / first.between[0].approach
    shown = float(re.search(r"greatest loads\[0\]\.impulse = ([0-9.]+) N s", r.output)[1])
    assert shown == pytest.approx(predicted, abs=1.0)
    assert shown <= predicted * (1 + 1e-9)
    rows = out.read_text().splitlines()
    assert "conveyance to conveyance" in rows[-1]


@pytest.mark.parametrize("table, key, value, words", [
    ("partner", "m1", 1e300, "`partner.m1` = 1e+300 kg is outside 1e-06 to 1e+07 kg"),
    ("partner", "m1", 1e6, "`partner.m1` = 1e+06 kg is heavier than its hoisting rope"),
    ("partner", "travel_sum", 1e308, "`partner.travel_sum` = 1e+308 m is outside"),
    ("partner", "travel_sum", 1e4, "`partner.travel_sum` = 10000 m leaves the partner"),
    ("partner", "excited", "yes", "`partner.excited` = 'yes' must be true or false"),
    ("partner", "guides", 3, "`partner.guides` must be a table"),
    ("shaft", "between_axis", "z", "`shaft.between_axis` = 'z'"),
    ("shaft", "clearance_between", 1e9, "wider than any shaft"),
    ("loads", "impulse", 1e12, "beyond any passing pulse"),
    ("loads", "duration", 1e9, "`loads[2].duration` = 1e+09 s is outside 0.001 to 100000"),
    ("loads", "duration", 1e4, "longer than the whole motion"),
    ("loads", "duration", 1e-9, "`loads[2].duration` = 1e-09 s is outside 0.001 to"),
    ("loads", "duration", 0.1, "`solver.dt` = 0.02 s cannot resolve the pass of `loads[2]`"),
    ("loads", "on", 1, "`loads[2].on` is not used by kind = \"passing\""),
])
def test_the_command_line_refuses_bad_pairs_with_status_2(tmp_path, table, key, value, words):
    data = copy.deepcopy(PAIR)
    data["shaft"] = dict(SHAFT)
    body = data["loads"][2] if table == "loads" else data[table]
    body[key] = value
    text = _toml(data)
    case = tmp_path / "bad.toml"
    case.write_text(text)
    r = CliRunner().invoke(main, ["clearance", str(case), "--out", str(tmp_path / "c.csv")])
    assert r.exit_code == 2, r.output
    assert words in r.output and "Traceback" not in r.output
    assert not (tmp_path / "c.csv").exists()


def test_the_pair_examples_are_what_their_comments_say():
    from pathlib import Path

    examples = Path(__file__).resolve().parents[1] / "examples"
    for path in sorted(examples.glob("*.toml")):  # every shipped case file reads
        hoistsim.load_case(path)
    skips = hoistsim.load_case(examples / "two_skips.toml")
    (ps,) = passes(skips)
    assert (ps.depth, ps.velocity) == (1000.0, 15.0)
    first, second = split(skips)
    pulse = first.loads[2]
    assert pulse.duration == pytest.approx(1.0) and pulse.peak < 0  # apart: away from +x
    assert 2 * abs(pulse.peak) * pulse.duration / np.pi == pytest.approx(1000.0)
    cage = hoistsim.load_case(examples / "cage_counterweight.toml")
    assert cage.partner.kind == "counterweight" and cage.partner.hoist.guide_count == 2
    assert [p.depth for p in passes(cage)] == [500.0]
    first, second = split(cage)
    assert [x.kind for x in first.loads] == ["pulse", "air"]
    assert [x.kind for x in second.loads] == ["pulse"]


def test_the_pressure_model_and_the_overlap_duration():
    """(3.2) and (3.4): a pass at relative speed 2v lasts (h1 + h2)/(2v) and peaks at
    C ½ρ (2v)² A; a partner of another height changes the duration, not the peak."""
    loads = [{"kind": "passing", "direction": "together", "coefficient": 0.1, "area": 8.0,
              "air_density": 1.1}]
    for h2 in (4.0, 10.0):
        first, second = split(_pair(loads=loads, partner={"height": h2}))
        (p1,), (p2,) = first.loads, second.loads
        assert p1.duration == pytest.approx((4.0 + h2) / 10.0, rel=1e-12)
        assert p1.peak == pytest.approx(0.1 * 0.5 * 1.1 * 10.0**2 * 8.0, rel=1e-12)
        assert p2.peak == -p1.peak and p2.times == p1.times
