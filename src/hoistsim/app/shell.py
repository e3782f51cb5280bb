"""The ``hoistsim`` command group and what every command shares: the error guard (which runs
the command in its :class:`~.context.CommandContext`), the exit statuses, option help read
from the settings' declarations."""

from __future__ import annotations

import contextlib
import functools
import sys

import click

from .._version import __version__
from ..errors import HoistsimError, ParameterError, SolverError
from ..solvers.settings import SolverSettings
from .context import CommandContext, Terminated, current, interrupt

#: the frequency methods (analysis.frequencies.FREQUENCY_METHODS), listed here so that
#: --help imports no numerics; a test checks that the two agree
FREQUENCY_METHODS = ("modified", "constant", "exact", "numerical")
_SOLVER_KEYS = SolverSettings.keys()


def _key_help(name: str) -> str:
    """The help of a ``[solver]`` key, from its declaration."""
    return _SOLVER_KEYS[name].describe().replace("; default None", "")


def warn(warnings, prefix: str = "") -> None:
    """Print each warning of a result on stderr, one line each."""
    for w in warnings:
        click.echo(f"hoistsim: warning: {prefix}{w}", err=True)


def _fail(message: str, status: int) -> None:
    click.echo(f"hoistsim: error: {message}", err=True)
    sys.exit(status)


def _on_signal(signum, frame) -> None:
    """What a signal does during a command: raise the interrupt, and remember it in the
    command's context (:meth:`.context.CommandContext.on_signal`, the handler it installs):
    raised inside a weak-reference callback or a finaliser, Python swallows it ("Exception
    ignored"); the output commit and the end of the command then raise it again."""
    state = current()
    if state is not None:
        state.on_signal(signum, frame)
    raise interrupt(signum)


def _user_path_error(err: OSError) -> str | None:
    """The message of an OSError of the machine on a path (None: no errno, not one)."""
    if err.filename is None and err.errno is None:
        return None
    from ..errors import fault_text

    where = f"at {str(err.filename)!r}" if err.filename else "reading or writing a file"
    return fault_text(err, where) + "; free some space, or choose another place"


def _interrupted(state: CommandContext, err: KeyboardInterrupt) -> None:
    state.ignore_signals()  # one interrupt is enough (until the command's context ends)
    status = 143 if isinstance(err, Terminated) else 130
    done = ("the outputs were complete and are kept" if state.committed
            else "no output file was written")
    _fail(f"interrupted; {done}", status)


def _command_context() -> CommandContext:
    """The context of the command that is starting: its ``--overwrite`` (parsed before the
    command runs), and whether it is the ``hoistsim`` process (:func:`.cli.run`)."""
    ctx = click.get_current_context()
    return CommandContext(overwrite=bool(ctx.meta.get("hoistsim.overwrite")),
                          owns_process=bool((ctx.find_root().obj or {}).get("owns_process")))


@contextlib.contextmanager
def _floating_point_faults(debug: bool):
    """No raw numpy RuntimeWarning reaches stderr: what the arithmetic reported (an
    overflow, a division by zero, an invalid value) is said once, in one line, as the
    condition it is; a run it spoiled fails its finiteness check and says so itself."""
    import warnings

    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as record:
            warnings.simplefilter("always", RuntimeWarning)
            try:
                yield
            finally:
                caught = list(record)
    finally:
        _say_faults(caught, debug)


def _say_faults(caught: list, debug: bool) -> None:
    import warnings

    faults = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    for w in caught:  # any other warning as Python would show it
        if not issubclass(w.category, RuntimeWarning):
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    if not faults:
        return
    words = sorted({str(w.message) for w in faults})
    where = ", ".join(words[:3]) + (", ..." if len(words) > 3 else "")
    trace = ("; at " + ", ".join(f"{w.filename}:{w.lineno}" for w in faults[:3])
             if debug else "")
    click.echo("hoistsim: warning: the floating-point arithmetic reported "
               f"{where} during the computation: an input far outside the scale of a hoist "
               "(a mass, a tension, a frequency) is the usual cause; the results were "
               f"checked for finite values{trace}", err=True)


