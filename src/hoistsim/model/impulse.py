"""The frozen hoist struck by a short lateral pulse: its modes by finite elements, the
modal impulse response and the half-sine shock spectrum (docs/pair.md §3).

A pass of two conveyances lasts 0.5–1 s against sway periods of 7–22 s: on a hoist
whose rope length hardly changes over one period it is an impulse problem.  With the
frozen hoist's modes ``φ_i`` normalised to unit modal mass and frequencies ``ω_i``, a
force ``F(t)`` on the conveyance gives ``Y(t) = Σ φ_i(l)² h_i(t)``, ``h_i'' + ω_i² h_i =
F(t)``.  An impulse ``I`` gives ``Y(t) = I Σ φ_i(l)² sin(ω_i t)/ω_i`` (the paper's
modal masses ``m_i`` are 1 here), a half-sine of duration ``d`` the exact response of
:func:`half_sine_unit` in each mode.

The modes come from linear finite elements on the frozen string (tension of Eq. (3) at
``a = 0``, or the uniform tension; the conveyance and the guides' equivalent mass
``m1 + me`` and the guide spring ``2 ke`` at the lower end), independent of both
solvers: a reference, not a solver.
"""

from __future__ import annotations

import numpy as np

from .hoist import Hoist

__all__ = ["frozen_modes", "impulse_response", "half_sine_unit", "half_sine_response",
           "half_sine_shock"]


def frozen_modes(hoist: Hoist, l: float, n_modes: int = 20,
                 elements: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """The lowest ``n_modes`` modes of the hoist frozen at rope length ``l`` [m].

    Returns
    -------
    omega : (n_modes,) [rad/s]
    phi : (n_modes,) [kg^-1/2]
        Each mode's displacement at the conveyance, the modes normalised to unit modal
        mass (``Σ φ_i(l)²/ω_i²`` is the static compliance there [m/N]).
    """
    from scipy.sparse import diags
    from scipy.sparse.linalg import eigsh

    x = np.linspace(0.0, l, elements + 1)
    h = np.diff(x)
    T = np.asarray(hoist.tension(x, l, 0.0), dtype=float) + 0.0 * x
    t_mean = 0.5 * (T[:-1] + T[1:])  # exact: the tension is linear in x
    k_e = t_mean / h
    m_e = hoist.rho1 * h / 6.0
    n = elements  # the nodes 1..N (node 0 is held at the head sheave)
    kd = np.zeros(n)
    md = np.zeros(n)
    kd[:-1] += k_e[1:] + k_e[:-1]
    kd[-1] += k_e[-1]
    md[:-1] += 2.0 * (m_e[1:] + m_e[:-1])
    md[-1] += 2.0 * m_e[-1]
    kd[-1] += 1.0 / float(hoist.pin_compliance(np.array([l]))[0])  # 2 ke
    md[-1] += hoist.end_mass
    K = diags([-k_e[1:], kd, -k_e[1:]], [-1, 0, 1], format="csc")
    M = diags([m_e[1:], md, m_e[1:]], [-1, 0, 1], format="csc")
    w2, vec = eigsh(K, k=n_modes, M=M, sigma=0.0, which="LM")
    order = np.argsort(w2)
    w2, vec = w2[order], vec[:, order]
    norm = np.sqrt(np.einsum("ni,ni->i", vec, M @ vec))
    return np.sqrt(w2), vec[-1] / norm


def impulse_response(hoist: Hoist, l: float, impulse: float, t, n_modes: int = 20):
    """``Y(t) = I Σ φ_i(l)² sin(ω_i t)/ω_i`` [m] of the frozen hoist at ``l`` [m] struck at
    ``t = 0`` by ``impulse`` [N s] on the conveyance; ``t`` [s] (any shape; 0 before)."""
    omega, phi = frozen_modes(hoist, l, n_modes)
    t = np.asarray(t, dtype=float)
    y = impulse * np.sum(phi**2 / omega * np.sin(omega * t[..., None]), axis=-1)
    return np.where(t >= 0.0, y, 0.0)


def half_sine_unit(omega: float, duration: float, t):
    """``h(t)`` of ``h'' + ω² h = sin(π t/d)`` on ``0 <= t <= d`` (zero force after, at rest
    before), exact [m per N of unit modal mass]; ``t`` [s] (any shape)."""
    t = np.asarray(t, dtype=float)
    Om = np.pi / duration
    tc = np.clip(t, 0.0, duration)
    if np.isclose(Om, omega, rtol=1e-9):  # resonance: (sin ωt − ωt cos ωt)/(2ω²)
        h = (np.sin(omega * tc) - omega * tc * np.cos(omega * tc)) / (2.0 * omega**2)
        hd = tc * np.sin(omega * tc) / 2.0
    else:
        c = 1.0 / (omega**2 - Om**2)
        h = c * (np.sin(Om * tc) - Om / omega * np.sin(omega * tc))
        hd = c * Om * (np.cos(Om * tc) - np.cos(omega * tc))
    after = t - duration
    free = h * np.cos(omega * after) + hd / omega * np.sin(omega * after)
    return np.where(t < 0.0, 0.0, np.where(t <= duration, h, free))


def half_sine_response(hoist: Hoist, l: float, peak: float, duration: float, t,
                       n_modes: int = 20):
    """``Y(t)`` [m] of the frozen hoist at ``l`` [m] under the half-sine ``peak`` [N] of
    ``duration`` [s] on the conveyance from ``t = 0``: ``Σ φ_i² peak h_i(t)``."""
    omega, phi = frozen_modes(hoist, l, n_modes)
    return peak * sum(p * p * half_sine_unit(w, duration, t)
                      for w, p in zip(omega, phi, strict=True))


def half_sine_shock(ratio) -> np.ndarray:
    """The half-sine shock spectrum of an undamped oscillator: the largest ``|x|`` over all
    time divided by the static ``peak/k``, for pulses of ``ratio = d/T`` (docs/pair.md
    (3.6)–(3.7)): ``π/2`` at ``d/T = ½``, ``√3`` at 1, ``4r cos(πr)/(1 − 4r²)`` (the
    residual) for ``r < ½``."""
    r = np.atleast_1d(np.asarray(ratio, dtype=float))
    out = np.empty_like(r)
    for k, x in enumerate(r):
        if abs(x - 0.5) < 1e-9:
            out[k] = np.pi / 2.0
            continue
        residual = abs(4.0 * x * np.cos(np.pi * x) / (1.0 - 4.0 * x * x))
        b = 1.0 / (2.0 * x)  # Ω/ω
        forced = 0.0
        if b < 1.0:  # stationary points in the pulse: cos(b ω t) = cos(ω t)
            n = np.arange(1, int(np.ceil(1.0 / b)) + 2)
            wt = np.concatenate([2.0 * np.pi * n / (1.0 + b), 2.0 * np.pi * n / (1.0 - b)])
            wt = wt[wt <= np.pi / b]
            if wt.size:
                forced = float(np.max(np.abs((np.sin(b * wt) - b * np.sin(wt))
                                             / (1.0 - b * b))))
        out[k] = max(residual, forced)
    return out if np.ndim(ratio) else out[0]
