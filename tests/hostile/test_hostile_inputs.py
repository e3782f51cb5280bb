"""Hostile case files and option values, run in-process (forked) against every command.

Each expectation is the contract, not today's behaviour:
a failure the user causes ends with exit 2 and one message naming the key or option,
no traceback, nothing created, nothing existing changed.
"""

from __future__ import annotations

import re

import pytest

from ._support import (
    DELETE,
    PROFILE,
    SIMULATE,
    STABILITY,
    TINY,
    case_with,
    clean,
    diff,
    invoke,
    looks_like,
    no_traceback,
    snapshot,
    user_error,
    write_case,
)
from ._support import FREQ_L as FREQ

pytestmark = pytest.mark.hostile


def _run(cli_main, tmp_path, data, args, **kw):
    write_case(tmp_path / "case.toml", data)
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path, **kw)
    return out, before, snapshot(tmp_path)


# ----------------------------------------------------------------------------
# 1. every key: wrong types, NaN/inf, impossible physics, unknowns
# ----------------------------------------------------------------------------
NUMERIC = ["system.rho1", "system.rho2", "system.m1", "system.L", "system.T0", "system.g",
           "motion.l_start", "motion.l_end", "motion.v_max", "motion.a_max",
           "excitation.amplitude", "excitation.frequency", "excitation.phase",
           "solver.dt", "solver.t_end", "solver.beta", "solver.gamma"]
BAD_TYPED = {"nan": float("nan"), "inf": float("inf"), "-inf": float("-inf"),
             "text": "1.0", "bool": True, "list": [1.0], "table": {"x": 1.0}}

CASES: list = []
for _key in NUMERIC:
    for _label, _value in BAD_TYPED.items():
        CASES.append(pytest.param({_key: _value}, PROFILE, _key, id=f"{_key}={_label}"))

PHYSICAL = {
    "system.rho1": [-1.0, 0.0], "system.rho2": [-1.0, 0.0], "system.m1": [-1.0, 0.0],
    "system.L": [-1.0, 0.0, 10.0], "system.T0": [-1.0, 0.0], "system.g": [-9.81, 0.0],
    "motion.l_start": [-1.0, 0.0, 1000.0], "motion.l_end": [0.0, 1000.0, 5.0],
    "motion.v_max": [-1.0, 0.0], "motion.a_max": [-1.0, 0.0, 9.81, 20.0],
    "solver.dt": [-1.0, 0.0], "solver.t_end": [-1.0, 0.0],
    "solver.beta": [-0.1, 0.6], "solver.gamma": [0.0, 1.5],
    "excitation.frequency": [-1.0, 0.0],
}
for _key, _values in PHYSICAL.items():
    for _value in _values:
        CASES.append(pytest.param({_key: _value}, PROFILE, _key, id=f"{_key}={_value:g}"))

INTEGER = {
    "solver.modes": [0, -1, 1.5, "2", True],
    "solver.quadrature": [0, -3, 1, 2.5],
    "solver.elements": [0, -1, 1.5],
    "solver.order": [0, -1, "6"],
    "output.field_points": [-1, 1, 1.5, "4"],
}
for _key, _values in INTEGER.items():
    for _value in _values:
        CASES.append(pytest.param({_key: _value}, PROFILE, _key, id=f"{_key}={_value!r}"))

CHOICES = {
    "system.guide_stiffness": ["stiff", 1], "motion.profile": ["linear", 1, ""],
    "excitation.kind": ["square", 0], "solver.formulation": ["printed", True],
    "solver.basis": ["false", 1], "solver.method": ["fem", 2],
}
for _key, _values in CHOICES.items():
    for _value in _values:
        CASES.append(pytest.param({_key: _value}, PROFILE, _key, id=f"{_key}={_value!r}"))

LISTS = {
    "output.above_mass": [[-1.0], [float("nan")], 30.0, "30", [True], [[1.0]]],
    "output.depths": [[-1.0], [1000.0], [float("inf")], 5.0],
    "excitation.amplitudes": [[], "x", [float("nan")]],
}
for _key, _values in LISTS.items():
    for _value in _values:
        _over = {_key: _value}
        if _key.startswith("excitation."):
            _over = {"excitation": {"kind": "sines", "amplitudes": _value,
                                    "frequencies": [3.0]}}
        CASES.append(pytest.param(_over, PROFILE, _key, id=f"{_key}={_value!r}"))

