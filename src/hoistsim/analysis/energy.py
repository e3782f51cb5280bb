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
from dataclasses import dataclass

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
        stored at the first sample after the corner (zero elsewhere).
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
                         np.cumsum(self.corner_jump), scale)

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
                           scale)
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


def energy_history(hoist: Hoist, kin: Kinematics, terms: EnergyTerms) -> EnergyHistory:
    """Energy, its parts, and its rate (corrected, numerical, printed) of a solution.

    Parameters
    ----------
    hoist : Hoist
    kin : Kinematics
        The run's prescribed motion and excitation, ``(n_t,)`` arrays.
    terms : EnergyTerms
        What the solver computed of its own field (:meth:`Model.energy_terms`).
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
    # corners: a jumps by more than the jerk explains; E jumps with the strain energy
    da = np.diff(a)
    corner = np.abs(da) > 1e-9 + 1.5 * np.abs(jerk[1:]) * np.diff(kin.time)
    jump = np.zeros_like(E)
    # T1 ∝ (g − a): ΔE = ½ ∫ ΔT1 y_x² = −Δa · strain / (g − a) with the state after the jump
    jump[1:][corner] = (da[corner] * h.tension_sensitivity(a[1:][corner])
                        * f.strain_rope[1:][corner])
    return EnergyHistory(kin.time, E, f.kinetic_rope, f.strain_rope, kinetic_mass, guide_spring,
                         rate, top, jerk_term, guide_term, numeric, paper, jump, load_term)


def _residual(t, E, r, jumps, scale) -> np.ndarray:
    """``(E − E(0) − ∫ r dt − jumps) / scale``: on each interval the trapezoidal rule with
    its Euler–Maclaurin correction ``−h²/12 (r'(t+h) − r'(t))`` (the two-point Hermite rule,
    fourth order on any grid: the output grid is uniform but for a shorter last interval);
    ``jumps`` cumulative [J]."""
    h = np.diff(t)
    step = 0.5 * h * (r[1:] + r[:-1])
    if r.size >= 5:
        dr = _derivative(r, t)
        step -= h**2 / 12.0 * np.diff(dr)
    integral = np.concatenate([[0.0], np.cumsum(step)])
    return (E - (E[0] + integral + jumps)) / scale


def _derivative(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """dy/dt of samples ``y (n,)`` at times ``t (n,)`` [s]: fourth-order central differences
    where five neighbouring samples are equally spaced, else the derivative of the quartic
    through the five nearest samples (fourth order too: the ends, a shorter last interval)."""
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
             for f in dataclasses.fields(EnergyHistory) if f.name != "time"}
    return EnergyHistory(time=a.time, **parts)
