"""One row of ``hoistsim verify``: an exact answer, what hoistsim computed, and the verdict.

The rows are built by :mod:`hoistsim.analysis.verify` (and the modules it gathers rows from);
this module is the leaf they share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Check"]


@dataclass(frozen=True, kw_only=True)
class Check:
    """One verification: a quantity computed by hoistsim against its exact value.

    Attributes
    ----------
    case : str
        A short name of the row (``moving_string.lowering.modal``).
    exact : str
        The exact solution it is compared with, named (with the docs' section).
    quantity : str
        What is compared (``"Y(t) at ξ = 0.5, max over the run"``, ``"observed order in Δt"``).
    unit : str
        The unit of ``expected`` and ``computed`` (``"m"``, ``"J"``, ``"-"``).
    expected, computed : float
        The exact value and hoistsim's [unit].
    error : float
        The measured error (relative, or the difference of two orders) [-].
    tolerance : float
        The largest error that passes [-]; within 100 times ``error`` on a passing row, so
        that the row could fail.
    """

    case: str
    exact: str
    quantity: str
    unit: str
    expected: float
    computed: float
    error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        """True when the error is finite and within the tolerance."""
        return math.isfinite(self.error) and self.error <= self.tolerance
