"""Exceptions raised by hoistsim.

Every message names the offending argument or case-file key, its value and
what to do about it, so that the CLI can print it as it is (exit status 2).
"""

__all__ = ["HoistsimError", "ParameterError", "CaseFileError", "SolverError"]


class HoistsimError(Exception):
    """Base class of every error hoistsim raises on purpose."""


class ParameterError(HoistsimError, ValueError):
    """A physical parameter or option is impossible (slack rope, negative mass, ...)."""


class CaseFileError(ParameterError):
    """A case file cannot be read, has unknown keys or values of the wrong type."""


class SolverError(HoistsimError, RuntimeError):
    """A computation failed (non-finite state, root not found); says how to fix it."""
