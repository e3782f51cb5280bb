"""Lateral loads (issue #13): the closed forms of docs/loads.md, in both solvers, on both axes,
with their work in the energy balance."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

import hoistsim as hs
from hoistsim.app.casefile import case_from_dict
from hoistsim.errors import CaseFileError, ParameterError
from hoistsim.model.loads import OMEGA_EARTH, AirLoad, Coriolis, Pulse, Ramp, passages
from hoistsim.model.spectrum import modified_frequencies

PAPER = dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4)
DEEP = dict(rho1=8.5, rho2=4.0, m1=12000.0, L=1200.0, T0=2.0e5, guide_stiffness="exact")


def quasi_static(h: hs.Hoist, l: float, F: float, f: float) -> float:
    """docs/loads.md (5.5): Y = (F + f l_eff)/(k_g + k_r) of a frozen hoist (a = 0)."""
    k_g = 1.0 / h.pin_compliance(np.array([l]))[0]
    lam = np.log1p(h.rho1 * l / h.m1)
    k_r = h.rho1 * h.g / lam  # = 1/∫dx/T1
    l_eff = l / lam - h.m1 / h.rho1
    return (F + f * l_eff) / (k_g + k_r)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["modal", "direct"])
@pytest.mark.parametrize("system", ["paper", "deep"])
@pytest.mark.parametrize("fraction", [0.13, 0.5, 0.985])
def test_quasi_static_force_and_rope_load(method, system, fraction):
    """A frozen hoist under slowly ramped constant loads: F = 100 N on the conveyance along x
    and f = 1 N/m on the rope along y (the two axes in one run) against (5.3) and (5.5)."""
    h = hs.Hoist(**(PAPER if system == "paper" else DEEP))
    l = fraction * h.L
    w1 = float(modified_frequencies(h, np.array([l]), 1)[0, 0])
    ramp = 60.0 / w1  # residual ≈ 8π²/(ω₁T_r)³ = 3.7e-4 of the static share (§5.5)
    loads = (Ramp(force_value=100.0, ramp=ramp, axis="x"),
             Ramp(rope_value=1.0, ramp=ramp, axis="y"))
    case = hs.Case(hoist=h, motion=hs.stationary(l, ramp), loads=loads,
                   solver=hs.SolverSettings(dt=0.1, modes=40))
    r = hs.simulate(case, method=method, progress=False)
    err_F = r.mass_displacement[-1] / quasi_static(h, l, 100.0, 0.0) - 1.0
    err_f = r.mass_displacement_y[-1] / quasi_static(h, l, 0.0, 1.0) - 1.0
    print(f"{system} {method} l = {l:.1f} m: F {err_F:.2e}, f {err_f:.2e}, "
          f"energy {r.accuracy.energy_balance:.1e}")
    assert abs(err_F) < 1e-3 and abs(err_f) < 1e-3
    assert r.accuracy.energy_balance < 10 * r.case.solver.rtol


def _moving(loads, *, excitation=None, method="modal", **solver):
    case = case_from_dict({
        "system": PAPER,
        "motion": dict(profile="trapezoidal", l_start=5.0, l_end=390.0, v_max=6.0, a_max=0.75),
        "excitation": excitation or {"kind": "none"},
        "solver": dict(modes=20, dt=0.01, method=method, **solver),
        "loads": loads,
    })
    return hs.simulate(case, progress=False)


@pytest.fixture(scope="module")
def coriolis_run():
    return _moving([dict(kind="coriolis", latitude=-26.2, east="y")])


def test_coriolis_force_history(coriolis_run):
    r = coriolis_run
    a_c = 2.0 * OMEGA_EARTH * np.cos(np.radians(-26.2)) * r.kin.v
    np.testing.assert_allclose(r.load_force[:, 1], 530.0 * a_c, rtol=1e-12, atol=0.0)
    np.testing.assert_array_equal(r.load_force[:, 0], 0.0)
    kin_y = r.axis_y[0]
    np.testing.assert_allclose(kin_y.F, 530.0 * a_c, rtol=1e-12, atol=0.0)  # m1, not m1 + me
    np.testing.assert_allclose(kin_y.f, 1.8 * a_c, rtol=1e-12, atol=0.0)
    # east (+y) while lowering; nothing on x
    assert np.all(r.load_force[r.kin.v > 0, 1] > 0)
    assert np.max(np.abs(r.mass_displacement)) == 0.0
    assert r.mass_displacement_y[np.argmax(r.kin.v)] > 0


def test_coriolis_energy_balance(coriolis_run):
    r = coriolis_run
    assert r.accuracy.energy_balance is not None
    assert r.accuracy.energy_balance < 10 * r.case.solver.rtol, r.accuracy
    assert r.accuracy.reliable, r.warnings
    assert np.max(np.abs(r.energy.load_term)) > 0


@pytest.mark.parametrize("method", ["modal", "direct"])
def test_pulse_energy_balance_and_timing(method):
    r = _moving([dict(kind="pulse", peak=400.0, duration=0.6, depth=200.0, axis="x")],
                method=method)
    (tp,) = passages(r.case.motion, 200.0, 0.6)
    assert float(r.case.motion(np.array([tp])).length[0]) == pytest.approx(200.0, abs=1e-9)
    k = np.argmax(r.load_force[:, 0])
    assert abs(r.time[k] - tp) <= 0.01 and r.load_force[k, 0] == pytest.approx(400.0, rel=1e-3)
    ds = r.to_xarray()
    assert ds["load_force"].dims == ("time", "axis") and ds["load_force"].attrs["units"] == "N"
    assert "energy_rate_loads" in ds and "mass_displacement_y" not in ds
    print(f"{method}: energy balance {r.accuracy.energy_balance:.1e}")
    assert r.accuracy.energy_balance < 10 * r.case.solver.rtol, r.accuracy


@pytest.mark.slow
@pytest.mark.parametrize("method", ["modal", "direct"])
def test_linearity_and_the_two_axes(method):
    """Doubling every load doubles the sway; the same loads on y give on y what they give
    on x (no excitation)."""
    def run(peak, coefficient, axis):
        return _moving([dict(kind="pulse", peak=peak, duration=0.6, depth=150.0, axis=axis),
                        dict(kind="air", coefficient=coefficient, area=6.0, air_velocity=-8.0,
                             axis=axis)], method=method, t_end=40.0)

    one, two, on_y = run(400.0, 0.05, "x"), run(800.0, 0.1, "x"), run(400.0, 0.05, "y")
    Y = one.mass_displacement
    scale = np.max(np.abs(Y))
    assert scale > 1e-4
    assert np.max(np.abs(two.mass_displacement - 2.0 * Y)) < 1e-9 * scale
    assert np.max(np.abs(on_y.mass_displacement_y - Y)) < 1e-12 * scale
    assert np.max(np.abs(on_y.mass_displacement)) == 0.0
    np.testing.assert_array_equal(on_y.load_force[:, ::-1], one.load_force)


def _frozen_modes(h: hs.Hoist, l: float, n_el: int = 3000):
    """Frequencies and modal masses at the conveyance (m_i = 1/V_N², docs/loads.md §9) of a
    frozen hoist, by linear finite elements in x (numpy only, independent of hoistsim)."""
    from scipy.linalg import eigh

    x = np.linspace(0.0, l, n_el + 1)
    dx = np.diff(x)
    T = h.g * (h.m1 + h.rho1 * (l - 0.5 * (x[1:] + x[:-1])))
    n = n_el + 1
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_el):
        i = slice(e, e + 2)
        K[i, i] += T[e] / dx[e] * np.array([[1, -1], [-1, 1]])
        M[i, i] += h.rho1 * dx[e] / 6.0 * np.array([[2, 1], [1, 2]])
    K[-1, -1] += 1.0 / h.pin_compliance(np.array([l]))[0]
    M[-1, -1] += h.end_mass
    w2, V = eigh(K[1:, 1:], M[1:, 1:])
    keep = np.abs(V[-1]) > 1e-12  # modes that do not move the conveyance carry no load
    return np.sqrt(w2[keep]), 1.0 / V[-1, keep] ** 2


@pytest.mark.slow
@pytest.mark.parametrize("method", ["modal", "direct"])
def test_short_pulse_on_a_frozen_hoist_against_the_modal_sum(method):
    """A half-sine of d = T_c/50 on the conveyance of the paper's hoist frozen at 50 m,
    against (9.2): Y = Σ I D(ω_i d)/(m_i ω_i) sin(ω_i (t − t_c)) after the pulse."""
    h = hs.Hoist(**PAPER)
    l, t_c = 50.0, 1.0
    omega, m = _frozen_modes(h, l)
    w_c = omega[np.argmax(1.0 / m)]
    d = 2 * np.pi / w_c / 50.0
    dt = d / 40.0
    case = hs.Case(hoist=h, motion=hs.stationary(l, 8.0),
                   loads=(Pulse(peak=400.0, duration=d, times=(t_c,), axis="x"),),
                   solver=hs.SolverSettings(dt=dt, modes=20))
    r = hs.simulate(case, method=method, progress=False)
    after = r.time > t_c + d
    tau = r.time[after] - t_c
    impulse = 2.0 * 400.0 * d / np.pi
    D = np.cos(omega * d / 2) / (1.0 - (omega * d / np.pi) ** 2)
    ref = (impulse * D / (m * omega) * np.sin(omega * tau[:, None])).sum(axis=1)
    err = np.max(np.abs(r.mass_displacement[after] - ref)) / np.max(np.abs(ref))
    print(f"{method}: pulse vs modal sum {err:.1e}, energy {r.accuracy.energy_balance:.1e}")
    assert err < 2e-3
    assert r.accuracy.energy_balance < 10 * r.case.solver.rtol


def test_case_file_loads_and_their_messages(tmp_path):
    (tmp_path / "force.csv").write_text("t,F\n0,0\n1,10\n2,20\n3,10\n4,0\n")
    data = {"system": PAPER,
            "motion": dict(profile="trapezoidal", l_start=5.0, l_end=390.0, v_max=6.0,
                           a_max=0.75),
            "loads": [dict(kind="coriolis", latitude=-26.2, east="y"),
                      dict(kind="air", coefficient=0.05, area=6.0, air_velocity=-8.0,
                           rho_air=1.2, axis="x"),
                      dict(kind="pulse", peak=400.0, duration=0.6, depth=300.0, axis="x"),
                      dict(kind="table", file="force.csv", axis="y")]}
    case = case_from_dict(data, base=tmp_path)
    assert [type(x).__name__ for x in case.loads] == ["Coriolis", "AirLoad", "Pulse",
                                                      "TableLoad"]
    assert "[[loads]]" in case.source_text()
    bad = [({"kind": "pulse", "peak": 1.0, "duration": 0.5, "axis": "x"}, "loads[0].depth"),
           ({"kind": "air", "coefficient": 1.0, "area": 1.0, "air_velocity": 0.0,
             "axis": "z"}, "loads[0].axis"),
           ({"kind": "pulse", "peak": "big", "duration": 0.5, "depth": 1.0, "axis": "x"},
            "loads[0].peak"),
           ({"kind": "pulse", "peak": 1.0, "duration": -0.5, "depth": 1.0, "axis": "x"},
            "loads[0].duration"),
           ({"kind": "coriolis", "latitude": 10.0, "east": "y", "axis": "x"}, "loads[0].axis"),
           ({"kind": "wind"}, "loads[0].kind"), ({"latitude": 1.0}, "loads[0].kind")]
    for body, name in bad:
        with pytest.raises(CaseFileError, match=re.escape(f"`{name}`")):
            case_from_dict({**data, "loads": [body]}, base=tmp_path)
    with pytest.raises(CaseFileError, match="array of tables"):
        case_from_dict({**data, "loads": {"kind": "coriolis"}}, base=tmp_path)


@pytest.mark.slow
def test_no_loads_keeps_the_numbers():
    """Zero loads add nothing: the same floats as a run without them."""
    base = _moving([], excitation=dict(kind="sine", amplitude=0.02, frequency=np.pi),
                   t_end=10.0)
    zero = _moving([dict(kind="air", coefficient=0.0, area=6.0, air_velocity=0.0, axis="x")],
                   excitation=dict(kind="sine", amplitude=0.02, frequency=np.pi), t_end=10.0)
    np.testing.assert_array_equal(base.mass_displacement, zero.mass_displacement)
    np.testing.assert_array_equal(base.energy.energy_rate, zero.energy.energy_rate)


def test_load_validation():
    with pytest.raises(ParameterError, match="latitude"):
        Coriolis(latitude=95.0, east="x")
    with pytest.raises(ParameterError, match="area"):
        AirLoad(coefficient=0.1, area=0.0, air_velocity=1.0)
    with pytest.raises(ParameterError, match="dt"):
        case = hs.Case(hoist=hs.Hoist(**PAPER), motion=hs.stationary(50.0, 2.0),
                       loads=(Pulse(peak=1.0, duration=0.05, times=(1.0,)),))
        hs.simulate(case, progress=False)
    printed = hs.Case(hoist=hs.Hoist(**PAPER), motion=hs.stationary(50.0, 2.0),
                      loads=(Ramp(force_value=1.0),),
                      solver=hs.SolverSettings(formulation="paper"))
    with pytest.raises(ParameterError, match="consistent formulation"):
        hs.simulate(printed, progress=False)
    assert replace(printed, loads=()).loads == ()



@pytest.mark.slow
def test_deep_shaft_coriolis_sway_follows_the_closed_form():
    """examples/deep_shaft.toml under its Coriolis load alone (2000 m, 30 t at 15 m/s,
    26.2° S, four 200 kN guide ropes, exact law), lowering: the force is 2 m1 Ω v cos φ to
    round-off, and the sway on axis y follows the quasi-static (5.6) of docs/loads.md,
    ``a_c ρ1 l / (k_g Λ_l + ρ1 (g − a))``, within the few per cent that the inertia along the
    path and the start-up ring-down add (measured 1.044, 1.024, 0.996, 0.996 at 500, 1000,
    1217, 1500 m); the largest sway 29.9 mm against the closed form's 29.1 mm at 1217 m."""
    case = hs.load_case("examples/deep_shaft.toml")
    case = case.replace(loads=(case.loads[0],), shaft=None)
    r = hs.simulate(case, progress=False)
    h, k = case.hoist, r.kin
    phi = np.deg2rad(-26.2)
    ac = 2.0 * OMEGA_EARTH * k.v * np.cos(phi)
    np.testing.assert_allclose(r.load_force[:, 1], h.m1 * ac, rtol=1e-12, atol=1e-12)
    k_g = 1.0 / h.guide_compliance(k.l)
    closed = ac * h.rho1 * k.l / (k_g * np.log1p(h.rho1 * k.l / h.m1) + h.rho1 * (h.g - k.a))
    Y = r.mass_displacement_y
    for depth, tol in ((500.0, 0.06), (1000.0, 0.04), (1217.0, 0.02), (1500.0, 0.02)):
        i = np.argmin(np.abs(k.l - depth))
        assert Y[i] / closed[i] == pytest.approx(1.0, abs=tol), depth
    assert np.abs(Y).max() == pytest.approx(closed.max(), rel=0.05)
    assert k.l[np.argmax(closed)] == pytest.approx(1217.0, abs=2.0)  # below mid-shaft, §6


