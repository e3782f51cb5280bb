"""Checks of a whole case and of a result: inputs beyond any hoist, outputs never finite.

``check_case`` refuses (``ParameterError``, naming the key) an excitation or initial
amplitude larger than the shaft, an excitation table that ends inside the run off rest (a
head sheave that jumps) and a requested rope point that the motion never pays out.
``check_finite`` runs at the end of a computation and turns a non-finite result into an
error naming the input that most likely caused it, instead of a file of NaN.  What is
particular to a kind of excitation or load (its size, its sampling, its ends) the kind
checks itself (:mod:`hoistsim.model.excitation`, :mod:`hoistsim.model.load_protocol`).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, SolverError
from ..model.load_protocol import named
from ..model.sampling import RESOLUTION, Grid, interpolation_loss  # noqa: F401 - theirs too

__all__ = ["check_case", "check_finite", "check_pulses", "check_resolution", "idle_pulses"]


def _amplitudes(case) -> list[tuple[str, float]]:
    out = case.excitation.sizes()
    if case.initial.amplitude is not None:
        out.append(("initial.amplitude", abs(float(case.initial.amplitude))))
    return out


#: [m] the least non-zero excitation or initial amplitude (a nanometre)
MIN_AMPLITUDE = 1e-9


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
    case.excitation.check_ends(float(case.t_end))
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


def check_load_sizes(hoist, st, loads) -> None:
    """Raise if a load would sway the conveyance by more than the shaft: its quasi-static
    sway (force over the guide and rope stiffness, :func:`quasi_static_sway`) beyond ``L``
    is not a small sway, and the linear model does not hold (a 1e15 N pulse gave
    3.5e11 m with exit 0); the refusal names the key that sets its size (``Load.size``).
    ``st`` is the motion on the run's grid, ``loads`` the prepared loads in the case file's
    order (``loads[k]``)."""
    from ..model.sway import quasi_static_sway

    zero = 0.0 * st.time
    total = {}
    for k, load in enumerate(loads):
        F, f = load.force(st) + zero, load.rope_load(st) + zero
        x = quasi_static_sway(hoist, st.length, st.acceleration, F, f)
        if x > hoist.L:
            name, value = load.size
            key = f"loads[{k}].{name}" if name else f"loads[{k}]"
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
    """A warning for each load that never acts in the run (a pulse whose passages all come
    after ``solver.t_end``: the answer leaves it out)."""
    said = (load.idle_message(t_end, f"loads[{k}]") for k, load in enumerate(loads))
    return tuple(m for m in said if m)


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
    """Refuse an output interval that cannot carry a load (a pulse needs ``dt <=
    duration/10``: docs/loads.md §8)."""
    for k, load in enumerate(loads):
        named(k, load.check_step, settings.dt)


def check_resolution(case, loads, settings) -> None:
    """Refuse an output interval ``solver.dt`` that cannot sample an input of the run.

    ``dt`` is the step of ``integrator = "newmark"`` and, under ``"auto"``, the grid on which
    the response is given and the energy balance integrated: a force table or an excitation
    that changes within ``dt`` is then dropped or aliased (a 5 ms force table fell between
    two samples and was not felt, exit 0), or its work is missed by the energy balance (a
    false blow-up).  Each input checks itself against the grid (``check_sampling``), naming
    itself and the ``dt`` that resolves it: a harmonic excitation with ω dt > π/4 (fewer
    than 8 samples per period), a force table or an excitation acceleration that the grid's
    linear interpolant misses by more than
    :data:`~hoistsim.model.sampling.RESOLUTION` (L1), a force table after the run.
    """
    grid = Grid(float(settings.dt), float(case.t_end), settings.integrator)
    case.excitation.check_sampling(grid)
    for k, load in enumerate(loads):
        load.check_sampling(grid, f"loads[{k}]")
