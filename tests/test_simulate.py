"""simulate(): the paper's case, hoisting from the anchors, outputs and the NetCDF contract."""

import re
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.summary import peak
from hoistsim.app.casefile import case_from_dict
from hoistsim.app.cli import main

from .conftest import PAPER_TOML


@pytest.fixture(scope="module")
def paper_result():
    return hs.simulate(hs.load_case(PAPER_TOML), progress=False)


def _hoisting_case(**solver):
    return case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=395.0, l_end=5.0, v_max=6.0, a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
        "solver": dict(modes=20, dt=0.01, **solver),
        "output": dict(above_mass=[0.0, 30.0], depths=[100.0]),
    })


def test_paper_case_runs_to_the_anchor(paper_result):
    r = paper_result
    assert r.time[-1] == pytest.approx(73.0) and r.kin.l[-1] == pytest.approx(395.0)
    assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.mass_displacement))
    # pinned at the guide anchors by 2ke capped at 5e14 N/m: |Y| ~ T1 y_x / 2ke ~ 1e-11 m
    assert abs(r.mass_displacement[-1]) < 5e-8  # measured 6.8e-9 (Newmark: 4.7e-11)
    # the answer, not a status flag: max|Y| against the direct solver's refined 47.624421 mm
    # (16 × 6 elements, Δt = 0.00125 s; docs/verification.md §2: error 1.19e-4)
    Y, _ = peak(r.time, r.mass_displacement)
    assert Y == pytest.approx(47.624421e-3, rel=5e-4)  # measured 1.186e-4


def _time_rope_is_paid_out(l0, l, v, a):
    """When a trapezoid from rest at l0 reaches length l in its constant-speed phase."""
    assert l - l0 > v**2 / (2 * a)
    return v / a + (l - l0 - v**2 / (2 * a)) / v


def test_rope_point_30m_above_is_paid_out_at_8_17s(paper_result):
    r = paper_result
    t30 = _time_rope_is_paid_out(5.0, 30.0, 6.0, 0.75)  # 8 + 1/6 s
    y30 = r.displacement_above_mass[:, 0]
    assert np.all(np.isnan(y30[r.time < t30])) and np.all(np.isfinite(y30[r.time >= t30]))
    # a point 30 m above the conveyance that has just left the head sheave moves with e(t)
    k = np.argmax(r.time >= t30)
    assert r.time[k] == pytest.approx(8.17)
    assert y30[k] == pytest.approx(r.kin.e[k], abs=5e-5)  # measured 8.8e-6 (e = 1.0e-2 m)


def test_each_order_resonates_where_its_frequency_crosses_pi(paper_result):
    """Passage through resonance: q_i builds up within one passage time of ω_i(t) = π.

    The passage time is τ = sqrt(2π/|dω_i/dt|) at the crossing; q_i reaches half of its
    final amplitude at |t − t_cross| < τ (measured: 0.15…0.40 τ for modes 2–6).
    """
    r = paper_result
    case = r.case
    for mode in range(2, 7):
        c = min((c for c in r.crossings if c.mode == mode), key=lambda c: c.time)
        h = hs.frequencies_along(case.hoist, case.motion, np.array([c.time]), mode,
                                 method="modified")
        tau = np.sqrt(2 * np.pi / abs(h.omega_dot[0, mode - 1]))
        envelope = np.maximum.accumulate(np.abs(r.q[:, mode - 1]))
        t_half = r.time[np.argmax(envelope >= 0.5 * envelope[-1])]
        assert abs(t_half - c.time) < tau, mode
    peaks = np.abs(r.q[:, :6]).max(axis=0)
    assert peaks.max() / peaks.min() < 10  # "the same order of magnitude"
    assert len([c for c in r.crossings if c.mode == 6]) == 2


@pytest.mark.slow
def test_hoisting_from_the_anchor():
    """Starts pinned at l = L (ke = ∞) and hoists to 5 m without overflow or NaN."""
    r = hs.simulate(_hoisting_case(), progress=False)
    assert r.kin.l[0] == 395.0 and np.all(np.isfinite(r.q))
    assert r.mass_displacement[0] == 0.0
    np.testing.assert_allclose(r.displacement_above_mass[:, 0], r.mass_displacement, atol=1e-12)
    depth = r.displacement_at_depth[:, 0]
    assert np.all(np.isfinite(depth[r.kin.l >= 100.0])) and np.all(np.isnan(depth[r.kin.l < 99.9]))