CASES += [
    pytest.param({"motion": {"profile": "s-curve", "l_start": 5.0, "l_end": 20.0,
                             "v_max": 3.0, "a_max": 0.75, "j_max": 0.0}},
                 PROFILE, "motion.j_max", id="motion.j_max=0"),
    pytest.param({"motion": {"profile": "s-curve", "l_start": 5.0, "l_end": 20.0,
                             "v_max": 3.0, "a_max": 0.75, "j_max": -1.0}},
                 PROFILE, "motion.j_max", id="motion.j_max=-1"),
    pytest.param({"motion": {"profile": "stationary", "l_start": 5.0, "duration": 0.0}},
                 PROFILE, "motion.duration", id="motion.duration=0"),
    pytest.param({"motion": {"profile": "stationary", "l_start": 5.0, "duration": -1.0}},
                 PROFILE, "motion.duration", id="motion.duration=-1"),
    pytest.param({"excitation": {"kind": "sines", "amplitudes": [0.01, 0.02],
                                 "frequencies": [3.0]}},
                 PROFILE, "excitation.frequencies|excitation.amplitudes",
                 id="excitation.sines=mismatched-lengths"),
    pytest.param({"excitation": {"kind": "sines", "amplitudes": [0.01],
                                 "frequencies": [-3.0]}},
                 PROFILE, "excitation.frequencies", id="excitation.frequencies=[-3]"),
    pytest.param({"initial": {"kind": "wave"}}, PROFILE, "initial.kind", id="initial.kind=wave"),
    pytest.param({"initial": {"kind": "rest", "amplitude": 0.1}}, PROFILE, "initial.amplitude",
                 id="initial.rest+amplitude"),
    pytest.param({"initial": {"kind": "sine"}}, PROFILE, "initial.amplitude",
                 id="initial.sine-without-amplitude"),
    pytest.param({"initial": {"kind": "sine", "amplitude": float("nan")}}, PROFILE,
                 "initial.amplitude", id="initial.amplitude=nan"),
    pytest.param({"initial": {"amplitude": 0.1}}, PROFILE, "initial.kind",
                 id="initial.kind=missing"),
    pytest.param({"foo": {"x": 1}}, PROFILE, "[foo]|foo", id="unknown-table=[foo]"),
    pytest.param({"system.foo": 1.0}, PROFILE, "system.foo", id="unknown-key=system.foo"),
    pytest.param({"solver.Modes": 2}, PROFILE, "solver.modes", id="unknown-key=solver.Modes"),
    pytest.param({"title": "x"}, PROFILE, "title", id="top-level-scalar=title"),
    pytest.param({"system": 5}, PROFILE, "system", id="table-as-scalar=system"),
    pytest.param({"motion": DELETE}, PROFILE, "motion", id="missing-table=[motion]"),
    pytest.param({"system.rho1": DELETE}, PROFILE, "system.rho1", id="missing-key=system.rho1"),
    pytest.param({"motion.v_max": DELETE}, PROFILE, "motion.v_max",
                 id="missing-key=motion.v_max"),
    pytest.param({"excitation.amplitude": DELETE}, PROFILE, "excitation.amplitude",
                 id="missing-key=excitation.amplitude"),
    pytest.param({"motion.file": "m.csv"}, PROFILE, "motion.file",
                 id="motion.file-with-trapezoidal"),
    # validation-time refusals of points that are never on the rope
    pytest.param({"output.above_mass": [1000.0]}, SIMULATE, "output.above_mass",
                 id="output.above_mass=[1000]-simulate"),
    pytest.param({"output.above_mass": [1000.0]}, PROFILE, "output.above_mass",
                 id="output.above_mass=[1000]-profile"),
    pytest.param({"output.above_mass": [395.0]}, SIMULATE, "output.above_mass",
                 id="output.above_mass=[395]=L"),
    pytest.param({"solver.dt": 100.0}, PROFILE, "solver.dt", id="solver.dt=100>motion"),
    pytest.param({"solver.t_end": 0.05}, PROFILE, "solver.dt|solver.t_end",
                 id="solver.t_end=0.05<dt"),
]


