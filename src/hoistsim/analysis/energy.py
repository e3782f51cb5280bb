"""Vibration energy and its rate of change (the paper's Section 3, Eqs. (24)–(31)).

The energy of Eq. (24),

    E = ½ ∫₀^l [ρ1 (Dy/Dt)² + T1 y_x²] dx + ½ (m1 + me) Ẏ² + ½ (2 ke) Y²,

is evaluated from the field of either solver.  Its rate follows from the control-
volume balance (docs/theory.md §9); with ``V0 = ė + v y_x(0)``:

    dE/dt = (ρ1 v/2) V0² − (v/2) T1(0) y_x(0)² − T1(0) y_x(0) ė        (top boundary)
            − (ȧ/2) ∫₀^l [m1 + ρ1 (l − x)] y_x² dx                      (jerk)
            + (dke/dt) Y²                                               (guide stiffness)
            + ∫₀^l f Dy/Dt dx + F Ẏ                                     (lateral loads)

The printed Eq. (29) adds ``v T1(l) y_x(l)²`` (the boundary x = l is a material point,
where the conveyance equation cancels every flux), multiplies the jerk term by
``(g − a)`` (then not a power) and has no guide-stiffness term;
``energy_rate_paper`` evaluates it as printed, for comparison.

Each solver computes what this needs of its own field (:class:`EnergyTerms`: the rope's
kinetic and strain energy, the conveyance's displacement and rate, the pull at the
head sheave); :func:`energy_history` combines them, once, inside the solve.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..model.hoist import PIN_COMPLIANCE, Hoist
from ..model.jet import Jet
from ..model.kinematics import Kinematics
from ..solvers.base import EnergyTerms

__all__ = ["EnergyHistory", "energy_history", "add_energies"]


@dataclass(frozen=True)
class EnergyHistory:
    """Energy of the lateral vibration along a run; every array is ``(n_t,)``.

    Attributes
    ----------
    time : [s]
    energy : [J]
        E(t) of Eq. (24).
    kinetic_rope, strain_rope, kinetic_mass, guide_spring : [J]
        Its four parts.
    energy_rate : [W]
        The corrected control-volume rate, ``top_flux + jerk_term + guide_term + load_term``.
    top_flux, jerk_term, guide_term, load_term : [W]
        Its four terms (``load_term``: the power of the lateral loads, docs/loads.md §4).
    energy_rate_numeric : [W]
        Fourth-order differences of ``energy`` (one-sided at the ends and next to a shorter
        last interval; :func:`_derivative`): on a
        short rope E oscillates at twice its mode frequencies, and a second-order difference
        errs by ``(2ωΔt)²/6`` of that part — 8 % for the 34 rad/s mode of a 5 m rope at
        Δt = 0.01 s; the fourth-order one by ``(2ωΔt)⁴/30``, 0.7 %.
    energy_rate_paper : [W]
        The printed Eq. (29) evaluated on the same field.
    corner_jump : [J]
        Where the acceleration jumps (the corners of a trapezoidal profile) the jerk is a
        Dirac impulse and E jumps by ``−(Δa/2) ∫ [m1 + ρ1(l − x)] y_x² dx``; the jump is
        stored at the first sample after the corner (zero elsewhere), evaluated at the
        corner itself (the strain energy just after it, extrapolated from the samples
        after it).
    breaks : (k,) ndarray
        The corners of the motion [s] (where its acceleration or jerk jumps, so that dE/dt
        jumps): the balance integrates dE/dt on each side of them, not across (empty:
        none known; the one array not on the time grid).
    """

    time: np.ndarray
    energy: np.ndarray
    kinetic_rope: np.ndarray
    strain_rope: np.ndarray
    kinetic_mass: np.ndarray
    guide_spring: np.ndarray
    energy_rate: np.ndarray
    top_flux: np.ndarray
    jerk_term: np.ndarray
    guide_term: np.ndarray
    energy_rate_numeric: np.ndarray
    energy_rate_paper: np.ndarray
    corner_jump: np.ndarray
    load_term: np.ndarray | None = None
    breaks: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        if self.load_term is None:
            object.__setattr__(self, "load_term", np.zeros_like(self.energy))

    @property
    def balance_residual(self) -> np.ndarray:
        """``(E(t) − E(0) − ∫₀ᵗ dE/dt − Σ corner jumps) / max E`` [-], ``(n_t,)``.

        The integral is the trapezoidal rule with its Euler–Maclaurin correction on each
        interval (fourth order), so that a resolved solution closes to far below
        the tolerances it is judged by; an unresolved or unstable one does not.
        """
        scale = np.max(np.abs(self.energy)) or 1.0
        return _residual(self.time, self.energy, self.energy_rate,
                         np.cumsum(self.corner_jump), scale, self.breaks)

    @property
    def quadrature_error(self) -> np.ndarray:
        """The estimated error of :attr:`balance_residual` [-] that comes from integrating
        dE/dt on the output grid, ``(n_t,)``: ``|R_h − R_2h| / 15``, the same balance on every
        other sample (the rule and the differences of dE/dt it corrects with are fourth
        order on every interval, the ends too), carried to the odd samples.

        Where it accounts for the residual, the output interval ``dt`` — not the solution —
        limits the check (a pulse, or the high rope modes of a short rope in ``dE/dt``).
        """
        n = self.time.size
        if n < 10:
            return np.zeros(n)
        scale = np.max(np.abs(self.energy)) or 1.0
        cum = np.cumsum(self.corner_jump)
        coarse = _residual(self.time[::2], self.energy[::2], self.energy_rate[::2], cum[::2],
                           scale, self.breaks)
        est = np.abs(self.balance_residual[::2] - coarse) / 15.0
        out = np.repeat(est, 2)[:n]
        out[1:-1:2] = np.maximum(est[:-1], est[1:])[: out[1:-1:2].size]
        return out

    @property
    def smooth(self) -> np.ndarray:
        """Samples where dE/dt is defined: not at a corner, not the first or last sample."""
        ok = np.ones(self.time.size, dtype=bool)
        for k in np.flatnonzero(self.corner_jump):  # the stencil spans k − 2 … k + 2
            ok[max(k - 2, 0) : k + 2] = False
        ok[[0, 1, -2, -1]] = False
        return ok

    def variables(self) -> dict[str, np.ndarray]:
        """The energy variables of :data:`hoistsim.analysis.variables.ENERGY_VARIABLES`."""
        return {
            "energy": self.energy,
            "energy_kinetic_rope": self.kinetic_rope,
            "energy_strain_rope": self.strain_rope,
            "energy_kinetic_mass": self.kinetic_mass,
            "energy_guide_spring": self.guide_spring,
            "energy_rate": self.energy_rate,
            "energy_rate_top_flux": self.top_flux,
            "energy_rate_jerk": self.jerk_term,
            "energy_rate_guide": self.guide_term,
            "energy_rate_loads": self.load_term,
            "energy_rate_numeric": self.energy_rate_numeric,
            "energy_rate_paper": self.energy_rate_paper,
            "energy_corner_jump": self.corner_jump,
            "energy_balance_residual": self.balance_residual,
        }


def energy_history(hoist: Hoist, kin: Kinematics, terms: EnergyTerms,
                   breaks=()) -> EnergyHistory:
    """Energy, its parts, and its rate (corrected, numerical, printed) of a solution.

    Parameters
    ----------
    hoist : Hoist
    kin : Kinematics
        The run's prescribed motion and excitation, ``(n_t,)`` arrays.
    terms : EnergyTerms
        What the solver computed of its own field (:meth:`Model.energy_terms`).
    breaks : sequence of float
        The motion's corners [s] (``motion.breakpoints()``): the balance integrates dE/dt
        on each side of them and the jump of E is evaluated at them, so that a corner
        between two samples costs no order of the check (without them: first order there).
    """
    h, f = hoist, terms
    l, v, a, jerk = kin.l, kin.v, kin.a, kin.jerk
    kinetic_mass = 0.5 * h.end_mass * f.Y_dot**2
    w = h.pin_compliance(l)  # 2 ke capped at the anchor
    guide_spring = 0.5 * f.Y**2 / w
    E = f.kinetic_rope + f.strain_rope + kinetic_mass + guide_spring

    T0, Tl = h.tension(0.0, l, a), h.tension(l, l, a)
    yx0 = f.top_pull / T0  # the head-sheave slope from the consistent flux (docs/theory.md §9)
    V0 = kin.ed + v * yx0
    top = 0.5 * h.rho1 * v * V0**2 - 0.5 * v * T0 * yx0**2 - T0 * yx0 * kin.ed
    # −(ȧ/2)∫[m1 + ρ1(l − x)] y_x² dx; none for a uniform tension, which a does not change
    jerk_term = jerk * h.tension_sensitivity(a) * f.strain_rope
    guide_term = _ke_rate(h, kin) * f.Y**2
    load_term = np.zeros_like(E) if f.load_power is None else f.load_power
    rate = top + jerk_term + guide_term + load_term
    # as printed: the same top terms, + v T1(l) y_x(l)², and the jerk term with (g − a)
    # inside the integral, i.e. −(ȧ/2) ∫ T1 y_x² dx = −ȧ · strain_rope
    paper = top + v * Tl * f.slope_at_mass**2 - jerk * f.strain_rope
    numeric = _derivative(E, kin.time)
    # corners: a jumps by more than the jerk on either side explains (at a corner of an
    # S-curve the jerk itself jumps, a does not); E jumps with the strain energy
    da = np.diff(a)
    slope = np.maximum(np.abs(jerk[1:]), np.abs(jerk[:-1]))
    corner = np.abs(da) > 1e-9 + 1.5 * slope * np.diff(kin.time)
    jump = np.zeros_like(E)
    t = kin.time
    breaks = np.asarray(breaks, dtype=float)
    breaks = breaks[(breaks > t[0]) & (breaks <= t[-1])]
    at = dict(_cuts(t, breaks))
    # T1 ∝ (g − a): ΔE = ½ ∫ ΔT1 y_x² = −Δa · strain / (g − a) with the state after the
    # jump, at the corner itself (extrapolated from the samples after it) where it is known
    strain_after = f.strain_rope[1:].copy()
    for k in np.flatnonzero(corner):
        if k in at:
            strain_after[k] = _one_side(t, f.strain_rope, k, at[k], list(at), after=True)
    jump[1:][corner] = (da[corner] * h.tension_sensitivity(a[1:][corner])
                        * strain_after[corner])
    return EnergyHistory(t, E, f.kinetic_rope, f.strain_rope, kinetic_mass, guide_spring,
                         rate, top, jerk_term, guide_term, numeric, paper, jump, load_term,
                         breaks)


def _residual(t, E, r, jumps, scale, breaks=()) -> np.ndarray:
    """``(E − E(0) − ∫ r dt − jumps) / scale``: on each interval the trapezoidal rule with
    its Euler–Maclaurin correction ``−h²/12 (r'(t+h) − r'(t))`` (the two-point Hermite rule,
    fourth order on any grid: the output grid is uniform but for a shorter last interval),
    r' differenced on each side of the corners ``breaks`` [s] alone; an interval that holds
    a corner is integrated on each side of it, the cubic through the four samples of that
    side by Gauss–Legendre.  ``jumps`` cumulative [J]."""
    h = np.diff(t)
    cuts = _cuts(t, np.asarray(breaks, dtype=float))
    ks = [k for k, _ in cuts]
    step = 0.5 * h * (r[1:] + r[:-1])
    if r.size >= 5:
        correction = h**2 / 12.0 * np.diff(_derivative(r, t, ks))
        correction[ks] = 0.0
        step -= correction
    for k, tc in cuts:
        step[k] = (_one_side(t, r, k, tc, ks, after=False, integral=True)
                   + _one_side(t, r, k, tc, ks, after=True, integral=True))
    integral = np.concatenate([[0.0], np.cumsum(step)])
    return (E - (E[0] + integral + jumps)) / scale


def _cuts(t: np.ndarray, breaks: np.ndarray) -> list[tuple[int, float]]:
    """``(k, t_c)`` for each corner ``t_c`` [s] inside the grid ``t``: ``t_k < t_c ≤ t_{k+1}``."""
    if breaks.size == 0:
        return []
    k = np.searchsorted(t, breaks, side="left") - 1
    keep = (k >= 0) & (k < t.size - 1)
    return sorted({int(i): float(b) for i, b in zip(k[keep], breaks[keep], strict=True)}.items())


#: 3-point Gauss–Legendre on [0, 1]: exact for the cubic of :func:`_one_side`
_GL_X = 0.5 + 0.5 * np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GL_W = np.array([5.0, 8.0, 5.0]) / 18.0


def _one_side(t, y, k, tc, ks, *, after: bool, integral: bool = False) -> float:
    """``y`` on one side of the corner ``tc`` in ``(t_k, t_{k+1}]``, from the cubic through
    the (up to) four samples of that side (not beyond the next corner of ``ks``): its value
    at ``tc``, or (``integral``) its integral over ``[t_k, tc]`` (before) or ``[tc, t_{k+1}]``
    (after)."""
    if after:
        stop = min([j for j in ks if j > k] + [t.size - 1])
        idx = np.arange(k + 1, min(k + 5, stop + 1))
        a, b = tc, t[k + 1]
    else:
        start = max([j + 1 for j in ks if j < k] + [0])
        idx = np.arange(max(k - 3, start), k + 1)
        a, b = t[k], tc
    if not integral:
        return float(_lagrange(t[idx], y[idx], np.array([tc]))[0])
    if b <= a:
        return 0.0
    x = a + (b - a) * _GL_X
    return float((b - a) * np.dot(_GL_W, _lagrange(t[idx], y[idx], x)))


def _lagrange(xs: np.ndarray, ys: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The polynomial through ``(xs, ys)`` at ``x``."""
    out = np.zeros_like(x, dtype=float)
    for j in range(xs.size):
        w = np.ones_like(x, dtype=float)
        for i in range(xs.size):
            if i != j:
                w *= (x - xs[i]) / (xs[j] - xs[i])
        out += ys[j] * w
    return out


