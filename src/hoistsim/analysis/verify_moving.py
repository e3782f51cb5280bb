"""The exact moving string and the time reversal: rows of ``hoistsim verify``.

A string of uniform tension ``T`` and density ``ρ`` translating at a constant speed
``v = dl/dt`` through the head sheave, pinned at both ends (``y(0) = y(l(t)) = 0``: the
rail-guided, pinned limit), obeys ``ρ (y_tt + 2 v y_xt + v² y_xx) = T y_xx`` and has the exact
solutions (docs/theory.md §13)

    y(x, t) = Φ(l(t) − x, t),   Φ(σ, t) = sin(nπ R(t − σ/c)) − sin(nπ R(t + σ/c)),
    R(s) = 2 ln|s + l0/v| / ln((1 + β)/(1 − β)),   c = sqrt(T/ρ),   β = v/c,

with ``σ = l(t) − x`` the material coordinate measured from the conveyance.  Both solvers
are compared with it, lowering and hoisting, with the hoist's uniform-tension setting
(``system.tension_law = "uniform"``); and the hoisting run started from the lowering run's
final state, reversed, must retrace it (the model is reversible under ``t → −t, v → −v``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.hoist import Hoist
from ..model.initial import InitialField, InitialState
from ..model.modes import gauss_legendre
from ..model.profiles import ConstantSpeed, trapezoidal
from ..solvers.settings import SolverSettings
from .case import Case
from .simulation import simulate
from .verify_rows import Check

__all__ = ["MovingString", "moving_string_checks", "time_reversal_checks"]


@dataclass(frozen=True)
class MovingString:
    """The exact field of the pinned translating string of uniform tension.

    Parameters
    ----------
    rho : float
        Linear density [kg/m].
    T : float
        Uniform tension [N].
    l0 : float
        Length at t = 0 [m].
    v : float
        Constant speed dl/dt [m/s], ``0 < |v| < c`` (``v > 0`` lowers).
    n : int
        The order of the solution (its number of half waves, at v → 0).
    amplitude : float
        The factor the field is multiplied by [m].
    beta : float or None
        Only to break the solution on purpose in a test: the ``β`` put into ``R`` (default
        ``v/c``, the exact one).
    """

    rho: float
    T: float
    l0: float
    v: float
    n: int = 1
    amplitude: float = 1.0
    beta: float | None = None

    @property
    def c(self) -> float:
        """Wave speed ``sqrt(T/ρ)`` [m/s]."""
        return float(np.sqrt(self.T / self.rho))

    @property
    def _b(self) -> float:
        return self.v / self.c if self.beta is None else self.beta

    @property
    def _lam(self) -> float:
        b = self._b
        return float(np.log((1.0 + b) / (1.0 - b)))

    def length(self, t):
        """``l(t) = l0 + v t`` [m]."""
        return self.l0 + self.v * np.asarray(t, float)

    def frequency(self, t):
        """The instantaneous angular frequency ``ω_n = (nπc/l) 2β/ln((1+β)/(1−β))`` [rad/s]."""
        b = self._b
        return self.n * np.pi * self.c / self.length(t) * 2.0 * b / self._lam

    def _phases(self, x, t):
        """``nπR(t ∓ σ/c)`` and ``nπR'(t ∓ σ/c)`` at positions ``x`` [m], times ``t`` [s]."""
        x, t = np.broadcast_arrays(np.asarray(x, float), np.asarray(t, float))
        sigma = self.length(t) - x
        k = 2.0 * self.n * np.pi / self._lam
        out = []
        for s in (t - sigma / self.c, t + sigma / self.c):
            z = s + self.l0 / self.v  # (l ∓ βσ)/v: of the sign of v on the rope
            out += [k * np.log(np.abs(z)), k / z]
        return out

    def field(self, x, t):
        """``y`` [m], ``∂y/∂t`` at fixed x [m/s] and ``∂y/∂x`` [-] at ``x`` [m], ``t`` [s]
        (broadcast)."""
        pa, da, pb, db = self._phases(x, t)
        b, A = self.v / self.c, self.amplitude
        y = A * (np.sin(pa) - np.sin(pb))
        # ∂(t ∓ σ/c)/∂t = 1 ∓ β,  ∂(t ∓ σ/c)/∂x = ±1/c
        y_t = A * (np.cos(pa) * da * (1.0 - b) - np.cos(pb) * db * (1.0 + b))
        y_x = A * (np.cos(pa) * da + np.cos(pb) * db) / self.c
        return y, y_t, y_x

    def initial(self, t: float = 0.0) -> InitialField:
        """The field at time ``t`` [s] as an initial state (of a run whose clock starts
        there)."""
        return InitialField(displacement=lambda x: self.field(x, t)[0],
                            velocity=lambda x: self.field(x, t)[1],
                            slope=lambda x: self.field(x, t)[2],
                            amplitude=2.0 * abs(self.amplitude))

    def energy(self, t):
        """``E(t) = ½ ∫₀^l [ρ (Dy/Dt)² + T y_x²] dx`` [J] in closed form (docs/theory.md
        (13.6)) at times ``t`` [s] (1-D):
        ``E = ρK²/(2|β||v|) [H(w)] from w = ln(l(1 − |β|)/|v|) to ln(l(1 + |β|)/|v|)`` with
        ``K = 2nπvA/Λ``, ``α = 2nπ/Λ``, ``Λ = ln((1+β)/(1−β))`` and
        ``H(w) = −e^(−w) [1 + (cos 2αw − 2α sin 2αw)/(1 + 4α²)]``."""
        t = np.atleast_1d(np.asarray(t, float))
        b, lam = abs(self._b), self._lam
        alpha = 2.0 * self.n * np.pi / lam
        K2 = (2.0 * self.n * np.pi * self.v * self.amplitude / lam) ** 2

        def H(w):
            return -np.exp(-w) * (1.0 + (np.cos(2 * alpha * w) - 2 * alpha
                                         * np.sin(2 * alpha * w)) / (1.0 + 4 * alpha**2))

        l, speed = self.length(t), abs(self.v)
        return self.rho * K2 / (2.0 * b * speed) * (H(np.log(l * (1 + b) / speed))
                                                     - H(np.log(l * (1 - b) / speed)))

    def energy_quadrature(self, t, points: int = 400):
        """:meth:`energy` by Gauss–Legendre quadrature of the field on ``points`` nodes [J]
        (its check)."""
        t = np.atleast_1d(np.asarray(t, float))
        xi, w = gauss_legendre(points)
        l = self.length(t)[:, None]
        x = l * xi[None, :]
        _, y_t, y_x = self.field(x, t[:, None])
        Dy = y_t + self.v * y_x
        return 0.5 * np.sum(l * w * (self.rho * Dy**2 + self.T * y_x**2), axis=1)


