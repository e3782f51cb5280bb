"""Head-sheave excitation e(t): the lateral displacement of the rope's top end.

Each excitation returns ``(e, de/dt, d²e/dt²)`` on a time array ([m], [m/s],
[m/s²]).  ``Sines`` is a sum of harmonics ``A_k sin(Ω_k t + φ_k)``; the paper's
case is one of them, ``0.02 sin(π t)`` m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .. import _validate as val
from .._schema import NUMBER, NUMBERS, STRING, KeySpec, kind_builder
from .._tables import read_two_columns
from ..errors import ParameterError

__all__ = [
    "Excitation", "NoExcitation", "Sines", "TableExcitation", "sine", "EXCITATION_KEYS",
    "EXCITATIONS", "build_excitation",
]


class Excitation:
    """Base class: ``evaluate(t) -> (e, e_t, e_tt)``, each of shape ``(n_times,)``.

    ``frequencies`` are the angular frequencies [rad/s] against which resonance
    crossings are sought (none for a non-periodic excitation).
    """

    kind: str = "none"

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where e(t) or its derivatives may jump (step ends of an adaptive
        integrator); none for a smooth excitation."""
        return ()


@dataclass(frozen=True)
class NoExcitation(Excitation):
    """e(t) = 0."""

    kind: str = "none"
    frequencies: ClassVar[tuple[float, ...]] = ()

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
    frequencies : (n,) array
        Ω_k [rad/s], positive.
    phases : (n,) array
        φ_k [rad].
    """

    amplitudes: tuple[float, ...]
    frequencies: tuple[float, ...]
    phases: tuple[float, ...]
    kind: str = "sines"

    def __post_init__(self) -> None:
        n = len(self.amplitudes)
        if n == 0 or len(self.frequencies) != n or len(self.phases) != n:
            raise ParameterError(
                "`excitation.amplitudes`, `excitation.frequencies` and `excitation.phases` "
                f"must be lists of the same non-zero length (got {n}, {len(self.frequencies)}, "
                f"{len(self.phases)})"
            )
        for k, (A, W, p) in enumerate(zip(self.amplitudes, self.frequencies, self.phases,
                                          strict=True)):
            val.finite(f"excitation.amplitudes[{k}]", A, "m")
            val.positive(f"excitation.frequencies[{k}]", W, "rad/s")
            val.finite(f"excitation.phases[{k}]", p, "rad")

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)[..., None]
        A = np.asarray(self.amplitudes, float)
        W = np.asarray(self.frequencies, float)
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
    frequencies: ClassVar[tuple[float, ...]] = ()

    def __post_init__(self) -> None:
        t, e = val.time_table("excitation.file", self.t, self.e, "e [m]")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "e", e)
        from .._tables import smoothing_spline

        if self.smoothing is not None:
            val.non_negative("excitation.smoothing", self.smoothing)
        object.__setattr__(self, "_spline", smoothing_spline("excitation", t, e, self.smoothing))

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        tc = np.clip(t, self.t[0], self.t[-1])
        sp = self._spline
        return tuple(np.where(inside, sp(tc, k), 0.0) for k in range(3))

    def breakpoints(self) -> tuple[float, ...]:
        """The table's ends [s]: outside it e = 0, so its derivatives jump there."""
        return (float(self.t[0]), float(self.t[-1]))

    def interior_ends(self, t_end: float) -> list[tuple[float, float, float, float, float]]:
        """The table's ends inside the run ``(0, t_end)`` [s], where e(t) meets the zero
        outside, as ``(t [s], e [m], de/dt [m/s], max|e| [m], max|de/dt| [m/s])``; the
        maxima are over the table (the scales a jump is judged against)."""
        ends = [tb for tb in self.breakpoints() if 0.0 < tb < t_end]
        if not ends:
            return []
        grid = np.linspace(self.t[0], self.t[-1], 4001)
        e, ed, _ = self.evaluate(grid)
        e_max, ed_max = float(np.max(np.abs(e))), float(np.max(np.abs(ed)))
        out = []
        for tb in ends:
            v, vd, _ = self.evaluate(np.array([tb]))
            out.append((tb, float(v[0]), float(vd[0]), e_max, ed_max))
        return out


# ----------------------------------------------------------------------------
# the [excitation] table of a case file: its keys and one builder per kind
# ----------------------------------------------------------------------------


def _build_sines(body, base):
    amps = tuple(body["amplitudes"])
    phases = tuple(body.get("phases", [0.0] * len(amps)))
    return Sines(amps, tuple(body["frequencies"]), phases)


def _build_table(body, base):
    t, e = read_two_columns(base, "excitation.file", body["file"])
    return TableExcitation(t, e, body.get("smoothing", 0.0))


#: kind -> (the keys it needs, the keys it may take besides, its builder)
EXCITATIONS = {
    "none": ((), (), lambda body, base: NoExcitation()),
    "sine": (("amplitude", "frequency"), ("phase",),
             lambda body, base: sine(body["amplitude"], body["frequency"], body.get("phase", 0.0))),
    "sines": (("amplitudes", "frequencies"), ("phases",), _build_sines),
    "table": (("file",), ("smoothing",), _build_table),
}

EXCITATION_KEYS: dict[str, KeySpec] = {k.name: k for k in (
    KeySpec("kind", STRING, help="head-sheave displacement e(t)",
            choices=tuple(EXCITATIONS)),
    KeySpec("amplitude", NUMBER, "m", "sine: amplitude", None),
    KeySpec("frequency", NUMBER, "rad/s", "sine: angular frequency", None),
    KeySpec("phase", NUMBER, "rad", "sine: phase", 0.0),
    KeySpec("amplitudes", NUMBERS, "m", "sines: amplitudes", None),
    KeySpec("frequencies", NUMBERS, "rad/s", "sines: angular frequencies", None),
    KeySpec("phases", NUMBERS, "rad", "sines: phases (default zeros)", None),
    KeySpec("file", STRING, help="table: CSV of t [s], e [m]", default=None),
    KeySpec("smoothing", NUMBER, help="table: smoothing-spline lam (0 interpolates)", default=0.0),
)}


def build_excitation(body: dict, base=None) -> Excitation:
    """The excitation an ``[excitation]`` table describes (keys already type-checked)."""
    return kind_builder("excitation", "kind", body, EXCITATIONS, "none")(body, base)
