"""The lateral response: a plain driver over the Galerkin model and the Newmark stepper.

``simulate(case)`` assembles M, C, K, F on the case's time grid (once: they depend
on the prescribed motion only), integrates with Newmark-β and returns one frozen
:class:`SimulationResult` that converts itself to an ``xarray.Dataset``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import __version__, banded
from .case import Case
from .direct import DirectModel
from .errors import ParameterError
from .frequencies import Crossing, natural_frequencies, resonance_crossings
from .galerkin import GalerkinModel, Kinematics, kinematics
from .newmark import newmark, newmark_stepwise

__all__ = ["SimulationResult", "simulate"]


@dataclass(frozen=True)
class SimulationResult:
    """The lateral response of a hoist along its motion.

    Shapes: time first. ``n_t`` times, ``n`` modes, ``n_a`` rope points above the
    conveyance, ``n_d`` fixed depths.

    Attributes
    ----------
    case : Case
        The case that was run.
    time : (n_t,) [s]
    kin : Kinematics
        Rope length [m], velocity [m/s], acceleration [m/s²], jerk, excitation e [m].
    omega : (n_t, n) [rad/s]
        Frozen natural frequencies (modified method with a(t)) — the paper's ω_i(t).
    q, q_dot : (n_t, n) [m], [m/s]
        Generalised coordinates and their rates.
    mode_at_mass : (n_t, n)
        ``U_i(l(t), t)``: the weight of each order in the conveyance's displacement.
    mass_displacement : (n_t,) [m]
        ``Y(t) = y(l(t), t)``.
    above_mass : (n_a,) [m]
    displacement_above_mass : (n_t, n_a) [m]
        ``y(l(t) − d, t)``; NaN while the point is not yet paid out (l < d).
    depths : (n_d,) [m]
    displacement_at_depth : (n_t, n_d) [m]
        ``y(x_d, t)`` at fixed depths; NaN where the rope does not reach (x_d > l).
    crossings : tuple of Crossing
        Where ω_i(t) crosses an excitation frequency.
    settings : dict
        Solver settings actually used.
    model : GalerkinModel or DirectModel
        The discretisation, which evaluates the field from ``state``.
    state, state_dot, state_ddot : (n_t, n_state) ndarray
        ``q``, ``q̇``, ``q̈`` for the modal solver; the nodal values and their first two
        rates at fixed ξ (head-sheave node included) for the direct solver.
    """

    case: Case
    time: np.ndarray
    kin: Kinematics
    omega: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    mode_at_mass: np.ndarray
    mass_displacement: np.ndarray
    above_mass: np.ndarray
    displacement_above_mass: np.ndarray
    depths: np.ndarray
    displacement_at_depth: np.ndarray
    crossings: tuple[Crossing, ...]
    settings: dict
    model: Any = field(repr=False, compare=False)
    state: np.ndarray = field(repr=False, compare=False)
    state_dot: np.ndarray = field(repr=False, compare=False)
    state_ddot: np.ndarray = field(repr=False, compare=False)
    status: str = "success"
    message: str = "The run reached t_end."

    @property
    def mode_contribution(self) -> np.ndarray:
        """Each order's part of the conveyance's displacement, ``U_i(l) q_i`` ``(n_t, n)`` [m]."""
        return self.mode_at_mass * self.q

    def displacement(self, xi) -> np.ndarray:
        """The rope's displacement ``y`` [m] at relative positions ``xi = x/l``.

        Parameters
        ----------
        xi : (n_x,) or (n_t, n_x) array
            Positions as a fraction of the current length, ``0 <= xi <= 1``.

        Returns
        -------
        (n_t, n_x) ndarray [m]
        """
        xi = np.asarray(xi, dtype=float)
        if xi.ndim == 1:
            xi = np.broadcast_to(xi, (self.time.size, xi.size))
        return _at(self.model, self.state, xi)

    def field(self, n_points: int = 51) -> tuple[np.ndarray, np.ndarray]:
        """``y(x, t)`` on ``n_points`` equally spaced ``ξ = x/l``: ``(xi, (n_t, n_points))``."""
        xi = np.linspace(0.0, 1.0, n_points)
        return xi, self.displacement(xi)

    def to_xarray(self):
        """The result as an ``xarray.Dataset`` with units and long names (the NetCDF contract)."""
        import xarray as xr

        def v(dims, data, units, long_name):
            return (dims, np.asarray(data), {"units": units, "long_name": long_name})

        k = self.kin
        data = {
            "length": v("time", k.l, "m", "hoisting rope length l(t)"),
            "velocity": v("time", k.v, "m/s", "rope velocity dl/dt"),
            "acceleration": v("time", k.a, "m/s^2", "rope acceleration d2l/dt2"),
            "jerk": v("time", k.jerk, "m/s^3", "rope jerk d3l/dt3"),
            "excitation": v("time", k.e, "m", "head-sheave displacement e(t)"),
            "omega": v(("time", "mode"), self.omega, "rad/s",
                       "natural frequency of the frozen system (modified method)"),
            "q": v(("time", "mode"), self.q, "m", "generalised coordinate q_i"),
            "q_dot": v(("time", "mode"), self.q_dot, "m/s", "rate of q_i"),
            "mode_contribution": v(("time", "mode"), self.mode_contribution, "m",
                                   "contribution U_i(l) q_i of each order to Y"),
            "mass_displacement": v("time", self.mass_displacement, "m",
                                   "lateral displacement of the conveyance Y(t) = y(l(t), t)"),
            "displacement_above_mass": v(("time", "above_mass"), self.displacement_above_mass,
                                         "m", "rope displacement at x = l(t) - d"),
        }
        coords = {
            "time": ("time", self.time, {"units": "s", "long_name": "time"}),
            "mode": ("mode", np.arange(1, self.q.shape[1] + 1), {"long_name": "mode number"}),
            "above_mass": ("above_mass", self.above_mass,
                           {"units": "m", "long_name": "distance above the conveyance"}),
        }
        if self.depths.size:
            coords["depth"] = ("depth", self.depths, {"units": "m", "long_name": "fixed depth x"})
            data["displacement_at_depth"] = v(("time", "depth"), self.displacement_at_depth, "m",
                                              "rope displacement at a fixed depth")
        if self.settings.get("formulation") != "paper":
            from .energy import energy

            for name, (values, units, long_name) in energy(self).variables().items():
                data[name] = v("time", values, units, long_name)
        n_field = int(self.settings.get("field_points", 0))
        if n_field:
            xi, y = self.field(n_field)
            coords["xi"] = ("xi", xi, {"units": "1", "long_name": "relative position x/l"})
            data["field"] = v(("time", "xi"), y, "m", "rope displacement y(x, t)")
        attrs = {
            "title": "hoistsim lateral response",
            "hoistsim_version": __version__,
            "case_file": self.case.source_text(),
            "case_path": str(self.case.path or ""),
            "status": self.status,
            "message": self.message,
            "crossings": "; ".join(
                f"mode {c.mode} at t = {c.time:.3f} s, l = {c.length:.2f} m" for c in self.crossings
            ),
        }
        attrs.update({f"solver_{key}": val for key, val in self.settings.items()})
        return xr.Dataset(data, coords=coords, attrs=attrs)


def _progress_bar(total: int, enabled: bool | None, desc: str):
    """A tqdm bar on a terminal (stderr), nothing when piped; returns ``(update, close)``."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="step", file=sys.stderr, leave=False)

    def update(n_done: int) -> None:
        bar.update(n_done - bar.n)

    return update, bar.close