@pytest.mark.parametrize("overrides, args, key", CASES)
def test_case_key(cli_main, tmp_path, overrides, args, key):
    out, before, after = _run(cli_main, tmp_path, case_with(overrides), args)
    user_error(out, key, before=before, after=after)


# ----------------------------------------------------------------------------
# 2. odd case files
# ----------------------------------------------------------------------------
def _good_text() -> str:
    from ._support import to_toml

    return to_toml(TINY)


FILES = {
    "binary": b"\x00\x01\x02\xff\xfe" * 200,
    "latin-1": _good_text().replace("[system]", "# caf\xe9\n[system]").encode("latin-1"),
    "empty": b"",
    "nul-bytes": _good_text().encode() + b"\x00\x00",
    "toml-syntax": b"[system\nrho1 = ",
    "duplicate-key": (_good_text() + "\n[system]\nrho1 = 2.0\n").encode(),
    "deeply-nested": b"[system]\nrho1 = " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "deep-inline-tables": b"x = " + b"{a = " * 3000 + b"1" + b"}" * 3000 + b"\n",
    "json": b'{"system": {"rho1": 1.8}}',
}


@pytest.mark.parametrize("content", list(FILES.values()), ids=[f"file={k}" for k in FILES])
def test_odd_case_file(cli_main, tmp_path, content):
    out, before, after = _run(cli_main, tmp_path, content, PROFILE)
    user_error(out, "case.toml|case file", before=before, after=after)


def test_case_file_with_bom_is_read_or_refused(cli_main, tmp_path):
    out, before, after = _run(cli_main, tmp_path, b"\xef\xbb\xbf" + _good_text().encode(),
                              PROFILE)
    clean(out)
    if out.exit_code == 2:
        user_error(out, "case.toml", before=before, after=after)


def test_huge_case_file(cli_main, tmp_path):
    text = _good_text() + ("# padding " + "x" * 90 + "\n") * 200_000  # 20 MB of comments
    out, _, _ = _run(cli_main, tmp_path, text, PROFILE, timeout=20)
    clean(out)


@pytest.mark.parametrize("path", ["missing.toml", "sub", "/dev/null"],
                         ids=["case=missing", "case=directory", "case=/dev/null"])
def test_case_path(cli_main, tmp_path, path):
    (tmp_path / "sub").mkdir()
    before = snapshot(tmp_path)
    out = invoke(cli_main, ["profile", path, "--out", "p.csv"], tmp_path)
    user_error(out, path.split("/")[-1] + "|case", before=before, after=snapshot(tmp_path))


# ----------------------------------------------------------------------------
# 3. CSV tables referenced by `file`
# ----------------------------------------------------------------------------
def _motion_rows(n=11):
    return "".join(f"{t},{5.0 + t}\n" for t in range(n))


TABLES = {
    "empty": "",
    "header-only": "t,l\n",
    "one-column": "".join(f"{t}\n" for t in range(11)),
    "three-columns": "".join(f"{t},{5 + t},1\n" for t in range(11)),
    "text": "a,b\nc,d\ne,f\n",
    "nan": _motion_rows().replace("5,10.0", "5,nan"),
    "inf": _motion_rows().replace("5,10.0", "5,inf"),
    "non-increasing-time": _motion_rows().replace("5,10.0", "3,10.0"),
    "duplicate-time": _motion_rows().replace("5,10.0", "4,10.0"),
    "one-row": "0,5\n",
    "semicolon": "".join(f"{t};{5 + t}\n" for t in range(11)),
    "ragged": _motion_rows() + "11\n",
    "binary": "\x00\x01\x02,\x03\n" * 5,
    "negative-length": "".join(f"{t},{5.0 - t}\n" for t in range(11)),
    "huge-values": "".join(f"{t},{1e308}\n" for t in range(11)),
    "time-1e308": "".join(f"{t * 1e307},{5.0 + t}\n" for t in range(11)),
}


