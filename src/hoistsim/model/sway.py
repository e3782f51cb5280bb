"""The scale of the sway a run may have [m]: what counts as zero for the integrators and
the self-check, and the quasi-static sway of the lateral loads (docs/loads.md §5)."""

from __future__ import annotations

import numpy as np

__all__ = ["sway_amplitude", "static_sway", "quasi_static_sway"]


def sway_amplitude(hoist, kin, initial) -> float:
    """The scale of the sway [m]: the largest of the head sheave's excitation, the initial
    amplitude and the loads' :func:`static_sway` (with ``rtol`` it sets what counts as
    zero, for the integrators and for the self-check)."""
    return max(float(np.abs(kin.e).max()), abs(initial.amplitude or 0.0),
               static_sway(hoist, kin))


def static_sway(hoist, kin) -> float:
    """A scale of the sway the loads of ``kin`` cause [m]: the largest quasi-static
    ``(|F| + |f| l)/(k_g + k_r)`` along the grid (docs/loads.md §5; what counts as zero for
    an error-controlled integrator)."""
    if not kin.loaded:
        return 0.0
    return quasi_static_sway(hoist, kin.l, kin.a, kin.F, kin.f)


def quasi_static_sway(hoist, l, a, F, f) -> float:
    """The largest ``(|F| + |f| l)/(k_g + k_r)`` [m] over arrays ``(n_t,)`` of the length
    [m], the acceleration [m/s²], the force on the conveyance [N] and the rope load [N/m]."""
    l, a = np.asarray(l, float), np.asarray(a, float)
    if hoist.uniform_tension:  # a string of uniform tension T1 pulled aside at its end
        k_rope = hoist.T1 / l
    else:
        k_rope = hoist.rho1 * (hoist.g - a) / np.log1p(hoist.rho1 * l / hoist.m1)
    k = 1.0 / hoist.pin_compliance(l) + k_rope
    return float(np.max((np.abs(F) + np.abs(f) * l) / k))
