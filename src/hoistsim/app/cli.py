"""The ``hoistsim`` command line: a thin shell that parses, validates and delegates.

Exit status: 0 on success, 2 on bad input (the message names the key, the value
and the fix; no traceback, no file written), 1 on a solver failure, 130 when
interrupted (no half-written file is left).
"""

from __future__ import annotations

import os
import sys

from . import (  # noqa: F401  (register)
    cli_clearance,
    cli_design,
    cli_frequencies,
    cli_response,
    cli_studies,
)
from .shell import main

#: the statuses of an interrupted run (SIGINT, SIGTERM/SIGHUP)
_INTERRUPTED = (130, 143)


def run(argv=None) -> None:
    """The ``hoistsim`` process: :func:`main`, then the exit with its documented status.

    An interrupted run has reported itself and cleaned up its outputs inside the command;
    it then leaves with ``os._exit`` (after flushing stdout and stderr), so that nothing
    during the interpreter's own shutdown can turn 130/143 into death by the signal (the
    command, told that it owns the process, leaves the signals ignored once interrupted:
    :class:`.context.CommandContext`). A KeyboardInterrupt that reaches this far (e.g.
    during start-up) is 130 as well.
    """
    try:
        main(args=argv, prog_name="hoistsim", obj={"owns_process": True})
        status = 0
    except SystemExit as done:
        status = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
    except KeyboardInterrupt:
        status = 130
    if status in _INTERRUPTED:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(status)
    sys.exit(status)


if __name__ == "__main__":  # pragma: no cover
    run()


__all__ = ["main", "run"]
