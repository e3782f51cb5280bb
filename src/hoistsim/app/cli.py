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
    cli_verify,
)
from .shell import main

#: the statuses of an interrupted run (SIGINT, SIGTERM/SIGHUP)
_INTERRUPTED = (130, 143)
#: the BLAS/LAPACK thread pools a ``hoistsim`` process runs with unless the environment
#: sets them: hoistsim's matrices are of order 10 to 300, too small for threads to pay,
#: and on shared cores a second BLAS thread made the paper's case 2.5 to 3.4 times slower
#: (docs/performance.md)
BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


def one_blas_thread() -> None:
    """Set :data:`BLAS_THREADS` where the environment does not, before numpy is loaded
    (too late once it is: then nothing changes)."""
    if "numpy" not in sys.modules:
        for name, value in BLAS_THREADS.items():
            os.environ.setdefault(name, value)


def run(argv=None) -> None:
    """The ``hoistsim`` process: :func:`main`, then the exit with its documented status.

    An interrupted run has reported itself and cleaned up its outputs inside the command;
    it then leaves with ``os._exit`` (after flushing stdout and stderr), so that nothing
    during the interpreter's own shutdown can turn 130/143 into death by the signal (the
    command, told that it owns the process, leaves the signals ignored once interrupted:
    :class:`.context.CommandContext`). A KeyboardInterrupt that reaches this far (e.g.
    during start-up) is 130 as well.
    """
    one_blas_thread()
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


__all__ = ["main", "run", "one_blas_thread", "BLAS_THREADS"]
