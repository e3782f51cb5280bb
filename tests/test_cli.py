"""The command line and the case-file contract: outputs, headers, and every bad input."""

import re
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from hoistsim import CaseFileError, load_case
from hoistsim.app.cli import main

from .conftest import PAPER_TOML

PAPER = PAPER_TOML.read_text()


def _edit(text: str, key: str, value: str) -> str:
    """Replace the value of `key = ...` (first occurrence) in the TOML text."""
    new, n = re.subn(rf"(?m)^{re.escape(key)}\s*=.*$", f"{key} = {value}", text, count=1)
    assert n == 1, key
    return new


def run(args, tmp_path):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_paper_case_loads():
    case = load_case(PAPER_TOML)
    assert case.hoist.m1 == 530.0 and case.motion.duration == pytest.approx(73.0)
    assert case.solver.modes == 20 and case.output.above_mass == (30.0,)
    assert case.time_grid().size == 7301


def test_frequencies_cli_lengths(tmp_path):
    out = tmp_path / "f.csv"
    r = run(["frequencies", PAPER_TOML, "--lengths", "5:390:5", "--modes", "6", "--method",
             "exact", "--out", out, "--plot", tmp_path / "fig3.png"], tmp_path)
    assert r.exit_code == 0, r.output
    lines = out.read_text().splitlines()
    assert lines[0] == "length,omega_1,omega_2,omega_3,omega_4,omega_5,omega_6"
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data[0, 0] == 5.0 and data[-1, 0] == 390.0 and data.shape == (78, 7)  # STOP included
    assert (tmp_path / "fig3.png").stat().st_size > 10_000


def test_frequencies_cli_follows_motion_and_lists_crossings(tmp_path):
    out, cr = tmp_path / "ft.csv", tmp_path / "cr.csv"
    r = run(["frequencies", PAPER_TOML, "--modes", "6", "--method", "modified",
             "--out", out, "--crossings", cr], tmp_path)
    assert r.exit_code == 0, r.output
    assert out.read_text().splitlines()[0].startswith("time,length,omega_1,")
    crossings = np.loadtxt(cr, delimiter=",", skiprows=1)
    assert np.sum(crossings[:, 0] == 6) == 2
    assert "resonance crossings" in r.stdout


def test_rail_plot_and_profile(tmp_path):
    r = run(["frequencies", PAPER_TOML, "--lengths", "5:395:10", "--rail", "--out",
             tmp_path / "r.csv", "--plot", tmp_path / "fig4.svg"], tmp_path)
    assert r.exit_code == 0, r.output
    assert (tmp_path / "fig4.svg").read_text().lstrip().startswith("<?xml")
    r = run(["profile", PAPER_TOML, "--out", tmp_path / "p.csv", "--plot", tmp_path / "f2.png"],
            tmp_path)
    assert r.exit_code == 0, r.output
    p = np.loadtxt(tmp_path / "p.csv", delimiter=",", skiprows=1)
    assert (tmp_path / "p.csv").read_text().startswith("time,length,velocity,acceleration\n")
    assert p.shape == (7301, 4) and p[-1, 0] == pytest.approx(73.0)


def test_help_states_units():
    r = CliRunner().invoke(main, ["frequencies", "--help"])
    for unit in ("[m]", "[rad/s]", "[m/s^2]", "[N/m]"):
        assert unit in r.output
    assert "m/s^2" in CliRunner().invoke(main, ["profile", "--help"]).output
    assert "SI units" in CliRunner().invoke(main, ["--help"]).output


