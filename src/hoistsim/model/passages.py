"""When the conveyance passes a depth: the times of a passing conveyance's pulse
(:class:`hoistsim.model.loads.Pulse`, docs/loads.md)."""

from __future__ import annotations

import numpy as np

__all__ = ["PASSING_BAND", "passages"]

#: [m] how far the conveyance must go past a pulse's depth to have passed it
PASSING_BAND = 0.01


def passages(motion, depth: float, duration: float) -> tuple[float, ...]:
    """The times [s] at which the conveyance passes ``depth``: ``l − depth`` goes from one
    side of a band of :data:`PASSING_BAND` to the other, on a fine grid (step
    ``min(duration/20, 0.01 s)``), refined by bisection to round-off.  A rest at the depth
    longer than the pulse (a spline through flat rows rings about it by 1e-14 to 1e-3 m)
    is one passage, at the middle of the rest.  A motion that only reaches ``depth``
    without passing it (an end of the travel, a stop) does not count."""
    from scipy.optimize import brentq

    T = float(motion.duration)
    n = int(min(max(np.ceil(T / min(duration / 20.0, 0.01)), 2), 2_000_000))
    t = np.linspace(0.0, T, n + 1)
    gap = np.asarray(motion(t).length, dtype=float) - depth
    side = np.where(gap > PASSING_BAND, 1, np.where(gap < -PASSING_BAND, -1, 0))
    out = []
    beyond = np.flatnonzero(side)
    for i, j in zip(beyond[:-1], beyond[1:], strict=True):
        if side[i] == side[j]:
            continue
        if j > i + 1 and t[j - 1] - t[i + 1] > duration:  # rests at the depth
            out.append(float(0.5 * (t[i + 1] + t[j - 1])))
        else:
            out.append(brentq(lambda x: float(motion(np.array([x])).length[0]) - depth,
                              t[i], t[j], xtol=1e-13, rtol=4 * np.finfo(float).eps))
    return tuple(out)
