"""Tiny validation helpers that name the argument in backticks (scipy style)."""

from __future__ import annotations

import math

from .errors import ParameterError

#: whole numbers beyond this are beyond any hoist or model (and beyond a float's exact range)
LARGEST_WHOLE = 10**15


def shown(value) -> str:
    """``repr(value)``, or "a 401-digit number" for an integer too long to print."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**20:
        return f"a {len(str(abs(value)))}-digit number"
    return repr(value)


def not_huge(name: str, value, unit: str = "") -> None:
    """Raise naming ``name`` if ``value`` is an integer beyond :data:`LARGEST_WHOLE` (a
    401-digit literal would otherwise overflow a float deep inside numpy)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > LARGEST_WHOLE:
        raise ParameterError(f"`{name}` = {shown(value)}{_sp(unit)} is beyond any hoist or "
                             f"model (at most {LARGEST_WHOLE:.0e}); check the value and its "
                             "units")


def finite(name: str, value, unit: str = "") -> float:
    """Return ``value`` as a finite float or raise naming ``name``."""
    if isinstance(value, bool):
        raise ParameterError(f"`{name}` = {value!r} must be a number{_u(unit)}, not a boolean")
    if isinstance(value, str | bytes):
        raise ParameterError(f"`{name}` = {value!r} must be a number{_u(unit)}, not text "
                             "(no quotes)")
    not_huge(name, value, unit)
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(
            f"`{name}` = {shown(value)} must be a number{_u(unit)}"
        ) from None
    if not math.isfinite(x):
        raise ParameterError(f"`{name}` = {value!r} must be a finite number{_u(unit)}")
    return x


def positive(name: str, value, unit: str = "", why: str = "") -> float:
    """Return ``value`` as a finite float > 0 or raise naming ``name``."""
    x = finite(name, value, unit)
    if x <= 0.0:
        raise ParameterError(
            f"`{name}` = {x:g}{_sp(unit)} must be positive{': ' + why if why else ''}; "
            f"set {name.split('.')[-1]} > 0"
        )
    return x


def non_negative(name: str, value, unit: str = "", why: str = "") -> float:
    x = finite(name, value, unit)
    if x < 0.0:
        raise ParameterError(
            f"`{name}` = {x:g}{_sp(unit)} must not be negative{': ' + why if why else ''}; "
            f"set {name.split('.')[-1]} >= 0"
        )
    return x


def time_table(name: str, t, y, label: str) -> tuple:
    """Check a tabulated series (``t [s]``, ``y``): 1-D, same length >= 5, finite, ``t``
    strictly increasing; ``name`` is the case-file key, ``label`` e.g. ``"l [m]"``."""
    import numpy as np

    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape or t.size < 5:
        raise ParameterError(f"`{name}` must hold at least 5 rows of two columns t [s], {label}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        k = int(np.flatnonzero(~(np.isfinite(t) & np.isfinite(y)))[0])
        raise ParameterError(f"`{name}` holds a non-finite value in data row {k + 1} (t = "
                             f"{float(t[k])!r}, {label.split()[0]} = {float(y[k])!r}); remove "
                             "or fix it")
    big = max(float(np.max(np.abs(t))), float(np.max(np.abs(y))))
    if big > 1e9:
        raise ParameterError(f"`{name}` holds the value {big:g}, beyond any hoist (times up "
                             "to 1e9 s, lengths and displacements up to 1e9 m); check the "
                             "columns and their units")
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ParameterError(f"`{name}`: times must be strictly increasing (data row {k + 2} "
                             f"has t = {float(t[k + 1])!r} s after {float(t[k])!r} s)")
    return t, y


def _u(unit: str) -> str:
    return f" [{unit}]" if unit else ""


def _sp(unit: str) -> str:
    return f" {unit}" if unit else ""
