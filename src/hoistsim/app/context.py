"""The state of one command run: made when the command starts, undone when it ends.

The CLI's guard (:func:`.shell._guarded`) runs every command inside a
:class:`CommandContext`: the ``--overwrite`` policy, the memory budget (``--max-memory``,
held with :mod:`hoistsim.analysis.budget`'s ``scope``), the plots' ``Creator``, an
interrupt Python swallowed (*pending*, raised again at the commit and at the end) and
whether the outputs were committed.  Entering installs the handlers of SIGINT, SIGTERM and
SIGHUP and a quiet ``sys.unraisablehook``; leaving restores them, except that a command
that ``owns_process`` leaves the signals ignored after an interrupt (docs/reliability.md
§5).  The running command's context is :func:`current` (a ContextVar; None outside one).
"""

from __future__ import annotations

import contextlib
import contextvars
import signal
import sys
import threading

__all__ = ["DEFAULT_CREATOR", "HELD", "CommandContext", "Terminated", "current",
           "current_creator", "interrupt"]

#: the signals a command handles (and an output commit holds off)
HELD = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
#: the ``Creator`` of a plot written outside an output transaction
DEFAULT_CREATOR = "hoistsim"

_CURRENT: contextvars.ContextVar[CommandContext | None] = contextvars.ContextVar(
    "hoistsim_command", default=None)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP: raised so that every ``finally`` (temporaries) runs."""


def interrupt(signum: int) -> KeyboardInterrupt:
    """The exception a signal raises: KeyboardInterrupt (SIGINT) or :class:`Terminated`."""
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def current() -> CommandContext | None:
    """The context of the running command (None: no command runs)."""
    return _CURRENT.get()


def current_creator() -> str:
    """The ``Creator`` metadata of a plot written now."""
    ctx = _CURRENT.get()
    return DEFAULT_CREATOR if ctx is None else ctx.creator


def _quiet_hook(hook):
    """``sys.unraisablehook`` that is silent about a swallowed interrupt (it is pending)."""
    def quiet(info) -> None:
        if info.exc_type is not None and issubclass(info.exc_type, KeyboardInterrupt):
            return
        hook(info)

    quiet.hoistsim = True
    return quiet


class CommandContext:
    """The state of one command run (see the module docstring); a context manager.

    ``signals=False``: a context that installs nothing (an output transaction used from
    Python, without a command, makes one of its own)."""

    def __init__(self, *, overwrite: bool = False, owns_process: bool = False,
                 signals: bool = True) -> None:
        self.overwrite = bool(overwrite)
        self.owns_process = bool(owns_process)
        self.signals = bool(signals)
        self.creator = DEFAULT_CREATOR
        self.pending: KeyboardInterrupt | None = None
        self.committed = False
        self._ignoring = False  # the interrupt's shutdown: the signals are ignored
        self._handlers: dict[int, object] = {}  # the signal handlers found on entry
        self._hook = None  # the unraisable hook found on entry (None: not replaced)
        self._token: contextvars.Token | None = None
        #: the memory budget [bytes] the command's checks are held to (set by its first use)
        self.memory_limit: float | None = None
        self._held = contextlib.ExitStack()  # scopes the command entered, left on exit

    # -------------------------------------------------------------- entering, leaving
    def __enter__(self) -> CommandContext:
        if self._token is not None:
            raise RuntimeError("a CommandContext is entered once")
        self._token = _CURRENT.set(self)
        if self.signals and threading.current_thread() is threading.main_thread():
            self._handlers = {sig: signal.getsignal(sig) for sig in HELD}
            for sig in HELD:
                signal.signal(sig, self.on_signal)
            if not getattr(sys.unraisablehook, "hoistsim", False):
                self._hook = sys.unraisablehook
                sys.unraisablehook = _quiet_hook(self._hook)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        # held off while the handlers are restored: a signal now is delivered afterwards,
        # to the handler found on entry, not half-way through the restore
        main = threading.current_thread() is threading.main_thread()
        old = signal.pthread_sigmask(signal.SIG_BLOCK, HELD) if main and self._handlers \
            else None
        try:
            self._held.close()
            if self._hook is not None:
                sys.unraisablehook = self._hook
            if not (self._ignoring and self.owns_process):
                for sig, handler in self._handlers.items():
                    # None: a handler not installed from Python, which cannot be put back
                    signal.signal(sig, signal.SIG_DFL if handler is None else handler)
        finally:
            self._reset()
            if old is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def _reset(self) -> None:
        token, self._token = self._token, None
        if token is not None:
            _CURRENT.reset(token)
        self._handlers, self._hook, self._ignoring = {}, None, False
        self.creator, self.pending, self.committed = DEFAULT_CREATOR, None, False
        self.overwrite, self.memory_limit = False, None

    def hold(self, scope):
        """Enter the context manager ``scope`` until the command ends (the budget)."""
        return self._held.enter_context(scope)

    # -------------------------------------------------------------- interrupts
    def on_signal(self, signum, frame) -> None:
        """The signal handler: raise the interrupt, and remember it (raised inside a
        weak-reference callback or a finaliser, Python swallows it: "Exception ignored");
        the output commit and the end of the command raise it again."""
        err = interrupt(signum)
        self.pending = err
        raise err

    def raise_pending(self) -> None:
        """Raise an interrupt that arrived where Python swallowed it."""
        if self.pending is not None:
            raise self.pending

    def ignore_signals(self) -> None:
        """One interrupt is enough: a second one during the shutdown must not end the
        process by the signal's default action instead of the documented status."""
        self._ignoring = True
        if threading.current_thread() is threading.main_thread():
            for sig in HELD:
                signal.signal(sig, signal.SIG_IGN)