@pytest.mark.parametrize("hoisting", [False, True], ids=["lowering", "hoisting"])
def test_a_passage_exactly_on_the_search_grid_is_found(hoisting):
    """l = 105 m is reached exactly on a grid point of the crossing search (100 -> 110 m at
    2 m/s, step 5e-4 s): found in both directions, at the time a fine bisection gives
    (before, a lowering conveyance missed it and the pulse was silently dropped)."""
    motion = (hs.trapezoidal(110.0, 100.0, 2.0, 0.75) if hoisting
              else hs.trapezoidal(100.0, 110.0, 2.0, 0.75))
    (tp,) = passages(motion, 105.0, 0.01)
    t = np.linspace(0.0, motion.duration, 200001)
    l = motion(t).length
    want = t[np.argmin(np.abs(l - 105.0))]
    assert abs(tp - want) < 1e-4
    assert passages(motion, 105.0 + 1e-9, 0.01)[0] == pytest.approx(tp, abs=1e-6)


def test_a_motion_resting_at_the_depth_then_going_on_is_one_passage():
    from hoistsim.model.loads import passages as find

    class Rest:  # 100 -> 105 m, 2 s at 105 m, on to 110 m (l exactly 105 on grid points)
        duration = 6.0

        def __call__(self, t):
            t = np.asarray(t, dtype=float)
            l = np.where(t < 2.0, 100.0 + 2.5 * t, np.where(t < 4.0, 105.0,
                                                            105.0 + 2.5 * (t - 4.0)))
            return type("S", (), {"length": l})()

    assert find(Rest(), 105.0, 0.5) == pytest.approx((3.0,))
    touch = Rest()
    touch.duration = 4.0  # stops at 105 m: touches, does not cross
    assert find(touch, 105.0, 0.5) == ()


