"""The ``[motion]`` table of a case file: its keys and one builder per profile (beside the
profiles of :mod:`hoistsim.model.motion`).  Adding a profile is its class there and one
line of :data:`PROFILES` here."""

from __future__ import annotations

import numpy as np

from .._schema import NUMBER, STRING, KeySpec, kind_builder
from .._tables import read_two_columns
from ..errors import ParameterError
from .motion import TableProfile, s_curve, stationary, trapezoidal

__all__ = ["MOTION_KEYS", "PROFILES", "build_motion"]


def _check_within_guides(hoist, body: dict) -> None:
    for name in ("l_start", "l_end"):
        if name in body and not 0.0 < body[name] <= hoist.L:
            raise ParameterError(
                f"`motion.{name}` = {body[name]:.10g} m puts the conveyance outside the "
                f"guide ropes: it needs 0 < {name} <= system.L = {hoist.L:.10g} m"
            )
        if name in body:
            hoist.check_length(f"motion.{name}", body[name])


def _check_not_slack(hoist, body: dict) -> None:
    if body["a_max"] >= hoist.g:
        raise ParameterError(
            f"`motion.a_max` = {body['a_max']:g} m/s^2 would make the rope slack (the tension "
            f"is proportional to g - a): it needs a_max < g = {hoist.g:g} m/s^2"
        )


def _build_trapezoidal(body, hoist, base):
    _check_within_guides(hoist, body)
    _check_not_slack(hoist, body)
    return trapezoidal(body["l_start"], body["l_end"], body["v_max"], body["a_max"])


def _build_s_curve(body, hoist, base):
    _check_within_guides(hoist, body)
    _check_not_slack(hoist, body)
    return s_curve(body["l_start"], body["l_end"], body["v_max"], body["a_max"], body["j_max"])


def _build_stationary(body, hoist, base):
    _check_within_guides(hoist, body)
    return stationary(body["l_start"], body["duration"])


def _build_table(body, hoist, base):
    t, l = read_two_columns(base, "motion.file", body["file"])
    hoist.check_length("motion.file", l)  # the rows themselves
    motion = TableProfile(t, l, body.get("smoothing"))
    times = np.linspace(0.0, motion.duration, 20 * t.size)
    st = motion(times)
    how = ("its smoothing spline (`motion.smoothing` = "
           f"{body['smoothing']!r})" if body.get("smoothing") is not None else
           "its smoothing spline (the smoothing chosen by cross-validation)")
    off = hoist.off_guides(st.length)
    if np.any(off):
        k = int(np.argmax(off))  # the first time the spline leaves the guide ropes
        raise ParameterError(
            f"`motion.file`: every row lies within the guide ropes, but {how} reaches "
            f"l = {st.length[k]:.6g} m at t = {times[k]:.4g} s, outside 0 < l <= L = "
            f"{hoist.L:g} m: a cubic spline rounds a corner of the table (a stop at once, "
            "with the speed jumping to zero) by overshooting it; let the table decelerate "
            "to rest over a few rows, or end it short of the anchors")
    a = st.acceleration
    if np.any(~np.isfinite(a)) or np.any(a >= hoist.g):
        k = int(np.argmax(np.where(np.isfinite(a), a, np.inf)))
        raise ParameterError(
            f"`motion.file`: {how} accelerates the conveyance at {a[k]:.4g} m/s^2 at t = "
            f"{times[k]:.4g} s, which would make the hoisting rope slack (it needs a < g = "
            f"{hoist.g:g} m/s^2); smooth the table (a larger `motion.smoothing`) or space "
            "its rows further apart, so that it describes a motion a winder can make")
    return motion


#: profile -> (the keys it needs, the keys it may take besides, its builder)
PROFILES = {
    "trapezoidal": (("l_start", "l_end", "v_max", "a_max"), (), _build_trapezoidal),
    "s-curve": (("l_start", "l_end", "v_max", "a_max", "j_max"), (), _build_s_curve),
    "table": (("file",), ("smoothing",), _build_table),
    "stationary": (("l_start", "duration"), (), _build_stationary),
}

MOTION_KEYS: dict[str, KeySpec] = {k.name: k for k in (
    KeySpec("profile", STRING, help="winding motion",
            choices=tuple(PROFILES)),
    KeySpec("l_start", NUMBER, "m", "rope length at the start", None),
    KeySpec("l_end", NUMBER, "m", "rope length at the end; l_end < l_start hoists", None),
    KeySpec("v_max", NUMBER, "m/s", "largest winding speed", None),
    KeySpec("a_max", NUMBER, "m/s^2", "largest acceleration", None),
    KeySpec("j_max", NUMBER, "m/s^3", "largest jerk (s-curve)", None),
    KeySpec("duration", NUMBER, "s", "how long the hoist stands (stationary)", None),
    KeySpec("file", STRING, help="table: CSV of t [s], l [m]", default=None),
    KeySpec("smoothing", NUMBER, help="table: smoothing-spline lam (default: by GCV, for up to "
            "20 000 rows)",
            default=None),
)}


def build_motion(body: dict, hoist, base=None):
    """The motion a ``[motion]`` table describes (keys already type-checked).

    Raises
    ------
    ParameterError
        Naming the key when a profile lacks a key it needs, is given one it does not use,
        or describes an impossible motion for ``hoist``.
    """
    return kind_builder("motion", "profile", body, PROFILES)(body, hoist, base)
