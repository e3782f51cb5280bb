"""Output paths, continued: folders named `.`/`..`, look-alike CSV headers, FIFOs and
devices at an output path, and every table a case names being an input.

Expectations are the contract (docs/reliability.md §1, §2), not today's behaviour.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from ._support import (
    FREQ_T,
    PROFILE,
    SIMULATE,
    STABILITY,
    TINY,
    case_with,
    clean,
    invoke,
    no_traceback,
    snapshot,
    temporaries,
    user_error,
    write_case,
)

pytestmark = pytest.mark.hostile

FREQ_L = ["frequencies", "case.toml", "--lengths", "5:20:5", "--modes", "2", "--out", "f.csv"]
SWEEP = ["sweep", "case.toml", "--workers", "1", "--no-progress", "--vary",
         "system.T0=1e4,2e4"]
SHAFT = case_with({"shaft": {"clearance_x": 1.0}})


def _tree(root: Path) -> None:
    """w/notes.txt, w/sub/{case.toml, notes.txt, fig5.png}: a user's folders."""
    (root / "w" / "sub").mkdir(parents=True)
    (root / "w" / "notes.txt").write_text("A\n")
    (root / "w" / "sub" / "notes.txt").write_text("B\n")
    (root / "w" / "sub" / "fig5.png").write_text("mine\n")
    (root / "w" / "sub" / "cases").mkdir()
    (root / "w" / "sub" / "cases" / "old.toml").write_text("# mine\n")
    write_case(root / "w" / "sub" / "case.toml", SHAFT)


# ----------------------------------------------------------------------------
# 1. a folder output named `.`, `..`, `cases/..` or the case's own folder
# ----------------------------------------------------------------------------
DOTS = {
    "simulate --plot ..": (SIMULATE + ["--plot", ".."], "--plot"),
    "simulate --plot .": (SIMULATE + ["--plot", "."], "--plot"),
    "simulate --plot cases/..": (SIMULATE + ["--plot", "cases/.."], "--plot"),
    "simulate --plot ../sub": (SIMULATE + ["--plot", "../sub"], "--plot"),
    "stability --plot ..": (STABILITY + ["--plot", ".."], "--plot"),
    "report --out cases/..": (["report", "case.toml", "--out", "cases/.."], "--out"),
    "report --out .": (["report", "case.toml", "--out", "."], "--out"),
    "report --out ..": (["report", "case.toml", "--out", ".."], "--out"),
    "paper --out ..": (["paper", "--out", ".."], "--out"),
    "paper --out cases": (["paper", "--out", "cases"], "--out"),
    "sweep --plot ..": (SWEEP + ["--out", "w.nc", "--plot", ".."], "--plot"),
    "sweep --out x.zarr/..": (SWEEP + ["--out", "x.zarr/.."], "--out"),
    "profile --plot ..": (PROFILE + ["--plot", ".."], "--plot"),
    "profile --out cases/..": (["profile", "case.toml", "--out", "cases/.."], "--out"),
    "frequencies --crossings .": (FREQ_T + ["--crossings", "."], "--crossings"),
    "clearance --out ..": (["clearance", "case.toml", "--out", ".."], "--out"),
}


#: what each command writes into its folder output (paper and report: their own files, and
#: the paper's figures are named by it)
WRITES_INTO = {"--plot": ("fig5.png", "fig6.png", "fig7.png", "fig8.png",
                          "sweep_max_mass_displacement.png")}


