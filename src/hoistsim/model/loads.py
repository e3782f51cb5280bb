"""Lateral loads: a force F(t) [N] on the conveyance and a load f(t) [N/m] uniform along the
hoisting rope, each along one horizontal axis (docs/loads.md §1, §8).

Axis ``"x"`` is the plane of the head sheave, where the excitation e(t) acts; ``"y"`` the
horizontal axis normal to it.  Every load gives, on the motion evaluated at some times
(a :class:`~hoistsim.model.motion.MotionState`), ``force(st) -> (n_t,) [N]`` and
``rope_load(st) -> (n_t,) [N/m]``.  A load that needs the hoist or the whole motion
(Coriolis: the masses; a pulse: the times the conveyance passes its depth) is bound to them
once by ``prepare(hoist, motion)``, which returns a ready copy.

Each kind is a class registered in :data:`LOADS`, declaring its keys and its checks
(:mod:`hoistsim.model.load_protocol`).

The model assumes what docs/loads.md §7 states: isotropic guides whose stiffness centre lies
on the hoisting rope, so that the two axes are independent problems on the same motion.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import _validate as val
from .._schema import NUMBER, STRING, key
from .._tables import read_two_columns
from ..errors import ParameterError
from .load_protocol import (
    AXES,
    LOAD_KEYS,
    LOADS,
    Load,
    axis_key,
    check_axis,
    check_on,
    named,
    on_key,
)
from .passages import PASSING_BAND, passages  # noqa: F401 - passages is this module's too
from .sampling import FORCE_RESOLUTION, advice, interpolation_loss

__all__ = [
    "Load", "Coriolis", "AirLoad", "Pulse", "Passing", "TableLoad", "Ramp", "OMEGA_EARTH",
    "AXES", "LOADS", "LOAD_KEYS", "MAX_AIR_VELOCITY", "PASSING_DIRECTIONS", "build_loads",
    "prepare_loads", "axis_loads",
]

#: the Earth's rate of rotation [rad/s]
OMEGA_EARTH = 7.2921e-5
#: [m/s] ventilation air faster than this is beyond any shaft's (a sway too large is then
#: blamed on `air_velocity`, not on the force coefficient)
MAX_AIR_VELOCITY = 100.0


@LOADS.register
@dataclass(frozen=True, kw_only=True)
class Coriolis(Load):
    """The Coriolis force of the vertical motion: ``a_c = 2 Ω v cos(latitude)`` acts on the
    conveyance (``F = m1 a_c``, not m1 + me: the guide ropes do not move vertically) and on
    the rope (``f = ρ1 a_c``).  It points east while lowering (v > 0) in both hemispheres.

    Parameters
    ----------
    latitude : float
        [deg], in [-90, 90].
    east : {"x", "y"}
        The lateral axis that points east.
    m1, rho1 : float or None
        The masses, set by :meth:`prepare` from the hoist.
    """

    latitude: float = key(kind=NUMBER, unit="deg", help="latitude of the shaft")
    east: str = key(kind=STRING, help="the lateral axis that points east", choices=AXES)
    on: str = on_key()
    m1: float | None = None
    rho1: float | None = None
    kind = "coriolis"

    def __post_init__(self) -> None:
        object.__setattr__(self, "on", check_on("loads.on", self.on))
        val.finite("loads.latitude", self.latitude, "deg")
        if abs(self.latitude) > 90.0:
            raise ParameterError(f"`loads.latitude` = {self.latitude:g} deg must lie in "
                                 "[-90, 90]")
        check_axis("loads.east", self.east)

    @property
    def axis(self) -> str:
        return self.east

    def prepare(self, hoist, motion) -> Coriolis:
        return dataclasses.replace(self, m1=hoist.m1, rho1=hoist.rho1)

    def acceleration(self, st) -> np.ndarray:
        """``a_c = 2 Ω v cos φ`` [m/s²] (exactly 0 at a pole: cos(π/2) is 6e-17 in floats,
        a load of round-off that the self-check would judge as a real one)."""
        c = 0.0 if abs(self.latitude) == 90.0 else np.cos(np.radians(self.latitude))
        return 2.0 * OMEGA_EARTH * c * np.asarray(st.velocity)

    def force(self, st) -> np.ndarray:
        return self._mass("m1") * self.acceleration(st)

    def rope_load(self, st) -> np.ndarray:
        return self._mass("rho1") * self.acceleration(st)

    def _mass(self, name: str) -> float:
        m = getattr(self, name)
        if m is None:
            raise ParameterError("a Coriolis load must be prepared with the hoist "
                                 "(Coriolis.prepare(hoist, motion)) before it is evaluated")
        return m


@LOADS.register
@dataclass(frozen=True, kw_only=True)
class AirLoad(Load):
    """A steady aerodynamic side force ``F = ½ ρ_air C A u|u|``, ``u = v − air_velocity``.

    Parameters
    ----------
    coefficient : float
        The lateral force coefficient C [-]; its sign sets the side.
    area : float
        The reference area A [m²], > 0.
    air_velocity : float
        The ventilation air velocity [m/s], positive downward like v.
    rho_air : float
        [kg/m³], > 0.
    axis : {"x", "y"}
    """

    coefficient: float = key(kind=NUMBER, bounds=(-100.0, 100.0),
            why="a lateral force coefficient", help="lateral force coefficient C (sign: side)")
    area: float = key(kind=NUMBER, bounds=(1e-6, 1e4),
            why="a conveyance's face", unit="m^2", help="reference area A")
    air_velocity: float = key(kind=NUMBER, unit="m/s",
                              help="ventilation velocity, positive downward")
    rho_air: float = key(1.2, kind=NUMBER, bounds=(1e-3, 10.0),
            why="an air density (1.2 at the surface)", unit="kg/m^3", help="air density")
    axis: str = axis_key()
    on: str = on_key()
    kind = "air"

    def __post_init__(self) -> None:
        object.__setattr__(self, "on", check_on("loads.on", self.on))
        val.finite("loads.coefficient", self.coefficient)
        val.positive("loads.area", self.area, "m^2")
        val.finite("loads.air_velocity", self.air_velocity, "m/s")
        val.positive("loads.rho_air", self.rho_air, "kg/m^3")
        check_axis("loads.axis", self.axis)

    def force(self, st) -> np.ndarray:
        u = np.asarray(st.velocity, dtype=float) - self.air_velocity
        return 0.5 * self.rho_air * self.coefficient * self.area * u * np.abs(u)

    @property
    def size(self):
        if abs(self.air_velocity) > MAX_AIR_VELOCITY:  # a draught beyond any shaft's
            return "air_velocity", self.air_velocity
        return "coefficient", self.coefficient


@LOADS.register
@dataclass(frozen=True, kw_only=True)
class Pulse(Load):
    """A half-sine force pulse ``peak sin(π (t − t_p + d/2)/d)`` for ``|t − t_p| ≤ d/2``,
    centred at every time ``t_p`` the conveyance passes ``depth`` (``l(t_p) = depth``);
    pulses of overlapping passages add.  Its impulse is ``2 peak d/π``.

    Parameters
    ----------
    peak : float
        [N] (its sign sets the side).
    duration : float
        d [s], > 0.
    depth : float or None
        [m]; the centre times are found from the motion by :meth:`prepare`.
    times : tuple of float
        The centre times t_p [s] (Python only: given instead of ``depth``, e.g. for a
        stationary hoist, or set by :meth:`prepare`).
    axis : {"x", "y"}
    """

    peak: float = key(kind=NUMBER, bounds=(-1e8, 1e8),
            why="a lateral force on a conveyance", unit="N", help="peak of the half-sine force")
    duration: float = key(kind=NUMBER, bounds=(1e-3, 1e5),
            why="a pulse the output grid can carry (a pass lasts 0.5 to 1 s)",
            unit="s", help="its duration")
    depth: float | None = key(None, kind=NUMBER, bounds=(0.0, 2e4),
            why="a depth in any shaft", unit="m", need=True,
                              help="centred whenever l(t) = depth")
    times: tuple[float, ...] = ()
    axis: str = axis_key()
    on: str = on_key()
    kind = "pulse"

    def __post_init__(self) -> None:
        object.__setattr__(self, "on", check_on("loads.on", self.on))
        val.finite("loads.peak", self.peak, "N")
        val.positive("loads.duration", self.duration, "s")
        if self.depth is None and not self.times:
            raise ParameterError("a pulse needs `loads.depth` (or, from Python, its times)")
        if self.depth is not None:
            val.non_negative("loads.depth", self.depth, "m")
        object.__setattr__(self, "times", tuple(float(t) for t in self.times))
        check_axis("loads.axis", self.axis)

    def prepare(self, hoist, motion) -> Pulse:
        if self.depth is None:
            return self
        if self.depth > hoist.L:
            raise ParameterError(f"`loads.depth` = {self.depth:g} m lies below the guide anchors "
                                 f"(L = {hoist.L:g} m)")
        if self.duration > float(motion.duration):
            raise ParameterError(
                f"`loads.duration` = {self.duration:g} s is longer than the whole motion "
                f"({float(motion.duration):.4g} s): a passing conveyance's pulse lasts while "
                "the two overlap (a second or so); give the duration of the pass")
        times = passages(motion, self.depth, self.duration)
        if not times:
            ls = motion(np.linspace(0.0, float(motion.duration), 2001)).length
            lo, hi = float(np.min(ls)), float(np.max(ls))
            where = (f"the conveyance only reaches it (at an end of its travel, {lo:g} to "
                     f"{hi:g} m, or where it stops) and does not pass it" if lo <= self.depth
                     <= hi else f"the conveyance travels between l = {lo:g} and {hi:g} m")
            raise ParameterError(
                f"`loads.depth` = {self.depth:g} m is never passed: {where}, so the pulse of "
                "a conveyance passing there would never act; give a depth the conveyance "
                "passes, or remove the load")
        return dataclasses.replace(self, times=times)

    def force(self, st) -> np.ndarray:
        t = np.asarray(st.time, dtype=float)
        out = np.zeros_like(t)
        d = self.duration
        for tp in self.times:
            s = (t - tp) / d + 0.5
            inside = (s >= 0.0) & (s <= 1.0)
            out += np.where(inside, self.peak * np.sin(np.pi * np.clip(s, 0.0, 1.0)), 0.0)
        return out

    def breakpoints(self) -> tuple[float, ...]:
        d = self.duration
        return tuple(sorted({t + s * d / 2 for t in self.times for s in (-1.0, 1.0)}))

    size = property(lambda self: ("peak", self.peak))

    def check_step(self, dt: float) -> None:
        """A pulse needs ``dt <= duration/10`` (docs/loads.md §8)."""
        if self.times and dt > self.duration / 10.0:
            raise ParameterError(
                f"`solver.dt` = {dt:g} s cannot resolve a pulse of `loads.duration` = "
                f"{self.duration:g} s; use dt <= {self.duration / 10.0:g} s (duration/10; "
                "duration/40 for 0.05 % of its impulse), or a longer `loads.duration`")

    def idle_message(self, t_end: float, name: str) -> str | None:
        """Its passages all come after the run ends (``solver.t_end`` cuts the motion
        short: the pulse never acts, and the answer leaves it out)."""
        if not self.times or min(self.times) - 0.5 * self.duration < t_end:
            return None
        where = f"at depth {self.depth:g} m " if self.depth is not None else ""
        return (f"`{name}`, the pulse {where}passed at t = {min(self.times):.4g} s, never "
                f"acts: the run ends first (`solver.t_end` = {t_end:g} s); extend the run to "
                "include it")


#: ``loads.direction`` of a passing pulse: the sign of its force on each conveyance
PASSING_DIRECTIONS = {"apart": "pushes the two conveyances away from each other",
                      "together": "pulls them towards each other"}
#: [N s] a passing impulse beyond this is no air pulse (a 30 t skip would leave at 3 m/s)
MAX_PASSING_IMPULSE = 1e5


@LOADS.register
@dataclass(frozen=True, kw_only=True)
class Passing(Load):
    """The pulse of two conveyances passing each other (docs/pair.md §3): a half-sine in
    time, centred at each instant where ``l1 = l2``, on both conveyances of a ``[partner]``
    pair, in opposite directions along the line joining them (``shaft.between_axis``).

    Give either ``impulse`` I [N·s] (peak ``π I / (2 d)``), or the pressure model
    ``coefficient`` C, ``area`` A [m²] and ``air_density`` ρ [kg/m³] (peak
    ``C · ½ ρ (v1 − v2)² · A``).  The duration d defaults to ``(h1 + h2)/|v1 − v2|`` at
    the pass (the time the two overlap).  The pair's reader turns it into one
    :class:`Pulse` per pass and conveyance (:func:`hoistsim.analysis.pair.split`).

    Parameters
    ----------
    direction : {"apart", "together"}
        Required: the evidence does not settle the sign for every layout.
    impulse, duration, coefficient, area, air_density : float or None
    """

    direction: str = key(kind=STRING, help="passing: push the conveyances apart or pull them "
                         "together", choices=tuple(PASSING_DIRECTIONS))
    impulse: float | None = key(None, kind=NUMBER, unit="N s",
                                help="passing: its impulse, the integral of the force")
    duration: float | None = key(None, kind=NUMBER, bounds=(1e-3, 1e5),
            why="a pulse the output grid can carry (a pass lasts 0.5 to 1 s)",
            unit="s", help="its duration")
    coefficient: float | None = key(None, kind=NUMBER, bounds=(-100.0, 100.0),
            why="a lateral force coefficient",
                                    help="lateral force coefficient C (sign: side)")
    area: float | None = key(None, kind=NUMBER, bounds=(1e-6, 1e4),
            why="a conveyance's face", unit="m^2", help="reference area A")
    air_density: float | None = key(None, kind=NUMBER, unit="kg/m^3",
                                    help="passing: air density of the pressure model "
                                         "(default 1.2)")
    kind = "passing"

    def __post_init__(self) -> None:
        if self.direction not in PASSING_DIRECTIONS:
            raise ParameterError(
                f"`loads.direction` = {self.direction!r} is not known; use "
                + " or ".join(f'"{k}" ({d})' for k, d in PASSING_DIRECTIONS.items()))
        pressure = {n: getattr(self, n) for n in ("coefficient", "area", "air_density")}
        if self.impulse is not None:
            given = [n for n, v in pressure.items() if v is not None]
            if given:
                raise ParameterError(
                    f"`loads.impulse` and `loads.{given[0]}` are both given; a passing pulse "
                    "is an impulse or the pressure model (coefficient, area, air_density), "
                    "not both")
            i = val.positive("loads.impulse", self.impulse, "N s",
                             why="its side is set by `loads.direction`")
            if i > MAX_PASSING_IMPULSE:
                raise ParameterError(
                    f"`loads.impulse` = {i:g} N s is beyond any passing pulse (at most "
                    f"{MAX_PASSING_IMPULSE:g} N s, which would throw a 30 t skip sideways at "
                    "3 m/s); give the impulse in N s (typically 100 to 2000)")
        else:
            for n in ("coefficient", "area"):
                if pressure[n] is None:
                    raise ParameterError(
                        f"`loads.{n}` is missing; a passing pulse needs `loads.impulse` [N s] "
                        "or the pressure model `loads.coefficient`, `loads.area` [m^2] (and "
                        "`loads.air_density` [kg/m^3], default 1.2)")
            val.positive("loads.coefficient", self.coefficient,
                         why="its side is set by `loads.direction`")
            val.positive("loads.area", self.area, "m^2")
            rho = 1.2 if self.air_density is None else val.positive(
                "loads.air_density", self.air_density, "kg/m^3")
            if rho > 10.0:
                raise ParameterError(f"`loads.air_density` = {rho:g} kg/m^3 is no air (1.2 at "
                                     "the surface, 1.5 at 4 km depth); give it in kg/m^3")
            object.__setattr__(self, "air_density", rho)
        if self.duration is not None:
            val.positive("loads.duration", self.duration, "s")

    def peak_and_duration(self, relative_speed: float, heights: float) -> tuple[float, float]:
        """``(peak [N], duration [s])`` of the pass at relative speed ``|v1 − v2|`` [m/s] of
        conveyances of heights ``h1 + h2`` [m] (docs/pair.md (3.2)–(3.4))."""
        u = abs(float(relative_speed))
        if self.duration is not None:
            d = float(self.duration)
        elif u > 0.0:
            d = heights / u
        else:
            raise ParameterError(
                "`loads.duration` is missing and the conveyances pass at no relative speed "
                "(they stand side by side), so the pass has no duration of its own; give "
                "`loads.duration` [s]")
        if self.impulse is not None:
            return np.pi * self.impulse / (2.0 * d), d
        return self.coefficient * 0.5 * self.air_density * u * u * self.area, d

    def prepare(self, hoist, motion) -> Passing:
        raise ParameterError(
            "`loads.kind` = \"passing\" is the pulse of two conveyances passing each other, "
            "and the case has one conveyance; add a [partner] table (the second conveyance "
            "of a balanced winder) or use a `pulse` load at the passing depth")

    size = property(lambda self: ("impulse", self.impulse) if self.impulse is not None
                    else ("coefficient", self.coefficient))


@LOADS.register
@dataclass(frozen=True, kw_only=True)
class TableLoad(Load):
    """A tabulated force history on the conveyance, ``t [s], F [N]``, linearly interpolated;
    zero outside the table.

    Parameters
    ----------
    t, F : (n,) arrays
    file : str or None
        The CSV they were read from (a case file's ``loads.file``).
    axis : {"x", "y"}
    """

    t: np.ndarray
    F: np.ndarray
    file: str | None = key(None, kind=STRING, need=True,
                           help="CSV of t [s], F [N] on the conveyance (0 outside)")
    axis: str = axis_key()
    on: str = on_key()
    kind = "table"

    def __post_init__(self) -> None:
        object.__setattr__(self, "on", check_on("loads.on", self.on))
        t, F = val.time_table("loads.file", self.t, self.F, "F [N]")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "F", F)
        check_axis("loads.axis", self.axis)

    @classmethod
    def from_case(cls, keys: dict, base=None) -> TableLoad:
        t, F = read_two_columns(base, "loads.file", keys["file"])
        return cls(t=t, F=F, **keys)

    def prepare(self, hoist, motion) -> TableLoad:
        if self.t[-1] <= 0.0:
            raise ParameterError(
                f"`loads.file`: the force table ends at t = {self.t[-1]:g} s, before the "
                "motion starts (t = 0), so it would never act; shift its times")
        return self

    def at(self, t) -> np.ndarray:
        """F [N] at times ``t`` [s]: linear between the rows, zero outside the table."""
        return np.interp(np.asarray(t, dtype=float), self.t, self.F, left=0.0, right=0.0)

    def force(self, st) -> np.ndarray:
        return self.at(st.time)

    def breakpoints(self) -> tuple[float, ...]:
        """Every row: the force is linear between them, with corners at each (and a jump
        to zero at the table's ends); a record of more than 2000 rows, its ends only (a
        step end at each row would cost a block of the integrator per row)."""
        rows = self.t if self.t.size <= 2000 else self.t[[0, -1]]
        return tuple(float(t) for t in rows)

    size = ("file", None)

    def check_sampling(self, grid, name: str) -> None:
        """Refuse a table that starts after the run, or that the grid's linear interpolant
        loses more than :data:`~hoistsim.model.sampling.FORCE_RESOLUTION` of (L1)."""
        dt = grid.dt
        if self.t[0] >= grid.t_end:
            raise ParameterError(
                f"`{name}.file`: the force table starts at t = {self.t[0]:g} s, when the "
                f"run has ended (t = {grid.t_end:g} s), so it would never act; shift its "
                "times or extend the run (`solver.t_end`)")
        t0, t1 = max(0.0, float(self.t[0])), min(grid.t_end, float(self.t[-1]))
        loss = interpolation_loss(self.at, t0, t1, dt, self.t) if t1 > t0 else 0.0
        if loss > FORCE_RESOLUTION:
            raise ParameterError(
                f"`{name}.file`: the force table changes faster than `solver.dt` = "
                f"{dt:g} s samples it (its linear interpolant on that grid loses "
                f"{100 * loss:.3g} % of it: the force would be missed or aliased); "
                + advice(self.at, t0, t1, dt, self.t, "space its rows further apart",
                         FORCE_RESOLUTION))


@dataclass(frozen=True, kw_only=True)
class Ramp(Load):
    """Python only (quasi-static checks): constant loads ``F`` [N] and ``f`` [N/m] switched on
    by the smooth ramp ``S(s) = s − sin(2πs)/(2π)``, ``s = t/ramp`` (its rate a raised
    cosine; a frozen hoist then keeps a residual of ≈ 8π²/(ω₁ ramp)³ of its static sway,
    docs/loads.md §5.5), constant after ``ramp`` [s]."""

    force_value: float = 0.0
    rope_value: float = 0.0
    ramp: float = 1.0
    axis: str = "x"
    kind = "ramp"

    def __post_init__(self) -> None:
        val.finite("ramp force", self.force_value, "N")
        val.finite("ramp rope load", self.rope_value, "N/m")
        val.positive("ramp duration", self.ramp, "s")
        check_axis("ramp axis", self.axis)

    def shape(self, t) -> np.ndarray:
        s = np.clip(np.asarray(t, dtype=float) / self.ramp, 0.0, 1.0)
        return s - np.sin(2.0 * np.pi * s) / (2.0 * np.pi)

    def force(self, st) -> np.ndarray:
        return self.force_value * self.shape(st.time)

    def rope_load(self, st) -> np.ndarray:
        return self.rope_value * self.shape(st.time)

    def breakpoints(self) -> tuple[float, ...]:
        return (self.ramp,)


def build_loads(tables, base=None) -> tuple[Load, ...]:
    """The loads of a ``[[loads]]`` array of tables (keys already type-checked)."""
    return tuple(LOADS.build(body, base, name=f"loads[{k}]")
                 for k, body in enumerate(tables or ()))


def prepare_loads(loads, hoist, motion) -> tuple[Load, ...]:
    """Every load bound to the hoist and the motion (:meth:`Load.prepare`); a refusal names
    the load by its place in the case file (``loads[k].depth``)."""
    return tuple(_prepared(k, load, hoist, motion) for k, load in enumerate(loads))


def _prepared(k: int, load: Load, hoist, motion) -> Load:
    return named(k, load.prepare, hoist, motion)


def axis_loads(loads, axis: str) -> tuple[Load, ...]:
    """The loads acting along ``axis``."""
    return tuple(load for load in loads if load.axis == axis)
