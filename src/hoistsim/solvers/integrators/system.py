"""What the collocation integrator is given and how it fails: the leaf of its modules.

:mod:`.collocation` (the driver) imports :mod:`._collocation_steps` (the block stepping),
which imports :mod:`._collocation_maps` (the step maps); all three import this module,
which imports none of them.

``System`` is the vectorised callable ``system(t) -> (M, C, K, F)`` of
``M(t) q'' + C(t) q' + K(t) q = F(t)``: for times ``t (k,)`` [s] the stacks
``M, C, K (k, n, n)`` (or :class:`~.banded.BandedStack`) and ``F (k, n)``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...errors import SolverError

__all__ = ["Counter", "IntegrationError", "System"]

System = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


class IntegrationError(SolverError):
    """The integration failed (non-finite state, singular stage matrix, step too small)."""


class Counter:
    """``system`` wrapped to count its calls and the times it was evaluated at."""

    def __init__(self, system: System) -> None:
        self.system, self.times, self.calls = system, 0, 0

    def __call__(self, t: np.ndarray):
        """``system(t)`` for times ``t (k,)`` [s], counted."""
        self.times += t.size
        self.calls += 1
        return self.system(t)
