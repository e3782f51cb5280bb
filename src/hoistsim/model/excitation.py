"""Head-sheave excitation e(t): the lateral displacement of the rope's top end.

Each excitation returns ``(e, de/dt, d²e/dt²)`` on a time array ([m], [m/s],
[m/s²]).  ``Sines`` is a sum of harmonics ``A_k sin(Ω_k t + φ_k)``; the paper's
case is one of them, ``0.02 sin(π t)`` m.  Each kind of ``[excitation]`` table is a class
in :data:`EXCITATIONS` that declares its keys (:func:`~hoistsim._schema.key`) and checks
itself against a run (:class:`Excitation`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .. import _validate as val
from .._schema import NUMBER, NUMBERS, STRING, Kinds, key
from .._tables import read_two_columns, smoothing_spline
from ..errors import ParameterError
from .sampling import RESOLUTION, advice, interpolation_loss

__all__ = [
    "Excitation", "NoExcitation", "Sine", "Sines", "TableExcitation", "sine", "EXCITATION_KEYS",
    "EXCITATIONS",
]

#: kind -> the class of an ``[excitation]`` table; a kind adds itself with
#: ``@EXCITATIONS.register``
EXCITATIONS = Kinds("excitation", "kind", "head-sheave displacement e(t)", default="none")
#: the keys of the ``[excitation]`` table: those of its kinds (in step with EXCITATIONS)
EXCITATION_KEYS = EXCITATIONS.schema
#: an excitation table ending inside the run must end at rest: |e| within this fraction of
#: the table's largest |e|, |de/dt| within this fraction of its largest |de/dt|
END_VALUE, END_RATE = 1e-3, 1e-2


class Excitation:
    """Base class: ``evaluate(t) -> (e, e_t, e_tt)``, each of shape ``(n_times,)``.

    ``frequencies`` are the angular frequencies [rad/s] against which resonance
    crossings are sought (none for a non-periodic excitation).
    """

    kind: str = "none"
    absent = False  # True for the excitation that is none (e = 0 by definition)

    @classmethod
    def from_case(cls, keys: dict, base=None) -> Excitation:
        """The excitation of an ``[excitation]`` table's keys (type-checked)."""
        return cls(**keys)

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where e(t) or its derivatives may jump (step ends of an adaptive
        integrator); none for a smooth excitation."""
        return ()

    n_terms = 0  # the harmonics it sums (what a run holds per time step)

    def check_terms(self, most: int) -> None:
        """Refuse more than ``most`` harmonics."""

    def sizes(self) -> list[tuple[str, float]]:
        """``(key, |amplitude| [m])``: its size, for the shaft and the nanometre floor."""
        return []

    def check_ends(self, t_end: float) -> None:
        """Refuse an excitation that would make the head sheave jump inside ``(0, t_end)``."""

    def check_sampling(self, grid) -> None:
        """Refuse an output :class:`~hoistsim.model.sampling.Grid` that aliases it."""


@EXCITATIONS.register
@dataclass(frozen=True)
class NoExcitation(Excitation):
    """e(t) = 0."""

    kind: str = "none"
    frequencies: ClassVar[tuple[float, ...]] = ()
    absent = True

    def evaluate(self, t):
        z = np.zeros_like(np.asarray(t, dtype=float))
        return z, z, z


def sine(amplitude: float, frequency: float, phase: float = 0.0) -> Sines:
    """One harmonic ``amplitude·sin(frequency·t + phase)`` ([m], [rad/s], [rad])."""
    val.finite("excitation.amplitude", amplitude, "m")
    val.positive("excitation.frequency", frequency, "rad/s")
    return Sines((float(amplitude),), (float(frequency),), (float(phase),), kind="sine")


@EXCITATIONS.register
@dataclass(frozen=True)
class Sine:
    """The ``sine`` table: one harmonic, built as :func:`sine` (its keys' declaration)."""

    kind: ClassVar[str] = "sine"
    amplitude: float = key(kind=NUMBER, bounds=(-10.0, 10.0),
            why="a head-sheave displacement", unit="m", help="amplitude")
    frequency: float = key(kind=NUMBER, bounds=(-1e7, 1e7),
            why="an excitation frequency (a winder's run up to 16 kHz)",
            unit="rad/s", help="angular frequency")
    phase: float = key(0.0, kind=NUMBER, bounds=(-1e4, 1e4),
            why="an angle whose value keeps its digits (reduce it to one turn)",
            unit="rad", help="phase")

    @classmethod
    def from_case(cls, keys: dict, base=None) -> Sines:
        return sine(**keys)


def check_sines(key: str, n: int, most: int, error=ParameterError) -> None:
    """Refuse ``n`` sines in ``excitation.<key>`` beyond the ``most`` a run sums."""
    if n > most:
        raise error(f"`excitation.{key}` has {n} sines; hoistsim sums at most {most}: merge "
                    "close frequencies or use kind = \"table\"")


@EXCITATIONS.register
@dataclass(frozen=True)
class Sines(Excitation):
    """Sum of harmonics ``e(t) = Σ A_k sin(Ω_k t + φ_k)``.

    Parameters
    ----------
    amplitudes : (n,) array
        A_k [m].
    frequencies : (n,) array
        Ω_k [rad/s], positive.
    phases : (n,) array or None
        φ_k [rad] (None: zeros).
    """

    amplitudes: tuple[float, ...] = key(kind=NUMBERS, bounds=(-10.0, 10.0),
            why="a head-sheave displacement", unit="m", help="amplitudes")
    frequencies: tuple[float, ...] = key(kind=NUMBERS, bounds=(-1e7, 1e7),
            why="an excitation frequency", unit="rad/s",
                                         help="angular frequencies")
    phases: tuple[float, ...] | None = key(None, kind=NUMBERS, bounds=(-1e4, 1e4),
            why="an angle whose value keeps its digits (reduce it to one turn)", unit="rad",
                                           help="phases (default zeros)")
    kind: str = "sines"

    def __post_init__(self) -> None:
        if self.phases is None:
            object.__setattr__(self, "phases", (0.0,) * len(self.amplitudes))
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

    @classmethod
    def from_case(cls, keys: dict, base=None) -> Sines:
        return cls(**{k: tuple(v) for k, v in keys.items()})

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)[..., None]
        A = np.asarray(self.amplitudes, float)
        W = np.asarray(self.frequencies, float)
        ph = W * t + np.asarray(self.phases, float)
        s, c = np.sin(ph), np.cos(ph)
        return (A * s).sum(-1), (A * W * c).sum(-1), -(A * W**2 * s).sum(-1)

    @property
    def n_terms(self) -> int:
        return len(self.frequencies)

    def check_terms(self, most: int) -> None:
        check_sines("frequencies", self.n_terms, most)

    def sizes(self) -> list[tuple[str, float]]:
        key = "excitation.amplitude" if len(self.amplitudes) == 1 else "excitation.amplitudes"
        return [(key, abs(float(a))) for a in self.amplitudes]

    def check_sampling(self, grid) -> None:
        """Refuse ω dt beyond the grid's :attr:`~hoistsim.model.sampling.Grid.phase_step`
        (8 samples per period for Newmark, 4 under the error-controlled integrator)."""
        dt, most, one = grid.dt, grid.phase_step, len(self.frequencies) == 1
        for k, w in enumerate(self.frequencies):
            if float(self.amplitudes[k]) == 0.0 or float(w) * dt <= most:
                continue
            key = "excitation.frequency" if one else f"excitation.frequencies[{k}]"
            raise ParameterError(
                f"`{key}` = {float(w):g} rad/s is sampled {2 * np.pi / (float(w) * dt):.2g} "
                f"times per period by `solver.dt` = {dt:g} s (the output grid, and the step "
                f"of Newmark): its motion would be aliased; use dt <= "
                f"{most / float(w):.3g} s ({2 * np.pi / most:.0f} samples per period) or a "
                "lower frequency")