BAD = [
    # (key, new value, words the message must contain)
    ("rho1", '"heavy"', "`system.rho1` = 'heavy' must be a number"),
    ("rho1", "nan", "`system.rho1` = nan must be a finite number"),
    ("m1", "inf", "`system.m1` = inf must be a finite number"),
    ("rho1", "-1.8", "`system.rho1` = -1.8 kg/m must be positive"),
    ("rho2", "0.0", "`system.rho2` = 0 kg/m must be positive"),
    ("m1", "0", "`system.m1` = 0 kg must be positive"),
    ("L", "-395.0", "`system.L` = -395 m must be positive"),
    ("T0", "0.0", "`system.T0` = 0 N must be positive"),
    ("dt", "0.0", "`solver.dt` = 0 s must be positive"),
    ("dt", "-0.01", "`solver.dt` = -0.01 s must be positive"),
    ("modes", "0", "`solver.modes` = 0 must be at least 1"),
    ("modes", "2.5", "`solver.modes` = 2.5 must be a whole number"),
    ("a_max", "9.81", "`motion.a_max` = 9.81 m/s^2 would make the rope slack"),
    ("a_max", "12.0", "`motion.a_max` = 12 m/s^2 would make the rope slack"),
    ("l_start", "0.0", "`motion.l_start` = 0 m"),
    ("l_end", "400.0", "`motion.l_end` = 400 m puts the conveyance outside the guide ropes"),
    ("l_start", "-5.0", "`motion.l_start` = -5 m"),
    ("above_mass", "[30.0, -1.0]", "`output.above_mass[1]` = -1 m is negative"),
    ("profile", '"parabolic"', "`motion.profile` = 'parabolic' is not known"),
    ("kind", '"square"', "`excitation.kind` = 'square' is not known"),
    ("v_max", "true", "`motion.v_max` = true must be a number"),
]


@pytest.mark.parametrize("key,value,words", BAD, ids=[f"{k}={v}" for k, v, _ in BAD])
def test_bad_input_exit_2_names_key_writes_nothing(tmp_path, key, value, words):
    case = tmp_path / "case.toml"
    case.write_text(_edit(PAPER, key, value))
    with pytest.raises(CaseFileError, match=re.escape(words)):
        load_case(case)
    for cmd in (["frequencies", case, "--lengths", "5:390:5"], ["frequencies", case],
                ["profile", case]):
        out = tmp_path / "out.csv"
        r = run([*cmd, "--out", out, "--plot", tmp_path / "p.png"], tmp_path)
        assert r.exit_code == 2, (cmd, r.output)
        assert words in r.stderr and "Traceback" not in r.output
        assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


@pytest.mark.parametrize(
    "text,words",
    [
        (PAPER + "\n[system]\nrho3 = 1\n", "is not valid TOML"),
        (PAPER.replace("[motion]", "[motion\n"), "is not valid TOML"),
        (PAPER.replace("rho2 = 1.0", "rho2 = 1.0\nrho3 = 2.0"), "unknown key `system.rho3`"),
        (PAPER + "\n[extras]\nx = 1\n", "unknown table [extras]"),
        (PAPER.replace("v_max = 6.0", ""), "`motion.v_max` is missing"),
        (PAPER.replace("T0 = 3.0e4", ""), "`system.T0` is missing"),
    ],
    ids=["duplicate-table", "broken-header", "unknown-key", "unknown-table", "missing-vmax",
         "missing-T0"],
)
def test_malformed_case_files(tmp_path, text, words):
    case = tmp_path / "case.toml"
    case.write_text(text)
    r = run(["frequencies", case, "--out", tmp_path / "f.csv"], tmp_path)
    assert r.exit_code == 2 and words in r.stderr and "Traceback" not in r.output
    assert not (tmp_path / "f.csv").exists()


@pytest.mark.parametrize(
    "args,words",
    [
        (["--lengths", "5:400:5"], "`--lengths` = '5:400:5' contains l = 400 m"),
        (["--lengths", "5:390"], "must be START:STOP:STEP"),
        (["--lengths", "5:390:-5"], "STEP > 0"),
        (["--lengths", "5:390:5", "--accel", "10"], "`--accel` = 10 m/s^2 would make"),
        (["--rail-stiffness", "1e8"], "`--rail-stiffness` needs `--rail`"),
    ],
)
def test_bad_cli_options(tmp_path, args, words):
    r = run(["frequencies", PAPER_TOML, *args, "--out", tmp_path / "f.csv"], tmp_path)
    assert r.exit_code == 2 and words in r.stderr and "Traceback" not in r.output
    assert not (tmp_path / "f.csv").exists()