@pytest.mark.parametrize("overwrite", [False, True], ids=["", "--overwrite"])
@pytest.mark.parametrize("name", list(DOTS))
def test_folder_named_dot_or_dotdot_keeps_every_user_file(cli_main, tmp_path, name,
                                                          overwrite):
    """`.`, `..` and `cases/..` are the folders they name (before: `Path('..').name` made the
    staging folder's `stage/..` the real folder, and its commit moved the case, the user's
    notes and the result one level up).  Nothing but the command's own files may change;
    without --overwrite none of the user's files, with it only the files of the same name
    as an output; no staging folder is left behind."""
    args, opt = DOTS[name]
    _tree(tmp_path)
    before = snapshot(tmp_path)
    out = invoke(cli_main, args + (["--overwrite"] if overwrite else []),
                 tmp_path / "w" / "sub", timeout=40)
    no_traceback(out)
    after = snapshot(tmp_path)
    assert out.exit_code in (0, 2), out.describe()
    assert not temporaries(tmp_path), temporaries(tmp_path)
    removed = sorted(set(before) - set(after))
    assert not removed, (removed, out.describe())
    changed = sorted(k for k in before if before[k] != after[k])
    if not overwrite or out.exit_code == 2:
        assert not [k for k in changed if not k.endswith((".hoistsim",))] or \
            all(Path(k).name in WRITES_INTO.get(opt, ()) for k in changed), changed
        if not overwrite:
            assert not [k for k in changed if Path(k).name == "fig5.png"], changed
    else:  # --overwrite replaces an output's namesake, nothing else of the user's
        assert all(k.endswith(".hoistsim") or Path(k).name in WRITES_INTO.get(opt, ())
                   or Path(k).suffix in (".csv", ".nc", ".png", ".html", ".md")
                   and Path(k).name not in ("notes.txt", "case.toml", "old.toml")
                   for k in changed), changed
    for keep in ("w/notes.txt", "w/sub/notes.txt", "w/sub/case.toml",
                 "w/sub/cases/old.toml"):
        assert before[keep] == after[keep], keep
    if out.exit_code == 0 and opt == "--plot" and name == "simulate --plot ..":
        assert (tmp_path / "w" / "fig5.png").is_file()  # in the folder `..` names


def test_a_new_folder_through_dotdot_is_written(cli_main, tmp_path):
    _tree(tmp_path)
    out = invoke(cli_main, SIMULATE + ["--plot", "cases/../figs"], tmp_path / "w" / "sub")
    clean(out, (0,))
    sub = tmp_path / "w" / "sub"
    assert (sub / "figs" / "fig5.png").is_file() and (sub / "r.nc").is_file()
    assert (sub / "fig5.png").read_text() == "mine\n"
    assert not temporaries(tmp_path), temporaries(tmp_path)


def test_an_empty_folder_and_our_own_folder_are_written(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "figs").mkdir()
    for _ in range(2):  # an empty folder of the user's, then our own result in it
        out = invoke(cli_main, SIMULATE + ["--plot", "figs"], tmp_path)
        clean(out, (0,))
    assert (tmp_path / "figs" / "fig5.png").is_file()
    assert not temporaries(tmp_path), temporaries(tmp_path)


# ----------------------------------------------------------------------------
# 2. a user's CSV whose header merely begins like one of ours
# ----------------------------------------------------------------------------
LOOKALIKE = {
    "frequencies --out (motion)": (FREQ_T[:-1] + ["log.csv"], "log.csv",
                                   "time,length,operator_notes"),
    "frequencies --out (motion, omega_1 and more)": (FREQ_T[:-1] + ["log.csv"], "log.csv",
                                                     "time,length,omega_1,notes"),
    "profile --out": (PROFILE[:-1] + ["log.csv"], "log.csv",
                      "time,length,velocity,acceleration,comment"),
    "frequencies --lengths --out": (FREQ_L[:-1] + ["log.csv"], "log.csv",
                                    "length,omega_1_measured_by_me"),
    "frequencies --lengths --out (omega_3 without 2)": (FREQ_L[:-1] + ["log.csv"], "log.csv",
                                                        "length,omega_1,omega_3"),
    "frequencies --crossings": (FREQ_T + ["--crossings", "log.csv"], "log.csv",
                                "mode,frequency,time,who"),
    "stability --out": (STABILITY[:-1] + ["log.csv"], "log.csv",
                        "direction,fraction_energy_rate_negative,energy_start,energy_end,"
                        "verdict,energy_max,work_top_flux,work_jerk,work_guide,"
                        "fraction_energy_rate_paper_negative,reliable,my_remarks"),
    "simulate --csv": (SIMULATE[:2] + ["--out", "log.nc", "--csv"], "log.csv",
                       "time,length,velocity,acceleration,excitation,mass_displacement,mine"),
    "clearance --out": (["clearance", "case.toml", "--out", "log.csv"], "log.csv",
                        "depth,sway_x,sway_y,sway,clearance,margin,inspected_by"),
}