def test_time_step_convergence_is_second_order():
    """Richardson: halving Δt divides the change of Y(t) by four (Newmark, γ = 1/2)."""
    case = _hoisting_case(t_end=20.0, integrator="newmark")
    Y = [hs.simulate(case, dt=dt, modes=10, progress=False).mass_displacement[:: int(0.04 / dt)]
         for dt in (0.04, 0.02, 0.01)]
    ratio = np.abs(Y[0] - Y[1]).max() / np.abs(Y[1] - Y[2]).max()
    assert ratio == pytest.approx(4.0, rel=0.05)  # measured 3.946


@pytest.mark.slow
@pytest.mark.parametrize("method,atol", [
    ("modal", 1e-7),  # measured 1.04e-8: the projection on 20 modes
    ("direct", 1e-11),  # measured 1.1e-12: 16 graded elements of order 6 interpolate it
])
def test_initial_sine_shape_at_rest(method, atol):
    case = replace(_hoisting_case(), initial=hs.InitialState(kind="sine", amplitude=0.01),
                   excitation=hs.NoExcitation())
    case = replace(case, motion=hs.trapezoidal(5.0, 395.0, 6.0, 0.75))
    r = hs.simulate(case, progress=False, dt=0.05, method=method)
    xi = np.linspace(0, 1, 21)
    y0 = r.displacement(xi)[0]
    np.testing.assert_allclose(y0, 0.01 * np.sin(np.pi * xi), rtol=0, atol=atol)


def test_to_xarray_contract(paper_result):
    ds = paper_result.to_xarray()
    assert set(ds.dims) == {"time", "mode", "above_mass", "axis"}  # axis: load_force (#13)
    for name, dims in {"length": ("time",), "velocity": ("time",), "acceleration": ("time",),
                       "excitation": ("time",), "omega": ("time", "mode"),
                       "q": ("time", "mode"), "mass_displacement": ("time",),
                       "displacement_above_mass": ("time", "above_mass")}.items():
        assert ds[name].dims == dims
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
    assert ds["time"].attrs["units"] == "s" and ds["above_mass"].attrs["units"] == "m"
    assert list(ds["mode"].values) == list(range(1, 21))
    assert "rho1 = 1.8" in ds.attrs["case_file"] and ds.attrs["hoistsim_version"]
    assert ds.attrs["solver_formulation"] == "consistent" and ds.attrs["solver_dt"] == 0.01


@pytest.mark.slow
def test_cli_simulate_writes_netcdf_csv_and_plots(tmp_path):
    out = tmp_path / "result.nc"
    case = tmp_path / "short.toml"
    case.write_text(PAPER_TOML.read_text().replace("dt = 0.01", "dt = 0.02\nt_end = 20.0"))
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out), "--csv", "--plot",
                                  str(tmp_path / "figs"), "--modes", "8"])
    assert r.exit_code == 0, r.output
    ds = xr.open_dataset(out)
    assert ds.sizes["time"] == 1001 and ds.sizes["mode"] == 8
    ds.close()
    head = (tmp_path / "result.csv").read_text().splitlines()[0]
    assert head == ("time,length,velocity,acceleration,excitation,mass_displacement,"
                    "displacement_above_mass_30")
    assert (tmp_path / "figs" / "fig5.png").exists() and (tmp_path / "figs" / "fig6.png").exists()
    assert re.search(r"max \|Y\| = [0-9.e-]+ m at t = ", r.stdout)