def test_missing_case_file_and_real_process_exit_status(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "hoistsim", "profile", str(tmp_path / "nope.toml"), "--out",
         str(tmp_path / "p.csv")], capture_output=True, text=True,
    )
    assert proc.returncode == 2
    assert "nope.toml" in proc.stderr and "does not exist" in proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "p.csv").exists()


def test_table_motion_and_excitation_from_csv(tmp_path):
    """`profile = "table"` and `kind = "table"` read CSV files relative to the case file."""
    t = np.linspace(0.0, 40.0, 201)
    from hoistsim import trapezoidal

    p = trapezoidal(5.0, 200.0, 6.0, 0.75)
    np.savetxt(tmp_path / "l.csv", np.column_stack([t, p(t).length]), delimiter=",",
               header="t,l", comments="")
    np.savetxt(tmp_path / "e.csv", np.column_stack([t, 0.01 * np.sin(np.pi * t)]),
               delimiter=",")
    text = PAPER.replace('profile = "trapezoidal"', 'profile = "table"\nfile = "l.csv"')
    for key in ("l_start", "l_end", "v_max", "a_max"):
        text = re.sub(rf"(?m)^{key} = .*$", "", text)
    text = text.replace('kind = "sine"', 'kind = "table"\nfile = "e.csv"')
    text = re.sub(r"(?m)^(amplitude|frequency) = .*$", "", text)
    (tmp_path / "case.toml").write_text(text)
    case = load_case(tmp_path / "case.toml")
    assert case.motion.duration == 40.0 and abs(case.motion.l_end - p(40.0).length[0]) < 0.05
    e = case.excitation.evaluate(np.array([10.5]))[0]
    assert e[0] == pytest.approx(0.01 * np.sin(np.pi * 10.5), abs=2e-4)
    bad = np.column_stack([t[::-1], p(t).length])
    np.savetxt(tmp_path / "l.csv", bad, delimiter=",")
    r = run(["profile", tmp_path / "case.toml", "--out", tmp_path / "p.csv"], tmp_path)
    assert r.exit_code == 2 and "`motion.file`: times must be strictly increasing" in r.stderr


def _raw(path):
    """Everything a NetCDF reader sees of a file: dimensions, and per variable its dtype,
    dimensions, storage and attributes (in order), and the global attributes."""
    import netCDF4

    def attrs(obj):
        return [(k, repr(obj.getncattr(k))) for k in obj.ncattrs()]

    with netCDF4.Dataset(path) as nc:
        return ({d: len(v) for d, v in nc.dimensions.items()},
                [(n, str(v.dtype), v.dimensions, v.chunking(), attrs(v))
                 for n, v in nc.variables.items()], attrs(nc))


@pytest.mark.parametrize("extra", [
    {},
    {"output": {"depths": [50.0, 120.0], "field_points": 5, "above_mass": []}},
    {"loads": [{"kind": "pulse", "peak": 200.0, "duration": 0.5, "depth": 20.0,
                "axis": "y"}]},
])
def test_simulate_writes_the_file_xarray_would(tmp_path, extra):
    """`simulate` writes its result with netCDF4 directly (no xarray, no dask at start-up):
    the file is the one xarray.Dataset.to_netcdf writes — the same dimensions, variables,
    dtypes, storage, fill values and attributes, and an identical dataset when read."""
    import xarray as xr

    from hoistsim import case_from_dict, simulate
    from hoistsim.app.outputs import write_netcdf

    base = {"system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
            "motion": dict(profile="trapezoidal", l_start=5.0, l_end=80.0, v_max=6.0,
                           a_max=0.75),
            "excitation": dict(kind="sine", amplitude=0.02, frequency=np.pi),
            "solver": dict(modes=6, dt=0.02)}
    res = simulate(case_from_dict({**base, **extra}), progress=False)
    ours, theirs = tmp_path / "ours.nc", tmp_path / "xr.nc"
    write_netcdf(res.to_spec(), ours)
    write_netcdf(res.to_xarray(), theirs)
    assert _raw(ours) == _raw(theirs)
    with xr.open_dataset(ours) as a, xr.open_dataset(theirs) as b:
        assert a.identical(b)


