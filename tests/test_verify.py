"""``hoistsim verify`` and ``hoistsim.verify()``: the rows pass, can fail, and fail when what
they check is broken; the command's exit statuses and its ``--out`` table."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis import verify as V
from hoistsim.analysis.verify_rows import Check
from hoistsim.app.cli import main
from hoistsim.app.cli_verify import CSV_HEADER
from hoistsim.model.hoist import Hoist
from hoistsim.model.motion import MotionState  # noqa: F401  (the type a load is given)

COLUMNS = CSV_HEADER.split(",")


@pytest.fixture(scope="module")
def quick():
    return hs.verify(quick=True)


def _could_fail(table) -> None:
    """Every tolerance within 100 times the error it measures (TINY where the error is at
    round-off: 1e-14, 45 ε), so that each row could fail."""
    err = np.maximum(table["error"].values, V.TINY)
    wide = table["case"].values[table["tolerance"].values > 100.0 * err]
    assert not wide.size, f"tolerances over 100 x their error: {list(wide)}"


def test_quick_table_passes_and_every_row_could_fail(quick):
    assert quick.sizes["check"] >= 15
    assert bool(quick["passed"].all()) and quick.attrs["all_passed"] == 1
    assert quick.attrs["quick"] == 1 and quick.attrs["hoistsim_version"] == hs.__version__
    assert list(quick.data_vars) == [*COLUMNS]
    cases = quick["case"].values.tolist()
    assert len(set(cases)) == len(cases)
    for family in ("frequencies.", "static.", "energy.", "paper.", "manufactured."):
        assert any(c.startswith(family) for c in cases), family
    _could_fail(quick)


def test_observed_orders_are_near_the_expected_ones(quick):
    """The orders of convergence are measured, not assumed: Newmark's 2 in Δt, 3 in modes."""
    t = quick.set_index(check="case")
    for case, p in (("manufactured.dt.direct", 2.0), ("manufactured.dt.modal.amm", 2.0),
                    ("manufactured.modes.modal", 3.0), ("static.force.modal", 3.0),
                    ("static.rope.modal", 3.0)):
        assert abs(float(t["computed"].sel(check=case)) - p) < 0.25, case


@pytest.mark.slow
def test_full_table_passes_and_every_row_could_fail():
    table = hs.verify()
    assert bool(table["passed"].all()), table["case"].values[~table["passed"].values]
    assert table.attrs["quick"] == 0
    _could_fail(table)


# ---------------------------------------------------------------------------- exact sides
def test_static_sway_closed_forms_agree_and_tend_to_the_pendulum():
    """(5.4) at x = l is (5.5); without rope mass F alone gives the pendulum on the guides."""
    p = V._raw()
    for l in (50.0, 200.0, 390.0):
        Y = V.static_sway(p, l, 0.0, 1.0)
        assert float(V.static_sway(p, l, 0.0, 1.0, x=l)) == pytest.approx(Y, rel=1e-12)
        assert float(V.static_sway(p, l, 100.0, 0.0, x=0.0)) == 0.0
    light = dataclasses.replace(p, rho1=1e-9)
    l = 200.0
    pendulum = 100.0 / (float(light.kg(l)) + light.m1 * light.g / l)
    assert V.static_sway(light, l, 100.0, 0.0) == pytest.approx(pendulum, rel=1e-8)


def test_bessel_roots_of_a_light_pinned_rope_are_the_taut_string():
    """ρ1 l ≪ m1: ω_n = nπ/l sqrt(T̄/ρ1) with the mean tension (theory.md §3.4)."""
    p = V._raw(rho1=0.01)
    l = 100.0
    T_mean = (p.m1 + 0.5 * p.rho1 * l) * p.g
    want = np.arange(1, 4) * np.pi / l * np.sqrt(T_mean / p.rho1)
    np.testing.assert_allclose(V.bessel_roots(p, l, 3, pinned=True), want, rtol=1e-6)