# --------------------------------------------------------------------------------------
# the runs
#: the moving string of the rows: ρ = 1 kg/m, T = 400 N (c = 20 m/s), |v| = 4 m/s (β = 0.2),
#: 10 m ↔ 16 m in 1.5 s (about 1.5 periods of the first mode), a 10 mm amplitude
STRING = {"rho": 1.0, "T": 400.0, "speed": 4.0, "short": 10.0, "long": 16.0, "duration": 1.5,
          "amplitude": 0.01}
#: the settings of the runs compared with it: the direct solver on 16 uniform elements of
#: order 6 at rtol = 1e-8; the modal solver on 20 true modes (here sin(iπx/l)) at rtol = 1e-6,
#: far below its truncation in modes (docs/theory.md §13.3)
DIRECT = {"method": "direct", "rtol": 1e-8, "elements": 16, "mesh": "uniform"}
MODAL = {"method": "modal", "rtol": 1e-6, "modes": 20}
#: what the string's sway is compared at: mid-rope, and σ = l − x = 0.05 l from the conveyance
POINTS = {"mid-rope": 0.5, "near the conveyance": 0.95}
#: the rows' names of those points
KEYS = {"mid-rope": "mid", "near the conveyance": "end"}

#: the tolerances of the rows [-], each 3 to 20 times the error it measured (docs/theory.md
#: §13.3), so that a row can fail: (method, quantity) or (method, direction, quantity).  The
#: modal solver's sine basis converges like n^-1.5 to n^-2 on a moving string, so its rows
#: hold it to what 20 modes reach, not to the direct solver's 1e-9
TOLERANCES = {
    ("direct", "y"): 1e-9, ("direct", "E"): 3e-8,
    ("modal", "lowering", "mid-rope"): 3e-3, ("modal", "lowering", "near the conveyance"): 2e-2,
    ("modal", "lowering", "E"): 2e-3,
    ("modal", "hoisting", "mid-rope"): 3e-2, ("modal", "hoisting", "near the conveyance"): 2e-1,
    ("modal", "hoisting", "E"): 5e-2,
    ("reversal", "E"): 1e-8,
}