@pytest.mark.slow
def test_simulate_cli_imports_neither_xarray_nor_dask(tmp_path):
    """The end-to-end `simulate` stays light: its result goes to disk without xarray, whose
    import brings dask (and distributed) with it."""
    code = ("import sys; from hoistsim.app.cli import run; "
            f"sys.argv = ['hoistsim', 'simulate', {str(PAPER_TOML)!r}, '--out', "
            f"{str(tmp_path / 'r.nc')!r}, '--dt', '0.05']; "
            "import atexit; atexit.register(lambda: print(sorted(m for m in sys.modules "
            "if m.split('.')[0] in ('xarray', 'dask', 'distributed', 'pandas')), "
            "file=sys.stderr)); run()")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip().splitlines()[-1] == "[]", r.stderr
    assert (tmp_path / "r.nc").exists()


def test_version_is_the_installed_one():
    """`hoistsim.__version__` (written once, in _version.py) is what the package metadata
    says, which hatch reads from the same line."""
    import importlib.metadata

    import hoistsim

    assert hoistsim.__version__ == importlib.metadata.version("hoistsim")
    r = CliRunner().invoke(main, ["--version"])
    assert hoistsim.__version__ in r.output


def test_rope_points_off_the_rope_for_part_of_the_run_are_noted(tmp_path):
    """A point 30 m above the conveyance of a rope 20 -> 40 m long exists for half of the run:
    NaN before (no rope there), and stderr says so instead of leaving NaN unexplained."""
    text = PAPER_TOML.read_text()
    for key, value in (("l_start", "20.0"), ("l_end", "40.0"), ("modes", "4")):
        text = _edit(text, key, value)
    (tmp_path / "c.toml").write_text(text)
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "c.toml"), "--out",
                                  str(tmp_path / "r.nc")])
    assert r.exit_code == 0, r.output
    m = re.search(r"note: `output.above_mass\[0\]` = 30 m lies above the head sheave "
                  r"\(the rope is shorter\) for (\d+) % of the run", r.output)
    assert m and 40 <= int(m.group(1)) <= 60, r.output


def test_a_motion_too_long_for_the_budget_names_the_motion_keys(tmp_path):
    text = _edit(PAPER_TOML.read_text(), "a_max", "1e-9")
    (tmp_path / "c.toml").write_text(text)
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "c.toml"), "--out",
                                  str(tmp_path / "r.nc")])
    assert r.exit_code == 2
    assert "a shorter motion" in r.output and "`motion.v_max` and `motion.a_max`" in r.output


def test_paper_refuses_a_budget_below_its_needs(tmp_path):
    """`--max-memory` was accepted and ignored by `paper` (9.5 s run at 1M)."""
    r = CliRunner().invoke(main, ["paper", "--out", str(tmp_path / "p"), "--max-memory", "1M"])
    assert r.exit_code == 2 and "`--max-memory` = 1 MB: `hoistsim paper` needs" in r.output
    assert not (tmp_path / "p").exists()


@pytest.mark.parametrize("given, expected", [(None, "1"), ("3", "3")])
def test_the_hoistsim_process_runs_one_blas_thread_unless_told(given, expected):
    """hoistsim's matrices are too small for BLAS threads to pay (docs/performance.md): a
    ``hoistsim`` process sets one thread before numpy loads, and keeps the user's own
    setting."""
    import os

    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    code = ("from hoistsim.app.cli import one_blas_thread; one_blas_thread(); "
            "import numpy, os; print(os.environ['OPENBLAS_NUM_THREADS'])")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == expected