@EXCITATIONS.register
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
    file : str or None
        The CSV they were read from (a case file's ``excitation.file``).
    """

    t: np.ndarray
    e: np.ndarray
    smoothing: float | None = key(0.0, kind=NUMBER,
                                  help="smoothing-spline lam (0 interpolates)")
    kind: str = "table"
    file: str | None = key(None, kind=STRING, help="CSV of t [s], e [m]", need=True)
    frequencies: ClassVar[tuple[float, ...]] = ()

    def __post_init__(self) -> None:
        t, e = val.time_table("excitation.file", self.t, self.e, "e [m]")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "e", e)
        object.__setattr__(self, "_spline", smoothing_spline("excitation", t, e, self.smoothing))

    @classmethod
    def from_case(cls, keys: dict, base=None) -> TableExcitation:
        t, e = read_two_columns(base, "excitation.file", keys["file"])
        return cls(t, e, keys.get("smoothing", 0.0), file=keys["file"])

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        tc = np.clip(t, self.t[0], self.t[-1])
        sp = self._spline
        return tuple(np.where(inside, sp(tc, k), 0.0) for k in range(3))

    def breakpoints(self) -> tuple[float, ...]:
        """The table's ends [s]: outside it e = 0, so its derivatives jump there."""
        return (float(self.t[0]), float(self.t[-1]))

    def sizes(self) -> list[tuple[str, float]]:
        return [("excitation.file", float(np.max(np.abs(self.e))))]

    def check_ends(self, t_end: float) -> None:
        """Refuse a table that ends inside the run ``(0, t_end)`` [s] off rest.

        Outside its table e = 0: a table that ends at e ≠ 0 makes the head sheave jump (an
        infinite velocity, and a step in the rope whose strain energy is infinite), one that
        ends at de/dt ≠ 0 changes its velocity at once (an infinite force).  Neither is a
        motion a head sheave can make, and the homogenised equations cannot carry the jump
        of state it would cause: the answer would be silently wrong.  The jump is judged
        against the table's largest |e| and |de/dt| (:data:`END_VALUE`, :data:`END_RATE`).
        """
        ends = [tb for tb in self.breakpoints() if 0.0 < tb < t_end]
        if not ends:
            return
        e, ed, _ = self.evaluate(np.linspace(self.t[0], self.t[-1], 4001))
        e_max, ed_max = float(np.max(np.abs(e))), float(np.max(np.abs(ed)))
        for tb in ends:
            v, vd, _ = (float(x[0]) for x in self.evaluate(np.array([tb])))
            jump = abs(v) > END_VALUE * e_max + 1e-12
            kink = abs(vd) > END_RATE * ed_max + 1e-12
            if jump or kink:
                what = (f"e = {v:.3g} m" if jump else f"de/dt = {vd:.3g} m/s")
                raise ParameterError(
                    f"`excitation.file`: the table ends inside the run at t = {tb:g} s with "
                    f"{what}, and e = 0 outside it: the head sheave would "
                    f"{'jump' if jump else 'change its velocity at once'}, which no sheave "
                    f"can do; extend the table over the whole run (t from 0 to {t_end:g} s) "
                    "or let it come to rest at that end (e = 0 and de/dt = 0: five rows of "
                    "zeros or more, through which the spline settles)")

    def check_sampling(self, grid) -> None:
        """Refuse an acceleration that the grid's linear interpolant misses by more than
        :data:`~hoistsim.model.sampling.RESOLUTION` (L1) over the run."""
        dt = grid.dt
        t0, t1 = max(0.0, float(self.t[0])), min(grid.t_end, float(self.t[-1]))
        if t1 <= t0:
            return

        def acc(t):
            return self.evaluate(t)[2]

        loss = interpolation_loss(acc, t0, t1, dt, self.breakpoints())
        gaps = np.diff(self.t)
        gap, at = float(gaps.min()), float(self.t[int(np.argmin(gaps))])
        if loss > RESOLUTION:
            raise ParameterError(
                f"`excitation.file`: the acceleration of the tabulated head-sheave motion "
                f"changes faster than `solver.dt` = {dt:g} s samples it (its linear "
                f"interpolant on that grid is {100 * loss:.3g} % off); smooth the table "
                "(`excitation.smoothing`, e.g. 1e-4: a record's noise makes an interpolating "
                "spline's acceleration wild), or "
                + advice(acc, t0, t1, dt, self.breakpoints(), "space its rows further apart "
                         f"(its closest are {gap:.3g} s apart, at t = {at:g} s)"))