def simulate(
    case: Case,
    *,
    method: str | None = None,
    formulation: str | None = None,
    basis: str | None = None,
    modes: int | None = None,
    dt: float | None = None,
    elements: int | None = None,
    order: int | None = None,
    progress: bool | None = None,
) -> SimulationResult:
    """Lateral response of the hoist in ``case`` along its motion.

    Parameters
    ----------
    case : Case
    method : {"modal", "direct"}, optional
        Galerkin on time-varying modes with Newmark-β (default), or the spectral-element
        solution of the PDE in ξ = x/l (docs/theory.md §8).  Overrides ``solver.method``.
    formulation : {"consistent", "paper"}, optional
        Modal only; overrides ``solver.formulation``.
    basis : {"true", "amm"}, optional
        Modal only; overrides ``solver.basis``.
    modes : int, optional
        Overrides ``solver.modes`` (for the direct solver: the number of orders its field
        is projected on).
    dt : float, optional
        Overrides ``solver.dt`` [s].
    elements, order : int, optional
        Direct only: spectral elements and their polynomial order.
    progress : bool or None
        Show a progress bar on stderr; None: only on a terminal.
    """
    from .motion import time_grid

    sv = case.solver
    method = method or sv.method
    if method not in ("modal", "direct"):
        raise ParameterError(f"`solver.method` = {method!r} is not known; use \"modal\" or "
                             "\"direct\"")
    n = int(modes if modes is not None else sv.modes)
    step = float(dt if dt is not None else sv.dt)
    if not (np.isfinite(step) and step > 0):
        raise ParameterError(f"`solver.dt` = {step:g} s must be positive")
    time = time_grid(case.t_end, step)
    kin = kinematics(case.motion, case.excitation, time)
    case.hoist.check_length("motion length", kin.l)
    case.hoist.check_acceleration("motion acceleration", kin.a)
    nt = time.size
    if method == "modal":
        formulation = formulation or sv.formulation
        basis = basis or sv.basis
        model = GalerkinModel(case.hoist, kin, n, formulation=formulation, basis=basis,
                              n_quad=sv.quadrature)
        update, close = _progress_bar(2 * nt, progress, "hoistsim")
        try:
            M, C, K, F = model.assemble(progress=update)
            q0, qd0 = initial_state(case, model, M[0])
            done = (lambda k: update(nt + k)) if update else None
            res = newmark(time, M, C, K, F, q0, qd0, beta=sv.beta, gamma=sv.gamma,
                          progress=done)
        finally:
            close()
        state, state_dot, state_ddot, q, q_dot = res.q, res.qd, res.qdd, res.q, res.qd
        phi = model.shape(np.ones(1))[:, 0, :]
        extra = {"formulation": formulation, "basis": model.basis.name,
                 "quadrature": int(model.xi.size)}
    else:
        model = DirectModel(case.hoist, kin, elements or sv.elements, order or sv.order)
        u0, ud0 = model.initial_state(case)
        update, close = _progress_bar(nt, progress, "hoistsim direct")
        try:
            res = newmark_stepwise(time, model.system, u0, ud0, beta=sv.beta, gamma=sv.gamma,
                                   progress=update, solve=banded.solve)
        finally:
            close()
        state = model.full_state(res.q)
        state_dot = np.concatenate([kin.ed[:, None], res.qd], axis=1)
        state_ddot = np.concatenate([kin.edd[:, None], res.qdd], axis=1)
        q, phi = project_on_modes(case.hoist, kin, model, state, n)
        q_dot = np.gradient(q, time, axis=0)
        extra = {"formulation": "pde", "basis": "spectral-elements",
                 "elements": model.mesh.elements, "order": model.mesh.order,
                 "degrees_of_freedom": model.n_dof}
    Y = np.einsum("tn,tn->t", phi, q) if method == "modal" else state[:, -1]
    above = np.asarray(case.output.above_mass, dtype=float)
    y_above = _at(model, state, 1.0 - above[None, :] / kin.l[:, None])
    depths = np.asarray(case.output.depths, dtype=float)
    y_depth = _at(model, state, depths[None, :] / kin.l[:, None])
    omega = natural_frequencies(case.hoist, kin.l, n, method="modified", accel=kin.a)
    crossings = resonance_crossings(time, kin.l, omega, case.excitation.frequencies)
    settings = {
        "method": method, "modes": n, "dt": step, "t_end": float(time[-1]),
        "beta": res.beta, "gamma": res.gamma, "initial": case.initial.kind,
        "field_points": int(case.output.field_points), **extra,
    }
    return SimulationResult(
        case, time, kin, omega, q, q_dot, phi, Y, above, y_above, depths, y_depth,
        crossings, settings, model, state, state_dot, state_ddot,
    )


