"""Parameter sweeps on dask.distributed: same numbers as single runs, resume, failure rows."""

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from hoistsim import ParameterError
from hoistsim.app.cli import main
from hoistsim.app.sweep import SUMMARY_VARIABLES, _apply, parse_vary, run_case, sweep

from .conftest import local_client

TINY = {
    "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
    "motion": dict(profile="trapezoidal", l_start=5.0, l_end=25.0, v_max=6.0, a_max=0.75),
    "excitation": dict(kind="sine", amplitude=0.02, frequency=3.141592653589793),
    "solver": dict(modes=3, dt=0.05, integrator="newmark"),  # the sweep, not the integrator
    "output": dict(above_mass=[10.0]),
}


def _tiny_toml(folder):
    """TINY written as a case file (and read back, to check the writing)."""
    import tomllib

    case = folder / "tiny.toml"
    lines = []
    for table, body in TINY.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {v!r}".replace("'", '"') for k, v in body.items()]
    case.write_text("\n".join(lines) + "\n")
    assert tomllib.loads(case.read_text())["system"]["T0"] == 3e4
    return case


@pytest.fixture(scope="module")
def client():
    with local_client(2) as c:
        yield c


def test_parse_vary():
    assert parse_vary("system.T0=1e4:1e5:10") == ("system.T0", list(np.linspace(1e4, 1e5, 10)))
    assert parse_vary("motion.v_max=2,4,6,8") == ("motion.v_max", [2.0, 4.0, 6.0, 8.0])
    assert parse_vary("solver.modes=4,8") == ("solver.modes", [4, 8])
    assert parse_vary("motion.profile=trapezoidal,s-curve")[1] == ["trapezoidal", "s-curve"]
    with pytest.raises(ParameterError, match=r"`--vary` key 'system.T9' is not a case-file"):
        parse_vary("system.T9=1,2")
    with pytest.raises(ParameterError, match=r"must be START:STOP:NUM"):
        parse_vary("system.T0=1:2")
    with pytest.raises(ParameterError, match=r"takes whole numbers"):
        parse_vary("solver.modes=2.5")


@pytest.mark.slow
def test_hundred_cases_on_two_workers_equal_single_runs(client, tmp_path):
    grid = {"system.T0": list(np.linspace(1e4, 1e5, 10)),
            "motion.v_max": [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0]}
    ds = sweep(TINY, grid, client=client, store=tmp_path / "parts", progress=False)
    assert dict(ds.sizes) == {"T0": 10, "v_max": 10} and ds.attrs["n_failed"] == 0
    pick = np.random.default_rng(7).choice(100, size=20, replace=False)  # 20 of the 100,
    for i, j in zip(pick // 10, pick % 10, strict=True):  # each run alone again
        T0, v = grid["system.T0"][i], grid["motion.v_max"][j]
        alone = run_case(_apply(TINY, {"system.T0": T0, "motion.v_max": v}))
        for k in SUMMARY_VARIABLES:
            np.testing.assert_allclose(ds[k].values[i, j], alone[k], rtol=1e-12,
                                       equal_nan=True)
    assert ds["max_mass_displacement"].attrs["units"] == "m"
    assert len(list((tmp_path / "parts").glob("*.json"))) == 100


def test_resume_recomputes_nothing_finished(client, tmp_path):
    grid = {"system.T0": [1e4, 3e4, 9e4], "motion.v_max": [2.0, 6.0]}
    store = tmp_path / "parts"
    first = sweep(TINY, grid, client=client, store=store, progress=False)
    parts = sorted(store.glob("*.json"))
    mtimes = {p: p.stat().st_mtime_ns for p in parts}
    parts[0].unlink()  # as if the sweep had been interrupted before this case
    again = sweep(TINY, grid, client=client, store=store, progress=False)
    xr.testing.assert_identical(first, again)
    for p in parts[1:]:
        assert p.stat().st_mtime_ns == mtimes[p]  # not recomputed
    assert parts[0].exists()
    # everything finished: no cluster is needed at all
    assert sweep(TINY, grid, client=None, store=store, progress=False).equals(first)


def test_failing_case_is_a_nan_row_with_its_error(client):
    ds = sweep(TINY, {"motion.l_end": [25.0, 400.0]}, client=client, progress=False)
    assert np.isfinite(ds["max_mass_displacement"].values[0]) and ds["error"].values[0] == ""
    assert np.isnan(ds["max_mass_displacement"].values[1])
    assert "`motion.l_end` = 400 m puts the conveyance outside" in ds["error"].values[1]
    assert ds.attrs["n_failed"] == 1


@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_cli_sweep(tmp_path, suffix):
    case = _tiny_toml(tmp_path)
    out = tmp_path / f"s{suffix}"
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "system.T0=1e4:1e5:3",
                                  "--out", str(out), "--workers", "1", "--plot",
                                  str(tmp_path / "figs")])
    assert r.exit_code == 0, r.output
    ds = xr.open_zarr(out) if suffix == ".zarr" else xr.open_dataset(out)
    assert ds.sizes["T0"] == 3 and np.all(np.isfinite(ds["max_mass_displacement"].values))
    ds.close()
    assert (tmp_path / "figs" / "sweep_max_mass_displacement.png").exists()


@pytest.mark.slow
def test_cli_sweep_on_an_existing_scheduler(client, tmp_path):
    """`--scheduler tcp://…` runs on a cluster that is already up (here the fixture's)."""
    case = _tiny_toml(tmp_path)
    out = tmp_path / "s.nc"
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "motion.v_max=2,6", "--out",
                                  str(out), "--scheduler", client.scheduler.address])
    assert r.exit_code == 0, r.output
    ds = xr.open_dataset(out)
    assert ds.sizes["v_max"] == 2 and ds.attrs["n_failed"] == 0
    ds.close()
    r = CliRunner().invoke(main, ["sweep", str(case), "--vary", "motion.v_max=2,7", "--out",
                                  str(tmp_path / "t.nc"), "--scheduler", "tcp://127.0.0.1:1"])
    assert r.exit_code == 2 and "`--scheduler` = 'tcp://127.0.0.1:1' cannot be reached" in r.stderr


@pytest.mark.slow
def test_a_sweep_of_some_summaries_holds_those_and_resumes_apart(client, tmp_path):
    """``summaries``: the dataset holds those variables and ``error`` only, each equal to
    the full sweep's; their parts are kept apart from a full sweep's (one of fewer
    summaries is not reused for more)."""
    grid = {"system.T0": [2e4, 3e4]}
    some = ("max_mass_displacement", "n_crossings")
    part = sweep(TINY, grid, client=client, store=tmp_path / "parts", progress=False,
                 summaries=some)
    assert set(part.data_vars) == {*some, "error"}
    full = sweep(TINY, grid, client=client, store=tmp_path / "parts", progress=False)
    assert set(full.data_vars) == {*SUMMARY_VARIABLES, "error"}
    for k in some:
        np.testing.assert_array_equal(part[k].values, full[k].values)
    assert len(list((tmp_path / "parts").glob("*.json"))) == 4
