"""The quintic Hermite basis, shared by the integrators' dense output and the tabulated
phases of the modes (a helper below every layer: numbers, no physics)."""

from __future__ import annotations

import numpy as np

__all__ = ["HERMITE5"]

#: quintic Hermite basis on s ∈ [0, 1]: rows H0..H5 for the data (y0, h y0', h² y0'', y1,
#: h y1', h² y1''), columns the coefficients of s^0..s^5 — the polynomial that matches a
#: value and its first two derivatives at both ends (local error O(h⁶))
HERMITE5 = np.array([
    [1, 0, 0, -10, 15, -6],
    [0, 1, 0, -6, 8, -3],
    [0, 0, 0.5, -1.5, 1.5, -0.5],
    [0, 0, 0, 10, -15, 6],
    [0, 0, 0, -4, 7, -3],
    [0, 0, 0, 0.5, -1, 0.5],
], dtype=float)
HERMITE5.flags.writeable = False