@pytest.mark.parametrize("table", list(TABLES.values()), ids=[f"motion.file={k}" for k in TABLES])
def test_motion_table(cli_main, tmp_path, table):
    (tmp_path / "m.csv").write_text(table, encoding="utf-8", errors="surrogateescape")
    data = case_with({"motion": {"profile": "table", "file": "m.csv"}})
    out, before, after = _run(cli_main, tmp_path, data, PROFILE, timeout=10)
    user_error(out, "motion.file", before=before, after=after)


EXC_TABLES = {k: v for k, v in TABLES.items()
              if k not in ("negative-length", "huge-values", "time-1e308")}


@pytest.mark.parametrize("table", list(EXC_TABLES.values()),
                         ids=[f"excitation.file={k}" for k in EXC_TABLES])
def test_excitation_table(cli_main, tmp_path, table):
    (tmp_path / "e.csv").write_text(table, encoding="utf-8", errors="surrogateescape")
    data = case_with({"excitation": {"kind": "table", "file": "e.csv"}})
    out, before, after = _run(cli_main, tmp_path, data, PROFILE, timeout=10)
    user_error(out, "excitation.file", before=before, after=after)


@pytest.mark.parametrize("table, key", [
    ("motion", "motion.file"), ("excitation", "excitation.file")])
@pytest.mark.parametrize("target", ["nope.csv", "folder", "../../../../nope/x.csv"],
                         ids=["missing", "directory", "outside"])
def test_table_file_missing(cli_main, tmp_path, table, key, target):
    (tmp_path / "folder").mkdir()
    body = ({"profile": "table", "file": target} if table == "motion"
            else {"kind": "table", "file": target})
    out, before, after = _run(cli_main, tmp_path, case_with({table: body}), PROFILE)
    user_error(out, key, before=before, after=after)


@pytest.mark.parametrize("smoothing", [-1.0, 1e308], ids=["smoothing=-1", "smoothing=1e308"])
@pytest.mark.parametrize("table", ["motion", "excitation"])
def test_table_smoothing(cli_main, tmp_path, table, smoothing):
    (tmp_path / "t.csv").write_text(
        _motion_rows(21) if table == "motion" else
        "".join(f"{t},{0.01 * (t % 3)}\n" for t in range(21)))
    body = ({"profile": "table", "file": "t.csv", "smoothing": smoothing} if table == "motion"
            else {"kind": "table", "file": "t.csv", "smoothing": smoothing})
    out, before, after = _run(cli_main, tmp_path, case_with({table: body}), PROFILE)
    if smoothing < 0:
        user_error(out, f"{table}.smoothing", before=before, after=after)
    else:
        clean(out)


def test_table_beyond_L_reports_the_length_beyond_L(cli_main, tmp_path):
    """Misleading message: a table rising past L must report a length > L, not l = -16 m."""
    rows = "".join(f"{t},{5.0 + 50.0 * t}\n" for t in range(11))  # up to 505 m > L = 395 m
    (tmp_path / "m.csv").write_text(rows)
    data = case_with({"motion": {"profile": "table", "file": "m.csv"}})
    out, before, after = _run(cli_main, tmp_path, data, PROFILE)
    user_error(out, "motion.file", before=before, after=after)
    values = [float(x) for x in re.findall(r"l = (-?[0-9.]+(?:e[+-]?\d+)?) m", out.text)]
    assert values and values[0] > 395.0, f"reports a length that is not beyond L\n{out.text}"


def test_empty_table_is_not_called_one_column(cli_main, tmp_path):
    (tmp_path / "m.csv").write_text("")
    data = case_with({"motion": {"profile": "table", "file": "m.csv"}})
    out, before, after = _run(cli_main, tmp_path, data, PROFILE)
    user_error(out, "motion.file", "empty|no rows|no data", before=before, after=after)
    assert "1 column" not in out.text and "has 1" not in out.text, out.text


# ----------------------------------------------------------------------------
# 4. bad option values, every command
# ----------------------------------------------------------------------------
LENGTHS = ["a:b:c", "5:390", "5:390:5:1", "5:390:0", "5:390:-5", "390:5:5", "nan:390:5",
           "5:inf:5", "0:390:5", "-5:390:5", "5:400:5", "", ":::", "5:390:nan", "1e400:1:1"]