def test_the_manufactured_field_solves_the_conveyance_equation():
    """Y = e + B l from finite differences: M Ÿ + T1(l) y_x(l) + k_g Y = F(t) (with y_x = B),
    and E(t) of the closed form against a quadrature of the field."""
    from hoistsim.model.profiles import s_curve

    p = V._raw()
    load = V.ManufacturedLoad(raw=p, amplitude=0.02, frequency=2.0, l0=50.0)
    motion = s_curve(*V.MMS_MOTION)
    h = 1e-3
    t = np.linspace(1.0, 18.0, 35)
    Y = [load.sway(motion(t + s * h)) for s in (-1, 0, 1)]
    Ydd = (Y[0] - 2 * Y[1] + Y[2]) / h**2
    st = motion(t)
    _, _, B, _ = load.terms(t)
    lhs = ((p.m1 + p.me) * Ydd + p.m1 * (p.g - st.acceleration) * B
           + p.kg(st.length) * Y[1])
    np.testing.assert_allclose(lhs, load.force(st), rtol=1e-5, atol=1e-5 * np.abs(lhs).max())
    # the energy: Gauss quadrature of ½∫[ρ1 V² + T1 y_x²] dx plus the conveyance's
    x, w = np.polynomial.legendre.leggauss(8)
    for k in (3, 20):
        l, v, a = st.length[k], st.velocity[k], st.acceleration[k]
        xs, ws = 0.5 * l * (x + 1), 0.5 * l * w
        e, _, Bk, B1 = (np.atleast_1d(q)[k] if np.ndim(q) else q for q in load.terms(t))
        ed = 0.02 * 2.0 * np.cos(2.0 * t[k])
        V_ = ed + B1 * xs + v * Bk
        T1 = (p.m1 + p.rho1 * (l - xs)) * (p.g - a)
        E = (0.5 * np.sum(ws * (p.rho1 * V_**2 + T1 * Bk**2))
             + 0.5 * (p.m1 + p.me) * (ed + B1 * l + v * Bk) ** 2
             + 0.5 * float(p.kg(l)) * (e + Bk * l) ** 2)
        assert load.energy(st)[k] == pytest.approx(E, rel=1e-12)


# ---------------------------------------------------------------------------- broken inputs
def _failed(rows) -> set[str]:
    return {r.case for r in rows if not r.passed}


def test_rows_fail_when_the_end_mass_is_wrong(monkeypatch):
    """5 kg too much at the conveyance (1 %): the cable-guided frequencies and the
    manufactured solution fail; the pinned ones, which do not see the end mass, pass."""
    monkeypatch.setattr(Hoist, "end_mass", property(lambda self: self.m1 + self.me + 5.0))
    failed = _failed(V.frequency_checks(True))
    assert failed == {"frequencies.exact", "frequencies.numerical", "frequencies.direct"}
    failed = _failed(V.manufactured_checks(True))
    assert failed == {"manufactured.dt.direct", "manufactured.dt.modal.amm",
                      "manufactured.modes.modal"}


def test_static_rows_fail_when_the_guide_stiffness_is_off(monkeypatch):
    """Guides 0.1 % too soft: the static sway under either load is off by ~1e-3·k_g/k."""
    plain = Hoist.guide_compliance
    monkeypatch.setattr(Hoist, "guide_compliance", lambda self, l: plain(self, l) * 1.001)
    failed = _failed(V.static_checks(True))
    assert {"static.force.direct", "static.rope.direct", "static.rope.mid_rope.direct"} <= failed


def test_dt_rows_fail_for_a_first_order_newmark(monkeypatch):
    """γ = 0.6 (β = (γ + ½)²/4, unconditionally stable but first order): the observed order
    in Δt falls to ~1."""
    from hoistsim.solvers.integrators import newmark

    monkeypatch.setattr(newmark, "_check", lambda beta, gamma: (0.3025, 0.6))
    rows = {r.case: r for r in V.manufactured_checks(True)}
    for case in ("manufactured.dt.direct", "manufactured.dt.modal.amm"):
        assert not rows[case].passed and rows[case].computed < 1.5, case


