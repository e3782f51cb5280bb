"""The documentation site (docs/index.md): its reference is generated from the code and
complete, every command of the tutorial and the how-to guides runs, and the site builds
with warnings as errors."""

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from hoistsim.app.casefile import _ARRAYS, SCHEMA
from hoistsim.app.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))

import hoistsim_reference as reference  # noqa: E402


def _rows(markdown: str, heading: str) -> list[list[str]]:
    """The rows of the table under ``## heading`` (cells stripped, header rows dropped)."""
    part = markdown.split(f"## {heading}\n", 1)[1].split("\n## ", 1)[0]
    rows = [[c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            for line in part.splitlines() if line.startswith("|")]
    return rows[2:]


def test_every_case_file_key_is_in_the_reference_with_its_unit_default_and_range():
    page = reference.keys_markdown()
    for table, keys in SCHEMA.items():
        head = f"`[[{table}]]`" if table in _ARRAYS else f"`[{table}]`"
        rows = {r[0].strip("`"): r for r in _rows(page, head)}
        assert set(rows) == set(keys), table
        for name, spec in keys.items():
            _, kind, unit, default, span, meaning = rows[name]
            assert unit == spec.unit.replace("|", "\\|")
            assert (default == "required") == spec.required, (table, name)
            if spec.bounds is not None:
                lo, hi = spec.bounds
                assert (f"{hi:g}" in span) and (lo == -hi or f"{lo:g}" in span), (name, span)
            else:
                assert span == ""
            assert spec.help.split(";")[0][:20].replace("|", "\\|") in meaning


def test_every_command_and_option_is_in_the_reference():
    import click

    page = reference.cli_markdown()
    ctx = click.Context(main, info_name="hoistsim")
    for name in main.list_commands(ctx):
        cmd = main.get_command(ctx, name)
        assert f"## hoistsim {name}\n" in page
        part = page.split(f"## hoistsim {name}\n", 1)[1].split("\n## ", 1)[0]
        for p in cmd.params:
            if isinstance(p, click.Option) and not p.hidden:
                assert p.opts[0] in part, (name, p.opts[0])


def test_every_output_variable_is_in_the_reference():
    from hoistsim.analysis.variables import VARIABLES

    page = reference.variables_markdown()
    for v in VARIABLES.values():
        assert f"| `{v.name}` |" in page and v.units.replace("|", "\\|") in page


def _commands(page: Path) -> list[str]:
    """The ``$ hoistsim ...`` lines of the console blocks of ``page``."""
    text = page.read_text(encoding="utf-8")
    out = []
    for block in re.findall(r"```console\n(.*?)```", text, flags=re.S):
        out += [ln[2:].strip() for ln in block.splitlines()
                if ln.startswith("$ hoistsim ") or ln.startswith("$ python examples/")]
    return out


PAGES = [DOCS / "tutorial.md", *sorted((DOCS / "howto").glob("*.md"))]
COMMANDS = [(p.name, c) for p in PAGES for c in _commands(p)]


def test_the_guides_have_commands():
    names = {p for p, _ in COMMANDS}
    assert {"tutorial.md", "clearance.md", "sweep.md", "design.md", "two-conveyances.md",
            "measured-loads.md", "dask-cluster.md", "accuracy.md", "verify.md",
            "notebook.md"} <= names


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A folder as a new user has it: a copy of examples/, where every command runs in
    the order of its page."""
    d = tmp_path_factory.mktemp("guide")
    shutil.copytree(ROOT / "examples", d / "examples")
    return d


#: commands another test runs already, the same command line (not run twice)
ELSEWHERE = {
    "hoistsim paper --out paper": ("tests/test_examples_and_reports.py",
                                   "test_paper_command_reproduces_the_figures_and_claims",
                                   '["paper", "--out", str(out)]'),
    "python examples/api_tour.py": ("tests/test_examples_and_reports.py",
                                    "test_api_tour_example_runs", '"api_tour.py"'),
}


def test_the_commands_run_elsewhere_are_run_there():
    for command, (path, name, snippet) in ELSEWHERE.items():
        text = (ROOT / path).read_text(encoding="utf-8")
        body = text.split(f"def {name}(", 1)[1].split("\ndef ", 1)[0]
        assert snippet in body, (command, path, name)
        assert any(c == command for _, c in COMMANDS)


@pytest.mark.slow
@pytest.mark.parametrize("page, command", [pc for pc in COMMANDS if pc[1] not in ELSEWHERE],
                         ids=[f"{p}: {c[:50]}" for p, c in COMMANDS if c not in ELSEWHERE])
def test_every_command_of_the_guides_runs(workdir, page, command, monkeypatch):
    monkeypatch.chdir(workdir)
    args = shlex.split(command)
    if args[0] == "python":
        r = subprocess.run([sys.executable, *args[1:]], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr[-2000:]
        return
    r = CliRunner().invoke(main, args[1:] + ["--overwrite"] if "--overwrite" not in args
                           and args[1] not in ("verify",) else args[1:])
    expected = (0, 1) if args[1] == "clearance" else (0,)
    assert r.exit_code in expected, r.output[-3000:]
    assert "Traceback" not in r.output and "this is a bug" not in r.output


@pytest.mark.slow
def test_the_site_builds_with_warnings_as_errors(tmp_path):
    """Every page, toctree, cross-reference and the API's docstrings, with warnings as
    errors; the gallery's scripts are not run here (docs/conf.py: HOISTSIM_DOCS_GALLERY=0;
    the full build runs them, in about a minute)."""
    pytest.importorskip("sphinx")
    pytest.importorskip("myst_parser")
    pytest.importorskip("sphinx_gallery")
    import os

    env = dict(os.environ, HOISTSIM_DOCS_GALLERY="0")
    r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                        "html", "-d", str(tmp_path / "doctrees"), str(DOCS),
                        str(tmp_path / "html")], capture_output=True, text=True, env=env,
                       timeout=600)
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
    index = (tmp_path / "html" / "index.html").read_text(encoding="utf-8")
    for part in ("tutorial.html", "howto/index.html", "explanation.html",
                 "reference/index.html"):
        assert part in index
    keys = (tmp_path / "html" / "reference" / "case-file.html").read_text(encoding="utf-8")
    assert "clearance_between" in keys and "travel_sum" in keys