def _tolerance(method: str, direction: str, quantity: str) -> float:
    key = (method, "y" if quantity in POINTS else quantity)
    return TOLERANCES[key] if key in TOLERANCES else TOLERANCES[(method, direction, quantity)]


def string_hoist(rho: float, T: float, L: float) -> Hoist:
    """The hoist of the exact moving string: density ``rho`` [kg/m], the uniform tension
    ``T`` [N] (:attr:`Hoist.tension_law` = "uniform"), guide ropes of length ``L`` [m] and
    the conveyance pinned by rigid rails (``y(l) = 0``; its mass and guides then do nothing)."""
    return Hoist(rho1=rho, m1=1.0, L=L, T0=1.0, rho2=1.0, tension_law="uniform",
                 T1=T).as_rail()


def string_run(exact: MovingString, duration: float, dt: float = 0.01, **settings):
    """``simulate`` of the hoist of :func:`string_hoist` along ``exact``'s motion from its
    field at t = 0, with the solver ``settings`` (overrides of :func:`simulate`)."""
    L = max(exact.l0, float(exact.length(duration))) * 1.25
    case = Case(hoist=string_hoist(exact.rho, exact.T, L),
                motion=ConstantSpeed(exact.l0, exact.v, duration),
                initial=InitialState(field=exact.initial()), solver=SolverSettings(dt=dt))
    return simulate(case, progress=False, **settings)


def _string(direction: str, beta: float | None = None) -> MovingString:
    s = STRING
    lowering = direction == "lowering"
    return MovingString(s["rho"], s["T"], s["short"] if lowering else s["long"],
                        s["speed"] if lowering else -s["speed"], amplitude=s["amplitude"],
                        beta=beta)


def _sway_error(result, exact: MovingString, xi: float) -> tuple[float, float, float]:
    """``max|y_exact|``, ``max|y|`` [m] at ``x = ξ l`` and ``max|y − y_exact| / max|y_exact|``."""
    t = result.time
    y = result.displacement(np.array([xi]))[:, 0]
    ye = exact.field(xi * exact.length(t), t)[0]
    scale = float(np.max(np.abs(ye)))
    return scale, float(np.max(np.abs(y))), float(np.max(np.abs(y - ye))) / scale


def _energy_error(result, exact: MovingString) -> tuple[float, float, float]:
    """``max E_exact``, ``max E`` [J] and ``max|E − E_exact| / max E_exact`` over the run."""
    E, Ee = result.energy.energy, exact.energy(result.time)
    return float(Ee.max()), float(E.max()), float(np.max(np.abs(E - Ee)) / Ee.max())


EXACT = "the exact moving string, docs/theory.md §13"


def _string_rows(method: str, direction: str, result, exact: MovingString,
                 label: str) -> list[Check]:
    rows = []
    for where, xi in POINTS.items():
        exp, got, err = _sway_error(result, exact, xi)
        name = f"moving_string.{direction}.{method}.y_{KEYS[where]}"
        rows.append(Check(case=name, exact=EXACT,
                          quantity=f"y {where} (x = {xi:g} l): max|y|; error max over the "
                          f"run of |y − y_exact| / max|y_exact|{label}",
                          unit="m", expected=exp, computed=got, error=err,
                          tolerance=_tolerance(method, direction, where)))
    exp, got, err = _energy_error(result, exact)
    rows.append(Check(case=f"moving_string.{direction}.{method}.energy", exact=EXACT,
                      quantity=f"E(t): max E; error max over the run of |E − E_exact| / "
                      f"max E_exact{label}", unit="J", expected=exp,
                      computed=got, error=err, tolerance=_tolerance(method, direction, "E")))
    return rows


