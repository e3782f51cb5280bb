"""Whole numbers of hundreds of digits, in a case file or on the command line.

TOML and click read them as exact Python integers; anything that turns one into a float
overflowed deep inside numpy or the size budget ("internal error", exit 1).  The contract:
exit 2, one message naming the key or option, no traceback, nothing created.
"""

from __future__ import annotations

import pytest

from ._support import SIMULATE, TINY, case_with, clean, invoke, snapshot, user_error, write_case

pytestmark = pytest.mark.hostile

HUGE = 10**400


@pytest.mark.parametrize("key", ["system.m1", "system.L", "motion.v_max", "solver.modes",
                                 "solver.elements", "output.field_points",
                                 "excitation.amplitude", "solver.dt"])
def test_a_huge_integer_in_the_case_file(cli_main, tmp_path, key):
    over = {key: HUGE}
    if key == "solver.elements":
        over["solver.method"] = "direct"
        over["solver.modes"] = 2
    write_case(tmp_path / "case.toml", case_with(over))
    before = snapshot(tmp_path)
    out = invoke(cli_main, SIMULATE, tmp_path)
    user_error(out, key, before=before, after=snapshot(tmp_path))
    assert "401-digit" in out.text and "0000000000" not in out.text


def test_a_huge_guide_count(cli_main, tmp_path):
    data = case_with({"guides": {"count": HUGE, "T0": 3.0e4, "rho2": 1.0}})
    for k in ("rho2", "T0"):
        data["system"].pop(k)
    write_case(tmp_path / "case.toml", data)
    before = snapshot(tmp_path)
    out = invoke(cli_main, SIMULATE, tmp_path)
    user_error(out, "guides.count", before=before, after=snapshot(tmp_path))


@pytest.mark.parametrize("args, option", [
    (SIMULATE + ["--modes", str(HUGE)], "--modes"),
    (SIMULATE + ["--method", "direct", "--elements", str(HUGE)], "--elements"),
    (["frequencies", "case.toml", "--modes", str(HUGE), "--out", "f.csv"], "--modes"),
], ids=["simulate --modes", "simulate --elements", "frequencies --modes"])
def test_a_huge_integer_option(cli_main, tmp_path, args, option):
    write_case(tmp_path / "case.toml", TINY)
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path)
    user_error(out, option, before=before, after=snapshot(tmp_path))


def test_modes_auto_in_capitals_as_the_help_shows_it(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    out = invoke(cli_main, SIMULATE + ["--modes", "AUTO"], tmp_path, timeout=120)
    clean(out, allowed=(0,))


@pytest.mark.parametrize("table", ["motion", "excitation"])
def test_a_nul_character_in_a_table_path(cli_main, tmp_path, table):
    body = ({"profile": "table", "file": "NUL"} if table == "motion"
            else {"kind": "table", "file": "NUL"})
    write_case(tmp_path / "case.toml", case_with({table: body}))
    text = (tmp_path / "case.toml").read_text().replace('"NUL"', '"a\\u0000b.csv"')
    (tmp_path / "case.toml").write_text(text)  # TOML's escape of the NUL character
    before = snapshot(tmp_path)
    out = invoke(cli_main, SIMULATE, tmp_path)
    user_error(out, f"{table}.file", before=before, after=snapshot(tmp_path))


def _no_cross_validation() -> None:
    """In the forked child: a smoothing spline asked to choose its own smoothing (``lam`` =
    None, the cross-validation) raises instead of running."""
    import scipy.interpolate as si

    real = si.make_smoothing_spline

    def guarded(x, y, w=None, lam=None, **kw):
        if lam is None:
            raise AssertionError(f"the cross-validation ran on {len(x)} rows")
        return real(x, y, w=w, lam=lam, **kw)

    si.make_smoothing_spline = guarded


def test_a_table_too_long_to_smooth_by_cross_validation_is_refused_up_front(cli_main,
                                                                             tmp_path):
    """A 30 000-row motion table without `motion.smoothing` would spend ~14 s in the
    spline's cross-validation (100 000 rows: 47 s) before anything is shown: refused up
    front -- the cross-validation is never started (counted by the guard, not timed) --
    naming the key; with a smoothing given it runs."""
    import numpy as np

    t = np.linspace(0.0, 30.0, 30001)
    lengths = 100.0 + 10.0 * (1.0 - np.cos(np.pi * t / 30.0)) / 2.0
    np.savetxt(tmp_path / "m.csv", np.c_[t, lengths], delimiter=",")
    write_case(tmp_path / "case.toml", case_with({"motion": {"profile": "table",
                                                             "file": "m.csv"}}))
    before = snapshot(tmp_path)
    out = invoke(cli_main, ["profile", "case.toml", "--out", "p.csv"], tmp_path,
                 patch=_no_cross_validation)
    user_error(out, "motion.smoothing", before=before, after=snapshot(tmp_path))
    write_case(tmp_path / "case.toml", case_with({"motion": {
        "profile": "table", "file": "m.csv", "smoothing": 0.0}}))
    clean(invoke(cli_main, ["profile", "case.toml", "--out", "p.csv"], tmp_path,
                 patch=_no_cross_validation), (0,))


@pytest.mark.parametrize("kw", [dict(method="direct", elements=1e300), dict(modes=1e300),
                                dict(method="direct", order=1e20)])
def test_a_huge_whole_number_given_as_a_float_from_python(kw):
    import hoistsim as hs

    with pytest.raises(hs.ParameterError, match=r"is beyond any model"):
        hs.SolverSettings(**kw)
