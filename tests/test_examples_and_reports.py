"""The documentation example runs; the paper and case reports hold what they promise."""

import re
import runpy
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from hoistsim.app.cli import main
from hoistsim.app.report import PAPER_CASE

from .conftest import PAPER_TOML, ROOT


@pytest.mark.slow
def test_api_tour_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["api_tour.py", str(tmp_path)])
    runpy.run_path(str(ROOT / "examples" / "api_tour.py"), run_name="__main__")
    text = capsys.readouterr().out
    assert "mode 2 crosses 3.142 rad/s" in text and "lowering:" in text
    diff = float(text.split("modal and direct differ by ")[1].split(" %")[0])
    assert diff < 0.1  # measured 0.02 % (printed to 0.01 %)
    assert (tmp_path / "tour.nc").exists() and (tmp_path / "energy.png").exists()


@pytest.mark.slow
def test_paper_command_reproduces_the_figures_and_claims(tmp_path):
    out = tmp_path / "paper"
    r = CliRunner().invoke(main, ["paper", "--out", str(out)])
    assert r.exit_code == 0, r.output
    for k in range(2, 9):
        for ext in ("png", "svg", "csv", "nc"):
            assert (out / f"fig{k}.{ext}").exists(), (k, ext)
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 8  # self-contained
    assert "Where hoistsim departs from the printed equations" in html
    assert html.count(">reproduced") == 8 and html.count(">differs") == 1
    # at the defaults every run meets rtol: no claim is marked, no accuracy warning; the
    # paper's own 20 modes are shown beside them as a comparison that says what it is
    assert "unreliable" not in html and "UNRELIABLE" not in r.stdout
    assert "warning" not in r.stderr
    assert html.count(">comparison") == 1 and (out / "simulate_20_modes.nc").exists()
    found = re.search(r"comparison  For comparison, the paper's own setting: 20 modes.*\n.*"
                      r"differs from the default answer by ([0-9.e-]+) of max\|Y\|; its own "
                      r"truncation estimate ([0-9.e-]+)", r.stdout)
    assert found, r.stdout
    # the 20-mode answer's own estimate is of the size of its departure from the defaults
    # (measured 0.0084 and 0.0071), both over rtol = 1e-4
    assert 1e-3 < float(found[1]) < 0.05 and 0.3 < float(found[2]) / float(found[1]) < 3
    # the claim's numbers against the trapezoid's closed form, not against its own text: from
    # rest at l0, l = l0 + a t²/2 until v_max, then l0 + v²/2a + v (t − v/a)
    toml = tomllib.loads(PAPER_CASE.read_text())  # the case the command runs
    mo, dt = toml["motion"], toml["solver"]["dt"]
    v, a, l0 = mo["v_max"], mo["a_max"], mo["l_start"]
    assert 30.0 - l0 > v**2 / (2 * a)  # 30 m is reached at full speed
    t30 = v / a + (30.0 - l0 - v**2 / (2 * a)) / v  # 8.1667 s
    first = np.ceil(t30 / dt - 1e-9) * dt  # the first sample with 30 m paid out: 8.17 s
    found = re.search(r"first defined at t = ([0-9.]+) s \(l = 30 m at ([0-9.]+) s\)", r.stdout)
    assert found, r.stdout
    assert float(found[1]) == pytest.approx(first, abs=0.005)
    assert float(found[2]) == pytest.approx(t30, abs=5e-4)
    f3 = np.loadtxt(out / "fig3.csv", delimiter=",", skiprows=1)
    assert f3.shape[1] == 1 + 3 * 6
    ds = xr.open_dataset(out / "fig8.nc")
    assert list(ds["direction"].values) == ["lowering", "hoisting"]
    ds.close()


@pytest.mark.slow
def test_case_report(tmp_path):
    case = tmp_path / "short.toml"
    case.write_text(Path(PAPER_TOML).read_text().replace("dt = 0.01", "dt = 0.02\nt_end = 30.0")
                    .replace("modes = 20", "modes = 8"))
    r = CliRunner().invoke(main, ["report", str(case), "--out", str(tmp_path / "rep")])
    assert r.exit_code == 0, r.output
    html = (tmp_path / "rep" / "report.html").read_text()
    for words in ("largest sway of the conveyance", "resonance crossings", "stability"):
        assert words in html
    for name in ("frequencies", "response", "envelope", "energy", "stability"):
        assert (tmp_path / "rep" / f"{name}.png").exists()
    assert "largest sway of the conveyance" in r.stdout