@pytest.mark.parametrize("spec", LENGTHS, ids=[f"--lengths={s!r}" for s in LENGTHS])
def test_frequencies_lengths(cli_main, tmp_path, spec):
    args = ["frequencies", "case.toml", "--lengths", spec, "--modes", "2", "--out", "f.csv"]
    out, before, after = _run(cli_main, tmp_path, TINY, args)
    user_error(out, "--lengths", before=before, after=after)


def test_frequencies_lengths_beyond_L_names_a_length_beyond_L(cli_main, tmp_path):
    args = ["frequencies", "case.toml", "--lengths", "5:400:5", "--modes", "2", "--out", "f.csv"]
    out, before, after = _run(cli_main, tmp_path, TINY, args)
    user_error(out, "--lengths", before=before, after=after)
    values = [float(x) for x in re.findall(r"l = (-?[0-9.]+(?:e[+-]?\d+)?) m", out.text)]
    assert values and values[0] > 395.0, out.text


OPTION_CASES = [
    (FREQ[:-2] + ["--accel", "nan", "--out", "f.csv"], "--accel"),
    (FREQ[:-2] + ["--accel", "inf", "--out", "f.csv"], "--accel"),
    (FREQ[:-2] + ["--accel", "-inf", "--out", "f.csv"], "--accel"),
    (FREQ[:-2] + ["--accel", "-1e308", "--out", "f.csv"], "--accel"),
    (FREQ[:-2] + ["--accel", "1e308", "--out", "f.csv"], "--accel"),
    (FREQ[:-2] + ["--accel", "9.81", "--out", "f.csv"], "--accel"),
    (FREQ[:-2] + ["--rail", "--rail-stiffness", "nan", "--out", "f.csv"], "--rail-stiffness"),
    (FREQ[:-2] + ["--rail", "--rail-stiffness", "-1", "--out", "f.csv"], "--rail-stiffness"),
    (FREQ[:-2] + ["--rail", "--rail-stiffness", "0", "--out", "f.csv"], "--rail-stiffness"),
    (FREQ[:-2] + ["--rail", "--rail-stiffness", "-inf", "--out", "f.csv"], "--rail-stiffness"),
    (FREQ[:-2] + ["--rail-stiffness", "1e8", "--out", "f.csv"], "--rail-stiffness"),
    (FREQ[:-2] + ["--modes", "0", "--out", "f.csv"], "--modes"),
    (SIMULATE + ["--dt", "0"], "--dt"),
    (SIMULATE + ["--dt", "-1"], "--dt"),
    (SIMULATE + ["--dt", "nan"], "--dt"),
    (SIMULATE + ["--dt", "inf"], "--dt"),
    (SIMULATE + ["--dt", "1e308"], "--dt"),
    (SIMULATE + ["--modes", "0"], "--modes"),
    (SIMULATE + ["--elements", "0"], "--elements"),
    (STABILITY + ["--amplitude", "0"], "--amplitude"),
    (STABILITY + ["--amplitude", "nan"], "--amplitude"),
    (STABILITY + ["--amplitude", "inf"], "--amplitude"),
    (STABILITY + ["--amplitude", "-1e308"], "--amplitude"),
    (STABILITY + ["--dt", "nan"], "--dt"),
    (STABILITY + ["--dt", "0"], "--dt"),
    (STABILITY + ["--dt", "1e308"], "--dt"),
    (STABILITY + ["--modes", "0"], "--modes"),
    (["sweep", "case.toml", "--vary", "system.T0", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "nope.x=1,2", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=1:2", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=1:2:0", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=1:2:x", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=1:2:3:4", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=nan:1:2", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=a,b", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "solver.modes=a,b", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "solver.modes=1.5,2", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "solver.modes=1e400,2", "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "system.T0=1,2", "--vary", "system.T0=3",
      "--out", "w.nc"], "--vary"),
    (["sweep", "case.toml", "--vary", "excitation.amplitude=1,2",
      "--vary", "initial.amplitude=1,2", "--out", "w.nc"], "--vary|amplitude"),
    (["sweep", "case.toml", "--vary", "system.T0=1,2", "--out", "w.csv"], "--out"),
    (["sweep", "case.toml", "--vary", "system.T0=1,2", "--out", ""], "--out"),
    (["sweep", "case.toml", "--vary", "system.T0=1,2", "--workers", "0", "--out", "w.nc"],
     "--workers"),
    (["sweep", "case.toml", "--vary", "system.T0=1e4,2e4", "--scheduler", "not a url",
      "--out", "w.nc"], "--scheduler"),
    (["sweep", "case.toml", "--vary", "system.T0=1e4,2e4", "--scheduler", "tcp://",
      "--out", "w.nc"], "--scheduler"),
    (PROFILE[:2] + ["--out", ""], "--out"),
    (FREQ[:-1] + [""], "--out"),
    (SIMULATE[:2] + ["--out", ""], "--out"),
    (STABILITY[:2] + ["--out", ""], "--out"),
    (["report", "case.toml", "--out", ""], "--out"),
    (PROFILE + ["--plot", ""], "--plot"),
]


