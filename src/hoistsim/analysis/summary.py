"""Engineering summaries of a time series: peaks located between samples.

The maximum of a sampled oscillation misses the true peak by up to ``(ω Δt)²/8`` of
its amplitude (1e-4 for 3 rad/s at 0.01 s).  :func:`peak` refines the discrete
maximum by the parabola through the three samples around it, whose error is
``O((ω Δt)⁴)`` — what a five-digit comparison of max|Y| needs.
"""

from __future__ import annotations

import numpy as np

__all__ = ["peak"]


def peak(time: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Largest ``|y|`` and its time, refined between samples.

    Parameters
    ----------
    time : (n,) array [s]
    y : (n,) array (NaN entries are ignored)

    Returns
    -------
    (value, time) : the peak of ``|y|`` [unit of y] and when it occurs [s].
    """
    a = np.abs(np.nan_to_num(np.asarray(y, dtype=float), nan=0.0))
    k = int(np.argmax(a))
    if k == 0 or k == a.size - 1 or not np.all(np.isfinite(y[k - 1 : k + 2])):
        return float(a[k]), float(time[k])
    s = np.sign(y[k])
    f0, f1, f2 = s * y[k - 1], s * y[k], s * y[k + 1]
    t0, t1, t2 = time[k - 1], time[k], time[k + 1]
    if not (t1 - t0 > 0 and t2 - t1 > 0) or abs(t2 - 2 * t1 + t0) > 1e-9 * (t2 - t0):
        return float(a[k]), float(t1)  # the refinement below assumes equal steps
    h = t1 - t0
    curv = f0 - 2.0 * f1 + f2
    if curv >= 0.0:  # not a local maximum of the parabola
        return float(a[k]), float(t1)
    delta = 0.5 * (f0 - f2) / curv  # in steps, |delta| <= 1/2
    return float(f1 - 0.25 * (f0 - f2) * delta), float(t1 + delta * h)
