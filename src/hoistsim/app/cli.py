"""The ``hoistsim`` command line: a thin shell that parses, validates and delegates.

Exit status: 0 on success, 2 on bad input (the message names the key, the value
and the fix; no traceback, no file written), 1 on a solver failure, 130 when
interrupted (no half-written file is left).
"""

from __future__ import annotations

from . import cli_clearance, cli_frequencies, cli_response, cli_studies  # noqa: F401  (register)
from .shell import main

if __name__ == "__main__":  # pragma: no cover
    main()


__all__ = ["main"]