def _derivative(y: np.ndarray, t: np.ndarray, cuts=()) -> np.ndarray:
    """dy/dt of samples ``y (n,)`` at times ``t (n,)`` [s]: fourth-order central differences
    where five neighbouring samples are equally spaced, else the derivative of the quartic
    through the five nearest samples (fourth order too: the ends, a shorter last interval);
    with ``cuts`` (indices k of corners between samples k and k + 1), on each side alone."""
    if len(cuts):
        d = np.zeros_like(y, dtype=float)
        edges = [0] + [k + 1 for k in sorted(cuts)] + [y.size]
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            if b - a >= 2:
                d[a:b] = _derivative(y[a:b], t[a:b])
        return d
    n = y.size
    if n < 5:
        return np.gradient(y, t)
    d = np.empty_like(y, dtype=float)
    h = np.diff(t)
    even = np.abs(h[1:] - h[:-1]) <= 1e-9 * np.abs(h[1:])  # h[k] == h[k+1]
    centred = np.zeros(n, dtype=bool)  # samples k whose stencil k-2 … k+2 is uniform
    centred[2:-2] = even[:-2] & even[1:-1] & even[2:]
    centred[2:-2] &= np.abs(h[1:-2] - h[2:-1]) <= 1e-9 * np.abs(h[2:-1])
    k = np.flatnonzero(centred)
    d[k] = (y[k - 2] - 8.0 * y[k - 1] + 8.0 * y[k + 1] - y[k + 2]) / (12.0 * h[k])
    rest = np.flatnonzero(~centred)
    if rest.size:
        first = np.clip(rest - 2, 0, n - 5)
        idx = first[:, None] + np.arange(5)[None, :]  # (m, 5) the stencils
        d[rest] = np.sum(_lagrange_slope(t[idx], t[rest]) * y[idx], axis=1)
    return d