def _opt_id(args, name):
    i = [k for k, a in enumerate(args) if a == name.split("|")[0]]
    tail = args[i[-1] + 1] if i and i[-1] + 1 < len(args) else ""
    extra = " ".join(a for a in args[2:] if a.startswith("--") and a != name.split("|")[0]
                     and a not in ("--out", "--lengths", "--modes", "--vary"))
    return f"{args[0]} {name.split('|')[0]}={tail!r}" + (f" ({extra})" if extra else "")


@pytest.mark.parametrize("args, name", OPTION_CASES, ids=[_opt_id(a, n) for a, n in OPTION_CASES])
def test_option_value(cli_main, tmp_path, args, name):
    out, before, after = _run(cli_main, tmp_path, TINY, args, timeout=25)
    user_error(out, name, before=before, after=after)


def test_accel_nan_is_reported_as_nan(cli_main, tmp_path):
    out, before, after = _run(cli_main, tmp_path, TINY, FREQ + ["--accel", "nan"])
    user_error(out, "--accel", "nan", before=before, after=after)
    assert "= inf" not in out.text, out.text


@pytest.mark.parametrize("args", [
    SIMULATE + ["--method", "direct", "--formulation", "paper"],
    SIMULATE + ["--method", "direct", "--basis", "amm"],
    SIMULATE + ["--formulation", "paper", "--basis", "amm"],
    SIMULATE + ["--elements", "4"],
    SIMULATE + ["--order", "3"],
    FREQ + ["--crossings", "c.csv"],
    FREQ + ["--derivatives"],
    FREQ + ["--no-frozen-acceleration"],
    FREQ[:2] + ["--modes", "2", "--out", "f.csv", "--accel", "0.5"],
    FREQ + ["--constant-tension", "top", "--method", "exact"],
], ids=["direct+formulation", "direct+basis", "paper+amm", "modal+elements", "modal+order",
        "lengths+crossings", "lengths+derivatives", "lengths+no-frozen-acceleration",
        "motion+accel", "exact+constant-tension"])
def test_ignored_option_is_refused_or_said(cli_main, tmp_path, args):
    out, _, _ = _run(cli_main, tmp_path, TINY, args)
    clean(out)
    if out.exit_code == 0:
        low = out.text.lower()
        assert "ignor" in low or "not used" in low, f"an option was silently ignored\n{out.text}"


