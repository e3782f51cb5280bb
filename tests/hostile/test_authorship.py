"""Authorship that content cannot forge (docs/reliability.md §1.1): a command replaces or
removes an existing path without --overwrite only when the ledger proves it wrote that exact
path with the same command and that it is unchanged since; staging folders are recognised
by the record made when they were created, never by their name."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ._support import (
    FREQ_T,
    PROFILE,
    SIMULATE,
    TINY,
    case_with,
    clean,
    invoke,
    snapshot,
    user_error,
    write_case,
)


def test_a_hand_written_csv_with_our_header_is_kept(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "p.csv").write_text("time,length,velocity,acceleration\n0,5,0,0\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, PROFILE, tmp_path)
    user_error(out, "--out", "--overwrite", before=before, after=snapshot(tmp_path))


def test_a_users_svg_that_names_hoistsim_is_kept(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "f.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg"><metadata>'
                                    "Creator: hoistsim frequencies</metadata></svg>\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, FREQ_T + ["--plot", "f.svg"], tmp_path, timeout=40)
    user_error(out, "--plot", "--overwrite", before=before, after=snapshot(tmp_path))


def test_a_folder_with_a_copied_marker_is_not_ours(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / ".hoistsim").write_text(json.dumps({"report": ["report.html"]}) + "\n")
    (rep / "report.html").write_text("<p>my own notes</p>\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, ["report", "case.toml", "--out", "rep"], tmp_path, timeout=60)
    user_error(out, "--out", "--overwrite", before=before, after=snapshot(tmp_path))


def test_a_users_folder_named_like_a_stale_staging_folder_is_kept(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    dead = _dead_pid()
    thesis = tmp_path / f".hs-{dead}-abcd.tmp"
    thesis.mkdir()
    (thesis / "thesis.tex").write_text("\\chapter{Rope guides}\n")
    (thesis / ".hoistsim-staging").write_text(f"{dead}\n")  # even with the old mark
    out = invoke(cli_main, PROFILE, tmp_path)
    clean(out, (0,))
    assert (thesis / "thesis.tex").read_text() == "\\chapter{Rope guides}\n"


def test_a_recorded_stale_staging_folder_is_removed(cli_main, tmp_path):
    """A staging folder the ledger recorded for a process that died is cleaned up."""
    from hoistsim.app.outputs import ledger

    write_case(tmp_path / "case.toml", TINY)
    stale = tmp_path / f".hs-{_dead_pid()}-beef.tmp"
    stale.mkdir()
    (stale / "p.csv").write_text("partial")
    ledger.record_staging(Path(os.path.realpath(stale)))
    rec = ledger._record_path(Path(os.path.realpath(stale)), "staging")
    data = json.loads(rec.read_text())
    data["pid"] = _dead_pid()
    rec.write_text(json.dumps(data))
    out = invoke(cli_main, PROFILE, tmp_path)
    clean(out, (0,))
    assert not stale.exists()


def test_an_output_of_another_command_is_not_replaced(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    clean(invoke(cli_main, ["profile", "case.toml", "--out", "f.csv"], tmp_path), (0,))
    before = snapshot(tmp_path)
    out = invoke(cli_main, FREQ_T, tmp_path, timeout=40)
    user_error(out, "--out", "--overwrite", before=before, after=snapshot(tmp_path))


def test_our_netcdf_changed_since_is_kept(cli_main, tmp_path):
    import netCDF4

    write_case(tmp_path / "case.toml", TINY)
    clean(invoke(cli_main, SIMULATE, tmp_path, timeout=40), (0,))
    with netCDF4.Dataset(tmp_path / "r.nc", "a") as ds:
        ds.setncattr("reviewed_by", "me")
    before = snapshot(tmp_path)
    out = invoke(cli_main, SIMULATE, tmp_path, timeout=40)
    user_error(out, "--out", "--overwrite", before=before, after=snapshot(tmp_path))
    # and with --overwrite it is replaced, as asked
    clean(invoke(cli_main, SIMULATE + ["--overwrite"], tmp_path, timeout=40), (0,))


def test_a_forged_netcdf_attribute_proves_nothing(cli_main, tmp_path):
    import netCDF4

    write_case(tmp_path / "case.toml", TINY)
    with netCDF4.Dataset(tmp_path / "r.nc", "w") as ds:
        ds.setncattr("hoistsim_command", "simulate")
        ds.setncattr("title", "my measurements")
    before = snapshot(tmp_path)
    out = invoke(cli_main, SIMULATE, tmp_path, timeout=40)
    user_error(out, "--out", "--overwrite", before=before, after=snapshot(tmp_path))


def test_a_copied_store_marker_is_not_ours_even_with_overwrite(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    store = tmp_path / "w.zarr"
    store.mkdir()
    (store / ".hoistsim").write_text('{"zarr": []}\n')
    (store / "data.txt").write_text("mine\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, ["sweep", "case.toml", "--workers", "1", "--no-progress", "--vary",
                            "system.T0=1e4,2e4", "--out", "w.zarr", "--overwrite"], tmp_path,
                 timeout=120)
    user_error(out, "--out", before=before, after=snapshot(tmp_path))


def test_a_file_that_appears_while_the_command_runs_is_kept(tmp_path):
    """Two writers of one path: what appears after the checks, before the commit, is
    neither ours nor replaced (the commit checks again under the ledger's lock)."""
    from hoistsim.app.outputs import Outputs, write_csv
    from hoistsim.errors import ParameterError

    target = tmp_path / "t.csv"
    with pytest.raises(ParameterError, match="created or changed by another program"):
        with Outputs("profile") as plan:
            plan.file("--out", target, "csv")
            plan.ready()
            write_csv(plan["--out"], ["a"], [[1.0]])
            target.write_text("the other writer's\n")  # after ready(), before the commit
    assert target.read_text() == "the other writer's\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]


def test_concurrent_commands_on_one_output_never_replace_a_users_file(hoistsim_cmd,
                                                                      tmp_path):
    """Four commands at once on one output, from a clean start: each ends complete or
    refused, and the one file left is one of theirs, proven by the ledger."""
    write_case(tmp_path / "case.toml", TINY)
    procs = [subprocess.Popen(hoistsim_cmd + PROFILE, cwd=tmp_path, stderr=subprocess.PIPE,
                              stdout=subprocess.DEVNULL, text=True) for _ in range(4)]
    codes = [p.wait(timeout=120) for p in procs]
    errs = [p.stderr.read() for p in procs]
    assert all(c in (0, 2) for c in codes) and 0 in codes, errs
    assert all("Traceback" not in e for e in errs), errs
    from hoistsim.app.outputs import ledger

    assert ledger.proves(Path(os.path.realpath(tmp_path / "p.csv")), "profile")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml", "p.csv"]


def test_without_a_state_folder_nothing_is_proven(cli_main, tmp_path, monkeypatch):
    """A ledger that cannot be kept proves nothing: a second run needs --overwrite."""
    blocker = tmp_path / "state-is-a-file"
    blocker.write_text("not a folder\n")
    monkeypatch.setenv("HOISTSIM_STATE_DIR", str(blocker))
    write_case(tmp_path / "case.toml", case_with({}))
    clean(invoke(cli_main, PROFILE, tmp_path), (0,))
    before = snapshot(tmp_path)
    out = invoke(cli_main, PROFILE, tmp_path)
    user_error(out, "--overwrite", before=before, after=snapshot(tmp_path))
    clean(invoke(cli_main, PROFILE + ["--overwrite"], tmp_path), (0,))


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_a_folder_output_records_only_the_files_it_wrote(tmp_path):
    """Writing into an existing folder makes the ledger prove what the command wrote
    there, never the user's files beside it (nor anything when it wrote nothing)."""
    from hoistsim.app.outputs import Outputs, ledger

    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / "mine.txt").write_text("my notes\n")
    real = Path(os.path.realpath(figs))
    for names, write in ((["a.png"], True), (["b.png"], False)):
        with Outputs("simulate") as plan:
            plan.folder("--plot", figs, names)
            plan.ready()
            staged = plan["--plot"]
            if write:
                for n in names:
                    (staged / n).write_bytes(b"\x89PNG")
        assert not ledger.proves(real / "mine.txt", "simulate")
    assert ledger.proves(real / "a.png", "simulate")
    assert not (figs / "b.png").exists()
    assert (figs / "mine.txt").read_text() == "my notes\n"
