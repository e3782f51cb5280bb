"""One schema, validated where it is defined: the same wrong value fails with the same message
from Python, from a case file and from the CLI; the documentation is generated from it."""

import os
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

import hoistsim as hs
from hoistsim.analysis.frequencies import FREQUENCY_METHODS as METHODS
from hoistsim.app.casefile import (
    KEYS_BEGIN,
    KEYS_END,
    SCHEMA,
    SOLVERS_BEGIN,
    SOLVERS_END,
    case_from_dict,
    schema_markdown,
    solvers_markdown,
)
from hoistsim.app.cli import main
from hoistsim.app.shell import FREQUENCY_METHODS

from .conftest import PAPER_TOML

ROOT = Path(__file__).resolve().parents[1]
BASE = {
    "system": dict(rho1=1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
    "motion": dict(profile="stationary", l_start=100.0, duration=2.0),
}


def _with(table, **keys):
    data = {k: dict(v) for k, v in BASE.items()}
    data.setdefault(table, {}).update(keys)
    return data


def _toml(data) -> str:
    def value(v):
        return f'"{v}"' if isinstance(v, str) else repr(v)

    return "\n".join(f"[{t}]\n" + "\n".join(f"{k} = {value(v)}" for k, v in body.items())
                     for t, body in data.items()) + "\n"


CASES = [  # (what Python builds, the same as a case-file table)
    (lambda: hs.InitialState(kind="sinus", amplitude=0.01), ("initial", {"kind": "sinus",
                                                                       "amplitude": 0.01})),
    (lambda: hs.InitialState(kind="sine"), ("initial", {"kind": "sine"})),
    (lambda: hs.Hoist(rho1=-1.8, rho2=1.0, m1=530.0, L=395.0, T0=3e4),
     ("system", {"rho1": -1.8})),
    (lambda: hs.SolverSettings(dt=-0.01), ("solver", {"dt": -0.01})),
    (lambda: hs.SolverSettings(method="direct", basis="amm"),
     ("solver", {"method": "direct", "basis": "amm"})),
    (lambda: hs.SolverSettings(formulation="paper", basis="amm"),
     ("solver", {"formulation": "paper", "basis": "amm"})),
    (lambda: hs.SolverSettings(quadrature=5), ("solver", {"quadrature": 5})),
    (lambda: hs.OutputSettings(field_points=1), ("output", {"field_points": 1})),
    (lambda: hs.OutputSettings(above_mass=(-3.0,)), ("output", {"above_mass": [-3.0]})),
]


@pytest.mark.parametrize("build,entry", CASES, ids=lambda c: str(c[1]) if isinstance(c, tuple)
                         else "")
def test_python_and_case_file_give_the_same_error(build, entry, tmp_path):
    with pytest.raises(ValueError) as from_python:
        build()
    assert isinstance(from_python.value, hs.ParameterError)
    message = str(from_python.value)
    assert re.search(r"`\w+\.\w+", message), message  # names the key with its table
    table, body = entry
    data = _with(table, **body)
    with pytest.raises(hs.CaseFileError) as from_file:
        case_from_dict(data)
    assert str(from_file.value) == message
    case = tmp_path / "bad.toml"
    case.write_text(_toml(data))
    r = CliRunner().invoke(main, ["profile", str(case), "--out", str(tmp_path / "p.csv")])
    assert r.exit_code == 2 and r.stderr == f"hoistsim: error: {message}\n"
    assert not (tmp_path / "p.csv").exists()


def test_unused_keys_are_refused_not_ignored():
    with pytest.raises(hs.CaseFileError, match=r"`motion.j_max` is not used by profile = "
                                                r"\"trapezoidal\""):
        case_from_dict({**BASE, "motion": dict(profile="trapezoidal", l_start=5.0, l_end=100.0,
                                               v_max=6.0, a_max=0.75, j_max=1.0)})
    with pytest.raises(hs.CaseFileError, match=r"`excitation.phases` is not used by kind = "
                                                r"\"sine\""):
        case_from_dict({**BASE, "excitation": dict(kind="sine", amplitude=0.1, frequency=1.0,
                                                   phases=[0.0])})
    with pytest.raises(hs.CaseFileError, match=r"`solver.elements` = 8 is not used by method = "
                                                r"\"modal\"; remove it or use method = "
                                                r"\"direct\""):
        case_from_dict(_with("solver", elements=8, method="modal"))
    # "auto" reads `elements` only where it may hand over to the direct solver
    with pytest.raises(hs.CaseFileError, match=r"`solver.elements` = 8 is not used by method = "
                                                r"\"auto\" with `solver.modes` given"):
        case_from_dict(_with("solver", elements=8, modes=20))
    assert case_from_dict(_with("solver", elements=8)).solver.elements == 8


def test_settings_are_frozen_and_keyword_only():
    s = hs.SolverSettings()
    with pytest.raises(AttributeError):
        s.dt = 1.0
    with pytest.raises(TypeError):
        hs.SolverSettings(20)  # keyword-only
    assert s.replace(dt=0.02, modes=None).dt == 0.02 and s.replace(dt=0.02).modes == "auto"


def test_documentation_tables_are_generated_from_the_schema():
    """docs/case-file.md carries exactly the generated table; regenerate with
    ``python -m hoistsim.app.casefile`` when a key changes."""
    table = schema_markdown()
    for name in ("docs/case-file.md",):
        text = (ROOT / name).read_text()
        inner = text[text.index(KEYS_BEGIN) + len(KEYS_BEGIN): text.index(KEYS_END)]
        assert inner.strip() == table.strip(), name
    for t, keys in SCHEMA.items():
        for k, spec in keys.items():
            assert f"`{k}`" in table and spec.help, (t, k)
    text = (ROOT / "docs" / "architecture.md").read_text()
    inner = text[text.index(SOLVERS_BEGIN) + len(SOLVERS_BEGIN): text.index(SOLVERS_END)]
    assert inner.strip() == solvers_markdown().strip()
    for name in hs.SOLVERS:
        assert f"| `{name}` |" in inner


def test_cli_help_comes_from_the_declarations():
    assert FREQUENCY_METHODS == METHODS
    r = CliRunner().invoke(main, ["simulate", "--help"], terminal_width=200)
    dt = hs.SolverSettings.keys()["dt"]
    assert dt.describe() in " ".join(r.output.split())
    r = CliRunner().invoke(main, ["simulate", "--help"])
    for solver in hs.SOLVERS:
        assert solver in r.output


def test_outputs_follow_the_umask(tmp_path):
    """Outputs are created like any other file (0666 less the umask), not 0600."""
    old = os.umask(0o022)
    try:
        r = CliRunner().invoke(main, ["profile", str(PAPER_TOML), "--out",
                                      str(tmp_path / "p.csv")])
    finally:
        os.umask(old)
    assert r.exit_code == 0
    assert (tmp_path / "p.csv").stat().st_mode & 0o777 == 0o644


@pytest.mark.parametrize("rtol, ok", [(1e-12, False), (9.9e-11, False), (1e-10, True),
                                      (0.5, True), (1.0, False)])
def test_rtol_beyond_double_precision_is_refused(rtol, ok):
    """Below 1e-10 the round-off of a run's thousands of steps (measured: 7.7e-11 of max|Y|
    on the paper's case at rtol = 1e-12) exceeds the tolerance, and the self-check's advice
    "lower solver.rtol" could not help: refused, naming the key, the value and the floor."""
    if ok:
        assert hs.SolverSettings(rtol=rtol).rtol == rtol
        return
    with pytest.raises(hs.ParameterError, match=r"`solver.rtol` = [0-9.e-]+ ") as err:
        hs.SolverSettings(rtol=rtol)
    assert ("rtol >= 1e-10" in str(err.value)) == (rtol < 1.0)


@pytest.mark.parametrize("name, value", [("beta", 0.3), ("gamma", 0.6)])
def test_newmark_parameters_with_the_adaptive_integrator_are_refused(name, value):
    """integrator = "auto" never reads beta and gamma: a value other than the default was
    silently ignored (the case-file contract refuses options nothing reads)."""
    with pytest.raises(hs.ParameterError, match=rf"`solver.{name}` = {value} is read by "
                                                r"`solver.integrator` = \"newmark\" alone"):
        hs.SolverSettings(**{name: value}).check_newmark_keys()
    hs.SolverSettings(integrator="newmark", **{name: value}).check_newmark_keys()


def test_a_case_files_beta_runs_with_integrator_newmark_from_the_command_line(tmp_path):
    """The case file's beta is read when --integrator newmark is given (the check runs on
    the settings after the options); the reverse names --integrator."""
    text = (ROOT / "examples" / "paper_20_modes.toml").read_text().replace(
        "dt = 0.01       # [s]", "dt = 0.05\nbeta = 0.3\ngamma = 0.6\nt_end = 5.0")
    (tmp_path / "c.toml").write_text(text)
    out = str(tmp_path / "r.nc")
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "c.toml"), "--out", out,
                                  "--integrator", "newmark", "--modes", "4"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "c.toml"), "--out", out,
                                  "--overwrite", "--modes", "4"])
    assert r.exit_code == 2 and "`solver.integrator` = \"newmark\"" in r.output
    text = text.replace("beta = 0.3", "beta = 0.3\nintegrator = \"newmark\"")
    (tmp_path / "c.toml").write_text(text)
    r = CliRunner().invoke(main, ["simulate", str(tmp_path / "c.toml"), "--out", out,
                                  "--overwrite", "--integrator", "auto", "--modes", "4"])
    assert r.exit_code == 2 and "`--integrator` = \"newmark\"" in r.output