@pytest.mark.parametrize("name", list(LOOKALIKE))
def test_user_csv_that_begins_like_ours_is_kept(cli_main, tmp_path, name):
    args, victim, header = LOOKALIKE[name]
    write_case(tmp_path / "case.toml", SHAFT)
    (tmp_path / victim).write_text(f"{header}\n0,100,x\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path, timeout=40)
    user_error(out, "--overwrite", before=before, after=snapshot(tmp_path))


OURS = {
    "frequencies --lengths, other modes": (FREQ_L[:4] + ["--modes", "3", "--out", "f.csv"],
                                           "f.csv"),
    "frequencies motion, derivatives": (FREQ_T, "f.csv"),
    "profile": (PROFILE, "p.csv"),
    "stability": (STABILITY, "s.csv"),
    "simulate --csv with points above the mass": (SIMULATE + ["--csv"], "r.csv"),
    "frequencies --crossings": (FREQ_T[:-1] + ["g.csv", "--crossings", "f.csv"], "f.csv"),
}


@pytest.mark.parametrize("name", list(OURS))
def test_our_own_csv_is_replaced_and_an_edited_one_kept(cli_main, tmp_path, name):
    """What the ledger proves this command wrote, unchanged, is replaced without
    --overwrite (docs/reliability.md §1.1); the same file edited by hand is not."""
    args, target = OURS[name]
    write_case(tmp_path / "case.toml", TINY)
    clean(invoke(cli_main, args, tmp_path, timeout=40), (0,))
    first = os.stat(tmp_path / target).st_ino
    clean(invoke(cli_main, args, tmp_path, timeout=40), (0,))
    assert os.stat(tmp_path / target).st_ino != first  # replaced, not left alone
    with open(tmp_path / target, "a") as fh:
        fh.write("1,2,my own row\n")
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path, timeout=40)
    user_error(out, "--overwrite", before=before, after=snapshot(tmp_path))


# ----------------------------------------------------------------------------
# 3. a FIFO, a device or a symbolic link at an output path
# ----------------------------------------------------------------------------
SPECIAL = {
    "profile --out": (["profile", "case.toml", "--out", "o/f.csv"], "o/f.csv", "--out"),
    "profile --plot": (PROFILE + ["--plot", "o/f.png"], "o/f.png", "--plot"),
    "simulate --out": (["simulate", "case.toml", "--out", "o/f.nc"], "o/f.nc", "--out"),
    "simulate --csv": (["simulate", "case.toml", "--out", "o/f.nc", "--csv"], "o/f.csv",
                       "--csv"),
    "stability sibling": (["stability", "case.toml", "--out", "o/f.csv"], "o/f.nc", "--out"),
    "frequencies --crossings": (FREQ_T + ["--crossings", "o/f.csv"], "o/f.csv",
                                "--crossings"),
    "clearance --out": (["clearance", "case.toml", "--out", "o/f.nc"], "o/f.nc", "--out"),
    "sweep --out": (SWEEP + ["--out", "o/f.nc"], "o/f.nc", "--out"),
}


@pytest.mark.parametrize("overwrite", [False, True], ids=["", "--overwrite"])
@pytest.mark.parametrize("name", list(SPECIAL))
def test_fifo_at_an_output_path_is_refused(cli_main, tmp_path, name, overwrite):
    args, fifo, opt = SPECIAL[name]
    write_case(tmp_path / "case.toml", SHAFT)
    (tmp_path / "o").mkdir()
    os.mkfifo(tmp_path / fifo)
    before = snapshot(tmp_path)
    out = invoke(cli_main, args + (["--overwrite"] if overwrite else []), tmp_path,
                 timeout=15)
    user_error(out, opt, "regular file", before=before, after=snapshot(tmp_path))


@pytest.mark.parametrize("args, opt", [
    (["profile", "case.toml", "--out", "/dev/null"], "--out"),
    (PROFILE + ["--plot", "/dev/null"], "--plot"),
    (["profile", "case.toml", "--out", "null.csv"], "--out"),
    (["simulate", "case.toml", "--out", "null.nc", "--overwrite"], "--out"),
], ids=["--out /dev/null", "--plot /dev/null", "--out link to /dev/null",
        "--out link to /dev/null --overwrite"])
def test_dev_null_is_refused(cli_main, tmp_path, args, opt):
    write_case(tmp_path / "case.toml", TINY)
    os.symlink("/dev/null", tmp_path / "null.csv")
    os.symlink("/dev/null", tmp_path / "null.nc")
    before = snapshot(tmp_path)
    out = invoke(cli_main, args, tmp_path, timeout=15)
    user_error(out, opt, before=before, after=snapshot(tmp_path))


def test_fifo_in_an_output_folder_is_refused(cli_main, tmp_path):
    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "figs").mkdir()
    (tmp_path / "figs" / ".hoistsim").write_text(json.dumps({"simulate": ["fig5.png"]}))
    os.mkfifo(tmp_path / "figs" / "fig5.png")
    before = snapshot(tmp_path)
    out = invoke(cli_main, SIMULATE + ["--plot", "figs", "--overwrite"], tmp_path, timeout=15)
    user_error(out, "--plot", "regular file", before=before, after=snapshot(tmp_path))


