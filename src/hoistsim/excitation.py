"""Head-sheave excitation e(t): the lateral displacement of the rope's top end.

Each excitation returns ``(e, de/dt, d²e/dt²)`` on a time array ([m], [m/s],
[m/s²]).  ``Sines`` is a sum of harmonics ``A_k sin(Ω_k t + φ_k)``; the paper's
case is one of them, ``0.02 sin(π t)`` m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import make_smoothing_spline

from . import _validate as val
from .errors import ParameterError

__all__ = ["Excitation", "NoExcitation", "Sines", "TableExcitation", "sine"]


class Excitation:
    """Base class: ``evaluate(t) -> (e, e_t, e_tt)``, each of shape ``(n_times,)``."""

    kind: str = "none"

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError

    @property
    def frequencies(self) -> np.ndarray:
        """Angular frequencies [rad/s] against which resonance crossings are sought."""
        return np.array([])


@dataclass(frozen=True)
class NoExcitation(Excitation):
    """e(t) = 0."""

    kind: str = "none"

    def evaluate(self, t):
        z = np.zeros_like(np.asarray(t, dtype=float))
        return z, z, z


@dataclass(frozen=True)
class Sines(Excitation):
    """Sum of harmonics ``e(t) = Σ A_k sin(Ω_k t + φ_k)``.

    Parameters
    ----------
    amplitudes : (n,) array
        A_k [m].
    omegas : (n,) array
        Ω_k [rad/s], positive.
    phases : (n,) array
        φ_k [rad].
    """

    amplitudes: tuple[float, ...]
    omegas: tuple[float, ...]
    phases: tuple[float, ...]
    kind: str = "sines"

    def __post_init__(self) -> None:
        n = len(self.amplitudes)
        if n == 0 or len(self.omegas) != n or len(self.phases) != n:
            raise ParameterError(
                "`excitation.amplitudes`, `excitation.frequencies` and `excitation.phases` "
                f"must be lists of the same non-zero length (got {n}, {len(self.omegas)}, "
                f"{len(self.phases)})"
            )
        for k, (A, W, p) in enumerate(zip(self.amplitudes, self.omegas, self.phases, strict=True)):
            val.finite(f"excitation.amplitudes[{k}]", A, "m")
            val.positive(f"excitation.frequencies[{k}]", W, "rad/s")
            val.finite(f"excitation.phases[{k}]", p, "rad")

    @property
    def frequencies(self) -> np.ndarray:
        return np.asarray(self.omegas, dtype=float)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)[..., None]
        A = np.asarray(self.amplitudes, float)
        W = np.asarray(self.omegas, float)
        ph = W * t + np.asarray(self.phases, float)
        s, c = np.sin(ph), np.cos(ph)
        return (A * s).sum(-1), (A * W * c).sum(-1), -(A * W**2 * s).sum(-1)


def sine(amplitude: float, frequency: float, phase: float = 0.0) -> Sines:
    """One harmonic ``amplitude·sin(frequency·t + phase)`` ([m], [rad/s], [rad])."""
    val.finite("excitation.amplitude", amplitude, "m")
    val.positive("excitation.frequency", frequency, "rad/s")
    return Sines((float(amplitude),), (float(frequency),), (float(phase),), kind="sine")


@dataclass(frozen=True)
class TableExcitation(Excitation):
    """A tabulated e(t), smoothed by a cubic smoothing spline; zero outside the table.

    Parameters
    ----------
    t : (n,) array
        Strictly increasing times [s].
    e : (n,) array
        Displacements of the rope's top end [m].
    smoothing : float or None
        ``lam`` of :func:`scipy.interpolate.make_smoothing_spline`; 0 (default) interpolates,
        None chooses it by generalised cross-validation (for noisy records: GCV takes a
        clean signal sampled a few times per period for noise and flattens it).
    """

    t: np.ndarray
    e: np.ndarray
    smoothing: float | None = 0.0
    kind: str = "table"

    def __post_init__(self) -> None:
        t, e = val.time_table("excitation.file", self.t, self.e, "e [m]")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "e", e)
        object.__setattr__(self, "_spline", make_smoothing_spline(t, e, lam=self.smoothing))

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        tc = np.clip(t, self.t[0], self.t[-1])
        sp = self._spline
        return tuple(np.where(inside, sp(tc, k), 0.0) for k in range(3))