def project_on_modes(hoist, kin: Kinematics, direct: DirectModel, u: np.ndarray, n: int):
    """The orders of a direct solution: its projection on the true modes.

    ``q(t) = M(t)⁻¹ b(t)``, ``b_j = ρ1 ∫ U_j (y − h) dx + (m1 + me) U_j(l) Y`` — the
    coordinates of the true-mode expansion closest to ``y`` in the kinetic-energy norm.

    Returns
    -------
    q : (n_t, n) ndarray; phi : (n_t, n) ndarray of ``U_i(l)``.
    """
    g = GalerkinModel(hoist, kin, n)
    xi, wq = g.xi, g.wq
    B = direct.mesh.interpolation(xi)  # (n_q, n_dof), constant
    y = u @ B.T  # (n_t, n_q)
    U = g.shape(xi)  # (n_t, n_q, n)
    phi = g.shape(np.ones(1))[:, 0, :]
    W = hoist.rho1 * kin.l[:, None] * wq[None, :]
    b = np.einsum("tq,tqj->tj", W * (y - g.lift(np.broadcast_to(xi, y.shape))), U)
    b += hoist.end_mass * phi * u[:, -1:]
    M = np.swapaxes(U * W[:, :, None], 1, 2) @ U
    M += hoist.end_mass * phi[:, :, None] * phi[:, None, :]
    return np.linalg.solve(M, b[..., None])[..., 0], phi