# ----------------------------------------------------------------------------
# 5. the format follows the file extension, every output option
# ----------------------------------------------------------------------------
FORMATS = [
    (["profile", "case.toml", "--out", "{p}"], ["p.nc", "p.png", "p.svg"]),
    (["profile", "case.toml", "--out", "p.csv", "--plot", "{p}"],
     ["p.xyz", "p.csv", "p.nc", "p.png", "p.svg", "p.pdf"]),
    (["frequencies", "case.toml", "--lengths", "5:390:50", "--modes", "2", "--out", "{p}"],
     ["f.nc", "f.png"]),
    (["frequencies", "case.toml", "--lengths", "5:390:50", "--modes", "2", "--out", "f.csv",
      "--plot", "{p}"], ["f.xyz", "f.csv", "f.nc", "f.png"]),
    (["frequencies", "case.toml", "--lengths", "5:390:50", "--modes", "2", "--rail",
      "--out", "f.csv", "--plot", "{p}"], ["f.xyz", "f.svg"]),
    (["frequencies", "case.toml", "--modes", "2", "--out", "f.csv", "--plot", "{p}"],
     ["f.xyz", "f.nc"]),
    (["frequencies", "case.toml", "--modes", "2", "--out", "f.csv", "--crossings", "{p}"],
     ["c.nc", "c.png", "c.csv"]),
    (["simulate", "case.toml", "--out", "{p}"], ["r.csv", "r.png", "r.nc"]),
    (["simulate", "case.toml", "--csv", "--out", "{p}"], ["r.csv"]),
    (["stability", "case.toml", "--out", "{p}"], ["s.nc", "s.png", "s.csv"]),
    (["sweep", "case.toml", "--vary", "system.T0=1e4,2e4", "--out", "{p}"], ["w.csv", "w.png"]),
]
def _fmt_id(args, p):
    flags = " ".join(a for a in args if a in ("--rail", "--csv"))
    motion = "" if "--lengths" in args or args[0] != "frequencies" else " (motion)"
    return f"{args[0]} {args[args.index('{p}') - 1]}={p}" + (f" {flags}" if flags else "") + motion


FORMAT_CASES = [pytest.param([a.replace("{p}", p) for a in args], p,
                             id=_fmt_id(args, p))
                for args, paths in FORMATS for p in paths]


@pytest.mark.parametrize("args, path", FORMAT_CASES)
def test_format_follows_extension(cli_main, tmp_path, args, path):
    out, before, after = _run(cli_main, tmp_path, TINY, args, timeout=25)
    clean(out)
    suffix = "." + path.rsplit(".", 1)[-1]
    if out.exit_code == 0:
        assert (tmp_path / path).is_file(), f"{path} was not written\n{out.describe()}"
        assert looks_like(tmp_path / path, suffix), \
            f"{path} does not hold {suffix} data: {(tmp_path / path).read_bytes()[:16]!r}"
    else:
        user_error(out, path + "|--out|--plot|--crossings", before=before, after=after)


# ----------------------------------------------------------------------------
# 6. non-finite results are errors
# ----------------------------------------------------------------------------
NONFINITE = [
    pytest.param({"excitation.amplitude": 1e200}, SIMULATE, id="excitation.amplitude=1e200"),
    pytest.param({"excitation.amplitude": 1e200}, STABILITY[:2] + ["--out", "s.csv"],
                 id="stability excitation.amplitude=1e200"),
    pytest.param({"excitation.amplitude": 1e200}, ["report", "case.toml", "--out", "rep"],
                 id="report excitation.amplitude=1e200"),
    pytest.param({"excitation.amplitude": 1e300, "excitation.frequency": 1e10}, SIMULATE,
                 id="excitation.frequency=1e10,amplitude=1e300"),
    pytest.param({"excitation": {"kind": "sines", "amplitudes": [1e200, 1e200],
                                 "frequencies": [3.0, 5.0]}}, SIMULATE,
                 id="excitation.amplitudes=[1e200,1e200]"),
    pytest.param({"initial": {"kind": "sine", "amplitude": 1e200}}, SIMULATE,
                 id="initial.amplitude=1e200"),
    pytest.param({}, STABILITY + ["--amplitude", "1e200"], id="stability --amplitude=1e200"),
    pytest.param({}, STABILITY + ["--amplitude", "1e308"], id="stability --amplitude=1e308"),
]


@pytest.mark.parametrize("overrides, args", NONFINITE)
def test_nonfinite_result_is_an_error(cli_main, tmp_path, overrides, args):
    out, before, after = _run(cli_main, tmp_path, case_with(overrides), args, timeout=25)
    no_traceback(out)
    assert out.exit_code in (1, 2), f"non-finite result accepted\n{out.describe()}"
    d = diff(before, after)
    assert not d, f"a failed run left output: {d}"