def test_energy_row_fails_when_the_load_power_is_off(monkeypatch):
    """The power of the loads counted 1 % too high in dE/dt: the balance does not close."""
    from hoistsim.analysis import accuracy

    plain = accuracy.energy_history

    def wrong(hoist, kin, terms, breaks=()):
        E = plain(hoist, kin, terms, breaks)
        return dataclasses.replace(E, energy_rate=E.energy_rate + 0.01 * E.load_term,
                                   load_term=1.01 * E.load_term)

    monkeypatch.setattr(accuracy, "energy_history", wrong)
    assert "energy.balance.modal" in _failed(V.energy_checks(True))


def test_paper_rows_fail_for_another_motion_or_rail_guides(monkeypatch):
    """a_max = 0.7 m/s² pays the point out later and lengthens the run; pinned guides make
    ω6 fall monotonically, so it crosses π rad/s once, not twice."""
    monkeypatch.setattr(V, "PAPER_MOTION", (5.0, 395.0, 6.0, 0.7))
    assert _failed(V.paper_checks(True)) == {"paper.paid_out", "paper.duration"}
    monkeypatch.undo()
    plain = Hoist.guide_compliance
    monkeypatch.setattr(Hoist, "guide_compliance", lambda self, l: plain(self, l) * 0.0)
    assert "paper.mode6_crossings" in _failed(V.paper_checks(True))


# ---------------------------------------------------------------------------- the command
def _one(passed: bool):
    return [lambda quick: [Check(case="toy.row", exact="1 + 1 = 2", quantity="a sum", unit="-",
                                 expected=2.0, computed=2.0 if passed else 2.5,
                                 error=0.0 if passed else 0.25, tolerance=1e-12)]]


@pytest.mark.parametrize("passed, status", [(True, 0), (False, 1)])
def test_exit_status_follows_the_verdict(monkeypatch, tmp_path, passed, status):
    monkeypatch.setattr(V, "SOURCES", _one(passed))
    out = tmp_path / "v.csv"
    r = CliRunner().invoke(main, ["verify", "--quick", "--out", str(out)])
    assert r.exit_code == status, r.output
    lines = r.stdout.strip().splitlines()
    assert lines[-1] == f"{int(passed)} of 1 checks passed"
    assert "toy.row" in lines[1] and ("PASS" if passed else "FAIL") in lines[1]
    text = out.read_text().splitlines()
    assert text[0] == CSV_HEADER and text[1].startswith("toy.row,1 + 1 = 2,a sum,-,2,")
    assert text[1].endswith(str(passed))


def test_out_refuses_an_existing_file_and_takes_netcdf(monkeypatch, tmp_path):
    monkeypatch.setattr(V, "SOURCES", _one(True))
    foreign = tmp_path / "v.csv"
    foreign.write_text("not ours\n")
    r = CliRunner().invoke(main, ["verify", "--out", str(foreign)])
    assert r.exit_code == 2 and "--overwrite" in r.output
    assert foreign.read_text() == "not ours\n"
    r = CliRunner().invoke(main, ["verify", "--out", str(foreign), "--overwrite"])
    assert r.exit_code == 0 and foreign.read_text().startswith(CSV_HEADER)
    r = CliRunner().invoke(main, ["verify", "--out", str(tmp_path / "v.txt")])
    assert r.exit_code == 2 and ".csv or .nc" in r.output
    nc = tmp_path / "v.nc"
    assert CliRunner().invoke(main, ["verify", "--out", str(nc)]).exit_code == 0
    with xr.open_dataset(nc) as ds:
        assert ds["case"].values.tolist() == ["toy.row"] and bool(ds["passed"][0])
        assert ds.attrs["all_passed"] == 1