def _at(model, state: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """y at relative positions ``xi (n_t, n_x)``; NaN outside the rope (ξ < 0 or ξ > 1)."""
    xi = np.broadcast_to(np.asarray(xi, dtype=float), (state.shape[0], np.shape(xi)[-1]))
    inside = (xi >= -1e-12) & (xi <= 1.0 + 1e-12)
    y = model.displacement(np.clip(xi, 0.0, 1.0), state)
    return np.where(inside, y, np.nan)


def initial_state(case: Case, model: GalerkinModel, M0: np.ndarray) -> tuple[Any, Any]:
    """``q(0)``, ``q̇(0)`` for the case's ``[initial]`` table.

    ``rest`` (default, the paper's): ``q = q̇ = 0``, i.e. ``ȳ = ȳ_t = 0`` and hence
    ``y_t(x,0) = ė(0)(1 − x/l(0))``.  ``sine``: ``y(x,0) = A sin(πx/l(0))`` with
    ``y_t(x,0) = 0``, projected onto the basis in the inner product of M(0) (rope mass
    plus the conveyance's) *with the conveyance's displacement imposed exactly*
    (``U(l)ᵀq = 0``, a constrained least-squares projection).  Without the
    constraint a residual ``Y(0) ~ 1e-8 m`` against the pinning spring of a hoist that
    starts at the guide anchors holds megajoules and destroys the run.
    """
    n = model.n
    ini = case.initial
    if ini.kind == "rest":
        return np.zeros(n), np.zeros(n)
    k0 = model.kin[slice(0, 1)]
    if abs(float(k0.v[0])) > 0.0:
        raise ParameterError(
            "`initial.kind` = \"sine\" needs the motion to start from rest (v(0) = 0); "
            f"this motion starts at v = {float(k0.v[0]):g} m/s"
        )
    xi, wq = model.xi, model.wq
    l0 = float(k0.l[0])
    U = model.shape(xi)[0]  # (n_q, n)
    phi = model.shape(np.ones(1))[0, 0]  # (n,)
    W = case.hoist.rho1 * l0 * wq
    # y − h with h = e(1 − ξ); the sine and the lift vanish at the conveyance: Y(0) = 0
    y0 = ini.amplitude * np.sin(np.pi * xi) - float(k0.e[0]) * (1.0 - xi)
    # at rest (v(0) = 0, so U_t = 0): Σ U q̇ = −h_t = −ė(1 − ξ), and Ẏ(0) = 0
    yd0 = -float(k0.ed[0]) * (1.0 - xi)
    kkt = np.block([[M0, phi[:, None]], [phi[None, :], np.zeros((1, 1))]])
    q0 = np.linalg.solve(kkt, np.concatenate([U.T @ (W * y0), [0.0]]))[:n]
    qd0 = np.linalg.solve(kkt, np.concatenate([U.T @ (W * yd0), [0.0]]))[:n]
    return q0, qd0