def test_fifo_as_the_folder_marker_does_not_hang(cli_main, tmp_path):
    """A FIFO named like the old folder marker is neither opened nor replaced: the marker
    proves nothing (the ledger does), so the figures are written beside it."""
    import stat

    write_case(tmp_path / "case.toml", TINY)
    (tmp_path / "figs").mkdir()
    os.mkfifo(tmp_path / "figs" / ".hoistsim")
    out = invoke(cli_main, SIMULATE + ["--plot", "figs"], tmp_path, timeout=15)
    clean(out, (0,))
    assert stat.S_ISFIFO(os.lstat(tmp_path / "figs" / ".hoistsim").st_mode)
    assert (tmp_path / "figs" / "fig5.png").is_file()


# ----------------------------------------------------------------------------
# 4. every table the case names is an input: never an output, even with --overwrite
# ----------------------------------------------------------------------------
_CLEAR = "".join(f"{d},1.0\n" for d in (0, 100, 200, 300, 400))
_FORCE = "".join(f"{t},0.0\n" for t in range(0, 40, 5))
TABLES = {
    "clearance --out over shaft.clearance_x": (
        {"shaft": {"clearance_x": "clear.csv"}}, ["clearance", "case.toml", "--out",
                                                  "clear.csv"], "clear.csv", _CLEAR),
    "clearance --out over shaft.clearance_y": (
        {"shaft": {"clearance_x": 1.0, "clearance_y": "t/clear.csv"}},
        ["clearance", "case.toml", "--out", "t/../t/clear.csv"], "t/clear.csv", _CLEAR),
    "profile --out over shaft.clearance_x": (
        {"shaft": {"clearance_x": "clear.csv"}}, ["profile", "case.toml", "--out",
                                                  "clear.csv"], "clear.csv", _CLEAR),
    "profile --out over loads.file": (
        {"loads": [{"kind": "table", "file": "force.csv", "axis": "x"}]},
        ["profile", "case.toml", "--out", "force.csv"], "force.csv", _FORCE),
    "report --out over shaft.clearance_x in it": (
        {"shaft": {"clearance_x": "rep/clearance.csv"}}, ["report", "case.toml", "--out",
                                                          "rep"], "rep/clearance.csv", _CLEAR),
}


@pytest.mark.parametrize("name", list(TABLES))
def test_case_tables_are_inputs_even_with_overwrite(cli_main, tmp_path, name):
    overrides, args, table, text = TABLES[name]
    write_case(tmp_path / "case.toml", case_with(overrides))
    (tmp_path / table).parent.mkdir(exist_ok=True)
    (tmp_path / table).write_text(text)
    if table.startswith("rep/"):  # a folder of an earlier report
        (tmp_path / "rep" / ".hoistsim").write_text(json.dumps({"report": ["clearance.csv"]}))
    before = snapshot(tmp_path)
    out = invoke(cli_main, args + ["--overwrite"], tmp_path, timeout=40)
    no_traceback(out)
    user_error(out, "input", before=before, after=snapshot(tmp_path))
    assert (tmp_path / table).read_text() == text


def test_an_existing_folder_is_staged_inside_itself(tmp_path, monkeypatch):
    """`--plot .` replaces files inside the current folder one by one: it is staged there,
    not in the parent (which need not be writable, e.g. /home, and may be another device:
    a mount root failed with 'Invalid cross-device link' after r.nc was committed)."""
    from hoistsim.app.outputs import Outputs

    work = tmp_path / "w"
    work.mkdir()
    (work / "notes.txt").write_text("mine\n")
    monkeypatch.chdir(work)
    before = sorted(os.listdir(tmp_path))
    with Outputs("simulate") as plan:
        plan.folder("--plot", ".", ["fig5.png"])
        plan.file("--out", "r.csv", "csv", header="time,length")
        plan.ready()
        staged = plan["--plot"]
        assert Path(os.path.realpath(staged)).parent.parent == work.resolve()
        assert sorted(os.listdir(tmp_path)) == before  # nothing staged in the parent
        (staged / "fig5.png").write_bytes(b"png")
        Path(plan["--out"]).write_text("time,length\n0,100\n")
    assert (work / "fig5.png").read_bytes() == b"png" and (work / "r.csv").is_file()
    assert (work / "notes.txt").read_text() == "mine\n"
    assert not temporaries(tmp_path), temporaries(tmp_path)
