"""The modal solver as a plug-in: the Galerkin model, Newmark-β, its initial state and the
field its coordinates describe (for the outputs and the energy balance)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...errors import ParameterError
from ...model.hoist import Hoist
from ...model.initial import InitialState
from ...model.jet import Jet
from ...model.kinematics import Kinematics
from ...model.modes import gauss_legendre
from ...model.motion import AT_REST
from ...model.sway import sway_amplitude
from ..base import EnergyTerms, Trajectory
from ..integrators.newmark import newmark, richardson_error
from ..stepping import collocation_trajectory
from .basis import AssumedModeBasis, TrueModeBasis
from .matrices import lift_acceleration
from .model import GalerkinModel
from .printed import PrintedModeBasis

__all__ = ["ModalSolver", "ModalModel", "SOLVER", "make_basis", "galerkin_model"]

#: ``solver.basis`` -> the basis of the consistent formulation
BASES = {"true": TrueModeBasis, "amm": AssumedModeBasis}
#: the algebraic rate n^-p of the truncation error of Y in the number of modes, as measured
#: near the guide anchors (paper's case: 20 → 30 → 45 modes give 7.7e-3, 3.4e-3, 1.2e-3)
TRUNCATION_RATE = 2.0


def energy_quadrature(n: int, model_points: int) -> int:
    """Points of the Gauss rule on which the energy of an ``n``-mode field is integrated:
    ``2n + 12`` (the model's own ``model_points`` if more), which integrates the products of
    two of its modes to round-off (20 modes: the energies on 52 points agree with those on
    96 to 6e-15 of their largest; 40 points are 4e-8 off)."""
    return max(2 * n + 12, model_points)


def make_basis(hoist: Hoist, n: int, formulation: str | None, basis: str | None):
    """The basis object for the ``[solver]`` strings (turned into an object once, here)."""
    if formulation == "paper":
        return PrintedModeBasis(hoist, n)
    return BASES[basis or "true"](hoist, n)


def galerkin_model(hoist: Hoist, kin: Kinematics, n: int, *, formulation: str | None = None,
                   basis: str | None = None, quadrature: int | None = None) -> GalerkinModel:
    """The Galerkin model of ``n`` modes for the ``[solver]`` strings ``formulation``, ``basis``."""
    return GalerkinModel(hoist, kin, make_basis(hoist, n, formulation, basis), quadrature)


def _phase_table(basis, kin: Kinematics):
    """The true modes' phases tabulated over the run's lengths (docs/theory.md §6.6); None
    for a basis without a root solve, or when the table cannot meet its tolerance."""
    make = getattr(basis, "phase_table", None)
    return make(float(kin.l.min()), float(kin.l.max())) if make else None


def _matrix_table(galerkin: GalerkinModel, phases, kin: Kinematics):
    """The true modes' M, C, K, F tabulated in the length over the run
    (:mod:`.matrix_table`); None without a phase table or for another basis."""
    if phases is None or not isinstance(galerkin.basis, TrueModeBasis):
        return None
    from .matrix_table import MatrixTable

    return MatrixTable.build(galerkin.basis, phases, galerkin.xi, galerkin.weights,
                             float(kin.l.min()), float(kin.l.max()))


class ModalModel:
    """The Galerkin discretisation of one run, integrated by Newmark-β.

    Parameters
    ----------
    hoist : Hoist
    kin : Kinematics
    settings : SolverSettings
    initial : InitialState
    """

    def __init__(self, hoist: Hoist, kin: Kinematics, settings, initial: InitialState,
                 prescribed=None, estimate: bool = True) -> None:
        self.hoist, self.kin, self.settings, self.initial = hoist, kin, settings, initial
        self.prescribed, self.estimate = prescribed, estimate
        basis = make_basis(hoist, settings.n_modes, settings.formulation, settings.basis)
        # the error-controlled integrator evaluates the modes at thousands of stage times:
        # their phases are tabulated once (Newmark keeps the root solve on its grid)
        self._table = _phase_table(basis, kin) if settings.integrator == "auto" else None
        self.galerkin = GalerkinModel(hoist, kin, basis, settings.quadrature,
                                      self._phases(kin))
        # ... and the matrices' parts on the same lengths (docs/theory.md §6.6)
        self._matrices = _matrix_table(self.galerkin, self._table, kin)
        self.printed = isinstance(basis, PrintedModeBasis)
        if self.printed and hoist.uniform_tension:
            raise ParameterError("`system.tension_law` = \"uniform\" needs the consistent "
                                 "formulation (the printed Eqs. (22)-(23) carry the weight of "
                                 "the rope, [m1 + rho1 (l - x)] g, in their terms); remove "
                                 "`solver.formulation` = \"paper\"")
        if self.printed and kin.loaded:
            raise ParameterError("lateral loads need the consistent formulation (the printed "
                                 "Eq. (23) has no conveyance equation to carry them); remove "
                                 "`solver.formulation` = \"paper\" or the [[loads]]")
        self.n_work = (2 if settings.integrator == "newmark" else 1) * kin.time.size
        self.description = {
            "formulation": "paper" if self.printed else "consistent",
            "basis": basis.name,
            "quadrature": int(self.galerkin.xi.size),
        }

    # ------------------------------------------------------------------
    def integrate(self, progress=None, steps: np.ndarray | None = None) -> Trajectory:
        """March with the integrator the settings name (:mod:`hoistsim.solvers.stepping`);
        ``steps`` [s]: the error-controlled integrator takes these step ends (those of a run
        on more modes) instead of choosing its own.  The matrix table is released after
        the march (later calls of :meth:`system` assemble)."""
        traj = (self._collocation(progress, steps) if self.settings.integrator == "auto"
                else self._newmark(progress))
        self._matrices = None  # the result keeps the model: not its table (up to 64 MiB)
        if not self.estimate or self.printed or self.galerkin.n < 3:
            return traj
        n = self.galerkin.n
        traj = replace(traj, truncation_of_coarse=traj.steps is not None)
        error, terms = self._truncation(traj)
        return replace(traj, truncation=error, truncation_rate=TRUNCATION_RATE,
                       truncation_sizes=(n, max(2, round(2 * n / 3))), truncation_terms=terms)

    def _truncation(self, traj: Trajectory):
        """The truncation error of Y [m], ``(n_t,)``: from the same run on ``m = 2n/3``
        modes, ``|Y_n − Y_m| / ((n/m)^p − 1)`` with the rate ``p`` = :data:`TRUNCATION_RATE`
        measured where the truncation concentrates (the last metres before the anchors;
        mid-shaft the frozen spectrum converges like n^-3: docs/verification.md §3.1);
        with the smaller run's energy terms (the same estimate of the energy).  The
        smaller run replays the coarse steps of the time estimate and is compared with the
        coarser run on them (:attr:`Trajectory.coarse_state`): the modes' difference alone."""
        n = self.galerkin.n
        m = max(2, round(2 * n / 3))
        smaller = ModalModel(self.hoist, self.kin, self.settings.derive(modes=m),
                             self.initial, self.prescribed, estimate=False)
        small = smaller.integrate(steps=traj.steps)
        reference = Trajectory(traj.coarse_state, traj.state_dot, traj.state_ddot,
                               traj.beta, traj.gamma)
        diff = self.mass_displacement(reference) - smaller.mass_displacement(small)
        return (np.abs(diff) / ((n / m) ** TRUNCATION_RATE - 1.0),
                smaller.energy_terms(small))

    def system(self, t: np.ndarray):
        """M, C, K ``(k, n, n)`` and F ``(k, n)`` at any times ``t (k,)`` [s].

        The phases come from the table of the run's lengths (:meth:`_phases`) when
        the basis has one and ``t`` stays on it, else from the root solve."""
        order = np.argsort(t)
        kin = self.prescribed(t[order])
        back = np.empty_like(order)
        back[order] = np.arange(order.size)
        tab = (self._matrices.valid_at(kin.l) if self._matrices is not None
               else np.zeros(t.size, dtype=bool))
        if tab.all():
            return tuple(x[back] for x in self._matrices.system(kin))
        if not tab.any():
            return tuple(x[back] for x in self._assembled(kin))
        # a block that reaches a panel the table could not converge on: those times only
        # are assembled
        assembled = self._assembled(kin[~tab])
        mats = tuple(np.empty((t.size,) + x.shape[1:]) for x in assembled)
        for parts, use in ((self._matrices.system(kin[tab]), tab), (assembled, ~tab)):
            for out, x in zip(mats, parts, strict=True):
                out[use] = x
        return tuple(x[back] for x in mats)

    def _assembled(self, kin: Kinematics):
        """M, C, K, F assembled at the times of ``kin`` (sorted)."""
        g = GalerkinModel(self.hoist, kin, self.galerkin.basis, self.settings.quadrature,
                          self._phases(kin))
        return g.matrices(slice(None))

    def _phases(self, kin: Kinematics) -> Jet | None:
        """The basis's phases along ``kin`` from the table, or None (the root solve) when
        there is no table or ``kin`` leaves it."""
        if self._table is None or not self._table.covers(kin.l):
            return None
        return self._table.jet(kin.length_jet())

    def _collocation(self, progress=None, steps=None) -> Trajectory:
        """Radau IIA with error control (or on the step ends ``steps``), dense output on the
        grid."""
        t = self.kin.time
        M0 = self.system(t[:1])[0][0]
        q0, qd0 = self.initial_state(M0)
        amplitude = sway_amplitude(self.hoist, self.kin, self.initial)
        return collocation_trajectory(self.system, t, q0, qd0, self.settings,
                                      self.prescribed.breakpoints(t[0], t[-1]), amplitude,
                                      progress, estimate=self.estimate, steps=steps)

    def _newmark(self, progress=None) -> Trajectory:
        """Assemble M, C, K, F on the grid and march with Newmark-β."""
        nt = self.kin.time.size
        M, C, K, F = self.galerkin.assemble(progress=progress)
        q0, qd0 = self.initial_state(M[0])
        done = (lambda k: progress(nt + k)) if progress else None
        t, b, g = self.kin.time, self.settings.beta, self.settings.gamma
        res = newmark(t, M, C, K, F, q0, qd0, beta=b, gamma=g, progress=done)
        if not self.estimate:
            return Trajectory(res.q, res.q_dot, res.q_ddot, res.beta, res.gamma)
        # the same on every other step: the Richardson estimate of the time error
        half = slice(None, None, 2)
        coarse = newmark(t[half], M[half], C[half], K[half], F[half], q0, qd0, beta=b, gamma=g)
        return Trajectory(res.q, res.q_dot, res.q_ddot, res.beta, res.gamma,
                          richardson_error(t, res, coarse),
                          {"integrator": "newmark", "steps": t.size - 1},
                          error_dot=richardson_error(t, res, coarse, of="q_dot"))

    def initial_state(self, M0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``q(0)``, ``q̇(0)`` for the ``[initial]`` table.

        ``rest`` (default, the paper's): ``q = q̇ = 0``, i.e. ``ȳ = ȳ_t = 0`` and hence
        ``y_t(x,0) = ė(0)(1 − x/l(0))``.  ``sine``: ``y(x,0) = A sin(πx/l(0))`` with
        ``y_t(x,0) = 0``, projected onto the basis in the inner product of M(0) (rope mass
        plus the conveyance's) *with the conveyance's displacement imposed exactly*
        (``U(l)ᵀq = 0``, a constrained least-squares projection).  Without the
        constraint a residual ``Y(0) ~ 1e-8 m`` against the pinning spring of a hoist that
        starts at the guide anchors holds megajoules and destroys the run.
        """
        g, n = self.galerkin, self.galerkin.n
        if self.initial.at_rest:
            return np.zeros(n), np.zeros(n)
        k0 = self.kin[slice(0, 1)]
        if self.initial.field is not None:
            return self._field_state(M0, k0)
        if abs(float(k0.v[0])) > AT_REST * float(np.max(np.abs(self.kin.v))):
            raise ParameterError(
                "`initial.kind` = \"sine\" needs the motion to start from rest (v(0) = 0); "
                f"this motion starts at v = {float(k0.v[0]):g} m/s"
            )
        xi, weights = g.xi, g.weights
        U = g.shape(xi)[0]  # (n_q, n)
        phi = g.shape(np.ones(1))[0, 0]  # (n,)
        W = self.hoist.rho1 * float(k0.l[0]) * weights
        # y − h with h = e(1 − ξ); the sine and the lift vanish at the conveyance: Y(0) = 0
        y0 = self.initial.amplitude * np.sin(np.pi * xi) - float(k0.e[0]) * (1.0 - xi)
        # at rest (v(0) = 0, so U_t = 0): Σ U q̇ = −h_t = −ė(1 − ξ), and Ẏ(0) = 0
        yd0 = -float(k0.ed[0]) * (1.0 - xi)
        kkt = np.block([[M0, phi[:, None]], [phi[None, :], np.zeros((1, 1))]])
        q0 = np.linalg.solve(kkt, np.concatenate([U.T @ (W * y0), [0.0]]))[:n]
        qd0 = np.linalg.solve(kkt, np.concatenate([U.T @ (W * yd0), [0.0]]))[:n]
        return q0, qd0

    def _field_state(self, M0: np.ndarray, k0: Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """``q(0)``, ``q̇(0)`` of an :class:`~hoistsim.model.initial.InitialField`: ``y − h``
        and ``Dy/Dt − Dh/Dt − Σ DU_i q_i`` projected in the inner product of M(0), with the
        conveyance's ``Y(0) = y(l)`` and ``Ẏ(0) = Dy/Dt(l)`` imposed exactly (as for
        ``sine``)."""
        g, n, f = self.galerkin, self.galerkin.n, self.initial.field
        l, v = float(k0.l[0]), float(k0.v[0])
        xi = np.concatenate([g.xi, [1.0]])
        p = g.phases
        b = g.basis.evaluate(k0, xi, Jet(p.f[:1], p.f1[:1], p.f2[:1]))
        U, DU, phi, dphi = b.U[0, :-1], b.DU[0], b.phi[0], b.dphi[0]
        W = self.hoist.rho1 * l * g.weights
        x = l * xi
        one_m = 1.0 - xi
        e, ed = float(k0.e[0]), float(k0.ed[0])
        y0 = np.asarray(f.displacement(x), float) - e * one_m
        kkt = np.block([[M0, phi[:, None]], [phi[None, :], np.zeros((1, 1))]])
        q0 = np.linalg.solve(kkt, np.concatenate([U.T @ (W * y0[:-1]), [y0[-1]]]))[:n]
        # Dh/Dt of the lift h = e (1 − ξ): (ė − e v/l)(1 − ξ)
        V = f.material_velocity(x, v) - (ed - e * v / l) * one_m - DU @ q0
        qd0 = np.linalg.solve(kkt, np.concatenate([U.T @ (W * V[:-1]),
                                                   [V[-1] - dphi @ q0 + DU[-1] @ q0]]))[:n]
        return q0, qd0

    def end_field(self, traj: Trajectory):
        """The field at the run's last time, an :class:`~hoistsim.model.initial.InitialField`
        (to start another run from the state this one ended in)."""
        from ...model.initial import InitialField

        g, k = self.galerkin, self.kin[slice(-1, None)]
        l, v = float(k.l[0]), float(k.v[0])
        p = g.phases
        theta = Jet(p.f[-1:], p.f1[-1:], p.f2[-1:])
        q, qd, qdd = traj.state[-1:], traj.state_dot[-1:], traj.state_ddot[-1:]

        def parts(x):
            xi = np.clip(np.atleast_1d(np.asarray(x, float)) / l, 0.0, 1.0)
            rate, slope = g.basis.field(k, xi, theta, q, qd, qdd)[:2]
            U = g.basis.shape(theta, xi[None, :], k)[0]
            e, ed = float(k.e[0]), float(k.ed[0])
            y = e * (1.0 - xi) + U @ q[0]
            y_x = -e / l + slope[0]
            Dy = (ed - e * v / l) * (1.0 - xi) + rate[0]
            return y, Dy - v * y_x, y_x

        size = float(np.max(np.abs(parts(np.linspace(0.0, l, 201))[0])))
        return InitialField(displacement=lambda x: parts(x)[0], velocity=lambda x: parts(x)[1],
                            slope=lambda x: parts(x)[2], amplitude=max(size, 1e-300))

    # ------------------------------------------------------------------
    def displacement(self, traj: Trajectory, xi: np.ndarray) -> np.ndarray:
        """y [m] at relative positions ``xi (n_t, n_x)``."""
        return self.galerkin.displacement(xi, traj.state)

    def at_mass(self) -> np.ndarray:
        """``U_i(l(t), t)``, ``(n_t, n)``."""
        return self.galerkin.shape(np.ones(1))[:, 0, :]

    def mass_displacement(self, traj: Trajectory) -> np.ndarray:
        """``Y(t) = Σ U_i(l) q_i`` [m]."""
        return np.einsum("tn,tn->t", self.at_mass(), traj.state)

    def orders(self, traj: Trajectory):
        """The coordinates themselves: ``q``, ``q̇`` and ``U_i(l)``."""
        return traj.state, traj.state_dot, self.at_mass()

    def energy_terms(self, traj: Trajectory) -> EnergyTerms | None:
        """Dy/Dt, y_x and the pull at the head sheave of the Galerkin field, integrated with
        the Gauss rule of :func:`energy_quadrature` (None for the printed formulation, which
        has no consistent energy: its field does not satisfy the conveyance equation)."""
        if self.printed:
            return None
        return self.energy_terms_many([traj])[0]

    def energy_terms_many(self, trajs) -> list[EnergyTerms] | None:
        """:meth:`energy_terms` of several trajectories of this model (an answer and its
        coarser estimate), the modes evaluated once for all of them."""
        if self.printed:
            return None
        xi, weights = gauss_legendre(energy_quadrature(self.galerkin.n, self.galerkin.xi.size))
        return [self._terms(*field, weights, xi)
                for field in _modal_fields(self, trajs, xi, weights)]

    def _terms(self, V, yx, F0, yxl, Y, Ydot, weights, xi) -> EnergyTerms:
        h, kin = self.hoist, self.kin
        T = h.tension(kin.l[:, None] * xi[None, :], kin.l[:, None], kin.a[:, None])
        W = kin.l[:, None] * weights[None, :]
        kinetic = 0.5 * h.rho1 * np.sum(W * V**2, axis=1)
        strain = 0.5 * np.sum(W * T * yx**2, axis=1)
        # docs/loads.md (4.1): ∫ f Dy/Dt dx + F Ẏ, with the material rate of the rope particle
        power = kin.f * np.sum(W * V, axis=1) + kin.F * Ydot
        return EnergyTerms(kinetic, strain, Y, Ydot, F0, yxl, power)


def _modal_field(model: ModalModel, traj: Trajectory, xi: np.ndarray, weights: np.ndarray):
    """:func:`_modal_fields` of one trajectory."""
    return _modal_fields(model, [traj], xi, weights)[0]


def _modal_fields(model: ModalModel, trajs, xi: np.ndarray, weights: np.ndarray):
    """For each trajectory of ``trajs``: Dy/Dt, y_x at the nodes ``xi`` and at the
    conveyance, and the consistent pull at the head sheave, from the Galerkin coordinates
    (and their rates), in chunks of 256 times; the modes are evaluated once per chunk for
    all the trajectories (a basis with :meth:`fields`), each one's field then contracted."""
    g, kin, h = model.galerkin, model.kin, model.hoist
    nodes = np.concatenate([[0.0], xi, [1.0]])  # still symmetric about ½
    nt = kin.time.size
    out = [(np.empty((nt, nodes.size)), np.empty((nt, nodes.size)), np.empty(nt),
            np.empty(nt), np.empty(nt)) for _ in trajs]
    w_all = np.concatenate([[0.0], weights, [0.0]])
    one_m = 1.0 - nodes[None, :]
    many = getattr(g.basis, "fields", None)
    for s in range(0, nt, 256):
        sl = slice(s, min(s + 256, nt))
        k = kin[sl]
        theta = Jet(g.phases.f[sl], g.phases.f1[sl], g.phases.f2[sl])
        coords = [(t.state[sl], t.state_dot[sl], t.state_ddot[sl]) for t in trajs]
        fields = (many(k, nodes, theta, coords) if many is not None else
                  [g.basis.field(k, nodes, theta, *c) for c in coords])
        Dh = one_m * (k.ed - k.e * k.v / k.l)[:, None]  # D h/Dt of the lift
        T = h.tension(k.l[:, None] * nodes[None, :], k.l[:, None], k.a[:, None])
        W = k.l[:, None] * w_all[None, :]
        lift = one_m * lift_acceleration(k)[:, None]
        for (V, yx, Y, Ydot, F0), (qs, qds, _), field in zip(out, coords, fields,
                                                              strict=True):
            rate, slope, modal_acc, phi, dphi = field
            V[sl] = Dh + rate
            yx[sl] = -(k.e / k.l)[:, None] + slope
            Y[sl] = np.einsum("tn,tn->t", phi, qs)
            Ydot[sl] = np.einsum("tn,tn->t", phi, qds) + np.einsum("tn,tn->t", dphi, qs)
            # the weak form tested with φ = 1 − ξ (φ(0) = 1, φ(l) = 0):
            #   T1(0) y_x(0) = −∫ ρ1 φ D²y/Dt² dx + (1/l) ∫ T1 y_x dx
            acc = lift + modal_acc
            #   + ∫ f (1 − x/l) dx = f l/2 for the uniform rope load (docs/loads.md §3)
            F0[sl] = (-h.rho1 * np.sum(W * one_m * acc, axis=1)
                      + np.sum(W * T * yx[sl], axis=1) / k.l + 0.5 * k.f * k.l)
    return [(V[:, 1:-1], yx[:, 1:-1], F0, yx[:, -1], Y, Ydot) for V, yx, Y, Ydot, F0 in out]


class ModalSolver:
    """Galerkin on time-varying true modes (or assumed modes, or the printed Eq. (23))."""

    name = "modal"

    def build(self, hoist: Hoist, kin: Kinematics, settings, initial: InitialState,
              prescribed=None, estimate: bool = True) -> ModalModel:
        """The run; ``estimate=False`` leaves out the run on 2/3 of the modes."""
        return ModalModel(hoist, kin, settings, initial, prescribed, estimate)


SOLVER = ModalSolver()
