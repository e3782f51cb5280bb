"""Vibration energy and its rate of change (the paper's Section 3, Eqs. (24)–(31)).

The energy of Eq. (24),

    E = ½ ∫₀^l [ρ1 (Dy/Dt)² + T1 y_x²] dx + ½ (m1 + me) Ẏ² + ½ (2 ke) Y²,

is evaluated from the field of either solver.  Its rate follows from the control-
volume balance (docs/theory.md §9); with ``V0 = ė + v y_x(0)``:

    dE/dt = (ρ1 v/2) V0² − (v/2) T1(0) y_x(0)² − T1(0) y_x(0) ė        (top boundary)
            − (ȧ/2) ∫₀^l [m1 + ρ1 (l − x)] y_x² dx                      (jerk)
            + (dke/dt) Y²                                               (guide stiffness)

The printed Eq. (29) adds ``v T1(l) y_x(l)²`` (the boundary x = l is a material point,
where the conveyance equation cancels every flux), multiplies the jerk term by
``(g − a)`` (then not a power) and has no guide-stiffness term;
``energy_rate_paper`` evaluates it as printed, for comparison.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .jet import Jet
from .model import PIN_COMPLIANCE

__all__ = ["EnergyHistory", "energy"]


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
        The corrected control-volume rate, ``top_flux + jerk_term + guide_term``.
    top_flux, jerk_term, guide_term : [W]
        Its three terms.
    energy_rate_numeric : [W]
        Fourth-order central differences of ``energy`` (second order next to the ends): on a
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

    @property
    def smooth(self) -> np.ndarray:
        """Samples where dE/dt is defined: not at a corner, not the first or last sample."""
        ok = np.ones(self.time.size, dtype=bool)
        for k in np.flatnonzero(self.corner_jump):  # the stencil spans k − 2 … k + 2
            ok[max(k - 2, 0) : k + 2] = False
        ok[[0, 1, -2, -1]] = False
        return ok

    def variables(self) -> dict[str, tuple[np.ndarray, str, str]]:
        """``name -> (data, units, long_name)`` for the NetCDF file."""
        return {
            "energy": (self.energy, "J", "vibration energy E(t), Eq. (24)"),
            "energy_kinetic_rope": (self.kinetic_rope, "J", "kinetic energy of the rope"),
            "energy_strain_rope": (self.strain_rope, "J", "strain energy of the rope"),
            "energy_kinetic_mass": (self.kinetic_mass, "J",
                                    "kinetic energy of conveyance and guide mass"),
            "energy_guide_spring": (self.guide_spring, "J", "energy of the guide springs"),
            "energy_rate": (self.energy_rate, "W", "dE/dt, corrected control-volume form"),
            "energy_rate_top_flux": (self.top_flux, "W", "dE/dt: flux at the head sheave"),
            "energy_rate_jerk": (self.jerk_term, "W", "dE/dt: jerk term"),
            "energy_rate_guide": (self.guide_term, "W",
                                  "dE/dt: power of the time-varying guide stiffness"),
            "energy_rate_numeric": (self.energy_rate_numeric, "W",
                                    "numerical derivative of E(t)"),
            "energy_rate_paper": (self.energy_rate_paper, "W",
                                  "dE/dt as printed, Eq. (29)"),
            "energy_corner_jump": (self.corner_jump, "J",
                                   "jump of E where the acceleration jumps (jerk impulse)"),
        }


@dataclass(frozen=True)
class _Field:
    """What the energy needs of a solution, ``(n_t, n_q)`` at the quadrature nodes."""

    V: np.ndarray  # Dy/Dt [m/s]
    yx: np.ndarray  # y_x [-]
    F0: np.ndarray  # T1(0) y_x(0), the variationally consistent pull at the sheave [N] (n_t,)
    yxl: np.ndarray  # y_x at the conveyance (n_t,)
    Y: np.ndarray  # conveyance displacement (n_t,)
    Ydot: np.ndarray  # its rate (n_t,)


def energy(result, n_quad: int | None = None) -> EnergyHistory:
    """Energy, its parts, and its rate (corrected, numerical, printed) for a simulation result.

    Parameters
    ----------
    result : SimulationResult
        From :func:`hoistsim.simulate` with ``method="modal"`` (consistent formulation)
        or ``method="direct"``.
    n_quad : int, optional
        Gauss–Legendre points along the rope (default: the model's, or 64).
    """
    case, kin = result.case, result.kin
    h = case.hoist
    settings = result.settings
    if settings.get("formulation") == "paper":
        raise ParameterError(
            "`formulation` = \"paper\": the printed Eq. (23) has no conveyance equation, so "
            "its field carries no consistent energy; run the consistent formulation or the "
            "direct solver for the energy"
        )
    xi, wq = np.polynomial.legendre.leggauss(n_quad or 64)
    xi, wq = 0.5 * (xi + 1.0), 0.5 * wq
    f = (_direct_field(result, xi) if settings["method"] == "direct"
         else _modal_field(result, xi, wq))
    l, v, a, jerk = kin.l, kin.v, kin.a, kin.jerk
    T = h.tension(l[:, None] * xi[None, :], l[:, None], a[:, None])
    W = l[:, None] * wq[None, :]
    if settings["method"] == "direct":  # exact integrals of the piecewise-polynomial field
        kinetic_rope, strain_rope = _direct_energies(result)
    else:
        kinetic_rope = 0.5 * h.rho1 * np.sum(W * f.V**2, axis=1)
        strain_rope = 0.5 * np.sum(W * T * f.yx**2, axis=1)
    kinetic_mass = 0.5 * h.end_mass * f.Ydot**2
    w = h.pin_compliance(l)  # 2 ke capped at the anchor
    guide_spring = 0.5 * f.Y**2 / w
    E = kinetic_rope + strain_rope + kinetic_mass + guide_spring

    T0, Tl = h.tension(0.0, l, a), h.tension(l, l, a)
    yx0 = f.F0 / T0  # the head-sheave slope from the consistent flux (docs/theory.md §9)
    V0 = kin.ed + v * yx0
    top = 0.5 * h.rho1 * v * V0**2 - 0.5 * v * T0 * yx0**2 - T0 * yx0 * kin.ed
    jerk_term = -(jerk / (h.g - a)) * strain_rope  # −(ȧ/2)∫[m1 + ρ1(l − x)] y_x² dx
    ke_dot = _ke_rate(h, kin)
    guide_term = ke_dot * f.Y**2
    rate = top + jerk_term + guide_term
    # as printed: the same top terms, + v T1(l) y_x(l)², and the jerk term with (g − a)
    # inside the integral, i.e. −(ȧ/2) ∫ T1 y_x² dx = −ȧ · strain_rope
    paper = top + v * Tl * f.yxl**2 - jerk * strain_rope
    numeric = _derivative(E, result.time)
    # corners: a jumps by more than the jerk explains; E jumps with the strain energy
    da = np.diff(a)
    corner = np.abs(da) > 1e-9 + 1.5 * np.abs(jerk[1:]) * np.diff(result.time)
    jump = np.zeros_like(E)
    # T1 ∝ (g − a): ΔE = ½ ∫ ΔT1 y_x² = −Δa · strain / (g − a) with the state after the jump
    jump[1:][corner] = -(da[corner] / (h.g - a[1:][corner])) * strain_rope[1:][corner]
    return EnergyHistory(result.time, E, kinetic_rope, strain_rope, kinetic_mass, guide_spring,
                         rate, top, jerk_term, guide_term, numeric, paper, jump)


def _derivative(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """dy/dt by fourth-order central differences on a uniform grid (second order at the ends
    and on a non-uniform grid)."""
    d = np.gradient(y, t)
    h = np.diff(t)
    if y.size >= 5 and np.allclose(h, h[0], rtol=1e-9, atol=0.0):
        d[2:-2] = (y[:-4] - 8.0 * y[1:-3] + 8.0 * y[3:-1] - y[4:]) / (12.0 * h[0])
    return d


def _ke_rate(h, kin) -> np.ndarray:
    """d ke/dt [N/(m·s)] along the motion; finite where the compliance is capped."""
    w = h.guide_compliance(Jet(kin.l, kin.v, kin.a))
    w_f = np.maximum(w.f, PIN_COMPLIANCE)
    return -0.5 * w.f1 / w_f**2  # ke = 1/(2w)


def _modal_field(result, xi: np.ndarray, wq: np.ndarray) -> _Field:
    """Dy/Dt, y_x at the nodes ``xi`` and at the conveyance, and the consistent pull at the
    head sheave, from the Galerkin coordinates (and their rates)."""
    model, kin, h = result.model, result.kin, result.case.hoist
    q, qd, qdd = result.state, result.state_dot, result.state_ddot
    nodes = np.concatenate([[0.0], xi, [1.0]])  # still symmetric about ½
    nt = kin.time.size
    V = np.empty((nt, nodes.size))
    yx = np.empty((nt, nodes.size))
    Y, Ydot, F0 = np.empty(nt), np.empty(nt), np.empty(nt)
    w_all = np.concatenate([[0.0], wq, [0.0]])
    for s in range(0, nt, 256):
        sl = slice(s, min(s + 256, nt))
        k = kin[sl]
        theta = Jet(model.phases.f[sl], model.phases.f1[sl], model.phases.f2[sl])
        b = model.basis.evaluate(k, nodes, theta)
        qs, qds = q[sl], qd[sl]
        one_m = 1.0 - nodes[None, :]
        Dh = one_m * (k.ed - k.e * k.v / k.l)[:, None]  # D h/Dt of the lift
        V[sl] = Dh + np.einsum("tqn,tn->tq", b.U, qds) + np.einsum("tqn,tn->tq", b.DU, qs)
        yx[sl] = -(k.e / k.l)[:, None] + np.einsum("tqn,tn->tq", b.Ux, qs)
        Y[sl] = np.einsum("tn,tn->t", b.phi, qs)
        Ydot[sl] = np.einsum("tn,tn->t", b.phi, qds) + np.einsum("tn,tn->t", b.dphi, qs)
        # the weak form tested with φ = 1 − ξ (φ(0) = 1, φ(l) = 0):
        #   T1(0) y_x(0) = −∫ ρ1 φ D²y/Dt² dx + (1/l) ∫ T1 y_x dx
        chi = k.edd - 2.0 * k.v * k.ed / k.l - k.a * k.e / k.l + 2.0 * k.v**2 * k.e / k.l**2
        acc = (one_m * chi[:, None] + np.einsum("tqn,tn->tq", b.U, qdd[sl])
               + 2.0 * np.einsum("tqn,tn->tq", b.DU, qds) + np.einsum("tqn,tn->tq", b.DDU, qs))
        T = h.tension(k.l[:, None] * nodes[None, :], k.l[:, None], k.a[:, None])
        W = k.l[:, None] * w_all[None, :]
        F0[sl] = (-h.rho1 * np.sum(W * one_m * acc, axis=1)
                  + np.sum(W * T * yx[sl], axis=1) / k.l)
    return _Field(V[:, 1:-1], yx[:, 1:-1], F0, yx[:, -1], Y, Ydot)


def _direct_energies(result) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and strain energy of the rope [J] as quadratic forms of the nodal values.

    ``½∫ρ1 l (u_t + (v/l)(1−ξ)u_ξ)² dξ = ½ρ1 l u̇ᵀP0u̇ + ρ1 v u̇ᵀP1u + ½(ρ1v²/l) uᵀP2u`` and
    ``½∫(T1/l) u_ξ² dξ = ½((g−a)/l) uᵀ(m1 D0 + ρ1 l D1) u``: exact for the field, whose slope
    is discontinuous at the element boundaries (a global Gauss rule is not).
    """
    m, h, kin = result.model._m, result.case.hoist, result.kin
    u, ud = result.state, result.state_dot
    l, v, a = kin.l, kin.v, kin.a

    def form(x, A, y):
        return np.einsum("ti,ij,tj->t", x, A, y)

    kinetic = (0.5 * h.rho1 * l * form(ud, m["P0"], ud) + h.rho1 * v * form(ud, m["P1"], u)
               + 0.5 * h.rho1 * v * v / l * form(u, m["P2"], u))
    strain = 0.5 * (h.g - a) / l * (h.m1 * form(u, m["D0"], u) + h.rho1 * l * form(u, m["D1"], u))
    return kinetic, strain


def _direct_field(result, xi: np.ndarray) -> _Field:
    """Dy/Dt = u_t + (v/l)(1 − ξ) u_ξ and y_x = u_ξ/l from the nodal values, and the pull at
    the head sheave from the residual of its node."""
    model, kin = result.model, result.kin
    u, ud = result.state, result.state_dot
    nodes = np.concatenate([[0.0], xi, [1.0]])
    B = model.mesh.interpolation(nodes)
    dB = model.mesh.interpolation(nodes, derivative=True)
    u_xi = u @ dB.T
    V = ud @ B.T + (kin.v / kin.l)[:, None] * (1.0 - nodes)[None, :] * u_xi
    yx = u_xi / kin.l[:, None]
    F0 = model.top_force(u, ud, result.state_ddot)
    return _Field(V[:, 1:-1], yx[:, 1:-1], F0, yx[:, -1], u[:, -1], ud[:, -1])