def _loaded(*loads, motion=None):
    return case_from_dict({
        "system": PAPER,
        "motion": motion or dict(profile="trapezoidal", l_start=100.0, l_end=110.0,
                                 v_max=2.0, a_max=0.75),
        "excitation": {"kind": "none"}, "solver": {"modes": 6}, "loads": list(loads)})


@pytest.mark.parametrize("load, match", [
    (dict(kind="pulse", peak=1e8, duration=0.5, depth=105.0, axis="x"),
     r"`loads\[0\]\.peak` = 1e\+08 \(pulse load on axis x\) would sway the conveyance by "
     r"about 1\.\de\+05 m"),
    (dict(kind="air", coefficient=100.0, area=1e4, air_velocity=8.0, axis="y"),
     r"`loads\[0\]\.coefficient` = 100 \(air load on axis y\) would sway"),
])
def test_a_load_beyond_any_shaft_is_refused(load, match):
    """Its quasi-static sway beyond L is no small sway (a 1e15 N pulse gave 3.5e11 m,
    exit 0): refused before the run, naming the load and its size."""
    with pytest.raises(ParameterError, match=match):
        hs.simulate(_loaded(load), progress=False)
    small = dict(load, **({"peak": 2e4} if load["kind"] == "pulse" else {"coefficient": 0.05}))
    assert np.isfinite(hs.simulate(_loaded(small), progress=False).mass_displacement).all()