def _lagrange_slope(xs: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """Weights ``(m, p)`` of the derivative at ``x0 (m,)`` of the polynomial through the
    points ``xs (m, p)``: ``L_j'(x0) = Σ_{k≠j} 1/(x_j − x_k) Π_{i≠j,k} (x0 − x_i)/(x_j − x_i)``."""
    p = xs.shape[1]
    w = np.zeros_like(xs)
    for j in range(p):
        for k in range(p):
            if k == j:
                continue
            term = 1.0 / (xs[:, j] - xs[:, k])
            for i in range(p):
                if i not in (j, k):
                    term = term * (x0 - xs[:, i]) / (xs[:, j] - xs[:, i])
            w[:, j] += term
    return w


def _ke_rate(h, kin) -> np.ndarray:
    """d ke/dt [N/(m·s)] along the motion; finite where the compliance is capped."""
    w = h.guide_compliance(Jet(kin.l, kin.v, kin.a))
    w_f = np.maximum(w.f, PIN_COMPLIANCE)
    return -0.5 * w.f1 / w_f**2  # ke = 1/(2w)


def add_energies(a: EnergyHistory | None, b: EnergyHistory | None) -> EnergyHistory | None:
    """The energy of two independent axes, ``E = E¹ + E²`` term by term (docs/loads.md §4);
    None when either has none."""
    if a is None or b is None:
        return None
    parts = {f.name: getattr(a, f.name) + getattr(b, f.name)
             for f in dataclasses.fields(EnergyHistory) if f.name not in ("time", "breaks")}
    return EnergyHistory(time=a.time, breaks=a.breaks, **parts)
