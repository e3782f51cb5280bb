"""A command's state lives in its context: nothing of it outlives the command.

Each command runs inside a :class:`hoistsim.app.context.CommandContext` (the overwrite
policy, the plots' creator, a pending interrupt, the committed flag; the signal handlers
and the unraisable hook it installs).  After the command, in-process, the signal handlers,
``sys.unraisablehook`` and every module-level value of ``hoistsim.app`` are as before.
"""

import importlib
import pkgutil
import signal
import sys
import types

import pytest
from click.testing import CliRunner

import hoistsim as hs
import hoistsim.app
from hoistsim.app import context
from hoistsim.app.cli import main

from .conftest import PAPER_TOML

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _process_state():
    """The signal handlers and the unraisable hook, as the process has them now."""
    return {sig: signal.getsignal(sig) for sig in SIGNALS}, sys.unraisablehook


def _module_globals():
    """Every module-level value of hoistsim.app's modules (functions and classes by
    identity, anything else by identity and its repr: a mutated dict shows)."""
    snap = {}
    for name, mod in sorted(sys.modules.items()):
        if not name.startswith("hoistsim.app") or mod is None:
            continue
        for key, value in vars(mod).items():
            if key.startswith("__"):
                continue
            if isinstance(value, types.ModuleType | types.FunctionType | type):
                snap[name, key] = id(value)
            else:
                snap[name, key] = (id(value), repr(value))
    return snap


@pytest.fixture
def pristine():
    """The process state and the module globals before the test, checked after it."""
    # every module of hoistsim.app imported first: a command's imports change no globals
    for m in pkgutil.walk_packages(hoistsim.app.__path__, "hoistsim.app."):
        importlib.import_module(m.name)
    before = _process_state(), _module_globals()
    yield before
    assert context.current() is None


def test_two_commands_in_process_leave_no_state_behind(tmp_path, pristine):
    (handlers, hook), globals_before = pristine
    runner = CliRunner()
    ok = runner.invoke(main, ["profile", str(PAPER_TOML), "--out", str(tmp_path / "p.csv"),
                              "--plot", str(tmp_path / "p.png"), "--overwrite"])
    assert ok.exit_code == 0, ok.output
    bad = runner.invoke(main, ["profile", str(PAPER_TOML), "--out", str(tmp_path / "p.txt")])
    assert bad.exit_code == 2 and "must end in .csv" in bad.stderr
    assert _process_state() == (handlers, hook)
    assert _module_globals() == globals_before
    assert context.current() is None and context.current_creator() == "hoistsim"


def test_the_overwrite_of_one_command_does_not_hold_for_the_next(tmp_path, pristine):
    mine = tmp_path / "p.csv"
    mine.write_text("my notes\n")
    runner = CliRunner()
    args = ["profile", str(PAPER_TOML), "--out", str(mine)]
    assert runner.invoke(main, [*args, "--overwrite"]).exit_code == 0
    mine.write_text("my notes\n")
    refused = runner.invoke(main, args)
    assert refused.exit_code == 2 and "use --overwrite" in refused.stderr
    assert mine.read_text() == "my notes\n"


def test_the_memory_budget_of_one_command_does_not_hold_after_it(tmp_path, pristine):
    """``--max-memory`` holds the command's checks (a refusal names it); after the command,
    the next one and a run from Python have their own budget again, and the refusal from
    Python does not point at a command-line option."""
    from hoistsim.analysis import budget
    from hoistsim.errors import ParameterError

    runner = CliRunner()
    small = runner.invoke(main, ["simulate", str(PAPER_TOML), "--out", str(tmp_path / "a.nc"),
                                 "--max-memory", "1M"])
    assert small.exit_code == 2 and "raise --max-memory" in small.stderr
    assert budget._SCOPE.get() is None
    ok = runner.invoke(main, ["profile", str(PAPER_TOML), "--out", str(tmp_path / "p.csv")])
    assert ok.exit_code == 0, ok.output
    case = hs.load_case(PAPER_TOML)
    with budget.scope(1e6, "or raise the test's budget"):
        with pytest.raises(ParameterError, match="raise the test's budget"):
            budget.check_run(case, case.solver, {}, 1e6)
    with pytest.raises(ParameterError, match=r"`solver\.dt`.*more memory"):
        budget.check_api_run(case, case.solver.derive(dt=1e-9))
    assert budget._SCOPE.get() is None


def test_an_interrupted_command_in_process_restores_the_handlers(tmp_path, monkeypatch,
                                                                    pristine):
    """In-process, an interrupted command puts the handlers back (the ``hoistsim`` process
    leaves them ignored until it exits: the next test)."""
    (handlers, hook), _ = pristine

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("hoistsim.app.outputs.write_csv", interrupted)  # staged by then
    r = CliRunner().invoke(main, ["profile", str(PAPER_TOML), "--out", str(tmp_path / "p.csv")])
    assert r.exit_code == 130 and "interrupted; no output file was written" in r.stderr
    assert _process_state() == (handlers, hook)
    assert list(tmp_path.iterdir()) == []


def test_the_hoistsim_process_ignores_signals_after_an_interrupt(tmp_path, monkeypatch,
                                                                 pristine):
    """:func:`hoistsim.app.cli.run` says the command owns the process: once interrupted, the
    signals stay ignored until the exit (a second Ctrl-C cannot change 130 into death by
    the signal)."""
    (handlers, hook), _ = pristine

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("hoistsim.app.prepare.load", interrupted)
    try:
        with pytest.raises(SystemExit) as done:
            main.main(["profile", str(PAPER_TOML), "--out", str(tmp_path / "p.csv")],
                      prog_name="hoistsim", obj={"owns_process": True})
        assert done.value.code == 130
        assert all(signal.getsignal(sig) == signal.SIG_IGN for sig in SIGNALS)
        assert sys.unraisablehook is hook
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


def test_an_output_transaction_from_python_has_a_context_of_its_own(tmp_path, pristine):
    """Used without a command, a transaction records its creator while it runs and
    installs no signal handler."""
    (handlers, hook), _ = pristine
    from hoistsim.app.outputs import Outputs

    with Outputs("profile") as plan:
        plan.file("--out", tmp_path / "p.csv", "csv", header="time")
        plan.ready()
        assert context.current_creator() == "hoistsim profile"
        assert _process_state() == (handlers, hook)
        (plan["--out"]).write_text("time\n0\n")
    assert context.current() is None and (tmp_path / "p.csv").is_file()