@pytest.mark.parametrize("motion", [
    dict(profile="trapezoidal", l_start=100.0, l_end=110.0, v_max=2.0, a_max=0.75),
    dict(profile="stationary", l_start=300.0, duration=5.0)], ids=["travel", "stationary"])
def test_a_pulse_at_a_depth_never_passed_is_refused(motion):
    with pytest.raises(ParameterError, match=r"`loads\[0\]\.depth` = 300 m is never passed"):
        hs.simulate(_loaded(dict(kind="pulse", peak=1e3, duration=0.5, depth=300.0,
                                 axis="x"), motion=motion), progress=False)


def test_a_force_table_before_the_motion_is_refused_and_its_rows_are_step_ends(tmp_path):
    from hoistsim.model.loads import TableLoad

    early = TableLoad(t=np.linspace(-5.0, -1.0, 5), F=np.full(5, 100.0))
    with pytest.raises(ParameterError, match=r"ends at t = -1 s, before the motion starts"):
        early.prepare(hs.Hoist(**PAPER), hs.trapezoidal(100.0, 110.0, 2.0, 0.75))
    ramp = TableLoad(t=np.array([0.0, 1.0, 2.5, 4.0, 6.0]),
                     F=np.array([0.0, 200.0, 200.0, -100.0, 0.0]))
    case = _loaded(motion=dict(profile="trapezoidal", l_start=100.0, l_end=110.0, v_max=2.0,
                               a_max=0.75)).replace(loads=(ramp,))
    r = hs.simulate(case, progress=False, method="modal")
    steps = r.trajectory.steps
    for corner in (1.0, 2.5, 4.0, 6.0):
        assert np.min(np.abs(steps - corner)) < 1e-9, corner


