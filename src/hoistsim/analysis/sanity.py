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

__all__ = ["check_case", "check_finite", "check_pulses"]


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
    t = np.linspace(0.0, float(case.motion.duration), 2001)
    l_max = float(np.max(case.motion(t).length))
    for k, d in enumerate(case.output.above_mass):
        if d >= l_max:
            raise ParameterError(
                f"`output.above_mass[{k}]` = {d:g} m is never paid out: the rope below the "
                f"head sheave is at most {l_max:g} m long during the motion; use a distance "
                f"< {l_max:g} m")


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
