"""Checks of a whole case and of a result: inputs beyond any hoist, outputs never finite.

``check_case`` refuses (``ParameterError``, naming the key) an excitation or initial
amplitude larger than the shaft, an excitation table that ends inside the run off rest (a
head sheave that jumps) and a requested rope point that the motion never pays out.
``check_finite`` runs at the end of a computation and turns a non-finite result into an
error naming the input that most likely caused it, instead of a file of NaN.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, SolverError
from ..model.loads import Pulse

__all__ = ["check_case", "check_finite", "check_pulses", "check_resolution", "idle_pulses"]


def _amplitudes(case) -> list[tuple[str, float]]:
    out = []
    amps = getattr(case.excitation, "amplitudes", None)
    if amps is not None:
        key = "excitation.amplitude" if len(amps) == 1 else "excitation.amplitudes"
        out += [(key, abs(float(a))) for a in amps]
    values = getattr(case.excitation, "e", None)
    if values is not None:
        out.append(("excitation.file", float(np.max(np.abs(values)))))
    if case.initial.amplitude is not None:
        out.append(("initial.amplitude", abs(float(case.initial.amplitude))))
    return out


#: [m] the least non-zero excitation or initial amplitude (a nanometre)
MIN_AMPLITUDE = 1e-9

#: an excitation table ending inside the run must end at rest: |e| within this fraction of
#: the table's largest |e|, |de/dt| within this fraction of its largest |de/dt|
END_VALUE, END_RATE = 1e-3, 1e-2


def check_excitation_ends(excitation, t_end: float) -> None:
    """Raise if a tabulated excitation ends inside the run ``(0, t_end)`` [s] off rest.

    Outside its table e = 0: a table that ends at e ≠ 0 makes the head sheave jump (an
    infinite velocity, and a step in the rope whose strain energy is infinite), one that
    ends at de/dt ≠ 0 changes its velocity at once (an infinite force).  Neither is a
    motion a head sheave can make, and the homogenised equations cannot carry the jump
    of state it would cause: the answer would be silently wrong.
    """
    ends = getattr(excitation, "interior_ends", None)
    if ends is None:
        return
    for tb, e, ed, e_max, ed_max in ends(t_end):
        jump = abs(e) > END_VALUE * e_max + 1e-12
        kink = abs(ed) > END_RATE * ed_max + 1e-12
        if jump or kink:
            what = (f"e = {e:.3g} m" if jump else f"de/dt = {ed:.3g} m/s")
            raise ParameterError(
                f"`excitation.file`: the table ends inside the run at t = {tb:g} s with "
                f"{what}, and e = 0 outside it: the head sheave would "
                f"{'jump' if jump else 'change its velocity at once'}, which no sheave can "
                f"do; extend the table over the whole run (t from 0 to {t_end:g} s) or let "
                "it come to rest at that end (e = 0 and de/dt = 0: five rows of zeros or "
                "more, through which the spline settles)")


def check_case(case) -> None:
    """Raise for amplitudes beyond the shaft, an excitation table that ends inside the run
    off rest, and rope points that are never paid out."""
    L = case.hoist.L
    sizes = [(a, key) for key, a in _amplitudes(case) if a > 0.0]
    largest = max(sizes, default=None)
    if largest is not None and largest[0] < MIN_AMPLITUDE and not case.loads:
        key, a = largest[1], largest[0]
        raise ParameterError(
            f"`{key}` = {a:.3g} m is below {MIN_AMPLITUDE:g} m: a sway that small is under "
            "what the error control and the energy balance resolve (their tolerances scale "
            "with it and reach round-off); the model is linear, so run with an amplitude of "
            "millimetres or centimetres and scale the answer")
    for key, a in _amplitudes(case):
        if a > L:
            raise ParameterError(
                f"`{key}` = {a:g} m is larger than the shaft (L = {L:g} m): the sway would "
                "not be small and the numbers overflow; use an amplitude of centimetres")
    check_excitation_ends(case.excitation, float(case.t_end))
    given = (case.source.get("output") or {}).get("above_mass") if isinstance(
        case.source.get("output"), dict) else None
    if given is None or not case.output.above_mass:
        return
    # over the whole motion: a run that `solver.t_end` cuts short keeps the case's points
    # (NaN where the rope is shorter, which `simulate` notes)
    t = np.linspace(0.0, float(case.motion.duration), 2001)
    l_max = float(np.max(case.motion(t).length))
    for k, d in enumerate(case.output.above_mass):
        if d >= l_max:
            raise ParameterError(
                f"`output.above_mass[{k}]` = {d:g} m is never paid out: the rope below the "
                f"head sheave is at most {l_max:g} m long during the motion; use a distance "
                f"< {l_max:g} m")


#: [m/s] ventilation air faster than this is beyond any shaft's (a sway too large is then
#: blamed on `air_velocity`, not on the force coefficient)
MAX_AIR_VELOCITY = 100.0

#: the key that sets a load's size, by kind (for the refusal of one beyond any shaft)
SIZE_KEY = {"pulse": "peak", "air": "coefficient", "table": "file"}


def check_load_sizes(hoist, st, loads) -> None:
    """Raise if a load would sway the conveyance by more than the shaft: its quasi-static
    sway (force over the guide and rope stiffness, :func:`quasi_static_sway`) beyond ``L``
    is not a small sway, and the linear model does not hold (a 1e15 N pulse gave
    3.5e11 m with exit 0), or a force table that starts after the run (it would never
    act).  ``st`` is the motion on the run's grid, ``loads`` the prepared loads in the case
    file's order (``loads[k]``)."""
    from ..model.sway import quasi_static_sway

    zero = 0.0 * st.time
    total = {}
    for k, load in enumerate(loads):
        if load.kind == "table" and load.t[0] >= st.time[-1]:
            raise ParameterError(
                f"`loads[{k}].file`: the force table starts at t = {load.t[0]:g} s, when the "
                f"run has ended (t = {st.time[-1]:g} s), so it would never act; shift its "
                "times or extend the run (`solver.t_end`)")
        F, f = load.force(st) + zero, load.rope_load(st) + zero
        x = quasi_static_sway(hoist, st.length, st.acceleration, F, f)
        if x > hoist.L:
            name = SIZE_KEY.get(load.kind)
            if load.kind == "air" and abs(load.air_velocity) > MAX_AIR_VELOCITY:
                name = "air_velocity"  # a draught beyond any shaft's makes this force
            key = f"loads[{k}].{name}" if name else f"loads[{k}]"
            value = getattr(load, name, None) if name and name != "file" else None
            shown = f" = {value:g}" if isinstance(value, int | float) else ""
            raise ParameterError(
                f"`{key}`{shown} ({load.kind} load on axis {load.axis}) would sway the "
                f"conveyance by about {x:.3g} m (its force over the guide and rope "
                f"stiffness), more than the shaft (L = {hoist.L:g} m): not a small sway; "
                "check its size and units (N, N/m)")
        F0, f0 = total.get(load.axis, (zero, zero))
        total[load.axis] = (F0 + F, f0 + f)
    for axis, (F, f) in total.items():
        x = quasi_static_sway(hoist, st.length, st.acceleration, F, f)
        if x > hoist.L:
            raise ParameterError(
                f"the `loads` on axis {axis} together would sway the conveyance by about "
                f"{x:.3g} m, more than the shaft (L = {hoist.L:g} m): not a small sway; "
                "check their sizes and units (N, N/m)")


