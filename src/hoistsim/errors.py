"""Exceptions raised by hoistsim.

Every message names the offending argument or case-file key, its value and
what to do about it, so that the CLI can print it as it is (exit status 2).
"""

__all__ = ["HoistsimError", "ParameterError", "CaseFileError", "SolverError",
           "EnvironmentFault", "fault_text"]


class HoistsimError(Exception):
    """Base class of every error hoistsim raises on purpose."""


class ParameterError(HoistsimError, ValueError):
    """A physical parameter or option is impossible (slack rope, negative mass, ...)."""


class CaseFileError(ParameterError):
    """A case file cannot be read, has unknown keys or values of the wrong type."""


class SolverError(HoistsimError, RuntimeError):
    """A computation failed (non-finite state, root not found); says how to fix it."""


class EnvironmentFault(HoistsimError, OSError):
    """The machine refused: a full disk or quota, a permission, a read-only file system, a
    loop of symbolic links, a file that vanished, a path too long (exit status 1; the
    message names the path and the fault, never "a bug")."""


def fault_text(err: OSError, what: str) -> str:
    """``"No space left on device while writing r.nc"``: the fault of ``err`` and what was
    being done (``what``: "writing r.nc", "reading `loads[0].file` = 't.csv'")."""
    import os

    reason = err.strerror or (os.strerror(err.errno) if err.errno else str(err))
    return f"{reason} while {what}"
