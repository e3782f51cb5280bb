"""What an output grid resolves: the grid a run samples its inputs on, and the loss of an
input to the linear interpolant through its samples (each kind of excitation and load
checks itself against the grid with these, docs/loads.md §8)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Grid", "RESOLUTION", "FORCE_RESOLUTION", "MAX_PHASE_STEP", "interpolation_loss",
           "advice"]

#: the output grid resolves an input when its linear interpolant through the grid's samples
#: is within this fraction (L1, over the run) of the input itself: about 8 samples per
#: period of a sine (ω dt ≤ π/4), a pulse sampled 10 times (docs/loads.md §8)
RESOLUTION = 0.05
#: ω dt at most this for a harmonic excitation: 8 samples per period for Newmark (its step),
#: 4 under the error-controlled integrator (the grid only samples the answer and
#: integrates the energy balance)
MAX_PHASE_STEP = {"newmark": np.pi / 4.0, "auto": np.pi / 2.0}
#: a force table may lose this fraction (L1) on the grid: measured tables carry noise the
#: hoist filters out (5 % white noise on a record sampled at 1 kHz loses 8 %), but a pulse
#: sampled fewer than about 3 times is lost
FORCE_RESOLUTION = 0.10
#: subdivisions of each output interval on which the interpolation error is measured
_FINE = 16
#: the most intervals of a grid the search for a resolving dt tries (16 samples each)
_MAX_SEARCH = 50_000


@dataclass(frozen=True)
class Grid:
    """The output grid of a run: interval ``dt`` [s] (Newmark's step), end ``t_end`` [s],
    and the ``integrator`` that steps on it ("newmark") or only samples its answer there."""

    dt: float
    t_end: float
    integrator: str = "auto"

    @property
    def phase_step(self) -> float:
        """The largest ω dt [rad] a harmonic input may have (:data:`MAX_PHASE_STEP`)."""
        return MAX_PHASE_STEP.get(self.integrator, np.pi / 4.0)


def _integral(y: np.ndarray, t: np.ndarray) -> float:
    """The trapezoidal ``∫ y dt``."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def interpolation_loss(f, t0: float, t1: float, dt: float, breaks=()) -> float:
    """``∫|f − f_dt| / ∫|f|`` over ``[t0, t1]`` [s]: how much of ``f`` the linear interpolant
    ``f_dt`` through its samples every ``dt`` [s] (from 0) loses, measured on ``dt/16`` and
    at ``breaks`` (the corners of a piecewise-linear ``f``, where it is then exact)."""
    k0, k1 = int(np.floor(t0 / dt)), int(np.ceil(t1 / dt))
    grid = dt * np.arange(k0, k1 + 1, dtype=float)
    fine = (grid[:-1, None] + (dt / _FINE) * np.arange(_FINE)).ravel()
    b = np.asarray(breaks, dtype=float)
    tf = np.unique(np.concatenate([fine, grid[-1:], b[(b >= grid[0]) & (b <= grid[-1])]]))
    exact = f(tf)
    whole = _integral(np.abs(exact), tf)
    if not whole > 0.0:
        return 0.0
    return _integral(np.abs(exact - np.interp(tf, grid, f(grid))), tf) / whole


def _resolving_dt(f, t0, t1, dt, breaks, within: float = RESOLUTION) -> float | None:
    """The largest ``dt/2^k`` that resolves ``f`` (loses at most ``within``), or None if none
    does on a grid of at most :data:`_MAX_SEARCH` intervals."""
    h = dt
    while (t1 - t0) / h < _MAX_SEARCH:
        h *= 0.5
        if interpolation_loss(f, t0, t1, h, breaks) <= within:
            return h
    return None


def advice(f, t0, t1, dt, breaks, fallback: str, within: float = RESOLUTION) -> str:
    """"use `solver.dt` <= h" for the largest ``dt/2^k`` that resolves ``f``, else
    ``fallback``."""
    h = _resolving_dt(f, t0, t1, dt, breaks, within)
    return f"use `solver.dt` <= {h:.3g} s" if h is not None else fallback