def idle_pulses(loads, t_end: float) -> tuple[str, ...]:
    """A warning for each pulse whose passages all come after the run ends (``solver.t_end``
    cuts the motion short: the pulse never acts, and the answer leaves it out)."""
    out = []
    for k, load in enumerate(loads):
        times = getattr(load, "times", ())
        if load.kind == "pulse" and times and min(times) - 0.5 * load.duration >= t_end:
            where = (f"at depth {load.depth:g} m " if load.depth is not None else "")
            out.append(f"`loads[{k}]`, the pulse {where}passed at t = {min(times):.4g} s, "
                       f"never acts: the run ends first (`solver.t_end` = {t_end:g} s); "
                       "extend the run to include it")
    return tuple(out)


def check_finite(result) -> None:
    """Raise unless the response and its energy are finite everywhere."""
    arrays = {"mass displacement": result.mass_displacement, "orders q": result.q}
    if result.energy is not None:
        arrays["energy"] = result.energy.energy
    bad = [name for name, a in arrays.items() if not np.all(np.isfinite(np.asarray(a)))]
    if not bad:
        return
    case = result.case
    big = sorted(_amplitudes(case), key=lambda kv: -kv[1])
    cause = (f"; the largest input amplitude is `{big[0][0]}` = {big[0][1]:g} m"
             if big else "")
    raise SolverError(
        f"the {bad[0]} is not finite (it overflows){cause}; check the amplitudes and "
        f"the guide preloads ({', '.join(f'{t:g}' for t in case.hoist.T0s)} N), or use a "
        "smaller `solver.dt`")