@pytest.mark.parametrize("text,words", [
    ("formulation = \"weak\"", "`solver.formulation` = 'weak' is not known"),
    ("basis = \"fem\"", "`solver.basis` = 'fem' is not known"),
    ("beta = 0.7", "`solver.beta` = 0.7 must lie in [0, 0.5]"),
    ("quadrature = 5", "`solver.quadrature` = 5 is too few points"),
])
def test_cli_simulate_bad_solver_keys(tmp_path, text, words):
    case = tmp_path / "case.toml"
    case.write_text(PAPER_TOML.read_text().replace("dt = 0.01", f"dt = 0.01\n{text}"))
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(tmp_path / "r.nc")])
    assert r.exit_code == 2 and words in r.stderr and "Traceback" not in r.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_interrupted_simulate_leaves_no_file(tmp_path, monkeypatch):
    import hoistsim.solvers.modal.solver as sim

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(sim, "newmark", interrupted)
    monkeypatch.setattr(sim, "collocation_trajectory", interrupted)
    r = CliRunner().invoke(main, ["simulate", str(PAPER_TOML), "--out", str(tmp_path / "r.nc"),
                                  "--csv"])
    assert r.exit_code == 130 and "interrupted" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_interrupt_that_python_swallows_still_interrupts(tmp_path, monkeypatch):
    """SIGINT landing in a finaliser or weak-reference callback is "ignored" by Python (it
    printed a traceback and the run went on to write its outputs). The handler remembers
    it: nothing is committed, exit 130, and no traceback on stderr."""
    import signal

    import hoistsim.solvers.modal.solver as sim
    from hoistsim.app import shell

    real = sim.collocation_trajectory

    class Finalised:
        def __del__(self):
            shell._on_signal(signal.SIGINT, None)  # what the signal does, inside __del__

    def swallowed(*a, **k):
        Finalised()  # collected at once: its KeyboardInterrupt is swallowed
        return real(*a, **k)

    monkeypatch.setattr(sim, "collocation_trajectory", swallowed)
    case = tmp_path / "c.toml"
    case.write_text(PAPER_TOML.read_text().replace("dt = 0.01", "dt = 0.01\nt_end = 2.0"))
    out = tmp_path / "new" / "sub" / "r.nc"  # the parents it would create go too
    r = CliRunner().invoke(main, ["simulate", str(case), "--out", str(out)])
    assert r.exit_code == 130 and "interrupted; no output file was written" in r.stderr
    assert "Traceback" not in r.output and "Exception ignored" not in r.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_interrupt_that_turns_into_another_error_still_interrupts(tmp_path, monkeypatch):
    """SIGINT while a class body is created (an import of matplotlib) comes out of
    ``__set_name__`` as a RuntimeError: it is the user's Ctrl-C (exit 130), not an internal
    error (exit 1)."""
    import signal

    import hoistsim.solvers.modal.solver as sim
    from hoistsim.app import shell

    class Descriptor:
        def __set_name__(self, owner, name):
            shell._on_signal(signal.SIGINT, None)  # what the signal does, there

    def converted(*a, **k):
        type("Formatter", (), {"locs": Descriptor()})  # raises RuntimeError from the interrupt

    monkeypatch.setattr(sim, "collocation_trajectory", converted)
    r = CliRunner().invoke(main, ["simulate", str(PAPER_TOML), "--out", str(tmp_path / "r.nc")])
    assert r.exit_code == 130 and "interrupted; no output file was written" in r.stderr
    assert "internal error" not in r.output
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("method", ["modal", "direct"])
def test_stored_field_matches_its_ends(method):
    """`output.field_points` stores y(ξ, t): y(1, t) = Y(t) and y(0, t) = e(t)."""
    case = case_from_dict({
        "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
        "motion": dict(profile="trapezoidal", l_start=5.0, l_end=60.0, v_max=6.0, a_max=0.75),
        "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
        "solver": dict(modes=8, dt=0.02, method=method,
                       **({"elements": 6} if method == "direct" else {})),
        "output": dict(field_points=11),
    })
    ds = hs.simulate(case, progress=False).to_xarray()
    assert ds["field"].dims == ("time", "xi") and ds.sizes["xi"] == 11
    np.testing.assert_allclose(ds["field"].sel(xi=1.0), ds["mass_displacement"], atol=1e-12)
    np.testing.assert_allclose(ds["field"].sel(xi=0.0), ds["excitation"], atol=1e-12)
