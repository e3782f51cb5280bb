"""How a solver marches: the ``[solver] integrator`` choices, between the settings and the
integrators (which know nothing of ropes or of settings).

``auto``
    Radau IIA collocation (4 stages, order 7, L-stable) with error control
    (:mod:`hoistsim.solvers.integrators.collocation`): steps chosen from an embedded
    estimate, the corners of the motion as step ends, dense output (quintic Hermite
    on each step's q, q', q'': local error O(h⁶)) onto the output grid ``k·dt`` and
    ``t_end``.  Its tolerance is ``solver.rtol / 10`` (calibrated so that the error of
    the conveyance's sway meets ``solver.rtol``: docs/verification.md §7); the run is
    repeated on the bisected steps, and the difference is the reported error estimate of
    the coarser run — the finer run is the answer.
``newmark``
    Today's fixed-step Newmark-β with ``dt`` as the step (the paper's), its error
    estimated by Richardson from the same run on every other step.
"""

from __future__ import annotations

import numpy as np

from .base import Trajectory
from .integrators import INTEGRATORS

__all__ = ["INTEGRATORS", "H_MIN", "bisected", "collocation_trajectory", "zero_level"]

#: the shortest step [s]: where a mode's frequency grows without bound (the conveyance at
#: the guide anchors) steps this short are accepted as they are and the L-stable method
#: damps what they cannot resolve
H_MIN = 1e-3
#: the integrator's tolerance as a fraction of ``solver.rtol``
TOLERANCE_FRACTION = 0.1


def zero_level(settings, amplitude: float) -> float:
    """What counts as zero in the sway [m]: ``solver.atol``, by default the integrator's
    tolerance times the sway's scale ``amplitude`` [m]
    (:func:`hoistsim.model.sway.sway_amplitude`)."""
    if settings.atol is not None:
        return settings.atol
    return TOLERANCE_FRACTION * settings.rtol * max(amplitude, 1e-12)


def bisected(steps: np.ndarray) -> np.ndarray:
    """The step ends ``steps`` [s] with every step halved: those of the finer run, which
    is the answer of ``integrator = "auto"``."""
    return np.sort(np.concatenate([steps, 0.5 * (steps[1:] + steps[:-1])]))


def collocation_trajectory(system, time: np.ndarray, q0: np.ndarray, qd0: np.ndarray,
                           settings, breakpoints, amplitude: float,
                           progress=None, estimate: bool = True,
                           steps: np.ndarray | None = None) -> Trajectory:
    """Integrate ``system`` (``system(t (k,)) -> M, C, K (k, n, n), F (k, n)``) from
    ``q0, qd0`` over ``time`` with error control; the state on ``time`` with its estimated
    error (``estimate=False``: the coarse run alone, no estimate).  ``amplitude`` [units of
    q] sets what counts as zero (``atol``).  ``steps`` [s]: take these step ends (another
    run's :attr:`Trajectory.steps`) instead of choosing them — a smaller model of the same
    motion, run for a truncation estimate, needs no finer steps than the full one."""
    from .integrators.collocation import integrate

    rtol = TOLERANCE_FRACTION * settings.rtol
    atol = zero_level(settings, amplitude)
    t0, t1 = float(time[0]), float(time[-1])
    total = t1 - t0
    report = (lambda t: progress(int(time.size * (t - t0) / total))) if progress else None
    if steps is None:
        coarse = integrate(system, (t0, t1), q0, qd0, rtol=rtol, atol=atol, t_eval=time,
                           breakpoints=breakpoints, h_min=H_MIN, method="radau4",
                           progress=report)
    else:
        coarse = integrate(system, (t0, t1), q0, qd0, rtol=rtol, atol=atol, t_eval=time,
                           breakpoints=breakpoints, method="radau4", _mesh=steps,
                           progress=report)
    if not estimate:
        return Trajectory(coarse.q, coarse.qd, coarse.qdd, 0.25, 0.5, None,
                          {"integrator": "auto", "steps": coarse.n_steps},
                          steps=coarse.t_steps)
    fine_mesh = bisected(coarse.t_steps)
    fine = integrate(system, (t0, t1), q0, qd0, rtol=rtol, atol=atol, t_eval=time,
                     breakpoints=breakpoints, method="radau4", _mesh=fine_mesh)
    info = {"integrator": "auto", "integration_method": "radau4", "steps": coarse.n_steps,
            "rejected_steps": coarse.n_rejected, "forced_steps": coarse.n_forced,
            "system_evaluations": coarse.n_system_evaluations + fine.n_system_evaluations,
            "integrator_rtol": rtol}
    return Trajectory(fine.q, fine.qd, fine.qdd, 0.25, 0.5, fine.q - coarse.q, info,
                      steps=coarse.t_steps, error_dot=fine.qd - coarse.qd)