def checked(result):
    """``check_finite`` that returns the result (for a one-line call)."""
    check_finite(result)
    return result


def check_pulses(loads, settings) -> None:
    """Refuse a grid that cannot resolve a pulse (``dt <= duration/10``: docs/loads.md §8)."""
    for load in loads:
        if isinstance(load, Pulse) and load.times and settings.dt > load.duration / 10.0:
            raise ParameterError(
                f"`solver.dt` = {settings.dt:g} s cannot resolve a pulse of "
                f"{load.duration:g} s; use dt <= {load.duration / 10.0:g} s (duration/10; "
                "duration/40 for 0.05 % of its impulse)")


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


def _advice(f, t0, t1, dt, breaks, fallback: str, within: float = RESOLUTION) -> str:
    h = _resolving_dt(f, t0, t1, dt, breaks, within)
    return f"use `solver.dt` <= {h:.3g} s" if h is not None else fallback


def check_resolution(case, loads, settings) -> None:
    """Refuse an output interval ``solver.dt`` that cannot sample an input of the run.

    ``dt`` is the step of ``integrator = "newmark"`` and, under ``"auto"``, the grid on which
    the response is given and the energy balance integrated: a force table or an excitation
    that changes within ``dt`` is then dropped or aliased (a 5 ms force table fell between
    two samples and was not felt, exit 0), or its work is missed by the energy balance (a
    false blow-up).  Refused, naming the input and the ``dt`` that resolves it: a harmonic
    excitation with ω dt > π/4 (fewer than 8 samples per period), a force table or an
    excitation acceleration that the grid's linear interpolant misses by more than
    :data:`RESOLUTION` (L1).
    """
    dt, t_end = float(settings.dt), float(case.t_end)
    exc = case.excitation
    freqs = getattr(exc, "frequencies", ()) or ()
    amps = getattr(exc, "amplitudes", None)
    for k, w in enumerate(freqs):
        if amps is not None and float(amps[k]) == 0.0:
            continue
        most = MAX_PHASE_STEP.get(settings.integrator, np.pi / 4.0)
        if float(w) * dt > most:
            key = "excitation.frequency" if len(freqs) == 1 else f"excitation.frequencies[{k}]"
            raise ParameterError(
                f"`{key}` = {float(w):g} rad/s is sampled {2 * np.pi / (float(w) * dt):.2g} "
                f"times per period by `solver.dt` = {dt:g} s (the output grid, and the step "
                f"of Newmark): its motion would be aliased; use dt <= "
                f"{most / float(w):.3g} s ({2 * np.pi / most:.0f} samples per period) or a "
                "lower frequency")
    if getattr(exc, "kind", None) == "table":
        t0, t1 = max(0.0, float(exc.t[0])), min(t_end, float(exc.t[-1]))
        if t1 > t0:
            def acc(t):
                return exc.evaluate(t)[2]

            loss = interpolation_loss(acc, t0, t1, dt, exc.breakpoints())
            gaps = np.diff(exc.t)
            gap, at = float(gaps.min()), float(exc.t[int(np.argmin(gaps))])
            if loss > RESOLUTION:
                raise ParameterError(
                    f"`excitation.file`: the acceleration of the tabulated head-sheave "
                    f"motion changes faster than `solver.dt` = {dt:g} s samples it (its "
                    f"linear interpolant on that grid is {100 * loss:.3g} % off); smooth the "
                    "table (`excitation.smoothing`, e.g. 1e-4: a record's noise makes an "
                    "interpolating spline's acceleration wild), or "
                    + _advice(acc, t0, t1, dt, exc.breakpoints(), "space its rows further "
                              f"apart (its closest are {gap:.3g} s apart, at t = {at:g} s)"))
    for k, load in enumerate(loads):
        if getattr(load, "kind", None) != "table":
            continue
        t0, t1 = max(0.0, float(load.t[0])), min(t_end, float(load.t[-1]))
        if t1 <= t0:
            continue
        loss = interpolation_loss(load.at, t0, t1, dt, load.t)
        if loss > FORCE_RESOLUTION:
            raise ParameterError(
                f"`loads[{k}].file`: the force table changes faster than `solver.dt` = "
                f"{dt:g} s samples it (its linear interpolant on that grid loses "
                f"{100 * loss:.3g} % of it: the force would be missed or aliased); "
                + _advice(load.at, t0, t1, dt, load.t, "space its rows further apart",
                          FORCE_RESOLUTION))