def test_a_table_motion_resting_at_the_depth_is_one_passage():
    """A spline through rows of exactly 105 m rings about it (here 5e-7 m; 1e-14 m in the
    review's table): that is a rest at the depth, one passage (27 were found, and a 1500 N
    pulse acted as 11 694 N)."""
    from hoistsim.model.motion import TableProfile

    t = np.linspace(0.0, 12.0, 241)  # 100 -> 105 m, 4 s at 105 m, -> 110 m (smooth ramps)
    ramp = lambda s: 0.5 - 0.5 * np.cos(np.pi * np.clip(s, 0.0, 1.0))  # noqa: E731
    motion = TableProfile(t, 100.0 + 5.0 * ramp(t / 4.0) + 5.0 * ramp((t - 8.0) / 4.0),
                          smoothing=0.0)
    gap = motion(np.linspace(4.2, 7.8, 2001)).length - 105.0
    assert 0.0 < np.max(np.abs(gap)) < 1e-5  # the spline rings about the depth
    assert passages(motion, 105.0, 0.6) == pytest.approx((6.0,), abs=0.1)
    assert passages(motion, 103.0, 0.6) == pytest.approx(
        (float(4.0 / np.pi * np.arccos(1.0 - 2.0 * 3.0 / 5.0)),), abs=1e-3)


def test_the_refusal_names_the_load_by_its_place_in_the_case_file():
    loads = [dict(kind="coriolis", latitude=-26.2, east="y"),
             dict(kind="air", coefficient=0.05, area=6.0, air_velocity=-8.0, axis="x"),
             dict(kind="pulse", peak=1e8, duration=0.6, depth=105.0, axis="x")]
    with pytest.raises(ParameterError, match=r"^`loads\[2\]\.peak` = 1e\+08 \(pulse load"):
        hs.simulate(_loaded(*loads), progress=False)


def test_a_force_table_after_the_run_is_refused():
    from hoistsim.model.loads import TableLoad

    late = TableLoad(t=np.linspace(50.0, 60.0, 5), F=np.full(5, 100.0))
    with pytest.raises(ParameterError, match=r"`loads\[0\]\.file`: the force table starts at "
                                             r"t = 50 s, when the run has ended"):
        hs.simulate(_loaded().replace(loads=(late,)), progress=False)