def moving_string_checks(quick: bool = False, *, beta: float | None = None) -> list[Check]:
    """The rows of the exact moving string (docs/theory.md §13): y mid-rope and near the
    conveyance, and E(t), for lowering and hoisting, by the direct and the modal solver.
    ``quick``: the direct solver's lowering rows alone.  ``beta`` breaks the "exact" solution
    the runs are compared with on purpose (a test's wrong β in ``R``; the runs start from the
    true one).

    Returns
    -------
    list of Check
    """
    rows: list[Check] = []
    D = STRING["duration"]
    runs = [("direct", DIRECT, "")] + ([] if quick else [("modal", MODAL,
                                                          f", {MODAL['modes']} modes")])
    for method, settings, label in runs:
        for direction in ("lowering",) if quick else ("lowering", "hoisting"):
            exact = _string(direction)
            rows += _string_rows(method, direction, string_run(exact, D, **settings),
                                 _string(direction, beta), label)
    return rows


# --------------------------------------------------------------------------------------
# time reversal
#: the hoist of the reversal rows: the package's full model — gravity tension, two guide
#: ropes (Eq. (8)), a 200 kg conveyance — lowered 10 → 30 m (trapezoidal, 4 m/s, 1 m/s²)
#: from a 10 mm sine, and hoisted back from the state it ended in, reversed
REVERSAL = {"hoist": {"rho1": 1.0, "m1": 200.0, "L": 60.0, "T0": 2e4, "rho2": 1.0},
            "motion": (10.0, 30.0, 4.0, 1.0), "amplitude": 0.01, "dt": 0.02}
REVERSAL_SETTINGS = {"modal": {"method": "modal", "modes": 12, "rtol": 1e-7},
                     "direct": {"method": "direct", "elements": 8, "rtol": 1e-7}}


def reversal_pair(method: str, hoist: Hoist | None = None, motion=None, *,
                  reverse: bool = True):
    """The lowering run and the hoisting run started from its final state with the velocity
    reversed, by ``method`` (:data:`REVERSAL_SETTINGS`): ``(down, up, motion)``.
    ``reverse=False`` keeps the final velocity (no time reverse: a test's broken row)."""
    r = REVERSAL
    hoist = hoist or Hoist(**r["hoist"])
    motion = motion or trapezoidal(*r["motion"])
    case = Case(hoist=hoist, motion=motion, solver=SolverSettings(dt=r["dt"]),
                initial=InitialState(kind="sine", amplitude=r["amplitude"]))
    down = simulate(case, progress=False, **REVERSAL_SETTINGS[method])
    return down, hoisting_from(down, method, reverse=reverse), motion


def hoisting_from(down, method: str, *, reverse: bool = True):
    """The run along ``down``'s motion reversed from the state ``down`` ended in, its velocity
    reversed (``reverse=False``: kept, no time reverse), by ``method``."""
    start = down.model.end_field(down.trajectory)
    start = start.reversed() if reverse else start
    case = down.case
    return simulate(case.replace(motion=case.motion.reversed(),
                                 initial=InitialState(field=start)),
                    progress=False, **REVERSAL_SETTINGS[method])


def reversal_error(down, up, motion) -> tuple[float, float, float]:
    """``max E_down``, ``max E_up`` [J] and ``max |E_up(l) − E_down(l)| / max E_down`` at equal
    lengths (the grids are symmetric: sample k of one is sample N − k of the other), the
    corners of the motion left out (there T1 jumps with a, and each run's sample takes the
    value after the corner in its own time, i.e. on the other side of it)."""
    Ed, Eu = down.energy.energy, up.energy.energy[::-1]
    t = down.time
    corner = np.min(np.abs(t[:, None] - motion.breakpoints()[None, :]), axis=1) <= 1e-9 * t[-1]
    diff = np.abs(Eu - Ed)[~corner]
    return float(Ed.max()), float(Eu.max()), float(diff.max() / Ed.max())


def time_reversal_checks(quick: bool = False) -> list[Check]:
    """The time-reversal rows (docs/theory.md §13.4): the hoisting run from the lowering run's
    final state, reversed, has the lowering run's energy at every length.  ``quick``: the
    modal solver's row alone.

    Returns
    -------
    list of Check
    """
    rows = []
    for method in ("modal",) if quick else ("modal", "direct"):
        exp, got, err = reversal_error(*reversal_pair(method))
        rows.append(Check(
            case=f"time_reversal.hoist.{method}",
            exact="reversibility of the undamped model under t → −t, v → −v, docs/theory.md §13.4",
            quantity="E at equal lengths, hoisting from the lowering run's final state "
            "reversed: max E; error max |E_up(l) − E_down(l)| / max E_down, corners left out",
            unit="J", expected=exp, computed=got, error=err,
            tolerance=TOLERANCES[("reversal", "E")]))
    return rows