def _guarded(fn):
    """Run the command in its context; turn every failure into one message and an exit
    status: 2 for what the user can fix, 1 for a solver failure or a bug of ours (its
    traceback only under ``--debug``)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        debug = bool((click.get_current_context().find_root().obj or {}).get("debug"))
        with _command_context() as state, _floating_point_faults(debug):
            try:
                out = fn(*args, **kwargs)
                state.raise_pending()
                return out
            except KeyboardInterrupt as err:
                _interrupted(state, err)
            except Exception as err:
                if state.pending is not None:
                    # the interrupt surfaced as another error (raised inside a class body's
                    # __set_name__ it becomes a RuntimeError): it is still the user's Ctrl-C
                    _interrupted(state, state.pending)
                _report(err, debug)

    return wrapper


def _report(err: Exception, debug: bool) -> None:
    """One message and the exit status for a failure that is not an interrupt."""
    if isinstance(err, ParameterError):
        _fail(str(err), 2)
    if isinstance(err, SolverError | HoistsimError):
        _fail(str(err), 1)
    if isinstance(err, MemoryError):
        _fail("out of memory; reduce the problem size (see --max-memory) or free memory", 2)
    if debug:
        raise err
    if isinstance(err, OSError):  # the machine's fault, named as such (exit 1)
        msg = _user_path_error(err)
        _fail(msg or f"internal error: {err}; rerun with --debug", 1)
    # a bug of ours
    _fail(f"internal error ({type(err).__name__}: {err}); this is a bug, rerun with "
          "--debug for the traceback", 1)


def _store_meta(name):
    def callback(ctx, param, value):
        ctx.meta[f"hoistsim.{name}"] = value  # read by the command's context, max_memory()
        return value

    return callback


def output_options(fn):
    """``--overwrite`` and ``--max-memory`` (read through :func:`max_memory`)."""
    fn = click.option("--overwrite", is_flag=True, expose_value=False,
                      callback=_store_meta("overwrite"),
                      help="Replace existing outputs that hoistsim did not write.")(fn)
    fn = click.option("--max-memory", metavar="SIZE", default=None, expose_value=False,
                      callback=_store_meta("max_memory"),
                      help="Memory budget, e.g. 8G or 500M (default: 1/4 of the "
                           "machine's memory); larger problems are refused.")(fn)
    return fn


def max_memory() -> str | None:
    return click.get_current_context().meta.get("hoistsim.max_memory")


class _Group(click.Group):
    """The command group, whose usage errors read like every other refusal: one line
    ``hoistsim: error: ...`` with the option, the value and where help is (exit 2), not
    click's usage block."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, False, **extra)
        except click.ClickException as err:
            if type(err).__name__ == "NoArgsIsHelpError":  # bare `hoistsim`: the help
                err.show()
                sys.exit(err.exit_code)
            ctx = getattr(err, "ctx", None)
            where = (f" (see `{ctx.command_path} --help`)" if ctx is not None else "")
            click.echo(f"hoistsim: error: {err.format_message().rstrip('.')}{where}", err=True)
            sys.exit(err.exit_code)
        except click.Abort as err:  # Ctrl-C or end of input before a command took over
            interrupted = isinstance(err.__context__ or err.__cause__, KeyboardInterrupt)
            click.echo("hoistsim: interrupted" if interrupted else "Aborted!", err=True)
            sys.exit(130 if interrupted else 1)
        sys.exit(rv if isinstance(rv, int) and not isinstance(rv, bool) else 0)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="hoistsim")
@click.option("--debug", is_flag=True, help="Show the traceback of an internal error.")
@click.pass_context
def main(ctx, debug) -> None:
    """Lateral (sway) dynamics of cable-guided hoists with time-varying rope length.

    Every quantity is in SI units: lengths [m], times [s], frequencies [rad/s],
    masses [kg], forces [N]. A case file (TOML) describes the hoist; see
    examples/paper.toml.

    Exit status: 0 success; 1 a solver failure or an internal error (rerun with --debug);
    2 bad input, an unwritable or existing output, or a problem over the budget (one message
    naming the key or path and the fix; nothing written); 3 a sweep where some cases failed;
    130 interrupted (SIGINT), 143 terminated (SIGTERM/SIGHUP): the outputs are then complete
    or absent, never partial.
    """
    ctx.obj = {**(ctx.obj or {}), "debug": debug}  # owns_process: given by cli.run
