"""Lateral natural frequencies of the frozen hoist, by every method of the paper and more.

The frozen problem at rope length ``l`` [m] and acceleration ``a`` [m/s²] is

    (T1 φ')' + rho1 ω² φ = 0  on 0 < x < l,   φ(0) = 0,
    T1(l) φ'(l) + (2 ke − (m1 + me) ω²) φ(l) = 0,

with ``T1 = [m1 + rho1 (l − x)](g − a)`` (Eqs. (3), (6), (7)).  Multiplying the
end condition by the guide compliance ``w = 1/(2 ke)`` gives

    (1 − (m1 + me) ω² w) φ(l) + w T1(l) φ'(l) = 0,

which is finite and becomes the pinned condition φ(l) = 0 at ``l = L``.

Methods (docs/theory.md §3):

``modified``
    φ = sin(ω x / c) with the paper's wave velocity c of Eq. (16) (closed form
    :meth:`Hoist.wave_velocity`): the corrected Eq. (15).
``constant``
    The same with ``c = sqrt(Tc / rho1)``; ``Tc`` is the tension at the conveyance
    (``"bottom"``, default), at the head sheave (``"top"``) or their mean.
``exact``
    Bessel functions J0/Y0 of ``z = 2 ω sqrt(s/(g − a))``, ``s = l − x + m1/rho1``.
``numerical``
    An independent Chebyshev-collocation generalised eigen-solve.

Every bracketing method writes the frequency equation as
``α sin Δ + β cos Δ = 0`` with ``β >= 0``, where Δ is the phase that the rope
accumulates from the head sheave to the conveyance (``Δ = ω l / c`` for the sine
methods, the Bessel phase difference for ``exact``).  Mode ``i`` is the unique
root with ``(i − 1)π < Δ <= iπ`` (it has ``i − 1`` interior nodes), found by a
vectorised bracketing solver on a function that is continuous on the bracket —
so no mode can be missed or found twice, and ``w = 0`` needs no special case.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .. import _validate as val
from ..errors import ParameterError, SolverError
from ..model.hoist import Hoist
from ..model.jet import Jet
from ..model.spectrum import (
    check_modes,
    constant_wave_velocity,
    sine_frequencies,
    sine_residual,
)

__all__ = ["FREQUENCY_METHODS", "natural_frequencies"]

Method = Literal["modified", "constant", "exact", "numerical"]
FREQUENCY_METHODS: tuple[str, ...] = ("modified", "constant", "exact", "numerical")
_TOL = {"xrtol": 4 * np.finfo(float).eps, "xatol": 1e-300, "fatol": 0.0, "frtol": 0.0}


# ----------------------------------------------------------------------------
# frequency equations, written once for arrays and for jets
# ----------------------------------------------------------------------------
def _bessel_phase(z: np.ndarray) -> np.ndarray:
    """Continuous (unwrapped) phase θ0(z) of J0 + i Y0, DLMF 10.18 [rad]; θ0(0+) = −π/2."""
    from scipy import special

    base = np.arctan2(special.y0(z), special.j0(z))
    # DLMF 10.18.18 for nu = 0; accurate to < 1e-3 rad for z >= 3.5, where it picks the branch
    zz = np.maximum(z, 3.5)
    est = zz - 0.25 * np.pi - 1.0 / (8.0 * zz) + 25.0 / (384.0 * zz**3)
    wrapped = base + 2.0 * np.pi * np.round((est - base) / (2.0 * np.pi))
    return np.where(z < 3.5, base, wrapped)


def _exact_z(hoist: Hoist, omega, l, a):
    """Bessel arguments at the head sheave and at the conveyance (docs/theory.md §3.3)."""
    ga = hoist.g - a
    s_top = l + hoist.m1 / hoist.rho1
    s_bot = hoist.m1 / hoist.rho1
    return 2.0 * omega * np.sqrt(s_top / ga), 2.0 * omega * np.sqrt(s_bot / ga)


def _exact_phase_function(omega, i, l, a, w, hoist: Hoist):
    """G(ω) = Δ − (i−1)π − π/2 − atan2(α, β) for the exact (Bessel) method."""
    z0, z1 = _exact_z(hoist, omega, l, a)
    delta = _bessel_phase(z0) - _bessel_phase(z1)
    from scipy import special

    j0, y0, j1, y1 = special.j0(z1), special.y0(z1), special.j1(z1), special.y1(z1)
    M0 = np.hypot(j0, y0)
    dM0 = -(j0 * j1 + y0 * y1) / M0
    k = 2.0 * hoist.m1 * omega**2 / z1  # T1(l) dz/dx / y'(z) factor [N/m]
    alpha = (1.0 - hoist.end_mass * omega**2 * w) * M0 - w * k * dM0
    beta = w * k * 2.0 / (np.pi * z1 * M0)
    return delta - (i - 1) * np.pi - 0.5 * np.pi - np.arctan2(alpha, beta)


def _solve(f, lo, hi, args, what: str) -> np.ndarray:
    """Chandrupatla's bracketing method (scipy), for the exact method's phase function."""
    from scipy.optimize.elementwise import find_root

    res = find_root(f, (lo, hi), args=args, tolerances=_TOL)
    if not np.all(res.success):
        bad = np.flatnonzero(~np.asarray(res.success).ravel())
        raise SolverError(
            f"the {what} frequency equation could not be solved at {bad.size} point(s) "
            f"(status {np.asarray(res.status).ravel()[bad[0]]}); this is a bug: please report "
            "the case file"
        )
    return res.x


# ----------------------------------------------------------------------------
# the driver
# ----------------------------------------------------------------------------
def _numbers(name: str, value) -> np.ndarray:
    """``value`` as a float array (at least 1-D), or a ParameterError naming ``name``."""
    if isinstance(value, str | bytes) or (isinstance(value, np.ndarray)
                                          and value.dtype.kind not in "iuf"):
        raise ParameterError(f"`{name}` = {value!r} must be numbers")
    try:
        return np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"`{name}` = {value!r} must be numbers (a number or an array "
                             "of them)") from None


def natural_frequencies(
    hoist: Hoist,
    lengths,
    n_modes: int,
    *,
    method: Method = "exact",
    accel=0.0,
    constant_tension: str = "bottom",
    n_cheb: int = 48,
) -> np.ndarray:
    """Natural frequencies ω_1..ω_N [rad/s] of the frozen hoist at each rope length.

    Parameters
    ----------
    hoist : Hoist
        The hoist (a rail-guided one from :meth:`Hoist.as_rail`).
    lengths : (n_l,) array_like
        Rope lengths l [m], each in 0 < l <= L.
    n_modes : int
        Number of modes N >= 1.
    method : {"modified", "constant", "exact", "numerical"}
        See the module docstring.
    accel : float or (n_l,) array_like
        Rope acceleration a [m/s²] (frozen), a < g.
    constant_tension : {"bottom", "top", "mean"}
        Tension of the `constant` method.
    n_cheb : int
        Chebyshev polynomial degree of the `numerical` method.

    Returns
    -------
    omega : (n_l, N) ndarray
        Ascending natural frequencies [rad/s].
    """
    l = _numbers("lengths", lengths)
    if l.ndim != 1:
        raise ParameterError(f"`lengths` has shape {l.shape}: give one length per row, a 1-D "
                             "array of lengths [m]")
    hoist.check_length("lengths", l)
    a = _numbers("accel", accel)
    if a.ndim > 1 or a.size not in (1, l.size):
        raise ParameterError(f"`accel` has shape {a.shape}: give one acceleration [m/s^2] or "
                             f"one per length ({l.size})")
    if not np.all(np.isfinite(a)):
        raise ParameterError("`accel` holds a non-finite value; give finite accelerations "
                             "[m/s^2]")
    a = np.broadcast_to(a.reshape(-1) if a.size > 1 else a.reshape(()), l.shape)
    hoist.check_acceleration("accel", a)
    n_modes = check_modes(n_modes)
    from .budget import check_api_frequencies

    check_api_frequencies(l.size, n_modes, method)
    if method not in ("modified", "constant", "exact", "numerical"):
        raise ParameterError(f"`method` = {method!r} is not known; use \"modified\", "
                             "\"constant\", \"exact\" or \"numerical\"")
    if method == "numerical" and (isinstance(n_cheb, bool)
                                  or not isinstance(n_cheb, int | np.integer)
                                  or not 2 <= n_cheb <= 4000):
        raise ParameterError(f"`n_cheb` = {n_cheb!r} must be a whole number from 2 to 4000 "
                             "(the Chebyshev degree; raised to 2 n_modes + 8 if lower)")
    if method == "numerical":
        return _numerical(hoist, l, a, n_modes, n_cheb)
    L2, A2 = l[:, None], a[:, None]
    if method == "exact" and hoist.uniform_tension:
        # a uniform tension has the sine modes sin(ωx/c), c = sqrt(T1/ρ1), as its exact
        # modes: the Bessel functions are those of the gravity law's linear tension
        return sine_frequencies(hoist, L2, A2, n_modes, hoist.wave_velocity(L2, A2), method)
    if method in ("modified", "constant"):
        c = (
            hoist.wave_velocity(L2, A2)
            if method == "modified"
            else constant_wave_velocity(hoist, L2, A2, constant_tension)
        )
        return sine_frequencies(hoist, L2, A2, n_modes, c, method)
    if method == "exact":
        i = np.arange(1, n_modes + 1)[None, :]
        # Δ(ω) lies in [ω τ, ω τ + π/4] with τ = l / c_modified (docs/theory.md §3.3)
        tau = L2 / hoist.wave_velocity(L2, A2)
        w = hoist.guide_compliance(L2)
        lo = np.maximum((i - 1.25) * np.pi, 1e-9) / tau
        hi = (i + 0.25) * np.pi / tau
        return _solve(
            lambda om, i, l, a, w: _exact_phase_function(om, i, l, a, w, hoist),
            lo, hi, (i, L2, A2, w), method,
        )
    raise ParameterError(f"`method` = {method!r} is not known; use one of "
                         f"{', '.join(FREQUENCY_METHODS)}")


# ----------------------------------------------------------------------------
# independent check: Chebyshev collocation
# ----------------------------------------------------------------------------
def _cheb(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev points on [0, 1] (0 first) and the differentiation matrix (Trefethen)."""
    k = np.arange(n + 1)
    u = np.cos(np.pi * k / n)  # 1 .. -1
    cc = np.where((k == 0) | (k == n), 2.0, 1.0) * (-1.0) ** k
    du = u[:, None] - u[None, :]
    D = np.outer(cc, 1.0 / cc) / (du + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    xi = (1.0 - u) / 2.0  # 0 .. 1
    return xi, -2.0 * D  # d/dxi = -2 d/du


def _numerical(hoist: Hoist, l, a, n_modes: int, n: int) -> np.ndarray:
    """Generalised eigen-solve A φ = ω² B φ on Chebyshev points in ξ = x/l."""
    import scipy.linalg

    if n < 2 * n_modes + 8:
        n = 2 * n_modes + 8
    xi, D = _cheb(n)
    out = np.empty((l.size, n_modes))
    w_all = hoist.guide_compliance(l)
    for k, (lk, ak, wk) in enumerate(zip(l, a, w_all, strict=True)):
        T = hoist.tension(lk * xi, lk, ak)
        Dx = D / lk
        A = -(Dx @ (T[:, None] * Dx))
        B = np.eye(n + 1) * hoist.rho1
        # row n: the conveyance equation in compliance form
        A[n] = wk * T[n] * Dx[n]
        A[n, n] += 1.0
        B[n] = 0.0
        B[n, n] = wk * hoist.end_mass
        # y(0) = 0: drop row and column 0; then equilibrate the rows (the pencil's
        # eigenvalues do not change, and the round-off of the small ones drops from
        # ~1e-8 to ~1e-13: LAPACK's ggev does not balance)
        A, B = A[1:, 1:], B[1:, 1:]
        r = 1.0 / np.abs(A).max(axis=1)
        lam = scipy.linalg.eigvals(A * r[:, None], B * r[:, None])
        lam = lam[np.isfinite(lam)]
        lam = np.sort(lam.real[(np.abs(lam.imag) <= 1e-8 * np.abs(lam)) & (lam.real > 0)])
        if lam.size < n_modes:
            raise SolverError(
                f"the Chebyshev eigen-solve found only {lam.size} modes at l = {lk:g} m; "
                "increase `n_cheb`"
            )
        out[k] = np.sqrt(lam[:n_modes])
    return out


# ----------------------------------------------------------------------------
# frequencies along a motion, with time derivatives
# ----------------------------------------------------------------------------
def _bessel_jets(z: Jet):
    """J0, Y0, J1, Y1 of a jet argument, from J0' = −J1, J1' = J0 − J1/z (and the same for Y)."""
    from scipy import special

    out = []
    for f0, f1 in ((special.j0, special.j1), (special.y0, special.y1)):
        v0, v1 = f0(z.f), f1(z.f)
        out.append(z.chain(v0, -v1, -v0 + v1 / z.f))
        out.append(z.chain(v1, v0 - v1 / z.f, -v1 - v0 / z.f + 2.0 * v1 / z.f**2))
    j0, j1, y0, y1 = out
    return j0, y0, j1, y1


def _exact_residual(hoist: Hoist, omega: Jet, l: Jet, a: Jet):
    """Determinant form of the exact frequency equation, smooth in ω, l and a (for a uniform
    tension the sine equation, exact there)."""
    if hoist.uniform_tension:
        c = hoist.wave_velocity(l, a)
        return sine_residual(hoist, omega * l / c, l, a, c)
    ga = hoist.g - a
    z0 = 2.0 * omega * ((l + hoist.m1 / hoist.rho1) / ga).sqrt()
    z1 = 2.0 * omega * ((hoist.m1 / hoist.rho1) / ga).sqrt()
    w = hoist.guide_compliance(l)
    J0t, Y0t, _, _ = _bessel_jets(z0)
    J0b, Y0b, J1b, Y1b = _bessel_jets(z1)
    k = 2.0 * hoist.m1 * omega * omega / z1
    m = 1.0 - hoist.end_mass * omega * omega * w
    RJ = m * J0b + w * k * J1b
    RY = m * Y0b + w * k * Y1b
    return J0t * RY - Y0t * RJ


def harmonic_response(hoist: Hoist, length: float, Omega: float, x, accel: float = 0.0):
    """Exact steady-state sway of a stationary hoist driven by ``e(t) = sin(Ω t)`` at the top.

    Solves ``(T1 y')' + rho1 Ω² y = 0``, ``y(0) = 1`` and the conveyance condition
    ``(1 − (m1+me) Ω² w) y(l) + w T1(l) y'(l) = 0`` with Bessel functions (§3.3), so the
    response is ``y(x) sin(Ω t)``.

    Parameters
    ----------
    hoist : Hoist
    length : float
        Rope length l [m].
    Omega : float
        Excitation frequency Ω [rad/s], not a natural frequency.
    x : array_like
        Depths 0 <= x <= l [m].
    accel : float
        Frozen acceleration [m/s²].

    Returns
    -------
    ndarray
        Amplitude of y at ``x`` per metre of head-sheave amplitude [m/m].
    """
    from scipy import special

    length = val.finite("length", length, "m")
    hoist.check_length("length", length)
    Omega = val.positive("Omega", Omega, "rad/s")
    accel = val.finite("accel", accel, "m/s^2")
    hoist.check_acceleration("accel", accel)
    x = _numbers("x", x)
    if np.any(~np.isfinite(x)) or np.any(x < 0.0) or np.any(x > length * (1 + 1e-12)):
        raise ParameterError(f"`x` must hold depths 0 <= x <= l = {length:g} m below the "
                             "head sheave")
    ga = hoist.g - accel
    s = length - x + hoist.m1 / hoist.rho1
    z = 2.0 * Omega * np.sqrt(s / ga)
    z0, z1 = _exact_z(hoist, Omega, length, accel)
    w = float(hoist.guide_compliance(length))
    k = 2.0 * hoist.m1 * Omega**2 / z1
    m = 1.0 - hoist.end_mass * Omega**2 * w
    RJ = m * special.j0(z1) + w * k * special.j1(z1)
    RY = m * special.y0(z1) + w * k * special.y1(z1)
    A, B = np.linalg.solve([[special.j0(z0), special.y0(z0)], [RJ, RY]], [1.0, 0.0])
    return A * special.j0(z) + B * special.y0(z)


__all__ += ["constant_wave_velocity", "harmonic_response"]
